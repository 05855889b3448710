"""No binary float on the oracle path: proved at run time and by reading the source."""

from __future__ import annotations

import ast
import sys
from fractions import Fraction

import pytest

from eo_reference import paper, tacheometer
from eo_reference.precision import certify, to_mpf, working_precision

from .conftest import ROOT


@pytest.fixture
def floats_forbidden(monkeypatch):
    """Make every float -> mpf conversion inside mpmath raise."""
    def refuse(*args, **kwargs):
        raise AssertionError(f"a float reached mpmath: {args[:1]}")
    for name, module in list(sys.modules.items()):
        if name.startswith("mpmath") and hasattr(module, "from_float"):
            monkeypatch.setattr(module, "from_float", refuse)
    yield


def test_the_guard_itself_works(floats_forbidden):
    import mpmath
    with pytest.raises(AssertionError):
        mpmath.mpf(0.5)


def test_the_whole_paper_chain_runs_without_a_float(floats_forbidden):
    result = paper.compute(40)
    assert result["printed"]
    certify(lambda: tacheometer.solve(paper.case_357()), 40)


def test_to_mpf_refuses_float():
    with working_precision(30):
        with pytest.raises(TypeError):
            to_mpf(0.1)
        assert to_mpf(Fraction(1, 10)) == to_mpf(Fraction(1, 10))


def test_reference_source_has_no_float_and_no_numpy():
    """No float literal, no float(), no numpy import anywhere in reference/."""
    for path in sorted((ROOT / "reference").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, float):
                raise AssertionError(f"{path}:{node.lineno}: float literal {node.value!r}")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "float":
                raise AssertionError(f"{path}:{node.lineno}: float() call")
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] + ([node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
                assert not any(n.split(".")[0] in ("numpy", "candidates", "tests") for n in names), f"{path}:{node.lineno}"
