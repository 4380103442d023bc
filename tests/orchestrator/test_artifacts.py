"""ArtifactStore (atomic put, sidecars, integrity) and the in-process training runner."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from orchestrator.store.artifacts import ArtifactError, ArtifactStore, order_jobs
from workers.contract import TrainingJob


def job(key: str, deps: tuple[str, ...] = (), kind: str = "fit") -> TrainingJob:
    return TrainingJob(key, kind, "obj", "impedance-gentle-v1", {}, deps, 0)


def test_put_get_sidecar_and_tag(tmp_path: Path) -> None:
    store = ArtifactStore(tmp_path / "a")
    assert not store.has("k1")
    info = store.put("k1", b"hello", kind="fit", object="lettuce", policy_type="svr-v1", campaign="c1")
    assert store.has("k1") and store.get("k1") == b"hello"
    side = json.loads((tmp_path / "a" / "k1.json").read_text())
    assert side["kind"] == "fit" and side["object"] == "lettuce" and side["policy_type"] == "svr-v1"
    assert side["size"] == 5 and side["campaigns"] == ["c1"] and side["created"] == info.created
    # a second put of an existing key does not rewrite the bytes; it only tags the campaign
    again = store.put("k1", b"other", kind="fit", campaign="c2")
    assert store.get("k1") == b"hello" and again.campaigns == ("c1", "c2")
    assert [i.key for i in store.entries("c2")] == ["k1"] and store.entries("nope") == []
    assert not list((tmp_path / "a").glob("*.tmp"))


def test_half_written_artifact_is_not_present(tmp_path: Path) -> None:
    store = ArtifactStore(tmp_path)
    (tmp_path / "k2.bin").write_bytes(b"partial")  # crash before the sidecar was renamed
    assert not store.has("k2")
    assert store.entries() == []
    store.put("k2", b"full", kind="demonstrations")
    assert store.get("k2") == b"full"


def test_corruption_and_bad_keys_are_reported(tmp_path: Path) -> None:
    store = ArtifactStore(tmp_path)
    store.put("k3", b"12345", kind="fit")
    (tmp_path / "k3.bin").write_bytes(b"12346")
    with pytest.raises(ArtifactError, match="corrupt"):
        store.get("k3")
    with pytest.raises(ArtifactError, match="no artifact 'missing'"):
        store.get("missing")
    for bad in ("../x", "", "a/b", ".hidden"):
        with pytest.raises(ArtifactError, match="invalid artifact key"):
            store.has(bad)


def test_order_jobs_dependencies_cycles_and_missing(tmp_path: Path) -> None:
    a, b, c = job("a", kind="demonstrations"), job("b", ("a",)), job("c", ("b", "a"))
    assert [j.key for j in order_jobs([c, b, a])] == ["a", "b", "c"]
    with pytest.raises(ArtifactError, match="cycle"):
        order_jobs([job("x", ("y",)), job("y", ("x",))])
    with pytest.raises(ArtifactError, match="neither in the job list"):
        order_jobs([job("z", ("nowhere",))])
    store = ArtifactStore(tmp_path)
    store.put("nowhere", b"x", kind="demonstrations")
    assert [j.key for j in order_jobs([job("z", ("nowhere",))], store)] == ["z"]


def test_put_is_atomic_under_a_failing_write(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    store = ArtifactStore(tmp_path)

    def boom(fd: int) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", boom)
    with pytest.raises(OSError, match="disk full"):
        store.put("k4", b"data", kind="fit")
    monkeypatch.undo()
    assert not store.has("k4")
    assert not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob(".k4*"))


CAMPAIGN = """\
name: cli-train
seed: 3
objects: [navel_orange]
policies:
  gentle:
    type: impedance-gentle-v1
    train: {demonstrations: 4, min_rating: 1.0}
  svr:
    type: svr-v1
    train: {demonstrations: 4, min_rating: 1.0, params: {max_samples: 200}}
blocks:
  - name: main
    policies: [gentle, svr]
    objects: [navel_orange]
    trials: 1
"""


@pytest.mark.slow
def test_train_command_runs_once_then_reuses(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`graspcamp train` in process (real sim demonstrations, real fits), then `artifacts list`."""
    from orchestrator.cli.main import main

    spec = tmp_path / "camp.yaml"
    spec.write_text(CAMPAIGN)
    with pytest.raises(SystemExit) as exit_:
        main(["train", str(spec)])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert "3 trained, 0 cached" in out
    store = ArtifactStore(graspcamp_home / "artifacts")
    infos = store.entries("cli-train")
    assert sorted(i.kind for i in infos) == ["demonstrations", "fit", "fit"]
    assert {i.policy_type for i in infos} == {None, "impedance-gentle-v1", "svr-v1"}
    mtimes = {p.name: p.stat().st_mtime_ns for p in (graspcamp_home / "artifacts").glob("*.bin")}

    with pytest.raises(SystemExit) as exit_:
        main(["train", str(spec)])
    assert exit_.value.code == 0
    assert "0 trained, 3 cached" in capsys.readouterr().out
    assert mtimes == {p.name: p.stat().st_mtime_ns for p in (graspcamp_home / "artifacts").glob("*.bin")}

    with pytest.raises(SystemExit):
        main(["artifacts", "list", "--campaign", "cli-train", "--format", "json"])
    rows = json.loads(capsys.readouterr().out)
    assert {r["key"] for r in rows} == {i.key for i in infos}
    with pytest.raises(SystemExit):
        main(["artifacts", "list"])
    table = capsys.readouterr().out
    assert "impedance-gentle-v1" in table and "3 artifact(s)" in table
    with pytest.raises(SystemExit):
        main(["artifacts", "list", "--campaign", "other"])
    assert "no artifacts for campaign other" in capsys.readouterr().out


def test_train_command_bad_spec_is_one_line(tmp_path: Path, graspcamp_home: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli.main import main

    spec = tmp_path / "bad.yaml"
    spec.write_text(CAMPAIGN.replace("svr-v1", "svr-vv1"))
    with pytest.raises(SystemExit) as exit_:
        main(["train", str(spec)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and "Traceback" not in err
    assert not (graspcamp_home / "artifacts").exists()
