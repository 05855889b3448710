"""The mix of a golden family, recorded in MANIFEST.json beside each file.

* ``generic`` — cases tagged ``generic``: drawn from continuous ranges with digits beyond
  float32 and no exact special value (eo_reference.golden.strategies); the bulk a careless
  float32 or low-accuracy implementation must fail.
* ``tags`` — the number of cases carrying each tag (boundaries under their own names), and
  ``expected_errors`` the number of cases expecting each error code.
* ``certificates`` — how many fields are certified by each method (see golden/README.md).

Counts are per tier (cumulative, like the case counts); ``generic_share`` is generic / cases
as a decimal string with 3 places (rounded down).
"""

from __future__ import annotations

from collections import Counter

from . import TIERS, in_tier

MINIMUM_GENERIC_SHARE = "0.70"     # every family's full tier (a test checks it)


def _share(k: int, n: int) -> str:
    return f"{k * 1000 // n // 1000}.{k * 1000 // n % 1000:03d}" if n else "0.000"


def summary(lines: list[dict]) -> dict:
    out: dict = {}
    for tier in TIERS:
        sel = [l for l in lines if in_tier(l["tier"], tier)]
        generic = sum(1 for l in sel if "generic" in l["tags"])
        tags = Counter(t for l in sel for t in l["tags"])
        errors = Counter(l["expected_error"] for l in sel if l["expected_error"])
        certs = Counter(m for l in sel for m in (l.get("certificates") or {}).values())
        out[tier] = {"cases": len(sel), "generic": generic, "generic_share": _share(generic, len(sel)),
                     "tags": dict(sorted(tags.items())), "expected_errors": dict(sorted(errors.items()))}
        if certs:
            out[tier]["certificates"] = dict(sorted(certs.items()))
    return out
