"""The store's deliberate errors (re-exported by ``orchestrator.store.sqlite``)."""

from __future__ import annotations

from collections.abc import Sequence

from orchestrator.errors import GraspcampError, did_you_mean


class StoreError(GraspcampError):
    """Base of the store's deliberate errors."""


class UnknownCampaignError(StoreError, KeyError):
    """No campaign of that name; the hint lists close names."""

    def __init__(self, name: str, known: Sequence[str]) -> None:
        otherwise = "see `graspcamp list`" if known else "no campaign has been run yet"
        hint = did_you_mean(name, known, otherwise=otherwise)
        super().__init__(f"unknown campaign {name!r}", hint=hint)
        self.name = name

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return GraspcampError.__str__(self)


class UnknownTrialError(StoreError, KeyError):
    """No trial has that key (or a key prefix matches several trials)."""

    def __str__(self) -> str:
        return GraspcampError.__str__(self)


class CampaignExistsError(StoreError):
    """``create_campaign`` on a name already in the store."""


class CampaignBusyError(StoreError):
    """Another live process is running the campaign."""


class DuplicateImportError(StoreError):
    """``import_trials`` with a digest that was already imported."""


class ImportRowError(StoreError):
    """A row of an import is invalid; nothing was imported.

    Attributes:
        row: 0-based index of the offending row.
        column: the offending column, or None for the whole row.
    """

    def __init__(self, row: int, column: str | None, message: str, *, hint: str = "") -> None:
        where = f"row {row + 1}" + (f", column {column!r}" if column else "")
        super().__init__(f"{where}: {message}", hint=hint)
        self.row = row
        self.column = column
