"""Synthetic resection problems for the float64 benchmarks: seeded, reproducible, with their true poses.

Each problem: a convention (the three camera conventions in turn), a random rotation and centre,
6–20 object points drawn in the camera's field of view (depth 50–150 units, within ±35° of the
axis), image coordinates from the generated collinearity (numpy twin), f = 150; half the problems
error-free, half with Gaussian image noise of σ = 0.003 image units.
"""

from __future__ import annotations

import numpy as np

from eo_reference.candidates._generated import collinearity as COL
from eo_reference.candidates._generated import rotation as ROT
from eo_reference.candidates.numpy_f64.batch import angles_of_batch

REG = ROT.REGISTRY
CONVENTIONS = ("lecture-first-system", "wolf-opk", "photo-theodolite")
FOCAL = 150.0
NOISE = 0.003


def _random_rotations(rng, k):
    q = rng.normal(size=(k, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def make(count: int = 10_000, seed: int = 13) -> list[dict]:
    """``count`` problems; each a dict: convention, f, x0, y0, obs (n,2), P (n,3), truth (6,), noisy."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        name = CONVENTIONS[k % 3]
        c = REG[name]["camera"]
        n = int(rng.integers(6, 21))
        R = _random_rotations(rng, 1)[0]                      # object ← camera
        S = rng.uniform(-500, 500, 3)
        depth = rng.uniform(50, 150, n)
        tan = np.tan(np.radians(35))
        a, b = rng.uniform(-tan, tan, n) * depth, rng.uniform(-tan, tan, n) * depth
        cam = np.zeros((n, 3))
        cam[:, c["xi"]], cam[:, c["eta"]], cam[:, c["depth"]] = a, b, c["depth_sign"] * depth
        P = S + cam @ R.T
        published = R.T if REG[name]["transpose"] else R
        ang = angles_of_batch(name, published)
        truth = np.concatenate([S, ang])
        fwd = getattr(COL, f"image_from_object_{name.replace('-', '_')}")
        x, y = fwd(*truth, FOCAL, 0.0, 0.0, P[:, 0], P[:, 1], P[:, 2])
        obs = np.stack([x, y], axis=-1)
        noisy = k % 2 == 1
        if noisy:
            obs = obs + rng.normal(scale=NOISE, size=obs.shape)
        out.append({"convention": name, "f": FOCAL, "x0": 0.0, "y0": 0.0, "obs": obs, "P": P, "truth": truth, "noisy": noisy})
    return out


def grouped(problems: list[dict]) -> dict[str, dict]:
    """Per convention: padded arrays for :func:`~eo_reference.candidates.numpy_f64.batch.resect_batch` and the
    problems' indices."""
    out = {}
    for name in CONVENTIONS:
        ks = [k for k, p in enumerate(problems) if p["convention"] == name]
        n = max(len(problems[k]["P"]) for k in ks)
        B = len(ks)
        obs, P, mask = np.zeros((B, n, 2)), np.zeros((B, n, 3)), np.zeros((B, n), bool)
        for i, k in enumerate(ks):
            m = len(problems[k]["P"])
            obs[i, :m], P[i, :m], mask[i, :m] = problems[k]["obs"], problems[k]["P"], True
        out[name] = {"index": np.array(ks), "obs": obs, "P": P, "mask": mask,
                     "f": np.full(B, FOCAL), "x0": np.zeros(B), "y0": np.zeros(B)}
    return out
