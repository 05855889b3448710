"""Every reproducer of issue 9 for solve tacheometer, resect, rotation and conventions identify:
a clean refusal with its code, or a solved pose that says what it did — never ``internal``."""

from __future__ import annotations

import contextlib
import copy
import io
import json

import pytest

from eo_reference import examples, paper, reading, resection
from eo_reference.casefile import resection_case
from eo_reference.cli import main
from eo_reference.errors import CODES, EOError
from eo_reference.precision import working_precision

from .fuzz_inputs import identify_base


def cli(*argv: str) -> tuple[int, dict | None, str]:
    """In-process CLI with --json: (exit status, parsed stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([*argv, "--json"])
    return rc, (json.loads(out.getvalue()) if out.getvalue() else None), err.getvalue()


def code_of(result) -> str | None:
    rc, data, _ = result
    return data["error"]["code"] if rc == 2 else None


def _write(tmp_path, data, name="case.json") -> str:
    path = tmp_path / name
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        path.write_text(data if isinstance(data, str) else json.dumps(data, ensure_ascii=False), encoding="utf-8")
    return str(path)


def tacheometer(**changes) -> dict:
    d = paper.case_357_json()
    d.update(changes)
    return d


def aerial(**changes) -> dict:
    d = examples.aerial_case()
    d.update(changes)
    return d


ENTRIES = {
    "solve": (("solve", "tacheometer"), tacheometer),
    "resect": (("resect",), aerial),
    "separate": (("resect", "--method", "separate"), aerial),
    "identify": (("conventions", "identify"), identify_base),
}


def run_file(tmp_path, entry: str, data, *extra: str):
    argv, _ = ENTRIES[entry]
    path = _write(tmp_path, data)
    before = open(path, "rb").read()
    result = cli(*argv, "--input", path, "--digits", "30", *extra)
    assert open(path, "rb").read() == before, "the input file changed"
    assert result[0] in (0, 2), result
    return result


# --- the reading layer, in every reader ----------------------------------------------------------
LONG = "1" * 5000


@pytest.mark.parametrize("entry", ENTRIES)
def test_numbers_over_4300_digits_are_too_large(tmp_path, entry):
    base = ENTRIES[entry][1]()
    text = json.dumps(base)
    first = {"solve": '"-19.550"', "resect": '"1500"', "separate": '"1500"', "identify": '"10"'}[entry]
    assert first in text
    for replacement in (f'"{LONG}"', LONG):          # a string and a bare JSON number
        assert code_of(run_file(tmp_path, entry, text.replace(first, replacement, 1))) == "too-large"


@pytest.mark.parametrize("entry", ENTRIES)
@pytest.mark.parametrize("payload,code", [
    (b'{"kind": "\xff"}', "bad-encoding"),                       # invalid UTF-8
    (b"\xff\xfe{\x00\x00\xd8}\x00", "bad-encoding"),             # UTF-16 with a lone surrogate
    (b"\x00\x00\xfe\xff", "bad-encoding"),                       # UTF-32
    (b"[" * 5000 + b"]" * 5000, "too-large"),                    # nested 5,000 deep
    (b'{"a": 1, "a": 2}', "duplicate-key"),
    (b"{not json", "bad-json"),
    (b"", "bad-json"),
])
def test_broken_files_are_refused_with_their_code(tmp_path, entry, payload, code):
    assert code_of(run_file(tmp_path, entry, payload)) == code


@pytest.mark.parametrize("entry", ENTRIES)
def test_utf8_bom_and_utf16_with_bom_are_read(tmp_path, entry):
    text = json.dumps(ENTRIES[entry][1](), ensure_ascii=False)
    plain = run_file(tmp_path, entry, text.encode("utf-8"))
    assert plain[0] == 0, plain
    for data in (b"\xef\xbb\xbf" + text.encode("utf-8"), text.encode("utf-16")):
        assert run_file(tmp_path, entry, data)[1] == plain[1]


def test_messages_name_file_line_and_field(tmp_path):
    d = aerial()
    d["points"][2]["object"][1] = "１２"
    text = json.dumps(d, indent=1, ensure_ascii=False)
    path = _write(tmp_path, text)
    rc, data, _ = cli("resect", "--input", path)
    line = next(n for n, t in enumerate(text.splitlines(), 1) if "１２" in t)
    assert rc == 2 and data["error"]["code"] == "number-syntax"
    assert f"{path} line {line}, points[2].object[1]" in data["error"]["message"]


@pytest.mark.parametrize("digits", ["١٢٣", "１２３", "۱۲۳"])     # Arabic-Indic, fullwidth, Persian
def test_rotation_refuses_other_digit_scripts(digits):
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", digits, "0", "0")) == "number-syntax"
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", "1", "0", "0", "--digits", digits)) == "usage"


@pytest.mark.parametrize("digits", ["١٢٣", "１２３", "۱۲۳"])
def test_case_files_refuse_other_digit_scripts(tmp_path, digits):
    assert code_of(run_file(tmp_path, "solve", tacheometer(station=["0", digits, "0"]))) == "number-syntax"
    assert code_of(run_file(tmp_path, "solve", tacheometer(horizontal_angle=f"{digits}°20'44\""))) == "dms-syntax"
    d = aerial()
    d["camera"]["f"] = digits
    assert code_of(run_file(tmp_path, "resect", d)) == "number-syntax"


def test_rotation_number_limits():
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", LONG, "0", "0")) == "too-large"
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", "1e401", "0", "0")) == "too-large"
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", "1e9", "0", "0")) == "out-of-range"   # > 1000 turns
    assert code_of(cli("rotation", "--convention", "sxyz", "--matrix", *["1", "0", "0", "0", "1", "0", "0", "0", "1"],
                       "--tolerance", "-1")) == "out-of-range"
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", "1", "0", "0", "--digits", "1" * 5000)) == "usage"


def test_a_bad_decimal_in_deg_is_number_syntax(tmp_path):
    assert code_of(cli("rotation", "--convention", "sxyz", "--angles", "1", "x", "3")) == "number-syntax"
    d = aerial(initial={"position": ["1000", "2000", "1500"], "angles": ["2", "1.5x", "100"]})
    assert code_of(run_file(tmp_path, "resect", d)) == "number-syntax"


def test_reading_layer_unit():
    with pytest.raises(EOError) as e:
        reading.loads('{"a": {"b": 1, "b": 2}}', "x.json")
    assert e.value.code == "duplicate-key" and "x.json line 1, a.b" in e.value.message
    assert reading.parse_decimal("1e400") == 10**400
    assert reading.loads('{"x": [-0.5e-3, "٣"]}')["x"] == ["-0.5e-3", "٣"]
    for bad in ("NaN", "Infinity", "[1,]", "{'a': 1}", "01", '"\\ud800"'):
        with pytest.raises(EOError) as e:
            reading.loads(bad)
        assert e.value.code == "bad-json"
    assert set(["too-large", "unreadable", "bad-encoding", "bad-json", "duplicate-key"]) <= set(CODES)


def test_unreadable_inputs(tmp_path):
    for argv in ENTRIES.values():
        assert code_of(cli(*argv[0], "--input", str(tmp_path))) == "unreadable"            # a folder
        assert code_of(cli(*argv[0], "--input", str(tmp_path / "none.json"))) == "unreadable"


# --- resection geometry ---------------------------------------------------------------------------
def _resect(tmp_path, d, method="gauss-newton"):
    return run_file(tmp_path, "resect" if method == "gauss-newton" else "separate", d)


@pytest.mark.parametrize("f", ["0", "1e-300", "-153.24"])
def test_resection_focal_length_is_checked_before_dividing(tmp_path, f):
    d = aerial()
    d["camera"]["f"] = f
    assert code_of(_resect(tmp_path, d)) == "out-of-range"


def _solved_pose(result):
    rc, data, err = result
    assert rc == 0, (data, err)
    return [data["position"][k][:12] for k in "XYZ"], [w["code"] for w in data["warnings"]]


@pytest.mark.parametrize("start", [
    {"position": ["1500", "2300", "100"], "angles": ["0", "0", "0"]},            # on control point 1
    {"position": ["1e6", "1e6", "1e6"], "angles": ["0", "0", "0"]},               # 1e6 away
    {"position": ["1000", "2000", "1500"], "angles": ["-178", "1.5", "-80"]},     # upside down
])
def test_a_bad_start_is_replaced_by_the_closed_form_start_and_said(tmp_path, start):
    reference, _ = _solved_pose(_resect(tmp_path, aerial()))
    got, warnings = _solved_pose(_resect(tmp_path, aerial(initial=start)))
    assert got == reference and warnings == ["start-replaced"]


def test_a_good_start_is_kept_silently(tmp_path):
    got, warnings = _solved_pose(_resect(tmp_path, aerial(initial={"position": ["1001", "1999", "1490"],
                                                                   "angles": ["2.1", "-1.4", "99.9"]})))
    assert warnings == [] and got == _solved_pose(_resect(tmp_path, aerial()))[0]


def test_extreme_weights_and_scales_are_refused_with_their_threshold(tmp_path):
    d = aerial()
    d["points"][0]["weight"] = "1e300"
    assert code_of(_resect(tmp_path, d)) == "out-of-range"
    d = aerial()
    for p in d["points"]:
        p["object"] = [v + "e300" for v in p["object"]]
    assert code_of(_resect(tmp_path, d)) == "out-of-range"


def test_moderate_weights_and_small_scales_solve(tmp_path):
    d = aerial()
    d["points"][0]["weight"] = "1e6"
    assert _resect(tmp_path, d)[0] == 0
    d = aerial()
    for p in d["points"]:
        p["object"] = [v + "e-10" for v in p["object"]]      # once a false "the control points coincide"
    assert _resect(tmp_path, d)[0] == 0


def test_points_limits(tmp_path):
    many = [{"id": str(i), "image": ["1", "2"], "object": [str(i), "1", "2"]} for i in range(10_000)]
    assert code_of(_resect(tmp_path, aerial(points=many))) == "too-large"
    assert code_of(_resect(tmp_path, aerial(points=many[:resection.max_points("separate") + 1]), "separate")) == "too-large"
    pts = [{"id": str(i), "xyz": ["-20", str(i), str(i % 7)]} for i in range(10_001)]
    assert code_of(run_file(tmp_path, "solve", tacheometer(control_points=pts))) == "too-large"
    pairs = identify_base()["pairs"] * 51
    assert code_of(run_file(tmp_path, "identify", dict(identify_base(), pairs=pairs))) == "too-large"


def test_separate_with_three_points_is_refused(tmp_path):
    assert code_of(_resect(tmp_path, aerial(points=aerial()["points"][:3]), "separate")) == "too-few-points"
    rc, data, _ = _resect(tmp_path, aerial(points=aerial()["points"][:3]))
    assert rc == 0 and data["method"] == "gauss-newton" and "solutions" in data


def test_degenerate_geometry_is_proved_by_rank():
    """The design at the closed-form start of the worked example has full rank; with every image ray
    the same the case is refused as degenerate, before any division."""
    case = resection_case(aerial())
    with working_precision(40):
        prob = resection._Problem(case)
        start = prob.closed_form_starts()[0]
        rank, cond = resection.design_rank(prob, start)
    assert rank == 6 and cond > 1
    d = aerial()
    for p in d["points"]:
        p["image"] = ["0", "0"]
    with pytest.raises(EOError) as e:
        resection.validate_case(resection_case(d))
    assert e.value.code == "degenerate-geometry"


# --- tacheometer domains and conflicts -------------------------------------------------------------
@pytest.mark.parametrize("mz", ["500°00'00\"", "-90°00'00\"", "360°00'00\"", "200°00'00\""])
def test_zenith_place_domain(tmp_path, mz):
    assert code_of(run_file(tmp_path, "solve", tacheometer(zenith_place=mz))) == "out-of-range"


@pytest.mark.parametrize("field,value", [("horizontal_angle", "360°00'00\""), ("horizontal_angle", "-0°00'01\"")])
def test_circle_reading_domain(tmp_path, field, value):
    assert code_of(run_file(tmp_path, "solve", tacheometer(**{field: value}))) == "out-of-range"


def test_calibration_domain(tmp_path):
    d = tacheometer()
    d["calibration"] = dict(d["calibration"], d_kappa="181°00'00\"")
    assert code_of(run_file(tmp_path, "solve", d)) == "out-of-range"


def test_camera_centre_with_camera_offset_is_a_conflict(tmp_path):
    d = tacheometer(camera_centre=["1", "2", "3"])
    assert d["camera_offset"] is not None
    rc, data, _ = run_file(tmp_path, "solve", d)
    assert rc == 2 and data["error"]["code"] == "bad-case" and "camera_offset" in data["error"]["message"]


def test_camera_centre_behind_the_facade_is_warned(tmp_path):
    near = run_file(tmp_path, "solve", tacheometer())
    assert near[0] == 0 and near[1]["warnings"] == []
    # the paper's façade is about 0.19·X + 0.98·Y + 27 = 0 (Table 2), the station 27 m in front of it;
    # S mirrored through the plane (about (−10.3, −53, 1.5)) is behind it as seen along the line of sight
    far = tacheometer(camera_offset=None, camera_centre=["-10.3", "-53", "1.5"])
    rc, data, _ = run_file(tmp_path, "solve", far)
    assert rc == 0 and [w["code"] for w in data["warnings"]] == ["facade-behind-camera"]


def test_input_file_is_never_rewritten(tmp_path):
    d = copy.deepcopy(aerial())
    path = _write(tmp_path, d)
    before = sorted(p.name for p in tmp_path.iterdir())
    cli("resect", "--input", path, "--digits", "30")
    assert sorted(p.name for p in tmp_path.iterdir()) == before


# --- one reading layer, stated limits ---------------------------------------------------------------
def test_limits_doc_states_the_limits_in_force():
    from eo_reference import angles, rotation, tacheometer
    from .conftest import ROOT

    doc = (ROOT / "docs" / "limits.md").read_text(encoding="utf-8")
    stated = {
        f"**{reading.MAX_FILE_BYTES // 2**20} MiB**": True, f"**{reading.MAX_NESTING}**": True,
        f"**{reading.MAX_NUMBER_CHARS:,} characters**": True, f"**{reading.MAX_EXPONENT}**": True,
        f"**{reading.MAX_DIGITS}**": True, f"**{resection.MAX_POINTS}**": True,
        f"**{resection.max_points('separate')}** points": True,
        f"**{tacheometer.MAX_CONTROL_POINTS:,}**": True, f"**{rotation.MAX_PAIRS}**": True,
        f"**{angles.MAX_TURNS:,} turns**": True,
    }
    missing = [s for s in stated if s not in doc]
    assert not missing, missing


def test_no_reader_outside_the_reading_layer():
    """The modules on the path of a user's input neither parse JSON nor match digits with \\d or \\s."""
    from .conftest import ROOT

    for name in ("casefile", "numbers", "angles", "cli", "resection", "tacheometer", "rotation", "resources", "reading"):
        text = (ROOT / "reference" / f"{name}.py").read_text(encoding="utf-8")
        assert "json.load" not in text and ("read_text(" not in text or name == "reading"), name
        assert "\\d" not in text.replace("\\\\d", "") and "\\s" not in text.replace("\\\\s", ""), name


def test_identify_of_pairs_that_do_not_discriminate_is_refused_not_run_for_minutes(tmp_path, monkeypatch):
    """Found by the slow fuzz tier: tolerance ",5" (0.5, the decimal comma) made every one of thousands of
    compositions agree and identify ran > 60 s; 10 pairs of angles below 1° at tolerance 1e-3 took 285 s.
    A stated work limit (identify.MAX_WORK) refuses them; generic pairs, even 100 of them, still answer."""
    from eo_reference import identify

    loose = dict(identify_base(), tolerance=",5")
    with monkeypatch.context() as m:          # the same refusal, met sooner (the real limit costs ~9 s of CPU)
        m.setattr(identify, "MAX_WORK", 5_000)
        assert code_of(run_file(tmp_path, "identify", loose)) == "too-large"
    work = identify._Work(1, [None])
    with pytest.raises(EOError, match="too-large"):
        work.spend(identify.MAX_WORK + 1)
    pairs = identify_base()["pairs"][:1] * 30
    out = identify.identify_file(_write(tmp_path, dict(identify_base(), pairs=pairs)), 30)
    assert out["explanations"] and out["explanations"][0]["convention"] == "sxyz"


def test_pairs_whose_angles_are_all_zero_are_refused_saying_why(capsys, monkeypatch):
    """Review 7, C8: `audit --matrix` of the identity from angles 0 0 0 met the work limit and advised adding pairs (that
    command takes one) or tightening the tolerance (no help for zero angles); it now names the flag.  (identify with a
    small search still answers such a pair, flagged: tests/test_identify.py)"""
    from eo_reference import identify
    monkeypatch.setattr(identify, "MAX_WORK", 5_000)      # the same refusal, met sooner (the real limit: ~4 s)
    status = main(["audit", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "1", "--angle-values", "0", "0", "0"])
    err = capsys.readouterr().err
    assert status == 2 and err.startswith("error: too-large: ") and "every pair is `identity`" in err, err
    assert "tighten the tolerance" not in err and "add pairs" not in err
