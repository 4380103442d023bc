"""YAML text -> plain data, with the line and column of every node, refusing hostile input.

``parse(text, name)`` composes the document with PyYAML's ``SafeLoader`` (node
graph with marks, no arbitrary tags), checks it, and builds plain Python data
(dicts with ``str`` keys, lists, str/int/float/bool/None) plus a table of marks
by field path, so every later error can say ``file:line:column``.

Refused, as a located :class:`~orchestrator.campaign.errors.SpecError`:

- YAML syntax errors, several documents in one file, an empty file;
- alias bombs ("billion laughs"): the document as expanded through its aliases
  and merge keys may hold at most :data:`MAX_NODES` nodes, and recursive
  aliases are refused, all checked *before* anything is expanded;
- nesting deeper than the parser can follow, files over :data:`MAX_BYTES`;
- duplicate mapping keys, non-scalar keys, unknown tags, binary data, and
  non-finite numbers (``.nan``, ``.inf``), none of which a campaign needs.

- characters YAML forbids in a stream (``\\x00``, ``\\x07``, U+FFFE...), located
  to the line and column where they are.

Plain scalars mean what the YAML 1.2 core schema says, not YAML 1.1: only
``true``/``false`` are booleans (``yes``, ``no``, ``on``, ``off`` stay words),
only ``null``, ``~`` and nothing are null, integers are decimal (``010`` is
10; ``0o10`` octal, ``0x10`` hex), ``1e-3`` is a number, and ``1:30`` or
``2026-12-16`` stay the text they were written as. Anchors, aliases and ``<<``
merge keys work as usual.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import yaml

from orchestrator.campaign.errors import FieldPath, SpecError, SpecIssue

MAX_NODES = 200_000
MAX_BYTES = 5_000_000

_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"
_MERGE_TAG = "tag:yaml.org,2002:merge"
_TIMESTAMP_TAG = "tag:yaml.org,2002:timestamp"
_SCALAR_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
    _TIMESTAMP_TAG,
}


@dataclass(frozen=True, slots=True)
class Mark:
    """A 1-based position in the source."""

    line: int
    column: int


@dataclass(slots=True)
class SourceDocument:
    """Plain data parsed from YAML, with where each value (and each key) was written.

    Attributes:
        name: the source name used in messages (a path, or ``<text>``).
        data: the document as plain Python data.
        value_marks: field path -> where the value starts.
        key_marks: field path of a mapping entry -> where its key is written.
    """

    name: str
    data: Any
    value_marks: dict[FieldPath, Mark] = field(default_factory=dict)
    key_marks: dict[FieldPath, Mark] = field(default_factory=dict)

    def locate(self, path: FieldPath, *, at_key: bool = False) -> Mark:
        """Where ``path`` is written; a missing path falls back to its nearest parent."""
        if at_key and path in self.key_marks:
            return self.key_marks[path]
        while path not in self.value_marks and path:
            path = path[:-1]
        return self.value_marks.get(path, Mark(1, 1))

    def alias(self, new: FieldPath, old: FieldPath) -> None:
        """Let ``new`` (a path the loader rewrote) be located where ``old`` was written."""
        for marks in (self.value_marks, self.key_marks):
            if old in marks:
                marks[new] = marks[old]


class _Loader(yaml.SafeLoader):
    """SafeLoader reading plain scalars with the YAML 1.2 core schema (see the module
    docstring), that also records where each alias is used (compose drops that)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.alias_marks: dict[int, yaml.Mark] = {}

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            target = self.anchors.get(event.anchor)
            if target is not None:
                self.alias_marks.setdefault(id(target), event.start_mark)
        node: yaml.Node | None = super().compose_node(parent, index)
        return node


# YAML 1.2 core schema (spec 1.2.2, section 10.3.2), replacing SafeLoader's YAML 1.1 resolvers.
_Loader.yaml_implicit_resolvers = {}
_CORE_RESOLVERS: tuple[tuple[str, str, str | None], ...] = (
    ("tag:yaml.org,2002:null", r"~|null|Null|NULL|", "~nN"),
    ("tag:yaml.org,2002:bool", r"true|True|TRUE|false|False|FALSE", "tTfF"),
    ("tag:yaml.org,2002:int", r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", "-+0123456789"),
    (
        "tag:yaml.org,2002:float",
        r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?"
        r"|[-+]?(\.inf|\.Inf|\.INF)|\.nan|\.NaN|\.NAN",
        "-+.0123456789",
    ),
    (_MERGE_TAG, r"<<", "<"),
)
for _tag, _pattern, _first in _CORE_RESOLVERS:
    _Loader.add_implicit_resolver(_tag, re.compile(f"^(?:{_pattern})$"), list(_first or ""))
# The empty plain scalar is null too (PyYAML looks resolvers up by first character).
_Loader.add_implicit_resolver("tag:yaml.org,2002:null", re.compile("^$"), [""])


def _core_int(loader: yaml.SafeLoader, node: yaml.Node) -> int:
    text = str(loader.construct_scalar(node))  # type: ignore[arg-type]
    if text[:2] in ("0o", "0x"):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text, 10)


def _core_float(loader: yaml.SafeLoader, node: yaml.Node) -> float:
    text = str(loader.construct_scalar(node)).lower()  # type: ignore[arg-type]
    if text.lstrip("+-") in (".inf", ".nan"):
        return float(text.replace(".", ""))
    return float(text)


def _core_bool(loader: yaml.SafeLoader, node: yaml.Node) -> bool:
    text = str(loader.construct_scalar(node))  # type: ignore[arg-type]
    if text.lower() not in ("true", "false"):
        raise ValueError(f"{text!r} is not true or false")
    return text.lower() == "true"


_Loader.add_constructor("tag:yaml.org,2002:int", _core_int)
_Loader.add_constructor("tag:yaml.org,2002:float", _core_float)
_Loader.add_constructor("tag:yaml.org,2002:bool", _core_bool)


def _mark(m: yaml.Mark | None) -> Mark:
    return Mark(m.line + 1, m.column + 1) if m is not None else Mark(1, 1)


def _fail(name: str, message: str, mark: Mark, hint: str = "", path: FieldPath = ()) -> SpecError:
    return SpecError([SpecIssue(path, message, hint).located(name, mark.line, mark.column)])


def parse(text: str, name: str = "<text>") -> SourceDocument:
    """Parse one YAML document into plain data and marks.

    Raises:
        SpecError: located, for every refusal listed in the module docstring.
    """
    if len(text) > MAX_BYTES:
        raise _fail(
            name, f"file is too large ({len(text)} characters, limit {MAX_BYTES})", Mark(1, 1)
        )
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as e:
        raise _unprintable(name, text, e) from e
    try:
        try:
            root = loader.get_single_node()
        except RecursionError as e:
            raise _fail(name, "nesting is too deep", Mark(1, 1), "flatten the document") from e
        except yaml.MarkedYAMLError as e:
            problem = e.problem or "invalid YAML"
            hint = (
                "YAML indents with spaces, not tabs" if "\\t" in problem or "\t" in problem else ""
            )
            if e.context and "expected a single document" in e.context:
                problem, hint = (
                    "more than one YAML document",
                    "a spec is one document: remove '---'",
                )
            raise _fail(name, f"invalid YAML: {problem}", _mark(e.problem_mark), hint) from e
        except yaml.YAMLError as e:
            raise _fail(name, f"invalid YAML: {e}", Mark(1, 1)) from e
        if root is None:
            raise _fail(name, "the spec is empty", Mark(1, 1), "see campaigns/quickstart.yaml")
        _check_expansion(root, loader, name)
        doc = SourceDocument(name, None)
        doc.data = _Builder(loader, doc).build(root, ())
        return doc
    finally:
        loader.dispose()


def _unprintable(name: str, text: str, error: yaml.reader.ReaderError) -> SpecError:
    """A character YAML forbids, located where it is (PyYAML gives only its offset)."""
    before = text[: error.position]
    line = before.count("\n") + 1
    column = error.position - (before.rfind("\n") + 1) + 1
    code = f"U+{error.character:04X}" if isinstance(error.character, int) else "?"
    return _fail(
        name,
        f"control character {code} is not allowed in YAML",
        Mark(line, column),
        'remove it; inside a double-quoted string write it as an escape, e.g. "\\x07"',
    )


def _check_expansion(root: yaml.Node, loader: _Loader, name: str) -> None:
    """Refuse recursive aliases and documents whose alias expansion is too big.

    Sizes are computed on the shared node graph with memoisation, so a bomb is
    measured in time proportional to its *text*, never expanded.
    """
    sizes: dict[int, int] = {}
    active: set[int] = set()
    worst: list[tuple[int, yaml.Node]] = []

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            where = _mark(loader.alias_marks.get(key, node.start_mark))
            raise _fail(
                name,
                "recursive alias: a node contains itself",
                where,
                "an alias may only refer to a node that is complete",
            )
        active.add(key)
        total = 1
        if isinstance(node, yaml.SequenceNode):
            total += sum(size(child) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total += sum(size(k) + size(v) for k, v in node.value)
        active.discard(key)
        sizes[key] = total
        if key in loader.alias_marks:
            worst.append((total, node))
        return total

    total = size(root)
    if total > MAX_NODES:
        # Blame the alias whose target is largest: that is where the bomb is armed.
        biggest = max(worst, key=lambda t: t[0])[1] if worst else root
        where = _mark(loader.alias_marks.get(id(biggest), biggest.start_mark))
        raise _fail(
            name,
            f"aliases expand the document to {total} nodes (limit {MAX_NODES})",
            where,
            "this looks like an alias bomb; write the values out or use fewer aliases",
        )


class _Builder:
    """Walks the checked node graph into plain data, recording marks by path."""

    def __init__(self, loader: _Loader, doc: SourceDocument) -> None:
        self.loader = loader
        self.doc = doc
        self.flattened: set[int] = set()

    def build(self, node: yaml.Node, path: FieldPath) -> Any:
        self.doc.value_marks.setdefault(path, _mark(node.start_mark))
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ_TAG:
                raise self._error(node, path, f"unsupported tag {node.tag!r}", "write a plain list")
            return [self.build(child, (*path, i)) for i, child in enumerate(node.value)]
        return self._scalar(node, path)

    def _error(self, node: yaml.Node, path: FieldPath, message: str, hint: str = "") -> SpecError:
        return _fail(self.doc.name, message, _mark(node.start_mark), hint, path)

    def _mapping(self, node: yaml.MappingNode, path: FieldPath) -> dict[str, Any]:
        if node.tag != _MAP_TAG:
            raise self._error(node, path, f"unsupported tag {node.tag!r}", "write a plain mapping")
        if id(node) not in self.flattened:
            self.flattened.add(id(node))
            seen: set[str] = set()
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue
                key = self._key(key_node, path)
                if key in seen:
                    raise _fail(
                        self.doc.name,
                        f"duplicate key {key!r}",
                        _mark(key_node.start_mark),
                        "each key may appear once in a mapping",
                        (*path, key),
                    )
                seen.add(key)
            try:
                self.loader.flatten_mapping(node)
            except yaml.MarkedYAMLError as e:
                raise _fail(
                    self.doc.name,
                    f"invalid merge: {e.problem}",
                    _mark(e.problem_mark),
                    "'<<' merges a mapping or a list of mappings",
                    path,
                ) from e
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            key = self._key(key_node, path)
            child = (*path, key)
            # Merged entries come first and explicit ones override them, as in YAML 1.1.
            self.doc.key_marks[child] = _mark(key_node.start_mark)
            self.doc.value_marks[child] = _mark(value_node.start_mark)
            out[key] = self.build(value_node, child)
        return out

    def _key(self, node: yaml.Node, path: FieldPath) -> str:
        if not isinstance(node, yaml.ScalarNode):
            raise self._error(node, path, "a mapping key must be a plain word or string")
        return str(node.value)

    def _scalar(self, node: yaml.Node, path: FieldPath) -> Any:
        if node.tag == _TIMESTAMP_TAG:
            return str(node.value)
        if node.tag not in _SCALAR_TAGS:
            raise self._error(
                node,
                path,
                f"unsupported tag {node.tag!r}",
                "specs hold plain strings, numbers, booleans, lists and mappings",
            )
        try:
            value = self.loader.construct_object(node, deep=True)
        except yaml.MarkedYAMLError as e:
            raise self._error(node, path, f"invalid value: {e.problem}") from e
        except ValueError as e:  # an explicit tag on text it cannot mean: !!int abc
            raise self._error(node, path, f"invalid value {node.value!r} for {node.tag}") from e
        if isinstance(value, float) and not math.isfinite(value):
            raise self._error(
                node, path, f"non-finite number {node.value!r}", "use a finite number"
            )
        return value
