"""The ``spacenav report`` output: one self-contained HTML page plus its figures as PNG files.

    from spacenav.report import make_report, write_report
    path = write_report(env, plan, "out/", title="five_debris")   # out/report.html, out/*.png
    report = make_report(env, plan)                               # in memory: .html, .images, .data

Figures (see docs/report.md for how to read them): the distance to each object over time, the
encounter plane of each conjunction that matters, the maneuver trade space (total Pc over burn
epoch x along-track dv) and the reward components, each before and after the maneuver; tables of
the plan, the conjunctions and the result values; the provenance (inputs and their SHA-256, version,
settings, each object's hard-body radius and covariance source: :mod:`spacenav.report.provenance`).
Every number comes from :class:`~spacenav.engine.Environment` (:mod:`spacenav.report.data`); the
output is deterministic but for the provenance's creation time.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..engine import Environment
from ..model import ManeuverPlan
from .data import EncounterPair, ReportData, TradeSpace, collect, trade_space
from .figures import FIGURES
from .html import render_html
from .provenance import Provenance, gather_provenance

__all__ = ["FIGURES", "EncounterPair", "Provenance", "Report", "ReportData", "TradeSpace", "collect",
           "gather_provenance", "make_report", "trade_space", "write_report"]


@dataclass
class Report:
    """A report made in memory: its numbers (``data``, with the plan's verdict), the HTML page and
    the PNG figures by name (:data:`FIGURES`)."""

    data: ReportData
    html: str
    images: dict[str, bytes]

    def write(self, out_dir: str | Path) -> Path:
        """Write ``out_dir/report.html`` and ``out_dir/<name>.png``; returns the HTML file's path.
        ``out_dir`` is created if needed."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        for name, png in self.images.items():
            (out / f"{name}.png").write_bytes(png)
        path = out / "report.html"
        path.write_text(self.html, encoding="utf-8")
        return path


def make_report(environment: Environment, plan: ManeuverPlan | None, *, title: str = "",
                agent: str | None = None, provenance: Provenance | None = None) -> Report:
    """The report of ``plan`` in ``environment``'s situation, in memory.

    plan : the plan to report; None (or a plan of no impulse) reports the unmaneuvered case only.
    title : the page's title (default: the situation's name).
    agent : the agent that found the plan, for the page's header.
    provenance : what the page says it was made from (:func:`gather_provenance`); default: no
        input file, created now.
    """
    data = collect(environment, plan)
    images = {name: figure(data) for name, figure in FIGURES.items()}
    if provenance is None:
        provenance = gather_provenance((), environment, agent=agent)
    return Report(data, render_html(data, images, provenance, title=title, agent=agent), images)


def write_report(environment: Environment, plan: ManeuverPlan | None, out_dir: str | Path, *, title: str = "",
                 agent: str | None = None, provenance: Provenance | None = None) -> Path:
    """:func:`make_report` written to ``out_dir`` (``report.html`` and the figures); returns the
    HTML file's path."""
    return make_report(environment, plan, title=title, agent=agent, provenance=provenance).write(out_dir)
