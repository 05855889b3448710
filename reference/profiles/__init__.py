"""Software and textbook pose conventions ("profiles"), read from the JSON files beside this module.

Conventions
-----------
* A profile is data: one ``<name>.json`` file here, shipped as package data and read through
  :mod:`importlib.resources`; adding one needs no code (an ``euler`` profile with its own
  ``rotation`` also needs ``python -m derivations``, which derives its matrix with SymPy).
* Every profile states what the product calls its angles and their order (``angles``), their
  unit, their positive senses, the direction its published matrix maps (``maps``: either
  ``camera ← world`` or ``world ← camera``), its camera axes and world axes in words and as the
  exact signed-permutation matrices ``camera_from_photogrammetric`` (profile camera components =
  P · photogrammetric camera components, photogrammetric = x right, y up, z backwards) and
  ``world_from_object`` (profile world components = W · object components), and how position
  is given (``centre``: the camera centre C in the world frame; ``translation``: t = −R·C with
  R the camera ← world matrix), with the public documents it follows (``sources``).
* ``representation`` is ``euler`` (three angles; the matrix of the registry convention
  ``convention``, or of the profile's own ``rotation``: axes, rotating/static, signs,
  transpose), ``matrix`` (nine numbers), ``rotation-vector`` (axis × angle in radians) or
  ``quaternion`` (``hamilton-wxyz``, ``hamilton-xyzw`` or ``jpl-xyzw``).
* This module is a leaf: it imports only the standard library, so the derivations can read it.
"""

from __future__ import annotations

import functools
import json
from importlib import resources

REQUIRED = ("name", "title", "sources", "representation", "maps", "camera_axes", "camera_from_photogrammetric",
            "world_axes", "world_from_object", "position")
REPRESENTATIONS = ("euler", "matrix", "rotation-vector", "quaternion")
QUATERNIONS = ("hamilton-wxyz", "hamilton-xyzw", "jpl-xyzw")
MAPS = ("camera ← world", "world ← camera")


class ProfileError(ValueError):
    """A profile file that does not say what a profile must say."""


def _det(m) -> int:
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def _signed_permutation(m, what: str) -> None:
    ok = (isinstance(m, list) and len(m) == 3 and all(isinstance(r, list) and len(r) == 3 for r in m)
          and all(v in (-1, 0, 1) for r in m for v in r)
          and all(sum(abs(v) for v in r) == 1 for r in m) and all(sum(abs(m[i][j]) for i in range(3)) == 1 for j in range(3)))
    if not ok or _det(m) != 1:
        raise ProfileError(f"{what} must be a proper signed permutation matrix (det +1), got {m!r}")


def validate(p: dict) -> dict:
    """Check one profile's data; return it."""
    missing = [k for k in REQUIRED if k not in p]
    if missing:
        raise ProfileError(f"profile {p.get('name', '?')!r} lacks {', '.join(missing)}")
    name = p["name"]
    if p["representation"] not in REPRESENTATIONS:
        raise ProfileError(f"{name}: representation must be one of {REPRESENTATIONS}")
    if p["maps"] not in MAPS:
        raise ProfileError(f"{name}: maps must be one of {MAPS}")
    if p["position"] not in ("centre", "translation"):
        raise ProfileError(f"{name}: position must be 'centre' or 'translation'")
    if not p["sources"] or not all(isinstance(s, dict) and s.get("title") for s in p["sources"]):
        raise ProfileError(f"{name}: every profile cites at least one source (title, and url where public)")
    _signed_permutation(p["camera_from_photogrammetric"], f"{name}: camera_from_photogrammetric")
    _signed_permutation(p["world_from_object"], f"{name}: world_from_object")
    if p["representation"] == "euler":
        if ("convention" in p) == ("rotation" in p):
            raise ProfileError(f"{name}: an euler profile names a registry convention or gives its own rotation, not both")
        if len(p.get("angles", ())) != 3 or p.get("unit") not in ("deg", "rad", "gon"):
            raise ProfileError(f"{name}: an euler profile names three angles and a unit (deg, rad, gon)")
        r = p.get("rotation")
        if r is not None:
            if (len(r.get("axes", "")) != 3 or set(r["axes"]) - set("xyz") or r["axes"][0] == r["axes"][1]
                    or r["axes"][1] == r["axes"][2] or r.get("frame") not in ("rotating", "static")
                    or [abs(s) for s in r.get("signs", ())] != [1, 1, 1] or not isinstance(r.get("transpose"), bool)):
                raise ProfileError(f"{name}: rotation needs axes (3 of x, y, z, neighbours distinct), frame, signs (±1) and transpose")
    if p["representation"] == "quaternion" and p.get("quaternion") not in QUATERNIONS:
        raise ProfileError(f"{name}: quaternion must be one of {QUATERNIONS}")
    return p


@functools.cache
def profiles() -> dict[str, dict]:
    """Every shipped profile, by name, in name order."""
    out = {}
    for entry in sorted(resources.files(__name__).iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".json"):
            p = validate(json.loads(entry.read_text(encoding="utf-8")))
            if p["name"] + ".json" != entry.name:
                raise ProfileError(f"{entry.name}: the file is named after its profile ({p['name']}.json)")
            out[p["name"]] = p
    return out
