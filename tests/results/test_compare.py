"""Pairing trial records into Wilcoxon and McNemar comparisons."""

from __future__ import annotations

import pytest
from scipy import stats

from results.compare import ComparisonSpec, compare, compare_all
from results.errors import ResultsError
from results.records import TrialRecord
from results.stats import holm
from tests.results.seed000 import BASELINES, OBJECTS, TAILORED, seed000_records


@pytest.fixture(scope="module")
def records() -> list[TrialRecord]:
    return seed000_records(errored=2)


def test_svr_wht_vs_misimi_by_object_is_seed000s_test(records: list[TrialRecord]) -> None:
    spec = ComparisonSpec.parse("svr_wht@tailored:misimi2018")
    c = compare(records, spec)
    assert [p.unit for p in c.pairs] == sorted((o,) for o in OBJECTS)
    by_object = {p.unit[0]: p for p in c.pairs}
    for i, obj in enumerate(OBJECTS):
        assert by_object[obj].a_value == TAILORED["svr_wht"][i] / 30
        assert by_object[obj].b_value == BASELINES["misimi2018"][i] / 30
        assert by_object[obj].a_n == 30  # the two errored trials are not in n
    ref = stats.wilcoxon([p.a_value for p in c.pairs], [p.b_value for p in c.pairs])
    assert c.result is not None
    assert (c.result.statistic, c.result.p_value) == (float(ref.statistic), float(ref.pvalue))
    assert round(c.result.z, 3) == 1.997 and round(c.result.p_normal, 3) == 0.046  # type: ignore[arg-type]
    assert c.as_dict() == {
        "a": "svr_wht", "b": "misimi2018", "test": "wilcoxon", "pair_by": "object",
        "n_pairs": 7, "statistic": c.result.statistic, "z": c.result.z,
        "p_value": c.result.p_value, "p_adjusted": None, "effect_size": c.result.effect_size,
    }  # fmt: skip


def test_a_policy_in_two_blocks_must_be_restricted(records: list[TrialRecord]) -> None:
    with pytest.raises(ResultsError) as info:
        compare(records, ComparisonSpec.parse("svr_wht:misimi2018"))
    message = str(info.value)
    assert "policy 'svr_wht' has trials of aubergine from 5 different cells" in message
    assert "--compare svr_wht@tailored" in message
    # The spec's `blocks:` restricts both sides.
    both = ComparisonSpec("svr_wht", "misimi2018", a_blocks=("tailored", "baselines"),
                          b_blocks=("tailored", "baselines"))  # fmt: skip
    assert compare(records, both).result.n_pairs == 7  # type: ignore[union-attr]


def test_transfer_cells_pair_by_training_object(records: list[TrialRecord]) -> None:
    # Two trained policies, paired by cell: the training object is part of the unit.
    c = compare(records, ComparisonSpec.parse("svr_wh:svr", pair_by="cell"))
    assert c.unit_fields == ("trained_on", "object", "condition")
    assert ("navel_orange", "tangerine", "-") in {p.unit for p in c.pairs}
    # Against an untrained baseline, the unit is (object, condition).
    c = compare(records, ComparisonSpec.parse("svr_wh:impedance_strong", pair_by="cell"))
    assert c.unit_fields == ("object", "condition") and len(c.pairs) == 7
    with pytest.raises(ResultsError, match="pair by cell"):
        compare(records, ComparisonSpec.parse("svr_wht@transfer:svr_wh"))


def test_unpaired_objects_are_left_out_with_a_note(records: list[TrialRecord]) -> None:
    c = compare(records, ComparisonSpec.parse("teleop:impedance_gentle"))
    assert c.result is not None and c.result.n_pairs == 5
    assert any("only impedance_gentle has trials of: plum_tomato, tangerine" in n for n in c.notes)
    assert any("cannot reach alpha" in n for n in c.result.notes)


def test_score_metrics_compare_mean_scores(records: list[TrialRecord]) -> None:
    c = compare(records, ComparisonSpec("svr_wh", "impedance_strong", metric="quality_score"))
    assert all(p.b_value < 4 for p in c.pairs) and c.result is not None and c.result.z > 0  # type: ignore[operator]
    ref = stats.wilcoxon([p.a_value for p in c.pairs], [p.b_value for p in c.pairs])
    assert c.result.p_value == float(ref.pvalue)
    with pytest.raises(ResultsError, match="McNemar compares paired successes"):
        ComparisonSpec("a", "b", test="mcnemar", metric="quality_score")


def test_mcnemar_pairs_trials_by_seed(records: list[TrialRecord]) -> None:
    c = compare(records, ComparisonSpec.parse("svr_wht@tailored:misimi2018", pair_by="trial"))
    assert c.spec.test == "mcnemar" and c.unit_fields[-1] == "seed"
    assert c.table is not None and sum(c.table) == 210
    _both, only_a, only_b, _neither = c.table
    assert c.result is not None
    assert c.result.p_value == float(stats.binomtest(only_a, only_a + only_b, 0.5).pvalue)
    # The errored trials of SVR-WHT (seeds 30, 31) have no partner.
    assert any("2 trials have no partner" in n for n in c.notes)
    assert c.as_dict()["pair_by"] == "trial"


def test_mcnemar_falls_back_to_trial_index_and_says_what_it_needs() -> None:
    def rec(i: int, policy: str, ok: bool, **kw: object) -> TrialRecord:
        return TrialRecord(key=f"{policy}{i}", policy=policy, object="o", success=ok, **kw)  # type: ignore[arg-type]

    by_index = [rec(i, "a", True, extras={"trial": i}) for i in range(6)]
    by_index += [rec(i, "b", i < 2, extras={"trial": i}) for i in range(6)]
    c = compare(by_index, ComparisonSpec("a", "b", test="mcnemar"))
    assert c.unit_fields[-1] == "trial" and c.table == (2, 4, 0, 0)
    unpaired = [rec(i, "a", True) for i in range(3)] + [rec(i, "b", False) for i in range(3)]
    with pytest.raises(ResultsError, match="seed or trial index"):
        compare(unpaired, ComparisonSpec("a", "b", test="mcnemar"))
    other_seeds = [rec(i, "a", True, seed=i) for i in range(3)] + [
        rec(i, "b", False, seed=10 + i) for i in range(3)
    ]
    with pytest.raises(ResultsError, match="same seeds"):
        compare(other_seeds, ComparisonSpec("a", "b", test="mcnemar"))
    twice = [rec(0, "a", True, seed=1), rec(1, "a", True, seed=1), rec(2, "b", True, seed=1)]
    with pytest.raises(ResultsError, match="two trials with"):
        compare(twice, ComparisonSpec("a", "b", test="mcnemar"))


def test_unknown_policies_and_blocks_get_a_did_you_mean(records: list[TrialRecord]) -> None:
    with pytest.raises(ResultsError, match="did you mean 'misimi2018'"):
        compare(records, ComparisonSpec.parse("svr_wht@tailored:misimi"))
    with pytest.raises(ResultsError, match="its blocks: tailored, transfer"):
        compare(records, ComparisonSpec.parse("svr_wht@tailor:misimi2018"))


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("svr_wht", "cannot read comparison"),
        ("a:b:c", "cannot read"),
        ("@x:b", "cannot read"),
        ("a:a", "with itself"),
    ],
)
def test_comparison_text_is_validated(text: str, problem: str) -> None:
    with pytest.raises(ResultsError, match=problem):
        ComparisonSpec.parse(text)
    with pytest.raises(ResultsError, match="did you mean 'cell'"):
        ComparisonSpec.parse("a:b", pair_by="cel")


def test_compare_all_holm_corrects_the_family(records: list[TrialRecord]) -> None:
    specs = [
        ComparisonSpec.parse("svr_wht@tailored:misimi2018"),
        ComparisonSpec.parse("svr_wh:svr"),
        ComparisonSpec.parse("impedance_strong:impedance_gentle"),
    ]
    out = compare_all(records, specs)
    raw = [c.result.p_value for c in out]  # type: ignore[union-attr]
    assert [c.p_adjusted for c in out] == holm(raw)
    assert [c.p_adjusted for c in compare_all(records, specs, correction="none")] == [None] * 3
    (single,) = compare_all(records, specs[:1])
    assert single.p_adjusted == single.result.p_value  # type: ignore[union-attr]


def test_compare_all_strict_raises_lenient_notes(records: list[TrialRecord]) -> None:
    specs = [ComparisonSpec.parse("svr_wht:misimi2018"), ComparisonSpec.parse("svr_wh:svr")]
    with pytest.raises(ResultsError):
        compare_all(records, specs, strict=True)
    failed, ran = compare_all(records, specs, strict=False)
    assert failed.result is None and failed.notes[0].startswith(
        "not run: comparison svr_wht vs misimi2018"
    )
    assert failed.as_dict()["p_value"] is None and failed.as_dict()["n_pairs"] == 0
    # The comparison that could not run is not part of the Holm family.
    assert ran.p_adjusted == ran.result.p_value  # type: ignore[union-attr]
    with pytest.raises(ResultsError, match="alpha"):
        compare_all(records, specs, alpha=1.5)


def test_mcnemar_pairs_by_trial_index_when_seeds_differ() -> None:
    from results.records import number_trials

    def rec(i: int, policy: str, ok: bool) -> TrialRecord:
        # graspcamp gives every cell its own seeds: no seed is shared across policies.
        return TrialRecord(key=f"{policy}{i}", policy=policy, object="o", success=ok,
                           seed=hash((policy, i)) % 10**6, block="x")  # fmt: skip

    records = number_trials(
        [rec(i, "a", i < 8) for i in range(10)] + [rec(i, "b", i < 3) for i in range(10)]
    )
    assert [r.trial for r in records[:3]] == [0, 1, 2] and records[10].trial == 0
    c = compare(records, ComparisonSpec("a", "b", test="mcnemar"))
    assert c.unit_fields[-1] == "trial" and c.table == (3, 5, 0, 2)
    assert any("different seeds" in n for n in c.notes)
    assert c.result is not None and c.result.p_value == float(stats.binomtest(5, 5, 0.5).pvalue)
    # An index the records already carry (a CSV trial column) is kept.
    (kept,) = number_trials([TrialRecord(key="k", policy="a", object="o", extras={"trial": 7})])
    assert kept.trial == 7


def test_a_side_of_several_variants_pools_their_trials() -> None:
    # Two training seeds per batch size (a sweep's variants), four objects, 4 trials each.
    wins = {("b40k", 0): [4, 3, 4, 2], ("b40k", 1): [2, 3, 0, 2], ("b80k", 0): [1, 0, 2, 1], ("b80k", 1): [1, 1, 0, 0]}
    records = [
        TrialRecord(f"{batch}-{seed}-{obj}-{i}", f"trpo[batch_size={batch},seed={seed}]", f"obj{obj}",
                    block="eval", seed=i, success=i < k)
        for (batch, seed), counts in wins.items() for obj, k in enumerate(counts) for i in range(4)
    ]  # fmt: skip
    seeds = ("trpo[batch_size={},seed=0]", "trpo[batch_size={},seed=1]")
    spec = ComparisonSpec("trpo[batch_size=b40k]", "trpo[batch_size=b80k]",
                          a_policies=tuple(s.format("b40k") for s in seeds),
                          b_policies=tuple(s.format("b80k") for s in seeds))  # fmt: skip
    c = compare(records, spec)
    assert [(p.a_n, p.a_value, p.b_n, p.b_value) for p in c.pairs] == [
        (8, 6 / 8, 8, 2 / 8), (8, 6 / 8, 8, 1 / 8), (8, 4 / 8, 8, 2 / 8), (8, 4 / 8, 8, 1 / 8),
    ]  # fmt: skip
    assert c.as_dict()["a_policies"] == list(spec.a_policies or ())
    with pytest.raises(ResultsError, match="no finished trials of policy 'trpo\\[batch_size=b40k\\]'"):
        compare(records, ComparisonSpec("trpo[batch_size=b40k]", "trpo[batch_size=b80k,seed=0]"))
