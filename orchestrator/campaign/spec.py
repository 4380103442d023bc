"""The campaign spec: ``CampaignSpec``, always valid, and the loader.

Public API:

- ``load(path) -> CampaignSpec``: read and validate a YAML file.
- ``load_text(text, source_name="<text>") -> CampaignSpec``: the same for text
  (e.g. the ``spec_yaml`` a store kept); same text, same spec, same hash.
- ``spec_hash(spec) -> str``: sha256 (64 hex) of ``canonical(spec)``, the
  whole spec with defaults filled in, independent of YAML key order (both from
  ``orchestrator.campaign.keys``).
- ``json_schema() -> dict``: the JSON Schema behind ``graspcamp schema``.
- ``SpecError`` / ``SpecIssue`` (from ``orchestrator.campaign.errors``): every
  problem with file, line, column, field path, message and hint.

The models of the sections (``Block``, ``Randomization``, ``Sim``...) are in
``orchestrator.campaign.models``. A ``CampaignSpec`` is always valid: constructing
one, from YAML or in Python, also runs the cross-reference rules of
``orchestrator.campaign.checks`` (object ids in the catalog, policy types
registered, blocks naming known policies and objects, training sections matching
what each policy type needs...). Loading is pure: no clock, no file written, no
directory created.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import model_validator

from orchestrator.campaign.checks import check
from orchestrator.campaign.errors import SpecError, SpecIssue
from orchestrator.campaign.keys import canonical, spec_hash
from orchestrator.campaign.models import CAMPAIGN_NAME_PATTERN, CampaignFields
from orchestrator.campaign.validation import validate_document
from orchestrator.campaign.yaml_source import parse

__all__ = [
    "CAMPAIGN_NAME_PATTERN", "CampaignSpec", "canonical", "json_schema", "load", "load_text", "spec_hash",
]  # fmt: skip


class CampaignSpec(CampaignFields):
    """A grasp-trial campaign."""

    @model_validator(mode="after")
    def _cross_references(self) -> CampaignSpec:
        check(self)
        return self


def json_schema() -> dict[str, Any]:
    """The JSON Schema of the YAML a campaign is written in."""
    schema = CampaignSpec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "graspcamp campaign"
    # What the loader also accepts: a list of ids, and `id:` with no overrides (null).
    objects = schema["properties"]["objects"]
    entry = objects.pop("additionalProperties")
    objects.pop("type")
    objects.pop("minProperties")
    objects["anyOf"] = [
        {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {"anyOf": [entry, {"type": "null"}]},
        },
        {"type": "array", "minItems": 1, "uniqueItems": True, "items": {"type": "string"}},
    ]
    _close_pattern_properties(schema)
    return schema


def _close_pattern_properties(node: Any) -> None:
    """Name-keyed mappings (policies, axes) accept no key outside their pattern."""
    if isinstance(node, dict):
        if "patternProperties" in node:
            node.setdefault("additionalProperties", False)
        for value in node.values():
            _close_pattern_properties(value)
    elif isinstance(node, list):
        for value in node:
            _close_pattern_properties(value)


def load(path: str | Path) -> CampaignSpec:
    """Read and validate a campaign YAML file.

    Raises:
        SpecError: the file cannot be read, is not YAML, or is not a valid spec;
            every problem is located.
    """
    name = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError as e:
        raise SpecError([SpecIssue((), "no such file", "check the path", file=name)]) from e
    except IsADirectoryError as e:
        raise SpecError([SpecIssue((), "is a directory, not a spec file", file=name)]) from e
    except OSError as e:
        raise SpecError([SpecIssue((), f"cannot read: {e.strerror}", file=name)]) from e
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise SpecError(
            [
                SpecIssue(
                    (),
                    f"not UTF-8 text (byte {e.start})",
                    "save the file as UTF-8",
                    file=name,
                    line=line,
                    column=1,
                )
            ]
        ) from e
    return load_text(text, name)


def load_text(text: str, source_name: str = "<text>") -> CampaignSpec:
    """Validate campaign YAML given as text; ``source_name`` names it in messages."""
    return validate_document(parse(text, source_name), CampaignSpec)
