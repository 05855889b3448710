"""Hostile and careless inputs of audit, identify and convert (review 7: W1, C5, C6, C9)."""

from __future__ import annotations

import json

import pytest

from eo_reference.cli import main
from eo_reference.errors import EOError


# --- W1: audit --matrix-expr is data, never code -------------------------------------------

ESCAPES = [
    "__import__('os').system('touch {p}')",
    "[[1,0,0],[0,1,0],[0,0,__import__]]",
    "[[1,0,0],[0,1,0],[0,0,getattr(a, 'x')]]",
    "[[1,0,0],[0,1,0],[0,0,().__class__]]",
    "[[1,0,0],[0,1,0],[0,0,(lambda: 1)()]]",
    "[[1,0,0],[0,1,0],[0,0,'str']]",
    "[x for x in ()]",
    "[[1,0,0],[0,1,0],[0,0,exec]]",
    "[[1,0,0],[0,1,0],[0,0,eval]]",
    "[[1,0,0],[0,1,0],[0,0,[1][0]]]",
    "[[1,0,0],[0,1,0],[0,0,a.real]]",
    "[[1,0,0],[0,1,0],[0,0,Symbol]]",
    "[[1,0,0],[0,1,0],[0,0,1 if a else 0]]",
    "[[1,0,0],[0,1,0],[0,0,Matrix]]",
]


@pytest.fixture
def sympy():
    return pytest.importorskip("sympy")


def test_the_reviews_shell_payload_runs_nothing(sympy, tmp_path, capsys):
    """W1: a shell command reached through ().__class__.__base__.__subclasses__() ran; the file must not appear."""
    target = tmp_path / "pwned4"
    payload = ("[[1,0,0],[0,1,0],[0,0,().__class__.__base__.__subclasses__()[140].__init__.__globals__"
               f"['system']('touch {target}')+1]]")
    assert main(["audit", "--matrix-expr", payload, "--angles", "a"]) == 2
    assert not target.exists()
    assert "error: bad-case:" in capsys.readouterr().err


@pytest.mark.parametrize("power", ["9**9**9**9", "[[9**9**9**9, 0, 0], [0, 1, 0], [0, 0, 1]]",
                                   "[[((((9**8)**8)**8)**8)**8, 0, 0], [0, 1, 0], [0, 0, 1]]",
                                   "[[a**9, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[a**(1+1), 0, 0], [0, 1, 0], [0, 0, 1]]",
                                   "[[2**a, 0, 0], [0, 1, 0], [0, 0, 1]]"])
def test_a_power_beyond_the_bound_is_refused_fast(sympy, power, capsys):
    """W1: 9**9**9**9 ran until killed; an exponent is an integer literal |n| <= 8, nested ones multiplied."""
    assert main(["audit", "--matrix-expr", power, "--angles", "a"]) == 2    # (before: no end)
    assert capsys.readouterr().err.startswith(("error: bad-case:", "error: too-large:"))


@pytest.mark.parametrize("text", ESCAPES)
def test_escapes_are_refused(sympy, text, tmp_path):
    with pytest.raises(EOError) as e:
        from eo_reference.audit_expr import audit_matrix_expr
        audit_matrix_expr(text.format(p=tmp_path / "x"), "a")
    assert e.value.code == "bad-case"
    assert not (tmp_path / "x").exists()


def test_a_megabyte_expression_is_refused_before_parsing(sympy):
    from eo_reference.audit_expr import audit_matrix_expr
    with pytest.raises(EOError) as e:
        audit_matrix_expr("[[" + "1+" * 500_000 + "1, 0, 0], [0, 1, 0], [0, 0, 1]]", "a")
    assert e.value.code == "too-large" and "characters" in e.value.message


@pytest.mark.parametrize("text", ["[[sin(1000*a), 0, 0], [0, 1, 0], [0, 0, 1]]",
                                  "[[(cos(a)+sin(a)+cos(w)+sin(w)+cos(k)+sin(k))**4, 0, 0], [0, 1, 0], [0, 0, 1]]",
                                  "[[" + "1" * 101 + ", 0, 0], [0, 1, 0], [0, 0, 1]]"])
def test_work_that_would_not_end_is_refused(sympy, text):
    from eo_reference.audit_expr import audit_matrix_expr
    with pytest.raises(EOError) as e:
        audit_matrix_expr(text, "a,w,k")
    assert e.value.code == "too-large"


def test_angle_names_cannot_shadow_the_grammar(sympy):
    from eo_reference.audit_expr import audit_matrix_expr
    for names in ("sin", "a,pi", "__class__"):
        with pytest.raises(EOError) as e:
            audit_matrix_expr("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", names)
        assert e.value.code == "usage"


def test_a_division_by_zero_is_bad_input(sympy):
    from eo_reference.audit_expr import audit_matrix_expr
    with pytest.raises(EOError) as e:
        audit_matrix_expr("[[1/0, 0, 0], [0, 1, 0], [0, 0, 1]]", "a")
    assert e.value.code == "bad-case"


@pytest.mark.parametrize("text, verdict", [
    ("Matrix([[cos(a), -sin(a), 0], [sin(a), cos(a), 0], [0, 0, 1]])", "a rotation: R_Z(a); (R_Z(−a))ᵀ"),
    ("[[1, 0, 0], [0, 0.5, -sqrt(3)/2], [0, sqrt(3)/2, 1/2]]", "orthogonal, not"),
    ("[[1,0,0],[0,cos(a)**2-sin(a)**2,-2*sin(a)*cos(a)],[0,2*sin(a)*cos(a),cos(a)**2-sin(a)**2]]", "orthogonal, not"),
    ("[[cos(pi/2 - a), 0, 0], [0, 1, 0], [0, 0, 1]]", "not a rotation"),
    ("[[-1, 0, 0], [0, 1, 0], [0, 0, 1]]", "improper rotation"),
    ("[[+cos(a), 0e0, sin(a)], [0, 1., 0], [-sin(a), .0, cos(a)**(1)]]", "a rotation: R_Y(a)"),
])
def test_documented_forms_keep_their_verdicts(sympy, text, verdict):
    """The verdicts of the SymPy-evaluated reading before the parser (checked on main's code)."""
    from eo_reference.audit_expr import audit_matrix_expr
    assert audit_matrix_expr(text, "a")["verdict"].startswith(verdict)



# --- red team 7: audit --matrix-expr crashes, hangs and wrong verdicts ---------------------

def _diag(entry: str) -> str:
    return f"[[{entry}, 0, 0], [0, 1, 0], [0, 0, 1]]"


def _refused(text: str, names: str = "a") -> str:
    from eo_reference.audit_expr import audit_matrix_expr
    with pytest.raises(EOError) as e:
        audit_matrix_expr(text, names)
    return e.value.code


@pytest.mark.parametrize("text", [_diag("(" * 150 + "1" + ")" * 150), _diag("-" * 990 + "1"),
                                  _diag("sin(" * 60 + "a" + ")" * 60)])
def test_deep_nesting_is_too_large_not_a_recursion_error(sympy, text):
    """W1: 150 parentheses or 990 signs raised RecursionError (exit 3)."""
    assert _refused(text) == "too-large"


def test_a_recursion_error_is_too_large_even_past_the_depth_limit(sympy, monkeypatch):
    import eo_reference.audit_expr as audit_expr
    monkeypatch.setattr(audit_expr, "MAX_DEPTH", 10 ** 6)
    assert _refused(_diag("(" * 5000 + "1" + ")" * 5000)) == "too-large"


@pytest.mark.parametrize("entry", ["sqrt(-1)", "sqrt(-2)", "sqrt(1 - sqrt(5))", "1/(sin(a)+2)", "sqrt(sin(a))",
                                   "1/(sin(a)**2+cos(a)**2-1)", "sin(a)**-1", "tan(a)", "sin(a*w)", "cos(sqrt(2)*a)",
                                   "1/(sin(pi/7)**2+cos(pi/7)**2-1)", "(sin(pi/7)**2+cos(pi/7)**2-1)**-2", "tan(pi/2)"])
def test_complex_non_constant_and_zero_denominators_are_bad_cases(sympy, entry):
    """W2 (TypeError, exit 3), W3 (PolynomialError, exit 3), W7 (tan judged 'no'), C2 (det = zoo, exit 0)."""
    assert _refused(_diag(entry), "a,w") == "bad-case"


@pytest.mark.parametrize("entry", ["１.５", "٣.٠", "１", "９**２", "2**٨"])
def test_non_ascii_digits_are_refused(sympy, entry):
    """W4: `１.５` raised ValueError (exit 3) while `９**２` was read as 81."""
    assert _refused(_diag(entry)) == "bad-case"


@pytest.mark.parametrize("entry", ["1e9999999", "1e99999999999999", "1e999999", "1e-9999999", "1e401", "1E-401"])
def test_huge_decimal_exponents_are_refused_at_once(sympy, entry):
    """W5: 1e9999999 hung over 70 s in sp.Float; 1e99999999999999 was a MemoryError."""
    assert _refused(_diag(entry)) == "too-large"


@pytest.mark.parametrize("text, names", [
    ("[[sin(2*a+2*w+2*k), cos(2*a+2*w+2*k), sin(2*a-2*w+2*k)], [cos(2*a-2*w+2*k), sin(2*a+2*w-2*k), cos(2*a+2*w-2*k)],"
     " [sin(2*a-2*w-2*k), cos(2*a-2*w-2*k), sin(-2*a+2*w+2*k)]]", "a,w,k"),
    ("[[sin(a+w+k), cos(a+w+k), sin(a-w+k)], [cos(a-w+k), sin(a+w-k), cos(a+w-k)], [sin(a-w-k), cos(a-w-k), sin(w+k-a)]]",
     "a,w,k"),
    ("[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "a,w,k"),
])
def test_inputs_within_the_caps_end_quickly(sympy, text, names):
    """W6 (over 70 s, in sp.simplify of the determinant) and C1 (12.7 s and 4.7 s); now about 1 s each (docs/limits.md;
    a test asserts no timing: these end, with their verdicts)."""
    from eo_reference.audit_expr import audit_matrix_expr
    r = audit_matrix_expr(text, names)
    assert r["verdict"].startswith("not a rotation" if "sin" in text else "orthogonal, not")


@pytest.mark.parametrize("entry", ["1+1e-20", "1+1e-400", "1.0000000000000000000001"])
def test_decimals_are_read_exactly(sympy, entry):
    """W8: 1+1e-20 was the Float 1.0, and a non-rotation was 'proved exactly' a rotation."""
    from eo_reference.audit_expr import audit_matrix_expr
    r = audit_matrix_expr(f"[[cos(a)*({entry}), -sin(a), 0], [sin(a), cos(a), 0], [0, 0, 1]]", "a")
    assert r["verdict"].startswith("not a rotation") and r["orthogonal"] is False and not r["products"]


def test_an_identity_that_cannot_be_decided_is_undecided_not_no(sympy):
    """W7: an identity the exact test could not settle was answered 'no'.  2(cos π/7 + cos 3π/7 + cos 5π/7) = 1."""
    from eo_reference.audit_expr import audit_matrix_expr, render_text
    r = audit_matrix_expr("[[cos(a), -sin(a), 0], [sin(a), cos(a), 0], [0, 0, 2*(cos(pi/7)+cos(3*pi/7)+cos(5*pi/7))]]", "a")
    assert r["orthogonal"] is None and r["det_is_1"] is None and r["verdict"].startswith("undecided")
    assert [p["proved"] for p in r["products"]] == [None, None]
    assert "not proved exactly" in render_text(r) and "MᵀM = I: undecided" in render_text(r)


@pytest.mark.parametrize("text", [
    "[[cos(a/2)**2-sin(a/2)**2, -2*sin(a/2)*cos(a/2), 0], [2*sin(a/2)*cos(a/2), cos(a/2)**2-sin(a/2)**2, 0], [0, 0, 1]]",
    "[[cos(a+pi/7)*cos(pi/7)+sin(a+pi/7)*sin(pi/7), -sin(a), 0], [sin(a), cos(a-pi/5)*cos(pi/5)-sin(a-pi/5)*sin(pi/5), 0],"
    " [0, 0, 1]]",
    "[[cos(a), -sin(a)*tan(pi/4), 0], [sin(a), cos(a), 0], [0, 0, 1]]",
])
def test_half_angles_and_constant_tangents_are_proved(sympy, text):
    """R_Z(a) in half angles was judged 'not a rotation' (trig_zero fell back to simplify on a/2)."""
    from eo_reference.audit_expr import audit_matrix_expr
    r = audit_matrix_expr(text, "a")
    assert r["products"] and all(p["proved"] for p in r["products"]) and r["verdict"].startswith("a rotation")


def test_a_huge_numeric_determinant_is_printed_short(sympy):
    """K1: det = 1e400 was printed with all 401 digits (1e9999: 10,174 bytes)."""
    from eo_reference.audit_expr import audit_matrix_expr
    assert audit_matrix_expr(_diag("1e400"), "a")["determinant"] == "1.00000000000000e+400"


def test_the_determinant_is_never_1_unless_proved(sympy):
    """W7: the JSON said "determinant": "1" beside "det_is_1": false."""
    from eo_reference.audit_expr import audit_matrix_expr
    r = audit_matrix_expr(_diag("1+1e-30"), "a")
    assert r["det_is_1"] is False and r["determinant"] != "1"


def test_angle_names_are_normalised_and_must_read_as_one_name(sympy):
    """C8: e + combining acute was accepted by --angles, then 'é' in the text was an unknown name."""
    from eo_reference.audit_expr import audit_matrix_expr
    assert audit_matrix_expr(_diag("é"), "e\u0301")["angles"] == ["é"]
    with pytest.raises(EOError) as e:
        audit_matrix_expr(_diag("a·b"), "a·b")
    assert e.value.code == "usage" and "cannot name an angle" in str(e.value)


def test_space_separated_angles_are_told_to_use_commas(sympy, capsys):
    """K5: `--angles a w k` was refused without saying why."""
    assert main(["audit", "--angles", "a", "w", "k", "--matrix-expr", _diag("1")]) == 2
    assert "separate the angle names with commas" in capsys.readouterr().err

# --- C5: convert --unit only where the source reads angles in a unit ------------------------

@pytest.mark.parametrize("source, rotation", [("opencv-rvec", ["1.5707963267948966", "0", "0"]),
                                              ("colmap", ["1", "0", "0", "0"]),
                                              ("pix4d-calibrated", ["1", "0", "0", "0", "1", "0", "0", "0", "1"])])
def test_convert_refuses_a_unit_it_would_ignore(source, rotation, capsys):
    """C5: --unit deg was accepted and ignored for a rotation vector, quaternion or matrix source."""
    from eo_reference.profiles import profiles
    assert profiles()[source]["representation"] != "euler"
    argv = ["convert", "--from", source, "--to", "pix4d-opk", "--rotation", *rotation, "--position", "0", "0", "0"]
    assert main(argv + ["--unit", "deg"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: usage: --unit applies only to a source of Euler angles") and "pix4d-opk" in err
    assert main(argv) == 0


def test_convert_still_takes_a_unit_for_euler_angles(capsys):
    argv = ["convert", "--from", "pix4d-opk", "--to", "pix4d-opk", "--rotation", "1", "0", "0", "--position", "0", "0", "0", "--json"]
    assert main(argv + ["--unit", "rad"]) == 0
    rad = json.loads(capsys.readouterr().out)
    assert main(argv) == 0
    assert rad != json.loads(capsys.readouterr().out)


# --- C6: 1,000 turns for every angle read ---------------------------------------------------

def test_rotation_vector_beyond_a_thousand_turns_is_refused(capsys):
    """C6: convert accepted a rotation vector of 1e10 rad."""
    argv = ["convert", "--from", "opencv-rvec", "--to", "pix4d-opk", "--position", "0", "0", "0", "--rotation"]
    assert main(argv + ["0", "1e10", "0"]) == 2
    assert capsys.readouterr().err.startswith("error: out-of-range: --rotation:")
    assert main(argv + ["3000", "4000", "6000"]) == 2   # |r| = 7810 rad: 1243 turns
    assert capsys.readouterr().err.startswith("error: out-of-range: --rotation:")
    assert main(argv + ["3000", "4000", "0"]) == 0      # |r| = 5000 rad: 796 turns


@pytest.mark.parametrize("values, unit", [(["1e400", "0", "0"], "deg"), (["0", "0", "360001"], "deg"),
                                          (["0", "6284", "0"], "rad"), (["400001", "0", "0"], "gon")])
def test_audit_matrix_angle_values_beyond_a_thousand_turns(values, unit, capsys):
    """C6: audit --matrix --angle-values 1e400 0 0 ran the search."""
    assert main(["audit", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "1", "--angle-values", *values, "--unit", unit]) == 2
    assert capsys.readouterr().err.startswith("error: out-of-range: --angle-values[")


def _pairs_file(tmp_path, change):
    data = json.loads((__import__("pathlib").Path(__file__).parent.parent / "examples" / "pairs.json").read_text())
    change(data)
    path = tmp_path / "pairs.json"
    path.write_text(json.dumps(data))
    return path


def test_identify_pair_angle_beyond_a_thousand_turns(tmp_path, capsys):
    """C6: conventions identify took an angle of 1e400 and answered "nearest …"."""
    path = _pairs_file(tmp_path, lambda d: d["pairs"][0]["angles"].__setitem__(0, "1e400"))
    assert main(["conventions", "identify", "--input", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: out-of-range:") and "pairs[0].angles[0]" in err


def test_identify_rotation_vector_beyond_a_thousand_turns(tmp_path, capsys):
    path = tmp_path / "rvec.json"
    path.write_text(json.dumps({"pairs": [{"rotation_vector": ["1e10", "0", "0"],
                                           "matrix": [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]]}]}))
    assert main(["conventions", "identify", "--input", str(path)]) == 2
    assert capsys.readouterr().err.startswith("error: out-of-range: pairs[0].rotation_vector:")


# --- C9: one tolerance domain, [0, 1) --------------------------------------------------------

@pytest.mark.parametrize("tol, status", [("0", 0), ("1e-9", 0), ("1", 2), ("-1e-9", 2)])
def test_identify_tolerance_domain(tmp_path, tol, status, capsys):
    """C9: identify refused tolerance 0 ("must be positive") where docs/limits.md says [0, 1)."""
    path = _pairs_file(tmp_path, lambda d: d.__setitem__("tolerance", tol))
    assert main(["conventions", "identify", "--input", str(path)]) == status
    if status:
        assert capsys.readouterr().err.startswith("error: out-of-range: tolerance: ")


@pytest.mark.parametrize("tol, status", [("0", 0), ("1e-9", 0), ("1", 2), ("-1", 2)])
def test_audit_matrix_and_rotation_tolerance_domain(tol, status, capsys):
    """C9: audit --matrix accepted any tolerance; it now agrees with rotation --tolerance."""
    identity = ["1", "0", "0", "0", "1", "0", "0", "0", "1"]
    audit = main(["audit", "--matrix", *identity, "--angle-values", "10", "20", "30", "--tolerance", tol])
    rot = main(["rotation", "--convention", "wolf-opk", "--matrix", *identity, "--tolerance", tol])
    assert (audit, rot) == (status, status)
    if status:
        err = capsys.readouterr().err.splitlines()
        assert err[0].startswith("error: out-of-range: --tolerance: ") and err[0] == err[1]


@pytest.mark.parametrize("d", ["7", "1000", "1e30"])
def test_a_fractional_multiple_beside_a_whole_one_is_within_the_caps_as_the_proof_sees_it(sympy, d):
    """Review 7b: cos(a/1000) passed the degree cap, but the proof rescales a → 1000·a, so the cos(a) beside it became
    cos(1000·a): a genuine rotation ran past 60 s.  The caps now hold for the rescaled entries."""
    from eo_reference.audit_expr import audit_matrix_expr
    text = f"[[cos(a), -sin(a), 0], [sin(a), cos(a), 0], [0, 0, cos(a/({d}))**2+sin(a/({d}))**2]]"
    with pytest.raises(EOError) as e:
        audit_matrix_expr(text, "a")
    assert e.value.code == "too-large" and "degree" in e.value.message


def test_huge_entries_that_cancel_exactly_are_not_refuted_by_rounding(sympy):
    """Review 7b: entries near 1e30 whose determinant is exactly 1 were refuted at the 40-digit test points (the
    products cancel to 0 there), printing det = 1 beside det_is_1 false."""
    from eo_reference.audit_expr import audit_matrix_expr
    r = audit_matrix_expr("[[1e30+1, -1e30, 0], [1e30, 1-1e30, 0], [0, 0, 1]]", "a")
    assert r["determinant"] == "1" and r["det_is_1"] is True and r["orthogonal"] is False
