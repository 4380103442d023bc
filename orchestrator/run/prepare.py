"""From a spec to a stored campaign: create it, continue it, or refuse a changed spec.

``prepare_campaign`` is what ``graspcamp run SPEC`` (and the service's submit)
does before ``scheduler.run_campaign``:

- a new campaign name: expand the spec, store the campaign, its trials (pending,
  in expansion order) and its training jobs, all in one transaction;
- a name already stored with the same spec hash: nothing to do, the run
  continues where the last one stopped (exact resume);
- a name stored with another spec hash: ``SpecChangedError`` listing what
  changed, field by field, unless the caller gives ``as_name`` (a new campaign,
  with new trial keys).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.errors import GraspcampError

if TYPE_CHECKING:
    from orchestrator.campaign.spec import CampaignSpec
    from orchestrator.store.sqlite import Store

MAX_CHANGES_SHOWN = 40


class SpecChangedError(GraspcampError):
    """The campaign exists with a different spec.

    Attributes:
        changes: one line per changed field (``blocks[0].trials: 30 -> 40``).
    """

    def __init__(self, name: str, changes: list[str]) -> None:
        n = len(changes)
        super().__init__(
            f"campaign {name!r} already exists with a different spec ({n} change{'s' * (n != 1)})",
            hint=f"run it as a new campaign with --as NEW_NAME, or continue the stored one "
            f"with `graspcamp resume {name}`",
        )
        self.name = name
        self.changes = changes


@dataclass(frozen=True, slots=True)
class Prepared:
    """What ``prepare_campaign`` found or made.

    Attributes:
        created: True for a new campaign, False when an identical one continues.
    """

    name: str
    created: bool
    total: int
    jobs: int
    spec_hash: str


def prepare_campaign(
    store: Store,
    spec_path: str | Path | None = None,
    *,
    text: str | None = None,
    source: str | None = None,
    as_name: str | None = None,
    owner: str = "",
    priority: int = 0,
) -> Prepared:
    """Load a spec (a file, or ``text`` named ``source``) and make sure it is stored.

    Raises:
        SpecError: the spec is invalid (located problems).
        SpecChangedError: the campaign exists with another spec.
    """
    from orchestrator.campaign import spec as spec_mod

    if text is None:
        if spec_path is None:
            raise GraspcampError("prepare_campaign needs a spec path or text")
        spec = spec_mod.load(spec_path)
        text = Path(spec_path).read_text(encoding="utf-8-sig")
        source = source or str(spec_path)
    else:
        spec = spec_mod.load_text(text, source or "<text>")
    if as_name is not None:
        spec = rename(spec, as_name)
    digest = spec_mod.spec_hash(spec)
    existing = store.find_campaign(spec.name)
    if existing is not None:
        if existing.spec_hash == digest:
            return Prepared(spec.name, False, existing.total, len(store.jobs(spec.name)), digest)
        raise SpecChangedError(spec.name, spec_changes(existing.spec_yaml, existing.name, spec))
    from orchestrator.campaign.expand import count, iter_trials

    counts = count(spec)
    # The trials stream into the store one at a time: a large campaign is never a list here.
    store.create_campaign(
        spec.name, spec_hash=digest, spec_yaml=text, trials=iter_trials(spec), jobs=counts.jobs,
        spec_path=str(Path(spec_path).resolve()) if spec_path is not None else source,
        owner=owner, priority=priority, retries=spec.retries,
    )  # fmt: skip
    return Prepared(spec.name, True, counts.total, len(counts.jobs), digest)


def rename(spec: CampaignSpec, name: str) -> CampaignSpec:
    """The same spec under another campaign name (so its trials get new keys)."""
    from orchestrator.campaign.spec import CAMPAIGN_NAME_PATTERN
    from orchestrator.store.layout import reserved_name

    # fullmatch: re.match with '$' would let a trailing newline through.
    if not re.fullmatch(CAMPAIGN_NAME_PATTERN, name):
        raise GraspcampError(
            f"--as {name!r} is not a valid campaign name",
            hint="1-64 letters, digits, '.', '_' or '-', starting with a letter or digit",
        )
    why = reserved_name(name)
    if why:
        raise GraspcampError(
            f"--as {name!r} is not a valid campaign name: it {why}", hint="choose another name"
        )
    return spec.model_copy(update={"name": name})


def spec_changes(stored_yaml: str, stored_name: str, new: CampaignSpec) -> list[str]:
    """What differs between the stored spec and ``new``, one readable line per field."""
    from orchestrator.campaign.keys import canonical, canonical_json
    from orchestrator.campaign.spec import load_text

    try:
        old = rename(load_text(stored_yaml, f"<stored spec of {stored_name}>"), stored_name)
    except GraspcampError:  # the stored spec no longer validates (catalog changed): diff the text
        new_yaml = canonical_json(canonical(new))
        return list(difflib.unified_diff(stored_yaml.splitlines(), new_yaml.splitlines(), lineterm="", n=1))
    lines: list[str] = []
    _diff(canonical(old), canonical(new), "", lines)
    if len(lines) > MAX_CHANGES_SHOWN:
        lines = [*lines[:MAX_CHANGES_SHOWN], f"... and {len(lines) - MAX_CHANGES_SHOWN} more"]
    return lines


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _diff(old: Any, new: Any, path: str, out: list[str]) -> None:
    if isinstance(old, Mapping) and isinstance(new, Mapping):
        for key in sorted(set(old) | set(new), key=str):
            sub = f"{path}.{key}" if path else str(key)
            if key not in new:
                out.append(f"{sub}: removed (was {_show(old[key])})")
            elif key not in old:
                out.append(f"{sub}: added {_show(new[key])}")
            else:
                _diff(old[key], new[key], sub, out)
    elif isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        for i, (a, b) in enumerate(zip(old, new, strict=True)):
            _diff(a, b, f"{path}[{i}]", out)
    elif old != new:
        if isinstance(old, list) and isinstance(new, list):
            out.append(f"{path}: {len(old)} entries -> {len(new)} entries")
        else:
            out.append(f"{path}: {_show(old)} -> {_show(new)}")
