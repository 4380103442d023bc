"""Seed 003's portioning scene: lumping, the scale, the depth view, grasps that weigh what they lift."""

from __future__ import annotations

import numpy as np
import pytest

from workers.errors import WorkerError
from workers.sim.catalog import get_object
from workers.sim.portioning.noodles import SEGMENT_LENGTH_M, SEGMENTS, bundle_for
from workers.sim.portioning.scene import IMAGE_HW, MAX_WEIGHT_G

SMALL = {"bundles": 14, "tray_load_g": 100.0}


def test_noodles_are_sourced_strands_in_the_papers_order() -> None:
    radius = {n: get_object(n if n != "spaghetti" else "spaghetti_strand").size_m[0]
              for n in ("spaghetti", "champon", "udon", "soba")}
    # Sec. 5.2: champon thicker than spaghetti, udon between, soba the thinnest.
    assert radius["soba"] < radius["spaghetti"] < radius["udon"] < radius["champon"]
    for n in ("spaghetti_strand", "champon", "udon", "soba"):
        o = get_object(n)
        assert o.shape == "capsule" and o.sources and 1000 < o.density_kg_m3 < 1200


def test_a_bundle_keeps_the_strands_mass_per_length() -> None:
    b = bundle_for("udon", 300.0, 40)
    strand = get_object("udon")
    per_m = strand.mass_kg / (2 * strand.size_m[1])
    assert b.mass_kg == pytest.approx(0.3 / 40)
    assert b.lump * per_m * SEGMENTS * SEGMENT_LENGTH_M == pytest.approx(b.mass_kg)
    assert b.radius_m == pytest.approx(strand.size_m[0] * np.sqrt(b.lump))


def test_a_non_noodle_is_refused_with_the_noodles_named() -> None:
    with pytest.raises(WorkerError, match="not a noodle strand") as e:
        bundle_for("navel_orange", 100.0, 10)
    assert "udon" in e.value.hint


@pytest.fixture(scope="module")
def env():  # type: ignore[no-untyped-def]
    from workers.sim.portioning.env import PortioningEnv

    e = PortioningEnv("spaghetti", **SMALL)
    e.reset(seed=4)
    return e


def test_the_scale_reads_the_pile_and_the_camera_sees_it(env) -> None:  # type: ignore[no-untyped-def]
    scene = env.scene
    # The force sensor under the tray, not a sum of masses: it must agree with the bodies.
    assert scene.last_weight_g == pytest.approx(scene.tray_mass_g(), abs=3.0)
    assert scene.last_weight_g == pytest.approx(SMALL["tray_load_g"], abs=3.0)
    obs = env._observe()
    assert obs["image"].shape == (2, *IMAGE_HW) and obs["image"].dtype == np.uint8
    depth, mask = obs["image"][0], obs["image"][1]
    assert 0.3 < (mask > 0).mean() <= 1.0 and depth.max() > 20
    assert obs["weights"][1] == pytest.approx(scene.last_weight_g / SMALL["tray_load_g"], rel=1e-5)


def test_grasped_weight_is_what_the_scale_lost_and_depends_on_the_grasp(env) -> None:  # type: ignore[no-untyped-def]
    env.reset(options={"new_pile": True})
    _, reward_small, _, _, small = env.step(np.array([0.0, 0.0, -1.0, -1.0]))  # shallow, narrow
    g = env.last_grasp
    assert g.grasped_g == pytest.approx(min(abs(g.weight_before_g - g.weight_after_g), MAX_WEIGHT_G))
    assert reward_small == pytest.approx(np.exp(-((small["grasped_g"] - 50.0) ** 2) / 50.0))
    env.reset(options={"new_pile": True})
    _, _, _, _, big = env.step(np.array([0.0, 0.0, 1.0, 1.0]))  # deep, wide
    assert big["grasped_g"] > small["grasped_g"] + 5.0
    assert 0.0 <= small["grasped_g"] <= MAX_WEIGHT_G


def test_off_mask_pixels_move_onto_the_noodles(env) -> None:  # type: ignore[no-untyped-def]
    env._height = np.zeros(IMAGE_HW)
    env._height[5, 7] = 0.02
    assert env.action_pixel(np.array([1.0, 1.0, 0.0, 0.0])) == (5, 7)


def test_augmentation_changes_what_the_agent_sees_not_the_scene() -> None:
    from workers.sim.portioning.env import PortioningEnv

    plain = PortioningEnv("spaghetti", **SMALL)
    aug = PortioningEnv("spaghetti", augmentation=True, **SMALL)
    a, _ = plain.reset(seed=9)
    b, _ = aug.reset(seed=9)
    assert plain.scene.last_weight_g == pytest.approx(aug.scene.last_weight_g)
    assert not np.array_equal(a["image"], b["image"]) and a["weights"][1] != b["weights"][1]


def test_a_cached_pile_continues_exactly_as_a_resettled_one() -> None:
    from workers.sim.portioning.env import PortioningEnv

    action = np.array([0.2, -0.1, 0.5, 0.3])
    fresh = PortioningEnv("spaghetti", **SMALL)
    cached = PortioningEnv("spaghetti", **SMALL)
    cached.reset(seed=11, options={"new_pile": True})
    cached.step(-action)  # disturb the pile; the seeded reset must bring back the settled one
    a, _ = fresh.reset(seed=11, options={"new_pile": True})
    b, _ = cached.reset(seed=11, options={"new_pile": True})
    assert 11 in cached._piles and np.array_equal(a["image"], b["image"])
    for _ in range(2):  # the grasp and the drop after it (drawn from the restored generator)
        wa = fresh.step(action)[4]["grasped_g"]
        wb = cached.step(action)[4]["grasped_g"]
        assert wa == wb
    assert np.array_equal(fresh.scene.data.qpos, cached.scene.data.qpos)


def test_cheap_physics_weighs_a_grasp_as_the_legacy_one_and_cuts_only_after_it() -> None:
    from workers.sim.portioning.env import PortioningEnv
    from workers.sim.portioning.scene import LEGACY

    legacy = PortioningEnv("spaghetti", physics="legacy", **SMALL)
    cheap = PortioningEnv("spaghetti", **SMALL)
    assert legacy.scene.physics == LEGACY and legacy.scene.model.opt.iterations == LEGACY.iterations
    legacy.reset(seed=5, options={"new_pile": True})
    cheap.reset(seed=5, options={"new_pile": True})
    t_legacy, t_cheap = legacy.scene.sim_time_s, cheap.scene.sim_time_s
    action = np.array([0.1, 0.2, 0.6, 0.4])
    assert legacy.step(action)[4]["grasped_g"] == cheap.step(action)[4]["grasped_g"]  # bit for bit
    # ... and the drop after it is shorter.
    assert cheap.scene.sim_time_s - t_cheap < legacy.scene.sim_time_s - t_legacy - 0.1

def test_an_unknown_physics_is_refused() -> None:
    from workers.sim.portioning.env import PortioningEnv

    with pytest.raises(WorkerError, match="physics='fast'") as e:
        PortioningEnv("spaghetti", physics="fast", **SMALL)
    assert "legacy" in e.value.hint


def test_the_portioning_env_renders_for_sb3s_vec_env_helpers(monkeypatch: pytest.MonkeyPatch) -> None:
    from stable_baselines3.common.env_util import make_vec_env

    from workers.sim.portioning import ENV_ID

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    venv = make_vec_env(ENV_ID, n_envs=1)  # asks for render_mode="rgb_array"
    venv.reset()
    try:
        frame = venv.render()
    except WorkerError as e:
        assert "no OpenGL backend" in str(e)
        pytest.skip(f"no OpenGL backend here: {e}")
    finally:
        venv.close()
    assert frame is not None and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert venv.get_attr("metadata")[0]["render_modes"] == ["rgb_array", "depth_array"]


def test_the_env_passes_gymnasiums_checker_and_a_seed_replays_its_grasps() -> None:
    from gymnasium.utils.env_checker import check_env

    from workers.sim.portioning.env import PortioningEnv

    env = PortioningEnv("spaghetti", augmentation=True, **SMALL)
    check_env(env, skip_render_check=True)  # seeded reset and step determinism among its checks
    # After grasps on the tray, a seeded reset starts that seed's pile again: same view, same grasp.
    action = np.array([0.2, -0.1, 0.5, 0.3])
    first, _ = env.reset(seed=21)
    _, _, _, _, a = env.step(action)
    env.step(-action)
    again, _ = env.reset(seed=21)
    _, _, _, _, b = env.step(action)
    assert np.array_equal(first["image"], again["image"]) and a["grasped_g"] == b["grasped_g"]
