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


@pytest.mark.parametrize("name", CAMERAS)
def test_camera_frame_increment_is_the_derivative_of_the_collinearity(name):
    """The refinement's generated increment Jacobian, against central differences of the forward collinearity
    (in the published angles) at poses moved by (S + R·t, R·exp([w]×)), the exponential by transforms3d's
    axis–angle matrix (the test extra's peer)."""
    from transforms3d.axangles import axangle2mat

    def exp(w):
        t = np.linalg.norm(w)
        return np.eye(3) if t == 0 else axangle2mat(w / t, t)

    n = name.replace("-", "_")
    g = batch._Group(name, np.array([150.0]), np.zeros(1), np.zeros(1), np.zeros((1, 1, 2)), np.zeros((1, 1, 3)), np.ones((1, 1), bool))
    truth, obs, P = _scene(name, n=4, seed=2)
    R = g.object_from_camera(truth[None])[0]
    fwd = getattr(COL, "image_from_object_" + n)

    def image(delta):
        Rm = R @ exp(delta[3:])
        published = Rm.T if batch.REG[name]["transpose"] else Rm
        ang = batch.angles_of_batch(name, published)
        x, y = fwd(*(truth[:3] + R @ delta[:3]), *ang, 150.0, 0.0, 0.0, P[:, 0], P[:, 1], P[:, 2])
        return np.stack([x, y])                                       # (2, points)

    v = (P - truth[:3]) @ R                                           # camera frame, per point
    out = getattr(COL, "image_D_increment_" + n)(v[:, 0], v[:, 1], v[:, 2], 150.0)
    assert np.allclose(np.stack([out[0], out[1]]), obs.T, rtol=0, atol=1e-9)
    J = np.stack([np.broadcast_to(np.asarray(e, float), (len(P),)) for e in out[2:]]).reshape(2, 6, -1)
    h = 1e-6 * np.array([100, 100, 100, 1, 1, 1])
    for k in range(6):
        e = np.zeros(6)
        e[k] = h[k]
        fd = (image(e) - image(-e)) / (2 * h[k])
        assert np.abs(fd - J[:, k]).max() <= 1e-5 * (1 + np.abs(J[:, k]).max()), (k, fd, J[:, k])


@pytest.mark.parametrize("name", CAMERAS)
def test_normal_matrix_in_the_angles_from_the_camera_frame_one(name):
    """Jᵀ·N·J of the camera-frame increment (generated rotation rates) is the normal matrix of the angles'
    Jacobian (the generated image_D_params), at a noisy pose."""
    truth, obs, P = _scene(name, n=9, seed=4)
    obs = obs + np.random.default_rng(6).normal(scale=0.01, size=obs.shape)
    g = batch._Group(name, np.array([150.0]), np.zeros(1), np.zeros(1), obs[None], P[None], np.ones((1, len(P)), bool))
    p = truth[None] + np.array([[0.3, -0.2, 0.1, 0.01, -0.02, 0.015]])
    R = g.object_from_camera(p)
    Nc, _, cost_c = g.lin_increment(p[:, :3], R, np.arange(1))
    Ne, _, cost_e = g.lin(p, np.arange(1))
    assert np.allclose(cost_c, cost_e, rtol=1e-12, atol=0)
    got = np.moveaxis(g.normal_in_angles(np.moveaxis(Nc, 0, -1), p, R), -1, 0)     # batch-last in and out
    assert np.allclose(got, Ne, rtol=1e-9, atol=1e-9 * np.abs(Ne).max())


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


def test_quartic_real_roots_are_the_companion_eigenvalues():
    """The closed-form quartic in real arithmetic (Ferrari + Newton, eigenvalue fallback) finds exactly the
    real roots the companion matrix's eigenvalues give (an independent route: LAPACK), and no others:
    distinct, double (found to √ε, as by the eigenvalues), complex pairs, a pair of real roots beside a
    complex pair, and x⁴ (the fallback)."""
    rng = np.random.default_rng(11)
    roots = []
    for k in range(600):
        r = list(rng.uniform(-3, 3, 4))
        if k % 4 == 1:
            r[1] = r[0]                                   # a double root
        if k % 4 >= 2:
            z = complex(rng.uniform(-2, 2), rng.uniform(0.1, 2))
            r[2], r[3] = z, z.conjugate()                 # a complex pair
        if k % 4 == 3:
            r[0], r[1] = z + 0.1j, (z + 0.1j).conjugate()   # two complex pairs: no real root
        roots.append(r)
    monic = np.array([np.poly(r)[1:].real for r in roots] + [[0.0, 0.0, 0.0, 0.0]])
    got, real = (x.T for x in batch.quartic_real_roots(monic.T))      # coefficient arrays in, roots on axis 0 out
    comp = np.zeros((len(monic), 4, 4))
    comp[:, 0, :] = -monic
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
    want = np.linalg.eigvals(comp)
    for g, ok, w in zip(got, real, want):
        wr = np.sort(w[np.abs(w.imag) <= 1e-6 * (1 + np.abs(w))].real)
        assert len(wr) == ok.sum(), (g, ok, w)
        assert np.abs(np.sort(g[ok]) - wr).max(initial=0.0) <= 1e-6 * (1 + np.abs(wr).max(initial=0.0)), (g, ok, w)
    assert [real[k].sum() for k in range(4)] == [4, 4, 2, 0]
    assert real[-1].all() and np.abs(got[-1]).max() == 0.0


def _random_problems(k, seed, most=14):
    """k problems (conventions in turn), 6–``most`` points in front of the camera, every other one with σ = 0.003
    image noise; per problem (name, obs, P, truth)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(k):
        name = CAMERAS[i % 3]
        n = int(rng.integers(6, most + 1))
        truth, obs, P = _scene(name, n, seed=int(rng.integers(1 << 30)))
        if i % 2:
            obs = obs + rng.normal(scale=0.003, size=obs.shape)
        out.append((name, obs, P, truth))
    return out


def _pose(name, p):
    g = batch._Group(name, np.array([150.0]), np.zeros(1), np.zeros(1), np.zeros((1, 1, 2)), np.zeros((1, 1, 3)), np.ones((1, 1), bool))
    return p[:3], g.object_from_camera(np.asarray(p, float)[None])[0]


def _optimum_check(probs):
    """Every answer is the least-squares optimum found by Gauss–Newton from the true pose (a start that
    owes nothing to P3P; the numpy candidate's one-by-one solver), to 1e-7 of the scene and 1e-9 in the
    rotation, and its cost is not above that optimum's."""
    from eo_reference.candidates.numpy_f64.families import Resection

    for name in CAMERAS:
        mine = [p for p in probs if p[0] == name]
        n = max(len(p[2]) for p in mine)
        obs, P, mask = np.zeros((len(mine), n, 2)), np.zeros((len(mine), n, 3)), np.zeros((len(mine), n), bool)
        for i, (_, o, Q, _) in enumerate(mine):
            obs[i, :len(Q)], P[i, :len(Q)], mask[i, :len(Q)] = o, Q, True
        r = batch.resect_batch(name, 150.0, 0.0, 0.0, obs, P, mask)
        assert r.refusal == [None] * len(mine)
        for i, (_, o, Q, truth) in enumerate(mine):
            ref = Resection({"convention": name, "camera": {"f": "150"},
                             "points": [{"id": str(k), "image": [repr(float(v)) for v in o[k]], "object": [repr(float(v)) for v in Q[k]]}
                                        for k in range(len(Q))]})
            q = ref.gauss_newton(truth.copy())
            S, R = _pose(name, r.params[i])
            S0, R0 = _pose(name, q)
            scale = 1 + np.abs(Q).max()
            assert np.abs(S - S0).max() <= 1e-7 * scale and np.abs(R - R0).max() <= 1e-9
            c, c0 = np.sum(ref.residuals(r.params[i]) ** 2), np.sum(ref.residuals(q) ** 2)
            assert c <= c0 * (1 + 1e-9) + 1e-20


def test_random_problems_answered_at_the_optimum_never_a_wrong_pose():
    _optimum_check(_random_problems(18, 5, most=10))


@pytest.mark.slow
def test_many_random_problems_answered_at_the_optimum_never_a_wrong_pose():
    _optimum_check(_random_problems(600, 6, most=20))


def test_batch_agrees_with_the_oracle_at_30_digits():
    """A few noisy random problems: the oracle (mpmath, 30 digits, its own start and Gauss–Newton) and the
    batch agree on the pose to float64's accuracy."""
    from fractions import Fraction

    from eo_reference import resection
    from eo_reference.precision import working_precision

    for name, obs, P, _ in _random_problems(4, 9, most=6)[1::2]:        # two noisy ones
        case = resection.ResectionCase(name, Fraction(150), Fraction(0), Fraction(0), [
            resection.ControlPoint(str(k), tuple(Fraction(v) for v in obs[k]), tuple(Fraction(v) for v in P[k]))
            for k in range(len(P))])
        with working_precision(30):
            pose = [float(v) for v in resection.solve(case, full=False)[resection.POSE_KEY].value]
        r = batch.resect_batch(name, 150.0, 0.0, 0.0, obs[None], P[None])
        S, R = _pose(name, r.params[0])
        S0, R0 = _pose(name, pose)
        assert np.abs(S - S0).max() <= 1e-9 * (1 + np.abs(P).max()) and np.abs(R - R0).max() <= 1e-11


def _normal_matrices(rng, log_conditions):
    """Symmetric positive definite 6×6 matrices, badly scaled, of condition about 10**c for c in log_conditions."""
    out = []
    for c in 10.0 ** np.asarray(log_conditions):
        Q = np.linalg.qr(rng.normal(size=(6, 6)))[0]
        D = rng.uniform(0.1, 10, 6)
        out.append(D[:, None] * (Q @ np.diag(np.geomspace(1, 1 / c, 6)) @ Q.T) * D[None, :])
    return np.array(out)


def test_condition_bounds_decide_as_the_eigenvalues():
    """well_conditioned (trace-of-inverse bounds, eigenvalues in between) decides as the scaled
    eigenvalue ratio does, on normal matrices with condition numbers from 1 to 1e16."""
    rng = np.random.default_rng(4)
    Ns = _normal_matrices(rng, rng.uniform(0, 16, 200))
    got = batch._Group.well_conditioned(np.moveaxis(Ns, 0, -1))       # batch-last
    d = 1 / np.sqrt(np.einsum("bii->bi", Ns))
    ev = np.linalg.eigvalsh(Ns * d[:, :, None] * d[:, None, :])
    want = ev[:, -1] / ev[:, 0] <= batch.MAX_CONDITION
    assert 0 < want.sum() < len(want)
    assert (got == want).all()


def test_batched_ldl_solves_and_inverts_as_lapack():
    """The batch-last LDLᵀ (the LM step, the condition test's trace of the inverse) against numpy's LAPACK
    solve and inverse on random positive definite 6×6 matrices of condition up to 1e10; an indefinite and a
    singular matrix are flagged, not solved."""
    rng = np.random.default_rng(8)
    A = np.concatenate([_normal_matrices(rng, rng.uniform(0, 10, 50)),
                        [np.diag([1.0, 2.0, -1.0, 1.0, 1.0, 1.0]),                # indefinite
                         np.outer(np.arange(1.0, 7.0), np.arange(1.0, 7.0))]])    # rank one
    b = rng.normal(size=(len(A), 6))
    with np.errstate(all="ignore"):      # the singular one's pivots
        F, pd = batch._ldl(np.moveaxis(A, 0, -1))
        x = batch._ldl_solve(F, b.T).T
        tr = batch._trace_of_inverse(F)
    assert pd[:-2].all() and not pd[-2:].any()
    for k in range(len(A) - 2):
        want = np.linalg.solve(A[k], b[k])
        cond = np.linalg.cond(A[k])
        assert np.abs(x[k] - want).max() <= 1e-14 * cond * (1 + np.abs(want).max())
        t = np.trace(np.linalg.inv(A[k]))
        assert abs(tr[k] - t) <= 1e-13 * cond * abs(t)


@pytest.mark.parametrize("name", CAMERAS)
def test_increment_rows_vanish_with_f(name):
    """The batch gives a padded point f = 0 (and observed image 0) so that its rows of the normal equations
    are 0: the derived image and Jacobian of the increment are f times a function of v, so all vanish at f = 0."""
    v = np.random.default_rng(12).uniform(-50, 50, (3, 40))
    v[2] += 200
    out = getattr(COL, "image_D_increment_" + name.replace("-", "_"))(v[0], v[1], v[2], np.zeros(40))
    assert all(np.all(np.asarray(e) == 0) for e in out)
    full = getattr(COL, "image_D_increment_" + name.replace("-", "_"))(v[0], v[1], v[2], np.full(40, 150.0))
    assert sum(np.any(np.asarray(e) != 0) for e in full) >= 12


@pytest.mark.parametrize("name", CAMERAS)
def test_image_of_camera_is_the_collinearity_image(name):
    """The generated camera-frame image (scoring starts, final costs) is the collinearity's image of the angles'
    form (image_from_object, another generated route) at random poses, f and principal points."""
    rng = np.random.default_rng(21)
    n_ = name.replace("-", "_")
    for _ in range(5):
        truth, _, P = _scene(name, n=6, seed=int(rng.integers(1 << 30)))
        f, x0, y0 = rng.uniform(50, 300), rng.uniform(-1, 1), rng.uniform(-1, 1)
        g = batch._Group(name, np.array([f]), np.zeros(1), np.zeros(1), np.zeros((1, 1, 2)), np.zeros((1, 1, 3)), np.ones((1, 1), bool))
        R = g.object_from_camera(truth[None])[0]
        v = (P - truth[:3]) @ R
        got = getattr(COL, "image_of_camera_" + n_)(v[:, 0], v[:, 1], v[:, 2], f)
        want = getattr(COL, "image_from_object_" + n_)(*truth, f, x0, y0, P[:, 0], P[:, 1], P[:, 2])
        assert np.allclose(got[0] + x0, want[0], rtol=0, atol=1e-12 * f) and np.allclose(got[1] + y0, want[1], rtol=0, atol=1e-12 * f)


def test_error_free_problems_stop_after_one_linearisation():
    """Error-free data: the first step from the P3P start is predicted to reach an exact fit and, its cost at the
    rounding floor, ends the iteration (1 iteration); the pose is the drawn one."""
    probs = _random_problems(12, 17, most=12)[::2]
    for name, obs, P, truth in probs:
        r = batch.resect_batch(name, 150.0, 0.0, 0.0, obs[None], P[None])
        assert r.refusal == [None] and r.iterations[0] == 1
        S, R = _pose(name, r.params[0])
        S0, R0 = _pose(name, truth)
        assert np.abs(S - S0).max() <= 1e-9 * (1 + np.abs(P).max()) and np.abs(R - R0).max() <= 1e-11


def test_sigma0_is_the_cost_at_the_published_pose():
    """σ0 (on noisy data from Gauss–Newton's predicted cost of the last step, not evaluated) is the square root of
    vᵀv/(2n − 6) with v evaluated at the published centre and angles by image_from_object (another route)."""
    for name, obs, P, _ in _random_problems(12, 19, most=14)[1::2]:
        r = batch.resect_batch(name, 150.0, 0.0, 0.0, obs[None], P[None])
        assert r.refusal == [None]
        x, y = getattr(COL, "image_from_object_" + name.replace("-", "_"))(*r.params[0], 150.0, 0.0, 0.0, P[:, 0], P[:, 1], P[:, 2])
        cost = np.sum((obs[:, 0] - x) ** 2) + np.sum((obs[:, 1] - y) ** 2)
        assert abs(r.sigma0[0] - np.sqrt(cost / (2 * len(P) - 6))) <= 1e-9 * r.sigma0[0]
