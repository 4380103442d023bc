"""The pydantic models of a campaign's YAML: frozen, ``extra="forbid"``, strict types.

Field types and ranges live here; the rules that need the whole spec or the
registries (``orchestrator.campaign.checks``) run when
``orchestrator.campaign.spec.CampaignSpec`` is built on :class:`CampaignFields`.

What trials receive (``TrialSpec`` mappings, see ``orchestrator.campaign.expand``):
``randomization`` = the fields of :class:`Randomization` (ranges as
``[lo, hi]``), ``success`` = :class:`Success` without unset fields, ``logging`` =
``{"enabled", "rate_hz"}``, ``sim`` = ``{"duration_s", "timestep_s",
"control_hz"}`` plus the optional settings the campaign set,
``object_overrides`` = the catalog fields the campaign set, ``operator`` =
``{"blinded": bool}`` for station trials (``{}`` otherwise).
"""

from __future__ import annotations

import typing
from types import UnionType
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    WithJsonSchema,
    create_model,
    field_validator,
    model_validator,
)

from orchestrator.store.layout import reserved_name
from workers.sim import catalog, randomize, settings

NAME_PATTERN = r"^[A-Za-z][A-Za-z0-9_-]{0,63}$"
CAMPAIGN_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
BACKEND_PATTERN = r"^[a-z][a-z0-9_-]*(:[A-Za-z0-9][A-Za-z0-9_.-]*)?$"
MAX_SEED = 2**63 - 1


class _Model(BaseModel):
    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        allow_inf_nan=False,
        use_attribute_docstrings=True,
    )


Float = Annotated[float, Strict()]
PosFloat = Annotated[float, Strict(), Field(gt=0)]
NonNegFloat = Annotated[float, Strict(), Field(ge=0)]
Fraction = Annotated[float, Strict(), Field(ge=0, lt=1)]
Score = Annotated[float, Strict(), Field(ge=0, le=4)]
Name = Annotated[str, Strict(), Field(pattern=NAME_PATTERN)]
PolicySelector = Annotated[str, Strict(), Field(pattern=r"^[A-Za-z][A-Za-z0-9_-]{0,63}(\[[^\n]{1,1000}\])?$")]
"""A policy, or a sweep's variant(s): ``trpo[batch_size=40000,seed=1]`` (orchestrator.campaign.sweeps)."""
Seed = Annotated[int, Strict(), Field(ge=0, le=MAX_SEED)]
Backend = Annotated[str, Strict(), Field(pattern=BACKEND_PATTERN)]


def _scalar(value: Any) -> Any:
    if isinstance(value, str | int | float | bool):
        return value
    raise ValueError("must be a string, number or boolean")


Scalar = Annotated[StrictBool | StrictInt | StrictFloat | StrictStr, BeforeValidator(_scalar)]


def _to_range(value: Any) -> Any:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return (value, value)
    if isinstance(value, list | tuple) and len(value) != 2:
        raise ValueError("must be a number or a [low, high] pair")
    return value


def _ordered(value: tuple[float, float]) -> tuple[float, float]:
    if value[0] > value[1]:
        raise ValueError(f"low {value[0]} is above high {value[1]}")
    return value


def _range_schema(minimum: str) -> WithJsonSchema:
    number = {"type": "number", minimum: 0}
    return WithJsonSchema(
        {"anyOf": [number, {"type": "array", "items": number, "minItems": 2, "maxItems": 2}]}
    )


NonNegRange = Annotated[
    tuple[NonNegFloat, NonNegFloat],
    BeforeValidator(_to_range),
    AfterValidator(_ordered),
    _range_schema("minimum"),
]
PosRange = Annotated[
    tuple[PosFloat, PosFloat],
    BeforeValidator(_to_range),
    AfterValidator(_ordered),
    _range_schema("exclusiveMinimum"),
]


# ----------------------------------------------------------------------------- objects


def _override_type(hint: Any) -> Any:
    """A catalog field's type, made strict for validation of campaign overrides."""
    if hint is float:
        return StrictFloat
    if hint is str:
        return StrictStr
    if hint is int:
        return StrictInt
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple[_override_type(args[0]), ...]  # type: ignore[misc]
        return tuple.__class_getitem__(tuple(_override_type(a) for a in args))
    if origin in (typing.Union, UnionType):
        members = [_override_type(a) for a in args if a is not type(None)]
        if len(members) == 1 and len(args) == 2:
            return members[0] | None
    return Any


class ObjectEntryBase(_Model):
    """Per-campaign overrides of one catalog object (any ``ObjectSpec`` field but ``id``)."""

    @model_validator(mode="before")
    @classmethod
    def _empty_is_no_override(cls, data: Any) -> Any:
        return {} if data is None else data

    def overrides(self) -> dict[str, Any]:
        """The fields this campaign set (an explicit ``null`` counts as set)."""
        return self.model_dump(mode="json", exclude_unset=True)


_HINTS = typing.get_type_hints(catalog.ObjectSpec)
if TYPE_CHECKING:
    ObjectEntry = ObjectEntryBase
else:
    # Built from the catalog's own fields so the two never drift apart.
    ObjectEntry = create_model(
        "ObjectEntry",
        __base__=ObjectEntryBase,
        **{
            name: (
                _override_type(_HINTS[name]) | None,
                Field(None, description=f"override of the catalog's {name}"),
            )
            for name in catalog.OVERRIDABLE_FIELDS
        },
    )


# ----------------------------------------------------------------------------- policies


class Randomization(_Model):
    """Per-trial variation. A block or a training section may override any field, and a
    condition axis named like a field sets it per trial."""

    pose_jitter_m: Annotated[float, Strict(), Field(ge=0, le=randomize.MAX_POSE_JITTER_M)] = randomize.DEFAULT_POSE_JITTER_M
    """Uniform jitter of the object's placement on the table (metres, each of x and y)."""
    yaw_jitter_deg: Annotated[float, Strict(), Field(ge=0, le=randomize.MAX_YAW_JITTER_DEG)] = 0.0
    """Uniform jitter of the object's yaw (degrees)."""
    size_variation: Fraction = 0.0
    """Biological size variation: relative half-width of a uniform scale of size_m."""
    mass_variation: Fraction = 0.0
    """Relative half-width of a uniform scale of mass_kg."""
    friction_variation: Fraction = 0.0
    """Relative half-width of a uniform scale of friction."""
    density_scale: PosRange = (1.0, 1.0)
    """Multiplier of the object's density (mass at fixed size): a number or [low, high]."""
    sensor_noise: NonNegRange = (0.0, 0.0)
    """Standard deviation of additive noise on the observations: a number or [low, high]."""

    def overrides(self) -> dict[str, Any]:
        return self.model_dump(mode="json", exclude_unset=True)


class Resources(_Model):
    """What one training job asks the cluster for (Ray task resources)."""

    cpus: Annotated[int, Strict(), Field(ge=1, le=1024)] = 1
    """CPU cores: the job's Ray CPUs and its torch threads."""
    gpus: Annotated[float, Strict(), Field(ge=0, le=64)] = 0.0
    """GPUs (fractions share one); a job asking for more than the cluster has waits, with the
    reason in ``graspcamp status``."""


class Training(_Model):
    """How a trainable policy is trained; its fit is cached by content, so campaigns share it."""

    demonstrations: Annotated[int, Strict(), Field(ge=1, le=100_000)] | None = None
    """Teleoperated demonstrations recorded per training object (seed 000: 50)."""
    source: Literal["haptic", "non_haptic"] | None = None
    """Demonstration interface; default: what the policy type declares it learns from."""
    min_rating: Score = 3.0
    """Demonstrations rated below this prehensile score (0-4) are not learned from."""
    objects: Annotated[tuple[StrictStr, ...], Field(min_length=1)] | None = None
    """Training objects. Default: every object some block trains on (the 'same' and
    mapped trained_on objects of per-object policies)."""
    randomization: Randomization | None = None
    """Overrides of the campaign's randomization while demonstrating / training."""
    params: dict[str, Any] = {}
    """Training hyperparameters passed to the fit (e.g. RL timesteps)."""
    seed: Seed = 0
    """Training seed; part of the artifact's content key."""
    resources: Resources = Resources()
    """Cluster resources of each training job (reinforcement learning); not part of the key."""


class PolicyEntry(_Model):
    """A named policy of the campaign: a registered type and its parameters."""

    type: StrictStr
    """Registered policy id (e.g. svr-wht-v1); see workers.policies.POLICIES."""
    params: dict[str, Any] = {}
    """Parameters passed to the policy's factory."""
    train: Training | None = None
    """Required for types that must be trained, refused for the others."""
    sweep: dict[StrictStr, Annotated[tuple[Any, ...], Field(min_length=1)]] = {}
    """Values to sweep, by path (``params.<key>``, ``train.params.<key>``, ``train.seed``):
    one policy variant per combination, named ``name[key=value,...]`` (see
    ``orchestrator.campaign.sweeps``); blocks naming the policy run every variant."""


# ----------------------------------------------------------------------------- blocks


def _check_trained_on(value: Any) -> Any:
    if isinstance(value, str):
        if value not in ("same", "transfer"):
            raise ValueError(
                f"must be 'same', 'transfer' or a mapping object -> trained object, got {value!r}"
            )
        return value
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(v, str):
                raise ValueError(f"{k!r} must map to an object id, got {v!r}")
        return value
    raise ValueError("must be 'same', 'transfer' or a mapping test object -> trained object")


TrainedOn = Annotated[
    Literal["same", "transfer"] | dict[str, str],
    BeforeValidator(_check_trained_on),
]


class Conditions(_Model):
    """Named axes of trial conditions: cartesian axes are crossed, zip axes walk together
    (equal lengths) and are crossed with the rest; exclude drops matching combinations."""

    cartesian: dict[Name, Annotated[tuple[Scalar, ...], Field(min_length=1)]] = {}
    zip: dict[Name, Annotated[tuple[Scalar, ...], Field(min_length=1)]] = {}
    exclude: tuple[Annotated[dict[Name, Scalar], Field(min_length=1)], ...] = ()


class Block(_Model):
    """Policies x test objects x conditions, `trials` times each."""

    name: Name
    """Unique; part of every trial key (renaming a block re-keys its trials)."""
    description: str = ""
    policies: Annotated[tuple[Name, ...], Field(min_length=1)]
    """Policy names (keys of the campaign's policies)."""
    objects: Annotated[tuple[StrictStr, ...], Field(min_length=1)] | None = None
    """Test objects; default: every campaign object, in sorted order."""
    trials: Annotated[int, Strict(), Field(ge=1, le=1_000_000)]
    """Trials per cell."""
    trained_on: TrainedOn = "same"
    """'same' (each object with a policy trained on it), a mapping test object ->
    trained object (others stay 'same'), or 'transfer': every training object on every
    other test object. Untrained and pooled policies ignore it."""
    conditions: Conditions | None = None
    backend: Backend | None = None
    """Override of the campaign backend for this block."""
    randomization: Randomization | None = None
    """Overrides of the campaign randomization for this block."""


# ----------------------------------------------------------------------------- the rest


class Success(_Model):
    """When a trial counts as a successful grasp (seed 000 Table II scales)."""

    min_prehensile: Score = 4.0
    min_quality: Score = 0.0
    target_weight_g: PosFloat | None = None
    """Portioning campaigns (seed 003): the weight to grasp."""
    weight_tolerance_g: PosFloat | None = None

    def to_trial(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.model_dump().items() if v is not None}


class Comparison(_Model):
    """One statistical comparison of two policies in the report.

    ``a`` and ``b`` name a policy, one variant of a swept policy, all its variants
    (the swept policy's name) or those agreeing on some keys (``trpo[batch_size=40000]``:
    every seed of that batch size); a side of several variants pools their trials."""

    a: PolicySelector
    b: PolicySelector
    test: Literal["wilcoxon", "mcnemar"] = "wilcoxon"
    pair_by: Literal["object", "cell"] = "object"
    """object: one pair per test object (rates); cell: per (object, condition) cell."""
    metric: Literal["success", "prehensile_score", "quality_score"] = "success"
    blocks: Annotated[tuple[Name, ...], Field(min_length=1)] | None = None
    """Only trials of these blocks; default: every block."""


class Analysis(_Model):
    alpha: Annotated[float, Strict(), Field(gt=0, lt=1)] = 0.05
    holm: StrictBool = True
    """Holm-correct the p-values of all comparisons together."""
    comparisons: tuple[Comparison, ...] = ()


class Logging(_Model):
    """Per-trial MCAP logging."""

    enabled: StrictBool = True
    rate_hz: Annotated[float, Strict(), Field(gt=0, le=1000)] = 50.0


class Sim(_Model):
    """Simulation settings; a condition axis named like a field sets it per trial.
    Unset optional fields are left to the simulator's defaults."""

    duration_s: Annotated[float, Strict(), Field(gt=0, le=600)] = settings.DEFAULT_DURATION_S
    timestep_s: Annotated[float, Strict(), Field(gt=0, le=0.05)] = settings.DEFAULT_TIMESTEP_S
    control_hz: Annotated[float, Strict(), Field(gt=0, le=10_000)] = settings.DEFAULT_CONTROL_HZ
    max_lin_speed: PosFloat | None = None
    """Wrist linear speed at full action (m/s)."""
    max_ang_speed: PosFloat | None = None
    """Wrist angular speed at full action (rad/s)."""
    reward: Literal["reach_lift", "lift", "none"] | None = None
    """Reward of RL training episodes (seed 002's shaped reach_lift)."""
    reward_epsilon_m: PosFloat | None = None
    """Reach radius of reach_lift (default: twice the object's radius)."""
    plan: dict[str, Any] | None = None
    """Options of the nominal prehensile move (workers.sim.plan.PlanOptions fields)."""
    grasps_per_trial: Annotated[int, Strict(), Field(ge=1, le=10_000)] | None = None
    """Grasps in a row per trial from one tray (seed 003's portioning: the paper's
    evaluation trial is 100 grasps); other backends ignore it."""

    def to_trial(self) -> dict[str, Any]:
        return self.model_dump(mode="json", exclude_none=True)


class Operator(_Model):
    """What the operator console of a hardware-station trial shows."""

    blinded: StrictBool = True
    """Hide the policy from the operator who places the object and scores the grasp."""


def _not_reserved(name: str) -> str:
    why = reserved_name(name)
    if why:
        raise ValueError(f"{name!r} {why}: choose another name")
    return name


CampaignName = Annotated[
    str, Strict(), Field(pattern=CAMPAIGN_NAME_PATTERN), AfterValidator(_not_reserved)
]


class CampaignFields(_Model):
    """The fields of a campaign, before the cross-reference rules.

    ``orchestrator.campaign.spec.CampaignSpec`` adds those rules; the checks, the plan
    and the keys read this base, so they need not import the class that calls them.
    """

    name: CampaignName
    """Safe as a file name; part of every trial key."""
    description: str = ""
    seed: Seed
    """Master seed; every trial seed derives from it."""
    backend: Backend = "sim"
    """sim, null (no physics) or station:<name>."""
    objects: Annotated[dict[StrictStr, ObjectEntry], Field(min_length=1)]
    """Catalog ids -> overrides (a list of ids means no overrides)."""
    policies: Annotated[dict[Name, PolicyEntry], Field(min_length=1)]
    blocks: Annotated[tuple[Block, ...], Field(min_length=1)]
    randomization: Randomization = Randomization()
    success: Success = Success()
    retries: Annotated[int, Strict(), Field(ge=0, le=10)] = 2
    """Re-runs of a trial that errored (an error is never a failed grasp)."""
    analysis: Analysis = Analysis()
    logging: Logging = Logging()
    sim: Sim = Sim()
    operator: Operator = Operator()

    @field_validator("objects", mode="before")
    @classmethod
    def _list_of_ids(cls, value: Any) -> Any:
        if isinstance(value, list) and all(isinstance(v, str) for v in value):
            return dict.fromkeys(value)
        return value

    def block(self, name: str) -> Block:
        """The block called ``name`` (KeyError if none)."""
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)
