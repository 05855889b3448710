"""Identification that searches: pairs made by scipy, transforms3d, Pix4D, Metashape and OpenCV
formulas (implemented here or by those packages), each explained correctly and never falsely."""

from __future__ import annotations

import itertools
import json
import random
from fractions import Fraction

import pytest

np = pytest.importorskip("numpy")
Rotation = pytest.importorskip("scipy.spatial.transform").Rotation

from eo_reference import identify as idf  # noqa: E402
from eo_reference import rotation  # noqa: E402
from eo_reference.errors import EOError  # noqa: E402

TOL = Fraction(1, 10**11)
SEQS = [''.join(p) for p in itertools.product("xyz", repeat=3) if p[0] != p[1] and p[1] != p[2]]


def _text(M):
    return [[repr(float(v)) for v in row] for row in M]


def _pairs(make, n=2, seed=1):
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        a = [round(rng.uniform(-150, 150), 3), round(rng.uniform(-70, 70), 3), round(rng.uniform(-150, 150), 3)]
        out.append({"angles": [str(v) for v in a], "matrix": _text(make(np.array(a)))})
    return out


def _independent(expl, angles_deg):
    """The matrix of an explanation rebuilt with scipy from the registry's data (not its generated code)."""
    conv = rotation.ALL[expl["convention"]]
    a = np.array([float(v) for v in angles_deg])
    a = {"deg": np.radians(a), "rad": a, "gon": a * np.pi / 200}[expl["unit"]]
    t = np.array([s * a[k] for k, s in zip(expl["order"], expl["signs"])]) * np.array(conv["signs"])
    seq = conv["axes"].upper() if conv["frame"] == "rotating" else conv["axes"]
    R = Rotation.from_euler(seq, t).as_matrix()
    if conv["transpose"]:
        R = R.T
    if expl["transposed"]:
        R = R.T
    return np.diag(expl["left_flip"]) @ R @ np.diag(expl["right_flip"])


def _check_no_false(result, pairs):
    for e in _spellings(result):
        for p in pairs:
            M = np.array([[float(v) for v in row] for row in p["matrix"]])
            assert np.abs(_independent(e, p["angles"]) - M).max() < 1e-9, e["composition"]


def _spellings(result):
    """Every listed spelling: each explanation and the other conventions with the same matrix."""
    return [x for e in result["explanations"] for x in [e, *e["same_matrix"]]]


def _plain(result, name, transposed=False):
    return [e for e in _spellings(result) if e["convention"] == name and e["order"] == [0, 1, 2]
            and e["signs"] == [1, 1, 1] and e["unit"] == "deg" and e["left_flip"] == [1, 1, 1]
            and e["right_flip"] == [1, 1, 1] and e["transposed"] == transposed]


def _scipy_case(seq, transposed):
    expected = ("r" + seq.lower()) if seq.isupper() else ("s" + seq)
    pairs = _pairs(lambda a: (lambda R: R.T if transposed else R)(Rotation.from_euler(seq, a, degrees=True).as_matrix()))
    result = idf.identify(pairs, TOL)
    assert _plain(result, expected, transposed), (seq, transposed, [e["composition"] for e in result["explanations"]][:5])
    _check_no_false(result, pairs)
    assert result["flags"] == [[], []]


@pytest.mark.parametrize("seq,transposed", [("xyz", False), ("ZXZ", True)])
def test_scipy_sequences_ci(seq, transposed):
    _scipy_case(seq, transposed)


@pytest.mark.slow
@pytest.mark.parametrize("seq", SEQS + [s.upper() for s in SEQS])
@pytest.mark.parametrize("transposed", [False, True])
def test_scipy_all_24_sequences_matrix_and_transpose(seq, transposed):
    _scipy_case(seq, transposed)


@pytest.mark.slow
def test_transforms3d_every_code():
    euler = pytest.importorskip("transforms3d.euler")
    for code in euler._AXES2TUPLE:
        pairs = _pairs(lambda a: euler.euler2mat(*np.radians(a), axes=code), seed=7)
        result = idf.identify(pairs, TOL)
        assert _plain(result, code), code
        _check_no_false(result, pairs)


def test_pix4d_opk_and_its_calibrated_matrix():
    def pix4d(a):
        w, p, k = np.radians(a)
        Rx = np.array([[1, 0, 0], [0, np.cos(w), -np.sin(w)], [0, np.sin(w), np.cos(w)]])
        Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
        Rz = np.array([[np.cos(k), -np.sin(k), 0], [np.sin(k), np.cos(k), 0], [0, 0, 1]])
        return Rx @ Ry @ Rz
    pairs = _pairs(pix4d, seed=3)
    result = idf.identify(pairs, TOL)
    assert _plain(result, "pix4d-opk") and _plain(result, "wolf-opk", transposed=True)
    _check_no_false(result, pairs)
    calibrated = _pairs(lambda a: np.diag([1, -1, -1]) @ pix4d(a).T, seed=3)
    result = idf.identify(calibrated, TOL)
    assert [e for e in _spellings(result) if e["convention"] == "wolf-opk" and e["left_flip"] == [1, -1, -1]
            and e["right_flip"] == [1, 1, 1] and not e["transposed"] and e["changes"] == 1]
    _check_no_false(result, calibrated)


def test_metashape_ypr_pairs():
    def ypr(a):
        return Rotation.from_euler("ZXY", [-a[0], a[1], a[2]], degrees=True).as_matrix()
    pairs = _pairs(ypr, seed=5)
    result = idf.identify(pairs, TOL)
    assert _plain(result, "metashape-ypr")
    _check_no_false(result, pairs)


def test_opencv_rodrigues_pairs():
    cv2 = pytest.importorskip("cv2")
    rng = random.Random(11)
    pairs = []
    for _ in range(2):
        r = np.array([rng.uniform(-1, 1) for _ in range(3)])
        R, _ = cv2.Rodrigues(r)
        pairs.append({"rotation_vector": [repr(float(v)) for v in r], "matrix": _text(R)})
    result = idf.identify(pairs, TOL)
    assert [e for e in result["explanations"] if not e["transposed"]]
    assert not [e for e in result["explanations"] if e["transposed"]]


def test_identity_and_tiny_angles_are_flagged():
    ident = {"angles": ["0", "0", "0"], "matrix": [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]]}
    result = idf.identify([ident], TOL, conventions=["wolf-opk", "sxyz", "rzyx"], full_search=False)
    assert len(result["explanations"]) >= 6   # everything explains the identity: flagged, not trusted
    assert result["flags"] == [["identity"]] and result["discriminating_pairs"] == []
    tiny = _pairs(lambda a: Rotation.from_euler("xyz", a * 1e-4, degrees=True).as_matrix(), n=1)
    tiny[0]["angles"] = [str(float(v) * 1e-4) for v in tiny[0]["angles"]]
    result = idf.identify(tiny, Fraction(1, 10**6), conventions=["sxyz", "szyx", "rxyz"], full_search=False)
    assert result["flags"] == [["small-angles"]]
    # the same angle on the same axis, applied in the other order: invisible at this size
    assert {e["convention"] for e in result["explanations"]} >= {"sxyz", "rxyz"}


def test_gimbal_lock_is_flagged():
    pairs = _pairs(lambda a: Rotation.from_euler("xyz", a, degrees=True).as_matrix(), n=1)
    pairs[0]["angles"][1] = "90"
    a = np.array([float(v) for v in pairs[0]["angles"]])
    pairs[0]["matrix"] = _text(Rotation.from_euler("xyz", a, degrees=True).as_matrix())
    result = idf.identify(pairs, TOL, conventions=["sxyz"], full_search=False)
    assert "gimbal-lock" in result["flags"][0]


def test_reflection_and_garbage_are_not_rotations():
    refl = {"angles": ["1", "2", "3"], "matrix": [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "-1"]]}
    with pytest.raises(EOError) as e:
        idf.identify([refl], TOL)
    assert e.value.code == "not-rotation"
    garbage = {"angles": ["1", "2", "3"], "matrix": [["1", "2", "3"], ["4", "5", "6"], ["7", "8", "9"]]}
    with pytest.raises(EOError) as e:
        idf.identify([garbage], TOL)
    assert e.value.code == "not-rotation"


def test_noisy_pairs_say_which_tolerance_would_match():
    pairs = _pairs(lambda a: Rotation.from_euler("xyz", a, degrees=True).as_matrix(), n=1)
    pairs[0]["matrix"] = [[str(round(float(v), 4)) for v in row] for row in pairs[0]["matrix"]]
    result = idf.identify(pairs, TOL, conventions=["sxyz", "wolf-opk"], full_search=False)
    assert not result["explanations"]
    best = result["nearest"][0]
    assert best["composition"].startswith("sxyz") and 1e-6 < float(best["tolerance_needed"]) <= 5e-5


def test_cli_identify_file(tmp_path):
    from eo_reference.cli import main
    pairs = _pairs(lambda a: Rotation.from_euler("zyx", a, degrees=True).as_matrix())
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"unit": "deg", "tolerance": "1e-11", "pairs": pairs}), encoding="utf-8")
    assert main(["conventions", "identify", "--input", str(path)]) == 0


def test_each_distinct_matrix_is_listed_once():
    """Regression (review finding 11): the list doubled — diag(−1,−1,−1)·X·diag(−1,−1,−1) (= X) beside X,
    diag(1,−1,−1)·X beside diag(−1,1,1)·X·diag(−1,−1,−1).  Now no two explanations have the same matrix,
    checked with scipy on angle triples other than the module's probes; the other conventions of the same
    matrix are kept under same_matrix (wolf-opk's as rxyz transposed, the README's example)."""
    from tests.conftest import ROOT

    with open(ROOT / "examples" / "pairs.json", encoding="utf-8") as fh:
        data = json.load(fh)
    result = idf.identify(data["pairs"], Fraction(1, 10**9))
    expl = result["explanations"]
    rng = random.Random(4)
    probes = [[str(round(rng.uniform(-170, 170), 2)) for _ in range(3)] for _ in range(3)]
    for e, f in itertools.combinations(expl, 2):
        assert max(np.abs(_independent(e, p) - _independent(f, p)).max() for p in probes) > 1e-6, (e["composition"], f["composition"])
    for e in expl:
        for other in e["same_matrix"]:         # the kept spellings really are the same matrix
            assert max(np.abs(_independent(e, p) - _independent(other, p)).max() for p in probes) < 1e-12
    assert not [x for x in _spellings(result) if x["left_flip"] == [-1, -1, -1] and x["right_flip"] == [-1, -1, -1]]
    assert expl[0]["convention"] == "wolf-opk" and _plain(result, "rxyz", transposed=True)
    _check_no_false(result, data["pairs"])
