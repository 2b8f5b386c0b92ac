"""Rich tables for the terminal, after the paper's Appendices C and D."""

from __future__ import annotations

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..engine import Environment, Outcome
from ..epochs import mjd2000_to_iso
from ..model import ELEMENT_NAMES, NONSINGULAR_NAMES, ManeuverPlan, Situation
from ..reward import MIN_DV_LIMITS

_LABELS = {"pc": "Pc total", "fuel": "fuel (m/s)", "a": "dev a (m)", "e": "dev e", "i": "dev i (rad)",
           "raan": "dev Ω (rad)", "argp": "dev ω (rad)", "mean_anomaly": "dev M (rad)",
           "e_vector": "dev e vector", "arg_latitude": "dev ω+M (rad)"}


def _fmt(x: float | None, spec: str = ".4g") -> str:
    return "-" if x is None else format(x, spec)


def conjunction_table(situation: Situation, outcome: Outcome, title: str) -> Table:
    """Appendix D: object, miss distance, TCA, Pc, danger flag."""
    table = Table(title=title, title_justify="left")
    for col, justify in (("#", "right"), ("object", "left"), ("miss distance (m)", "right"),
                         ("TCA (MJD2000)", "right"), ("TCA (UTC)", "left"), ("rel. speed (m/s)", "right"),
                         ("Pc", "right"), ("danger", "center")):
        table.add_column(col, justify=justify)
    for k, c in enumerate(outcome.conjunctions, start=1):
        danger = c.pc > situation.danger_pc
        note = "" if c.kind == "tca" else f" ({c.kind})"
        table.add_row(str(k), escape(c.object) + note, f"{c.miss_distance_m:.3f}", f"{c.tca_mjd2000:.7f}",
                      mjd2000_to_iso(c.tca_mjd2000), f"{c.relative_speed_mps:.1f}", f"{c.pc:.4g}",
                      "[bold red]yes[/]" if danger else "no")
    if not outcome.conjunctions:
        table.add_row("", f"no approach within {situation.model.screening_distance_m:g} m", *[""] * 6)
    return table


def result_table(situation: Situation, outcomes: list[tuple[str, Outcome]]) -> Table:
    """Appendix C, transposed to fit a terminal: one row per component, with the
    threshold and, per case, the value and its reward score."""
    thresholds = situation.requirements.thresholds
    table = Table(title="Result values", title_justify="left")
    table.add_column("component")
    table.add_column("threshold", justify="right")
    for label, _ in outcomes:
        table.add_column(label, justify="right")
        table.add_column("score", justify="right", style="dim")
    min_dv = situation.model.reward == "min-dv"
    keys = ["pc", "fuel", *ELEMENT_NAMES] + ([*NONSINGULAR_NAMES] if min_dv else [])
    for key in keys:
        limit = MIN_DV_LIMITS.get(key) if min_dv and key != "pc" else key  # min-dv bounds e vector, not e, argp
        cells = [_LABELS[key], _fmt(thresholds.get(limit) if limit else None)]
        for _, out in outcomes:
            value = out.total_pc if key == "pc" else out.fuel_mps if key == "fuel" else out.deviations.get(key)
            cells += [_fmt(value), _fmt(out.reward_components.get(key), ".4f")]
        table.add_row(*cells)
    if min_dv:
        table.add_row("constraints", "", *[c for _, out in outcomes for c in (
            "met" if out.reward_components.get("feasible", 0.0) == 0.0 else "[bold red]not met[/]",
            _fmt(out.reward_components.get("feasible"), ".4f"))])
    table.add_row("[bold]reward[/]", "", *[c for _, out in outcomes for c in (f"[bold]{out.reward:.4f}[/]", "")])
    return table


def plan_table(environment: Environment, plan: ManeuverPlan) -> Table:
    """The impulses: epoch, dv in RTN and ECI, |dv|."""
    table = Table(title="Maneuver plan", title_justify="left")
    for col in ("#", "epoch (MJD2000)", "epoch (UTC)", "dv R/T/N (m/s)", "dv x/y/z ECI (m/s)", "|dv| (m/s)"):
        table.add_column(col, justify="right" if col != "epoch (UTC)" else "left")
    eci = environment.impulses_eci(plan) if len(plan) else []
    for k, imp in enumerate(plan.impulses):
        table.add_row(str(k + 1), f"{imp.epoch_mjd2000:.7f}", mjd2000_to_iso(imp.epoch_mjd2000),
                      " ".join(f"{x:+.4f}" for x in imp.dv_rtn_mps), " ".join(f"{x:+.4f}" for x in eci[k]),
                      f"{imp.dv_norm:.4f}")
    if not len(plan):
        table.add_row("", "no maneuver", "", "", "", "")
    return table


def print_simulation(console: Console, environment: Environment, plan: ManeuverPlan | None,
                     outcome: Outcome, nominal: Outcome | None) -> None:
    sit = environment.situation
    head = f"[bold]{escape(sit.name or 'situation')}[/]: {len(sit.objects)} objects, " \
           f"{sit.start_mjd2000:.6f} to {sit.end_mjd2000:.6f} MJD2000 " \
           f"({mjd2000_to_iso(sit.start_mjd2000, 0)} + {sit.duration_s / 3600:.2f} h); " \
           f"Pc method {sit.model.pc_method}, propagator {sit.model.propagator}, " \
           f"gate {sit.model.screening_distance_m:g} m"
    console.print(head)
    rows = []
    if nominal is not None:
        console.print(conjunction_table(sit, nominal, "Conjunctions without maneuvers"))
        rows.append(("without maneuvers", nominal))
    if plan is not None:
        console.print(plan_table(environment, plan))
        console.print(conjunction_table(sit, outcome, "Conjunctions with the plan"))
        rows.append(("with the plan", outcome))
    console.print(result_table(sit, rows))
    for v in outcome.violations:
        console.print(f"[bold yellow]warning:[/] the plan breaks a restriction: {escape(v)}")


def print_cdm_assessments(console: Console, assessments) -> None:
    """One table per CDM conjunction: TCA, miss distance, relative speed, HBR, our Pc beside the CDM's."""
    for a in assessments:
        c = a.conjunction
        table = Table(title=escape(c.file), title_justify="left",
                      caption=f"HBR from {escape(a.hbr_source)}", caption_justify="left")
        for head in ("primary", "secondary", "TCA (UTC)", "miss (m)", "rel. speed (m/s)", "HBR (m)",
                     f"Pc ({a.method})", "CDM Pc", "2D Pc valid"):
            left = head in ("primary", "secondary", "TCA (UTC)")
            table.add_column(head, justify="left" if left else "right", no_wrap=head == "TCA (UTC)")
        cdm_pc = "-" if c.cdm_pc is None else f"{c.cdm_pc:.4g}" + (f" ({c.cdm_pc_method})" if c.cdm_pc_method else "")
        speed = "-" if c.relative_speed_mps != c.relative_speed_mps else f"{c.relative_speed_mps:.4g}"
        table.add_row(escape(c.primary.label), escape(c.secondary.label), c.tca_utc, f"{c.miss_distance_m:.1f}",
                      speed, f"{a.hbr_m:.4g}", f"{a.pc:.4g}", cdm_pc, "yes" if a.valid_2d else "[yellow]no[/yellow]")
        console.print(table)


def print_rescreen(console: Console, rescreened) -> None:
    """The last re-screen of a plan against a catalog: each approach within the screening
    distance, its Pc with and without the maneuver, and whether the situation holds the object."""
    report = rescreened.report
    table = Table(title=f"Re-screen of the plan against {escape(str(report.catalog))} ({report.n_objects} objects, "
                        f"approaches within {report.threshold_m / 1e3:g} km)", title_justify="left")
    for head in ("NORAD", "name", "TCA (UTC)", "miss (m)", "rel. speed (m/s)", "Pc", "Pc of the pass unmaneuvered",
                 "in reward"):
        table.add_column(head, justify="left" if head in ("name", "TCA (UTC)") else "right",
                         no_wrap=head == "TCA (UTC)")
    for a in sorted(report.approaches, key=lambda a: -a.pc)[:10]:
        style = "red" if a.dangerous and not a.counted else ("yellow" if a.dangerous else "")
        pc = f"[{style}]{a.pc:.3g}[/{style}]" if style else f"{a.pc:.3g}"
        table.add_row(str(a.norad), escape(a.name), a.tca_utc, f"{a.miss_m:.1f}", f"{a.rel_speed_m_s:.1f}", pc,
                      f"{a.nominal_pc:.3g}", "yes" if a.counted else ("beyond gate" if a.modelled else "no"))
    shown = f"the 10 highest Pc of {len(report.approaches)} approaches; " if len(report.approaches) > 10 else ""
    table.caption = (f"{shown}re-screened total Pc {report.total_pc:.3g} (TLE-level sigmas); in reward: the "
                     "situation reproduces this approach and counts its Pc")
    table.caption_justify = "left"
    console.print(table)
