"""A paper's published figures beside a campaign's: the reference files of ``campaigns/published/``.

A reference file (YAML) lists what a seed paper states about the evaluation a campaign
reruns, each finding with a ``metric`` this module knows how to compute from the
campaign's trial records (and its comparisons):

- ``success_rate`` / ``damage_rate``: pooled over the done trials of ``policy`` in
  ``blocks`` on ``objects`` (all when absent), trained on ``trained_on`` (any when absent);
  damage is a quality score below 4 (Table II of seed 000: "no visible modification");
- ``mean_gain``: over the objects, the mean per-object success rate of ``policies``
  minus that of ``baseline`` (a difference of rates, 0.35 = 35 points);
- ``wilcoxon_z`` / ``wilcoxon_p``: the campaign's comparison ``a`` vs ``b`` (p: the normal
  approximation of z, the paper's).

A finding gives the paper's number (``paper``) where the text prints one, and the
direction it reports (``expect``: ``high`` / ``low``, or ``above`` / ``below`` a number,
the paper's own when it has one, else 0) where it only says which way a result went.
``agrees`` is whether our figure goes the way the paper says: ``high`` >= 0.7 and
``low`` <= 0.3 for rates, a number within 0.15 of the paper's rate (0.5 for a z, which
varies with n), ``above`` / ``below`` strictly; None when there is nothing to say it
against (no trials, an unknown metric, no stated direction).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from results.errors import ResultsError
from results.records import TrialRecord

HIGH_RATE, LOW_RATE = 0.7, 0.3
RATE_TOLERANCE, Z_TOLERANCE = 0.15, 0.5
METRICS = ("success_rate", "damage_rate", "mean_gain", "wilcoxon_z", "wilcoxon_p")


@dataclass(frozen=True, slots=True)
class PublishedRow:
    """One finding: what the paper states and our figure for it."""

    id: str
    claim: str
    where: str
    paper: float | tuple[float, float] | None
    expect: str | None
    ours: float | None
    n: int
    agrees: bool | None


def load_reference(path: str | Path) -> dict[str, Any]:
    """Read a reference file; raises :class:`ResultsError` naming the file and finding."""
    import yaml

    p = Path(path)
    try:
        doc = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise ResultsError(f"{p}: cannot read the published-figures file: {e}") from e
    if not isinstance(doc, dict) or not isinstance(doc.get("findings"), list):
        raise ResultsError(f"{p}: a published-figures file is a mapping with a 'findings' list")
    for i, f in enumerate(doc["findings"]):
        if not isinstance(f, dict) or not f.get("id") or not f.get("claim"):
            raise ResultsError(f"{p}: findings[{i}] needs an 'id' and a 'claim'")
    return doc


def _rate(records: Sequence[TrialRecord], f: Mapping[str, Any], policy: str, field: str) -> tuple[float | None, int]:
    blocks, objects, trained = f.get("blocks"), f.get("objects"), f.get("trained_on")
    chosen = [
        r for r in records
        if r.state == "done" and r.policy == policy
        and (not blocks or r.block in blocks) and (not objects or r.object in objects)
        and (trained is None or r.trained_on == trained)
    ]
    if field == "success":
        values = [bool(r.success) for r in chosen if r.success is not None]
    else:
        values = [r.quality_score < 4.0 for r in chosen if r.quality_score is not None]
    return (sum(values) / len(values) if values else None), len(values)


def _mean_gain(records: Sequence[TrialRecord], f: Mapping[str, Any]) -> tuple[float | None, int]:
    objects = f.get("objects") or sorted({r.object for r in records})
    gains = []
    for obj in objects:
        per = {**f, "objects": [obj]}
        base, nb = _rate(records, per, str(f.get("baseline")), "success")
        for policy in f.get("policies") or ():
            rate, n = _rate(records, per, str(policy), "success")
            if rate is not None and base is not None and n and nb:
                gains.append(rate - base)
    return (sum(gains) / len(gains) if gains else None), len(gains)


def _comparison(comparisons: Sequence[Any], f: Mapping[str, Any], what: str) -> tuple[float | None, int]:
    for c in comparisons:
        if c.spec.a == f.get("a") and c.spec.b == f.get("b") and c.result is not None:
            # The paper's p (z = 1.997, p = 0.046) is the normal approximation of its z, as
            # SPSS reports it; with 7 pairs the exact p cannot go below 0.016.
            value = c.result.z if what == "z" else c.result.p_normal
            return (None if value is None else float(value)), int(c.result.n_pairs)
    return None, 0


def _agrees(metric: str, paper: Any, expect: str | None, ours: float | None) -> bool | None:
    if ours is None:
        return None
    if expect == "high":
        return ours >= HIGH_RATE
    if expect == "low":
        return ours <= LOW_RATE
    if expect in ("above", "below"):
        bound = float(paper) if isinstance(paper, int | float) else 0.0
        return ours > bound if expect == "above" else ours < bound
    if isinstance(paper, int | float):
        tol = Z_TOLERANCE if metric == "wilcoxon_z" else RATE_TOLERANCE
        return abs(ours - float(paper)) <= tol
    return None


def published_rows(
    reference: Mapping[str, Any], records: Sequence[TrialRecord], comparisons: Sequence[Any] = ()
) -> list[PublishedRow]:
    """Every finding of ``reference`` with our figure beside it."""
    rows = []
    for f in reference.get("findings", ()):
        metric = str(f.get("metric", ""))
        ours: float | None
        if metric in ("success_rate", "damage_rate"):
            ours, n = _rate(records, f, str(f.get("policy")), "success" if metric == "success_rate" else "damage")
        elif metric == "mean_gain":
            ours, n = _mean_gain(records, f)
        elif metric in ("wilcoxon_z", "wilcoxon_p"):
            ours, n = _comparison(comparisons, f, "z" if metric == "wilcoxon_z" else "p")
        else:
            ours, n = None, 0  # stated by the paper, not measured by trials (e.g. demonstrations)
        paper = f.get("paper")
        if isinstance(paper, list):
            paper = (float(paper[0]), float(paper[1]))
        expect = f.get("expect")
        rows.append(PublishedRow(
            id=str(f["id"]), claim=str(f["claim"]), where=str(f.get("where", "")), paper=paper,
            expect=None if expect is None else str(expect), ours=ours, n=n,
            agrees=_agrees(metric, paper, None if expect is None else str(expect), ours)
            if metric in METRICS else None,
        ))
    return rows


def published_table(rows: Sequence[PublishedRow]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the "published beside ours" table of a report."""

    def fmt(x: Any) -> str:
        if x is None:
            return "-"
        if isinstance(x, tuple):
            return f"{x[0]:g}-{x[1]:g}"
        return f"{x:.3g}"

    header = ["finding", "where", "paper", "paper says", "ours", "n", "agrees"]
    body = [
        [r.claim, r.where, fmt(r.paper), r.expect or "-", fmt(r.ours), str(r.n),
         {True: "yes", False: "NO", None: "-"}[r.agrees]]
        for r in rows
    ]
    return header, body
