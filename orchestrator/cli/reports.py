"""``graspcamp report`` (local, or ``report pull`` from a server) and ``graspcamp results import``.

Only typer is imported at module level: scipy, matplotlib and the store load inside the
commands, so ``graspcamp --help`` stays fast.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from orchestrator.errors import GraspcampError

if TYPE_CHECKING:
    from results.report import Report


# Added to the app by orchestrator.cli.app.build_app.
commands = typer.Typer()
results_commands = typer.Typer()
GROUP_COMMANDS: dict[str, typer.Typer] = {"results": results_commands}

FORMATS = ("md", "html", "json")
PAIR_BY = ("object", "cell", "trial")
_SUFFIX_FORMATS = {"md": "md", "markdown": "md", "html": "html", "htm": "html", "json": "json"}


def _echo(message: str) -> None:
    typer.echo(message, err=True)


@commands.command(
    epilog="Remote form: graspcamp report pull CAMPAIGN -o DIR [--server URL] downloads the "
    "report the server writes (report.md, report.html, report.json and the plots) into DIR "
    "(default ./CAMPAIGN-report); the server is --server or $GRASPCAMP_SERVER."
)
def report(
    campaign: Annotated[
        str,
        typer.Argument(
            help="Campaign name, or 'pull' for the remote form.",
            metavar="CAMPAIGN",
            show_default=False,
        ),
    ],
    pull_campaign: Annotated[
        str | None,
        typer.Argument(
            help="With 'pull': the campaign to download.", metavar="[CAMPAIGN]", show_default=False
        ),
    ] = None,
    fmt: Annotated[
        str | None, typer.Option("--format", help="md (default), html or json.", show_default=False)
    ] = None,
    group_by: Annotated[
        str | None,
        typer.Option(
            "--group-by",
            help="Comma-separated fields of policy, trained_on, object, condition, block "
            "(default: policy,trained_on,object,condition).",
            show_default=False,
        ),
    ] = None,
    compare: Annotated[
        list[str] | None,
        typer.Option(
            "--compare",
            help="A:B, repeatable: compare policy A with B (A@BLOCK restricts A to a block); "
            "replaces the spec's analysis comparisons; several are Holm-corrected.",
            show_default=False,
        ),
    ] = None,
    pair_by: Annotated[
        str | None,
        typer.Option(
            "--pair-by",
            help="For --compare: object (default) or cell for a Wilcoxon test on success rates, "
            "trial for McNemar on trials paired by seed.",
            show_default=False,
        ),
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "-o",
            "--output",
            help="Write to FILE (md: its plots go next to it as FILE-STEM_*.png); with pull: DIR.",
            show_default=False,
        ),
    ] = None,
    server: Annotated[
        str | None,
        typer.Option(
            "--server",
            help="With pull: server URL (default $GRASPCAMP_SERVER).",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Success rates with Wilson intervals, paired tests and transfer matrices of a campaign.

    Prints Markdown (or --format html/json) to stdout, or writes -o FILE. The comparisons come from the campaign spec's analysis section unless --compare is given (an imported campaign has none unless --compare is given).

    graspcamp report pull CAMPAIGN -o DIR downloads the report from the graspcamp server instead.
    """
    if campaign == "pull":
        if pull_campaign is None:
            raise GraspcampError(
                "report pull needs a campaign", hint="graspcamp report pull CAMPAIGN -o DIR"
            )
        extra = [
            name
            for name, value in (
                ("--format", fmt),
                ("--group-by", group_by),
                ("--compare", compare),
                ("--pair-by", pair_by),
            )
            if value
        ]
        if extra:
            raise GraspcampError(
                f"report pull downloads the server's report as written; {', '.join(extra)} "
                "apply to local reports",
                hint="drop them, or run graspcamp report CAMPAIGN on the machine with the store",
            )
        _pull(pull_campaign, output or Path(f"{pull_campaign}-report"), server)
        return
    if pull_campaign is not None:
        raise GraspcampError(
            f"unexpected argument {pull_campaign!r}",
            hint="graspcamp report CAMPAIGN [OPTIONS], or graspcamp report pull CAMPAIGN -o DIR",
        )
    if server is not None:
        raise GraspcampError(
            "--server is for the remote form",
            hint=f"graspcamp report pull {campaign} --server URL -o DIR",
        )
    fmt = _format(fmt, output)
    if pair_by is not None and pair_by not in PAIR_BY:
        raise GraspcampError(f"--pair-by must be one of {', '.join(PAIR_BY)}, not {pair_by!r}")
    from orchestrator.reporting import build_campaign_report
    from orchestrator.store.sqlite import Store

    with Store() as store:
        built = build_campaign_report(
            store, campaign, group_by=group_by, compare=compare or (), pair_by=pair_by
        )
    _emit(built, fmt, output)


def _format(fmt: str | None, output: Path | None) -> str:
    if fmt is None:  # -o report.html means HTML
        suffix = output.suffix.lower().lstrip(".") if output is not None else ""
        fmt = _SUFFIX_FORMATS.get(suffix, "md")
    if fmt not in FORMATS:
        raise GraspcampError(f"unknown report format {fmt!r}", hint=f"one of {', '.join(FORMATS)}")
    return fmt


def _emit(built: Report, fmt: str, output: Path | None) -> None:
    from orchestrator.reporting import write_files
    from results.report import render_json
    from results.report_render import render_html, render_markdown

    if output is None:
        if fmt == "json":
            typer.echo(render_json(built), nl=False)
        elif fmt == "html":
            from results.report_render import report_plots

            typer.echo(render_html(built, report_plots(built)), nl=False)
        else:
            typer.echo(render_markdown(built))
            _echo("(plots: write the report with -o FILE, or --format html)")
        return
    if output.is_dir():
        raise GraspcampError(
            f"{output} is a directory", hint=f"name a file, e.g. {output / ('report.' + fmt)}"
        )
    if fmt == "json":
        files = {output.name: render_json(built).encode()}
    else:
        from results.report_render import report_plots

        plots = report_plots(built)
        if fmt == "html":
            files = {output.name: render_html(built, plots).encode()}
        else:
            named = {name: f"{output.stem}_{name}" for name in plots}
            files = {named[name]: png for name, png in plots.items()}
            files[output.name] = render_markdown(built, named).encode()
    written = write_files(files, output.parent if str(output.parent) else Path("."))
    others = len(written) - 1
    _echo(
        f"wrote {output}"
        + (f" and {others} plot{'s' if others > 1 else ''} next to it" if others else "")
    )


def _pull(campaign: str, out_dir: Path, server_option: str | None) -> None:
    from orchestrator.service.remote import pull_report, server_url

    server = server_url(server_option)
    if server is None:
        raise GraspcampError(
            "report pull needs a server", hint="--server http://HOST:8470 or set GRASPCAMP_SERVER"
        )
    for path in pull_report(server, campaign, out_dir):
        typer.echo(str(path))


@results_commands.command("import")
def results_import(
    file: Annotated[
        Path, typer.Argument(help="CSV file of trials.", metavar="FILE.csv", show_default=False)
    ],
    campaign: Annotated[
        str,
        typer.Option(
            "--campaign", help="Campaign to import into (created if new).", show_default=False
        ),
    ],
) -> None:
    """Import trials a lab recorded: all rows or none; the same file twice into one campaign is refused.

    Required columns: policy, object, success (0/1/true/false). Optional: trial, condition, trained_on, block, seed, prehensile_score and quality_score (0-4, fractions allowed), peak_force_n, grasped_weight_g, and the other columns of `graspcamp results export` (an export re-imports). Any other column is kept as an extra.
    """

    import re

    from orchestrator.campaign.spec import CAMPAIGN_NAME_PATTERN
    from orchestrator.store.sqlite import ImportRowError, Store
    from results.csv_import import import_digest, parse_csv_located

    if not re.fullmatch(CAMPAIGN_NAME_PATTERN, campaign):
        raise GraspcampError(
            f"campaign name {campaign!r} is not a safe file name",
            hint="letters, digits, '_', '.', '-', starting with a letter or digit (at most 64)",
        )
    try:
        data = file.read_bytes()
    except FileNotFoundError as e:
        raise GraspcampError(f"{file}: no such file") from e
    except IsADirectoryError as e:
        raise GraspcampError(f"{file} is a directory, not a CSV file") from e
    except OSError as e:
        raise GraspcampError(f"{file}: cannot read ({e.strerror})") from e
    located = parse_csv_located(data, source=str(file), campaign=campaign)
    rows = [record.to_row(campaign) for _, record in located]
    with Store() as store:
        try:
            count = store.import_trials(campaign, rows, import_digest(data, campaign))
        except ImportRowError as e:
            where = located[e.row][0] if 0 <= e.row < len(located) else str(file)
            column = f", column {e.column!r}" if e.column else ""
            message = e.message.split(": ", 1)[-1]
            raise GraspcampError(
                f"{where}{column}: {message}", hint=e.hint or "nothing was imported"
            ) from e
    _echo(f"imported {count} trials from {file} into campaign {campaign!r}")


@commands.command("table")
def table(
    campaign: Annotated[str, typer.Argument(help="Campaign name.", metavar="CAMPAIGN", show_default=False)],
    rows: Annotated[
        str, typer.Option("--rows", help="Row field: policy, object, block, trained_on or a condition axis.")
    ] = "object",
    cols: Annotated[str, typer.Option("--cols", help="Column field (as --rows).")] = "policy",
    where: Annotated[
        list[str] | None,
        typer.Option("--where", help="FIELD=VALUE, repeatable: only those trials (e.g. policy=primitives).",
                     show_default=False),
    ] = None,
    reference: Annotated[
        Path | None,
        typer.Option("--reference", help="Published margins (YAML: total, by_<field>, by_cell) to compare with.",
                     show_default=False),
    ] = None,
    against: Annotated[
        str | None,
        typer.Option("--against", help="Another campaign (e.g. a lab's, imported) to compare cell by cell.",
                     show_default=False),
    ] = None,
    fmt: Annotated[str, typer.Option("--format", help="md or json.")] = "md",
) -> None:
    """A two-way success table with margins (seed 004's Table II form), optionally against a reference.

    The reference is a published-margins file (--reference) or another campaign (--against: a simulated campaign against a lab's imported one, cell by cell); each entry shows both rates, the difference, our Wilson interval and Fisher's exact p.
    """
    import json

    from orchestrator.reporting import campaign_records
    from orchestrator.store.sqlite import Store
    from results.crosstab import compare_tables, compare_with_reference, crosstab, load_reference
    from results.crosstab_report import render_json, render_markdown
    from results.errors import ResultsError

    if fmt not in ("md", "json"):
        raise GraspcampError(f"unknown table format {fmt!r}", hint="md or json")
    filters: dict[str, str] = {}
    for item in where or ():
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise GraspcampError(f"--where {item!r} is not FIELD=VALUE", hint="e.g. --where policy=primitives")
        filters[key.strip()] = value.strip()
    try:
        with Store() as store:
            tab = crosstab(campaign_records(store, campaign), rows, cols, filters)
            comparisons = []
            if against is not None:
                other = crosstab(campaign_records(store, against), rows, cols, filters)
                comparisons.append(compare_tables(tab, other, f"campaign {against}"))
        if reference is not None:
            comparisons.append(compare_with_reference(tab, load_reference(reference)))
    except ResultsError as e:
        raise GraspcampError(e.message, hint=e.hint) from e
    if fmt == "json":
        typer.echo(json.dumps(render_json(tab, tuple(comparisons)), indent=2))
    else:
        typer.echo(render_markdown(tab, tuple(comparisons)))
