"""The batch float64 resection (candidates/numpy_f64/batch.py) against the oracle's golden data.

Independent route: the poses are judged by the oracle's conformance judge against the certified
golden expectations and their tolerances; refusals must be the golden error codes.
"""

from __future__ import annotations

import json

import mpmath
import numpy as np
import pytest

from eo_reference import conform
from eo_reference.candidates._generated import collinearity as COL
from eo_reference.candidates.numpy_f64 import batch
from eo_reference.candidates.protocol import Refusal, _reply
from eo_reference._generated import collinearity as MPCOL

CAMERAS = ("lecture-first-system", "wolf-opk", "photo-theodolite")


def _judge(tier: str, monkeypatch=None):
    cases = conform.load_cases("resection", tier)
    answers = batch.resect_inputs([c["inputs"] for c in cases])
    text = "".join(json.dumps(_reply(c, a)) + "\n" for c, a in zip(cases, answers))
    return cases, answers, conform.judge("resection", cases, text)


def test_batch_passes_the_golden_ci_tier():
    cases, answers, summary = _judge("ci")
    assert summary["cases"] == len(cases) > 20
    assert summary["failed"] == 0, conform.summary_text(summary)
    refused = [c for c, a in zip(cases, answers) if isinstance(a, Refusal)]
    assert refused and all(c["expected_error"] == a.code for c, a in zip(cases, answers) if isinstance(a, Refusal))


def test_batch_passes_the_golden_full_tier():
    _, _, summary = _judge("full")
    assert summary["failed"] == 0, conform.summary_text(summary)


@pytest.mark.parametrize("name", CAMERAS)
def test_image_from_the_f_column_of_the_jacobian(name):
    """batch.py reads x = x0 + f·∂x/∂f off the derived Jacobian; the forward form agrees."""
    n = name.replace("-", "_")
    rng = np.random.default_rng(3)
    for _ in range(20):
        args = list(rng.uniform(-1, 1, 6)) + [float(rng.uniform(50, 300)), float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))]
        R = np.array(getattr(COL, "image_D_params_" + n)(*args, 0.0, 0.0, 0.0), dtype=object)   # any point
        P = list(rng.uniform(-100, 100, 3))
        x, y = getattr(COL, "image_from_object_" + n)(*args, *P)
        J = getattr(COL, "image_D_params_" + n)(*args, *P)
        assert R.shape == (2, 12)
        assert abs(args[7] + args[6] * J[0][6] - x) <= 1e-9 * (1 + abs(x))
        assert abs(args[8] + args[6] * J[1][6] - y) <= 1e-9 * (1 + abs(y))
    with mpmath.workdps(50):   # and exactly so in the oracle's own (mpmath) twin, to the working precision
        a = [mpmath.mpf(v) / 7 for v in (3, -2, 5, 1, 2, -1)] + [mpmath.mpf(153), mpmath.mpf(1) / 3, mpmath.mpf(-1) / 5]
        P = [mpmath.mpf(v) for v in (40, -30, -900)]
        x, y = getattr(MPCOL, "image_from_object_" + n)(*a, *P)
        J = getattr(MPCOL, "image_D_params_" + n)(*a, *P)
        assert abs(a[7] + a[6] * J[0][6] - x) <= mpmath.mpf(10) ** -45 * (1 + abs(x))
        assert abs(a[8] + a[6] * J[1][6] - y) <= mpmath.mpf(10) ** -45 * (1 + abs(y))


def _scene(name, n=8, seed=1, behind=False):
    rng = np.random.default_rng(seed)
    c = batch.REG[name]["camera"]
    depth = rng.uniform(50, 150, n) * (-1 if behind else 1)
    cam = np.zeros((n, 3))
    cam[:, c["xi"]], cam[:, c["eta"]] = rng.uniform(-30, 30, n), rng.uniform(-30, 30, n)
    cam[:, c["depth"]] = c["depth_sign"] * depth
    truth = np.array([10.0, -20.0, 30.0, 0.1, -0.2, 0.3])
    g = batch._Group(name, np.array([150.0]), np.zeros(1), np.zeros(1), np.zeros((1, n, 2)), np.zeros((1, n, 3)), np.ones((1, n), bool))
    R = g.object_from_camera(truth[None])[0]
    P = truth[:3] + cam @ R.T
    x, y = getattr(COL, "image_from_object_" + name.replace("-", "_"))(*truth, 150.0, 0.0, 0.0, P[:, 0], P[:, 1], P[:, 2])
    return truth, np.stack([x, y], -1), P


@pytest.mark.parametrize("name", CAMERAS)
def test_error_free_scene_recovered_and_refusals_coded(name):
    truth, obs, P = _scene(name)
    line = P[:1] + np.linspace(0, 1, 8)[:, None] * (P[1:2] - P[:1])              # collinear points
    r = batch.resect_batch(name, 150.0, 0.0, 0.0, np.stack([obs, obs, obs[:, :]]), np.stack([P, line, P]),
                           np.array([[True] * 8, [True] * 8, [True, True] + [False] * 6]))
    assert r.refusal == [None, "degenerate-geometry", "too-few-points"]
    assert np.abs(r.params[0, :3] - truth[:3]).max() <= 1e-9
    assert np.abs(np.sin((r.params[0, 3:] - truth[3:]) / 2)).max() <= 1e-11
    assert r.sigma0[0] <= 1e-10


def test_every_refusal_reason_is_sent_as_an_oracle_code():
    from eo_reference.errors import CODES

    assert set(batch.PROTOCOL_CODE) == set(batch.REASONS)
    assert set(batch.PROTOCOL_CODE.values()) <= set(CODES)
