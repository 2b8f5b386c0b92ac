"""Rich tables for the terminal, after the paper's Appendices C and D."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from ..constants import ELEMENT_NAMES, NONSINGULAR_NAMES
from ..engine import Environment, Outcome
from ..epochs import mjd2000_to_iso
from ..model import ManeuverPlan, Situation
from ..reward import MIN_DV_LIMITS

_LABELS = {"pc": "Pc total", "fuel": "fuel (m/s)", "a": "dev a (m)", "e": "dev e", "i": "dev i (rad)",
           "raan": "dev Ω (rad)", "argp": "dev ω (rad)", "mean_anomaly": "dev M (rad)",
           "e_vector": "dev e vector", "arg_latitude": "dev ω+M (rad)"}


def _fmt(x: float | None, spec: str = ".4g") -> str:
    return "-" if x is None else format(x, spec)


#: a column of :func:`fitted_table`: header, justification, and when it goes on a narrow terminal:
#: 0 never (its numbers are printed in full, never cut), 1 first, 2 next, ...; "wrap": stays, may wrap
Column = tuple[str, str, int | str]

#: the columns a table ranks "wrap" lose nothing when folded (names); the others are numbers
_WRAP = "wrap"


def _cell_width(cell: str) -> int:
    return Text.from_markup(cell).cell_len


def _wrap_words(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` characters at spaces (a longer word stays whole)."""
    lines: list[str] = []
    for word in text.split():
        if lines and len(lines[-1]) + 1 + len(word) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return "\n".join(lines)


def fitted_table(columns: Sequence[Column], rows: Sequence[Sequence[str]], width: int | None, **table_options) -> Table:
    """A rich Table that fits ``width`` terminal cells (None: any width) without cutting a number.

    Columns ranked 0 keep their full content (never narrower than their widest cell; only their
    headers may wrap): Pc, miss distance, TCA, delta-v. When the table is wider than ``width``, the
    headers of the number columns wrap, then the columns ranked 1, 2, ... are left out in that order
    (the caption says which), then "wrap" columns (names) fold onto several lines.
    """
    content = [max([_cell_width(r[k]) for r in rows] + [1]) for k in range(len(columns))]  # widest cells
    longest_word = [min(max([len(w) for r in rows for w in Text.from_markup(r[k]).plain.split()] + [len(name)]), 12)
                    for k, (name, _, _) in enumerate(columns)]  # what rich folds a wrap column to (at most 12)
    headers = [header for header, _, _ in columns]

    def needed(kept: list[int]) -> int:  # box: one border per column plus one, one space each side of a cell
        return 1 + sum(3 + (longest_word[k] if columns[k][2] == _WRAP
                            else max(content[k], *(len(line) for line in headers[k].split("\n")))) for k in kept)

    kept = list(range(len(columns)))
    if width is not None and needed(kept) > width:  # first the number columns' headers go onto several lines
        headers = [header if rank == _WRAP else _wrap_words(header, content[k])
                   for k, (header, _, rank) in enumerate(columns)]
    ranked = sorted((rank, -k) for k, (_, _, rank) in enumerate(columns) if isinstance(rank, int) and rank > 0)
    dropped = []
    while width is not None and ranked and needed(kept) > width:
        _, k = ranked.pop()  # highest rank first (the rightmost among equals)
        kept.remove(-k)
        dropped.append(columns[-k][0])
    table = Table(**table_options)
    for k in kept:  # a full column is as wide as its widest cell or header line: rich never cuts it
        _, justify, rank = columns[k]
        table.add_column(headers[k], justify=justify, no_wrap=rank != _WRAP, overflow="fold")
    for row in rows:
        table.add_row(*(row[k] for k in kept))
    if dropped:
        note = f"left out at {width} columns: {', '.join(dropped)} (a wider terminal or --json shows them)"
        table.caption = f"{table.caption}; {note}" if table.caption else note
        table.caption_justify = "left"
    return table


def conjunction_table(situation: Situation, outcome: Outcome, title: str, width: int | None = None) -> Table:
    """Appendix D: object, miss distance, TCA, Pc, danger flag (and TCA in MJD2000, relative speed
    when ``width`` has room for them)."""
    columns = (("#", "right", 0), ("object", "left", _WRAP), ("miss distance (m)", "right", 0),
               ("TCA (MJD2000)", "right", 1), ("TCA (UTC)", "left", 0), ("rel. speed (m/s)", "right", 2),
               ("Pc", "right", 0), ("danger", "center", 0))
    rows = []
    for k, c in enumerate(outcome.conjunctions, start=1):
        danger = c.pc > situation.danger_pc
        note = "" if c.kind == "tca" else f" ({c.kind})"
        rows.append([str(k), escape(c.object) + note, f"{c.miss_distance_m:.3f}", f"{c.tca_mjd2000:.7f}",
                     mjd2000_to_iso(c.tca_mjd2000), f"{c.relative_speed_mps:.1f}", f"{c.pc:.4g}",
                     "[bold red]yes[/]" if danger else "no"])
    if not outcome.conjunctions:
        rows.append(["", f"no approach within {situation.model.screening_distance_m:g} m", *[""] * 6])
    return fitted_table(columns, rows, width, title=title, title_justify="left")


def result_table(situation: Situation, outcomes: list[tuple[str, Outcome]], width: int | None = None) -> Table:
    """Appendix C, transposed to fit a terminal: one row per component, with the
    threshold and, per case, the value and its reward score (scores left out first when
    ``width`` is short)."""
    thresholds = situation.requirements.thresholds
    columns: list[Column] = [("component", "left", 0), ("threshold", "right", 0)]
    for label, _ in outcomes:
        columns += [(label, "right", 0), ("score", "right", 1)]
    rows: list[list[str]] = []
    min_dv = situation.model.reward == "min-dv"
    keys = ["pc", "fuel", *ELEMENT_NAMES] + ([*NONSINGULAR_NAMES] if min_dv else [])
    for key in keys:
        limit = MIN_DV_LIMITS.get(key) if min_dv and key != "pc" else key  # min-dv bounds e vector, not e, argp
        cells = [_LABELS[key], _fmt(thresholds.get(limit) if limit else None)]
        for _, out in outcomes:
            value = out.total_pc if key == "pc" else out.fuel_mps if key == "fuel" else out.deviations.get(key)
            cells += [_fmt(value), f"[dim]{_fmt(out.reward_components.get(key), '.4f')}[/]"]
        rows.append(cells)
    if min_dv:
        rows.append(["constraints", "", *[c for _, out in outcomes for c in (
            "met" if out.reward_components.get("feasible", 0.0) == 0.0 else "[bold red]not met[/]",
            _fmt(out.reward_components.get("feasible"), ".4f"))]])
    rows.append(["[bold]reward[/]", "", *[c for _, out in outcomes for c in (f"[bold]{out.reward:.4f}[/]", "")]])
    return fitted_table(columns, rows, width, title="Result values", title_justify="left")


def plan_table(environment: Environment, plan: ManeuverPlan, width: int | None = None) -> Table:
    """The impulses: epoch, dv in RTN and ECI, |dv| (the ECI dv and the MJD2000 epoch left out
    first when ``width`` is short)."""
    columns = (("#", "right", 0), ("epoch (MJD2000)", "right", 1), ("epoch (UTC)", "left", 0),
               ("dv R/T/N (m/s)", "right", 0), ("dv x/y/z ECI (m/s)", "right", 2), ("|dv| (m/s)", "right", 0))
    eci = environment.impulses_eci(plan) if len(plan) else []
    rows = [[str(k + 1), f"{imp.epoch_mjd2000:.7f}", mjd2000_to_iso(imp.epoch_mjd2000),
             " ".join(f"{x:+.4f}" for x in imp.dv_rtn_mps), " ".join(f"{x:+.4f}" for x in eci[k]),
             f"{imp.dv_norm:.4f}"] for k, imp in enumerate(plan.impulses)]
    if not len(plan):
        rows.append(["", "", "no maneuver", "", "", ""])
    return fitted_table(columns, rows, width, title="Maneuver plan", title_justify="left")


def print_simulation(console: Console, environment: Environment, plan: ManeuverPlan | None,
                     outcome: Outcome, nominal: Outcome | None) -> None:
    sit = environment.situation
    head = f"[bold]{escape(sit.name or 'situation')}[/]: {len(sit.objects)} objects, " \
           f"{sit.start_mjd2000:.6f} to {sit.end_mjd2000:.6f} MJD2000 " \
           f"({mjd2000_to_iso(sit.start_mjd2000, 0)} + {sit.duration_s / 3600:.2f} h); " \
           f"Pc method {sit.model.pc_method}, propagator {sit.model.propagator}, " \
           f"gate {sit.model.screening_distance_m:g} m"
    console.print(head)
    rows, width = [], console.width
    if nominal is not None:
        console.print(conjunction_table(sit, nominal, "Conjunctions without maneuvers", width))
        rows.append(("without maneuvers", nominal))
    if plan is not None:
        console.print(plan_table(environment, plan, width))
        console.print(conjunction_table(sit, outcome, "Conjunctions with the plan", width))
        rows.append(("with the plan", outcome))
    console.print(result_table(sit, rows, width))
    for v in outcome.violations:
        console.print(f"[bold yellow]warning:[/] the plan breaks a restriction: {escape(v.message)}")


def print_cdm_assessments(console: Console, assessments) -> None:
    """One table per CDM conjunction: TCA, miss distance, relative speed, HBR, our Pc beside the CDM's."""
    columns = (("primary", "left", _WRAP), ("secondary", "left", _WRAP), ("TCA (UTC)", "left", 0),
               ("miss (m)", "right", 0), ("rel. speed (m/s)", "right", 2), ("HBR (m)", "right", 1),
               ("Pc", "right", 0), ("CDM Pc", "right", 0), ("2D Pc valid", "right", 3))
    for a in assessments:
        c = a.conjunction
        cdm_pc = "-" if c.cdm_pc is None else f"{c.cdm_pc:.4g}"
        speed = "-" if c.relative_speed_mps is None else f"{c.relative_speed_mps:.4g}"
        row = [escape(c.primary.label), escape(c.secondary.label), c.tca_utc, f"{c.miss_distance_m:.1f}", speed,
               f"{a.hbr_m:.4g}", f"{a.pc:.4g}", cdm_pc, "yes" if a.valid_2d else "[yellow]no[/yellow]"]
        console.print(fitted_table(columns, [row], console.width, title=escape(c.file), title_justify="left",
                                   caption=f"Pc by {a.method}"
                                           + (f", the CDM's by {escape(c.cdm_pc_method)}" if c.cdm_pc_method else "")
                                           + f"; HBR {a.hbr_m:.4g} m from {escape(a.hbr_source)}",
                                   caption_justify="left"))


def print_rescreen(console: Console, rescreened) -> None:
    """The last re-screen of a plan against a catalog: each approach within the screening
    distance, its Pc with and without the maneuver, and whether the situation holds the object."""
    report = rescreened.report
    columns = (("NORAD", "right", 0), ("name", "left", _WRAP), ("TCA (UTC)", "left", 0), ("miss (m)", "right", 0),
               ("rel. speed (m/s)", "right", 2), ("Pc", "right", 0), ("Pc of the pass unmaneuvered", "right", 1),
               ("in reward", "right", 0))
    rows = []
    for a in sorted(report.approaches, key=lambda a: -a.pc)[:10]:
        style = "red" if a.dangerous and not a.counted else ("yellow" if a.dangerous else "")
        pc = f"[{style}]{a.pc:.3g}[/{style}]" if style else f"{a.pc:.3g}"
        rows.append([str(a.norad), escape(a.name), a.tca_utc, f"{a.miss_m:.1f}", f"{a.relative_speed_mps:.1f}", pc,
                     f"{a.pc_without_maneuver:.3g}", "yes" if a.counted else ("beyond gate" if a.modelled else "no")])
    shown = f"the 10 highest Pc of {len(report.approaches)} approaches; " if len(report.approaches) > 10 else ""
    caption = (f"{shown}re-screened total Pc {report.total_pc:.3g} (TLE-level sigmas); in reward: the "
               "situation reproduces this approach and counts its Pc")
    console.print(fitted_table(columns, rows, console.width,
                               title=f"Re-screen of the plan against {escape(str(report.catalog))} "
                                     f"({report.n_objects} objects, approaches within {report.threshold_m / 1e3:g} km)",
                               title_justify="left", caption=caption, caption_justify="left"))


def print_screen(console: Console, result) -> None:
    """The approaches of a catalog screen (:class:`spacenav.catalog_screening.ScreenResult`) as a
    table (a sentence when there is none) and the catalog counts."""
    from ..epochs import mjd2000_to_iso

    head = (f"{escape(result.protected_name)} ({result.protected_norad})", f"{result.threshold_m / 1e3:g} km",
            f"{result.days:g} day(s) from {mjd2000_to_iso(result.start_mjd2000)}")
    columns = (("#", "right", 0), ("NORAD", "right", 0), ("name", "left", "wrap"), ("TCA (UTC)", "left", 0),
               ("miss (m)", "right", 0), ("rel. speed (m/s)", "right", 1))
    rows = [[str(k), str(a.norad), escape(a.name), a.tca_utc, f"{a.miss_m:.1f}", f"{a.relative_speed_mps:.1f}"]
            for k, a in enumerate(result.approaches, 1)]
    if rows:
        console.print(fitted_table(columns, rows, console.width, title=f"{head[0]}: approaches within {head[1]}, "
                                   f"{head[2]}", title_justify="left"))
    else:  # not an empty table
        console.print(f"{head[0]}: no approach within {head[1]} in {head[2]}", highlight=False)
    console.print(f"{result.n_objects} objects, {result.n_after_radial} after the perigee/apogee filter, "
                  f"{len(result.colocated)} co-located, {len(result.skipped)} not propagated (SGP4 errors)",
                  highlight=False)


def print_training(console: Console, result, written) -> None:
    """What ``spacenav train`` made (:class:`spacenav.rl.training.TrainedPolicy`): the data, the fit,
    the validation measure and the files written."""
    card = result.network.card
    history = result.history
    best = history.best_epoch
    console.print(f"[bold]policy network[/bold]: {result.network.parameters:,} parameters, trained on "
                  f"{len(result.dataset)} situations planned by auto (median "
                  f"{card['data']['auto_evaluations_median']:,.0f} plans each); epoch {best + 1} of "
                  f"{len(history.train_loss)} kept (validation loss {history.validation_loss[best]:.4g}, "
                  f"training {history.train_loss[best]:.4g})", highlight=False)
    if result.validation:
        table = Table(title=f"nn vs auto, {result.validation['situations']} validation situations")
        for name in ("impulses", "within 1 %", "within 10 %", "median gap"):
            table.add_column(name, justify="right")
        for key, row in result.validation.items():
            if key.startswith("M"):
                table.add_row(key[1:], f"{100 * row['within_1pct_of_auto']:.0f} %",
                              f"{100 * row['within_10pct_of_auto']:.0f} %", _fmt(row["median_gap_to_auto"], ".1%"))
        console.print(table)
    for path in written:
        console.print(f"wrote {escape(str(path))}", highlight=False)


def print_tuning(console: Console, result) -> None:
    """The tuning's answer (:class:`spacenav.tuning.TuneResult`): the estimate, the fit's residuals
    (at most :data:`_RESIDUAL_ROWS` samples, evenly spread) and the predictions."""
    fit, arc = result.fit, result.arc
    console.print(f"[bold]{escape(result.track.name)}[/bold]: {len(arc)} samples from "
                  f"{mjd2000_to_iso(arc.epochs_mjd2000[0], 0)} to {mjd2000_to_iso(arc.epochs_mjd2000[-1], 0)} "
                  f"({arc.span_days:.2f} days), {fit.model.density_model} atmosphere, {fit.method}: "
                  f"{fit.integrations} integrations, {fit.wall_s:.1f} s", highlight=False)
    est = Table(title="estimate")
    for name in ("parameter", "value (m²/kg)", "1-sigma (m²/kg)", "fit rms (m)"):
        est.add_column(name, justify="right" if name != "parameter" else "left")
    for key, value in result.estimate.items():
        est.add_row(key, f"{value:.6g}", f"{result.sigma[key]:.2g}", f"{fit.rms_m:,.0f}")
    console.print(est)
    rtn = result.residuals_rtn_m()
    rows = np.unique(np.linspace(0, len(arc) - 1, min(len(arc), _RESIDUAL_ROWS)).round().astype(int))
    table = Table(title="fit residuals, model - track (m)" + ("" if rows.size == len(arc) else
                                                               f": {rows.size} of {len(arc)} samples"))
    for name in ("epoch (UTC)", "radial", "along-track", "cross-track", "|r|"):
        table.add_column(name, justify="right")
    for k in rows:
        table.add_row(mjd2000_to_iso(arc.epochs_mjd2000[k], 0), *(f"{x:,.0f}" for x in rtn[k]),
                      f"{np.linalg.norm(rtn[k]):,.0f}")
    console.print(table)
    if result.predictions:
        pred = Table(title="prediction of the later samples (position error, m)")
        for name in ("model", "samples", "rms", "max", "last", "re-entry (UTC)"):
            pred.add_column(name, justify="left" if name == "model" else "right")
        for p in result.predictions:
            d = p.to_json_dict()
            pred.add_row(escape(p.label), str(d["samples"]), _fmt(d["rms_m"], ",.0f"), _fmt(d["max_m"], ",.0f"),
                         _fmt(d["last_m"], ",.0f"), "-" if p.reentry_mjd2000 is None
                         else mjd2000_to_iso(p.reentry_mjd2000, 0))
        console.print(pred)


#: the fit residuals' table shows at most this many samples
_RESIDUAL_ROWS = 24
