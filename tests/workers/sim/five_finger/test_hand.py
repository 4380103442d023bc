"""The five-fingered hand: structure, tendon coupling, touch, a scripted lift, variants."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from workers.sim.five_finger.hand import (
    ACTUATORS,
    FINGERS,
    JOINTS,
    PAD_ANGLE,
    PAD_ARC,
    PAD_CAP_RAD,
    PAD_START,
    TOUCH_SENSORS,
    HandOptions,
    HookContext,
    pad_taxels,
    pressure_matrix,
    taxel_addresses,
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


def _object_contacts_on(model: mujoco.MjModel, data: mujoco.MjData, body: str, obj: int) -> list[np.ndarray]:
    """Points (in ``body``'s frame) where the object pushes on ``body``."""
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
    out = []
    for i in range(data.ncon):
        c = data.contact[i]
        pair = {int(model.geom_bodyid[c.geom1]), int(model.geom_bodyid[c.geom2])}
        force = np.zeros(6)
        mujoco.mj_contactForce(model, data, i, force)
        if pair == {b, obj} and force[0] > 1e-6:
            out.append(data.xmat[b].reshape(3, 3).T @ (c.pos - data.xpos[b]))
    return out


def _pad_side(p: np.ndarray, length: float, pad_angle: float, margin: float = math.radians(6)) -> str:
    """Whether a contact point (phalanx frame) is on the pad ("on"), clearly off it ("off"), or
    too near its edge to say (""), from the pad's angular extent alone (not from the sites)."""
    around = math.atan2(p[2], p[1]) - pad_angle
    around = (around + math.pi) % (2 * math.pi) - math.pi
    along = p[0] / length
    cap = math.atan2(p[0] - length, math.hypot(p[1], p[2])) if p[0] > length else 0.0
    half = PAD_ARC / 2
    if abs(around) < half - margin and along > PAD_START + 0.05 and cap < PAD_CAP_RAD - margin:
        return "on"
    if abs(around) > half + margin or along < PAD_START - 0.05 or cap > PAD_CAP_RAD + margin:
        return "off"
    return ""


def test_fingertip_pads_feel_a_scripted_grasp_where_the_object_touches_them() -> None:
    scene = compile_scene("sphere", SceneOptions(hand=HandOptions(fingertip_taxels=(5, 5))))
    m, d = scene.model, mujoco.MjData(scene.model)
    _ctrl(m, d, 0.5, thumb_abd=0.3)
    _ctrl(m, d, 1.5, arm_x=0.07, arm_z=-0.15)
    flex = {f"{f}_flex": 3.0 for f in ("index", "middle", "ring", "pinky")}
    _ctrl(m, d, 1.0, thumb_abd=1.0, thumb_mcp=1.0, thumb_pip=1.0, thumb_dip=1.0, **flex)
    pads = pressure_matrix(m, d)
    assert pads.shape == (25, 5) and np.all(pads >= 0.0)
    felt = 0
    for f, finger in enumerate(FINGERS):
        pad = pads[5 * f : 5 * f + 5]
        zone = float(d.sensor(f"touch_{finger}_distal").data[0])  # the whole distal phalanx
        assert pad.sum() <= zone + 1e-9  # the pad is part of the phalanx: nothing counted twice
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"G_{finger}_distal")
        radius, length = float(m.geom_size[g][0]), 2.0 * float(m.geom_size[g][1])
        where = [_pad_side(p, length, PAD_ANGLE[finger])
                 for p in _object_contacts_on(m, d, f"{finger}_distal", scene.object_body)]
        if "on" not in where:
            if "off" in where or not where:
                assert pad.sum() == 0.0, finger  # touched elsewhere (its side, its back) or not at all
            continue
        on_pad = [p for p, w in zip(_object_contacts_on(m, d, f"{finger}_distal", scene.object_body), where,
                                    strict=True) if w == "on"]
        taxels = pad_taxels(length, radius, PAD_ANGLE[finger], 5, 5)
        felt += 1
        assert 0.2 < pad.sum() < 30.0, finger  # a grip's force, not a solver artefact
        # The taxel that reads most is the one under the contact.
        hot = int(np.argmax(pad))
        nearest = min(range(25), key=lambda k: np.linalg.norm(on_pad[0] - np.array(taxels[k][2])))
        assert hot == nearest, finger
    assert felt >= 2  # the wrapped fingers press the sphere with their pads


def test_the_pressure_matrix_stacks_the_five_pads_row_by_row() -> None:
    m = compile_scene("sphere", SceneOptions(hand=HandOptions(fingertip_taxels=(5, 5)))).model
    d = mujoco.MjData(m)
    adr = taxel_addresses(m)
    assert len(adr) == 125 and len(set(adr.tolist())) == 125
    for f, finger in enumerate(FINGERS):
        for i, j in ((0, 0), (3, 1), (4, 4)):
            d.sensordata[:] = 0.0
            d.sensordata[m.sensor_adr[m.sensor(f"taxel_{finger}_{i}_{j}").id]] = 1.0
            pads = pressure_matrix(m, d)
            assert pads[5 * f + i, j] == 1.0 and pads.sum() == 1.0
            # Row-flattening one finger's 5x5 pad gives the paper's 25-vector s_t.
            assert pads[5 * f : 5 * f + 5].reshape(-1)[5 * i + j] == 1.0
    # Rows run from the joint to the tip: row 4 wraps around the fingertip's end.
    taxels = pad_taxels(0.022, 0.008, PAD_ANGLE["index"], 5, 5)
    xs = [t[2][0] for t in taxels if t[1] == 2]
    assert xs == sorted(xs) and xs[-1] > 0.022
    with pytest.raises(ValueError, match="taxels"):
        taxel_addresses(compile_scene("sphere").model)


@pytest.mark.parametrize("obj", ["cuboid", "ellipsoid", "cylinder", "can", "coin", "screwdriver"])
def test_every_seed_002_object_rests_on_the_table(obj: str) -> None:
    scene = compile_scene(obj)
    m, d = scene.model, mujoco.MjData(scene.model)
    _ctrl(m, d, 0.5)
    assert np.all(np.isfinite(d.qpos))
    assert abs(d.xpos[scene.object_body][2] - scene.rest_z) < 0.005
