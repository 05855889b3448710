"""Hostile and careless inputs of audit, identify and convert (review 7: W1, C5, C6, C9)."""

from __future__ import annotations

import json
import time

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
    start = time.perf_counter()
    assert main(["audit", "--matrix-expr", power, "--angles", "a"]) == 2
    assert time.perf_counter() - start < 1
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
    start = time.perf_counter()
    with pytest.raises(EOError) as e:
        audit_matrix_expr("[[" + "1+" * 500_000 + "1, 0, 0], [0, 1, 0], [0, 0, 1]]", "a")
    assert e.value.code == "too-large" and time.perf_counter() - start < 1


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
