"""The operator console, driven by scripted input, against the real desk actor on Ray."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator

import pytest

from tests.workers.stations.harness import ConsoleThread, wait_for_actor
from workers.contract import TrialSpec
from workers.stations.console import INTERRUPTED, OperatorConsole, ScriptedIO, parse_score
from workers.stations.desk import OperatorLink, desk_actor_name, trial_view
from workers.stations.protocol import OperatorDetachedError, Placement

PLACEMENT = Placement("tangerine", (0.01, -0.02, 0.78), 15.0, "on the cross, stem up")
# Labels that would unblind the operator: none may reach a blinded console.
SECRET_LABELS = ("svr_wht", "svr-wht-v1", "tailored", "navel_orange", "approach")


def _spec(key: str, **kw: object) -> TrialSpec:
    return TrialSpec(
        key=key, campaign="lab", spec_hash="h", block="tailored", policy="svr_wht",
        policy_type="svr-wht-v1", object="tangerine", index=0, seed=1,
        trained_on="navel_orange", condition={"approach": "D1"}, backend="station:desk",
        **kw,  # type: ignore[arg-type]
    )


@pytest.fixture
def station(ray_local: None, request: pytest.FixtureRequest) -> Iterator[str]:
    name = f"desk-{request.node.name[:30]}"
    yield name
    wait_for_actor(desk_actor_name(name), present=False)


def test_blinded_trial_then_unblinded_trial(station: str) -> None:
    lines = [
        "maybe", "y",                      # a non-answer is asked again
        "five", "4.5", "3.5", "4", "bruise on the side",  # bad scores are asked again
        "y", "2", "3,25", "",
    ]  # fmt: skip
    console = ConsoleThread(station, lines, max_trials=2)
    link = OperatorLink(station)
    blinded = _spec("a" * 40)
    assert link.ask({"kind": "reset", **trial_view(blinded, PLACEMENT, station)})["confirmed"]
    scores = link.ask({"kind": "score", "key": blinded.key, "object": "tangerine", "duration_s": 6.0})
    assert scores == {"prehensile": 3.5, "quality": 4.0, "note": "bruise on the side", "operator": "ana"}
    open_spec = _spec("b" * 40, operator={"blinded": False})
    assert link.ask({"kind": "reset", **trial_view(open_spec, PLACEMENT, station)})["confirmed"]
    scores = link.ask({"kind": "score", "key": open_spec.key, "object": "tangerine", "duration_s": 6.0})
    assert scores == {"prehensile": 2.0, "quality": 3.25, "note": None, "operator": "ana"}
    transcript = console.join()
    first, _, second = transcript.partition("Next trial " + "b" * 12)
    assert "Place: tangerine" in first and "on the cross, stem up" in first
    assert "Policy: (blinded)" in first
    for label in SECRET_LABELS:
        assert label not in first, label
    # The unblinded trial shows what the spec allows, which proves the check above can fail.
    assert "svr_wht" in second and "navel_orange" in second
    assert "'five' is not a score" in first and "'4.5' is not a score" in first
    assert "slips mid-way" in first and "heavy bruises" in first  # Table II legends
    assert "2 trials scored" in transcript


def test_blinded_request_carries_no_labels() -> None:
    view = trial_view(_spec("c" * 40), PLACEMENT, "s")
    text = repr(view)
    for label in SECRET_LABELS:
        assert label not in text, label
    assert view["blinded"] is True
    assert trial_view(_spec("c" * 40, operator={"blinded": True}), PLACEMENT, "s")["blinded"]


def test_detach_at_reset_prompt_interrupts_the_waiting_trial(station: str) -> None:
    console = ConsoleThread(station, ["q"])
    link = OperatorLink(station)
    # Told by the desk ("detached"), or, if the desk was gone first, by Ray ("went away").
    with pytest.raises(OperatorDetachedError, match=r"detached|went away"):
        link.ask({"kind": "reset", **trial_view(_spec("d" * 40), PLACEMENT, station)})
    assert "0 trials scored" in console.join()
    wait_for_actor(desk_actor_name(station), present=False)
    with pytest.raises(OperatorDetachedError, match="no operator is attached"):
        OperatorLink(station)


def test_end_of_input_detaches(station: str) -> None:
    console = ConsoleThread(station, ["y"])  # confirms, then input ends before the scores
    link = OperatorLink(station)
    view = trial_view(_spec("e" * 40), PLACEMENT, station)
    assert link.ask({"kind": "reset", **view})["confirmed"]
    with pytest.raises(OperatorDetachedError):
        link.ask({"kind": "score", "key": "e" * 40, "object": "tangerine", "duration_s": 6.0})
    console.join()


class ThinkingIO(ScriptedIO):
    """An operator who has not answered yet: ``ask`` waits, watching ``cancelled``
    as the terminal does (``TerminalIO`` polls it between reads)."""

    def ask(self, prompt: str, cancelled: Callable[[], bool] = lambda: False) -> str | None:
        self.shown.append(prompt)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            if cancelled():
                return INTERRUPTED
            time.sleep(0.05)
        return None


def test_a_withdrawal_is_announced_while_the_prompt_is_open(station: str) -> None:
    stop = threading.Event()
    console = ConsoleThread(station, [], ThinkingIO([]), stop=stop.is_set)

    def station_lost() -> None:
        # The console shows the trial to the operator: now the station drops.
        if any("Next trial" in s for s in console.io.shown):
            raise OperatorDetachedError("station lost while waiting")

    link = OperatorLink(station)
    with pytest.raises(OperatorDetachedError, match="station lost"):
        link.ask({"kind": "reset", **trial_view(_spec("f" * 40), PLACEMENT, station)}, alive=station_lost)
    withdrawn_at = time.monotonic()
    while not any("withdrawn" in s for s in console.io.shown) and time.monotonic() < withdrawn_at + 20:
        time.sleep(0.02)
    told_after = time.monotonic() - withdrawn_at
    stop.set()
    transcript = console.join()
    assert "was withdrawn (station lost while waiting)" in transcript
    assert told_after < 1.0, f"the operator learned of it after {told_after:.2f} s"
    assert "Running..." not in transcript and "Scores sent" not in transcript


def test_second_console_is_refused(station: str) -> None:
    from workers.stations.console import ConsoleError

    gate = threading.Event()
    first = ConsoleThread(station, [], stop=gate.is_set)
    try:
        with pytest.raises(ConsoleError, match="already attached"):
            OperatorConsole(station, ScriptedIO([])).attach()
    finally:
        gate.set()
    first.join()


@pytest.mark.parametrize(("text", "value"), [("3", 3.0), ("3.5", 3.5), (" 2,75 ", 2.75), ("0", 0.0), ("4", 4.0)])
def test_parse_score_accepts_fractions(text: str, value: float) -> None:
    assert parse_score(text) == value


@pytest.mark.parametrize("text", ["", "x", "-0.5", "4.01", "nan", "inf"])
def test_parse_score_rejects(text: str) -> None:
    assert parse_score(text) is None


def test_ping_names_the_oldest_request_the_operator_is_asked() -> None:
    """What the web view's stations page shows as the trial waiting for the operator."""
    from workers.stations.desk import OperatorDesk

    desk = OperatorDesk("desk", "ana")  # the class itself: no actor needed to read its state
    assert desk.ping()["asking"] is None
    before = time.time()
    first = desk.submit({"kind": "reset", "key": "k1", "campaign": "lab", "object": "tangerine"})
    desk.submit({"kind": "score", "key": "k2", "campaign": "lab"})
    asking = desk.ping()["asking"]
    assert {k: asking[k] for k in ("kind", "key", "campaign")} == {"kind": "reset", "key": "k1", "campaign": "lab"}
    assert before <= asking["asked_at"] <= time.time() and desk.ping()["pending"] == 2
    assert desk.answer(first, {"confirmed": True}) is None
    assert desk.ping()["asking"]["key"] == "k2"
