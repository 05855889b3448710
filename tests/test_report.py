"""REPORT.md is generated: the checked-in file must equal what `eo-reference report` writes now."""

from eo_reference.report import build_report

from .conftest import ROOT


def test_report_is_fresh():
    current = (ROOT / "REPORT.md").read_text(encoding="utf-8")
    assert current == build_report(), "REPORT.md is stale: run `make report` (eo-reference report)"


def test_the_targets_table_judges_each_target_by_its_figure():
    from fractions import Fraction

    from eo_reference import report
    from eo_reference.report import target_rows

    def job(s):
        return {"median_s": s}
    r = {"targets": {"resection 6 points certified at 50 digits": "≤ 20 ms", "golden verify, tier full": "≤ 14 s",
                     "conform --cmd overhead per 10,000 cases": "≤ 2 s", "resection 1,000 noisy points certified at 50 digits": "≤ 3 s",
                     "iterations of each run on noisy data": "≤ 6"},
         "oracle": {"gmpy2": {"resection, 6 error-free points: certified at 50 digits": job(0.013),
                              "resection, 6 noisy points: certified at 50 digits": job(0.027),
                              "resection, 1000 noisy points: certified at 50 digits": job(3.5)}},
         "golden_verify": {"verify": job(13.9)},
         "conform": {"overhead per 10,000 cases (end to end − candidate alone), s": {"median": 2.1}},
         "iterations": {"6 noisy points": {"60-digit run (closed-form start)": 5, "120-digit run, warm (from the 60-digit pose)": 7}}}
    got = {row[0]: row[2] for row in target_rows(r)}
    assert got == {"resection 6 points certified at 50 digits ≤ 20 ms": "error-free yes, noisy no",
                   "golden verify, tier full ≤ 14 s": "yes", "conform --cmd overhead per 10,000 cases ≤ 2 s": "no",
                   "resection 1,000 noisy points certified at 50 digits ≤ 3 s": "no",
                   "iterations of each run on noisy data ≤ 6": "no"}
    r["golden_verify"] = {"verify": job(30.2), "the same without re-deriving the tolerances (…)": job(12.0)}
    assert {row[0]: row[2] for row in target_rows(r)}["golden verify, tier full ≤ 14 s"] == "without the tolerances yes, full no"
    r["golden_verify"] = {"verify": job(30.2), "the same without re-deriving the tolerances (…)": job(14.5)}
    assert {row[0]: row[2] for row in target_rows(r)}["golden verify, tier full ≤ 14 s"] == "no"
    assert report._limit("≤ 20 ms") == Fraction(1, 50) and report._limit("≤ 6") == 6
    assert report._limit("below OpenCV SQPnP's, 0 wrong poses") is None
