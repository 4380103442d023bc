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
