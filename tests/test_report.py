"""REPORT.md is generated: the checked-in file must equal what `eo-reference report` writes now."""

from eo_reference.report import build_report

from .conftest import ROOT


def test_report_is_fresh():
    current = (ROOT / "REPORT.md").read_text(encoding="utf-8")
    assert current == build_report(), "REPORT.md is stale: run `make report` (eo-reference report)"
