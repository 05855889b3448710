"""The command line as a user meets it: outputs, keys, and every error code with exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from eo_reference import paper
from eo_reference.errors import CODES

from .conftest import ROOT, run_cli

ANGLES = ("rhumb", "gamma_Y", "gamma_YV", "alpha", "nu", "omega", "kappa")


@pytest.fixture(scope="module")
def example_json():
    r = run_cli("example", "357", "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_example_json_has_the_contracted_keys(example_json):
    assert set(example_json) == {"exact", "paper", "printed", "rigid"}
    for mode in ("exact", "paper"):
        chain = example_json[mode]
        assert set(chain["plane"]) >= {"A", "B", "C", "D", "method", "residuals", "max_abs_residual"}
        assert set(chain["plane"]["residuals"]) == {"100", "104", "105", "201", "205"}
        for key in ("camera_centre", "nadir"):
            assert set(chain[key]) == {"X", "Y", "Z"}
        assert set(chain["increments"]) == {"dX", "dY"} and chain["quarter"] == "III"
        for a in ANGLES:
            assert set(chain[a]) == {"deg", "rad", "dms"}
            assert all(isinstance(v, str) for v in chain[a].values())
    for row in example_json["printed"]:
        assert set(row) >= {"ref", "printed", "replayed", "exact", "verdict", "explanation"}


def test_example_human_table_mentions_every_figure():
    r = run_cli("example", "357")
    assert r.returncode == 0
    assert "342°20'07.961\"" in r.stdout and "22 of 24 printed figures reproduced" in r.stdout


def test_solve_on_the_357_case_file_equals_the_example_exact(example_json):
    r = run_cli("solve", "tacheometer", "--input", str(ROOT / "examples/tacheometer-357.json"), "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["exact"] == example_json["exact"]
    data = paper.case_357_json()
    data["model"] = "rigid"
    import tempfile, os
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "rigid.json")
        with open(p, "w", encoding="utf-8") as fh:
            json.dump(data, fh, ensure_ascii=False)
        r = run_cli("solve", "tacheometer", "--input", p, "--json")
    assert json.loads(r.stdout)["exact"] == example_json["rigid"]


def test_examples_case_file_is_the_paper_case():
    assert json.loads((ROOT / "examples/tacheometer-357.json").read_text(encoding="utf-8")) == paper.case_357_json()


def test_digits_sets_the_published_precision():
    r = run_cli("solve", "tacheometer", "--input", str(ROOT / "examples/tacheometer-357.json"), "--json", "--digits", "70")
    alpha = json.loads(r.stdout)["exact"]["alpha"]["deg"]
    assert len(alpha.replace(".", "")) == 70


def _case(tmp_path, **changes):
    data = paper.case_357_json()
    for k, v in changes.items():
        if v is None:
            data.pop(k)
        else:
            data[k] = v
    path = tmp_path / "case.json"
    path.write_text(json.dumps(data, ensure_ascii=False), encoding="utf-8")
    return path


def _points(*xyz):
    return [{"id": str(i), "xyz": list(p)} for i, p in enumerate(xyz)]


BAD = {
    "dms-syntax": dict(horizontal_angle="241°61'00\""),
    "too-few-points": dict(control_points=_points(("0", "-20", "0"), ("1", "-20", "0"))),
    "degenerate-plane": dict(control_points=_points(("0", "-20", "0"), ("1", "-20", "0"), ("2", "-20", "0"))),
    "camera-on-plane": dict(camera_centre=["0", "-20", "0"], camera_offset=None,
                            control_points=_points(("0", "-20", "0"), ("1", "-20", "0"), ("0", "-20", "1"))),
    "undefined-direction": dict(camera_centre=["0", "0", "5"], camera_offset=None,
                                control_points=_points(("0", "0", "0"), ("1", "0", "0"), ("0", "1", "0"))),
    "out-of-range": dict(zenith_distance="180°00'00\""),
    "bad-case": dict(calibration={"d_alpha": "0°21'38.2\"", "d_omega": "0°07'38.6\""}),
    "number-syntax": dict(station=["0", "zero", "0"]),
}


@pytest.mark.parametrize("code", sorted(BAD))
def test_each_error_code_is_reachable_with_exit_2_and_one_line(tmp_path, code):
    path = _case(tmp_path, **BAD[code])
    r = run_cli("solve", "tacheometer", "--input", str(path))
    assert r.returncode == 2
    assert r.stdout == ""
    assert r.stderr.count("\n") == 1 and r.stderr.startswith(f"error: {code}: "), r.stderr
    assert "Traceback" not in r.stderr
    j = run_cli("solve", "tacheometer", "--input", str(path), "--json")
    assert j.returncode == 2 and json.loads(j.stdout)["error"]["code"] == code


def test_bad_case_names_the_field(tmp_path):
    path = _case(tmp_path, control_points=[{"id": "1", "xyz": ["1", "2"]}])
    r = run_cli("solve", "tacheometer", "--input", str(path))
    assert r.returncode == 2 and "control_points[0].xyz" in r.stderr


def test_json_numbers_are_read_through_their_text(tmp_path):
    """A bare JSON number is taken as the decimal written, identical to the same text in a string."""
    text = json.dumps(paper.case_357_json()).replace('"-19.550"', "-19.550")
    path = tmp_path / "case.json"
    path.write_text(text, encoding="utf-8")
    a = run_cli("solve", "tacheometer", "--input", str(path), "--json")
    b = run_cli("solve", "tacheometer", "--input", str(ROOT / "examples/tacheometer-357.json"), "--json")
    assert a.returncode == 0 and a.stdout == b.stdout


@pytest.mark.parametrize("args", [["frobnicate"], ["example", "358"], ["solve", "tacheometer"],
                                  ["example", "357", "--digits", "12"]])
def test_misuse_is_a_clean_error(args):
    r = run_cli(*args)
    assert r.returncode == 2 and r.stderr.startswith("error: ") and "Traceback" not in r.stderr


def test_unreadable_file_and_bad_json_have_their_codes(tmp_path):
    r = run_cli("solve", "tacheometer", "--input", str(tmp_path / "missing.json"))
    assert r.returncode == 2 and r.stderr.startswith("error: unreadable: ")
    (tmp_path / "x.json").write_text("{not json", encoding="utf-8")
    r = run_cli("solve", "tacheometer", "--input", str(tmp_path / "x.json"))
    assert r.returncode == 2 and r.stderr.startswith("error: bad-json: ") and "x.json line 1" in r.stderr


def test_error_codes_are_documented():
    for code in BAD:
        assert code in CODES


def test_a_missing_optional_dependency_names_its_extra():
    """`golden generate` needs python-flint (it records Arb certificates); without it: missing-extra, exit 2,
    naming the `golden` extra, which holds it with sympy (pyproject.toml; review finding 5: it named `arb`)."""
    code = ("import sys; sys.modules['flint'] = None; from eo_reference.cli import main; "
            "sys.exit(main(['golden', 'generate', '--family', 'dms', '--tier', 'smoke', '--dir', sys.argv[1], '--no-progress']))")
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([sys.executable, "-c", code, d], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("error: missing-extra:") and "eo-reference[golden]" in r.stderr


def test_a_closed_pipe_ends_quietly():
    """`eo-reference conventions | head -1`: the reader has gone; no traceback, status 141 as for SIGPIPE."""
    code = ("import os, sys; r, w = os.pipe(); os.close(r); os.dup2(w, 1); "
            "from eo_reference.cli import main; sys.exit(main(['conventions']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 141 and r.stderr == "", r.stderr


def test_options_a_command_does_not_use_are_refused():
    for args in (["audit", "--digits", "40"], ["golden", "verify", "--digits", "40"], ["conventions", "--digits", "40"]):
        r = run_cli(*args)
        assert r.returncode == 2 and r.stderr.startswith("error: usage:"), args
