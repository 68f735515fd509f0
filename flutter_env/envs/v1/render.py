"""The v1 envs' frames (``render_mode="rgb_array"``)."""

from __future__ import annotations

import math

import numpy as np

from ...models import FlutterModel
from ..rendering import import_matplotlib

__all__ = ["render_frame"]


def render_frame(
    env,
    run,
    e: int,
    magnification: float = 10.0,
    y_centre: float | None = None,
    reference_lift: float | None = None,
    airspeed: float | None = None,
    gust_velocity: float | None = None,
    action: float | None = None,
) -> np.ndarray:
    """An RGB frame: the section pitched and plunged in the inertial frame (the
    segment's displacement magnified), its wake slots coloured by their
    circulation, and the pitch and lift histories. The v2 envs add the frame's
    centre (the equilibrium at their speed), the reference lift, the airspeed U/U_F,
    the gust's velocity w_g/U∞ at the mid-chord (an arrow ahead of the leading edge)
    and the applied action."""
    import_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    model = env._batch.model(e) if env._batch is not None else FlutterModel(env.config)
    ref = env.own
    xi = ref.xi_star + magnification * (run.xi[e] - ref.xi_star)
    z = model.nodes_for(xi)
    h, alpha = run.q[e]
    z_ea = model.z_ea
    rot = np.exp(-1j * alpha)
    Z = z_ea + (z - z_ea) * rot - 1j * h  # body -> inertial (h down)
    base = z_ea + (model.base_nodes - z_ea) * rot - 1j * h
    fig = Figure(figsize=(8, 4.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.06, 0.42, 0.9, 0.5])
    ax.plot(base.real, base.imag, color="0.75", lw=1)
    ax.plot(Z.real, Z.imag, color="k", lw=1.2)
    pts = Z[list(model.moving)]
    ax.plot(pts.real, pts.imag, "o", color="tab:red", ms=4)
    G = run.G[e]
    dx = env.config.U_inf * env.config.dt
    # the body-frame wake: slots along the chord line behind the trailing edge, moving with the section
    zw = model.base_nodes[0] + dx * (np.arange(G.size) + 0.5)
    Zw = z_ea + (zw - z_ea) * rot - 1j * h
    gmax = max(np.abs(G).max(), 1e-12)
    ax.scatter(Zw.real, Zw.imag, c=G / gmax, cmap="coolwarm", vmin=-1, vmax=1, s=8)
    ax.set_aspect("equal")
    ax.set_xlim(-0.3, 2.4 + G.size * dx * 0.25)
    # the elastic axis's mean height on the nominal cycle (h is down), or the caller's centre
    yc = -float(env.ref.mean_q[0]) if y_centre is None else float(y_centre)
    ax.set_ylim(yc - 0.8, yc + 0.8)
    title = (
        f"{env.control}  t = {env._t:.0f}  α = {math.degrees(alpha):.2f}°  h = {h:.3f} b (down)"
        f"  (segment ×{magnification:g})"
    )
    if airspeed is not None:
        title = f"U/U_F = {airspeed:.3f}  " + title
    if action is not None:
        title += f"  a = {action:+.2f}"
    if gust_velocity is not None:
        # the gust: an arrow ahead of the leading edge, 20 b per unit w_g/U∞ (up is up)
        x0 = -0.15
        ax.annotate(
            "", xy=(x0, yc + 20.0 * gust_velocity), xytext=(x0, yc),
            arrowprops={"arrowstyle": "->", "color": "tab:purple", "lw": 1.5},
        )  # fmt: skip
        title += f"  w_g/U∞ = {gust_velocity:+.4f}"
    ax.set_title(title, fontsize=9)
    ax2 = fig.add_axes([0.06, 0.08, 0.42, 0.26])
    ax3 = fig.add_axes([0.56, 0.08, 0.42, 0.26])
    t = np.asarray(env._hist["t"])
    ax2.plot(t, np.degrees(env._hist["alpha"]), color="tab:blue", lw=1)
    ax2.set_ylabel("α (deg)", fontsize=8)
    ax3.plot(t, env._hist["lift"], color="tab:green", lw=1)
    ax3.axhline(ref.lift_eq if reference_lift is None else reference_lift, color="0.5", lw=0.8, ls="--")
    ax3.set_ylabel("C_L (step mean)", fontsize=8)
    for a in (ax2, ax3):
        a.tick_params(labelsize=7)
        a.set_xlabel("t", fontsize=8)
    canvas = fig.canvas
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
