"""docker-compose.yml, run without Docker: its commands and environment as local processes.

Docker cannot run here, so this reads the compose file and starts what it says,
head and two sim workers, as processes on 127.0.0.1, translating only what a
container network provides: the service name ``head`` becomes 127.0.0.1, the
ports become free ones, ``0.0.0.0`` becomes loopback, the state volume a
temporary directory, and ``${VAR}`` interpolation reads the test's values (as
``.env`` would). Then the quickstart goes in through the HTTP API and must
complete, with its trials on the workers, its MCAP logs downloadable and its
report pullable.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import secrets
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest
import yaml
from mcap.reader import make_reader

from orchestrator.service import remote
from tests.orchestrator.service_server import free_port, wait_for

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
INTERPOLATION = re.compile(r"\$\{(\w+)(?::?([?-])([^}]*))?\}")


def _interpolate(value: str, env: Mapping[str, str]) -> str:
    """Compose's ``${VAR}``, ``${VAR:-default}`` and ``${VAR:?error}``."""

    def one(m: re.Match[str]) -> str:
        name, kind, arg = m.group(1), m.group(2), m.group(3)
        if env.get(name):
            return env[name]
        if kind == "?":
            raise AssertionError(f"compose would refuse to start: {arg}")
        return arg or ""

    return INTERPOLATION.sub(one, value)


class Lab:
    """The compose file, translated to loopback."""

    def __init__(self, tmp: Path) -> None:
        self.compose = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
        self.tmp = tmp
        self.ray_port = free_port()
        self.http_port = free_port()
        self.dotenv = {"RAY_AUTH_TOKEN": secrets.token_hex(32)}
        self.volumes = {}
        for spec in self.compose["services"]["head"].get("volumes", []):
            volume, _, target = spec.partition(":")
            self.volumes[target] = tmp / volume
        self.logs: list[Path] = []
        self.procs: list[subprocess.Popen[bytes]] = []

    def service(self, name: str) -> dict[str, Any]:
        service: dict[str, Any] = self.compose["services"][name]
        return service

    def argv(self, name: str) -> list[str]:
        words = {"head:6379": f"127.0.0.1:{self.ray_port}", "6379": str(self.ray_port),
                 "8470": str(self.http_port), "0.0.0.0": "127.0.0.1"}  # fmt: skip
        tokens = [words.get(t, t) for t in shlex.split(self.service(name)["command"])]
        assert tokens[0] == "graspcamp"
        return [sys.executable, "-m", "orchestrator.cli", *tokens[1:]]

    def env(self, name: str) -> dict[str, str]:
        env = dict(os.environ)
        for key in ("RAY_ADDRESS", "GRASPCAMP_HOME", "RAY_AUTH_MODE", "RAY_AUTH_TOKEN"):
            env.pop(key, None)  # nothing of the test's own set-up leaks into the "containers"
        env["HOME"] = str(self.tmp / f"home-{name}")  # each container has its own ~/.ray
        for key, value in (self.service(name).get("environment") or {}).items():
            value = _interpolate(str(value), self.dotenv)
            env[key] = str(self.volumes.get(value, value))
        return env

    def spawn(self, name: str, index: int = 0) -> subprocess.Popen[bytes]:
        log = self.tmp / f"{name}-{index}.log"
        self.logs.append(log)
        with open(log, "ab") as out:
            proc = subprocess.Popen(
                self.argv(name), env=self.env(name), stdout=out, stderr=subprocess.STDOUT,
                start_new_session=True,
            )  # fmt: skip
        self.procs.append(proc)
        return proc

    @contextmanager
    def running(self) -> Iterator[None]:
        """Everything spawned inside is stopped at the end, as `docker compose down` does."""
        try:
            yield
        finally:
            _stop_all(self.procs)

    def tail(self) -> str:
        return "\n".join(f"--- {p.name}\n{p.read_text()[-3000:]}" for p in self.logs if p.exists())


def _stop_all(procs: list[subprocess.Popen[bytes]]) -> None:
    """`docker compose down`: SIGTERM to every container, 10 s of grace, then SIGKILL (whole groups)."""
    for proc in procs:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
    deadline = time.monotonic() + 10
    for proc in procs:
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(max(0.1, deadline - time.monotonic()))
    for proc in procs:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)  # `ray start --block` drains for up to 30 s
        proc.wait(10)


def _healthy(url: str) -> bool:
    try:
        return httpx.get(f"{url}/health", timeout=2).status_code == 200
    except httpx.HTTPError:
        return False


def test_the_compose_file_describes_a_lab() -> None:
    compose = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    head, worker = compose["services"]["head"], compose["services"]["sim-worker"]
    state = head["volumes"][0].split(":")[1]
    assert head["environment"]["GRASPCAMP_HOME"] == state
    assert head["ports"] == ["8470:8470"] and "--port 8470" in head["command"]
    assert "--ray-head-port 6379" in head["command"]
    assert "--head head:6379" in worker["command"] and "--block" in worker["command"]
    assert "ports" not in worker  # scalable: nothing published per worker
    assert worker["environment"]["RAY_AUTH_TOKEN"] == head["environment"]["RAY_AUTH_TOKEN"]
    dockerfile = (ROOT / "Dockerfile").read_text()
    assert "requirements.lock" in dockerfile and "GRASPCAMP_HOME" in dockerfile


def test_head_and_two_workers_run_the_quickstart_submitted_over_http(tmp_path: Path) -> None:
    lab = Lab(tmp_path)
    url = f"http://127.0.0.1:{lab.http_port}"
    head_env = lab.env("head")
    made = subprocess.run(
        [sys.executable, "-m", "orchestrator.cli", "token", "create", "alice"],
        env=head_env, capture_output=True, text=True, timeout=60, check=True,
    )  # the README's `docker compose exec head graspcamp token create alice`
    token = made.stdout.strip()
    headers = {"Authorization": f"Bearer {token}"}
    with lab.running():
        head = lab.spawn("head")
        wait_for(lambda: _healthy(url) or head.poll() is not None, 120, "the head to answer /health")
        assert head.poll() is None, lab.tail()
        workers: list[list[subprocess.Popen[bytes]]] = []
        restarts = {"left": 2 * int(lab.service("sim-worker")["restart"] == "unless-stopped")}

        def nodes() -> list[dict[str, Any]]:
            for i, procs in enumerate(workers):  # compose's restart policy, for a worker whose
                if procs[-1].poll() is not None and restarts["left"]:  # raylet timed out on a busy box
                    restarts["left"] -= 1
                    procs.append(lab.spawn("sim-worker", i))
            got: list[dict[str, Any]] = httpx.get(f"{url}/workers", headers=headers, timeout=30).json()["workers"]
            return got

        # `--scale sim-worker=2`, one after the other: two raylets starting at once on two
        # busy cores can miss Ray's fixed 15 s wait for their agents.
        def alive() -> int:
            return sum(bool(n["alive"]) for n in nodes())

        for i in range(2):
            workers.append([lab.spawn("sim-worker", i)])
            try:
                wait_for(lambda: alive() == len(workers) + 1, 120, f"worker {i} alive", every_s=1)
            except AssertionError:
                raise AssertionError(lab.tail()) from None
        by_role = sorted(nodes(), key=lambda n: not n["head"])
        assert by_role[0]["head"] and by_role[0]["cpus"] == 0  # trials run on the workers only
        assert all(n["cpus"] > 0 for n in by_role[1:])

        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("GRASPCAMP_TOKEN", token)
            submitted = remote.submit(url, ROOT / "campaigns" / "quickstart.yaml")
            assert submitted["campaign"] == "quickstart" and submitted["owner"] == "alice"
            def ended() -> dict[str, Any] | None:
                got = remote.status(url, "quickstart")
                assert isinstance(got, dict)
                return got if got["state"] in ("done", "stopped") else None

            try:
                final = wait_for(ended, 240, "the quickstart to complete", every_s=1)
            except AssertionError:
                raise AssertionError(lab.tail()) from None
            assert final["state"] == "done", lab.tail()
            assert final["pending"] == final["running"] == 0
            assert final["done"] + final["errored"] == final["total"] == 40
            assert final["done"] >= 30  # errors are reported apart, never the bulk

            trials = httpx.get(f"{url}/campaigns/quickstart/trials", params={"state": "done", "limit": 1},
                               headers=headers, timeout=30).json()["trials"]  # fmt: skip
            mcap = httpx.get(f"{url}/campaigns/quickstart/trials/{trials[0]['key']}/mcap", headers=headers, timeout=30)
            assert mcap.status_code == 200
            summary = make_reader(io.BytesIO(mcap.content)).get_summary()
            assert summary is not None and summary.statistics is not None
            assert summary.statistics.message_count > 0

            pulled = remote.pull_report(url, "quickstart", tmp_path / "report")
            assert {"report.md", "report.html", "report.json"} <= {p.name for p in pulled}
        assert all(procs[-1].poll() is None for procs in workers), lab.tail()
    assert head.poll() is not None
