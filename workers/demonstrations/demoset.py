"""The demonstration-set artifact: time series of seed 000's ``s`` and ``a``, with ratings.

Per control step of every demonstration (Sec. IV-A):

- ``s``: ``g_pos`` (7: wrist xyz + unit quaternion wxyz), ``f_prs`` (27 taxels),
  ``f_mot`` (4 motor positions), ``f_ang`` (7 operator joint angles: MCP and PIP of
  the two fingers and the thumb, and the fingers' abduction);
- ``a``: the operator's command, ``a_g_pos`` (7) and ``a_f_mot`` (4);
- ``t`` (s) and ``phase`` (index into ``meta["phases"]``).

Per demonstration: the object's initial pose ``obj0`` (7), the operator's ratings on
Table II's scales (``prehensile``, ``quality``), ``success`` and ``peak_force_n``.
Serialised as an ``.npz`` (``allow_pickle=False``) with ``meta`` as JSON, so loading
an artifact never executes code.
"""

from __future__ import annotations

import io
import json
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from workers.errors import WorkerError

FORMAT = "graspcamp.demonstrations/1"
STEP_FIELDS = {"g_pos": 7, "f_prs": 27, "f_mot": 4, "f_ang": 7, "a_g_pos": 7, "a_f_mot": 4}
DEMO_FIELDS = ("prehensile", "quality", "success", "peak_force_n")


@dataclass(slots=True)
class Demonstration:
    """One demonstration's series (views into the set's arrays)."""

    index: int
    steps: dict[str, np.ndarray]
    obj0: np.ndarray
    prehensile: float
    quality: float
    success: bool
    peak_force_n: float

    @property
    def rating(self) -> float:
        """The prehensile rating, which selects the demonstrations that train (Sec. III-B:
        "this information was used to select the successful demonstration examples");
        the quality rating is kept with the data but selects nothing."""
        return self.prehensile

    def __len__(self) -> int:
        return int(self.steps["t"].shape[0])


@dataclass(slots=True)
class DemonstrationSet:
    """Every demonstration of one (object, source) job, accepted or not."""

    meta: dict[str, Any]
    steps: dict[str, np.ndarray]
    offsets: np.ndarray
    obj0: np.ndarray
    per_demo: dict[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def from_records(cls, meta: Mapping[str, Any], records: Sequence[Mapping[str, Any]]) -> DemonstrationSet:
        """Build from one record per demonstration (``steps`` dict of arrays + scalars)."""
        lengths = [len(r["steps"]["t"]) for r in records]
        offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        steps: dict[str, np.ndarray] = {}
        for name, width in {**STEP_FIELDS, "t": 0, "phase": 0}.items():
            parts = [np.asarray(r["steps"][name]) for r in records]
            arr = np.concatenate(parts) if parts else np.zeros((0, width) if width else (0,))
            steps[name] = arr.astype(np.int8 if name == "phase" else np.float64)
        obj0 = np.array([r["obj0"] for r in records], dtype=float).reshape(-1, 7)
        per_demo = {
            k: np.array([r[k] for r in records], dtype=bool if k == "success" else float)
            for k in DEMO_FIELDS
        }
        return cls(dict(meta), steps, offsets, obj0, per_demo)

    def __len__(self) -> int:
        return int(self.offsets.shape[0] - 1)

    def demo(self, i: int) -> Demonstration:
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        return Demonstration(
            index=i,
            steps={k: v[a:b] for k, v in self.steps.items()},
            obj0=self.obj0[i],
            prehensile=float(self.per_demo["prehensile"][i]),
            quality=float(self.per_demo["quality"][i]),
            success=bool(self.per_demo["success"][i]),
            peak_force_n=float(self.per_demo["peak_force_n"][i]),
        )

    def __iter__(self) -> Iterator[Demonstration]:
        return (self.demo(i) for i in range(len(self)))

    def accepted(self, min_rating: float | None = None) -> list[Demonstration]:
        """Demonstrations whose prehensile rating is ``min_rating`` or better (Sec. III-B)."""
        threshold = float(self.meta.get("min_rating", 3.0) if min_rating is None else min_rating)
        return [d for d in self if d.rating >= threshold]

    @property
    def phases(self) -> list[str]:
        return list(self.meta.get("phases", []))

    # -- bytes ---------------------------------------------------------------
    def to_bytes(self) -> bytes:
        buf = io.BytesIO()
        arrays = {f"s_{k}": v for k, v in self.steps.items()}
        arrays.update({f"d_{k}": v for k, v in self.per_demo.items()})
        arrays["meta"] = np.frombuffer(json.dumps({**self.meta, "format": FORMAT}).encode(), dtype=np.uint8)
        arrays["offsets"] = self.offsets
        arrays["obj0"] = self.obj0
        np.savez_compressed(buf, allow_pickle=False, **arrays)
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> DemonstrationSet:
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as z:
                meta = json.loads(z["meta"].tobytes().decode())
                steps = {k[2:]: z[k] for k in z.files if k.startswith("s_")}
                per_demo = {k[2:]: z[k] for k in z.files if k.startswith("d_")}
                offsets, obj0 = z["offsets"], z["obj0"]
        except (ValueError, KeyError, OSError) as e:
            raise WorkerError(
                f"not a demonstration-set artifact: {e}",
                hint="the input of a fit must be the output of a 'demonstrations' job",
            ) from e
        if meta.get("format") != FORMAT:
            raise WorkerError(
                f"demonstration artifact format {meta.get('format')!r}, expected {FORMAT!r}",
                hint="delete the artifact so it is collected again",
            )
        return cls(meta, steps, offsets, obj0, per_demo)
