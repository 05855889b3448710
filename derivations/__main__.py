"""``python -m derivations [--root DIR]``: regenerate every generated file under DIR (default: the repo)."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import telescope
from .codegen import module_source, write_folder

MODULES = {
    "telescope": (telescope, "derivations/telescope.py",
                  "Telescope frame and camera-centre offset of the total station (see derivations/telescope.py)."),
}


def generated_files() -> dict[str, dict[str, str]]:
    """folder (relative to the repository root) -> {file name -> text}."""
    ref: dict[str, str] = {"__init__.py": '"""Code written by derivations/; never edited by hand."""\n'}
    cand: dict[str, str] = {"__init__.py": '"""numpy twin of reference/_generated, written by derivations/."""\n'}
    out: dict[str, str] = {}
    for name, (module, script, doc) in MODULES.items():
        for claim, ok in module.facts().items():
            if not ok:
                raise SystemExit(f"derivation {name}: could not prove: {claim}")
        ref[f"{name}.py"] = module_source(script, doc, [src for _, src in module.functions("mpmath")], "mpmath")
        cand[f"{name}.py"] = module_source(script, doc, [src for _, src in module.functions("numpy")], "numpy")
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
