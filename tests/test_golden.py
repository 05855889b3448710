"""Golden data and the conformance runner: integrity, determinism, strictness, and judging candidates."""

from __future__ import annotations

import json
import math
import random
import shutil
import subprocess
import sys
from fractions import Fraction

import jsonschema
import pytest

from eo_reference import conform
from eo_reference.candidates import planted
from eo_reference.golden import TIERS, binary64, case_id, cases, generate, golden_dir, parametrize, verify
from eo_reference.golden.families import UNITS
from eo_reference.golden.schema import line_schema

from .conftest import ROOT, run_cli

FAMILIES = list(UNITS)
CANDIDATE = f"{sys.executable} -m eo_reference.candidates.numpy_f64"


def test_binary64_agrees_with_the_platform_float():
    """Independent route: Python's own correctly rounded float() and float.hex()."""
    rnd = random.Random(7)
    for _ in range(3000):
        text = f"{rnd.randint(-10**9, 10**9)}.{rnd.randint(0, 10**9)}e{rnd.randint(-320, 300)}"
        x = float(text)
        if math.isinf(x):
            continue
        q = binary64.nearest(Fraction(text))
        assert Fraction(x) == q and binary64.hex_of(q) == x.hex() and binary64.ulp(q) == Fraction(math.ulp(x))
        assert Fraction(binary64.decimal_of(q)) == q


def test_manifest_and_files_are_consistent():
    manifest = json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))
    assert set(manifest["files"]) == set(FAMILIES)
    total = sum(v["cases"]["full"] for v in manifest["files"].values())
    size = sum(v["bytes"] for v in manifest["files"].values())
    assert total >= 10_000 and size < 40 * 2**20
    assert sum(v["cases"]["smoke"] for v in manifest["files"].values()) <= 10 * len(FAMILIES)   # ~10 a family


def test_every_family_has_named_boundary_and_error_cases():
    for family in FAMILIES:
        tags = {t for c in cases(family, "ci") for t in c["tags"]}
        assert "random" in tags, family
        assert "expected-error" in tags or family in ("jacobian",), family
        assert tags & {"boundary", "near-degenerate", "seed-example"}, family


def test_the_paper_357_is_a_tacheometer_case():
    from eo_reference import paper
    ids = {c["id"] for c in cases("tacheometer", "smoke")}
    assert case_id("tacheometer", paper.case_357_json()) in ids


def test_schema_is_strict():
    line = next(cases("plane", "smoke"))
    schema = line_schema("plane")
    jsonschema.validate(line, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**line, "surprise": 1}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**line, "expected": {**(line["expected"] or {}), "E": "1"}}, schema)


def test_generation_is_deterministic(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):   # (the committed-data test below regenerates every family once more)
        generate.generate(["direction"], "smoke", 1, d, progress=False)
    for f in ("direction.jsonl", "MANIFEST.json"):
        assert (a / f).read_bytes() == (b / f).read_bytes()


def _regenerated_equals_committed(tier: str, tmp_path):
    """Regenerate every family up to ``tier``: the committed lines of those tiers must be byte for byte the same
    (guards a code change that would silently change the golden data), and the schemas identical."""
    # as a user runs it: a fresh process (Hypothesis keeps process-wide state between test functions)
    # (through the library: Hypothesis's derandomised draws turn out to depend on the process's
    # memory layout: importing the CLI first shifts one tacheometer draw)
    code = ("import sys, pathlib; from eo_reference.golden import generate; "
            "generate.generate(None, sys.argv[2], 2, pathlib.Path(sys.argv[1]), progress=False)")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path), tier], capture_output=True, text=True, timeout=3600)
    assert r.returncode == 0, r.stderr
    manifest = json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))
    tiers = TIERS[:TIERS.index(tier) + 1]
    for family in FAMILIES:
        ours = (tmp_path / f"{family}.jsonl").read_bytes().splitlines()
        committed = [line for line in (golden_dir() / f"{family}.jsonl").read_bytes().splitlines()
                     if json.loads(line)["tier"] in tiers]
        assert len(ours) == manifest["files"][family]["cases"][tier] > 0, family   # (cumulative counts); an empty family fails
        assert ours == committed, family   # the same lines, byte for byte, in the same order
        assert (tmp_path / "schema" / f"{family}.json").read_bytes() == (golden_dir() / "schema" / f"{family}.json").read_bytes()


def test_committed_golden_data_is_what_the_code_generates_now(tmp_path):
    """The smoke tier of every family, regenerated (the full tier: the slow test below)."""
    _regenerated_equals_committed("smoke", tmp_path)


@pytest.mark.slow
def test_every_committed_golden_line_is_what_the_code_generates_now(tmp_path):
    """All 11,200 lines regenerated, byte for byte: an oracle change that moves any published digit, tolerance
    or certificate fails here (a speed-up must keep the data's bytes, or regenerate and say so)."""
    _regenerated_equals_committed("full", tmp_path)


def _copy_golden(tmp_path):
    dst = tmp_path / "golden"
    shutil.copytree(golden_dir(), dst)
    return dst


def test_verify_passes_on_the_committed_smoke_tier():
    counts = verify.verify(None, "smoke", 1, progress=False)
    assert sum(counts.values()) > 0


def test_verify_catches_an_altered_byte(tmp_path):
    g = _copy_golden(tmp_path)
    p = g / "nadir.jsonl"
    data = bytearray(p.read_bytes())
    data[200] = ord("7") if data[200] != ord("7") else ord("8")
    p.write_bytes(bytes(data))
    with pytest.raises(verify.VerifyError, match="sha256"):
        verify.verify(["nadir"], "smoke", 1, g, progress=False)


def test_verify_catches_an_altered_digit_even_with_a_forged_manifest(tmp_path):
    """Change one expected digit and re-hash the manifest: the recomputation names the case."""
    import hashlib
    g = _copy_golden(tmp_path)
    p = g / "direction.jsonl"
    lines = p.read_text(encoding="utf-8").splitlines()
    k = next(i for i, l in enumerate(lines) if json.loads(l)["expected"] and len(json.loads(l)["expected"]["rhumb"]) > 30)
    case = json.loads(lines[k])
    field = "rhumb"
    text = case["expected"][field]
    case["expected"][field] = text[:-3] + ("1" if text[-3] != "1" else "2") + text[-2:]   # two places from the end
    lines[k] = json.dumps(case, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    body = "\n".join(lines) + "\n"
    p.write_text(body, encoding="utf-8")
    manifest = json.loads((g / "MANIFEST.json").read_text(encoding="utf-8"))
    manifest["files"]["direction"]["sha256"] = hashlib.sha256(body.encode("utf-8")).hexdigest()
    from eo_reference.golden.manifest import set_digest
    manifest["digest"] = set_digest(manifest["files"])        # a forger recomputes the set digest too
    (g / "MANIFEST.json").write_text(json.dumps(manifest), encoding="utf-8")
    with pytest.raises(verify.VerifyError, match=case["id"]):
        verify.verify(["direction"], "full", 1, g, progress=False)


def test_golden_verify_cli_reports_altered_files(tmp_path):
    g = _copy_golden(tmp_path)
    (g / "dms.jsonl").write_text("{}\n", encoding="utf-8")
    r = run_cli("golden", "verify", "--family", "dms", "--dir", str(g), "--no-progress")
    assert r.returncode == 2 and r.stderr.startswith("error: golden-altered: ")


# --- the candidate and the runner ---------------------------------------------------------------

@pytest.mark.parametrize("family", FAMILIES)
def test_numpy_candidate_passes_the_ci_tier(family):
    s = conform.conform(family, "ci", CANDIDATE, cwd=ROOT)
    assert s["failed"] == 0 and s["passed"] == s["cases"] > 0, conform.summary_text(s)


@pytest.mark.slow
@pytest.mark.parametrize("family", FAMILIES)
def test_numpy_candidate_passes_the_full_tier(family):
    s = conform.conform(family, "full", CANDIDATE, cwd=ROOT)
    assert s["failed"] == 0 and s["passed"] == s["cases"], conform.summary_text(s)


def _answers(family, tier="smoke"):
    out = conform.run_candidate(CANDIDATE, list(cases(family, tier)), 300, ROOT)
    return [json.loads(l) for l in out.splitlines()]


def _judge_lines(family, lines):
    return conform.judge(family, list(cases(family, "smoke")), "".join(json.dumps(l) + "\n" for l in lines))


def test_runner_fails_on_missing_duplicated_unknown_and_malformed():
    good = _answers("plane")
    with pytest.raises(conform.ConformError, match="unanswered"):
        _judge_lines("plane", good[1:])
    with pytest.raises(conform.ConformError, match="duplicated"):
        _judge_lines("plane", good + good[:1])
    with pytest.raises(conform.ConformError, match="unknown id"):
        _judge_lines("plane", good + [{"id": "plane-0000000000000000", "outputs": {}}])
    with pytest.raises(conform.ConformError, match="malformed"):
        _judge_lines("plane", good[:-1] + [{"id": good[-1]["id"]}])
    with pytest.raises(conform.ConformError, match="not JSON"):
        conform.judge("plane", list(cases("plane", "smoke")), "{not json\n")
    with pytest.raises(conform.ConformError, match="zero cases"):
        conform.judge("plane", [], "")


def test_runner_fails_on_error_for_value_and_value_for_error():
    good = _answers("direction")
    cs = list(cases("direction", "smoke"))
    value_case = next(i for i, c in enumerate(cs) if c["expected"] is not None)
    error_case = next(i for i, c in enumerate(cs) if c["expected_error"] is not None)
    bad = list(good)
    bad[value_case] = {"id": cs[value_case]["id"], "error": "undefined-direction"}
    bad[error_case] = {"id": cs[error_case]["id"], "outputs": {"rhumb": "0"}}
    s = _judge_lines("direction", bad)
    assert s["failed"] == 2


def _run_failed(s, reason, cases):
    """A run-level failure: its reason, and every case of the tier counted (none as "1 failed")."""
    assert reason in s["run_error"] and s["cases"] == cases and s["failed"] == cases - s["passed"] > 0, s
    assert s["answered"] == s["cases"] - s["unanswered"]


def test_runner_fails_on_crash_and_timeout(tmp_path):
    fam = "dms"
    n = len(list(cases(fam, "smoke")))
    s = conform.conform(fam, "smoke", f"{sys.executable} -c 'import sys; sys.exit(3)'")
    _run_failed(s, "exited with status 3", n)
    assert s["answered"] == s["judged"] == s["passed"] == 0
    s = conform.conform(fam, "smoke", f"{sys.executable} -c 'import time; time.sleep(30)'", timeout=1)
    _run_failed(s, "did not finish", n)


def test_runner_fails_on_an_altered_golden_file(tmp_path):
    g = _copy_golden(tmp_path)
    with open(g / "dms.jsonl", "a", encoding="utf-8") as fh:
        fh.write("\n")
    s = conform.conform("dms", "smoke", CANDIDATE, folder=g, cwd=ROOT)
    assert "altered" in s["run_error"] and s["cases"] == s["passed"] == 0 and s["failed"] == 0
    assert "FAILED" in conform.summary_text(s)


def test_conform_cli_exit_codes_and_report(tmp_path):
    r = run_cli("conform", "--family", "nadir", "--cmd", CANDIDATE, "--tier", "smoke", "--report", str(tmp_path / "r.json"))
    assert r.returncode == 0 and "passed, 0 failed" in r.stdout
    rep = json.loads((tmp_path / "r.json").read_text(encoding="utf-8"))
    assert rep["failed"] == 0 and "distance" in rep["fields"]
    (tmp_path / "out.jsonl").write_text("", encoding="utf-8")
    r = run_cli("conform", "--family", "nadir", "--outputs", str(tmp_path / "out.jsonl"), "--tier", "smoke")
    assert r.returncode == 1
    r = run_cli("conform", "--family", "nope", "--outputs", str(tmp_path / "out.jsonl"))
    assert r.returncode == 2


# --- mutation proof -------------------------------------------------------------------------------

@pytest.mark.parametrize("label", list(planted.BUGS))
def test_planted_bug_is_caught_with_its_field(tmp_path, label):
    family, _, field = planted.BUGS[label]
    pkg = planted.plant(label, tmp_path / "mutant")
    s = conform.conform(family, "ci", planted.command(), cwd=pkg)
    assert s["failed"] > 0, label
    failed_fields = {p["field"] for f in s["failures"] for p in f["problems"]}
    assert field in failed_fields, (label, failed_fields)


@parametrize("nadir", tier="smoke")
def test_parametrize_helper_yields_cases(case):
    assert case["family"] == "nadir" and case["id"].startswith("nadir-")


def test_plugin_judges_python_floats_exactly(tmp_path):
    """An implementer's float answers are binary64 values: the plugin judges them through their hex form."""
    from eo_reference.pytest_plugin import check

    case = next(c for c in cases("direction", "smoke") if c["expected_error"] is None and c["expected"]["axis"] == "")
    good = {k: (float(v) if UNITS["direction"][k] != "text" else v) for k, v in case["expected"].items()}
    check(case, good)
    bad = dict(good, rhumb=good["rhumb"] + 1e-6)
    with pytest.raises(AssertionError, match="rhumb"):
        check(case, bad)
