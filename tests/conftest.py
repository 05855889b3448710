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


# --- the derivation, once per session, beside the tests -------------------------------------
# Deriving every generated file takes about a minute and a half of SymPy; it runs as one background
# process from the start of the session (started by the controlling process only, also under
# pytest-xdist, and only when the freshness tests are part of the run), and those tests run last.
# The process writes its exit status to ``status`` in its folder; any worker waits for that file.
FRESHNESS = "test_generated_fresh.py"
_DERIVE_ENV = "EO_TEST_DERIVE_ROOT"
_DERIVE: dict = {}


def _runs_freshness(config) -> bool:
    fresh = (ROOT / "tests" / FRESHNESS).resolve()
    args = [a.split("::")[0] for a in config.args] or [str(ROOT / "tests")]
    for arg in args:
        path = Path(arg) if Path(arg).is_absolute() else Path(config.invocation_params.dir) / arg
        path = path.resolve()
        if path == fresh or (path.is_dir() and fresh.is_relative_to(path)):
            return True
    return False


def pytest_configure(config):
    if hasattr(config, "workerinput") or not _runs_freshness(config):
        return                                   # a worker: the controller started it (its folder is in the environment)
    import tempfile
    root = Path(tempfile.mkdtemp(prefix="eo-derive-"))
    script = ("import subprocess, sys; log = open(sys.argv[1] + '/derive.log', 'w'); "
              "rc = subprocess.call([sys.executable, '-m', 'eo_reference.derivations', '--update', '--root', sys.argv[1]], "
              "stdout=log, stderr=subprocess.STDOUT); open(sys.argv[1] + '/status.tmp', 'w').write(str(rc)); "
              "__import__('os').replace(sys.argv[1] + '/status.tmp', sys.argv[1] + '/status')")
    _DERIVE.update(root=root, proc=subprocess.Popen([sys.executable, "-c", script, str(root)], cwd=ROOT,
                                               start_new_session=True))
    os.environ[_DERIVE_ENV] = str(root)


def pytest_collection_modifyitems(session, config, items):
    fresh = [i for i in items if i.path.name == FRESHNESS]
    items[:] = [i for i in items if i.path.name != FRESHNESS] + fresh


def derived_folders() -> dict[str, Path]:
    """Wait for the session's derivation; its output folders (relative name -> path)."""
    import time
    root = os.environ.get(_DERIVE_ENV)
    assert root, "the session's derivation was not started (run the freshness tests through pytest)"
    root = Path(root)
    deadline = time.monotonic() + 900
    while not (root / "status").exists():
        assert time.monotonic() < deadline, "the derivation took more than 15 minutes"
        time.sleep(0.2)
    status = (root / "status").read_text(encoding="utf-8")
    assert status == "0", (root / "derive.log").read_text(encoding="utf-8")
    return {f: root / f for f in ("reference/_generated", "candidates/_generated", "derivations/out")}


def pytest_unconfigure(config):
    if "proc" in _DERIVE:
        if _DERIVE["proc"].poll() is None:
            import signal
            os.killpg(_DERIVE["proc"].pid, signal.SIGKILL)     # the wrapper and its derivation
        _DERIVE["proc"].wait()
        import shutil
        shutil.rmtree(_DERIVE["root"], ignore_errors=True)
        os.environ.pop(_DERIVE_ENV, None)
