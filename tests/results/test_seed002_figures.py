"""Seed 002's tables and Fig. 2 in a report: the reference's sections checked, the scatter drawn."""

from __future__ import annotations

from pathlib import Path

from results.learning import TrainingRun
from results.records import TrialRecord
from results.reference_file import load_reference
from results.report import build_report
from results.report_render import render_files, render_markdown

REFERENCE = Path(__file__).resolve().parents[2] / "campaigns" / "reference" / "seed002_drl_hand.yaml"


def _rec(i: int, policy: str, block: str, obj: str = "sphere", condition: str = "-",
         success: bool = False, **extras: float) -> TrialRecord:
    return TrialRecord(key=f"k{i}", policy=policy, object=obj, block=block, condition=condition,
                       success=success, prehensile_score=4.0 if success else 0.0, quality_score=4.0,
                       extras=extras)


def test_table_1_2_and_fig_2_stand_beside_the_papers() -> None:
    records = [_rec(i, "trpo_sphere", "generalization", "cuboid", success=i % 2 == 0) for i in range(8)]
    records += [_rec(10 + i, "trpo_multi", "generalization", "can", success=False) for i in range(8)]
    i = 100
    for noise in (0.0, 1.0, 2.0):
        for k in range(4):
            records.append(_rec(i, "trpo_noise", "noise", condition=f"sensor_noise={noise}",
                                episode_return=-5.0 - noise + 0.1 * k))
            records.append(_rec(i + 1, "trpo_noise_touch", "noise", condition=f"sensor_noise={noise}",
                                episode_return=-3.0 - noise + 0.1 * k))
            i += 2
    for density in (2.0, 2.5, 3.0):
        for k in range(3):
            for policy, force in (("trpo_density2", 1.0), ("trpo_density3", 2.0)):
                records.append(_rec(i, policy, "density", condition=f"density_scale={density}",
                                    episode_return=-4.0 + k, mean_grip_force_n=force + 0.1 * k))
                i += 1
    runs = [TrainingRun(f"trpo_b40k_s{s}", f"job{s}", s, ({"step": 1, "mean_return": 10.0 * (s + 1)},))
            for s in range(3)]
    report = build_report("seed002_drl_hand", records, reference=load_reference(REFERENCE), training_runs=runs)
    assert report.reference is not None
    got = {c.finding.id: c for c in report.reference.checked}
    # Table 1: mean +- std over the three training seeds' final returns, other units: shown, not judged.
    assert got["b40k"].ours.estimate == 20.0 and got["b40k"].ours.sd == 10.0
    assert got["b40k"].verdict == "not comparable" and got["b60k"].ours.estimate is None
    # Table 2: 4 / 8 on the cuboid; its Wilson interval (22-78%) excludes the paper's 0.92.
    assert got["sphere_on_cuboid"].ours.estimate == 0.5 and got["sphere_on_cuboid"].verdict == "not reproduced"
    assert got["multi_on_can"].verdict == "reproduced"  # 0 / 8 against the paper's 0.06
    assert got["sphere_on_coin"].verdict == "not comparable"  # not run in these records
    # Fig. 2b / 2c: touch and the wider density range come out on the paper's side.
    assert got["density_force"].verdict == "reproduced"
    assert all(got[f"touch_noise_{n}"].verdict == "reproduced" for n in (0, 1, 2))
    md = render_markdown(report, {"reference.png": "reference.png"})
    assert "### Table 1: average episode return" in md and "“40k 169.499 +/- 96.98” (line 43)" in md
    assert "| trpo_noise_touch | -2.850 (4) | -3.850 (4) | -4.850 (4) |" in md
    assert "![The paper's figures drawn from our trials" in md
    files = render_files(report)
    assert files["reference.png"][:4] == b"\x89PNG"
