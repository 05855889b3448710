"""A compiled JSON Schema validator for the keyword subset this package's schemas use.

Conventions
-----------
* :func:`compile_schema` returns a predicate ``valid(instance) -> bool`` with jsonschema's (Draft 2020-12)
  verdict; it decides only valid or not.  Its users re-validate a failing instance with jsonschema for the
  message (casefile.validate, golden verify), so every message is jsonschema's.
* Any keyword outside the subset makes it refuse (ValueError): a schema growing a new keyword is never
  judged by a validator that ignores it.  tests/test_golden_speed.py compares its verdicts with
  jsonschema's on the golden line schemas and the case-file schemas, on committed data and thousands of
  edits of it.
"""

from __future__ import annotations

#: jsonschema's iter_errors costs ~1–2 ms per golden line or case file; the compiled predicate a few µs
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
