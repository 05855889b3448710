"""Strict JSON Schemas of the golden lines, one per family (unknown keys fail), written to golden/schema/."""

from __future__ import annotations

import json
from pathlib import Path

from .. import casefile
from ..errors import CODES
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


# --- a compiled validator (golden verify: 11,200 lines; jsonschema's iter_errors costs ~2 ms a line) ---------
#: the keywords :func:`compile_schema` implements; anything else makes it refuse (ValueError), so that a
#: schema growing a new keyword is never judged by a validator that ignores it
ANNOTATIONS = {"$schema", "$id", "title", "description"}
_TYPES = {
    "object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list), "string": lambda v: isinstance(v, str),
    "null": lambda v: v is None, "boolean": lambda v: isinstance(v, bool),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
}


def compile_schema(schema: dict):
    """A predicate ``valid(instance) -> bool`` with jsonschema's (Draft 2020-12) verdict on the schema subset
    the golden line schemas use (type, properties, additionalProperties false, required, pattern, enum and
    const of strings, oneOf, items, min/maxItems, minLength, minimum); ValueError for any other keyword.
    It decides only valid or not: a failing line is re-validated by jsonschema for the message."""
    import re

    if schema == {}:
        return lambda v: True
    unknown = set(schema) - ANNOTATIONS - {"type", "properties", "additionalProperties", "required", "pattern", "enum",
                                           "const", "oneOf", "items", "minItems", "maxItems", "minLength", "minimum"}
    if unknown:
        raise ValueError(f"compile_schema: unsupported keywords {sorted(unknown)}")
    checks = []
    if "type" in schema:
        names = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        if not set(names) <= set(_TYPES):
            raise ValueError(f"compile_schema: unsupported type {names}")
        tests = [_TYPES[n] for n in names]
        checks.append(lambda v: any(t(v) for t in tests))
    for key in ("enum", "const"):
        if key in schema:
            allowed = schema["enum"] if key == "enum" else [schema["const"]]
            if not all(isinstance(a, str) for a in allowed):
                raise ValueError(f"compile_schema: {key} of non-strings")
            members = frozenset(allowed)
            checks.append(lambda v: isinstance(v, str) and v in members)
    if "pattern" in schema:
        search = re.compile(schema["pattern"]).search
        checks.append(lambda v: not isinstance(v, str) or search(v) is not None)
    if "minLength" in schema:
        n_min = schema["minLength"]
        checks.append(lambda v: not isinstance(v, str) or len(v) >= n_min)
    if "minimum" in schema:
        low = schema["minimum"]
        checks.append(lambda v: isinstance(v, bool) or not isinstance(v, int) or v >= low)
    if "properties" in schema or "additionalProperties" in schema or "required" in schema:
        props = {k: compile_schema(s) for k, s in schema.get("properties", {}).items()}
        extra = schema.get("additionalProperties", True)
        if extra not in (True, False):
            raise ValueError("compile_schema: additionalProperties must be true or false")
        required = tuple(schema.get("required", ()))

        def obj(v, props=props, extra=extra, required=required):
            if not isinstance(v, dict):
                return True
            for k, item in v.items():
                check = props.get(k)
                if check is None:
                    if not extra:
                        return False
                elif not check(item):
                    return False
            return all(k in v for k in required)
        checks.append(obj)
    if "items" in schema or "minItems" in schema or "maxItems" in schema:
        each = compile_schema(schema["items"]) if "items" in schema else None
        lo, hi = schema.get("minItems", 0), schema.get("maxItems")

        def arr(v, each=each, lo=lo, hi=hi):
            if not isinstance(v, list):
                return True
            if len(v) < lo or (hi is not None and len(v) > hi):
                return False
            return each is None or all(each(x) for x in v)
        checks.append(arr)
    if "oneOf" in schema:
        options = [compile_schema(s) for s in schema["oneOf"]]
        checks.append(lambda v: sum(1 for o in options if o(v)) == 1)
    return lambda v: all(c(v) for c in checks)
