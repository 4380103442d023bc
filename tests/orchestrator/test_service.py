"""The HTTP service with a real uvicorn server on 127.0.0.1: auth, queue, remote client.

One server for the module (on the session's local Ray). Its slot count is a
gate the tests open and close, so "queued together" is a state the tests
hold, not a race they hope to win.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import httpx
import pytest

from orchestrator.errors import GraspcampError
from orchestrator.service import remote
from orchestrator.store.sqlite import Store
from tests.orchestrator.service_server import null_spec, wait_for

pytestmark = pytest.mark.slow


class Server:
    def __init__(self, url: str, home: Path, tokens: dict[str, str], gate: threading.Event) -> None:
        self.url = url
        self.home = home
        self.tokens = tokens
        self.gate = gate

    def client(self, who: str | None) -> httpx.Client:
        headers = {}
        if who == "wrong":
            headers["Authorization"] = "Bearer gct_not-a-token"
        elif who is not None:
            headers["Authorization"] = f"Bearer {self.tokens[who]}"
        return httpx.Client(base_url=self.url, headers=headers, timeout=30)

    def submit(self, who: str, text: str, **params: Any) -> httpx.Response:
        with self.client(who) as c:
            return c.post("/campaigns", content=text, params=params)

    def get(self, who: str, path: str) -> Any:
        with self.client(who) as c:
            r = c.get(path)
            assert r.status_code == 200, r.text
            return r.json()

    def wait_state(self, who: str, name: str, state: str, timeout_s: float = 60) -> dict[str, Any]:
        return wait_for(
            lambda: (d := self.get(who, f"/campaigns/{name}"))["state"] == state and d,
            timeout_s, f"{name} to become {state}",
        )  # fmt: skip


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory, ray_local: None) -> Iterator[Server]:
    from tests.orchestrator.web_harness import lab

    with lab(tmp_path_factory.mktemp("service")) as running:  # the same service the web tests use
        yield Server(running.url, running.home, running.tokens, running.gate)


@pytest.fixture(scope="module")
def alices(server: Server) -> str:
    """A finished campaign of alice's."""
    r = server.submit("alice", null_spec("alice-one"))
    assert r.status_code == 201, r.text
    server.wait_state("alice", "alice-one", "done")
    return "alice-one"


def test_health_needs_no_token(server: Server) -> None:
    with server.client(None) as c:
        r = c.get("/health")
    assert r.status_code == 200 and r.json()["status"] == "ok"


ROUTES = [
    ("GET", "/campaigns"),
    ("GET", "/campaigns/{c}"),
    ("GET", "/campaigns/{c}/trials"),
    ("GET", "/campaigns/{c}/events"),
    ("POST", "/campaigns/{c}/resume"),
    ("GET", "/workers"),
    ("GET", "/artifacts"),
]


@pytest.mark.parametrize(("method", "route"), ROUTES)
@pytest.mark.parametrize("who", [None, "wrong"])
def test_every_route_refuses_missing_and_wrong_tokens(
    server: Server, alices: str, method: str, route: str, who: str | None
) -> None:
    with server.client(who) as c:
        r = c.request(method, route.format(c=alices))
    assert r.status_code == 401
    assert r.headers["www-authenticate"] == "Bearer"


def test_submitting_needs_a_token_and_writes_nothing_without(server: Server) -> None:
    for who in (None, "wrong"):
        assert server.submit(who, null_spec("nobodys")).status_code == 401  # type: ignore[arg-type]
    with Store(server.home / "graspcamp.sqlite") as store:
        assert store.find_campaign("nobodys") is None


@pytest.mark.parametrize(("who", "sees"), [("alice", True), ("bob", False), ("root", True)])
def test_owner_and_admin_see_a_campaign_other_users_do_not(
    server: Server, alices: str, who: str, sees: bool
) -> None:
    listed = [c["campaign"] for c in server.get(who, "/campaigns")["campaigns"]]
    assert (alices in listed) is sees
    with server.client(who) as c:
        for route in ("/campaigns/{c}", "/campaigns/{c}/trials", "/campaigns/{c}/events"):
            r = c.get(route.format(c=alices))
            assert r.status_code == (200 if sees else 404), (route, r.text)


def test_submission_records_who_submitted(server: Server, alices: str) -> None:
    one = server.get("root", f"/campaigns/{alices}")
    assert one["owner"] == "alice"
    assert one["done"] == one["total"] == 40
    assert any(e["kind"] == "submitted" and "alice" in e["message"] for e in one["events"])


def test_users_cancel_their_own_campaigns_admins_any(server: Server) -> None:
    server.gate.clear()  # hold the queue: these stay queued
    try:
        for name, who in (("bob-cancel", "bob"), ("bob-cancel-2", "bob")):
            assert server.submit(who, null_spec(name)).status_code == 201
        with server.client("alice") as c:
            assert c.post("/campaigns/bob-cancel/cancel").status_code == 404
        with server.client("bob") as c:
            r = c.post("/campaigns/bob-cancel/cancel")
        assert r.status_code == 200 and r.json()["state"] == "cancelled"
        assert r.json()["cancelled"] == 40
        with server.client("root") as c:
            r = c.post("/campaigns/bob-cancel-2/cancel")
        assert r.status_code == 200 and r.json()["state"] == "cancelled"
        with server.client("alice") as c:
            assert c.post("/campaigns/bob-cancel/resume").status_code == 404
        with server.client("bob") as c:
            r = c.post("/campaigns/bob-cancel/resume")
            assert r.status_code == 200 and r.json()["state"] == "queued" and r.json()["pending"] == 40
            assert c.post("/campaigns/bob-cancel/resume").status_code == 409  # queued already
    finally:
        server.gate.set()
    resumed = server.wait_state("bob", "bob-cancel", "done")
    assert resumed["done"] == resumed["total"] == 40


def test_two_users_campaigns_queue_together_fairly_and_by_priority(server: Server) -> None:
    server.gate.clear()
    try:
        # alice submits two, then bob one, then alice an urgent one.
        for name, who, priority in (("q-a1", "alice", 0), ("q-a2", "alice", 0), ("q-b1", "bob", 0),
                                    ("q-a3", "alice", 5)):  # fmt: skip
            r = server.submit(who, null_spec(name), priority=priority)
            assert r.status_code == 201, r.text
            assert r.json()["state"] == "queued" and r.json()["owner"] == who
        positions = {n: server.get("root", f"/campaigns/{n}")["position"] for n in ("q-a1", "q-a2", "q-b1", "q-a3")}
        # Priority first; then alice and bob take turns, though alice's are older than bob's.
        assert positions == {"q-a3": 1, "q-b1": 2, "q-a1": 3, "q-a2": 4}
        # Each user sees only their own queued campaigns.
        bobs = {c["campaign"] for c in server.get("bob", "/campaigns")["campaigns"]}
        assert {"q-b1"} <= bobs and not bobs & {"q-a1", "q-a2", "q-a3"}
    finally:
        server.gate.set()
    finals = [server.wait_state("root", n, "done") for n in ("q-a3", "q-b1", "q-a1", "q-a2")]
    started = [f["started_at"] for f in finals]
    assert started == sorted(started)
    assert all(f["done"] == f["total"] == 40 for f in finals)


def test_resubmitting_a_name_is_a_conflict(server: Server, alices: str) -> None:
    # Alice's own name is a conflict; to Bob her campaign does not exist (404, as on GET).
    for who, code in (("alice", 409), ("bob", 404)):
        r = server.submit(who, null_spec(alices))
        assert r.status_code == code
        assert "--as" in r.json()["detail"]
    assert not any(state in r.json()["detail"] for state in ("queued", "running", "done"))
    r = server.submit("bob", null_spec(alices), **{"as": "bobs-copy"})
    assert r.status_code == 201 and r.json()["campaign"] == "bobs-copy"
    server.wait_state("bob", "bobs-copy", "done")


def test_trials_are_paged_and_filtered(server: Server, alices: str) -> None:
    page = server.get("alice", f"/campaigns/{alices}/trials?offset=5&limit=10&object=bell_pepper")
    assert page["total"] == 20 and len(page["trials"]) == 10
    assert {t["object"] for t in page["trials"]} == {"bell_pepper"}
    everything = server.get("alice", f"/campaigns/{alices}/trials?limit=1000&state=done")["trials"]
    assert [t["key"] for t in everything[20:30]] == [t["key"] for t in server.get(
        "alice", f"/campaigns/{alices}/trials?offset=20&limit=10&state=done")["trials"]]  # fmt: skip
    assert len({t["key"] for t in everything}) == 40
    one = everything[0]
    got = server.get("alice", f"/campaigns/{alices}/trials/{one['key']}")
    assert got["key"] == one["key"] and got["state"] == "done"
    with server.client("alice") as c:  # the null backend writes no log
        assert c.get(f"/campaigns/{alices}/trials/{one['key']}/mcap").status_code == 404


def test_workers_lists_the_ray_nodes(server: Server) -> None:
    workers = server.get("bob", "/workers")["workers"]
    assert workers and all(w["alive"] for w in workers)
    assert sum(w["cpus"] for w in workers) == 2  # the session's local Ray


def test_remote_client_submit_status_watch_cancel(
    server: Server, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("GRASPCAMP_TOKEN", server.tokens["bob"])
    spec = tmp_path / "remote.yaml"
    spec.write_text(null_spec("bob-remote", trials=200))
    submitted = remote.submit(server.url, spec)
    assert submitted["campaign"] == "bob-remote" and submitted["owner"] == "bob"
    seen: list[Mapping[str, Any]] = []
    last = remote.watch(server.url, "bob-remote", render=lambda snaps: seen.extend(snaps))
    assert last["state"] == "done" and last["done"] == last["total"] == 400
    assert seen[-1] is last and {"policies", "rate", "eta_s"} <= set(last)
    assert [p["policy"] for p in last["policies"]] == ["noop"]
    status = remote.status(server.url, "bob-remote")
    assert isinstance(status, dict)
    assert {k: status[k] for k in ("campaign", "total", "done", "pending")} == {
        "campaign": "bob-remote", "total": 400, "done": 400, "pending": 0}  # fmt: skip
    mine = remote.status(server.url, None)
    assert isinstance(mine, list) and all(c["owner"] == "bob" for c in mine)
    assert remote.worker_list(server.url)
    with pytest.raises(GraspcampError, match="nothing to cancel"):
        remote.cancel(server.url, "bob-remote")
    with pytest.raises(GraspcampError, match="no campaign 'alice-one'"):
        remote.cancel(server.url, "alice-one")
    monkeypatch.setenv("GRASPCAMP_TOKEN", "gct_wrong")
    with pytest.raises(GraspcampError, match="refused the API token"):
        remote.status(server.url, None)


def test_remote_client_reports_an_unreachable_server(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRASPCAMP_TOKEN", "gct_x")
    with pytest.raises(GraspcampError, match="cannot reach the graspcamp server"):
        remote.status("http://127.0.0.1:9", None)


def test_report_in_every_format_and_pulled_with_its_plots(
    server: Server, alices: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with server.client("alice") as c:
        as_json = c.get(f"/campaigns/{alices}/report", params={"format": "json"})
        as_md = c.get(f"/campaigns/{alices}/report", params={"format": "md"})
        as_html = c.get(f"/campaigns/{alices}/report", params={"format": "html"})
        assert c.get(f"/campaigns/{alices}/report", params={"format": "exe"}).status_code == 422
    assert as_json.status_code == 200 and as_json.json()["campaign"] == alices
    noop = [cell for cell in as_json.json()["cells"] if cell["policy"] == "noop"]
    assert sum(cell["n"] for cell in noop) == 40
    assert as_md.headers["content-type"].startswith("text/markdown") and alices in as_md.text
    assert as_html.headers["content-type"].startswith("text/html") and "<html" in as_html.text.lower()
    monkeypatch.setenv("GRASPCAMP_TOKEN", server.tokens["alice"])
    written = remote.pull_report(server.url, alices, tmp_path / "pulled")
    names = {p.name for p in written}
    assert {"report.md", "report.html", "report.json"} <= names
    assert any(n.endswith(".png") for n in names)
    for path in written:
        assert path.read_bytes() == (server.home / alices / path.name).read_bytes()
    monkeypatch.setenv("GRASPCAMP_TOKEN", server.tokens["bob"])
    with pytest.raises(GraspcampError, match="no campaign"):
        remote.pull_report(server.url, alices, tmp_path / "bobs")
    assert not (tmp_path / "bobs").exists()


def test_an_urgent_campaign_preempts_a_running_one_which_then_finishes_exactly_once(
    server: Server,
) -> None:
    r = server.submit("bob", null_spec("slow-bob", trials=5_000), priority=0)
    assert r.status_code == 201
    wait_for(lambda: server.get("bob", "/campaigns/slow-bob")["done"] > 0, 60, "slow-bob started", every_s=0.02)
    r = server.submit("alice", null_spec("urgent-alice"), priority=10)
    assert r.status_code == 201
    urgent = server.wait_state("alice", "urgent-alice", "done")
    slow = server.wait_state("bob", "slow-bob", "done")
    assert urgent["finished_at"] < slow["finished_at"]
    kinds = [e["kind"] for e in server.get("root", "/campaigns/slow-bob")["events"]]
    assert "preempted" in kinds and kinds.count("started") == 2
    assert slow["done"] == slow["total"] == 10_000
    rows = server.get("bob", "/campaigns/slow-bob/trials?limit=1000&state=done")
    assert rows["total"] == 10_000 and {t["attempts"] for t in rows["trials"]} == {1}


def test_the_remote_cli_submits_and_reports_errors_as_one_line(
    server: Server, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    from orchestrator.cli.main import main

    monkeypatch.setenv("GRASPCAMP_SERVER", server.url)
    monkeypatch.delenv("GRASPCAMP_TOKEN", raising=False)
    config = tmp_path / "config.toml"
    config.write_text(f'token = "{server.tokens["alice"]}"\n')
    monkeypatch.setenv("GRASPCAMP_CONFIG", str(config))  # the token from the config file
    good, bad = tmp_path / "cli.yaml", tmp_path / "broken.yaml"
    good.write_text(null_spec("alice-cli"))
    bad.write_text(null_spec("alice-broken").replace("noop-v1", "noop-v2"))

    def graspcamp(*args: str) -> tuple[int, str, str]:
        with pytest.raises(SystemExit) as exit_:
            main(list(args))
        out, err = capsys.readouterr()
        return int(exit_.value.code or 0), out, err

    code, out, _ = graspcamp("submit", str(good), "--priority", "3", "--format", "json")
    assert code == 0 and json.loads(out)["campaign"] == "alice-cli" and json.loads(out)["priority"] == 3
    server.wait_state("alice", "alice-cli", "done")
    code, out, _ = graspcamp("status", "alice-cli", "--format", "json")
    assert code == 0 and json.loads(out)["done"] == json.loads(out)["total"] == 40
    assert json.loads(out)["state"] == "done"
    code, _, err = graspcamp("submit", str(bad))
    assert code == 2 and err.count("\n") == 1
    assert "broken.yaml:" in err and "noop-v2" in err and "Traceback" not in err
    code, _, err = graspcamp("cancel", "alice-cli")
    assert code == 2 and "nothing to cancel" in err
    code, out, _ = graspcamp("report", "pull", "alice-cli", "-o", str(tmp_path / "pulled"))
    assert code == 0 and (tmp_path / "pulled" / "report.html").is_file() and "report.json" in out
    config.write_text('token = "gct_stale"\n')
    code, _, err = graspcamp("worker", "list")
    assert code == 2 and "refused the API token" in err


def test_the_report_of_a_campaign_not_yet_run_is_a_clear_answer(server: Server) -> None:
    server.gate.clear()
    try:
        assert server.submit("bob", null_spec("bob-waiting")).status_code == 201
        with server.client("bob") as c:
            r = c.get("/campaigns/bob-waiting/report", params={"format": "json"})
        # Nothing has run: a report with the contract's shape and no cells, not an error.
        assert r.status_code == 200, r.text
        report = r.json()
        assert report["campaign"] == "bob-waiting" and report["cells"] == []
    finally:
        server.gate.set()
    server.wait_state("bob", "bob-waiting", "done")
