"""A paper's published numbers, shipped beside the campaign that reruns it: the reference file.

One YAML file per seed paper in ``campaigns/reference/``; its ``campaigns`` list names
the campaigns (full and reduced) whose reports show it. The file is data, never code::

    paper: "Authors, Title, Venue year"
    text: 004_5048243fe2673f37.txt        # the seed text the numbers were checked against
    campaigns: [seed004_touch_primitives, seed004_touch_primitives_reduced]
    sections:                             # one per table / figure / statement of the paper
      - id: table2b
        title: "Table II(b): results by direction"
        where: {section: IV-B, table: II(b)}       # also figure, page where the source has pages
        margin: contact                            # optional: the entries are a Table II margin
        ours: {metric: success_rate, blocks: [handover], policy: primitives}   # each finding's defaults
        findings:
          - id: D1
            line: 161                               # line of ``text`` holding the quote
            quote: "D1	58	8	87.88%"            # exactly as the paper prints it
            paper: {successes: 58, failures: 8}
            ours: {condition: {contact: D1}}        # merged over the section's ``ours``

``paper`` is one of: ``{value: x}`` (a number the paper prints), ``{range: [lo, hi]}``,
``{at_least: x}`` / ``{at_most: x}`` (a direction the paper states; ``reading`` says how a
word such as "very good" was read as a bound), ``{successes: s, failures: f}`` (or
``trials: n``), ``{mean: m, sd: s, n: n, percent_error: e}``, or ``{words: "..."}`` (a
statement with no number and no direction: shown, never judged). ``ours`` names the figure of
ours it compares to (``metric`` and the trials it counts, see :data:`METRIC_FIELDS`);
``comparable: false`` with ``why`` marks a figure whose units or setting differ, so it is
shown but not judged. :mod:`results.reference_check` computes the verdicts.

:func:`load_reference` reports every problem as ``file:line: field.path: message`` with
a "did you mean" for a misspelt key, as :class:`~results.errors.ResultsError`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from results.errors import ResultsError, did_you_mean

Metric = Literal[
    "success_rate", "damage_rate", "mean", "sd", "mean_difference", "mean_gain", "seed_mean",
    "wilcoxon_z", "wilcoxon_p", "none",
]

#: What each metric of ours needs besides the trial filters (blocks, objects, trained_on, condition).
METRIC_FIELDS: Mapping[str, tuple[str, ...]] = {
    "success_rate": ("policy",),        # pooled success over the matching done trials (Wilson CI)
    "damage_rate": ("policy",),         # quality score < 4, seed 000's "visible modification"
    "mean": ("policy", "field"),        # mean of an outcome field or extra (t interval)
    "sd": ("policy", "field"),          # its sample standard deviation (chi-square interval)
    "mean_difference": ("a", "b", "field"),  # mean of a minus mean of b (Welch interval)
    "mean_gain": ("policies", "baseline"),   # mean over objects of rate(policy) - rate(baseline)
    "seed_mean": ("policies", "field"),      # mean +- std over training seeds (one policy each)
    "wilcoxon_z": ("a", "b"),           # the campaign's comparison a vs b; z +- 1.96
    "wilcoxon_p": ("a", "b"),           # its normal-approximation p: significant or not at 0.05
    "none": ("why",),                   # the paper's number has no counterpart in our trials
}


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Where(_Strict):
    """Where in the paper: its own section, table and figure ids, and the page if it has one."""

    section: str | None = None
    table: str | None = None
    figure: str | None = None
    page: int | None = None

    def label(self) -> str:
        parts = [f"Sec. {self.section}" if self.section else "",
                 f"Table {self.table}" if self.table else "",
                 self.figure or "", f"p. {self.page}" if self.page else ""]
        return ", ".join(p for p in parts if p)


class Paper(_Strict):
    """The paper's figure: exactly one of value, range, at_least, at_most, successes, mean, words
    (``words``: what the paper states without a number or a direction; never judged)."""

    value: float | None = None
    range: tuple[float, float] | None = None
    at_least: float | None = None
    at_most: float | None = None
    reading: str | None = None
    successes: int | None = Field(default=None, ge=0)
    failures: int | None = Field(default=None, ge=0)
    trials: int | None = Field(default=None, ge=1)
    mean: float | None = None
    sd: float | None = Field(default=None, ge=0)
    n: int | None = Field(default=None, ge=1)
    percent_error: float | None = None
    words: str | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> Paper:
        kinds = [k for k in ("value", "range", "at_least", "at_most", "successes", "mean", "words")
                 if getattr(self, k) is not None]
        if len(kinds) != 1:
            raise ValueError("give exactly one of value, range, at_least, at_most, successes, mean, words"
                             + (f" (got {', '.join(kinds)})" if kinds else ""))
        if self.successes is not None:
            if (self.failures is None) == (self.trials is None):
                raise ValueError("successes needs failures or trials (one of them)")
            if self.trials is not None and self.trials < self.successes:
                raise ValueError(f"{self.successes} successes out of {self.trials} trials")
        elif self.failures is not None or self.trials is not None:
            raise ValueError("failures / trials go with successes")
        if self.range is not None and self.range[0] > self.range[1]:
            raise ValueError("range is [low, high]")
        return self

    @property
    def count(self) -> tuple[int, int] | None:
        """(successes, trials) of a count claim."""
        if self.successes is None:
            return None
        return self.successes, self.trials if self.trials is not None else self.successes + (self.failures or 0)

    @property
    def interval(self) -> tuple[float, float]:
        """The values the paper's figure allows (a point is a zero-width interval)."""
        inf = float("inf")
        if self.range is not None:
            return self.range
        if self.at_least is not None:
            return self.at_least, inf
        if self.at_most is not None:
            return -inf, self.at_most
        count = self.count
        x = count[0] / count[1] if count else self.mean if self.mean is not None else self.value or 0.0
        return x, x

    @property
    def direction(self) -> bool:
        return self.at_least is not None or self.at_most is not None


class Ours(_Strict):
    """The figure of ours a finding compares to: a metric and the trials it counts."""

    metric: Metric | None = None
    policy: str | None = None
    policies: tuple[str, ...] | None = None
    baseline: str | None = None
    a: str | None = None
    b: str | None = None
    field: str | None = None
    blocks: tuple[str, ...] | None = None
    objects: tuple[str, ...] | None = None
    trained_on: str | None = None
    condition: dict[str, str | float | int] | None = None
    target: float | None = None  # a mean's percent error is |mean - target| / target
    why: str | None = None


class Finding(_Strict):
    """One number or statement of the paper, and the figure of ours beside it."""

    id: str = Field(min_length=1)
    claim: str | None = None
    line: int | None = Field(default=None, ge=1)
    quote: str = Field(min_length=1)
    where: Where | None = None
    paper: Paper
    ours: Ours = Ours()
    comparable: bool = True
    why: str | None = None


class Plot(_Strict):
    """Draw the figure in the paper's form from our trials: ``y`` (a field) against ``x`` (a
    condition axis), one series per policy of the section's ``ours`` (``a``, ``b``, ``policy``)."""

    x: str = Field(min_length=1)
    y: str = Field(min_length=1)


class Section(_Strict):
    """A table, figure or passage of the paper: its findings share a place and defaults.

    ``margin`` marks the findings as one margin of a two-way table (the field they count by,
    e.g. ``contact``; ``total`` for the overall count), for ``graspcamp table --reference``.
    """

    id: str = Field(min_length=1)
    title: str = Field(min_length=1)
    where: Where = Where()
    margin: str | None = None
    plot: Plot | None = None
    ours: Ours = Ours()
    note: str | None = None
    findings: tuple[Finding, ...] = Field(min_length=1)


class _File(_Strict):
    paper: str = Field(min_length=1)
    text: str | None = None
    campaigns: tuple[str, ...] = Field(min_length=1)
    note: str | None = None
    sections: tuple[Section, ...] = Field(min_length=1)


@dataclass(frozen=True, slots=True)
class Reference:
    """A loaded reference file; each finding's ``ours`` already carries its section's defaults."""

    path: str
    paper: str
    text: str | None
    campaigns: tuple[str, ...]
    sections: tuple[Section, ...]
    note: str | None = None

    def findings(self) -> list[tuple[Section, Finding]]:
        return [(s, f) for s in self.sections for f in s.findings]


# ------------------------------------------------------------------------------- loading


def _compose(text: str, name: str) -> tuple[Any, dict[tuple[str | int, ...], int]]:
    """Plain data and the 1-based line of each field path (keys point at the key's line)."""
    import yaml

    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        raise ResultsError(f"{name}{line}: not valid YAML ({getattr(e, 'problem', None) or e})") from e
    lines: dict[tuple[str | int, ...], int] = {}
    constructor = yaml.SafeLoader("")

    def build(node: Any, path: tuple[str | int, ...]) -> Any:
        lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, yaml.MappingNode):
            out: dict[str, Any] = {}
            for k, v in node.value:
                key = str(constructor.construct_object(k))
                if key in out:
                    raise ResultsError(f"{name}:{k.start_mark.line + 1}: {_dotted((*path, key))}: duplicate key")
                lines[(*path, key)] = k.start_mark.line + 1
                out[key] = build(v, (*path, key))
            return out
        if isinstance(node, yaml.SequenceNode):
            return [build(v, (*path, i)) for i, v in enumerate(node.value)]
        return constructor.construct_object(node)

    return (None if root is None else build(root, ())), lines


def _dotted(path: Sequence[str | int]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "<root>"


_MODELS: dict[str, type[BaseModel]] = {
    "": _File, "sections": Section, "findings": Finding, "ours": Ours, "paper": Paper, "where": Where,
    "plot": Plot,
}


def _model_at(path: Sequence[str | int]) -> type[BaseModel]:
    names = [p for p in path if isinstance(p, str) and p in _MODELS]
    return _MODELS[names[-1]] if names else _File


def _problem(name: str, lines: Mapping[tuple[str | int, ...], int], path: tuple[str | int, ...],
             message: str, hint: str = "") -> str:
    probe = path
    while probe and probe not in lines:
        probe = probe[:-1]
    line = lines.get(probe, 1)
    return f"{name}:{line}: {_dotted(path)}: {message}" + (f" ({hint})" if hint else "")


def _validation_problems(name: str, lines: Mapping[tuple[str | int, ...], int], error: ValidationError,
                         prefix: tuple[str | int, ...] = ()) -> list[str]:
    out = []
    errors = error.errors()
    locs = [tuple(e["loc"]) for e in errors]
    for e in errors:
        loc = tuple(p for p in e["loc"] if not (isinstance(p, str) and "[" in p))  # drop union tags
        path = (*prefix, *loc)
        if e["type"] == "too_short" and any(other[: len(e["loc"])] == tuple(e["loc"]) and other != tuple(e["loc"])
                                            for other in locs):
            continue  # a list whose only item failed is "too short" too: the item's problem says it
        if e["type"] == "extra_forbidden":
            known = _model_at(path[:-1]).model_fields
            hint = did_you_mean(str(path[-1]), known) or "known: " + ", ".join(known)
            out.append(_problem(name, lines, path, "unknown field", hint))
        elif e["type"] == "literal_error" and path and path[-1] == "metric":
            hint = did_you_mean(str(e["input"]), METRIC_FIELDS) or "one of " + ", ".join(METRIC_FIELDS)
            out.append(_problem(name, lines, path, f"unknown metric {e['input']!r}", hint))
        else:
            out.append(_problem(name, lines, path, e["msg"].removeprefix("Value error, ")))
    return out


def _merged(section: Section, finding: Finding) -> Finding:
    ours = section.ours.model_copy(update={k: getattr(finding.ours, k) for k in finding.ours.model_fields_set})
    return finding.model_copy(update={"ours": ours, "where": finding.where or section.where})


def _check_ours(name: str, lines: Mapping[tuple[str | int, ...], int], path: tuple[str | int, ...],
                f: Finding) -> list[str]:
    if f.ours.metric is None:
        return [_problem(name, lines, (*path, "ours"), "no metric (in the finding or its section)",
                         "one of " + ", ".join(METRIC_FIELDS))]
    missing = [k for k in METRIC_FIELDS[f.ours.metric] if getattr(f.ours, k) is None]
    out = [_problem(name, lines, (*path, "ours"), f"metric {f.ours.metric} needs {', '.join(missing)}")] \
        if missing else []
    if not f.comparable and not f.why:
        out.append(_problem(name, lines, (*path, "comparable"), "comparable: false needs a why"))
    return out


def parse_reference(text: str, name: str = "<reference>") -> Reference:
    """Validate reference YAML text; every problem is located (``name:line: field.path: ...``)."""
    data, lines = _compose(text, name)
    if not isinstance(data, dict):
        raise ResultsError(f"{name}:1: a reference file is a mapping with paper, campaigns and sections")
    try:
        doc = _File.model_validate(data)
    except ValidationError as e:
        problems = _validation_problems(name, lines, e)
        raise ResultsError(problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""),
                           hint="" if len(problems) == 1 else "; ".join(problems[1:4])) from e
    sections, problems, ids = [], [], set()
    for i, s in enumerate(doc.sections):
        findings = []
        for j, f in enumerate(s.findings):
            path: tuple[str | int, ...] = ("sections", i, "findings", j)
            merged = _merged(s, f)
            if (s.id, f.id) in ids:
                problems.append(_problem(name, lines, (*path, "id"), f"finding id {f.id!r} repeats in {s.id}"))
            ids.add((s.id, f.id))
            problems += _check_ours(name, lines, path, merged)
            findings.append(merged)
        sections.append(s.model_copy(update={"findings": tuple(findings)}))
    if problems:
        raise ResultsError(problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""))
    return Reference(name, doc.paper, doc.text, doc.campaigns, tuple(sections), doc.note)


def load_reference(path: str | Path) -> Reference:
    """Read and validate a reference file; raises :class:`ResultsError` naming file:line and field."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError as e:
        raise ResultsError(f"{p}: no such reference file") from e
    except (OSError, UnicodeDecodeError) as e:
        raise ResultsError(f"{p}: cannot read the reference file ({e})") from e
    return parse_reference(text, str(p))


def reference_for(campaign: str, directory: str | Path) -> Reference | None:
    """The reference of ``directory`` whose ``campaigns`` names ``campaign``, if any.

    Raises:
        ResultsError: a reference file there does not load, or two name the campaign.
    """
    found = [r for r in (load_reference(p) for p in sorted(Path(directory).glob("*.yaml")))
             if campaign in r.campaigns]
    if len(found) > 1:
        raise ResultsError(f"{campaign}: named by two reference files ({found[0].path}, {found[1].path})",
                           hint="a campaign has one reference: drop it from one file's campaigns list")
    return found[0] if found else None


__all__ = [
    "METRIC_FIELDS", "Finding", "Ours", "Paper", "Plot", "Reference", "Section", "Where",
    "load_reference", "parse_reference", "reference_for",
]
