"""The web view in a real headless Chromium (Debian's ``chromium``) against a live server.

Skipped, with the reason, where no Chromium is installed (``apt-get install chromium``).
Screenshots of every page go to ``$GRASPCAMP_SCREENSHOTS`` when set (else the test's
temporary directory), so a person can look at them.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from orchestrator.store.sqlite import Store
from tests.conftest import TEST_STATION
from tests.orchestrator.browser import Browser, chromium_path
from tests.orchestrator.service_server import wait_for
from tests.orchestrator.web_harness import Lab, lab, logged_spec, station_at_work

CHROMIUM = chromium_path()
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None,
        reason="no chromium on PATH: `apt-get install chromium` (or set $GRASPCAMP_CHROMIUM) to run the browser tests",
    ),
]


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory, ray_local: None) -> Iterator[Lab]:
    with lab(tmp_path_factory.mktemp("web-browser")) as running:
        yield running


@pytest.fixture
def browser() -> Iterator[Browser]:
    assert CHROMIUM is not None
    with Browser(CHROMIUM) as b:
        yield b
        # Nothing the pages did may have failed or left this server.
        assert b.errors == []
        assert [u for u in b.requests if not u.startswith(("http://127.0.0.1:", "blob:", "data:"))] == []


@pytest.fixture(scope="module")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = os.environ.get("GRASPCAMP_SCREENSHOTS")
    path = Path(out) if out else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path


def sign_in(b: Browser, server: Lab, token: str) -> None:
    b.goto(server.url + "/")
    b.wait("!!document.getElementById('token')", "the sign-in form")
    b.evaluate(f"document.getElementById('token').value = {json.dumps(token)};"
               " document.getElementById('login').requestSubmit(); true")  # fmt: skip


def visible_text(b: Browser) -> str:
    return str(b.evaluate("document.body.innerText"))


def test_a_wrong_token_sees_nothing(server: Lab, browser: Browser, shots: Path) -> None:
    server.submit("alice", logged_spec("web-secret"))
    sign_in(browser, server, "gct_not-a-token")
    browser.wait("!document.getElementById('login-error').hidden", "the refusal")
    assert browser.text("#login-error") == "The server refused this token."
    browser.screenshot(shots / "login-refused.png")
    browser.evaluate("location.hash = '#/campaigns/web-secret'; true")
    browser.wait("!!document.getElementById('token')", "the sign-in form again")
    assert "web-secret" not in visible_text(browser)
    assert browser.evaluate("sessionStorage.length") == 0  # the refused token is not kept


def test_log_in_and_watch_a_running_campaign_update_to_done(server: Lab, browser: Browser, shots: Path) -> None:
    with server.held():
        server.submit("alice", logged_spec("web-live", trials=6, sleep_s=0.2))
        sign_in(browser, server, server.tokens["alice"])
        browser.wait("document.querySelector('#campaigns tr[data-campaign=\"web-live\"]')", "the campaign list")
        assert browser.evaluate("sessionStorage.getItem('graspcamp.token')") == server.tokens["alice"]
        assert browser.evaluate("document.cookie") == ""
        assert "queue" in browser.text('#campaigns tr[data-campaign="web-live"]')
        browser.screenshot(shots / "campaigns-queued.png")
        browser.click('a[href="#/campaigns/web-live"]')
        browser.wait("document.querySelector('h1 .badge')?.innerText === 'queued'", "the campaign page")
    seen: set[str] = set()

    def done_count() -> bool:
        text = browser.text("#counts")
        seen.add(text.split(" done")[0])
        return browser.text("h1 .badge") == "done"

    wait_for(done_count, 60, "the page to show the campaign done", every_s=0.05)
    assert len(seen) >= 3, seen  # it moved on its own (server-sent events), not only at the end
    assert browser.text("#counts").startswith("24 done · 0 errored")
    # The per-cell table, its Wilson intervals and the report's plots arrive with the end.
    browser.wait("document.querySelectorAll('#cells tbody tr').length === 4", "one row per cell")
    browser.wait("[...document.querySelectorAll('#plots img')].length >= 2 &&"
                 " [...document.querySelectorAll('#plots img')].every(i => i.complete && i.naturalWidth > 100)",
                 "the plots")  # fmt: skip
    report = server.get("alice", "/campaigns/web-live/report")
    shown = browser.evaluate("[...document.querySelectorAll('#cells tbody tr')].map(r => r.cells[6].innerText)")
    assert shown == [f"{100 * c['rate']:.1f}%" for c in report["cells"]]
    assert "McNemar" in browser.text("#comparisons") and "trains nothing" in browser.text("#training-empty")
    browser.screenshot(shots / "campaign-done.png")


def test_open_a_trial_and_download_its_mcap(server: Lab, browser: Browser, shots: Path) -> None:
    server.wait_state("alice", "web-live", "done")
    sign_in(browser, server, server.tokens["alice"])
    browser.wait("!!document.getElementById('campaigns')", "the campaign list")
    browser.evaluate("location.hash = '#/campaigns/web-live/trials?policy=other'; true")
    browser.wait("document.querySelectorAll('#trials tbody tr').length === 12", "the other policy's 12 trials")
    browser.evaluate("document.getElementById('filter-success').value = 'true';"
                     " document.getElementById('filter-success').dispatchEvent(new Event('change')); true")  # fmt: skip
    browser.wait("location.hash.includes('success=true') && document.querySelectorAll('#trials tbody tr').length"
                 " && [...document.querySelectorAll('#trials tbody tr')].every(r => r.cells[9].innerText === 'yes')",
                 "the successful trials only")  # fmt: skip
    browser.screenshot(shots / "trials.png")
    key = browser.evaluate("document.querySelector('#trials tbody tr').dataset.key")
    browser.click("#trials tbody tr a")
    browser.wait("!!document.getElementById('outcome')", "the trial page")
    assert "success\nyes" in browser.text("#outcome") and key in browser.text("h1")
    browser.click("#mcap")
    target = browser.downloads / f"{key}.mcap"
    wait_for(target.is_file, 20, "the MCAP download")
    with Store(server.home / "graspcamp.sqlite") as store:
        assert target.read_bytes() == Path(store.trial(key)["mcap_path"]).read_bytes()
    browser.screenshot(shots / "trial.png")


def test_cancel_a_campaign_and_other_users_see_none_of_it(server: Lab, browser: Browser, shots: Path) -> None:
    with server.held():
        server.submit("alice", logged_spec("web-cancel"))
        server.submit("bob", logged_spec("web-bobs"))
        sign_in(browser, server, server.tokens["alice"])
        row = 'tr[data-campaign="web-cancel"]'
        browser.wait(f"!!document.querySelector('{row} button[data-action=cancel]')", "the cancel button")
        browser.click(f'{row} button[data-action="cancel"]')
        assert browser.text(f'{row} button[data-action="cancel"]') == "Really cancel?"
        browser.click(f'{row} button[data-action="cancel"]')
        browser.wait(f"document.querySelector('{row}').dataset.state === 'cancelled'", "the campaign cancelled")
        assert server.get("alice", "/campaigns/web-cancel")["state"] == "cancelled"
        browser.wait(f"!!document.querySelector('{row} button[data-action=resume]')", "the resume button")
        assert "web-bobs" not in visible_text(browser)  # bob's campaign is not alice's to see
        browser.screenshot(shots / "campaigns.png")
        browser.click("#sign-out")
        browser.wait("!!document.getElementById('token')", "signed out")
        assert browser.evaluate("sessionStorage.length") == 0
        sign_in(browser, server, server.tokens["bob"])
        browser.wait("!!document.querySelector('#campaigns tr[data-campaign=\"web-bobs\"]')", "bob's list")
        assert not {"web-cancel", "web-live", "web-secret"} & set(visible_text(browser).split())
        browser.evaluate("location.hash = '#/campaigns/web-live'; true")
        browser.wait("!!document.getElementById('view-error')", "the refusal of alice's campaign")
        assert browser.text("#view-error") == "no campaign 'web-live'"
        assert [r for r in browser.refused if "web-live" in r] and all("status of 404" in r for r in browser.refused)
        with server.client("bob") as c:
            assert c.post("/campaigns/web-bobs/cancel").status_code == 200


def test_stations_page_shows_the_station_its_operator_and_the_trial_waiting(
    server: Lab, browser: Browser, shots: Path
) -> None:
    with station_at_work(server, "web-arm") as first:
        sign_in(browser, server, server.tokens["alice"])
        browser.wait("!!document.getElementById('campaigns')", "the campaign list")
        browser.evaluate("location.hash = '#/stations'; true")
        row = f'#stations tr[data-station="{TEST_STATION}"]'
        browser.wait(f"document.querySelector('{row}')?.innerText.includes('ready')"
                     f" && !document.querySelector('{row}').innerText.includes('not ready')", "the station ready")  # fmt: skip
        cells = browser.evaluate(f"[...document.querySelector('{row}').cells].map(c => c.innerText)")
        assert cells[1].startswith("tcp-v1 (port=") and cells[5] == "ana"
        assert cells[6].startswith(first[:12]) and "web-arm" in cells[6] and cells[7] == "7"
        browser.screenshot(shots / "stations.png")
        browser.click(f"{row} a")
        browser.wait("!!document.getElementById('trial-facts')", "the waiting trial's page")
        assert first in browser.text("h1")
