"""The one reading layer: bytes → text → JSON → decimal text → exact numbers, under stated limits.

Every file and every command-line number the oracle reads passes through here (docs/limits.md
states the limits; nothing else in ``eo_reference`` decodes, parses JSON or converts digits).

Stages and their refusals (each an :class:`~eo_reference.errors.EOError` whose message names
the source, the line and the field where they are known: ``case.json line 12, points[3].image[0]: …``):

1. **bytes** (:func:`read_bytes`): ``unreadable`` (missing, a folder, no permission),
   ``too-large`` (more than :data:`MAX_FILE_BYTES`, checked before reading the file).
2. **text** (:func:`decode`): UTF-8, a leading byte-order mark dropped; UTF-16 with its BOM is
   decoded too; anything that does not decode strictly (invalid UTF-8, a lone surrogate, UTF-32)
   is ``bad-encoding`` with the line of the first bad byte.
3. **JSON** (:func:`loads`): RFC 8259 only (no NaN/Infinity, no comments, no trailing commas),
   parsed without recursion: ``bad-json`` (syntax, a lone surrogate escape), ``duplicate-key``
   (an object naming a key twice: never "last wins"), ``too-large`` (nesting deeper than
   :data:`MAX_NESTING`, a number longer than :data:`MAX_NUMBER_CHARS`).  Every JSON number is kept
   as its verbatim text (:class:`JsonNumber`), never through ``float``; strings, numbers, objects
   and arrays remember their ``source`` and ``line``.
4. **decimal** (:func:`parse_decimal`): ASCII digits only (``[0-9]``; Arabic-Indic, fullwidth or
   Persian digits are ``number-syntax``), at most :data:`MAX_NUMBER_CHARS` characters and an
   exponent of at most :data:`MAX_EXPONENT` in magnitude (``too-large``), both checked before any
   digit string becomes an ``int``; the result is the exact :class:`~fractions.Fraction` written.
"""

from __future__ import annotations

import codecs
import json.decoder
import re
from itertools import accumulate
from fractions import Fraction
from pathlib import Path
from typing import Any, Iterator

from .errors import EOError

#: largest file read, in bytes (16 MiB: a 10,000-point case file is about 1 MiB)
MAX_FILE_BYTES = 16 * 2**20
#: deepest nesting of JSON arrays and objects (case files need 4)
MAX_NESTING = 64
#: longest text of one number (digits, sign, point and exponent), in characters
MAX_NUMBER_CHARS = 1100   # ≥ 1077: the exact decimal of every binary64, subnormals too (golden perturbations, candidate answers)
#: largest magnitude of a decimal exponent (1e400 is read, 1e401 is ``too-large``)
MAX_EXPONENT = 400
#: largest ``--digits`` (the fewest is MIN_CERTIFIED_DIGITS, 30)
MAX_DIGITS = 10_000

_WS = " \t\n\r"
_DECIMAL = re.compile(r"[ \t\r\n]*([+-]?)(?:([0-9]+)(?:[.,]([0-9]*))?|[.,]([0-9]+))(?:[eE]([+-]?[0-9]+))?[ \t\r\n]*\Z")
_INTEGER = re.compile(r"[ \t]*([+-]?[0-9]+)[ \t]*\Z")
_JSON_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")
_SURROGATE = re.compile("[\ud800-\udfff]")
_scanstring = json.decoder.scanstring


# --- located values ------------------------------------------------------------------------
class JsonNumber(str):
    """The verbatim text of a JSON number (a ``str``, so schemas see a string)."""


class JsonString(str):
    """A JSON string, remembering where it was read."""


class JsonObject(dict):
    """A JSON object, remembering where it was read."""


class JsonArray(list):
    """A JSON array, remembering where it was read."""


def _located(cls, value, source, line):
    v = cls(value)
    v.source, v.line = source, line
    return v


def where(value: Any = None, field: str | None = None, source: Any = None) -> str:
    """``"case.json line 12, points[3].image[0]"``: as much of source, line and field as is known."""
    src = source if source is not None else getattr(value, "source", None)
    line = getattr(value, "line", None)
    loc = " ".join(x for x in (str(src) if src is not None else None, f"line {line}" if line else None) if x)
    if loc and field:
        return f"{loc}, {field}"
    return loc or field or "value"


def locate(doc: Any, path) -> Any:
    """The deepest node along ``path`` (keys and indices) that knows its line, for messages."""
    best, node = doc, doc
    for part in path:
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            break
        if getattr(node, "line", None):
            best = node
    return best


# --- bytes and text ------------------------------------------------------------------------
def read_bytes(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a file: ``unreadable`` or ``too-large`` (size checked before reading)."""
    p = Path(path)
    try:
        if p.is_dir():
            raise EOError("unreadable", f"{p}: is a folder, not a file")
        with open(p, "rb") as fh:
            size = _size(fh)
            if size is not None and size > max_bytes:
                raise EOError("too-large", f"{p}: {size} bytes; at most {max_bytes} are read (docs/limits.md)")
            data = fh.read(max_bytes + 1)
    except (OSError, ValueError) as exc:   # ValueError: a NUL byte in the path
        raise EOError("unreadable", f"cannot read {p}: {getattr(exc, 'strerror', None) or exc}") from None
    if len(data) > max_bytes:
        raise EOError("too-large", f"{p}: more than {max_bytes} bytes; at most {max_bytes} are read (docs/limits.md)")
    return data


def _size(fh) -> int | None:
    import os
    import stat

    st = os.fstat(fh.fileno())
    return st.st_size if stat.S_ISREG(st.st_mode) else None


def decode(data: bytes, source: Any = "<input>") -> str:
    """Strict text of ``data``: UTF-8 (BOM dropped) or UTF-16 with its BOM; else ``bad-encoding``."""
    if data.startswith((codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE)):
        raise EOError("bad-encoding", f"{source}: UTF-32 text is not read; save the file as UTF-8")
    if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        encoding, unit, body = "utf-16", 2, data
    else:
        encoding, unit, body = "utf-8", 1, data[3:] if data.startswith(codecs.BOM_UTF8) else data
    try:
        text = body.decode(encoding)
    except UnicodeDecodeError as exc:
        nl = "\n".encode("utf-16-le" if data.startswith(codecs.BOM_UTF16_LE) else "utf-16-be") if unit == 2 else b"\n"
        line = body[: exc.start].count(nl) + 1
        raise EOError("bad-encoding", f"{source} line {line}: byte offset {exc.start} is not valid "
                      f"{encoding.upper()} ({exc.reason}); save the file as UTF-8") from None
    return text[1:] if text.startswith("\ufeff") else text


def read_text(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> str:
    """A whole file as text (:func:`read_bytes` then :func:`decode`)."""
    return decode(read_bytes(path, max_bytes), path)


# --- JSON ----------------------------------------------------------------------------------
def _path_text(stack: list) -> str:
    frames = stack if len(stack) <= 8 else stack[:3] + [(None, "…")] + stack[-3:]
    text = ""
    for container, key in frames:
        part = len(container) if isinstance(container, list) else key
        if container is None:
            text += key
            continue
        if part is None:
            break
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def loads(text: str, source: Any = "<input>", first_line: int = 1, max_nesting: int = MAX_NESTING) -> Any:
    """Exact, located JSON of ``text`` (see the module doc); ``first_line`` numbers its first line."""
    if not isinstance(text, str):
        raise TypeError("loads takes text; decode bytes first")
    n = len(text)
    pos = 0
    line, counted = first_line, 0
    stack: list[list] = []          # [container, pending key] per open object/array
    expect = "value"

    def fail(code: str, what: str):
        nonlocal line, counted
        line += text.count("\n", counted, pos)
        counted = pos
        field = _path_text(stack)
        raise EOError(code, f"{source} line {line}" + (f", {field}" if field else "") + f": {what}")

    def here() -> int:
        nonlocal line, counted
        line += text.count("\n", counted, pos)
        counted = pos
        return line

    while True:
        while pos < n and text[pos] in _WS:
            pos += 1
        if pos >= n:
            fail("bad-json", "unexpected end of the text" if stack or expect != "value" else "no JSON value (empty text)")
        c = text[pos]
        if expect == "value":
            complete = True
            if c == "{" or c == "[":
                if len(stack) >= max_nesting:
                    fail("too-large", f"nested deeper than {max_nesting} levels (docs/limits.md)")
                container = _located(JsonObject if c == "{" else JsonArray, (), source, here())
                stack.append([container, None])
                pos += 1
                while pos < n and text[pos] in _WS:
                    pos += 1
                if pos < n and text[pos] == ("}" if c == "{" else "]"):
                    pos += 1
                    stack.pop()
                    value = container
                else:
                    complete = False
                    expect = "key" if c == "{" else "value"
            elif c == '"':
                raw, end = _string(text, pos, fail)
                value = _located(JsonString, raw, source, here())
                pos = end
            elif c in "-0123456789":
                m = _JSON_NUMBER.match(text, pos)
                if not m:
                    fail("bad-json", f"{text[pos:pos + 12]!r} is not a JSON number")
                if m.end() - pos > MAX_NUMBER_CHARS:
                    fail("too-large", f"a number of {m.end() - pos} characters; at most {MAX_NUMBER_CHARS} (docs/limits.md)")
                value = _located(JsonNumber, m.group(), source, here())
                pos = m.end()
            elif text.startswith("true", pos):
                value, pos = True, pos + 4
            elif text.startswith("false", pos):
                value, pos = False, pos + 5
            elif text.startswith("null", pos):
                value, pos = None, pos + 4
            else:
                fail("bad-json", f"expected a value, found {text[pos:pos + 12]!r}")
            if not complete:
                continue
            # a value is complete: store it, then expect a separator (or finish)
            while True:
                if not stack:
                    while pos < n and text[pos] in _WS:
                        pos += 1
                    if pos < n:
                        fail("bad-json", f"extra data after the JSON value: {text[pos:pos + 12]!r}")
                    return value
                container, key = stack[-1]
                if isinstance(container, list):
                    container.append(value)
                else:
                    container[key] = value
                    stack[-1][1] = None
                while pos < n and text[pos] in _WS:
                    pos += 1
                if pos < n and text[pos] == ("]" if isinstance(container, list) else "}"):
                    pos += 1
                    stack.pop()
                    value = container
                    continue
                break
            expect = "after"
        elif expect == "after":
            container = stack[-1][0]
            if c != ",":
                fail("bad-json", f"expected ',' or '{']' if isinstance(container, list) else '}'}', found {text[pos:pos + 12]!r}")
            pos += 1
            expect = "value" if isinstance(container, list) else "key"
        else:  # key
            if c != '"':
                fail("bad-json", f"expected a key in double quotes, found {text[pos:pos + 12]!r}")
            key, pos = _string(text, pos, fail)
            container = stack[-1][0]
            if key in container:
                stack[-1][1] = key
                fail("duplicate-key", f"key {key!r} appears twice in one object (no value is silently dropped)")
            while pos < n and text[pos] in _WS:
                pos += 1
            if pos >= n or text[pos] != ":":
                stack[-1][1] = key
                fail("bad-json", f"expected ':' after key {key!r}")
            pos += 1
            stack[-1][1] = key
            expect = "value"


def _string(text: str, pos: int, fail) -> tuple[str, int]:
    """The JSON string opening at ``pos`` and the position after it."""
    try:
        value, end = _scanstring(text, pos + 1, True)
    except ValueError as exc:
        fail("bad-json", f"a string is malformed: {getattr(exc, 'msg', exc)}")
    if _SURROGATE.search(value):
        fail("bad-json", "a string holds a lone UTF-16 surrogate (\\ud800–\\udfff), which is no character")
    return value, end


def read_json(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> Any:
    """A JSON file, exactly and located (:func:`read_text` then :func:`loads`)."""
    return loads(read_text(path, max_bytes), path)


#: a line the C scanner may read: no possible lone-surrogate escape (``\\uD800``–``\\uDFFF``; a false
#: alarm, e.g. an escaped backslash before ``ud8``, only sends the line to :func:`loads`)
_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F]")


def _unique_pairs(pairs):
    out = dict(pairs)
    if len(out) != len(pairs):
        seen: set = set()
        key = next(k for k, _ in pairs if k in seen or seen.add(k))
        raise EOError("duplicate-key", f"key {key!r} appears twice in one object (no value is silently dropped)")
    return out


def _checked_number(text: str) -> JsonNumber:
    if len(text) > MAX_NUMBER_CHARS:
        raise EOError("too-large", f"a number of {len(text)} characters; at most {MAX_NUMBER_CHARS} (docs/limits.md)")
    return JsonNumber(text)


def _no_constant(name: str):
    raise EOError("bad-json", f"{name} is not JSON")


def _decoder(parse_int, short: bool) -> json.JSONDecoder:
    """A C-scanner decoder under the reading layer's rules (a line shorter than MAX_NUMBER_CHARS cannot hold a
    number that is too long: its numbers skip the length check)."""
    number = JsonNumber if short else _checked_number
    return json.JSONDecoder(object_pairs_hook=_unique_pairs, parse_int=parse_int or number, parse_float=number,
                            parse_constant=_no_constant)


_DECODERS: dict = {}


_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')
_NOT_BRACKET = re.compile(r"[^\[\]{}]+")
_DEPTH_STEP = {"[": 1, "{": 1, "]": -1, "}": -1}


def needs_exact_reader(raw: str) -> bool:
    """Whether a line might nest deeper than MAX_NESTING or holds a surrogate escape (then :func:`loads` reads it)."""
    if "\\u" in raw and _SURROGATE_ESCAPE.search(raw) is not None:     # the substring test first: most lines have no escape
        return True
    if raw.count("[") + raw.count("{") <= MAX_NESTING:
        return False
    # brackets outside strings: with no backslash and an even number of quotes every '"' delimits a string, so the
    # text outside strings is every other piece between quotes (str.split: ~10x faster than the regular expression)
    plain = "\\" not in raw and raw.count('"') % 2 == 0
    outside = "".join(raw.split('"')[::2]) if plain else _STRING.sub("", raw)
    brackets = _NOT_BRACKET.sub("", outside)
    return max(accumulate(map(_DEPTH_STEP.__getitem__, brackets)), default=0) > MAX_NESTING   # deepest prefix


def loads_line(raw: str, where: str, parse_int=None) -> Any:
    """One JSON line under the contract of :func:`loads` (RFC 8259 only, duplicate keys refused,
    nesting at most MAX_NESTING, numbers at most MAX_NUMBER_CHARS and kept as :class:`JsonNumber` text,
    no lone surrogate escape), on the C JSON scanner, which is ~7× faster on bulk lines (golden files,
    candidate answers); values are plain (not located).  A line that might nest too deep or hold a
    surrogate escape is read by :func:`loads` itself.  ``parse_int``: how an integer's text is taken
    (default: :class:`JsonNumber` like every number)."""
    if needs_exact_reader(raw):
        return loads(raw, where)
    return scan_line(raw, where, parse_int)


def scan_line(raw: str, where: str, parse_int=None) -> Any:
    """:func:`loads_line` for a line :func:`needs_exact_reader` has already passed (the caller tested it: a
    line is not tested twice); every other rule of :func:`loads_line` holds."""
    short = len(raw) <= MAX_NUMBER_CHARS
    decoder = _DECODERS.get((parse_int, short))
    if decoder is None:
        decoder = _DECODERS[(parse_int, short)] = _decoder(parse_int, short)
    try:
        return decoder.decode(raw)
    except (ValueError, RecursionError) as exc:
        raise EOError("bad-json", f"{where}: {str(exc)[:120]}") from None
    except EOError as exc:
        raise EOError(exc.code, f"{where}: {exc.message}") from None


def loads_lines(text: str, source: Any = "<input>") -> Iterator[tuple[int, Any]]:
    """JSON Lines: ``(line number, value)`` for every non-blank line, each read by :func:`loads`."""
    for number, raw in enumerate(text.split("\n"), 1):
        if raw.strip(_WS):
            yield number, loads(raw, source, first_line=number)


# --- numbers -------------------------------------------------------------------------------
def check_length(text: str, field: str = "value", source: Any = None, limit: int = MAX_NUMBER_CHARS) -> None:
    """``too-large`` if number (or angle) text is longer than ``limit`` characters."""
    if len(text) > limit:
        raise EOError("too-large", f"{where(text, field, source)}: a number of {len(text)} characters; "
                      f"at most {limit} are read (docs/limits.md)")


def exact_digits(whole: str, frac: str | None = None) -> Fraction:
    """``whole.frac`` (ASCII digit strings, already length-checked) as an exact Fraction."""
    frac = frac or ""
    return Fraction(int(whole + frac), 10 ** len(frac))


def decimal_parts(text: Any, field: str = "value", source: Any = None) -> tuple[int, int]:
    """``(n, k)`` with the exact value of decimal text ``n·10**k``, under the checks of :func:`parse_decimal`
    (the integer form a bulk comparison uses without building Fractions)."""
    if not isinstance(text, str):
        raise EOError("number-syntax", f"{where(text, field, source)}: expected a decimal string, got "
                      f"{type(text).__name__} {_show(text)}")
    check_length(text, field, source)
    m = _DECIMAL.match(text)
    if not m:
        raise EOError("number-syntax", f"{where(text, field, source)}: {_show(text)} is not a decimal number "
                      "(ASCII digits, optional sign, point or comma, exponent)")
    sign, whole, frac, only_frac, exp = m.groups()
    if whole is None:
        whole, frac = "0", only_frac
    frac = frac or ""
    n, k = int(whole + frac), -len(frac)
    if exp:
        e = int(exp)
        if abs(e) > MAX_EXPONENT:
            raise EOError("too-large", f"{where(text, field, source)}: exponent {e} of {_show(text)}; "
                          f"at most ±{MAX_EXPONENT} (docs/limits.md)")
        k += e
    return (-n if sign == "-" else n), k


def parse_decimal(text: Any, field: str = "value", source: Any = None) -> Fraction:
    """Exact value of decimal text; ``number-syntax`` or ``too-large`` naming ``field``.

    Accepted: optional sign, ASCII digits, a fraction after ``.`` or a decimal comma, an exponent
    ``e±N`` with ``|N| <= MAX_EXPONENT``; a Fraction or int passes through; float and bool do not.

    >>> parse_decimal("-19,550")
    Fraction(-391, 20)
    >>> parse_decimal("3.02254e-7")
    Fraction(151127, 500000000000)
    """
    if isinstance(text, Fraction):
        return text
    if isinstance(text, int) and not isinstance(text, bool):
        return Fraction(text)
    n, k = decimal_parts(text, field, source)
    return Fraction(n * 10**k) if k >= 0 else Fraction(n, 10**-k)


def parse_count(text: Any, field: str, low: int, high: int, source: Any = "command line") -> int:
    """An integer option (``--digits``): ASCII digits, ``low <= n <= high``; ``usage`` otherwise."""
    if isinstance(text, int) and not isinstance(text, bool):
        value = text
    else:
        m = _INTEGER.match(text) if isinstance(text, str) and len(text) <= 20 else None
        if not m:
            raise EOError("usage", f"{where(None, field, source)}: {_show(text)} is not an integer (ASCII digits)")
        value = int(m.group(1))
    if not low <= value <= high:
        raise EOError("usage", f"{where(None, field, source)}: {value} is outside {low}..{high} (docs/limits.md)")
    return value


def _show(value: Any, limit: int = 40) -> str:
    r = repr(str(value) if isinstance(value, str) else value)
    return r if len(r) <= limit else r[: limit - 5] + "…" + r[-4:]
