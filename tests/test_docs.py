"""The documentation holds: no reference to a document that is not in the repository, every
DESIGN.md section named in code exists, every error code is in DESIGN.md, the source citations use
the sources' own numbering (SOURCES.md), and the README's commands run."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from eo_reference.errors import CODES

from .conftest import ROOT

#: extensions of document files; a reference to one must resolve inside the repository
DOCUMENT = ("md", "rst", "txt", "pdf", "html")
#: a path-like token ending in a document extension, not glued to a word, ``$var``, ``{…}`` or a
#: ``<placeholder>`` (``<topic>-key.md`` names a file a command writes, not a document)
#: (so ``"$work/example.txt"`` in a shell script is not taken for a document of the repository)
REFERENCE = re.compile(r"(?<![\w$}.\-/>])((?:\.{1,2}/|/)?(?:[\w.\-]+/)*[\w\-]+(?:\.[\w\-]+)*\.(?:%s))(?![\w/])"
                       % "|".join(DOCUMENT))
URL = re.compile(r"[a-z][a-z0-9+.\-]*://\S+")


#: this file: its strings are the patterns' own examples, not references
SELF = Path(__file__).resolve()


def tracked_text_files() -> list[Path]:
    """The tracked files the rule covers: Markdown, Python, TOML, the Makefile and .ci/ (not this file)."""
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    names = [n for n in out.split("\0") if n]
    keep = [n for n in names if n.endswith((".md", ".py", ".toml")) or n == "Makefile" or n.startswith(".ci/")]
    assert len(keep) > 20, f"git ls-files found only {keep}"
    return [ROOT / n for n in keep if (ROOT / n).is_file() and (ROOT / n).resolve() != SELF]


def references(text: str) -> list[str]:
    return REFERENCE.findall(URL.sub(" ", text))


def resolves(ref: str, source: Path) -> bool:
    """A relative reference resolves against its file's folder or the repository root, inside the repository."""
    if ref.startswith("/"):
        return False   # an absolute path is outside the repository by definition
    root = ROOT.resolve()
    bases = (source.parent, ROOT) + (() if ref.startswith("..") else (ROOT / "docs",))   # docs/ holds the topic pages
    for base in bases:
        target = (base / ref).resolve()
        if target.is_relative_to(root) and target.is_file():
            return True
    return False


def test_the_reference_pattern_finds_what_it_should():
    text = ('see DESIGN.md and [x](golden/README.md#a-line), `../outside/NOTES.md`, /elsewhere/NOTES.md; '
            '"$work/example.txt", https://example.org/README.md, constraints.txt.')
    assert references(text) == ["DESIGN.md", "golden/README.md", "../outside/NOTES.md", "/elsewhere/NOTES.md",
                                "constraints.txt"]
    assert not resolves("../outside/NOTES.md", ROOT / "README.md")
    assert not resolves("../README.md", ROOT / "README.md")   # a file above the repository does not count
    assert not resolves("/elsewhere/NOTES.md", ROOT / "README.md")
    assert not resolves("MISSING.md", ROOT / "README.md")
    assert resolves("golden/README.md", ROOT / "reference" / "golden" / "__init__.py")
    assert resolves("RESULTS.md", ROOT / "benchmarks" / "__main__.py")
    assert escapes("../outside/NOTES.md", ROOT / "README.md") and not escapes("../README.md", ROOT / "tests" / "x.py")


def test_no_file_refers_to_a_document_that_is_not_in_the_repository():
    missing = []
    for path in tracked_text_files():
        text = path.read_text(encoding="utf-8")
        for ref in references(text):
            if not resolves(ref, path):
                missing.append(f"{path.relative_to(ROOT)}: {ref}")
    assert not missing, "references to documents that are not in the repository:\n" + "\n".join(missing)


#: a relative path climbing out of its folder: ``../x``, ``../../x/y``
CLIMB = re.compile(r"(?<![\w$}.\-/])((?:\.\./)+[\w.\-]+(?:/[\w.\-]+)*)")


def escapes(ref: str, source: Path) -> bool:
    """A ``../`` path that leaves the repository from the folder of the file that names it."""
    return not (source.parent / ref).resolve().is_relative_to(ROOT.resolve())


def test_nothing_points_outside_the_repository():
    """No ``../…`` path (of any kind of file) leads out of the repository."""
    offenders = [f"{p.relative_to(ROOT)}: {ref}" for p in tracked_text_files()
                 for ref in CLIMB.findall(URL.sub(" ", p.read_text(encoding="utf-8"))) if escapes(ref, p)]
    assert not offenders, offenders


# --- sections of DESIGN.md ------------------------------------------------------------------

def slug(heading: str) -> str:
    """The anchor a Markdown renderer gives a heading (GitHub's rule)."""
    text = heading.strip().lower().replace("`", "")
    return re.sub(r"\s", "-", re.sub(r"[^\w\- ]", "", text))


def headings(path: Path) -> list[str]:
    text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)
    return [m.group(1).strip() for m in re.finditer(r"^#{1,6} +(.+)$", text, re.M)]


def test_design_sections_named_in_the_code_exist():
    """``DESIGN.md "Case files"``, ``DESIGN.md, "Precision policy"``, ``DESIGN.md ("Layout")`` and
    ``DESIGN.md, Case files)`` (a help text) must name a heading of DESIGN.md."""
    titles = set(headings(ROOT / "DESIGN.md"))
    named, unknown = [], []
    for path in tracked_text_files():
        text = re.sub(r"\s+", " ", path.read_text(encoding="utf-8"))
        text = re.sub(r'" "|"\s*#\s*', " ", text)   # titles continued over a line break in comments
        for m in re.finditer(r'DESIGN\.md,? \(?"([^"]+)"|DESIGN\.md, ([A-Z][^()"]*?)\)', text):
            title = (m.group(1) or m.group(2)).strip()
            named.append(title)
            if title not in titles:
                unknown.append(f"{path.relative_to(ROOT)}: {title!r}")
    assert named, "no file names a DESIGN.md section: the pattern has gone stale"
    assert not unknown, f"DESIGN.md has no such section (headings: {sorted(titles)}):\n" + "\n".join(unknown)


def test_markdown_links_to_sections_exist():
    """``[…](#anchor)`` and ``[…](FILE.md#anchor)`` in the Markdown files lead to a heading."""
    bad = []
    for path in tracked_text_files():
        if path.suffix != ".md":
            continue
        for target, anchor in re.findall(r"\]\(([^)#\s]*)#([^)\s]+)\)", path.read_text(encoding="utf-8")):
            doc = (path.parent / target) if target else path
            if not doc.is_file() or anchor not in {slug(h) for h in headings(doc)}:
                bad.append(f"{path.relative_to(ROOT)}: {target}#{anchor}")
    assert not bad, bad


def test_every_error_code_is_in_the_design():
    text = (ROOT / "DESIGN.md").read_text(encoding="utf-8")
    section = text.split("## Error codes and exit statuses", 1)[1].split("\n## ", 1)[0]
    missing = [code for code in CODES if f"| `{code}` |" not in section]
    assert not missing, f"error codes missing from DESIGN.md, 'Error codes and exit statuses': {missing}"


# --- citations of the sources ----------------------------------------------------------------

#: what the sources number (SOURCES.md): the paper's formulas and tables, the lecture's questions
#: and, per question, its formula numbers
PAPER_FORMULAS, PAPER_TABLES, LECTURE_QUESTIONS = range(1, 9), range(1, 8), range(1, 10)
LECTURE_FORMULAS = {5: {"1", "2", "3", "4"}, 7: {"1"}, 8: {"1", "2"}, 9: {"9.1", "9.2", "9.3"}}


def test_citations_use_the_sources_numbering():
    bad = []
    for path in tracked_text_files():
        text = path.read_text(encoding="utf-8")
        where = str(path.relative_to(ROOT))
        bad += [f"{where}: paper ({n})" for n in re.findall(r"(?:\bpaper|\[P\]) \((\d+)\)", text)
                if int(n) not in PAPER_FORMULAS]
        bad += [f"{where}: paper Table {n}" for n in re.findall(r"(?:\bpaper|\[P\]) Table ?(\d+)", text)
                if int(n) not in PAPER_TABLES]
        for q, formula in re.findall(r"(?:\blecture|\[L\]) Q(\d+)(?: \(([\d.]+)\))?", text):
            if int(q) not in LECTURE_QUESTIONS or (formula and formula not in LECTURE_FORMULAS.get(int(q), ())):
                bad.append(f"{where}: lecture Q{q} ({formula})")
    assert not bad, bad


def test_sources_md_gives_every_number_the_code_cites():
    text = (ROOT / "SOURCES.md").read_text(encoding="utf-8")
    for n in PAPER_FORMULAS:
        assert f"| ({n}) |" in text
    for n in PAPER_TABLES:
        assert f"| Table {n} |" in text
    for q in LECTURE_QUESTIONS:
        assert f"| Q{q} |" in text
    for formulas in LECTURE_FORMULAS.values():
        assert all(f"({f})" in text for f in formulas)


# --- the README's commands -------------------------------------------------------------------

#: commands that compute from shipped files in seconds (golden, conform and report take longer
#: or write files; .ci/installed runs those from the installed wheel)
FAST = {"example", "solve", "resect", "rotation", "conventions", "audit"}

_DRIVER = """
import json, sys, contextlib, io
from eo_reference.cli import main
out = []
for argv in json.loads(sys.argv[1]):
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        status = main(argv)
    out.append({"argv": argv, "status": status, "stdout": buf.getvalue()[:400], "stderr": err.getvalue()[-400:]})
print(json.dumps(out))
"""


def readme_commands() -> list[list[str]]:
    """``eo-reference …`` lines of the README's shell blocks whose command is fast and whose file
    arguments are files shipped in the repository."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        for line in block.splitlines():
            if not line.startswith("eo-reference "):
                continue
            argv = shlex.split(line, comments=True)[1:]
            files = [a for a in argv if a.endswith((".json", ".jsonl"))]
            if argv[0] in FAST and all((ROOT / f).is_file() for f in files):
                commands.append(argv)
    return commands


def test_the_readme_commands_run():
    commands = readme_commands()
    assert {argv[0] for argv in commands} == FAST, "the README no longer shows every fast command"
    assert any("--unit" in argv and "dms" in argv for argv in commands), "the DMS example is gone"
    assert any("identify" in argv for argv in commands), "the identify example is gone"
    # one process runs them all, through the console script's entry point, from the checkout
    r = subprocess.run([sys.executable, "-c", _DRIVER, json.dumps(commands)], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    failed = [f"eo-reference {shlex.join(x['argv'])}: status {x['status']}: {x['stderr']}"
              for x in json.loads(r.stdout) if x["status"] != 0 or not x["stdout"].strip()]
    assert not failed, "\n".join(failed)


@pytest.mark.parametrize("name", ["tacheometer-357.json", "resection-aerial.json", "pairs.json"])
def test_the_readme_names_every_shipped_example(name):
    assert f"examples/{name}" in (ROOT / "README.md").read_text(encoding="utf-8")


# --- counts of the golden data -------------------------------------------------------------------

def test_the_family_and_case_counts_in_the_docs_are_the_manifests():
    """Review finding 14: README and DESIGN said "ten families", "10,000 cases" and docs/conventions.md
    "800" convert cases after the convert family (1,200 cases) had made it 11 families, 11,200 cases."""
    files = json.loads((ROOT / "golden/MANIFEST.json").read_text(encoding="utf-8"))["files"]
    families, total = len(files), sum(f["cases"]["full"] for f in files.values())
    readme, design, conventions = ((ROOT / name).read_text(encoding="utf-8")
                                   for name in ("README.md", "DESIGN.md", "docs/conventions.md"))
    assert f"{total:,} golden cases in {families} families" in readme
    assert f"for {families} families" in design and f"({total:,} cases in the full tier" in design
    assert f"`golden/convert.jsonl` ({files['convert']['cases']['full']:,} cases" in conventions
    for name, text in (("README.md", readme), ("DESIGN.md", design), ("docs/conventions.md", conventions)):
        stated = re.findall(r"\b(\d+|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve) families\b", text)
        assert all(n == str(families) for n in stated), f"{name} states {stated} families, the manifest {families}"
        assert all(family in text for family in files) or name != "DESIGN.md", f"{name} does not name every family"


def test_the_digits_limits_are_stated_alike_and_are_the_codes():
    """Review finding 8: DESIGN.md said `--digits` "at least 15" for identify and `out-of-range` below 30,
    docs/limits.md 30..10000 with `usage` (the code's answer)."""
    from eo_reference.cli import MIN_DIGITS
    from eo_reference.reading import MAX_DIGITS

    design = (ROOT / "DESIGN.md").read_text(encoding="utf-8")
    limits = (ROOT / "docs/limits.md").read_text(encoding="utf-8")
    assert f"| `--digits` | ASCII digits, {MIN_DIGITS} ≤ N ≤ **{MAX_DIGITS}**" in limits and "| `usage` |" in limits
    assert f"`--digits` outside {MIN_DIGITS}..{MAX_DIGITS} is refused (`usage`" in design
    assert "at least 15" not in design and "`--digits` below" not in design
    for digits in (str(MIN_DIGITS - 1), str(MAX_DIGITS + 1)):
        r = subprocess.run([sys.executable, "-m", "eo_reference", "conventions", "identify", "--input", "examples/pairs.json",
                            "--digits", digits], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and r.stderr.startswith("error: usage: "), r.stderr


def test_the_extras_table_is_pyprojects():
    """Review finding 5: DESIGN.md's extras table left out `figures`, `arb` and `audit` and gave `golden`
    as hypothesis and sympy (pyproject.toml: sympy and python-flint)."""
    import tomllib

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["optional-dependencies"]
    want = {name: sorted(re.match(r"[A-Za-z0-9_.-]+", d).group(0) for d in deps) for name, deps in extras.items()}
    design = (ROOT / "DESIGN.md").read_text(encoding="utf-8")
    table = design[design.index("| extra | holds | for |"):].split("\n\n")[0].splitlines()[2:]
    got = {row.split("|")[1].strip(" `"): sorted(h.strip() for h in row.split("|")[2].split(",")) for row in table}
    assert got == want
