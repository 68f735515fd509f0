"""What every flutter model offers, and the factory that picks a model's family.

A *model* is a time-stepper built from a :class:`~flutter_env.models.config.FlutterConfig`.
There are two families, one per flow model (``FlutterConfig.aero``):

=============== ============================================ =====================================
``aero``        class                                        where
=============== ============================================ =====================================
"quasi_steady"  :class:`~.quasi_steady.QuasiSteadyModel`     :mod:`flutter_env.models.quasi_steady`
"unsteady"      :class:`~.unsteady.UnsteadyFlutterModel`     :mod:`flutter_env.models.unsteady`
=============== ============================================ =====================================

Both subclass :class:`FlutterModel`, and ``FlutterModel(config)`` (or :func:`make_model`)
builds the family's model. The interface they share (the environments, the analysis and the
scripts rely on nothing else):

``config``, ``k`` (moving points), ``xi_star`` (their rest positions), ``segment``
(:class:`~flutter_env.structure.segment.Segment`), ``state`` (the current state; a
family's own dataclass with at least ``t``, ``n``, ``xi``, ``v_half``, ``lift``);

``reset(perturbation=0, ...)``: start with the points at ξ* + ξ̂ at rest;
``step(damping=None, force=None)``: one step Δt with the control held (damping c ≥ 0 per
point: force -c·v; ``force``: a commanded force per point, complex); raises
:class:`~flutter_env.errors.SimulationError` and keeps the state when the step fails a check;
``advance(n_steps, damping=None, force=None)``: up to ``n_steps`` steps, stopping at the
first that fails a check; returns a record with ``n_done``, per-step arrays, ``status``
("ok" or "failed"), ``reason`` and ``message``;
``simulate(T, damping=None, force=None, record_every=1, on_failure="raise", progress=False)``:
a trajectory with arrays ``t``, ``xi``, ``v``, ``phi``, ``dphi_dt``, ``lift``;
``equilibrium(damping=None, force=None)``: the static ξ per point;
``get_state()``/``set_state(state)``, ``steady_lift``, ``compiled`` (whether steps run in
the compiled path), ``nodes_for(xi)``, ``displacement``.

A family registers itself by subclassing with ``family=`` (``class X(FlutterModel,
family="...")``); :mod:`flutter_env.models` imports both, so the factory knows them.
"""

from __future__ import annotations

import numpy as np

from .._checks import step_count
from ..errors import SimulationError
from ..structure.segment import Segment
from .config import FlutterConfig

__all__ = ["FlutterModel", "SimulationError", "StepRecords", "failure_reason", "make_model", "resolve_config"]

#: steps per compiled call in :meth:`FlutterModel.simulate` (progress granularity)
SIMULATE_CHUNK = 2000
#: the largest commanded force on a point, in units of the rods' unit-strain tension E + T0
FORCE_LIMIT = 1e6


def resolve_config(config, overrides) -> FlutterConfig:
    """``config`` with ``overrides`` applied (a new FlutterConfig of the overrides when None)."""
    if config is None:
        return FlutterConfig(**overrides)
    if not isinstance(config, FlutterConfig):
        raise TypeError(f"config must be a FlutterConfig, got {type(config).__name__}")
    return config.replace(**overrides) if overrides else config


class FlutterModel:
    """The flutter model of a :class:`~flutter_env.models.config.FlutterConfig`.

    ``FlutterModel(config, compute_lift=True, **overrides)`` builds the model of
    ``config.aero``'s family (module docstring): a
    :class:`~flutter_env.models.quasi_steady.QuasiSteadyModel` for the paper's
    quasi-steady flow, a :class:`~flutter_env.models.unsteady.UnsteadyFlutterModel` for the
    unsteady flow; ``overrides`` replace fields of ``config`` (or make one from the defaults).

    ``compute_lift``: evaluate the lift L(t) every step (off, ``lift`` is 0).
    """

    #: the family's name (``FlutterConfig.aero``) on each family's class
    family: str | None = None
    _families: dict = {}

    def __init_subclass__(cls, family: str | None = None, **kwargs):
        super().__init_subclass__(**kwargs)
        if family is not None:
            FlutterModel._families[family] = cls
            cls.family = family

    def __new__(cls, config: FlutterConfig | None = None, compute_lift: bool = True, **overrides):
        if cls is FlutterModel:
            cls = model_class(resolve_config(config, overrides))
        return super().__new__(cls)

    # -- shared pieces ---------------------------------------------------------------

    def _setup(self, config: FlutterConfig, compute_lift: bool) -> None:
        """What every family's constructor does first: the config and the segment."""
        self.config = config
        self.compute_lift = bool(compute_lift)
        self.segment = seg = Segment(config)
        self.base_nodes = seg.base_nodes
        self.moving = seg.moving
        self.xi_star = seg.xi_star
        self.k = seg.k

    def nodes_for(self, xi: np.ndarray) -> np.ndarray:
        """The contour with the moving points at ξ (rods straight for i > 1)."""
        return self.segment.nodes_for(xi)

    def rod_force(self, xi: np.ndarray) -> np.ndarray:
        """The rods' force on each point (:meth:`Segment.rod_force`)."""
        return self.segment.rod_force(xi)

    @property
    def displacement(self) -> np.ndarray:
        """ξ - ξ* of the current state, per point."""
        return self.state.xi - self.xi_star

    def step(self, damping=None, force=None):
        """One step Δt with the control held over it (damping c ≥ 0 per point, force -c·v at
        the time centre; ``force`` a commanded force per point, complex). Raises
        :class:`~flutter_env.errors.SimulationError` (keeping the state) when the step fails a check."""
        res = self.advance(1, damping=damping, force=force)
        if res.status != "ok":
            raise SimulationError(res.message)
        return self.state

    def _bound_controls(self, c: np.ndarray, f) -> None:
        """Refuse controls the leapfrog cannot integrate: a damping above 2m/Δt (the
        time-centred damper v ← v(1 - h)/(1 + h), h = cΔt/2m, would reverse the velocity
        every step instead of damping it) or a force beyond :data:`FORCE_LIMIT` times the rods'
        unit-strain tension (it would tear a point from its rods in one step)."""
        cfg = self.config
        c_max = 2.0 * cfg.mass / cfg.dt
        if np.any(c > c_max):
            raise ValueError(
                f"damping {float(np.max(c)):.6g} exceeds 2·mass/dt = {c_max:.6g}: the time-centred damper would"
                " reverse the points' velocity every step"
            )
        if f is not None:
            f_max = FORCE_LIMIT * (cfg.E + (cfg.pretension if cfg.aero == "unsteady" else 0.0))
            if np.any(np.abs(f) > f_max):
                raise ValueError(
                    f"force {complex(f[int(np.argmax(np.abs(f)))])!r} exceeds {f_max:.6g} in magnitude"
                    f" ({FORCE_LIMIT:g} times the rods' unit-strain tension E + pretension)"
                )

    def _simulation_steps(self, T, record_every, on_failure) -> int:
        """The checked arguments of :meth:`simulate`: its number of steps."""
        dt = self.config.dt
        try:
            T = float(T)
        except (TypeError, ValueError):
            raise ValueError(f"T must be a number, got {T!r}") from None
        if not (np.isfinite(T) and T >= 0):
            raise ValueError(f"T must be finite and >= 0, got {T!r}")
        n_steps = step_count("T", T, dt)
        if abs(n_steps * dt - T) > 1e-6 * dt + 1e-12 * T:
            raise ValueError(f"T = {T!r} is not a whole number of time steps dt = {dt!r}")
        if isinstance(record_every, bool) or int(record_every) != record_every or record_every < 1:
            raise ValueError(f"record_every must be a positive integer, got {record_every!r}")
        if on_failure not in ("raise", "truncate"):
            raise ValueError(f'on_failure must be "raise" or "truncate", got {on_failure!r}')
        return n_steps

    def _advance_chunks(self, n_steps, damping, force, on_failure, progress) -> tuple[list, str, str]:
        """Advance ``n_steps`` in calls of :data:`SIMULATE_CHUNK` steps (a progress bar over
        them when ``progress``); returns (the advances, status, message). A failed step raises
        SimulationError (``on_failure="raise"``) or ends the list with status "failed"."""
        chunks = []
        status, message = "ok", ""
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=n_steps, desc=f"U∞={self.config.U_inf:g}", leave=False)
        done = 0
        try:
            while done < n_steps:
                res = self.advance(min(n_steps - done, SIMULATE_CHUNK), damping=damping, force=force)
                chunks.append(res)
                done += res.n_done
                if bar is not None:
                    bar.update(res.n_done)
                if res.status != "ok":
                    if on_failure == "raise":
                        failed = getattr(res, "failed_state", None)
                        at = f" at t = {failed.t:.6g}" if failed is not None else ""
                        raise SimulationError(res.message or f"{res.reason}{at}")
                    status, message = "failed", res.message or res.reason
                    break
        finally:
            if bar is not None:
                bar.close()
        return chunks, status, message


def model_class(config: FlutterConfig) -> type:
    """The model class of ``config``'s family (``config.aero``)."""
    try:
        return FlutterModel._families[config.aero]
    except KeyError:
        raise ValueError(
            f"no model family {config.aero!r} is registered (known: {sorted(FlutterModel._families)});"
            " import flutter_env.models to register the built-in ones"
        ) from None


def make_model(config: FlutterConfig | None = None, compute_lift: bool = True, **overrides) -> FlutterModel:
    """The model of ``config`` (its family's class; the same as ``FlutterModel(config, ...)``)."""
    return FlutterModel(config, compute_lift=compute_lift, **overrides)


def failure_reason(text: str) -> str:
    """A short termination reason from a SimulationError message."""
    if "left the contour" in text:
        return "displacement_bound"
    if "collapsed" in text:
        return "collapse"
    if "non-finite" in text:
        return "non_finite"
    if "pitch left" in text:
        return "pitch_range"
    if "transpiration engine" in text:
        return "transpiration_range"
    return "simulation_error"


class StepRecords:
    """Per-step records of an advance, collected from a compiled run's arrays (its
    environment 0) or from single states, then concatenated into columns.

    ``COLUMNS``: (record name, the run's array, the state's attribute, the empty column's
    shape and dtype) of each recorded quantity after the step index ``n``; a family adds
    its own (the section's q, q̇).
    """

    COLUMNS = (
        ("xi", "rec_xi", "xi", (0, 0), complex),
        ("v_half", "rec_v", "v_half", (0, 0), complex),
        ("phi", "rec_phi", "phi_points", (0, 0), float),
        ("dphi_dt", "rec_dphi", "dphi_dt_points", (0, 0), float),
        ("lift", "rec_lift", "lift", (0,), float),
    )

    def __init__(self, dt: float):
        self.dt = dt
        self.parts = []

    @property
    def n_done(self) -> int:
        return sum(p[0].size for p in self.parts)

    def add_run(self, run, nd: int) -> None:
        """The last ``nd`` steps of environment 0 of a compiled run."""
        if nd:
            n_end = int(run.nstep[0])
            n = np.arange(n_end - nd + 1, n_end + 1)
            self.parts.append((n, *(getattr(run, arr)[0, :nd].copy() for _, arr, _, _, _ in self.COLUMNS)))

    def add_state(self, st) -> None:
        """One state (its step index ``n`` and the recorded attributes)."""
        self.parts.append(
            (np.array([st.n]), *(np.asarray(getattr(st, attr))[None].copy() for _, _, attr, _, _ in self.COLUMNS))
        )

    def extend(self, res) -> None:
        """The steps of another advance's result."""
        if res.n_done:
            self.parts.append((res.n, *(getattr(res, name) for name, _, _, _, _ in self.COLUMNS)))

    def columns(self) -> list:
        """[n, then one array per COLUMNS entry], each concatenated over the steps."""
        if self.parts:
            return [np.concatenate(c) for c in zip(*self.parts, strict=True)]
        return [np.zeros(0, dtype=np.int64)] + [np.zeros(shape, dtype=dt) for *_, shape, dt in self.COLUMNS]
