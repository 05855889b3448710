"""golden/README.md, written with the data so that it always describes the files beside it."""

from __future__ import annotations

from pathlib import Path

from . import TIERS
from .families import UNITS

from ..conform import UNIT_WORDS as UNIT_TEXT     # the unit codes in words, as `eo-reference conform` prints them
#: the ``unit`` codes a tolerance can carry (every numeric unit; text fields have no tolerance)
TOLERANCE_UNITS = ("angle", "deg", "1", "m", "image", "mixed")

INPUT_TEXT = {
    "dms": "`text` DMS text (seed style `241°20'44\",7`, `241°20'44.7\"`, `241 20 44.7`, `241d20m44.7s`), `places` "
           "decimals of the seconds to format, `normalise` reduce to [0°, 360°)",
    "direction": "`dX`, `dY` coordinate increments (m); paper (4) with the geodetic quarter rule",
    "plane": "`points` 3 or more points (m), `towards` the point that must get a positive signed distance; "
             "orthogonal least squares (the fit that reproduces paper Table 2)",
    "nadir": "`plane` A, B, C, D (any scale), `point` (m); paper (2) and (3) with the normal normalised",
    "tacheometer": "a tacheometer case file (README of the repository); angles in `angle_unit` (deg) or DMS",
    "rotation": "`convention` (registry name), `mode` angles-to-matrix (`angles`, degrees) or matrix-to-angles "
                "(`matrix`, by rows). matrix-to-angles expects the principal solution: middle angle in [−90°, 90°] "
                "(Tait–Bryan sequences) or [0°, 180°] (proper Euler sequences), outer angles in (−180°, 180°]; at "
                "gimbal lock the third angle is 0 and `gimbal` names the determined combination (e.g. `ai − ak`)",
    "collinearity": "`convention` (camera convention), `position` (m), `angles` (deg), `camera` f, x0, y0 (mm); "
                    "`mode` object-to-image (`object`) or image-to-object (`image`, `plane` the fixed coordinate)",
    "jacobian": "as collinearity object-to-image; fields `d<x|y>_d<parameter>`",
    "resection": "a resection case file; Gauss–Newton from no guess",
    "separate": "a resection case file; the lecture's separate determination (Q9)",
}
from .convert_family import INPUT_TEXT as _CONVERT_TEXT  # noqa: E402  (the convert family)
INPUT_TEXT["convert"] = _CONVERT_TEXT


#: every choice that decides a published digit, per family: a reader who implements these (and the
#: registry's matrices) reproduces every digit (tests/test_golden_choices.py does, from this text)
NOISE_FREE_RULE = (
    "σ0's tolerance: the rule of `tolerance` below, and in a noise-free case (σ0 ≤ 1e-6 image units) at most "
    "σ0/4, relative to its own size — an answer σ0 = 0, or one 25 % off, fails.  The generator publishes no "
    "noise-free case whose σ0 lies within what binary64 inputs resolve (where the rule gives more than σ0/4).")

CHOICES = {
    "dms": [
        "Parsing: degrees, minutes, seconds; minutes and seconds must be below 60 (else `dms-syntax`); only the last "
        "component written may carry a decimal fraction (`.` or `,`); a leading `-` negates the whole angle.",
        "`deg` = sign·(d + m/60 + s/3600) exactly, **not reduced**: `normalise` never changes `deg` (−10°00'00\" with "
        "normalise gives deg −10 and dms `350°00'00\"`; 725°30' gives deg 725.5).",
        "`dms`: the exact angle in units of 10^−places seconds, rounded **half-even** (0.0005\" at places 3 → "
        "`0°00'00.000\"`, 0.0015\" → `0°00'00.002\"`), *then* carried into minutes and degrees (59.9995\" → "
        "`0°01'00.000\"`), *then*, if `normalise`, reduced modulo 360° into [0°, 360°) (359°59'59.9996\" → "
        "`0°00'00.000\"`).",
        "Text form: `-` for a negative angle, degrees without padding, `°`, minutes 2 digits, `'`, seconds 2 digits, "
        "`.` and exactly `places` decimals (none and no point when places is 0), `\"` (ASCII ' and \").",
        "A negative angle that rounds to zero is written without `-` (−0.0004\" at places 3 → `0°00'00.000\"`); a "
        "bare number (`241`) is not DMS text (`dms-syntax`).",
    ],
    "direction": [
        "rhumb r = atan(|dY| / |dX|) in degrees, in [0°, 90°]; quarter by the signs (geodetic rule, paper (4)): "
        "I dX>0, dY>0, direction r; II dX<0, dY>0, 180°−r; III dX<0, dY<0, 180°+r; IV dX>0, dY<0, 360°−r.",
        "**On an axis the direction belongs to the quarter that starts there**: dY = 0, dX > 0 → I, rhumb 0, direction "
        "0, axis `+X`; dX = 0, dY > 0 → II, rhumb 90, direction 90, `+Y`; dY = 0, dX < 0 → III, rhumb 0, direction "
        "180, `-X`; dX = 0, dY < 0 → IV, rhumb 90, direction 270, `-Y`.  `axis` is empty off the axes.",
        "|dX| = |dY| gives rhumb exactly 45° (quarter by the signs).  Both increments 0: `undefined-direction`.",
        "`direction` lies in [0°, 360°) and is compared on the circle.",
    ],
    "plane": [
        "Orthogonal (total) least squares: the unit normal is the eigenvector of the smallest eigenvalue of the scatter "
        "matrix Σ (P − c)(P − c)ᵀ about the centroid c; D = −n·c.",
        "Orientation: (A, B, C, D) is negated if needed so that A·x + B·y + C·z + D > 0 at `towards`.",
        "`max_abs_residual` = max over the points of |A·x + B·y + C·z + D| (orthogonal distances).",
        "Fewer than 3 points: `too-few-points`; scatter eigenvalues at the rounding level (coincident points: largest "
        "≤ 10^−P/2·max|coordinate|²; collinear: middle ≤ 10^−P/2·largest, P the working digits): `degenerate-plane`.  "
        "In the published data every `degenerate-plane` case is exactly collinear or coincident, and the thinnest "
        "other plane has middle/largest = 8.3e−14 (its centred points' singular values s1/s0 = 2.9e−7): a float64 "
        "rank test above binary64's rounding noise (~1e−16 of the largest eigenvalue, ~1e−15·s0) and below those "
        "figures — e.g. middle/largest ≤ 1e−15, or s1/s0 ≤ 1e−10 — reproduces the branch; the common 1e−12 on "
        "middle/largest refuses a published plane.",
    ],
    "nadir": [
        "The plane is first divided by |(A, B, C)| with its sign kept (no reorientation); `distance` l = n·P + d is signed "
        "(positive on the side the normal points to); the foot is N = P − l·n (paper (2), (3)).",
        "(A, B, C) = 0: `degenerate-plane`.",
    ],
    "tacheometer": [
        "ν = Mz − θ (paper (7)) with **0° < θ < 180°** strictly (θ = 0° or 180°: `out-of-range`).",
        "S = `camera_centre` if given (it wins over a `camera_offset` given too; `eo-reference solve tacheometer` "
        "refuses a case file with both, docs/limits.md), else station + ΔZ·e_sight + ΔY·e_axis + ΔX·e_up with the "
        "telescope's axes e_sight = (cos γ·cos ν, sin γ·cos ν, sin ν), e_axis = (−sin γ, cos γ, 0), e_up = "
        "(−cos γ·sin ν, −sin γ·sin ν, cos ν) — the columns of T(γ, ν) = R_Z(γ)·R_Y(−ν), γ the horizontal circle "
        "reading, ν the vertical angle, ΔX, ΔY, ΔZ the case's `camera_offset` (paper Table 3; it reproduces Table 7's "
        "S: X_S −0.002732, Y_S −0.038100, Z_S 0.073941 m).",
        "The façade plane is the orthogonal fit of the `plane` family, oriented so that S is on its positive side; "
        "l = signed distance of S.  l ≤ 10^−P/2·(largest |coordinate|, at least 1): `camera-on-plane`.",
        "N = S − l·n; the direction S → N by the `direction` family's rule (its quarter rule included), on the "
        "increments N − S = −l·n (in float64 take them as −l·n, or the direction of −n: N − S by subtraction loses "
        "digits when the camera is near the façade); a horizontal component ≤ 10^−P/2·l: `undefined-direction` (a "
        "horizontal façade).  **float64 windows**: the published `camera-on-plane` case has l exactly 0 and every "
        "other case |l| ≥ 9.2e−5 of that scale; the `undefined-direction` case is exactly horizontal and every other "
        "case has a horizontal share |(N − S)_XY|/|l| ≥ 0.99999 — any float64 test above binary64's rounding noise "
        "(~1e−15) and below those figures (e.g. l ≤ 1e−12·scale, a horizontal component ≤ 1e−12·|l|) reproduces both "
        "branches.",
        "γ_(Y−V) = (γ − γ_Y) reduced to [0°, 360°) (paper (5)); additive model: α = (γ_(Y−V) + Δα) reduced to "
        "[0°, 360°) (6), ω = ν − Δω (8), κ = Δκ (Table 7); ν, ω, κ and the rhumb are not reduced.",
        "Angles are read in `angle_unit` (deg: decimal degrees; dms: the `dms` family's parser).",
    ],
    "rotation": [
        "angles-to-matrix: the registry's matrix of the convention (`eo-reference conventions`), angles converted with "
        "π/180; nine entries by rows m11 … m33.",
        "matrix-to-angles: (1) refuse with `not-rotation` if max|MᵀM − I| > 1e−9 or det M ≤ 0; (2) **replace M by its "
        "polar factor** R = U·Vᵀ (M = U·Σ·Vᵀ, the nearest rotation in the Frobenius norm) — the 40-digit input entries "
        "are not orthogonal to 40 digits, and atan2 of the raw entries differs beyond the last published place; "
        "(3) read the angles off R by the registry's extraction recipe (the table \"Reading the angles back\" above).  **For a float64 implementation** step (2) "
        "does harm: binary64 inputs are orthogonal far below their own resolution, and a float64 SVD's polar factor "
        "moves the ~1e−6 entries of the near-gimbal-lock cases by ~1e−16, beyond their tolerance — read the angles "
        "from the given entries (after the check of step (1)).",
        "Principal solution: g = √(s1² + c1²) of the recipe's first-angle entries; middle = atan2(g, m) (proper Euler, "
        "in [0°, 180°]) or atan2(m, g) (Tait–Bryan, in [−90°, 90°]); first = atan2(s1, c1), third = atan2(s3, c3), "
        "both wrapped to (−180°, 180°].",
        "**Gimbal lock** when g ≤ 10^−P/2 (P the working digits: 1e−30 at 60 digits): third = 0, the middle angle at "
        "its pole, the first from the recipe's lock entries, and `gimbal` names the determined combination "
        "(e.g. `ai − ak`); else `gimbal` is empty.  In the published data every gimbal case has g below 1e−38 and "
        "every other case g above 1e−6, so a float64 threshold anywhere in [1e−12, 1e−7] reproduces the branch.",
    ],
    "collinearity": [
        "The registry's camera model of the convention (collinearity equations from derivations/); angles in degrees "
        "converted with π/180; image-to-object intersects the ray with the plane `<axis> = plane`.",
    ],
    "jacobian": [
        "∂x/∂p and ∂y/∂p of the object-to-image collinearity equations, in the order X_S, Y_S, Z_S, angle1, angle2, "
        "angle3, f, x0, y0, X, Y, Z. **Angle derivatives are per radian** although the angles are given in degrees "
        "(image unit per radian; divide by 180/π for per degree); lengths per object unit; f, x0, y0 per image unit.",
    ],
    "resection": [
        "Gauss–Newton on the unweighted collinearity residuals (the golden cases carry no weights; a case file's "
        "weights would multiply the squared residuals) v = observed − computed of all points (x and y), "
        "unknowns X_S, Y_S, Z_S and the three angles; the published pose is the least-squares minimiser facing the "
        "points (a minimiser with points behind the camera is `degenerate-geometry`).",
        "Angles are the principal solution of the convention (read off the final matrix as in `rotation`), published "
        "under the convention's own three names (alpha, omega, kappa; omega, phi, kappa for wolf-opk): the field table "
        "below lists every name a camera convention uses, and a case answers the three of its own.  A convention "
        "without a camera model is `bad-case`.",
        "σ0 = √(vᵀv / (2n − 6)) in image units at the minimiser.  Noise-free cases (tag `noise-free`) add no noise: "
        "their images are the exact projections rounded to 9 decimals (mm), so σ0 ≈ 1e-10 mm, far above what binary64 "
        "inputs resolve; generic cases are noisy (0.5–5 µm).",
        NOISE_FREE_RULE,
    ],
    "separate": [
        "Lecture Q9, literally as follows.  The centre S minimises Σ F_ab² over **all** pairs a < b, **unweighted**, "
        "with the (9.1) residual F_ab = cos∠(image rays a, b) − cos∠(P_a − S, P_b − S); the image ray is the camera "
        "vector (x − x0, y − y0, ±f) of the convention, normalised.  (Not the literal (9.3) reading with k = l/L: "
        "that gives answers up to 2.9e8 × the tolerance away on noisy cases.)",
        "The rotation object ← camera is the **equal-weight** orthogonal fit (Kabsch) of the unit object rays "
        "(P − S)/|P − S| to the unit image rays: H = Σ p·qᵀ, R = U·diag(1, 1, det(U·W))·W for H = U·Σ·W; the "
        "published matrix is R, or Rᵀ where the convention publishes the transpose; angles as in `rotation`, under the "
        "convention's own names as in `resection`.",
        "σ0 = √(vᵀv / (2n − 6)) of the collinearity residuals at that pose (not minimised at it).",
        "The sums over the n(n−1)/2 pairs need not be formed pair by pair: with u_a = (P_a − S)/|P_a − S|, "
        "J_a = ∂u_a/∂S and F_ab = r_a·r_b − u_a·u_b, the Gauss–Newton normal equations are "
        "N = Σ_a J_a·U·J_a + X with U = Σ u·uᵀ, X_ik = Σ_jl T_ijl·T_klj, T_ijl = Σ_a (J_a)_ij·(u_a)_l, and "
        "g = Σ_a J_a·(M·r_a − U·u_a) with M = Σ u·rᵀ — the same estimator at O(n) cost (the oracle computes it so).",
        NOISE_FREE_RULE,
    ],
    "convert": [
        "The pose passes through one hub: R_c (object → photogrammetric camera, x right, y up, z backwards) and the "
        "centre C in the object frame. R_src (camera ← world) is the source's published matrix M where its profile "
        "`maps` camera ← world, and Mᵀ where it maps world ← camera; a target publishes R_dst or R_dstᵀ alike; "
        "R_c = P_srcᵀ·R_src·W_src and R_dst = P_dst·R_c·W_dstᵀ with each profile's signed permutations P (camera axes) "
        "and W (world axes) — docs/conventions.md.",
        "Position: a profile that gives a translation publishes t = −R·C with its own R; one that gives a centre "
        "publishes C in its world axes.",
        "Sources: a quaternion must have |q| within 1e−6 of 1 (else `not-rotation`) and is read by the homogeneous "
        "formula, each entry divided by |q|² (so a near-unit q gives an exact rotation); a matrix "
        "must have max |MᵀM − I| ≤ 1e−6 and det M > 0 (else `not-rotation`) and is replaced by its polar factor; a "
        "rotation or position with the wrong number of components is `usage`; Euler angles are read in the source "
        "profile's unit (gon for patb-opk, degrees for every other).",
        "Euler targets publish the principal solution of the target's Euler product (the profile table above; the "
        "ranges of `rotation`: the first of its solutions); at gimbal lock (middle angle at its pole) the third angle is reported as 0 and `gimbal` names "
        "the combination that is determined.",
        "Quaternions are Hamilton (R(q)·v = q·v·q̄) in the profile's order (scalar first or last), canonical sign "
        "w > 0, and at w = 0 (a half turn) the first non-zero component positive; rotation vectors r = θ·n with "
        "0 ≤ θ ≤ π, at θ = π the sign with the first non-zero component positive.",
        "Euler angles are published in degrees for every target, a gon profile (patb-opk) included: its angle in gon "
        "is the published degrees × 10/9 (400 gon = 360°; `eo-reference convert` prints both). Rotation vectors are in "
        "radians.",
    ],
}

COMMON_CHOICES = [
    "Inputs are exact decimals; outputs are the exact result rounded **half-even** at the last certified place "
    "(computed at 60 and 120 digits, at most 50 significant digits published, only digits on which both agree).",
    "Angles are published in degrees in every family (the convert family's gon target, patb-opk, too); `angle` fields are compared on the circle (mod 360°), `deg` fields are not.",
    "P (the working precision in the thresholds below) is 60 and 120 digits; a discrete answer (a quarter, a gimbal "
    "branch, an error) must be the same at both, or the case is not published.",
]


def write_readme(folder: Path, manifest: dict) -> None:
    from .. import rotation

    lines = [
        "# Golden data of eo-reference", "",
        "One case a line in `<family>.jsonl`; `schema/<family>.json` is the strict JSON Schema of a line; "
        "`MANIFEST.json` holds each file's sha256, case counts per tier and the versions that wrote it. "
        "Regenerate with `eo-reference golden generate [--family F] [--tier T] [--jobs N]`; re-check with "
        "`eo-reference golden verify`; judge an implementation with `eo-reference conform --family F --cmd \"…\"`.",
        "",
        "## A line",
        "",
        "- `id` — `<family>-<16 hex>`, the start of the sha256 of the canonical inputs: stable, never renumbered.",
        "- `tier` — the smallest tier holding the case: " + " ⊂ ".join(TIERS) + ".",
        "- `inputs` — every number a decimal string (read it as decimal, or take `inputs_binary64`: the same "
        "tree with each number as the correctly rounded binary64 in `float.hex` spelling).",
        "- `expected` — every number a decimal string holding only certified digits (computed at 60 and 120 "
        "digits, published where both agree), or null when an error is expected; `expected_binary64` the "
        "correctly rounded binary64 of each.",
        "- `expected_error` — null, or the stable error code an implementation must answer with.",
        "- `certified_digits` — significant digits certified per field (at least 30, or a last place at most "
        "1e-30 for values near zero).",
        "- `tolerance` — per numeric field `{abs, unit, norm}` for float64 implementations: 128 × the largest "
        "change of the field over three ±1-ulp perturbations of all numeric inputs (the case's own conditioning, "
        "measured by the oracle) + 16 ulp of the largest input of the field's kind (the rounding floor of results "
        "found by cancellation) + 8 ulp of the value; `norm` circular for angles.  A statistic of a noise-free case "
        "(σ0 of resection and separate, where σ0 ≤ 1e-6) has at most a quarter of its own size as tolerance.  "
        "`abs` is in the field's unit, which `unit` names by the same codes as the per-family tables: "
        + "; ".join(f"`{code}` {UNIT_TEXT[code]}" for code in TOLERANCE_UNITS)
        + " (`eo-reference conform` prints these words, not the codes).  `norm` is `circular` (the error is "
        "the distance on the circle, mod 360°) for `angle` fields and `absolute` (|got − expected|) for the others.",
        "- `certificates` — per numeric field, how its digits are certified: `two-precision` (the 60- and 120-digit "
        "evaluations agree on every published digit; every field has this), `ball` (in addition, an independent Arb "
        "ball evaluation — python-flint, reference/golden/arb.py — lies inside the last-place interval d ± u/2, so "
        "the exact value provably rounds to the published text), `krawczyk` (in addition, an Arb Krawczyk "
        "test — reference/golden/krawczyk.py — encloses the optimum of the family's normal equations (plane: the "
        "smallest eigenpair of the scatter matrix; resection: the gradient of ½‖v‖²; separate: the (9.1) normal "
        "equations, then the equal-weight rotation fit as a maximiser; rotation matrix-to-angles: the nearest "
        "rotation as the maximiser of Σ R(θ)ᵢⱼ·Mᵢⱼ; tacheometer: the façade plane's smallest eigenpair, then the "
        "rest of the chain in balls on that enclosure) — the box is centred on the published values (tacheometer: "
        "on an inverse-iteration start), four times the Newton step wide (at least 1e−90 relative) — and the enclosure of the optimum lies inside the "
        "last-place interval). In the tacheometer family S, ν, ω and κ are `ball` (closed forms), N, the distance "
        "and the angles that follow from the plane `krawczyk`; a direction on an axis (a ball cannot decide it) "
        "keeps `two-precision`. In the convert family every field is `ball` (the whole chain in balls; a drawn "
        "matrix's polar factor by its (I + E)^(−1/2) series with a rigorous tail) except the Euler angles at gimbal lock "
        "and the quaternion or rotation vector of a half turn, branches a ball cannot decide (`two-precision`). "
        "`eo-reference golden verify --engine arb` proves every recorded ball and krawczyk "
        "field again, and that every field the engine encloses lies inside its last-place interval.",
        "- `tags` — categories: `generic` (drawn, see The mix), boundary (axis, quarter-edge, azimuth-wrap, dms-carry, "
        "half-even, gimbal-lock, kappa-near-180, omega-near-90, noise-free, camera-near-plane, …), near-degenerate, "
        "seed-example, expected-error with `error:<code>`.",
        "- `provenance` — generator (drawn or named), strategy, reference version.",
        "",
        "## The mix",
        "",
        "Case k of a family is drawn from `random.Random` seeded with sha256(\"eo-reference golden <family> <k>\") "
        "(reference/golden/strategies.py): the same cases in any process.  Drawn cases are **generic** (tag `generic`): "
        "every angle, increment, coordinate and noise value from a continuous range with 9–12 decimals, no exact "
        "special value.  Boundaries (axes, quarter edges, equal increments, integer degrees, carries, gimbal lock, "
        "noise-free data, …) are named cases under their own tags.  MANIFEST.json records, per family and tier, the "
        "generic share, the count of every tag and of every expected error code; at least 70 % of every family's full "
        "tier is generic.",
        "",
        "## Choices that decide published digits",
        "",
    ] + [f"- {c}" for c in COMMON_CHOICES] + [
        "",
        "## Conventions, camera models and profiles",
        "",
        "Rendered from the registry the oracle computes with (reference/_generated/rotation.py, reference/profiles), "
        f"so that an implementation needs nothing else. {ELEMENTARY}. A static (extrinsic) sequence turns about the "
        "fixed axes, the first angle first; a rotating (intrinsic) one about the turned axes. `maps` says which way "
        f"the published matrix takes coordinates. The first {len(rotation.REGISTRY)} "
        "rows are the registry (the names the rotation, collinearity and resection families and "
        "`eo-reference conventions list` take); the rest are the convert profiles' own Euler products, used through "
        "the profile table below. At gimbal lock `gimbal` is exactly the text in the last column "
        "(first and third angle names joined by ` + ` or ` − `, the latter U+2212 MINUS SIGN).",
        "",
    ] + convention_table() + [
        "",
        "Reading the angles back (matrix-to-angles, and every Euler target): with g = √(s1² + c1²) of the first "
        "angle's two entries, the middle angle is atan2(g, m) for a proper Euler sequence (in [0°, 180°]) and "
        "atan2(m, g) for a Tait–Bryan one (in [−90°, 90°]); the first and third as below. At gimbal lock (g ≤ the "
        "threshold of the rotation family) the middle angle is at its pole — the first pole where m > 0 — the third "
        "is 0, and the first is read from the lock entries of that pole:",
        "",
    ] + extraction_table() + [
        "",
        "Collinearity (the camera conventions only; any other registry convention is `bad-case`): with d = P − S "
        "and u = M·d (u1, u2, u3 its components),",
        "",
    ] + camera_table() + [
        "",
        "image-to-object intersects the ray S + λ·Mᵀ·c with the plane named in the last column; c is the camera "
        "vector with x − x0 and y − y0 at the positions of u's numerators and s·f at its denominator's (s = −1 where "
        "the row reads x0 − f·…, +1 where it reads x0 + f·…).",
        "",
        "Profiles of the convert family (docs/conventions.md explains the fields; R_c = Pᵀ·R_src·W, R_dst = P·R_c·Wᵀ):",
        "",
    ] + profile_table() + [
        "",
        "## Families", "",
    ]
    for family, units in UNITS.items():
        info = manifest["files"].get(family)
        counts = ", ".join(f"{t} {info['cases'][t]}" for t in TIERS) if info else "not generated"
        mix = info.get("distribution", {}).get("full") if info else None
        share = (f" Generic share (full tier): {mix['generic_share']}; tags: "
                 + ", ".join(f"{k} {v}" for k, v in mix["tags"].items()) + "; expected errors: "
                 + (", ".join(f"{k} {v}" for k, v in mix["expected_errors"].items()) or "none") + ".") if mix else ""
        lines += [f"### {family}", "", f"Inputs: {INPUT_TEXT[family]}.", "", f"Cases: {counts}.{share}", "",
                  "Choices:", ""] + [f"- {c}" for c in CHOICES[family]] + ["",
                  "| field | unit |", "|---|---|"] + [f"| {k} | {UNIT_TEXT[u]} |" for k, u in units.items()] + [""]
    g = manifest.get("generator", {})
    lines += ["## Made by", "", ", ".join(f"{k} {v}" for k, v in g.items()) + ".", ""]
    (folder / "README.md").write_text("\n".join(lines), encoding="utf-8")


# --- the registry's conventions and profiles, as tables (from the data the oracle runs on, never typed) ------------
#: what a published matrix is, per convention: the product of elementary rotations that the registry's
#: axes, frame, signs and transpose define (tests/test_golden_choices.py evaluates every formula against the oracle)
ELEMENTARY = ("R_x(t) = [1, 0, 0; 0, cos t, −sin t; 0, sin t, cos t], R_y(t) = [cos t, 0, sin t; 0, 1, 0; −sin t, 0, cos t], "
              "R_z(t) = [cos t, −sin t, 0; sin t, cos t, 0; 0, 0, 1]: active right-handed rotations of column vectors")


def matrix_formula(conv: dict) -> str:
    """The published matrix of a registry convention as a product of elementary rotations of its named angles."""
    names, axes, signs = conv["angles"], conv["axes"], conv["signs"]
    factors = [f"R_{axis}({'' if s > 0 else '−'}{name})" for axis, s, name in zip(axes, signs, names)]
    if conv["frame"] == "static":            # extrinsic: the first rotation about a fixed axis acts first
        factors = factors[::-1]
    product = "·".join(factors)
    return f"({product})ᵀ" if conv["transpose"] else product


def gimbal_texts(conv: dict) -> tuple[str, str]:
    """The exact `gimbal` texts at the middle angle's two poles (+90°/0° and −90°/180°): first and third angle
    names joined by ' + ' or ' − ' (U+2212), as rotation.angles_from_matrix writes them."""
    a, _, c = conv["angles"]
    return tuple(f"{a} {'+' if k > 0 else '−'} {c}" for k in conv["extraction"]["lock_combination"])


def convention_table() -> list[str]:
    from .. import rotation

    rows = ["| convention | angles | published matrix | maps | `gimbal` at the middle angle's first pole, second pole |",
            "|---|---|---|---|---|"]
    for name, conv in rotation.ALL.items():
        poles = "+90°, −90°" if not conv["extraction"]["proper"] else "0°, 180°"
        first, second = gimbal_texts(conv)
        rows.append(f"| {name} | {', '.join(conv['angles'])} | {matrix_formula(conv)} | {conv.get('maps', '')} | "
                    f"`{first}`, `{second}` ({poles}) |")
    return rows


def camera_table() -> list[str]:
    from .. import rotation

    axis = "XYZ"
    rows = ["| convention | camera ← object matrix M | x | y | image-to-object plane |", "|---|---|---|---|---|"]
    for name, conv in rotation.REGISTRY.items():
        cam = conv.get("camera")
        if not cam:
            continue
        M = "the published matrix" if conv["transpose"] else "the published matrix transposed"
        op = "+" if cam["depth_sign"] > 0 else "−"
        xi, eta, dep = (f"u{cam[k] + 1}" for k in ("xi", "eta", "depth"))
        rows.append(f"| {name} | {M} | x0 {op} f·{xi}/{dep} | y0 {op} f·{eta}/{dep} | {axis[cam['plane_axis']]} = `plane` |")
    return rows


def profile_table() -> list[str]:
    from .. import rotation
    from ..profiles import profiles

    def perm(m):
        return "[" + "; ".join(", ".join(str(v) for v in row) for row in m) + "]"
    rows = ["| profile | representation | rotation | unit | maps | P (camera_from_photogrammetric) | W (world_from_object) | position |",
            "|---|---|---|---|---|---|---|---|"]
    for name, p in profiles().items():
        rep = p["representation"]
        if rep == "euler":
            conv = rotation.ALL[p.get("convention", name)]
            how = f"{matrix_formula(conv)} of ({', '.join(conv['angles'])})"
        elif rep == "quaternion":
            how = f"unit quaternion, {p['quaternion']}"
        else:
            how = {"rotation-vector": "rotation vector θ·n (radians)", "matrix": "the 3×3 matrix, by rows"}[rep]
        rows.append(f"| {name} | {rep} | {how} | {p.get('unit', '—')} | {p['maps']} | {perm(p['camera_from_photogrammetric'])} | "
                    f"{perm(p['world_from_object'])} | {p['position']} |")
    return rows


def _entry(spec) -> str:
    r, k, s = spec
    return f"{'' if s > 0 else '−'}m{r + 1}{k + 1}"


def extraction_table() -> list[str]:
    """How the oracle reads a convention's angles back from its published matrix M = (m_ij): the registry's
    extraction recipe (rotation.angles_from_matrix), entry by entry."""
    from .. import rotation

    rows = ["| convention | middle entry m | first = atan2(·, ·) | third = atan2(·, ·) | at lock, first pole | at lock, second pole |",
            "|---|---|---|---|---|---|"]
    for name, conv in rotation.ALL.items():
        e = conv["extraction"]
        (a, b), (c, d) = e["first"], e["third"]
        lock = [f"atan2({_entry(x)}, {_entry(y)})" for x, y in e["lock_first"]]
        rows.append(f"| {name} | {_entry(e['middle'])} | atan2({_entry(a)}, {_entry(b)}) | atan2({_entry(c)}, {_entry(d)}) | "
                    f"{lock[0]} | {lock[1]} |")
    return rows
