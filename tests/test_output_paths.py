"""No command writes over what it reads or over a file that is not a regular file (a user's review, session 7).

--figure named the command's own --input (directly or through a link) and replaced the case file by the drawing;
an atomic write renamed its temporary file over a FIFO (as root: over /dev/null).  Each is refused with
``output-path`` before anything is computed, and the file is left as it was."""

from __future__ import annotations

import hashlib
import os
import shutil
import stat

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
