"""Shared test setup: mpmath state reset around every test, Hypothesis profiles, helpers."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings
from mpmath import mp

ROOT = Path(__file__).resolve().parent.parent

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
    """Run ``python -m reference`` as a user would."""
    return subprocess.run([sys.executable, "-m", "reference", *args], capture_output=True, text=True,
                          cwd=ROOT, input=input_text, timeout=300)
