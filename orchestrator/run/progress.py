"""Progress of a running campaign, as the scheduler reports it and ``watch`` polls it.

Pure data plus a rate meter; rendering lives in ``orchestrator.cli.progress_view``.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from orchestrator.store.sqlite import Store


@dataclass(frozen=True, slots=True)
class PolicyProgress:
    """Live success rate of one policy: ``successes / done``."""

    policy: str
    total: int
    done: int
    successes: int
    errored: int

    @property
    def success_rate(self) -> float | None:
        return self.successes / self.done if self.done else None


@dataclass(frozen=True, slots=True)
class Progress:
    """One snapshot of a campaign.

    Attributes:
        rate: trials finished (done or errored) per second, over the last seconds.
        eta_s: remaining / rate, None while the rate is unknown.
        training: one dict per reinforcement-learning job (``orchestrator.store.job_curves.
            training_progress``: job, policy, state, timesteps, total_timesteps,
            mean_return, success_rate, steps_per_s, eta_s, error).
        training_states: training jobs of every kind per state (``{"done": 3, ...}``).
        note: why something waits (a station not ready, no node offering it, a GPU).
    """

    campaign: str
    state: str
    total: int
    pending: int
    running: int
    done: int
    errored: int
    cancelled: int
    rate: float
    eta_s: float | None
    elapsed_s: float
    policies: tuple[PolicyProgress, ...] = field(default_factory=tuple)
    training: tuple[dict[str, Any], ...] = field(default_factory=tuple)
    training_states: dict[str, int] = field(default_factory=dict)
    note: str | None = None

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["policies"] = [
            {**asdict(p), "success_rate": p.success_rate} for p in self.policies
        ]
        d["training"] = [dict(t) for t in self.training]
        return d


class RateMeter:
    """Finished-trial rate over a sliding window (default 5 s)."""

    def __init__(self, window_s: float = 5.0) -> None:
        self.window_s = window_s
        self._samples: deque[tuple[float, int]] = deque()
        self.started = time.monotonic()

    def update(self, finished: int, now: float | None = None) -> float:
        """Add a sample of the cumulative finished count; returns trials/s."""
        now = time.monotonic() if now is None else now
        self._samples.append((now, finished))
        while len(self._samples) > 2 and now - self._samples[0][0] > self.window_s:
            self._samples.popleft()
        t0, n0 = self._samples[0]
        return (finished - n0) / (now - t0) if now > t0 else 0.0


def snapshot(store: Store, campaign: str, meter: RateMeter) -> Progress:
    """Read a campaign's progress from the store (the ``watch`` path)."""
    record = store.campaign(campaign)
    c = store.counts(campaign)
    finished = c["done"] + c["errored"]
    rate = meter.update(finished)
    remaining = c["pending"] + c["running"]
    from orchestrator.store.job_curves import training_progress

    states: dict[str, int] = {}
    for job in store.jobs(campaign):
        states[job["state"]] = states.get(job["state"], 0) + 1
    return Progress(
        campaign=campaign,
        state=record.state,
        total=c["total"],
        pending=c["pending"],
        running=c["running"],
        done=c["done"],
        errored=c["errored"],
        cancelled=c["cancelled"],
        rate=rate,
        eta_s=remaining / rate if rate > 0 else None,
        elapsed_s=time.monotonic() - meter.started,
        policies=tuple(PolicyProgress(**p) for p in store.policy_stats(campaign)),
        training=tuple(training_progress(store, campaign)),
        training_states=states,
        note=record.note,
    )
