"""Faults the station emulator injects, triggered by trial and step counters.

Faults fire on counters, never on timers, so a test that injects one gets the
same sequence of events on every run. A fault is written ``KIND:key=value,...``:

- ``disconnect:trial=2,step=20,down_s=1.5``: at step 20 of the 2nd trial the
  controller drops every connection and the lease (a crash, a pulled cable),
  refuses connections for ``down_s`` seconds, then comes back.
- ``stall:trial=1,step=10,stall_s=3``: the controller stops answering anything
  (heartbeats included) for ``stall_s`` seconds: a network partition.
- ``slow:trial=1,delay_s=0.05``: every reply during the trial comes ``delay_s``
  late (``trial=0`` means every trial).
- ``refuse:trial=3,op=reset,reason=gripper fault`` (``op`` is ``reset`` or
  ``step``; ``step=N`` picks the step): the robot refuses that command.

Trials are counted by the controller's resets, from 1; steps within a trial from 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from workers.errors import did_you_mean
from workers.stations.protocol import StationConfigError

KINDS: dict[str, dict[str, type]] = {
    "disconnect": {"trial": int, "step": int, "down_s": float},
    "stall": {"trial": int, "step": int, "stall_s": float},
    "slow": {"trial": int, "delay_s": float},
    "refuse": {"trial": int, "step": int, "op": str, "reason": str},
}
TYPE_NAMES: dict[type, str] = {int: "an integer", float: "a number", str: "text"}
DEFAULTS: dict[str, dict[str, Any]] = {
    "disconnect": {"step": 1, "down_s": 1.0},
    "stall": {"step": 1, "stall_s": 3.0},
    "slow": {"delay_s": 0.05},
    "refuse": {"step": 1, "op": "step", "reason": "command refused by the controller"},
}


@dataclass(frozen=True, slots=True)
class Fault:
    """One injected fault; see the module docstring for the kinds."""

    kind: str
    trial: int
    step: int = 1
    op: str = "step"
    seconds: float = 0.0
    reason: str = ""

    def matches(self, op: str, trial: int, step: int) -> bool:
        """True when this fault fires on ``op`` at this trial and step."""
        if self.trial not in (0, trial):
            return False
        if self.kind == "slow":
            return True
        if self.kind == "refuse" and self.op == "reset":
            return op == "reset"
        return op == "step" and step == self.step

    def describe(self) -> str:
        """``disconnect at trial 2 step 20``, ``refuse reset at trial 3``, ``slow at trial 1``."""
        if self.kind == "slow":
            return f"slow at trial {self.trial}"
        if self.kind == "refuse" and self.op == "reset":
            return f"refuse reset at trial {self.trial}"
        return f"{self.kind} at trial {self.trial} step {self.step}"


def parse_fault(text: str) -> Fault:
    """Parse ``KIND:key=value,...``; errors name the bad part and suggest fixes."""
    kind, _, rest = text.strip().partition(":")
    if kind not in KINDS:
        hint = did_you_mean(kind, KINDS, choices="kinds")
        raise StationConfigError(f"fault {text!r}: unknown kind {kind!r}", hint=hint)
    fields = KINDS[kind]
    values: dict[str, Any] = dict(DEFAULTS[kind])
    for part in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, raw = part.partition("=")
        if not eq:
            raise StationConfigError(f"fault {text!r}: {part!r} is not key=value")
        if key not in fields:
            hint = did_you_mean(key, fields, choices="keys")
            raise StationConfigError(f"fault {text!r}: unknown key {key!r} for {kind}", hint=hint)
        try:
            values[key] = fields[key](raw)
        except ValueError as e:
            raise StationConfigError(
                f"fault {text!r}: {key}={raw!r} is not {TYPE_NAMES[fields[key]]}"
            ) from e
    if "trial" not in values:
        raise StationConfigError(f"fault {text!r}: trial=N is required", hint="trials count from 1")
    trial, step = int(values["trial"]), int(values.get("step", 1))
    if trial < 0 or step < 1:
        raise StationConfigError(f"fault {text!r}: trial must be >= 0 and step >= 1")
    op = str(values.get("op", "step"))
    if op not in ("reset", "step"):
        raise StationConfigError(f"fault {text!r}: op must be 'reset' or 'step'")
    seconds = float(values.get("down_s", values.get("stall_s", values.get("delay_s", 0.0))))
    if seconds < 0:
        raise StationConfigError(f"fault {text!r}: durations must be >= 0")
    return Fault(kind, trial, step, op, seconds, str(values.get("reason", "")))
