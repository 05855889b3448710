"""σ0 of noise-free resection/separate cases: its tolerance is relative to its own size.

A planted candidate answering σ0 = 0 (the rest of its answer honest float64) fails every noise-free
case; numpy_f64 itself passes them.  The generator refuses a noise-free case whose σ0 lies within
what binary64 inputs resolve (images at 15 digits of 6-decimal spots: σ0 ≈ 2e-14 mm)."""

from __future__ import annotations

import json
from fractions import Fraction

import pytest

pytest.importorskip("numpy")
pytest.importorskip("hypothesis")

from eo_reference.candidates.numpy_f64.families import FAMILIES as NUMPY   # noqa: E402
from eo_reference.conform import case_problems                              # noqa: E402
from eo_reference.golden import generate, strategies                        # noqa: E402
from eo_reference.golden.rules import NOISE_FREE_SIGMA0                     # noqa: E402
from eo_reference.resources import golden_dir                               # noqa: E402


def _answer(family: str, inputs: dict, planted: bool) -> dict:
    out = NUMPY[family](inputs)
    outputs = {k: float(v).hex() for k, v in out.items()}
    if planted:
        outputs["sigma0"] = "0"
    return {"outputs": outputs}


def _judged(family: str, case: dict) -> tuple[list, list]:
    honest = case_problems(case, _answer(family, case["inputs"], planted=False))
    planted = case_problems(case, _answer(family, case["inputs"], planted=True))
    return honest, planted


def _noise_free_lines(family: str) -> list[dict]:
    lines = [json.loads(raw) for raw in (golden_dir() / f"{family}.jsonl").read_text(encoding="utf-8").splitlines()]
    return [c for c in lines if c["expected"] and Fraction(c["expected"]["sigma0"]) <= NOISE_FREE_SIGMA0]


def test_committed_separate_noise_free_cases_fail_sigma0_zero_and_pass_numpy():
    cases = _noise_free_lines("separate")
    assert len(cases) >= 5          # the lecture's seed and the named noise-free cases
    for case in cases:
        honest, planted = _judged("separate", case)
        assert honest == [], (case["id"], honest)
        assert [f for f, _ in planted] == ["sigma0"], (case["id"], planted)
        assert Fraction(case["tolerance"]["sigma0"]["abs"]) <= Fraction(case["expected"]["sigma0"]) / generate.STATISTIC_RATIO \
            * (1 + Fraction(1, 100))      # the cap, up to the rounding up to 3 digits


def _named_noise_free(family: str, k: int):
    inputs, tags = [c[:2] for c in strategies.named_resection() if "noise-free" in c[1]][k]
    return family, inputs, tags, "smoke", f"named.{family}"


@pytest.mark.parametrize("family", ["resection", pytest.param("separate", marks=pytest.mark.slow)])
def test_a_freshly_built_noise_free_case_fails_sigma0_zero(family):
    line = generate.build(_named_noise_free(family, 0))
    sigma0 = Fraction(line["expected"]["sigma0"])
    assert Fraction(1, 10**12) < sigma0 <= NOISE_FREE_SIGMA0
    honest, planted = _judged(family, line)
    assert honest == [] and [f for f, _ in planted] == ["sigma0"]


@pytest.mark.slow
def test_the_generator_refuses_a_noise_free_case_at_the_binary64_floor(monkeypatch):
    # the former noise-free cases: 6-decimal spots, images at 15 significant digits (σ0 ≈ 2e-14 mm)
    monkeypatch.setattr(strategies, "NOISE_FREE_SPOT_PLACES", 6)
    monkeypatch.setattr(strategies, "NOISE_FREE_PLACES", None)
    inputs, tags = strategies.named_resection()[1][:2]
    with pytest.raises(RuntimeError, match="within what binary64 inputs resolve"):
        generate.build(("resection", inputs, tags, "smoke", "named.resection"))


def test_verify_rederives_the_cap():
    """A noise-free σ0 tolerance widened back to the rule without the cap is caught by verify's re-derivation."""
    from eo_reference.golden.verify import tolerance_problem

    case = _noise_free_lines("separate")[1]
    expected = {k: Fraction(v) for k, v in case["expected"].items()}
    cap = generate.statistic_cap("separate", "sigma0", expected)
    assert cap is not None and generate.capped_tolerance("separate", "sigma0", expected, 10 * cap) == cap
    assert generate.statistic_cap("separate", "X_S", expected) is None
    only = dict(case, tolerance={"sigma0": case["tolerance"]["sigma0"]})
    reference = {k: Fraction(v) for k, v in case["expected"].items()}
    slack = {k: Fraction(0) for k in reference}
    assert tolerance_problem("separate", only, reference, slack) is None
    widened = dict(case, tolerance={"sigma0": dict(case["tolerance"]["sigma0"], abs=generate._round_up(2 * cap))})
    problem = tolerance_problem("separate", widened, reference, slack)
    assert problem is not None and "sigma0" in problem
