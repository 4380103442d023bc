"""The five-fingered hand: structure, tendon coupling, touch, a scripted lift, variants."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from workers.sim.five_finger.hand import (
    ACTUATORS,
    JOINTS,
    TOUCH_SENSORS,
    HandOptions,
    HookContext,
    taxel_names,
)
from workers.sim.five_finger.scene import SceneOptions, compile_scene


def _ctrl(model: mujoco.MjModel, data: mujoco.MjData, secs: float, **targets: float) -> None:
    for name, value in targets.items():
        data.ctrl[ACTUATORS.index(f"A_{name}")] = value
    for _ in range(int(secs / model.opt.timestep)):
        mujoco.mj_step(model, data)


def test_the_hand_has_the_papers_degrees_of_freedom_and_sensors() -> None:
    scene = compile_scene("sphere")
    m = scene.model
    assert len(JOINTS) == 25 and len(set(JOINTS)) == 25
    assert m.nu == 16 and len(ACTUATORS) == 16
    touch = [m.sensor(i).name for i in range(m.nsensor) if m.sensor_type[i] == mujoco.mjtSensor.mjSENS_TOUCH]
    assert sorted(touch) == sorted(TOUCH_SENSORS) and len(touch) == 19
    # 13 actuated joints (3 wrist + 10 finger actuators) and 3 slides.
    on_tendon = sum(m.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_TENDON for i in range(m.nu))
    assert on_tendon == 4  # one flexor tendon per long finger
    assert m.njnt == 26  # the 25 hand joints + the object's free joint


def test_a_flexor_curls_all_three_joints_of_its_finger() -> None:
    scene = compile_scene("sphere")
    m, d = scene.model, mujoco.MjData(scene.model)
    _ctrl(m, d, 0.6, index_flex=3.0)
    q = dict(zip(JOINTS, d.qpos[scene.qpos_idx], strict=True))
    assert min(q["index_mcp"], q["index_pip"], q["index_dip"]) > 0.4
    assert abs(q["middle_mcp"]) < 0.05  # the other fingers stay open


def test_a_scripted_grasp_lifts_the_sphere_and_the_fingers_feel_it() -> None:
    scene = compile_scene("sphere")
    m, d = scene.model, mujoco.MjData(scene.model)
    _ctrl(m, d, 0.5, thumb_abd=0.3)
    _ctrl(m, d, 1.5, arm_x=0.07, arm_z=-0.15)
    flex = {f"{f}_flex": 3.0 for f in ("index", "middle", "ring", "pinky")}
    _ctrl(m, d, 1.0, thumb_abd=1.0, thumb_mcp=1.0, thumb_pip=1.0, thumb_dip=1.0, **flex)
    assert d.sensordata[scene.touch_adr].sum() > 1.0
    _ctrl(m, d, 2.0, arm_z=0.05)
    assert d.xpos[scene.object_body][2] > scene.rest_z + 0.1
    # Opening the hand drops it.
    _ctrl(m, d, 1.5, thumb_abd=0.0, thumb_mcp=0.0, thumb_pip=0.0, thumb_dip=0.0,
          **{k: 0.0 for k in flex})
    assert d.xpos[scene.object_body][2] < scene.rest_z + 0.01


def test_fingertip_taxels_and_sensor_hooks_add_sensors() -> None:
    seen: list[str] = []

    def hook(ctx: HookContext) -> None:
        seen.append(f"{ctx.finger}/{ctx.phalanx}")

    opts = SceneOptions(hand=HandOptions(fingertip_taxels=(5, 5), sensor_hooks=(hook,)))
    m = compile_scene("cuboid", opts).model
    names = {m.sensor(i).name for i in range(m.nsensor)}
    assert set(taxel_names((5, 5))) <= names and len(taxel_names((5, 5))) == 125
    assert set(TOUCH_SENSORS) <= names
    assert "palm/palm" in seen and "thumb/distal" in seen and len(seen) == 16
    with pytest.raises(ValueError, match="fingertip_taxels"):
        compile_scene("cuboid", SceneOptions(hand=HandOptions(fingertip_taxels=(0, 5))))


@pytest.mark.parametrize("obj", ["cuboid", "ellipsoid", "cylinder", "can", "coin", "screwdriver"])
def test_every_seed_002_object_rests_on_the_table(obj: str) -> None:
    scene = compile_scene(obj)
    m, d = scene.model, mujoco.MjData(scene.model)
    _ctrl(m, d, 0.5)
    assert np.all(np.isfinite(d.qpos))
    assert abs(d.xpos[scene.object_body][2] - scene.rest_z) < 0.005
