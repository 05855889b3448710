"""golden/README.md's choices, implemented from the README alone, reproduce the published digits.

Each checker below is a small, independent mpmath implementation of one family's documented
choices (README "Choices"): it imports nothing of the oracle's algorithms — only the rotation
registry's published matrices and extraction recipe (the convention's definition, documented by
``eo-reference conventions``) and the generated collinearity equations (the camera model) — and
it rounds with Python's ``decimal`` (half-even), not with the oracle's rounding.  A published
value matches when the independent value, rounded half-even at the published last place, gives
the same text.
"""

from __future__ import annotations

import random
import re
from decimal import ROUND_HALF_EVEN, Decimal, localcontext
from fractions import Fraction
from itertools import combinations

import mpmath
import pytest

from eo_reference import rotation
from eo_reference._generated import collinearity as COL
from eo_reference.golden import cases
from eo_reference.golden.readme import CHOICES

DPS = 70


def _same(mine, text: str) -> bool:
    """``mine`` (mpf or Fraction) rounded half-even at the last place of ``text`` gives ``text``'s value."""
    with localcontext() as ctx:
        ctx.prec = 120
        return _same_at(mine, text)


def _same_at(mine, text: str) -> bool:
    pub = Decimal(text)
    if isinstance(mine, Fraction):
        exact = Decimal(mine.numerator) / Decimal(mine.denominator)
    else:
        exact = Decimal(mpmath.nstr(mine, DPS - 5, min_fixed=-(10**6), max_fixed=10**6, strip_zeros=False))
    if pub == 0:          # zero at the published place (an exact zero: below any place this test resolves)
        return abs(exact) < Decimal("1e-40")
    return exact.quantize(pub, rounding=ROUND_HALF_EVEN) == pub


def _places(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


def _near(mine, text: str, *sources: str) -> bool:
    """Within one unit of the coarsest last place among ``text`` and the published ``sources`` it was derived
    from here (a value computed from other published values inherits their rounding)."""
    places = min(_places(x) for x in (text,) + sources)
    return abs(mine - mpmath.mpf(text)) <= mpmath.mpf(10) ** -places


def _deg(x):
    return x * 180 / mpmath.pi


def _rad(text: str):
    return mpmath.mpf(text) * mpmath.pi / 180


def _valued(family: str, tier: str = "full"):
    return [c for c in cases(family, tier) if c["expected"] is not None]


# --- dms ---------------------------------------------------------------------------------------
def _dms_parse(text: str) -> Fraction:
    sign = -1 if text.startswith("-") else 1
    parts = [Fraction(p.replace(",", ".")) for p in re.findall(r"\d+(?:[.,]\d+)?", text.replace("\",", "."))]
    parts += [Fraction(0)] * (3 - len(parts))
    return sign * (parts[0] + parts[1] / 60 + parts[2] / 3600)


def _dms_text(deg: Fraction, places: int, normalise: bool) -> str:
    units = Decimal(deg.numerator) * 3600 * 10**places / Decimal(deg.denominator)
    q = int(units.quantize(Decimal(1), rounding=ROUND_HALF_EVEN))
    if normalise:
        q %= 360 * 3600 * 10**places
    sign, q = ("-" if q < 0 else ""), abs(q)
    s_whole, frac = divmod(q, 10**places)
    d, rest = divmod(s_whole, 3600)
    m, s = divmod(rest, 60)
    return f"{sign}{d}°{m:02d}'{s:02d}" + (f".{str(frac).rjust(places, '0')}" if places else "") + '"'


def check_dms(items) -> list[str]:
    bad = []
    with localcontext() as ctx:
        ctx.prec = 80
        for c in items:
            deg = _dms_parse(c["inputs"]["text"])
            if not _same(deg, c["expected"]["deg"]):
                bad.append(f"{c['id']} deg")
            if _dms_text(deg, int(c["inputs"]["places"]), c["inputs"]["normalise"]) != c["expected"]["dms"]:
                bad.append(f"{c['id']} dms")
    return bad


# --- direction ---------------------------------------------------------------------------------
def check_direction(items) -> list[str]:
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            dX, dY = Fraction(c["inputs"]["dX"]), Fraction(c["inputs"]["dY"])
            axis = ""
            if dY == 0:
                r, q, d, axis = mpmath.mpf(0), ("I" if dX > 0 else "III"), mpmath.mpf(0 if dX > 0 else 180), ("+X" if dX > 0 else "-X")
            elif dX == 0:
                r, q, d, axis = mpmath.mpf(90), ("II" if dY > 0 else "IV"), mpmath.mpf(90 if dY > 0 else 270), ("+Y" if dY > 0 else "-Y")
            else:
                ratio = abs(dY) / abs(dX)
                r = _deg(mpmath.atan(mpmath.mpf(ratio.numerator) / ratio.denominator))
                q, d = {(True, True): ("I", r), (False, True): ("II", 180 - r), (False, False): ("III", 180 + r),
                        (True, False): ("IV", 360 - r)}[(dX > 0, dY > 0)]
            e = c["expected"]
            if not (_same(r, e["rhumb"]) and _same(d, e["direction"]) and q == e["quarter"] and axis == e["axis"]):
                bad.append(c["id"])
    return bad


# --- nadir, plane ------------------------------------------------------------------------------
def check_nadir(items) -> list[str]:
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            A, B, C, D = (mpmath.mpf(v) for v in c["inputs"]["plane"])
            P = [mpmath.mpf(v) for v in c["inputs"]["point"]]
            k = mpmath.sqrt(A * A + B * B + C * C)
            n = [A / k, B / k, C / k]
            l = sum(a * b for a, b in zip(n, P)) + D / k
            N = [P[i] - l * n[i] for i in range(3)]
            e = c["expected"]
            if not (_same(l, e["distance"]) and all(_same(N[i], e["XYZ"[i]]) for i in range(3))):
                bad.append(c["id"])
    return bad


def check_plane(items) -> list[str]:
    """Smallest eigenvector of the scatter matrix, by inverse iteration from the smallest root of its cubic."""
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            P = [[mpmath.mpf(v) for v in p] for p in c["inputs"]["points"]]
            cen = [sum(p[i] for p in P) / len(P) for i in range(3)]
            S = mpmath.matrix(3, 3)
            for p in P:
                for i in range(3):
                    for j in range(3):
                        S[i, j] += (p[i] - cen[i]) * (p[j] - cen[j])
            # characteristic polynomial λ³ − tr λ² + m λ − det
            tr = S[0, 0] + S[1, 1] + S[2, 2]
            m = (S[0, 0] * S[1, 1] - S[0, 1] ** 2) + (S[0, 0] * S[2, 2] - S[0, 2] ** 2) + (S[1, 1] * S[2, 2] - S[1, 2] ** 2)
            lam = min(mpmath.re(r) for r in mpmath.polyroots([1, -tr, m, -mpmath.det(S)], maxsteps=200, extraprec=200))
            v = mpmath.matrix([1, 1, 1])
            shift = S - (lam - tr * mpmath.mpf(10) ** -30) * mpmath.eye(3)
            for _ in range(6):
                v = mpmath.lu_solve(shift, v)
                v = v / mpmath.norm(v)
            n = [v[i] for i in range(3)]
            D = -sum(a * b for a, b in zip(n, cen))
            T = [mpmath.mpf(x) for x in c["inputs"]["towards"]]
            if sum(a * b for a, b in zip(n, T)) + D < 0:
                n, D = [-x for x in n], -D
            res = max(abs(sum(a * b for a, b in zip(n, p)) + D) for p in P)
            e = c["expected"]
            if not (all(_same(n[i], e["ABC"[i]]) for i in range(3)) and _same(D, e["D"]) and _same(res, e["max_abs_residual"])):
                bad.append(c["id"])
    return bad


# --- rotation ----------------------------------------------------------------------------------
def _polar(M):
    """The polar factor by Newton's iteration X ← (X + X⁻ᵀ)/2 (no SVD)."""
    X = mpmath.matrix(M)
    for _ in range(60):
        Y = (X + mpmath.inverse(X).T) / 2
        if mpmath.mnorm(Y - X, 1) < mpmath.mpf(10) ** (5 - mpmath.mp.dps):
            return Y
        X = Y
    return X


def _wrap(a):
    """Degrees into (−180°, 180°]."""
    a = a - 360 * mpmath.floor(a / 360)
    return a - 360 if a > 180 else a


def _angles(name: str, R, threshold):
    """The registry recipe (README, rotation): principal solution, or the gimbal branch; also g."""
    e = rotation.REGISTRY[name]["extraction"]

    def entry(spec):
        r, k, s = spec
        return s * R[r, k]

    m = entry(e["middle"])
    s1, c1 = (entry(x) for x in e["first"])
    s3, c3 = (entry(x) for x in e["third"])
    g = mpmath.sqrt(s1 * s1 + c1 * c1)
    if g > threshold:
        mid = mpmath.atan2(g, m) if e["proper"] else mpmath.atan2(m, g)
        return (_wrap(_deg(mpmath.atan2(s1, c1))), _deg(mid), _wrap(_deg(mpmath.atan2(s3, c3)))), "", g
    pole = 0 if m > 0 else 1
    mid = (0 if pole == 0 else 180) if e["proper"] else (90 if pole == 0 else -90)
    ls, lc = e["lock_first"][pole]
    a, _, cc = rotation.REGISTRY[name]["angles"]
    label = f"{a} {'+' if e['lock_combination'][pole] > 0 else '−'} {cc}"
    return (_wrap(_deg(mpmath.atan2(entry(ls), entry(lc)))), mpmath.mpf(mid), mpmath.mpf(0)), label, g


def check_rotation(items) -> list[str]:
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            inp, e = c["inputs"], c["expected"]
            name = inp["convention"]
            if inp["mode"] == "angles-to-matrix":
                M = rotation.matrix_from_angles(name, [_rad(a) for a in inp["angles"]])   # the registry's matrix
                ok = all(_same(M[i][j], e[f"m{i + 1}{j + 1}"]) for i in range(3) for j in range(3))
            else:
                R = _polar([[mpmath.mpf(v) for v in row] for row in inp["matrix"]])
                # the README's threshold statement: gimbal cases g < 1e−38, others g > 1e−6
                (a1, a2, a3), label, g = _angles(name, R, mpmath.mpf(10) ** -30)
                ok = (label == e["gimbal"] and _same(a1, e["angle1"]) and _same(a2, e["angle2"]) and _same(a3, e["angle3"])
                      and (g < mpmath.mpf(10) ** -38 if label else g > mpmath.mpf(10) ** -6))
            if not ok:
                bad.append(c["id"])
    return bad


# --- jacobian ----------------------------------------------------------------------------------
def check_jacobian(items) -> list[str]:
    """Derivatives of the collinearity equations by mpmath.diff, angles per radian."""
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            inp, e = c["inputs"], c["expected"]
            fn = getattr(COL, f"image_from_object_{inp['convention'].replace('-', '_')}")
            cam = inp["camera"]
            args = ([mpmath.mpf(v) for v in inp["position"]] + [_rad(a) for a in inp["angles"]]
                    + [mpmath.mpf(cam[k]) for k in ("f", "x0", "y0")] + [mpmath.mpf(v) for v in inp["object"]])
            for k, p in enumerate(COL.PARAMETERS):
                for r in (0, 1):
                    def along(t, k=k, r=r):
                        a = list(args)
                        a[k] = t
                        return fn(*a)[r]
                    d = mpmath.diff(along, args[k])
                    if not _same(d, e[f"d{'xy'[r]}_d{p}"]):
                        bad.append(f"{c['id']} d{'xy'[r]}_d{p}")
    return bad


# --- tacheometer -------------------------------------------------------------------------------
def check_tacheometer(items) -> list[str]:
    """The chain's documented angle rules: ν = Mz − θ, γ_(Y−V), α reduced, ω, κ; quarter of S → N."""
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            inp, e = c["inputs"], c["expected"]
            if inp.get("angle_unit") != "deg" or inp.get("model", "additive") != "additive":
                continue
            theta, mz = mpmath.mpf(inp["zenith_distance"]), mpmath.mpf(inp["zenith_place"])
            nu = mz - theta
            cal = {k: mpmath.mpf(v) for k, v in inp["calibration"].items()}
            gy = mpmath.mpf(e["gamma_Y"])            # the direction S → N, checked against the foot below
            dX, dY = mpmath.mpf(e["X_N"]) - mpmath.mpf(e["X_S"]), mpmath.mpf(e["Y_N"]) - mpmath.mpf(e["Y_S"])
            r = _deg(mpmath.atan(abs(dY) / abs(dX)))
            quarter = {(True, True): "I", (False, True): "II", (False, False): "III", (True, False): "IV"}[(dX > 0, dY > 0)]
            gyv = (mpmath.mpf(inp["horizontal_angle"]) - gy) % 360
            alpha = (gyv + cal["d_alpha"]) % 360
            ok = (0 < theta < 180 and _same(nu, e["nu"]) and _same(nu - cal["d_omega"], e["omega"])
                  and _same(cal["d_kappa"], e["kappa"]) and _near(gyv, e["gamma_YV"], e["gamma_Y"]) and _near(alpha, e["alpha"], e["gamma_Y"])
                  and quarter == e["quarter"] and abs(r - mpmath.mpf(e["rhumb"])) < mpmath.mpf(10) ** -25)
            if not ok:
                bad.append(c["id"])
    return bad


# --- resection, separate -----------------------------------------------------------------------
def _collinearity_sigma0(inp, S, angles_rad):
    fn = getattr(COL, f"image_from_object_{inp['convention'].replace('-', '_')}")
    cam = inp["camera"]
    v = []
    for p in inp["points"]:
        x, y = fn(*S, *angles_rad, *(mpmath.mpf(cam[k]) for k in ("f", "x0", "y0")), *(mpmath.mpf(t) for t in p["object"]))
        v += [mpmath.mpf(p["image"][0]) - x, mpmath.mpf(p["image"][1]) - y]
    return mpmath.sqrt(sum(t * t for t in v) / (len(v) - 6)), v


def check_resection_sigma0(items) -> list[str]:
    """σ0 = √(vᵀv/(2n − 6)) at the published pose (the published pose is the minimiser, so σ0 is too)."""
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            names = rotation.REGISTRY[c["inputs"]["convention"]]["angles"]
            S = [mpmath.mpf(c["expected"][f"{k}_S"]) for k in "XYZ"]
            s0, _ = _collinearity_sigma0(c["inputs"], S, [_rad(c["expected"][a]) for a in names])
            if abs(s0 - mpmath.mpf(c["expected"]["sigma0"])) > Fraction(1, 10**25) * (1 + abs(s0)):
                bad.append(c["id"])
    return bad


def _camera_ray(conv, x, y, f):
    cam = conv["camera"]
    r = [mpmath.mpf(0)] * 3
    r[cam["xi"]], r[cam["eta"]], r[cam["depth"]] = x, y, cam["depth_sign"] * f
    n = mpmath.sqrt(sum(t * t for t in r))
    return [t / n for t in r]


def check_separate(items) -> list[str]:
    """Q9 as documented: S by Gauss–Newton on the unweighted (9.1) residuals of all pairs (numerical
    gradient), the equal-weight rotation fit by the polar factor of H, angles by the recipe, σ0."""
    bad = []
    with mpmath.workdps(DPS):
        for c in items:
            inp, e = c["inputs"], c["expected"]
            conv = rotation.REGISTRY[inp["convention"]]
            cam = {k: mpmath.mpf(inp["camera"][k]) for k in ("f", "x0", "y0")}
            P = [[mpmath.mpf(t) for t in p["object"]] for p in inp["points"]]
            q = [_camera_ray(conv, mpmath.mpf(p["image"][0]) - cam["x0"], mpmath.mpf(p["image"][1]) - cam["y0"], cam["f"])
                 for p in inp["points"]]
            pairs = list(combinations(range(len(P)), 2))

            def F(S, a, b):
                u = [P[a][i] - S[i] for i in range(3)]
                w = [P[b][i] - S[i] for i in range(3)]
                cos_obj = sum(x * y for x, y in zip(u, w)) / mpmath.sqrt(sum(x * x for x in u) * sum(x * x for x in w))
                return sum(x * y for x, y in zip(q[a], q[b])) - cos_obj

            S = [mpmath.mpf(e[f"{k}_S"]) + 1 for k in "XYZ"]          # start 1 unit away from the published centre
            for _ in range(30):
                J = mpmath.matrix(len(pairs), 3)
                r = mpmath.matrix(len(pairs), 1)
                for i, (a, b) in enumerate(pairs):
                    r[i] = F(S, a, b)
                    for k in range(3):
                        J[i, k] = mpmath.diff(lambda t, k=k: F([t if j == k else S[j] for j in range(3)], a, b), S[k])
                step = mpmath.lu_solve(J.T * J, -(J.T * r))
                S = [S[k] + step[k] for k in range(3)]
                if max(abs(step[k]) for k in range(3)) < mpmath.mpf(10) ** (10 - DPS):
                    break
            H = mpmath.matrix(3, 3)
            for p, qq in zip(P, q):
                u = [p[i] - S[i] for i in range(3)]
                n = mpmath.sqrt(sum(x * x for x in u))
                for i in range(3):
                    for k in range(3):
                        H[i, k] += u[i] / n * qq[k]
            R = _polar(H)                                              # object ← camera (det > 0 here)
            published = R.T if conv["transpose"] else R
            (a1, a2, a3), label, _ = _angles(inp["convention"], published, mpmath.mpf(10) ** -30)
            names = conv["angles"]
            s0, _ = _collinearity_sigma0(inp, S, [_rad(mpmath.nstr(a, DPS - 5)) for a in (a1, a2, a3)])
            ok = (all(_same(S[i], e[f"{'XYZ'[i]}_S"]) for i in range(3)) and not label
                  and all(_same(v, e[k]) for v, k in zip((a1, a2, a3), names))
                  and abs(s0 - mpmath.mpf(e["sigma0"])) <= mpmath.mpf(10) ** -25 * (1 + s0))
            if not ok:
                bad.append(c["id"])
    return bad


CHECKS = {"dms": (check_dms, "full"), "direction": (check_direction, "full"), "nadir": (check_nadir, "full"),
          "plane": (check_plane, "ci"), "rotation": (check_rotation, "ci"), "jacobian": (check_jacobian, "smoke"),
          "tacheometer": (check_tacheometer, "full"), "resection": (check_resection_sigma0, "ci"),
          "separate": (check_separate, "smoke")}


def test_every_family_documents_its_choices():
    from eo_reference.golden.families import UNITS
    assert set(CHOICES) == set(UNITS) and all(CHOICES[f] for f in UNITS)
    text = " ".join(" ".join(v) for v in CHOICES.values())
    for phrase in ("polar factor", "half-even", "not reduced", "quarter that starts there", "per radian",
                   "0° < θ < 180°", "Gimbal lock", "unweighted", "equal-weight"):
        assert phrase in text, phrase


@pytest.mark.parametrize("family", list(CHECKS))
def test_readme_choices_reproduce_the_published_digits(family):
    check, tier = CHECKS[family]
    items = _valued(family, tier)
    assert items, family
    bad = check(items)
    assert not bad, f"{len(bad)} of {len(items)} {family} cases differ, e.g. {bad[:5]}"


def test_the_polar_factor_decides_digits():
    """Without the polar factor (atan2 of the raw entries) most inverse angles differ at the published place."""
    items = [c for c in _valued("rotation", "ci") if c["inputs"]["mode"] == "matrix-to-angles" and "generic" in c["tags"]]
    differ = 0
    with mpmath.workdps(DPS):
        for c in items:
            raw = mpmath.matrix([[mpmath.mpf(v) for v in row] for row in c["inputs"]["matrix"]])
            (a1, _, _), _, _ = _angles(c["inputs"]["convention"], raw, mpmath.mpf(10) ** -30)
            differ += not _same(a1, c["expected"]["angle1"])
    assert differ > len(items) // 2, (differ, len(items))


# --- golden/README.md's convention, camera and profile tables, evaluated as printed -------------------------------
_FACTOR = re.compile(r"R_([xyz])\((−?)([a-z]+)\)")


def _elementary(axis: str, t):
    c, s = mpmath.cos(t), mpmath.sin(t)
    return {"x": mpmath.matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": mpmath.matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": mpmath.matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _evaluate(formula: str, names, values):
    """The matrix a table's formula text means, for the named angles' values (radians)."""
    by_name = dict(zip(names, values))
    M = mpmath.eye(3)
    for axis, minus, name in _FACTOR.findall(formula):
        M = M * _elementary(axis, -by_name[name] if minus else by_name[name])
    return M.T if formula.endswith(")ᵀ") else M


def _rows(table):
    return [[c.strip() for c in row.strip("|").split("|")] for row in table[2:]]


def test_the_readme_convention_table_is_every_registry_matrix_and_gimbal_text():
    from eo_reference import rotation
    from eo_reference.golden import readme

    rnd = random.Random(5)
    rows = _rows(readme.convention_table())
    assert len(rows) == len(rotation.ALL)
    with mpmath.workdps(40):
        for name, angles, formula, _, gimbal in rows:
            names = [a.strip() for a in angles.split(",")]
            values = [mpmath.mpf(rnd.uniform(-3, 3)) for _ in range(3)]
            want = rotation.matrix_from_angles(name, values)
            got = _evaluate(formula, names, values)
            assert max(abs(got[i, j] - want[i][j]) for i in range(3) for j in range(3)) < mpmath.mpf(10) ** -35, name
            proper = rotation.ALL[name]["extraction"]["proper"]
            texts = re.findall(r"`([^`]+)`", gimbal)
            for pole, text in zip((0, 1), texts):
                middle = (mpmath.mpf(0) if pole == 0 else mpmath.pi) if proper else (mpmath.pi / 2 if pole == 0 else -mpmath.pi / 2)
                M = rotation.matrix_from_angles(name, [values[0], middle, values[2]])
                assert rotation.angles_from_matrix(name, M).gimbal_lock == text, (name, pole)


def test_the_readme_camera_table_is_each_conventions_collinearity():
    from eo_reference import rotation
    from eo_reference._generated import collinearity as gen
    from eo_reference.golden import readme

    rnd = random.Random(6)
    with mpmath.workdps(40):
        for name, which, x_text, y_text, plane in _rows(readme.camera_table()):
            conv = rotation.REGISTRY[name]
            S = [mpmath.mpf(rnd.uniform(-5, 5)) for _ in range(3)]
            ang = [mpmath.mpf(rnd.uniform(-0.3, 0.3)) for _ in range(3)]
            f, x0, y0 = mpmath.mpf("153.2"), mpmath.mpf("0.01"), mpmath.mpf("-0.02")
            P = [S[i] + mpmath.mpf(rnd.uniform(-10, 10)) for i in range(3)]
            axis = "XYZ".index(plane[0])
            P[axis] = S[axis] + (-100 if conv["camera"]["depth_sign"] < 0 and axis == 2 else 100)
            R = mpmath.matrix(rotation.matrix_from_angles(name, ang))
            M = R if which == "the published matrix" else R.T
            u = M * mpmath.matrix([P[i] - S[i] for i in range(3)])

            def value(text, origin):
                sign, num, den = re.fullmatch(r"[xy]0 ([+−]) f·u(\d)/u(\d)", text).groups()
                q = u[int(num) - 1] / u[int(den) - 1]
                return origin + (f * q if sign == "+" else -f * q)
            want = getattr(gen, f"image_from_object_{name.replace('-', '_')}")(*S, *ang, f, x0, y0, *P)
            assert abs(value(x_text, x0) - want[0]) < mpmath.mpf(10) ** -30, name
            assert abs(value(y_text, y0) - want[1]) < mpmath.mpf(10) ** -30, name


def test_the_readme_profile_table_is_every_profile():
    from eo_reference import rotation
    from eo_reference.golden import readme
    from eo_reference.profiles import profiles

    rows = {r[0]: r for r in _rows(readme.profile_table())}
    assert set(rows) == set(profiles())
    rnd = random.Random(7)
    with mpmath.workdps(40):
        for name, p in profiles().items():
            row = rows[name]
            assert row[4] == p["maps"] and row[7] == p["position"]
            if p["representation"] == "euler":
                formula, names = row[2].split(" of (")
                names = [n.strip() for n in names.rstrip(")").split(",")]
                values = [mpmath.mpf(rnd.uniform(-3, 3)) for _ in range(3)]
                want = rotation.matrix_from_angles(p.get("convention", name), values)
                got = _evaluate(formula, names, values)
                assert max(abs(got[i, j] - want[i][j]) for i in range(3) for j in range(3)) < mpmath.mpf(10) ** -35, name


def test_the_readme_extraction_table_reads_every_conventions_angles_back():
    from eo_reference import rotation
    from eo_reference.golden import readme

    def entry(text, M):
        sign, r, k = re.fullmatch(r"(−?)m(\d)(\d)", text).groups()
        v = M[int(r) - 1][int(k) - 1]
        return -v if sign else v

    def atan2_of(text, M):
        y, x = re.fullmatch(r"atan2\(([^,]+), ([^)]+)\)", text).groups()
        return mpmath.atan2(entry(y, M), entry(x, M))

    rnd = random.Random(8)
    with mpmath.workdps(40):
        for name, m_text, first, third, lock1, lock2 in _rows(readme.extraction_table()):
            proper = rotation.ALL[name]["extraction"]["proper"]
            values = [mpmath.mpf(rnd.uniform(-3, 3)), mpmath.mpf(rnd.uniform(0.2, 1.3)), mpmath.mpf(rnd.uniform(-3, 3))]
            M = rotation.matrix_from_angles(name, values)
            m = entry(m_text, M)
            g = mpmath.hypot(*(entry(t, M) for t in re.fullmatch(r"atan2\(([^,]+), ([^)]+)\)", first).groups()))
            got = (atan2_of(first, M), mpmath.atan2(g, m) if proper else mpmath.atan2(m, g), atan2_of(third, M))
            want = rotation.angles_from_matrix(name, M).solutions[0]
            assert all(abs(a - b) < mpmath.mpf(10) ** -30 for a, b in zip(got, want)), name
            for pole, lock in ((0, lock1), (1, lock2)):
                middle = (mpmath.mpf(0) if pole == 0 else mpmath.pi) if proper else (mpmath.pi / 2 if pole == 0 else -mpmath.pi / 2)
                L = rotation.matrix_from_angles(name, [values[0], middle, values[2]])
                assert (entry(m_text, L) > 0) == (pole == 0), (name, pole)
                want = rotation.angles_from_matrix(name, L).solutions[0][0]
                assert abs(atan2_of(lock, L) - want) < mpmath.mpf(10) ** -30, (name, pole)


def test_the_camera_centre_from_the_readmes_telescope_axes():
    """golden/README.md, tacheometer: S = station + ΔZ·e_sight + ΔY·e_axis + ΔX·e_up, with the axes as printed there;
    the centre wins where a case also gives camera_centre."""
    checked = 0
    with mpmath.workdps(40):
        for case in _valued("tacheometer"):
            inp, exp = case["inputs"], case["expected"]
            if inp.get("camera_centre"):
                S = [mpmath.mpf(v) for v in inp["camera_centre"]]
            else:
                deg = (_dms_parse(inp["horizontal_angle"]) if inp.get("angle_unit", "dms") == "dms"
                       else Fraction(inp["horizontal_angle"]))
                g = mpmath.radians(mpmath.mpf(deg.numerator) / deg.denominator)
                nu = mpmath.radians(mpmath.mpf(exp["nu"]))
                dX, dY, dZ = (mpmath.mpf(v) for v in inp["camera_offset"])
                sight = (mpmath.cos(g) * mpmath.cos(nu), mpmath.sin(g) * mpmath.cos(nu), mpmath.sin(nu))
                axis = (-mpmath.sin(g), mpmath.cos(g), 0)
                up = (-mpmath.cos(g) * mpmath.sin(nu), -mpmath.sin(g) * mpmath.sin(nu), mpmath.cos(nu))
                S = [mpmath.mpf(inp["station"][i]) + dZ * sight[i] + dY * axis[i] + dX * up[i] for i in range(3)]
            for i, k in enumerate(("X_S", "Y_S", "Z_S")):
                assert abs(S[i] - mpmath.mpf(exp[k])) < mpmath.mpf(10) ** -25, (case["id"], k)
            checked += 1
    assert checked > 700


def test_the_readmes_float64_windows_for_the_tacheometer_branches():
    """golden/README.md, tacheometer: the published camera-on-plane and undefined-direction cases are exact (three
    control points, in exact rationals: S on their plane; their plane horizontal), and every valued case lies beyond
    the README's figures (|l| ≥ 9.2e−5 of the scale, horizontal share of N − S ≥ 0.99999), so that a float64 test
    between binary64's noise and those figures decides as the oracle does."""
    def sub(a, b):
        return [x - y for x, y in zip(a, b)]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    errors = 0
    for case in cases("tacheometer", "full"):
        inp = case["inputs"]
        if case["expected_error"] in ("camera-on-plane", "undefined-direction"):
            P = [[Fraction(v) for v in p["xyz"]] for p in inp["control_points"]]
            assert len(P) == 3 and inp["camera_centre"], case["id"]
            n = cross(sub(P[1], P[0]), sub(P[2], P[0]))
            if case["expected_error"] == "camera-on-plane":
                S = [Fraction(v) for v in inp["camera_centre"]]
                assert sum(a * b for a, b in zip(n, sub(S, P[0]))) == 0, case["id"]
            else:
                assert n[0] == n[1] == 0 != n[2], case["id"]
            errors += 1
    assert errors == 2
    valued = 0
    for case in _valued("tacheometer"):
        inp, e = case["inputs"], {k: Fraction(v) for k, v in case["expected"].items() if k != "quarter"}
        coords = [Fraction(x) for p in inp["control_points"] for x in p["xyz"]] + [Fraction(x) for x in inp["station"]]
        coords += [Fraction(x) for x in inp["camera_centre"] or []]
        scale = max(max(abs(c) for c in coords), 1)
        assert abs(e["distance"]) >= Fraction(92, 10**6) * scale, case["id"]
        horizontal2 = (e["X_N"] - e["X_S"]) ** 2 + (e["Y_N"] - e["Y_S"]) ** 2
        assert horizontal2 >= Fraction(99999, 10**5) ** 2 * e["distance"] ** 2, case["id"]
        valued += 1
    assert valued > 700
