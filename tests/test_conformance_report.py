"""REPORT.md's conformance section states what benchmarks/conformance.json holds, and only for the golden data it ran on."""

import json

import pytest

from eo_reference.conformance_report import section
from eo_reference.errors import EOError

from .conftest import ROOT


def _root(tmp_path, edit):
    data = json.loads((ROOT / "benchmarks" / "conformance.json").read_text(encoding="utf-8"))
    edit(data)
    (tmp_path / "benchmarks").mkdir()
    (tmp_path / "benchmarks" / "conformance.json").write_text(json.dumps(data), encoding="utf-8")
    return tmp_path


def test_planted_bugs_are_counted_from_the_run(tmp_path):
    def drop_one(data):
        data["planted"]["bugs"] = data["planted"]["bugs"][1:]
        data["planted"]["bugs"][0]["caught"] = False
    bugs = json.loads((ROOT / "benchmarks" / "conformance.json").read_text(encoding="utf-8"))["planted"]["bugs"]
    text = section(_root(tmp_path, drop_one))
    n = len(bugs) - 1
    assert f"{n - 1} of {n} are caught" in text and bugs[0]["label"] not in text


def test_results_of_other_golden_data_are_refused(tmp_path):
    def alter(data):
        data["golden_sha256"]["nadir"] = "0" * 64
    with pytest.raises(EOError, match="nadir differ"):
        section(_root(tmp_path, alter))


def test_the_ulp_table_has_a_row_per_candidate_family_and_field():
    data = json.loads((ROOT / "benchmarks" / "conformance.json").read_text(encoding="utf-8"))
    text = section(ROOT)
    for r in data["candidates"]:
        for field, v in r.get("score", {}).get("fields", {}).items():
            assert f"| {r['candidate']} | {r['family']} | {field} | {v['scored']}" in text
