"""Per-trial MCAP logs: one chunked, zstd-compressed file per trial, openable in Foxglove.

Channels (every one has a schema):

==============  =========  ==========================  ================================
topic           encoding   schema                      what
==============  =========  ==========================  ================================
``/scene``      json       ``foxglove.SceneUpdate``    table, object and hand primitives
``/tf``         protobuf   ``foxglove.FrameTransforms``  world->wrist, world->object
``/hand/state`` protobuf   ``graspcamp.HandState``     poses, taxels, motors, command,
                                                        contact force (packed float32)
``/events``     json       ``graspcamp.PhaseEvent``    approach, grasp, lift, slip, ...
``/log``        json       ``foxglove.Log``            the same events, for the Log panel
``/outcome``    json       ``graspcamp.Outcome``       the scored outcome, once
==============  =========  ==========================  ================================

A ``trial`` Metadata record carries the trial's identity (key, campaign, spec
hash, policy, trained_on, object, condition, seed, graspcamp version) and an
``outcome`` Metadata record repeats the outcome, so ``read_summary`` never
decompresses a chunk.

Why these encodings: the Python writer costs about 4 us per message and JSON of
50 numbers about 45 us, so each kept step is two hand-encoded protobuf messages
(``/tf`` and ``/hand/state``), encoded for all steps at once when the log closes
(about 1.5 us a step; see workers.mcap_schemas) and added in one loop
(``workers.mcap_bulk``: the writer's bytes, without its per-message cost); ``step``
itself only copies the state into a float32 row. JSON is kept for the records written once or per phase.
Log time is simulation time since the trial started, so logs are reproducible.
The cost, measured by ``bench/mcap_log.py``: about 74 kB and 5 ms of CPU per
standard 6-s trial at the default 50 Hz (every control step).
"""

from __future__ import annotations

import io
import json
import math
import os
import struct
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

import numpy as np

from workers.errors import WorkerError, did_you_mean
from workers.mcap_bulk import add_messages
from workers.mcap_schemas import (
    HAND_STATE_FIELDS,
    JSON_SCHEMAS,
    PROTOBUF_DECODERS,
    frame_transforms_descriptor,
    frame_transforms_messages,
    hand_state_descriptor,
    hand_state_messages,
)
from workers.provenance import software

if TYPE_CHECKING:
    from mcap.writer import Writer

    from workers.contract import TrialSpec

DEFAULT_RATE_HZ = 50.0
FORMAT = "graspcamp-trial/1"
FRAMES = ("world", "wrist", "object")
SHAPES = ("box", "sphere", "cylinder")
REQUIRED_METADATA = (
    "key", "campaign", "spec_hash", "policy", "trained_on", "object", "condition", "seed",
)
_MAGIC = b"\x89MCAP0\r\n"
_Vector = Sequence[float] | np.ndarray[Any, Any]  # what TrialLog.step takes (numpy is cheapest)


class TrialLogError(WorkerError):
    """A trial log that cannot be written or read as asked."""


# --- writing ------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Primitive:
    """One shape of the static scene, drawn in Foxglove's 3D panel.

    Attributes:
        entity: the scene entity it belongs to (``"table"``, ``"object"``, ``"hand"``).
        shape: ``box``, ``sphere`` or ``cylinder``.
        size: full extents in metres (box sides, sphere diameters, cylinder bounding box
            with the axis along z).
        frame: ``world``, or ``wrist`` / ``object`` to follow the logged poses.
        position: centre in ``frame``, metres.
        orientation: unit quaternion ``w x y z`` in ``frame`` (the order of ``g_pos``).
        color: ``r g b a`` in 0..1.
    """

    entity: str
    shape: Literal["box", "sphere", "cylinder"]
    size: tuple[float, float, float]
    frame: str = "world"
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)

    def to_foxglove(self) -> dict[str, Any]:
        w, x, y, z = self.orientation
        px, py, pz = self.position
        prim: dict[str, Any] = {
            "pose": {"position": {"x": px, "y": py, "z": pz},
                     "orientation": {"x": x, "y": y, "z": z, "w": w}},
            "size": dict(zip("xyz", self.size, strict=True)),
            "color": dict(zip("rgba", self.color, strict=True)),
        }
        if self.shape == "cylinder":
            prim |= {"bottom_scale": 1.0, "top_scale": 1.0}
        return prim


def graspcamp_version() -> str:
    """The installed graspcamp version (``unknown`` when running from a bare checkout)."""
    return _version()


@cache
def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("graspcamp")
    except PackageNotFoundError:
        return "unknown"


def trial_metadata(spec: TrialSpec) -> dict[str, str]:
    """The ``trial`` Metadata record of ``spec``: what every backend passes to TrialLog."""
    return {
        "key": spec.key, "campaign": spec.campaign, "spec_hash": spec.spec_hash,
        "block": spec.block, "policy": spec.policy, "policy_type": spec.policy_type,
        "trained_on": spec.trained_on or "", "object": spec.object,
        "condition": spec.condition_label,
        "condition_json": json.dumps(dict(spec.condition), sort_keys=True, default=str),
        "index": str(spec.index), "seed": str(spec.seed), "backend": spec.backend,
    }


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    if isinstance(value, set | frozenset):
        return sorted(value)
    raise TypeError(f"{type(value).__name__} is not JSON-serialisable")


@cache
def _json_schema(name: str) -> bytes:
    return json.dumps(JSON_SCHEMAS[name], separators=(",", ":")).encode()


def _stamp(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


_JSON_CHANNELS = (("/scene", "foxglove.SceneUpdate"), ("/events", "graspcamp.PhaseEvent"),
                  ("/log", "foxglove.Log"), ("/outcome", "graspcamp.Outcome"))
_SCALARS = frozenset((float, int, np.float64, np.float32))
_BUCKETS = {"box": "cubes", "sphere": "spheres", "cylinder": "cylinders"}
_IDLE, _OPEN, _DONE, _FAILED = "idle", "open", "done", "failed"


class TrialLog:
    """Writes one trial's MCAP file in memory; a context manager that guarantees the footer.

    Use it as ``with TrialLog(metadata) as log: ...``; after the block, ``log.data`` is
    the finished file. If the block raises, no file is produced (``data`` raises), so a
    crashed trial can never leave a log that looks complete.

    Args:
        metadata: the trial's identity, at least ``REQUIRED_METADATA`` (build it with
            ``trial_metadata(spec)``); values are stored as strings.
        rate_hz: ``step`` is called every control step and keeps one sample per
            ``1 / rate_hz`` of simulation time; events and the outcome are never dropped.
        enabled: False makes every method a no-op and ``data`` None.
    """

    def __init__(self, metadata: Mapping[str, Any], rate_hz: float = DEFAULT_RATE_HZ,
                 enabled: bool = True) -> None:
        if not (isinstance(rate_hz, int | float) and math.isfinite(rate_hz) and rate_hz > 0):
            raise TrialLogError(f"logging rate_hz must be a positive number, got {rate_hz!r}",
                                hint=f"the default is {DEFAULT_RATE_HZ:g}")
        missing = [k for k in REQUIRED_METADATA if k not in metadata]
        if enabled and missing:
            raise TrialLogError(f"trial log metadata lacks {', '.join(missing)}",
                                hint="build it with workers.mcap_log.trial_metadata(spec)")
        self.metadata = {str(k): "" if v is None else str(v) for k, v in metadata.items()}
        self.metadata.setdefault("graspcamp_version", graspcamp_version())
        self.metadata |= {"format": FORMAT, "rate_hz": f"{float(rate_hz):g}"}
        self.rate_hz = float(rate_hz)
        self.enabled = enabled
        self._state = _IDLE
        # step() compares against this first: -inf sends every call to the checking path
        # (not open yet, or closed), +inf makes a disabled log free.
        self._next_t = -math.inf if enabled else math.inf
        self._last_ns = 0
        self._buffer: io.BytesIO | None = None
        self._writer: Writer | None = None
        self._channels: dict[str, int] = {}
        self._lens: tuple[int, ...] = ()
        # Kept steps as float32 rows of one growing block (no array per step, no stack at close).
        self._block: np.ndarray[Any, Any] = np.empty((0, 0), np.float32)
        self._ns: list[int] = []
        self._outcome_written = False
        self._data: bytes | None = None
        self._failure = ""

    # -- lifecycle --
    def __enter__(self) -> TrialLog:
        if self._state != _IDLE:
            raise TrialLogError("a TrialLog is entered once", hint="make a new TrialLog per trial")
        self._state = _OPEN
        if not self.enabled:
            return self
        from mcap.writer import CompressionType, Writer

        self._buffer = io.BytesIO()
        self._writer = writer = Writer(self._buffer, compression=CompressionType.ZSTD)
        writer.start(profile="", library=f"graspcamp/{self.metadata['graspcamp_version']}")
        writer.add_metadata("trial", self.metadata)
        writer.add_metadata("provenance", {k: str(v) for k, v in software().items()})
        for topic, name in _JSON_CHANNELS:
            schema = writer.register_schema(name, "jsonschema", _json_schema(name))
            self._channels[topic] = writer.register_channel(topic, "json", schema)
        for topic, name, descriptor in (
            ("/tf", "foxglove.FrameTransforms", frame_transforms_descriptor()),
            ("/hand/state", "graspcamp.HandState", hand_state_descriptor()),
        ):
            schema = writer.register_schema(name, "protobuf", descriptor)
            self._channels[topic] = writer.register_channel(topic, "protobuf", schema)
        self._next_t = -math.inf
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: Any) -> None:
        writer, buffer = self._writer, self._buffer
        self._writer = self._buffer = None
        self._next_t = -math.inf if self.enabled else math.inf
        if exc_type is not None:
            self._state = _FAILED
            self._failure = f"{exc_type.__name__}: {exc}"
            return  # the exception propagates; the partial file is dropped with the buffer
        if writer is None or buffer is None:
            self._state = _DONE
            return
        try:
            self._write_steps(writer)
            writer.finish()
            data = buffer.getvalue()
        except Exception as e:
            self._state, self._failure = _FAILED, f"{type(e).__name__}: {e}"
            raise TrialLogError("could not finish the trial's MCAP log", hint=str(e)) from e
        if not data.endswith(_MAGIC):
            self._state, self._failure = _FAILED, "no closing magic"
            raise TrialLogError("the trial's MCAP log has no footer after finish()")
        self._data, self._state = data, _DONE

    @property
    def data(self) -> bytes | None:
        """The finished MCAP file (None when logging is disabled)."""
        if self._state == _DONE:
            return self._data
        if self._state == _FAILED:
            raise TrialLogError(f"no trial log: the trial failed inside it ({self._failure})")
        raise TrialLogError("the trial log is read before its with-block ended",
                            hint="read log.data after the `with TrialLog(...)` block")

    def _check_open(self, what: str) -> bool:
        if self._state != _OPEN:
            raise TrialLogError(f"TrialLog.{what} called outside its with-block",
                                hint="call it inside `with TrialLog(...) as log:`")
        return self.enabled

    def _time_ns(self, t: float, what: str) -> int:
        try:
            t = float(t)
        except (TypeError, ValueError):
            t = math.nan
        if not (math.isfinite(t) and t >= 0):
            raise TrialLogError(f"TrialLog.{what}: time {t!r} is not a finite number >= 0")
        ns = round(t * 1e9)
        self._last_ns = max(self._last_ns, ns)
        return ns

    def _add(self, topic: str, ns: int, payload: dict[str, Any], what: str) -> None:
        try:
            data = json.dumps(payload, default=_json_default, allow_nan=False).encode()
        except (TypeError, ValueError) as e:
            raise TrialLogError(f"TrialLog.{what}: cannot encode {topic} as JSON ({e})",
                                hint="pass numbers, strings, lists or dicts; no NaN") from e
        assert self._writer is not None  # _check_open guarantees it
        self._writer.add_message(self._channels[topic], ns, data, ns)

    # -- records --
    def scene(self, primitives: Iterable[Primitive], t: float = 0.0) -> None:
        """Log the static scene once: primitives grouped into Foxglove scene entities.

        Primitives in the ``wrist`` / ``object`` frames are frame-locked, so they follow
        the poses logged by ``step``.
        """
        if not self._check_open("scene"):
            return
        ns = self._time_ns(t, "scene")
        groups: dict[tuple[str, str], list[Primitive]] = {}
        for p in primitives:
            for value, known, what in ((p.frame, FRAMES, "frame"), (p.shape, SHAPES, "shape")):
                if value not in known:
                    raise TrialLogError(f"scene primitive {p.entity!r}: unknown {what} "
                                        f"{value!r}", hint=did_you_mean(str(value), known))
            groups.setdefault((p.entity, p.frame), []).append(p)
        names = [entity for entity, _ in groups]
        entities = []
        for (entity, frame), prims in groups.items():
            # One entity per (name, frame): an entity has a single frame in Foxglove.
            record: dict[str, Any] = {
                "timestamp": _stamp(ns), "frame_id": frame,
                "id": entity if names.count(entity) == 1 else f"{entity}@{frame}",
                "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": frame != "world",
                "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
                "lines": [], "triangles": [], "texts": [], "models": [],
            }
            for p in prims:
                record[_BUCKETS[p.shape]].append(p.to_foxglove())
            entities.append(record)
        self._add("/scene", ns, {"deletions": [], "entities": entities}, "scene")

    def step(self, t: float, *, g_pos: _Vector, obj_pose: _Vector, f_prs: _Vector,
             f_mot: _Vector, command: _Vector, contact_force: float | _Vector) -> None:
        """Offer the state of one control step; kept once per ``1 / rate_hz`` of sim time.

        Args:
            t: simulation time since the trial started, s.
            g_pos: wrist pose in the world, ``x y z qw qx qy qz``.
            obj_pose: object pose in the world, ``x y z qw qx qy qz``.
            f_prs: taxel readings; f_mot: motor positions; command: the policy's action.
            contact_force: total contact force (N), a scalar or per-finger values.
        """
        if t < self._next_t:  # the common case: costs one comparison
            return
        if (self._state != _OPEN or not self.enabled) and not self._check_open("step"):
            return
        ns = self._time_ns(t, "step")
        # An exact type test: isinstance against the Sequence ABC costs more than the rest.
        cf = (contact_force,) if type(contact_force) in _SCALARS else np.ravel(contact_force)
        parts: tuple[Any, ...] = (g_pos, obj_pose, f_prs, f_mot, command, cf)
        try:
            lens = (len(g_pos), len(obj_pose), len(f_prs), len(f_mot), len(command), len(cf))
            if lens != self._lens:  # first step, or a size changed: checked before any write
                np.concatenate(parts, dtype=np.float32)  # a non-numeric state fails here first
                self._check_lens(lens, t)
            n = len(self._ns)
            if n == self._block.shape[0]:
                self._grow()
            np.concatenate(parts, out=self._block[n])  # cast to float32 as it is copied
        except (TypeError, ValueError) as e:
            raise TrialLogError(f"TrialLog.step at t={t:g}: state is not numeric ({e})") from e
        self._ns.append(ns)
        k = math.floor(t * self.rate_hz + 1e-6)
        self._next_t = (k + 1) / self.rate_hz - 1e-9

    def _grow(self) -> None:
        n, width = self._block.shape[0], sum(self._lens)
        block = np.empty((max(64, 2 * n), width), np.float32)
        if n:
            block[:n] = self._block
        self._block = block

    @property
    def samples(self) -> int:
        """Steps kept so far."""
        return len(self._ns)

    def _check_lens(self, lens: tuple[int, ...], t: float) -> None:
        if lens[0] != 7 or lens[1] != 7:
            raise TrialLogError(f"TrialLog.step: g_pos and obj_pose need 7 values "
                                f"(x y z qw qx qy qz), got {lens[0]} and {lens[1]}")
        if self._lens:
            changed = ", ".join(f"{name} {old} -> {new}" for name, old, new in zip(
                HAND_STATE_FIELDS, self._lens, lens, strict=True) if old != new)
            raise TrialLogError(f"TrialLog.step at t={t:g}: the state changed size ({changed})",
                                hint="every step of a trial has the same sizes")
        self._lens = lens

    def _write_steps(self, writer: Writer) -> None:
        """Encode every kept step at once (numpy fills the fixed layouts) and add them."""
        if not self._ns:
            return
        rows = self._block[: len(self._ns)]
        tf_ch, state_ch = self._channels["/tf"], self._channels["/hand/state"]
        tfs = frame_transforms_messages(self._ns, rows)
        states = hand_state_messages(self._ns, rows, self._lens)
        add_messages(writer, (m for ns, tf, state in zip(self._ns, tfs, states, strict=True)
                              for m in ((tf_ch, ns, tf), (state_ch, ns, state))))

    def event(self, t: float, name: str, **data: Any) -> None:
        """Log a phase event (``approach``, ``grasp``, ``lift``, ``slip``, ...) at sim time t."""
        if not self._check_open("event"):
            return
        if not (isinstance(name, str) and name):
            raise TrialLogError(f"TrialLog.event: name must be a non-empty string, got {name!r}")
        ns = self._time_ns(t, "event")
        self._add("/events", ns, {"timestamp": _stamp(ns), "name": name, "data": data}, "event")
        text = name + (" " + json.dumps(data, default=_json_default) if data else "")
        self._add("/log", ns, {"timestamp": _stamp(ns), "level": 2, "message": text,
                               "name": "graspcamp.trial", "file": "", "line": 0}, "event")

    def outcome(self, outcome: Mapping[str, Any], t: float | None = None) -> None:
        """Log the scored outcome once, at sim time ``t`` (default: the latest time logged).

        ``outcome`` is the outcome's dict (an object with ``to_dict()`` is accepted too).
        """
        if not self._check_open("outcome"):
            return
        if self._outcome_written:
            raise TrialLogError("TrialLog.outcome called twice", hint="log one outcome per trial")
        ns = self._last_ns if t is None else self._time_ns(t, "outcome")
        to_dict = getattr(outcome, "to_dict", None)
        record = dict(to_dict() if callable(to_dict) else outcome)
        self._add("/outcome", ns, record, "outcome")
        assert self._writer is not None
        self._writer.add_metadata("outcome", {k: json.dumps(v, default=_json_default)
                                              for k, v in record.items()})
        self._outcome_written = True


# --- reading ------------------------------------------------------------------------------

class LoggedMessage(NamedTuple):
    """One decoded message: JSON channels give dicts, ``/hand/state`` float32 arrays."""

    topic: str
    t: float
    data: Any


def _open(source: str | os.PathLike[str] | bytes | bytearray | memoryview) -> io.IOBase:
    if isinstance(source, bytes | bytearray | memoryview):
        return io.BytesIO(bytes(source))
    try:
        return open(Path(source), "rb")  # the caller closes it
    except OSError as e:
        raise TrialLogError(f"cannot open trial log {os.fspath(source)}: {e.strerror}") from e


def _reader(stream: Any) -> Any:
    from mcap.exceptions import McapError
    from mcap.reader import SeekingReader

    try:
        return SeekingReader(stream)
    except (McapError, EOFError, struct.error, ValueError) as e:
        raise TrialLogError(f"not an MCAP file ({e})") from e


def read_summary(source: str | os.PathLike[str] | bytes | bytearray | memoryview
                 ) -> dict[str, Any]:
    """What ``graspcamp trial show`` prints, read from the summary section only.

    Returns:
        ``{"metadata": {...}, "provenance": {...}, "channels": {topic: count}, "schemas": {topic: name},
        "outcome": {...} | None, "message_count", "start_s", "end_s", "bytes"}``.

    Raises:
        TrialLogError: the file is missing, not MCAP, or was never finished.
    """
    from mcap.exceptions import McapError

    with _open(source) as stream:
        reader = _reader(stream)
        try:
            summary = reader.get_summary()
            records = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            size = stream.seek(0, io.SEEK_END)
        except (McapError, EOFError, struct.error, ValueError) as e:
            raise TrialLogError(f"trial log is incomplete or corrupt ({e})",
                                hint="a trial that crashed writes no log; rerun it") from e
    if summary is None or summary.statistics is None:
        raise TrialLogError("trial log has no summary section (it was never finished)")
    stats = summary.statistics
    channels = {c.topic: stats.channel_message_counts.get(cid, 0)
                for cid, c in sorted(summary.channels.items())}
    schemas = {c.topic: summary.schemas[c.schema_id].name
               for c in summary.channels.values() if c.schema_id in summary.schemas}
    outcome = records.get("outcome")
    return {
        "metadata": records.get("trial", {}),
        "provenance": records.get("provenance", {}),
        "channels": channels,
        "schemas": schemas,
        "outcome": None if outcome is None else {k: json.loads(v) for k, v in outcome.items()},
        "message_count": stats.message_count,
        "start_s": stats.message_start_time / 1e9,
        "end_s": stats.message_end_time / 1e9,
        "bytes": size,
    }


def iter_messages(source: str | os.PathLike[str] | bytes | bytearray | memoryview,
                  topics: Iterable[str] | None = None) -> Iterator[LoggedMessage]:
    """Decoded messages in log-time order (for tests and replay)."""
    from mcap.exceptions import McapError

    with _open(source) as stream:
        reader = _reader(stream)
        try:
            for schema, channel, message in reader.iter_messages(
                    topics=list(topics) if topics is not None else None):
                data: Any = message.data
                if channel.message_encoding == "json":
                    data = json.loads(data)
                elif schema is not None and schema.name in PROTOBUF_DECODERS:
                    data = PROTOBUF_DECODERS[schema.name](data)
                yield LoggedMessage(channel.topic, message.log_time / 1e9, data)
        except (McapError, EOFError, struct.error) as e:
            raise TrialLogError(f"trial log is incomplete or corrupt ({e})") from e
