"""The data that crosses the Ray boundary: trials and training jobs in, outcomes and results out.

Everything here is plain data that pickles cheaply, because the scheduler ships
thousands of these through Ray, and imports nothing of graspcamp's: the
orchestrator, the workers and a lab's own backend all read it without pulling in
a runner. ``workers.trial`` runs these specs; this module only describes them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

TrialStatus = Literal["done", "errored", "interrupted"]


@dataclass(frozen=True, slots=True)
class TrialSpec:
    """One trial, fully resolved: everything a worker needs and nothing it must look up.

    Attributes:
        key: content address (hash of campaign, block, policy, trained_on, object,
            condition, index, seed and the spec parts that affect it).
        policy: the campaign's name for the policy entry (``svr_wht``).
        policy_type: the registered policy id (``svr-wht-v1``).
        trained_on: the object the policy was trained on, None for untrained ones.
        condition: axis name -> value for this trial (``{"approach": "D1"}``).
        backend: ``sim``, ``null`` or ``station:<name>``.
        training_key: key of the fitted-policy artifact the policy loads, if any.
        success: ``{"min_prehensile": float, "min_quality": float}``.
        logging: ``{"enabled": bool, "rate_hz": float}`` for the MCAP log.
        sim: simulation settings (``duration_s``, ``timestep``, ...).
        operator: what the operator console of a station trial may show:
            ``{"blinded": bool}`` (default blinded: the policy label is hidden).
    """

    key: str
    campaign: str
    spec_hash: str
    block: str
    policy: str
    policy_type: str
    object: str
    index: int
    seed: int
    trained_on: str | None = None
    condition: Mapping[str, Any] = field(default_factory=dict)
    backend: str = "sim"
    training_key: str | None = None
    policy_params: Mapping[str, Any] = field(default_factory=dict)
    object_overrides: Mapping[str, Any] = field(default_factory=dict)
    randomization: Mapping[str, Any] = field(default_factory=dict)
    success: Mapping[str, float] = field(default_factory=dict)
    logging: Mapping[str, Any] = field(default_factory=dict)
    sim: Mapping[str, Any] = field(default_factory=dict)
    operator: Mapping[str, Any] = field(default_factory=dict)

    @property
    def condition_label(self) -> str:
        """``"approach=D1,noise=0"``, or ``"-"`` for no condition."""
        return condition_label(self.condition)

    @property
    def station(self) -> str | None:
        """The station name of a hardware trial, else None."""
        return Backend.parse(self.backend).station

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (mappings copied)."""
        return {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in _fields(self).items()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrialSpec:
        return cls(**dict(data))


def condition_label(condition: Mapping[str, Any]) -> str:
    """The one text form of a condition (stored, exported, shown): ``a=1,b=x`` or ``-``."""
    if not condition:
        return "-"
    return ",".join(f"{k}={v}" for k, v in condition.items())


def _fields(obj: Any) -> dict[str, Any]:
    return {name: getattr(obj, name) for name in obj.__dataclass_fields__}


@dataclass(slots=True)
class Outcome:
    """What happened in one trial, on seed 000's Table II scales.

    Attributes:
        prehensile_score: 0 fails to clutch, 1 slips right after lift-off, 2 slips
            mid-way, 3 slips close to landing, 4 complete move (fractions allowed).
        quality_score: 4 no visible modification ... 0 heavy bruises and tears.
        extras: campaign-specific values (``grasped_weight_g``, ``primitive``, ...).
    """

    success: bool
    prehensile_score: float
    quality_score: float
    peak_force_n: float = 0.0
    lift_height_m: float = 0.0
    duration_s: float = 0.0
    slip_time_s: float | None = None
    extras: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Outcome:
        return cls(**dict(data))


@dataclass(slots=True)
class TrialResult:
    """The worker's answer for one trial.

    ``status`` is ``done`` (an outcome, successful grasp or not), ``errored`` (an
    exception or physics failure: never a failed grasp) or ``interrupted`` (the
    station was lost: re-queue without counting an attempt). ``mcap`` carries the
    finished MCAP file's bytes; the scheduler writes it durably.
    """

    key: str
    status: TrialStatus
    outcome: Outcome | None = None
    error: str | None = None
    traceback: str | None = None
    mcap: bytes | None = None
    node: str = ""
    started_at: float = 0.0
    wall_s: float = 0.0


@dataclass(frozen=True, slots=True)
class TrainingJob:
    """A node of the campaign graph that produces an artifact (demonstrations, a fit).

    Attributes:
        kind: ``demonstrations``, ``fit`` or ``rl`` (reinforcement learning).
        object: the object demonstrated on / trained on (None when pooled).
        policy_type: for ``fit``, the registered policy id.
        params: job parameters (demonstration count and source, policy params...).
        depends_on: keys of the artifacts this job consumes, in order.
    """

    key: str
    kind: str
    object: str | None
    policy_type: str | None
    params: Mapping[str, Any]
    depends_on: tuple[str, ...]
    seed: int

    def to_dict(self) -> dict[str, Any]:
        d = _fields(self)
        d["params"] = dict(self.params)
        d["depends_on"] = list(self.depends_on)
        return d


@dataclass(frozen=True, slots=True)
class Backend:
    """A trial's ``backend`` string, parsed: ``sim``, ``null``, ``station:<name>`` or a lab's own.

    The one place that reads ``"station:<name>"``: ``kind`` is the registered backend
    (``workers.trial.BACKENDS``) and ``name`` what follows the colon (a station's name).
    """

    kind: str
    name: str = ""

    @classmethod
    def parse(cls, text: str) -> Backend:
        """``"station:arm1"`` -> ``Backend("station", "arm1")``; ``"sim"`` -> ``Backend("sim")``."""
        kind, _, name = text.partition(":")
        return cls(kind, name)

    @property
    def station(self) -> str | None:
        """The station's name for a ``station`` backend (``""`` when none was given), else None."""
        return self.name if self.kind == "station" else None

    def __str__(self) -> str:
        return f"{self.kind}:{self.name}" if self.name else self.kind


def station_backend(name: str) -> str:
    """``station:<name>``: the backend of a station's trials, and the Ray resource its node declares."""
    return str(Backend("station", name))
