"""Influence kernels of linear-strength vortex panels (paper §3–4).

Three levels, as in most panel codes: private kernels in panel coordinates,
a private transform of field points into every panel's frame, and public
vectorised functions that return influence coefficients of the nodal
strengths γ_1..γ_{n+1}.

Sign convention. γ > 0 is *clockwise* circulation (docs/design.md), so a sheet
element γ ds at z' contributes -(γ ds / 2πi) ln(z - z') to the complex
potential and the velocity of the whole contour is

    V(z) = u - iv = U∞ e^{-iα} - (1 / 2πi) ∮ γ(s) / (z - z(s)) ds      (eq. 5)

On a clockwise contour the fluid lies to the *left* of each panel, i.e. at
positive local y; every limit onto the contour is taken from that side.

Panel coordinates. Panel k runs from z_k to z_{k+1}, length L_k, unit
direction e_k; a field point has local coordinate ζ = (z - z_k) / e_k, so the
panel is the segment [0, L_k] of the real ζ axis.

Logarithms. numpy's complex ``log`` is slow (docs/design.md performance notes);
every log here is evaluated as 0.5·log(x² + y²) + i·arctan2(y, x).
"""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi

# A field point closer to a panel than this fraction of its length (and within
# its span) is taken to lie on it, at the fluid side.
ON_PANEL_TOL = 1e-11


def _local(z: np.ndarray, start: np.ndarray, direction: np.ndarray, length: np.ndarray):
    """Local coordinates (ξ, η) of points z (shape (M, 1)) in panels (shape (n,)).

    Points within ``ON_PANEL_TOL`` of a panel's segment get η = +0 (fluid side).
    """
    dz = z - start
    zl = dz * np.conj(direction)
    x, y = zl.real, zl.imag
    on = (np.abs(y) <= ON_PANEL_TOL * length) & (x >= -ON_PANEL_TOL * length) & (x <= length * (1.0 + ON_PANEL_TOL))
    y = np.where(on, 0.0, y) + 0.0  # +0.0 turns -0.0 into +0.0
    return x, y


def velocity_coefficients(z, nodes):
    """Coefficients (ca, cb) such that the induced conjugate velocity is

        V_ind(z) = (i / 2π) Σ_k (γ_k ca[:, k] + γ_{k+1} cb[:, k]).

    Derivation (panel frame, t = s / L):
    ∫_0^L γ(s) / (ζ - s) ds = (γ_k + Δγ ζ/L) λ - Δγ with λ = ln(ζ / (ζ - L)),
    so ca = ((1 - ζ/L) λ + 1) / e_k and cb = ((ζ/L) λ - 1) / e_k. On the
    panel itself λ takes its fluid-side value (imaginary part -π). The
    velocity is finite but not defined term by term at the nodes; callers
    evaluate nodes separately.
    """
    z = np.asarray(z, dtype=complex).reshape(-1, 1)
    a, b = nodes[:-1], nodes[1:]
    d = b - a
    L = np.abs(d)
    e = d / L
    x, y = _local(z, a, e, L)
    xm = x - L
    lam_re = 0.5 * np.log((x * x + y * y) / (xm * xm + y * y))
    lam_im = np.arctan2(y, x) - np.arctan2(y, xm)
    lam = lam_re + 1j * lam_im
    zeta_over_L = (x + 1j * y) / L
    inv_e = np.conj(e)
    ca = ((1.0 - zeta_over_L) * lam + 1.0) * inv_e
    cb = (zeta_over_L * lam - 1.0) * inv_e
    return ca, cb


#: Rows of :func:`normal_influence` evaluated at a time: blocks of this many
#: rows keep the dozen (rows × n) temporaries in cache (measured ~20 % faster
#: than one block at n = 240); the values do not depend on it.
_ROW_BLOCK = 128


def normal_influence(z, nodes, directions, out=None):
    """Normal-velocity influence of the nodal strengths, in real arithmetic.

    Returns the (M, n+1) real matrix B with

        B[l, j] = Re(t_l · N_j(z_l)) / 2π,   N = nodal_from_panel(*velocity_coefficients(z, nodes)),

    for unit complex ``directions`` t_l (shape (M,)): row l of the tangency
    system of eq. (8) when z_l is a collocation point and t_l its panel's
    direction. The same quantity as the complex route, to round-off, but about
    twice as fast (no complex temporaries, one arctan2): with r = t_l conj(e_k),
    W = r λ and Q = Re(W ζ) / L,

        Re(r ca) = Re(W) - Q + Re(r),   Re(r cb) = Q - Re(r),

    and Im λ = -arctan2(y L, x (x - L) + y²), the angle subtended by the panel,
    which takes the value -π on the panel itself (fluid side, y = +0).
    ``out``, if given, is an (M, n+1) float array to fill.
    """
    z = np.asarray(z, dtype=complex).ravel()
    t = np.asarray(directions, dtype=complex).ravel() / TWO_PI
    a = nodes[:-1]
    d = np.diff(nodes)
    L = np.abs(d)
    e = d / L
    M, n = z.size, L.size
    if out is None:
        out = np.empty((M, n + 1))
    for s in range(0, M, _ROW_BLOCK):
        sl = slice(s, s + _ROW_BLOCK)
        _normal_influence_block(z[sl], t[sl], a, L, e, out[sl])
    return out


def _normal_influence_block(z, t, a, L, e, B):
    ex, ey = e.real, e.imag
    dx = z.real[:, None] - a.real
    dy = z.imag[:, None] - a.imag
    x = dx * ex + dy * ey
    y = dy * ex - dx * ey
    del dx, dy
    y2 = y * y
    # points on a panel (within ON_PANEL_TOL of its segment): fluid side, y = +0
    tolL = ON_PANEL_TOL * L
    rows, cols = np.nonzero(y2 <= tolL * tolL)
    if rows.size:
        xs, Ls = x[rows, cols], L[cols]
        on = (xs >= -ON_PANEL_TOL * Ls) & (xs <= Ls * (1.0 + ON_PANEL_TOL))
        y[rows[on], cols[on]] = 0.0
        y2[rows[on], cols[on]] = 0.0
    r2a = x * x
    r2a += y2
    xm = x - L
    r2b = xm * xm
    r2b += y2
    del xm, y2
    lam_re = np.log(r2a / r2b)
    lam_re *= 0.5
    del r2b
    # minus Im λ (see the docstring)
    r2a -= L * x
    mlam_im = np.arctan2(y * L, r2a)
    del r2a
    tx, ty = t.real[:, None], t.imag[:, None]
    r_re = tx * ex + ty * ey
    r_im = ty * ex - tx * ey
    W_re = r_re * lam_re
    W_re += r_im * mlam_im
    W_im = r_im * lam_re
    W_im -= r_re * mlam_im
    del lam_re, mlam_im
    Q = W_re * x
    Q -= W_im * y
    Q /= L
    Q -= r_re  # Re(r cb), the panel-end coefficient; Re(r ca) = Re(W) - Re(r cb)
    np.subtract(W_re, Q, out=B[:, :-1])
    B[:, -1] = 0.0
    B[:, 1:] += Q


def nodal_from_panel(ca: np.ndarray, cb: np.ndarray) -> np.ndarray:
    """Sum panel-start and panel-end coefficients into node coefficients (M, n+1)."""
    M, n = ca.shape
    out = np.zeros((M, n + 1), dtype=np.result_type(ca, cb))
    out[:, :-1] += ca
    out[:, 1:] += cb
    return out


def _arg_branch(vx: np.ndarray, vy: np.ndarray, branch: str) -> np.ndarray:
    """Arg of a vector on the branch of paper Fig. 9 / eq. (11).

    ``"upper"`` (ln+, domain D+): cut along the ray at -π/2, Arg+ ∈ (-π/2, 3π/2].
    ``"lower"`` (ln-, domain D-): cut along the ray at +π/2, Arg- ∈ (π/2, 5π/2].
    The two agree (mod nothing) for vectors pointing left, i.e. upstream, and
    differ by 2π for vectors pointing right, towards the trailing edge, so that
    w+ - w- = Γ at the trailing edge (paper §4.4) and w± are each continuous
    across the upstream separatrix side of their domain.
    """
    th = np.arctan2(vy, vx)
    if branch == "upper":
        return np.where(th <= -0.5 * np.pi, th + TWO_PI, th)
    return np.where(th <= 0.5 * np.pi, th + TWO_PI, th)


def _xlogx(x, y, r2, logr, th):
    """Real and imaginary parts of q ln q - q for q = x + iy (0 at q = 0)."""
    re = x * logr - y * th - x
    im = x * th + y * logr - y
    return re, im


def potential_coefficients(z, nodes, branch: str, approach=None):
    """Coefficients (pa, pb) of the complex potential of the vortex sheet,

        w_ind(z) = (i / 2π) Σ_k (γ_k pa[:, k] + γ_{k+1} pb[:, k]),

    i.e. w_ind = -(1/2πi) ∮ γ(s) ln(z - z(s)) ds on the branch ``branch`` of
    paper eqs. (12)–(13), plus the paper's own integration constant (below).
    Per panel the integral J_k = ∫ γ ln(z - z(s)) ds is split as (our
    derivation of eq. 10)

        J_k = Γ_k ln±(z - z_{k+1}) + ∫ γ(s) Ln[(ζ - s)/(ζ - L)] ds,

    Γ_k = (γ_k + γ_{k+1}) L / 2. The second term is single-valued off the
    panel; it equals G_k(ζ) - Γ_k Ln(ζ - L) with G_k = ∫ γ Ln(ζ - s) ds in the
    panel frame, and ln|z - z_{k+1}| = ln|ζ - L| cancels, leaving

        J_k = i Γ_k [Arg±(z - z_{k+1}) - Arg(ζ - L)] + G_k(ζ),

    finite at the nodes (q ln q → 0). ``approach`` gives, for points that sit
    exactly on a node z_{k+1}, the direction (unit complex, shape (M,)) from
    which the node is approached; it fixes Arg±(z - z_{k+1}) there.

    G_k = F(ζ) - F(ζ - L), F(q) = a0 (q ln q - q) - b (q² ln q / 2 - q² / 4),
    a0 = γ_k (1 - ζ/L) + γ_{k+1} ζ/L, b = (γ_{k+1} - γ_k) / L.
    """
    if branch not in ("upper", "lower"):
        raise ValueError(f'branch must be "upper" or "lower", got {branch!r}')
    z = np.asarray(z, dtype=complex).reshape(-1, 1)
    a, b = nodes[:-1], nodes[1:]
    d = b - a
    L = np.abs(d)
    e = d / L
    x, y = _local(z, a, e, L)
    # F(ζ) and F(ζ - L) pieces
    r2a = x * x + y * y
    xm = x - L
    r2b = xm * xm + y * y
    tiny = np.finfo(float).tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        loga = np.where(r2a > tiny, 0.5 * np.log(np.maximum(r2a, tiny)), 0.0)
        logb = np.where(r2b > tiny, 0.5 * np.log(np.maximum(r2b, tiny)), 0.0)
    tha = np.arctan2(y, x)
    thb = np.arctan2(y, xm)
    fa_re, fa_im = _xlogx(x, y, r2a, loga, tha)
    fb_re, fb_im = _xlogx(xm, y, r2b, logb, thb)
    dF = (fa_re - fb_re) + 1j * (fa_im - fb_im)
    # H(q) = q^2 ln q / 2 - q^2 / 4
    qa2 = (x * x - y * y) + 2j * x * y
    qb2 = (xm * xm - y * y) + 2j * xm * y
    Ha = 0.5 * qa2 * (loga + 1j * tha) - 0.25 * qa2
    Hb = 0.5 * qb2 * (logb + 1j * thb) - 0.25 * qb2
    dH = Ha - Hb
    zeta_over_L = (x + 1j * y) / L
    # Arg±(z - z_{k+1}) - Arg(ζ - L): the global vector is e·(ζ - L)
    v = z - b
    vx, vy = v.real, v.imag
    if approach is not None:
        at_node = np.abs(v) <= ON_PANEL_TOL * L
        if at_node.any():
            ap = np.broadcast_to(np.asarray(approach, dtype=complex).reshape(-1, 1), v.shape)
            vx = np.where(at_node, ap.real, vx)
            vy = np.where(at_node, ap.imag, vy)
            apl = ap * np.conj(e)
            thb = np.where(at_node, np.arctan2(apl.imag, apl.real), thb)
    theta = _arg_branch(vx, vy, branch) - thb
    circ_term = 1j * 0.5 * L * theta
    # The paper's integration constant: eq. (10) printed as it stands equals
    # -J_k - c_k with c_k = L (γ_k + Δγ/4) - Δγ z_k / e_k (found from the
    # large-|z| expansion of eq. 10), so adding c_k makes w± exactly the
    # w± of eqs. (12)-(13) with "the integration constant omitted".
    zk_over_e = a * np.conj(e)
    pa = (1.0 - zeta_over_L) * dF + dH / L + circ_term + (0.75 * L + zk_over_e)
    pb = zeta_over_L * dF - dH / L + circ_term + (0.25 * L - zk_over_e)
    return pa, pb


GAUGES = ("paper", "infinity")


def paper_constant(nodes: np.ndarray, gamma: np.ndarray) -> complex:
    """The additive constant that eqs. (12)–(13) as printed carry, relative to
    the potential whose constant vanishes at infinity.

    :func:`potential_coefficients` includes, per panel, c_k = L (γ_k + Δγ/4)
    - Δγ z_k / e_k; summed, the printed w± exceed the "infinity-gauge" w±
    (w - U∞ e^{-iα} z - (Γ / 2πi) ln z → 0 as |z| → ∞) by
    C = (i / 2π) Σ_k c_k, a constant over the whole field that depends on the
    geometry and on γ. It leaves velocities unchanged; it matters where φ
    enters through a time derivative at a moving point (the flutter model's
    ``phi_gauge`` option).
    """
    a = nodes[:-1]
    d = np.diff(nodes)
    L = np.abs(d)
    zk_over_e = a * np.conj(d / L)
    g0, g1 = gamma[:-1], gamma[1:]
    c = g0 * (0.75 * L + zk_over_e) + g1 * (0.25 * L - zk_over_e)
    return complex((1j / TWO_PI) * np.sum(c))
