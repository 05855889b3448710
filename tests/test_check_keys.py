"""`check --key`: no key that `validate_key` accepts crashes the checker (exit 3), whatever the answers.

The red team's section 3 of session 7: a cause-finder read an `exact` field the key need not hold (W11),
asked names a kind cannot take reached `"abc".index` and friends (W12), a tacheometer name outside the
chain was silently dropped (C6), `exact.quarter = "V"` was judged (C7), a shared sheet name was the
`internal` code (K2), a repeated asked name was judged twice (K3), a non-text exact value printed
`JsonArray` with no field (K4).  The explicit cases below pin each; the property test mutates the
generated keys at random and answers wrongly."""

from __future__ import annotations

import contextlib
import copy
import io
import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eo_reference.check import ASKED_NAMES, KEY_KINDS, answer_names
from eo_reference.cli import main
from eo_reference.errors import EOError

TOPICS = ("tacheometer", "plane", "dms", "rotation", "collinearity", "resection")


@pytest.fixture(scope="module")
def keys(tmp_path_factory):
    """Every key of `exercise --topic all`: topic → the key (a dict), and a folder to write into."""
    out = tmp_path_factory.mktemp("keys")
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["exercise", "--topic", "all", "--seed", "7", "--out", str(out / "ex")]) == 0
    return {t: json.loads((out / "ex" / f"{t}-v1-key.json").read_text(encoding="utf-8")) for t in TOPICS}, out


def run_check(folder, key, answers, raw_key=None) -> tuple[int, str]:
    """(status, stderr) of `check --key K --answers A`, in process."""
    (folder / "k.json").write_text(raw_key if raw_key is not None else json.dumps(key, ensure_ascii=False), "utf-8")
    (folder / "a.json").write_text(json.dumps(answers, ensure_ascii=False), "utf-8")
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        status = main(["check", "--key", str(folder / "k.json"), "--answers", str(folder / "a.json")])
    return status, err.getvalue()


def one(keys, topic, pid) -> dict:
    key = copy.deepcopy(keys[0][topic])
    key["problems"] = [p for p in key["problems"] if p["id"] == pid]
    return key


def only(p: dict, names) -> None:
    """Keep ``names`` alone in the problem's ask, key and exact."""
    p["ask"] = list(names)
    p["key"] = {n: p["key"][n] for n in names}
    p["exact"] = {n: p["exact"][n] for n in names}


# --- the red team's cases ---------------------------------------------------------------------

def _w11_direction(p):
    only(p, ["direction"])


def _w11_rad(p):
    only(p, ["rad"])


def _asks(name):
    def mutate(p):
        p["ask"], p["key"], p["exact"] = [name], {name: "1"}, {name: "1"}
    return mutate


def _relabel(kind, **case):
    def mutate(p):
        p["kind"] = kind
        p["case"].update(case)
    return mutate


def _set_exact(name, value, asking=None):
    def mutate(p):
        if asking:
            only(p, [asking])
        p["exact"][name] = value
    return mutate


def _ask_twice(p):
    p["ask"] = ["alpha", "alpha"]


def _ask_foo(p):
    p["ask"] += ["foo"]
    p["key"]["foo"] = p["exact"]["foo"] = "1"


CRASHES = [  # (finding, topic, problem id, the key's change, a wrong answer, what the message says)
    ("W11", "dms", "2", _w11_direction, {"direction": "10"}, "exact.rhumb: expected a decimal string"),
    ("W11", "dms", "5", _w11_rad, {"rad": "3"}, "exact.deg: expected a decimal string"),
    ("W12", "rotation", "1", _asks("zz"), {"zz": "3"}, "'zz' is not one of ['a1'"),
    ("W12", "rotation", "1", _asks("a9"), {"a9": "3"}, "'a9' is not one of"),
    ("W12", "rotation", "1", _asks("a0"), {"a0": "3"}, "'a0' is not one of"),
    ("W12", "collinearity", "1", _asks("X"), {"X": "3"}, "'X' does not match"),
    ("W12", "collinearity", "1", _asks("x_9"), {"x_9": "3"}, "the asked 'x_9' names no point of case.object_points"),
    ("W12", "collinearity", "1", _asks("X_z"), {"X_z": "3"}, "the asked 'X_z' names no point of case.image_points"),
    ("W12", "dms", "5", _relabel("projection"), {"deg": "3"}, "does not match '^[xyXYZ]_'"),
    ("W12", "dms", "1", _relabel("rotation-matrix", matrix=["1", "0", "0", "0", "1", "0", "0", "0", "1"]),
     {"rhumb": "3"}, "is not one of ['alpha', 'omega', 'kappa']"),
    ("W12", "dms", "1", _relabel("rotation-angles", angles=["1", "2", "3"]), {"rhumb": "3"}, "is not one of ['a1'"),
    ("C6", "tacheometer", "1", _ask_foo, {"foo": "3"}, "'foo' is not one of ['A', 'B'"),
    ("C7", "dms", "1", _set_exact("quarter", "V"), {"quarter": "I"}, "exact.quarter: 'V' is not a quarter I–IV"),
    ("K4", "dms", "5", _set_exact("deg", None), {"deg": "3"}, "exact.deg: expected a decimal string, got null"),
    ("K3", "rotation", "2", _ask_twice, {"alpha": "1"}, "has non-unique elements"),
    ("K4", "dms", "2", _set_exact("rhumb", [1], "direction"), {"direction": "10"}, "exact.rhumb: expected a decimal string "
                                                                       "(judging 'direction' reads it), got a list"),
    ("K4", "dms", "2", _set_exact("rhumb", None, "direction"), {"direction": "10"}, "exact.rhumb: expected a decimal string "
                                                                        "(judging 'direction' reads it), got null"),
    ("K4", "dms", "5", _set_exact("deg", {}, "rad"), {"rad": "3"}, "exact.deg: expected a decimal string (judging 'rad' "
                                                              "reads it), got an object"),
]


@pytest.mark.parametrize("finding, topic, pid, mutate, answer, says", CRASHES,
                         ids=[f"{c[0]}-{c[1]}-{c[2]}-{i}" for i, c in enumerate(CRASHES)])
def test_a_key_the_cause_finders_cannot_read_is_refused_up_front(keys, tmp_path, finding, topic, pid, mutate,
                                                                  answer, says):
    """W11/W12/C6/C7/K3/K4: each key passed validate_key and crashed (exit 3) on a wrong answer, or judged
    what it should have refused."""
    key = one(keys, topic, pid)
    mutate(key["problems"][0])
    status, err = run_check(tmp_path, key, {"problems": {pid: answer}})
    assert status == 2 and err.startswith("error: bad-case: --key: not an exercise key") and err.count("\n") == 1, err
    assert says in err, err


def test_a_shared_sheet_name_is_bad_case_not_internal():
    """K2: `ask=["alpha", "α"]` was `error: internal: …` with exit 2 (internal means exit 3 elsewhere)."""
    with pytest.raises(EOError) as exc:
        answer_names({"id": "2", "ask": ["alpha", "α"]})
    assert exc.value.code == "bad-case" and "the asked 'alpha' and 'α' share the sheet name 'α'" in exc.value.message


def test_the_causes_are_still_named(keys, tmp_path):
    """The stricter key keeps the generated keys' causes: the quarter rule from exact.rhumb, degrees taken for
    radians from exact.deg."""
    key = one(keys, "dms", "2")
    p = key["problems"][0]
    rhumb = float(p["exact"]["rhumb"])
    status, err = run_check(tmp_path, key, {"problems": {"2": {"direction": f"{rhumb:.6f}"}}})
    assert status == 1 and not err
    (tmp_path / "a.json").write_text(json.dumps({"problems": {"2": {"direction": f"{rhumb:.6f}"}}}), "utf-8")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(["check", "--key", str(tmp_path / "k.json"), "--answers", str(tmp_path / "a.json"), "--json"])
    assert json.loads(out.getvalue())["results"][0]["cause"] == "cause.quarter"


# --- the property: mutated keys, wrong answers, never exit 3 ----------------------------------

FOREIGN = sorted({n for names in ASKED_NAMES.values() for n in names} | {"zz", "a9", "a0", "x_9", "X_z", "X", "α", "foo"})
ODD = [None, [1], {}, True, 40.3, "abc", "V", "", "1e400", "-0", "I"]
MUTATIONS = ("drop-exact", "relabel", "relabel-with-case", "foreign", "odd-exact", "odd-key", "odd-case", "drop-case",
             "repeat")


def _wrong(name, value) -> list[str]:
    """Wrong answers of the right form: another quarter, or numbers near an exact value (its negative, radians
    as degrees and back, 180° off, a slip), so that the cause-finders run."""
    if name == "quarter":
        return ["I", "II", "III", "IV"]
    try:
        v = float(value)
    except (TypeError, ValueError):
        return ["3", "-1", "0"]
    return [f"{x:.9g}" for x in (-v, v * 3.141592653589793 / 180, v * 180 / 3.141592653589793, v + 180, v - 180,
                                  360 - v, v + 1, 10 * v, 0)]


@st.composite
def mutated(draw, keys):
    """A one-problem key from a generated one, changed one to three times, and a wrong answer to every asked name."""
    problems = [p for t in TOPICS for p in keys[t]["problems"]]
    p = copy.deepcopy(draw(st.sampled_from(problems)))
    for what in draw(st.lists(st.sampled_from(MUTATIONS), min_size=1, max_size=3)):
        if what == "drop-exact" and p["exact"]:
            del p["exact"][draw(st.sampled_from(sorted(p["exact"])))]
        elif what in ("relabel", "relabel-with-case"):
            donor = draw(st.sampled_from(problems))
            p["kind"] = donor["kind"]
            if what == "relabel-with-case":
                p["case"].update(copy.deepcopy(donor["case"]))
        elif what == "foreign":
            name = draw(st.sampled_from(FOREIGN))
            p["ask"].append(name)
            p["key"][name] = p["exact"][name] = draw(st.sampled_from(["1", "-1", "I", "0"]))
        elif what == "odd-exact" and p["exact"]:
            p["exact"][draw(st.sampled_from(sorted(p["exact"])))] = draw(st.sampled_from(ODD))
        elif what == "odd-key" and p["key"]:
            p["key"][draw(st.sampled_from(sorted(p["key"])))] = draw(st.sampled_from(ODD))
        elif what == "odd-case" and p["case"]:
            p["case"][draw(st.sampled_from(sorted(p["case"])))] = draw(st.sampled_from(ODD))
        elif what == "drop-case" and p["case"]:
            del p["case"][draw(st.sampled_from(sorted(p["case"])))]
        elif what == "repeat":
            p["ask"].append(draw(st.sampled_from(p["ask"])))
    answers = {n: draw(st.sampled_from(_wrong(n, p["exact"].get(n)))) for n in p["ask"]}
    return {"problems": [p]}, {"problems": {p["id"]: answers}}


def test_no_mutated_key_crashes_the_checker(keys):
    """The property: whatever a key says and whatever the answers, `check` ends in 0, 1 or 2 (one error line).
    Each of the red team's crashes (W11, W12) is one or two mutations of a generated key."""
    by_topic, folder = keys

    @settings(max_examples=300, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(mutated(by_topic))
    def run(case):
        key, answers = case
        status, err = run_check(folder, key, answers)
        assert status in (0, 1, 2), err
        assert "Traceback" not in err and "internal" not in err, err
        assert status != 2 or (err.startswith("error: ") and err.count("\n") == 1), err

    run()
