"""The station emulator and the tcp-v1 driver over loopback: lease, heartbeat, faults, e-stop.

The emulator runs in this process here (its own threads, real TCP on
127.0.0.1, the MuJoCo sim behind it); the campaign tests run it as a separate
process. Faults fire on trial/step counters, so every run sees the same events.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest

from workers.contract import TrialSpec
from workers.errors import StationLostError, UnknownIdError
from workers.stations import STATIONS, build_driver
from workers.stations.emulator import Emulator, serve
from workers.stations.protocol import (
    StationBusyError,
    StationConfigError,
    StationDriver,
    StationRefusedError,
    StationStep,
)

pytestmark = pytest.mark.slow


def spec(seed: int = 1, policy_type: str = "noop-v1", duration_s: float = 1.0, **kw: Any) -> TrialSpec:
    return TrialSpec(
        key=f"key{seed:04d}", campaign="c", spec_hash="h", block="b", policy="p",
        policy_type=policy_type, object="navel_orange", index=0, seed=seed,
        backend="station:emu", sim={"duration_s": duration_s}, **kw,
    )  # fmt: skip


def policy(s: TrialSpec) -> Any:
    from workers.policies import build_policy

    return build_policy(s, None)


@pytest.fixture
def emulator() -> Iterator[Any]:
    """``emulator(*faults, lease_ttl_s=...)``: an emulator on loopback, closed after the test."""
    made: list[Emulator] = []

    # A TTL that a loaded test machine cannot miss by accident; the stall test shortens it.
    def make(*faults: str, lease_ttl_s: float = 2.0, pace: float = 0.0) -> Emulator:
        made.append(serve("emu", pace=pace, faults=faults, lease_ttl_s=lease_ttl_s).start())
        return made[-1]

    yield make
    for e in made:
        e.close()


def driver(em: Emulator, **options: Any) -> StationDriver:
    return build_driver("emu", "tcp-v1", {"port": em.address[1], "reply_timeout_s": 1.0, **options})


def status(em: Emulator) -> dict[str, Any]:
    from workers.stations.wire import LineSocket

    conn = LineSocket.connect(*em.address, 2.0)
    try:
        return conn.request({"op": "status"}) | conn.request({"op": "history"})
    finally:
        conn.close()


def test_registry_lists_the_tcp_driver_and_suggests_close_ids() -> None:
    assert "tcp-v1" in STATIONS.ids()
    with pytest.raises(UnknownIdError, match="did you mean 'tcp-v1'"):
        build_driver("emu", "tcp-v2", {"port": 1})
    with pytest.raises(StationConfigError, match="did you mean 'port'"):
        build_driver("emu", "tcp-v1", {"prot": 1})
    with pytest.raises(StationConfigError, match="needs a port"):
        build_driver("emu", "tcp-v1", {})
    with pytest.raises(StationConfigError, match="is not a number"):
        build_driver("emu", "tcp-v1", {"port": 1, "reply_timeout_s": "soon"})


@pytest.mark.parametrize("driver_id", STATIONS.ids())
def test_driver_contract(driver_id: str, emulator: Any) -> None:
    """Every registered driver: connect, reset, run streaming every step, probe, disconnect."""
    em = emulator()
    d = build_driver("emu", driver_id, {"port": em.address[1]})
    assert isinstance(d, StationDriver)
    assert d.probe() == (True, "ok")
    steps: list[StationStep] = []
    s = spec()
    with d:
        placement = d.reset(s)
        assert placement.object == "navel_orange" and "table mark" in placement.instructions
        run = d.run(s, policy(s), steps.append)
        d.check_alive()
    assert run.steps == len(steps) == 50  # 1 s at 50 Hz, every step streamed
    assert [round(st.t, 6) for st in steps[:3]] == [0.0, 0.02, 0.04]
    assert set(steps[0].observation) == {"g_pos", "f_prs", "f_mot", "obj_rel", "time"}
    assert len(steps[0].observation["f_prs"]) == 27 and steps[0].object_pose is not None
    assert run.station_scores is not None and set(run.station_scores) == {"prehensile", "quality"}
    d.disconnect()  # idempotent
    leases = status(em)["leases"]
    assert [lease["ended"] for lease in leases] == ["released"]


def test_emulated_station_moves_the_same_physics_as_the_sim(emulator: Any) -> None:
    """Same spec, same seed: the teleoperator's grasp scores alike through the emulator and in sim."""
    from workers.sim.runner import run_sim_trial

    s = spec(seed=3, policy_type="teleop-v1", duration_s=6.0, success={"min_prehensile": 3.0})
    with driver(emulator()) as d:
        d.reset(s)
        run = d.run(s, policy(s), lambda step: None)
    outcome, _ = run_sim_trial(s, policy(s))
    assert run.station_scores == {"prehensile": outcome.prehensile_score, "quality": outcome.quality_score}
    assert run.peak_force_n == outcome.peak_force_n and run.lift_height_m == outcome.lift_height_m
    assert run.peak_force_n > 0  # it touched the orange: the comparison is not of two empty runs


def test_lease_is_exclusive_and_waits(emulator: Any) -> None:
    em = emulator()
    first = driver(em)
    first.connect()
    try:
        with pytest.raises(StationBusyError, match="busy"):
            driver(em, lease_wait_s=0.3).connect()
        got: list[float] = []

        def second() -> None:
            with driver(em, lease_wait_s=10.0):
                got.append(time.monotonic())

        t = threading.Thread(target=second)
        t.start()
        time.sleep(0.3)
        assert not got  # still waiting for the first client's lease
        released = time.monotonic()
        first.disconnect()
        t.join(10)
        assert got and got[0] >= released
    finally:
        first.disconnect()
    leases = status(em)["leases"]
    assert len(leases) == 2 and leases[0]["end"] <= leases[1]["start"]


def test_stalled_controller_loses_the_heartbeat(emulator: Any) -> None:
    em = emulator("stall:trial=1,step=10,stall_s=2.5", lease_ttl_s=1.0)
    s = spec()
    d = driver(em, reply_timeout_s=5.0)  # the heartbeat, not the reply timeout, notices
    with pytest.raises(StationLostError, match="no heartbeat answer"), d:
        d.reset(s)
        d.run(s, policy(s), lambda step: None)
    st = status(em)
    assert st["leases"][0]["ended"] == "expired" and st["estopped"] is True
    assert st["lease"] is None
    with driver(em) as again:  # the controller answers again: the next trial runs
        again.reset(s)
        assert again.run(s, policy(s), lambda step: None).steps == 50


def test_disconnect_drops_the_trial_and_the_station_comes_back(emulator: Any) -> None:
    em = emulator("disconnect:trial=1,step=25,down_s=0.6")
    s = spec()
    d = driver(em)
    seen: list[StationStep] = []
    with pytest.raises(StationLostError), d:
        d.reset(s)
        d.run(s, policy(s), seen.append)
    assert len(seen) == 24  # the 25th step never answered
    ok, reason = d.probe()
    assert not ok and "emu" in reason
    deadline = time.monotonic() + 5
    while not d.probe()[0]:
        assert time.monotonic() < deadline, "the station never came back"
        time.sleep(0.05)
    assert status(em)["leases"][0]["ended"] == "disconnect"


def test_slow_replies_within_the_timeout_only_slow_the_trial(emulator: Any) -> None:
    em = emulator("slow:trial=1,delay_s=0.01")
    s = spec(duration_s=0.4)
    with driver(em) as d:
        d.reset(s)
        run = d.run(s, policy(s), lambda step: None)
        d.reset(s)  # trial 2: the fault was for trial 1 only
        again = d.run(s, policy(s), lambda step: None)
    assert run.steps == again.steps == 20
    assert status(em)["delayed"]["step"] == 20  # every step of trial 1, none of trial 2


def test_replies_slower_than_the_timeout_lose_the_station(emulator: Any) -> None:
    em = emulator("slow:trial=1,delay_s=0.5")
    s = spec()
    d = driver(em, reply_timeout_s=0.2)
    with pytest.raises(StationLostError, match="reset"), d:
        d.reset(s)


@pytest.mark.parametrize(
    ("fault", "match"),
    [
        ("refuse:trial=1,op=reset,reason=gripper fault", "refused reset: gripper fault"),
        ("refuse:trial=1,op=step,step=5,reason=joint limit", "refused step: joint limit"),
    ],
)
def test_refused_commands_error_the_trial(emulator: Any, fault: str, match: str) -> None:
    em = emulator(fault)
    s = spec()
    d = driver(em)
    with pytest.raises(StationRefusedError, match=match), d:
        d.reset(s)
        d.run(s, policy(s), lambda step: None)
    st = status(em)
    assert st["estopped"] is True  # leaving with an error stopped the robot
    assert st["leases"][0]["ended"] == "released"  # the station itself is fine


def test_a_failing_policy_stops_the_robot(emulator: Any) -> None:
    em = emulator()
    s = spec()

    class Boom:
        def reset(self, context: Any) -> None:
            self.n = 0

        def act(self, observation: Any) -> Any:
            self.n += 1
            if self.n == 10:
                raise RuntimeError("policy crashed")
            return None

    with pytest.raises(RuntimeError, match="policy crashed"), driver(em) as d:
        d.reset(s)
        d.run(s, Boom(), lambda step: None)
    assert status(em)["estopped"] is True
    with driver(em) as d:  # a reset clears the e-stop
        d.reset(s)
        assert d.run(s, policy(s), lambda step: None).steps == 50


def test_station_emulate_command() -> None:
    """`graspcamp station emulate` serves on loopback; a bad fault is one clear line, exit 2."""
    import json
    import subprocess
    import sys

    from workers.stations.wire import LineSocket

    cmd = [sys.executable, "-m", "orchestrator.cli", "station", "emulate", "emu-cli", "--pace", "0"]
    bad = subprocess.run([*cmd, "--fault", "disconect:trial=1"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2
    assert "error: fault 'disconect:trial=1': unknown kind" in bad.stderr and "did you mean 'disconnect'" in bad.stderr
    assert "Traceback" not in bad.stderr
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        info = json.loads(proc.stdout.readline())
        assert info["host"] == "127.0.0.1" and info["station"] == "emu-cli"
        conn = LineSocket.connect(info["host"], info["port"], 5.0)
        hello = conn.request({"op": "hello"})
        conn.close()
        assert hello["ok"] and hello["station"] == "emu-cli" and hello["pace"] == 0.0
    finally:
        proc.terminate()
        proc.wait(10)
        if proc.stdout:
            proc.stdout.close()


def test_real_time_pace_never_runs_ahead_of_the_wall_clock(emulator: Any) -> None:
    em = emulator(pace=2.0)  # twice real time: a 0.4-s trial takes at least 0.2 s
    s = spec(duration_s=0.4)
    with driver(em) as d:
        d.reset(s)
        d.run(s, policy(s), lambda step: None)
    (run,) = status(em)["runs"]
    # From its first step, the emulator waits until the wall clock catches up with sim time.
    assert run["finished_at"] - run["first_step_at"] >= (0.4 - 0.02) / 2.0


def test_faults_can_be_injected_at_run_time(emulator: Any) -> None:
    em = emulator()
    s = spec()
    from workers.stations.wire import LineSocket

    host, port = em.address
    conn = LineSocket.connect(host, port, 2.0)
    reply = conn.request({"op": "inject", "fault": "refuse:trial=2,op=reset,reason=tray missing"})
    bad = conn.request({"op": "inject", "fault": "refuse:trail=2"})
    conn.close()
    assert reply == {"ok": True, "fault": "refuse reset at trial 2"}
    assert bad["ok"] is False and "did you mean 'trial'" in bad["error"]
    with driver(em) as d:
        d.reset(s)  # trial 1 is fine
        with pytest.raises(StationRefusedError, match="tray missing"):
            d.reset(s)


def test_a_policy_gets_the_same_context_on_a_station_as_in_sim(emulator: Any) -> None:
    """The contract of PolicyContext: the same trial, period, spaces and plan on the emulated
    station as in sim, and neither backend hands the policy an env."""
    from workers.policies.context import PolicyContext
    from workers.sim.runner import run_sim_trial

    class Keeper:
        def reset(self, context: PolicyContext) -> None:
            self.context = context

        def act(self, observation: Any) -> Any:
            return self.context.controller()(self.context.nominal_plan().wrist_target(0.0),
                                             self.context.nominal_plan().open_target)

    s = spec(seed=3, duration_s=0.5)
    on_station, in_sim = Keeper(), Keeper()
    with driver(emulator(), reply_timeout_s=30.0) as d:  # the first reset compiles the scene
        d.reset(s)
        d.run(s, on_station, lambda step: None)
    run_sim_trial(s, in_sim)
    st, sim = on_station.context, in_sim.context
    assert type(st) is type(sim) is PolicyContext and not hasattr(st, "env")
    assert (st.spec, st.object, st.params, st.dt) == (sim.spec, sim.object, sim.params, sim.dt)
    assert st.station == "emu" and sim.station is None
    assert st.observation_space is not None and sim.observation_space is not None
    assert set(st.observation_space.spaces) == set(sim.observation_space.spaces)  # type: ignore[attr-defined]
    assert st.action_space is not None and st.action_space.shape == sim.action_space.shape  # type: ignore[union-attr]
    assert [p.name for p in st.nominal_plan().phases] == [p.name for p in sim.nominal_plan().phases]
    assert [p.end_s for p in st.nominal_plan().phases] == pytest.approx([p.end_s for p in sim.nominal_plan().phases])
    assert st.nominal_plan().duration_s == pytest.approx(0.5)
