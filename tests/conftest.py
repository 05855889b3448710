"""Shared test setup: mpmath state reset around every test, Hypothesis profiles, helpers."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings
from mpmath import mp

ROOT = Path(__file__).resolve().parent.parent  # the checkout (tests run from the repository)

settings.register_profile("ci", max_examples=40, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=150, deadline=None)
settings.register_profile("exhaustive", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(autouse=True)
def _mpmath_state():
    """Every test starts at mpmath's default precision and must leave it there."""
    mp.dps = 15
    yield
    assert mp.dps == 15, "a module changed mpmath's global precision"
    mp.dps = 15


def run_cli(*args: str, input_text: str | None = None) -> subprocess.CompletedProcess:
    """Run ``python -m eo_reference`` as a user would."""
    return subprocess.run([sys.executable, "-m", "eo_reference", *args], capture_output=True, text=True,
                          cwd=ROOT, input=input_text, timeout=300)


# --- the derivation, once per session, on the other core ------------------------------------
# Deriving every generated file takes about two minutes of SymPy; it runs as a background
# process from the moment the freshness tests are collected, and those tests run last.
_DERIVE: dict = {}
FRESHNESS = "test_generated_fresh.py"


def pytest_collection_modifyitems(session, config, items):
    fresh = [i for i in items if i.path.name == FRESHNESS]
    if not fresh:
        return
    items[:] = [i for i in items if i.path.name != FRESHNESS] + fresh
    import tempfile
    root = Path(tempfile.mkdtemp(prefix="eo-derive-"))
    log = open(root / "derive.log", "w")
    _DERIVE.update(root=root, log=log, proc=subprocess.Popen(
        [sys.executable, "-m", "eo_reference.derivations", "--update", "--root", str(root)],
        stdout=log, stderr=subprocess.STDOUT, cwd=ROOT))


def derived_folders() -> dict[str, Path]:
    """Wait for the session's derivation; its output folders (relative name -> path)."""
    proc = _DERIVE["proc"]
    status = proc.wait(timeout=900)
    _DERIVE["log"].close()
    root = _DERIVE["root"]
    assert status == 0, (root / "derive.log").read_text(encoding="utf-8")
    return {f: root / f for f in ("reference/_generated", "candidates/_generated", "derivations/out")}


def pytest_sessionfinish(session, exitstatus):
    if "proc" in _DERIVE:
        if _DERIVE["proc"].poll() is None:
            _DERIVE["proc"].kill()
            _DERIVE["proc"].wait()
        import shutil
        shutil.rmtree(_DERIVE["root"], ignore_errors=True)
