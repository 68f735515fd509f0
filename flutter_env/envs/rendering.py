"""Frames of the flutter-control environments: the airfoil with its deformed
segment (displacement magnified), the control force, Cp along the contour, and
the φ(t) and L(t) traces so far. Matplotlib is imported only here, and only
when a frame is drawn (the ``plot`` extra)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..aero.panel import outward_node_normals

__all__ = ["Frame", "FrameRenderer", "import_matplotlib", "pressure_coefficient"]

INSTALL_HINT = 'rendering needs matplotlib: pip install "flutter-env[plot]"'

# Cp offset along the outward normal, in chord lengths per unit Cp
CP_OFFSET_PER_UNIT = 0.06
# length of a full-scale (|F| = F_max) force arrow, in chord lengths
FORCE_ARROW_LENGTH = 0.25


def import_matplotlib():
    """matplotlib, or a DependencyNotInstalled error that says how to get it."""
    try:
        import matplotlib
    except ImportError as exc:  # pragma: no cover - depends on the installation
        from gymnasium.error import DependencyNotInstalled

        raise DependencyNotInstalled(INSTALL_HINT) from exc
    return matplotlib


def pressure_coefficient(gamma, dphi_dt_nodes, U_inf: float) -> np.ndarray:
    """Cp = 1 - (|γ|/U∞)² - 2 (dφ/dt)/U∞² at the nodes: the unsteady Bernoulli
    pressure coefficient with the surface speed |γ| and the nodal backward
    difference dφ/dt (whatever pressure reading drives the moving points)."""
    cp = 1.0 - (np.abs(gamma) / U_inf) ** 2
    if dphi_dt_nodes is not None:
        cp = cp - 2.0 * dphi_dt_nodes / U_inf**2
    return cp


@dataclass
class Frame:
    """What one picture shows (model units)."""

    base_nodes: np.ndarray  # undeformed contour
    nodes: np.ndarray  # contour with the segment magnified
    moving: np.ndarray  # node index of each moving point
    cp: np.ndarray  # (n+1,) at the (true) deformed nodes
    force: np.ndarray  # (k,) complex, the step's mean applied force
    force_scale: float  # |F| drawn at FORCE_ARROW_LENGTH chords
    magnification: float
    time: float
    U_inf: float
    control: str
    t_history: np.ndarray
    phi_history: np.ndarray  # (T, k)
    phi_eq: np.ndarray  # (k,)
    lift_history: np.ndarray  # (T,)
    steady_lift: float


class FrameRenderer:
    """Draws :class:`Frame` s on one matplotlib figure of a fixed pixel size.

    ``human=True`` opens a pyplot window (needs a display) and shows each frame;
    otherwise an off-screen Agg canvas returns (height, width, 3) uint8 arrays.
    """

    def __init__(self, width: int, height: int, human: bool = False, fps: float = 10.0):
        mpl = import_matplotlib()
        self.width, self.height, self.human, self.fps = int(width), int(height), bool(human), float(fps)
        dpi = 100
        size = (self.width / dpi, self.height / dpi)
        if human:
            import matplotlib.pyplot as plt

            backend = mpl.get_backend().lower()
            if backend in ("agg", "pdf", "ps", "svg", "cairo", "template"):
                from gymnasium import logger

                logger.warn(
                    f"render_mode='human' needs an interactive matplotlib backend and a display; the current"
                    f" backend is {backend!r}, so frames are drawn but not shown"
                )
            plt.ion()
            self._plt = plt
            self.fig = plt.figure(figsize=size, dpi=dpi)
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self._plt = None
            self.fig = Figure(figsize=size, dpi=dpi)
            FigureCanvasAgg(self.fig)

    def draw(self, frame: Frame) -> None:
        from matplotlib.collections import LineCollection

        fig = self.fig
        fig.clf()
        gs = fig.add_gridspec(
            2, 2, width_ratios=(1.6, 1.0), left=0.05, right=0.98, bottom=0.1, top=0.92, wspace=0.22, hspace=0.25
        )
        ax = fig.add_subplot(gs[:, 0])
        ax_phi = fig.add_subplot(gs[0, 1])
        ax_lift = fig.add_subplot(gs[1, 1], sharex=ax_phi)

        z0, z = frame.base_nodes, frame.nodes
        chord = float(np.ptp(z0.real))
        ax.fill(z.real, z.imag, color="0.85", zorder=1)
        ax.plot(z.real, z.imag, color="k", lw=1.4, zorder=3)
        seg = np.unique(np.clip(np.concatenate([frame.moving - 1, frame.moving, frame.moving + 1]), 0, z.size - 1))
        for d in frame.moving:
            ax.plot(z0[d - 1 : d + 2].real, z0[d - 1 : d + 2].imag, color="0.4", lw=1.0, ls="--", zorder=2)
        ax.plot(z[seg].real, z[seg].imag, "o", color="k", ms=3, zorder=4)

        # Cp along the contour: offset along the outward normal, suction (Cp < 0) outside
        n_out = outward_node_normals(z0)
        zc = z0 - CP_OFFSET_PER_UNIT * chord * frame.cp * n_out
        pts = np.stack([zc.real, zc.imag], axis=1)
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="coolwarm", zorder=2, lw=1.5)
        lc.set_array(0.5 * (frame.cp[:-1] + frame.cp[1:]))
        ax.add_collection(lc)
        cb = fig.colorbar(lc, ax=ax, orientation="horizontal", fraction=0.05, pad=0.08)
        cb.set_label(f"Cp, drawn {CP_OFFSET_PER_UNIT:g} chord per unit along the normal (suction outside)", fontsize=7)
        cb.ax.tick_params(labelsize=7)

        # the applied force
        for p, d in enumerate(frame.moving):
            f = frame.force[p]
            if frame.force_scale > 0 and abs(f) > 0:
                tip = z[d]
                tail = tip - FORCE_ARROW_LENGTH * chord * f / frame.force_scale
                ax.annotate(
                    "",
                    xy=(tip.real, tip.imag),
                    xytext=(tail.real, tail.imag),
                    arrowprops=dict(arrowstyle="->", color="tab:red", lw=2.0),
                    zorder=5,
                )
        ax.set_aspect("equal")
        allz = np.concatenate([z, zc])
        pad = 0.05 * chord
        ax.set_xlim(allz.real.min() - pad, allz.real.max() + pad)
        ax.set_ylim(allz.imag.min() - pad, allz.imag.max() + pad)
        ax.set_title(
            f"t = {frame.time:.2f}   U∞ = {frame.U_inf:.3g}   segment displacement ×{frame.magnification:g}"
            f"   ({frame.control} control, red: force)",
            fontsize=8,
        )
        ax.tick_params(labelsize=7)

        th = frame.t_history
        if th.size:
            for p in range(frame.phi_history.shape[1]):
                ax_phi.plot(th, frame.phi_history[:, p], lw=1.0, label=f"point {p}")
                ax_phi.axhline(frame.phi_eq[p], color="0.5", lw=0.8, ls="--")
            ax_lift.plot(th, frame.lift_history, lw=1.0, color="tab:green")
        ax_lift.axhline(frame.steady_lift, color="tab:red", lw=0.8, ls="--", label="L0")
        ax_phi.set_ylabel("φ(ξ, t)", fontsize=8)
        ax_lift.set_ylabel("L (step mean)", fontsize=8)
        ax_lift.set_xlabel("t", fontsize=8)
        ax_lift.legend(fontsize=7, loc="upper right")
        for a in (ax_phi, ax_lift):
            a.tick_params(labelsize=7)
            a.yaxis.get_major_formatter().set_useOffset(False)

    def rgb(self, frame: Frame) -> np.ndarray:
        self.draw(frame)
        canvas = self.fig.canvas
        canvas.draw()
        buf = np.asarray(canvas.buffer_rgba())
        return buf[..., :3].copy()

    def show(self, frame: Frame) -> None:
        self.draw(frame)
        self.fig.canvas.draw_idle()
        self._plt.pause(1.0 / max(self.fps, 1e-3))

    def close(self) -> None:
        if self._plt is not None:
            self._plt.close(self.fig)
        self.fig = None
