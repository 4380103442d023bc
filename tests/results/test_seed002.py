"""results.seed002: the paper's tables from trial records, beside the reference."""

from __future__ import annotations

from pathlib import Path

import yaml

from results.records import TrialRecord
from results.seed002 import paper_tables

REFERENCE = Path(__file__).resolve().parents[2] / "campaigns" / "reference" / "seed002_drl_hand.yaml"


def _rec(i: int, policy: str, block: str, obj: str = "sphere", condition: str = "-",
         success: bool = False, **extras: float) -> TrialRecord:
    return TrialRecord(key=f"k{i}", policy=policy, object=obj, block=block, condition=condition,
                       success=success, extras=extras)


def test_tables_put_our_figures_beside_the_papers() -> None:
    ref = yaml.safe_load(REFERENCE.read_text())
    records = [
        _rec(1, "trpo_b40k_s0", "batch_size", episode_return=10.0),
        _rec(2, "trpo_b40k_s1", "batch_size", episode_return=20.0),
        _rec(3, "trpo_sphere", "generalization", "cuboid", success=True),
        _rec(4, "trpo_sphere", "generalization", "cuboid", success=False),
        _rec(5, "trpo_multi", "generalization", "coin", success=True),
        _rec(6, "trpo_density3", "density", condition="density_scale=2.5", episode_return=3.0,
             mean_grip_force_n=4.5),
        _rec(7, "trpo_noise_touch", "noise", condition="sensor_noise=1.0", episode_return=-2.0),
    ]
    md = paper_tables(records, ref)
    assert "| 40000 | 15.000 +- 7.071 | 2 | 169.499 +- 96.98 |" in md
    assert "| 60000 | – | 0 | 332.57 +- 21.04 |" in md  # not run: shown as missing, never as 0
    assert "| cuboid | 0.50 (n=2) | 0.92 | – | 1.00 |" in md
    assert "| coin | – | 0.46 | 1.00 (n=1) | 0.47 |" in md
    assert "| trpo_density3 | 3.000 |" in md and "| trpo_density3 | 4.500 |" in md
    assert "| trpo_noise_touch | -2.000 |" in md
    assert md.count("Paper: ") == 5
