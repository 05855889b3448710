"""Fuzzing the entry points with malformed inputs (issue 9): exit 0, or exit 2 with a known code;
never ``internal``, never a hang, never a file changed.

CI tier: a few hundred inputs per entry point, mostly refused early (seconds).  Slow tier
(``-m slow``): at least 10,000 per entry point with degenerate geometry too; it writes its
figures to docs/fuzz-results.md (``python -m pytest tests/test_fuzz_inputs.py -m slow``).
"""

from __future__ import annotations

import collections
import json
import subprocess
import sys
import time

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from . import fuzz_inputs as fz
from .conftest import ROOT

CI_EXAMPLES = 200
SLOW_EXAMPLES = 10_000
SLOW_SOLVER_EXAMPLES = 100
_SETTINGS = dict(deadline=None, database=None, suppress_health_check=list(HealthCheck))

STATS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)


def _one(entry: str, drawn, folder) -> None:
    if entry == "rotation":
        argv = drawn
        deserved = fz.argv_refusal_deserved(argv)
    else:
        data, extra = drawn
        path = folder / "case.json"
        path.write_bytes(data)
        argv = fz.argv_for(entry, path, extra)
        deserved = fz.refusal_deserved(data) or fz.argv_refusal_deserved(argv)
    outcome, code = fz.run(argv, folder)
    STATS[entry]["inputs"] += 1
    STATS[entry][outcome] += 1
    if code:
        STATS[entry][f"code:{code}"] += 1
    if outcome == "success" and deserved:
        STATS[entry]["silent acceptance"] += 1
        raise fz.Defect(f"exit 0 for an input that deserves a refusal ({deserved}): {argv}")


def _strategy(entry: str, cheap: bool):
    return fz.rotation_argv() if entry == "rotation" else fz.case_input(entry, cheap)


def _tier(entry: str, examples: int, cheap: bool, tmp_path_factory, derandomize: bool = True):
    folder = tmp_path_factory.mktemp("fuzz")

    @settings(max_examples=examples, derandomize=derandomize, **_SETTINGS)
    @given(_strategy(entry, cheap))
    def check(drawn):
        _one(entry, drawn, folder)

    check()


@pytest.mark.parametrize("entry", fz.ENTRY_POINTS)
def test_fuzz_ci_tier(entry, tmp_path_factory):
    # the solvers are the costly part: in the CI tier the resections see only inputs refused before solving
    cheap = entry.startswith("resect")
    _tier(entry, CI_EXAMPLES, cheap, tmp_path_factory)
    assert sum(STATS[entry][k] for k in ("success", "refusal")) >= CI_EXAMPLES


@pytest.mark.parametrize("argv,code", [
    (["rotation", "--convention", "sxyz", "--angles", "1" * 5000, "0", "0"], "too-large"),
    (["rotation", "--convention", "sxyz", "--angles", "١٢٣", "0", "0"], "number-syntax"),
])
def test_subprocess_runs_end_in_time(argv, code):
    """A few inputs through a real process with a timeout: the hang check the in-process guard cannot give."""
    r = subprocess.run([sys.executable, "-m", "eo_reference", *argv], capture_output=True, text=True, timeout=fz.HANG_SECONDS)
    assert r.returncode == 2 and r.stderr.startswith(f"error: {code}: "), r.stderr


@pytest.mark.parametrize("payload,code", [(b"[" * 100_000 + b"]" * 100_000, "too-large"), (b"\xff\xfe\x00\xd8", "bad-encoding")])
def test_subprocess_file_inputs_end_in_time(tmp_path, payload, code):
    path = tmp_path / "case.json"
    path.write_bytes(payload)
    for argv in (["resect", "--input", str(path)], ["solve", "tacheometer", "--input", str(path)],
                 ["conventions", "identify", "--input", str(path)]):
        r = subprocess.run([sys.executable, "-m", "eo_reference", *argv], capture_output=True, text=True,
                           timeout=fz.HANG_SECONDS)
        assert r.returncode == 2 and r.stderr.startswith(f"error: {code}: "), r.stderr
    assert path.read_bytes() == payload


@pytest.mark.slow
@pytest.mark.parametrize("entry", fz.ENTRY_POINTS)
def test_fuzz_slow_tier(entry, tmp_path_factory):
    """10,000 inputs per entry point.  A resection that reaches the solver costs seconds, so the resection
    entry points get their 10,000 from edits refused before solving plus SLOW_SOLVER_EXAMPLES that may solve
    (all edits, degenerate geometry, bad starts)."""
    start = time.monotonic()
    before = collections.Counter(STATS[entry])
    resect = entry.startswith("resect")
    _tier(entry, SLOW_EXAMPLES, resect, tmp_path_factory)
    if resect:
        _tier(entry, SLOW_SOLVER_EXAMPLES, False, tmp_path_factory)
    got = dict(STATS[entry] - before)
    for key in ("internal", "hang", "silent acceptance"):     # any of those fails the run: a recorded run had none
        got[key] = 0
    got["seconds"] = round(time.monotonic() - start)
    _record(entry, got)
    assert got["success"] + got["refusal"] >= SLOW_EXAMPLES


def _record(entry: str, counts: collections.Counter) -> None:
    fz.merge_figures("fuzz-results.json", entry, counts)


def test_report_section_shows_the_recorded_figures():
    """REPORT.md's "Hostile and careless input" has a row per recorded entry point, with its figures."""
    from eo_reference.report import fuzz_row, hardening_section

    text = hardening_section()
    for name in fz.STORES:
        for entry, figures in json.loads((ROOT / "docs" / name).read_text(encoding="utf-8")).items():
            assert "| " + " | ".join(fuzz_row(entry, figures)) + " |" in text
    row = fuzz_row("x", {"inputs": 7, "refusal": 2, "success": 5, "internal": 0, "hang": 0, "silent acceptance": 0,
                         "reached solver": 6, "drawn pose": 5, "code:usage": 2, "seconds": 9})
    assert row == ["x", "7", "2", "5", "0", "0", "0", "6", "drawn pose 5", "usage 2"]
    assert fuzz_row("old", {"success": 1, "refusal": 3})[1:8] == ["4", "3", "1", "0", "0", "—", "—"]


def test_labels_in_any_script_are_accepted_and_numbers_in_them_refused(tmp_path):
    """A point id is a label (DESIGN.md): "١٢٣" or "Пункт 3" solves and is echoed; the same digits in a
    number are refused.  The fuzz judge follows the same rule (its LABEL_KEYS)."""
    case = fz.BASES["resect"]()
    for label in ("١٢٣", "Пункт 3"):
        case["points"][2]["id"] = label
        data = json.dumps(case, ensure_ascii=False).encode()
        assert fz.refusal_deserved(data) is None
        (tmp_path / "case.json").write_bytes(data)
        outcome, code, out = fz.run_full(["resect", "--input", str(tmp_path / "case.json"), "--json"], tmp_path)
        assert outcome == "success" and label in json.loads(out)["residuals"], (code, out[:200])
    case["points"][2]["image"][0] = "١٢٣"
    data = json.dumps(case, ensure_ascii=False).encode()
    assert fz.refusal_deserved(data)
    (tmp_path / "case.json").write_bytes(data)
    assert fz.run(["resect", "--input", str(tmp_path / "case.json")], tmp_path) == ("refusal", "number-syntax")
