"""The audit of every formula printed in the seeds (computed by derivations/audit.py).

Each entry: ``ref`` (``lecture.Q5.inverse``, ``paper.(6)``, …), ``printed`` (as the seed prints
it), ``derived`` (what the derivation gives), ``verdict`` (from :data:`VERDICTS`),
``correction`` (the smallest change that makes it hold, or ""), ``detail`` (why) and ``basis``
("computed", or "reader's judgement: <reason>" for a formula that only defines the paper's
model).  The computed verdicts were decided by exact symbolic identity tests, determinants, a
search over rotation orders, proved series bounds and exact rational arithmetic when
``python -m derivations`` ran; a test regenerates them and fails if this data is stale.
"""

from __future__ import annotations

from ._generated.audit import AUDIT, SMALL_ANGLE_RANGE_DEG, VERDICTS

__all__ = ["AUDIT", "VERDICTS", "SMALL_ANGLE_RANGE_DEG", "entries", "counts", "judgements"]


def entries() -> list[dict]:
    return [dict(e) for e in AUDIT]


def judgements() -> list[dict]:
    """The entries whose verdict is a reader's judgement (not computed), with the reason."""
    return [dict(e) for e in AUDIT if e.get("basis", "computed") != "computed"]


def counts() -> dict[str, int]:
    out: dict[str, int] = {}
    for e in AUDIT:
        out[e["verdict"]] = out.get(e["verdict"], 0) + 1
    return out
