"""``redkin report``: the full analysis report."""
from __future__ import annotations

from pathlib import Path

import click

from ..arm import powercube
from ..models import PRESET_LIMITS
from .common import CTX, checkpoint, main, output_dir


@main.command(context_settings=CTX)
@click.option("--out", "out", default="out", show_default=True, help="Output folder.")
@click.option("--limits", "limits", type=click.Choice(list(PRESET_LIMITS)), default="paper", show_default=True)
@click.option("--quiet", is_flag=True, help="No progress bar.")
def report(out, limits, quiet):
    """Write the full analysis report, OUT/report.html, for the PowerCube arm."""
    from ..report.build import build_report
    with output_dir(out) as stage:                   # the whole report appears at once, or nothing changes
        build_report(powercube(limits), stage, quiet=True if quiet else None)   # None: a bar on terminals only
        checkpoint()
    click.echo(str(Path(out) / "report.html"))


