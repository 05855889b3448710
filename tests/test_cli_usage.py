"""The command line's promises to a user (review of session 5): options a command does not use are
refused, a missing extra is ``missing-extra`` naming the extra, files keep the umask's mode, the
pytest plugin's misuse is a usage error naming the choices."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import textwrap

import pytest

from .conftest import ROOT, run_cli

EXAMPLE_357 = str(ROOT / "examples/tacheometer-357.json")


def run_without(modules: list[str], *args: str, module: str = "eo_reference") -> subprocess.CompletedProcess:
    """Run ``python -m module args`` as if ``modules`` were not installed (None in sys.modules)."""
    code = (f"import runpy, sys; sys.modules.update(dict.fromkeys({modules!r})); sys.argv = ['x', *{list(args)!r}]; "
            f"runpy.run_module({module!r}, run_name='__main__', alter_sys=True)")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300,
                          stdin=subprocess.DEVNULL)


def assert_refused(r: subprocess.CompletedProcess, code: str, *words: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr)
    line = r.stderr.strip()
    assert "\n" not in line and "Traceback" not in line, r.stderr
    assert line.startswith(f"error: {code}: "), line
    for word in words:
        assert word in line, line


# --- "no command accepts an option it does not use" (DESIGN.md, Command line) -------------------

@pytest.mark.parametrize("args, option", [
    (["rotation", "--convention", "wolf-opk", "--angles", "1", "2", "3", "--tolerance", "1e-3"], "--tolerance"),
    (["rotation", "--convention", "wolf-opk", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "1", "--unit", "gon"], "--unit"),
    (["conventions", "profiles", "--digits", "40"], "--digits"),
    (["conventions", "profiles", "--input", "examples/pairs.json"], "--input"),
    (["conventions", "list", "--input", "examples/pairs.json"], "--input"),
    (["audit", "--tolerance", "1e-3"], "--tolerance"),
    (["audit", "--unit", "rad"], "--unit"),
    (["audit", "--angles", "a,w,k"], "--angles"),
    (["audit", "--angle-values", "1", "2", "3"], "--angle-values"),
    (["audit", "--matrix-expr", "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "--angles", "a", "--tolerance", "1e-3"], "--tolerance"),
    (["golden", "generate", "--family", "dms", "--tier", "smoke", "--engine", "arb", "--dir", "{tmp}"], "--engine"),
    (["exercise", "--topic", "dms", "--seed", "1", "--format", "json", "--lang", "ru", "--out", "{tmp}"], "--lang"),
])
def test_an_option_the_command_does_not_use_is_refused(args, option, tmp_path):
    """Review finding 12: `rotation --angles … --tolerance`, `conventions profiles --digits`, `audit --tolerance`
    were accepted silently (exit 0)."""
    assert_refused(run_cli(*(a.replace("{tmp}", str(tmp_path)) for a in args)), "usage", option)
    assert list(tmp_path.iterdir()) == []


def test_the_options_still_work_where_they_are_used():
    r = run_cli("rotation", "--convention", "wolf-opk", "--matrix", "1", "0", "0", "0", "1", "0", "0", "0", "1",
                "--tolerance", "1e-3", "--json")
    assert r.returncode == 0, r.stderr
    r = run_cli("rotation", "--convention", "wolf-opk", "--angles", "100", "0", "0", "--unit", "gon", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["angles"]["omega"]["deg"].startswith("90"), r.stderr
    r = run_cli("conventions", "identify", "--input", "examples/pairs.json", "--digits", "30", "--json")
    assert r.returncode == 0, r.stderr


# --- golden --------------------------------------------------------------------------------

def test_golden_verify_arb_without_python_flint_is_missing_extra_not_altered():
    """Review finding 4: the Arb engine without python-flint was reported as `golden-altered`."""
    r = run_without(["flint"], "golden", "verify", "--family", "direction", "--tier", "smoke", "--engine", "arb")
    assert_refused(r, "missing-extra", "python-flint", "eo-reference[arb]")


def test_golden_verify_reads_families_as_conform_does_and_counts_as_integers():
    """Review finding 16: `--family a,b` was an unknown family; `"cases"` was a string; one family's total printed twice."""
    r = run_cli("golden", "verify", "--family", "dms,direction", "--tier", "smoke", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    from eo_reference.golden import golden_dir
    smoke = {f: v["cases"]["smoke"] for f, v in json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))["files"].items()}
    assert out["verified"] == {"dms": smoke["dms"], "direction": smoke["direction"]}
    assert out["cases"] == smoke["dms"] + smoke["direction"]
    r = run_cli("golden", "verify", "--family", "dms", "--tier", "smoke")
    assert r.returncode == 0, r.stderr
    assert [line for line in r.stdout.splitlines() if "verified" in line] == [f"dms: {smoke['dms']} cases verified"]
    assert "verify dms" not in r.stderr      # no progress bar when stderr is not a terminal
    assert_refused(run_cli("golden", "verify", "--family", "dms,dms", "--tier", "smoke"), "usage", "twice")
    assert_refused(run_cli("golden", "verify", "--family", "dmx", "--tier", "smoke"), "usage", "'dmx'", "direction")


# --- figures and the candidate ---------------------------------------------------------------

def test_figure_without_matplotlib_is_missing_extra(tmp_path):
    """Review finding 5: `--figure` without matplotlib was refused as `usage`."""
    r = run_without(["matplotlib"], "solve", "tacheometer", "--input", EXAMPLE_357, "--figure", str(tmp_path / "f.svg"))
    assert_refused(r, "missing-extra", "matplotlib", "eo-reference[figures]")


def test_numpy_candidate_without_numpy_prints_one_line():
    """Review finding 9: the candidate without numpy printed a traceback."""
    r = run_without(["numpy"], module="eo_reference.candidates.numpy_f64")
    assert_refused(r, "missing-extra", "numpy", "eo-reference[candidate]")


@pytest.mark.parametrize("suffix", ["png", "svg"])
def test_figures_get_the_umask_mode(tmp_path, suffix):
    """Review finding 17: PNG figures kept the temporary file's 0600 mode (SVG and JSON had the umask's 0644)."""
    pytest.importorskip("matplotlib")
    from eo_reference.cli import main

    path = tmp_path / f"f.{suffix}"
    old = os.umask(0o022)
    try:
        assert main(["solve", "tacheometer", "--input", EXAMPLE_357, "--figure", str(path)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    assert list(tmp_path.iterdir()) == [path]     # no temporary file left beside it


def test_write_atomic_writes_bytes_with_the_umask_mode(tmp_path):
    from eo_reference.output import write_atomic

    old = os.umask(0o027)
    try:
        write_atomic(tmp_path / "b.bin", b"\x89PNG\x00")
    finally:
        os.umask(old)
    assert (tmp_path / "b.bin").read_bytes() == b"\x89PNG\x00"
    assert stat.S_IMODE((tmp_path / "b.bin").stat().st_mode) == 0o640


# --- the pytest plugin ---------------------------------------------------------------------

def run_plugin(tmp_path, test_source: str) -> subprocess.CompletedProcess:
    (tmp_path / "test_it.py").write_text(textwrap.dedent(test_source), encoding="utf-8")
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--eo-tier", "smoke", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)


@pytest.mark.parametrize("marker, words", [
    ('@pytest.mark.eo_golden("direction", tier="ful")', ("unknown tier 'ful'", "smoke, ci, full")),
    ('@pytest.mark.eo_golden("directon")', ("unknown family 'directon'", "direction", "convert")),
])
def test_plugin_marker_typo_is_a_usage_error_naming_the_choices(tmp_path, marker, words):
    """Review finding 7: a tier typo gave a bare ValueError, a family typo `golden-missing`."""
    r = run_plugin(tmp_path, f"""
        import pytest

        {marker}
        def test_x(golden_case):
            pass
    """)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out          # pytest's status for an interrupted collection
    assert "Traceback" not in out and "ValueError" not in out and "golden-missing" not in out, out
    assert "pytest_plugin.py" not in out, out   # the message, not a traceback into the plugin
    for word in words:
        assert word in out, out


def test_a_failing_golden_check_shows_the_message_not_the_plugins_source(tmp_path):
    """Review 7, K4: a wrong candidate's failure came after ~20 lines of pytest_plugin.py."""
    r = run_plugin(tmp_path, """
        import pytest

        @pytest.mark.eo_golden("direction")
        def test_x(golden_case, golden_check):
            if golden_case["expected"] is None:
                golden_check(golden_case, error=golden_case["expected_error"])
            else:
                golden_check(golden_case, {**golden_case["expected"], "rhumb": "1"})
    """)
    out = r.stdout + r.stderr
    assert r.returncode == 1, out
    assert "failed:" in out and "rhumb" in out, out
    assert "pytest_plugin.py" not in out and "case_problems" not in out, out


def test_golden_check_refuses_outputs_that_are_not_a_dict():
    """Review finding 7: `golden_check(case, [1, 2])` raised AttributeError: 'list' object has no attribute 'items'."""
    from eo_reference.golden import cases
    from eo_reference.pytest_plugin import check

    case = next(iter(cases("direction", "smoke")))
    with pytest.raises(TypeError, match="outputs must be a dict of field -> value, got list"):
        check(case, [1, 2])
    with pytest.raises(TypeError, match="case must be a golden case"):
        check("direction-0", {"direction": "0"})
