"""Expansion: counts, trained_on resolution, training jobs, keys and seeds, properties."""

from __future__ import annotations

import math
import pickle
import random
from collections import Counter
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchestrator.campaign.expand import Expansion, expand
from orchestrator.campaign.plan import Plan
from orchestrator.campaign.spec import CampaignSpec, load, load_text

ROOT = Path(__file__).resolve().parents[2]
CAMPAIGNS = ROOT / "campaigns"
PRODUCE = [
    "aubergine",
    "bell_pepper",
    "lettuce",
    "navel_orange",
    "beef_tomato",
    "tangerine",
    "plum_tomato",
]
TRAINED = ["aubergine", "bell_pepper", "lettuce", "navel_orange", "beef_tomato"]


def _lfd() -> Expansion:
    return expand(load(CAMPAIGNS / "lfd_food.yaml"))


def _keys(e: Expansion, block: str | None = None) -> list[str]:
    return [t.key for t in e.trials if block is None or t.block == block]


# ----------------------------------------------------------------------------- seed 000


def test_lfd_food_is_seed_000s_2370_grasps() -> None:
    e = _lfd()
    assert e.total == 2370
    assert e.blocks == {"tailored": 840, "baselines": 630, "transfer": 900}
    per_policy = Counter((t.block, t.policy) for t in e.trials)
    for p in ("svr", "svr_w", "svr_wh", "svr_wht"):
        assert per_policy["tailored", p] == 7 * 30
    for p in ("misimi2018", "impedance_gentle", "impedance_strong"):
        assert per_policy["baselines", p] == 7 * 30
    assert per_policy["transfer", "svr_wht"] == 5 * 6 * 30
    assert {t.index for t in e.trials} == set(range(30))


def test_smaller_produce_use_the_policies_of_their_larger_kin() -> None:
    e = _lfd()
    tailored = {(t.policy, t.object): t for t in e.trials if t.block == "tailored" and t.index == 0}
    for p in ("svr", "svr_wht"):
        assert tailored[p, "tangerine"].trained_on == "navel_orange"
        assert tailored[p, "plum_tomato"].trained_on == "beef_tomato"
        assert tailored[p, "tangerine"].training_key == tailored[p, "navel_orange"].training_key
        assert tailored[p, "lettuce"].trained_on == "lettuce"
    baselines = [t for t in e.trials if t.block == "baselines"]
    assert {
        t.trained_on for t in baselines if t.policy == "misimi2018" and t.object == "tangerine"
    } == {"navel_orange"}
    pooled = {t.training_key for t in baselines if t.policy == "impedance_gentle"}
    assert len(pooled) == 1 and {
        t.trained_on for t in baselines if t.policy == "impedance_gentle"
    } == {None}


def test_transfer_tries_every_trained_policy_on_every_other_produce() -> None:
    e = _lfd()
    pairs = {(t.trained_on, t.object) for t in e.trials if t.block == "transfer"}
    assert pairs == {(a, b) for a in TRAINED for b in PRODUCE if a != b}
    # the transfer block reuses the tailored fits: same trained_on, same artifact
    fit = {
        t.trained_on: t.training_key
        for t in e.trials
        if t.block == "tailored" and t.policy == "svr_wht"
    }
    assert all(t.training_key == fit[t.trained_on] for t in e.trials if t.block == "transfer")


def test_lfd_food_training_jobs() -> None:
    e = _lfd()
    jobs = {j.key: j for j in e.jobs}
    demos = [j for j in e.jobs if j.kind == "demonstrations"]
    fits = [j for j in e.jobs if j.kind == "fit"]
    assert Counter((j.params["source"]) for j in demos) == {"haptic": 5, "non_haptic": 5}
    assert {j.object for j in demos} == set(TRAINED)
    assert all(j.params["count"] == 50 and j.params["min_rating"] == 3.0 for j in demos)
    assert set(demos[0].params) == {
        "source",
        "count",
        "min_rating",
        "object_overrides",
        "randomization",
        "sim",
    }
    assert len(fits) == 4 * 5 + 5 + 2
    for fit in fits:
        assert set(fit.params) == {"policy_params", "train"}
        deps = [jobs[k] for k in fit.depends_on]
        assert all(d.kind == "demonstrations" for d in deps)
        assert [d.object for d in deps] == sorted(str(d.object) for d in deps)
        source = "non_haptic" if fit.policy_type == "misimi2018-v1" else "haptic"
        assert {d.params["source"] for d in deps} == {source}
        if str(fit.policy_type).startswith("impedance"):
            assert fit.object is None and [d.object for d in deps] == sorted(TRAINED)
        else:
            assert [d.object for d in deps] == [fit.object]
    # every job comes after the jobs it depends on; every trial's fit is a job
    seen: set[str] = set()
    for job in e.jobs:
        assert set(job.depends_on) <= seen
        seen.add(job.key)
    assert {t.training_key for t in e.trials} <= seen


def test_training_keys_are_content_only_so_campaigns_share_artifacts() -> None:
    text = (CAMPAIGNS / "lfd_food.yaml").read_text()
    a = expand(load_text(text))
    b = expand(load_text(text.replace("name: lfd_food", "name: lfd_food_again")))
    assert [j.key for j in a.jobs] == [j.key for j in b.jobs]
    assert not set(_keys(a)) & set(_keys(b))
    c = expand(load_text(text.replace("demonstrations: 50", "demonstrations: 40")))
    assert not {j.key for j in a.jobs} & {j.key for j in c.jobs}


# ----------------------------------------------------------------------------- keys, seeds


def test_same_spec_same_keys_and_seeds_in_the_same_order() -> None:
    a, b = _lfd(), _lfd()
    assert [(t.key, t.seed) for t in a.trials] == [(t.key, t.seed) for t in b.trials]
    assert len(set(_keys(a))) == a.total
    assert all(0 <= t.seed < 2**63 for t in a.trials)


def test_policies_share_seeds_per_scene_so_comparisons_are_paired() -> None:
    e = _lfd()
    by_scene: dict[tuple[str, str, int], set[int]] = {}
    for t in e.trials:
        by_scene.setdefault((t.object, t.condition_label, t.index), set()).add(t.seed)
    # One seed per (object, condition, index), whichever policy, block or training.
    assert all(len(seeds) == 1 for seeds in by_scene.values())
    assert len({s for seeds in by_scene.values() for s in seeds}) == len(by_scene)
    svr = {(t.object, t.index): t.seed for t in e.trials if t.policy == "svr_wht" and t.block == "tailored"}
    misimi = {(t.object, t.index): t.seed for t in e.trials if t.policy == "misimi2018"}
    assert svr == misimi


def test_editing_one_block_rekeys_only_that_block() -> None:
    text = (CAMPAIGNS / "lfd_food.yaml").read_text()
    base = _lfd()
    baselines = (
        "    policies: [misimi2018, impedance_gentle, impedance_strong]\n    objects: *produce\n"
    )
    more = expand(
        load_text(text.replace(baselines + "    trials: 30", baselines + "    trials: 31"))
    )
    assert more.blocks["baselines"] == 7 * 3 * 31
    for block in ("tailored", "transfer"):
        assert _keys(more, block) == _keys(base, block)
    # raising `trials` keeps every existing trial (key and seed) and adds new ones
    assert set(_keys(base, "baselines")) < set(_keys(more, "baselines"))
    fewer = expand(
        load_text(
            text.replace(
                baselines,
                "    policies: [misimi2018, impedance_gentle]\n    objects: *produce\n",
            )
        )
    )
    assert _keys(fewer, "tailored") == _keys(base, "tailored")
    assert set(_keys(fewer, "baselines")) < set(_keys(base, "baselines"))


def test_what_affects_a_trial_changes_its_key() -> None:
    text = (CAMPAIGNS / "quickstart.yaml").read_text()
    base = expand(load_text(text))
    reseeded = expand(load_text(text.replace("seed: 7", "seed: 8")))
    assert not set(_keys(base)) & set(_keys(reseeded))
    heavier = expand(
        load_text(text.replace("  beef_tomato:\n", "  beef_tomato: {mass_kg: 0.3}\n", 1))
    )
    changed = {t.key for t in base.trials} - {t.key for t in heavier.trials}
    # beef tomato trials, and trials of policies trained on it (its demonstrations changed)
    assert {(t.object, t.trained_on) for t in base.trials if t.key in changed} >= {
        ("beef_tomato", "beef_tomato"),
        ("navel_orange", "beef_tomato"),
    }
    untouched = [
        t for t in base.trials if t.object == "navel_orange" and t.trained_on == "navel_orange"
    ]
    assert untouched and all(t.key not in changed for t in untouched)
    noisier = expand(load_text(text.replace("  pose_jitter_m: 0.005", "  pose_jitter_m: 0.01")))
    assert not set(_keys(base)) & set(_keys(noisier))


def test_described_differently_same_trials() -> None:
    text = (CAMPAIGNS / "quickstart.yaml").read_text()
    a = expand(load_text(text))
    b = expand(load_text(text.replace("description: SVR-WHT", "description: Now SVR-WHT")))
    assert a.spec_hash != b.spec_hash and _keys(a) == _keys(b)


def test_trials_carry_what_a_worker_needs_and_pickle() -> None:
    t = _lfd().trials[0]
    assert t.campaign == "lfd_food" and t.policy_type == "svr-v1" and t.backend == "sim"
    assert t.success == {"min_prehensile": 4.0, "min_quality": 0.0}
    assert t.sim == {"duration_s": 8.0, "timestep_s": 0.002, "control_hz": 50.0}
    assert t.logging == {"enabled": True, "rate_hz": 50.0}
    assert t.randomization["size_variation"] == 0.05 and t.randomization["density_scale"] == [
        1.0,
        1.0,
    ]
    assert t.operator == {}
    assert pickle.loads(pickle.dumps(t)) == t


# ----------------------------------------------------------------------------- conditions


CONDITIONS = """\
name: cond
seed: 5
objects: [sphere, cuboid]
backend: "null"
policies:
  noop: {type: noop-v1}
blocks:
  - name: grid
    policies: [noop]
    objects: [sphere]
    trials: 2
    conditions:
      cartesian: {speed: [1, 2], approach: [D1, D2, D3]}
      zip: {sensor_noise: [0.0, 0.5], label: [quiet, loud]}
      exclude: [{approach: D2, speed: 2.0}, {label: loud, approach: D3}]
  - name: station
    policies: [noop]
    trials: 1
    backend: station:arm1
    randomization: {pose_jitter_m: 0.02}
"""


def test_conditions_cross_zip_and_exclude_in_sorted_axis_order() -> None:
    e = expand(load_text(CONDITIONS))
    cells = [c for c in e.cells if c.block == "grid"]
    # 3 approaches x 2 speeds x 2 zip rows = 12, minus 2 (D2/2) and 2 (D3/loud) = 8
    assert len(cells) == 8 and e.blocks["grid"] == 16
    labels = [c.condition_label for c in cells]
    assert labels[0] == "approach=D1,label=quiet,sensor_noise=0.0,speed=1"
    assert "approach=D2,label=quiet,sensor_noise=0.0,speed=2" not in labels
    assert not any("D3" in lab and "loud" in lab for lab in labels)
    loud = next(t for t in e.trials if t.condition.get("label") == "loud")
    assert loud.randomization["sensor_noise"] == [0.5, 0.5]
    assert all(t.backend == "null" for t in e.trials if t.block == "grid")


def test_block_backend_and_randomization_overrides() -> None:
    e = expand(load_text(CONDITIONS))
    station = [t for t in e.trials if t.block == "station"]
    assert [t.object for t in station] == ["cuboid", "sphere"]  # default: campaign objects, sorted
    assert all(t.backend == "station:arm1" and t.station == "arm1" for t in station)
    assert all(t.operator == {"blinded": True} for t in station)
    assert all(t.randomization["pose_jitter_m"] == 0.02 for t in station)
    unblinded = expand(load_text(CONDITIONS + "operator: {blinded: false}\n"))
    assert _keys(unblinded, "grid") == _keys(e, "grid")
    assert not set(_keys(unblinded, "station")) & set(_keys(e, "station"))


def test_sketch_campaigns_expand_with_their_papers_counts() -> None:
    counts = {
        p.stem: expand(load(p)).blocks
        for p in CAMPAIGNS.glob("seed00*.yaml")
        if not p.stem.endswith("_reference")  # the papers' figures, not campaigns
    }
    assert counts["seed004_touch_primitives"]["handover"] == 22 * 29 * 3 == 1914
    assert counts["seed001_rlmp"] == {"rl": (3 + 3 + 1 + 2) * 4 * 20, "fig8": 12 * 4 * 5}
    assert counts["seed002_drl_hand"]["generalization"] == 2 * 7 * 125
    # Table 3: three policies (two SAC models and the random floor) x 2 trial sets x 100;
    # Table 4: the augmented model and the floor on udon, champon, soba, 50 grasps each.
    assert counts["seed003_spaghetti"] == {"evaluation": 3 * 2 * 100, "generalization": 2 * 3 * 50}


def test_quickstart_is_small_with_a_two_by_two_transfer() -> None:
    e = expand(load(CAMPAIGNS / "quickstart.yaml"))
    assert e.total == 40 and len(e.jobs) == 6
    assert {t.policy_type for t in e.trials} >= {
        "impedance-gentle-v1",
        "impedance-strong-v1",
        "svr-wht-v1",
    }
    matrix = {(t.trained_on, t.object) for t in e.trials if t.policy == "svr_wht"}
    assert len(matrix) == 4


def test_hundred_thousand_trials_expand_with_unique_keys() -> None:
    axes = ", ".join(f"c{i}" for i in range(10))
    spec = load_text(f"""\
name: big
seed: 1
objects: [sphere, cuboid, ellipsoid, cylinder, can]
policies: {{a: {{type: noop-v1}}, b: {{type: noop-v1}}}}
blocks:
  - name: big
    policies: [a, b]
    trials: 100
    conditions: {{cartesian: {{noise: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9], approach: [{axes}]}}}}
""")
    assert Plan(spec).cell_count() == 100_000
    e = expand(spec)
    assert e.total == 100_000 and len(set(_keys(e))) == 100_000


# ----------------------------------------------------------------------------- properties

OBJECT_POOL = ["navel_orange", "beef_tomato", "lettuce", "sphere", "cuboid"]
TYPES = {"noop": "noop-v1", "svr": "svr-wht-v1", "gentle": "impedance-gentle-v1"}
AXES = ["approach", "speed", "height"]


@st.composite
def campaigns(draw: st.DrawFn) -> tuple[dict[str, Any], dict[str, int]]:
    """A random valid campaign and, computed independently, its trials per block."""
    objects = draw(st.lists(st.sampled_from(OBJECT_POOL), min_size=1, max_size=4, unique=True))
    names = draw(st.lists(st.sampled_from(sorted(TYPES)), min_size=1, max_size=3, unique=True))
    policies: dict[str, Any] = {}
    for name in names:
        policies[name] = {"type": TYPES[name], "params": {"gain": draw(st.integers(0, 3))}}
        if name != "noop":
            policies[name]["train"] = {
                "demonstrations": draw(st.integers(1, 5)),
                "objects": objects,
            }
    blocks, expected = [], {}
    for i in range(draw(st.integers(1, 3))):
        tested = draw(st.lists(st.sampled_from(objects), min_size=1, unique=True))
        used = draw(st.lists(st.sampled_from(names), min_size=1, unique=True))
        transfer = used == ["svr"] and len(objects) != 1 and draw(st.booleans())
        trials = draw(st.integers(1, 4))
        block: dict[str, Any] = {
            "name": f"b{i}",
            "policies": used,
            "objects": tested,
            "trials": trials,
        }
        n_pairs = (
            len(objects) * len(tested) - len(set(objects) & set(tested))
            if transfer
            else len(tested)
        )
        if transfer:
            block["trained_on"] = "transfer"
        n_cond = 1
        axes = draw(st.lists(st.sampled_from(AXES), max_size=2, unique=True))
        if axes:
            cartesian = {
                a: draw(st.lists(st.integers(0, 5), min_size=1, max_size=3, unique=True))
                for a in axes
            }
            combos = math.prod(len(v) for v in cartesian.values())
            block["conditions"] = {"cartesian": cartesian}
            if combos > 1 and draw(st.booleans()):
                block["conditions"]["exclude"] = [{a: v[0] for a, v in cartesian.items()}]
                combos -= 1
            n_cond = combos
        if n_pairs == 0:
            continue
        blocks.append(block)
        expected[block["name"]] = len(used) * n_pairs * n_cond * trials
    if not blocks:
        blocks.append({"name": "fallback", "policies": [names[0]], "objects": objects, "trials": 1})
        expected["fallback"] = len(objects)
    data = {
        "name": "prop",
        "seed": draw(st.integers(0, 2**32)),
        "objects": objects,
        "policies": policies,
        "blocks": blocks,
        "backend": "null",
    }  # dumped quoted
    return data, expected


def _shuffled(value: Any, rng: random.Random) -> Any:
    """The same data with every mapping's key order shuffled (lists keep their order)."""
    if isinstance(value, dict):
        items = list(value.items())
        rng.shuffle(items)
        return {k: _shuffled(v, rng) for k, v in items}
    if isinstance(value, list):
        return [_shuffled(v, rng) for v in value]
    return value


def _load(data: dict[str, Any]) -> CampaignSpec:
    return load_text(yaml.safe_dump(data, sort_keys=False), "<hypothesis>")


PROPERTY = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(campaigns())
def test_counts_multiply_as_the_spec_says_and_keys_are_unique(
    case: tuple[dict[str, Any], dict[str, int]],
) -> None:
    data, expected = case
    e = expand(_load(data))
    assert e.blocks == expected
    assert e.total == sum(expected.values()) == sum(c.trials for c in e.cells)
    assert len(set(_keys(e))) == e.total
    assert all(t.training_key in {j.key for j in e.jobs} for t in e.trials if t.training_key)


@PROPERTY
@given(campaigns(), st.randoms(use_true_random=False))
def test_expansion_is_stable_under_reordering_of_yaml_mappings(
    case: tuple[dict[str, Any], dict[str, int]], rng: random.Random
) -> None:
    data, _ = case
    a, b = expand(_load(data)), expand(_load(_shuffled(data, rng)))
    assert a.spec_hash == b.spec_hash
    assert [(t.key, t.seed) for t in a.trials] == [(t.key, t.seed) for t in b.trials]
    assert [j.key for j in a.jobs] == [j.key for j in b.jobs]


@PROPERTY
@given(campaigns(), st.data())
def test_changing_one_blocks_trials_rekeys_no_other_block(
    case: tuple[dict[str, Any], dict[str, int]], data: st.DataObject
) -> None:
    spec, _ = case
    before = expand(_load(spec))
    k = data.draw(st.integers(0, len(spec["blocks"]) - 1))
    spec["blocks"][k]["trials"] += data.draw(st.integers(1, 3))
    after = expand(_load(spec))
    edited = spec["blocks"][k]["name"]
    for block in before.blocks:
        if block != edited:
            assert _keys(after, block) == _keys(before, block)
    assert set(_keys(before, edited)) < set(_keys(after, edited))


def test_axes_named_like_sim_settings_set_them_per_trial() -> None:
    spec = load_text(
        CONDITIONS.replace(
            "    backend: station:arm1\n",
            "    backend: station:arm1\n    conditions: {cartesian: {duration_s: [4.0, 6.0]}}\n",
        )
        + "sim: {max_lin_speed: 0.2}\n"
    )
    station = [t for t in expand(spec).trials if t.block == "station"]
    assert sorted({t.sim["duration_s"] for t in station}) == [4.0, 6.0]
    assert all(t.sim["max_lin_speed"] == 0.2 and "reward" not in t.sim for t in station)
    grid = [t for t in expand(spec).trials if t.block == "grid"]
    assert all(t.sim["duration_s"] == 8.0 for t in grid)
