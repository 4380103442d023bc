"""A live service for the web view's tests: three tokens, a queue the test can hold."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

from orchestrator.service.auth import create_token
from orchestrator.service.server import create_app
from orchestrator.store.sqlite import Store
from tests.orchestrator.service_server import live_server, wait_for


class Lab:
    """The server's URL, its state directory, the tokens of alice, bob and root (admin)."""

    def __init__(self, url: str, home: Path, tokens: dict[str, str], gate: threading.Event) -> None:
        self.url, self.home, self.tokens, self.gate = url, home, tokens, gate

    def client(self, who: str | None) -> httpx.Client:
        headers = {}
        if who == "wrong":
            headers["Authorization"] = "Bearer gct_not-a-token"
        elif who is not None:
            headers["Authorization"] = f"Bearer {self.tokens[who]}"
        return httpx.Client(base_url=self.url, headers=headers, timeout=30)

    def get(self, who: str, path: str, **params: Any) -> Any:
        with self.client(who) as c:
            r = c.get(path, params=params)
        assert r.status_code == 200, r.text
        return r.json()

    def submit(self, who: str, text: str) -> dict[str, Any]:
        with self.client(who) as c:
            r = c.post("/campaigns", content=text)
        assert r.status_code == 201, r.text
        out: dict[str, Any] = r.json()
        return out

    def wait_state(self, who: str, name: str, state: str, timeout_s: float = 60) -> dict[str, Any]:
        return wait_for(
            lambda: (d := self.get(who, f"/campaigns/{name}"))["state"] == state and d,
            timeout_s, f"{name} to become {state}",
        )  # fmt: skip

    @contextmanager
    def held(self) -> Iterator[None]:
        """Campaigns submitted inside the block stay queued until it ends."""
        self.gate.clear()
        try:
            yield
        finally:
            self.gate.set()


@contextmanager
def lab(home: Path) -> Iterator[Lab]:
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GRASPCAMP_HOME", str(home))
        store_path = home / "graspcamp.sqlite"
        with Store(store_path) as store:
            tokens = {
                "alice": create_token(store, "alice"),
                "bob": create_token(store, "bob"),
                "root": create_token(store, "root", admin=True),
            }
        gate = threading.Event()
        gate.set()
        app = create_app(store_path, max_running=lambda: 1 if gate.is_set() else 0, queue_poll_s=0.2)
        with live_server(app) as url:
            yield Lab(url, home, tokens, gate)


def logged_spec(name: str, *, trials: int = 4, sleep_s: float = 0.0) -> str:
    """Two no-op policies on the ``test-logged`` backend (real MCAP logs, seed-dependent
    outcomes), with a McNemar comparison: every section of the campaign page has data."""
    return (
        f"name: {name}\nseed: 11\nbackend: test-logged\nobjects: [navel_orange, plum_tomato]\n"
        f"policies:\n  calm: {{type: noop-v1, params: {{sleep_s: {sleep_s}}}}}\n"
        f"  other: {{type: noop-v1, params: {{sleep_s: {sleep_s}}}}}\n"
        f"blocks:\n  - name: main\n    policies: [calm, other]\n    trials: {trials}\n"
        "analysis:\n  comparisons:\n    - {a: calm, b: other, test: mcnemar, pair_by: cell}\n"
    )


@contextmanager
def station_at_work(server: Lab, campaign: str) -> Iterator[str]:
    """Station ``test-arm`` up (emulator, agent, operator "ana" attached) with a held campaign
    of alice's whose first trial the scheduler has sent there; yields that trial's key.

    The campaign is cancelled and the station stopped when the block ends.
    """
    from tests.conftest import TEST_STATION
    from tests.orchestrator.test_stations_campaign import Emulated
    from tests.workers.stations.harness import ConsoleThread

    spec = logged_spec(campaign, trials=2).replace("backend: test-logged", f"backend: station:{TEST_STATION}")
    with server.held():
        server.submit("alice", spec)
        with Store(server.home / "graspcamp.sqlite") as store:
            first = str(store.trial_rows(campaign)[0]["key"])
            store.mark_running([first])  # as the scheduler does when it sends the trial there
        station = Emulated()
        try:
            console = ConsoleThread(TEST_STATION, [])
            try:
                yield first
            finally:
                console.stop()
        finally:
            station.close()
            with server.client("alice") as c:
                c.post(f"/campaigns/{campaign}/cancel")
