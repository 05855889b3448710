"""bearing64 against eo-reference's golden `direction` family, through its pytest plugin.

Run with ``pytest`` (tier ci) or ``pytest --eo-tier full``.
"""

import pytest

from bearing64 import UndefinedDirection, direction


@pytest.mark.eo_golden("direction")
def test_direction_matches_the_golden_case(golden_case, golden_check):
    inputs = golden_case["inputs"]
    try:
        answer = direction(float(inputs["dX"]), float(inputs["dY"]))
    except UndefinedDirection as exc:
        golden_check(golden_case, error=exc.code)
    else:
        golden_check(golden_case, answer)


@pytest.mark.eo_golden("direction", tier="smoke")
def test_a_wrong_quarter_is_reported_with_its_field(golden_case, golden_check):
    """The plugin's failure message names the case, the field, expected, got and the tolerance."""
    if golden_case["expected_error"] or golden_case["expected"]["quarter"] == "I":
        pytest.skip("needs a case outside quarter I")
    wrong = dict(direction(float(golden_case["inputs"]["dX"]), float(golden_case["inputs"]["dY"])), quarter="I")
    with pytest.raises(AssertionError) as failure:
        golden_check(golden_case, wrong)
    message = str(failure.value)
    assert golden_case["id"] in message and "quarter" in message and golden_case["expected"]["quarter"] in message
