"""Issue 13 item 4: the fast routes of verify and conform decide exactly what the slow ones decide.

* the compiled line validator (golden.schema.compile_schema) against jsonschema, on committed lines and
  edits of them;
* reading.loads_line (the C scanner under the reading layer's rules) against reading.loads;
* conform's judging in integers over one denominator against Fractions, at the tolerance's edge;
* ``conform --family all`` / ``a,b``: one candidate run, each family judged, totals;
* ``golden verify`` with a pool finds the same first failure as the serial run.
"""

from __future__ import annotations

import copy
import json
import random
import sys
from fractions import Fraction

import jsonschema
import pytest

from eo_reference import conform, reading
from eo_reference.errors import EOError
from eo_reference.golden import golden_dir, verify
from eo_reference.golden.families import UNITS
from eo_reference.golden.schema import compile_schema, line_schema

from .test_hardening_golden import lines_of, rehash, run, small_golden, write_lines

PY = sys.executable


def _committed(family: str, n: int) -> list[dict]:
    with (golden_dir() / f"{family}.jsonl").open(encoding="utf-8") as fh:
        return [json.loads(next(fh)) for _ in range(n)]


def _edits(case: dict, rnd: random.Random, n: int):
    """n copies of ``case``, each with one value replaced, a key dropped or added, or a list grown or shrunk."""
    values = [None, 0, 1, -1, True, "x", "1.5", "smoke", [], {}, "0x1.0000000000000p+0", "12", 1.5]
    for _ in range(n):
        c = copy.deepcopy(case)
        parent, key, cur = None, None, c
        while isinstance(cur, (dict, list)) and cur and (parent is None or rnd.random() < 0.7):
            key = rnd.choice(list(cur)) if isinstance(cur, dict) else rnd.randrange(len(cur))
            parent, cur = cur, cur[key]
        kind = rnd.randrange(4)
        if kind == 0 and isinstance(parent, dict):
            del parent[key]
        elif kind == 1 and isinstance(parent, dict):
            parent["unknown"] = 1
        elif kind == 2 and isinstance(parent, list):
            parent.append(parent[key]) if rnd.random() < 0.5 else parent.pop(key)
        else:
            parent[key] = rnd.choice(values)
        yield c


@pytest.mark.parametrize("family", list(UNITS))
def test_compiled_schema_agrees_with_jsonschema(family):
    schema = line_schema(family)
    slow, fast = jsonschema.Draft202012Validator(schema), compile_schema(schema)
    rnd = random.Random(family)
    for case in _committed(family, 2):
        assert fast(case) and slow.is_valid(case)
        for edited in _edits(case, rnd, 25):
            assert fast(edited) == slow.is_valid(edited), json.dumps(edited)[:300]


@pytest.mark.parametrize("family,schema_name", [("tacheometer", "TACHEOMETER_SCHEMA"), ("resection", "RESECTION_SCHEMA"),
                                                ("separate", "RESECTION_SCHEMA")])
def test_compiled_case_schema_agrees_with_jsonschema(family, schema_name):
    """casefile.validate's verdict (the compiled validator) on the golden cases' inputs and edits of them."""
    from eo_reference import casefile

    schema = getattr(casefile, schema_name)
    slow, fast = jsonschema.Draft202012Validator(schema), compile_schema(schema)
    rnd = random.Random(schema_name + family)
    checked = {True: 0, False: 0}
    for case in _committed(family, 6):
        assert fast(case["inputs"]) and slow.is_valid(case["inputs"])
        for edited in _edits(case["inputs"], rnd, 150):
            assert fast(edited) == slow.is_valid(edited), json.dumps(edited)[:300]
            checked[fast(edited)] += 1
    assert min(checked.values()) > 50


def test_case_validation_names_the_field_as_jsonschema_does():
    from eo_reference import casefile
    from eo_reference.errors import EOError

    case = _committed("resection", 1)[0]["inputs"]
    bad = copy.deepcopy(case)
    bad["points"][1]["image"] = ["1", "2", "3"]
    with pytest.raises(EOError) as exc:
        casefile.validate(bad, casefile.RESECTION_SCHEMA)
    assert exc.value.code == "bad-case" and "points[1].image" in exc.value.message


def test_compiled_schema_refuses_keywords_it_does_not_implement():
    with pytest.raises(ValueError, match="unsupported"):
        compile_schema({"type": "object", "patternProperties": {"^a": {}}})
    with pytest.raises(ValueError, match="non-strings"):
        compile_schema({"enum": [1, "a"]})


@pytest.mark.parametrize("text", [
    '{"id": "a", "outputs": {"x": 1.5e3, "y": "0x1p-3", "z": -0}}', '[1, [2, [3]], {"a": null, "b": true}]',
    '{"a": 1, "a": 2}', '{"a": {"b": 1, "b": 1}}', "NaN", "[Infinity]", "[1] 2", "", "{", '{"a": 01}',
    '"\\ud800"', '["\\uDC00x"]', '"\\\\ud800"', '"\\u00e9"', "[" * 65 + "]" * 65, "[" * 64 + "]" * 64,
    '["' + "[" * 70 + '"]', "1" * 1101, "[" + "1" * 1100 + "]", '{"a": "\x01"}', "[1,]", "{'a': 1}",
])
def test_loads_line_decides_as_loads(text):
    def outcome(fn):
        try:
            return "ok", json.dumps(fn(text, "w"))
        except EOError as exc:
            return exc.code, None
    assert outcome(reading.loads_line) == outcome(reading.loads)


def _judge_one(expected: str, tol: str, got: str, unit_field=("direction", "rhumb")) -> bool:
    family, field = unit_field
    units = UNITS[family]
    case = {"id": "c", "family": family, "expected_error": None,
            "expected": {k: (expected if k == field else "0") for k, u in units.items() if u != "text"},
            "tolerance": {k: {"abs": tol} for k, u in units.items() if u != "text"}}
    outputs = {k: (got if k == field else "0") for k in case["expected"]}
    return not any(f == field for f, _ in conform.case_problems(case, {"outputs": outputs}, {}))


def test_judging_is_exact_at_the_tolerance_edge():
    # rhumb is in degrees (a plain distance); direction is an angle (on the circle)
    e, tol = "12.5", "1e-20"
    assert _judge_one(e, tol, "12.50000000000000000001")
    assert not _judge_one(e, tol, "12.500000000000000000010000000000000000001")
    assert _judge_one(e, tol, "12.49999999999999999999")
    assert not _judge_one(e, tol, "12.499999999999999999989999")
    x = 0.1
    assert Fraction(x) == Fraction("0.1000000000000000055511151231257827021181583404541015625")
    assert _judge_one("0.1000000000000000055511151231257827021181583404541015625", "0", x.hex())
    assert not _judge_one("0.1", "5e-18", x.hex())            # |fl(0.1) − 0.1| ≈ 5.55e-18
    assert _judge_one("0.1", "5.6e-18", x.hex())
    # an angle: 359.9999 and 0.0001 are 0.0002 apart on the circle
    assert _judge_one("359.9999", "2e-4", "0.0001", ("direction", "direction"))
    assert not _judge_one("359.9999", "1.99e-4", "0.0001", ("direction", "direction"))
    assert _judge_one("0.0001", "2e-4", "-0x0p+0", ("direction", "direction"))


def test_conform_several_families_in_one_run(tmp_path):
    g = small_golden(tmp_path / "golden", families=("dms", "direction", "nadir"))
    right = {}
    for family in ("dms", "direction", "nadir"):
        for c in lines_of(g, family):
            right[c["id"]] = ({"id": c["id"], "outputs": c["expected"]} if c["expected"] is not None
                              else {"id": c["id"], "error": c["expected_error"]})
    path = write_lines(tmp_path / "right", right.values())
    prog = tmp_path / "cand.py"
    prog.write_text("import json, sys\nA = {json.loads(l)['id']: l for l in open(sys.argv[1])}\n"
                    "n = 0\nfor line in sys.stdin:\n    n += 1\n    sys.stdout.write(A[json.loads(line)['id']])\n"
                    "open(sys.argv[2], 'a').write('run\\n')\n", encoding="utf-8")
    runs = tmp_path / "runs"
    status, out, _ = run("conform", "--family", "dms,nadir", "--tier", "smoke", "--dir", str(g),
                         "--cmd", f"{PY} {prog} {path} {runs}", "--json")
    summary = json.loads(out)
    assert status == 0 and sorted(summary["families"]) == ["dms", "nadir"]
    assert summary["cases"] == summary["passed"] == 20 and summary["failed"] == 0
    assert runs.read_text().count("run") == 1                 # one candidate run for both families
    # a wrong answer in one family fails that family and the run
    bad = dict(right)
    cid = next(c["id"] for c in lines_of(g, "nadir") if c["expected"] is not None)
    bad[cid] = {"id": cid, "outputs": {k: "1e5" for k in right[cid]["outputs"]}}
    write_lines(path, bad.values())
    status, out, _ = run("conform", "--family", "dms,nadir", "--tier", "smoke", "--dir", str(g),
                         "--cmd", f"{PY} {prog} {path} {runs}", "--json")
    summary = json.loads(out)
    assert status == 1 and summary["families"]["nadir"]["failed"] == 1 and summary["families"]["dms"]["failed"] == 0
    assert summary["failures"][0]["id"] == cid
    for spec in ("dms,bogus", "dms,dms"):
        status, _, err = run("conform", "--family", spec, "--dir", str(g), "--outputs", str(path))
        assert status == 2 and "usage" in err


@pytest.mark.parametrize("edit", ["tolerance", "tag", "schema", "id"])
def test_verify_with_a_pool_finds_what_the_serial_run_finds(tmp_path, edit):
    g = small_golden(tmp_path / "golden", families=("dms", "direction", "nadir"))
    lines = lines_of(g, "direction")
    k = next(i for i, c in enumerate(lines) if c["expected"] is not None and i >= 3)
    if edit == "tolerance":
        field = next(iter(lines[k]["tolerance"]))
        lines[k]["tolerance"][field]["abs"] = "9e9"
    elif edit == "tag":
        lines[k]["tags"] = lines[k]["tags"] + ["boundary"]
    elif edit == "schema":
        lines[k]["unknown"] = 1
    else:
        lines[k]["inputs"]["dX"] = lines[k]["inputs"]["dX"] + "1"
    rehash(g, "direction", lines)
    found = []
    for jobs in (1, 2):
        with pytest.raises(verify.VerifyError) as exc:
            verify.verify(["dms", "direction", "nadir"], "smoke", jobs, g, progress=False)
        found.append(str(exc.value))
    assert found[0] == found[1] and lines[k]["id"] in found[0]
    assert verify.verify(["dms", "nadir"], "smoke", 2, g, progress=False) == {"dms": 10, "nadir": 10}


def test_hex_of_spells_as_float_hex():
    import struct

    from eo_reference.golden import binary64

    rnd = random.Random(13)
    xs = [5e-324, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308, 1.0, 0.1, -1.5]
    xs += [struct.unpack("<d", struct.pack("<Q", rnd.getrandbits(64)))[0] for _ in range(3000)]
    for x in xs:
        if x == x and abs(x) != float("inf") and x != 0:
            assert binary64.hex_of(Fraction(x)) == x.hex()


@pytest.mark.parametrize("jobs", [1, 2])
def test_the_progress_bar_counts_the_cases_of_the_tier_verified(monkeypatch, jobs):
    from eo_reference.golden import verify

    bars = []

    class Bar:
        def __init__(self, total):
            self.total, self.ticks, self.closed = total, 0, False

        def update(self, n):
            self.ticks += n

        def close(self):
            self.closed = True
    monkeypatch.setattr(verify, "_bar", lambda total, family, progress: bars.append(Bar(total)) or bars[-1])
    verify.verify(["dms"], "smoke", jobs, golden_dir(), progress=True)
    assert [(b.total, b.ticks, b.closed) for b in bars] == [(10, 10, True)]


def test_the_toolchain_note_reads_for_a_missing_tool(tmp_path):
    from eo_reference.golden import verify

    manifest = json.loads((golden_dir() / "MANIFEST.json").read_text(encoding="utf-8"))   # all the note reads
    manifest["generator"]["no-such-tool-xyz"] = "1.0"
    (tmp_path / "MANIFEST.json").write_text(json.dumps(manifest), encoding="utf-8")
    notes = verify.toolchain_differences(tmp_path)
    assert "no-such-tool-xyz: the golden data was made with 1.0, which is not installed" in notes


def test_a_case_schema_the_compiled_validator_refuses_is_judged_by_jsonschema():
    """identify's schema has a type list with 'number', outside the compiled subset: casefile.validate falls back
    to jsonschema for the verdict, and still refuses what jsonschema refuses."""
    from eo_reference import casefile, identify
    from eo_reference.errors import EOError

    with pytest.raises(ValueError):
        compile_schema(identify.SCHEMA)
    good = {"pairs": [{"angles": ["1", "2", "3"], "matrix": [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]]}]}
    casefile.validate(good, identify.SCHEMA)
    with pytest.raises(EOError) as exc:
        casefile.validate({"pairs": [{"angles": ["1", "2"], "matrix": good["pairs"][0]["matrix"]}]}, identify.SCHEMA)
    assert exc.value.code == "bad-case" and "pairs[0].angles" in exc.value.message
