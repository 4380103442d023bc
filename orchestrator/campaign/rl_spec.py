"""Checks of the training settings of policies trained by reinforcement learning.

``train.params`` of an ``rl`` policy holds the trainer's settings and the
algorithm's hyper-parameters; the trainer's are checked here, where a mistake is
still a located spec error rather than a job that fails after an hour:
``total_timesteps`` or ``episodes`` (one is required, integer >= 1; a trainer whose
budget is episodes, as seed 003's SAC, reads ``episodes``), ``n_envs`` and ``checkpoint_every``
(integers >= 1), ``stop`` (a mapping of ``mean_return`` / ``success_rate``
thresholds and an integer ``window``), ``eval_every`` (integer >= 1), ``evaluate``
(``last`` or ``best``: the model the evaluation trials use; ``best`` needs
``eval_every``). The same
rules apply to values a ``sweep`` gives them. The algorithm's own keys are the
algorithm's business (SB3 rejects an unknown one when the job starts).
"""

from __future__ import annotations

from typing import Any

from orchestrator.campaign.errors import SpecIssue, issue
from orchestrator.campaign.models import CampaignFields
from orchestrator.errors import did_you_mean
from workers.errors import UnknownIdError
from workers.policies import POLICIES
from workers.training.sb3 import EVALUATE_CHOICES

POSITIVE_INTS = ("total_timesteps", "episodes", "n_envs", "checkpoint_every", "eval_every")
BUDGETS = ("total_timesteps", "episodes")
STOP_KEYS = ("mean_return", "success_rate", "window")


def _positive_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 1


def _value_issues(key: str, value: Any, path: tuple[str | int, ...]) -> list[SpecIssue]:
    if key in POSITIVE_INTS and not _positive_int(value):
        return [issue(path, f"{key} must be an integer >= 1, got {value!r}")]
    if key == "evaluate" and value not in EVALUATE_CHOICES:
        return [issue(path, f"evaluate must be one of {', '.join(EVALUATE_CHOICES)}, got {value!r}",
                      did_you_mean(str(value), EVALUATE_CHOICES))]  # fmt: skip
    if key == "stop":
        if not isinstance(value, dict):
            return [issue(path, "stop must be a mapping, e.g. {mean_return: 300}")]
        out = []
        for k, v in value.items():
            if k not in STOP_KEYS:
                out.append(issue((*path, k), f"unknown stop criterion {k!r}", did_you_mean(k, STOP_KEYS), at_key=True))
            elif k == "window" and not _positive_int(v):
                out.append(issue((*path, k), f"window must be an integer >= 1, got {v!r}"))
            elif k != "window" and (isinstance(v, bool) or not isinstance(v, int | float)):
                out.append(issue((*path, k), f"{k} must be a number, got {v!r}"))
        return out
    return []


def check(spec: CampaignFields) -> list[SpecIssue]:
    """Every problem of the rl policies' training settings, located."""
    out: list[SpecIssue] = []
    for name, entry in spec.policies.items():
        try:
            if POLICIES.metadata(entry.type).get("training") != "rl" or entry.train is None:
                continue
        except UnknownIdError:
            continue  # reported under policies
        base = ("policies", name, "train", "params")
        hyper = entry.train.params
        swept = {p.removeprefix("train.params."): p for p in entry.sweep if p.startswith("train.params.")}
        if not any(b in hyper or b in swept for b in BUDGETS):
            out.append(issue(base[:-1], "a reinforcement-learning policy needs a budget: "
                             "train.params.total_timesteps (or episodes)",
                             "add e.g. params: {total_timesteps: 100000}"))  # fmt: skip
        for key, value in hyper.items():
            out += _value_issues(key, value, (*base, key))
        for key, path in swept.items():
            for i, value in enumerate(entry.sweep[path]):
                out += _value_issues(key, value, ("policies", name, "sweep", path, i))
        best = hyper.get("evaluate") == "best" or "best" in entry.sweep.get("train.params.evaluate", ())
        if best and "eval_every" not in hyper and "eval_every" not in swept:
            where = (*base, "evaluate") if "evaluate" in hyper else ("policies", name, "sweep", "train.params.evaluate")
            out.append(issue(where, "evaluate: best needs periodic evaluations to pick the best from",
                             "add train.params.eval_every (steps), e.g. eval_every: 10000"))  # fmt: skip
    return out


__all__ = ["BUDGETS", "POSITIVE_INTS", "STOP_KEYS", "check"]
