"""Sweeps of policy entries: variants with stable names, one training job each, located errors."""

from __future__ import annotations

import pytest

from orchestrator.campaign.errors import SpecError
from orchestrator.campaign.expand import expand
from orchestrator.campaign.spec import load_text, spec_hash

SPEC = """\
name: sweep
seed: 2
backend: "null"
objects: [navel_orange]
policies:
  ppo:
    type: ppo-grasp-v1
    params: {{hidden: [16]}}
    train:
      objects: [navel_orange]
      params: {{total_timesteps: 256, batch_size: 64}}
    sweep: {sweep}
  calm: {{type: noop-v1}}
blocks:
  - name: eval
    policies: [ppo, calm]
    trials: 2
"""


def spec(sweep: str) -> str:
    return SPEC.format(sweep=sweep)


def test_a_sweep_makes_one_named_variant_and_one_job_per_combination() -> None:
    e = expand(load_text(spec("{train.seed: [0, 1], train.params.batch_size: [32, 64]}")))
    names = ["ppo[batch_size=32,seed=0]", "ppo[batch_size=32,seed=1]",
             "ppo[batch_size=64,seed=0]", "ppo[batch_size=64,seed=1]"]  # fmt: skip
    assert e.variants == {"ppo": names, "calm": ["calm"]}
    assert [c.policy for c in e.cells] == [*names, "calm"]
    assert e.total == 10 and len(e.jobs) == 4
    by_policy = {t.policy: t.training_key for t in e.trials}
    for job in e.jobs:
        [variant] = e.job_policies[job.key]
        assert by_policy[variant] == job.key
        assert f"seed={job.seed}" in variant and f"batch_size={job.params['hyper']['batch_size']}" in variant
    summary = e.summary()
    assert summary["variants"]["ppo"] == names
    assert [j["policies"] for j in summary["jobs"]] == [[n] for n in names]
    assert {j["kind"] for j in summary["jobs"]} == {"rl"}


def test_variant_names_and_keys_do_not_depend_on_yaml_key_order() -> None:
    a = expand(load_text(spec("{train.seed: [0, 1], params.hidden: [[8], [16, 16]]}")))
    b = expand(load_text(spec("{params.hidden: [[8], [16, 16]], train.seed: [0, 1]}")))
    assert a.variants == b.variants
    assert a.variants["ppo"][0] == "ppo[hidden=[8],seed=0]"
    assert [t.key for t in a.trials] == [t.key for t in b.trials]
    assert spec_hash(load_text(spec("{train.seed: [0, 1]}"))) != spec_hash(load_text(spec("{train.seed: [0, 2]}")))


def test_an_unswept_policy_keeps_its_name_and_keys() -> None:
    swept = expand(load_text(spec("{train.seed: [0]}")))
    plain = expand(load_text(spec("{}")))
    assert plain.variants["ppo"] == ["ppo"] and swept.variants["ppo"] == ["ppo[seed=0]"]
    assert plain.jobs[0].key == swept.jobs[0].key  # same content: the same training job


@pytest.mark.parametrize(
    ("sweep", "message"),
    [
        ("{params.batch_size: [1, 2]}", "did you mean 'train.params.batch_size'?"),
        ("{train.seed: [0, -1]}", "training seeds are integers >= 0, got -1"),
        ("{train.objects: [[navel_orange]]}", "cannot sweep 'train.objects'"),
        ("{train.seed: [1, 1]}", "1 is listed twice"),
        ("{train.seed: []}", "must not be empty"),
    ],
)
def test_bad_sweeps_are_located_errors(sweep: str, message: str) -> None:
    with pytest.raises(SpecError) as e:
        load_text(spec(sweep), "s.yaml")
    text = str(e.value)
    assert message in text and "s.yaml:12:" in text and "policies.ppo.sweep" in text


@pytest.mark.parametrize(
    ("train_params", "message"),
    [
        ("{batch_size: 64}", "needs a budget: train.params.total_timesteps"),
        ("{total_timesteps: 0}", "total_timesteps must be an integer >= 1, got 0"),
        ("{total_timesteps: 10, n_envs: 1.5}", "n_envs must be an integer >= 1, got 1.5"),
        ("{total_timesteps: 10, stop: {mean_retrun: 3}}", "did you mean 'mean_return'?"),
        ("{total_timesteps: 10, eval_every: 5, evaluate: bset}", "did you mean 'best'?"),
        ("{total_timesteps: 10, evaluate: best}", "evaluate: best needs periodic evaluations"),
    ],
)
def test_rl_training_settings_are_checked_where_they_are_written(train_params: str, message: str) -> None:
    text = spec("{}").replace("params: {total_timesteps: 256, batch_size: 64}", f"params: {train_params}")
    with pytest.raises(SpecError) as e:
        load_text(text, "s.yaml")
    assert message in str(e.value) and "s.yaml:" in str(e.value)


def test_swept_training_settings_are_checked_too() -> None:
    with pytest.raises(SpecError, match=r"sweep.*total_timesteps must be an integer >= 1, got -5"):
        load_text(spec("{train.params.total_timesteps: [100, -5]}"), "s.yaml")


COMPARED = """
analysis:
  comparisons:
    - {{a: {a}, b: {b}}}
"""


def compared(a: str, b: str) -> str:
    return spec("{train.seed: [0, 1], train.params.batch_size: [32, 64]}") + COMPARED.format(a=a, b=b)


@pytest.mark.parametrize(
    ("a", "b", "pooled"),
    [
        ("'ppo[batch_size=32,seed=0]'", "'ppo[batch_size=64,seed=0]'", ["ppo[batch_size=32,seed=0]"]),
        # each batch size across its seeds
        ("'ppo[batch_size=32]'", "'ppo[batch_size=64]'", ["ppo[batch_size=32,seed=0]", "ppo[batch_size=32,seed=1]"]),
        ("ppo", "calm", ["ppo[batch_size=32,seed=0]", "ppo[batch_size=32,seed=1]",
                         "ppo[batch_size=64,seed=0]", "ppo[batch_size=64,seed=1]"]),  # the whole sweep
    ],
)
def test_a_comparison_may_name_sweep_variants(a: str, b: str, pooled: list[str]) -> None:
    from orchestrator.campaign.sweeps import selections

    loaded = load_text(compared(a, b), "s.yaml")
    assert selections(loaded)[loaded.analysis.comparisons[0].a] == pooled


@pytest.mark.parametrize(
    ("a", "b", "message", "line"),
    [
        ("'ppo[batch_size=23,seed=0]'", "calm", "did you mean 'ppo[batch_size=32,seed=0]'", 21),
        ("calm", "'ppo[bach_size=64]'", "did you mean 'ppo[batch_size=64]'", 21),
        ("'ppo[seed=0]'", "ppo", "share variant(s) ppo[batch_size=32,seed=0]", 21),
    ],
)
def test_a_wrong_variant_in_a_comparison_is_a_located_error(a: str, b: str, message: str, line: int) -> None:
    with pytest.raises(SpecError) as e:
        load_text(compared(a, b), "s.yaml")
    text = str(e.value)
    assert message in text and f"s.yaml:{line}:" in text and "analysis.comparisons[0]" in text


def test_stored_specs_of_generated_trials_keep_their_own_mappings() -> None:
    # Trials come one at a time and their mappings are freed after their cell: the row
    # encoder's memo once took a freed mapping's id for the next one's and stored a
    # variant's policy params {hidden: [16]} as another trial's object overrides.
    import json

    from orchestrator.campaign.expand import iter_trials
    from orchestrator.store.rows import Memo, spec_json

    text = spec("{train.seed: [0, 1, 2], train.params.learning_rate: [0.001, 0.0003]}")
    text = text.replace("objects: [navel_orange]\npolicies", "objects: [navel_orange, plum_tomato]\npolicies")
    memo: Memo = {}
    trials = 0
    for t in iter_trials(load_text(text)):
        assert json.loads(spec_json(t, memo)) == json.loads(json.dumps(t.to_dict(), default=str))
        trials += 1
    assert trials == 28
