"""A campaign on a two-node Ray cluster on loopback survives losing a node mid-campaign."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from orchestrator.store.sqlite import Store
from tests.conftest import ROOT

TRIALS = 300


def test_node_removed_mid_campaign_every_trial_exactly_once(tmp_path: Path) -> None:
    home = tmp_path / "home"
    home.mkdir()
    proc = subprocess.run(
        [sys.executable, "-m", "tests.orchestrator.cluster_driver", str(home), str(TRIALS)],
        cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True,
        timeout=170,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    # both nodes ran trials before the worker node died, and it died mid-campaign
    assert out["worker_node"] in out["before_removal"] and len(out["before_removal"]) == 2
    assert out["done_before_removal"] < TRIALS
    summary = out["summary"]
    assert summary is not None and summary["state"] == "done"
    with Store(home / "graspcamp.sqlite") as store:
        counts = store.counts("two")
        assert counts["done"] == counts["total"] == TRIALS
        rows = store.trial_rows("two")
        assert len({r["key"] for r in rows}) == TRIALS
        # a dead worker is Ray's retry, never an application attempt
        assert {r["attempts"] for r in rows} == {1}
