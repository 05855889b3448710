"""Rigorous enclosures of the least-squares optima (plane, resection, separate) with Arb: the Krawczyk test.

For a stationarity system g(p) = 0 (the normal equations) with derivative G, a box X with centre m
and Y ≈ G(m)⁻¹: if the Krawczyk image K(X) = m − Y·g(m) + (I − Y·G(X))·(X − m) lies inside the
interior of X, then X holds exactly one zero of g.  G(X) is enclosed by forward-mode derivatives
(:class:`Dual`) evaluated on balls covering X; every operation is Arb ball arithmetic, so the
enclosure is rigorous.  The centre m is the published pose; the box is sized from the Newton step there (:func:`_krawczyk`).

* ``plane``: unknowns (n, λ) of (S − λI)·n = 0, (n·n − 1)/2 = 0 (S the scatter matrix about the
  centroid); the published normal's eigenvalue is the smallest (checked: the other two roots of
  the characteristic cubic are enclosed above it); D = −n·c and the largest |residual| follow.
* ``resection``: the gradient Jᵀ·r of ½‖r‖² (r the collinearity residuals of all points, the
  generated equations evaluated on Dual balls) in X_S, Y_S, Z_S and the three angles (radians);
  σ0 = √(‖r‖²/(2n − 6)) over the box.
* ``separate``: the gradient Σ F·∇F of the (9.1) residuals of all pairs in X_S, Y_S, Z_S; then, on
  that box, the equal-weight rotation fit as the maximiser of Σ R(θ)_ij·T_ij in the angles θ (a
  second Krawczyk test, with −∂² f proved positive definite over the box: the maximum, not another
  stationary point), and σ0 over both boxes.
* ``tacheometer``: the façade plane as for ``plane`` (started from an inverse iteration, not from published
  coefficients: the family publishes none), then N, the distance and the angles in balls on that box.
* ``rotation`` (matrix-to-angles, outside gimbal lock): the angles of the nearest rotation, as the
  maximiser of Σ R(θ)_ij·M_ij (the polar factor maximises it).

A published field is ``krawczyk``-certified when its enclosure lies inside d ± u/2.
"""

from __future__ import annotations

import functools
import itertools

from ..numbers import parse_decimal
from .arb import _b, _ctx, _inside, _on_arb, _rad

BOX = 90          # the box's half-width: 10^-BOX relative to the size of the unknowns (far below any last place)


class Dual:
    """A value and its derivatives in k directions, all Arb balls."""

    __slots__ = ("v", "d")

    def __init__(self, v, d):
        self.v, self.d = v, d

    @staticmethod
    def _lift(x, k):
        return x if isinstance(x, Dual) else Dual(x, [0] * k)

    def __add__(self, o):
        if not isinstance(o, Dual):
            return Dual(self.v + o, self.d)
        return Dual(self.v + o.v, [a + b for a, b in zip(self.d, o.d)])

    __radd__ = __add__

    def __neg__(self):
        return Dual(-self.v, [-a for a in self.d])

    def __sub__(self, o):
        return self + (-o)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if not isinstance(o, Dual):
            return Dual(self.v * o, [a * o for a in self.d])
        return Dual(self.v * o.v, [a * o.v + self.v * b for a, b in zip(self.d, o.d)])

    __rmul__ = __mul__

    def __truediv__(self, o):
        if not isinstance(o, Dual):
            return Dual(self.v / o, [a / o for a in self.d])
        inv = 1 / o.v
        return Dual(self.v * inv, [(a - self.v * inv * b) * inv for a, b in zip(self.d, o.d)])

    def __rtruediv__(self, o):
        inv = 1 / self.v
        return Dual(o * inv, [-o * inv * inv * a for a in self.d])

    def __pow__(self, e):
        """A constant exponent (the generated code's x**mpf(2), x**(mpf(3)/2)): d(xᵉ) = e·xᵉ⁻¹·dx."""
        whole = e.unique_fmpz() if hasattr(e, "unique_fmpz") else e
        e = int(whole) if whole is not None else e
        return Dual(self.v ** e, [e * self.v ** (e - 1) * a for a in self.d])


def _sin(x):
    return Dual(_sin(x.v), [_cos(x.v) * a for a in x.d]) if isinstance(x, Dual) else x.sin()


def _cos(x):
    return Dual(_cos(x.v), [-_sin(x.v) * a for a in x.d]) if isinstance(x, Dual) else x.cos()


def _sqrt(x):
    if not isinstance(x, Dual):
        return x.sqrt()
    s = _sqrt(x.v)
    return Dual(s, [a / (2 * s) for a in x.d])


def _run(fn, args):
    """A generated function on Dual (or plain) balls."""
    import types

    flint = _ctx()
    ns = types.SimpleNamespace(sin=_sin, cos=_cos, sqrt=_sqrt, mpf=lambda x: _b(x) if isinstance(x, str) else flint.arb(x))
    return types.FunctionType(fn.__code__, {**fn.__globals__, "mpmath": ns}, fn.__name__)(*args)


def _widen(m, rad):
    flint = _ctx()
    return [flint.arb(mi.mid(), r) for mi, r in zip(m, rad)]


def _midpoint_inverse(G):
    """The inverse of G's midpoint matrix, rounded to midpoints; None if that matrix is singular."""
    flint = _ctx()
    k = len(G)
    try:
        Y = flint.arb_mat([[x.mid() for x in row] for row in G]).inv()
    except ZeroDivisionError:
        return None
    return flint.arb_mat([[Y[i, j].mid() for j in range(k)] for i in range(k)])


def _krawczyk(g_and_G, m0, scale, tries=3):
    """The Krawczyk test on a box around m0: (the enclosure of the zero, a list of balls; the derivative G
    enclosed over the whole box), or (None, None).

    ``g_and_G(p, True)`` gives g and its derivative G (the costly evaluation: duals of duals);
    ``g_and_G(p, False)`` gives g and an approximate derivative or None (Gauss–Newton's Jᵀ·J, from the
    same one layer of duals that gives g).  The box is sized from the step to the zero: its half-width
    is four times the approximate Newton step |Y·g(m)| (at least 10^-BOX of the unknowns' size), so
    one derivative enclosure over the box serves both as Y (its midpoint inverse) and in K(X), and
    the published pose itself is the centre.  Should the test fail (a poor approximate derivative), the
    centre moves to the Newton point and the box is sized again (at most ``tries`` times)."""
    flint = _ctx()
    k = len(m0)
    m = [flint.arb(x.mid()) for x in m0]
    floor = [flint.arb(10) ** -BOX * s for s in scale]
    floor = [r.mid() + r.rad() for r in floor]
    gm, Ga = g_and_G(m, False)
    if Ga is None:
        _, Ga = g_and_G(m, True)
    Y = _midpoint_inverse(Ga)
    if Y is None:
        return None, None
    I = flint.arb_mat(k, k)
    for i in range(k):
        I[i, i] = 1
    for _ in range(tries):
        step = Y * flint.arb_mat([[x] for x in gm])
        rad = [max(fl, 4 * abs(step[i, 0].mid()) + 4 * step[i, 0].rad()) for i, fl in enumerate(floor)]
        X = _widen(m, rad)
        _, GX = g_and_G(X, True)
        Y = _midpoint_inverse(GX)
        if Y is None:
            return None, None
        dX = flint.arb_mat([[X[i] - m[i]] for i in range(k)])
        K = flint.arb_mat([[m[i]] for i in range(k)]) - Y * flint.arb_mat([[x] for x in gm]) + (I - Y * flint.arb_mat(GX)) * dX
        if all(bool(abs(K[i, 0] - m[i]) < flint.arb(rad[i])) for i in range(k)):
            return [K[i, 0] for i in range(k)], GX
        m = [flint.arb(K[i, 0].mid()) for i in range(k)]            # the Newton point: try again from there
        gm, _ = g_and_G(m, False)
    return None, None


# --- resection -----------------------------------------------------------------------------------
def _resection_system(inp):
    from .._generated import collinearity as gen

    n = inp["convention"].replace("-", "_")
    proj = getattr(gen, f"image_from_object_{n}")
    cam = [_b(inp["camera"][c]) for c in ("f", "x0", "y0")]
    pts = [([_b(v) for v in p["object"]], [_b(v) for v in p["image"]]) for p in inp["points"]]

    def residuals(p):
        r = []
        for obj, img in pts:
            x, y = _run(proj, list(p) + cam + obj)
            r += [x - img[0], y - img[1]]
        return r

    return residuals, lambda p, with_G: _gradient_and_hessian(residuals, p) if with_G else _gradient(residuals, p)


def _gradient(residuals, p):
    """g = Σ r·∇r and Gauss–Newton's approximation Σ ∇r·∇rᵀ of its derivative, by one layer of duals."""
    k = len(p)
    r = residuals([Dual(p[i], [1 if j == i else 0 for j in range(k)]) for i in range(k)])
    g = [sum((ri.v * ri.d[a] for ri in r), 0) for a in range(k)]
    return g, [[sum((ri.d[a] * ri.d[b] for ri in r), 0) for b in range(k)] for a in range(k)]


def _gradient_and_hessian(residuals, p):
    """g = ∇(½‖r‖²) = Σ r·∇r and ∂g/∂p, by duals of duals: H_ab = Σ (∂_a r ∂_b r + r ∂_a∂_b r)."""
    k = len(p)
    outer = [Dual(Dual(p[i], [1 if j == i else 0 for j in range(k)]), [Dual(1 if j == i else 0, [0] * k) for j in range(k)])
             for i in range(k)]
    r = residuals(outer)
    g = [0] * k
    H = [[0] * k for _ in range(k)]
    for ri in r:
        value, first = ri.v.v, ri.v.d            # r and ∂r/∂p_b
        for a in range(k):
            da = ri.d[a]                          # ∂r/∂p_a as a Dual: its derivatives are ∂²r/∂p_a∂p_b
            g[a] = g[a] + value * _val(da)
            for b in range(k):
                H[a][b] = H[a][b] + first[b] * _val(da) + value * _der(da, b)
    return g, H


def _objective_derivatives(objective, p):
    """∇f and ∂²f of a scalar objective f, by duals of duals."""
    k = len(p)
    outer = [Dual(Dual(p[i], [1 if j == i else 0 for j in range(k)]), [Dual(1 if j == i else 0, [0] * k) for j in range(k)])
             for i in range(k)]
    f = objective(outer)
    return [_val(f.d[a]) for a in range(k)], [[_der(f.d[a], b) for b in range(k)] for a in range(k)]


def _negative_definite(H) -> bool:
    """−H positive definite over the whole enclosure (leading principal minors of −H all > 0)."""
    flint = _ctx()
    k = len(H)
    for size in range(1, k + 1):
        minor = flint.arb_mat([[-H[i][j] for j in range(size)] for i in range(size)]).det()
        if not bool(minor > 0):
            return False
    return True


def rotation_fit(name: str, T, angles_deg: list[str]):
    """The angles (radians, a box) of the rotation R(θ) of convention ``name`` maximising Σ R_ij·T_ij (the
    nearest rotation to T, or the Kabsch fit for T = Σ p·qᵀ), near the published angles; None if not proved."""
    from .. import rotation as rot
    from .._generated import rotation as gen_rot

    fn = getattr(gen_rot, rot.REGISTRY[name]["matrix_function"])

    def objective(theta):
        R = _run(fn, list(theta))
        return sum((R[i][j] * T[i][j] for i in range(3) for j in range(3)), 0)

    def g_and_G(theta, with_G):
        if with_G:
            return _objective_derivatives(objective, theta)
        f = objective([Dual(theta[i], [1 if j == i else 0 for j in range(3)]) for i in range(3)])
        return list(f.d), None

    box, H = _krawczyk(g_and_G, [_rad(a) for a in angles_deg], [_ctx().arb(1)] * 3)
    if box is None or not _negative_definite(H):
        return None                     # not proved, or a stationary point that is not the maximum (H: over a box ⊇ it)
    return box


def _val(x):
    return x.v if isinstance(x, Dual) else x


def _der(x, b):
    return x.d[b] if isinstance(x, Dual) else 0


def resection(inp: dict, expected: dict) -> dict:
    from .. import rotation

    names = rotation.REGISTRY[inp["convention"]]["angles"]
    flint = _ctx()
    m0 = [_b(expected[f"{k}_S"]) for k in "XYZ"] + [_rad(expected[a]) for a in names]
    residuals, g_and_G = _resection_system(inp)
    size = max(abs(parse_decimal(expected[f"{k}_S"])) for k in "XYZ") + 1
    box, _ = _krawczyk(g_and_G, m0, [flint.arb(size.numerator) / size.denominator] * 3 + [flint.arb(1)] * 3)
    if box is None:
        return {}
    out = {}
    for i, k in enumerate(("X_S", "Y_S", "Z_S")):
        if _inside(box[i], expected[k], "m"):
            out[k] = "krawczyk"
    for i, a in enumerate(names):
        if _inside(box[3 + i] * 180 / flint.arb.pi(), expected[a], "angle"):
            out[a] = "krawczyk"
    s0 = _sigma0(inp, box)
    if s0 is not None and "sigma0" in expected and _inside(s0, expected["sigma0"], "image"):
        out["sigma0"] = "krawczyk"
    return out


# --- separate ------------------------------------------------------------------------------------
def separate(inp: dict, expected: dict) -> dict:
    from .. import rotation
    from .._generated import resection as gen_res

    conv = rotation.REGISTRY[inp["convention"]]
    flint = _ctx()
    cam = {c: _b(inp["camera"][c]) for c in ("f", "x0", "y0")}
    P = [[_b(v) for v in p["object"]] for p in inp["points"]]
    rays = []
    for p in inp["points"]:
        r = [flint.arb(0)] * 3
        c = conv["camera"]
        r[c["xi"]], r[c["eta"]], r[c["depth"]] = _b(p["image"][0]) - cam["x0"], _b(p["image"][1]) - cam["y0"], c["depth_sign"] * cam["f"]
        L = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
        rays.append([x / L for x in r])
    pairs = list(itertools.combinations(range(len(P)), 2))
    cosines = [sum((rays[a][i] * rays[b][i] for i in range(3)), 0) for a, b in pairs]

    def residuals(S):
        return [_run(gen_res.q9_residual, list(S) + P[a] + P[b] + [cos])[0] for (a, b), cos in zip(pairs, cosines)]

    def g_and_G(S, with_G):
        return _gradient_and_hessian(residuals, S) if with_G else _gradient(residuals, S)

    m0 = [_b(expected[f"{k}_S"]) for k in "XYZ"]
    size = max(abs(parse_decimal(expected[f"{k}_S"])) for k in "XYZ") + 1
    box, _ = _krawczyk(g_and_G, m0, [flint.arb(size.numerator) / size.denominator] * 3)
    if box is None:
        return {}
    out = {k: "krawczyk" for i, k in enumerate(("X_S", "Y_S", "Z_S")) if _inside(box[i], expected[k], "m")}
    # the equal-weight rotation fit: R (object ← camera) maximises trace(Rᵀ·H), H = Σ p·qᵀ of unit rays; the
    # published matrix is R or Rᵀ, so it maximises Σ published_ij·T_ij with T = H or Hᵀ
    H = [[0] * 3 for _ in range(3)]
    for Pp, q in zip(P, rays):
        u = [Pp[i] - box[i] for i in range(3)]
        L = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
        for i in range(3):
            for j in range(3):
                H[i][j] = H[i][j] + u[i] / L * q[j]
    T = [[H[j][i] for j in range(3)] for i in range(3)] if conv["transpose"] else H
    names = conv["angles"]
    theta = rotation_fit(inp["convention"], T, [expected[a] for a in names])
    if theta is None:
        return out
    for i, a in enumerate(names):
        if _inside(theta[i] * 180 / flint.arb.pi(), expected[a], "angle"):
            out[a] = "krawczyk"
    s0 = _sigma0(inp, list(box) + list(theta))
    if s0 is not None and _inside(s0, expected["sigma0"], "image"):
        out["sigma0"] = "krawczyk"
    return out


def _sigma0(inp, pose):
    from .._generated import collinearity as gen

    proj = getattr(gen, f"image_from_object_{inp['convention'].replace('-', '_')}")
    cam = [_b(inp["camera"][c]) for c in ("f", "x0", "y0")]
    r = []
    for p in inp["points"]:
        x, y = _run(proj, list(pose) + cam + [_b(v) for v in p["object"]])
        r += [x - _b(p["image"][0]), y - _b(p["image"][1])]
    return (sum((v * v for v in r), 0) / (len(r) - 6)).sqrt() if len(r) > 6 else None


# --- plane ---------------------------------------------------------------------------------------
def plane_enclosure(pts, n0):
    """The orthogonal least-squares plane of the points (balls) near the unit normal n0: (n, D) enclosed, with n
    the eigenvector of the smallest eigenvalue of the scatter matrix (proved), or None."""
    flint = _ctx()
    n_pts = len(pts)
    c = [sum((p[i] for p in pts), 0) / n_pts for i in range(3)]
    S = [[sum(((p[i] - c[i]) * (p[j] - c[j]) for p in pts), 0) for j in range(3)] for i in range(3)]
    lam0 = sum((n0[i] * S[i][j] * n0[j] for i in range(3) for j in range(3)), 0)

    def g_and_G(u, with_G):
        n, lam = u[:3], u[3]
        g = [sum((S[i][j] * n[j] for j in range(3)), 0) - lam * n[i] for i in range(3)]
        g.append((n[0] * n[0] + n[1] * n[1] + n[2] * n[2] - 1) / 2)
        G = [[S[i][j] - (lam if i == j else 0) for j in range(3)] + [-n[i]] for i in range(3)]
        G.append(list(n) + [flint.arb(0)])
        return g, G

    scale = max(abs(x) for row in S for x in row) + 1
    box, _ = _krawczyk(g_and_G, list(n0) + [lam0], [flint.arb(1)] * 3 + [scale])
    if box is None:
        return None
    # the smallest eigenvalue: the other roots μ1, μ2 of the characteristic cubic (μ1 + μ2 = tr − λ,
    # μ1·μ2 = m − λ(μ1 + μ2), m the sum of the principal 2×2 minors) both lie above λ
    lam = box[3]
    tr = S[0][0] + S[1][1] + S[2][2]
    minors = (S[0][0] * S[1][1] - S[0][1] ** 2) + (S[0][0] * S[2][2] - S[0][2] ** 2) + (S[1][1] * S[2][2] - S[1][2] ** 2)
    s = tr - lam
    q = minors - lam * s
    if not (bool(q - lam * s + lam * lam > 0) and bool(s > 2 * lam)):
        return None
    n = box[:3]
    return n, -(n[0] * c[0] + n[1] * c[1] + n[2] * c[2])


def plane(inp: dict, expected: dict) -> dict:
    flint = _ctx()
    pts = [[_b(v) for v in p] for p in inp["points"]]
    found = plane_enclosure(pts, [_b(expected[k]) for k in "ABC"])
    if found is None:
        return {}
    n, D = found
    out = {k: "krawczyk" for i, k in enumerate("ABC") if _inside(n[i], expected[k], "1")}
    if _inside(D, expected["D"], "m"):
        out["D"] = "krawczyk"
    res = [abs(n[0] * p[0] + n[1] * p[1] + n[2] * p[2] + D) for p in pts]
    lo = hi = None                                # max |residual| lies in [max of lower ends, max of upper ends]
    for r in res:
        a, b = r.lower(), r.upper()
        lo = a if lo is None or bool(a > lo) else lo
        hi = b if hi is None or bool(b > hi) else hi
    if _inside(flint.arb(lo), expected["max_abs_residual"], "m") and _inside(flint.arb(hi), expected["max_abs_residual"], "m"):
        out["max_abs_residual"] = "krawczyk"
    return out


# --- tacheometer ---------------------------------------------------------------------------------
def _angle_ball(a):
    """An ExactAngle (deg or gon: an exact rational number of degrees) as a ball in degrees; None for radians."""
    flint = _ctx()
    try:
        q = a.degrees()
    except ValueError:
        return None
    return flint.arb(q.numerator) / q.denominator


def tacheometer_enclosures(inp: dict) -> dict:
    """See :func:`_tacheometer_enclosures` (one evaluation serves the check and the certificates of a case)."""
    import json
    return _tacheometer_cached(json.dumps(inp, sort_keys=True))


@functools.lru_cache(maxsize=2)
def _tacheometer_cached(key: str) -> dict:
    import json
    return _tacheometer_enclosures(json.loads(key))


def _tacheometer_enclosures(inp: dict) -> dict:
    """The tacheometer chain (reference/tacheometer.py, golden/README.md) in balls: ``{field: (ball, method)}``.

    S, ν and the angles that need no plane are closed forms (``ball``); the façade plane is the Krawczyk
    enclosure of the orthogonal fit (started from an inverse iteration on midpoints, which only seeds the test),
    and every field that depends on it (N, the distance, the rhumb and direction, γ_(Y−V), α) is ``krawczyk``.
    A discrete decision the balls do not settle (the quarter, an axis, the normal's orientation) leaves the
    fields after it out.  Empty where the case is refused, or an angle is given in radians."""
    from .. import casefile
    from .._generated import telescope
    from ..errors import EOError

    flint = _ctx()
    try:
        case = casefile.tacheometer_case(inp)
    except EOError:
        return {}
    angles = {k: _angle_ball(getattr(case, k)) for k in ("horizontal_angle", "zenith_distance", "zenith_place",
                                                           "d_alpha", "d_omega", "d_kappa")}
    if any(v is None for v in angles.values()) or case.model not in ("additive", "rigid"):
        return {}
    rad = {k: v * flint.arb.pi() / 180 for k, v in angles.items()}
    q = lambda x: flint.arb(x.numerator) / x.denominator  # noqa: E731
    nu_deg = angles["zenith_place"] - angles["zenith_distance"]
    nu = nu_deg * flint.arb.pi() / 180
    if case.camera_centre is not None:
        S = [q(x) for x in case.camera_centre]
    elif case.camera_offset is not None:
        S = [q(s) + o for s, o in zip(case.station, _on_arb(telescope.camera_offset, [rad["horizontal_angle"], nu]
                                                            + [q(x) for x in case.camera_offset]))]
    else:
        return {}
    out = {f"{k}_S": (S[i], "ball") for i, k in enumerate("XYZ")}
    out["nu"] = (nu_deg, "ball")
    gamma = angles["horizontal_angle"]
    if case.model == "additive":
        out["omega"] = (nu_deg - angles["d_omega"], "ball")
        out["kappa"] = (angles["d_kappa"], "ball")
        C = None
    else:
        C = _on_arb(telescope.camera_frame_rigid, [rad["horizontal_angle"], nu, rad["d_alpha"], rad["d_omega"], rad["d_kappa"]])
        o = [C[i][0] for i in range(3)]
        r = [-C[i][1] for i in range(3)]
        out["omega"] = (_deg_of(flint.arb.atan2(o[2], (o[0] * o[0] + o[1] * o[1]).sqrt())), "ball")
        h = [o[1], -o[0], flint.arb(0)]
        hn = (h[0] * h[0] + h[1] * h[1]).sqrt()
        h = [v / hn for v in h]
        hxr = [h[1] * r[2] - h[2] * r[1], h[2] * r[0] - h[0] * r[2], h[0] * r[1] - h[1] * r[0]]
        out["kappa"] = (_deg_of(flint.arb.atan2(sum((a * b for a, b in zip(hxr, o)), 0), sum((a * b for a, b in zip(h, r)), 0))),
                        "ball")
    pts = [[q(c) for c in xyz] for _, xyz in case.control_points]
    n0 = _smallest_eigenvector(pts)             # only the start of the Krawczyk test (which proves or refuses it)
    if n0 is None:
        return out
    found = plane_enclosure(pts, n0)
    if found is None:
        return out
    n, D = found
    l = n[0] * S[0] + n[1] * S[1] + n[2] * S[2] + D
    if bool(l < 0):                              # the normal points towards S
        n, D, l = [-v for v in n], -D, -l
    elif not bool(l > 0):
        return out
    N = [S[i] - l * n[i] for i in range(3)]
    out.update({f"{k}_N": (N[i], "krawczyk") for i, k in enumerate("XYZ")})
    out["distance"] = (l, "krawczyk")
    dX, dY = N[0] - S[0], N[1] - S[1]
    sx, sy = _sign(dX), _sign(dY)
    if sx is None or sy is None or (sx == 0 and sy == 0):
        return out                               # the quarter (or an axis) is not decided by the balls
    if sx == 0 or sy == 0:
        rhumb = flint.arb(0) if sy == 0 else flint.arb(90)
        direction = flint.arb({(1, 0): 0, (-1, 0): 180, (0, 1): 90, (0, -1): 270}[(sx, sy)])
    else:
        rhumb = _deg_of((abs(dY) / abs(dX)).atan())
        direction = {(1, 1): rhumb, (-1, 1): 180 - rhumb, (-1, -1): 180 + rhumb, (1, -1): 360 - rhumb}[(sx, sy)]
    gamma_YV = _turns(gamma - direction)
    out.update(rhumb=(rhumb, "krawczyk"), gamma_Y=(direction, "krawczyk"), gamma_YV=(gamma_YV, "krawczyk"))
    if case.model == "additive":
        out["alpha"] = (_turns(gamma_YV + angles["d_alpha"]), "krawczyk")
    else:
        out["alpha"] = (_turns(_deg_of(flint.arb.atan2(C[1][0], C[0][0])) - direction), "krawczyk")
    return out


def _smallest_eigenvector(pts):
    """A start for the plane's Krawczyk test: the scatter matrix's smallest eigenvector by inverse iteration with
    Rayleigh shifts, on midpoints (exactness not needed: the test proves, or refuses, whatever it is given)."""
    flint = _ctx()
    n = len(pts)
    c = [sum((p[i] for p in pts), 0) / n for i in range(3)]
    M = flint.arb_mat([[sum(((p[i] - c[i]) * (p[j] - c[j]) for p in pts), 0).mid() for j in range(3)] for i in range(3)])
    v = flint.arb_mat([[1], [1], [1]])
    shift = -(M[0, 0] + M[1, 1] + M[2, 2] + 1) * flint.arb(10) ** -30     # below the smallest eigenvalue (S ≥ 0; 3 points: 0)
    for step in range(12):
        try:
            w = (M - shift * flint.arb_mat([[int(i == j) for j in range(3)] for i in range(3)])).solve(v)
        except ZeroDivisionError:            # the shift is an eigenvalue to the working precision: v is converged
            break
        norm = (w[0, 0] ** 2 + w[1, 0] ** 2 + w[2, 0] ** 2).sqrt()
        v = flint.arb_mat([[(w[i, 0] / norm).mid()] for i in range(3)])
        if step >= 2:                         # unshifted first (towards the smallest), then Rayleigh quotients
            shift = (v.transpose() * M * v)[0, 0].mid()
    return [v[i, 0] for i in range(3)]


def _deg_of(x):
    return x * 180 / _ctx().arb.pi()


def _sign(x):
    """+1, −1, or 0 for an exact zero; None when the ball contains 0 but is not exactly 0."""
    if bool(x > 0):
        return 1
    if bool(x < 0):
        return -1
    return 0 if x.is_exact() and bool(x == 0) else None


def _turns(x):
    """x reduced by whole turns to about [0°, 360°) (by its midpoint; the comparison on the circle does the rest)."""
    return x - 360 * (x.mid() / 360).floor().mid()


def tacheometer(inp: dict, expected: dict) -> dict:
    from .families import UNITS
    return {k: m for k, (b, m) in tacheometer_enclosures(inp).items()
            if k in expected and _inside(b, expected[k], UNITS["tacheometer"][k])}
def rotation_inverse(inp: dict, expected: dict) -> dict:
    """matrix-to-angles: the published angles' rotation is the nearest to M (maximises Σ R_ij·M_ij)."""
    if inp["mode"] != "matrix-to-angles" or expected.get("gimbal"):
        return {}                       # gimbal lock: the angles are no coordinates there (two-precision only)
    M = [[_b(v) for v in row] for row in inp["matrix"]]
    theta = rotation_fit(inp["convention"], M, [expected[f"angle{i}"] for i in (1, 2, 3)])
    if theta is None:
        return {}
    flint = _ctx()
    return {f"angle{i + 1}": "krawczyk" for i in range(3)
            if _inside(theta[i] * 180 / flint.arb.pi(), expected[f"angle{i + 1}"], "angle")}


SOLVERS = {"plane": plane, "resection": resection, "separate": separate, "rotation": rotation_inverse,
           "tacheometer": tacheometer}


def krawczyk_certified(family: str, inputs: dict, expected: dict) -> dict:
    return SOLVERS[family](inputs, expected)
