"""Where the shipped data lives: golden files and worked examples, read as package data.

Conventions
-----------
* The golden files ship as the package ``eo_reference.golden_data`` (the repository's
  ``golden/``) and the worked examples as ``eo_reference.example_data`` (``examples/``); both
  are found through :mod:`importlib.resources`, never through a path relative to this file, so
  the installed wheel and the checkout behave alike.
* ``$EO_GOLDEN_DIR`` overrides the golden folder (a copy under test, a generated subset).
* A missing file is an error with a stable code (``golden-missing``, ``example-missing``),
  never an empty result.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from .errors import EOError


def _package_dir(package: str) -> Path:
    return Path(str(resources.files(package)))


def golden_dir() -> Path:
    """The golden folder: ``$EO_GOLDEN_DIR``, else the shipped ``eo_reference.golden_data``."""
    env = os.environ.get("EO_GOLDEN_DIR")
    return Path(env) if env else _package_dir("eo_reference.golden_data")


def example_path(name: str) -> Path:
    """A shipped worked example (``tacheometer-357.json``, ``resection-aerial.json``)."""
    path = _package_dir("eo_reference.example_data") / name
    if not path.is_file():
        raise EOError("example-missing", f"the worked example {name} is not installed with eo_reference")
    return path


def read_example(name: str) -> dict:
    from .reading import read_json

    return read_json(example_path(name))


def checkout_root() -> Path | None:
    """The source checkout this package runs from (editable install), or None when installed."""
    root = Path(__file__).resolve().parent.parent
    return root if (root / "pyproject.toml").is_file() and (root / "derivations").is_dir() else None
