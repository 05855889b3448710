"""The conformance runner: judge an implementation against the golden data.

The protocol is described in DESIGN.md, "Conformance protocol".

The runner writes ``{"id", "family", "inputs"}`` lines to the candidate's stdin and reads
``{"id", "outputs": {…}}`` or ``{"id", "error": "<code>"}`` lines from its stdout (or from a
file given with ``--outputs``).  Each numeric output is compared with the expected decimal
value under the case's own tolerance (absolute, in the field's unit; angles on the circle);
text outputs and error codes must be equal.  Outputs are read from their JSON text: a JSON
number or a decimal string is taken as written, a ``0x…p…`` string as binary64 hex.

It fails — never passes — on: zero cases, a golden file that is unreadable or differs from
its manifest, a missing, duplicated or unknown id, a malformed line, a candidate crash or
timeout, an error where a value was expected, a value where an error was expected, and a
missing output field, and an output field the family does not have (or a key on the answer line
besides ``id``, ``outputs``, ``error``): the protocol is strict, so a misspelt field is a failure
of its case, never silently ignored.  Exit status 0 all pass, 1 any failure, 2 misuse.

A failure of the run itself (no candidate, a crash or timeout, malformed output, unanswered
cases, unreadable golden data) is not counted as one failed case: :func:`conform` returns the
summary of the run with ``run_error`` (the reason) and the cases of the tier, how many were
answered, judged, passed, failed and unanswered.  Only a run whose output is complete in itself
— every line well-formed, the candidate finished with status 0 — but leaves cases unanswered
has its answered cases judged; otherwise nothing is judged.  Every case that did not pass counts
as failed (``failed = cases − passed``), so a failed run never exits 0.

Nothing the candidate writes can crash or hang the runner (docs/conform-hardening.md):

* every output line is read under limits (:data:`MAX_LINE_CHARS`, JSON nesting, duplicate keys
  refused) and every number under :data:`MAX_NUMBER_CHARS` and exponent bounds checked on the
  text *before* any conversion; a number outside them, or malformed hex (``"0x"``, ``"0xp"``,
  anything ``float.fromhex`` rejects), is *not a number* — a failure of that field, never 0;
* ``--timeout`` covers the candidate run *and* the judging (one deadline);
* the candidate runs in its own process group (session) and the whole group is killed when
  the candidate exits or the deadline passes, so a child holding stdout open neither survives
  nor makes the runner wait; its output is capped at :data:`MAX_OUTPUT_BYTES`;
* ``--report`` is checked before anything runs (not onto an input, its folder exists) and
  written atomically;
* the candidate is started once the manifest is read and lists every family asked for, and starts up
  while the family files are hashed and read; a failure before it is fed ends its process group.
"""

from __future__ import annotations

import contextlib
import gc
import json
import os
import re
import selectors
import shlex
import signal
import subprocess
import time
from fractions import Fraction
from pathlib import Path

from .errors import EOError
from .golden import binary64, in_tier
from .golden.names import UNITS
from .golden.manifest import family_entry, family_lines, read_manifest
from .reading import JsonNumber, decimal_parts, decode, loads_line, parse_decimal, read_bytes

#: longest candidate output line read (characters); a longer line is malformed
MAX_LINE_CHARS = 1 << 20
#: longest number text judged (the reading layer's limit: the exact decimal of any binary64 fits)
from .reading import MAX_EXPONENT, MAX_NUMBER_CHARS  # noqa: E402
#: binary exponents beyond ±1100 are outside binary64 (and not read); decimal ones: reading.MAX_EXPONENT
MAX_BINARY_EXPONENT = 1100
#: most bytes read from a candidate's stdout (and kept of its stderr)
MAX_OUTPUT_BYTES = 256 << 20
MAX_STDERR_BYTES = 64 << 10
#: longest --timeout accepted (seconds): one week
MAX_TIMEOUT = 7 * 24 * 3600
#: after the candidate exits, how long its remaining output is drained (its group is killed first)
DRAIN_SECONDS = 2

#: C99 hex text, with the blanks decimal text may have around it too (" \t\r\n")
_HEX = re.compile(r"[ \t\r\n]*([+-]?)0[xX]([0-9a-fA-F]*)(?:\.([0-9a-fA-F]*))?(?:[pP]([+-]?)([0-9]+))?[ \t\r\n]*")
#: the common spelling of a decimal (sign, ASCII digits, a point, an exponent of at most 3 digits), read in one
#: step by :func:`_decimal`; every other text goes to ``reading.decimal_parts``, which gives the same integers
_PLAIN = re.compile(r"([+-]?)([0-9]+)(?:\.([0-9]*))?(?:[eE]([+-]?[0-9]{1,3}))?")


class ConformError(Exception):
    """The run itself failed (not a per-case failure): it is reported and the run fails.

    ``output``: the candidate's stdout when it was read before the failure (a crash or a timeout), so
    that the summary can say how many cases it answered.
    """

    def __init__(self, message: str, output: bytes | None = None) -> None:
        super().__init__(message)
        self.output = output


#: the ``unit`` codes of the golden data (golden.names.UNITS) as the words the runner prints; golden/README.md
#: (reference/golden/readme.py) uses the same words for its tables and its list of the tolerance units
UNIT_WORDS = {"deg": "degrees", "angle": "degrees, compared on the circle (mod 360°)", "m": "object length unit (m)",
              "image": "image length unit (mm)", "1": "dimensionless", "mixed": "image unit per unit of the parameter",
              "text": "text, compared exactly"}


# --- arguments ---------------------------------------------------------------------------------

def check_timeout(value) -> Fraction:
    """A positive number of seconds (decimal text, read exactly), at most :data:`MAX_TIMEOUT`; ``usage`` otherwise
    (``inf``, ``nan``, ``1e400`` and negatives included)."""
    try:
        t = Fraction(value) if isinstance(value, int) else parse_decimal(str(value), "--timeout")
    except EOError:
        raise EOError("usage", f"--timeout {value!r} is not a number of seconds") from None
    if t <= 0 or t > MAX_TIMEOUT:
        raise EOError("usage", f"--timeout must be a number of seconds in (0, {MAX_TIMEOUT}], got {value!r}")
    return t


def command_words(cmd: str) -> list[str]:
    """The candidate's command line split as a POSIX shell would (no shell runs); ``usage`` if empty or unbalanced."""
    try:
        words = shlex.split(cmd)
    except ValueError as exc:
        raise EOError("usage", f"--cmd {cmd!r} cannot be split into words: {exc}") from None
    if not words:
        raise EOError("usage", "--cmd is empty: give the candidate's command line")
    return words


def read_outputs_file(path: Path) -> bytes:
    """The bytes of an ``--outputs`` file; ``unreadable`` if it is missing, a folder or not permitted (as every input
    file); a run that fails (ConformError) if it is larger than MAX_OUTPUT_BYTES."""
    try:
        return read_bytes(path, MAX_OUTPUT_BYTES)
    except EOError as exc:
        if exc.code == "too-large":
            raise ConformError(f"--outputs: {exc.message}") from None
        raise EOError(exc.code, f"--outputs: {exc.message}") from None


# --- golden cases ------------------------------------------------------------------------------

def family_names(spec: str) -> list[str]:
    """The families of ``--family``: one name, names joined by commas, or ``all``; ``usage`` for an unknown one."""
    names = list(UNITS) if spec == "all" else spec.split(",")
    for name in names:
        if name not in UNITS:
            raise EOError("usage", f"unknown family {name!r}; families: {', '.join(UNITS)}, or all")
    if len(set(names)) != len(names):
        raise EOError("usage", f"--family {spec!r} names a family twice")
    return names


def load_cases(family: str, tier: str, folder: Path | None = None, manifest: dict | None = None) -> list[dict]:
    """The golden cases of ``family`` up to ``tier``, after the manifest and sha256 checks.

    A missing manifest or file is ``golden-missing`` (EOError); an altered or malformed one makes
    the run fail (ConformError naming ``golden-altered``).
    """
    if family not in UNITS:
        raise EOError("usage", f"unknown family {family!r}; families: {', '.join(UNITS)}")
    try:
        manifest = manifest if manifest is not None else read_manifest(folder)    # a run of several families reads it once
        return [c for _, c in family_lines(manifest, family) if in_tier(c["tier"], tier)]
    except EOError as exc:
        if exc.code == "golden-altered":
            raise ConformError(f"golden data for {family} unreadable or altered: {exc.message}") from None
        raise


# --- reading the candidate's numbers -----------------------------------------------------------

def _value(x) -> Fraction:
    """The exact value of one candidate output (a JSON number's text, decimal or hex string).

    ValueError ("not a number") for anything else, for text longer than MAX_NUMBER_CHARS, and for
    an exponent outside the bounds — all checked on the text before it is converted.
    """
    n, p2, p10 = _parts(x)
    return n * Fraction(2) ** p2 * Fraction(10) ** p10


def _parts(x) -> tuple[int, int, int]:
    """:func:`_value` as integers ``(n, p2, p10)``: the value is exactly ``n·2**p2·10**p10``."""
    if not isinstance(x, str):          # JSON numbers arrive as their text (a str subclass)
        raise ValueError("not a number")
    if len(x) > MAX_NUMBER_CHARS:
        raise ValueError("too long")
    m = _HEX.fullmatch(x)               # C99 hex (blanks around it allowed, as around decimal text)
    if m is not None:
        sign, whole, frac, esign, exp = m.groups()
        if not whole and not frac:                    # "0x", "0x.", "0xp1": no digit at all
            raise ValueError("malformed hex: no digits")
        e = 0 if exp is None else int(exp) if len(exp) <= 6 else _exponent(exp)
        if e > MAX_BINARY_EXPONENT:
            raise ValueError("hex exponent out of range")
        n = int(whole + frac, 16) if frac else int(whole, 16)
        return (-n if sign == "-" else n), (-e if esign == "-" else e) - (4 * len(frac) if frac else 0), 0
    t = x.strip(" \t\r\n")
    if t.lstrip("+-")[:2].lower() == "0x":
        raise ValueError("malformed hex")
    try:
        n, p10 = _decimal(t)          # ASCII digits, length and exponent checked before conversion
    except EOError:
        raise ValueError("not a decimal") from None
    return n, 0, p10


def _decimal(text: str) -> tuple[int, int]:
    """``reading.decimal_parts(text)`` — the same ``(n, k)``, the same refusals —, with its common spelling
    (:data:`_PLAIN`: the golden decimals, JSON numbers) read in one regular-expression match: the length
    limit and the exponent bound are checked on the text before ``int()`` as there; anything else (blanks,
    a decimal comma, ``.5``, a longer exponent, any refusal) is read by ``decimal_parts`` itself."""
    m = _PLAIN.fullmatch(text) if len(text) <= MAX_NUMBER_CHARS else None
    if m is None:
        return decimal_parts(text)
    sign, whole, frac, exp = m.groups()
    if frac:
        n, k = int(whole + frac), -len(frac)
    else:
        n, k = int(whole), 0
    if exp is not None:
        e = int(exp)
        if e > MAX_EXPONENT or e < -MAX_EXPONENT:
            return decimal_parts(text)            # its too-large refusal
        k += e
    return (-n if sign == "-" else n), k


def _exponent(digits: str) -> int:
    """|exponent| from its text, bounded before int() (leading zeros dropped; more than 6 digits = huge)."""
    digits = digits.lstrip("0") or "0"
    return 10**7 if len(digits) > 6 else int(digits)


def _target(expected: str, tol: str, memo: dict) -> tuple[int, int, int, int]:
    """A golden field as integers over ``10**b``: ``(expected·10**b, tol·10**b, b, 10**b)`` with the least
    ``b ≥ 0`` that makes both integers (the decimals of the tolerance texts, which repeat, are read once)."""
    t = memo.get(tol)
    if t is None:
        t = memo[tol] = _decimal(tol)
    (en, ek), (tn, tk) = _decimal(expected), t
    b = -min(0, ek, tk)
    return en * _pow10(ek + b), tn * _pow10(tk + b), b, _pow10(b)


_POW10: dict[int, int] = {}


def _pow10(k: int) -> int:
    """``10**k`` (k ≥ 0), each power computed once per process (a run uses a few dozen)."""
    p = _POW10.get(k)
    if p is None:
        p = _POW10[k] = 10**k
    return p


def _error(g: tuple[int, int, int], target: tuple[int, int, int, int], angle: bool) -> tuple[int, int, int]:
    """The candidate's value ``g = n·2**p2·10**p10`` against a :func:`_target`, exactly, as integers over one
    common denominator ``D = 2**a·10**b`` (``a, b ≥ 0``, no Fraction): ``(error·D, tolerance·D, D)``; the
    error is ``|got − expected|``, for an angle its distance on the circle (mod 360, as families.distance)."""
    gn, g2, g10 = g
    E, T, b, D = target
    if g10 == 0:                         # binary64 hex, or a decimal integer
        gi = gn * D
    elif g10 + b >= 0:
        gi = gn * 10 ** (g10 + b)
    else:                                # the candidate's text has more decimals: b grows to -g10
        s = 10 ** (-g10 - b)
        gi, E, T, D = gn, E * s, T * s, D * s
    if g2 >= 0:
        gi <<= g2
    else:
        E, T, D = E << -g2, T << -g2, D << -g2
    err = abs(gi - E)
    if angle:
        turn = 360 * D
        err %= turn
        err = min(err, turn - err)
    return err, T, D


# --- running the candidate ---------------------------------------------------------------------

def _payload(cases: list[dict]) -> bytes:
    """The candidate's input: one ``{"id", "family", "inputs"}`` line per case (``json.dumps``' spelling)."""
    encode = json.JSONEncoder(ensure_ascii=False).encode          # json.dumps(…, ensure_ascii=False), one encoder
    return "".join([encode({"id": c["id"], "family": c["family"], "inputs": c["inputs"]}) + "\n"
                    for c in cases]).encode("utf-8")


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_candidate(cmd: str, cases: list[dict], timeout: float, cwd: Path | None = None,
                  deadline: float | None = None) -> str:
    """Run the candidate on the cases; its stdout as text.  ConformError on a crash, a timeout,
    output beyond MAX_OUTPUT_BYTES or output that is not UTF-8.

    The candidate is a new session (its own process group); when it exits — or the deadline
    passes — the whole group is killed, so nothing it started outlives the run.
    """
    deadline = deadline if deadline is not None else time.monotonic() + check_timeout(timeout)
    return finish_candidate(start_candidate(cmd, cwd), cases, timeout, deadline)


def start_candidate(cmd: str, cwd: Path | None = None) -> subprocess.Popen:
    """The candidate's process, started as a new session (its own process group), its pipes open; it waits
    for its input while the runner reads the golden data.  Every start is ended by :func:`finish_candidate`
    or, when the run fails before that, by :func:`end_candidate`."""
    words = command_words(cmd)
    try:
        return subprocess.Popen(words, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                cwd=cwd, start_new_session=True)
    except (OSError, ValueError) as exc:
        raise ConformError(f"cannot start the candidate: {exc}") from None


def end_candidate(proc: subprocess.Popen) -> None:
    """Kill the candidate's whole process group, close its pipes and reap it."""
    _kill_group(proc)
    for pipe in (proc.stdin, proc.stdout, proc.stderr):
        try:
            pipe.close()
        except OSError:
            pass
    if proc.poll() is None:
        proc.kill()
    proc.wait()


def finish_candidate(proc: subprocess.Popen, cases: list[dict], timeout, deadline: float) -> str:
    """Feed a started candidate the cases and read its stdout (see :func:`run_candidate`); the process group
    is ended in every case."""
    try:
        out, err, finished = _exchange(proc, _payload(cases), deadline)
    finally:
        end_candidate(proc)
    if finished == "timeout":
        raise ConformError(f"the candidate did not finish within {timeout} s (its process group was killed)", out)
    if finished == "too-much":
        raise ConformError(f"the candidate wrote more than {MAX_OUTPUT_BYTES} bytes (its process group was killed)")
    if proc.returncode != 0:
        tail = err.decode("utf-8", "replace").strip().splitlines()[-1:]
        raise ConformError(f"the candidate exited with status {proc.returncode}" + (f": {tail[0][:300]}" if tail else ""), out)
    return _text(out, "the candidate's output")


def _text(data: bytes, what: str) -> str:
    try:
        return decode(data, what)
    except EOError as exc:
        raise ConformError(f"{what} is not UTF-8 text: {exc.message}") from None


def _exchange(proc: subprocess.Popen, payload: bytes, deadline: float) -> tuple[bytes, bytes, str]:
    """Feed stdin and read stdout/stderr without blocking, until EOF, the deadline or the output cap.

    Returns (stdout, stderr, how): how is "done", "timeout" or "too-much".  Once the candidate
    itself has exited, its group is killed and the pipes drained for at most DRAIN_SECONDS.
    """
    sel = selectors.DefaultSelector()
    for pipe in (proc.stdin, proc.stdout, proc.stderr):
        os.set_blocking(pipe.fileno(), False)
    out, err = bytearray(), bytearray()
    pending = memoryview(payload)
    if pending:
        sel.register(proc.stdin, selectors.EVENT_WRITE)
    else:
        proc.stdin.close()
    sel.register(proc.stdout, selectors.EVENT_READ)
    sel.register(proc.stderr, selectors.EVENT_READ)
    exited_at = None
    try:
        while sel.get_map():
            now = time.monotonic()
            if exited_at is None and proc.poll() is not None:
                exited_at = now
                _kill_group(proc)          # the candidate is done: whatever it left behind goes too
            if exited_at is not None and now - exited_at > DRAIN_SECONDS:
                break
            if now >= deadline:
                return bytes(out), bytes(err), "timeout"
            for key, _ in sel.select(timeout=min(Fraction(1, 20), deadline - now)):
                if key.fileobj is proc.stdin:
                    try:
                        n = os.write(proc.stdin.fileno(), pending[:65536])
                    except (BrokenPipeError, OSError):
                        n = len(pending)   # the candidate stopped reading: judged on what it wrote
                    pending = pending[n:]
                    if not pending:
                        sel.unregister(proc.stdin)
                        proc.stdin.close()
                    continue
                try:
                    chunk = os.read(key.fileobj.fileno(), 65536)
                except BlockingIOError:
                    continue
                except OSError:
                    chunk = b""
                if not chunk:
                    sel.unregister(key.fileobj)
                elif key.fileobj is proc.stdout:
                    out += chunk
                    if len(out) > MAX_OUTPUT_BYTES:
                        return bytes(out), bytes(err), "too-much"
                elif len(err) < MAX_STDERR_BYTES:
                    err += chunk[: MAX_STDERR_BYTES - len(err)]
        remaining = max(0, deadline - time.monotonic())
        try:
            proc.wait(timeout=min(remaining, DRAIN_SECONDS) if exited_at is None else DRAIN_SECONDS)
        except subprocess.TimeoutExpired:
            return bytes(out), bytes(err), "timeout"
        return bytes(out), bytes(err), "done"
    finally:
        sel.close()


# --- judging -----------------------------------------------------------------------------------

def _check_deadline(deadline: float | None) -> None:
    if deadline is not None and time.monotonic() > deadline:
        raise ConformError("judging did not finish within the timeout")


def parse_answers(output_text: str, by_id: dict, deadline: float | None = None) -> dict[str, dict]:
    """The candidate's answers by id; ConformError for a malformed, unknown or duplicated line."""
    answers: dict[str, dict] = {}
    for n, line in enumerate(output_text.splitlines(), 1):
        _check_deadline(deadline)
        if not line.strip():
            continue
        if len(line) > MAX_LINE_CHARS:
            raise ConformError(f"output line {n} is longer than {MAX_LINE_CHARS} characters")
        try:
            obj = loads_line(line, f"candidate output line {n}")
        except EOError as exc:
            raise ConformError(f"output line {n} is not JSON: {exc.message}") from None
        if not isinstance(obj, dict) or "id" not in obj or ("outputs" in obj) == ("error" in obj):
            raise ConformError(f"output line {n} is malformed: it needs an id and exactly one of outputs, error")
        cid = obj["id"]
        if not isinstance(cid, str) or isinstance(cid, JsonNumber):       # a JSON number is no id
            raise ConformError(f"output line {n} is malformed: the id must be a string, got {_show(cid)}")
        if "outputs" in obj and not isinstance(obj["outputs"], dict):
            raise ConformError(f"output line {n} ({cid}) is malformed: outputs must be an object, got {_show(obj['outputs'])}")
        if "error" in obj and (not isinstance(obj["error"], str) or isinstance(obj["error"], JsonNumber)):
            raise ConformError(f"output line {n} ({cid}) is malformed: error must be a code string, got {_show(obj['error'])}")
        if cid not in by_id:
            raise ConformError(f"output line {n}: unknown id {_show(cid)}")
        if cid in answers:
            raise ConformError(f"output line {n}: duplicated id {cid}")
        answers[cid] = obj
    return answers


def _show(x) -> str:
    text = repr(x)
    return text if len(text) <= 80 else text[:77] + "..."


def judge(family: str, cases: list[dict], output_text: str | None, deadline: float | None = None,
          answers: dict | None = None) -> dict:
    """Compare candidate output lines with the golden cases; the summary (see module doc).  ``answers``:
    the lines already read by :func:`parse_answers` (then ``output_text`` is not read again)."""
    if not cases:
        raise ConformError("zero cases selected: nothing was judged")
    by_id = {c["id"]: c for c in cases}
    if answers is None:
        answers = parse_answers(output_text, by_id, deadline)
    missing = [cid for cid in by_id if cid not in answers]
    if missing:
        raise ConformError(f"{len(missing)} case(s) unanswered, e.g. {missing[0]}")
    fields: dict[str, list] = {}
    memo: dict[str, tuple[int, int]] = {}
    failures = []
    passed = 0
    for cid, case in by_id.items():
        _check_deadline(deadline)
        problems = case_problems(case, answers[cid], fields, memo)
        if problems:
            failures.append({"id": cid, "problems": [{"field": f, "message": m} for f, m in problems]})
        else:
            passed += 1
    return {
        "family": family, "cases": len(by_id), "answered": len(by_id), "judged": len(by_id), "passed": passed,
        "failed": len(failures), "unanswered": 0,
        "fields": {k: _field_summary(v) for k, v in fields.items()},
        "failures": failures,
    }


def _judge_answered(family: str, cases: list[dict], answers: dict, deadline: float | None) -> dict:
    """The summary of one family whose answers are incomplete: the answered cases judged, the others
    unanswered (and failed)."""
    answered = [c for c in cases if c["id"] in answers]
    if answered:
        s = judge(family, answered, None, deadline, answers)
    else:
        s = {"family": family, "passed": 0, "fields": {}, "failures": []}
    return {**s, "cases": len(cases), "answered": len(answered), "judged": len(answered),
            "failed": len(cases) - s["passed"], "unanswered": len(cases) - len(answered)}


def _not_judged(family: str, cases: list[dict], answered: int) -> dict:
    return {"family": family, "cases": len(cases), "answered": answered, "judged": 0, "passed": 0,
            "failed": len(cases), "unanswered": len(cases) - answered, "fields": {}, "failures": []}


def _answered_ids(output: bytes | str | None, by_id: dict) -> set[str]:
    """The cases a failed run's output answers: the known ids of lines that read as answers (read
    leniently, for the summary only: nothing here is judged)."""
    if not output:
        return set()
    text = output if isinstance(output, str) else output.decode("utf-8", "replace")
    ids = set()
    for line in text.splitlines():
        if not line.strip() or len(line) > MAX_LINE_CHARS:
            continue
        try:
            obj = loads_line(line, "candidate output")
        except EOError:
            continue
        if isinstance(obj, dict) and isinstance(obj.get("id"), str) and obj["id"] in by_id:
            ids.add(obj["id"])
    return ids


def _failed_run(family: str, names: list[str], per_family: dict, reason: str, answered: dict | None = None,
                answers: dict | None = None, deadline: float | None = None) -> dict:
    """The summary of a run that failed as a whole (``run_error``); see the module doc.

    ``answers`` (the lines read, when the output was well-formed) are judged; otherwise ``answered``
    gives each family's count of answered cases and nothing is judged.
    """
    summaries = {}
    for name in names:
        cases = per_family.get(name, [])
        if answers is not None:
            summaries[name] = _judge_answered(name, cases, answers, deadline)
        else:
            summaries[name] = _not_judged(name, cases, (answered or {}).get(name, 0))
    if len(names) == 1:
        return {**summaries[names[0]], "run_error": reason}
    return {**_several(family, summaries), "run_error": reason}


def _several(family: str, summaries: dict) -> dict:
    """The summary of several families judged in one run: each family's, and the totals beside them."""
    return {"family": family, "families": summaries, **_totals(summaries), "fields": {},
            "failures": [f for v in summaries.values() for f in v["failures"]]}


def _totals(summaries: dict) -> dict:
    return {k: sum(v[k] for v in summaries.values()) for k in ("cases", "answered", "judged", "passed", "failed",
                                                                  "unanswered")}


def _field_summary(stat: list) -> dict:
    """A field's line of the summary from what :func:`case_problems` gathered: ``[unit, cases, failed, worst
    error times D, D, worst case, its expected text]``; the worst error also in ulps of the expected value's binary64."""
    unit, cases, failed, err, D, worst_case, expected = stat
    worst = Fraction(err, D)
    value = parse_decimal(expected)
    # an expected 0 has no ulp of its own (the subnormal spacing would print ~1e310): no figure, as --score does
    ulps = "—" if value == 0 else _sci(worst / binary64.ulp(binary64.nearest(value)))
    return {"unit": unit, "cases": cases, "failed": failed, "worst_error": _sci(worst), "worst_ulps": ulps,
            "worst_case": worst_case}


_MISSING = object()


def case_problems(case: dict, ans: dict, fields: dict | None = None, memo: dict | None = None) -> list[tuple[str, str]]:
    """What is wrong with one answer (``{"outputs": …}`` or ``{"error": …}``) to one golden case.

    Each problem is (field, message); a numeric message names the expected value, the value
    got, the error in the field's unit and the tolerance.  ``fields``, when given, gathers the
    per-field statistics of :func:`judge` (cases, failures, the worst error and its case);
    ``memo`` keeps the integers of the golden decimal texts already read (tolerances repeat).
    """
    units = UNITS[case["family"]]
    problems = []
    if len(ans) > 2:     # id and one of outputs, error: anything else on the line is refused, not ignored
        problems += [("(answer)", f"unknown key {_show(k)} on the answer line (it holds id and outputs or error)")
                     for k in ans if k not in ("id", "outputs", "error")]
    if case["expected_error"] is not None:
        if "error" not in ans:
            problems.append(("(error)", f"expected error {case['expected_error']}, got a value"))
        elif ans["error"] != case["expected_error"]:
            problems.append(("(error)", f"expected error {case['expected_error']}, got {_show(ans['error'])}"))
        return problems
    if "error" in ans:
        return [("(error)", f"expected a value, got error {_show(ans['error'])}")]
    outputs = ans["outputs"]
    unknown = [k for k in outputs if k not in units]
    if unknown:
        problems += [(_show(k), f"unknown field: family {case['family']} has no output {_show(k)}") for k in unknown]
    tolerance = case["tolerance"]
    if memo is None:
        memo = {}
    for field, expected in case["expected"].items():
        got = outputs.get(field, _MISSING)
        if got is _MISSING:
            problems.append((field, "missing"))
            continue
        unit = units[field]
        if unit == "text":
            if not isinstance(got, str) or got != expected:
                problems.append((field, f"got {_show(got)}, expected {expected!r}"))
            continue
        try:
            g = _parts(got)
        except (ValueError, EOError, ZeroDivisionError, OverflowError):
            problems.append((field, f"not a number: {_show(got)}"))
            continue
        tol = tolerance[field]["abs"]
        err, ti, D = _error(g, _target(expected, tol, memo), unit == "angle")     # exact, in integers over D
        failed = err > ti
        if fields is not None:
            stat = fields.get(field)
            if stat is None:
                fields[field] = [unit, 1, int(failed), err, D, case["id"], expected]
            else:
                stat[1] += 1
                stat[2] += failed
                if err * stat[4] > stat[3] * D:    # a new worst case (exact: err/D > worst/D_worst)
                    stat[3:] = err, D, case["id"], expected
        if failed:
            problems.append((field, f"got {_as_written(got, g)}, expected {expected}: error {_sci(Fraction(err, D))} "
                                    f"> tolerance {tol} (unit: {UNIT_WORDS[unit]})"))
    return problems


def _as_written(got: str, parts: tuple[int, int, int]) -> str:
    """The candidate's value as it wrote it; a binary64 hex text also as a decimal of 17 significant digits
    (exact rational → mpf → text, no float), so that ``0x1.0000000000000p+0`` reads as 1.0."""
    n, p2, _ = parts
    if p2 == 0 and not _HEX.fullmatch(got):
        return _show(got)
    import mpmath

    from .precision import to_mpf, working_precision
    with working_precision(30):
        return f"{_show(got)} (= {mpmath.nstr(to_mpf(Fraction(n) * Fraction(2) ** p2), 17)})"


def _sci(q: Fraction) -> str:
    if q == 0:
        return "0"
    from .precision import to_mpf, working_precision
    import mpmath
    with working_precision(20):
        return mpmath.nstr(to_mpf(q), 3)


def _counts(s: dict, failed_run: bool) -> str:
    """The counts of a summary; a failed run also says how many cases were answered, judged, unanswered."""
    if not failed_run:
        return f"{s['cases']} cases, {s['passed']} passed, {s['failed']} failed"
    why = [f"{s['unanswered']} unanswered"] if s["unanswered"] else []
    why += [f"{s['answered'] - s['judged']} answered but not judged"] if s["answered"] > s["judged"] else []
    return (f"{s['cases']} cases, {s['answered']} answered, {s['judged']} judged, {s['passed']} passed, "
            f"{s['failed']} failed" + (f" ({', '.join(why)})" if why else ""))


#: what the judge's "worst ulps" measures (the --score table measures from the correctly rounded value instead)
WORST_ULPS_NOTE = ("(worst ulps: the worst case's error from the exact expected value, in ulps of that value's binary64; "
                   "--score ranks every case by its ulps from the correctly rounded binary64, so its max may come from "
                   "another case, and a correctly rounded answer scores 0)")


def summary_text(s: dict, failed_run: bool | None = None) -> str:
    """The summary as text; a failed run (``run_error``) opens with its reason."""
    top = failed_run is None
    failed_run = "run_error" in s if top else failed_run
    head = [f"conformance, family {s['family']}: FAILED: {s['run_error']}"] if top and failed_run else []
    if "families" in s:          # several families judged in one run
        parts = [summary_text(v, failed_run) for v in s["families"].values()]
        return "\n\n".join(head + parts + [f"all {len(s['families'])} families: {_counts(s, failed_run)}"])
    lines = head + [f"conformance, family {s['family']}: {_counts(s, failed_run)}"]
    if s["fields"]:
        lines += ["", f"{'field':22s} {'cases':>6s} {'failed':>6s} {'worst error':>12s} {'worst ulps':>11s}  "
                      f"{'worst case':28s}  unit"]
    for k, v in s["fields"].items():
        lines.append(f"{k:22s} {v['cases']:6d} {v['failed']:6d} {v['worst_error']:>12s} {v['worst_ulps']:>11s}  "
                     f"{v['worst_case']:28s}  {UNIT_WORDS[v['unit']]}")
    if s["fields"]:
        lines.append(WORST_ULPS_NOTE)
    for f in s["failures"][:20]:
        lines.append(f"FAIL {f['id']}: " + "; ".join(f"{p['field']}: {p['message']}" for p in f["problems"]))
    if len(s["failures"]) > 20:
        lines.append(f"… and {len(s['failures']) - 20} more failures")
    if top:
        lines.append(f"{s['passed']} passed, {s['failed']} failed" + (" (the run failed)" if failed_run else ""))
    return "\n".join(lines)


def report_inputs(outputs: Path | None, folder: Path | None, cmd: str | None = None) -> list[Path]:
    """What a report must never be written over: the ``--outputs`` file, the golden folder's data set (MANIFEST.json,
    README.md, the family files and schemas — the files the run reads and the rest of the set beside them; only where
    the folder holds a manifest, so that a mistaken ``--dir`` is not walked), and each file that ``--cmd`` names and
    that exists (the candidate's program or its data)."""
    from .golden import golden_dir
    g = folder or golden_dir()
    try:
        data = ([*g.glob("*.jsonl"), *g.glob("schema/*.json"), g / "README.md"]
                if (g / "MANIFEST.json").is_file() else [])
        named = [p for p in _named_files(cmd or "") if p.is_file()]
    except OSError:
        data, named = [], []
    return [p for p in (outputs, g / "MANIFEST.json", *data, *named) if p is not None]


def _named_files(cmd: str, depth: int = 2) -> list[Path]:
    """The paths a candidate's command line may name: each word, the part after ``=`` of an option
    (``--data=file``), the words of a word that is itself a command line (``sh -c '… cand.py'``, one level
    deeper), and for ``-m module`` its ``module.py`` and package folder."""
    try:
        words = shlex.split(cmd)
    except ValueError:       # an unterminated quote: conform refuses the command line itself
        return []
    out = []
    for i, w in enumerate(words):
        out.append(Path(w))
        if "=" in w:
            out.append(Path(w.split("=", 1)[1]))
        if depth > 1 and any(c.isspace() for c in w):
            out += _named_files(w, depth - 1)
        if w == "-m" and i + 1 < len(words):
            module = Path(*words[i + 1].split("."))
            out += [module.with_suffix(".py"), module / "__init__.py", module / "__main__.py"]
    return out


def _manifest(folder: Path | None) -> dict:
    try:
        return read_manifest(folder)
    except EOError as exc:
        if exc.code == "golden-altered":
            raise ConformError(f"golden data unreadable or altered: {exc.message}") from None
        raise


def conform(family: str, tier: str = "ci", cmd: str | None = None, outputs: Path | None = None,
            timeout: float = 600, folder: Path | None = None, cwd: Path | None = None, score: bool = False) -> dict:
    """Judge a candidate (``cmd``) or its saved output (``outputs``); the summary of :func:`judge`.

    ``family`` may name several families (``a,b`` or ``all``): one payload, one candidate run, and the
    summary holds each family's under ``families`` with the totals beside them.

    Arguments are checked before anything runs (``usage``); ``timeout`` bounds the run and the
    judging together.  The cyclic garbage collector is paused for the run: reading and judging build
    ~10⁶ acyclic objects, over which its passes cost as much as the reading itself.
    """
    with _gc_paused():
        return _conform(family, tier, cmd, outputs, timeout, folder, cwd, score)


@contextlib.contextmanager
def _gc_paused():
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _conform(family: str, tier: str, cmd: str | None, outputs: Path | None, timeout, folder: Path | None,
             cwd: Path | None, score: bool) -> dict:
    if (cmd is None) == (outputs is None):
        raise EOError("usage", "give exactly one of --cmd and --outputs")
    names = family_names(family)
    if score and len(names) > 1:
        raise EOError("usage", "--score takes one family")
    timeout = check_timeout(timeout)
    if cmd is not None:
        command_words(cmd)
    deadline = time.monotonic() + timeout
    early_failure = None
    try:
        data = read_outputs_file(outputs) if outputs is not None else None
    except ConformError as exc:          # the cases are still read, so that the summary can count them
        data, early_failure = None, str(exc)
    per_family: dict[str, list[dict]] = {}
    try:
        manifest = _manifest(folder)
    except ConformError as exc:
        return _failed_run(family, names, per_family, str(exc))
    for name in names:
        family_entry(manifest, name)             # golden-missing unless listed, before the candidate starts
    # the candidate starts once the manifest lists every family asked for, and starts up (its interpreter, its
    # imports) while the family files are read and checked; a run that fails before it is fed ends it
    try:
        proc = start_candidate(cmd, cwd) if cmd is not None else None
    except ConformError as exc:
        proc, early_failure = None, str(exc)
    try:
        for name in names:
            per_family[name] = load_cases(name, tier, folder, manifest)
        cases = [c for name in names for c in per_family[name]]
        if not cases:
            raise ConformError("zero cases selected: nothing was judged")
    except ConformError as exc:
        if proc is not None:
            end_candidate(proc)
        return _failed_run(family, names, per_family, str(exc))
    except BaseException:
        if proc is not None:
            end_candidate(proc)
        raise
    if early_failure is not None:                      # the candidate did not start, or the outputs file is too big
        return _failed_run(family, names, per_family, early_failure)
    by_id = {c["id"]: c for c in cases}
    try:
        if proc is not None:
            text = finish_candidate(proc, cases, timeout, deadline)    # one candidate run for every family asked for
        else:
            text = _text(data, f"--outputs {outputs}")
    except ConformError as exc:
        return _failed_run(family, names, per_family, str(exc), answered=_answered_by_family(exc.output, per_family))
    try:
        answers = parse_answers(text, by_id, deadline)
    except ConformError as exc:
        return _failed_run(family, names, per_family, str(exc), answered=_answered_by_family(text, per_family))
    missing = [cid for cid in by_id if cid not in answers]
    try:
        if missing:
            return _failed_run(family, names, per_family, f"{len(missing)} case(s) unanswered, e.g. {missing[0]}",
                               answers=answers, deadline=deadline)
        if len(names) == 1:
            summary = judge(family, cases, None, deadline, answers)
            if score:
                from .score import score as accuracy
                summary["score"] = accuracy(family, cases, text)
            return summary
        summaries = {name: judge(name, per_family[name], None, deadline, answers) for name in names if per_family[name]}
    except ConformError as exc:                   # the judging ran out of time
        return _failed_run(family, names, per_family, str(exc), answered=_answered_by_family(answers, per_family))
    return _several(family, summaries)


def _answered_by_family(output, per_family: dict) -> dict:
    """Each family's count of answered cases in a failed run's output (or in the answers already read)."""
    ids = output if isinstance(output, dict) else _answered_ids(output, {c["id"]: c for v in per_family.values() for c in v})
    return {name: sum(c["id"] in ids for c in cases) for name, cases in per_family.items()}
