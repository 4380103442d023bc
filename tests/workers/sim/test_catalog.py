"""The object catalog: data, lookups, did-you-mean, YAML-added objects."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from workers.errors import UnknownIdError
from workers.sim import catalog
from workers.sim.catalog import CatalogError, get_object, load_catalog_file, object_ids

SEED_000 = ["aubergine", "bell_pepper", "lettuce", "navel_orange", "beef_tomato", "tangerine", "plum_tomato"]
OTHERS = [
    "sphere", "cuboid", "ellipsoid", "cylinder", "can", "coin", "screwdriver",  # seed 002
    "rubber_doll", "elastic_ball", "plastic_cup", "paper_cup",  # seed 001
    "spaghetti",  # seed 003
    "wrench", "reel", "battery_aa", "pliers", "plier", "hammer", "hotglue_gun", "caliper", "pen",
    "stapler", "bottle", "torch", "computer_mouse", "cell_phone", "eraser", "lighter",
    "table_tennis_ball", "human_hand", "mug", "teddy_bear", "tennis_ball",  # seed 004
]


def test_every_seed_object_is_in_the_catalog() -> None:
    ids = object_ids()
    assert ids == sorted(ids)
    missing = [o for o in SEED_000 + OTHERS if o not in ids]
    assert not missing


def test_produce_values_are_physical_and_sourced() -> None:
    for oid in SEED_000:
        o = get_object(oid)
        assert o.family == "produce"
        assert o.bruises and o.sources
        # Whole produce floats or nearly: from a loose head of lettuce (leaves and air,
        # ~0.25 g/cm3 for a butterhead) to a tomato (~0.95 g/cm3).
        assert 250 < o.density_kg_m3 < 1100, (oid, o.density_kg_m3)
    # "approximately 50% smaller" (seed 000): half-ish the volume and mass.
    for small, big in (("tangerine", "navel_orange"), ("plum_tomato", "beef_tomato")):
        ratio = get_object(small).volume_m3 / get_object(big).volume_m3
        assert 0.2 < ratio < 0.6
        assert get_object(small).mass_kg < 0.5 * get_object(big).mass_kg


def test_specs_are_frozen_and_overrides_copy() -> None:
    o = get_object("navel_orange")
    with pytest.raises(AttributeError):
        o.mass_kg = 1.0  # type: ignore[misc]
    heavy = get_object("navel_orange", {"mass_kg": 0.3, "size_m": [0.05]})
    assert heavy.mass_kg == 0.3 and heavy.size_m == (0.05,)
    assert get_object("navel_orange").mass_kg == o.mass_kg
    assert hash(heavy) != hash(o)


def test_unknown_id_and_field_suggest_the_right_name() -> None:
    with pytest.raises(UnknownIdError) as e:
        get_object("navel_orang")
    assert "navel_orange" in str(e.value)
    with pytest.raises(CatalogError, match="did you mean 'mass_kg'"):
        get_object("navel_orange", {"mas_kg": 1.0})
    with pytest.raises(CatalogError, match="mass_kg must be > 0"):
        get_object("navel_orange", {"mass_kg": -1})


def test_a_user_adds_an_object_from_yaml(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text(
        "objects:\n"
        "  test_kiwi:\n"
        "    family: produce\n"
        "    shape: ellipsoid\n"
        "    size_m: [0.035, 0.027, 0.027]\n"
        "    mass_kg: 0.075\n"
        "    bruise_threshold_pa: 2.0e5\n"
        "    modulus_pa: 1.0e6\n"
    )
    assert load_catalog_file(path) == ["test_kiwi"]
    kiwi = get_object("test_kiwi")
    assert kiwi.shape == "ellipsoid" and kiwi.bruises
    assert "test_kiwi" in object_ids()
    assert catalog.origin("test_kiwi") == str(path)
    # Loading the same file again is fine; another file redefining the id is not.
    load_catalog_file(path)
    other = tmp_path / "other.yaml"
    other.write_text(path.read_text())
    with pytest.raises(CatalogError, match="already defined"):
        load_catalog_file(other)


def test_catalog_errors_name_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "objects:\n"
        "  test_lemon:\n"
        "    family: produce\n"
        "    shape: sphere\n"
        "    size_m: [0.03]\n"
        "    mass_kg: 0.1\n"
        "    frictoin: 0.5\n"
    )
    with pytest.raises(CatalogError) as e:
        load_catalog_file(path)
    msg = str(e.value)
    assert f"{path}:7" in msg and "did you mean 'friction'" in msg
    assert "test_lemon" not in object_ids()  # nothing half-added
    path.write_text("objects:\n  test_pear:\n    family: produce\n    shape: pyramid\n    size_m: [1]\n    mass_kg: 1\n")
    with pytest.raises(CatalogError, match=r"bad.yaml:4: .*shape 'pyramid'"):
        load_catalog_file(path)


def test_catalog_and_plan_import_without_mujoco() -> None:
    code = (
        "import sys, gymnasium\n"
        "import workers.sim, workers.sim.catalog as c, workers.sim.plan\n"
        "assert 'mujoco' not in sys.modules, 'mujoco imported'\n"
        "assert 'graspcamp/ProduceGrasp-v0' in gymnasium.envs.registry\n"
        "print(len(c.object_ids()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout) >= len(SEED_000 + OTHERS)
