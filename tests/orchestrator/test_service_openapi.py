"""Schemathesis against the service's own OpenAPI document, on a real uvicorn server.

Every operation of the document is called with schemathesis-made path, query and
body values and a valid token, with the values a real campaign has (its name, trial
keys, report file names) mixed in so that the routes answer 200 too, not only 4xx.
Each answer must be no 5xx and must conform to the document: a documented status,
content type, headers and JSON schema (schemathesis' default checks).

The document is the app's own (``create_app(...).openapi()``, built before any
server runs, so that pytest can collect one test per operation); the calls go to a
live server on 127.0.0.1. Its queue has no slot once the real campaign is done, so a
spec schemathesis happens to make valid is stored and waits: nothing it submits runs.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from orchestrator.service.server import create_app
from tests.orchestrator.service_server import null_spec

schemathesis = pytest.importorskip("schemathesis")

pytestmark = pytest.mark.slow

EXAMPLES_PER_OPERATION = 20
REPORT_EXAMPLES = 5  # a report is written afresh for each call: plots take seconds
CAMPAIGN = "legit"
SPEC = null_spec(CAMPAIGN, trials=3)


def _trial_keys() -> list[str]:
    from orchestrator.campaign.expand import iter_trials
    from orchestrator.campaign.spec import load_text

    return [t.key for t in iter_trials(load_text(SPEC))]


def _report_files() -> list[str]:
    from orchestrator.service.routes.reports import report_file_names

    return sorted(report_file_names())


def _schema() -> Any:
    from schemathesis.config import SchemathesisConfig

    config = SchemathesisConfig.from_dict({
        "seed": 20261220,  # the same cases every run: a failure here reproduces
        "generation": {"max-examples": EXAMPLES_PER_OPERATION, "database": "none"},
        "phases": {"stateful": {"enabled": False}},
        "dictionaries": {
            "names": {"values": [CAMPAIGN]}, "keys": {"values": _trial_keys()},
            "files": {"values": _report_files()},
        },
        "parameters": {
            "path.name": {"dictionary": "names", "probability": 0.5},
            "path.key": {"dictionary": "keys", "probability": 0.5},
            "path.filename": {"dictionary": "files", "probability": 0.5},
        },
        "operations": [
            {"include-tag": "reports", "generation": {"max-examples": REPORT_EXAMPLES}},
            # A spec can be refused for what no JSON schema says: an object the catalog lacks,
            # a block naming a policy the spec does not declare. So a body the schema allows
            # may rightly be a 422, and "positive data is accepted" does not hold for it.
            {"include-path": "/campaigns", "include-method": "POST",
             "checks": {"positive_data_acceptance": {"enabled": False}},
             # The coverage phase walks every boundary of the spec's schema (2000 bodies);
             # the fuzzing phase and test_spec_hostile's mutated specs reach them in fewer.
             "phases": {"coverage": {"enabled": False}}},
            # The stream of a finished campaign ends at once; of any other, read its first event.
            {"include-path-regex": "/events$", "max-stream-events": 1},
        ],
        "request-timeout": 60,
    })  # fmt: skip
    document = create_app(Path("/nonexistent/graspcamp.sqlite")).openapi()  # no store is opened
    return schemathesis.openapi.from_dict(document, config=config)


schema = _schema()
TOKEN: dict[str, str] = {}  # the live server's token, once ``served`` has made it


@schema.auth(refresh_interval=None)  # read afresh: collection asks before any server runs
class ServedToken:
    """The token of the ``served`` server, as schemathesis' auth: its ``ignored_auth``
    check then also calls each route without it and with a wrong one."""

    def get(self, case: Any, ctx: Any) -> str | None:
        return TOKEN.get("fuzzer")

    def set(self, case: Any, data: str, ctx: Any) -> None:
        case.headers = {**(case.headers or {}), "Authorization": f"Bearer {data}"}


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory, ray_local: None) -> Iterator[str]:
    """The URL of a live service holding one finished campaign and its report."""
    import httpx

    from orchestrator.service.auth import create_token
    from orchestrator.store.sqlite import Store
    from tests.orchestrator.service_server import live_server, wait_for

    home = tmp_path_factory.mktemp("openapi")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GRASPCAMP_HOME", str(home))
        with Store(home / "graspcamp.sqlite") as store:
            token = create_token(store, "fuzzer")
        slots = [1]  # the real campaign runs; then the queue holds whatever is submitted
        app = create_app(home / "graspcamp.sqlite", max_running=lambda: slots[0], queue_poll_s=0.2)
        with live_server(app) as url:
            auth = {"Authorization": f"Bearer {token}"}
            with httpx.Client(base_url=url, headers=auth, timeout=120) as c:
                r = c.post("/campaigns", content=SPEC)
                assert r.status_code == 201, r.text
                wait_for(lambda: c.get(f"/campaigns/{CAMPAIGN}").json()["state"] == "done", 60, "done")
                slots[0] = 0
                stored = [t["key"] for t in c.get(f"/campaigns/{CAMPAIGN}/trials").json()["trials"]]
                assert stored == _trial_keys()  # the dictionary holds real keys
                files = c.post(f"/campaigns/{CAMPAIGN}/report/files").json()["files"]
                assert set(files) <= set(_report_files()) and files
            TOKEN["fuzzer"] = token
            yield url
            TOKEN.clear()


@schema.parametrize()
def test_every_operation_conforms_to_the_openapi_document(case: Any, served: str) -> None:
    case.call_and_validate(base_url=served)


def _operations() -> dict[tuple[str, str], dict[str, Any]]:
    document = create_app(Path("/nonexistent/graspcamp.sqlite")).openapi()
    return {(m.upper(), p): op for p, item in document["paths"].items() for m, op in item.items()}


def test_the_document_names_the_token_on_every_route_but_health() -> None:
    from orchestrator.service.app_state import BEARER

    document = create_app(Path("/nonexistent/graspcamp.sqlite")).openapi()
    assert document["components"]["securitySchemes"]["token"]["scheme"] == "bearer"
    assert BEARER.scheme_name == "token"
    operations = _operations()
    open_ = sorted(k for k, op in operations.items() if "security" not in op)
    assert open_ == [("GET", "/health")]
    for key, op in operations.items():
        if key not in open_:
            assert op["security"] == [{"token": []}] and "401" in op["responses"], key


def test_the_document_describes_the_yaml_body_and_its_limit() -> None:
    from orchestrator.service.app_state import MAX_BODY_BYTES

    body = _operations()[("POST", "/campaigns")]["requestBody"]
    assert body["required"] and set(body["content"]) == {"application/yaml", "text/yaml"}
    assert f"At most {MAX_BODY_BYTES} bytes" in body["description"]
    for media in body["content"].values():
        assert media["schema"] == {"$ref": "#/components/schemas/CampaignSpec"}
        assert media["x-max-body-bytes"] == MAX_BODY_BYTES
    small = create_app(Path("/nonexistent/graspcamp.sqlite"), max_body_bytes=4096).openapi()
    assert "At most 4096 bytes" in small["paths"]["/campaigns"]["post"]["requestBody"]["description"]


def test_every_json_route_of_the_service_has_a_response_model() -> None:
    from fastapi.responses import JSONResponse
    from fastapi.routing import APIRoute

    from orchestrator.service.server import ROUTERS

    routes = [r for router in ROUTERS for r in router.routes if isinstance(r, APIRoute)]
    assert len(routes) >= 16
    # Default(JSONResponse) unless a route streams, sends a file or answers bytes it made.
    raw = {r.path for r in routes if getattr(r.response_class, "value", r.response_class) is not JSONResponse}
    assert raw == {"/campaigns/{name}/events", "/campaigns/{name}/report", "/artifacts/{key}",
                   "/campaigns/{name}/report/files/{filename}", "/campaigns/{name}/trials/{key}/mcap"}
    assert [r.path for r in routes if r.path not in raw and r.response_model is None] == []


def test_an_unknown_query_parameter_is_refused_with_a_did_you_mean(served: str) -> None:
    import httpx

    auth = {"Authorization": f"Bearer {TOKEN['fuzzer']}"}
    r = httpx.get(f"{served}/campaigns/{CAMPAIGN}/trials", params={"sucess": "false"}, headers=auth)
    assert r.status_code == 422
    assert r.json() == {"detail": "unknown query parameter 'sucess': did you mean 'success'?"}
    page = httpx.get(f"{served}/", params={"utm_source": "mail"})  # the pages take none, need none
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")


def test_a_wrong_method_is_405_naming_every_method_of_the_path(served: str) -> None:
    import httpx

    r = httpx.request("DELETE", f"{served}/campaigns")
    assert r.status_code == 405 and r.headers["allow"] == "GET, POST"
