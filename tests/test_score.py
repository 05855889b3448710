"""``conform --score``: errors in ulps of the correctly rounded binary64 expected value."""

from __future__ import annotations

import json
import math
import sys

from eo_reference import conform, score
from eo_reference.golden import cases

from .conftest import ROOT, run_cli

CANDIDATE = f"{sys.executable} -m eo_reference.candidates.numpy_f64"


def _answers(family, tier, shift):
    """Every numeric output the correctly rounded binary64 of the expected value, moved ``shift`` ulps up."""
    out = []
    for c in cases(family, tier):
        if c["expected"] is None:
            out.append({"id": c["id"], "error": c["expected_error"]})
            continue
        o = {}
        for k, v in c["expected"].items():
            if k in c["expected_binary64"]:
                x = float.fromhex(c["expected_binary64"][k])
                for _ in range(shift):
                    x = math.nextafter(x, math.inf)
                o[k] = x.hex()
            else:
                o[k] = v
        out.append({"id": c["id"], "outputs": o})
    return "".join(json.dumps(a) + "\n" for a in out)


def test_the_correctly_rounded_answer_scores_zero_and_a_neighbour_one():
    cs = list(cases("nadir", "ci"))
    zero = score.score("nadir", cs, _answers("nadir", "ci", 0))
    one = score.score("nadir", cs, _answers("nadir", "ci", 1))
    for field, row in zero["fields"].items():
        assert row["scored"] > 0 and row["max_ulps"] == "0", (field, row)
    for field, row in one["fields"].items():
        assert row["median_ulps"] == row["max_ulps"] == "1", (field, row)   # (the values here are normal numbers)


def test_a_relative_error_shows_in_ulps():
    cs = list(cases("direction", "ci"))
    lines = []
    for c in cs:
        if c["expected"] is None:
            lines.append({"id": c["id"], "error": c["expected_error"]})
        else:
            lines.append({"id": c["id"], "outputs": {k: (float(v) * (1 + 1e-12)).hex() if k in c["expected_binary64"] else v
                                                     for k, v in c["expected"].items()}})
    s = score.score("direction", cs, "".join(json.dumps(l) + "\n" for l in lines))
    med = float(s["fields"]["rhumb"]["median_ulps"])
    assert 1e-12 / 2**-52 / 2 < med < 1e-12 / 2**-52 * 2          # 1e-12 relative ≈ 4504 ulps (within a binade)
    assert len(s["fields"]["rhumb"]["worst"]) == score.WORST


def test_conform_score_cli_text_and_json(tmp_path):
    r = run_cli("conform", "--family", "rotation", "--cmd", CANDIDATE, "--tier", "smoke", "--score",
                "--report", str(tmp_path / "r.json"))
    assert r.returncode == 0 and "accuracy, family rotation" in r.stdout and "median" in r.stdout
    rep = json.loads((tmp_path / "r.json").read_text(encoding="utf-8"))
    assert set(rep["score"]["fields"]) >= {"m11", "angle1"}
    assert {"median_ulps", "p99_ulps", "max_ulps", "worst"} <= set(rep["score"]["fields"]["m11"])


def test_the_numpy_candidate_is_within_a_few_ulps_on_generic_direction_cases():
    cs = [c for c in cases("direction", "ci") if "generic" in c["tags"]]
    text = conform.run_candidate(CANDIDATE, cs, 300, ROOT)
    s = score.score("direction", cs, text)
    assert int(s["fields"]["rhumb"]["max_ulps"]) <= 8 and int(s["fields"]["direction"]["max_ulps"]) <= 8
