"""``graspcamp trial rescore``: corrections keep the history and reach the report's inputs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from orchestrator.run.station_state import RescoreError, rescore, score_history
from orchestrator.store.sqlite import RecordedResult, Store, UnknownTrialError
from workers.contract import Outcome, TrialResult, TrialSpec


def _spec(i: int, **kw: object) -> TrialSpec:
    base: dict[str, object] = {
        "key": f"k{i:03d}deadbeef", "campaign": "c", "spec_hash": "h", "block": "b",
        "policy": "svr_wht", "policy_type": "svr-wht-v1", "object": "beef_tomato", "index": i,
        "seed": i, "backend": "station:test-arm",
        "success": {"min_prehensile": 3.0, "min_quality": 3.0},
    }  # fmt: skip
    base.update(kw)
    return TrialSpec(**base)  # type: ignore[arg-type]


@pytest.fixture
def store(graspcamp_home: Path) -> Store:
    s = Store()
    specs = [_spec(0), _spec(1), _spec(2)]
    s.create_campaign("c", spec_hash="h", spec_yaml="name: c\n", trials=specs)
    done = [
        RecordedResult(TrialResult(specs[i].key, "done", Outcome(
            success=True, prehensile_score=4.0, quality_score=3.5,
            extras={"scored_by": "operator", "operator": "ana", "operator_note": "clean"},
        )))
        for i in (0, 1)
    ]  # fmt: skip
    s.record_results(done, retries=0)
    return s


def test_rescore_updates_trial_and_keeps_history(store: Store) -> None:
    out = rescore(store, "k000dead", quality=2.5, note="bruise seen later", by="ben")
    assert out["key"] == "k000deadbeef"
    row = store.trial("k000deadbeef")
    assert (row["prehensile_score"], row["quality_score"]) == (4.0, 2.5)
    assert row["success"] is False  # 2.5 < min_quality 3.0: the verdict follows the scores
    assert row["extras"]["rescored"] == 1
    rescore(store, "k000deadbeef", prehensile=3.0, quality=3.25)
    history = score_history(store, "k000deadbeef")
    assert [h["source"] for h in history] == ["original", "rescore", "rescore"]
    assert [(h["prehensile_score"], h["quality_score"]) for h in history] == [
        (4.0, 3.5), (4.0, 2.5), (3.0, 3.25)
    ]
    assert history[0]["note"] == "clean" and history[0]["by"] == "ana"
    assert history[1]["note"] == "bruise seen later" and history[1]["by"] == "ben"
    assert [h["success"] for h in history] == [True, False, True]
    # The export rows (what reports aggregate) carry the latest scores only.
    rows = {r["key"]: r for r in store.trial_rows("c")}
    assert rows["k000deadbeef"]["quality_score"] == 3.25
    assert rows["k001deadbeef"]["quality_score"] == 3.5
    assert score_history(store, "k001deadbeef") == []


def test_rescore_reaches_the_aggregate(store: Store) -> None:
    from results.aggregate import aggregate
    from results.records import records_from_rows

    before = aggregate(records_from_rows(store.trial_rows("c")), ["policy"])
    rescore(store, "k001deadbeef", prehensile=1.0)
    after = aggregate(records_from_rows(store.trial_rows("c")), ["policy"])
    assert before[0].successes == 2 and after[0].successes == 1
    assert after[0].prehensile_mean == pytest.approx((4.0 + 1.0) / 2)


@pytest.mark.parametrize(
    ("key", "kwargs", "error", "match"),
    [
        ("k000deadbeef", {}, RescoreError, "nothing to correct"),
        ("k000deadbeef", {"quality": 4.5}, RescoreError, "not a score"),
        ("k000deadbeef", {"prehensile": float("nan")}, RescoreError, "not a score"),
        ("k002deadbeef", {"quality": 3.0}, RescoreError, "pending, not done"),
        ("nosuchkey123", {"quality": 3.0}, UnknownTrialError, "unknown trial"),
    ],
)
def test_rescore_refuses(store: Store, key: str, kwargs: dict, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        rescore(store, key, **kwargs)
    assert score_history(store, "k000deadbeef") == []  # nothing half-written


def test_rescore_cli(store: Store, capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli.main import main

    with pytest.raises(SystemExit) as exit_info:
        main(["trial", "rescore", "k001dead", "--prehensile", "2.5", "--note", "slipped late"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert "prehensile 2.5" in out and "original" in out and "slipped late" in out
    with pytest.raises(SystemExit) as exit_info:
        main(["trial", "rescore", "k001dead", "--quality", "7"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "--quality 7 is not a score" in err and "Traceback" not in err
    with pytest.raises(SystemExit):
        main(["trial", "rescore", "k001dead", "--history"])
    assert json.dumps(score_history(store, "k001deadbeef"))  # plain data
    assert "slipped late" in capsys.readouterr().out
