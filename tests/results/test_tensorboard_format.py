"""Our TensorBoard event files, read back by a reader built from TensorFlow's own schema.

TensorBoard is not installed, so the check is against the format it reads: TFRecord
framing (little-endian uint64 length, masked CRC-32C of it, payload, masked CRC-32C
of the payload; tensorflow/core/lib/io/record_writer.cc) around ``tensorflow.Event``
protocol buffers (tensorflow/core/util/event.proto, summary.proto), decoded here by
the real protobuf library from a schema written from those files, not by
``results.tensorboard``'s own reader.
"""

from __future__ import annotations

import struct
from typing import Any

import pytest

from results.tensorboard import crc32c, event_file, header, point_record


def _event_class() -> Any:
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    F = descriptor_pb2.FieldDescriptorProto
    fd = descriptor_pb2.FileDescriptorProto(name="graspcamp_test_event.proto", package="tensorflow", syntax="proto3")
    summary = fd.message_type.add(name="Summary")
    value = summary.nested_type.add(name="Value")
    value.field.add(name="node_name", number=7, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    value.field.add(name="tag", number=1, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    value.field.add(name="simple_value", number=2, type=F.TYPE_FLOAT, label=F.LABEL_OPTIONAL, oneof_index=0)
    value.field.add(name="obsolete_old_style_histogram", number=3, type=F.TYPE_BYTES, label=F.LABEL_OPTIONAL,
                    oneof_index=0)  # fmt: skip
    value.oneof_decl.add(name="value")
    summary.field.add(name="value", number=1, type=F.TYPE_MESSAGE, label=F.LABEL_REPEATED,
                      type_name=".tensorflow.Summary.Value")  # fmt: skip
    event = fd.message_type.add(name="Event")
    event.field.add(name="wall_time", number=1, type=F.TYPE_DOUBLE, label=F.LABEL_OPTIONAL)
    event.field.add(name="step", number=2, type=F.TYPE_INT64, label=F.LABEL_OPTIONAL)
    event.field.add(name="file_version", number=3, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL, oneof_index=0)
    event.field.add(name="graph_def", number=4, type=F.TYPE_BYTES, label=F.LABEL_OPTIONAL, oneof_index=0)
    event.field.add(name="summary", number=5, type=F.TYPE_MESSAGE, label=F.LABEL_OPTIONAL, oneof_index=0,
                    type_name=".tensorflow.Summary")  # fmt: skip
    event.oneof_decl.add(name="what")
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("tensorflow.Event"))


def _mask(crc: int) -> int:  # tensorflow/core/lib/hash/crc32c.h: Mask()
    return ((((crc >> 15) | (crc << 17)) & 0xFFFFFFFF) + 0xA282EAD8) & 0xFFFFFFFF


def _records(data: bytes) -> list[bytes]:
    out, i = [], 0
    while i < len(data):
        length_bytes = data[i : i + 8]
        (length,) = struct.unpack("<Q", length_bytes)
        if i + 16 + length > len(data):
            raise ValueError(f"torn record at byte {i}")
        assert struct.unpack("<I", data[i + 8 : i + 12])[0] == _mask(crc32c(length_bytes))
        payload = data[i + 12 : i + 12 + length]
        assert struct.unpack("<I", data[i + 12 + length : i + 16 + length])[0] == _mask(crc32c(payload))
        out.append(payload)
        i += 16 + length
    assert i == len(data)
    return out


def test_event_files_parse_as_tensorflow_events() -> None:
    Event = _event_class()
    points = [{"step": 64, "at": 1000.25, "mean_return": -0.5, "success_rate": 0.25, "value_loss": 2.0},
              {"step": 128, "at": 1010.5, "mean_return": 1.5, "eval_return": 3.0}]  # fmt: skip
    events = [Event.FromString(p) for p in _records(event_file(points))]
    assert events[0].file_version == "brain.Event:2" and events[0].wall_time == 1000.25
    assert [(e.step, e.wall_time) for e in events[1:]] == [(64, 1000.25), (128, 1010.5)]
    scalars = [[(v.tag, v.simple_value) for v in e.summary.value] for e in events[1:]]
    assert scalars == [
        [("rollout/ep_rew_mean", -0.5), ("rollout/success_rate", 0.25), ("train/value_loss", 2.0)],
        [("rollout/ep_rew_mean", 1.5), ("eval/mean_reward", 3.0)],
    ]
    assert all(e.WhichOneof("what") == "summary" for e in events[1:])


def test_an_appended_file_is_a_valid_stream_and_large_steps_survive() -> None:
    Event = _event_class()
    data = header(5.0) + point_record({"step": 1, "at": 6.0, "ep_len": 200.0})
    data += point_record({"step": 2**40, "at": 7.0, "episodes": 3.0})
    events = [Event.FromString(p) for p in _records(data)]
    assert [e.step for e in events[1:]] == [1, 2**40]
    assert [v.tag for e in events[1:] for v in e.summary.value] == ["rollout/ep_len_mean", "time/episodes"]
    with pytest.raises(ValueError, match="torn"):
        _records(data[:-1])  # a torn last record is detected, not misread
