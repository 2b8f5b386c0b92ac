"""Engine behaviour beyond geometry: kink minima, restrictions, batches, determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spacenav.collision import pc_2d, project_to_encounter_plane
from spacenav.core import frames
from spacenav.engine import Environment, PlanBatch
from spacenav.io.scenario import read_scenario
from spacenav.model import Impulse, ManeuverPlan, SpaceObject, Uncertainty

from .test_tca_bruteforce import MU, START, Trajectory, crossing, kink_burn, protected, situation, state_at

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sun_synchronous_covariance.toml"
DAY = 86400.0


def test_kink_minimum_pc_uses_the_actual_closest_distance():
    """A burn during a slow pass that pushes the protected object away makes the burn
    epoch the closest point. Its Pc must be that of the actual distance there, not the
    near-zero miss a projection along the post-burn relative velocity would give."""
    prot, s0 = protected()
    slow = crossing("SLOW", s0, 50000.0, offset_rtn=(300.0, 150.0, 0.0), theta=1e-3)
    sit = situation(prot, [slow], 1.0, 10e3)
    t_min, plan = kink_burn(prot, s0, slow)
    p_burn = state_at(s0, t_min - 3.0)
    o_burn = Trajectory.of(slow, START, MU).states(np.array([t_min - 3.0]))[0]
    dr = o_burn[:3] - p_burn[:3]
    env = Environment(sit)
    nominal, burned = env.evaluate([ManeuverPlan(), plan])
    kink = [c for c in burned.conjunctions if c.kind == "impulse"]
    assert len(kink) == 1
    k = kink[0]
    near = next(c for c in nominal.conjunctions if abs(c.tca_mjd2000 - k.tca_mjd2000) < 0.01)
    assert k.miss_distance_m > near.miss_distance_m  # the burn moved it away ...
    assert k.pc < near.pc  # ... so the risk of that pass must drop
    # and it is the Pc of a pass at the actual distance, perpendicular to the line of sight
    cov = 2 * 50.0**2 * np.eye(3)
    perp = np.cross(dr, [0.0, 0.0, 1.0])
    miss2, _cov2 = project_to_encounter_plane(dr, perp, cov)
    assert np.linalg.norm(miss2) == pytest.approx(np.linalg.norm(dr), rel=1e-12)
    hbr = env.hard_body_radius_m[0]
    assert k.pc == pytest.approx(pc_2d(np.array([k.miss_distance_m, 0.0]), np.eye(2) * cov[0, 0], hbr), rel=1e-6)


def test_restrictions_are_reported_not_fatal():
    sit = read_scenario(EXAMPLE)  # max 2 m/s per impulse, budget 3 m/s, window to 9500.9
    env = Environment(sit)
    plans = [
        ManeuverPlan((Impulse(9500.1, (0.0, 0.5, 0.0)),)),
        ManeuverPlan((Impulse(9500.1, (0.0, 2.5, 0.0)),)),
        ManeuverPlan((Impulse(9500.1, (0.0, 1.8, 0.0)), Impulse(9500.2, (0.0, -1.8, 0.0)))),
        ManeuverPlan((Impulse(9500.95, (0.0, 0.1, 0.0)),)),
    ]
    out = env.evaluate(plans)
    assert out[0].violations == ()
    assert [v.code for v in out[1].violations] == ["max_dv"] and "maximum" in out[1].violations[0].message
    assert [v.code for v in out[2].violations] == ["budget"] and out[2].breaks("budget")
    assert [v.code for v in out[3].violations] == ["window"] and not out[3].breaks("budget")
    assert out[1].to_json_dict()["violations"] == [{"code": "max_dv", "message": out[1].violations[0].message}]


def test_batch_equals_one_by_one_and_is_deterministic():
    sit = read_scenario(EXAMPLE)
    env = Environment(sit)
    rng = np.random.default_rng(5)
    epochs = np.sort(rng.uniform(sit.start_mjd2000, sit.end_mjd2000, (40, 2)), axis=1)
    batch = PlanBatch(epochs, rng.normal(0, 0.5, (40, 2, 3)))
    a = env.evaluate(batch)
    b = Environment(sit).evaluate(batch)
    np.testing.assert_array_equal(a.reward, b.reward)
    for i in (0, 7, 39):
        single = env.evaluate(batch.plan(i))[0]
        assert single.total_pc == pytest.approx(a.total_pc[i], rel=1e-12, abs=1e-300)
        assert [c.object for c in single.conjunctions] == [c.object for c in a[i].conjunctions]


def test_no_maneuver_plan_has_zero_deviation_and_fuel():
    sit = read_scenario(EXAMPLE)
    out = Environment(sit).evaluate(ManeuverPlan())[0]
    assert out.fuel_mps == 0.0
    assert all(abs(v) < 1e-9 for v in out.deviations.values())


def test_in_track_burn_deviation_matches_vis_viva():
    """A small along-track burn changes a by 2 a^2 v dv / mu (vis-viva, to first order)."""
    sit = read_scenario(EXAMPLE)
    env = Environment(sit)
    dv = 0.1
    out = env.evaluate(ManeuverPlan((Impulse(9500.3, (0.0, dv, 0.0)),)))[0]
    state = env.protected_states(None, np.array([0.3 * DAY]))[0]
    r = np.linalg.norm(state[:3])
    v = np.linalg.norm(state[3:])
    a = 1.0 / (2.0 / r - v * v / MU)
    t_hat = frames.rtn_basis(state[:3], state[3:])[1]
    v_t = state[3:] @ t_hat
    assert out.deviations["a"] == pytest.approx(2 * a * a * v_t * dv / MU, rel=1e-3)


def test_large_batches_are_chunked_without_changing_results(monkeypatch):
    import spacenav.engine.environment as environment

    sit = read_scenario(EXAMPLE)
    env = Environment(sit)
    rng = np.random.default_rng(11)
    batch = PlanBatch(rng.uniform(sit.start_mjd2000, sit.end_mjd2000, (25, 1)), rng.normal(0, 0.5, (25, 1, 3)))
    whole = env.evaluate(batch)
    monkeypatch.setattr(environment, "MAX_PLANS_PER_CALL", 7)
    chunked = env.evaluate(batch)
    np.testing.assert_array_equal(chunked.reward, whole.reward)
    np.testing.assert_array_equal(chunked.approach_plan, whole.approach_plan)
    np.testing.assert_array_equal(chunked.approach_tca_s, whole.approach_tca_s)
    assert chunked[24].conjunctions == whole[24].conjunctions


def test_the_two_body_fast_path_is_the_propagator_path():
    """With a two-body protected orbit the maneuvered screening examines only the grid steps a
    burn can reach (spacenav.core.distance_minima.screen_reachable) and the TCAs are refined in one
    compiled loop (spacenav.core.tca): the outcome is the propagator path's, the same approaches
    with TCAs within 1e-9 s and rewards within 1e-9 relative (tiny Pc within 1e-6), burns at one
    epoch, zero burns, large burns and an escape burn included."""
    sit = read_scenario(EXAMPLE)
    env = Environment(sit)
    rng = np.random.default_rng(5)
    epochs = np.sort(rng.uniform(sit.start_mjd2000, sit.end_mjd2000, (60, 3)), axis=1)
    epochs[:4, 1] = epochs[:4, 0]
    dv = rng.normal(0, 0.5, (60, 3, 3))
    dv[4:8, 0] = 0.0
    dv[8, 1] = [0.0, 4000.0, 0.0]
    dv[9:20] *= 40.0  # tens of m/s: the reach bound must still hold
    batch = PlanBatch(epochs, dv)
    assert env.propagator.protected_two_body and env.propagator.objects_two_body
    fast = env.evaluate(batch)
    env.propagator.protected_two_body = env.propagator.objects_two_body = False
    generic = env.evaluate(batch)
    np.testing.assert_array_equal(fast.approach_plan, generic.approach_plan)
    np.testing.assert_array_equal(fast.approach_object, generic.approach_object)
    np.testing.assert_allclose(fast.approach_tca_s, generic.approach_tca_s, rtol=0, atol=1e-9)
    # a Pc of 1e-120 moves 5e-8 relative for a 1e-10 change of its miss in sigmas
    np.testing.assert_allclose(fast.approach_pc, generic.approach_pc, rtol=1e-6, atol=1e-300)
    np.testing.assert_allclose(fast.reward, generic.reward, rtol=1e-9)
    assert np.isnan(fast.reward[8]) and np.isfinite(fast.reward[:8]).all()


def test_escape_burn_is_reported_not_a_silent_number():
    sit = read_scenario(EXAMPLE)
    out = Environment(sit).evaluate([ManeuverPlan((Impulse(9500.1, (0.0, 4000.0, 0.0)),)), ManeuverPlan()])
    escape = [v for v in out[0].violations if v.code == "escape"]
    assert out[0].breaks("escape") and "escape orbit" in escape[0].message
    assert np.isnan(out.reward[0]) and np.isfinite(out.reward[1])


def test_a_pass_moved_past_the_gate_stays_in_the_score():
    """The gate exploit (issue 13): with wide covariances a pass 2 km away still carries a real
    Pc. A plan that moves the miss distance just past the screening gate must not make that pass
    vanish from the score: it is followed on the maneuvered trajectory whatever its distance, and
    its Pc is the one a screen with a wider gate reports for the same plan."""

    prot, s0 = protected()
    wide = Uncertainty(sigma_rtn_m=(800.0, 2500.0, 800.0))
    prot = SpaceObject(prot.name, prot.epoch_mjd2000, prot.state, prot.radius_m, wide)
    t_c = 20000.0
    threat = crossing("THREAT", s0, t_c, offset_rtn=(150.0, 0.0, 0.0), theta=np.radians(120))
    threat = SpaceObject(threat.name, threat.epoch_mjd2000, threat.state, 8.0, wide)
    gate = 2000.0
    env = Environment(situation(prot, [threat], 0.5, gate))
    wider = Environment(situation(prot, [threat], 0.5, 50e3))
    burn = START + (t_c - 0.5 * 5828.5) / DAY  # half an orbit before the pass

    def plan(dv):
        return ManeuverPlan((Impulse(burn, (dv, 0.0, 0.0)),))

    def the_pass(outcome):
        (c,) = [c for c in outcome.conjunctions if abs(c.tca_mjd2000 - (START + t_c / DAY)) * DAY < 600.0]
        return c

    lo, hi = 0.0, 2.0  # radial dv that puts the miss 20 m past the gate (bisection)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if the_pass(wider.evaluate(plan(mid))[0]).miss_distance_m < gate + 20.0 else (lo, mid)
    exploit = plan(hi)
    ours, reference = the_pass(env.evaluate(exploit)[0]), the_pass(wider.evaluate(exploit)[0])
    assert gate < ours.miss_distance_m < gate + 25.0
    assert ours.pc > 1e-5  # a real risk: before the fix this pass was dropped and the total read 0
    assert env.evaluate(exploit)[0].total_pc >= ours.pc
    assert ours.pc == pytest.approx(reference.pc, rel=1e-9)
    assert ours.tca_mjd2000 == pytest.approx(reference.tca_mjd2000, abs=1e-9)
    assert ours.miss_distance_m == pytest.approx(reference.miss_distance_m, abs=1e-6)


def _approach_table(batch):
    order = np.lexsort((batch.approach_tca_s, batch.approach_object, batch.approach_plan))
    return {name: getattr(batch, name)[order] for name in ("approach_plan", "approach_object", "approach_tca_s",
                                                          "approach_miss_m", "approach_pc", "approach_kind")}


@pytest.mark.parametrize("propagator", ["numerical", "sgp4"])
def test_the_reachable_screening_finds_what_screening_every_step_finds(propagator, monkeypatch):
    """A propagator that is not two-body screens maneuvered trajectories only on the grid steps its
    burns can reach (the two-body deviation bound times its ``deviation_bound_scale``): the same
    approaches as screening every step (a scale so large that every step is reachable), for burns up
    to 1 m/s anywhere in the window."""
    import dataclasses

    from spacenav.catalog import load_catalog
    from spacenav.catalog_screening import screen as screen_catalog
    from spacenav.catalog_screening import situation_from_screen
    from spacenav.engine import environment
    from spacenav.generator import generate_situation

    if propagator == "numerical":
        sit = generate_situation(np.random.default_rng(5), 6, propagator="numerical")
    else:
        catalog = load_catalog(Path(__file__).parent / "data" / "catalog" / "celestrak_active_omm_2026-07-10.csv")
        index = catalog.index_of(46043)
        result = screen_catalog(catalog, index, float(catalog.epoch_mjd2000[index]), 1.0, threshold_m=10_000.0)
        sit = situation_from_screen(result, catalog)
        sit = dataclasses.replace(sit, objects=sit.objects[:8])
    env = Environment(sit)
    assert not env.propagator.protected_two_body
    rng = np.random.default_rng(2)
    lo, hi = sit.maneuver_window
    n = 40
    epochs = np.sort(rng.uniform(lo, hi, (n, 2)), axis=1)
    dv = rng.uniform(-1.0, 1.0, (n, 2, 3)) * rng.choice([0.01, 0.1, 1.0], (n, 1, 1))
    plans = PlanBatch(epochs, dv)
    pruned = _approach_table(env.evaluate(plans))
    monkeypatch.setattr(type(env.propagator), "deviation_bound_scale", 1e12)
    # and the screening grid with the propagator's full model (numerical: the higher-order terms
    # everywhere; the screening may leave out up to SCREENING_MODEL_SHARE of the margin)
    monkeypatch.setattr(environment, "SCREENING_MODEL_SHARE", 0.0)
    every = _approach_table(env.evaluate(plans))
    assert len(pruned["approach_plan"]) == len(every["approach_plan"]) > n
    for key in ("approach_plan", "approach_object", "approach_kind"):
        assert np.array_equal(pruned[key], every[key]), key
    assert np.allclose(pruned["approach_tca_s"], every["approach_tca_s"], rtol=0, atol=1e-6)
    # the same states up to rounding (the states are evaluated in other batches: micrometres)
    assert np.allclose(pruned["approach_miss_m"], every["approach_miss_m"], rtol=0, atol=1e-4)
    assert np.allclose(pruned["approach_pc"], every["approach_pc"], rtol=1e-7, atol=1e-300)
