"""The CLI's conventions hold for every command: one ``--format``, declared env vars,
exit codes 2 (bad input) and 1 (runtime failure), no private typer API."""

from __future__ import annotations

import json
import re
import socket
from enum import Enum
from pathlib import Path

import pytest
import typer

from orchestrator.cli.main import app
from orchestrator.cli.options import ENVIRONMENT
from tests.orchestrator.test_cli_campaign import run

ROOT = Path(__file__).resolve().parents[2]
# Documents have formats of their own; everything else that prints data is text|json.
DOCUMENT_FORMATS = {"report", "table", "results export"}


def _commands(group: typer.core.TyperGroup, prefix: str = "") -> dict[str, typer.core.TyperCommand]:
    found = {}
    for name, command in group.commands.items():
        path = f"{prefix}{name}"
        if isinstance(command, typer.core.TyperGroup):
            found.update(_commands(command, path + " "))
        else:
            found[path] = command
    return found


COMMANDS = _commands(typer.main.get_command(app))  # type: ignore[arg-type]


def test_every_command_that_prints_data_takes_format_text_or_json() -> None:
    with_format = {}
    for path, command in COMMANDS.items():
        for param in command.params:
            if "--format" in getattr(param, "opts", ()):
                kind = param.type_descriptor.annotation  # type: ignore[attr-defined]
                with_format[path] = [m.value for m in kind] if isinstance(kind, type) and issubclass(kind, Enum) else []
    data = {p: choices for p, choices in with_format.items() if p not in DOCUMENT_FORMATS}
    assert {"validate", "expand", "status", "list", "trial show", "worker list", "station list",
            "artifacts list", "token list", "submit"} <= set(data)  # fmt: skip
    assert all(choices == ["text", "json"] for choices in data.values()), data
    assert not any("--json" in getattr(p, "opts", ()) for c in COMMANDS.values() for p in c.params)


def test_a_format_other_than_text_or_json_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "list", "--format", "table")
    assert code == 2
    assert "'table' is not one of" in err and "text" in err and "Traceback" not in err


def test_json_output_is_machine_readable(capsys: pytest.CaptureFixture[str], graspcamp_home: Path) -> None:
    code, out, _ = run(capsys, "validate", str(ROOT / "campaigns" / "lfd_food.yaml"), "--format", "json")
    assert code == 0
    assert json.loads(out)["trials"] == 2370
    for argv in (["list"], ["token", "list"], ["artifacts", "list"]):
        code, out, _ = run(capsys, *argv, "--format", "json")
        assert code == 0 and json.loads(out) == [], argv


def test_help_lists_the_environment_variables(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "--help")
    assert code == 0
    flat = re.sub(r"\s+", " ", re.sub(r"[│╭╮╰╯─]", " ", out))
    for name in ENVIRONMENT:
        assert name in flat, name
    code, out, _ = run(capsys, "status", "--help")
    assert "GRASPCAMP_SERVER" in out


def test_home_option_sets_the_state_directory(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("GRASPCAMP_HOME", raising=False)
    code, _, _ = run(capsys, "--home", str(tmp_path / "state"), "token", "create", "ada")
    assert code == 0
    assert (tmp_path / "state" / "graspcamp.sqlite").is_file()


def test_an_unreachable_server_is_a_runtime_failure_exit_1(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("GRASPCAMP_TOKEN", "gct_unused")
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code, _, err = run(capsys, "status", "--server", f"http://127.0.0.1:{port}")
    assert code == 1
    assert "cannot reach the graspcamp server" in err and "Traceback" not in err


def test_bad_input_is_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "status", "--server", "ftp://nowhere")
    assert code == 2 and "not an http(s) URL" in err


def test_no_private_typer_or_click_api_is_imported() -> None:
    private = re.compile(r"\b(typer|click)\._\w+")
    offenders = [str(p.relative_to(ROOT)) for p in (ROOT / "orchestrator").rglob("*.py")
                 if private.search(p.read_text())]  # fmt: skip
    assert offenders == []
