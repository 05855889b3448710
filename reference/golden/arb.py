"""A second, independent certifier: python-flint's Arb ball arithmetic (``golden verify --engine arb``).

Conventions
-----------
* The closed-form families are re-evaluated here from the decimal inputs, written afresh with
  Arb balls (``flint.arb``: a midpoint and a rigorous radius; every operation's rounding is
  inside the radius), following golden/README.md's choices — not by calling the mpmath oracle.
* A published digit string d with last place u is **accepted** only where the whole ball lies
  inside the last-place interval [d − u/2, d + u/2]: the exact value provably rounds to d
  (half-even decides only an exact tie, which a ball of an exact rational can hit).  A ball that straddles a
  discrete decision (a quarter, an axis, a branch) is not accepted.
* Families: :data:`BALL_FAMILIES` (convert: the whole pose chain, with a matrix source's polar factor as a
  series with a rigorous tail; the gimbal-lock angles and a half turn's quaternion/rotation vector are left to
  two-precision), and the tacheometer chain (balls on the façade plane's Krawczyk enclosure,
  reference/golden/krawczyk.py).  Angles are compared on the circle (mod 360°).
* Arb is optional (extra ``arb``); :func:`available` says whether it is installed.
"""

from __future__ import annotations

from ..numbers import last_place, parse_decimal
from .families import UNITS

BALL_FAMILIES = ("dms", "direction", "nadir", "rotation", "collinearity", "jacobian", "convert")
PREC_BITS = 400            # ~120 digits: balls far narrower than the published last place


def available() -> bool:
    try:
        import flint  # noqa: F401
    except ImportError:
        return False
    return True


def _ctx():
    try:
        import flint
    except ImportError:
        from ..errors import EOError
        raise EOError("missing-extra", "the Arb engine needs python-flint: pip install 'eo-reference[arb]'") from None
    flint.ctx.prec = PREC_BITS
    return flint


def _b(text: str):
    """The ball of a decimal string: exact numerator over exact denominator (a rigorous enclosure)."""
    return _fr(parse_decimal(text))


def _fr(q):
    """The ball of an exact rational (a Fraction or an int)."""
    flint = _ctx()
    return flint.arb(q.numerator) / q.denominator


def _deg(x):
    flint = _ctx()
    return x * 180 / flint.arb.pi()


def _rad(text: str):
    flint = _ctx()
    return _b(text) * flint.arb.pi() / 180


def _dms(inp: dict) -> dict:
    from ..angles import parse_dms            # the exact rational parse (text, no arithmetic to certify)
    q = parse_dms(inp["text"], "text")
    flint = _ctx()
    return {"deg": flint.arb(q.numerator) / q.denominator}


def _direction(inp: dict) -> dict:
    flint = _ctx()
    qx, qy = parse_decimal(inp["dX"]), parse_decimal(inp["dY"])
    if qx == 0 or qy == 0:
        r = flint.arb(0) if qy == 0 else flint.arb(90)
        d = {(1, 0): 0, (-1, 0): 180, (0, 1): 90, (0, -1): 270}[((qx > 0) - (qx < 0), (qy > 0) - (qy < 0))]
        return {"rhumb": r, "direction": flint.arb(d)}
    ratio = abs(qy) / abs(qx)
    r = _deg((flint.arb(ratio.numerator) / ratio.denominator).atan())
    d = {(True, True): r, (False, True): 180 - r, (False, False): 180 + r, (True, False): 360 - r}[(qx > 0, qy > 0)]
    return {"rhumb": r, "direction": d}


def _nadir(inp: dict) -> dict:
    A, B, C, D = (_b(v) for v in inp["plane"])
    P = [_b(v) for v in inp["point"]]
    k = (A * A + B * B + C * C).sqrt()
    n = [A / k, B / k, C / k]
    l = n[0] * P[0] + n[1] * P[1] + n[2] * P[2] + D / k
    return {"distance": l, **{"XYZ"[i]: P[i] - l * n[i] for i in range(3)}}


def _matrix(name: str, angles):
    """The registry's matrix evaluated in balls: the generated formula's own text, run on arb."""
    from .. import rotation
    from .._generated import rotation as gen_rot

    fn = getattr(gen_rot, rotation.ALL[name]["matrix_function"])   # a registry convention or a profile's own
    return _on_arb(fn, angles)


def _on_arb(fn, args):
    """Run a generated function on arb balls: the same code object with ``mpmath`` bound, in a copy of its
    globals, to a namespace of ball functions (the generated code calls only mpmath.sin, cos and mpf)."""
    import types

    flint = _ctx()
    ns = types.SimpleNamespace(sin=lambda x: x.sin(), cos=lambda x: x.cos(), sqrt=lambda x: x.sqrt(),
                               mpf=lambda x: _b(x) if isinstance(x, str) else flint.arb(x))
    ball_fn = types.FunctionType(fn.__code__, {**fn.__globals__, "mpmath": ns}, fn.__name__, fn.__defaults__)
    return ball_fn(*args)


def _rotation(inp: dict) -> dict:
    if inp["mode"] != "angles-to-matrix":
        return {}                               # matrix-to-angles needs the polar factor: two-precision only
    M = _matrix(inp["convention"], [_rad(a) for a in inp["angles"]])
    return {f"m{i + 1}{j + 1}": M[i][j] for i in range(3) for j in range(3)}


def _collinear_args(inp: dict):
    cam = inp["camera"]
    return ([_b(v) for v in inp["position"]] + [_rad(a) for a in inp["angles"]]
            + [_b(cam[k]) for k in ("f", "x0", "y0")])


def _collinearity(inp: dict) -> dict:
    from .._generated import collinearity as gen

    n = inp["convention"].replace("-", "_")
    if inp["mode"] == "object-to-image":
        x, y = _on_arb(getattr(gen, f"image_from_object_{n}"), _collinear_args(inp) + [_b(v) for v in inp["object"]])
        return {"x": x, "y": y}
    X, Y, Z = _on_arb(getattr(gen, f"object_from_image_{n}"),
                      _collinear_args(inp) + [_b(v) for v in inp["image"]] + [_b(inp["plane"])])
    return {"X": X, "Y": Y, "Z": Z}


def _jacobian(inp: dict) -> dict:
    from .._generated import collinearity as gen

    n = inp["convention"].replace("-", "_")
    J = _on_arb(getattr(gen, f"image_D_params_{n}"), _collinear_args(inp) + [_b(v) for v in inp["object"]])
    return {f"d{'xy'[r]}_d{p}": J[r][k] for r in range(2) for k, p in enumerate(gen.PARAMETERS)}


# --- the convert family: a pose from one profile to another, in balls --------------------------------------------
# The chain of reference/convert.py written afresh: the source's published matrix M (from its angles, a rotation
# vector, a quaternion, or the polar factor of a drawn matrix), R_c = Pᵀ·R_src·W, C = Wᵀ·C_src, then the target's
# matrix, position and representation.  A field whose value hangs on a decision a ball cannot make — the outer
# angles at gimbal lock (cos of the middle angle a ball around 0), the quaternion's or rotation vector's sign at a
# half turn (w a ball around 0), the rotation vector of the identity (no axis) — is left out: two-precision only.

def _t(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


def _mm(A, B):
    return [[A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j] for j in range(3)] for i in range(3)]


def _mv(A, v):
    return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]


def _polar(rows):
    """The polar factor M·(MᵀM)^(−1/2) of an exact rational matrix (what nearest_rotation's SVD gives), in balls:
    with E = MᵀM − I (exact, symmetric, ‖E‖ ≤ e = its largest absolute row sum), (I + E)^(−1/2) = Σ c_k E^k with
    c_k = binom(−1/2, k), |c_k| ≤ 1; the series is cut where the tail bound 2·e^(K+1)/(1 − e) (‖M‖ ≤ 2) is below
    2^(−PREC_BITS − 20), and that bound is added to every entry's radius."""
    from fractions import Fraction

    flint = _ctx()
    E = [[sum(rows[k][i] * rows[k][j] for k in range(3)) - (i == j) for j in range(3)] for i in range(3)]
    M = [[_fr(v) for v in r] for r in rows]
    if all(v == 0 for r in E for v in r):
        return M                                   # exactly orthogonal: its own polar factor
    e = max(sum(abs(v) for v in r) for r in E)
    if e >= Fraction(1, 2):
        return None
    Eb = [[_fr(v) for v in r] for r in E]
    S = [[flint.arb(int(i == j)) for j in range(3)] for i in range(3)]
    P, c, k = S, Fraction(1), 0
    while 2 * e ** (k + 1) / (1 - e) >= Fraction(1, 2 ** (PREC_BITS + 20)):
        k += 1
        c = c * (Fraction(1, 2) - k) / k           # binom(−1/2, k)
        P = _mm(P, Eb)
        S = [[S[i][j] + _fr(c) * P[i][j] for j in range(3)] for i in range(3)]
    tail = 2 * e ** (k + 1) / (1 - e)
    R = _mm(M, S)
    return [[v + flint.arb(0, _fr(tail)) for v in r] for r in R]


def _atan2(y, x):
    """atan2 on the circle (mod 2π) of two balls, or None when both straddle 0 (no direction decided)."""
    flint = _ctx()
    pi = flint.arb.pi()
    if x > 0:
        return (y / x).atan()
    if x < 0:
        return (y / x).atan() + pi
    if y > 0:
        return pi / 2 - (x / y).atan()
    if y < 0:
        return -pi / 2 - (x / y).atan()
    return None


def _canonical_quaternion(M):
    """The canonical Hamilton (w, x, y, z), w > 0, of a ball rotation matrix, or None when w is a ball around 0."""
    tr = M[0][0] + M[1][1] + M[2][2]
    piv = [tr, M[0][0], M[1][1], M[2][2]]
    k = max(range(4), key=lambda i: piv[i].mid())   # any pivot with a positive radicand gives the rotation's ±q
    rad = 1 + tr if k == 0 else 1 + 2 * M[k - 1][k - 1] - tr
    if not rad > 0:
        return None
    s = 2 * rad.sqrt()
    if k == 0:
        q = (s / 4, (M[2][1] - M[1][2]) / s, (M[0][2] - M[2][0]) / s, (M[1][0] - M[0][1]) / s)
    elif k == 1:
        q = ((M[2][1] - M[1][2]) / s, s / 4, (M[0][1] + M[1][0]) / s, (M[0][2] + M[2][0]) / s)
    elif k == 2:
        q = ((M[0][2] - M[2][0]) / s, (M[0][1] + M[1][0]) / s, s / 4, (M[1][2] + M[2][1]) / s)
    else:
        q = ((M[1][0] - M[0][1]) / s, (M[0][2] + M[2][0]) / s, (M[1][2] + M[2][1]) / s, s / 4)
    if q[0] > 0:
        return q
    if q[0] < 0:
        return tuple(-v for v in q)
    return None                                    # a half turn (or near one): the sign rule needs w's sign


def _source_matrix(p: dict, texts):
    from .. import convert as cv
    from .._generated import rotation as gen_rot

    flint = _ctx()
    values = cv.parse_rotation(p, texts)
    kind = p["representation"]
    if kind == "euler":
        per = {"deg": flint.arb.pi() / 180, "gon": flint.arb.pi() / 200, "rad": flint.arb(1)}
        return _matrix(cv.convention_name(p), [_fr(a.value) * per[a.unit] for a in values])
    if kind == "matrix":
        return _polar([values[0:3], values[3:6], values[6:9]])
    if kind == "rotation-vector":
        theta = sum((_fr(v) ** 2 for v in values), flint.arb(0)).sqrt()
        if all(v == 0 for v in values):
            q = (flint.arb(1), flint.arb(0), flint.arb(0), flint.arb(0))
        else:
            s = (theta / 2).sin() / theta
            q = ((theta / 2).cos(), *(_fr(v) * s for v in values))
    else:
        q = _reorder_exact(values, p["quaternion"])
    return _on_arb(gen_rot.matrix_from_quaternion, list(q))


def _reorder_exact(v, order: str):
    if order == "hamilton-wxyz":
        return [_fr(x) for x in v]
    if order == "hamilton-xyzw":
        return [_fr(v[3]), _fr(v[0]), _fr(v[1]), _fr(v[2])]
    return [_fr(v[3]), -_fr(v[0]), -_fr(v[1]), -_fr(v[2])]


def _convert(inp: dict) -> dict:
    from .. import convert as cv
    from .. import rotation

    flint = _ctx()
    src, dst = cv.profile(inp["from"]), cv.profile(inp["to"])
    M = _source_matrix(src, inp["rotation"])
    if M is None:
        return {}
    ints = lambda m: [[flint.arb(v) for v in r] for r in m]  # noqa: E731
    P, W = ints(src["camera_from_photogrammetric"]), ints(src["world_from_object"])
    R_src = M if src["maps"] == "camera ← world" else _t(M)
    pos = [_b(t) for t in inp["position"]]
    C_src = pos if src["position"] == "centre" else [-v for v in _mv(_t(R_src), pos)]
    R_c, C = _mm(_mm(_t(P), R_src), W), _mv(_t(W), C_src)
    P, W = ints(dst["camera_from_photogrammetric"]), ints(dst["world_from_object"])
    R_dst = _mm(_mm(P, R_c), _t(W))
    M_dst = R_dst if dst["maps"] == "camera ← world" else _t(R_dst)
    C_dst = _mv(W, C)
    p_dst = C_dst if dst["position"] == "centre" else [-v for v in _mv(R_dst, C_dst)]
    out = {f"m{i + 1}{j + 1}": M_dst[i][j] for i in range(3) for j in range(3)}
    out.update({f"p{i + 1}": v for i, v in enumerate(p_dst)})
    kind = dst["representation"]
    if kind == "euler":
        e = rotation.ALL[cv.convention_name(dst)]["extraction"]
        entry = lambda spec: spec[2] * M_dst[spec[0]][spec[1]]  # noqa: E731
        m, s1, c1 = entry(e["middle"]), entry(e["first"][0]), entry(e["first"][1])
        g = (s1 * s1 + c1 * c1).sqrt()
        if g > 0:                                  # off gimbal lock: the principal solution
            t2 = _atan2(g, m) if e["proper"] else _atan2(m, g)
            angles = (_atan2(s1, c1), t2, _atan2(*(entry(x) for x in e["third"])))
            if all(a is not None for a in angles):
                out.update({f"angle{i + 1}": _deg(a) for i, a in enumerate(angles)})
    elif kind in ("quaternion", "rotation-vector"):
        q = _canonical_quaternion(M_dst)
        if q is not None and kind == "quaternion":
            out.update({f"q{i + 1}": v for i, v in enumerate(_from_wxyz(q, dst["quaternion"]))})
        elif q is not None:
            s = (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt()
            if s > 0:                              # not the identity (which has no axis)
                theta = 2 * (s / q[0]).atan()
                out.update({f"r{i + 1}": theta * q[i + 1] / s for i in range(3)})
    return out


def _from_wxyz(q, order: str):
    w, x, y, z = q
    return {"hamilton-wxyz": (w, x, y, z), "hamilton-xyzw": (x, y, z, w), "jpl-xyzw": (-x, -y, -z, w)}[order]


EVALUATE = {"dms": _dms, "direction": _direction, "nadir": _nadir, "rotation": _rotation,
            "collinearity": _collinearity, "jacobian": _jacobian, "convert": _convert}


def _inside(ball, text: str, unit: str) -> bool:
    """The whole ball inside the last-place interval of ``text``, d ± u/2 (on the circle for angles)."""
    flint = _ctx()
    if not isinstance(ball, flint.arb):
        ball = flint.arb(ball)
    u = last_place(text)
    q = parse_decimal(text)
    pub = flint.arb(q.numerator) / q.denominator
    diff = ball - pub
    bound = flint.arb(u.numerator) / (2 * u.denominator)
    if unit == "angle":                          # on the circle: both lie in one turn, so a shift of 0 or ±360°
        return any(bool(abs(diff - s) <= bound) for s in (0, 360, -360))
    return bool(abs(diff) <= bound)


def ball_certified(family: str, inputs: dict, expected: dict) -> dict:
    """``{field: "ball"}`` for every numeric field whose Arb ball lies inside its published last-place interval."""
    balls = EVALUATE[family](inputs)
    units = UNITS[family]
    return {k: "ball" for k, b in balls.items() if k in expected and _inside(b, expected[k], units[k])}


def check_item(item: tuple[str, dict]) -> str | None:
    """verify's worker for ``--engine arb`` (a (family, case) pair)."""
    return check_case(*item)


def certificates(family: str, inputs: dict, expected: dict) -> dict:
    """The certificate of each numeric field (recorded in the case): ``ball`` or ``krawczyk`` where this engine
    proves the published digits, else ``two-precision``."""
    from .krawczyk import SOLVERS, krawczyk_certified

    methods = {k: "two-precision" for k, u in UNITS[family].items() if u != "text" and k in expected}
    if family in BALL_FAMILIES:
        methods.update(ball_certified(family, inputs, expected))
    if family in SOLVERS:
        methods.update(krawczyk_certified(family, inputs, expected))
    return methods


def check_case(family: str, case: dict) -> str | None:
    """None if every field the file records as ``ball`` or ``krawczyk`` is proved again by a fresh Arb
    evaluation, and every field a ball evaluates lies inside its last-place interval; else the reason."""
    if case["expected"] is None:
        return None
    units = UNITS[family]
    if family in BALL_FAMILIES:
        for k, b in EVALUATE[family](case["inputs"]).items():
            if not _inside(b, case["expected"][k], units[k]):
                return (f"{case['id']}: {k} = {case['expected'][k]}: the Arb ball {b.str(20)} does not lie within half "
                        "a unit of the last published place")
    if family == "tacheometer":                   # the chain's enclosures (balls, and the façade plane's Krawczyk box)
        from .krawczyk import tacheometer_enclosures
        for k, (b, m) in tacheometer_enclosures(case["inputs"]).items():
            if k in case["expected"] and not _inside(b, case["expected"][k], units[k]):
                return (f"{case['id']}: {k} = {case['expected'][k]}: the Arb enclosure ({m}) {b.str(20)} does not lie "
                        "within half a unit of the last published place")
    claimed = {k: m for k, m in (case.get("certificates") or {}).items() if m != "two-precision"}
    proved = certificates(family, case["inputs"], case["expected"])
    for k, m in claimed.items():
        if proved.get(k) != m:
            return (f"{case['id']}: {k} = {case['expected'][k]} is recorded as {m}-certified, but the Arb engine does not "
                    "prove it (the exact value does not round to the published digits)")
    return None
