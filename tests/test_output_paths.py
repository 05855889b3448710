"""No command writes over what it reads or over a file that is not a regular file (a user's review, session 7).

--figure named the command's own --input (directly or through a link) and replaced the case file by the drawing;
an atomic write renamed its temporary file over a FIFO (as root: over /dev/null).  Each is refused with
``output-path`` before anything is computed, and the file is left as it was."""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
from pathlib import Path

import pytest

from eo_reference.cli import main
from eo_reference.errors import EOError
from eo_reference.output import write_atomic

from .conftest import ROOT

EXAMPLE_357 = ROOT / "examples" / "tacheometer-357.json"
AERIAL = ROOT / "examples" / "resection-aerial.json"


def _digest(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


@pytest.mark.parametrize("command,example,suffix", [(("solve", "tacheometer"), EXAMPLE_357, ".svg"),
                                                     (("resect",), AERIAL, ".png")])
def test_a_figure_never_replaces_the_case_file_it_reads(capsys, tmp_path, command, example, suffix):
    pytest.importorskip("matplotlib")
    case = tmp_path / f"case{suffix}"                 # a case file whose name is also a figure's name
    shutil.copy(example, case)
    link = tmp_path / f"link{suffix}"
    link.symlink_to(case)
    before = _digest(case)
    for figure in (case, link):
        status = main([*command, "--input", str(case), "--figure", str(figure)])
        err = capsys.readouterr().err
        assert status == 2 and err.startswith("error: output-path: ") and "also an input" in err, err
    assert _digest(case) == before and link.is_symlink()


def test_an_atomic_write_refuses_a_fifo_and_leaves_it_in_place(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(EOError) as exc:
        write_atomic(fifo, "text\n")
    assert exc.value.code == "output-path" and "not a regular file" in exc.value.message
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_an_atomic_write_still_replaces_a_regular_file_and_keeps_its_mode(tmp_path):
    target = tmp_path / "report.json"
    target.write_text("old\n", encoding="utf-8")
    target.chmod(0o640)
    write_atomic(target, "new\n")
    assert target.read_text(encoding="utf-8") == "new\n" and stat.S_IMODE(target.stat().st_mode) == 0o640


# --- the red team's routes (session 7) ------------------------------------------------------------

def test_a_symlink_loop_or_a_link_into_a_missing_folder_is_output_path_not_internal(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    loop = tmp_path / "loop.svg"
    loop.symlink_to(loop.name)
    dangling = tmp_path / "dangling.svg"
    dangling.symlink_to(tmp_path / "no-folder" / "x.svg")
    for figure in (loop, dangling):
        status = main(["solve", "tacheometer", "--input", str(EXAMPLE_357), "--figure", str(figure)])
        err = capsys.readouterr().err
        assert status == 2 and err.startswith("error: output-path: "), err
    assert not (tmp_path / "no-folder").exists()


def test_a_link_to_a_new_file_elsewhere_is_written_there_beside_its_target(tmp_path):
    """The temporary file is made beside the link's target, so the rename never crosses file systems."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    link = tmp_path / "a" / "out.json"
    link.symlink_to(tmp_path / "b" / "real.json")
    write_atomic(link, "{}\n")
    assert (tmp_path / "b" / "real.json").read_text(encoding="utf-8") == "{}\n" and link.is_symlink()
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["real.json"]     # no temporary file left


def test_the_longest_legal_file_name_can_be_written(tmp_path):
    name = tmp_path / ("r" * 250 + ".json")            # 255 bytes: the temporary name must be shorter
    write_atomic(name, "{}\n")
    assert name.read_text(encoding="utf-8") == "{}\n"


def test_exercise_checks_every_name_before_writing_any(capsys, tmp_path):
    os.mkfifo(tmp_path / "resection-v1-key.json")
    status = main(["exercise", "--topic", "all", "--seed", "1", "--out", str(tmp_path)])
    assert status == 2 and capsys.readouterr().err.startswith("error: output-path: ")
    assert [p.name for p in tmp_path.iterdir()] == ["resection-v1-key.json"]


def test_a_report_is_refused_over_files_the_candidates_command_names_inside_its_words(tmp_path, monkeypatch):
    """`sh -c '… cand.py'`, `--data=file` and `-m module` name files too (those that exist)."""
    from eo_reference.conform import report_inputs

    monkeypatch.chdir(tmp_path)
    wanted = ("cand.py", "table.dat", "pkg/mod.py", "other/__main__.py")
    for name in wanted:
        Path(name).parent.mkdir(exist_ok=True)
        Path(name).write_text("", encoding="utf-8")
    named = set(report_inputs(None, tmp_path, "sh -c 'python cand.py --x 1' --data=table.dat -m pkg.mod -m other"))
    for want in wanted:
        assert Path(want) in named, want


def test_the_report_command_never_writes_over_what_the_report_is_built_from():
    from eo_reference.output import check_output_path
    from eo_reference.report import built_from

    inputs = built_from()
    for source in (ROOT / "benchmarks" / "results.json", ROOT / "docs" / "fuzz-results.json"):
        with pytest.raises(EOError) as exc:
            check_output_path(source, inputs)
        assert exc.value.code == "output-path"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write any file: the access test cannot refuse")
def test_a_read_only_file_is_not_replaced(tmp_path):
    target = tmp_path / "kept.json"
    target.write_text("{}\n", encoding="utf-8")
    target.chmod(0o444)
    with pytest.raises(EOError) as exc:
        write_atomic(target, "new\n")
    assert exc.value.code == "output-path" and target.read_text(encoding="utf-8") == "{}\n"


def test_the_read_only_guard_refuses_where_the_user_may_not_write(tmp_path, monkeypatch):
    """The same guard under any user (as root every file is writable, so the test above is skipped there)."""
    target = tmp_path / "kept.json"
    target.write_text("{}\n", encoding="utf-8")
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    with pytest.raises(EOError) as exc:
        write_atomic(target, "new\n")
    assert exc.value.code == "output-path" and target.read_text(encoding="utf-8") == "{}\n"


def test_an_out_folder_name_the_file_system_refuses_is_output_path(capsys, tmp_path):
    status = main(["exercise", "--topic", "dms", "--seed", "1", "--out", str(tmp_path / ("n" * 300))])
    assert status == 2 and capsys.readouterr().err.startswith("error: output-path: ")


def test_a_report_may_take_a_name_the_command_line_uses_for_no_existing_file(tmp_path):
    """Only the files --cmd names that exist are protected (a word like `python` or a file the candidate writes)."""
    from eo_reference.conform import report_inputs
    from eo_reference.output import check_output_path

    check_output_path(tmp_path / "summary.json", report_inputs(None, tmp_path, f"./cand --write {tmp_path / 'summary.json'}"))
