"""Strict JSON Schemas of the golden lines, one per family (unknown keys fail), written to golden/schema/."""

from __future__ import annotations

import json
from pathlib import Path

from .. import casefile
from ..errors import CODES
from ..validator import compile_schema  # noqa: F401  (golden verify's line validator)
from . import SCHEMA_VERSION, TIERS
from . import convert_family
from .families import UNITS

NUM = {"type": "string", "pattern": r"^-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?$"}
TRIPLE = {"type": "array", "items": NUM, "minItems": 3, "maxItems": 3}
ANY_TEXT = {"type": "string"}


def _obj(props: dict, required=None) -> dict:
    return {"type": "object", "additionalProperties": False, "properties": props,
            "required": list(props) if required is None else required}


POSE = {"convention": ANY_TEXT, "position": {"type": "array", "items": ANY_TEXT, "minItems": 3, "maxItems": 3},
        "angles": {"type": "array", "items": ANY_TEXT, "minItems": 3, "maxItems": 3},
        "camera": _obj({"f": NUM, "x0": NUM, "y0": NUM})}

INPUTS = {
    "dms": _obj({"text": ANY_TEXT, "places": {"type": "string", "pattern": "^[0-9]$"}, "normalise": {"type": "boolean"}}),
    "direction": _obj({"dX": NUM, "dY": NUM}),
    "plane": _obj({"points": {"type": "array", "items": TRIPLE}, "towards": TRIPLE}),
    "nadir": _obj({"plane": {"type": "array", "items": NUM, "minItems": 4, "maxItems": 4}, "point": TRIPLE}),
    "tacheometer": casefile.TACHEOMETER_SCHEMA,
    "rotation": {"oneOf": [
        _obj({"convention": ANY_TEXT, "mode": {"const": "angles-to-matrix"},
              "angles": {"type": "array", "items": NUM, "minItems": 3, "maxItems": 3}}),
        _obj({"convention": ANY_TEXT, "mode": {"const": "matrix-to-angles"},
              "matrix": {"type": "array", "items": TRIPLE, "minItems": 3, "maxItems": 3}})]},
    "collinearity": {"oneOf": [
        _obj({**POSE, "mode": {"const": "object-to-image"}, "object": TRIPLE}),
        _obj({**POSE, "mode": {"const": "image-to-object"}, "image": {"type": "array", "items": NUM, "minItems": 2, "maxItems": 2},
              "plane": NUM})]},
    "jacobian": _obj({**POSE, "mode": {"const": "object-to-image"}, "object": TRIPLE}),
    "resection": casefile.RESECTION_SCHEMA,
    "separate": casefile.RESECTION_SCHEMA,
    "convert": convert_family.INPUT_SCHEMA,
}
#: how a field's published digits are certified (golden/README.md): the two-precision agreement always;
#: ``ball`` an Arb ball evaluation inside the last-place interval as well; ``krawczyk`` an interval-Newton
#: enclosure of the least-squares optimum inside it as well
CERTIFICATES = ("two-precision", "ball", "krawczyk")
HEX = {"type": "string", "pattern": r"^-?0x[01]\.[0-9a-f]{13}p[-+][0-9]+$|^0x0\.0p\+0$"}


def line_schema(family: str) -> dict:
    fields = UNITS[family]
    numeric = [k for k, u in fields.items() if u != "text"]
    expected = {"type": "object", "additionalProperties": False,
                "properties": {k: (ANY_TEXT if u == "text" else NUM) for k, u in fields.items()}}
    tol = _obj({"abs": {"type": "string", "pattern": r"^[0-9]+e-?[0-9]+$|^0$"}, "unit": {"enum": sorted(set(fields.values()) - {"text"})},
                "norm": {"enum": ["absolute", "circular"]}})
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"eo-reference/golden/{family}/{SCHEMA_VERSION}",
        "title": f"eo-reference golden case, family {family}",
        "type": "object", "additionalProperties": False,
        "required": ["id", "family", "tier", "inputs", "inputs_binary64", "expected", "expected_binary64",
                     "expected_error", "tolerance", "certified_digits", "certificates", "tags", "provenance"],
        "properties": {
            "id": {"type": "string", "pattern": f"^{family}-[0-9a-f]{{16}}$"},
            "family": {"const": family},
            "tier": {"enum": list(TIERS)},
            "inputs": INPUTS[family],
            "inputs_binary64": {},
            "expected": {"oneOf": [expected, {"type": "null"}]},
            "expected_binary64": {"oneOf": [{"type": "object", "additionalProperties": False,
                                             "properties": {k: HEX for k in numeric}}, {"type": "null"}]},
            "expected_error": {"oneOf": [{"enum": sorted(CODES)}, {"type": "null"}]},
            "tolerance": {"oneOf": [{"type": "object", "additionalProperties": False,
                                     "properties": {k: tol for k in numeric}}, {"type": "null"}]},
            "certified_digits": {"oneOf": [{"type": "object", "additionalProperties": False,
                                            "properties": {k: {"type": "integer", "minimum": 0} for k in numeric}},
                                           {"type": "null"}]},
            "certificates": {"oneOf": [{"type": "object", "additionalProperties": False,
                                        "properties": {k: {"enum": list(CERTIFICATES)} for k in numeric}},
                                       {"type": "null"}]},
            "tags": {"type": "array", "items": {"type": "string"}, "minItems": 1},
            "provenance": _obj({"generator": {"enum": ["drawn", "named"]}, "strategy": ANY_TEXT, "reference": ANY_TEXT}),
        },
    }


def write_schemas(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for family in UNITS:
        (folder / f"{family}.json").write_text(json.dumps(line_schema(family), indent=2, ensure_ascii=False) + "\n",
                                               encoding="utf-8")
