"""Golden data: files, tiers, ids, and a helper for Python implementers.

Conventions
-----------
* ``golden/<family>.jsonl`` holds one case a line; ``golden/MANIFEST.json`` their sha256, case
  counts per tier and the versions that made them; ``golden/schema/<family>.json`` the strict
  JSON Schema of a line; ``golden/README.md`` documents every field.
* Tiers nest: ``smoke`` ⊂ ``ci`` ⊂ ``full``; a case's ``tier`` is the smallest tier holding it.
* A case id is ``<family>-<16 hex digits>``, the start of the sha256 of its canonical inputs:
  stable across regenerations, never renumbered.

For Python implementers::

    from eo_reference.golden import parametrize   # or the pytest plugin: @pytest.mark.eo_golden(family)

    @parametrize("rotation", tier="ci")
    def test_my_rotation(case):
        ...   # case["inputs"], case["expected"], case["tolerance"], case["expected_error"]
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Iterator

TIERS = ("smoke", "ci", "full")
SCHEMA_VERSION = "1.0.0"
DATA_VERSION = "1.0.0"


from ..resources import golden_dir  # noqa: E402,F401  (re-exported: eo_reference.golden.golden_dir)


def canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, ensure_ascii=False, separators=(",", ":"))


def case_id(family: str, inputs: dict) -> str:
    return f"{family}-{hashlib.sha256(canonical({'family': family, 'inputs': inputs}).encode('utf-8')).hexdigest()[:16]}"


def in_tier(case_tier: str, tier: str) -> bool:
    return TIERS.index(case_tier) <= TIERS.index(tier)


def cases(family: str, tier: str = "ci", folder: Path | None = None) -> Iterator[dict]:
    """The golden cases of ``family`` up to ``tier`` (read exactly: numbers stay decimal strings)."""
    path = (folder or golden_dir()) / f"{family}.jsonl"
    if not path.is_file():
        from ..errors import EOError
        raise EOError("golden-missing", f"{path} does not exist: no golden cases of {family!r} there")
    with path.open(encoding="utf-8") as fh:
        for line in fh:
            case = json.loads(line)
            if in_tier(case["tier"], tier):
                yield case


def parametrize(family: str, tier: str = "ci", folder: Path | None = None):
    """``pytest.mark.parametrize("case", …)`` over the golden cases, each with its id."""
    import pytest

    items = list(cases(family, tier, folder))
    return pytest.mark.parametrize("case", [pytest.param(c, id=c["id"]) for c in items])
