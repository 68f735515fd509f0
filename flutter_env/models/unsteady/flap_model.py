"""The typical section with a hinged trailing-edge flap on the unsteady panel flow.

The flap (:class:`~flutter_env.structure.flap.FlapHinge`) turns the airfoil's nodes aft
of the hinge rigidly about it; its rotation and rate enter the flow as a deforming
wall (:meth:`~flutter_env.aero.unsteady.UnsteadyFlow.step` with ``nodes`` and
``node_velocity``), its hinge moment is the pressures' moment on those panels. The three
degrees of freedom (h, α, β) of :class:`~flutter_env.structure.flap.FlapSection` are
advanced by the velocity Verlet of :class:`~flutter_env.models.unsteady.section_model.SectionModel`
(its docstring: the flow stepped with the velocity extrapolated to t_{n+1}).

The flat body-frame wake is a straight line from the trailing edge where the flap has
moved it (:meth:`~flutter_env.aero.unsteady.UnsteadyFlow._ends`); against the inertial
wake, shed at the moving edge, the flap's loads per unit angle agree within 0.3 % up to
10° and 3.3 % at 20° (docs/flap_design/fidelity.md).
Units as :class:`SectionModel`: the airfoil's (chord 2b), U∞ and ρ as given, the structure's
frequencies from U* = U∞/(b ω_α).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..._checks import MAX_STEPS_PER_CALL, integer, real_number
from ..._repr import short_repr
from ...aero.inflow import Gust
from ...aero.unsteady import Kinematics, UnsteadyFlow
from ...geometry import Airfoil
from ...structure.flap import FlapBody, FlapHinge, FlapSection
from ..config import FIDELITIES
from .section_model import FlowSteppedBody, set_up_section_flow

__all__ = ["FIDELITIES", "FlapSectionModel", "FlapTrajectory"]


@dataclass
@short_repr
class FlapTrajectory:
    """A recorded run: t, h (down), α, β (rad), their rates, lift, moment and hinge moment."""

    t: np.ndarray
    q: np.ndarray  # (n, 3): h, alpha, beta
    qd: np.ndarray  # (n, 3)
    lift: np.ndarray
    moment: np.ndarray
    hinge_moment: np.ndarray


class FlapSectionModel(FlowSteppedBody):
    """A typical section with a flap on the unsteady panel flow.

    Parameters
    ----------
    system : FlapSection
    U_star : float
        Reduced speed U∞/(b ω_α), > 0.
    airfoil : Airfoil — default NACA 0002 at chord 2, 120 panels.
    U_inf, rho : float
    dt : float — default 0.05 b/U∞.
    flow_options : dict — further UnsteadyConfig fields.
    fidelity : {"exact", "transpiration"}
        "exact": the flap's nodes turn (the contour deforms, its matrix is rebuilt each step);
        "transpiration": the contour stays undeformed and the flap's angle turns the normals
        of its panels where the wall condition and the pressure use them (first order in β;
        :meth:`~flutter_env.aero.unsteady.UnsteadyFlow.step`'s ``panel_rotation``).
    gust : :class:`~flutter_env.aero.inflow.Gust` or None — the vertical gust the section
        flies through (its clock: the flow's t = nΔt from :meth:`reset`).
    """

    def __init__(
        self,
        system: FlapSection,
        U_star: float,
        airfoil: Airfoil | None = None,
        *,
        U_inf: float = 1.0,
        rho: float = 1.0,
        dt: float | None = None,
        flow_options: dict | None = None,
        fidelity: str = "exact",
        gust: Gust | None = None,
    ):
        if gust is not None and not isinstance(gust, Gust):
            raise TypeError(f"gust must be a flutter_env.aero.inflow.Gust or None, got {gust!r}")
        self.gust = gust
        if fidelity not in FIDELITIES:
            raise ValueError(f"fidelity must be one of {FIDELITIES}, got {fidelity!r}")
        self.fidelity = fidelity
        if not isinstance(system, FlapSection):
            raise TypeError(f"system must be a FlapSection, got {type(system).__name__}")
        self.system = system
        airfoil = airfoil if airfoil is not None else Airfoil.naca4("0002", n_panels=120, chord=2.0)
        set_up_section_flow(self, airfoil, U_star, U_inf, rho, dt, system.a, flow_options)
        self.body = FlapBody(system, self.b, self.rho, self.omega_alpha)
        self.hinge = FlapHinge(self.airfoil.nodes, self.b, system.flap.c)
        self.reset()

    def _forces(self, step, nodes) -> np.ndarray:
        return np.array([-step.lift, step.moment, self.hinge.hinge_moment(nodes, step.pressure)])

    def _advance_flow(self, flow, q, qd):
        nodes = self.hinge.nodes_for(q[2])  # where the pressures act (both fidelities)
        kin = Kinematics(alpha=q[1], h=q[0], alpha_dot=qd[1], h_dot=qd[0])
        if self.fidelity == "transpiration":
            wall = self.hinge.node_velocities(0.0, qd[2])
            return flow.step(kin, None, wall, panel_rotation=self.hinge.panel_rotation(q[2])), nodes
        return flow.step(kin, nodes, self.hinge.node_velocities(q[2], qd[2])), nodes

    def reset(self, q=(0.0, 0.0, 0.0), qd=(0.0, 0.0, 0.0), start: str = "steady") -> None:
        """Start at (h, α, β) with rates ``qd``, the flow steady about the initial pitch (or
        at rest). A start with β ≠ 0 starts the flow about the undeformed contour."""
        q = np.array(q, dtype=float)
        qd = np.array(qd, dtype=float)
        if q.shape != (3,) or qd.shape != (3,) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            raise ValueError(f"q and qd must be 3 finite numbers (h, alpha, beta), got {q!r}, {qd!r}")
        kin = Kinematics(alpha=q[1], h=q[0], alpha_dot=qd[1], h_dot=qd[0])
        self.flow = UnsteadyFlow(self.airfoil, self.flow_config, kin, start=start, gust=self.gust)
        self._start(q, qd)

    def simulate(self, T: float, record_every: int = 1) -> FlapTrajectory:
        """Run for the time ``T`` (> 0, at most 10⁶ steps), recording every ``record_every`` steps."""
        T = real_number("T", T, positive=True, high=MAX_STEPS_PER_CALL * self.dt, why="at most 1e6 steps dt")
        record_every = integer("record_every", record_every, low=1)
        n_steps = int(round(T / self.dt))
        rows = [(self.t, *self.q, *self.qd, self.last.lift, self.last.moment, self.F[2])]
        for i in range(n_steps):
            st = self.step()
            if (i + 1) % record_every == 0:
                rows.append((self.t, *self.q, *self.qd, st.lift, st.moment, self.F[2]))
        a = np.array(rows)
        return FlapTrajectory(t=a[:, 0], q=a[:, 1:4], qd=a[:, 4:7], lift=a[:, 7], moment=a[:, 8], hinge_moment=a[:, 9])
