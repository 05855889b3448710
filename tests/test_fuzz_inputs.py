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
    else:
        data, extra = drawn
        path = folder / "case.json"
        path.write_bytes(data)
        argv = fz.argv_for(entry, path, extra)
    outcome, code = fz.run(argv, folder)
    STATS[entry][outcome] += 1
    if code:
        STATS[entry][f"code:{code}"] += 1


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
    got = STATS[entry] - before
    got["seconds"] = round(time.monotonic() - start)
    _record(entry, got)
    assert got["success"] + got["refusal"] >= SLOW_EXAMPLES


def _record(entry: str, counts: collections.Counter) -> None:
    fz.merge_figures("fuzz-results.json", entry, counts)
