"""``eo-reference check``: a student's answers, step by step, against an exercise key.

Conventions
-----------
* The key is an ``exercise`` key (JSON: problems with their ``case``, ``key`` and oracle ``exact``).
  The answers file: ``{"problems": {"<id>": {"<name>": "<value>", …}}}`` — names as on the sheet,
  in either language (``A``, ``X_N``, ``r_(S−N)``, ``четверть``, ``γ_Y``, ``α``, ``a1``, ``x_1``, …),
  or the key's own (``rhumb``, ``quarter``, ``gamma_Y``, ``alpha``): :func:`answer_names`.  Values are
  decimal text (a decimal comma is accepted) or, for angles, DMS text (``342°41'46",2``,
  ``342 41 46.2``) or decimal degrees.
* Tolerances (``--tolerance kind=value``, repeatable): ``length`` in metres (default 0.0005),
  ``angle`` in seconds of arc (0.1), ``coef`` (5e-7), ``image`` in image units (0.0005), ``matrix`` (5e-7).
* The tacheometer chain is *replayed from the student's own figures* (reference.steps.Chain with
  a ``take`` that carries each given answer forward): every step is judged against what its
  formula gives from the student's previous figures, so one early slip does not mark every later
  step wrong.  Other problems are judged against the oracle's key.
* For the first wrong step a likely cause is named where one fits: the quarter rule of (4)
  (another quarter's formula, or 180° off), radians written as degrees (or degrees taken for
  radians inside a sine), the sign of f in the collinearity equations, a transposed matrix, an
  unnormalised normal in (2)–(3), a sign slip, a missing reduction to 0…360°.
* Answer values are JSON text or numbers; ``null``, lists, objects and booleans are refused
  (``bad-case``): an unanswered name is left out.  The key is checked against :data:`KEY_SCHEMA`
  and :func:`validate_key` before use (``bad-case`` naming the field), so a malformed key never reaches
  the checker: each kind asks only its own names (:data:`ASKED_NAMES`; a projection's point ids from its
  case), each once, and every exact value the judging or a cause-finder reads is a decimal string
  (:data:`EXACT_ALSO_READ`), a quarter I–IV equal to the key's.  A cause-finder whose variant the geometry
  cannot take (a point behind the camera, a matrix too far from a rotation) names no cause.
* A verdict shows the expected value at the key's precision, as "from your previous figures"
  only when the replay changed it (the student's earlier figures differ from the exact ones),
  as "expected" otherwise.
* Exit status 0 when every given answer passes, 1 when a step is wrong or nothing at all is
  answered (the report says so: "no answers given"), 2 for bad input.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath
from mpmath import mp

from .angles import parse_angle, parse_dms
from .catalogue import Catalogue
from .errors import EOError
from .exercise import CHAIN_ANSWERS, localise
from .numbers import parse_decimal
from .precision import to_mpf, working_precision

DEFAULT_TOLERANCES = {"length": "0.0005", "angle": "0.1", "coef": "5e-7", "image": "0.0005", "matrix": "5e-7"}
KIND_OF = {"len": "length", "mm": "length", "coef": "coef", "ang": "angle"}
_TEXT = {"type": "string"}
#: the names a problem of each kind may ask (reference.exercise); a projection asks ``x_<id>``/``y_<id>`` of an
#: object point and ``X_<id>``/``Y_<id>``/``Z_<id>`` of an image point, with ids from its case (:func:`validate_key`)
ASKED_NAMES = {
    "tacheometer": list(CHAIN_ANSWERS),
    "direction": ["rhumb", "quarter", "direction"],
    "dms": ["deg", "rad"],
    "rotation-angles": [f"{row}{col}" for row in "abc" for col in "123"],
    "rotation-matrix": ["alpha", "omega", "kappa"],
    "resection": ["X_S", "Y_S", "Z_S", "alpha", "omega", "kappa", "sigma0"],
}
#: the problem kinds an exercise key holds (reference.exercise): those above and the projection
KEY_KINDS = (*ASKED_NAMES, "projection")
#: exact values a wrong answer's cause-finder reads besides the asked one's: (kind, asked name) → the other name
EXACT_ALSO_READ = {("direction", "direction"): "rhumb", ("dms", "rad"): "deg"}


def _asks(kind: str, items: dict) -> dict:
    """The schema clause: a problem of ``kind`` asks only names that match ``items``."""
    return {"if": {"required": ["kind"], "properties": {"kind": {"const": kind}}},
            "then": {"properties": {"ask": {"items": items}}}}


#: what ``check`` reads of an exercise key; the answers are judged against ``exact``, shown as ``key``
KEY_SCHEMA = {
    "type": "object",
    "required": ["problems"],
    "properties": {"problems": {"type": "array", "minItems": 1, "items": {
        "type": "object",
        "required": ["id", "kind", "case", "ask", "key", "exact"],
        "properties": {
            "id": _TEXT, "kind": {"enum": list(KEY_KINDS)}, "case": {"type": "object"},
            "ask": {"type": "array", "items": _TEXT, "minItems": 1, "uniqueItems": True},
            "key": {"type": "object", "additionalProperties": _TEXT},
            "exact": {"type": "object"},
        },
        "allOf": [
            {"if": {"properties": {"kind": {"const": "rotation-angles"}}},
             "then": {"properties": {"case": {"required": ["angles"], "properties": {
                 "angles": {"type": "array", "items": _TEXT, "minItems": 3, "maxItems": 3}}}}}},
            {"if": {"properties": {"kind": {"const": "rotation-matrix"}}},
             "then": {"properties": {"case": {"required": ["matrix"], "properties": {
                 "matrix": {"type": "array", "items": _TEXT, "minItems": 9, "maxItems": 9}}}}}},
            *(_asks(kind, {"enum": names}) for kind, names in ASKED_NAMES.items()),
            _asks("projection", {"pattern": "^[xyXYZ]_"}),
        ],
    }}},
}


def parse_tolerances(items) -> dict:
    tol = {k: parse_decimal(v) for k, v in DEFAULT_TOLERANCES.items()}
    for item in items:
        if "=" not in item:
            raise EOError("usage", f"--tolerance {item!r}: write kind=value, e.g. angle=0.1")
        k, v = item.split("=", 1)
        if k not in tol:
            raise EOError("usage", f"--tolerance {k!r}: kinds are {', '.join(tol)}")
        tol[k] = parse_decimal(v, f"--tolerance {k}")
        if tol[k] < 0:
            raise EOError("out-of-range", f"--tolerance {k}: must not be negative")
    return tol


def angle_radians(text, field: str) -> mpmath.mpf:
    """A student's angle: DMS text or decimal degrees (decimal comma accepted), in radians."""
    if not isinstance(text, str):
        raise EOError("bad-case", f"{field}: expected text, got {type(text).__name__}")
    t = text.strip().replace("−", "-")
    if any(ch in t for ch in "°'\"′″ ") or "d" in t:
        return to_mpf(parse_dms(t, field)) * mp.pi / 180
    return to_mpf(parse_decimal(t, field)) * mp.pi / 180


def number(text, field: str) -> mpmath.mpf:
    """A student's decimal (a decimal comma and the minus sign − accepted)."""
    return to_mpf(parse_decimal(text.replace("−", "-") if isinstance(text, str) else text, field))


def quarter_of(text, field: str) -> str:
    t = str(text).strip().upper().split()[0] if str(text).strip() else ""
    t = {"1": "I", "2": "II", "3": "III", "4": "IV"}.get(t, t)
    if t not in ("I", "II", "III", "IV"):
        raise EOError("bad-case", f"{field}: {text!r} is not a quarter (I–IV)")
    return t


def _arcsec(rad):
    return rad * 648000 / mp.pi


def _close_angle(a, b, tol_arcsec) -> bool:
    d = (a - b) % (2 * mp.pi)
    d = min(d, 2 * mp.pi - d)
    return _arcsec(d) <= tol_arcsec


# --- the tacheometer chain, replayed ---------------------------------------------------------

def _chain_causes(name, student, expected, kind, carried, tol) -> str | None:
    """The likely cause of a wrong chain value (a message key), or None."""
    t_ang = to_mpf(tol["angle"])
    if kind == "ang":
        # radians written as degrees
        if abs(student * 180 / mp.pi - expected) <= mpmath.mpf(10) ** -4 * (1 + abs(expected)):
            return "cause.rad_as_deg"
        if name in ("gamma_Y", "direction") and "rhumb" in carried:
            r = carried["rhumb"]
            for formula, value in (("r", r), ("180° − r", mp.pi - r), ("180° + r", mp.pi + r), ("360° − r", 2 * mp.pi - r)):
                if _close_angle(student, value, t_ang):
                    return "cause.quarter"
            if _close_angle(student, expected + mp.pi, t_ang):
                return "cause.quarter"
        if name == "gamma_YV" and _close_angle(student + 2 * mp.pi, expected, t_ang) and student < 0:
            return "cause.reduce"
        if name == "omega" and "nu" in carried and _close_angle(student, 2 * carried["nu"] - expected, t_ang):
            return "cause.sign_correction"
        if _close_angle(student, -expected, t_ang):
            return "cause.sign"
        return None
    t_len = to_mpf(tol["length"])
    if name == "l" and "lambda" in carried and abs(carried["lambda"] - 1) > mpmath.mpf(10) ** -9:
        if abs(student - expected / carried["lambda"]) <= t_len:
            return "cause.unnormalised"
    if name in ("X_N", "Y_N", "Z_N") and "lambda" in carried and abs(carried["lambda"] - 1) > mpmath.mpf(10) ** -9:
        i = "XYZ".index(name[0])
        S, coef, l = carried[f"{name[0]}_S"], carried["ABC"[i]], carried["l"]
        if abs(student - (S - coef * l)) <= t_len:
            return "cause.unnormalised"
    if name in ("X_N", "Y_N", "Z_N"):
        i = "XYZ".index(name[0])
        S, coef, l, lam = carried[f"{name[0]}_S"], carried["ABC"[i]], carried["l"], carried.get("lambda", 1)
        if abs(student - (S + coef * lam * l)) <= t_len:
            return "cause.sign"
    if abs(student + expected) <= t_len and abs(expected) > t_len:
        return "cause.sign"
    return None


def check_chain(problem: dict, answers: dict, tol: dict) -> list[dict]:
    from . import casefile
    from .steps import Chain, Rounding, tacheometer_chain

    case = casefile.tacheometer_case(problem["case"])
    rows, carried, exact = [], {}, {}

    def record(name, value, kind, places):
        exact.setdefault(name, value)
        return value

    with working_precision(50):
        tacheometer_chain(case, Chain(Rounding("none"), record))
        # a plane written with other than unit-normal coefficients (e.g. D = 1) is the same plane:
        # the coefficients are judged up to their common factor, and (2)–(3) must then divide by |n|
        scale = _plane_scale(answers, exact, tol)

    def take(name, value, kind, places):
        given = answers.get(name)
        if given is None or kind not in KIND_OF:
            carried[name] = value
            return value
        field = f"answers.{name}"
        student = angle_radians(given, field) if kind == "ang" else number(given, field)
        limit = to_mpf(tol[KIND_OF[kind]])
        if name in "ABCD" and scale is not None:
            value = value * scale
            exact[name] = value
            limit = limit * abs(scale)
        # right when it follows from the student's own previous figures, or when it is the exact value
        # (a correctly rounded answer whose inputs were rounded too)
        if kind == "ang":
            ok = _close_angle(student, value, limit) or _close_angle(student, exact[name], limit)
        else:
            ok = abs(student - value) <= limit or abs(student - exact[name]) <= limit
        rows.append({"name": name, "given": given, "expected": _show(value, name), "ok": bool(ok),
                     "replayed": value != exact[name],
                     "cause": None if ok else _chain_causes(name, student, value, kind, carried, tol)})
        # a figure the next formula cannot take (l ≤ 0 puts S on or behind the plane, a zero increment leaves
        # (4) without a direction): it is marked, and the replay goes on from the computed value
        if (name == "l" and student <= 0) or (name in ("dX", "dY") and student == 0):
            student = value
        carried[name] = student
        return student

    def note(name, value):
        if name in answers:
            ok = quarter_of(answers[name], f"answers.{name}") == value
            rows.append({"name": name, "given": answers[name], "expected": value, "ok": ok,
                         "cause": None if ok else "cause.quarter"})

    with working_precision(50):
        tacheometer_chain(case, Chain(Rounding("none"), take, note))
    return rows


def _plane_scale(answers: dict, exact: dict, tol: dict):
    """The common factor k of the student's A, B, C, D and the unit-normal plane, when all four are given
    and proportional within the tolerances (None otherwise)."""
    if not all(k in answers for k in "ABCD") or exact["D"] == 0:
        return None
    given = {k: number(answers[k], f"answers.{k}") for k in "ABCD"}
    k = given["D"] / exact["D"]
    if k == 0:
        return None
    ok = all(abs(given[c] - k * exact[c]) <= to_mpf(tol["coef"]) * abs(k) for c in "ABC")
    return k if ok else None


def _show(value, name) -> str:
    """A chain value at the key's precision (reference.exercise.CHAIN_ANSWERS)."""
    from .angles import format_dms
    from .precision import fraction_of, fraction_text

    kind, places = CHAIN_ANSWERS[name]
    if kind == "ang":
        return format_dms(fraction_of(value * 180 / mp.pi), places, normalise=True)
    return fraction_text(fraction_of(value), -places)


# --- problems judged against the key ----------------------------------------------------------

def check_against_key(problem: dict, answers: dict, tol: dict) -> list[dict]:
    kind = problem["kind"]
    rows = []
    for name in problem["ask"]:
        if name not in answers:
            continue
        given = answers[name]
        exact = problem["exact"][name]
        field = f"answers.{name}"
        with working_precision(50):
            if name == "quarter":
                ok = quarter_of(given, field) == exact
                cause = None if ok else "cause.quarter"
            elif _is_angle(kind, name):
                student = angle_radians(given, field)
                expected = to_mpf(parse_decimal(exact)) * mp.pi / 180
                if name == "rad":
                    student, expected = number(given, field), to_mpf(parse_decimal(exact))
                    ok = abs(student - expected) <= mpmath.mpf(10) ** -7
                else:
                    ok = _close_angle(student, expected, to_mpf(tol["angle"]))
                cause = None if ok else _key_cause(problem, name, given, tol)
            else:
                student = number(given, field)
                if kind == "resection" and name == "sigma0":   # the sheet asks σ0 in µm, the oracle gives mm
                    student = student / 1000
                expected = to_mpf(parse_decimal(exact))
                limit = to_mpf(tol[_kind_tol(kind, name)])
                ok = abs(student - expected) <= limit
                cause = None if ok else _key_cause(problem, name, given, tol)
        rows.append({"name": name, "given": given, "expected": problem["key"][name], "ok": bool(ok), "cause": cause})
    return rows


def _is_angle(kind, name) -> bool:
    return kind in ("rotation-matrix", "direction") and name != "quarter" or \
        (kind == "resection" and not name.endswith("_S") and name != "sigma0") or (kind == "dms" and name == "deg")


def _kind_tol(kind, name) -> str:
    if kind == "rotation-angles":
        return "matrix"
    if kind == "projection":
        return "image" if name[0] in "xy" else "length"
    if kind == "resection" and name == "sigma0":
        return "image"
    return "length"


def _exact_value(problem: dict, name: str):
    """``exact[name]`` as a number, or None when the key has no decimal there (the cause that needs it is skipped)."""
    value = problem["exact"].get(name)
    if not isinstance(value, str):
        return None
    try:
        return to_mpf(parse_decimal(value))
    except EOError:
        return None


def _key_cause(problem: dict, name: str, given: str, tol: dict) -> str | None:
    """The likely cause of a wrong answer judged against the key (a message key), or None.  A cause whose
    data the key lacks, or whose variant the geometry cannot take (a point behind the camera, a matrix too far
    from a rotation), is skipped: it is not named, and the answer stays wrong."""
    kind = problem["kind"]
    rhumb = _exact_value(problem, "rhumb")
    if kind == "direction" and name == "direction" and rhumb is not None:
        r = rhumb * mp.pi / 180
        student = angle_radians(given, name)
        for value in (r, mp.pi - r, mp.pi + r, 2 * mp.pi - r):
            if _close_angle(student, value, to_mpf(tol["angle"])):
                return "cause.quarter"
    expected = _exact_value(problem, name)
    if _is_angle(kind, name) and expected is not None:
        student, expected_rad = angle_radians(given, name), expected * mp.pi / 180
        if abs(student * 180 / mp.pi - expected_rad) <= mpmath.mpf(10) ** -4 * (1 + abs(expected_rad)):
            return "cause.rad_as_deg"
    deg = _exact_value(problem, "deg")
    if kind == "dms" and name == "rad" and deg is not None:
        if abs(number(given, name) - deg) <= mpmath.mpf(10) ** -6:
            return "cause.deg_as_rad"
    finders = {"rotation-angles": (_matrix_cause, number), "rotation-matrix": (_angles_transposed, angle_radians),
               "projection": (_projection_cause, number)}
    if kind not in finders:
        return None
    finder, read = finders[kind]
    try:
        return finder(problem, name, read(given, name), tol)
    except EOError:
        return None


def _matrix_cause(problem, name, student, tol):
    from . import rotation

    i, j = "abc".index(name[0]), int(name[1]) - 1
    angles = [parse_angle(a, "dms") for a in problem["case"]["angles"]]
    M = rotation.matrix_from_angles("lecture-first-system", [a.radians() for a in angles])
    limit = to_mpf(tol["matrix"])
    if abs(student - M[j][i]) <= limit and abs(M[i][j] - M[j][i]) > limit:
        return "cause.transposed"
    as_rad = rotation.matrix_from_angles("lecture-first-system", [to_mpf(a.degrees()) for a in angles])
    if abs(student - as_rad[i][j]) <= limit:
        return "cause.deg_as_rad"
    return None


def _angles_transposed(problem, name, student, tol):
    from . import rotation

    entries = [to_mpf(parse_decimal(v)) for v in problem["case"]["matrix"]]
    Mt = [[entries[3 * j + i] for j in range(3)] for i in range(3)]
    R, _ = rotation.nearest_rotation(Mt, mpmath.mpf(10) ** -6)
    s = rotation.angles_from_matrix("lecture-first-system", R).solutions[0]
    k = ("alpha", "omega", "kappa").index(name)
    return "cause.transposed" if _close_angle(student, s[k], to_mpf(tol["angle"])) else None


def _projection_cause(problem, name, student, tol):
    from . import project

    base, pid = name.split("_", 1)
    case = project.read_case(problem["case"])
    limit = to_mpf(tol["image"] if base in "xy" else tol["length"])
    R = project.object_rotation(case)
    variants = {"cause.transposed": [[R[j][i] for j in range(3)] for i in range(3)]}
    import dataclasses  # noqa: F401
    from . import rotation

    variants["cause.deg_as_rad"] = project.object_rotation({**case, "angles": [_AsRadians(a) for a in case["angles"]]})
    if base in "xy":
        P = dict(case["objects"])[pid]
        x, y, _, _ = project.forward_one(case, R, P)
        value = x if base == "x" else y
        origin = to_mpf(case["x0"] if base == "x" else case["y0"])
        if abs((student - origin) + (value - origin)) <= limit and abs(value - origin) > limit:
            return "cause.sign_f"
        for cause, RR in variants.items():
            xv, yv, _, _ = project.forward_one(case, RR, P)
            if abs(student - (xv if base == "x" else yv)) <= limit:
                return cause
        return None
    xy, plane = next((xy, pl) for i, xy, pl in case["images"] if i == pid)
    k = "XYZ".index(base)
    flipped = {**case, "f": -case["f"]}
    try:
        P, _, _, _ = project.inverse_one(flipped, R, xy, plane)
        if abs(student - P[k]) <= limit:
            return "cause.sign_f"
    except EOError:
        pass
    for cause, RR in variants.items():
        try:
            P, _, _, _ = project.inverse_one(case, RR, xy, plane)
        except EOError:
            continue
        if abs(student - P[k]) <= limit:
            return cause
    del rotation
    return None


class _AsRadians:
    """An angle whose degree number is taken for radians (the classic calculator slip)."""

    def __init__(self, angle):
        self.angle = angle

    def radians(self):
        return to_mpf(self.angle.degrees())


# --- the command -----------------------------------------------------------------------------

def _plain(name: str) -> str:
    """An answer's name as compared: no spaces, an ASCII hyphen read as the sheet's minus (``r_(S-N)``)."""
    return "".join(str(name).split()).replace("-", "−")


def answer_names(problem: dict) -> dict[str, str]:
    """Every name an answer may go by, plain (:func:`_plain`), → the key's own name: the key's
    (``rhumb``, ``quarter``, ``dX``) and the sheet's in either language (``r_(S−N)``, ``четверть``,
    ``ΔX^(S−N)``; ``σ0`` for ``σ0, мкм``)."""
    from .catalogue import LANGUAGES

    names = {}
    for n in problem["ask"]:
        shown = [n] + [Catalogue(lang).sym(n) for lang in LANGUAGES]
        for text in shown + [t.split(",")[0] for t in shown]:
            if names.setdefault(_plain(text), n) != n:
                raise EOError("bad-case", f"--key: not an exercise key: problem {problem['id']!r}: the asked "
                                          f"{names[_plain(text)]!r} and {n!r} share the sheet name {text!r}")
    return names


def _by_key_names(problem: dict, given: dict, cat: Catalogue) -> dict:
    """The student's answers under the key's names; an unknown or repeated name is refused (bad-case)."""
    names = answer_names(problem)
    out, unknown = {}, []
    for name, value in given.items():
        n = names.get(_plain(name))
        if n is None:
            unknown.append(name)
        elif n in out:
            raise EOError("bad-case", f"--answers: problem {problem['id']!r}: {name} is given twice (as another name too)")
        else:
            out[n] = value
    if unknown:
        sheet = ", ".join(cat.sym(n) for n in problem["ask"])
        raise EOError("bad-case", f"--answers: problem {problem['id']!r}: {', '.join(unknown)} not asked; "
                                  f"the names on the sheet: {sheet}")
    return out


def _json_kind(value) -> str:
    """How a JSON value is spelled in a message: null, true, a list, an object."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "a list"
    return "an object" if isinstance(value, dict) else type(value).__name__


def validate_key(key) -> None:
    """``bad-case`` naming what is wrong when ``key`` is not an exercise key (:data:`KEY_SCHEMA`, and every
    asked name with its key and exact value, and every exact value a cause-finder reads as a decimal, or a
    quarter I–IV); ``number-syntax`` or ``too-large`` naming the exact value that is not a decimal."""
    from . import casefile

    if not isinstance(key, dict) or "problems" not in key:
        raise EOError("bad-case", "--key: not an exercise key (no problems)")
    try:
        casefile.validate(key, KEY_SCHEMA)
    except EOError as exc:
        raise EOError("bad-case", f"--key: not an exercise key: {exc.message}") from None
    ids = set()
    for i, p in enumerate(key["problems"]):
        if p["id"] in ids:
            raise EOError("bad-case", f"--key: not an exercise key: problems[{i}]: id {p['id']!r} is repeated")
        ids.add(p["id"])
        _validate_problem(p, f"problems[{i}]")


def _validate_problem(p: dict, where: str) -> None:
    """One problem of a key past :data:`KEY_SCHEMA`: what its judging and its cause-finders read is there."""
    from . import casefile

    bad = f"--key: not an exercise key: {where}"
    for n in p["ask"]:
        if n not in p["key"] or n not in p["exact"]:
            raise EOError("bad-case", f"{bad}: the asked {n!r} has no key and exact value")
        if not isinstance(p["exact"][n], str):
            raise EOError("bad-case", f"{bad}.exact.{n}: expected {'text' if n == 'quarter' else 'a decimal string'}, "
                                      f"got {_json_kind(p['exact'][n])}")
    answer_names(p)                        # two asked names with one sheet name: bad-case
    if p["kind"] == "projection":
        _validate_projection_names(p, bad)
    if p["kind"] == "rotation-angles":     # the cause-finders read the case's angles and matrix
        for k, a in enumerate(p["case"]["angles"]):
            parse_angle(a, "dms", f"--key: {where}.case.angles[{k}]")
    if p["kind"] == "rotation-matrix":
        for k, v in enumerate(p["case"]["matrix"]):
            parse_decimal(v, f"--key: {where}.case.matrix[{k}]")
    if p["kind"] == "tacheometer":         # the chain is judged from its case, not from ``exact``
        casefile.tacheometer_case(p["case"])
        return
    read = {n: n for n in p["ask"]}
    read.update({EXACT_ALSO_READ[p["kind"], n]: n for n in p["ask"] if (p["kind"], n) in EXACT_ALSO_READ})
    for n, asked in read.items():
        value = p["exact"].get(n)
        if not isinstance(value, str):
            said = "missing" if n not in p["exact"] else f"got {_json_kind(value)}"
            raise EOError("bad-case", f"{bad}.exact.{n}: expected a decimal string (judging {asked!r} reads it), "
                                      f"{said}")
        if n == "quarter":
            if value not in ("I", "II", "III", "IV") or p["key"][n] != value:
                raise EOError("bad-case", f"{bad}.exact.quarter: {value!r} is not a quarter I–IV equal to "
                                          f"key.quarter {p['key'][n]!r}")
        else:
            parse_decimal(value, f"--key: {where}.exact.{n}")


def _validate_projection_names(p: dict, bad: str) -> None:
    """A projection asks x_/y_ of its case's object points and X_/Y_/Z_ of its image points."""
    from . import project

    case = project.read_case(p["case"])
    objects, images = {i for i, _ in case["objects"]}, {i for i, _, _ in case["images"]}
    ids = {"x": objects, "y": objects, "X": images, "Y": images, "Z": images}
    for n in p["ask"]:
        if n[2:] not in ids[n[0]]:
            points = "object_points" if n[0] in "xy" else "image_points"
            raise EOError("bad-case", f"{bad}: the asked {n!r} names no point of case.{points}")


def _answer_text(value, pid: str, name: str):
    """A given answer: JSON text or a number (kept as its text); anything else is refused."""
    if isinstance(value, str):
        return value
    what = _json_kind(value)
    hint = "; leave an unanswered name out" if value is None else ""
    raise EOError("bad-case", f"--answers: problem {pid!r}: {name}: expected text or a number, got {what}{hint}")


def check(key: dict, answers: dict, tol: dict, lang: str = "en") -> list[dict]:
    validate_key(key)
    given = answers.get("problems") if isinstance(answers, dict) else None
    if not isinstance(given, dict):
        raise EOError("bad-case", "--answers: expected {\"problems\": {\"<id>\": {\"<name>\": \"<value>\"}}}")
    out = []
    by_id = {p["id"]: p for p in key["problems"]}
    for pid, ans in given.items():
        if pid not in by_id:
            raise EOError("bad-case", f"--answers: problem {pid!r} is not in the key")
        if not isinstance(ans, dict):
            raise EOError("bad-case", f"--answers: problem {pid!r}: expected an object of answers")
        p = by_id[pid]
        ans = _by_key_names(p, {n: _answer_text(v, pid, n) for n, v in ans.items()}, Catalogue(lang))
        rows = check_chain(p, ans, tol) if p["kind"] == "tacheometer" else check_against_key(p, ans, tol)
        first = next((r for r in rows if not r["ok"]), None)
        # a problem with no answer is not passed: a blank sheet must not read as a full pass
        out.append({"problem": pid, "steps": rows, "first_wrong": first["name"] if first else None,
                    "cause": first["cause"] if first else None, "passed": bool(rows) and first is None,
                    "answered": len(rows), "asked": len(p["ask"])})
    return out


def command(args):
    from . import casefile
    from .cli import _Exit

    key = casefile.read_json(args.key)
    answers = casefile.read_json(args.answers)
    tol = parse_tolerances(args.tolerance)
    cat = Catalogue(args.lang)
    results = check(key, answers, tol, args.lang)
    lines = [] if results else [cat.t("check.no_answers")]
    for res in results:
        lines.append(cat.t("check.problem", id=res["problem"]))
        for r in res["steps"]:
            verdict = "check.ok" if r["ok"] else "check.wrong_replayed" if r.get("replayed") else "check.wrong"
            lines.append("  " + cat.t(verdict, name=cat.sym(r["name"]), given=r["given"],
                                      expected=localise(cat, r["expected"])))
        if res["first_wrong"]:
            lines.append("  " + cat.t("check.first", name=cat.sym(res["first_wrong"])))
            if res["cause"]:
                lines.append("  " + cat.t("check.cause", cause=cat.t(res["cause"])))
        elif not res["steps"]:
            lines.append("  " + cat.t("check.no_answers"))
        else:
            lines.append("  " + cat.t("check.passed", n=res["answered"], asked=res["asked"]))
    for res in results:
        if res["cause"]:
            res["cause_text"] = cat.t(res["cause"])
    # nothing answered at all, or a wrong step: 1 (docs/coursework.md)
    status = 0 if results and all(r["passed"] for r in results) else 1
    raise _Exit(status, {"results": results, "answered": sum(r["answered"] for r in results),
                         "tolerances": {k: str(v) for k, v in tol.items()}}, "\n".join(lines))
