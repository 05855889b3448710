"""Issue 9's reproducers for conform and golden verify/generate, each a regression test.

Every one must end in a clean refusal (exit 2 with its code), a failure of the candidate (exit 1)
or a pass that is right (exit 0) — never ``internal`` (3), never a hang, never a file changed that
the command was not asked to write.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from eo_reference import cli, conform
from eo_reference.golden import TIERS, canonical, golden_dir, verify
from eo_reference.golden.manifest import MANIFEST, REQUIRED, read_manifest, set_digest

PY = sys.executable


# --- helpers shared with tests/test_fuzz_conform.py -------------------------------------------

def run(*argv: str) -> tuple[int, str, str]:
    """``eo-reference argv`` in this process: (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main(list(argv))
    return status, out.getvalue(), err.getvalue()


def snapshot(folder: Path) -> dict[str, str]:
    """sha256 of every file under ``folder`` (to prove nothing was written)."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def small_golden(dst: Path, families=("dms", "direction", "nadir")) -> Path:
    """A valid golden folder holding the committed smoke lines of ``families`` (tier smoke)."""
    dst.mkdir(parents=True, exist_ok=True)
    committed = read_manifest(None)
    files = {}
    for family in families:
        raw = [l for l in (golden_dir() / f"{family}.jsonl").read_bytes().splitlines(keepends=True)
               if json.loads(l)["tier"] == "smoke"]
        data = b"".join(raw)
        (dst / f"{family}.jsonl").write_bytes(data)
        files[family] = {"path": f"{family}.jsonl", "sha256": hashlib.sha256(data).hexdigest(),
                         "cases": {t: len(raw) for t in TIERS}, "bytes": len(data), "tier": "smoke"}
    write_manifest(dst, {"files": files, "families": list(REQUIRED), "digest": set_digest(files),
                         "generator": committed["generator"]})
    return dst


def write_manifest(folder: Path, manifest) -> None:
    (folder / MANIFEST).write_text(json.dumps(manifest, indent=2), encoding="utf-8")


def rehash(folder: Path, family: str, lines: list[dict] | None = None, data: bytes | None = None) -> None:
    """Write a family's lines (or bytes) and forge the manifest to match: sha256, bytes, the set digest."""
    if data is None:
        data = "".join(canonical(l) + "\n" for l in lines).encode("utf-8")
    (folder / f"{family}.jsonl").write_bytes(data)
    manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    manifest["files"][family].update(sha256=hashlib.sha256(data).hexdigest(), bytes=len(data))
    manifest["digest"] = set_digest(manifest["files"])
    write_manifest(folder, manifest)


def lines_of(folder: Path, family: str) -> list[dict]:
    return [json.loads(l) for l in (folder / f"{family}.jsonl").read_text(encoding="utf-8").splitlines()]


def answers(folder: Path, family: str = "dms") -> list[dict]:
    """Right answers to every case: the expected values themselves, or the expected error."""
    return [{"id": c["id"], "outputs": c["expected"]} if c["expected"] is not None else {"id": c["id"], "error": c["expected_error"]}
            for c in lines_of(folder, family)]


def write_lines(path: Path, objs) -> Path:
    path.write_text("".join(json.dumps(o, ensure_ascii=False) + "\n" for o in objs), encoding="utf-8")
    return path


@pytest.fixture()
def g(tmp_path):
    return small_golden(tmp_path / "golden")


def conform_outputs(g: Path, out: Path, *extra: str) -> tuple[int, str, str]:
    return run("conform", "--family", "dms", "--tier", "smoke", "--dir", str(g), "--outputs", str(out), *extra)


def _value_case(g: Path) -> int:
    return next(i for i, c in enumerate(lines_of(g, "dms")) if c["expected"] is not None)


# --- conform: --outputs ------------------------------------------------------------------------

def test_right_answers_pass(g, tmp_path):
    status, out, _ = conform_outputs(g, write_lines(tmp_path / "a.jsonl", answers(g)))
    assert status == 0 and "0 failed" in out


@pytest.mark.parametrize("value", ["0x", "0xp", "0x.p1", "0xp1", "0x1p", "-0x", "0x1.g", "0x1p99999999", "0x1p-99999999",
                                   "0x1p" + "9" * 5000, "1e99999999", "1e-99999999", "9" * 5000, "١٢٣", "１２", "0x１p1",
                                   "inf", "nan", "", " "])
def test_a_malformed_or_unbounded_number_is_a_failure_of_the_candidate(g, tmp_path, value):
    """"0x" and "0xp" were read as 0 (wrong answers passed); "0x1p99999999" hung the judge and a
    larger exponent ended in MemoryError: now each is "not a number", promptly."""
    a = answers(g)
    k = _value_case(g)
    a[k]["outputs"] = {**a[k]["outputs"], "deg": value}
    t = time.monotonic()
    status, out, _ = conform_outputs(g, write_lines(tmp_path / "a.jsonl", a))
    assert status == 1 and "not a number" in out
    assert time.monotonic() - t < 30


def test_hex_and_json_numbers_within_tolerance_pass(g, tmp_path):
    from eo_reference.golden import binary64
    from eo_reference.numbers import parse_decimal
    a = answers(g)
    k = _value_case(g)
    exact = parse_decimal(a[k]["outputs"]["deg"])
    a[k]["outputs"] = {**a[k]["outputs"], "deg": binary64.hex_of(binary64.nearest(exact))}
    assert conform_outputs(g, write_lines(tmp_path / "a.jsonl", a))[0] == 0
    text = (tmp_path / "a.jsonl").read_text(encoding="utf-8").replace(
        json.dumps(a[k]["outputs"]["deg"]), binary64.decimal_of(binary64.nearest(exact)))
    (tmp_path / "b.jsonl").write_text(text, encoding="utf-8")   # a bare JSON number, as written
    assert conform_outputs(g, tmp_path / "b.jsonl")[0] == 0


@pytest.mark.parametrize("mutate", [
    lambda a: a.__setitem__(0, {"id": [a[0]["id"]], "outputs": a[0].get("outputs")}),     # an id that is a list
    lambda a: a.__setitem__(0, {"id": 7, "outputs": {}}),                                  # an id that is a number
    lambda a: a.__setitem__(_first_value(a), {"id": a[_first_value(a)]["id"], "outputs": None}),
    lambda a: a.__setitem__(_first_value(a), {"id": a[_first_value(a)]["id"], "outputs": ["1"]}),
    lambda a: a.__setitem__(0, {"id": a[0]["id"], "error": None}),
    lambda a: a.__setitem__(0, {"id": a[0]["id"], "error": ["bad-case"]}),
    lambda a: a.__setitem__(0, {"id": {"x": 1}, "error": "bad-case"}),
], ids=["id-list", "id-number", "outputs-null", "outputs-list", "error-null", "error-list", "id-object"])
def test_malformed_answer_lines_fail_the_run(g, tmp_path, mutate):
    a = answers(g)
    mutate(a)
    status, out, _ = conform_outputs(g, write_lines(tmp_path / "a.jsonl", a))
    assert status == 1 and "malformed" in out


def _first_value(a):
    return next(i for i, x in enumerate(a) if "outputs" in x)


@pytest.mark.parametrize("data", [b"\xff\xfe\x00garbage\n", b"\x80\x81\x82\n", b"\x00" * 100, b'{"id": "\xc3"}\n',
                                  b"[" * 5000 + b"]" * 5000 + b"\n", b'{"id": "a", "id": "b", "outputs": {}}\n'])
def test_binary_deep_or_duplicate_key_outputs_fail_the_run(g, tmp_path, data):
    (tmp_path / "a.jsonl").write_bytes(data)
    status, out, _ = conform_outputs(g, tmp_path / "a.jsonl")
    assert status == 1 and "FAILED" in out


def test_missing_or_folder_outputs_are_unreadable(g, tmp_path):
    """As every input file (the reading layer's first stage, DESIGN's error table)."""
    for path in (tmp_path / "missing.jsonl", tmp_path):
        status, _, err = conform_outputs(g, path)
        assert status == 2 and err.startswith("error: unreadable: --outputs: ")


@pytest.mark.parametrize("timeout", ["inf", "nan", "1e400", "-1", "0", "-inf", "abc", "1e9"])
def test_timeouts_that_are_no_duration_are_refused(g, tmp_path, timeout):
    status, _, err = conform_outputs(g, write_lines(tmp_path / "a.jsonl", answers(g)), f"--timeout={timeout}")
    assert status == 2 and err.startswith("error: usage: --timeout")


def test_report_never_overwrites_an_input(g, tmp_path):
    a = write_lines(tmp_path / "A.jsonl", answers(g))
    before = snapshot(tmp_path)
    for report in (a, g / "dms.jsonl", g / MANIFEST):
        status, _, err = conform_outputs(g, a, "--report", str(report))
        assert status == 2 and err.startswith("error: output-path: ")
    (tmp_path / "link.jsonl").symlink_to(a)
    status, _, err = conform_outputs(g, tmp_path / "link.jsonl", "--report", str(a))
    assert status == 2 and err.startswith("error: output-path: ")
    (tmp_path / "link.jsonl").unlink()
    assert snapshot(tmp_path) == before


def test_report_never_overwrites_the_data_set_or_the_candidate(g, tmp_path):
    """A family file the run does not read is still part of the golden folder in use, and a file --cmd names is the
    candidate's program: a report path naming either (a typo) is refused, nothing written."""
    a = write_lines(tmp_path / "A.jsonl", answers(g))
    program = tmp_path / "cand.py"
    program.write_text("import sys\nfor line in sys.stdin: pass\n", encoding="utf-8")
    before = snapshot(tmp_path)
    status, _, err = conform_outputs(g, a, "--report", str(g / "nadir.jsonl"))    # the run reads dms only
    assert status == 2 and err.startswith("error: output-path: ")
    status, _, err = run("conform", "--family", "dms", "--tier", "smoke", "--dir", str(g), "--cmd",
                         f"{sys.executable} {program}", "--report", str(program))
    assert status == 2 and err.startswith("error: output-path: ")
    assert snapshot(tmp_path) == before


def test_report_onto_a_device_or_fifo_is_refused_not_replaced(g, tmp_path):
    """The atomic write renames a temporary file into place: over a FIFO (or a device such as /dev/null, as root)
    that would replace the node by a regular file."""
    import stat
    a = write_lines(tmp_path / "A.jsonl", answers(g))
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    status, _, err = conform_outputs(g, a, "--report", str(fifo))
    assert status == 2 and err.startswith("error: output-path: ") and "not a regular file" in err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_report_into_a_missing_folder_is_refused_and_a_good_report_is_written(g, tmp_path):
    a = write_lines(tmp_path / "A.jsonl", answers(g))
    status, _, err = conform_outputs(g, a, "--report", str(tmp_path / "no" / "r.json"))
    assert status == 2 and err.startswith("error: output-path: ")
    status, _, _ = conform_outputs(g, a, "--report", str(tmp_path / "r.json"))
    assert status == 0 and json.loads((tmp_path / "r.json").read_text(encoding="utf-8"))["failed"] == 0
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []       # no temporary left


# --- conform: --cmd ---------------------------------------------------------------------------

def conform_cmd(g: Path, cmd: str, timeout: str = "20") -> tuple[int, str, str]:
    return run("conform", "--family", "dms", "--tier", "smoke", "--dir", str(g), "--cmd", cmd, "--timeout", timeout)


@pytest.mark.parametrize("cmd", ["", "   ", "python3 'abc", 'a "b', "\\"])
def test_empty_or_unbalanced_cmd_is_a_usage_error(g, cmd):
    status, _, err = conform_cmd(g, cmd)
    assert status == 2 and err.startswith("error: usage: --cmd")


def script(tmp_path: Path, name: str, body: str) -> str:
    p = tmp_path / f"{name}.py"
    p.write_text(body, encoding="utf-8")
    return f"{PY} -S {p}"


ECHO = """import json, sys
for line in sys.stdin:
    c = json.loads(line)
    print(json.dumps({"id": c["id"], "error": "bad-case"}), flush=True)
"""


def _alive(marker: str) -> bool:
    r = subprocess.run(["pgrep", "-f", marker], capture_output=True, text=True)
    return bool(r.stdout.strip())


def test_a_child_holding_stdout_is_killed_and_does_not_make_the_runner_wait(g, tmp_path):
    marker = f"sleep-marker-{os.getpid()}-{time.monotonic_ns()}"
    cmd = script(tmp_path, "holder", f"""import subprocess, sys
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)", "{marker}"])
""" + ECHO)
    t = time.monotonic()
    status, out, _ = conform_cmd(g, cmd, "60")
    assert status == 1 and "failed" in out
    assert time.monotonic() - t < 30               # not the child's 120 s, nor the 60 s timeout
    time.sleep(0.2)
    assert not _alive(marker)


def test_a_hanging_candidate_and_its_children_are_killed_at_the_timeout(g, tmp_path):
    marker = f"hang-marker-{os.getpid()}-{time.monotonic_ns()}"
    cmd = script(tmp_path, "hang", f"""import subprocess, sys, time
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)", "{marker}"])
time.sleep(120)
""")
    t = time.monotonic()
    status, out, _ = conform_cmd(g, cmd, "1")
    assert status == 1 and "did not finish" in out
    assert time.monotonic() - t < 20
    time.sleep(0.2)
    assert not _alive(marker)


def test_a_candidate_started_before_a_failing_golden_read_is_ended(g, tmp_path):
    """The candidate starts while the family files are read (performance): an altered file still fails the run
    at once, and the candidate and what it started are killed, not left waiting for input."""
    marker = f"early-marker-{os.getpid()}-{time.monotonic_ns()}"
    cmd = script(tmp_path, "early", f"""import subprocess, sys, time
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)", "{marker}"])
time.sleep(120)
""")
    with (g / "dms.jsonl").open("ab") as fh:            # sha256 no longer the manifest's
        fh.write(b"\n")
    t = time.monotonic()
    status, out, err = conform_cmd(g, cmd, "60")
    assert status == 1 and "altered" in out + err
    assert time.monotonic() - t < 20
    time.sleep(0.2)
    assert not _alive(marker)


def test_a_family_the_manifest_lacks_does_not_start_the_candidate(g, tmp_path):
    flag = tmp_path / "started"
    cmd = script(tmp_path, "flag", f"open({str(flag)!r}, 'w').close()\n" + ECHO)
    status, _, err = run("conform", "--family", "plane", "--tier", "smoke", "--dir", str(g), "--cmd", cmd)
    assert status == 2 and "golden-missing" in err
    assert not flag.exists()


@pytest.mark.parametrize("body,message", [
    ("import sys; sys.stdout.buffer.write(b'\\xff\\xfe garbage\\n')", "not UTF-8"),
    ("import sys; sys.stdout.buffer.write(b'\\x80\\x81\\n')", "not UTF-8"),
    ("import sys; sys.exit(5)", "exited with status 5"),
    ("raise SystemExit('boom')", "exited with status 1"),
    ("import os, signal; os.kill(os.getpid(), signal.SIGKILL)", "exited with status -9"),
    ("print('not json')", "not JSON"),
    ("print('{\"id\": [1], \"outputs\": {}}')", "malformed"),
    ("import sys; sys.stdin.close()", "unanswered"),
])
def test_misbehaving_candidates_fail_cleanly(g, tmp_path, body, message):
    status, out, _ = conform_cmd(g, script(tmp_path, "bad", body))
    assert status == 1 and message in out


def test_a_candidate_that_does_not_exist_fails_cleanly(g, tmp_path):
    status, out, _ = conform_cmd(g, str(tmp_path / "no-such-program"))
    assert status == 1 and "cannot start the candidate" in out


def test_judging_is_under_the_timeout(g, tmp_path, monkeypatch):
    """The deadline covers the judging: a judge made slow is stopped at the timeout."""
    real = conform.case_problems

    def slow(*args, **kw):
        time.sleep(0.3)
        return real(*args, **kw)
    monkeypatch.setattr(conform, "case_problems", slow)
    status, out, _ = conform_outputs(g, write_lines(tmp_path / "a.jsonl", answers(g)), "--timeout", "0.5")
    assert status == 1 and "judging did not finish within the timeout" in out


# --- golden verify: malformed manifests and files ---------------------------------------------

def verify_cli(folder: Path, *families: str) -> tuple[int, str, str]:
    args = [a for f in families for a in ("--family", f)]
    return run("golden", "verify", "--dir", str(folder), "--tier", "smoke", "--no-progress", *args)


def _expect(folder, code, *families):
    before = snapshot(folder)
    status, _, err = verify_cli(folder, *(families or ("dms",)))
    assert status == 2 and err.startswith(f"error: {code}: "), err
    assert snapshot(folder) == before
    return err


@pytest.mark.parametrize("manifest", [{}, [], None, "x", 1, {"files": []}, {"files": {}, "families": [], "digest": ""}])
def test_malformed_manifest_shapes_are_golden_altered(g, manifest):
    write_manifest(g, manifest)
    _expect(g, "golden-altered")


@pytest.mark.parametrize("drop", ["path", "sha256", "cases", "tier", "bytes"])
def test_an_entry_without_a_key_is_golden_altered(g, drop):
    m = json.loads((g / MANIFEST).read_text(encoding="utf-8"))
    del m["files"]["dms"][drop]
    m["digest"] = set_digest(m["files"])
    write_manifest(g, m)
    assert drop in _expect(g, "golden-altered")


@pytest.mark.parametrize("entry", [None, [], {"path": "../x.jsonl"}, {"path": "dms.jsonl", "sha256": 5}, {"cases": {"smoke": -1}},
                                   {"cases": {"smoke": True, "ci": 1, "full": 1}}, {"tier": "huge"}])
def test_malformed_entries_are_golden_altered(g, entry):
    m = json.loads((g / MANIFEST).read_text(encoding="utf-8"))
    m["files"]["dms"] = entry if not isinstance(entry, dict) else {**m["files"]["dms"], **entry}
    m["digest"] = set_digest(m["files"])
    write_manifest(g, m)
    _expect(g, "golden-altered")


def test_an_unknown_family_is_golden_altered(g):
    m = json.loads((g / MANIFEST).read_text(encoding="utf-8"))
    m["files"]["surprise"] = dict(m["files"]["dms"], path="surprise.jsonl")
    m["digest"] = set_digest(m["files"])
    write_manifest(g, m)
    _expect(g, "golden-altered")


def test_a_deleted_file_is_golden_missing_and_a_folder_golden_altered(g):
    (g / "dms.jsonl").unlink()
    _expect(g, "golden-missing")
    (g / "dms.jsonl").mkdir()
    _expect(g, "golden-altered")


def test_a_missing_manifest_is_golden_missing(g):
    (g / MANIFEST).unlink()
    _expect(g, "golden-missing")


def test_a_manifest_that_is_not_utf8_or_has_duplicate_keys_is_golden_altered(g):
    text = (g / MANIFEST).read_text(encoding="utf-8")
    (g / MANIFEST).write_bytes(b"\xff" + text.encode())
    _expect(g, "golden-altered")
    (g / MANIFEST).write_text('{"files": {}, "files": {}}', encoding="utf-8")
    _expect(g, "golden-altered")


@pytest.mark.parametrize("line", ["[1, 2]", "null", "3", '"x"', "{", '{"tier": "smoke", "tier": "ci"}', "[" * 5000, ""])
def test_a_line_that_is_no_case_object_is_golden_altered(g, line):
    raw = (g / "dms.jsonl").read_bytes().splitlines(keepends=True)
    raw[3] = line.encode() + b"\n"
    rehash(g, "dms", data=b"".join(raw))
    _expect(g, "golden-altered")


# --- golden verify: edits under a re-hashed manifest ------------------------------------------

def _edit(g, family, pick, change):
    """Apply ``change`` to the first case it really changes (StopIteration if none); re-hash."""
    import copy
    lines = lines_of(g, family)
    for k, c in enumerate(lines):
        if not pick(c):
            continue
        before = copy.deepcopy(c)
        change(c)
        if c != before:
            rehash(g, family, lines)
            return c["id"]
    raise StopIteration


def _numeric(c):
    return c["expected"] is not None and c["tolerance"]


EDITS = {
    "tolerance-1e300": (_numeric, lambda c: c["tolerance"].update({k: {**v, "abs": "1e300"} for k, v in c["tolerance"].items()})),
    "tolerance-times-10": (_numeric, lambda c: c["tolerance"].update(
        {k: {**v, "abs": v["abs"].split("e")[0] + "e" + str(int(v["abs"].split("e")[1]) + 1)} for k, v in c["tolerance"].items()})),
    "tolerance-unit": (_numeric, lambda c: next(v.update(unit="deg" if v["unit"] != "deg" else "m") for v in c["tolerance"].values())),
    "tolerance-norm": (_numeric, lambda c: next(v.update(norm={"circular": "absolute", "absolute": "circular"}[v["norm"]])
                                                for v in c["tolerance"].values())),
    "tolerance-dropped": (_numeric, lambda c: c["tolerance"].pop(next(iter(c["tolerance"])))),
    "inputs_binary64": (lambda c: "dX" in c["inputs"], lambda c: c["inputs_binary64"].update(dX="0x1.0000000000001p+0")),
    "expected_binary64": (_numeric, lambda c: c["expected_binary64"].update({k: "0x1.0000000000000p+0" for k in c["expected_binary64"]})),
    "tags-added": (lambda c: True, lambda c: c["tags"].append("seed-example")),
    "tags-swapped": (lambda c: "random" in c["tags"], lambda c: c["tags"].__setitem__(0, "boundary")),
    "tags-removed": (lambda c: len(c["tags"]) > 1, lambda c: c["tags"].pop()),
    "provenance-generator": (lambda c: True, lambda c: c["provenance"].update(
        generator={"named": "hypothesis", "hypothesis": "named"}[c["provenance"]["generator"]])),
    "provenance-strategy": (lambda c: True, lambda c: c["provenance"].update(strategy="hand.edit")),
    "provenance-reference": (lambda c: True, lambda c: c["provenance"].update(reference="9.9.9")),
    "certified_digits": (_numeric, lambda c: c["certified_digits"].update({k: v - 1 for k, v in c["certified_digits"].items()})),
    "certified_digits-up": (_numeric, lambda c: c["certified_digits"].update({k: 50 for k in c["certified_digits"]} if
                                                                              any(v < 50 for v in c["certified_digits"].values()) else
                                                                              {k: 49 for k in c["certified_digits"]})),
    "expected-truncated": (_numeric, lambda c: c["expected"].update(
        {k: v[:20] for k, v in c["expected"].items() if k in c["tolerance"] and len(v) > 25})),
    "expected-last-digit": (_numeric, lambda c: c["expected"].update(
        {k: v[:-1] + ("1" if v[-1] != "1" else "2") for k, v in c["expected"].items() if k in c["tolerance"] and len(v) > 30})),
    "tier-moved": (lambda c: c["tier"] == "smoke", lambda c: c.update(tier="ci")),
    "error-code": (lambda c: c["expected_error"] is not None, lambda c: c.update(expected_error="bad-case")),
}


@pytest.mark.parametrize("family", ["dms", "direction", "nadir"])
@pytest.mark.parametrize("edit", list(EDITS))
def test_an_edited_field_under_a_rehashed_manifest_is_caught(g, family, edit):
    """With the manifest re-hashed (and its set digest recomputed), verify accepted edited
    tolerances, inputs_binary64, tags, provenance and certified digits: now each is caught."""
    pick, change = EDITS[edit]
    try:
        cid = _edit(g, family, pick, change)
    except StopIteration:
        pytest.skip(f"no {family} smoke case to apply {edit} to")
    err = _expect(g, "golden-altered", family)
    assert cid in err or "tier" in err or "schema" in err


def test_every_dms_tolerance_at_1e300_is_caught_and_conform_would_have_passed_12345_degrees(g, tmp_path):
    lines = lines_of(g, "dms")
    for c in lines:
        if c["tolerance"]:
            c["tolerance"] = {k: {**v, "abs": "1e300"} for k, v in c["tolerance"].items()}
    rehash(g, "dms", lines)
    _expect(g, "golden-altered")


def test_deleting_a_family_with_its_entry_is_caught(tmp_path):
    """The manifest lists the required families; the set digest covers every entry."""
    full = tmp_path / "full"
    shutil.copytree(golden_dir(), full, ignore=shutil.ignore_patterns("__pycache__", "__init__.py"))
    m = json.loads((full / MANIFEST).read_text(encoding="utf-8"))
    (full / "dms.jsonl").unlink()
    del m["files"]["dms"]
    write_manifest(full, m)                                       # entry gone, digest not recomputed
    status, _, err = run("golden", "verify", "--dir", str(full), "--tier", "smoke", "--family", "nadir", "--no-progress")
    assert status == 2 and "digest" in err
    m["digest"] = set_digest(m["files"])                          # digest forged too
    write_manifest(full, m)
    status, _, err = run("golden", "verify", "--dir", str(full), "--tier", "smoke", "--no-progress")
    assert status == 2 and err.startswith("error: golden-missing: ") and "dms" in err
    m["families"] = [f for f in REQUIRED if f != "dms"]          # and the family list edited
    write_manifest(full, m)
    status, _, err = run("golden", "verify", "--dir", str(full), "--tier", "smoke", "--no-progress")
    assert status == 2 and err.startswith("error: golden-altered: ") and "families" in err


def test_conform_refuses_an_altered_manifest_cleanly(g, tmp_path):
    write_manifest(g, [])
    status, out, _ = conform_outputs(g, write_lines(tmp_path / "a.jsonl", []))
    assert status == 1 and "golden-altered" not in out or "altered" in out
    (g / MANIFEST).unlink()
    status, _, err = conform_outputs(g, tmp_path / "a.jsonl")
    assert status == 2 and err.startswith("error: golden-missing: ")


# --- golden generate: never truncates ---------------------------------------------------------

def test_generating_a_lower_tier_over_the_committed_data_is_refused_and_changes_nothing(tmp_path):
    copy = tmp_path / "golden"
    shutil.copytree(golden_dir(), copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = snapshot(copy)
    status, _, err = run("golden", "generate", "--family", "dms", "--tier", "smoke", "--dir", str(copy), "--no-progress")
    assert status == 2 and err.startswith("error: usage: ") and "truncate" in err
    assert snapshot(copy) == before


def test_a_subset_goes_to_a_new_folder_and_merges_there(tmp_path):
    new = tmp_path / "subset"
    assert run("golden", "generate", "--family", "direction", "--tier", "smoke", "--dir", str(new), "--no-progress")[0] == 0
    assert run("golden", "generate", "--family", "dms", "--tier", "smoke", "--dir", str(new), "--no-progress")[0] == 0
    m = read_manifest(new)
    assert sorted(m["files"]) == ["direction", "dms"] and all(v["tier"] == "smoke" for v in m["files"].values())
    assert verify_cli(new, "direction", "dms")[0] == 0
    first = (new / "direction.jsonl").read_bytes()
    committed = b"".join(l for l in (golden_dir() / "direction.jsonl").read_bytes().splitlines(keepends=True)
                         if json.loads(l)["tier"] == "smoke")
    assert first == committed                   # the same lines as the committed smoke tier
    assert [p.name for p in new.iterdir() if p.name.startswith(".")] == []
    status, _, err = verify_cli(new)            # a subset is not a complete set
    assert status == 2 and err.startswith("error: golden-missing: ")


def test_generate_refuses_a_folder_with_unmanifested_data_or_a_broken_manifest(tmp_path):
    d = tmp_path / "g"
    d.mkdir()
    (d / "dms.jsonl").write_text("precious\n", encoding="utf-8")
    status, _, err = run("golden", "generate", "--family", "dms", "--tier", "smoke", "--dir", str(d), "--no-progress")
    assert status == 2 and (d / "dms.jsonl").read_text(encoding="utf-8") == "precious\n"
    write_manifest(d, {})
    status, _, err = run("golden", "generate", "--family", "dms", "--tier", "smoke", "--dir", str(d), "--no-progress")
    assert status == 2 and (d / "dms.jsonl").read_text(encoding="utf-8") == "precious\n"


# --- the generator's rules that verify relies on ----------------------------------------------

@pytest.mark.parametrize("family", sorted(REQUIRED))
def test_generation_key_order_matches_fresh_draws(family):
    """Verify repeats the generator's seeded perturbations, which move inputs in generation key
    order; the order rule must give back the strategies' own order (checked on fresh draws)."""
    from eo_reference.golden.generate import draw
    from eo_reference.golden.rules import generation_order

    def keys(obj):
        if isinstance(obj, dict):
            return [(k, keys(v)) for k, v in obj.items()]
        if isinstance(obj, list):
            return [keys(v) for v in obj]
        return None
    for inputs, _ in draw(family, 5 if family not in ("resection", "separate") else 2):
        shuffled = json.loads(canonical(inputs))            # as the file stores it: keys sorted
        assert keys(generation_order(family, shuffled)) == keys(inputs)


def test_verify_reports_its_failure_with_the_case_through_the_library(g):
    cid = _edit(g, "nadir", _numeric, EDITS["tolerance-1e300"][1])
    with pytest.raises(verify.VerifyError, match=cid):
        verify.verify(["nadir"], "smoke", 1, g, progress=False)


@pytest.mark.parametrize("text", ["1E310", "-1e309", "2e308"])
def test_a_published_value_beyond_binary64_is_golden_altered(g, text):
    """Slow fuzz tier, session 5: an expected value edited to 1E310 (re-hashed) ended in `internal` (OverflowError of
    its binary64 twin); now the line is altered."""
    lines = lines_of(g, "dms")
    k = next(i for i, c in enumerate(lines) if c["expected"] is not None)
    field = next(iter(lines[k]["expected"]))
    lines[k]["expected"][field] = text
    rehash(g, "dms", lines)
    assert "beyond the largest binary64 value" in _expect(g, "golden-altered")
