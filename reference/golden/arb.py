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
* Families: :data:`BALL_FAMILIES`, and the tacheometer chain (balls on the façade plane's Krawczyk enclosure,
  reference/golden/krawczyk.py).  Angles are compared on the circle (mod 360°).
* Arb is optional (extra ``arb``); :func:`available` says whether it is installed.
"""

from __future__ import annotations

from ..numbers import last_place, parse_decimal
from .families import UNITS

BALL_FAMILIES = ("dms", "direction", "nadir", "rotation", "collinearity", "jacobian")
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
    flint = _ctx()
    q = parse_decimal(text)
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

    fn = getattr(gen_rot, rotation.REGISTRY[name]["matrix_function"])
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


EVALUATE = {"dms": _dms, "direction": _direction, "nadir": _nadir, "rotation": _rotation,
            "collinearity": _collinearity, "jacobian": _jacobian}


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
