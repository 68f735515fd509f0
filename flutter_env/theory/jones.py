"""R. T. Jones's two-lag state-space model of the typical section.

Wagner's indicial lift function, approximated by R. T. Jones (NACA Report 681,
1940; the 1938 approximation, also given by Bisplinghoff, Ashley & Halfman 1955)::

    φ(s) ≈ 1 − A₁ e^{−ε₁ s} − A₂ e^{−ε₂ s},   A₁ = 0.165, ε₁ = 0.0455, A₂ = 0.335, ε₂ = 0.3,

with s = U t / b the distance travelled in semichords. Its Laplace transform
gives the matching approximation of Theodorsen's function (p̄ = i k)::

    C_J(k) = 1 − A₁ i k/(i k + ε₁) − A₂ i k/(i k + ε₂)          (:func:`jones_circulation_function`)

Realisation. The circulatory lift of Theodorsen's theory (NACA Report 496) is
L_c = 2π ρ U b · Q_eff, where Q_eff is the wake-lagged value of the
three-quarter-chord angle of attack Q = [ḣ + U α + b(½ − a) α̇]/U.
Two lagged angles x₁, x₂ (radians) obeying

    ẋᵢ = (εᵢ U / b)(Q − xᵢ),   Q_eff = (1 − A₁ − A₂) Q + A₁ x₁ + A₂ x₂

reproduce φ for a step in Q (xᵢ(0) = 0 from rest) and C_J for harmonic Q.
With the apparent-mass (non-circulatory) loads of the same theory the
equations of the module :mod:`flutter_env.structure.section` become a first-order
system in the state (h, α, ḣ, α̇, x₁, x₂). It is a minimal realisation of the
same model as the eight-state form of Lee, Price & Wong (1999), which
integrates Wagner's function by parts separately for h and α.

Inputs are additive lift and moment coefficients from an actuator, outputs the
motion and the total lift and moment coefficients, all chord based::

    L = ρ U² b (C_L),   M_ea = 2 ρ U² b² (C_M)     (q∞ = ½ ρ U², c = 2b)

with L positive up and M_ea about the elastic axis positive nose up.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._checks import real_number
from .._repr import short_repr
from ..structure.section import SectionParameters

__all__ = [
    "JONES_WAGNER",
    "JonesStateSpace",
    "jones_circulation_function",
    "jones_eigenvalues",
    "jones_state_space",
]

#: (Aᵢ, εᵢ) of R. T. Jones's approximation of Wagner's function.
JONES_WAGNER = ((0.165, 0.0455), (0.335, 0.3))

STATE_NAMES = ("h", "alpha", "h_dot", "alpha_dot", "lag_1", "lag_2")
INPUT_NAMES = ("delta_C_L", "delta_C_M")
OUTPUT_NAMES = ("h", "alpha", "h_dot", "alpha_dot", "C_L", "C_M")


def jones_circulation_function(k) -> np.ndarray:
    """C_J(k) = 1 − Σ Aᵢ i k/(i k + εᵢ), R. T. Jones's approximation of C(k).

    Parameters
    ----------
    k : array_like
        Reduced frequency ω b / U ≥ 0 (``np.inf`` allowed: C_J(∞) = ½).

    Returns
    -------
    ndarray of complex
        C_J(k), finite for every accepted k (the ratios i k/(i k + εᵢ) stay below 1).

    Raises
    ------
    ValueError
        For a negative, NaN, complex, boolean or non-numeric k.
    """
    k = _reduced_frequency(k)
    out = np.ones(k.shape, dtype=complex)
    finite = np.isfinite(k)
    ik = 1j * k[finite]
    for amplitude, rate in JONES_WAGNER:
        out[finite] -= amplitude * ik / (ik + rate)
    out[~finite] = 1.0 - sum(amplitude for amplitude, _ in JONES_WAGNER)
    return out


def _is_real_scalar(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def real_array(name: str, value, what: str = "an array of real numbers") -> np.ndarray:
    """``value`` (a number, a sequence or an array) as a float array, or ValueError naming ``name``.

    Only real numbers: no booleans, strings, None or complex numbers, alone or among
    the elements of a list (``[True, 1.5]`` is not coerced to ``[1.0, 1.5]``).
    """
    bad = ValueError(f"{name} must be {what}, got {value!r}")
    if isinstance(value, (bool, np.bool_, str, bytes)) or value is None:
        raise bad
    try:
        if isinstance(value, np.ndarray):
            arr = value
        elif _is_real_scalar(value):
            return np.asarray(float(value))
        else:  # a sequence: every element a real number (Python's integers of any size among them)
            elements = np.asarray(value, dtype=object)
            if not all(_is_real_scalar(x) for x in elements.ravel()):
                raise bad
            return np.array([float(x) for x in elements.ravel()], dtype=float).reshape(elements.shape)
    except (TypeError, ValueError, OverflowError):  # ragged, not numbers, or an integer beyond the floats
        raise bad from None
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise bad
    return arr.astype(float)


def _reduced_frequency(k) -> np.ndarray:
    """k as a float array, checked: real, ≥ 0, not NaN (+inf allowed)."""
    arr = real_array("reduced frequency k", k, "a real number or array")
    bad = np.isnan(arr) | (arr < 0)
    if bad.any():
        raise ValueError(
            f"reduced frequency k must be >= 0 (finite, or +inf) and not NaN, got {float(arr[bad].ravel()[0])!r}"
        )
    return arr


@dataclass(frozen=True)
@short_repr
class JonesStateSpace:
    """ẋ = A x + B u, y = C x + D u for the typical section with Jones's aerodynamics.

    Dimensional: time in s, h in m, α in rad, lag states in rad, for the b (m),
    ω_α (rad/s) and U (m/s) it was built with; with b = ω_α = 1 it is the
    nondimensional system (time ω_α t, plunge h/b, speed U/(b ω_α)).
    The linear spring k_α α stands in ``A``; :meth:`nonlinear_rhs` adds the
    cubic, freeplay and preload of ``params``.

    Attributes
    ----------
    A, B, C, D : ndarray
        (6, 6), (6, 2), (6, 6), (6, 2).
    state_names, input_names, output_names : tuple of str
        ``STATE_NAMES``, ``INPUT_NAMES``, ``OUTPUT_NAMES`` of this module.
    params : SectionParameters
    U, b, omega_alpha : float
    pitch_spring_column : ndarray
        (6,) column g with ẋ = A x + B u + g·[F(α) − α]: the state derivative of
        one unit of k_α·(F − α) restoring moment, i.e. −(M_s + M_a)⁻¹ [0, k_α] in
        the acceleration rows.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    params: SectionParameters
    U: float
    b: float
    omega_alpha: float
    pitch_spring_column: np.ndarray
    state_names: tuple[str, ...] = field(default=STATE_NAMES)
    input_names: tuple[str, ...] = field(default=INPUT_NAMES)
    output_names: tuple[str, ...] = field(default=OUTPUT_NAMES)

    def nonlinear_rhs(self, t, x, u=None) -> np.ndarray:
        """ẋ with the nonlinear pitch spring k_α F(α) (cubic, freeplay, preload).

        ``x`` is (6,) or (6, n) (columns of states, as ``solve_ivp(vectorized=True)``
        passes them); ``u`` is None (no actuator) or (ΔC_L, ΔC_M). ``t`` is unused
        (the system is autonomous) and present for ``solve_ivp``.
        """
        x = np.asarray(x, dtype=float)
        xdot = self.A @ x
        alpha = x[1]
        correction = self.params.pitch_restoring_function(alpha) - alpha
        xdot = xdot + np.multiply.outer(self.pitch_spring_column, correction)
        if u is not None:
            xdot = xdot + (self.B @ np.asarray(u, dtype=float)).reshape((6,) + (1,) * (x.ndim - 1))
        return xdot


def jones_state_space(
    params: SectionParameters, U: float, *, b: float = 1.0, omega_alpha: float = 1.0
) -> JonesStateSpace:
    """The typical section with Jones's two-lag aerodynamics as (A, B, C, D).

    Parameters
    ----------
    params : SectionParameters
        The section. The linear pitch spring k_α α enters ``A`` (design model);
        β_α, freeplay and α0 enter only :meth:`JonesStateSpace.nonlinear_rhs`.
    U : float
        Airspeed (m/s) > 0; U/(b ω_α) is the reduced speed.
    b : float
        Semichord (m), default 1.
    omega_alpha : float
        Uncoupled pitch frequency (rad/s), default 1.

    Notes
    -----
    The air density does not appear: with μ fixed, m = μ π ρ b² scales with ρ
    like every aerodynamic load, and the coefficient inputs and outputs are
    loads over ρ U², so A, B, C and D do not depend on it.

    Loads (Theodorsen's lift and moment, NACA Report 496, as in
    :func:`~flutter_env.theory.theodorsen.theodorsen_loads`, with C(k) replaced by
    the lag states; L up, M_ea nose up)::

        L    = π ρ b² (ḧ + U α̇ − b a α̈) + L_c + ρ U² b ΔC_L
        M_ea = π ρ b² (b a ḧ − U b(½ − a) α̇ − b²(⅛ + a²) α̈) + b(a + ½) L_c + 2 ρ U² b² ΔC_M
        L_c  = 2π ρ U b [(1 − A₁ − A₂)(ḣ + U α + b(½ − a) α̇) + U (A₁ x₁ + A₂ x₂)]

    Returns
    -------
    JonesStateSpace
    """
    if not isinstance(params, SectionParameters):
        raise TypeError(f"params must be a SectionParameters, got {type(params).__name__}")
    U = real_number("U", U, positive=True)
    b = real_number("b", b, positive=True)
    omega_alpha = real_number("omega_alpha", omega_alpha, positive=True)
    rho = 1.0  # cancels (see Notes)
    a = params.a

    structural_mass = params.mass_matrix(b, rho)
    structural_damping = params.damping_matrix(b, rho, omega_alpha)
    structural_stiffness = params.stiffness_matrix(b, rho, omega_alpha)
    apparent = np.pi * rho * b**2
    apparent_mass = apparent * np.array([[1.0, -b * a], [-b * a, b**2 * (0.125 + a**2)]])
    apparent_damping = apparent * np.array([[0.0, U], [0.0, U * b * (0.5 - a)]])

    lift_arm = np.array([-1.0, b * (a + 0.5)])  # generalised forces (−L, M_ea) per unit L_c
    downwash_rate = np.array([1.0, b * (0.5 - a)])  # U Q = downwash_rate·q̇ + U α
    downwash_angle = np.array([0.0, U])
    amplitudes = np.array([amp for amp, _ in JONES_WAGNER])
    rates = np.array([rate for _, rate in JONES_WAGNER])
    direct = 1.0 - amplitudes.sum()
    circulation = 2.0 * np.pi * rho * U * b

    total_mass_inverse = np.linalg.inv(structural_mass + apparent_mass)
    damping = structural_damping + apparent_damping - circulation * direct * np.outer(lift_arm, downwash_rate)
    stiffness = structural_stiffness - circulation * direct * np.outer(lift_arm, downwash_angle)
    lag_force = circulation * U * np.outer(lift_arm, amplitudes)
    actuator_force = np.diag([-rho * U**2 * b, 2.0 * rho * U**2 * b**2])

    A = np.zeros((6, 6))
    A[0:2, 2:4] = np.eye(2)
    A[2:4, 0:2] = -total_mass_inverse @ stiffness
    A[2:4, 2:4] = -total_mass_inverse @ damping
    A[2:4, 4:6] = total_mass_inverse @ lag_force
    A[4:6, 0:2] = np.outer(rates / b, downwash_angle)
    A[4:6, 2:4] = np.outer(rates / b, downwash_rate)
    A[4:6, 4:6] = -np.diag(rates * U / b)
    B = np.zeros((6, 2))
    B[2:4, :] = total_mass_inverse @ actuator_force

    # Outputs: accelerations are rows 2:4 of (A, B); loads are linear in (x, q̈, u).
    lift_state = np.zeros(6)  # L_c as a function of the state
    lift_state[0:2] = circulation * direct * downwash_angle
    lift_state[2:4] = circulation * direct * downwash_rate
    lift_state[4:6] = circulation * U * amplitudes
    lift_acc = apparent * np.array([1.0, -b * a])
    lift_vel = apparent * np.array([0.0, U])
    moment_acc = apparent * np.array([b * a, -(b**2) * (0.125 + a**2)])
    moment_vel = apparent * np.array([0.0, -U * b * (0.5 - a)])
    lift_row = lift_acc @ A[2:4] + np.concatenate([np.zeros(2), lift_vel, np.zeros(2)]) + lift_state
    moment_row = moment_acc @ A[2:4] + np.concatenate([np.zeros(2), moment_vel, np.zeros(2)])
    moment_row = moment_row + b * (a + 0.5) * lift_state
    lift_input = lift_acc @ B[2:4] + np.array([rho * U**2 * b, 0.0])
    moment_input = moment_acc @ B[2:4] + np.array([0.0, 2.0 * rho * U**2 * b**2])

    C = np.zeros((6, 6))
    C[0:4, 0:4] = np.eye(4)
    C[4] = lift_row / (rho * U**2 * b)
    C[5] = moment_row / (2.0 * rho * U**2 * b**2)
    D = np.zeros((6, 2))
    D[4] = lift_input / (rho * U**2 * b)
    D[5] = moment_input / (2.0 * rho * U**2 * b**2)

    spring = np.zeros(6)
    spring[2:4] = -total_mass_inverse @ np.array([0.0, structural_stiffness[1, 1]])

    for matrix in (A, B, C, D, spring):
        matrix.setflags(write=False)
    return JonesStateSpace(
        A=A, B=B, C=C, D=D, params=params, U=U, b=b, omega_alpha=omega_alpha, pitch_spring_column=spring
    )


def jones_eigenvalues(params: SectionParameters, speed: float, pitch_stiffness: float = 1.0) -> np.ndarray:
    """Eigenvalues (in units of ω_α) of the nondimensional Jones system at U/(b ω_α) = ``speed``,
    with the pitch spring scaled by ``pitch_stiffness`` (k_α → N k_α: the describing-function
    stiffness of harmonic balance)."""
    system = jones_state_space(params, speed)
    A = np.array(system.A)
    if pitch_stiffness != 1.0:
        A[:, 1] += (pitch_stiffness - 1.0) * system.pitch_spring_column
    return np.linalg.eigvals(A)
