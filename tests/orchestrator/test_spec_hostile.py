"""Hostile and careless specs, without a server: each refused located and cheaply, or read as written.

The cases of issue 20's probe: a 500-byte spec of 10^8 condition combinations,
control characters, YAML 1.1 coercions, unsafe and reserved campaign names;
plus property tests that the arithmetic count of combinations is the
enumeration's length and that the loader answers any text with a SpecError
at worst, never another exception.
"""

from __future__ import annotations

import itertools
import random
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orchestrator.campaign.condition_checks import MAX_COMBINATIONS
from orchestrator.campaign.conditions import combinations, contains, count_combinations, value_key
from orchestrator.campaign.errors import SpecError
from orchestrator.campaign.expand import count, expand, iter_trials
from orchestrator.campaign.models import Conditions
from orchestrator.campaign.spec import load, load_text
from orchestrator.errors import GraspcampError
from orchestrator.run.prepare import rename
from tests.orchestrator.service_server import null_spec


def axes_spec(n_axes: int, n_values: int, *, exclude: str = "", name: str = "axes") -> str:
    axes = "".join(
        f"        a{i}: [{', '.join(str(v) for v in range(n_values))}]\n" for i in range(n_axes)
    )
    return (
        null_spec(name, trials=1, objects=("aubergine",))
        + "    conditions:\n      cartesian:\n"
        + axes
        + exclude
    )


def peak_mib(fn: Callable[[], Any]) -> tuple[Any, float]:
    """(what ``fn`` returned or raised, the peak of Python allocations while it ran, MiB)."""
    tracemalloc.start()
    try:
        try:
            result: Any = fn()
        except Exception as e:  # the caller inspects it
            result = e
        return result, tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


# ----------------------------------------------------------------- 1. combinations


@pytest.mark.parametrize("n_axes", [7, 8, 12])
def test_a_tiny_spec_of_huge_products_is_refused_unbuilt(n_axes: int) -> None:
    text = axes_spec(n_axes, 10)
    assert len(text) < 1000
    error, peak = peak_mib(lambda: load_text(text, "axes.yaml"))
    assert isinstance(error, SpecError)
    assert str(error).startswith("axes.yaml:12:7: blocks[0].conditions: has 1" + "0" * n_axes)
    assert f"limit {MAX_COMBINATIONS}" in str(error)
    # Before the fix: ~3 GB for 7 axes, MemoryError for 8. A count costs no memory.
    assert peak < 20, f"{peak:.0f} MiB"


def test_a_million_combinations_are_counted_not_built() -> None:
    spec = load_text(axes_spec(6, 10), "million.yaml")
    counts, peak = peak_mib(lambda: count(spec))
    assert counts.total == counts.cells == 10**6 and counts.blocks == {"main": 10**6}
    assert peak < 20, f"{peak:.0f} MiB"
    # and the expansion streams: the first trials come without building the rest
    first, peak = peak_mib(lambda: [t for _, t in zip(range(3), iter_trials(spec), strict=False)])
    assert [t.condition["a0"] for t in first] == [0, 0, 0] and peak < 20


def test_exclusions_are_subtracted_arithmetically() -> None:
    exclude = (
        "      exclude:\n"
        "        - {a0: 0}\n"  # 10^5 of the 10^6
        "        - {a0: 0, a1: 1}\n"  # inside the first: nothing more
        "        - {a1: 2, a2: 3}\n"  # 10^4, of which 10^3 have a0 == 0
    )
    spec = load_text(axes_spec(6, 10, exclude=exclude))
    assert count(spec).total == 10**6 - 10**5 - (10**4 - 10**3)


def test_chained_exclusions_of_2_to_the_40_are_counted_without_enumerating() -> None:
    # a_i = 0 followed by a_(i+1) = 1 (cyclically) excluded: only all-0 and all-1 remain.
    chain = "".join(f"        - {{a{i}: 0, a{(i + 1) % 40}: 1}}\n" for i in range(40))
    spec = load_text(axes_spec(40, 2, exclude="      exclude:\n" + chain))
    assert count(spec).total == 2
    assert [t.condition["a0"] for t in iter_trials(spec)] == [0, 1]


def test_exclusions_that_overlap_beyond_counting_are_refused_located() -> None:
    # 100 random 3-term entries over 60 binary axes: counting them is #P-hard in general.
    rng = random.Random(1)
    entries = "".join(
        "        - {"
        + ", ".join(f"a{i}: {rng.randint(0, 1)}" for i in rng.sample(range(60), 3))
        + "}\n"
        for _ in range(100)
    )
    text = axes_spec(60, 2, exclude="      exclude:\n" + entries)
    error, peak = peak_mib(lambda: load_text(text, "overlap.yaml"))
    assert isinstance(error, SpecError), error
    assert str(error).startswith("overlap.yaml:")
    assert "blocks[0].conditions.exclude: 100 exclude entries overlap in too many ways" in str(
        error
    )
    assert peak < 50, f"{peak:.0f} MiB"


def test_every_combination_excluded_is_still_refused() -> None:
    text = axes_spec(2, 2, exclude="      exclude:\n        - {a0: 0}\n        - {a0: 1}\n")
    with pytest.raises(SpecError, match="excludes every combination"):
        load_text(text)


scalars = st.one_of(st.integers(-3, 3), st.sampled_from(["x", "y", "z"]), st.booleans())


@st.composite
def conditions(draw: st.DrawFn) -> Conditions:
    names = ["p", "q", "r", "s", "t"]
    cart = {
        a: tuple(draw(st.lists(scalars, min_size=1, max_size=4)))
        for a in draw(st.lists(st.sampled_from(names[:3]), unique=True, max_size=3))
    }
    n = draw(st.integers(1, 4))
    zipped = {
        a: tuple(draw(st.lists(scalars, min_size=n, max_size=n)))
        for a in draw(st.lists(st.sampled_from(names[3:]), unique=True, max_size=2))
    }
    axes = {**cart, **zipped}
    if not axes:
        cart = {"p": (1,)}
        axes = cart
    exclude = []
    for _ in range(draw(st.integers(0, 6))):
        chosen = draw(st.lists(st.sampled_from(sorted(axes)), unique=True, min_size=1))
        exclude.append({a: draw(st.sampled_from(axes[a] + (9,))) for a in chosen})
    return Conditions.model_validate({"cartesian": cart, "zip": zipped, "exclude": exclude})


def naive_combinations(cond: Conditions) -> list[dict[str, Any]]:
    """The definition, by brute force: every grid point, minus those an entry matches."""
    axes, zipped = sorted(cond.cartesian), sorted(cond.zip)
    rows = list(zip(*(cond.zip[a] for a in zipped), strict=True)) if zipped else [()]
    out = []
    for point in itertools.product(*(cond.cartesian[a] for a in axes), rows):
        values, row = point[:-1], cast(tuple[Any, ...], point[-1])
        combo = {**dict(zip(axes, values, strict=True)), **dict(zip(zipped, row, strict=True))}
        if not any(
            all(a in combo and value_key(combo[a]) == value_key(v) for a, v in ex.items())
            for ex in cond.exclude
        ):
            out.append(dict(sorted(combo.items())))
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(conditions())
def test_count_and_walk_agree_with_the_brute_force_definition(cond: Conditions) -> None:
    expected = naive_combinations(cond)
    assert list(combinations(cond)) == expected  # same combinations, same order
    assert count_combinations(cond) == len(expected)
    assert all(contains(cond, c) for c in expected)
    removed = [
        dict(ex) for ex in cond.exclude if all(a in ex for a in (*cond.cartesian, *cond.zip))
    ]
    assert not any(contains(cond, c) for c in removed)


# ----------------------------------------------------------------- 3. control characters


@pytest.mark.parametrize("char", ["\x00", "\x07", "\ufffe", "\x1b"])
def test_control_characters_are_located_refusals(char: str) -> None:
    text = null_spec("ctl").replace("seed: 7", f"seed: 7{char}")
    with pytest.raises(SpecError) as e:
        load_text(text, "ctl.yaml")
    assert str(e.value).startswith(f"ctl.yaml:2:8: control character U+{ord(char):04X}")


def test_a_control_character_in_a_file_fails_the_cli_with_one_located_line(
    tmp_path: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    from orchestrator.cli.main import main

    path = tmp_path / "bell.yaml"
    path.write_text(null_spec("bell").replace("main", "ma\x07in"))
    for command in ("validate", "expand"):
        with pytest.raises(SystemExit) as exit_:
            main([command, str(path)])
        _, err = capsys.readouterr()
        assert exit_.value.code == 2
        assert f"{path}:8:13: control character U+0007" in err and "Traceback" not in err


# ----------------------------------------------------------------- 4. names


@pytest.mark.parametrize(
    "name", ["nlcamp\n", "graspcamp.sqlite", "artifacts", "ARTIFACTS", "graspcamp.sqlite-wal"]
)
def test_unsafe_and_reserved_names_are_refused_by_the_spec_and_by_as(name: str) -> None:
    with pytest.raises(SpecError, match="name"):
        load_text(null_spec("ok").replace("name: ok", f"name: {name!r}".replace("\n", "\\n")))
    with pytest.raises(GraspcampError, match="not a valid campaign name"):
        rename(load_text(null_spec("ok")), name)


def test_a_name_that_merely_starts_like_a_reserved_one_is_fine() -> None:
    assert rename(load_text(null_spec("ok")), "artifacts-2").name == "artifacts-2"


# ----------------------------------------------------------------- 5. YAML 1.2 core schema


def test_plain_scalars_mean_what_yaml_1_2_says() -> None:
    text = (
        'name: core\nseed: 010\nbackend: "null"\nobjects: [aubergine]\n'
        "policies:\n  yes: {type: noop-v1}\n"
        "blocks:\n  - name: main\n    policies: [yes]\n    trials: 2\n"
        "    conditions:\n      cartesian: {answer: [no, yes], mode: [on], rate: [1e-3, 2E2]}\n"
    )
    spec = load_text(text)
    assert spec.seed == 10  # not 8 (YAML 1.1 octal)
    assert spec.blocks[0].policies == ("yes",) and "yes" in spec.policies
    conditions = [t.condition for t in expand(spec).trials if t.index == 0]
    assert conditions == [
        {"answer": a, "mode": "on", "rate": r} for a in ("no", "yes") for r in (0.001, 200.0)
    ]


def test_sexagesimal_and_dates_stay_text_and_refusals_quote_what_was_written() -> None:
    with pytest.raises(SpecError) as e:
        load_text(null_spec("sexa").replace("seed: 7", "seed: 1:30"), "sexa.yaml")
    assert str(e.value) == "sexa.yaml:2:7: seed: must be an integer, got '1:30'"
    with pytest.raises(SpecError, match="got '2026-12-16'"):
        load_text(null_spec("date").replace("seed: 7", "seed: 2026-12-16"))


def test_octal_and_hex_are_written_as_yaml_1_2_writes_them() -> None:
    assert load_text(null_spec("o").replace("seed: 7", "seed: 0o17")).seed == 15
    assert load_text(null_spec("x").replace("seed: 7", "seed: 0x1F")).seed == 31


# ----------------------------------------------------------------- fuzz: the loader


SPEC = null_spec("fuzz") + "    conditions:\n      cartesian: {noise: [0, 1]}\n"


@st.composite
def mutated_specs(draw: st.DrawFn) -> str:
    """A valid spec with a few characters replaced, inserted or deleted."""
    text = SPEC
    alphabet = st.characters(codec="utf-8") | st.sampled_from(list(":-[]{}&*!|>'\"#%@`\n\t ,?"))
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["insert", "replace", "delete"]))
        piece = draw(st.text(alphabet, min_size=1, max_size=8))
        if op == "insert":
            text = text[:i] + piece + text[i:]
        elif op == "replace":
            text = text[:i] + piece + text[i + len(piece) :]
        else:
            text = text[:i] + text[i + len(piece) :]
    return text


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(mutated_specs(), st.text(max_size=200)))
def test_the_loader_answers_any_text_with_a_spec_or_a_located_error(text: str) -> None:
    try:
        spec = load_text(text, "fuzz.yaml")
    except SpecError as e:
        assert e.issues and all(str(i).startswith("fuzz.yaml:") for i in e.issues)
    else:
        assert count(spec).total >= 1


def test_a_file_of_invalid_utf8_is_located(tmp_path: Any) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(null_spec("latin").encode().replace(b"main", b"m\xe4in"))
    with pytest.raises(SpecError, match=r"latin1.yaml:8:1: not UTF-8"):
        load(path)


@pytest.mark.parametrize("name", ["nl\n", "artifacts", "graspcamp.sqlite"])
def test_run_as_an_unsafe_name_is_refused_before_the_state_directory_exists(
    graspcamp_home: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    from orchestrator.cli.main import main

    path = tmp_path / "ok.yaml"
    path.write_text(null_spec("ok"))
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(path), "--as", name])
    assert exit_.value.code == 2
    assert "not a valid campaign name" in capsys.readouterr().err
    assert not graspcamp_home.exists()
