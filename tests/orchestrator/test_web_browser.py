"""The web view in a real headless Chromium against a live server, driven by Selenium.

Debian's ``chromium`` and ``chromium-driver`` (``make test`` installs them as root);
skipped, with the install command, where they are missing. One server, one browser
and one run of the real quickstart (``campaigns/quickstart.yaml``, MuJoCo) serve
every test. Screenshots of every page go to ``$GRASPCAMP_SCREENSHOTS`` when set
(else the test's temporary directory), so a person can look at them.
"""

from __future__ import annotations

import os
import re
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from orchestrator.store.sqlite import Store
from tests.conftest import TEST_STATION
from tests.orchestrator.chromium import Chromium, missing
from tests.orchestrator.service_server import wait_for
from tests.orchestrator.web_harness import Lab, lab, logged_spec

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "campaigns" / "quickstart.yaml"
WHY_NOT = missing()
pytestmark = [pytest.mark.slow, pytest.mark.skipif(WHY_NOT is not None, reason=str(WHY_NOT))]


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory, ray_local: None) -> Iterator[Lab]:
    with lab(tmp_path_factory.mktemp("web-browser")) as running:
        yield running


@pytest.fixture(scope="module")
def chromium() -> Iterator[Chromium]:
    with Chromium() as c:
        yield c


@pytest.fixture
def browser(chromium: Chromium, server: Lab) -> Iterator[Chromium]:
    chromium.forget()
    yield chromium
    # The next test starts signed out (the tab's sessionStorage is the only place a token lives).
    chromium.evaluate("sessionStorage.clear() || true")
    # Nothing the pages did may have failed or left this server.
    assert chromium.errors == []
    assert [u for u in chromium.requests if not u.startswith((server.url, "blob:", "data:"))] == []


@pytest.fixture(scope="module")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = os.environ.get("GRASPCAMP_SCREENSHOTS")
    path = Path(out) if out else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="module")
def quickstart(server: Lab) -> str:
    """The quickstart, submitted by alice and held in the queue until a test lets it run."""
    server.gate.clear()
    server.submit("alice", QUICKSTART.read_text())
    return "quickstart"


@pytest.fixture(scope="module")
def quickstart_done(server: Lab, quickstart: str) -> str:
    server.gate.set()
    server.wait_state("alice", quickstart, "done", timeout_s=300)
    return quickstart


def sign_in(b: Chromium, server: Lab, token: str) -> None:
    b.goto(server.url + "/")
    b.wait("document.getElementById('token')", "the sign-in form")
    b.type("#token", token)
    b.click("#sign-in")


def test_a_wrong_token_sees_nothing(server: Lab, browser: Chromium, shots: Path, quickstart: str) -> None:
    sign_in(browser, server, "gct_not-a-token")
    browser.wait("!document.getElementById('login-error').hidden", "the refusal")
    assert browser.text("#login-error") == "The server refused this token."
    browser.screenshot(shots / "login-refused.png")
    browser.hash(f"#/campaigns/{quickstart}")
    browser.wait("document.getElementById('token')", "the sign-in form again")
    assert quickstart not in browser.body()
    assert browser.evaluate("sessionStorage.length") == 0  # the refused token is not kept
    assert [r for r in browser.refused if "/me" in r] and all("status of 401" in r for r in browser.refused)


def test_log_in_and_watch_the_quickstart_run_to_done(
    server: Lab, browser: Chromium, shots: Path, quickstart: str
) -> None:
    row = f'#campaigns tr[data-campaign="{quickstart}"]'
    sign_in(browser, server, server.tokens["alice"])
    browser.wait(f"document.querySelector('{row}')", "the campaign list")
    assert browser.evaluate("sessionStorage.getItem('graspcamp.token')") == server.tokens["alice"]
    assert browser.evaluate("document.cookie") == "" and browser.evaluate("localStorage.length") == 0
    queued = browser.text(row)
    assert "queued" in queued and "position 1 in the lab's queue: waiting for a free slot" in queued
    browser.screenshot(shots / "campaigns-queued.png")

    server.gate.set()  # the queue starts it
    # The list follows the run: a progress bar with trials/s and an ETA once trials land.
    cells = lambda: browser.evaluate(f"[...document.querySelector('{row}').cells].map(c => c.innerText)")  # noqa: E731
    wait_for(lambda: re.fullmatch(r"\d+(\.\d)?/s", cells()[6]) and cells()[7] != "–", 180,
             "trials/s and an ETA in the list", every_s=0.1)  # fmt: skip
    assert browser.evaluate(f"document.querySelector('{row} [role=progressbar]').getAttribute('aria-valuemax')") == "40"
    browser.screenshot(shots / "campaigns-running.png")

    browser.click(f'a[href="#/campaigns/{quickstart}"]')
    browser.wait("document.getElementById('counts')", "the campaign page")
    seen: set[str] = set()
    cell_sums: set[int] = set()

    def done() -> bool:
        seen.add(browser.text("#counts").split(" done")[0])
        cell_sums.add(int(browser.evaluate(
            "[...document.querySelectorAll('#cells tbody tr')].reduce((s, r) => s + +r.cells[4].innerText, 0)")))
        return browser.text("h1 .badge") == "done"  # fmt: skip

    shot: list[bool] = []

    def done_and_shot() -> bool:
        if not shot and browser.text("h1 .badge") == "running" and browser.evaluate(
            "document.querySelectorAll('#cells tbody tr').length > 0"
        ):
            browser.screenshot(shots / "campaign-running.png")
            shot.append(True)
        return done()

    wait_for(done_and_shot, 180, "the page to show the quickstart done", every_s=0.05)
    # It moved on its own (server-sent events), not only at the end: the counts and the
    # per-cell table grew while the trials landed.
    assert len(seen) >= 3, seen
    assert len(cell_sums - {0, 40}) >= 1, cell_sums
    assert browser.text("#counts").startswith("40 done · 0 errored")
    report = server.get("alice", f"/campaigns/{quickstart}/report")
    # 8 cells: policy x object, and SVR-WHT also by the produce it was trained on.
    assert len(report["cells"]) == 8 and sum(c["n"] for c in report["cells"]) == 40
    browser.wait("[...document.querySelectorAll('#cells tbody tr')].reduce((s, r) => s + +r.cells[4].innerText, 0) === 40",
                 "the final cells")  # fmt: skip
    browser.wait("[...document.querySelectorAll('#plots img')].length >= 3 &&"
                 " [...document.querySelectorAll('#plots img')].every(i => i.complete && i.naturalWidth > 100)",
                 "the plots, the transfer matrix's included")  # fmt: skip
    shown = browser.evaluate("[...document.querySelectorAll('#cells tbody tr')].map(r => [r.cells[6].innerText, r.cells[7].innerText])")
    pct = lambda x: f"{100 * x:.1f}%"  # noqa: E731
    assert shown == [[pct(c["rate"]), f"{pct(c['ci_low'])} – {pct(c['ci_high'])}"] for c in report["cells"]]
    comparison = report["comparisons"][0]
    assert "svr_wht vs impedance_gentle" in browser.text("#comparisons") and "McNemar" in browser.text("#comparisons")
    assert f"{comparison['p_value']:.4f}" in browser.text("#comparisons")
    training = browser.text("#training")
    assert training.count("demonstrations") == 2 and training.count("fit") == 4 and "errored" not in training
    browser.click('button[data-download="md"]')
    target = browser.downloads / f"{quickstart}.report.md"
    wait_for(target.is_file, 20, "the report download")
    with server.client("alice") as c:
        assert target.read_text() == c.get(f"/campaigns/{quickstart}/report", params={"format": "md"}).text
    browser.screenshot(shots / "campaign-done.png")


def test_filter_the_trials_open_one_and_download_its_mcap(
    server: Lab, browser: Chromium, shots: Path, quickstart_done: str
) -> None:
    name = quickstart_done
    sign_in(browser, server, server.tokens["alice"])
    browser.wait("document.getElementById('campaigns')", "the campaign list")
    browser.hash(f"#/campaigns/{name}/trials?policy=impedance_strong")
    browser.wait("document.querySelectorAll('#trials tbody tr').length === 10", "impedance_strong's 10 trials")
    browser.select("#filter-object", "beef_tomato")
    browser.wait("location.hash.includes('object=beef_tomato') && document.querySelectorAll('#trials tbody tr').length === 5"
                 " && [...document.querySelectorAll('#trials tbody tr')].every(r => r.cells[5].innerText === 'beef_tomato'"
                 " && r.cells[3].innerText === 'impedance_strong')", "the strong policy on the beef tomato")  # fmt: skip
    browser.screenshot(shots / "trials.png")
    key = browser.evaluate("document.querySelector('#trials tbody tr').dataset.key")
    browser.click("#trials tbody tr a")
    browser.wait("document.getElementById('outcome')", "the trial page")
    trial = server.get("alice", f"/campaigns/{name}/trials/{key}")
    outcome = browser.text("#outcome")
    assert key in browser.text("h1") and f"success\n{'yes' if trial['success'] else 'no'}" in outcome
    assert f"prehensile score\n{trial['prehensile_score']:.1f}" in outcome
    assert f"quality score\n{trial['quality_score']:.1f}" in outcome
    assert "Foxglove" in browser.text("#mcap-hint") and f"{key}.mcap" in browser.text("#mcap-hint")
    browser.click("#mcap")
    target = browser.downloads / f"{key}.mcap"
    wait_for(lambda: target.is_file() and not list(browser.downloads.glob("*.crdownload")), 20, "the MCAP download")
    with Store(server.home / "graspcamp.sqlite") as store:
        assert target.read_bytes() == Path(store.trial(key)["mcap_path"]).read_bytes()
    browser.screenshot(shots / "trial.png")


def test_cancel_a_campaign_and_other_users_see_none_of_it(
    server: Lab, browser: Chromium, shots: Path, quickstart_done: str
) -> None:
    with server.held():
        server.submit("alice", logged_spec("web-cancel"))
        with server.client("alice") as c:
            assert c.post("/campaigns", content=logged_spec("web-urgent"), params={"priority": 5}).status_code == 201
        server.submit("bob", logged_spec("web-bobs"))
        sign_in(browser, server, server.tokens["alice"])
        row = 'tr[data-campaign="web-cancel"]'
        browser.wait(f"document.querySelector('{row} button[data-action=cancel]')", "the cancel button")
        # The queue in start order: the higher priority first, each saying why it waits.
        order = browser.evaluate("[...document.querySelectorAll('#campaigns tbody tr')].map(r => r.dataset.campaign)")
        assert order[:2] == ["web-urgent", "web-cancel"], order
        # Positions are the lab's: bob's campaign, his turn within priority 0, is second.
        assert "position 3 in the lab's queue" in browser.text(row) and browser.text(f"{row} td") == "#3"
        assert not browser.evaluate(f"document.querySelector('tr[data-campaign=\"{quickstart_done}\"] button')")
        browser.click(f'{row} button[data-action="cancel"]')
        assert browser.text(f'{row} button[data-action="cancel"]') == "Really cancel?"
        browser.click(f'{row} button[data-action="cancel"]')
        browser.wait(f"document.querySelector('{row}').dataset.state === 'cancelled'", "the campaign cancelled")
        assert server.get("alice", "/campaigns/web-cancel")["state"] == "cancelled"
        browser.wait(f"document.querySelector('{row} button[data-action=resume]')", "the resume button")
        assert "web-bobs" not in browser.body()  # bob's campaign is not alice's to see
        browser.screenshot(shots / "campaigns.png")
        browser.click("#sign-out")
        browser.wait("document.getElementById('token')", "signed out")
        assert browser.evaluate("sessionStorage.length") == 0
        sign_in(browser, server, server.tokens["bob"])
        browser.wait("document.querySelector('#campaigns tr[data-campaign=\"web-bobs\"]')", "bob's list")
        assert not {"web-cancel", "web-urgent", quickstart_done} & set(browser.body().split())
        browser.hash(f"#/campaigns/{quickstart_done}")
        browser.wait("document.getElementById('view-error')", "the refusal of alice's campaign")
        assert browser.text("#view-error") == f"no campaign {quickstart_done!r}"
        assert [r for r in browser.refused if quickstart_done in r] and all("status of 404" in r for r in browser.refused)
        for who, name in (("bob", "web-bobs"), ("alice", "web-urgent")):
            with server.client(who) as c:
                assert c.post(f"/campaigns/{name}/cancel").status_code == 200


TRAINED_BY_RL = """\
name: web-rl
seed: 5
backend: "null"
objects: [navel_orange]
policies:
  toy:
    type: test-rl-v1
    train:
      objects: [navel_orange]
      params: {total_timesteps: 1000, checkpoint_every: 100, slice_s: 0.5}
  calm: {type: noop-v1}
blocks:
  - name: main
    policies: [toy, calm]
    trials: 2
"""


def test_a_training_job_s_learning_curve_grows_on_the_page(
    server: Lab, browser: Chromium, shots: Path, quickstart_done: str
) -> None:
    """The RL job (test-rl-v1, a session that logs a point per slice) records its curve
    through the real job machinery; the page draws it as it grows."""
    server.submit("alice", TRAINED_BY_RL)
    sign_in(browser, server, server.tokens["alice"])
    browser.wait("document.getElementById('campaigns')", "the campaign list")
    browser.hash("#/campaigns/web-rl")
    points = "(document.querySelector('#curves svg polyline')?.getAttribute('points') || '').split(' ').filter(Boolean).length"
    seen: set[int] = set()

    def finished() -> bool:
        seen.add(int(browser.evaluate(points)))
        return browser.text("h1 .badge") == "done"

    wait_for(finished, 120, "the RL campaign done", every_s=0.1)
    browser.wait(f"{points} === 10", "the whole curve: a point per 100 of 1000 steps")
    assert len(seen - {0, 10}) >= 1, seen  # drawn while it grew, not only at the end
    charts = browser.evaluate("[...document.querySelectorAll('#curves svg.chart')].map(s => s.getAttribute('aria-label'))")
    assert charts == ["mean_return against training steps", "success_rate against training steps"]
    row = browser.text("#training tbody tr")
    assert row.startswith("rl\ttoy\ttest-rl-v1") and "1,000 / 1,000" in row and "done" in row
    browser.screenshot(shots / "campaign-training.png")


class AttendingIO:
    """An operator who is there but answers nothing: each prompt stays open until the
    request is withdrawn or ``leave`` is set (then the console detaches)."""

    def __init__(self) -> None:
        from workers.stations.console import ScriptedIO

        self.leave = threading.Event()
        self._shown = ScriptedIO([])

    def show(self, text: str) -> None:
        self._shown.show(text)

    def ask(self, prompt: str, cancelled: Callable[[], bool] = lambda: False) -> str | None:
        from workers.stations.console import INTERRUPTED

        while not self.leave.wait(0.2):
            if cancelled():
                return INTERRUPTED
        return None

    def estop_pressed(self, timeout_s: float) -> bool:
        time.sleep(min(timeout_s, 0.05))
        return False


def test_stations_show_who_waits_for_them_and_the_trial_the_operator_is_asked_about(
    server: Lab, browser: Chromium, shots: Path, quickstart_done: str
) -> None:
    from tests.orchestrator.test_stations_campaign import Emulated
    from tests.workers.stations.harness import ConsoleThread

    row = f'#stations tr[data-station="{TEST_STATION}"]'
    spec = logged_spec("web-arm", trials=1).replace("backend: test-logged", f"backend: station:{TEST_STATION}")
    station = Emulated()
    console = None
    try:
        server.submit("alice", spec)
        sign_in(browser, server, server.tokens["alice"])
        browser.wait("document.getElementById('campaigns')", "the campaign list")
        browser.hash("#/stations")
        # No operator yet: the station is not ready, and the campaign says it waits for it.
        browser.wait(f"document.querySelector('{row}')?.innerText.includes('web-arm: no operator attached')",
                     "the campaign waiting for an operator", timeout_s=60)  # fmt: skip
        cells = browser.evaluate(f"[...document.querySelector('{row}').cells].map(c => c.innerText)")
        assert cells[1].startswith("tcp-v1\nport=") and cells[3].startswith("not ready\nno operator attached")
        assert cells[4] == "none attached" and cells[8] == "4"
        browser.screenshot(shots / "stations-waiting.png")
        browser.hash("#/campaigns")  # the list says why it does not move, too
        browser.wait("document.querySelector('tr[data-campaign=\"web-arm\"] .why')?.innerText"
                     f".startsWith('station {TEST_STATION}: no operator attached')", "the campaign's reason in the list")  # fmt: skip
        browser.hash("#/stations")

        io = AttendingIO()
        console = ConsoleThread(TEST_STATION, [], io=io)  # type: ignore[arg-type]
        browser.wait(f"document.querySelector('{row}')?.innerText.includes('place the object')",
                     "the operator asked to reset for the first trial", timeout_s=60)  # fmt: skip
        cells = browser.evaluate(f"[...document.querySelector('{row}').cells].map(c => c.innerText)")
        with Store(server.home / "graspcamp.sqlite") as store:
            (running,) = [t for t in store.trial_rows("web-arm") if t["state"] == "running"]
        assert cells[3] == "ready" and cells[4] == "ana" and cells[7] == "–"
        assert running["key"][:12] in cells[5] and "web-arm" in cells[5] and cells[6].startswith(running["key"][:12])
        browser.screenshot(shots / "stations.png")
        # Bob sees the station busy, not which trial of alice's it is busy with.
        (bobs,) = [r for r in server.get("bob", "/stations")["stations"] if r["station"] == TEST_STATION]
        assert bobs["asking"] == {"kind": "reset", "hidden": True} and bobs["running"] == bobs["waiting"] == []
        browser.click(f"{row} .asking a")
        browser.wait("document.getElementById('trial-facts')", "the waiting trial's page")
        assert running["key"] in browser.text("h1")
    finally:
        with server.client("alice") as c:
            c.post("/campaigns/web-arm/cancel")
        if console is not None:
            io.leave.set()
            console.stop()
        station.close()
    server.wait_state("alice", "web-arm", "cancelled")
