"""Golden data v2: reproducible draws, first-class error cases, the stated mix, planted float32/1e-12 candidates."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from eo_reference import conform
from eo_reference.candidates import planted
from eo_reference.errors import EOError
from eo_reference.golden import case_id, cases, golden_dir
from eo_reference.golden.distribution import MINIMUM_GENERIC_SHARE
from eo_reference.golden.families import UNITS, compute
from eo_reference.golden.strategies import named
from eo_reference.precision import working_precision

from .conftest import ROOT

FAMILIES = list(UNITS)
FLOAT_FAMILIES = FAMILIES     # every family has numeric fields (dms: deg)


def _generate_in_a_fresh_process(tmp, family, preamble):
    code = (f"{preamble}import sys, pathlib; from eo_reference.golden import generate; "
            f"generate.generate([{family!r}], 'smoke', 1, pathlib.Path(sys.argv[1]), progress=False)")
    r = subprocess.run([sys.executable, "-c", code, str(tmp)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return (tmp / f"{family}.jsonl").read_bytes()


def test_draws_do_not_depend_on_the_process_state(tmp_path):
    """The finding: importing eo_reference.cli first changed a drawn tacheometer case.  Now the same bytes
    whatever was imported or run before (a process that imports the CLI and runs Hypothesis first, one that does not)."""
    a = _generate_in_a_fresh_process(tmp_path / "plain", "tacheometer", "")
    busy = ("import eo_reference.cli, eo_reference.report; "
            "from hypothesis import given, strategies as st; "
            "given(st.lists(st.floats()))(lambda x: None)(); ")
    b = _generate_in_a_fresh_process(tmp_path / "busy", "tacheometer", busy)
    assert a == b and a.count(b"\n") == 10
    # and in-process, after all that, the drawn inputs are the committed ones
    committed = [json.loads(l) for l in (golden_dir() / "tacheometer.jsonl").read_text(encoding="utf-8").splitlines()]
    from eo_reference.golden.generate import draw
    drawn_ids = {case_id("tacheometer", i) for i, _ in draw("tacheometer", 30)}
    assert {c["id"] for c in committed if c["provenance"]["generator"] == "drawn"} & drawn_ids


def _reasons(family):
    return {case_id(family, i): (t, r) for i, t, r in named(family) if r is not None}


@pytest.mark.parametrize("family", FAMILIES)
def test_each_expected_error_is_raised_for_its_stated_reason(family):
    reasons = _reasons(family)
    errors = [c for c in cases(family, "full") if c["expected_error"] is not None]
    assert errors, family
    for c in errors:
        assert c["id"] in reasons, f"{c['id']}: an expected error without a stated reason"
        tags, reason = reasons[c["id"]]
        assert f"error:{c['expected_error']}" in tags and f"error:{c['expected_error']}" in c["tags"]
        with working_precision(60), pytest.raises(EOError) as info:
            compute(family, c["inputs"])
        assert info.value.code == c["expected_error"], c["id"]
        assert reason in info.value.message, (c["id"], info.value.message)
    assert {c["id"] for c in errors} == set(reasons), "a named error case is missing from the file"


def test_no_case_tagged_expected_error_has_values():
    for family in FAMILIES:
        for c in cases(family, "full"):
            assert ("expected-error" in c["tags"]) == (c["expected_error"] is not None), c["id"]


def test_camera_on_plane_and_the_retagged_near_case():
    by_id = {c["id"]: c for c in cases("tacheometer", "full")}
    assert any(c["expected_error"] == "camera-on-plane" for c in by_id.values())
    near = by_id["tacheometer-bd8c27d66fc9630a"]
    assert near["expected_error"] is None and "camera-near-plane" in near["tags"] and "expected-error" not in near["tags"]
    assert abs(float(near["expected"]["distance"])) < 0.01


def test_every_error_code_a_family_can_trigger_has_a_case():
    want = {"dms": {"dms-syntax"}, "direction": {"undefined-direction"}, "plane": {"too-few-points", "degenerate-plane"},
            "nadir": {"degenerate-plane"},
            "tacheometer": {"out-of-range", "camera-on-plane", "undefined-direction", "too-few-points", "degenerate-plane",
                            "bad-case"},
            "rotation": {"unknown-convention", "not-rotation"}, "collinearity": {"bad-case", "unknown-convention"},
            "jacobian": {"bad-case", "unknown-convention"},
            "resection": {"too-few-points", "degenerate-geometry", "bad-case", "unknown-convention"},
            "separate": {"too-few-points", "degenerate-geometry", "bad-case", "unknown-convention"}}
    manifest = json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))
    for family, codes in want.items():
        assert set(manifest["files"][family]["distribution"]["full"]["expected_errors"]) >= codes, family


def test_the_manifest_states_the_mix_and_it_is_true():
    manifest = json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))
    for family in FAMILIES:
        dist = manifest["files"][family]["distribution"]
        lines = list(cases(family, "full"))
        full = dist["full"]
        assert full["cases"] == len(lines) == manifest["files"][family]["cases"]["full"]
        assert full["generic"] == sum("generic" in c["tags"] for c in lines)
        assert full["generic_share"] >= MINIMUM_GENERIC_SHARE, family
        for tag, n in full["tags"].items():
            assert n == sum(tag in c["tags"] for c in lines), (family, tag)
        # boundaries are named, never generic
        assert not any("generic" in c["tags"] and ({"boundary", "expected-error"} & set(c["tags"])) for c in lines)


def test_generic_direction_and_rotation_have_no_special_values():
    for c in cases("direction", "full"):
        if "generic" in c["tags"]:
            dx, dy = c["inputs"]["dX"].lstrip("-"), c["inputs"]["dY"].lstrip("-")
            assert dx != dy and float(dx) != 0 and float(dy) != 0
    for c in cases("rotation", "full"):
        if "generic" in c["tags"] and c["inputs"]["mode"] == "angles-to-matrix":
            assert len({a.lstrip("-") for a in c["inputs"]["angles"]}) == 3


# --- planted candidates -------------------------------------------------------------------------
def _failed_generic_share(tmp_path, label, family, tier):
    pkg = planted.plant(label, tmp_path / label)
    s = conform.conform(family, tier, planted.command(), cwd=pkg)
    generic = {c["id"] for c in cases(family, tier) if "generic" in c["tags"]}
    failed = {f["id"] for f in s["failures"]} & generic
    return len(failed), len(generic)


@pytest.mark.parametrize("label", list(planted.PRECISION))
@pytest.mark.parametrize("family", FLOAT_FAMILIES)
def test_planted_candidates_fail_the_generic_cases(tmp_path, label, family):
    failed, total = _failed_generic_share(tmp_path, label, family, "ci")
    assert total > 0 and failed >= planted.GENERIC_FAIL_SHARE * total, (label, family, failed, total)


@pytest.mark.slow
@pytest.mark.parametrize("label", list(planted.PRECISION))
@pytest.mark.parametrize("family", FLOAT_FAMILIES)
def test_planted_candidates_fail_the_generic_cases_of_the_full_tier(tmp_path, label, family):
    failed, total = _failed_generic_share(tmp_path, label, family, "full")
    assert total > 0 and failed >= planted.GENERIC_FAIL_SHARE * total, (label, family, failed, total)
