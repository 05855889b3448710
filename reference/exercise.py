"""``eo-reference exercise``: problem sheets and answer keys, reproducible from a seed.

Conventions
-----------
* Topics (:data:`TOPICS`): ``dms`` (DMS and direction angles from increments, paper (4)),
  ``plane`` (façade plane and nadir, paper (1)–(3)), ``tacheometer`` (the whole chain (1)–(8)),
  ``rotation`` (matrix from angles and angles back, lecture Q2, Q9), ``collinearity`` (object →
  image and image → object on a plane, lecture Q5), ``resection`` (Gauss–Newton and separate
  determination, lecture Q7–Q9).
* Geometry is realistic and drawn with integer arithmetic from ``random.Random(f"{seed}/{topic}/{variant}")``:
  façades 10–60 m from the station with a few mm of roughness and a slight lean, calibration
  offsets and angles of the paper's size, aerial poses with image noise of a few µm and start
  values of GNSS/INS size (10–20 cm, 3–4′, lecture Q7).  All data are decimal text.
* Every key value is computed by the oracle (reference.tacheometer, angles, rotation, project,
  resection), certified, and shown rounded for a hand computation; the certified text is kept in
  the key's ``exact``.  Each problem carries its ``case`` and ``solve`` (the command line that
  solves it, filled with the problem's values so that it runs as printed), so a key can be
  re-derived independently; the :data:`CASE_FILE_KINDS` read their case from a file (the key's ``file``),
  the rotation and dms problems have their data on the command line and no file.
* Files written to ``--out`` (a folder, created with its parents if missing): ``<topic>-v<k>-sheet.<md|json>``,
  ``<topic>-v<k>-key.<md|json>`` and ``<topic>-v<k>-p<n>.json`` (the case files).
"""

from __future__ import annotations

import random
from fractions import Fraction
from pathlib import Path

import mpmath
from mpmath import mp

from .angles import direction_from_increments, format_dms, parse_dms
from .catalogue import Catalogue
from .errors import EOError
from .output import check_output_path, dumps, render, write_atomic
from .precision import certify, fraction_of, fraction_text, to_mpf, working_precision

TOPICS = ("dms", "plane", "tacheometer", "rotation", "collinearity", "resection")
#: how each answer is shown on a key: (kind, decimals); kinds: len (m), coef, ang (seconds' decimals), img (mm), text
CHAIN_ANSWERS = {
    "A": ("coef", 7), "B": ("coef", 7), "C": ("coef", 7), "D": ("len", 5), "X_S": ("len", 6), "Y_S": ("len", 6),
    "Z_S": ("len", 6), "l": ("len", 4), "X_N": ("len", 4), "Y_N": ("len", 4), "Z_N": ("len", 4), "dX": ("len", 4),
    "dY": ("len", 4), "rhumb": ("ang", 1), "quarter": ("text", 0), "gamma_Y": ("ang", 1), "gamma_YV": ("ang", 1),
    "alpha": ("ang", 1), "nu": ("ang", 1), "omega": ("ang", 1), "kappa": ("ang", 1),
}
#: the problem kinds solved from a case file (``<topic>-v<k>-p<n>.json``); rotation and dms problems have none
CASE_FILE_KINDS = ("tacheometer", "projection", "resection")
PLANE_NAMES = ("A", "B", "C", "D", "X_S", "Y_S", "Z_S", "l", "X_N", "Y_N", "Z_N")


def _dec(q: Fraction, places: int) -> str:
    return fraction_text(q, -places)


def _mm(r: random.Random, lo: int, hi: int) -> Fraction:
    return Fraction(r.randint(lo, hi), 1000)


def _angle_text(degrees: Fraction, places: int = 1) -> str:
    return format_dms(degrees, places)


def _arg(degrees: Fraction) -> str:
    """An angle as a shell word of a solution command: DMS with the primes ′ ″, which need no quoting."""
    return format_dms(degrees, 1).replace("'", "′").replace('"', "″")


def _rand_angle(r: random.Random, lo_deg: int, hi_deg: int) -> Fraction:
    """An angle to 0.1″ in [lo, hi] degrees."""
    tenths = r.randint(lo_deg * 36000, hi_deg * 36000)
    return Fraction(tenths, 36000)


# --- generators -----------------------------------------------------------------------------

def tacheometer_case(r: random.Random) -> dict:
    """A façade 10–60 m away, five control points with mm roughness, paper-sized calibration."""
    d = r.randint(10, 60)
    theta = _rand_angle(r, 0, 359)                         # direction angle of the façade normal, station → façade
    lean = Fraction(r.randint(-5, 5), 1000)
    with working_precision(40):
        t = to_mpf(theta) * mp.pi / 180
        n = (mpmath.cos(t), mpmath.sin(t))
        along = (-n[1], n[0])
        points = []
        for k in range(5):
            s = to_mpf(_mm(r, -15000, 15000))
            h = to_mpf(_mm(r, 500, 10000))
            rough = to_mpf(_mm(r, -5, 5))
            off = d + rough + h * to_mpf(lean)
            xyz = (off * n[0] + s * along[0], off * n[1] + s * along[1], h)
            points.append({"id": str(100 + k), "xyz": [_dec(fraction_of(v), 3) for v in xyz]})
    gamma = (theta + _rand_angle(r, -25, 25)) % 360
    nu = _rand_angle(r, -5, 20)
    return {
        "kind": "tacheometer", "control_points": points, "station": ["0", "0", "0"],
        "camera_offset": [_dec(Fraction(60000 + r.randint(-5000, 5000), 10**6), 6),
                          _dec(Fraction(16000 + r.randint(-5000, 5000), 10**6), 6),
                          _dec(Fraction(55000 + r.randint(-5000, 5000), 10**6), 6)],
        "camera_centre": None,
        "horizontal_angle": _angle_text(gamma), "zenith_distance": _angle_text(90 - nu), "zenith_place": "90°",
        "calibration": {k: _angle_text(_rand_angle(r, 0, 0) + Fraction(r.randint(0, 30 * 600), 36000))
                        for k in ("d_alpha", "d_omega", "d_kappa")},
        "model": "additive",
    }


def _aerial_pose(r: random.Random) -> dict:
    return {"f": _dec(Fraction(r.randint(7000, 21000), 100), 2),
            "position": [str(r.randint(0, 5000)), str(r.randint(0, 5000)), str(r.randint(800, 2500))],
            "angles": [_angle_text(_rand_angle(r, -3, 3)), _angle_text(_rand_angle(r, -3, 3)), _angle_text(_rand_angle(r, 0, 359))]}


def _pose_case(pose: dict) -> dict:
    from . import project

    return project.read_case({"kind": "projection", "convention": "lecture-first-system", "camera": {"f": pose["f"]},
                              "pose": {"position": pose["position"], "angles": pose["angles"]}, "angle_unit": "dms"})


def _ground_points(r: random.Random, pose: dict, count: int, grid: bool) -> list[tuple[str, list[str]]]:
    """Object points seen near chosen image positions (spread over the frame), rounded to 1 cm."""
    from . import project

    case = _pose_case(pose)
    out = []
    with working_precision(40):
        R = project.object_rotation(case)
        for k in range(count):
            if grid:
                x = (k % 3 - 1) * 70 + _mm(r, -15000, 15000)
                y = (k // 3 * 2 - 1) * 60 + _mm(r, -15000, 15000)
            else:
                x, y = _mm(r, -90000, 90000), _mm(r, -90000, 90000)
            P, _, _, _ = project.inverse_one(case, R, (x, y), Fraction(r.randint(0, 200)))
            out.append((str(k + 1), [_dec(fraction_of(v), 2) for v in P]))
    return out


def collinearity_case(r: random.Random) -> dict:
    pose = _aerial_pose(r)
    objects = _ground_points(r, pose, 2, grid=False)
    images = [{"id": f"{chr(97 + k)}", "xy": [_dec(_mm(r, -90000, 90000), 3), _dec(_mm(r, -90000, 90000), 3)],
               "plane": str(r.randint(0, 200))} for k in range(2)]
    return {"kind": "projection", "convention": "lecture-first-system", "camera": {"f": pose["f"], "x0": "0", "y0": "0"},
            "pose": {"position": pose["position"], "angles": pose["angles"]}, "angle_unit": "dms",
            "object_points": [{"id": pid, "xyz": xyz} for pid, xyz in objects], "image_points": images}


def resection_case(r: random.Random) -> dict:
    from . import project

    pose = _aerial_pose(r)
    objects = _ground_points(r, pose, 6, grid=True)
    case = _pose_case(pose)
    points = []
    with working_precision(40):
        R = project.object_rotation(case)
        for pid, xyz in objects:
            x, y, _, _ = project.forward_one(case, R, [Fraction(v) for v in xyz])
            points.append({"id": pid, "image": [_dec(fraction_of(x) + _mm(r, -3, 3), 3),
                                                _dec(fraction_of(y) + _mm(r, -3, 3), 3)], "object": xyz})
    sign = lambda: r.choice((-1, 1))  # noqa: E731
    start_pos = [_dec(Fraction(v) + sign() * Fraction(r.randint(10, 20), 100), 2) for v in pose["position"]]
    start_ang = [_angle_text(parse_dms(a) + sign() * Fraction(r.randint(3, 4), 60), 0) for a in pose["angles"]]
    return {"kind": "resection", "convention": "lecture-first-system", "camera": {"f": pose["f"], "x0": "0", "y0": "0"},
            "points": points, "initial": {"position": start_pos, "angles": start_ang}, "angle_unit": "dms",
            "image_unit": "mm", "object_unit": "m"}


# --- keys by the oracle ----------------------------------------------------------------------

def _show(value, kind: str, places: int) -> str:
    if kind == "text":
        return str(value)
    q = Fraction(value) if isinstance(value, str) else value
    if kind == "ang":
        return format_dms(q, places)
    return fraction_text(q, -places)


def chain_key(case: dict, names) -> tuple[dict, dict]:
    from . import casefile, tacheometer

    exact = render(certify(lambda: tacheometer.solve(casefile.tacheometer_case(case))))
    flat = {"A": exact["plane"]["A"], "B": exact["plane"]["B"], "C": exact["plane"]["C"], "D": exact["plane"]["D"],
            **{f"{k}_S": v for k, v in exact["camera_centre"].items()}, "l": exact["distance"],
            **{f"{k}_N": v for k, v in exact["nadir"].items()}, "dX": exact["increments"]["dX"],
            "dY": exact["increments"]["dY"], "quarter": exact["quarter"],
            **{k: exact[k]["deg"] for k in ("rhumb", "gamma_Y", "gamma_YV", "alpha", "nu", "omega", "kappa")}}
    key = {n: _show(flat[n], *CHAIN_ANSWERS[n]) for n in names}
    return key, {n: flat[n] for n in names}


def _problems(topic: str, r: random.Random) -> list[dict]:
    if topic in ("tacheometer", "plane"):
        case = tacheometer_case(r)
        names = tuple(CHAIN_ANSWERS) if topic == "tacheometer" else PLANE_NAMES
        key, exact = chain_key(case, names)
        return [{"id": "1", "kind": "tacheometer", "case": case, "ask": list(names), "key": key, "exact": exact,
                 "solve": "eo-reference solve tacheometer --input {file} --steps"}]
    if topic == "dms":
        out = []
        for k, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1))):
            dX, dY = sx * _mm(r, 1000, 60000), sy * _mm(r, 1000, 60000)
            exact = render(certify(lambda: _direction(dX, dY)))
            key = {"rhumb": format_dms(Fraction(exact["rhumb"]["deg"]), 1), "quarter": exact["quarter"],
                   "direction": format_dms(Fraction(exact["direction"]["deg"]), 1)}
            out.append({"id": str(k + 1), "kind": "direction", "case": {"dX": _dec(dX, 3), "dY": _dec(dY, 3)},
                        "ask": ["rhumb", "quarter", "direction"], "key": key,
                        "exact": {"rhumb": exact["rhumb"]["deg"], "quarter": exact["quarter"],
                                  "direction": exact["direction"]["deg"]},
                        "solve": f"python: eo_reference.angles.direction_from_increments(mpf('{_dec(dX, 3)}'), "
                                 f"mpf('{_dec(dY, 3)}'))"})
        a = _rand_angle(r, 0, 359)
        exact = render(certify(lambda: {"deg": to_mpf(a), "rad": to_mpf(a) * mp.pi / 180}))
        out.append({"id": "5", "kind": "dms", "case": {"angle": format_dms(a, 1)}, "ask": ["deg", "rad"],
                    "key": {"deg": _dec(a, 7), "rad": _dec(Fraction(exact["rad"]), 8)}, "exact": exact,
                    "solve": f"eo-reference rotation --convention sxyz --angles {_arg(a)} 0° 0° --unit dms --json",
                    "read": "angles.ai.deg, angles.ai.rad"})
        return out
    if topic == "rotation":
        angles = [_angle_text(_rand_angle(r, -5, 5)), _angle_text(_rand_angle(r, -5, 5)), _angle_text(_rand_angle(r, 0, 359))]
        m1 = _rotation_key("angles", angles)
        other = [_angle_text(_rand_angle(r, -5, 5)), _angle_text(_rand_angle(r, -5, 5)), _angle_text(_rand_angle(r, 0, 359))]
        M = _rotation_key("angles", other)["exact"]["matrix"]
        entries = [_dec(Fraction(v), 9) for row in M for v in row]
        m2 = _rotation_key("matrix", entries)
        return [{"id": "1", **m1, "case": {"convention": "lecture-first-system", "angles": angles, "unit": "dms"},
                 "solve": "eo-reference rotation --convention lecture-first-system --angles "
                          f"{' '.join(_arg(parse_dms(t)) for t in angles)} --unit dms --steps"},
                {"id": "2", **m2, "case": {"convention": "lecture-first-system", "matrix": entries, "tolerance": "1e-8"},
                 "solve": f"eo-reference rotation --convention lecture-first-system --matrix {' '.join(entries)} --tolerance 1e-8 --steps"}]
    if topic == "collinearity":
        from . import project

        case = collinearity_case(r)
        exact = render(certify(lambda: project.compute(project.read_case(case))))
        key, ask, ex = {}, [], {}
        for pid, xy in exact["image"].items():
            for k, v in xy.items():
                ask.append(f"{k}_{pid}")
                key[f"{k}_{pid}"] = _dec(Fraction(v), 4)
                ex[f"{k}_{pid}"] = v
        for pid, P in exact["object"].items():
            for k, v in P.items():
                if k == "Z":                   # the given plane of the image point: not asked
                    continue
                ask.append(f"{k}_{pid}")
                key[f"{k}_{pid}"] = _dec(Fraction(v), 3)
                ex[f"{k}_{pid}"] = v
        return [{"id": "1", "kind": "projection", "case": case, "ask": ask, "key": key, "exact": ex,
                 "solve": "eo-reference project --input {file} --steps"}]
    if topic == "resection":
        from . import casefile
        from .resection import resect_certified

        case = resection_case(r)
        out = []
        for k, method in enumerate(("gauss-newton", "separate")):
            d = resect_certified(casefile.resection_case(case), method)
            ex = {**{f"{a}_S": v for a, v in d["position"].items()}, **{a: v["deg"] for a, v in d["angles"].items()},
                  "sigma0": d["sigma0"]}
            key = {n: (_dec(Fraction(v), 3) if n.endswith("_S") else format_dms(Fraction(v), 1) if n != "sigma0"
                       else _dec(Fraction(v) * 1000, 2)) for n, v in ex.items()}
            out.append({"id": str(k + 1), "kind": "resection", "method": method, "case": case, "ask": list(ex),
                        "key": key, "exact": ex,
                        "solve": f"eo-reference resect --input {{file}} --method {method} --steps"})
        return out
    raise EOError("usage", f"unknown topic {topic!r}; use one of {', '.join(TOPICS)} or all")


def _direction(dX, dY):
    from .angles import angle_value

    d = direction_from_increments(to_mpf(dX), to_mpf(dY))
    return {"rhumb": angle_value(d.rhumb), "quarter": d.quarter, "direction": angle_value(d.direction)}


def _rotation_key(what: str, values) -> dict:
    from . import rotation
    from .angles import angle_value, parse_angle
    from .numbers import parse_decimal

    if what == "angles":
        angles = [parse_angle(a, "dms") for a in values]
        exact = render(certify(lambda: {"matrix": [list(row) for row in rotation.matrix_from_angles(
            "lecture-first-system", [a.radians() for a in angles])]}))
        key = {f"{'abc'[i]}{j + 1}": _dec(Fraction(exact["matrix"][i][j]), 7) for i in range(3) for j in range(3)}
        return {"kind": "rotation-angles", "ask": list(key), "key": key,
                "exact": {**{k: exact["matrix"][i][j] for k, (i, j) in zip(key, [(i, j) for i in range(3) for j in range(3)])},
                          "matrix": exact["matrix"]}}
    entries = [parse_decimal(v) for v in values]

    def compute():
        M = [[to_mpf(entries[3 * i + j]) for j in range(3)] for i in range(3)]
        R, _ = rotation.nearest_rotation(M, to_mpf(Fraction(1, 10**8)))
        s = rotation.angles_from_matrix("lecture-first-system", R).solutions[0]
        return {n: angle_value(a) for n, a in zip(("alpha", "omega", "kappa"), s)}
    exact = render(certify(compute))
    return {"kind": "rotation-matrix", "ask": ["alpha", "omega", "kappa"],
            "key": {n: format_dms(Fraction(exact[n]["deg"]), 1) for n in ("alpha", "omega", "kappa")},
            "exact": {n: exact[n]["deg"] for n in ("alpha", "omega", "kappa")}}


# --- sheets ----------------------------------------------------------------------------------

def generate(topic: str, seed: int, variant: int) -> dict:
    r = random.Random(f"{seed}/{topic}/{variant}")
    return {"topic": topic, "seed": seed, "variant": variant, "problems": _problems(topic, r)}


def _given_lines(cat: Catalogue, p: dict, topic: str) -> list[str]:
    """The data a problem states: only what its "Find" list needs (the ``plane`` topic, paper (1)–(3),
    needs no angular calibration)."""
    c = p["case"]
    if p["kind"] == "tacheometer":
        lines = [cat.t("ex.points")] + [f"  {q['id']}: " + "; ".join(cat.point(v) for v in q["xyz"]) for q in c["control_points"]]
        lines.append(cat.t("ex.offset", v="; ".join(cat.point(v) for v in c["camera_offset"])))
        lines.append(cat.t("ex.readings", g=_seed(cat, c["horizontal_angle"]), t=_seed(cat, c["zenith_distance"]),
                           mz=c["zenith_place"]))
        if topic != "plane":
            lines.append(cat.t("ex.calibration", **{k: _seed(cat, v) for k, v in c["calibration"].items()}))
        return lines
    if p["kind"] == "direction":
        return [cat.t("ex.increments", dX=cat.point(c["dX"]), dY=cat.point(c["dY"]))]
    if p["kind"] == "dms":
        return [cat.t("ex.angle", a=_seed(cat, c["angle"]))]
    if p["kind"] == "rotation-angles":
        return [cat.t("ex.rot_angles", a=", ".join(_seed(cat, a) for a in c["angles"]))]
    if p["kind"] == "rotation-matrix":
        m = c["matrix"]
        return [cat.t("ex.rot_matrix")] + ["  " + "  ".join(cat.point(v) for v in m[3 * i:3 * i + 3]) for i in range(3)]
    if p["kind"] == "projection":
        lines = [cat.t("ex.pose", f=cat.point(c["camera"]["f"]), S="; ".join(c["pose"]["position"]),
                       a=", ".join(_seed(cat, a) for a in c["pose"]["angles"]))]
        lines += [cat.t("ex.object_point", id=q["id"], xyz="; ".join(cat.point(v) for v in q["xyz"])) for q in c["object_points"]]
        lines += [cat.t("ex.image_point", id=q["id"], xy="; ".join(cat.point(v) for v in q["xy"]), z=q["plane"])
                  for q in c["image_points"]]
        return lines
    lines = [cat.t("ex.camera", f=cat.point(c["camera"]["f"]), method=cat.t("method." + p["method"]))]
    lines += [f"  {q['id']}: x, y = {'; '.join(cat.point(v) for v in q['image'])} {cat.t('unit.mm')}; X, Y, Z = "
              f"{'; '.join(cat.point(v) for v in q['object'])} {cat.t('unit.m')}" for q in c["points"]]
    lines.append(cat.t("ex.start", S="; ".join(cat.point(v) for v in c["initial"]["position"]),
                       a=", ".join(_seed(cat, a) for a in c["initial"]["angles"])))
    return lines


def _seed(cat: Catalogue, text: str) -> str:
    return cat.dms(parse_dms(text), _places_of(text)) if any(ch in text for ch in "\"'") else text


def _places_of(text: str) -> int:
    from .paper import _places

    return _places(text)


def sheet_markdown(sheet: dict, cat: Catalogue, with_key: bool) -> str:
    head = cat.t("ex.key_title" if with_key else "ex.sheet_title", topic=cat.t(f"ex.topic.{sheet['topic']}"),
                 v=sheet["variant"], seed=sheet["seed"])
    lines = [f"# {head}", ""]
    for p in sheet["problems"]:
        task = "plane" if sheet["topic"] == "plane" else p["kind"]
        lines += [f"## {cat.t('ex.problem', id=p['id'])}", "", cat.t(f"ex.task.{task}"), ""]
        lines += [f"    {line}" for line in _given_lines(cat, p, sheet["topic"])]
        lines += ["", cat.t("ex.find"), ""]
        for n in p["ask"]:
            value = localise(cat, p["key"][n]) if with_key else "…"
            lines.append(f"- {cat.sym(n)} = {value}")
        if with_key:
            lines += ["", _solution_line(cat, p)]
        lines.append("")
    return "\n".join(lines)


def _solution_line(cat: Catalogue, p: dict) -> str:
    """How a key names the solution: the command (with ``--lang`` of the sheet where it prints ``--steps``, the
    worked solution to show), or the Python call of paper (4), whose angles are in radians."""
    cmd = p["solve"]
    if p["kind"] == "direction":
        return cat.t("ex.solve_python", cmd=cmd)
    if "--steps" in cmd and cat.lang != "en":
        cmd += f" --lang {cat.lang}"
    return cat.t("ex.solve_read", cmd=cmd, read=p["read"]) if "read" in p else cat.t("ex.solve", cmd=cmd)


def localise(cat: Catalogue, text: str) -> str:
    """A key's value as the language shows it: Russian DMS in the seeds' style (``342°41'46",16``),
    quarters as ``III четверть``, a decimal comma; English unchanged."""
    if cat.lang != "ru":
        return text
    if '"' in text:
        return cat.dms(parse_dms(text), _places_of(text))
    if text in ("I", "II", "III", "IV"):
        return cat.quarter(text)
    return cat.point(text)


def _make_folder(out: Path) -> None:
    """``--out``: an existing folder, or one created here with its parents; a file there stays refused."""
    try:      # (a name the file system refuses, e.g. too long, raises from exists() too)
        if out.exists() and not out.is_dir():
            raise EOError("output-path", f"--out {out}: exists and is not a folder")
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise EOError("output-path", f"--out {out}: cannot create the folder ({exc.strerror or exc})") from None


def command(args) -> tuple[dict, str]:
    topics = TOPICS if args.topic == "all" else tuple(t.strip() for t in args.topic.split(","))
    for t in topics:
        if t not in TOPICS:
            raise EOError("usage", f"--topic {t!r}: use one of {', '.join(TOPICS)} or all")
    if not (1 <= args.variants <= 200):
        raise EOError("out-of-range", "--variants must lie in 1…200")
    out: Path = args.out
    _make_folder(out)
    cat = Catalogue(args.lang)
    pending = []                      # (path, text) of every file, in the order written
    for t in topics:
        for v in range(1, args.variants + 1):
            sheet = generate(t, args.seed, v)
            stem = f"{t}-v{v}"
            for p in sheet["problems"]:
                if p["kind"] in CASE_FILE_KINDS:   # the others' data are on their solution command line
                    name = out / f"{stem}-p{p['id']}.json"
                    p["file"] = name.name
                    p["solve"] = p["solve"].replace("{file}", name.name)
                    pending.append((name, dumps(p["case"]) + "\n"))
            public = {**sheet, "problems": [{k: v for k, v in p.items() if k not in ("key", "exact")} for p in sheet["problems"]]}
            if args.format == "json":
                files = ((f"{stem}-sheet.json", dumps(public)), (f"{stem}-key.json", dumps(sheet)))
            else:
                files = ((f"{stem}-sheet.md", sheet_markdown(public, cat, False)), (f"{stem}-key.md", sheet_markdown(sheet, cat, True)),
                         (f"{stem}-key.json", dumps(sheet)))
            pending += [(out / fname, text if text.endswith("\n") else text + "\n") for fname, text in files]
    for path, _ in pending:           # every name checked before the first is written (no half-written lab)
        check_output_path(path)
    for path, text in pending:
        write_atomic(path, text)
    written = [path.name for path, _ in pending]
    return {"written": written, "out": str(out)}, "\n".join(f"wrote {out / w}" for w in written)
