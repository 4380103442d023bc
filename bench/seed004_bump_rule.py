"""Seed 004's bump rule on held-out contacts: is the reject threshold picked on one set right on another?

    python -m bench.seed004_bump_rule --out bench/out/seed004_bumps [--hyperextension 0.3]

The rule (``touch-primitives-v1``'s ``reject_dps``) calls a contact a tap from above
when a flexion rate read at the spike exceeds a threshold. Every episode here runs
with the rule off (a threshold no reading reaches), so each detected contact's
evidence is recorded:

- ``mean4``: the four fingers' mean flexion rate (the rule the campaigns use);
- ``peak_imu``: the flexion rate of the IMU whose spike revealed the contact (the
  paper's reading: "the z-axis reading from the gyroscope was positive and above").

Two disjoint sets of handovers (other objects, other zones, another seed) and taps
(other tools, another seed): the threshold of each rule is picked on the
calibration set (fewest errors, midway between neighbouring readings), then
counted on the held-out set, beside the campaigns' fixed ``--threshold``. A tap
the detector does not see counts as rejected (no grasp runs), as in a campaign.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

SETS: dict[str, dict[str, Any]] = {
    "calibration": {
        "objects": ["tennis_ball", "mug", "bottle", "pen", "cell_phone"],
        "zones": ["D1", "D4", "D7", "D11", "D13", "I3", "I5", "P3", "P5", "P7"], "seed": 0,
        "tools": ["wrench", "bottle"], "tap_seeds": [0, 1],
    },
    "held_out": {
        "objects": ["hammer", "screwdriver", "can", "teddy_bear", "stapler", "computer_mouse"],
        "zones": ["D2", "D5", "D8", "D10", "I1", "I6", "I8", "P1", "P6", "P8"], "seed": 1,
        "tools": ["hammer", "screwdriver", "pliers", "torch"], "tap_seeds": [2],
    },
}
TAPS = ("B1", "B2", "B3", "B4", "B5")


def episode(job: tuple[str, str, str, str, int, float]) -> dict[str, Any]:
    """One handover or tap with the bump rule off; the contact's evidence, if one was detected."""
    import numpy as np

    from workers.policies.context import PolicyContext
    from workers.policies.touch_primitives import touch_close
    from workers.sim.catalog import get_object
    from workers.sim.soft_hand.episode import run_bump, run_handover
    from workers.sim.soft_hand.hand import SoftHandParams
    from workers.sim.soft_hand.scene import SoftHandScene
    from workers.sim.soft_hand.zones import zone

    set_name, kind, obj, contact, seed, hyperextension = job
    policy = touch_close({"reject_dps": 1e9}, None)
    policy.reset(PolicyContext(spec=None, object=obj, dt=1 / 60))
    scene = SoftHandScene(get_object(obj), SoftHandParams(hyperextension=hyperextension))
    run = run_bump if kind == "tap" else run_handover
    # The evidence is read at the contact: a short hold is enough.
    rec = run(scene, zone(contact), policy, np.random.default_rng(seed), {"hold_s": 0.5, "after_hit_s": 0.1})
    d = rec.decision
    fingers = d.get("finger_flexion_dps")
    return {"set": set_name, "kind": kind, "object": obj, "contact": contact, "seed": seed,
            "detected": rec.triggered, "mean4": d.get("flexion_rate_dps"),
            "peak_imu": None if fingers is None else fingers[int(d["peak_imu"])]}


def jobs(hyperextension: float, quick: bool) -> list[tuple[str, str, str, str, int, float]]:
    out = []
    for name, s in SETS.items():
        objects, zones = (s["objects"][:2], s["zones"][:3]) if quick else (s["objects"], s["zones"])
        out += [(name, "handover", o, z, s["seed"], hyperextension) for o in objects for z in zones]
        out += [(name, "tap", t, b, k, hyperextension) for t in s["tools"][: 1 if quick else None]
                for b in TAPS for k in s["tap_seeds"]]
    return out


def errors(rows: list[dict[str, Any]], rule: str, threshold: float) -> tuple[int, int, int, int]:
    """(handovers rejected, detected handovers, taps rejected, taps) at ``threshold``."""
    hand = [r for r in rows if r["kind"] == "handover" and r["detected"]]
    taps = [r for r in rows if r["kind"] == "tap"]
    wrong = sum(r[rule] > threshold for r in hand)
    rejected = sum((not r["detected"]) or r[rule] > threshold for r in taps)
    return wrong, len(hand), rejected, len(taps)


def pick(rows: list[dict[str, Any]], rule: str) -> float:
    """The threshold with the fewest errors on ``rows``, midway between two readings."""
    values = sorted({float(r[rule]) for r in rows if r["detected"]})
    best: tuple[int, float] | None = None
    for a, b in itertools.pairwise(values):
        t = (a + b) / 2
        wrong, _, rejected, taps = errors(rows, rule, t)
        n = wrong + taps - rejected
        if best is None or n < best[0]:
            best = (n, t)
    return best[1] if best else 0.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("bench/out/seed004_bumps"))
    ap.add_argument("--hyperextension", type=float, default=0.0, help="rad the phalanges bend back")
    ap.add_argument("--threshold", type=float, default=42.0, help="the campaigns' reject_dps")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="a few episodes per set (a smoke run)")
    args = ap.parse_args()
    t0, c0 = time.perf_counter(), time.process_time()
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(episode, jobs(args.hyperextension, args.quick)))
    calib = [r for r in rows if r["set"] == "calibration"]
    held = [r for r in rows if r["set"] == "held_out"]
    lines = [f"# Seed 004 bump rule (hyperextension {args.hyperextension} rad)", "",
             "| rule | threshold (deg/s) | picked on | calibration: handovers rejected | taps rejected "
             "| held out: handovers rejected | taps rejected |", "|---|---|---|---|---|---|---|"]
    summary = []
    for rule in ("mean4", "peak_imu"):
        for threshold, how in ((pick(calib, rule), "calibration"), (args.threshold, "fixed")):
            c, h = errors(calib, rule, threshold), errors(held, rule, threshold)
            summary.append({"rule": rule, "threshold": threshold, "picked": how, "calibration": c, "held_out": h})
            lines.append(f"| {rule} | {threshold:.1f} | {how} | {c[0]}/{c[1]} | {c[2]}/{c[3]} "
                         f"| {h[0]}/{h[1]} | {h[2]}/{h[3]} |")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    lines += ["", f"{len(rows)} episodes, {wall:.0f} s wall (parent CPU {cpu:.1f} s; workers: {args.workers})."]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bump_rule.json").write_text(json.dumps({"rows": rows, "summary": summary}, indent=1))
    (args.out / "bump_rule.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
