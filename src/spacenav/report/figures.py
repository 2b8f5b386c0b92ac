"""The report's figures as PNG bytes (matplotlib's object API and Agg: no pyplot state, no display).

Each function takes the :class:`~spacenav.report.data.ReportData` and returns the PNG. Colours:
grey dashed = without the maneuver ("before"), blue solid = with the plan ("after"), red = the
hard body and the thresholds, orange = the burns.
"""

from __future__ import annotations

import io

import numpy as np
from matplotlib.figure import Figure, SubFigure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Ellipse, Patch, Rectangle

from ..constants import SECONDS_PER_DAY
from ..epochs import mjd2000_to_iso
from .data import MAX_DISTANCE_PANELS, TCA_OFFSETS_S, EncounterPair, ReportData

BEFORE = {"color": "0.35", "ls": "--"}
AFTER = {"color": "C0", "ls": "-"}
HARD_BODY = "C3"
BURN = "C1"
DPI = 110
TIMES = "\N{MULTIPLICATION SIGN}"
SIGMA = "\N{GREEK SMALL LETTER SIGMA}"
PLUS_MINUS = "\N{PLUS-MINUS SIGN}"
#: encounter-plane passes per row of the figure
ENCOUNTER_COLUMNS = 2
#: the hard-body zoom beside an encounter plane: the plane is this many times as wide
ZOOM_WIDTH_RATIO = 1.7
#: the zoom's half-width: this times the relevant miss distance (or 1-sigma minor axis), kept between
#: ZOOM_MIN_HBR and ZOOM_MAX_HBR hard-body radii
ZOOM_MARGIN = 1.3
ZOOM_MIN_HBR = 4.0
ZOOM_MAX_HBR = 10.0


def text(value: str) -> str:
    """A user string (an object name) made literal for matplotlib: ``$`` would start mathtext."""
    return value.replace("$", r"\$")


def _png(fig: Figure) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": None})
    return buffer.getvalue()


def _hours(data: ReportData, mjd2000) -> np.ndarray:
    """Hours since the situation start of MJD2000 epochs."""
    return (np.asarray(mjd2000, dtype=float) - data.environment.situation.start_mjd2000) * 24.0


def _start_label(data: ReportData) -> str:
    return f"hours since {mjd2000_to_iso(data.environment.situation.start_mjd2000, 0)}"


def _burn_hours(data: ReportData) -> np.ndarray:
    return _hours(data, [i.epoch_mjd2000 for i in data.plan.impulses]) if data.plan else np.zeros(0)


# ----------------------------------------------------------------------------- distances

def distance_objects(data: ReportData) -> list[int]:
    """Indices of the objects with a distance panel: the highest conjunction Pc (before or after)
    first, then the closest sampled distance; at most :data:`MAX_DISTANCE_PANELS`, in index order."""
    names = data.environment.object_names
    pc = np.zeros(len(names))
    for outcome in (data.before, data.after):
        for c in outcome.conjunctions if outcome is not None else ():
            k = names.index(c.object)
            pc[k] = max(pc[k], c.pc)
    closest = data.distances_before_m.min(axis=1)
    if data.distances_after_m is not None:
        closest = np.minimum(closest, data.distances_after_m.min(axis=1))
    order = np.lexsort((closest, -pc))
    return sorted(int(k) for k in order[:MAX_DISTANCE_PANELS])


def _main_pass(data: ReportData, name: str):
    """The object's conjunction of highest Pc, before or after (None when it has none)."""
    passes = [c for o in (data.before, data.after) if o is not None for c in o.conjunctions if c.object == name]
    return max(passes, key=lambda c: c.pc, default=None)


def _distance_curves(ax, data: ReportData, k: int, origin_mjd2000: float, unit_s: float, floor: float) -> None:
    """Object k's distance before and after, its approaches at their TCAs, the screening distance
    and the hard-body radius; x = time since ``origin_mjd2000`` in units of ``unit_s`` seconds, log y
    from ``floor`` (m)."""
    env = data.environment
    name = env.object_names[k]
    offset_s = (origin_mjd2000 - env.situation.start_mjd2000) * SECONDS_PER_DAY
    x = (data.times_s - offset_s) / unit_s
    ax.plot(x, np.maximum(data.distances_before_m[k], floor), lw=0.9, **BEFORE)
    if data.distances_after_m is not None:
        ax.plot(x, np.maximum(data.distances_after_m[k], floor), lw=1.1, **AFTER)
    ax.axhline(env.gate, color="0.5", ls=":", lw=1.0)
    ax.axhline(env.hard_body_radius_m[k], color=HARD_BODY, ls="-.", lw=0.9)
    for outcome, style, face in ((data.before, BEFORE, "white"), (data.after, AFTER, AFTER["color"])):
        for c in outcome.conjunctions if outcome is not None else ():
            if c.object == name:
                ax.plot((c.tca_mjd2000 - origin_mjd2000) * SECONDS_PER_DAY / unit_s, max(c.miss_distance_m, floor),
                        "o", ms=6, mec=style["color"], mfc=face, zorder=5)
    ax.set_yscale("log")
    ax.set_ylim(floor, 3.0 * max(float(data.distances_before_m[k].max()), env.gate))
    ax.grid(alpha=0.25, which="major")


def distance_figure(data: ReportData) -> bytes:
    """Distance to each object over time, before (dashed) and after (solid), log scale; the
    screening distance, the hard-body radius, each approach at its TCA and the burns marked. Left:
    the whole interval; right: a zoom on the object's main pass (time from its TCA, s)."""
    env = data.environment
    objects = distance_objects(data)
    floor = 10.0 ** np.floor(np.log10(max(float(np.min(env.hard_body_radius_m[objects])), 1e-3))) / 10.0
    fig = Figure(figsize=(12.0, 1.75 * len(objects) + 1.3), layout="constrained")
    grid = fig.subplots(len(objects), 2, squeeze=False, width_ratios=(3, 1), sharey="row")
    for (ax, zoom), k in zip(grid, objects, strict=True):
        name = env.object_names[k]
        _distance_curves(ax, data, k, env.situation.start_mjd2000, 3600.0, floor)
        for h in _burn_hours(data):
            ax.axvline(h, color=BURN, lw=1.2)
        ax.set_xlim(0.0, env.duration_s / 3600.0)
        ax.set_ylabel("distance (m)")
        ax.text(0.005, 0.96, text(name), transform=ax.transAxes, va="top", ha="left", fontweight="bold",
                bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5})
        main = _main_pass(data, name)
        if main is None:
            zoom.text(0.5, 0.5, f"no approach within {env.gate:g} m", transform=zoom.transAxes, ha="center",
                      va="center", fontsize="small")
            zoom.set_xticks([])
            continue
        half = float(np.clip(3.0 * env.gate / max(main.relative_speed_mps, 1e-3), 0.05, TCA_OFFSETS_S[-1]))
        _distance_curves(zoom, data, k, main.tca_mjd2000, 1.0, floor)
        zoom.set_xlim(-half, half)
        zoom.set_title(f"pass at {mjd2000_to_iso(main.tca_mjd2000, 1)[11:]}", fontsize="x-small", pad=2)
    for ax in grid[:-1, 0]:
        ax.sharex(grid[-1, 0])
        ax.tick_params(labelbottom=False)
    grid[-1, 0].set_xlabel(_start_label(data))
    grid[-1, 1].set_xlabel("time from the pass's TCA (s)")
    handles = [Line2D([], [], lw=0.9, **BEFORE, label="without maneuver"),
               Line2D([], [], ls=":", color="0.5", label=f"screening distance {env.gate:g} m"),
               Line2D([], [], ls="-.", color=HARD_BODY, label="hard-body radius"),
               Line2D([], [], ls="", marker="o", mec=BEFORE["color"], mfc="white", label="approach at TCA, before")]
    if data.plan is not None:
        handles[1:1] = [Line2D([], [], lw=1.1, **AFTER, label="with the plan")]
        handles += [Line2D([], [], ls="", marker="o", mec=AFTER["color"], mfc=AFTER["color"],
                           label="approach at TCA, after"),
                    Line2D([], [], color=BURN, lw=1.2, label="burn")]
    fig.legend(handles=handles, loc="outside upper center", ncols=min(len(handles), 4), fontsize="small",
               frameon=False)
    grid[0, 0].set_title(f"Distance to each object (values below {floor:g} m drawn at {floor:g} m)",
                         fontsize="medium")
    return _png(fig)


# ----------------------------------------------------------------------------- encounter planes

def _ellipses(ax, plane, style: dict, zorder: int) -> None:
    """The 1-, 2- and 3-sigma ellipses of the plane's covariance around its miss point."""
    values, vectors = np.linalg.eigh(plane.covariance_m2)  # ascending: the major axis is the last
    angle = np.degrees(np.arctan2(vectors[1, 1], vectors[0, 1]))
    major, minor = np.sqrt(np.maximum(values[::-1], 0.0))
    for n, alpha in ((1, 1.0), (2, 0.7), (3, 0.45)):
        ax.add_patch(Ellipse(tuple(plane.miss_m), 2 * n * major, 2 * n * minor, angle=angle, fill=False,
                             lw=1.1, alpha=alpha, zorder=zorder, color=style["color"], ls=style["ls"]))


def _miss_marker(ax, plane, style: dict, face: str, size: float = 6) -> None:
    ax.plot(*plane.miss_m, "o", ms=size, mec=style["color"], mfc=face, zorder=6)


def _zoom_half_width(pair: EncounterPair) -> float:
    """Half-width (m) of a pass's hard-body zoom: wide enough for the disc and the miss point (or, for a
    miss inside the disc, the 1-sigma ellipse's minor axis) of the pass's highest-Pc case, at least
    :data:`ZOOM_MIN_HBR` and at most :data:`ZOOM_MAX_HBR` hard-body radii (so the disc stays readable)."""
    planes = [p for p in (pair.before, pair.after) if p is not None]
    relevant = max(planes, key=lambda p: p.conjunction.pc)
    hbr = relevant.hbr_m
    miss = float(np.hypot(*relevant.miss_m))
    sigma_minor = float(np.sqrt(max(np.linalg.eigvalsh(relevant.covariance_m2)[0], 0.0)))
    return float(np.clip(ZOOM_MARGIN * max(miss, sigma_minor), ZOOM_MIN_HBR * hbr, ZOOM_MAX_HBR * hbr))


def _encounter_axes(ax, pair: EncounterPair, half_width_m: float, zoom: bool) -> None:
    """The pass's ellipses, miss points and hard-body disc on ``ax``, square, +-``half_width_m`` m;
    ``zoom``: smaller markers, no axis labels and no cross at the origin (the disc is visible)."""
    hbr = (pair.before or pair.after).hbr_m
    for plane, style, face in ((pair.before, BEFORE, "white"), (pair.after, AFTER, AFTER["color"])):
        if plane is not None:
            _ellipses(ax, plane, style, zorder=3)
            _miss_marker(ax, plane, style, face, size=4 if zoom else 6)
    ax.add_patch(Circle((0.0, 0.0), hbr, color=HARD_BODY, alpha=0.55, lw=0, zorder=4))
    if not zoom:
        ax.plot(0.0, 0.0, "+", color=HARD_BODY, ms=8, zorder=5)
    ax.set_xlim(-half_width_m, half_width_m)
    ax.set_ylim(-half_width_m, half_width_m)
    ax.set_aspect("equal")
    ax.grid(alpha=0.25)
    ax.tick_params(labelsize="x-small")
    if not zoom:
        ax.set_xlabel("x: radial, in the plane (m)", fontsize="small")
        ax.set_ylabel(f"y = z {TIMES} x (m)", fontsize="small")


def _encounter_panel(panel: SubFigure, pair: EncounterPair, data: ReportData) -> None:
    """One pass: the encounter plane (label ``encounter plane``) and, when the hard-body disc is
    under 5 % of it, a zoom panel beside it (label ``hard-body zoom``; its square is dotted in the
    plane), so no inset covers an ellipse."""
    planes = [p for p in (pair.before, pair.after) if p is not None]
    hbr = planes[0].hbr_m
    extent = max(max(float(np.hypot(*p.miss_m)) + 3.3 * float(np.sqrt(np.linalg.eigvalsh(p.covariance_m2)[-1]))
                     for p in planes), 5.0 * hbr)
    zoom_width = _zoom_half_width(pair) if hbr < 0.05 * extent else None
    if zoom_width is None:
        ax = panel.subplots()
    else:
        ax, zoom = panel.subplots(1, 2, width_ratios=(ZOOM_WIDTH_RATIO, 1.0))
    ax.set_label("encounter plane")
    _encounter_axes(ax, pair, extent, zoom=False)
    pcs = " → ".join("beyond gate" if p is None else f"{p.conjunction.pc:.2e}"
                     for p in (pair.before, pair.after)[: 2 if data.plan is not None else 1])
    panel.suptitle(f"{text(pair.object)}, TCA {mjd2000_to_iso(pair.tca_mjd2000, 0)}\nPc {pcs}", fontsize="small")
    if data.plan is not None and None in (pair.before, pair.after):
        which = "after the maneuver" if pair.after is None else "without the maneuver"
        ax.text(0.5, 0.02, f"{which}: no approach within {data.environment.gate:g} m", transform=ax.transAxes,
                ha="center", va="bottom", fontsize="x-small", color="0.2")
    if zoom_width is None:
        return
    zoom.set_label("hard-body zoom")
    _encounter_axes(zoom, pair, zoom_width, zoom=True)
    zoom.set_title(f"zoom {PLUS_MINUS}{zoom_width:.3g} m\nHBR {hbr:.3g} m", fontsize="x-small", pad=3)
    ax.add_patch(Rectangle((-zoom_width, -zoom_width), 2.0 * zoom_width, 2.0 * zoom_width, fill=False, lw=0.8,
                           ls=":", color="0.25", zorder=2))


def _legend_within(fig: Figure, handles: list) -> None:
    """A figure legend above the panels in as many columns (at most one per handle) as fit the figure's width."""
    for ncols in range(len(handles), 0, -1):
        legend = fig.legend(handles=handles, loc="outside upper center", ncols=ncols, fontsize="small",
                            frameon=False)
        fig.draw_without_rendering()
        box = legend.get_window_extent()
        if ncols == 1 or (box.x0 >= 0.0 and box.x1 <= fig.bbox.width):
            return
        legend.remove()


def encounter_plane_figure(data: ReportData) -> Figure:
    """One encounter-plane panel per pass of :attr:`ReportData.encounters` (at most
    :data:`ENCOUNTER_COLUMNS` a row): the miss point and its 1/2/3-sigma covariance ellipses before
    (dashed) and after (solid), the hard-body disc at the origin (the protected object), and a zoom
    beside the plane when the disc is tiny."""
    pairs = data.encounters
    if not pairs:
        fig = Figure(figsize=(6.0, 1.5), dpi=DPI)
        fig.text(0.5, 0.5, f"No approach within {data.environment.gate:g} m: no encounter plane to show.",
                 ha="center", va="center")
        return fig
    cols = min(ENCOUNTER_COLUMNS, len(pairs))
    rows = -(-len(pairs) // cols)
    fig = Figure(figsize=(5.8 * cols, 3.5 * rows + 0.7), dpi=DPI, layout="constrained")
    panels = fig.subfigures(rows, cols, squeeze=False).ravel()
    for panel, pair in zip(panels, pairs, strict=False):
        _encounter_panel(panel, pair, data)
    handles = [Line2D([], [], marker="o", mec=BEFORE["color"], mfc="white", lw=1.1, **BEFORE,
                      label=f"without maneuver: miss point, 1/2/3{SIGMA}"),
               Patch(color=HARD_BODY, alpha=0.55, label="hard-body disc (to scale)")]
    if data.plan is not None:
        handles.insert(1, Line2D([], [], marker="o", mec=AFTER["color"], mfc=AFTER["color"], lw=1.1, **AFTER,
                                 label=f"with the plan: miss point, 1/2/3{SIGMA}"))
    if any(ax.get_label() == "hard-body zoom" for ax in fig.get_axes()):
        handles.append(Line2D([], [], ls=":", lw=0.8, color="0.25", label="zoomed square"))
    _legend_within(fig, handles)
    return fig


def encounter_figure(data: ReportData) -> bytes:
    """:func:`encounter_plane_figure` as PNG."""
    return _png(encounter_plane_figure(data))


# ----------------------------------------------------------------------------- trade space

def trade_space_figure(data: ReportData) -> bytes:
    """log10 total Pc of one along-track burn over burn epoch x dv, the Pc threshold contour, the
    no-maneuver line dv = 0 and the plan's burns (their epoch and along-track component)."""
    trade = data.trade
    x = _hours(data, trade.epoch_mjd2000)
    y = trade.dv_t_mps
    log_pc = np.log10(np.maximum(trade.total_pc, 1e-30)).T  # (D, E); NaN (an escape burn) stays NaN
    low, high = float(np.nanmin(log_pc)), float(np.nanmax(log_pc))
    vmin = max(low, -12.0)
    fig = Figure(figsize=(9.0, 5.2), layout="constrained")
    ax = fig.subplots()
    if x.size == 1:  # a maneuver window of one instant: one column, given a width to be drawn
        x, log_pc = x[0] + np.array([-0.02, 0.02]), np.repeat(log_pc, 2, axis=1)
    mesh = ax.pcolormesh(x, y, log_pc, shading="nearest", cmap="viridis", vmin=vmin, vmax=max(high, vmin))
    fig.colorbar(mesh, ax=ax, label="log10 total Pc" + (" (clipped at -12)" if low < -12.0 else ""))
    handles = []
    thr = trade.pc_threshold
    if thr is not None and low < np.log10(thr) < high:
        ax.contour(x, y, log_pc, levels=[np.log10(thr)], colors="white", linewidths=1.6, linestyles="solid")
        handles.append(Line2D([], [], color="white", lw=1.6, label=f"total Pc = threshold {thr:g}"))
    ax.axhline(0.0, color="white", lw=0.6, ls=":")
    if data.plan is not None:
        ax.plot(_burn_hours(data), [i.dv_rtn_mps[1] for i in data.plan.impulses], "*", ms=15, mfc=HARD_BODY,
                mec="white", zorder=5)
        handles.append(Line2D([], [], ls="", marker="*", ms=12, mfc=HARD_BODY, mec="white",
                              label="the plan's burn (epoch, along-track dv)"))
    if handles:
        legend = ax.legend(handles=handles, loc="upper left", fontsize="small", facecolor="0.3", framealpha=0.85)
        for label in legend.get_texts():
            label.set_color("white")
    ax.set_xlabel("burn epoch, " + _start_label(data))
    ax.set_ylabel("along-track dv (m/s)")
    first = trade.danger_tca_mjd2000
    until = (f"the first dangerous TCA ({mjd2000_to_iso(first[0], 0)})"
             if first.size and first[0] > trade.epoch_mjd2000[0] else "the end of the maneuver window")
    ax.set_title(f"Total Pc of one along-track burn ({trade.epoch_mjd2000.size} epochs {TIMES} {y.size} dv), "
                 f"burns up to {until}",
                 fontsize="medium")
    return _png(fig)


# ----------------------------------------------------------------------------- reward

def reward_figure(data: ReportData) -> bytes:
    """The reward's component scores before and after as horizontal bars (symmetric-log axis);
    a score of -1 is a component at its threshold, below -1 it is over."""
    thresholds = data.environment.situation.requirements.thresholds
    names = list(data.before.reward_components)
    cases = [("without maneuver", data.before, BEFORE["color"])]
    if data.after is not None:
        cases.append(("with the plan", data.after, AFTER["color"]))
    fig = Figure(figsize=(9.0, 0.3 * len(names) * len(cases) + 1.8), layout="constrained")
    ax = fig.subplots()
    height = 0.8 / len(cases)
    positions = np.arange(len(names))
    for j, (label, outcome, colour) in enumerate(cases):
        scores = np.array([outcome.reward_components[n] for n in names])
        where = positions - 0.4 + height * (j + 0.5)
        ax.barh(where, scores, height=height * 0.92, color=colour, label=f"{label} (reward {outcome.reward:.4g})")
        for y, s in zip(where, scores, strict=True):
            if s != 0:
                ax.text(s, y, f" {s:.3g} ", va="center", ha="right" if s < 0 else "left", fontsize="x-small")
    ax.axvline(-1.0, color=HARD_BODY, ls="--", lw=1.2, label="at the threshold (score -1)")
    ax.axvline(0.0, color="0.2", lw=0.8)
    ax.set_xscale("symlog", linthresh=1.0)
    low = np.nanmin([o.reward_components[n] for n in names for _, o, _ in cases])
    ax.set_xlim(min(-3.0, low * 3.0), 0.5)
    ax.set_yticks(positions, [_component_label(n, thresholds) for n in names], fontsize="small")
    ax.invert_yaxis()
    ax.set_xlabel("score (0 best; -1 at the threshold; symmetric log scale)")
    ax.legend(loc="lower left", fontsize="small")
    ax.grid(axis="x", alpha=0.3)
    ax.set_title("Reward components", fontsize="medium")
    return _png(fig)


def _component_label(name: str, thresholds) -> str:
    if name not in thresholds:  # a custom reward's own component
        return name
    return f"{name}\n(no threshold)" if thresholds[name] is None else f"{name}\n(threshold {thresholds[name]:g})"


#: file stem -> figure function, in the report's order
FIGURES = {
    "distances": distance_figure,
    "encounter_planes": encounter_figure,
    "trade_space": trade_space_figure,
    "reward": reward_figure,
}
