"""``python -m derivations [--check | --update] [--root DIR]``: the generated code, from nothing.

``--update`` (the default) rewrites every generated folder under DIR (default: the checkout
this file is in, or the current directory); ``--check`` writes nothing and prints a unified
diff of every stale, missing or extra file, exiting 1 when there is one.  The derivations
read only SymPy and the leaf modules eo_reference.printed / numbers / angles, so they run with
``reference/_generated/`` deleted.

Each derivation module offers ``all_facts()`` (claims proved symbolically, checked before
anything is written), ``functions(backend)`` (function sources for the mpmath and numpy
backends), ``markdown()`` (the formulas in readable form) and optionally ``data()``
(plain data emitted beside the functions).
"""

from __future__ import annotations

import argparse
import difflib
import functools
import pprint
import sys
from pathlib import Path

from . import audit, collinearity, conventions, newton, resection, small_angle, telescope
from .codegen import module_source, write_folder

MODULES = {
    "telescope": (telescope, "derivations/telescope.py",
                  "Telescope frame and camera-centre offset of the total station (see derivations/telescope.py)."),
    "rotation": (conventions, "derivations/conventions.py",
                 "Rotation matrices of every registry convention, and the registry as data (see derivations/conventions.py)."),
    "resection": (resection, "derivations/resection.py",
                  "Closed forms for space resection: Grunert's P3P quartic and the lecture's (9.1) residual."),
    "small_angle": (small_angle, "derivations/small_angle.py",
                    "Small-angle (first- and second-order) forms of the camera conventions' matrices, with proved bounds."),
    "audit": (audit, "derivations/audit.py",
              "The audit of every seed formula against the derivation, as data (see derivations/audit.py)."),
    "collinearity": (collinearity, "derivations/collinearity.py",
                     "Collinearity (object ↔ image), its Jacobians and the horizontal-image transformation, per camera convention."),
    "newton": (newton, "derivations/newton.py",
               "The camera rotation M = Rᵀ, its first and second angle derivatives and angular rates (normal equations, Newton's step)."),
}


#: generated modules also written for mpmath's interval context (closed forms only: sin, cos, +, ×, ÷)
INTERVAL = ("telescope", "rotation", "collinearity")


def interval_source(mpmath_source: str) -> str:
    """The mpmath source with every mpmath function and constant taken from ``mpmath.iv``."""
    text = mpmath_source.replace("import mpmath\n", "from mpmath import iv\n", 1).replace("mpmath.", "iv.")
    return text.replace("(run `python -m derivations`).", "(run `python -m derivations`; interval twin).", 1)


def _data_source(module) -> str:
    if not hasattr(module, "data"):
        return ""
    return "\n\n" + "\n\n".join(f"{k} = {pprint.pformat(v, width=110, sort_dicts=False)}\n" for k, v in module.data().items())


@functools.cache
def generated_files() -> dict[str, dict[str, str]]:
    """folder (relative to the repository root) -> {file name -> text}; derived once per process."""
    ref: dict[str, str] = {"__init__.py": '"""Code written by derivations/; never edited by hand."""\n'}
    cand: dict[str, str] = {"__init__.py": '"""numpy twin of reference/_generated, written by derivations/."""\n'}
    out: dict[str, str] = {}
    for name, (module, script, doc) in MODULES.items():
        for claim, ok in module.all_facts().items():
            if not ok:
                raise SystemExit(f"derivation {name}: could not prove: {claim}")
        data = _data_source(module)
        ref[f"{name}.py"] = module_source(script, doc, module.functions("mpmath"), "mpmath") + data
        if name in INTERVAL:   # the same closed forms over mpmath's interval context, for enclosures
            ref[f"{name}_iv.py"] = interval_source(ref[f"{name}.py"].split("\n\n\n" + data.lstrip("\n"))[0] if data else ref[f"{name}.py"])
        numpy_functions = module.functions("numpy")
        if numpy_functions:   # data-only derivations (the audit) have no numpy twin
            cand[f"{name}.py"] = module_source(script, doc, numpy_functions, "numpy") + data
        out[f"{name}.md"] = module.markdown()
    return {"reference/_generated": ref, "candidates/_generated": cand, "derivations/out": out}


def _listing(folder: Path) -> dict[str, str]:
    if not folder.is_dir():
        return {}
    return {str(p.relative_to(folder)): p.read_text(encoding="utf-8") for p in sorted(folder.rglob("*"))
            if p.is_file() and "__pycache__" not in p.parts}


def stale(root: Path, derived: dict[str, dict[str, str]] | None = None) -> list[str]:
    """Unified diffs (checked-in → derived) of every generated file under ``root`` that differs.

    ``derived`` defaults to :func:`generated_files` (the derivation, run now)."""
    diffs = []
    for folder, files in (derived or generated_files()).items():
        have = _listing(root / folder)
        for rel in sorted(set(files) | set(have)):
            old, new = have.get(rel), files.get(rel)
            if old != new:
                diffs.append("".join(difflib.unified_diff(
                    (old or "").splitlines(keepends=True), (new or "").splitlines(keepends=True),
                    fromfile=f"a/{folder}/{rel}" if old is not None else "/dev/null",
                    tofile=f"b/{folder}/{rel}" if new is not None else "/dev/null")))
    return diffs


def _default_root() -> Path:
    here = Path(__file__).resolve().parent.parent
    return here if (here / "derivations").is_dir() and (here / "reference").is_dir() else Path.cwd()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derivations", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="print a unified diff of stale files; exit 1 if any")
    mode.add_argument("--update", action="store_true", help="rewrite the generated folders (the default)")
    parser.add_argument("--root", type=Path, default=None, help="the checkout (default: this one)")
    args = parser.parse_args(argv)
    root = args.root or _default_root()
    if args.check:
        diffs = stale(root)
        sys.stdout.write("".join(diffs))
        if diffs:
            print(f"{len(diffs)} generated file(s) stale; run `python -m derivations --update`", file=sys.stderr)
        return 1 if diffs else 0
    for folder, files in generated_files().items():
        write_folder(files, root / folder)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
