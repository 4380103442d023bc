"""What made a result: software versions, the code's commit, and the engine that computed it.

Every report, trial MCAP file and artifact sidecar carries :func:`software`; training
keys hash :func:`engine_versions`, so an artifact fitted under one MuJoCo (or torch,
or scikit-learn) is never silently reused under another; ``graspcamp worker start``
refuses a node whose :func:`join_versions` differ from the head's.

``GRASPCAMP_FAKE_VERSIONS`` (a JSON object, e.g. ``{"mujoco": "9.9.9"}``) overrides
reported versions. It exists for tests of the refusal paths only.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

CALIBRATED_MUJOCO = "4.0"
"""The MuJoCo minor version the sim's contact and soft-body parameters are calibrated on."""

ENGINE_PACKAGES = (
    "mujoco", "numpy", "scikit-learn", "scipy", "torch", "stable-baselines3", "sb3-contrib",
    "gymnasium",
)  # fmt: skip
"""Packages whose version changes what a training job or a trial computes."""

_REPORTED = ("graspcamp", *ENGINE_PACKAGES, "ray")
_FAKE_ENV = "GRASPCAMP_FAKE_VERSIONS"


def package_version(name: str) -> str:
    """The installed version of distribution ``name`` (``absent`` when it is not installed)."""
    fake = _fake().get(name)
    if fake is not None:
        return fake
    try:
        return version(name)
    except PackageNotFoundError:
        return "absent"


def engine_versions() -> dict[str, str]:
    """The versions that training keys hash (``ENGINE_PACKAGES``)."""
    return {name: package_version(name) for name in ENGINE_PACKAGES}


def join_versions() -> dict[str, str]:
    """What a worker node must share with the head: graspcamp and MuJoCo."""
    return {"graspcamp": package_version("graspcamp"), "mujoco": package_version("mujoco")}


def software() -> dict[str, object]:
    """Versions of graspcamp, Python and every engine package, and the code's git commit.

    Computed once per process (and per ``GRASPCAMP_FAKE_VERSIONS`` value): trials ask for it.
    """
    return dict(_software(os.environ.get(_FAKE_ENV, "")))


@cache
def _software(fake: str) -> dict[str, object]:
    commit, dirty = git_commit()
    out: dict[str, object] = {name: package_version(name) for name in _REPORTED}
    out |= {"python": platform.python_version(), "commit": commit, "dirty": dirty}
    return out


def check_calibrated_mujoco() -> str | None:
    """None if the installed MuJoCo is the calibrated minor version, else why not."""
    installed = package_version("mujoco")
    if installed == CALIBRATED_MUJOCO or installed.startswith(CALIBRATED_MUJOCO + "."):
        return None
    return (
        f"MuJoCo {installed} is installed but the sim is calibrated on {CALIBRATED_MUJOCO}.x: "
        "install from requirements.lock (make install), or re-calibrate and raise the cap"
    )


def git_commit() -> tuple[str, bool]:
    """``(commit, dirty)`` of the checkout graspcamp runs from; ``("unknown", False)`` outside git."""
    return _git(Path(__file__).resolve().parent.parent)


@cache
def _git(root: Path) -> tuple[str, bool]:
    if not (root / ".git").exists():
        return "unknown", False
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
            timeout=10, check=True,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown", False
    return head or "unknown", bool(status.strip())


def _fake() -> dict[str, str]:
    raw = os.environ.get(_FAKE_ENV)
    if not raw:
        return {}
    try:
        data = json.loads(raw)
    except ValueError:
        return {}
    return {str(k): str(v) for k, v in data.items()} if isinstance(data, dict) else {}


__all__ = [
    "CALIBRATED_MUJOCO", "ENGINE_PACKAGES", "check_calibrated_mujoco", "engine_versions",
    "git_commit", "join_versions", "package_version", "software",
]  # fmt: skip
