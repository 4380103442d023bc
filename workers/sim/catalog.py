"""The object catalog: produce, shapes, tools and foods the simulated trials grasp.

Importable without MuJoCo: the orchestrator validates a campaign's object ids
against it before anything runs. Objects are data (``workers/sim/objects/*.yaml``);
a user adds one with :func:`load_catalog_file` and no code. Third-party packages
may also register objects under the ``graspcamp.objects`` entry-point group; the
target is an :class:`ObjectSpec`, a mapping of its fields, or a callable
returning either.

Sizes follow MuJoCo's geom ``size`` convention (radii and half-lengths, metres):
sphere ``(r,)``, ellipsoid ``(rx, ry, rz)``, box ``(hx, hy, hz)``, cylinder and
capsule ``(r, half_length)`` along the geom's z axis (tilt with ``euler_deg``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from workers.errors import UnknownIdError, WorkerError, close_matches, did_you_mean
from workers.registry import Registry

SHAPES: dict[str, int] = {"sphere": 1, "ellipsoid": 3, "box": 3, "cylinder": 2, "capsule": 2}
FAMILIES = ("produce", "shape", "tool", "household", "toy", "food")
OBJECTS_DIR = Path(__file__).resolve().parent / "objects"

# Third-party objects (entry points); built-in and YAML-loaded objects live in _SPECS.
OBJECTS = Registry("object", "graspcamp.objects")


class CatalogError(WorkerError):
    """A catalog file or an object override is malformed (located: file:line, field)."""


@dataclass(frozen=True, slots=True)
class ObjectSpec:
    """One graspable object, with the physical values the simulation uses.

    Attributes:
        id: catalog id (``navel_orange``).
        family: ``produce``, ``shape``, ``tool``, ``household``, ``toy`` or ``food``.
        shape: MuJoCo primitive: sphere, ellipsoid, box, cylinder or capsule.
        size_m: MuJoCo geom size (radii / half-lengths, metres).
        mass_kg: mass.
        friction: sliding friction coefficient against the finger pads.
        stiffness_n_per_m: whole-object contact stiffness (sets MuJoCo's soft contact).
        damping_ratio: contact damping ratio (1 = critically damped).
        modulus_pa: effective elastic modulus of the skin/flesh, for the Hertz
            estimate of contact pressure used by the bruising model.
        bruise_threshold_pa: mean contact pressure above which damage accumulates;
            None for objects that do not bruise (tools, rigid shapes).
        bruise_tolerance: bruising dose that drops the quality score by a factor e
            (contact force beyond the threshold force, relative to it, x seconds,
            summed over contacts; see workers.sim.monitor).
        euler_deg: resting orientation on the table (xyz Euler, degrees).
        rgba: display colour.
        description: what the object stands for.
        sources: where the values come from.
    """

    id: str
    family: str
    shape: str
    size_m: tuple[float, ...]
    mass_kg: float
    friction: float = 0.8
    stiffness_n_per_m: float = 2.0e4
    damping_ratio: float = 1.0
    modulus_pa: float = 1.0e6
    bruise_threshold_pa: float | None = None
    bruise_tolerance: float = 2.0
    euler_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    description: str = ""
    sources: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        problems = _problems(self)
        if problems:
            raise CatalogError(f"object {self.id!r}: " + "; ".join(problems))

    @property
    def half_extents_m(self) -> tuple[float, float, float]:
        """Half-extents of the object's axis-aligned box in its own frame (x, y, z)."""
        s = self.size_m
        if self.shape == "sphere":
            return (s[0], s[0], s[0])
        if self.shape in ("ellipsoid", "box"):
            return (s[0], s[1], s[2])
        if self.shape == "cylinder":
            return (s[0], s[0], s[1])
        return (s[0], s[0], s[1] + s[0])  # capsule

    @property
    def resting_half_extents_m(self) -> tuple[float, float, float]:
        """Half-extents in the world frame once placed with ``euler_deg``."""
        hx, hy, hz = self.half_extents_m
        rot = _euler_matrix(self.euler_deg)
        return tuple(  # type: ignore[return-value]
            abs(r[0]) * hx + abs(r[1]) * hy + abs(r[2]) * hz for r in rot
        )

    @property
    def volume_m3(self) -> float:
        s = self.size_m
        if self.shape == "sphere":
            return 4.0 / 3.0 * math.pi * s[0] ** 3
        if self.shape == "ellipsoid":
            return 4.0 / 3.0 * math.pi * s[0] * s[1] * s[2]
        if self.shape == "box":
            return 8.0 * s[0] * s[1] * s[2]
        if self.shape == "cylinder":
            return math.pi * s[0] ** 2 * 2.0 * s[1]
        return math.pi * s[0] ** 2 * 2.0 * s[1] + 4.0 / 3.0 * math.pi * s[0] ** 3

    @property
    def density_kg_m3(self) -> float:
        return self.mass_kg / self.volume_m3

    @property
    def curvature_radius_m(self) -> float:
        """Smallest surface radius of curvature (Hertz contact); boxes count as 5 cm."""
        s = self.size_m
        if self.shape == "box":
            return 0.05
        if self.shape in ("cylinder", "capsule"):
            return s[0]
        return min(s)

    @property
    def bruises(self) -> bool:
        return self.bruise_threshold_pa is not None

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d


FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(ObjectSpec))
OVERRIDABLE_FIELDS: tuple[str, ...] = tuple(f for f in FIELDS if f != "id")
_REQUIRED = ("family", "shape", "size_m", "mass_kg")
_TUPLE_FIELDS = {"size_m", "euler_deg", "rgba", "sources"}
_FLOAT_FIELDS = {
    "mass_kg", "friction", "stiffness_n_per_m", "damping_ratio", "modulus_pa",
    "bruise_threshold_pa", "bruise_tolerance",
}


def _problems(o: ObjectSpec) -> list[str]:
    out: list[str] = []
    if o.shape not in SHAPES:
        out.append(f"shape {o.shape!r} is not one of {', '.join(SHAPES)}")
    elif len(o.size_m) != SHAPES[o.shape]:
        out.append(f"size_m of a {o.shape} has {SHAPES[o.shape]} values, got {len(o.size_m)}")
    if any(not (s > 0) for s in o.size_m):
        out.append("size_m values must be > 0")
    if o.family not in FAMILIES:
        out.append(f"family {o.family!r} is not one of {', '.join(FAMILIES)}")
    for name in ("mass_kg", "stiffness_n_per_m", "damping_ratio", "modulus_pa", "bruise_tolerance"):
        if not (getattr(o, name) > 0):
            out.append(f"{name} must be > 0")
    if not (0 < o.friction <= 3):
        out.append("friction must be in (0, 3]")
    if o.bruise_threshold_pa is not None and not (o.bruise_threshold_pa > 0):
        out.append("bruise_threshold_pa must be > 0 or null")
    if len(o.euler_deg) != 3:
        out.append("euler_deg has 3 values")
    if len(o.rgba) != 4:
        out.append("rgba has 4 values")
    return out


def _euler_matrix(euler_deg: tuple[float, float, float]) -> list[list[float]]:
    """Rotation matrix of intrinsic x-y-z Euler angles (MuJoCo's default ``eulerseq``)."""
    a, b, c = (math.radians(v) for v in euler_deg)
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    rx: list[list[float]] = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]]
    ry: list[list[float]] = [[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]]
    rz: list[list[float]] = [[cc, -sc, 0.0], [sc, cc, 0.0], [0.0, 0.0, 1.0]]

    def mul(p: list[list[float]], q: list[list[float]]) -> list[list[float]]:
        return [[sum(p[i][k] * q[k][j] for k in range(3)) for j in range(3)] for i in range(3)]

    return mul(mul(rx, ry), rz)


# --------------------------------------------------------------------- building specs


def _coerce(id_: str, name: str, value: Any) -> Any:
    if name in _TUPLE_FIELDS:
        if isinstance(value, str) and name == "sources":
            return (value,)
        if not isinstance(value, list | tuple):
            raise CatalogError(f"object {id_!r}: {name} must be a list, got {value!r}")
        if name == "sources":
            return tuple(str(v) for v in value)
        try:
            return tuple(float(v) for v in value)  # float() also accepts "3.0e4"
        except (TypeError, ValueError) as e:
            raise CatalogError(f"object {id_!r}: {name} must be a list of numbers") from e
    if name in _FLOAT_FIELDS:
        if value is None and name == "bruise_threshold_pa":
            return None
        if isinstance(value, str):
            # PyYAML (YAML 1.1) reads 3.0e4 as a string; it needs 3.0e+4.
            try:
                return float(value)
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise CatalogError(f"object {id_!r}: {name} must be a number, got {value!r}")
        return float(value)
    if not isinstance(value, str):
        raise CatalogError(f"object {id_!r}: {name} must be a string, got {value!r}")
    return value


def _unknown_field(id_: str, name: str, allowed: tuple[str, ...]) -> CatalogError:
    hint = did_you_mean(name, allowed, n=3, choices="fields")
    return CatalogError(f"object {id_!r}: unknown field {name!r}", hint=hint)


def spec_from_mapping(id_: str, data: Mapping[str, Any]) -> ObjectSpec:
    """Build an :class:`ObjectSpec` from plain data (a YAML entry), validating every field."""
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name not in OVERRIDABLE_FIELDS:
            raise _unknown_field(id_, str(name), OVERRIDABLE_FIELDS)
        values[name] = _coerce(id_, name, value)
    missing = [r for r in _REQUIRED if r not in values]
    if missing:
        raise CatalogError(f"object {id_!r}: missing {', '.join(missing)}")
    return ObjectSpec(id=id_, **values)


def apply_overrides(spec: ObjectSpec, overrides: Mapping[str, Any] | None) -> ObjectSpec:
    """A copy of ``spec`` with some fields replaced (a campaign's ``object_overrides``)."""
    if not overrides:
        return spec
    values: dict[str, Any] = {}
    for name, value in overrides.items():
        if name not in OVERRIDABLE_FIELDS:
            raise _unknown_field(spec.id, str(name), OVERRIDABLE_FIELDS)
        values[name] = _coerce(spec.id, name, value)
    return dataclasses.replace(spec, **values)


def validate_overrides(overrides: Mapping[str, Any]) -> None:
    """Raise :class:`CatalogError` for an unknown override field (for spec validation)."""
    for name in overrides:
        if name not in OVERRIDABLE_FIELDS:
            raise _unknown_field("<overrides>", str(name), OVERRIDABLE_FIELDS)


# --------------------------------------------------------------------- files


_SPECS: dict[str, ObjectSpec] = {}
_ORIGIN: dict[str, str] = {}
_BUILTINS_LOADED = False


def _mapping_lines(path: Path, text: str) -> dict[tuple[str, ...], int]:
    """1-based line of every mapping key in a YAML document, by key path."""
    import yaml

    lines: dict[tuple[str, ...], int] = {}

    def walk(node: Any, prefix: tuple[str, ...]) -> None:
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                k = (*prefix, str(key.value))
                lines[k] = key.start_mark.line + 1
                walk(value, k)

    # On a YAML error the parse itself reports the location.
    with contextlib.suppress(yaml.YAMLError):
        walk(yaml.compose(text, Loader=yaml.SafeLoader), ())
    return lines


def _parse_file(path: Path) -> list[ObjectSpec]:
    import yaml

    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise CatalogError(f"{path}: cannot read: {e.strerror}") from e
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        raise CatalogError(f"{where}: invalid YAML: {getattr(e, 'problem', e)}") from e
    if not isinstance(doc, Mapping) or not isinstance(doc.get("objects"), Mapping):
        raise CatalogError(
            f"{path}:1: a catalog file is a mapping with an 'objects:' mapping of id -> fields",
            hint="see workers/sim/objects/produce.yaml",
        )
    extra = [k for k in doc if k != "objects"]
    lines = _mapping_lines(path, text)
    if extra:
        raise CatalogError(f"{path}:{lines.get((str(extra[0]),), 1)}: unknown key {extra[0]!r}",
                           hint="only 'objects' is allowed at the top level")
    specs = []
    for id_, data in doc["objects"].items():
        line = lines.get(("objects", str(id_)), 1)
        if not isinstance(data, Mapping):
            raise CatalogError(f"{path}:{line}: object {id_!r} must be a mapping of fields")
        try:
            specs.append(spec_from_mapping(str(id_), data))
        except CatalogError as e:
            # Point at the offending field's line when the message names one.
            for name in data:
                if repr(str(name)) in e.message or f" {name} " in f" {e.message} ":
                    line = lines.get(("objects", str(id_), str(name)), line)
                    break
            raise CatalogError(f"{path}:{line}: {e.message}", hint=e.hint) from e
    return specs


def load_catalog_file(path: str | Path, *, replace: bool = False) -> list[str]:
    """Add every object of a YAML catalog file; returns the ids added.

    The file is validated completely before anything is added (all or nothing).

    Args:
        path: a YAML file ``objects: {id: {family, shape, size_m, mass_kg, ...}}``.
        replace: allow redefining an id that is already known.
    """
    _ensure_builtins()
    path = Path(path)
    specs = _parse_file(path)
    if not replace:
        for s in specs:
            if s.id in _SPECS and _ORIGIN.get(s.id) != str(path):
                raise CatalogError(
                    f"{path}: object {s.id!r} is already defined in {_ORIGIN[s.id]}",
                    hint="pick another id, or pass replace=True",
                )
    for s in specs:
        _SPECS[s.id] = s
        _ORIGIN[s.id] = str(path)
    return [s.id for s in specs]


def _ensure_builtins() -> None:
    global _BUILTINS_LOADED
    if _BUILTINS_LOADED:
        return
    _BUILTINS_LOADED = True
    for path in sorted(OBJECTS_DIR.glob("*.yaml")):
        for s in _parse_file(path):
            if s.id in _SPECS:
                raise CatalogError(f"{path}: object {s.id!r} also defined in {_ORIGIN[s.id]}")
            _SPECS[s.id] = s
            _ORIGIN[s.id] = str(path)


# --------------------------------------------------------------------- lookup


def object_ids() -> list[str]:
    """Every known object id, sorted (built-in, YAML-added and plugin objects)."""
    _ensure_builtins()
    return sorted(set(_SPECS) | set(OBJECTS.ids()))


def _plugin_spec(id_: str) -> ObjectSpec:
    target: Any = OBJECTS.load(id_)
    if callable(target) and not isinstance(target, ObjectSpec):
        target = target()
    if isinstance(target, ObjectSpec):
        return target if target.id == id_ else dataclasses.replace(target, id=id_)
    if isinstance(target, Mapping):
        return spec_from_mapping(id_, target)
    raise CatalogError(f"object plugin {id_!r} is neither an ObjectSpec nor a mapping")


def get_object(id_: str, overrides: Mapping[str, Any] | None = None) -> ObjectSpec:
    """The object ``id_`` with ``overrides`` applied.

    Raises:
        UnknownIdError: ``id_`` is not in the catalog (with a 'did you mean').
        CatalogError: an override names an unknown field or has a bad value.
    """
    _ensure_builtins()
    spec = _SPECS.get(id_)
    if spec is None:
        if id_ in OBJECTS:
            spec = _plugin_spec(id_)
        else:
            known = object_ids()
            raise UnknownIdError("object", id_, close_matches(id_, known), known)
    return apply_overrides(spec, overrides)


def iter_objects(family: str | None = None) -> Iterator[ObjectSpec]:
    """Every object (optionally of one family), in id order."""
    for id_ in object_ids():
        s = get_object(id_)
        if family is None or s.family == family:
            yield s


def origin(id_: str) -> str:
    """The file an object was loaded from (``"plugin"`` for entry-point objects)."""
    get_object(id_)
    return _ORIGIN.get(id_, "plugin")


__all__ = [
    "FAMILIES", "OBJECTS", "OVERRIDABLE_FIELDS", "SHAPES", "CatalogError", "ObjectSpec",
    "apply_overrides", "get_object", "iter_objects", "load_catalog_file", "object_ids",
    "origin", "spec_from_mapping", "validate_overrides",
]
