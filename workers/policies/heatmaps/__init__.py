"""Human contact heat maps H^k (seed 000, Sec. III-A and eq. 7): 27 weights per produce.

One weight per taxel of the simulated hand, in the order of the env's ``f_prs``
observation (see ``TAXELS``). ``svr-wh`` and ``svr-wht`` multiply the normalised taxel
inputs by these weights, so the sensors a human hand uses most on that produce count
most in the SVR's kernel distance.

Defaults ship as data in ``default.csv`` (one row per produce of the catalog). They are
**not measurements**: the paper's paint-transfer maps are not public, so the defaults
come from the contact model in ``derive_heatmap`` (written down there and in
``README.md`` beside this file), which reproduces the paper's qualitative findings:
distal phalanges are used most, proximal phalanges vary most between produce, and
there are no palm sensors (the palm's contact is dropped). ``python -m
workers.policies.heatmaps`` regenerates the file from the catalog; a test checks the
file matches the model. Measured maps come in through ``load_heatmap_file`` (CSV or
NPY), or inline as 27 numbers in a policy's ``heatmap`` parameter.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from workers.errors import WorkerError, did_you_mean

FINGERS = ("f1", "f2", "thumb")
N_PROXIMAL = 5
N_DISTAL = 4
TAXELS: tuple[str, ...] = tuple(
    f"{finger}_{part}{i}"
    for finger in FINGERS
    for part, n in (("prox", N_PROXIMAL), ("dist", N_DISTAL))
    for i in range(n)
)
"""Taxel names in ``f_prs`` order: per finger, proximal 0 (MCP end) .. 4, distal 0 .. 3 (tip)."""
N_TAXELS = len(TAXELS)

DEFAULT_FILE = Path(__file__).with_name("default.csv")

# Contact model constants (human hand anthropometry, see derive_heatmap). They describe
# the hand, not a result: they are fixed before any grasp is simulated.
PINCH_DIAMETER_M = 0.045
"""Below this size people grasp with the finger pads only (distal-only contact)."""
ENVELOP_DIAMETER_M = 0.11
"""From this size on the object fills the hand: proximal phalanges in full contact."""
PROXIMAL_MAX = 0.8
"""Proximal contact never reaches the pads' intensity (the pads lead every grasp)."""
THUMB_FACTOR = 1.0
FINGER_FACTOR = 0.9
"""The opposing thumb carries the reaction of both fingers; fingers slightly less paint."""
ELONGATION_GAIN = 0.25
"""Elongated produce (aubergine) is wrapped along its length: more proximal contact."""


class HeatmapError(WorkerError):
    """A heat-map file or value that cannot be used."""


def derive_heatmap(size_m: float, elongation: float = 1.0) -> np.ndarray:
    """The default H^k of a produce of characteristic diameter ``size_m``.

    Model (one enveloping "precision ball" grasp, as in the paper's Sec. III-B):

    1. Distal phalanges touch in every grasp. Along the pad the contact peaks at the
       pulp, just short of the tip: taxel j of 4 (0 = DIP end, 3 = tip) gets
       ``0.7 + 0.3 * sin(pi * (j + 1) / 5)`` (1.0 at the pulp, 0.88 at the tip).
    2. Proximal contact grows with size: ``p = PROXIMAL_MAX * s`` with
       ``s = clip((d - PINCH) / (ENVELOP - PINCH), 0, 1) ** 0.75`` and
       ``d = size_m * (1 + ELONGATION_GAIN * (elongation - 1))``. The contact spreads
       from the PIP end of the phalanx towards the MCP end as ``s`` grows: taxel i of 5
       (0 = MCP end) at position ``u = (i + 0.5) / 5`` gets ``p`` if ``1 - u <= s`` and
       decays as ``exp(-(1 - u - s) / 0.15)`` beyond. Small produce thus lights only the
       proximal taxels next to the PIP joint, weakly.
    3. The thumb opposes both fingers: its weights are ``THUMB_FACTOR``, the fingers'
       ``FINGER_FACTOR`` times the above. The palm has no taxels and is dropped.
    4. The map is scaled so that its maximum is 1.

    Returns:
        27 weights in ``TAXELS`` order, in (0, 1].
    """
    if not (math.isfinite(size_m) and size_m > 0):
        raise HeatmapError(f"heat map: object size must be a positive length, got {size_m!r}")
    d = size_m * (1.0 + ELONGATION_GAIN * (max(elongation, 1.0) - 1.0))
    s = min(max((d - PINCH_DIAMETER_M) / (ENVELOP_DIAMETER_M - PINCH_DIAMETER_M), 0.0), 1.0) ** 0.75
    p = PROXIMAL_MAX * s
    prox = []
    for i in range(N_PROXIMAL):
        gap = 1.0 - (i + 0.5) / N_PROXIMAL - s
        prox.append(p if gap <= 0 else p * math.exp(-gap / 0.15))
    dist = [0.7 + 0.3 * math.sin(math.pi * (j + 1) / (N_DISTAL + 1)) for j in range(N_DISTAL)]
    # A floor keeps every taxel in the kernel (a zero weight would blind the SVR to it).
    per_finger = np.maximum(np.array(prox + dist), 0.02)
    h = np.concatenate([per_finger * (THUMB_FACTOR if f == "thumb" else FINGER_FACTOR) for f in FINGERS])
    return h / h.max()


def validate_heatmap(values: Any, where: str) -> np.ndarray:
    """27 finite, non-negative weights, not all zero, as a float array."""
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as e:
        raise HeatmapError(f"{where}: heat map must be {N_TAXELS} numbers: {e}") from e
    if arr.size != N_TAXELS:
        raise HeatmapError(
            f"{where}: heat map has {arr.size} values, expected {N_TAXELS}",
            hint="one weight per taxel, in the order " + ", ".join(TAXELS[:3]) + ", ...",
        )
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        bad = int(np.flatnonzero(~np.isfinite(arr) | (arr < 0))[0])
        raise HeatmapError(f"{where}: heat-map weight {TAXELS[bad]} = {float(arr[bad]):g} is not a finite number >= 0")
    if not np.any(arr > 0):
        raise HeatmapError(f"{where}: heat map is all zeros", hint="at least one taxel must have weight > 0")
    return arr


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_csv_rows(text: str, where: str) -> dict[str, np.ndarray]:
    """``object,<27 weights>`` rows (a header line naming the taxels is optional).

    A file holding a single row of 27 numbers maps to the key ``""`` (any object).
    """
    rows: dict[str, np.ndarray] = {}
    for lineno, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        cells = [c.strip() for c in row]
        if not cells or not any(cells) or cells[0].startswith("#"):
            continue
        if cells[0] in ("object", "produce") or (len(cells) > 1 and cells[1] == TAXELS[0]):
            continue  # header
        here = f"{where}:{lineno}"
        if _is_number(cells[0]):
            name, nums = "", cells
        else:
            name, nums = cells[0], cells[1:]
        try:
            values = [float(c) for c in nums]
        except ValueError as e:
            raise HeatmapError(f"{here}: {e}", hint="rows are 'object,w1,...,w27' with numeric weights") from e
        if name in rows:
            raise HeatmapError(f"{here}: second row for {name or 'the heat map'!r}")
        rows[name] = validate_heatmap(values, here)
    if not rows:
        raise HeatmapError(f"{where}: no heat-map rows", hint="write 'object,w1,...,w27' rows")
    return rows


def load_heatmap_file(path: str | Path, object_id: str | None = None) -> np.ndarray:
    """A measured heat map from ``path``: CSV (``object,w1..w27`` rows, or one row of
    27 numbers) or NPY (shape ``(27,)``).

    Args:
        path: the file.
        object_id: which CSV row to take; needed when the file has several.
    """
    p = Path(path)
    where = str(p)
    if not p.is_file():
        raise HeatmapError(f"heat-map file {where} not found", hint="give a .csv or .npy path")
    if p.suffix.lower() == ".npy":
        try:
            arr = np.load(p, allow_pickle=False)
        except (ValueError, OSError) as e:
            raise HeatmapError(f"{where}: not a readable .npy array: {e}") from e
        if arr.ndim != 1:
            raise HeatmapError(f"{where}: heat map must have shape ({N_TAXELS},), got {arr.shape}")
        return validate_heatmap(arr, where)
    rows = _read_csv_rows(p.read_text(), where)
    if "" in rows:
        return rows[""]
    if object_id is not None and object_id in rows:
        return rows[object_id]
    if len(rows) == 1 and object_id is None:
        return next(iter(rows.values()))
    raise HeatmapError(
        f"{where}: no heat-map row for object {object_id!r}",
        hint=did_you_mean(object_id or "", rows, n=2, choices="rows"),
    )


_DEFAULTS: dict[str, np.ndarray] | None = None


def default_heatmaps() -> dict[str, np.ndarray]:
    """The shipped defaults, produce id -> 27 weights."""
    global _DEFAULTS
    if _DEFAULTS is None:
        _DEFAULTS = _read_csv_rows(DEFAULT_FILE.read_text(), str(DEFAULT_FILE))
    return _DEFAULTS


def heatmap_for(object_id: str, spec: Any | None = None, param: Any = None) -> np.ndarray:
    """The H^k a fit uses for ``object_id``.

    Args:
        object_id: the trained-on object.
        spec: its catalog ``ObjectSpec``, used to derive a map when no default row exists.
        param: the policy's ``heatmap`` parameter: None (default), 27 numbers, a file
            path, or ``{"file": path, "object": row}``.
    """
    if param is None:
        defaults = default_heatmaps()
        if object_id in defaults:
            return defaults[object_id]
        if spec is None:
            raise HeatmapError(f"no default heat map for {object_id!r}", hint="pass heatmap: FILE.csv")
        size, elongation = object_dimensions(spec)
        return derive_heatmap(size, elongation)
    if isinstance(param, str):
        return load_heatmap_file(param, object_id)
    if isinstance(param, Mapping):
        return load_heatmap_file(param["file"], param.get("object", object_id))
    if isinstance(param, Sequence):
        return validate_heatmap(list(param), "policy parameter 'heatmap'")
    raise HeatmapError(f"policy parameter 'heatmap': expected a file path or {N_TAXELS} numbers, got {param!r}")


def object_dimensions(spec: Any) -> tuple[float, float]:
    """(grasped diameter, elongation >= 1) of a catalog ``ObjectSpec``.

    The hand closes around the object's two shorter axes (an aubergine lying on the
    table is grasped across its girth): the diameter is their mean full extent, the
    elongation the long axis over it.
    """
    dims = sorted(2.0 * float(h) for h in spec.resting_half_extents_m)
    short = (dims[0] + dims[1]) / 2.0
    return short, dims[2] / short


def write_default_file(specs: Mapping[str, Any], path: Path = DEFAULT_FILE) -> None:
    """Regenerate ``default.csv`` from catalog specs (produce id -> ObjectSpec)."""
    lines = [
        "# Default heat maps H^k: derived by workers.policies.heatmaps.derive_heatmap "
        "from catalog sizes (not measurements; see README.md)",
        "object," + ",".join(TAXELS),
    ]
    for oid in sorted(specs):
        size, elongation = object_dimensions(specs[oid])
        h = derive_heatmap(size, elongation)
        lines.append(oid + "," + ",".join(f"{v:.4f}" for v in h))
    path.write_text("\n".join(lines) + "\n")


SEED000_PRODUCE = (
    "aubergine", "bell_pepper", "lettuce", "navel_orange", "beef_tomato", "tangerine", "plum_tomato",
)
