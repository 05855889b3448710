"""``python -m derivations [--root DIR]``: regenerate every generated file under DIR (default: the repo).

Each derivation module offers ``all_facts()`` (claims proved symbolically, checked before
anything is written), ``functions(backend)`` (function sources for the mpmath and numpy
backends), ``markdown()`` (the formulas in readable form) and optionally ``data()``
(plain data emitted beside the functions).
"""

from __future__ import annotations

import argparse
import pprint
from pathlib import Path

from . import audit, collinearity, conventions, resection, small_angle, telescope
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


def generated_files() -> dict[str, dict[str, str]]:
    """folder (relative to the repository root) -> {file name -> text}."""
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derivations", description=__doc__)
    parser.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent)
    args = parser.parse_args(argv)
    for folder, files in generated_files().items():
        write_folder(files, args.root / folder)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
