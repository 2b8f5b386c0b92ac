"""What the web views draw: trajectories, burns, conjunctions and distances of one plan.

:func:`build_view` samples a situation with and without a plan, all from the engine
(:meth:`Environment.protected_states`, the propagator's object states,
:meth:`Environment.relative_distances`, :meth:`Environment.evaluate` and
:meth:`Environment.encounter_planes`); nothing is recomputed here.

Times are seconds from the situation start: ``VIEW_SAMPLES`` evenly spaced instants over the
interval plus every burn epoch and every TCA (with and without the plan), so the distance
curves reach each conjunction's miss distance and the 3D view can mark the satellite at TCA.
Positions are ECI (EME2000) in km, rounded to 0.1 m; distances in m, rounded to 0.1 m;
conjunction values and encounter planes are not rounded.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..engine import Environment, OutcomeBatch
from ..model import ManeuverPlan

#: Evenly spaced samples over the interval (burns and TCAs are added to them).
VIEW_SAMPLES = 601


def _km(positions_m: np.ndarray) -> list:
    """(…, 3) positions in m as nested lists in km, rounded to 0.1 m."""
    return np.round(positions_m / 1e3, 4).tolist()


def conjunctions(env: Environment, batch: OutcomeBatch, plan: ManeuverPlan | None) -> list[dict[str, Any]]:
    """The close approaches of the one plan of ``batch`` (``plan``: the plan it was evaluated with, None
    for no maneuver): each with its danger flag, the protected position at TCA and, for true TCA minima
    (kind ``tca``), the encounter plane (miss vector and combined covariance in the radial-aligned
    axes of :meth:`Environment.encounter_planes`, hard-body radius)."""
    outcome = batch[0]
    rows = np.nonzero(batch.approach_plan == 0)[0]
    tca_s = batch.approach_tca_s[rows]
    positions = env.protected_states(plan, tca_s)[:, :3] if rows.size else np.zeros((0, 3))
    planes = {(p.conjunction.object, p.conjunction.tca_mjd2000): p for p in env.encounter_planes(batch, 0)}
    threshold = env.situation.danger_pc
    out = []
    for conj, t, position in zip(outcome.conjunctions, tca_s, positions, strict=True):
        plane = planes.get((conj.object, conj.tca_mjd2000))
        pc = conj.pc if np.isfinite(conj.pc) else None
        out.append({
            "object": conj.object,
            "tca_s": float(t),
            "tca_mjd2000": conj.tca_mjd2000,
            "miss_m": conj.miss_distance_m,
            "relative_speed_mps": conj.relative_speed_mps,
            "pc": pc,
            "dangerous": pc is not None and pc > threshold,
            "kind": conj.kind,
            "position_km": _km(position),
            "b_plane": None if plane is None else {
                "miss_m": [float(x) for x in plane.miss_m],
                "cov_m2": np.asarray(plane.covariance_m2, dtype=float).tolist(),
                "hbr_m": float(plane.hbr_m),
            },
        })
    return out


def build_view(env: Environment, plan: ManeuverPlan | None = None, *, nominal: OutcomeBatch | None = None,
               maneuvered: OutcomeBatch | None = None) -> dict[str, Any]:
    """The VIEW document of ``docs/web-api.md`` for ``plan`` (None or empty: no maneuver).

    ``nominal`` / ``maneuvered``: the batches of ``env.evaluate(None)`` / ``env.evaluate(plan)`` when
    the caller has them already (they are computed otherwise).
    """
    situation = env.situation
    plan = plan if plan is not None and plan.impulses else None
    nominal = nominal if nominal is not None else env.evaluate(None)
    if plan is not None:
        maneuvered = maneuvered if maneuvered is not None else env.evaluate(plan)
    burns_s = np.array([(imp.epoch_mjd2000 - situation.start_mjd2000) * SECONDS_PER_DAY
                        for imp in (plan.impulses if plan else ())])
    tcas_s = [nominal.approach_tca_s] + ([maneuvered.approach_tca_s] if plan else [])
    t = np.unique(np.concatenate([np.linspace(0.0, env.duration_s, VIEW_SAMPLES), burns_s, *tcas_s]))
    t = t[(t >= 0.0) & (t <= env.duration_s)]

    objects = env.propagator.object_states(t)
    distance_nominal = env.relative_distances(None, t)
    distance_plan = env.relative_distances(plan, t) if plan else None
    burn_positions = env.protected_states(plan, burns_s)[:, :3] if plan else np.zeros((0, 3))
    return {
        "name": situation.name,
        "start_mjd2000": situation.start_mjd2000,
        "duration_s": env.duration_s,
        "threshold_pc": situation.danger_pc,
        "times_s": t.tolist(),
        "protected": {
            "name": situation.protected.name,
            "nominal_km": _km(env.protected_states(None, t)[:, :3]),
            "maneuvered_km": _km(env.protected_states(plan, t)[:, :3]) if plan else None,
        },
        "objects": [{"name": name, "positions_km": _km(objects[k, :, :3])}
                    for k, name in enumerate(env.object_names)],
        "burns": [{"t_s": float(ts), "position_km": _km(position), "dv_rtn_mps": list(imp.dv_rtn_mps)}
                  for ts, position, imp in zip(burns_s, burn_positions, plan.impulses if plan else (), strict=True)],
        "conjunctions": conjunctions(env, maneuvered if plan else nominal, plan),
        "conjunctions_nominal": conjunctions(env, nominal, None),
        "distance": {
            "times_s": t.tolist(),
            "objects": [{"name": name,
                         "nominal_m": np.round(distance_nominal[k], 1).tolist(),
                         "maneuvered_m": np.round(distance_plan[k], 1).tolist() if plan else None}
                        for k, name in enumerate(env.object_names)],
        },
    }
