"""Aggregates of RL training runs across seeds: groups, IQM, stratified bootstrap, TensorBoard files."""

from __future__ import annotations

import numpy as np
import pytest

from results.learning import (
    TrainingRun,
    final_return_table,
    iqm,
    seed_group,
    stratified_bootstrap_ci,
)
from results.tensorboard import crc32c, event_file, read_scalars


def run(policy: str, seed: int, finals: list[float]) -> TrainingRun:
    points = tuple({"step": 100 * (i + 1), "at": float(i), "mean_return": v} for i, v in enumerate(finals))
    return TrainingRun(policy, f"job{seed}", seed, points)


def test_variants_differing_only_in_seed_form_one_group() -> None:
    assert seed_group("trpo[batch_size=40000,seed=1]") == "trpo[batch_size=40000]"
    assert seed_group("trpo[seed=1,batch_size=40000]") == "trpo[batch_size=40000]"
    assert seed_group("trpo[seed=1]") == "trpo" and seed_group("trpo") == "trpo"


def test_iqm_is_the_mean_of_the_middle_half() -> None:
    assert iqm(np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 100.0])) == pytest.approx(3.5)


def test_stratified_bootstrap_resamples_runs_within_each_task() -> None:
    lo, hi = stratified_bootstrap_ci([1.0, 2.0, 3.0, 4.0, 5.0], statistic=np.mean, reps=4000)
    assert 1.0 < lo < 3.0 < hi < 5.0
    # two tasks on very different scales: a resample never mixes them up
    scores = np.array([[1.0, 100.0], [1.0, 100.0], [1.0, 100.0]])
    assert stratified_bootstrap_ci(scores, statistic=np.mean) == pytest.approx((50.5, 50.5))
    assert stratified_bootstrap_ci([2.0, 2.0, 2.0]) == pytest.approx((2.0, 2.0))


def test_final_return_table_across_seeds() -> None:
    runs = [run("ppo[lr=1,seed=0]", 0, [0.0, 1.0]), run("ppo[lr=1,seed=1]", 1, [0.0, 3.0]),
            run("ppo[lr=2,seed=0]", 0, [5.0])]  # fmt: skip
    one, two = final_return_table(runs)
    assert (one["policy"], one["seeds"], one["runs"]) == ("ppo[lr=1]", [0, 1], 2)
    assert one["final_return_mean"] == 2.0 and one["final_return_std"] == pytest.approx(np.sqrt(2))
    assert one["iqm_ci"][0] >= 1.0 and one["iqm_ci"][1] <= 3.0
    assert two["final_return_std"] is None and two["iqm_ci"] is None and two["final_return_iqm"] == 5.0


def test_event_files_are_tfrecords_with_checked_crcs() -> None:
    assert crc32c(b"123456789") == 0xE3069283  # the standard CRC-32C check value
    data = event_file([{"step": 64, "at": 1.5, "mean_return": -0.5, "value_loss": 2.0}])
    assert read_scalars(data) == [(64, "rollout/ep_rew_mean", -0.5), (64, "train/value_loss", 2.0)]
    broken = bytearray(data)
    broken[-5] ^= 0xFF
    with pytest.raises(ValueError, match="CRC"):
        read_scalars(bytes(broken))


def test_periodic_evaluations_are_drawn_beside_the_training_curves() -> None:
    from results.learning import learning_curve_figure

    def points(seed: int) -> tuple[dict[str, float], ...]:
        return tuple({"step": 100 * i, "at": float(i), "mean_return": float(i + seed), "success_rate": 0.1 * i,
                      **({"eval_return": 2.0 * i, "eval_success_rate": 0.2 * i} if i % 2 == 0 else {})}
                     for i in range(1, 5))  # fmt: skip

    runs = [TrainingRun("ppo[seed=0]", "j0", 0, points(0)), TrainingRun("ppo[seed=1]", "j1", 1, points(1))]
    fig = learning_curve_figure(runs)
    returns, successes = fig.axes
    assert [line.get_label() for line in returns.get_lines()] == ["ppo (n=2)", "ppo (n=2), evaluation"]
    assert [line.get_linestyle() for line in successes.get_lines()] == ["-", "--"]
    np.testing.assert_allclose(returns.get_lines()[1].get_ydata(), [4.0, 8.0])  # both seeds' evaluations
    np.testing.assert_allclose(returns.get_lines()[0].get_ydata(), [1.5, 2.5, 3.5, 4.5])
