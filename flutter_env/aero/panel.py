"""The steady linear-vortex panel solution (paper §3, eqs. 7–8 and 16) and
the complex potential w± on the two simply-connected domains D± (§4).

The solver is built from small named steps: :func:`influence_matrix` (the
tangency conditions at the collocation points plus the Kutta condition),
:func:`right_hand_side`, a dense LU solve, and :class:`PanelSolution`, which
turns the nodal strengths into circulation, surface speed, pressure, forces,
velocities and potentials.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg

from .._checks import real_number
from ..geometry import validate_nodes
from .contour import FlowError, points_inside
from .kernels import (
    GAUGES,
    TWO_PI,
    nodal_from_panel,
    normal_influence,
    paper_constant,
    potential_coefficients,
    velocity_coefficients,
)
from .streamlines import streamline

__all__ = [
    "PanelSolution",
    "solve",
    "influence_matrix",
    "right_hand_side",
    "inward_normals",
    "outward_node_normals",
    "node_potential_matrix",
    "paper_constant_weights",
    "points_inside",
]


def _check_scalar(name: str, value, *, positive: bool = False, nonnegative: bool = False) -> float:
    return real_number(name, value, positive=positive, nonnegative=nonnegative, error=FlowError)


def collocation_points(nodes: np.ndarray) -> np.ndarray:
    """Panel mid-points z'_l = (z_l + z_{l+1}) / 2."""
    return 0.5 * (nodes[:-1] + nodes[1:])


def panel_directions(nodes: np.ndarray) -> np.ndarray:
    d = np.diff(nodes)
    return d / np.abs(d)


def inward_normals(nodes: np.ndarray) -> np.ndarray:
    """Unit inward normal of every panel: -i·e_k (the interior is to the right)."""
    return -1j * panel_directions(nodes)


def outward_node_normals(nodes: np.ndarray) -> np.ndarray:
    """Unit outward normal at every node: the bisector of the adjacent panels' normals.

    At the trailing edge (nodes 0 and n) the two panels are the first and the
    last; the bisector there points downstream, out of the wedge.
    """
    nout = 1j * panel_directions(nodes)  # outward panel normals
    prev = np.concatenate([[nout[-1]], nout])  # panel before node j (TE: the last panel)
    nxt = np.concatenate([nout, [nout[0]]])  # panel after node j (TE: the first panel)
    s = prev + nxt
    mag = np.abs(s)
    # a cusp (normals opposite): use the direction along the bisector of the tangents
    cusp = mag < 1e-12
    if cusp.any():
        t = np.concatenate([[panel_directions(nodes)[-1]], panel_directions(nodes)])
        s = np.where(cusp, t, s)
        mag = np.abs(s)
    return s / mag


def influence_matrix(nodes: np.ndarray) -> np.ndarray:
    """The (n+1)×(n+1) matrix of eq. (8) plus the Kutta row γ_1 + γ_{n+1} = 0.

    Row l < n: the normal velocity induced at collocation point l by unit γ_j,
    A[l, j] = Re(e_l N_j(z'_l)) / 2π, so that Σ_j A[l, j] γ_j = -Im(e_l U∞ e^{-iα}).
    """
    n = nodes.size - 1
    zc = collocation_points(nodes)
    e = panel_directions(nodes)
    A = np.empty((n + 1, n + 1))
    # the real-arithmetic form of Re(e_l N_j(z'_l)) / 2π (kernels.normal_influence)
    normal_influence(zc, nodes, e, out=A[:n])
    A[n] = 0.0
    A[n, 0] = A[n, n] = 1.0
    return A


def right_hand_side(nodes: np.ndarray, U_inf: float, alpha: float) -> np.ndarray:
    """-Im(e_l U∞ e^{-iα}) = -U∞ sin(θ_l - α) for each panel, then 0 (Kutta)."""
    e = panel_directions(nodes)
    rhs = np.empty(nodes.size)
    rhs[:-1] = -(e * (U_inf * np.exp(-1j * alpha))).imag
    rhs[-1] = 0.0
    return rhs


@dataclass(frozen=True, eq=False)
class PanelSolution:
    """A steady panel solution: nodal strengths and everything derived from them.

    Attributes
    ----------
    nodes : complex ndarray (n+1,)
    gamma : ndarray (n+1,)
        Nodal vortex-sheet strengths γ_1..γ_{n+1} (clockwise positive). On the
        contour γ_j equals the fluid's tangential velocity along the direction
        of travel (clockwise), the inner tangential velocity being zero.
    U_inf, alpha, rho : float
        Free stream speed, angle of attack (rad), density.
    """

    nodes: np.ndarray
    gamma: np.ndarray
    U_inf: float
    alpha: float
    rho: float = 1.0

    # -- scalars -------------------------------------------------------------

    @cached_property
    def circulation(self) -> float:
        """Γ = Σ_k (γ_k + γ_{k+1}) Δs_k / 2 (eq. 16); positive for lift."""
        L = np.abs(np.diff(self.nodes))
        return float(np.sum(0.5 * (self.gamma[:-1] + self.gamma[1:]) * L))

    @property
    def chord(self) -> float:
        z = self.nodes
        return float(np.max(np.abs(z - z[0])))

    @property
    def surface_speed(self) -> np.ndarray:
        """|u| at the nodes: |γ_j| (the sheet strength is the jump in tangential velocity)."""
        return np.abs(self.gamma)

    @property
    def surface_velocity(self) -> np.ndarray:
        """Physical velocity u + iv at the nodes (fluid side): γ_j times the
        clockwise tangent (bisector of the adjacent panels' directions)."""
        t = -1j * outward_node_normals(self.nodes)  # clockwise tangent
        return self.gamma * t

    @property
    def cp(self) -> np.ndarray:
        """Pressure coefficient at the nodes, 1 - (γ / U∞)²."""
        if self.U_inf == 0:
            raise FlowError("cp is undefined for U_inf = 0")
        return 1.0 - (self.gamma / self.U_inf) ** 2

    def _panel_force(self) -> complex:
        """Force (Fx + iFy) per unit span from the steady Bernoulli pressure.

        p - p∞ = ρ (U∞² - |u|²) / 2 with |u| linear along each panel, so the
        panel mean of |u|² is (γ_k² + γ_k γ_{k+1} + γ_{k+1}²) / 3 exactly. The
        force is -∮ p n_out ds and n_out ds = i dz on a clockwise contour.
        """
        g0, g1 = self.gamma[:-1], self.gamma[1:]
        mean_u2 = (g0 * g0 + g0 * g1 + g1 * g1) / 3.0
        p = 0.5 * self.rho * (self.U_inf**2 - mean_u2)
        dz = np.diff(self.nodes)
        return complex(-np.sum(p * 1j * dz))

    @property
    def force(self) -> complex:
        """Pressure-integrated force Fx + iFy per unit span (steady Bernoulli)."""
        return self._panel_force()

    @property
    def lift_pressure(self) -> float:
        """Lift (perpendicular to the free stream) from the integrated pressure."""
        F = self._panel_force()
        return float((F * np.exp(-1j * self.alpha)).imag)

    @property
    def drag_pressure(self) -> float:
        """Pressure drag (along the free stream); 0 in exact potential flow."""
        F = self._panel_force()
        return float((F * np.exp(-1j * self.alpha)).real)

    @property
    def lift_kutta_joukowski(self) -> float:
        """L = ρ U∞ Γ."""
        return self.rho * self.U_inf * self.circulation

    @property
    def cl(self) -> float:
        """Kutta–Joukowski lift coefficient 2Γ / (U∞ c) (c: TE-to-LE distance)."""
        return 2.0 * self.circulation / (self.U_inf * self.chord)

    @property
    def cl_pressure(self) -> float:
        return self.lift_pressure / (0.5 * self.rho * self.U_inf**2 * self.chord)

    # -- fields --------------------------------------------------------------

    def _free_stream(self) -> complex:
        return self.U_inf * np.exp(-1j * self.alpha)

    def velocity(self, z) -> np.ndarray:
        """Physical velocity u + iv at field points z (any shape), eq. (7).

        Points on a panel get the fluid-side limit; points at a node get the
        nodal surface velocity. Points inside the airfoil get the (zero-ish)
        inner velocity of the sheet model; they are not rejected here.
        """
        z = np.asarray(z, dtype=complex)
        flat = z.ravel()
        if not np.all(np.isfinite(flat)):
            i = int(np.argmax(~np.isfinite(flat)))
            raise FlowError(f"velocity: point {i} = {flat[i]!r} is not finite")
        ca, cb = velocity_coefficients(flat, self.nodes)
        g = self.gamma
        with np.errstate(invalid="ignore"):
            V = self._free_stream() + (1j / TWO_PI) * (ca @ g[:-1] + cb @ g[1:])
        out = np.conj(V)
        # nodes: exact surface velocity
        dist = np.abs(flat[:, None] - self.nodes[None, :-1])
        j = np.argmin(dist, axis=1)
        at = dist[np.arange(flat.size), j] <= 1e-11 * self.chord
        if at.any():
            out[at] = self.surface_velocity[j[at]]
        return out.reshape(z.shape)

    def complex_potential(
        self, z, branch: str = "lower", *, check_inside: bool = True, gauge: str = "paper"
    ) -> np.ndarray:
        """w±(z) = U∞ e^{-iα} z - (1/2πi) ∮ γ ln±(z - z(s)) ds (eqs. 12–13).

        ``branch="upper"`` is w+ (ln+ cut along -π/2), valid in D+;
        ``"lower"`` is w- (ln- cut along +π/2), valid in D-. On the contour,
        nodes included, the value is the limit from the fluid side.

        ``gauge="paper"`` (default) is eqs. (12)–(13) exactly as printed, with
        their integration constant; ``gauge="infinity"`` drops that constant
        (:func:`~flutter_env.aero.kernels.paper_constant`), so that
        w - U∞ e^{-iα} z - (Γ/2πi) ln z → 0 far away. The two differ by one
        constant over the whole field.
        """
        if branch not in ("upper", "lower"):
            raise FlowError(f'branch must be "upper" or "lower", got {branch!r}')
        if gauge not in GAUGES:
            raise FlowError(f"gauge must be one of {GAUGES}, got {gauge!r}")
        z = np.asarray(z, dtype=complex)
        flat = z.ravel()
        if not np.all(np.isfinite(flat)):
            i = int(np.argmax(~np.isfinite(flat)))
            raise FlowError(f"potential: point {i} = {flat[i]!r} is not finite")
        if check_inside:
            inside = points_inside(flat, self.nodes)
            if inside.any():
                i = int(np.argmax(inside))
                raise FlowError(f"potential: point {i} = {flat[i]!r} lies inside the airfoil, where w± is not defined")
        approach = self._approach_directions(flat)
        pa, pb = potential_coefficients(flat, self.nodes, branch, approach)
        g = self.gamma
        w = self._free_stream() * flat + (1j / TWO_PI) * (pa @ g[:-1] + pb @ g[1:])
        if gauge == "infinity":
            w = w - paper_constant(self.nodes, g)
        return w.reshape(z.shape)

    def potential(self, z, branch: str = "lower", *, check_inside: bool = True, gauge: str = "paper") -> np.ndarray:
        """φ = Re w±(z), the velocity potential on branch ``branch`` (see :meth:`complex_potential`)."""
        return self.complex_potential(z, branch, check_inside=check_inside, gauge=gauge).real

    def stream_function(self, z, branch: str = "lower") -> np.ndarray:
        """ψ = Im w±(z) (single-valued: the same on both branches)."""
        return self.complex_potential(z, branch).imag

    def node_potential(self) -> np.ndarray:
        """φ at every node, lower-surface nodes (0 .. LE-1) on w-, the rest on w+."""
        return node_potential(self.nodes, self.gamma, self.U_inf, self.alpha)

    def _approach_directions(self, flat: np.ndarray) -> np.ndarray:
        """Outward node normal for points that sit on a node (else 1)."""
        nrm = outward_node_normals(self.nodes)
        dist = np.abs(flat[:, None] - self.nodes[None, :])
        j = np.argmin(dist, axis=1)
        at = dist[np.arange(flat.size), j] <= 1e-11 * self.chord
        out = np.ones(flat.size, dtype=complex)
        out[at] = nrm[j[at]]
        return out

    def streamline(self, start, step: float = 0.01, n_steps: int = 1000, **kw):
        """RK2 streamline from ``start`` (eq. 9); see :func:`flutter_env.aero.streamline`."""
        return streamline(self, start, step=step, n_steps=n_steps, **kw)


def leading_edge_index(nodes: np.ndarray) -> int:
    return int(np.argmax(np.abs(nodes - nodes[0])))


def node_branch_mask(nodes: np.ndarray) -> np.ndarray:
    """True for nodes evaluated on the lower branch w- (TE node 0 up to the LE, exclusive)."""
    n1 = nodes.size
    mask = np.zeros(n1, dtype=bool)
    mask[: leading_edge_index(nodes)] = True
    return mask


def node_potential(nodes, gamma, U_inf, alpha=0.0) -> np.ndarray:
    """φ at every node of a contour with strengths γ (fluid-side limits).

    Lower-surface nodes (index 0 up to the leading edge) use w-, the others
    w+, so φ is continuous along the contour from the lower TE round the LE
    to the upper TE and jumps by Γ between nodes 0 and n.
    """
    nodes = np.asarray(nodes, dtype=complex)
    gamma = np.asarray(gamma, dtype=float)
    lower = node_branch_mask(nodes)
    approach = outward_node_normals(nodes)
    phi = np.empty(nodes.size)
    fs = U_inf * np.exp(-1j * alpha)
    for br, sel in (("lower", lower), ("upper", ~lower)):
        if not sel.any():
            continue
        pa, pb = potential_coefficients(nodes[sel], nodes, br, approach[sel])
        w = fs * nodes[sel] + (1j / TWO_PI) * (pa @ gamma[:-1] + pb @ gamma[1:])
        phi[sel] = w.real
    return phi


def node_potential_matrix(nodes, lower=None) -> np.ndarray:
    """Q (n+1, n+1): the vortex sheet's potential at every node per unit nodal strength,
    φ_sheet = Q γ (fluid-side limits, lower branch for ``lower`` nodes, by default those of
    :func:`node_branch_mask`; the potential without the free stream)."""
    nodes = np.asarray(nodes, dtype=complex)
    lower = node_branch_mask(nodes) if lower is None else np.asarray(lower, dtype=bool)
    approach = outward_node_normals(nodes)
    Q = np.empty((nodes.size, nodes.size))
    for br, sel in (("lower", lower), ("upper", ~lower)):
        if not sel.any():
            continue
        pa, pb = potential_coefficients(nodes[sel], nodes, br, approach[sel])
        Q[sel] = nodal_from_panel(pa, pb).imag / -TWO_PI
    return np.ascontiguousarray(Q)


def paper_constant_weights(nodes) -> np.ndarray:
    """w (n+1,): Re of :func:`~flutter_env.aero.kernels.paper_constant` as a linear form
    in γ, Re C(γ) = w·γ."""
    nodes = np.asarray(nodes, dtype=complex)
    a = nodes[:-1]
    d = np.diff(nodes)
    L = np.abs(d)
    zk = a * np.conj(d / L)
    c = np.zeros(nodes.size, dtype=complex)
    c[:-1] += 0.75 * L + zk
    c[1:] += 0.25 * L - zk
    return ((1j / TWO_PI) * c).real


def solve(nodes, U_inf: float = 1.0, alpha: float = 0.0, rho: float = 1.0) -> PanelSolution:
    """Solve the linear-vortex panel system for a contour.

    Parameters
    ----------
    nodes : complex array (n+1,) or :class:`~flutter_env.geometry.Airfoil`
        Clockwise from the trailing edge, lower surface first, closed.
    U_inf : float
        Free-stream speed U∞ (≥ 0).
    alpha : float
        Angle of attack in radians (the free stream is U∞ e^{iα}).
    rho : float
        Density, used for forces.

    Returns
    -------
    PanelSolution
    """
    if hasattr(nodes, "nodes"):
        nodes = nodes.nodes
    z = validate_nodes(nodes)
    U = _check_scalar("U_inf", U_inf, nonnegative=True)
    a = _check_scalar("alpha", alpha)
    r = _check_scalar("rho", rho, positive=True)
    if abs(a) > np.pi:
        raise FlowError(f"alpha is in radians and must lie in [-π, π], got {alpha!r}")
    A = influence_matrix(z)
    rhs = right_hand_side(z, U, a)
    gamma = scipy.linalg.solve(A, rhs, check_finite=False)
    if not np.all(np.isfinite(gamma)):
        raise FlowError("the panel system is singular for this contour (non-finite γ)")
    return PanelSolution(nodes=z, gamma=gamma, U_inf=U, alpha=a, rho=r)
