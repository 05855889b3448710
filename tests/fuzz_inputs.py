"""Malformed inputs for the command line's entry points, and the judge of one run (used by the fuzz tests).

Each entry point has a valid base input; a drawn input is the base mutated — a value at a
random place replaced (odd numbers, other digit scripts, type swaps, huge and deep values),
keys deleted or added, the geometry made degenerate — then written with a drawn encoding
(UTF-8 with or without BOM, UTF-16, UTF-32, invalid bytes, truncation, deep nesting,
duplicated keys).  :func:`run` executes ``eo_reference.cli.main`` in-process under a hang guard
and classifies the outcome: ``success`` (exit 0), ``refusal`` (exit 2 with a known code), or a
:class:`Defect` (exit 3, an unknown code, a traceback, a hang, a file changed).
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import io
import json
import signal
from pathlib import Path

import mpmath
from hypothesis import strategies as st

from eo_reference import examples, paper, rotation
from eo_reference.cli import main
from eo_reference.errors import CODES
from eo_reference.precision import working_precision

HANG_SECONDS = 60
DIGITS = "30"          # the fewest certified digits: the cheapest honest run


class Defect(AssertionError):
    """A run that broke the contract; ``details``: what the run gave (argv, exit, stdout, stderr) where known."""

    def __init__(self, message: str = "", **details):
        super().__init__(message)
        self.details = details


class _Hang(BaseException):   # not an Exception: the CLI's last-resort handler must not swallow it
    pass


def _alarm(signum, frame):
    raise _Hang()


def _snapshot(folder: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()}


def run(argv: list[str], folder: Path) -> tuple[str, str | None]:
    """Run the CLI in-process; ``("success"|"refusal", code)`` or raise :class:`Defect`."""
    return run_full(argv, folder)[:2]


def run_full(argv: list[str], folder: Path) -> tuple[str, str | None, str]:
    """:func:`run`, and the run's stdout."""
    before = _snapshot(folder)
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_SECONDS)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(argv)
    except _Hang:
        raise Defect(f"hang: no answer within {HANG_SECONDS} s: {argv}", argv=argv, exit=None,
                     stdout=out.getvalue(), stderr=err.getvalue()) from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    stderr = err.getvalue()
    details = dict(argv=argv, exit=rc, stdout=out.getvalue(), stderr=stderr)
    if _snapshot(folder) != before:
        raise Defect(f"a file changed or appeared in {folder}: {argv}", **details)
    if "Traceback" in stderr:
        raise Defect(f"traceback: {stderr[-500:]}", **details)
    if rc == 0:
        return "success", None, out.getvalue()
    if rc != 2:     # with --json the error object is on stdout, stderr is empty
        raise Defect(f"exit {rc}: {(stderr or out.getvalue())[:500]} for {argv}", **details)
    if "--json" in argv:
        try:
            code = json.loads(out.getvalue())["error"]["code"]
        except (ValueError, KeyError, TypeError):
            raise Defect(f"exit 2 with --json but no JSON error object: {out.getvalue()[:300]!r}", **details) from None
    elif not stderr.startswith("error: ") or stderr.count("\n") != 1:
        raise Defect(f"exit 2 without one error line: {stderr[:500]!r}", **details)
    else:
        code = stderr[len("error: "):].split(":", 1)[0]
    if code not in CODES or code == "internal":
        raise Defect(f"unknown code {code!r}: {(stderr or out.getvalue())[:300]}", **details)
    return "refusal", code, out.getvalue()


# --- an independent judge of a success ------------------------------------------------------
def _non_ascii_digit(text: str) -> bool:
    import unicodedata

    return any(unicodedata.category(ch) == "Nd" and not "0" <= ch <= "9" for ch in text)


#: keys whose string values are labels, never read as numbers (DESIGN.md, the case formats)
LABEL_KEYS = frozenset({"id", "length_unit", "image_unit", "object_unit"})


def refusal_deserved(data: bytes) -> str | None:
    """Why a case file must be refused whatever its content means (or None), judged without the reading
    layer: not UTF-8 (BOM allowed) nor UTF-16 with its BOM (the documented encodings), not strict JSON,
    a duplicate key, or a digit of another script in any string but a label (DESIGN.md: point ids and unit
    names are labels, free text in any script; numbers are ASCII decimals)."""
    import codecs

    if data.startswith((codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE)):
        return "UTF-32"
    try:
        if data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
            text = data.decode("utf-16")
        else:
            text = (data[3:] if data.startswith(codecs.BOM_UTF8) else data).decode("utf-8")
    except UnicodeDecodeError:
        return "not UTF-8 or BOM-marked UTF-16"
    text = text[1:] if text.startswith("\ufeff") else text

    def pairs(items):
        keys = [k for k, _ in items]
        if len(set(keys)) != len(keys):
            raise ValueError("duplicate key")
        return dict(items)

    def constant(name):
        raise ValueError(f"JSON has no {name}")

    try:
        tree = json.loads(text, object_pairs_hook=pairs, parse_constant=constant)
    except (ValueError, RecursionError) as exc:
        return f"not strict JSON: {str(exc)[:80]}"
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            stack += [*node.keys(), *(v for k, v in node.items() if k not in LABEL_KEYS or not isinstance(v, str))]
        elif isinstance(node, list):
            stack += node
        elif isinstance(node, str) and _non_ascii_digit(node):
            return f"a digit of another script in {node[:20]!r}"
    return None


def argv_refusal_deserved(argv: list[str]) -> str | None:
    """Why a command line must be refused (or None): a digit of another script in any argument."""
    bad = [a for a in argv if _non_ascii_digit(a)]
    return f"a digit of another script in {bad[0][:20]!r}" if bad else None


# --- base inputs ---------------------------------------------------------------------------
def identify_base() -> dict:
    pairs = []
    with working_precision(40):
        for a, b, c in ((10, 20, 30), (-50, 5, 170)):
            M = rotation.matrix_from_angles("sxyz", [mpmath.mpf(v) * mpmath.pi / 180 for v in (a, b, c)])
            pairs.append({"angles": [str(a), str(b), str(c)], "matrix": [[mpmath.nstr(v, 25) for v in row] for row in M]})
    return {"unit": "deg", "tolerance": "1e-15", "pairs": pairs}


def _resection_base(n: int = 6) -> dict:
    d = examples.aerial_case()
    d["points"] = d["points"][:n]
    return d


BASES = {
    "solve tacheometer": paper.case_357_json,
    "resect": _resection_base,
    "resect --method separate": _resection_base,
    "conventions identify": identify_base,
}
ARGV = {
    "solve tacheometer": ["solve", "tacheometer"],
    "resect": ["resect"],
    "resect --method separate": ["resect", "--method", "separate"],
    "conventions identify": ["conventions", "identify"],
}
ENTRY_POINTS = (*BASES, "rotation")

# --- values ------------------------------------------------------------------------------
ODD_NUMBERS = [
    "0", "-0", "1", "-1", "0.5", "1e-300", "1e300", "1e400", "1e401", "-1e401", "1e-401", "9" * 999, "9" * 1001,
    "1" * 5000, "1e99999999", "0." + "0" * 998 + "1", ".5", "5.", ",5", "1,5", "+1", "++1", "1_000", "0x10", "0x",
    "0xp", "1e", "e5", "NaN", "nan", "Infinity", "-inf", "", " ", "1 2", "١٢٣", "１２", "۱۲۳", "१२", "١.٥", "1\u00a0", "1\n",
    "\u0661e5", "12°", "241°20'44\",7", "241 20 44.7", "400°00'00\"", "359°59'59.9999\"", "-0°00'01\"", "90", "180",
    "360", "-90", "500", "0°60'00\"", "0°00'60\"", "1e-20", "123456789.123456789", "\x00", "\ud800".encode("utf-8", "surrogatepass").decode("utf-8", "replace"),
]
_scalar = st.one_of(
    st.sampled_from(ODD_NUMBERS),
    st.text(max_size=12),
    st.integers(min_value=-10**30, max_value=10**30),
    st.floats(allow_nan=False, allow_infinity=False),
    st.booleans(), st.none(),
)
VALUES = st.one_of(
    _scalar,
    st.lists(_scalar, max_size=4),
    st.dictionaries(st.text(max_size=5), _scalar, max_size=3),
    st.sampled_from([[], {}, [[]], ["1", "2", "3"], ["1", "2"], ["1", "2", "3", "4"], {"id": "x"}]),
)


def _readable(value) -> bool:
    """Whether a value could pass as a number or an angle (then an edit may leave the case solvable)."""
    from eo_reference.angles import parse_dms
    from eo_reference.errors import EOError
    from eo_reference.reading import parse_decimal

    for read in (parse_decimal, parse_dms):
        try:
            read(value)
            return True
        except EOError:
            pass
    return False


#: values no field accepts as a number or angle: the cheap tier's edits, refused before any solver runs
INVALID = st.one_of(
    st.sampled_from([v for v in ODD_NUMBERS if not _readable(v)]),
    st.text(max_size=12).filter(lambda t: not _readable(t)),
    st.booleans(), st.none(),
    st.sampled_from([[], {}, [[]], ["1", "2"], ["1", "2", "3", "4"], {"id": "x"}, [True], [None, None, None]]),
)


def paths(node, prefix=()):
    """Every place in a JSON tree (the root excluded), as tuples of keys and indices."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out += paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append(prefix + (i,))
            out += paths(v, prefix + (i,))
    return out


def _parent(tree, path):
    node = tree
    for part in path[:-1]:
        node = node[part]
    return node


@st.composite
def mutated_tree(draw, base: dict, cheap: bool):
    """The base tree with 1–3 edits (replace / delete / add / duplicate) and, sometimes, degenerate geometry."""
    tree = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        places = paths(tree)
        if not places:
            break
        path = draw(st.sampled_from(places))
        parent = _parent(tree, path)
        action = draw(st.sampled_from(["replace", "add"] if cheap else ["replace"] * 6 + ["delete", "add", "duplicate"]))
        if cheap and not isinstance(parent, dict):
            action = "replace"
        if action == "replace":
            parent[path[-1]] = copy.deepcopy(draw(INVALID if cheap else VALUES))   # sampled constants are shared
        elif action == "delete":
            del parent[path[-1]]
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["extra", "weight", "initial", "camera_centre", "model", "unit", "x"]))] = copy.deepcopy(
                draw(INVALID if cheap else VALUES))
        elif action == "duplicate" and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[path[-1]]))
    if not cheap and draw(st.integers(0, 3)) == 0:
        tree = draw(degenerate(tree))
    return tree


@st.composite
def degenerate(draw, tree):
    """Geometry that is valid text but hard: coincident/collinear points, extreme scales, bad starts."""
    kind = draw(st.sampled_from(["collinear", "coincident", "scale", "start", "weight", "f", "centre", "zenith"]))
    pts = tree.get("points") if isinstance(tree.get("points"), list) else tree.get("control_points")
    key = "object" if "points" in tree else "xyz"
    ok = isinstance(pts, list) and all(isinstance(p, dict) and isinstance(p.get(key), list) for p in pts)
    if kind == "collinear" and ok:
        for i, p in enumerate(pts):
            p[key] = [str(10 * i), str(20 * i), "1"]
    elif kind == "coincident" and ok:
        for p in pts:
            p[key] = ["5", "5", "5"]
    elif kind == "scale" and ok:
        e = draw(st.sampled_from(["e300", "e20", "e-20", "e-300", "e16", "e-13"]))
        for p in pts:
            p[key] = [v + e if isinstance(v, str) else v for v in p[key]]
    elif kind == "start" and "points" in tree:
        pos = draw(st.sampled_from([["1500", "2300", "100"], ["1e6", "1e6", "1e6"], ["1000", "2000", "1500"], ["0", "0", "0"],
                                    ["1000", "2000", "-1500"]]))
        ang = draw(st.sampled_from([["0", "0", "0"], ["-178", "1.5", "-80"], ["2", "-1.5", "100"], ["180", "180", "180"]]))
        tree["initial"] = {"position": pos, "angles": ang}
    elif kind == "weight" and ok and "points" in tree:
        pts[0]["weight"] = draw(st.sampled_from(["1e300", "1e12", "1e-300", "0", "-1", "1e13"]))
    elif kind == "f" and isinstance(tree.get("camera"), dict):
        tree["camera"]["f"] = draw(st.sampled_from(["0", "1e-300", "-153.24", "1e300", "1e-5", "0.0001"]))
    elif kind == "centre" and "control_points" in tree:
        tree["camera_offset"] = None
        tree["camera_centre"] = draw(st.sampled_from([["0", "0", "0"], ["-40", "0", "2"], ["-17.2", "-3.1", "1.2"], ["1e300", "0", "0"]]))
    elif kind == "zenith" and "control_points" in tree:
        tree["zenith_place"] = draw(st.sampled_from(["500°00'00\"", "-90°00'00\"", "0°00'00\"", "270°00'00\"", "359°59'59\""]))
    return tree


ENCODINGS = ["utf-8"] * 14 + ["utf-8-bom", "utf-16", "utf-16-le", "utf-32", "latin-1", "invalid-byte", "truncate",
                             "deep", "duplicate-key", "flip", "empty", "binary"]


@st.composite
def file_bytes(draw, tree) -> bytes:
    """The tree as bytes in a drawn (often wrong) encoding or shape."""
    text = json.dumps(tree, ensure_ascii=draw(st.booleans()), allow_nan=True)
    enc = draw(st.sampled_from(ENCODINGS))
    if enc == "utf-8":
        return text.encode("utf-8", "surrogatepass")
    if enc == "utf-8-bom":
        return b"\xef\xbb\xbf" + text.encode("utf-8", "surrogatepass")
    if enc in ("utf-16", "utf-16-le", "utf-32", "latin-1"):
        return text.encode(enc, "replace")
    raw = text.encode("utf-8", "surrogatepass")
    if enc == "invalid-byte":
        at = draw(st.integers(0, len(raw)))
        return raw[:at] + draw(st.sampled_from([b"\xff", b"\xc3", b"\xed\xa0\x80", b"\x80\x80", b"\xf4\x90\x80\x80"])) + raw[at:]
    if enc == "truncate":
        return raw[: draw(st.integers(0, len(raw)))]
    if enc == "deep":
        depth = draw(st.sampled_from([63, 64, 65, 200, 5000, 100_000]))
        return (b"[" * depth + raw + b"]" * depth) if draw(st.booleans()) else (b'{"a":' * depth + raw + b"}" * depth)
    if enc == "duplicate-key":
        return raw.replace(b"{", b'{"kind": "x", ', 1) if raw.startswith(b"{") else raw
    if enc == "flip":
        at = draw(st.integers(0, max(0, len(raw) - 1)))
        return raw[:at] + bytes([raw[at] ^ (1 << draw(st.integers(0, 7)))]) + raw[at + 1:] if raw else raw
    if enc == "empty":
        return b""
    return bytes(draw(st.lists(st.integers(0, 255), max_size=64)))


@st.composite
def case_input(draw, entry: str, cheap: bool):
    """(bytes of the case file, extra argv) for a file-reading entry point."""
    base = BASES[entry]()
    tree = draw(mutated_tree(base, cheap))
    data = draw(file_bytes(tree))
    extra = draw(st.sampled_from([[]] * 6 + [["--json"]] * 3 + [["--digits", "201"], ["--digits", "١٢"], ["--digits", "10"]]))
    return data, extra


_ANGLE_TOKENS = st.one_of(st.sampled_from(ODD_NUMBERS), st.text(max_size=8), st.integers(-10**6, 10**6).map(str))


@st.composite
def rotation_argv(draw):
    conv = draw(st.sampled_from(list(rotation.REGISTRY) * 3 + ["", "nope", "SXYZ", "s xyz"]))
    argv = ["rotation", "--convention", conv]
    if draw(st.booleans()):
        angles = [draw(st.sampled_from(["0", "1.5", "-30", "90", "179.999", "-180", "45"])) for _ in range(3)]
        for _ in range(draw(st.integers(0, 2))):
            angles[draw(st.integers(0, 2))] = draw(_ANGLE_TOKENS)
        if draw(st.integers(0, 7)) == 0:
            angles = angles[: draw(st.integers(0, 2))] if draw(st.booleans()) else angles + ["1"]
        argv += ["--angles", *angles]
        argv += draw(st.sampled_from([[], [], ["--unit", "dms"], ["--unit", "rad"], ["--unit", "gon"], ["--unit", "mil"]]))
    else:
        entries = ["1", "0", "0", "0", "1", "0", "0", "0", "1"]
        for _ in range(draw(st.integers(0, 3))):
            entries[draw(st.integers(0, 8))] = draw(_ANGLE_TOKENS)
        if draw(st.integers(0, 5)) == 0:
            entries = entries[: draw(st.integers(0, 9))]
        argv += ["--matrix", *entries]
        argv += draw(st.sampled_from([[], ["--tolerance", "1e-3"], ["--tolerance", "-1"], ["--tolerance", "1e401"],
                                      ["--tolerance", "١"], ["--tolerance", "0"]]))
    argv += ["--digits", draw(st.sampled_from([DIGITS] * 8 + ["200", "29", "1" * 30, "x"]))]
    if draw(st.booleans()):
        argv.append("--json")
    return argv


def argv_for(entry: str, path: Path, extra: list[str]) -> list[str]:
    argv = ARGV[entry] + ["--input", str(path)]
    return argv + (extra if "--digits" in extra else extra + ["--digits", DIGITS])


# --- recorded figures ------------------------------------------------------------------------
#: the columns of docs/fuzz-results.md (and of REPORT.md's "Hostile and careless input"); a json entry
#: without "inputs" (older runs) counts its successes and refusals
COLUMNS = ("inputs", "refusal", "success", "internal", "hang", "silent acceptance", "reached solver")
STORES = ("fuzz-results.json", "fuzz-results-conform.json")


def merge_figures(store_name: str, entry: str, figures: dict) -> None:
    """Merge one entry point's slow-tier figures into docs/<store_name> and rewrite docs/fuzz-results.md."""
    import fcntl

    from .conftest import ROOT

    docs = ROOT / "docs"
    with open(docs / ".fuzz-results.lock", "w") as lock:   # slow tiers may run in parallel processes
        fcntl.flock(lock, fcntl.LOCK_EX)
        store = docs / store_name
        data = json.loads(store.read_text(encoding="utf-8")) if store.exists() else {}
        data[entry] = dict(sorted(figures.items()))
        store.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        tables = {name: json.loads((docs / name).read_text(encoding="utf-8")) for name in STORES if (docs / name).exists()}
        (docs / "fuzz-results.md").write_text(figures_markdown(tables), encoding="utf-8")


def column(figures: dict, key: str) -> str:
    if key == "inputs":
        return str(figures.get("inputs", figures.get("success", 0) + figures.get("refusal", 0)))
    if key == "reached solver":
        return str(figures[key]) if key in figures else "—"
    return str(figures.get(key, 0))


def figures_markdown(tables: dict) -> str:
    lines = ["# Fuzz results (slow tier)", "",
             "Generated by the slow fuzz tier — `nice -n 10 python -m pytest -m slow tests/test_fuzz_inputs.py "
             "tests/test_fuzz_solver.py tests/test_fuzz_conform.py` — from docs/fuzz-results.json and "
             "docs/fuzz-results-conform.json (the inputs: tests/fuzz_inputs.py, tests/test_fuzz_solver.py, "
             "tests/test_fuzz_conform.py; what each entry point is fed: docs/fuzz-results-conform.md and "
             "docs/fuzz-solver.md). Any `internal` exit, unknown code, traceback, hang, changed file or silent "
             f"acceptance fails the run, so a row exists only if it had none. Hang bound: {HANG_SECONDS} s per input. "
             "For the runner (`conform`) a success is a verdict (exit 0 or 1) equal to the one an independent judge "
             "expects; `reached solver`: inputs for which the resection's iteration ran. Seconds: wall clock on a "
             "shared, loaded machine at nice 10.", "",
             "| entry point | inputs | refusals | successes | internal | hangs | silent acceptances | reached solver | seconds |",
             "|---|---|---|---|---|---|---|---|---|"]
    for data in tables.values():
        for name, c in data.items():
            lines.append(f"| {name} | " + " | ".join(column(c, k) for k in COLUMNS) + f" | {c.get('seconds', '')} |")
    lines += ["", "Refusals by code:", ""]
    for data in tables.values():
        for name, c in data.items():
            codes = ", ".join(f"`{k[5:]}` {v}" for k, v in sorted(c.items()) if k.startswith("code:"))
            if codes:
                lines.append(f"- {name}: {codes}")
    return "\n".join(lines) + "\n"
