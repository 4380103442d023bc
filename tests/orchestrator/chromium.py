"""Debian's headless ``chromium`` driven by Selenium through Debian's ``chromium-driver``.

Both come from apt (``apt-get install -y chromium chromium-driver``; ``make test``
installs them when it runs as root). Nothing is downloaded: the driver and the
browser are named explicitly, so Selenium Manager never looks for builds online.

``Chromium`` keeps what the page logged and asked for, so a test can assert that
the pages threw nothing, broke no Content-Security-Policy rule and reached for
nothing outside the server.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

INSTALL = "apt-get install -y chromium chromium-driver"
FLAGS = (
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-extensions", "--mute-audio", "--hide-scrollbars",
)  # fmt: skip


def missing() -> str | None:
    """Why the browser tests cannot run here (with the install command), or None."""
    if not (chromium_binary() and shutil.which("chromedriver")):
        return f"no chromium and chromium-driver on PATH: `{INSTALL}` runs the browser tests"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed: `pip install -r requirements.lock` runs the browser tests"
    return None


def chromium_binary() -> str | None:
    return os.environ.get("GRASPCAMP_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")


class Chromium:
    """One headless Chromium window of ``width`` x ``height``; ``close()`` (or ``with``) quits it."""

    def __init__(self, *, width: int = 1400, height: int = 900) -> None:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        self.downloads = Path(tempfile.mkdtemp(prefix="graspcamp-downloads-"))
        self.width, self.height = width, height
        options = webdriver.ChromeOptions()
        options.binary_location = str(chromium_binary())
        for flag in (*FLAGS, f"--window-size={width},{height}"):
            options.add_argument(flag)
        options.add_experimental_option(
            "prefs", {"download.default_directory": str(self.downloads), "download.prompt_for_download": False}
        )
        # "browser": console errors, uncaught exceptions, CSP refusals; "performance":
        # the DevTools network events, from which every URL the page requested is read.
        options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
        self.driver = webdriver.Chrome(service=Service(str(shutil.which("chromedriver"))), options=options)
        self._requests: list[str] = []
        self._errors: list[str] = []
        self._refused: list[str] = []

    # ------------------------------------------------------------------ what the page did
    @property
    def requests(self) -> list[str]:
        """Every URL the page requested."""
        self._drain_logs()
        return self._requests

    @property
    def errors(self) -> list[str]:
        """Uncaught exceptions, console errors, CSP refusals, failed loads other than 4xx."""
        self._drain_logs()
        return self._errors

    @property
    def refused(self) -> list[str]:
        """Requests the server answered 4xx."""
        self._drain_logs()
        return self._refused

    def _drain_logs(self) -> None:
        # Chromium hands each log entry out once: keep them.
        for entry in self.driver.get_log("performance"):
            event = json.loads(entry["message"])["message"]
            if event["method"] == "Network.requestWillBeSent":
                self._requests.append(event["params"]["request"]["url"])
        for entry in self.driver.get_log("browser"):
            if entry["level"] != "SEVERE":
                continue
            text = entry["message"]
            # The server refusing a request (401, 404) is a page showing what a token may not
            # see; anything else logged as an error, CSP violations first, is a failure.
            if entry["source"] == "network" and "status of 4" in text:
                self._refused.append(text)
            else:
                self._errors.append(f"{entry['source']}: {text}")

    def forget(self) -> None:
        """Start the lists afresh (a new test on the same browser)."""
        self._drain_logs()
        self._requests, self._errors, self._refused = [], [], []

    # ------------------------------------------------------------------ reading and acting
    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page."""
        return self.driver.execute_script(f"return ({expression});")

    def wait(self, expression: str, what: str, timeout_s: float = 30.0) -> Any:
        """Poll ``expression`` until it is truthy; AssertionError naming ``what`` (and the page) after the bound."""
        deadline = time.monotonic() + timeout_s
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                text = self.evaluate("document.body ? document.body.innerText.slice(0, 2000) : ''")
                raise AssertionError(f"timed out after {timeout_s:.0f} s waiting for {what}; the page shows:\n{text}")
            time.sleep(0.1)

    def goto(self, url: str) -> None:
        self.driver.get(url)

    def hash(self, route: str) -> None:
        """Follow an in-page link (the router reads ``location.hash``)."""
        self.driver.execute_script("location.hash = arguments[0];", route)

    def click(self, selector: str, timeout_s: float = 30.0) -> None:
        from selenium.webdriver.common.by import By

        self.wait(f"document.querySelector({json.dumps(selector)})", selector, timeout_s)
        self.driver.find_element(By.CSS_SELECTOR, selector).click()

    def type(self, selector: str, text: str) -> None:
        from selenium.webdriver.common.by import By

        field = self.driver.find_element(By.CSS_SELECTOR, selector)
        field.clear()
        field.send_keys(text)

    def select(self, selector: str, value: str) -> None:
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.select import Select

        Select(self.driver.find_element(By.CSS_SELECTOR, selector)).select_by_value(value)

    def text(self, selector: str) -> str:
        return str(self.evaluate(f"(document.querySelector({json.dumps(selector)}) || {{}}).innerText || ''"))

    def body(self) -> str:
        return str(self.evaluate("document.body.innerText"))

    def screenshot(self, path: Path) -> Path:
        """A PNG of the whole page, beyond the window (Selenium's own shot stops at its edge)."""
        shot = self.driver.execute_cdp_cmd(
            "Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True}
        )
        path.write_bytes(base64.b64decode(shot["data"]))
        return path

    def close(self) -> None:
        try:
            self.driver.quit()
        finally:
            shutil.rmtree(self.downloads, ignore_errors=True)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
