"""Station campaigns through the real commands: `graspcamp run`, `station attach`, `status`, `report`.

Every process is real: the emulator, each `graspcamp run` and the operator's
`graspcamp station attach` (driven through its standard input) join the
session's Ray node, which offers ``station:test-arm``.
"""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import TEST_STATION
from tests.orchestrator.test_stations_campaign import Emulated
from tests.workers.stations.harness import ConsoleThread

pytestmark = pytest.mark.slow

GRASPCAMP = [sys.executable, "-m", "orchestrator.cli"]
RUN_TIMEOUT_S = 90


def write_spec(path: Path, name: str, blocks: str) -> Path:
    path.write_text(
        f"name: {name}\nseed: 5\nbackend: sim\nobjects: [navel_orange, beef_tomato]\n"
        "policies:\n  secretgrip:\n    type: noop-v1\n  simhold:\n    type: noop-v1\n"
        f"blocks:\n{blocks}"
        "success:\n  min_prehensile: 3.0\n  min_quality: 3.0\n"
        "sim:\n  duration_s: 1.0\n"
    )
    return path


HW_BLOCK = (
    "  - name: hw\n    policies: [secretgrip]\n    objects: [beef_tomato]\n    trials: 2\n"
    f"    backend: station:{TEST_STATION}\n"
)
SIM_BLOCK = "  - name: insim\n    policies: [simhold]\n    objects: [navel_orange]\n    trials: 2\n"


@pytest.fixture
def cluster(ray_local: None, graspcamp_home: Path) -> Iterator[dict[str, Any]]:
    """The session Ray's address, an emulated station and its agent; env for subprocesses."""
    import ray

    station = Emulated()
    env = {**os.environ, "GRASPCAMP_HOME": str(graspcamp_home), "COLUMNS": "400"}
    yield {"address": ray.get_runtime_context().gcs_address, "env": env, "station": station}
    station.close()


def start(args: list[str], env: dict[str, str], stdin: Path | None = None) -> subprocess.Popen[str]:
    """Start a graspcamp command; ``stdin`` is a file of scripted answers."""
    with open(stdin or os.devnull) as answers:
        return subprocess.Popen(
            GRASPCAMP + args, env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            stdin=answers,
        )  # fmt: skip


def finish(proc: subprocess.Popen[str]) -> str:
    try:
        out, _ = proc.communicate(timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        raise AssertionError(f"{proc.args!r} did not finish:\n{out}") from None
    assert proc.returncode == 0, f"{proc.args!r} exited {proc.returncode}:\n{out}"
    return out


def wait_until(predicate: Any, what: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.1)


def test_station_trials_wait_for_the_operator_while_sim_goes_on(
    cluster: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from orchestrator.cli.main import main
    from orchestrator.store.sqlite import Store

    spec = write_spec(tmp_path / "mixed.yaml", "mixed", SIM_BLOCK + HW_BLOCK)
    run = start(["run", str(spec), "--ray-address", cluster["address"], "--quiet", "--no-report"], cluster["env"])
    with Store() as store:
        def held() -> bool:
            if store.find_campaign("mixed") is None:
                return False
            rows = store.trial_rows("mixed")
            sim_done = all(r["state"] == "done" for r in rows if r["block"] == "insim")
            return sim_done and "no operator attached" in (store.campaign("mixed").note or "")

        wait_until(held, "the sim trials to finish while the station trials wait")
        assert all(r["state"] != "done" for r in store.trial_rows("mixed") if r["block"] == "hw")
        with pytest.raises(SystemExit):
            main(["status", "mixed"])
        assert f"no operator attached to station '{TEST_STATION}'" in capsys.readouterr().out

        answers = tmp_path / "answers.txt"
        answers.write_text("y\n3.5\n4\nclean lift\ny\n2\n3\n\n")
        console = start(
            ["station", "attach", TEST_STATION, "--ray-address", cluster["address"], "--trials", "2",
             "--operator", "ben"],
            cluster["env"], stdin=answers,
        )  # fmt: skip
        transcript = finish(console)
        finish(run)
        rows = {r["key"]: r for r in store.trial_rows("mixed")}
    assert [r["state"] for r in rows.values()] == ["done"] * 4
    hw = [r for r in rows.values() if r["block"] == "hw"]
    assert sorted((r["prehensile_score"], r["quality_score"]) for r in hw) == [(2.0, 3.0), (3.5, 4.0)]
    assert sorted(r["success"] for r in hw) == [False, True]
    # The blinded console never named the policy, its block, or what it was trained on.
    assert transcript.count("Policy: (blinded)") == 2
    assert "secretgrip" not in transcript and "noop" not in transcript and "hw" not in transcript.split()
    assert "Place: beef_tomato" in transcript and "2 trials scored" in transcript

    # The report shows the operator's scores; a correction changes it and keeps the history.
    def hw_cell() -> dict[str, Any]:
        with pytest.raises(SystemExit):
            main(["report", "mixed", "--format", "json"])
        report = json.loads(capsys.readouterr().out)
        (cell,) = [c for c in report["cells"] if c["policy"] == "secretgrip"]
        return cell

    cell = hw_cell()
    assert (cell["n"], cell["successes"]) == (2, 1)
    assert cell["prehensile_mean"] == pytest.approx(2.75) and cell["quality_mean"] == pytest.approx(3.5)
    low = next(r["key"] for r in hw if r["prehensile_score"] == 2.0)
    with pytest.raises(SystemExit):
        main(["trial", "rescore", low, "--prehensile", "3", "--note", "re-watched the video", "--by", "cy"])
    assert "original" in capsys.readouterr().out
    cell = hw_cell()
    assert (cell["successes"], cell["prehensile_mean"]) == (2, pytest.approx(3.25))


def test_two_concurrent_campaigns_never_share_the_station(
    cluster: dict[str, Any], tmp_path: Path
) -> None:
    from orchestrator.store.sqlite import Store

    specs = [write_spec(tmp_path / f"{n}.yaml", n, HW_BLOCK) for n in ("excl-a", "excl-b")]
    console = ConsoleThread(TEST_STATION, ["y", "4", "4", ""] * 4, max_trials=4)
    runs = [
        start(["run", str(s), "--ray-address", cluster["address"], "--quiet", "--no-report"], cluster["env"])
        for s in specs
    ]
    try:
        for proc in runs:
            finish(proc)
    except AssertionError:
        print(console.io.transcript, cluster["station"].emulator.history())
        raise
    console.join()

    with Store() as store:
        rows = [r for name in ("excl-a", "excl-b") for r in store.trial_rows(name)]
        timed = sorted(
            (store.trial(r["key"])["started_at"], store.trial(r["key"])["wall_s"]) for r in rows
        )
    assert len(rows) == 4 and all(r["state"] == "done" and r["attempts"] == 1 for r in rows)
    # Trial tasks (as the workers timed them) never overlapped across the two campaigns ...
    for (start_a, wall_a), (start_b, _) in itertools.pairwise(timed):
        assert start_a + wall_a <= start_b
    # ... so the robot never saw a client wait for its lease, and ran each trial once.
    history = cluster["station"].emulator.history()
    assert history["busy_refusals"] == 0
    runs_seen = history["runs"]
    assert sorted(r["key"] for r in runs_seen) == sorted(r["key"] for r in rows)
    spans = sorted((r["reset_at"], r["finished_at"]) for r in runs_seen)
    assert all(a_end <= b_start for (_, a_end), (b_start, _) in itertools.pairwise(spans))


def test_attach_without_a_cluster_is_one_clear_line() -> None:
    import socket

    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    out = subprocess.run(
        [*GRASPCAMP, "station", "attach", "arm1", "--ray-address", f"127.0.0.1:{port}"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert out.returncode == 2
    assert out.stderr.startswith(f"error: no Ray cluster answers at 127.0.0.1:{port}")
    assert "Traceback" not in out.stderr
