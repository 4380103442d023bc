"""One registry mechanism for policies, objects, backends and station drivers.

Entries are versioned string ids mapped to lazy ``"module:attr"`` targets, so
registering costs nothing until an entry is used. Third-party entries arrive
through ``importlib.metadata`` entry points (``graspcamp.policies`` etc.).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from types import MappingProxyType
from typing import Any

from workers.errors import UnknownIdError, WorkerError, close_matches


@dataclass(frozen=True, slots=True)
class Entry:
    """One registered id: where its implementation lives and what it declares."""

    id: str
    target: str
    metadata: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))


class Registry:
    """Ids -> lazy targets, built-ins first, then the entry-point group.

    Args:
        kind: what the ids name, for messages ("policy", "object", ...).
        group: the entry-point group third-party packages register under.
    """

    def __init__(self, kind: str, group: str) -> None:
        self.kind = kind
        self.group = group
        self._entries: dict[str, Entry] = {}
        self._plugins_loaded = False
        self._loaded: dict[str, Any] = {}

    def register(self, id_: str, target: str, **metadata: Any) -> None:
        """Register ``id_`` -> ``"module:attr"``; re-registering replaces."""
        if ":" not in target:
            raise WorkerError(
                f"{self.kind} {id_!r}: target {target!r} is not 'module:attr'",
                hint="write the target as 'package.module:Name'",
            )
        self._entries[id_] = Entry(id_, target, MappingProxyType(dict(metadata)))
        self._loaded.pop(id_, None)

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        for ep in entry_points(group=self.group):
            if ep.name not in self._entries:
                self._entries[ep.name] = Entry(ep.name, ep.value, MappingProxyType({"plugin": True}))

    def ids(self) -> list[str]:
        """Every known id, sorted."""
        self._load_plugins()
        return sorted(self._entries)

    def __contains__(self, id_: object) -> bool:
        self._load_plugins()
        return id_ in self._entries

    def entry(self, id_: str) -> Entry:
        """The entry of ``id_``; unknown ids raise with a 'did you mean'."""
        self._load_plugins()
        try:
            return self._entries[id_]
        except KeyError:
            known = sorted(self._entries)
            raise UnknownIdError(self.kind, id_, close_matches(id_, known), known) from None

    def metadata(self, id_: str) -> Mapping[str, Any]:
        """Declared metadata; a plugin's comes from its target's ``metadata`` attribute."""
        entry = self.entry(id_)
        if entry.metadata.get("plugin"):
            return MappingProxyType(dict(getattr(self.load(id_), "metadata", {})))
        return entry.metadata

    def load(self, id_: str) -> Any:
        """Import and return the target of ``id_`` (cached)."""
        if id_ in self._loaded:
            return self._loaded[id_]
        entry = self.entry(id_)
        module_name, _, attr = entry.target.partition(":")
        try:
            module = importlib.import_module(module_name)
            obj: Any = module
            for part in attr.split("."):
                obj = getattr(obj, part)
        except (ImportError, AttributeError) as e:
            raise WorkerError(
                f"{self.kind} {id_!r}: cannot load {entry.target!r}: {e}",
                hint="check that the package providing it is installed",
            ) from e
        self._loaded[id_] = obj
        return obj
