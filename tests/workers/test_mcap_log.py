"""The per-trial MCAP log, read back with mcap's own reader and protobuf decoder."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.decoder import DecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

from workers.contract import TrialSpec
from workers.mcap_log import (
    DEFAULT_RATE_HZ,
    REQUIRED_METADATA,
    Primitive,
    TrialLog,
    TrialLogError,
    iter_messages,
    read_summary,
    trial_metadata,
)

MAGIC = b"\x89MCAP0\r\n"
DT = 0.002  # a 500 Hz control loop


def _spec() -> TrialSpec:
    return TrialSpec(
        key="k-0001", campaign="lfd", spec_hash="abc123", block="main", policy="svr_wht",
        policy_type="svr-wht-v1", object="tomato", index=3, seed=41, trained_on="apple",
        condition={"approach": "D1"},
    )


def _state(i: int) -> dict[str, Any]:
    """A deterministic, varying state for control step i."""
    t = i * DT
    angle = 0.3 * t
    return {
        "g_pos": np.array([0.1 * t, 0.2, 0.3 - 0.01 * t, math.cos(angle), 0.0, 0.0,
                           math.sin(angle)]),
        "obj_pose": [0.5, -0.1 + 0.001 * i, 0.02, 1.0, 0.0, 0.0, 0.0],
        "f_prs": np.linspace(0, 1, 27) * i,
        "f_mot": np.full(4, 0.01 * i),
        "command": np.arange(10) / 10 - 0.5,
        "contact_force": 0.5 * i,
    }


def _write(rate_hz: float = DEFAULT_RATE_HZ, steps: int = 3000, **kw: Any) -> TrialLog:
    with TrialLog(trial_metadata(_spec()), rate_hz=rate_hz, **kw) as log:
        log.scene([
            Primitive("table", "box", (0.8, 0.8, 0.02), position=(0.5, 0.0, -0.01)),
            Primitive("object", "sphere", (0.07, 0.07, 0.07), frame="object",
                      color=(0.9, 0.1, 0.1, 1.0)),
            Primitive("hand", "box", (0.08, 0.1, 0.03), frame="wrist"),
            Primitive("hand", "cylinder", (0.02, 0.02, 0.09), frame="wrist",
                      position=(0.0, 0.04, -0.05)),
        ])
        for i in range(steps):
            t = i * DT
            if i == 0:
                log.event(t, "approach")
            if i == steps // 2:
                log.event(t, "lift", height_m=np.float64(0.12), fingers=np.arange(2))
            log.step(t, **_state(i))
        log.outcome({"success": True, "prehensile_score": 4.0, "quality_score": 3.5,
                     "peak_force_n": 7.25, "lift_height_m": 0.12, "duration_s": 6.0,
                     "slip_time_s": None, "extras": {"grasped_weight_g": 81.0}})
    return log


@pytest.fixture(scope="module")
def trial() -> bytes:
    data = _write().data
    assert data is not None
    return data


class _JsonDecoderFactory(DecoderFactory):
    def decoder_for(self, encoding: str, schema: Any) -> Any:
        return json.loads if encoding == "json" else None


def _decoded(data: bytes) -> list[tuple[str, str, str, Any, int]]:
    reader = make_reader(io.BytesIO(data),
                         decoder_factories=[ProtobufDecoderFactory(), _JsonDecoderFactory()])
    return [(c.topic, c.message_encoding, s.name if s else "", m, msg.log_time)
            for s, c, msg, m in reader.iter_decoded_messages()]


def test_file_is_chunked_zstd_with_footer_and_summary(trial: bytes) -> None:
    assert trial.startswith(MAGIC) and trial.endswith(MAGIC)
    summary = make_reader(io.BytesIO(trial)).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.chunk_indexes and all(c.compression == "zstd" for c in summary.chunk_indexes)
    assert sum(c.compressed_size for c in summary.chunk_indexes) < sum(
        c.uncompressed_size for c in summary.chunk_indexes)


def test_every_channel_has_a_schema_foxglove_ones_where_they_fit(trial: bytes) -> None:
    schemas = read_summary(trial)["schemas"]
    assert schemas == {
        "/scene": "foxglove.SceneUpdate", "/tf": "foxglove.FrameTransforms",
        "/hand/state": "graspcamp.HandState", "/events": "graspcamp.PhaseEvent",
        "/log": "foxglove.Log", "/outcome": "graspcamp.Outcome",
    }
    summary = make_reader(io.BytesIO(trial)).get_summary()
    assert summary is not None
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert schema.encoding == ("protobuf" if channel.message_encoding == "protobuf"
                                   else "jsonschema")
        if schema.encoding == "jsonschema":
            assert json.loads(schema.data)["title"] == schema.name


def test_round_trip_through_mcaps_reader_and_protobuf_decoder(trial: bytes) -> None:
    messages = _decoded(trial)
    states = [m for topic, _, _, m, _ in messages if topic == "/hand/state"]
    tfs = [(m, ns) for topic, _, _, m, ns in messages if topic == "/tf"]
    assert len(states) == len(tfs) == 300
    # Sample k is control step 10 * k (50 Hz of a 500 Hz loop): compare every field.
    for k in (0, 1, 157, 299):
        want = _state(10 * k)
        got = states[k]
        assert got.t == pytest.approx(10 * k * DT)
        np.testing.assert_allclose(got.wrist_pose, want["g_pos"], rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(got.object_pose, want["obj_pose"], rtol=1e-6)
        np.testing.assert_allclose(got.taxels, want["f_prs"], rtol=1e-6)
        np.testing.assert_allclose(got.motor_positions, want["f_mot"], rtol=1e-6)
        np.testing.assert_allclose(got.command, want["command"], rtol=1e-6)
        assert list(got.contact_force) == pytest.approx([want["contact_force"]])
        tf, ns = tfs[k]
        assert ns == round(10 * k * DT * 1e9)
        wrist, obj = tf.transforms
        assert (wrist.parent_frame_id, wrist.child_frame_id) == ("world", "wrist")
        assert obj.child_frame_id == "object"
        assert wrist.timestamp.seconds * 10**9 + wrist.timestamp.nanos == ns
        g = want["g_pos"]
        assert [wrist.translation.x, wrist.translation.y, wrist.translation.z] == pytest.approx(
            g[:3], abs=1e-6)
        # Foxglove quaternions are x y z w; g_pos is w x y z.
        assert [wrist.rotation.x, wrist.rotation.y, wrist.rotation.z, wrist.rotation.w] == (
            pytest.approx([g[4], g[5], g[6], g[3]], abs=1e-6))
        assert obj.translation.y == pytest.approx(want["obj_pose"][1], abs=1e-6)


def test_own_reader_agrees_with_protobuf_decoder(trial: bytes) -> None:
    ours = [m for m in iter_messages(trial, topics=["/tf"])]
    theirs = [m for topic, _, _, m, _ in _decoded(trial) if topic == "/tf"]
    assert len(ours) == len(theirs)
    mine, ref = ours[42].data["transforms"][0], theirs[42].transforms[0]
    assert mine["translation"]["x"] == pytest.approx(ref.translation.x)
    assert mine["rotation"]["w"] == pytest.approx(ref.rotation.w)
    assert mine["timestamp"] == {"sec": ref.timestamp.seconds, "nsec": ref.timestamp.nanos}
    state = next(iter_messages(trial, topics=["/hand/state"]))
    assert state.topic == "/hand/state" and state.t == 0.0
    assert state.data["taxels"].shape == (27,)


def test_scene_events_and_outcome(trial: bytes) -> None:
    by_topic: dict[str, list[Any]] = {}
    for m in iter_messages(trial):
        by_topic.setdefault(m.topic, []).append(m)
    (scene,) = by_topic["/scene"]
    entities = {e["id"]: e for e in scene.data["entities"]}
    assert set(entities) == {"table", "object", "hand"}
    assert entities["table"]["frame_locked"] is False
    assert entities["object"]["frame_id"] == "object" and entities["object"]["frame_locked"]
    hand = entities["hand"]
    assert len(hand["cubes"]) == 1 and len(hand["cylinders"]) == 1
    assert entities["object"]["spheres"][0]["color"]["r"] == 0.9
    events = [(m.t, m.data["name"], m.data["data"]) for m in by_topic["/events"]]
    assert events == [(0.0, "approach", {}),
                      (pytest.approx(1500 * DT), "lift", {"height_m": 0.12, "fingers": [0, 1]})]
    assert [m.data["message"].split()[0] for m in by_topic["/log"]] == ["approach", "lift"]
    (outcome,) = by_topic["/outcome"]
    assert outcome.data["extras"] == {"grasped_weight_g": 81.0}
    assert outcome.t == pytest.approx(2990 * DT)  # the last kept step


def test_read_summary_reports_metadata_counts_and_outcome(trial: bytes, tmp_path: Path) -> None:
    path = tmp_path / "trial.mcap"
    path.write_bytes(trial)
    for source in (trial, path, str(path)):
        summary = read_summary(source)
        meta = summary["metadata"]
        assert set(REQUIRED_METADATA) <= set(meta)
        assert meta["key"] == "k-0001" and meta["trained_on"] == "apple"
        assert meta["condition"] == "approach=D1" and meta["seed"] == "41"
        assert meta["graspcamp_version"] and meta["rate_hz"] == "50"
        assert summary["channels"] == {"/scene": 1, "/events": 2, "/log": 2, "/outcome": 1,
                                       "/tf": 300, "/hand/state": 300}
        assert summary["outcome"]["success"] is True
        assert summary["outcome"]["slip_time_s"] is None
        assert summary["outcome"]["extras"] == {"grasped_weight_g": 81.0}
        assert summary["bytes"] == len(trial)
        assert summary["end_s"] == pytest.approx(2990 * DT)


def test_a_standard_trial_fits_the_size_budget(trial: bytes) -> None:
    assert len(trial) < 2_000_000


@pytest.mark.parametrize(("rate_hz", "steps", "expected"), [
    (50.0, 3000, 300),    # 1/50 s is 10 control steps
    (30.0, 3000, 180),    # 1/30 s is not a whole number of steps: still one per period
    (7.0, 500, 7),        # one second at 7 Hz
    (1000.0, 600, 600),   # faster than the control loop: every step is kept
])
def test_steps_are_kept_at_the_decimated_rate(rate_hz: float, steps: int, expected: int) -> None:
    log = _write(rate_hz=rate_hz, steps=steps)
    assert log.data is not None
    summary = read_summary(log.data)
    assert summary["channels"]["/hand/state"] == summary["channels"]["/tf"] == expected
    assert log.samples == expected
    times = [m.t for m in iter_messages(log.data, topics=["/hand/state"])]
    gaps = np.diff(times)
    assert gaps.min() >= min(1 / rate_hz, DT) - 1e-9
    assert gaps.max() <= 1 / rate_hz + DT + 1e-9


def test_an_exception_inside_the_block_leaves_no_log() -> None:
    log = TrialLog(trial_metadata(_spec()))
    with pytest.raises(RuntimeError, match="policy exploded"), log:
        log.step(0.0, **_state(0))
        raise RuntimeError("policy exploded")
    with pytest.raises(TrialLogError, match="policy exploded"):
        _ = log.data


def test_a_truncated_file_is_refused_loudly(trial: bytes) -> None:
    for cut in (trial[:-8], trial[:-200], trial[: len(trial) // 2], b"not an mcap file"):
        with pytest.raises(TrialLogError):
            read_summary(cut)
    with pytest.raises(TrialLogError, match="cannot open"):
        read_summary("/nonexistent/trial.mcap")


def test_data_is_not_available_before_the_block_ends() -> None:
    with TrialLog(trial_metadata(_spec())) as log, pytest.raises(TrialLogError, match="before"):
        _ = log.data


def test_disabled_log_writes_nothing() -> None:
    with TrialLog({}, enabled=False) as log:
        for i in range(10):
            log.step(i * DT, **_state(i))
        log.event(0.0, "grasp")
        log.outcome({"success": False})
    assert log.data is None and log.samples == 0


def test_misuse_is_refused_with_a_message() -> None:
    with pytest.raises(TrialLogError, match="lacks campaign"):
        TrialLog({k: "x" for k in REQUIRED_METADATA if k != "campaign"})
    with pytest.raises(TrialLogError, match="rate_hz"):
        TrialLog(trial_metadata(_spec()), rate_hz=0)
    log = TrialLog(trial_metadata(_spec()))
    with pytest.raises(TrialLogError, match="outside its with-block"):
        log.step(0.0, **_state(0))
    with log:
        with pytest.raises(TrialLogError, match="did you mean 'wrist'"):
            log.scene([Primitive("hand", "box", (0.1, 0.1, 0.1), frame="wirst")])
        with pytest.raises(TrialLogError, match="7 values"):
            log.step(0.0, **(_state(0) | {"g_pos": [0.0, 0.0, 0.0]}))
        with pytest.raises(TrialLogError, match="not a finite number"):
            log.event(-1.0, "grasp")
        with pytest.raises(TrialLogError, match="JSON"):
            log.event(0.1, "slip", speed=math.nan)
        log.outcome({"success": False}, t=6.0)
        with pytest.raises(TrialLogError, match="twice"):
            log.outcome({"success": False})
    assert log.data is not None  # refused calls did not spoil the log
    with pytest.raises(TrialLogError, match="outside its with-block"):
        log.event(1.0, "late")
    with pytest.raises(TrialLogError, match="entered once"), log:
        pass


def test_contact_force_may_be_a_scalar_or_per_finger() -> None:
    with TrialLog(trial_metadata(_spec())) as log:
        log.step(0.0, **(_state(0) | {"contact_force": np.float64(2.5)}))
        log.step(0.02, **(_state(10) | {"contact_force": 3}))
    assert log.data is not None
    forces = [m.data["contact_force"].tolist() for m in iter_messages(log.data, ["/hand/state"])]
    assert forces == [[2.5], [3.0]]
    with TrialLog(trial_metadata(_spec())) as log:
        log.step(0.0, **(_state(0) | {"contact_force": np.array([1.0, 2.0, 0.5])}))
        with pytest.raises(TrialLogError, match="changed size"):
            log.step(0.02, **(_state(10) | {"contact_force": [1.0]}))
    assert log.data is not None
    (state,) = [m.data for m in iter_messages(log.data, ["/hand/state"])]
    assert state["contact_force"].tolist() == [1.0, 2.0, 0.5]
