"""Bytes → text → JSON under limits, for the conformance runner and the golden reader.

A stand-in with the contract of the shared reading layer (UTF-8 with a BOM dropped, duplicate
keys refused, a nesting limit, numbers kept as their text); it is replaced by
``eo_reference.reading`` when that lands, so that there is one reader.
"""

from __future__ import annotations

import json

from .errors import EOError
from .numbers import JsonNumber

MAX_DEPTH = 64
MAX_INT_DIGITS = 30


def decode_utf8(data: bytes, what: str, error_code: str = "bad-case") -> str:
    """UTF-8 text of ``data`` (a leading BOM dropped); ``error_code`` naming the byte otherwise."""
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise EOError(error_code, f"{what}: not UTF-8 text (byte {exc.start})") from None


def _depth_ok(text: str) -> bool:
    if text.count("[") + text.count("{") <= MAX_DEPTH:
        return True
    depth, in_string, escaped = 0, False, False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def _pairs(what: str):
    def hook(pairs):
        out = {}
        for k, v in pairs:
            if k in out:
                raise EOError("bad-case", f"{what}: duplicate key {k!r}")
            out[k] = v
        return out
    return hook


def _int(what: str):
    def parse(text: str):
        if len(text.lstrip("-")) > MAX_INT_DIGITS:
            raise EOError("bad-case", f"{what}: integer of {len(text)} digits")
        return int(text)
    return parse


def _constant(name: str):
    raise EOError("bad-case", f"{name} is not a number")


def read_json_text(text: str, what: str, exact_numbers: bool = True):
    """JSON of ``text``: duplicate keys and nesting beyond MAX_DEPTH refused (``bad-case``);
    numbers kept as their text (exact_numbers) or integers as int (longer than MAX_INT_DIGITS refused)."""
    if not _depth_ok(text):
        raise EOError("bad-case", f"{what}: JSON nested deeper than {MAX_DEPTH}")
    try:
        return json.loads(text, object_pairs_hook=_pairs(what), parse_constant=_constant,
                          parse_float=JsonNumber, parse_int=JsonNumber if exact_numbers else _int(what))
    except (ValueError, RecursionError) as exc:
        raise EOError("bad-case", f"{what}: not JSON ({str(exc)[:120]})") from None
