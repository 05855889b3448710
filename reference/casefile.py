"""Case files (DESIGN.md "Case files"): JSON in, exact values out, clear refusals.

Conventions
-----------
* Every number is a JSON string holding a decimal; a bare JSON number is accepted and read
  through its own text (eo_reference.numbers.loads_exact), never through ``float``.
* Files are read by :mod:`eo_reference.reading` (encoding, JSON, duplicate keys, limits).
* Structure is checked with JSON Schema (``jsonschema``); a violation is ``bad-case`` naming
  the field by its path (``control_points[2].xyz``).  Numbers and angles that do not parse are
  ``number-syntax`` and ``dms-syntax``, also naming the field.
* Lengths are in the case's ``length_unit`` (default ``m``), which the output echoes.
"""

from __future__ import annotations

from typing import Any

from .angles import parse_angle
from .errors import EOError
from .reading import locate, parse_decimal, read_json, where
from .tacheometer import MAX_CONTROL_POINTS, MODELS, TacheometerCase
from .validator import compile_schema

_NUMBER = {"type": "string"}
_TRIPLE = {"type": "array", "items": _NUMBER, "minItems": 3, "maxItems": 3}
_ANGLE = {"type": "string"}

TACHEOMETER_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["kind", "control_points", "horizontal_angle", "zenith_distance", "zenith_place", "calibration"],
    "properties": {
        "kind": {"const": "tacheometer"},
        "control_points": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["id", "xyz"],
                "properties": {"id": {"type": "string", "minLength": 1}, "xyz": _TRIPLE},
            },
        },
        "station": _TRIPLE,
        "camera_offset": {"oneOf": [_TRIPLE, {"type": "null"}]},
        "camera_centre": {"oneOf": [_TRIPLE, {"type": "null"}]},
        "horizontal_angle": _ANGLE,
        "zenith_distance": _ANGLE,
        "zenith_place": _ANGLE,
        "calibration": {
            "type": "object",
            "additionalProperties": False,
            "required": ["d_alpha", "d_omega", "d_kappa"],
            "properties": {"d_alpha": _ANGLE, "d_omega": _ANGLE, "d_kappa": _ANGLE},
        },
        "model": {"enum": list(MODELS)},
        "length_unit": {"type": "string", "minLength": 1},
        "angle_unit": {"enum": ["dms", "deg", "gon"]},
    },
}


IDENTIFY_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["pairs"],
    "properties": {
        "unit": {"enum": ["dms", "deg", "rad", "gon"]},
        "tolerance": _NUMBER,
        "pairs": {"type": "array", "minItems": 1, "items": {
            "type": "object", "additionalProperties": False, "required": ["angles", "matrix"],
            "properties": {"angles": _TRIPLE,
                           "matrix": {"type": "array", "minItems": 3, "maxItems": 3, "items": _TRIPLE}}}},
    },
}


RESECTION_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["kind", "convention", "camera", "points"],
    "properties": {
        "kind": {"const": "resection"},
        "convention": {"type": "string"},
        "camera": {"type": "object", "additionalProperties": False, "required": ["f"],
                   "properties": {"f": _NUMBER, "x0": _NUMBER, "y0": _NUMBER}},
        "points": {"type": "array", "items": {
            "type": "object", "additionalProperties": False, "required": ["id", "image", "object"],
            "properties": {"id": {"type": "string", "minLength": 1},
                           "image": {"type": "array", "items": _NUMBER, "minItems": 2, "maxItems": 2},
                           "object": _TRIPLE, "weight": _NUMBER}}},
        "initial": {"oneOf": [{"type": "null"}, {
            "type": "object", "additionalProperties": False, "required": ["position", "angles"],
            "properties": {"position": _TRIPLE, "angles": _TRIPLE}}]},
        "angle_unit": {"enum": ["dms", "deg", "rad", "gon"]},
        "unknowns": {"enum": ["exterior", "exterior+interior"]},
        "image_unit": {"type": "string"},
        "object_unit": {"type": "string"},
    },
}


def _field(path: Any) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(case)"


_VALIDATORS: dict[int, Any] = {}


def _validators(key: int, schema: dict):
    """(the compiled verdict, jsonschema's validator) once per schema object (they are module constants); a
    schema with a keyword outside the compiled subset is judged by jsonschema alone (verdict None)."""
    if key not in _VALIDATORS or _VALIDATORS[key][0] is not schema:
        try:
            valid = compile_schema(schema)
        except ValueError:
            valid = None
        _VALIDATORS[key] = (schema, valid, None)
    return _VALIDATORS[key]


def validate(data: Any, schema: dict) -> None:
    """Raise ``bad-case`` naming the offending field if ``data`` violates ``schema``.  The verdict is the compiled
    validator's (eo_reference.validator: jsonschema's verdict at a few µs); a violation is found and named by
    jsonschema itself."""
    _, valid, slow = _validators(id(schema), schema)
    if valid is not None and valid(data):
        return
    if slow is None:
        import jsonschema          # here: a case judged by the compiled validator and valid never pays its ~0.1 s import

        slow = jsonschema.Draft202012Validator(schema)
        _VALIDATORS[id(schema)] = (schema, valid, slow)
    errors = sorted(slow.iter_errors(data), key=lambda e: (list(e.absolute_path), e.message))
    if errors:
        import jsonschema.exceptions

        err = jsonschema.exceptions.best_match(errors)
        message = err.message if len(err.message) <= 200 else err.message[:160] + " … " + err.message[-30:]
        raise EOError("bad-case", f"{where(locate(data, err.absolute_path), _field(err.absolute_path))}: {message}")


__all__ = ["read_json", "validate", "resection_case", "tacheometer_case"]   # read_json: eo_reference.reading


def refuse_too_many(data: Any, key: str, limit: int, what: str) -> None:
    """``too-large`` when ``data[key]`` is a list longer than ``limit``: checked before the schema,
    so that a huge file is refused at once rather than after validating every item."""
    items = data.get(key) if isinstance(data, dict) else None
    if isinstance(items, list) and len(items) > limit:
        raise EOError("too-large", f"{key}: {len(items)} {what}; at most {limit} are read (docs/limits.md)")


def _triple(values: list[str], field: str):
    return tuple(parse_decimal(v, f"{field}[{i}]") for i, v in enumerate(values))


def resection_case(data: Any):
    """A validated resection case (DESIGN.md) as exact values."""
    from .resection import ControlPoint, ResectionCase, max_points

    refuse_too_many(data, "points", max(max_points(m) for m in ("gauss-newton", "separate")), "control points")
    validate(data, RESECTION_SCHEMA)
    unit = data.get("angle_unit", "deg")
    cam = data["camera"]
    points, seen = [], set()
    for i, p in enumerate(data["points"]):
        if p["id"] in seen:
            raise EOError("bad-case", f"points[{i}].id: duplicate id {p['id']!r}")
        seen.add(p["id"])
        points.append(ControlPoint(p["id"], tuple(parse_decimal(v, f"points[{i}].image") for v in p["image"]),
                                   _triple(p["object"], f"points[{i}].object"),
                                   parse_decimal(p.get("weight", "1"), f"points[{i}].weight")))
    init = data.get("initial")
    return ResectionCase(
        convention=data["convention"],
        f=parse_decimal(cam["f"], "camera.f"), x0=parse_decimal(cam.get("x0", "0"), "camera.x0"),
        y0=parse_decimal(cam.get("y0", "0"), "camera.y0"), points=points,
        initial_position=_triple(init["position"], "initial.position") if init else None,
        initial_angles=tuple(parse_angle(a, unit, f"initial.angles[{i}]") for i, a in enumerate(init["angles"])) if init else None,
        interior=data.get("unknowns", "exterior") == "exterior+interior",
    )


def tacheometer_case(data: Any, refuse_conflicts: bool = False) -> TacheometerCase:
    """A validated tacheometer case (DESIGN.md) as exact values.

    ``refuse_conflicts`` (what ``solve tacheometer`` reads with): ``bad-case`` when both
    ``camera_centre`` and ``camera_offset`` are given, instead of the centre taking precedence.
    (Off by default only because the golden tacheometer family's named cases still carry both.)
    """
    refuse_too_many(data, "control_points", MAX_CONTROL_POINTS, "points")
    validate(data, TACHEOMETER_SCHEMA)
    unit = data.get("angle_unit", "dms")
    points = []
    seen = set()
    for i, p in enumerate(data["control_points"]):
        if p["id"] in seen:
            raise EOError("bad-case", f"control_points[{i}].id: duplicate id {p['id']!r}")
        seen.add(p["id"])
        points.append((p["id"], _triple(p["xyz"], f"control_points[{i}].xyz")))
    offset = data.get("camera_offset")
    centre = data.get("camera_centre")
    if offset is None and centre is None:
        raise EOError("bad-case", "camera_offset: give camera_offset (with station) or camera_centre")
    if refuse_conflicts and offset is not None and centre is not None:
        raise EOError("bad-case", f"{where(centre, 'camera_centre')}: camera_centre and camera_offset are both given and "
                      "conflict (the offset would be ignored); give one, the other null or absent")
    cal = data["calibration"]
    return TacheometerCase(
        control_points=points,
        station=_triple(data.get("station", ["0", "0", "0"]), "station"),
        camera_offset=_triple(offset, "camera_offset") if offset is not None else None,
        camera_centre=_triple(centre, "camera_centre") if centre is not None else None,
        horizontal_angle=parse_angle(data["horizontal_angle"], unit, "horizontal_angle"),
        zenith_distance=parse_angle(data["zenith_distance"], unit, "zenith_distance"),
        zenith_place=parse_angle(data["zenith_place"], unit, "zenith_place"),
        d_alpha=parse_angle(cal["d_alpha"], unit, "calibration.d_alpha"),
        d_omega=parse_angle(cal["d_omega"], unit, "calibration.d_omega"),
        d_kappa=parse_angle(cal["d_kappa"], unit, "calibration.d_kappa"),
        model=data.get("model", "additive"),
    )
