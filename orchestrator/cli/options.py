"""Options that several commands share, declared once so they read and document alike.

Every command that prints data takes ``--format text|json`` (text for people, json
for scripts); documents (reports, tables, exports) take their own format choices.
Environment variables are declared on the options they feed, so ``--help`` shows them.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated

import typer


class DataFormat(StrEnum):
    """How a command that prints data prints it."""

    text = "text"
    json = "json"


FormatOption = Annotated[
    DataFormat,
    typer.Option("--format", "-f", help="text for people, json for scripts.", case_sensitive=False),
]
RayAddress = Annotated[
    str | None,
    typer.Option(
        "--ray-address", envvar="GRASPCAMP_RAY_ADDRESS", show_envvar=True,
        help="Ray cluster to join (HOST:PORT or 'auto'); default: a local Ray.",
    ),
]  # fmt: skip
Server = Annotated[
    str | None,
    typer.Option(
        "--server", envvar="GRASPCAMP_SERVER", show_envvar=True, show_default=False,
        help="graspcamp server URL, e.g. http://HOST:8470 (the token: $GRASPCAMP_TOKEN).",
    ),
]  # fmt: skip
CampaignName = Annotated[str, typer.Argument(help="Campaign name.", show_default=False)]

ENVIRONMENT = {
    "GRASPCAMP_HOME": "state directory: store, trial logs, artifacts, reports (default ./runs); also --home",
    "GRASPCAMP_SERVER": "the server that remote commands talk to; also --server",
    "GRASPCAMP_TOKEN": "the API token for the server (else `token` in the config file)",
    "GRASPCAMP_CONFIG": "the client's config file (default ~/.config/graspcamp/config.toml)",
    "GRASPCAMP_RAY_ADDRESS": "the Ray cluster to join; also --ray-address",
}
"""The environment variables graspcamp reads, shown in ``graspcamp --help``."""
