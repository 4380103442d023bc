"""``graspcamp validate / expand / schema`` through the real CLI entry point."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from orchestrator.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
LFD = ROOT / "campaigns" / "lfd_food.yaml"
QUICK = ROOT / "campaigns" / "quickstart.yaml"
BAD = ROOT / "tests" / "specs" / "bad"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as info:
        main(list(argv))
    out, err = capsys.readouterr()
    code = info.value.code
    return (code if isinstance(code, int) else 1), out, err


def test_validate_prints_one_line_with_the_counts(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "validate", str(LFD))
    assert (code, err) == (0, "")
    assert out.count("\n") == 1
    assert "2370 trials" in out and "tailored 840, baselines 630, transfer 900" in out
    assert "37 training jobs" in out


def test_validate_lists_every_problem_located_then_exits_2(
    capsys: pytest.CaptureFixture[str],
) -> None:
    bad = BAD / "several_problems.yaml"
    code, out, err = run(capsys, "validate", str(bad))
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert lines[:3] == [
        f"{bad}:6:7: seed: must be >= 0, got -1",
        f"{bad}:9:55: policies.svr_wht.train.demonstrations: must be >= 1, got 0",
        f"{bad}:12:19: sim.duration_s: must be > 0.0, got 0",
    ]
    assert lines[3] == f"error: 3 problems in {bad} (nothing was written)"
    assert "Traceback" not in err


@pytest.mark.parametrize("name", ["yaml_alias_bomb", "yaml_unclosed_flow", "object_unknown"])
def test_hostile_or_broken_input_never_shows_a_traceback(
    capsys: pytest.CaptureFixture[str], name: str
) -> None:
    code, _, err = run(capsys, "expand", str(BAD / f"{name}.yaml"), "--format", "json")
    assert code == 2 and "Traceback" not in err
    assert err.startswith(f"{BAD / name}.yaml:")


def test_a_missing_file_is_a_located_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, _, err = run(capsys, "validate", str(tmp_path / "nope.yaml"))
    assert code == 2 and "nope.yaml: no such file" in err


def test_expand_json_has_exactly_the_documented_keys(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "expand", str(LFD), "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert list(doc) == ["campaign", "spec_hash", "total", "blocks", "training_jobs", "cells", "variants", "jobs"]
    assert doc["variants"]["svr"] == ["svr"]  # no sweep: each policy is its own variant
    assert len(doc["jobs"]) == 37
    assert all(list(j) == ["key", "kind", "policy_type", "object", "seed", "policies"] for j in doc["jobs"])
    assert doc["campaign"] == "lfd_food" and len(doc["spec_hash"]) == 64
    assert doc["total"] == 2370 and doc["training_jobs"] == 37
    assert doc["blocks"] == {"tailored": 840, "baselines": 630, "transfer": 900}
    assert all(
        list(c) == ["block", "policy", "trained_on", "object", "condition", "trials"]
        for c in doc["cells"]
    )
    assert sum(c["trials"] for c in doc["cells"]) == 2370
    assert {
        "block": "tailored",
        "policy": "svr",
        "trained_on": "navel_orange",
        "object": "tangerine",
        "condition": "-",
        "trials": 30,
    } in doc["cells"]


def test_expand_trials_adds_every_key_and_seed(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "expand", str(QUICK), "--format", "json", "--trials")
    doc = json.loads(out)
    assert code == 0 and list(doc)[-1] == "trials" and len(doc["trials"]) == doc["total"] == 40
    assert len({t["key"] for t in doc["trials"]}) == 40
    assert all(isinstance(t["seed"], int) for t in doc["trials"])
    again = run(capsys, "expand", str(QUICK), "--format", "json", "--trials")[1]
    assert json.loads(again) == doc


def test_expand_table_shows_cells_and_total(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "expand", str(QUICK))
    assert code == 0
    for word in ("block", "trained_on", "condition", "baselines", "beef_tomato"):
        assert word in out
    assert "total 40 trials (tailored 10, baselines 20, transfer 10); 6 training jobs" in out
    code, out, _ = run(capsys, "expand", str(QUICK), "--trials")
    assert code == 0 and len([line for line in out.splitlines() if "\t" in line]) == 41


def test_schema_is_json_schema_that_checks_specs(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "schema")
    schema = json.loads(out)
    assert code == 0 and schema["title"] == "graspcamp campaign"
    assert {"Block", "PolicyEntry", "Conditions", "Comparison"} <= set(schema["$defs"])
    assert schema["required"] == ["name", "seed", "objects", "policies", "blocks"]


def test_commands_write_nothing(
    capsys: pytest.CaptureFixture[str],
    graspcamp_home: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    run(capsys, "validate", str(LFD))
    run(capsys, "expand", str(LFD), "--format", "json")
    run(capsys, "validate", str(BAD / "block_trials_zero.yaml"))
    assert not graspcamp_home.exists() and list(tmp_path.iterdir()) == []


def test_validate_imports_no_heavy_module() -> None:
    code = (
        "import sys\n"
        "from orchestrator.cli.main import main\n"
        "try:\n"
        f"    main(['validate', {str(QUICK)!r}])\n"
        "except SystemExit:\n"
        "    pass\n"
        "heavy = ('ray', 'mujoco', 'torch', 'sklearn', 'stable_baselines3')\n"
        "heavy = [m for m in heavy if m in sys.modules]\n"
        "print('HEAVY', heavy)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert "HEAVY []" in done.stdout, done.stdout + done.stderr
