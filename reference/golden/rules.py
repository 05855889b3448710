"""The generator's rules for the fields verify cannot simply recompute from the oracle.

Conventions
-----------
* :data:`INPUT_ORDER` — the key order the strategies build a drawn case's inputs in.  The file
  stores keys sorted, but the seeded ±1-ulp perturbations behind a tolerance move the numbers
  in generation order, so verify restores that order (:func:`generation_order`) before it
  repeats them.  tests/test_hardening_golden.py checks the order against fresh draws.
* :func:`random_tags_problem` — the tags of a drawn case: ``random``, the strategy's own
  category where it has one (dms ``style-*`` from the text's spelling, ``inverse`` from the
  mode, ``noise-free``/``noisy`` from σ0), and ``expected-error`` exactly when an error is
  expected.  Named cases are compared with the named list itself.
* :func:`significant_digits` — how precision.certify counts a published text's digits.
"""

from __future__ import annotations

import re
from fractions import Fraction

#: generation key order of a drawn case's inputs (keys missing here keep sorted order, after these)
INPUT_ORDER = {
    "collinearity": ("convention", "position", "angles", "camera", "mode", "object", "image", "plane"),
    "jacobian": ("convention", "position", "angles", "camera", "mode", "object", "image", "plane"),
    "tacheometer": ("kind", "control_points", "station", "camera_offset", "camera_centre", "angle_unit",
                    "horizontal_angle", "zenith_distance", "zenith_place", "calibration", "model",
                    "d_alpha", "d_omega", "d_kappa", "id", "xyz"),
    "resection": ("kind", "convention", "camera", "points", "initial", "f", "x0", "y0", "id", "image", "object"),
    "separate": ("kind", "convention", "camera", "points", "initial", "f", "x0", "y0", "id", "image", "object"),
    "rotation": ("convention", "mode", "angles", "matrix"),
    "direction": ("dX", "dY"),
    "plane": ("points", "towards"),
    "nadir": ("plane", "point"),
    "dms": ("text", "places", "normalise"),
}

#: dms text spellings of the strategy (strategies.dms), by style
_DMS_STYLES = {
    "seed": re.compile(r"-?\d+°\d\d'\d\d\"(,\d+)?"),
    "marked": re.compile(r"-?\d+°\d\d'\d\d(\.\d+)?\""),
    "spaced": re.compile(r"-?\d+ \d+ \d+(\.\d+)?"),
    "letters": re.compile(r"-?\d+d\d+m\d+(\.\d+)?s"),
}
#: σ0 (image unit) below which a drawn resection is noise-free (its images are rounded to 15 digits:
#: σ0 ≈ 1e-12 mm), above which noisy (1 µm noise or more: σ0 ≥ 1e-4 mm)
NOISE_FREE_SIGMA0 = Fraction(1, 10**6)


def generation_order(family: str, obj):
    """A copy of ``obj`` with every dict's keys in generation order (see :data:`INPUT_ORDER`)."""
    order = INPUT_ORDER.get(family, ())
    rank = {k: i for i, k in enumerate(order)}
    if isinstance(obj, dict):
        keys = sorted(obj, key=lambda k: (rank.get(k, len(order)), k))
        return {k: generation_order(family, obj[k]) for k in keys}
    if isinstance(obj, list):
        return [generation_order(family, v) for v in obj]
    return obj


def random_tags_problem(family: str, inputs: dict, expected: dict | None, error: str | None, tags) -> str | None:
    """None if ``tags`` are what the generator gives this drawn case, else what is wrong."""
    if not isinstance(tags, list) or not tags or tags[0] != "random":
        return "a drawn case's tags must start with 'random'"
    rest = list(tags[1:])
    if error is not None:
        if not rest or rest[-1] != "expected-error":
            return "a case with an expected error must end its tags with 'expected-error'"
        rest.pop()
    elif "expected-error" in rest:
        return "'expected-error' tags a case that expects a value"
    if family == "dms":
        styles = {s for s, rx in _DMS_STYLES.items() if rx.fullmatch(inputs.get("text", ""))}
        if len(rest) != 1 or not rest[0].startswith("style-") or rest[0][6:] not in styles:
            return f"dms text {inputs.get('text')!r} is spelt in style {sorted(styles)}, tags say {rest}"
        return None
    if family in ("rotation", "collinearity"):
        inverse = inputs.get("mode") in ("matrix-to-angles", "image-to-object")
        want = ["inverse"] if inverse else []
        return None if rest == want else f"mode {inputs.get('mode')} wants tags {['random'] + want}, got {tags}"
    if family in ("resection", "separate"):
        if len(rest) != 1 or rest[0] not in ("noise-free", "noisy"):
            return f"a drawn resection is tagged noise-free or noisy, got {tags}"
        if expected is not None:
            from ..numbers import parse_decimal
            quiet = parse_decimal(expected["sigma0"]) <= NOISE_FREE_SIGMA0
            if quiet != (rest[0] == "noise-free"):
                return f"sigma0 = {expected['sigma0']} contradicts the tag {rest[0]}"
        return None
    return None if not rest else f"a drawn {family} case has only the tag 'random', got {tags}"


def significant_digits(text: str, digits: int) -> int:
    """The certified digits precision.certify records for published ``text`` (an exact 0: ``digits``)."""
    if text.lstrip("-") == "0":
        return digits
    return len(text.lstrip("-").replace(".", "").split("e")[0].lstrip("0"))
