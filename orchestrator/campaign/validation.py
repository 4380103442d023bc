"""Parsed YAML -> ``CampaignSpec``, turning every pydantic error into a located ``SpecIssue``.

Pydantic reports errors by *model* location, which includes entries that are
not in the document (union members, validator names, ``[key]``); here each
location is walked against the actual data to get the field path the user
wrote, its line and column, and a message in the user's terms ("must be >= 1",
"unknown key 'trails' (did you mean 'trials'?)").
"""

from __future__ import annotations

import inspect
import re
import typing
from types import UnionType
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from orchestrator.campaign.errors import FieldPath, SpecError, SpecIssue
from orchestrator.campaign.models import (
    BACKEND_PATTERN,
    CAMPAIGN_NAME_PATTERN,
    NAME_PATTERN,
    CampaignFields,
)
from orchestrator.campaign.yaml_source import SourceDocument
from orchestrator.errors import did_you_mean

Spec = TypeVar("Spec", bound=CampaignFields)

_PATTERNS = {
    NAME_PATTERN: "must start with a letter and hold only letters, digits, '_' or '-' "
    "(at most 64 characters)",
    CAMPAIGN_NAME_PATTERN: "must be a safe file name: letters, digits, '_', '-' or '.', "
    "starting with a letter or digit (at most 64 characters)",
    BACKEND_PATTERN: "must be 'sim', 'null' or 'station:<name>'",
}


def validate_document(doc: SourceDocument, model: type[Spec]) -> Spec:
    """Validate parsed YAML as ``model`` (``CampaignSpec``, which passes itself so that
    this module need not import it); raises :class:`SpecError` with every problem located."""
    if not isinstance(doc.data, dict):
        raise _located(
            doc,
            [
                SpecIssue(
                    (),
                    "a campaign spec is a mapping (name: ..., seed: ..., "
                    "objects: ..., policies: ..., blocks: ...)",
                    "see campaigns/quickstart.yaml",
                )
            ],
        )
    issues = _normalise_objects(doc)
    try:
        spec = model.model_validate(doc.data)
    except ValidationError as e:
        issues += issues_from_validation(e, doc.data)
    except SpecError as e:
        issues += e.issues
    else:
        if not issues:
            return spec
    raise _located(doc, issues)


def _located(doc: SourceDocument, issues: list[SpecIssue]) -> SpecError:
    out: list[SpecIssue] = []
    seen: set[tuple[FieldPath, str]] = set()
    for i in issues:
        if (i.path, i.message) in seen:
            continue
        seen.add((i.path, i.message))
        mark = doc.locate(i.path, at_key=i.at_key)
        out.append(i.located(doc.name, mark.line, mark.column))
    out.sort(key=lambda i: (i.line, i.column))
    return SpecError(out)


def _normalise_objects(doc: SourceDocument) -> list[SpecIssue]:
    """``objects: [a, b]`` means ``objects: {a: null, b: null}``; keep the marks of the items."""
    items = doc.data.get("objects")
    if not isinstance(items, list):
        return []
    issues: list[SpecIssue] = []
    mapping: dict[str, None] = {}
    for i, item in enumerate(items):
        if not isinstance(item, str):
            issues.append(SpecIssue(("objects", i), f"must be an object id, got {_describe(item)}"))
            continue
        if item in mapping:
            issues.append(SpecIssue(("objects", i), f"object {item!r} is listed twice"))
            continue
        mapping[item] = None
        doc.alias(("objects", item), ("objects", i))
        doc.key_marks[("objects", item)] = doc.value_marks[("objects", i)]
    doc.data["objects"] = mapping
    return issues


def issues_from_validation(error: ValidationError, data: Any) -> list[SpecIssue]:
    """One :class:`SpecIssue` per pydantic error, with the path as written in ``data``."""
    issues = []
    for err in error.errors(include_url=False):
        if err["type"] == "too_short" and _long_enough(err):
            continue  # only because items failed: those errors say why
        path, at_key = _data_path(err["loc"], data, err["type"])
        message, hint = describe_error(err, path)
        issues.append(SpecIssue(path, message, hint, at_key))
    return issues


def _long_enough(err: Any) -> bool:
    value, ctx = err.get("input"), err.get("ctx") or {}
    return hasattr(value, "__len__") and len(value) >= int(ctx.get("min_length", 0))


def _data_path(loc: tuple[Any, ...], data: Any, kind: str) -> tuple[FieldPath, bool]:
    path: list[str | int] = []
    at_key = False
    node = data
    for i, part in enumerate(loc):
        if part == "[key]":
            at_key = True
        elif _has(node, part):
            path.append(part)
            node = node[part]
        elif kind == "missing" and i == len(loc) - 1 and isinstance(part, str):
            path.append(part)
        # Anything else names a union member or a validator, not a place in the document.
    return tuple(path), at_key


def _has(node: Any, part: Any) -> bool:
    if isinstance(node, dict):
        return isinstance(part, str) and part in node
    return isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node)


def _describe(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list | tuple):
        return "a list"
    if value is None:
        return "nothing (null)"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def describe_error(err: Any, path: FieldPath) -> tuple[str, str]:
    """(message, hint) for one pydantic error at the data path ``path``."""
    kind: str = err["type"]
    ctx: dict[str, Any] = err.get("ctx") or {}
    got = _describe(err.get("input"))
    last = str(path[-1]) if path else ""
    simple = {
        "int_type": "must be an integer",
        "int_parsing": "must be an integer",
        "int_from_float": "must be an integer",
        "float_type": "must be a number",
        "float_parsing": "must be a number",
        "bool_type": "must be true or false",
        "bool_parsing": "must be true or false",
        "string_type": "must be a string",
        "dict_type": "must be a mapping",
        "model_type": "must be a mapping",
        "model_attributes_type": "must be a mapping",
        "tuple_type": "must be a list",
        "list_type": "must be a list",
        "finite_number": "must be a finite number",
    }
    bounds = {
        "greater_than_equal": (">=", "ge"),
        "greater_than": (">", "gt"),
        "less_than_equal": ("<=", "le"),
        "less_than": ("<", "lt"),
    }
    if kind == "missing":
        return "is required", f"add '{last}:'"
    if kind == "extra_forbidden":
        return f"unknown key {last!r}", did_you_mean(last, _allowed_keys(path[:-1]))
    if kind in simple:
        hint = ""
        if kind == "string_type" and err.get("input") is None:
            hint = "YAML reads null, ~ and an empty value as nothing: quote the word, e.g. 'null'"
        return f"{simple[kind]}, got {got}", hint
    if kind in bounds:
        op, name = bounds[kind]
        return f"must be {op} {ctx[name]}, got {got}", ""
    if kind == "literal_error":
        choices = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        hint = (
            did_you_mean(str(err.get("input")), choices)
            if isinstance(err.get("input"), str)
            else ""
        )
        return f"must be one of {ctx.get('expected')}, got {got}", hint
    if kind == "string_pattern_mismatch":
        text = _PATTERNS.get(str(ctx.get("pattern")), f"must match {ctx.get('pattern')}")
        return f"{got} {text.replace('must', 'is not valid: it must', 1)}", ""
    if kind == "too_short":
        n = ctx.get("min_length", 1)
        return ("must not be empty" if n == 1 else f"must have at least {n} items"), ""
    if kind == "too_long":
        return f"must have at most {ctx.get('max_length')} items", ""
    if kind == "value_error":
        return str(err["msg"]).removeprefix("Value error, "), ""
    msg = str(err["msg"])
    return msg[:1].lower() + msg[1:], ""


def _allowed_keys(path: FieldPath) -> list[str]:
    """The field names of the model at ``path`` (for 'did you mean' on unknown keys)."""
    t: Any = CampaignFields
    for part in path:
        t = _unwrap(t)
        if inspect.isclass(t) and issubclass(t, BaseModel):
            if not isinstance(part, str) or part not in t.model_fields:
                return []
            t = t.model_fields[part].annotation
        elif typing.get_origin(t) is dict:
            t = typing.get_args(t)[1]
        elif typing.get_origin(t) in (tuple, list):
            t = typing.get_args(t)[0]
        else:
            return []
    t = _unwrap(t)
    if inspect.isclass(t) and issubclass(t, BaseModel):
        return list(t.model_fields)
    return []


def _unwrap(t: Any) -> Any:
    """Strip Annotated and unions down to the model or container a document node maps to."""
    while True:
        origin = typing.get_origin(t)
        if origin is typing.Annotated:
            t = typing.get_args(t)[0]
        elif origin in (typing.Union, UnionType):
            members = [a for a in typing.get_args(t) if a is not type(None)]
            containers = [
                m
                for m in members
                if (inspect.isclass(m) and issubclass(m, BaseModel))
                or typing.get_origin(m) in (dict, tuple, list)
            ]
            t = containers[0] if containers else members[0]
        else:
            return t
