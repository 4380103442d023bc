"""TensorBoard event files, written without TensorBoard or TensorFlow installed.

An event file is a sequence of TFRecords (length, masked CRC-32C of the length,
payload, masked CRC-32C of the payload), each payload an ``Event`` protocol
buffer: the first carries ``file_version: "brain.Event:2"``, the others a
``Summary`` of scalar values at a step. That is all ``tensorboard --logdir``
needs to draw the learning curves, so the few protobuf fields are encoded here by
hand (field numbers from tensorflow/core/util/event.proto and summary.proto).

:func:`read_scalars` parses such a file back (CRCs checked): tests use it, and
so can a user without TensorBoard.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Mapping

EVENT_FILE_PREFIX = "events.out.tfevents."
SB3_TAGS = {
    "mean_return": "rollout/ep_rew_mean",
    "ep_len": "rollout/ep_len_mean",
    "success_rate": "rollout/success_rate",
    "episodes": "time/episodes",
    "eval_return": "eval/mean_reward",
    "eval_success_rate": "eval/success_rate",
}
"""Curve metrics under the tags SB3's own TensorBoard logs use (its EvalCallback's for the
periodic evaluations); the rest go under ``train/``."""


def tag(metric: str) -> str:
    """The TensorBoard tag of a curve metric (SB3's names)."""
    return SB3_TAGS.get(metric, metric if "/" in metric else f"train/{metric}")


def _crc_table() -> list[int]:
    table = []
    for i in range(256):
        crc = i
        for _ in range(8):
            crc = (crc >> 1) ^ 0x82F63B78 if crc & 1 else crc >> 1
        table.append(crc)
    return table


_TABLE = _crc_table()


def crc32c(data: bytes) -> int:
    """CRC-32C (Castagnoli), the checksum of TFRecords."""
    crc = 0xFFFFFFFF
    for byte in data:
        crc = _TABLE[(crc ^ byte) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def _masked(crc: int) -> int:
    return (((crc >> 15) | (crc << 17)) + 0xA282EAD8) & 0xFFFFFFFF


def _varint(n: int) -> bytes:
    out = bytearray()
    n &= (1 << 64) - 1  # int64 fields: negative numbers as two's complement
    while True:
        byte = n & 0x7F
        n >>= 7
        if n:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def _field_bytes(number: int, data: bytes) -> bytes:
    return _varint(number << 3 | 2) + _varint(len(data)) + data


def _record(payload: bytes) -> bytes:
    length = struct.pack("<Q", len(payload))
    return (
        length + struct.pack("<I", _masked(crc32c(length))) + payload + struct.pack("<I", _masked(crc32c(payload)))
    )


def _event(wall_time: float, step: int | None = None, body: bytes = b"") -> bytes:
    out = _varint(1 << 3 | 1) + struct.pack("<d", wall_time)  # wall_time: double
    if step is not None:
        out += _varint(2 << 3) + _varint(int(step))  # step: int64
    return out + body


def header(wall_time: float) -> bytes:
    """The first record of every event file."""
    return _record(_event(wall_time, None, _field_bytes(3, b"brain.Event:2")))


def scalars_record(step: int, wall_time: float, scalars: Mapping[str, float]) -> bytes:
    """One event: every scalar ``tag -> value`` at ``step``."""
    values = b"".join(
        _field_bytes(1, _field_bytes(1, tag.encode()) + _varint(2 << 3 | 5) + struct.pack("<f", float(v)))
        for tag, v in scalars.items()
    )
    return _record(_event(wall_time, step, _field_bytes(5, values)))


def point_record(point: Mapping[str, float]) -> bytes:
    """The event of one curve point (``step``, ``at`` and metrics, tagged as SB3 does)."""
    scalars = {tag(k): float(v) for k, v in point.items() if k not in ("step", "at")}
    return scalars_record(int(point["step"]), float(point["at"]), scalars)


def event_file(points: Iterable[Mapping[str, float]]) -> bytes:
    """A whole event file of curve points."""
    points = list(points)
    start = float(points[0]["at"]) if points else 0.0
    return b"".join([header(start), *(point_record(p) for p in points)])


def _fields(data: bytes) -> Iterable[tuple[int, int, bytes | int]]:
    i = 0
    while i < len(data):
        key, i = _read_varint(data, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _read_varint(data, i)
            yield number, wire, value
        elif wire == 1:
            yield number, wire, data[i : i + 8]
            i += 8
        elif wire == 5:
            yield number, wire, data[i : i + 4]
            i += 4
        elif wire == 2:
            n, i = _read_varint(data, i)
            yield number, wire, data[i : i + n]
            i += n
        else:
            raise ValueError(f"unsupported protobuf wire type {wire}")


def _read_varint(data: bytes, i: int) -> tuple[int, int]:
    shift = value = 0
    while True:
        byte = data[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if not byte & 0x80:
            return value, i


def read_scalars(data: bytes) -> list[tuple[int, str, float]]:
    """(step, tag, value) of every scalar in an event file; raises ValueError on a bad CRC."""
    out = []
    i = 0
    while i < len(data):
        (length,) = struct.unpack_from("<Q", data, i)
        (crc,) = struct.unpack_from("<I", data, i + 8)
        if crc != _masked(crc32c(data[i : i + 8])):
            raise ValueError(f"bad length CRC at byte {i}")
        payload = data[i + 12 : i + 12 + length]
        (crc,) = struct.unpack_from("<I", data, i + 12 + length)
        if crc != _masked(crc32c(payload)):
            raise ValueError(f"bad payload CRC at byte {i}")
        i += 16 + length
        step = 0
        for number, _, value in _fields(payload):
            if number == 2 and isinstance(value, int):
                step = value
            elif number == 5 and isinstance(value, bytes):
                for _, _, v in _fields(value):
                    tag, scalar = "", 0.0
                    for n2, _, v2 in _fields(v):  # type: ignore[arg-type]
                        if n2 == 1 and isinstance(v2, bytes):
                            tag = v2.decode()
                        elif n2 == 2 and isinstance(v2, bytes):
                            (scalar,) = struct.unpack("<f", v2)
                    out.append((step, tag, scalar))
    return out


__all__ = [
    "EVENT_FILE_PREFIX", "SB3_TAGS", "crc32c", "event_file", "header", "point_record", "read_scalars",
    "scalars_record", "tag",
]  # fmt: skip
