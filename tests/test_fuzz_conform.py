"""Fuzz: ``conform --outputs``, ``conform --cmd`` and ``golden verify`` against malformed input.

Hypothesis draws malformed candidate outputs, misbehaving candidates (tiny scripts that crash,
hang, print garbage, spawn a child holding stdout) and corrupted golden copies (byte flips, field
edits under a re-hashed manifest, deleted files and entries).  Each run must end with the status
its input deserves — 0 only when every answer is right (judged here by an independent route:
Python's ``float.fromhex`` and ``Fraction``), 1 for a wrong or broken candidate, 2 for an altered
golden set — never 3 (``internal``), never past its bound, and without changing any file but the
stated output.

The CI tier runs a few hundred inputs in seconds; ``-m slow`` runs 10,000 per entry point
(``EO_FUZZ_STATS=path.json`` records the outcome counts; docs/fuzz-results-conform.md).
"""

from __future__ import annotations

import atexit
import collections
import json
import os
import re
import shlex
import time
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eo_reference.golden import TIERS, binary64
from eo_reference.golden.families import UNITS
from eo_reference.golden.manifest import MANIFEST, set_digest
from eo_reference.reading import MAX_EXPONENT, MAX_NUMBER_CHARS

from .fuzz_inputs import merge_figures
from .test_hardening_golden import answers, lines_of, rehash, run, small_golden, snapshot

CI = dict(deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
SLOW_N = int(os.environ.get("EO_FUZZ_N", "10000"))   # per entry point; EO_FUZZ_N overrides (docs/fuzz-results-conform.md)
BOUND = 60.0          # no single run may take longer (seconds)

STATS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)


def _dump_stats():
    path = os.environ.get("EO_FUZZ_STATS")
    if path and STATS:
        Path(path).write_text(json.dumps({k: dict(v) for k, v in STATS.items()}, indent=2), encoding="utf-8")


atexit.register(_dump_stats)


def slow_tier(entry: str, strategy, check) -> None:
    """SLOW_N inputs drawn from ``strategy`` through ``check``; when all pass, their figures go to
    docs/fuzz-results-conform.json (read by REPORT.md's "Hostile and careless input") and the .md table."""
    STATS.pop(entry, None)
    start = time.monotonic()

    @settings(max_examples=SLOW_N, **{**CI, "derandomize": False})
    @given(strategy)
    def inner(x):
        check(x)

    inner()
    s = STATS[entry]
    figures = {"inputs": s["inputs"], "success": s["exit 0"] + s["exit 1"], "refusal": s["exit 2"],
               "internal": s["internal"], "hang": s["over bound"], "silent acceptance": s["silent acceptance"],
               "false failure": s["false failure"], "exit 0": s["exit 0"], "exit 1": s["exit 1"], "exit 2": s["exit 2"],
               "seconds": round(time.monotonic() - start), "slowest run ms": s["max seconds x1000"]}
    figures.update({k: v for k, v in s.items() if k.startswith("code:") or k == "last digit within the 60-digit band"})
    merge_figures("fuzz-results-conform.json", entry, figures)
    assert s["inputs"] >= SLOW_N


def _record(entry: str, status: int, seconds: float, expected: int) -> None:
    s = STATS[entry]
    s["inputs"] += 1
    s[f"exit {status}"] += 1
    s["internal"] += status == 3
    s["over bound"] += seconds > BOUND
    s["silent acceptance"] += status == 0 and expected != 0
    s["false failure"] += status != 0 and expected == 0
    s["max seconds x1000"] = max(s["max seconds x1000"], int(seconds * 1000))
    if s["inputs"] % 250 == 0:
        _dump_stats()


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    return small_golden(tmp_path_factory.mktemp("fuzz") / "golden", families=("dms", "direction", "nadir"))


# --- an independent judge of one numeric answer ------------------------------------------------

_DEC = re.compile(r"\s*[+-]?(?:[0-9]+(?:[.,][0-9]*)?|[.,][0-9]+)(?:[eE]([+-]?[0-9]+))?\s*", re.ASCII)
_HEXR = re.compile(r"[+-]?0[xX](?:[0-9a-fA-F]+(?:\.[0-9a-fA-F]*)?|\.[0-9a-fA-F]+)(?:[pP]([+-]?[0-9]+))?", re.ASCII)


def independent_value(v) -> Fraction | None:
    """The value a conforming runner must read from a JSON answer, or None (not a number)."""
    if isinstance(v, bool) or v is None or isinstance(v, (list, dict)):
        return None
    if isinstance(v, int):
        return Fraction(v) if len(str(abs(v))) <= MAX_NUMBER_CHARS else None
    if not isinstance(v, str) or len(v) > MAX_NUMBER_CHARS:
        return None
    t = v.strip(" \t\r\n")
    if _HEXR.fullmatch(t):
        e = _HEXR.fullmatch(t).group(1)
        if e is not None and abs(int(e)) > 1100:
            return None
        try:
            return Fraction(float.fromhex(t))       # Python's own reader (rounded: far from a tolerance edge here)
        except (ValueError, OverflowError):
            return None
    m = _DEC.fullmatch(t)
    if not m or (m.group(1) is not None and abs(int(m.group(1))) > MAX_EXPONENT):
        return None
    return Fraction(t.strip().replace(",", "."))


def right(case: dict, field: str, v) -> bool:
    q = independent_value(v)
    if q is None:
        return False
    e, tol = Fraction(case["expected"][field]), Fraction(case["tolerance"][field]["abs"])
    d = abs(q - e)
    if UNITS[case["family"]][field] == "angle":
        d %= 360
        d = min(d, 360 - d)
    return d <= tol


# --- conform --outputs --------------------------------------------------------------------------

number_text = st.one_of(
    st.text(alphabet="0123456789abcdefxXpP.,+-eE ", max_size=24),
    st.builds(lambda s, m, e: f"{s}0x{m}p{e}", st.sampled_from(["", "-", "+"]), st.text("0123456789abcdef.", max_size=6),
              st.integers(-10**12, 10**12)),
    st.builds(lambda m, e: f"{m}e{e}", st.integers(-999, 999), st.integers(-10**12, 10**12)),
    st.text(max_size=8),
    st.sampled_from(["0x", "0xp", "0x1p99999999", "0x1p-99999999", "١٢٣", "１２", "۱۲", "NaN", "Infinity", "-0", "0x0p0",
                     "9" * 5000, "0x1p" + "9" * 400, "1e400", "1e401", "0x1p1100", "0x1p1101", "1_0"]),
)
any_value = st.one_of(number_text, st.integers(-10**40, 10**40), st.none(), st.booleans(),
                      st.lists(st.integers(0, 9), max_size=3), st.dictionaries(st.sampled_from("abc"), st.integers(), max_size=2))
line_op = st.one_of(
    st.tuples(st.just("value"), st.integers(0, 99), any_value),                 # a numeric field's answer replaced
    st.tuples(st.just("close"), st.integers(0, 99), st.sampled_from(["hex", "decimal", "json", "pad"])),   # right, re-spelt
    st.tuples(st.just("drop"), st.integers(0, 99), st.none()),
    st.tuples(st.just("dup"), st.integers(0, 99), st.none()),
    st.tuples(st.just("id"), st.integers(0, 99), any_value),
    st.tuples(st.just("outputs"), st.integers(0, 99), any_value),
    st.tuples(st.just("error"), st.integers(0, 99), st.one_of(st.sampled_from(["bad-case", "dms-syntax", "usage"]), any_value)),
    st.tuples(st.just("raw"), st.integers(0, 99),
              st.text(alphabet=st.characters(blacklist_categories=("Cc", "Cs", "Zl", "Zp", "Zs")), min_size=1, max_size=40)),
    st.tuples(st.just("bytes"), st.integers(0, 99), st.binary(max_size=30)),
    st.tuples(st.just("deep"), st.integers(0, 99), st.integers(1, 20000)),
    st.tuples(st.just("dupkey"), st.integers(0, 99), st.none()),
)


def mutated_outputs(golden: Path, family: str, ops) -> tuple[bytes, int]:
    """Candidate output bytes after ``ops`` and the status a correct runner gives them (0 or 1)."""
    cases = lines_of(golden, family)
    ans = answers(golden, family)
    lines: list = [json.dumps(a) for a in ans]
    expected = 0
    touched: dict = {}        # (line, field) -> the last answer written there
    for op, k, arg in ops:
        i = k % len(lines)
        case = cases[i] if i < len(cases) else None
        obj = json.loads(lines[i]) if isinstance(lines[i], str) and lines[i].startswith("{") else None
        if op in ("value", "close"):
            if case is None or case["expected"] is None or obj is None or "outputs" not in obj or not isinstance(obj["outputs"], dict):
                continue
            numeric = [f for f in case["tolerance"]]
            if not numeric:
                continue
            field = numeric[k % len(numeric)]
            if op == "value":
                obj["outputs"][field] = arg
                touched[(i, field)] = arg
                lines[i] = json.dumps(obj)
            else:
                x = binary64.nearest(Fraction(case["expected"][field]))
                spelt = {"hex": binary64.hex_of(x), "decimal": binary64.decimal_of(x), "pad": case["expected"][field] + "000",
                         "json": binary64.decimal_of(x)}[arg]
                if arg == "json":    # a bare JSON number, as written
                    lines[i] = json.dumps({**obj, "outputs": {**obj["outputs"], field: "@@"}}).replace('"@@"', spelt)
                else:
                    obj["outputs"][field] = spelt
                    lines[i] = json.dumps(obj)
                touched[(i, field)] = spelt
        elif op == "drop":
            lines[i] = None
        elif op == "dup":
            lines.append(lines[i])
        elif op == "id":
            if obj is None or case is None:
                continue
            obj["id"] = arg
            lines[i] = json.dumps(obj)
            expected |= not (isinstance(arg, str) and arg == cases[i]["id"])
        elif op == "outputs":
            if obj is None or case is None:
                continue
            obj.pop("error", None)
            obj["outputs"] = arg
            lines[i] = json.dumps(obj)
            expected = 1          # never the right outputs (no field names drawn)
        elif op == "error":
            if obj is None or case is None:
                continue
            obj.pop("outputs", None)
            obj["error"] = arg
            lines[i] = json.dumps(obj)
            expected |= not (case["expected_error"] is not None and arg == case["expected_error"])
        elif op == "raw":
            lines[i] = arg.encode("utf-8")          # bytes: frozen, later ops leave it
            expected = 1
        elif op == "bytes":
            lines[i] = b"\xff" + arg                # never UTF-8
            expected = 1
        elif op == "deep":
            lines[i] = ("[" * arg + "]" * arg).encode()
            expected = 1
        elif op == "dupkey":
            if obj is None:
                continue
            lines[i] = (lines[i][:-1] + ', "id": ' + json.dumps(obj["id"]) + "}").encode()
            expected = 1
    return _render(lines), _final_status(cases, lines)


def _final_status(cases: list[dict], lines: list) -> int:
    """The status a correct runner gives the final lines: 0 iff every case is answered once, right."""
    by_id = {c["id"]: c for c in cases}
    seen = collections.Counter()
    for line in lines:
        if line is None:
            continue
        if isinstance(line, bytes):
            return 1                                  # garbage, non-UTF-8, deep nesting, a duplicate key
        obj = json.loads(line, parse_float=str, parse_int=str)   # numbers as their text, as the runner reads them
        cid = obj.get("id")
        case = by_id.get(cid) if isinstance(cid, str) else None
        if case is None:
            return 1
        seen[cid] += 1
        if case["expected_error"] is not None:
            if obj.get("error") != case["expected_error"] or "outputs" in obj:
                return 1
            continue
        outputs = obj.get("outputs")
        if "error" in obj or not isinstance(outputs, dict):
            return 1
        for field, text in case["expected"].items():
            if field not in outputs:
                return 1
            if UNITS[case["family"]][field] == "text":
                if outputs[field] != text:
                    return 1
            elif not right(case, field, outputs[field]):
                return 1
    return int(any(seen[c["id"]] != 1 for c in cases))


def _render(lines: list) -> bytes:
    out = b""
    for line in lines:
        if line is None:
            continue
        out += (line if isinstance(line, bytes) else line.encode("utf-8")) + b"\n"
    return out


def check_outputs(golden: Path, tmp: Path, family: str, ops, with_report: bool) -> None:
    data, expected = mutated_outputs(golden, family, ops)
    out = tmp / "answers.jsonl"
    out.write_bytes(data)
    report = tmp / "report.json"
    if report.exists():
        report.unlink()
    before_g, before_t = snapshot(golden), snapshot(tmp)
    args = ["conform", "--family", family, "--tier", "smoke", "--dir", str(golden), "--outputs", str(out), "--timeout", "60"]
    if with_report:
        args += ["--report", str(report)]
    t = time.monotonic()
    status, stdout, stderr = run(*args)
    seconds = time.monotonic() - t
    _record("conform --outputs", status, seconds, expected)
    assert status != 3, stderr
    assert seconds < BOUND
    assert status == expected, (ops, stdout[-2000:], stderr)
    assert snapshot(golden) == before_g
    after = snapshot(tmp)
    if with_report:
        assert "report.json" in after and (json.loads(report.read_text(encoding="utf-8"))["failed"] == 0) == (status == 0)
        after.pop("report.json")
    assert after == before_t


outputs_input = st.tuples(st.sampled_from(["dms", "direction", "nadir"]), st.lists(line_op, min_size=0, max_size=4), st.booleans())


@settings(max_examples=100, **CI)
@given(outputs_input)
def test_fuzz_conform_outputs(small, tmp_path_factory, x):
    family, ops, rep = x
    check_outputs(small, tmp_path_factory.mktemp("o"), family, ops, rep)


@pytest.mark.slow
def test_fuzz_conform_outputs_slow(small, tmp_path_factory):
    slow_tier("conform --outputs", outputs_input,
              lambda x: check_outputs(small, tmp_path_factory.mktemp("o"), x[0], x[1], x[2]))


# --- conform --cmd ------------------------------------------------------------------------------
# A misbehaving candidate is a tiny POSIX ``sh`` script (a few milliseconds to start, against ~50 ms
# for Python) composed of three drawn parts: what it does first, what it writes to stdout, how it
# ends.  The runner runs in this process on the committed smoke lines of one family.  The status a
# correct runner gives is decided here, from the parts alone: 0 only when the script writes every
# right answer exactly once (any order, any line ending, blank lines allowed) and exits 0 without
# hanging; 1 otherwise.

PRE = {
    # name: (sh lines, hangs)
    "nothing": ("", False),
    "read-stdin": ("cat >/dev/null\n", False),
    "close-stdin": ("exec 0<&-\n", False),
    "child-holds-stdout": ("sleep 600 &\n", False),          # the runner must kill it at exit, not wait for EOF
    "grandchild-holds-stdout": ("sh -c 'sleep 600 & sleep 600' &\n", False),
    "stderr-flood": ("head -c {n}000 /dev/zero | tr '\\0' e >&2\n", False),
    "hang-first": ("sleep 600\n", True),
}
ANSWER = ("right", "right-crlf", "right-blank-lines", "drop-one", "duplicate-one", "wrong-value", "hex-0x",
          "unknown-id", "error-instead", "garbage", "non-utf8", "nothing", "flood", "right-then-garbage")
POST = {
    # name: (sh lines, status the script ends with is 0, hangs)
    "exit-0": ("exit 0\n", True, False),
    "exit-n": ("exit {status}\n", False, False),
    "killed": ("kill -9 $$\n", False, False),
    "terminated": ("kill -TERM $$\n", False, False),
    "hang": ("sleep 600\n", False, True),
    "hang-in-child": ("sleep 600 &\nwait\n", False, True),
}
HANG_TIMEOUT = "0.1"      # hanging candidates: the runner must end them promptly, whatever they hold open


def candidate_output(family_answers: list[dict], answer: str, k: int, n: int, blob: bytes, order: list[int]) -> tuple[bytes, bool]:
    """What the candidate writes to stdout and whether that output alone is a pass."""
    lines = [json.dumps(family_answers[i]) for i in order]
    i = k % len(lines)
    if answer == "right":
        return "".join(l + "\n" for l in lines).encode(), True
    if answer == "right-crlf":
        return "".join(l + "\r\n" for l in lines).encode(), True
    if answer == "right-blank-lines":
        return ("\n \n" + "\n\n".join(lines) + "\n\n").encode(), True
    if answer == "drop-one":
        return "".join(l + "\n" for j, l in enumerate(lines) if j != i).encode(), False
    if answer == "duplicate-one":
        return "".join(l + "\n" for l in lines + [lines[i]]).encode(), False
    if answer in ("wrong-value", "hex-0x", "unknown-id", "error-instead"):
        a = json.loads(lines[i])
        if answer == "unknown-id":
            a["id"] = a["id"] + "-x"
        elif answer == "error-instead" or "outputs" not in a:
            a.pop("outputs", None)
            a["error"] = "not-" + str(a.get("error", "usage"))      # never the expected code
        else:
            a["outputs"] = {f: ("0x" if answer == "hex-0x" else _far(v)) for f, v in a["outputs"].items()}
        lines[i] = json.dumps(a)
        return "".join(l + "\n" for l in lines).encode(), False
    if answer == "garbage":
        return blob if not _utf8_json_lines(blob) else b"\xff" + blob, False
    if answer == "non-utf8":
        return "".join(l + "\n" for l in lines).encode()[:-1] + b"\xc3\n", False
    if answer == "nothing":
        return b"", False
    if answer == "flood":
        return b"", False                     # the script floods stdout itself (no file)
    if answer == "right-then-garbage":
        return "".join(l + "\n" for l in lines).encode() + b"{" + blob[:8].hex().encode() + b"\n", False
    raise AssertionError(answer)


def _far(v: str) -> str:
    """An answer far outside any tolerance: the expected value plus 12345 (text fields: another text)."""
    try:
        return str(Fraction(v) + 12345)
    except (ValueError, ZeroDivisionError):
        return v + "?"


def _utf8_json_lines(blob: bytes) -> bool:
    try:
        blob.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


# weighted so that about a quarter of the candidates deserve a pass (a false failure is a defect too)
cmd_input = st.tuples(st.sampled_from(sorted(PRE) + ["nothing", "read-stdin", "child-holds-stdout"] * 2),
                      st.sampled_from(ANSWER + ("right", "right-crlf", "right-blank-lines") * 4),
                      st.sampled_from(sorted(POST) + ["exit-0"] * 5),
                      st.integers(0, 10**6), st.integers(1, 200), st.integers(1, 255), st.binary(min_size=1, max_size=40),
                      st.sampled_from(["dms", "direction", "nadir"]), st.randoms(use_true_random=False))


def check_cmd(golden: Path, tmp: Path, pre: str, answer: str, post: str, k: int, n: int, status_code: int, blob: bytes,
              family: str, rnd) -> None:
    fam = answers(golden, family)
    order = list(range(len(fam)))
    rnd.shuffle(order)
    data, output_passes = candidate_output(fam, answer, k, n, blob, order)
    (tmp / "out").write_bytes(data)
    pre_sh, pre_hangs = PRE[pre]
    post_sh, post_ok, post_hangs = POST[post]
    out = shlex.quote(str(tmp / "out"))
    body = pre_sh.format(n=n) + (f"head -c {n}0000 /dev/zero | tr '\\0' x\n" if answer == "flood" else f"cat {out}\n")
    script = tmp / "candidate.sh"
    script.write_text(body + post_sh.format(status=status_code), encoding="utf-8")
    hangs = pre_hangs or post_hangs
    expected = 0 if output_passes and post_ok and not hangs else 1
    timeout = HANG_TIMEOUT if hangs else "30"
    before_g, before_t = snapshot(golden), snapshot(tmp)
    t = time.monotonic()
    status, stdout, stderr = run("conform", "--family", family, "--tier", "smoke", "--dir", str(golden),
                                 "--cmd", f"sh {shlex.quote(str(script))}", "--timeout", timeout)
    seconds = time.monotonic() - t
    _record("conform --cmd", status, seconds, expected)
    assert status != 3, stderr
    assert seconds < BOUND
    assert status == expected, ((pre, answer, post), stdout[-1500:], stderr)
    assert snapshot(golden) == before_g and snapshot(tmp) == before_t


@pytest.fixture()
def cmd_folder(tmp_path_factory):
    return tmp_path_factory.mktemp("c")


def _fresh(folder: Path) -> Path:
    for p in folder.iterdir():
        p.unlink()
    return folder


@settings(max_examples=60, **CI)
@given(cmd_input)
def test_fuzz_conform_cmd(small, cmd_folder, x):
    check_cmd(small, _fresh(cmd_folder), *x)


@pytest.mark.slow
def test_fuzz_conform_cmd_slow(small, cmd_folder):
    slow_tier("conform --cmd", cmd_input, lambda x: check_cmd(small, _fresh(cmd_folder), *x))


# --- golden verify on corrupted copies ----------------------------------------------------------

corruption = st.one_of(
    st.tuples(st.just("flip"), st.integers(0, 10**9), st.integers(1, 255), st.booleans()),     # (pos, xor, re-hash?)
    st.tuples(st.just("field"), st.integers(0, 10**9), st.sampled_from(
        ["tolerance", "inputs_binary64", "expected_binary64", "tags", "provenance", "certified_digits", "expected", "tier",
         "expected_error", "id", "inputs", "family"]), any_value),
    st.tuples(st.just("delete-file"), st.integers(0, 2), st.booleans(), st.none()),
    st.tuples(st.just("manifest"), st.sampled_from(["files", "families", "digest", "generator", "whole"]), any_value, st.booleans()),
    st.tuples(st.just("line"), st.integers(0, 10**9), any_value, st.none()),
)


def corrupt(g: Path, family: str, op) -> None:
    kind = op[0]
    path = g / f"{family}.jsonl"
    if kind == "flip":
        _, pos, xor, forge = op
        data = bytearray(path.read_bytes())
        data[pos % len(data)] ^= xor
        if forge:
            rehash(g, family, data=bytes(data))
        else:
            path.write_bytes(bytes(data))
    elif kind == "field":
        _, k, field, value = op
        lines = lines_of(g, family)
        c = lines[k % len(lines)]
        old = c.get(field)
        if isinstance(old, dict) and old:                # edit one entry of the field, deeper where it nests
            key = sorted(old)[k % len(old)]
            inner = old[key]
            if isinstance(inner, dict) and inner:
                inner[sorted(inner)[k % len(inner)]] = value
            else:
                old[key] = value
        elif isinstance(old, list) and old:
            old[k % len(old)] = value
        else:
            c[field] = value
        if lines_of(g, family) == lines:
            c[field] = [value, "edited"]                # make sure something changed
        rehash(g, family, lines)
    elif kind == "delete-file":
        _, which, drop_entry, _ = op
        victim = ["dms", "direction", "nadir"][which]
        (g / f"{victim}.jsonl").unlink()
        if drop_entry:
            m = json.loads((g / MANIFEST).read_text(encoding="utf-8"))
            del m["files"][victim]
            m["digest"] = set_digest(m["files"])
            (g / MANIFEST).write_text(json.dumps(m), encoding="utf-8")
    elif kind == "manifest":
        _, key, value, forge = op
        m = json.loads((g / MANIFEST).read_text(encoding="utf-8"))
        if key == "whole":
            m = value
        else:
            m[key] = value
            if forge and key == "files" and isinstance(value, dict):
                m["digest"] = set_digest(value)
        (g / MANIFEST).write_text(json.dumps(m), encoding="utf-8")
    elif kind == "line":
        _, k, value, _ = op
        raw = path.read_bytes().splitlines(keepends=True)
        raw[k % len(raw)] = json.dumps(value).encode() + b"\n"
        rehash(g, family, data=b"".join(raw))


def check_verify(small: Path, tmp: Path, family: str, ops) -> None:
    import shutil
    g = tmp / "g"
    shutil.copytree(small, g)
    before_bytes = snapshot(g)
    for op in ops:
        try:
            corrupt(g, family, op)
        except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError):
            pass                        # an earlier corruption removed what this one edits
    changed = snapshot(g) != before_bytes
    expected = 2 if changed else 0
    before = snapshot(g)
    t = time.monotonic()
    every = [a for f in ("dms", "direction", "nadir") for a in ("--family", f)]
    status, stdout, stderr = run("golden", "verify", "--dir", str(g), "--tier", "smoke", *every, "--no-progress")
    seconds = time.monotonic() - t
    _record("golden verify", status, seconds, expected)
    assert status != 3, stderr
    assert seconds < BOUND
    if expected == 2 and status == 0:
        if last_digit_only(small, g, family):
            STATS["golden verify"]["last digit within the 60-digit band"] += 1
        else:
            pytest.fail(f"a corrupted golden copy verified: {ops}")
    if status == 2:
        assert re.match(r"error: golden-(altered|missing): ", stderr), stderr
    assert snapshot(g) == before
    shutil.rmtree(g)


def last_digit_only(orig: Path, g: Path, family: str) -> bool:
    """Whether the copy differs from the original only by one unit in the last digit of one published
    number — the one edit a 60-digit recomputation cannot tell (docs/golden-integrity.md)."""
    try:
        a, b = lines_of(orig, family), lines_of(g, family)
    except (OSError, ValueError):
        return False
    diffs = [(x, y) for x, y in zip(a, b) if x != y]
    if len(a) != len(b) or len(diffs) != 1:
        return False
    x, y = diffs[0]
    if {k: v for k, v in x.items() if k != "expected"} != {k: v for k, v in y.items() if k != "expected"}:
        return False
    fields = [k for k in x["expected"] if x["expected"][k] != y["expected"].get(k)]
    if len(fields) != 1 or set(x["expected"]) != set(y["expected"]):
        return False
    from eo_reference.numbers import last_place
    old, new = x["expected"][fields[0]], y["expected"][fields[0]]
    return len(old) == len(new) and abs(Fraction(old) - Fraction(new)) == last_place(old)


verify_input = st.tuples(st.sampled_from(["dms", "direction", "nadir"]), st.lists(corruption, min_size=1, max_size=2))


@settings(max_examples=60, **CI)
@given(verify_input)
def test_fuzz_golden_verify(small, tmp_path_factory, x):
    check_verify(small, tmp_path_factory.mktemp("v"), *x)


@pytest.mark.slow
def test_fuzz_golden_verify_slow(small, tmp_path_factory):
    slow_tier("golden verify", verify_input, lambda x: check_verify(small, tmp_path_factory.mktemp("v"), *x))


def test_the_independent_judge_agrees_with_python():
    """The fuzz oracle itself: hex through float.fromhex, decimals through Fraction."""
    assert independent_value("0x1.8p1") == 3 and independent_value("0x") is None and independent_value("0xp") is None
    assert independent_value("1,5") == Fraction(3, 2) and independent_value("١٢٣") is None
    assert independent_value("1e401") is None and independent_value("0x1p1101") is None and independent_value(True) is None
    assert TIERS == ("smoke", "ci", "full")
