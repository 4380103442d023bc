"""The physics tests' margins hold on the MuJoCo the sim is calibrated on, and only there."""

from __future__ import annotations

import mujoco

from workers.provenance import CALIBRATED_MUJOCO, check_calibrated_mujoco


def test_installed_mujoco_is_the_calibrated_one() -> None:
    why = check_calibrated_mujoco()
    assert why is None, why
    # The distribution's metadata and the loaded library agree (no stray second install).
    assert mujoco.__version__.startswith(CALIBRATED_MUJOCO + ".")
