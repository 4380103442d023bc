"""The campaign spec: YAML source marks, models, located errors, the malformed-spec corpus."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from pydantic import ValidationError

from orchestrator.campaign.errors import SpecError
from orchestrator.campaign.spec import CampaignSpec, json_schema, load, load_text, spec_hash
from orchestrator.campaign.yaml_source import MAX_NODES, parse

ROOT = Path(__file__).resolve().parents[2]
BAD = ROOT / "tests" / "specs" / "bad"
CAMPAIGNS = sorted((ROOT / "campaigns").glob("*.yaml"))
EXPECT = re.compile(r"^# expect: (\d+):(\d+) (.+?) \| (.*?)(?: \| (.*))?$")

MINIMAL = """\
name: tiny
seed: 3
objects: [navel_orange, beef_tomato]
policies:
  svr_wht: {type: svr-wht-v1, train: {demonstrations: 5}}
  gentle: {type: impedance-gentle-v1, train: {demonstrations: 5}}
blocks:
  - {name: main, policies: [svr_wht, gentle], trials: 2}
"""


def _expectations(path: Path) -> list[tuple[int, int, str, str, str | None]]:
    out = []
    for line in path.read_text().splitlines():
        m = EXPECT.match(line)
        if m:
            out.append((int(m[1]), int(m[2]), m[3], m[4], m[5]))
    return out


BAD_SPECS = sorted(BAD.glob("*.yaml"))


def test_the_bad_corpus_is_large_and_every_file_states_its_expectation() -> None:
    assert len(BAD_SPECS) >= 30
    for path in BAD_SPECS:
        assert _expectations(path), f"{path.name} has no '# expect:' header"


@pytest.mark.parametrize("path", BAD_SPECS, ids=lambda p: p.stem)
def test_bad_spec_is_refused_with_exact_locations(path: Path) -> None:
    with pytest.raises(SpecError) as info:
        load(path)
    got = [(i.line, i.column, i.field, i.message, i.hint) for i in info.value.issues]
    want = _expectations(path)
    assert [g[:3] for g in got] == [w[:3] for w in want]
    for (_, _, _, message, hint), (_, _, _, want_message, want_hint) in zip(got, want, strict=True):
        assert message == want_message
        if want_hint is not None:
            assert hint == want_hint
    assert all(i.file == str(path) for i in info.value.issues)


def test_spec_error_is_one_line_naming_the_first_problem_and_the_rest() -> None:
    with pytest.raises(SpecError) as info:
        load(BAD / "several_problems.yaml")
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"{BAD / 'several_problems.yaml'}:6:7: seed: must be >= 0")
    assert "2 more problems" in text


# ----------------------------------------------------------------------------- YAML source


def test_marks_point_at_values_and_keys() -> None:
    doc = parse("a:\n  b: [1, 2]\n  c: {d: x}\n", "f.yaml")
    assert doc.data == {"a": {"b": [1, 2], "c": {"d": "x"}}}
    assert doc.value_marks[("a", "b", 1)] == (m := doc.locate(("a", "b", 1))) and (
        m.line,
        m.column,
    ) == (2, 10)
    assert (doc.key_marks[("a", "c")].line, doc.key_marks[("a", "c")].column) == (3, 3)
    missing = doc.locate(("a", "c", "nope"))
    assert (missing.line, missing.column) == (3, 6)


def test_merge_keys_anchors_and_timestamps_load_as_yaml_means_them() -> None:
    doc = parse("base: &b {x: 1, y: 2}\nuse:\n  <<: *b\n  y: 3\nwhen: 2024-05-01\n1: one\n")
    assert doc.data["use"] == {"x": 1, "y": 3}
    assert doc.data["when"] == "2024-05-01"
    assert doc.data["1"] == "one"
    assert doc.locate(("use", "x")).line == 1  # merged values are located where they are written


def test_moderate_alias_use_is_fine_but_a_bomb_is_measured_without_expanding() -> None:
    ok = "a: &a [1, 2, 3]\n" + "".join(f"b{i}: *a\n" for i in range(100))
    assert len(parse(ok).data) == 101
    levels = 'l0: &l0 ["x","x","x","x","x","x","x","x","x","x"]\n' + "".join(
        f"l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * 10) + "]\n" for i in range(1, 30)
    )
    with pytest.raises(SpecError) as info:
        parse(levels, "bomb.yaml")  # 10**30 nodes if expanded: returns at once instead
    assert f"limit {MAX_NODES}" in info.value.issues[0].message


def test_merge_bomb_is_refused_before_flattening() -> None:
    text = "m0: &m0 {a: 1, b: 2}\n" + "".join(
        f"m{i}: &m{i} {{<<: [*m{i - 1}, *m{i - 1}]}}\n" for i in range(1, 40)
    )
    with pytest.raises(SpecError, match="alias bomb"):
        parse(text)


# ----------------------------------------------------------------------------- models


def test_minimal_spec_gets_documented_defaults() -> None:
    spec = load_text(MINIMAL)
    assert spec.backend == "sim"
    assert spec.retries == 2
    assert spec.success.min_prehensile == 4.0
    assert spec.randomization.density_scale == (1.0, 1.0)
    assert spec.sim.control_hz == 50.0 and spec.logging.enabled
    assert spec.blocks[0].trained_on == "same" and spec.blocks[0].objects is None
    assert spec.operator.blinded


def test_specs_are_frozen() -> None:
    spec = load_text(MINIMAL)
    with pytest.raises(ValidationError):
        spec.seed = 4
    with pytest.raises(ValidationError):
        spec.blocks[0].trials = 9


def test_constructing_in_python_also_runs_the_cross_reference_rules() -> None:
    data = {
        "name": "py",
        "seed": 1,
        "objects": {"navel_orang": None},
        "policies": {"n": {"type": "noop-v1"}},
        "blocks": [{"name": "b", "policies": ["n"], "trials": 1}],
    }
    with pytest.raises(SpecError) as info:
        CampaignSpec.model_validate(data)
    assert info.value.issues[0].field == "objects.navel_orang"
    assert "did you mean 'navel_orange'" in info.value.issues[0].hint


def test_object_list_and_mapping_forms_are_the_same_spec() -> None:
    as_map = MINIMAL.replace(
        "objects: [navel_orange, beef_tomato]", "objects:\n  beef_tomato:\n  navel_orange: {}"
    )
    assert spec_hash(load_text(as_map)) == spec_hash(load_text(MINIMAL))


def test_spec_hash_ignores_key_order_but_not_content() -> None:
    reordered = """\
blocks:
  - {trials: 2, policies: [svr_wht, gentle], name: main}
policies:
  gentle: {train: {demonstrations: 5}, type: impedance-gentle-v1}
  svr_wht: {train: {demonstrations: 5}, type: svr-wht-v1}
objects: [navel_orange, beef_tomato]
seed: 3
name: tiny
"""
    assert spec_hash(load_text(reordered)) == spec_hash(load_text(MINIMAL))
    assert spec_hash(load_text(MINIMAL.replace("seed: 3", "seed: 4"))) != spec_hash(
        load_text(MINIMAL)
    )
    assert len(spec_hash(load_text(MINIMAL))) == 64


def test_explicit_null_override_is_kept_apart_from_no_override() -> None:
    plain = load_text(MINIMAL)
    nulled = load_text(
        MINIMAL.replace(
            "objects: [navel_orange, beef_tomato]",
            "objects:\n  navel_orange: {bruise_threshold_pa: null}\n  beef_tomato:",
        )
    )
    assert nulled.objects["navel_orange"].overrides() == {"bruise_threshold_pa": None}
    assert plain.objects["navel_orange"].overrides() == {}
    assert spec_hash(nulled) != spec_hash(plain)


def test_file_problems_are_located_spec_errors(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="no such file"):
        load(tmp_path / "missing.yaml")
    with pytest.raises(SpecError, match="is a directory"):
        load(tmp_path)
    latin = tmp_path / "latin.yaml"
    latin.write_bytes(b"name: x\ndescription: caf\xe9\n")
    with pytest.raises(SpecError) as info:
        load(latin)
    assert (info.value.issues[0].line, "not UTF-8" in info.value.issues[0].message) == (2, True)


def test_loading_writes_nothing(
    tmp_path: Path, graspcamp_home: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    for path in CAMPAIGNS:
        load(path)
    with pytest.raises(SpecError):
        load(BAD / "block_trials_zero.yaml")
    assert not graspcamp_home.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("path", CAMPAIGNS, ids=lambda p: p.stem)
def test_shipped_campaigns_load_and_match_the_json_schema(path: Path) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    load(path)
    jsonschema.validate(parse(path.read_text()).data, json_schema())


def test_json_schema_refuses_what_the_models_refuse() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    data = parse(MINIMAL).data
    data["blocks"][0]["trials"] = 0
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, json_schema())
    data["blocks"][0]["trials"] = 2
    data["blocks"][0]["trails"] = 2
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, json_schema())
