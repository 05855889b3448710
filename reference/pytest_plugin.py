"""The pytest plugin: run the golden cases inside an implementer's own test suite.

Installed with eo-reference (entry point ``pytest11``), it gives any project:

* the marker ``@pytest.mark.eo_golden("rotation")`` (optionally ``tier="smoke"``): the test is
  parametrized over the family's golden cases, one test per case, named by the case id (an unknown
  family or tier fails the collection with one line naming the choices);
* the fixture ``golden_case``: the case (``inputs``, ``expected``, ``expected_error``,
  ``tolerance`` …), exactly as in the golden file (numbers are decimal strings);
* the fixture ``golden_check``: ``golden_check(case, outputs)`` or
  ``golden_check(case, error="code")`` judges an answer as ``eo-reference conform`` would and
  fails with the case id, field, expected value, value got and tolerance;
* the options ``--eo-tier smoke|ci|full`` (default ``ci``; a marker's ``tier`` wins) and
  ``--eo-golden-dir DIR`` (default: the golden data installed with eo-reference).

A test marked with a family receives each case's ``inputs`` (numbers as decimal strings), runs the
implementation under test on them and passes its outputs to ``golden_check``: the README's section on
validating an implementation shows it, and ``examples/implementer/`` is a complete project doing it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from .golden import TIERS, cases
from .golden.names import UNITS

FAMILY_MARKER = "eo_golden"


def pytest_addoption(parser):
    group = parser.getgroup("eo-reference", "golden cases of eo-reference")
    group.addoption("--eo-tier", choices=TIERS, default="ci", help="golden tier to run (default ci)")
    group.addoption("--eo-golden-dir", type=Path, default=None, help="golden folder (default: the installed data)")


def pytest_configure(config):
    config.addinivalue_line("markers", f'{FAMILY_MARKER}(family, tier=None): parametrize over the golden cases of a family')


def pytest_generate_tests(metafunc):
    marker = metafunc.definition.get_closest_marker(FAMILY_MARKER)
    if marker is None or "golden_case" not in metafunc.fixturenames:
        return
    if not marker.args:
        raise pytest.UsageError(f"{metafunc.definition.nodeid}: @pytest.mark.{FAMILY_MARKER} needs a family name")
    family = marker.args[0]
    tier = marker.kwargs.get("tier") or metafunc.config.getoption("--eo-tier")
    where = f"{metafunc.definition.nodeid}: @pytest.mark.{FAMILY_MARKER}"
    # a typo is the test file's usage error: one line at collection, no traceback into eo-reference
    if family not in UNITS:
        pytest.fail(f"{where}: unknown family {family!r}; families: {', '.join(UNITS)}", pytrace=False)
    if tier not in TIERS:
        pytest.fail(f"{where}: unknown tier {tier!r}; tiers: {', '.join(TIERS)}", pytrace=False)
    folder = metafunc.config.getoption("--eo-golden-dir")
    selected = list(cases(family, tier, folder))
    if not selected:   # an empty family is a failure, never a silently empty suite
        raise pytest.UsageError(f"golden family {family!r} has no cases in tier {tier}")
    metafunc.parametrize("golden_case", selected, ids=[c["id"] for c in selected])


@pytest.fixture
def golden_case(request):
    """The golden case of this test (parametrized by the ``eo_golden`` marker)."""
    if not hasattr(request, "param"):
        raise pytest.UsageError("golden_case needs @pytest.mark.eo_golden(<family>) on the test")
    return request.param


def check(case: dict, outputs: dict | None = None, error: str | None = None) -> None:
    """Fail (AssertionError) unless the answer passes the case, naming every failing field."""
    __tracebackhide__ = True    # pytest shows the failing test's line and this message, not the plugin's source
    from .conform import case_problems

    if (outputs is None) == (error is None):
        raise TypeError("give exactly one of outputs and error")
    if not isinstance(case, dict) or "id" not in case:
        raise TypeError(f"golden_check(case, …): case must be a golden case (the golden_case fixture), got {type(case).__name__}")
    if outputs is not None and not isinstance(outputs, dict):
        raise TypeError(f"golden_check(case, outputs): outputs must be a dict of field -> value, got {type(outputs).__name__}")
    if error is not None and not isinstance(error, str):
        raise TypeError(f"golden_check(case, error=…): error must be an error code (str), got {type(error).__name__}")
    if outputs is not None:   # a Python float is a binary64: judged exactly, through its hex form
        outputs = {k: (v.hex() if isinstance(v, float) else v) for k, v in outputs.items()}
    answer = {"error": error} if error is not None else {"outputs": outputs}
    problems = case_problems(case, answer)
    if problems:
        lines = [f"golden case {case['id']} ({case['family']}) failed:"]
        lines += [f"  {field}: {message}" for field, message in problems]
        raise AssertionError("\n".join(lines))


@pytest.fixture
def golden_check():
    """``golden_check(case, outputs)`` / ``golden_check(case, error=code)``: judge one answer."""
    return check
