"""Hostile input against a real uvicorn server on 127.0.0.1: refused with a clear 4xx, nothing written."""

from __future__ import annotations

import socket
import sqlite3
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from orchestrator.service.auth import create_token
from orchestrator.service.server import MAX_BODY_BYTES, create_app
from orchestrator.store.sqlite import Store
from tests.orchestrator.service_server import live_server, null_spec, wait_for

pytestmark = pytest.mark.slow

BOMB = """name: bomb
seed: 1
a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x", "x"]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]
e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]
f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]
g: [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]
"""


class Hostile:
    def __init__(self, url: str, home: Path, token: str) -> None:
        self.url = url
        self.home = home
        self.http = httpx.Client(base_url=url, headers={"Authorization": f"Bearer {token}"}, timeout=30)
        self.token = token

    def footprint(self) -> tuple[list[str], list[str]]:
        """Every campaign in the store and every path under the state dir but the database's own."""
        with sqlite3.connect(self.home / "graspcamp.sqlite") as conn:
            names = sorted(r[0] for r in conn.execute("SELECT name FROM campaigns"))
        files = sorted(
            str(p.relative_to(self.home)) for p in self.home.rglob("*")
            if not p.name.startswith("graspcamp.sqlite")
        )  # fmt: skip
        return names, files


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory, ray_local: None) -> Iterator[Hostile]:
    home = tmp_path_factory.mktemp("hostile")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GRASPCAMP_HOME", str(home))
        with Store(home / "graspcamp.sqlite") as store:
            token = create_token(store, "mallory")
        app = create_app(home / "graspcamp.sqlite", max_running=1, queue_poll_s=0.2)
        with live_server(app) as url:
            h = Hostile(url, home, token)
            r = h.http.post("/campaigns", content=null_spec("legit"))
            assert r.status_code == 201, r.text
            wait_for(lambda: h.http.get("/campaigns/legit").json()["state"] == "done", 60, "legit done")
            yield h
            h.http.close()


@pytest.fixture
def unchanged(hostile: Hostile) -> Iterator[None]:
    """The test must leave the store and the state directory exactly as they were."""
    before = hostile.footprint()
    yield
    assert hostile.footprint() == before


def test_an_oversized_body_is_refused_before_it_is_read(hostile: Hostile, unchanged: None) -> None:
    body = null_spec("huge") + "#" * MAX_BODY_BYTES
    r = hostile.http.post("/campaigns", content=body)
    assert r.status_code == 413


def test_an_oversized_chunked_body_is_cut_off(hostile: Hostile, unchanged: None) -> None:
    def chunks() -> Iterator[bytes]:
        yield null_spec("chunked").encode()
        for _ in range(MAX_BODY_BYTES // 65536 + 2):
            yield b"#" * 65536

    r = hostile.http.post("/campaigns", content=chunks())
    assert r.status_code == 413


def test_an_alias_bomb_is_refused_with_its_location(hostile: Hostile, unchanged: None) -> None:
    r = hostile.http.post("/campaigns", content=BOMB, params={"source": "bomb.yaml"})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert detail.startswith("bomb.yaml:") and "alias" in detail


def test_a_recursive_alias_and_deep_nesting_are_refused(hostile: Hostile, unchanged: None) -> None:
    assert hostile.http.post("/campaigns", content="a: &a [*a]\n").status_code == 422
    deep = "x: " + "[" * 5000 + "]" * 5000 + "\n"
    r = hostile.http.post("/campaigns", content=deep)
    assert r.status_code == 422, r.text


@pytest.mark.parametrize("name", ["../escape", "a/b", ".hidden", "x" * 65, "semi;colon", "new\\nline"])
def test_unsafe_campaign_names_are_refused(hostile: Hostile, unchanged: None, name: str) -> None:
    r = hostile.http.post("/campaigns", content=null_spec("ok").replace("name: ok", f"name: {name!r}"))
    assert r.status_code == 422, r.text
    assert "name" in r.json()["detail"]


@pytest.mark.parametrize("name", ["../escape", "a/b", "..", ".x"])
def test_unsafe_as_names_are_refused(hostile: Hostile, unchanged: None, name: str) -> None:
    r = hostile.http.post("/campaigns", content=null_spec("fine"), params={"as": name})
    assert r.status_code in (400, 422), r.text
    assert "not a valid campaign name" in r.json()["detail"]


def test_bad_specs_get_the_located_message_of_the_cli(hostile: Hostile, unchanged: None) -> None:
    r = hostile.http.post("/campaigns", content=null_spec("typo").replace("trials:", "trails:"),
                          params={"source": "typo.yaml"})  # fmt: skip
    assert r.status_code == 422
    body = r.json()
    assert body["detail"].startswith("typo.yaml:8:5: blocks[0].trials")
    assert any(i.startswith("typo.yaml:") and "trails" in i for i in body["issues"])
    assert hostile.http.post("/campaigns", content=b"\xff\xfe\x00name").status_code == 422
    assert hostile.http.post("/campaigns", content="name: [unclosed\n").status_code == 422


def test_a_spec_of_too_many_trials_is_refused_unexpanded(hostile: Hostile, unchanged: None) -> None:
    objects = ("aubergine", "bell_pepper", "lettuce", "navel_orange", "beef_tomato", "tangerine")
    r = hostile.http.post("/campaigns", content=null_spec("giant", trials=500_000, objects=objects))
    assert r.status_code == 422 and "3000000 trials; the service takes at most" in r.json()["detail"]


def _raw_get(hostile: Hostile, target: str) -> int:
    """Send a request line exactly as written (clients would normalise the dots away)."""
    host, port = hostile.url.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port)), timeout=10) as s:
        s.sendall(
            f"GET {target} HTTP/1.1\r\nHost: {host}\r\nAuthorization: Bearer {hostile.token}\r\n"
            "Connection: close\r\n\r\n".encode()
        )
        reply = b""
        while chunk := s.recv(65536):
            reply += chunk
    assert b"SQLite format" not in reply
    return int(reply.split(b" ", 2)[1])


@pytest.mark.parametrize("target", [
    "/campaigns/..%2F..%2Fetc/trials",
    "/campaigns/legit/report/files/..%2Fgraspcamp.sqlite",
    "/campaigns/legit/report/files/..%2F..%2Fgraspcamp.sqlite",
    "/campaigns/legit/report/files/%2e%2e",
    "/campaigns/legit/../../graspcamp.sqlite",
    "/campaigns/legit/trials/..%2F..%2Fgraspcamp.sqlite/mcap",
    "/campaigns/legit/trials/%2e%2e%2f%2e%2e%2fgraspcamp.sqlite",
    "/artifacts/..%2Fgraspcamp.sqlite",
    "/artifacts/%2e%2e",
])  # fmt: skip
def test_path_traversal_is_refused(hostile: Hostile, unchanged: None, target: str) -> None:
    assert _raw_get(hostile, target) in (400, 404)


def test_a_tampered_log_path_outside_the_state_dir_is_not_served(
    hostile: Hostile, tmp_path: Path
) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("not yours")
    key = hostile.http.get("/campaigns/legit/trials", params={"limit": 1}).json()["trials"][0]["key"]
    with sqlite3.connect(hostile.home / "graspcamp.sqlite") as conn:
        conn.execute("UPDATE trials SET mcap_path = ? WHERE key = ?", (str(secret), key))
    r = hostile.http.get(f"/campaigns/legit/trials/{key}/mcap")
    assert r.status_code == 404 and "not yours" not in r.text


@pytest.mark.parametrize("header", ["Basic bWFsbG9yeTpwdw==", "Bearer", "Bearer gct_" + "x" * 4000, "gct_abc"])
def test_malformed_authorization_is_401(hostile: Hostile, header: str) -> None:
    r = httpx.get(f"{hostile.url}/campaigns", headers={"Authorization": header})
    assert r.status_code == 401


# ----------------------------------------------------------------- issue 20: the probe's cases


def test_racing_submissions_of_one_name_get_one_201_and_no_500(hostile: Hostile) -> None:
    """10 parallel POSTs of one name, twice: the name check is inside the write transaction."""
    from concurrent.futures import ThreadPoolExecutor

    for round_ in range(2):
        name = f"race-{round_}"

        def post(_: int, name: str = name) -> int:
            with httpx.Client(base_url=hostile.url, timeout=60,
                              headers={"Authorization": f"Bearer {hostile.token}"}) as c:  # fmt: skip
                return c.post("/campaigns", content=null_spec(name, trials=2)).status_code

        with ThreadPoolExecutor(10) as pool:
            codes = sorted(pool.map(post, range(10)))
        assert codes == [201] + [409] * 9, codes
        assert hostile.http.get(f"/campaigns/{name}").json()["total"] == 4


@pytest.mark.parametrize("char", ["\x00", "\x07", "\ufffe"])
def test_control_characters_are_a_located_422(hostile: Hostile, unchanged: None, char: str) -> None:
    body = null_spec("ctl").replace("seed: 7", f"seed: 7{char}")
    r = hostile.http.post("/campaigns", content=body.encode(), params={"source": "ctl.yaml"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"].startswith(f"ctl.yaml:2:8: control character U+{ord(char):04X}")


@pytest.mark.parametrize("name", ["nlcamp\n", "graspcamp.sqlite", "artifacts", "graspcamp.sqlite-wal"])
def test_newline_and_reserved_as_names_are_refused(hostile: Hostile, unchanged: None, name: str) -> None:
    r = hostile.http.post("/campaigns", content=null_spec("fine"), params={"as": name})
    assert r.status_code in (400, 422), r.text
    assert "not a valid campaign name" in r.json()["detail"]


def test_a_400_byte_spec_of_10_to_the_8_combinations_is_refused_unbuilt(
    hostile: Hostile, unchanged: None
) -> None:
    axes = "".join(f"        a{i}: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n" for i in range(8))
    body = null_spec("combos", trials=1, objects=("aubergine",)) + "    conditions:\n      cartesian:\n" + axes
    assert len(body) < 600
    r = hostile.http.post("/campaigns", content=body, params={"source": "combos.yaml"})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("combos.yaml:12:7: blocks[0].conditions: has 100000000")


def test_yaml_1_1_words_stay_words_and_the_campaign_is_usable(hostile: Hostile) -> None:
    body = (
        "name: words\nseed: 010\nbackend: \"null\"\nobjects: [aubergine]\n"
        "policies:\n  yes: {type: noop-v1}\n"
        "blocks:\n  - name: main\n    policies: [yes]\n    trials: 1\n"
        "    conditions: {cartesian: {answer: [no, yes], mode: [on]}}\n"
    )
    assert hostile.http.post("/campaigns", content=body).status_code == 201
    wait_for(lambda: hostile.http.get("/campaigns/words").json()["state"] == "done", 60, "words done")
    trials = hostile.http.get("/campaigns/words/trials").json()["trials"]
    assert sorted(t["condition"] for t in trials) == ["answer=no,mode=on", "answer=yes,mode=on"]
    assert {t["policy"] for t in trials} == {"yes"}
    assert hostile.http.post("/campaigns/words/cancel").status_code == 409  # done: usable routes


# ----------------------------------------------------------------- fuzz: no 5xx, no traceback


@pytest.fixture(scope="module")
def fuzz_client(hostile: Hostile) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=hostile.url, timeout=30,
                      headers={"Authorization": f"Bearer {hostile.token}"}) as c:  # fmt: skip
        yield c


def _no_server_error(r: httpx.Response) -> None:
    assert r.status_code < 500, (r.request.method, str(r.request.url), r.status_code, r.text[:500])
    assert "Traceback" not in r.text


def test_fuzzed_specs_never_get_a_5xx(fuzz_client: httpx.Client) -> None:
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from tests.orchestrator.test_spec_hostile import mutated_specs

    # Campaigns a mutation leaves valid are accepted; give them a name of their own each.
    @settings(max_examples=60, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])  # fmt: skip
    @given(mutated_specs(), st.sampled_from([None, "x", "fz\n", "..", "a" * 65]))
    def post(text: str, as_name: str | None) -> None:
        params = {"as": as_name} if as_name else {}
        _no_server_error(fuzz_client.post("/campaigns", content=text.encode("utf-8", "surrogatepass"),
                                          params=params))  # fmt: skip

    post()


# Every operation of the OpenAPI document with fuzzed path, query and body values: schemathesis,
# in test_service_openapi.py (it replaced a hand-made miniature of it here).
