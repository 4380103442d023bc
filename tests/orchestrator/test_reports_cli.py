"""`graspcamp results import` and `graspcamp report` on a real store, in process.

Spec-driven reports use a real campaign (the quickstart, expanded into the store, no
Ray) whose pending trials are filled in by an import, the way a lab records hardware
trials offline. `report pull` runs against a real uvicorn server on 127.0.0.1.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest

from orchestrator.reporting import build_campaign_report, write_campaign_reports
from orchestrator.store.sqlite import Store
from results.csv_import import parse_csv
from results.report import AnalysisPlan, build_report, report_json
from tests.conftest import CAMPAIGNS

LAB_CSV = """policy,object,success,trial,seed,quality_score,prehensile_score,operator
svr,apple,1,0,1,4,4,ann
svr,apple,1,1,2,3.5,4,ann
svr,apple,0,2,3,4,1,ann
svr,pear,1,0,4,4,4,bob
svr,pear,1,1,5,4,4,bob
svr,plum,1,0,6,4,4,bob
base,apple,0,0,1,4,0,ann
base,apple,1,1,2,2,4,ann
base,apple,0,2,3,4,2,ann
base,pear,0,0,4,4,1,bob
base,pear,1,1,5,1,4,bob
base,plum,0,0,6,4,0,bob
"""


def gc(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """Run `graspcamp ARGV` in process: (exit code, stdout, stderr)."""
    from orchestrator.cli.main import main

    with pytest.raises(SystemExit) as exit_:
        main(list(argv))
    out = capsys.readouterr()
    return int(exit_.value.code or 0), out.out, out.err


@pytest.fixture
def lab_csv(tmp_path: Path) -> Path:
    path = tmp_path / "lab.csv"
    path.write_text(LAB_CSV)
    return path


def test_import_then_report_equals_the_records_analysed_directly(
    graspcamp_home: Path, lab_csv: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")
    assert code == 0 and "imported 12 trials" in err
    code, out, _ = gc(capsys, "report", "lab", "--format", "json", "--compare", "svr:base")
    assert code == 0
    from_store = json.loads(out)
    direct = report_json(build_report("lab", parse_csv(LAB_CSV, campaign="lab"),
                                      _plan(["svr:base"])))  # fmt: skip
    provenance = from_store.pop("provenance")
    assert direct.pop("provenance") == {}
    assert from_store == direct
    # The trials came from a lab's CSV: the provenance says so, and who analysed them.
    assert provenance["trials"] == "imported" and provenance["graspcamp"]
    (comparison,) = from_store["comparisons"]
    assert comparison["n_pairs"] == 3 and comparison["test"] == "wilcoxon"
    # An imported campaign has no spec, so no comparisons unless asked for.
    code, out, _ = gc(capsys, "report", "lab", "--format", "json", "--group-by", "policy")
    data = json.loads(out)
    assert data["comparisons"] == [] and data["group_by"] == ["policy"]
    assert {c["policy"]: c["n"] for c in data["cells"]} == {"base": 6, "svr": 6}
    # The extra column came through the store.
    with Store() as store:
        rows = store.trial_rows("lab")
    assert json.loads(rows[0]["extras"]) == {"operator": "ann", "trial": 0}


def _plan(compare: list[str], pair_by: str = "object") -> AnalysisPlan:
    from results.compare import ComparisonSpec

    return AnalysisPlan(
        comparisons=tuple(ComparisonSpec.parse(c, pair_by=pair_by) for c in compare)
    )


def test_a_bad_row_imports_nothing_and_says_where(
    graspcamp_home: Path, lab_csv: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lab_csv.write_text(LAB_CSV.replace("base,pear,1,1,5,1,4,bob", "base,pear,yes,1,5,1,4,bob"))
    code, out, err = gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")
    assert code == 2 and out == ""
    assert err.startswith(
        f"error: {lab_csv}:12 (row 11), column 'success': 'yes' is not 0, 1, true or false"
    )
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    with Store() as store:
        assert store.find_campaign("lab") is None
    code, _, err = gc(
        capsys, "results", "import", str(lab_csv.with_name("nope.csv")), "--campaign", "lab"
    )
    assert code == 2 and "no such file" in err
    code, _, err = gc(capsys, "results", "import", str(lab_csv), "--campaign", "../etc")
    assert code == 2 and "not a safe file name" in err


def test_the_same_file_twice_into_one_campaign_is_refused(
    graspcamp_home: Path, lab_csv: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")[0] == 0
    # Re-saved with Windows line endings it is still the same file.
    lab_csv.write_bytes(LAB_CSV.replace("\n", "\r\n").encode())
    code, _, err = gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")
    assert code == 2 and "already imported into campaign 'lab'" in err
    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab-copy")[0] == 0
    with Store() as store:
        assert store.counts("lab")["total"] == 12 and store.counts("lab-copy")["total"] == 12


def test_export_then_import_round_trips(
    graspcamp_home: Path, lab_csv: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")[0] == 0
    exported = tmp_path / "export.csv"
    assert gc(capsys, "results", "export", "lab", "-o", str(exported))[0] == 0
    before = json.loads(gc(capsys, "report", "lab", "--format", "json", "--compare", "svr:base")[1])
    # Another machine: a fresh store takes the exported file, keys and all.
    monkeypatch.setenv("GRASPCAMP_HOME", str(tmp_path / "laptop"))
    assert gc(capsys, "results", "import", str(exported), "--campaign", "lab")[0] == 0
    after = json.loads(gc(capsys, "report", "lab", "--format", "json", "--compare", "svr:base")[1])
    assert after == before
    with Store() as store:
        again = {r["key"]: r for r in store.trial_rows("lab")}
    exported_rows = list(csv.DictReader(io.StringIO(exported.read_text())))
    assert set(again) == {r["key"] for r in exported_rows}


def test_report_writes_md_with_plots_html_and_json(
    graspcamp_home: Path, lab_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")[0] == 0
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    code, _, err = gc(
        capsys, "report", "lab", "-o", str(out_dir / "lab.md"), "--compare", "svr:base"
    )
    assert code == 0 and "2 plots next to it" in err
    md = (out_dir / "lab.md").read_text()
    assert (
        "(lab_success_rates.png)" in md
        and (out_dir / "lab_success_rates.png").read_bytes()[:4] == b"\x89PNG"
    )
    assert (out_dir / "lab_scores.png").exists() and not (out_dir / "lab_transfer.png").exists()
    assert gc(capsys, "report", "lab", "-o", str(out_dir / "lab.html"))[0] == 0
    assert "data:image/png;base64," in (out_dir / "lab.html").read_text()
    assert gc(capsys, "report", "lab", "-o", str(out_dir / "lab.json"))[0] == 0
    assert json.loads((out_dir / "lab.json").read_text())["campaign"] == "lab"
    assert sorted(p.name for p in out_dir.iterdir()) == [
        "lab.html",
        "lab.json",
        "lab.md",
        "lab_scores.png",
        "lab_success_rates.png",
    ]  # fmt: skip (no temporary files left behind)
    code, out, _ = gc(capsys, "report", "lab")
    assert code == 0 and out.startswith("# graspcamp report: lab")


@pytest.mark.parametrize(
    ("argv", "problem"),
    [
        (["report", "lab", "--compare", "svr:bas"], "did you mean 'base'"),
        (["report", "lab", "--group-by", "policy,objct"], "did you mean 'object'"),
        (["report", "lab", "--format", "pdf"], "unknown report format 'pdf'"),
        (
            ["report", "lab", "--pair-by", "cell"],
            "--pair-by applies to the comparisons given with --compare",
        ),
        (
            ["report", "lab", "--compare", "svr:base", "--pair-by", "seed"],
            "--pair-by must be one of",
        ),
        (["report", "lba"], "did you mean 'lab'"),
        (["report", "lab", "extra"], "unexpected argument 'extra'"),
        (["report", "pull"], "report pull needs a campaign"),
        (["report", "pull", "lab", "--compare", "a:b"], "--compare apply to local reports"),
        (["report", "lab", "--server", "http://127.0.0.1:9"], "--server is for the remote form"),
    ],
)
def test_report_mistakes_are_one_line_errors(
    graspcamp_home: Path,
    lab_csv: Path,
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
    problem: str,
) -> None:
    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")[0] == 0
    code, out, err = gc(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith("error: ") and problem in err and "Traceback" not in err


def test_report_pull_needs_a_server(
    graspcamp_home: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("GRASPCAMP_SERVER", raising=False)
    code, _, err = gc(capsys, "report", "pull", "lab", "-o", "x")
    assert code == 2 and "report pull needs a server" in err and "GRASPCAMP_SERVER" in err


def _quickstart_with_outcomes(store: Store) -> str:
    """The quickstart campaign, expanded into the store, its trials' outcomes imported."""
    from orchestrator.run.prepare import prepare_campaign

    name = prepare_campaign(store, CAMPAIGNS / "quickstart.yaml").name
    rows = []
    for i, row in enumerate(store.trial_rows(name)):
        ok = (
            (i % 3 != 0)
            if row["policy"] == "svr_wht"
            else (row["policy"] == "impedance_strong" and i % 2 == 0)
        )
        rows.append(dict(row, state="done", success=ok, prehensile_score=4.0 if ok else 1.0,
                         quality_score=2.0 if row["policy"] == "impedance_strong" else 4.0))  # fmt: skip
    store.import_trials(name, rows, digest="offline-outcomes")
    return name


def test_run_end_report_follows_the_spec_analysis(graspcamp_home: Path, tmp_path: Path) -> None:
    with Store() as store:
        name = _quickstart_with_outcomes(store)
        written = write_campaign_reports(store, name, tmp_path / "report")
        built = build_campaign_report(store, name)
    assert set(written) == {"md", "html", "json", "success_rates", "transfer", "scores"}
    assert written["md"].name == "report.md" and written["transfer"].name == "transfer.png"
    data = json.loads(written["json"].read_text())
    assert data == report_json(built)
    # quickstart's analysis: svr_wht vs impedance_gentle, McNemar, blocks tailored + baselines.
    (comparison,) = data["comparisons"]
    assert (comparison["a"], comparison["b"], comparison["test"]) == (
        "svr_wht",
        "impedance_gentle",
        "mcnemar",
    )
    assert comparison["n_pairs"] == 10 and comparison["p_value"] is not None
    assert comparison["p_adjusted"] == comparison["p_value"]  # Holm over a family of one
    (c,) = built.comparisons
    # The expansion gives every policy the same seeds per scene: McNemar pairs by seed.
    assert not any("different seeds" in n for n in c.notes)
    transfer = {(t["trained_on"], t["object"]): t["n"] for t in data["transfer"]}
    assert transfer == {
        (a, b): 5 for a in ("navel_orange", "beef_tomato") for b in ("navel_orange", "beef_tomato")
    }
    md = written["md"].read_text()
    assert "McNemar (exact)" in md and "](transfer.png)" in md
    # Only McNemar ran: the notes explain its p and z, not Wilcoxon's.
    for text in (md, written["html"].read_text()):
        assert "McNemar: p is the exact binomial p" in text and "wilcoxon's default" not in text


def test_rewriting_a_report_drops_plots_it_no_longer_has(
    graspcamp_home: Path, lab_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")[0] == 0
    out_dir = tmp_path / "r"
    out_dir.mkdir()
    (out_dir / "transfer.png").write_bytes(b"stale")
    (out_dir / "trial-0001.mcap").write_bytes(b"keep")
    with Store() as store:
        written = write_campaign_reports(store, "lab", out_dir)
    assert "transfer" not in written and not (out_dir / "transfer.png").exists()
    assert (out_dir / "trial-0001.mcap").read_bytes() == b"keep"


@pytest.mark.slow
def test_report_pull_downloads_what_the_server_wrote(
    graspcamp_home: Path, lab_csv: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str], ray_local: None,
) -> None:  # fmt: skip
    from orchestrator.service.auth import create_token
    from orchestrator.service.server import create_app
    from tests.orchestrator.service_server import live_server

    assert gc(capsys, "results", "import", str(lab_csv), "--campaign", "lab")[0] == 0
    local = gc(capsys, "report", "lab", "--format", "json")[1]
    with Store() as store:
        token = create_token(store, "root", admin=True)
    monkeypatch.setenv("GRASPCAMP_TOKEN", token)
    with live_server(create_app(graspcamp_home / "graspcamp.sqlite", max_running=0)) as url:
        code, out, _ = gc(
            capsys, "report", "pull", "lab", "-o", str(tmp_path / "pulled"), "--server", url
        )
    assert code == 0
    names = sorted(Path(line).name for line in out.splitlines())
    assert names == ["report.html", "report.json", "report.md", "scores.png", "success_rates.png"]
    assert json.loads((tmp_path / "pulled" / "report.json").read_text()) == json.loads(local)


def test_a_stored_spec_that_no_longer_loads_gives_a_note(graspcamp_home: Path) -> None:
    with Store() as store:
        store.create_campaign(
            "old", spec_hash="h", spec_yaml="name: old\nseed: 1\nfrobnicate: yes\n", trials=[]
        )
        built = build_campaign_report(store, "old")
    assert built.comparisons == ()
    assert any("stored spec does not load any more" in n for n in built.notes)
