"""The web view's server side on a real uvicorn server: its pages, its JSON routes, who sees what.

The browser drives the same server in ``test_web_browser.py``; here plain HTTP checks
what the pages are made of and what each token is answered.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from orchestrator.service.web import training as training_view
from orchestrator.service.web.pages import static_files
from tests.conftest import TEST_STATION
from tests.orchestrator.service_server import wait_for
from tests.orchestrator.web_harness import Lab, lab, logged_spec, station_at_work

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory, ray_local: None) -> Iterator[Lab]:
    with lab(tmp_path_factory.mktemp("web")) as running:
        yield running


@pytest.fixture(scope="module")
def finished(server: Lab) -> str:
    """A finished campaign of alice's: 16 trials with MCAP logs and a comparison."""
    server.submit("alice", logged_spec("web-done"))
    server.wait_state("alice", "web-done", "done")
    return "web-done"


def test_the_pages_are_served_without_a_token_and_carry_no_data(server: Lab) -> None:
    with server.client(None) as c:
        index = c.get("/")
        assert index.status_code == 200 and index.headers["content-type"].startswith("text/html")
        csp = index.headers["content-security-policy"]
        assert "default-src 'none'" in csp and "script-src 'self'" in csp and "connect-src 'self'" in csp
        for name in static_files():
            r = c.get(f"/web/{name}")
            assert r.status_code == 200, name
            assert r.headers["x-content-type-options"] == "nosniff"
        assert c.get("/web/app.js").headers["content-type"].startswith("text/javascript")
        for bad in ("/web/nothing.js", "/web/..%2Fpages.py", "/web/__init__.py"):
            assert c.get(bad).status_code == 404, bad
    scripts = re.findall(r'src="([^"]+)"', index.text) + re.findall(r'href="([^"]+)"', index.text)
    assert scripts and all(s.startswith(("/web/", "#")) for s in scripts)


def test_no_page_names_anything_outside_the_server() -> None:
    """Every URL in the static files is relative, or the SVG namespace (an identifier)."""
    for name, path in static_files().items():
        text = path.read_text()
        urls = set(re.findall(r"(?:https?:)?//[A-Za-z0-9.-]+\.[a-z]{2,}[^\s\"'`)]*", text))
        assert urls <= {"http://www.w3.org/2000/svg"}, (name, urls)
        assert "@import" not in text and ".innerHTML" not in text, name


WEB_ROUTES = ["/me", "/queue", "/stations", "/campaigns/{c}/cells", "/campaigns/{c}/facets",
              "/campaigns/{c}/training"]  # fmt: skip


@pytest.mark.parametrize("route", WEB_ROUTES)
@pytest.mark.parametrize("who", [None, "wrong"])
def test_every_web_route_refuses_missing_and_wrong_tokens(
    server: Lab, finished: str, route: str, who: str | None
) -> None:
    with server.client(who) as c:
        r = c.get(route.format(c=finished))
    assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"


@pytest.mark.parametrize(("who", "sees"), [("alice", True), ("bob", False), ("root", True)])
def test_a_campaign_s_web_routes_answer_its_owner_and_admins_only(
    server: Lab, finished: str, who: str, sees: bool
) -> None:
    with server.client(who) as c:
        for route in ("cells", "facets", "training"):
            r = c.get(f"/campaigns/{finished}/{route}")
            assert r.status_code == (200 if sees else 404), (route, r.text)
            if not sees:
                assert r.json() == {"detail": f"no campaign {finished!r}"}


def test_me_names_the_token(server: Lab) -> None:
    assert server.get("alice", "/me") == {"name": "alice", "admin": False}
    assert server.get("root", "/me") == {"name": "root", "admin": True}


def test_cells_are_the_report_s_figures_with_its_counts(server: Lab, finished: str) -> None:
    cells = server.get("alice", f"/campaigns/{finished}/cells")
    report = server.get("alice", f"/campaigns/{finished}/report")
    assert cells["cells"] == report["cells"] and cells["comparisons"][0]["p_value"] == report["comparisons"][0]["p_value"]
    assert (cells["done"], cells["errored"], cells["unfinished"]) == (16, 0, 0)
    assert sum(c["n"] for c in cells["cells"]) == 16
    assert all(0 <= c["ci_low"] <= c["rate"] <= c["ci_high"] <= 1 for c in cells["cells"])
    assert cells["alpha"] == 0.05 and isinstance(cells["comparisons"][0]["notes"], list)


def test_facets_and_the_success_filter_cover_every_trial(server: Lab, finished: str) -> None:
    facets = server.get("alice", f"/campaigns/{finished}/facets")
    assert facets["policy"] == ["calm", "other"] and facets["object"] == ["navel_orange", "plum_tomato"]
    assert facets["state"] == ["done"] and facets["block"] == ["main"]
    path = f"/campaigns/{finished}/trials"
    yes = server.get("alice", path, success="true", limit=1000)
    no = server.get("alice", path, success="false", limit=1000)
    assert yes["total"] + no["total"] == 16 and yes["total"] and no["total"]
    assert {t["success"] for t in yes["trials"]} == {True} and {t["success"] for t in no["trials"]} == {False}
    calm_yes = server.get("alice", path, success="true", policy="calm", limit=1000)
    assert {t["policy"] for t in calm_yes["trials"]} == {"calm"} and 0 < calm_yes["total"] < yes["total"]


def test_queue_names_only_the_queued_campaigns_the_token_may_see(server: Lab) -> None:
    with server.held():
        server.submit("alice", logged_spec("web-q-alice"))
        server.submit("bob", logged_spec("web-q-bob"))
        assert server.get("alice", "/queue")["order"] == ["web-q-alice"]
        assert server.get("bob", "/queue")["order"] == ["web-q-bob"]
        root = server.get("root", "/queue")
        assert sorted(root["order"]) == ["web-q-alice", "web-q-bob"] and root["slots"] == 0
        for who, name in (("alice", "web-q-alice"), ("bob", "web-q-bob")):
            with server.client(who) as c:
                assert c.post(f"/campaigns/{name}/cancel").status_code == 200


TRAINED = """\
name: {name}
seed: 5
backend: sim
objects: [navel_orange]
policies:
  gentle: {{type: impedance-gentle-v1, train: {{demonstrations: 2, objects: [navel_orange]}}}}
blocks:
  - {{name: main, policies: [gentle], trials: 1}}
"""


def test_training_lists_the_jobs_with_their_curves(server: Lab, monkeypatch: pytest.MonkeyPatch) -> None:
    assert server.get("alice", "/campaigns/web-done/training") == {"campaign": "web-done", "jobs": []}
    with server.held():
        server.submit("alice", TRAINED.format(name="web-trained"))
        jobs = server.get("alice", "/campaigns/web-trained/training")["jobs"]
        assert [j["kind"] for j in jobs] == ["demonstrations", "fit"]
        fit = jobs[1]
        assert fit["policies"] == ["gentle"] and fit["policy_type"] == "impedance-gentle-v1"
        assert fit["state"] == "pending" and fit["curve"] == [] and fit["mean_return"] is None
        # What issue 14's curves will look like through the connection point: thinned, last kept.
        curve = [{"step": 100 * i, "wall_s": float(i), "mean_return": float(i)} for i in range(1001)]
        monkeypatch.setattr(training_view, "learning_curve", lambda store, key: curve)
        monkeypatch.setattr(training_view, "job_live", lambda store, key, campaign=None: {"timesteps": 100_000})
        thinned = server.get("alice", "/campaigns/web-trained/training", points=11)["jobs"][1]
        assert thinned["curve_points"] == 1001 and thinned["timesteps"] == 100_000
        assert [p["step"] for p in thinned["curve"]] == [10_000 * i for i in range(11)]
        with server.client("alice") as c:
            assert c.get("/campaigns/web-trained/training", params={"points": 1}).status_code == 422
            assert c.post("/campaigns/web-trained/cancel").status_code == 200


def test_stations_show_driver_readiness_operator_and_the_trials_waiting(server: Lab) -> None:
    with station_at_work(server, "web-arm") as first:

        def row(who: str) -> dict[str, Any] | None:
            rows = [s for s in server.get(who, "/stations")["stations"] if s["station"] == TEST_STATION]
            return rows[0] if rows and rows[0].get("ready") else None

        alices = wait_for(lambda: row("alice"), 30, "the station to be ready")
        assert alices["driver"] == "tcp-v1" and alices["operator"] == "ana"
        assert alices["node"] == "127.0.0.1" or alices["node"].count(".") == 3  # an address, not an id
        assert alices["running"] == [
            {"campaign": "web-arm", "key": first, "object": "navel_orange", "started_at": None}
        ]
        assert alices["pending"] == 7
        # Held in the queue, the campaign has published no wait, and nothing asks the operator.
        assert alices["waiting"] == [] and alices["asking"] is None
        bobs = wait_for(lambda: row("bob"), 30, "the station as bob sees it")
        assert bobs["running"] == [] and bobs["pending"] == 0  # the station, not alice's trials


def test_the_training_view_reads_the_curves_rl_jobs_record(tmp_path: Path) -> None:
    from orchestrator.store.job_curves import add_point
    from orchestrator.store.sqlite import Store

    with Store(tmp_path / "s.sqlite") as store:
        for i, at in enumerate((100.0, 101.5, 104.0)):
            add_point(store, "job1", 1000 * (i + 1), {"mean_return": float(i)}, at=at)
        rows = training_view.learning_curve(store, "job1")
        assert rows == [
            {"step": 1000, "wall_s": 0.0, "mean_return": 0.0},
            {"step": 2000, "wall_s": 1.5, "mean_return": 1.0},
            {"step": 3000, "wall_s": 4.0, "mean_return": 2.0},
        ]
        assert training_view.learning_curve(store, "nojob") == []
