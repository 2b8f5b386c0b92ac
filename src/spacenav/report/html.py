"""The report as one self-contained HTML page: inline CSS, the figures as base64 data URIs, no
script and no link to anything outside the file. Every user string is escaped."""

from __future__ import annotations

import base64
from html import escape

from ..constants import ELEMENT_NAMES
from ..engine import SAME_PASS_S, Outcome
from ..epochs import mjd2000_to_iso
from ..model import REWARD_COMPONENTS
from .data import ReportData
from .provenance import Provenance

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 1100px;
       padding: 0 1em; color: #1b1b1b; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
p.meta { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 0.6em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #d0d0d0; padding: 0.25em 0.6em; }
th { background: #f1f1f1; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; font-family: ui-monospace, monospace; }
tr.danger td { background: #fde8e8; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; border: 1px solid #e3e3e3; }
figcaption { color: #333; font-size: 0.92em; max-width: 60em; }
.warn { color: #9a3b00; }
.ok { color: #1d6b2c; }
"""


def _cell(value: object, numeric: bool = False) -> str:
    return f'<td class="num">{escape(str(value))}</td>' if numeric else f"<td>{escape(str(value))}</td>"


def _table(head: list[str], rows: list[list[tuple[object, bool]]], row_classes: list[str] | None = None) -> str:
    """An HTML table: ``rows`` of (value, numeric) cells; optional class per row."""
    out = ["<table><thead><tr>", *(f"<th>{escape(h)}</th>" for h in head), "</tr></thead><tbody>"]
    for k, row in enumerate(rows):
        cls = row_classes[k] if row_classes and row_classes[k] else ""
        out.append(f'<tr class="{cls}">' if cls else "<tr>")
        out.extend(_cell(v, n) for v, n in row)
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _plan_table(data: ReportData) -> str:
    if data.plan is None:
        return "<p>No maneuver: the report shows the unmaneuvered situation only.</p>"
    rows = [[(k, True), (f"{i.epoch_mjd2000:.7f}", True), (mjd2000_to_iso(i.epoch_mjd2000), False),
             *((f"{x:+.4f}", True) for x in i.dv_rtn_mps), (f"{i.dv_norm:.4f}", True)]
            for k, i in enumerate(data.plan.impulses, start=1)]
    return _table(["#", "epoch (MJD2000)", "epoch (UTC)", "dv R (m/s)", "dv T (m/s)", "dv N (m/s)", "|dv| (m/s)"],
                  rows)


def _conjunction_table(data: ReportData, outcome: Outcome) -> str:
    if not outcome.conjunctions:
        return f"<p>No approach within {data.environment.gate:g} m.</p>"
    limit = data.environment.situation.danger_pc
    rows, classes = [], []
    for k, c in enumerate(outcome.conjunctions, start=1):
        rows.append([(k, True), (c.object, False), (c.kind, False), (mjd2000_to_iso(c.tca_mjd2000), False),
                     (f"{c.tca_mjd2000:.7f}", True), (f"{c.miss_distance_m:.4g}", True),
                     (f"{c.relative_speed_mps:.1f}", True), (f"{c.pc:.4g}", True),
                     ("yes" if c.pc > limit else "no", False)])
        classes.append("danger" if c.pc > limit else "")
    return _table(["#", "object", "kind", "TCA (UTC)", "TCA (MJD2000)", "miss distance (m)", "rel. speed (m/s)",
                   "Pc", f"dangerous (Pc > {limit:g})"], rows, classes)


def _value(outcome: Outcome, name: str) -> float | None:
    """The value a reward component scores (total Pc, fuel or an element deviation)."""
    if name == "pc":
        return outcome.total_pc
    if name == "fuel":
        return outcome.fuel_mps
    return outcome.deviations.get(name)


def _result_table(data: ReportData) -> str:
    thresholds = data.environment.situation.requirements.thresholds
    cases = [data.before] + ([data.after] if data.after is not None else [])
    head = ["component", "unit", "threshold", "without maneuver", "score"]
    if data.after is not None:
        head += ["with the plan", "score"]
    names = list(dict.fromkeys([*data.before.reward_components, "pc", "fuel", *ELEMENT_NAMES]))
    rows = []
    for name in names:
        thr = thresholds.get(name)
        row = [(name, False), (REWARD_COMPONENTS.get(name, ""), False), ("-" if thr is None else f"{thr:g}", True)]
        for outcome in cases:
            value = _value(outcome, name)
            score = outcome.reward_components.get(name)
            row += [("-" if value is None else f"{value:.4g}", True), ("-" if score is None else f"{score:.4g}", True)]
        rows.append(row)
    rows.append([("reward", False), ("", False), ("", False),
                 *((x, True) for o in cases for x in (f"{o.reward:.4f}", ""))])
    return _table(head, rows)


def _summary_table(data: ReportData) -> str:
    limit = data.environment.situation.danger_pc
    cases = [("without maneuver", data.before)] + ([("with the plan", data.after)] if data.after else [])
    rows = [[(label, False), (f"{o.total_pc:.4g}", True), (f"{o.fuel_mps:.4g}", True), (f"{o.reward:.4f}", True),
             (len(o.conjunctions), True), (sum(c.pc > limit for c in o.conjunctions), True),
             ("; ".join(v.message for v in o.violations) or "none", False)] for label, o in cases]
    return _table(["case", "total Pc", "fuel (m/s)", "reward", "approaches", "dangerous", "restrictions broken"],
                  rows)


def _figure(images: dict[str, bytes], name: str, alt: str, caption: str) -> str:
    data = base64.b64encode(images[name]).decode("ascii")
    return (f'<figure><img alt="{escape(alt)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{caption}</figcaption></figure>")


def _captions(data: ReportData) -> dict[str, str]:
    """How to read each figure (HTML; the only interpolated values are numbers)."""
    env = data.environment
    trade = data.trade
    return {
        "distances": (
            "Distance from the protected object to each object over the interval, on a log scale: dashed grey "
            "without the maneuver, solid blue with the plan; circles are the close approaches the engine found "
            f"(exact TCA and miss distance; open without, filled with the maneuver). The dotted line is the "
            f"screening distance ({env.gate:g} m): only approaches below it count. The red dash-dotted line is "
            "the hard-body radius: a miss below it is a collision. Orange vertical lines are the burns. The "
            "curves are sampled (densely around each TCA); the circles are the true minima. Panels: the objects "
            "with the highest conjunction Pc."),
        "encounter_planes": (
            "Each panel is one pass (the highest Pc, before or after, first chosen; in TCA order) seen in its "
            "encounter plane, the plane through the protected object perpendicular to the relative velocity "
            "(z). x is the protected object's radial direction projected on that plane, y = z &times; x; the axes "
            "are the same before and after the maneuver. The circle marks where the other object passes "
            "relative to the protected one; the ellipses are 1, 2 and 3 sigma of the combined position "
            "covariance around it. The red disc at the origin is the hard body (drawn to scale; when it is "
            "tiny, the panel beside the plane zooms on the dotted square around it, wide enough for the miss "
            "point of the pass's highest-Pc case): the Pc is the probability mass of the Gaussian inside that disc. "
            "An avoidance maneuver moves the miss point away from the disc, measured in sigmas. Passes before "
            f"and after are matched by object and TCA (within {SAME_PASS_S:g} s)."),
        "trade_space": (
            f"Maneuver trade space (after NASA CARA's): the total Pc after one along-track burn (RTN T, no R or "
            f"N) for {trade.epoch_mjd2000.size} burn epochs &times; {trade.dv_t_mps.size} dv values, all evaluated by "
            "the engine in one batch. The row dv = 0 (dotted) is the unmaneuvered total Pc. The white contour "
            "is the Pc threshold: burns beyond it (away from dv = 0) bring the total Pc below the threshold. "
            "Earlier burns need less dv (the along-track drift grows with time); a burn shortly before the TCA "
            "barely moves the miss. The star is the plan's burn at its epoch and its along-track component; "
            "a plan with radial or normal components (or several burns) is not a point of this plane and its "
            "own total Pc is in the tables. The dv range is three times the smallest along-track burn that "
            "reaches the threshold at the window's start (or 1 m/s when nothing is dangerous), rounded up."),
        "reward": (
            "The reward is the sum of one score per component (the paper's threshold reward): 0 for a zero "
            "value, -1 at the threshold, then 9 more per further threshold's worth. Bars left of the red "
            "dashed line are over their threshold. The axis is linear between -1 and 1 and logarithmic "
            "beyond."),
    }


def _provenance_section(provenance: Provenance) -> str:
    """When and from what the report was made: inputs with SHA-256, version, settings, sources."""
    inputs = (_table(["role", "file", "SHA-256"], [[(f.role, False), (f.name, False), (f.sha256, False)]
                                                   for f in provenance.inputs])
              if provenance.inputs else "<p>Inputs: none (a situation given in Python, not read from a file).</p>")
    settings = _table(["setting", "value"], [[(name, False), (value, False)] for name, value in provenance.settings])
    objects = _table(["object", "hard-body radius (m)", "HBR source", "covariance source"],
                     [[(o.name, False), ("-" if o.hbr_m is None else f"{o.hbr_m:.6g}", True), (o.hbr_source, False),
                       (o.covariance_source, False)] for o in provenance.objects])
    return "".join([
        f'<p class="meta">Created {escape(provenance.created_utc)} by SpaceNav {escape(provenance.spacenav_version)}; '
        f"{escape(provenance.rescreening)}.</p>", inputs, settings, objects])


def render_html(data: ReportData, images: dict[str, bytes], provenance: Provenance, *, title: str = "",
                agent: str | None = None) -> str:
    """The report page (str) from the data, the figures' PNG bytes (name -> bytes) and the provenance."""
    sit = data.environment.situation
    model = sit.model
    name = title or sit.name or "situation"
    if data.plan is None:
        origin = "no maneuver" + (f" (agent {agent} found nothing better than doing nothing)" if agent else "")
    else:
        origin = f"optimized by agent {agent}" if agent else "given"
    meta = (f"{len(sit.objects)} objects, {mjd2000_to_iso(sit.start_mjd2000, 0)} to "
            f"{mjd2000_to_iso(sit.end_mjd2000, 0)} ({sit.duration_s / 3600:.2f} h); Pc method {model.pc_method}, "
            f"propagator {model.propagator}, screening distance {model.screening_distance_m:g} m; plan: {origin}. "
            f"SpaceNav {provenance.spacenav_version}. Created {provenance.created_utc} from "
            f"{', '.join(f.name for f in provenance.inputs) or 'no input file'} (see Provenance).")
    captions = _captions(data)
    alts = {"distances": "distance to each object over time", "encounter_planes": "encounter-plane views",
            "trade_space": "maneuver trade space", "reward": "reward components"}
    titles = {"distances": "Distance to each object", "encounter_planes": "Encounter planes",
              "trade_space": "Maneuver trade space", "reward": "Reward components"}
    violations = "".join(f'<p class="warn">The plan breaks a restriction: {escape(v.message)}</p>'
                         for v in (data.after.violations if data.after else ()))
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>SpaceNav report: {escape(name)}</title><style>{CSS}</style></head><body>",
        f"<h1>SpaceNav report: {escape(name)}</h1>", f'<p class="meta">{escape(meta)}</p>',
        "<h2>Summary</h2>",
        f'<p class="{"ok" if data.verdict.mitigated else "warn"}"><strong>{escape(data.verdict.line())}</strong></p>',
        _summary_table(data), violations,
        "<h2>Maneuver plan</h2>", _plan_table(data),
    ]
    for key in images:
        parts += [f"<h2>{titles[key]}</h2>", _figure(images, key, alts[key], captions[key])]
    parts += ["<h2>Conjunctions without maneuver</h2>", _conjunction_table(data, data.before)]
    if data.after is not None:
        parts += ["<h2>Conjunctions with the plan</h2>", _conjunction_table(data, data.after)]
    parts += ["<h2>Result values</h2>", _result_table(data),
              "<h2>Provenance</h2>", _provenance_section(provenance), "</body></html>"]
    return "\n".join(parts) + "\n"
