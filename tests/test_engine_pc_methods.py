"""The engine computes every Pc through spacenav.collision, whatever the method.

A generated situation of the paper's experiment (fast LEO crossings, 50 m / 300 m
sigmas) is evaluated with each registered method; the per-approach Pc must agree
with the same method called directly on the states the engine found, and with
``foster`` where the method is documented to (the 2D model holds for these fast
encounters, so the states methods agree with it too).
"""

from __future__ import annotations

import numpy as np
import pytest

from spacenav.collision import PC_METHODS, pc
from spacenav.engine import Environment
from spacenav.generator import generate_situation


@pytest.fixture(scope="module")
def situation():
    return generate_situation(np.random.default_rng(4), 4).with_model(pc_method="foster")


@pytest.fixture(scope="module")
def foster_outcome(situation):
    return Environment(situation).evaluate(None)[0]


@pytest.mark.parametrize("method", sorted(PC_METHODS))
def test_engine_uses_the_situations_method(situation, foster_outcome, method):
    outcome = Environment(situation.with_model(pc_method=method)).evaluate(None)[0]
    got = np.array([c.pc for c in outcome.conjunctions])
    ref = np.array([c.pc for c in foster_outcome.conjunctions])
    assert [c.tca_mjd2000 for c in outcome.conjunctions] == [c.tca_mjd2000 for c in foster_outcome.conjunctions]
    assert np.any(ref > 1e-6)
    entry = PC_METHODS[method]
    if method == "max":
        assert np.all(got >= ref * (1 - 1e-9))
    elif entry.inputs == "states":
        # fast encounters: the 2D model holds; Monte Carlo within 5 binomial sigmas, 3D within 1 %
        trials = 100_000
        sigma = np.sqrt(np.maximum(ref * (1 - ref), 1.0 / trials) / trials)
        tol = 5 * sigma if method == "monte-carlo" else 1e-2 * ref + 1e-12
        assert np.all(np.abs(got - ref) <= tol), (got, ref)
    else:
        accuracy = entry.accuracy if entry.accuracy is not None else 1e-12
        big = ref > 1e-12
        # the paper's sigmas (50 m, 300 m) against radii of ~1-55 m: outside the small-disc domain of
        # chan/chen-bai for the larger objects, so only their agreement order is checked here
        limit = accuracy if method in ("foster", "elrod") else 0.5
        assert np.all(np.abs(got[big] - ref[big]) <= limit * ref[big]), (method, got, ref)


def test_engine_pc_equals_the_direct_call(situation, foster_outcome):
    """The engine's Pc of an approach is spacenav.collision.pc on the states at TCA."""
    env = Environment(situation)
    checked = 0
    for conj in foster_outcome.conjunctions:
        if conj.kind != "tca":
            continue
        k = env.object_names.index(conj.object)
        t = np.array([(conj.tca_mjd2000 - situation.start_mjd2000) * 86400.0])
        p_state = env.protected_states(None, t)[0]
        o_state = env.propagator.object_states_at(np.array([k]), t)[0]
        unc_p = situation.protected.uncertainty
        unc_o = situation.objects[k].uncertainty
        cov_p = unc_p.position_covariance_eci(p_state[:3], p_state[3:])
        cov_o = unc_o.position_covariance_eci(o_state[:3], o_state[3:])
        hbr = env.hard_body_radius_m[k]
        direct = pc(p_state[:3], p_state[3:], cov_p, o_state[:3], o_state[3:], cov_o, hbr)
        assert direct == pytest.approx(conj.pc, rel=1e-6)
        checked += conj.pc > 1e-6
    assert checked >= 1


def test_encounter_planes_reproduce_each_pc(situation):
    """The encounter-plane picture (for plots) holds the Pc: foster on its miss, covariance and HBR
    gives the engine's Pc of each conjunction, before and after a maneuver, in shared axes."""
    from spacenav.collision import pc_2d
    from spacenav.model import Impulse, ManeuverPlan

    env = Environment(situation.with_model(pc_method="foster"))
    first = env.evaluate(None)[0].conjunctions[0]
    plan = ManeuverPlan((Impulse(first.tca_mjd2000 - 0.03, (0.0, 0.5, 0.0)),))
    batch = env.evaluate([ManeuverPlan(), plan])
    checked = 0
    for k in (0, 1):
        for e in env.encounter_planes(batch, k):
            assert e.conjunction.kind == "tca"
            assert np.linalg.norm(e.miss_m) == pytest.approx(e.conjunction.miss_distance_m, rel=1e-6, abs=1e-6)
            assert float(pc_2d(e.miss_m, e.covariance_m2, e.hbr_m)) == pytest.approx(e.conjunction.pc, rel=1e-9,
                                                                                       abs=1e-300)
            checked += 1
    assert checked >= 2
