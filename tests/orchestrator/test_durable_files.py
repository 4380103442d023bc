"""Complete-or-absent files: write_atomic / replacing, and the MCAP temp-file sweep."""

from __future__ import annotations

from pathlib import Path

import pytest

from orchestrator.run.recording import remove_stale_temp_files, trials_dir
from orchestrator.store.durable_files import fsync_dir, replacing, write_atomic
from orchestrator.store.sqlite import Store


def test_write_atomic_replaces_and_leaves_no_temp(tmp_path: Path) -> None:
    target = tmp_path / "report.md"
    target.write_bytes(b"old")
    assert write_atomic(target, b"new") == target
    fsync_dir(tmp_path)
    assert target.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]


def test_an_interrupted_write_keeps_the_previous_file(tmp_path: Path) -> None:
    target = tmp_path / "out.csv"
    target.write_text("previous\n")
    with pytest.raises(RuntimeError, match="writer died"), replacing(target) as tmp:
        tmp.write_text("half")
        assert tmp.parent == tmp_path and tmp.name.startswith(".out.csv.")
        raise RuntimeError("writer died")
    assert target.read_text() == "previous\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_stale_mcap_temp_files_are_swept_but_logs_kept(tmp_path: Path) -> None:
    with Store(tmp_path / "s.sqlite") as store:
        directory = trials_dir(store, "c")
        directory.mkdir(parents=True)
        write_atomic(directory / "k1.mcap", b"log")
        # What a kill -9 mid-write leaves: replacing()'s temporary name, and the older fixed one.
        (directory / ".k2.mcap.x1y2z3.tmp").write_bytes(b"half")
        (directory / ".k3.mcap.tmp").write_bytes(b"half")
        assert remove_stale_temp_files(store, "c") == 2
        assert sorted(p.name for p in directory.iterdir()) == ["k1.mcap"]
