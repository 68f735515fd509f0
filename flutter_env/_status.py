"""Status codes of the compiled steppers (one per environment after each call).

Both families' steppers (:mod:`flutter_env.models.quasi_steady.stepper`,
:mod:`flutter_env.models.unsteady.fast`) stop an environment at the first
substep that fails a check and say why with one of these; the Python side
words the message.
"""

STATUS_OK = 0
#: the low-rank update was refused (ill-conditioned, or its backward error too large):
#: the caller takes this substep by the dense reference
STATUS_FALLBACK = 1
STATUS_NON_FINITE = 2
#: a point beyond its displacement bound
STATUS_BOUND = 3
#: a rod below 5 % of its rest length
STATUS_COLLAPSE = 4
#: an observed quantity beyond the env's limit, or a non-finite lift / φ
STATUS_ADMISSIBLE = 5
#: the section's pitch beyond its range (unsteady model)
STATUS_PITCH = 6
#: a moved panel turned beyond the transpiration engine's first-order range (its
#: ``MAX_ROTATION``): the caller stops the run and points at the exact engine
STATUS_TRANSPIRATION = 7
