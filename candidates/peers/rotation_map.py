"""Registry conventions in the peers' vocabulary, spelled out.

* transforms3d names ARE the registry's Euler names (``sxyz`` … ``rzyx``): active matrices
  acting on column vectors, static (s) or rotating (r) axes.
* scipy's ``Rotation.from_euler(seq, angles)``: lowercase ``seq`` = extrinsic (static) axes,
  uppercase = intrinsic (rotating); ``as_matrix()`` is active.  So ``sxyz`` ↔ ``"xyz"``,
  ``rzyx`` ↔ ``"ZYX"``.
* The camera conventions are compositions in those terms:
  lecture-first-system = ryxz(α, ω, κ);  wolf-opk: M = rxyz(ω, φ, κ)ᵀ (published image ← object);
  photo-theodolite = rzxy(−α, ω, −κ).
"""

from __future__ import annotations

#: name -> (euler name, angle signs, published as transpose)
CAMERA = {
    "lecture-first-system": ("ryxz", (1, 1, 1), False),
    "wolf-opk": ("rxyz", (1, 1, 1), True),
    "photo-theodolite": ("rzxy", (-1, 1, -1), False),
}


def as_euler(name: str) -> tuple[str, tuple[int, int, int], bool]:
    if name in CAMERA:
        return CAMERA[name]
    if len(name) == 4 and name[0] in "sr" and set(name[1:]) <= set("xyz"):
        return name, (1, 1, 1), False
    raise KeyError(name)


def scipy_seq(euler: str) -> str:
    return euler[1:] if euler[0] == "s" else euler[1:].upper()
