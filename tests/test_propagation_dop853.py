"""Two-body kernels against an independent numerical integrator (scipy DOP853).

The reference integrates point-mass two-body motion with scipy's 8th-order
Dormand-Prince integrator at rtol 1e-13 and atol 1e-7 m (1e-10 m/s). Its own
convergence is checked: a tighter run (rtol 3e-14) differs from it by well under
1 mm, and less than a looser one (rtol 1e-12) does, so "agrees with DOP853 to
1 mm" is meaningful.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from spacenav.core import kepler

MU = 3.986004418e14
DAY = 86400.0

#: name -> (a m, e, i, raan, argp, M) rad
ORBITS = {
    "leo_near_circular": (7000e3, 0.001, 0.9, 0.4, 1.1, 2.0),
    "eccentric_e0.2": (9000e3, 0.2, 1.2, 2.1, 4.0, 0.3),
    "molniya_e0.7": (26600e3, 0.7, 1.1065, 5.0, 4.71, 0.0),  # perigee 7980 km
    "retrograde_i2.5": (7200e3, 0.01, 2.5, 3.3, 0.7, 5.9),
    "circular_equatorial": (6900e3, 0.0, 0.0, 0.0, 0.0, 1.0),
}

#: Output times: every 10 minutes over one day, plus the end.
T_OUT = np.append(np.arange(0.0, DAY, 600.0), DAY)


def _rhs(_t, y, mu=MU):
    r = y[:3]
    rn = np.sqrt(r @ r)
    return np.concatenate([y[3:], -mu * r / rn**3])


def _dop853(state0, t_eval, rtol=1e-13, atol_pos=1e-7):
    atol = np.array([atol_pos] * 3 + [atol_pos * 1e-3] * 3)
    t_eval = np.asarray(t_eval, dtype=float)
    sol = solve_ivp(_rhs, (0.0, float(t_eval[-1])), state0, method="DOP853", rtol=rtol, atol=atol,
                    t_eval=t_eval)
    assert sol.success, sol.message
    return sol.y.T


@pytest.fixture(scope="module")
def reference():
    """DOP853 trajectories of every orbit at three tolerances (module cache, the costly part).

    name -> (state0, rtol 1e-13 [the reference], rtol 1e-12, rtol 3e-14 [scipy's floor is 2.2e-14]).
    """
    out = {}
    for name, el in ORBITS.items():
        r, v = kepler.elements_to_rv(np.array(el), MU)
        s0 = np.concatenate([r, v])
        out[name] = (s0, _dop853(s0, T_OUT), _dop853(s0, T_OUT, rtol=1e-12, atol_pos=1e-6),
                     _dop853(s0, T_OUT, rtol=3e-14, atol_pos=1e-8))
    return out


def _max_pos_diff(x, y):
    return float(np.linalg.norm(x[:, :3] - y[:, :3], axis=1).max())


def test_dop853_reference_is_converged(reference):
    """The rtol 1e-13 reference is within 0.3 mm of a tighter run, and tightening converges
    (the 1e-12 -> 1e-13 change is larger), so a 1 mm comparison against it is meaningful."""
    for name, (_s0, ref, looser, tighter) in reference.items():
        err_ref = _max_pos_diff(ref, tighter)
        err_loose = _max_pos_diff(looser, ref)
        assert err_ref < 3e-4, f"{name}: DOP853 rtol 1e-13 vs 3e-14 differ by {err_ref:.3e} m"
        assert err_ref < err_loose, f"{name}: not converging ({err_loose:.3e} -> {err_ref:.3e} m)"


def test_reference_conserves_energy_and_momentum(reference):
    def energy(s):
        return 0.5 * np.sum(s[..., 3:] ** 2, axis=-1) - MU / np.linalg.norm(s[..., :3], axis=-1)

    for name, (s0, ref, _, _) in reference.items():
        assert np.abs(energy(ref) / energy(s0) - 1).max() < 1e-11, name
        h0 = np.cross(s0[:3], s0[3:])
        h = np.cross(ref[:, :3], ref[:, 3:])
        assert np.linalg.norm(h - h0, axis=1).max() / np.linalg.norm(h0) < 1e-11, name


@pytest.mark.parametrize("name", list(ORBITS))
def test_propagate_matches_dop853_over_one_day(reference, name):
    s0, ref, _, tighter = reference[name]
    ours = kepler.propagate(s0[None], T_OUT[None], MU)[0]
    pos_err = np.linalg.norm(ours[:, :3] - ref[:, :3], axis=1)
    vel_err = np.linalg.norm(ours[:, 3:] - ref[:, 3:], axis=1)
    assert pos_err.max() < 1e-3, f"{name}: max position error {pos_err.max():.3e} m"
    assert vel_err.max() < 1e-6, f"{name}: max velocity error {vel_err.max():.3e} m/s"
    # Closed form vs the tightest integration: far inside the 1 mm claim.
    assert _max_pos_diff(ours, tighter) < 1e-4, f"{name}: {_max_pos_diff(ours, tighter):.3e} m vs rtol 3e-14"


def test_propagate_batch_equals_single_and_any_time_order(reference):
    names = list(ORBITS)
    states = np.array([reference[n][0] for n in names])
    rng = np.random.default_rng(7)
    perm = rng.permutation(T_OUT.size)
    batch = kepler.propagate(states, np.broadcast_to(T_OUT[perm], (len(names), T_OUT.size)), MU)
    for b, name in enumerate(names):
        fine = reference[name][1]
        err = np.linalg.norm(batch[b, :, :3] - fine[perm, :3], axis=1).max()
        assert err < 1e-3, f"{name}: shuffled-time batch error {err:.3e} m"


@pytest.mark.parametrize("name", list(ORBITS))
def test_propagate_backwards_returns_to_start(reference, name):
    s0, fine, _, _ = reference[name]
    end = kepler.propagate(s0[None], np.array([[DAY]]), MU)[0, 0]
    # Back from the end to every output time (negative dt), compared with the forward reference.
    back = kepler.propagate(end[None], (T_OUT - DAY)[None], MU)[0]
    assert np.linalg.norm(back[0, :3] - s0[:3]) < 1e-3
    assert np.linalg.norm(back[0, 3:] - s0[3:]) < 1e-6
    assert np.linalg.norm(back[:, :3] - fine[:, :3], axis=1).max() < 2e-3


def test_negative_dt_matches_dop853_backwards():
    s0 = np.concatenate(kepler.elements_to_rv(np.array(ORBITS["eccentric_e0.2"]), MU))
    t = -np.linspace(0.0, DAY / 4, 37)
    sol = solve_ivp(_rhs, (0.0, t[-1]), s0, method="DOP853", rtol=1e-13,
                    atol=np.array([1e-7] * 3 + [1e-10] * 3), t_eval=t)
    ours = kepler.propagate(s0[None], t[None], MU)[0]
    assert np.linalg.norm(ours[:, :3] - sol.y.T[:, :3], axis=1).max() < 1e-3


def test_non_elliptic_state_gives_nan():
    r = np.array([7000e3, 0.0, 0.0])
    v = np.array([0.0, 1.01 * np.sqrt(2 * MU / 7000e3), 0.0])
    out = kepler.propagate(np.concatenate([r, v])[None], np.array([[0.0, 60.0]]), MU)
    assert np.isnan(out).all()


# ----------------------------------------------------------------------------- Kepler's equation

def test_solve_kepler_residual():
    rng = np.random.default_rng(1)
    m = rng.uniform(-40.0, 40.0, 20000)
    e = np.concatenate([rng.uniform(0.0, 0.99, 19990), [0.0, 0.5, 0.9, 0.95, 0.99, 0.999, 0.0, 0.3, 0.7, 0.999]])
    m[-10:] = [0.0, np.pi, -np.pi, 1e-9, -1e-9, 2 * np.pi, 1e3, -1e3, 3.0, 0.01]
    ecc_anomaly = kepler.solve_kepler(m, e)
    residual = ecc_anomaly - e * np.sin(ecc_anomaly) - m
    assert np.all(np.isfinite(ecc_anomaly))
    assert np.abs(residual).max() < 1e-12 * max(1.0, np.abs(m).max())
    # E - M = e sin E is bounded by e: the solution is the branch near M, not another revolution.
    assert np.all(np.abs(ecc_anomaly - m) <= e + 1e-12)


# ----------------------------------------------------------------------------- elements <-> r, v

def _angle_diff(a, b):
    return np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi)


@pytest.mark.parametrize("name", [n for n in ORBITS if n != "circular_equatorial"])
def test_elements_round_trip(name):
    el = np.array(ORBITS[name])
    r, v = kepler.elements_to_rv(el, MU)
    back = kepler.rv_to_elements(r, v, MU)
    assert back[0] == pytest.approx(el[0], rel=1e-12)
    assert back[1] == pytest.approx(el[1], abs=1e-12)
    assert _angle_diff(back[2:], el[2:]).max() < 1e-9
    # Physical check independent of angle conventions: same r, v again.
    r2, v2 = kepler.elements_to_rv(back, MU)
    assert np.linalg.norm(r2 - r) < 1e-6 and np.linalg.norm(v2 - v) < 1e-9


def test_elements_round_trip_batch_random():
    rng = np.random.default_rng(3)
    n = 500
    el = np.column_stack([
        rng.uniform(6700e3, 42000e3, n), rng.uniform(1e-4, 0.8, n), rng.uniform(0.01, np.pi - 0.01, n),
        rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n),
    ])
    r, v = kepler.elements_to_rv(el, MU)
    back = kepler.rv_to_elements(r, v, MU)
    assert np.abs(back[:, 0] / el[:, 0] - 1).max() < 1e-11
    assert np.abs(back[:, 1] - el[:, 1]).max() < 1e-10
    assert _angle_diff(back[:, 2:], el[:, 2:]).max() < 1e-7
    r2, v2 = kepler.elements_to_rv(back, MU)
    assert np.linalg.norm(r2 - r, axis=1).max() < 1e-5
    assert np.linalg.norm(v2 - v, axis=1).max() < 1e-8


def test_circular_equatorial_conventions():
    el = np.array(ORBITS["circular_equatorial"])
    r, v = kepler.elements_to_rv(el, MU)
    back = kepler.rv_to_elements(r, v, MU)
    assert back[0] == pytest.approx(el[0], rel=1e-12)
    assert back[1] < 1e-12 and back[2] < 1e-12
    # raan = argp = 0 by convention, so M carries the true longitude.
    assert back[3] == 0.0 and back[4] == 0.0
    assert _angle_diff(back[5], np.arctan2(r[1], r[0])) < 1e-12
    r2, v2 = kepler.elements_to_rv(back, MU)
    assert np.linalg.norm(r2 - r) < 1e-6 and np.linalg.norm(v2 - v) < 1e-9


def test_inclination_above_pi_round_trips_to_the_same_orbit():
    """i = 3.42 rad (as in the original's files) is the orbit i' = 2 pi - i, raan + pi, argp + pi."""
    el = np.array([7715189.3663724195, 0.0018082901282149317, 3.42, 2.661901610522322, 4.058272401214204,
                   2.749441536415439])
    r, v = kepler.elements_to_rv(el, MU)
    back = kepler.rv_to_elements(r, v, MU)
    assert 0.0 <= back[2] <= np.pi
    assert back[2] == pytest.approx(2 * np.pi - 3.42, abs=1e-12)
    assert _angle_diff(back[3], el[3] + np.pi) < 1e-9
    assert _angle_diff(back[4], el[4] + np.pi) < 1e-9
    assert _angle_diff(back[5], el[5]) < 1e-9
    assert back[0] == pytest.approx(el[0], rel=1e-12) and back[1] == pytest.approx(el[1], rel=1e-9)
    r2, v2 = kepler.elements_to_rv(back, MU)
    assert np.linalg.norm(r2 - r) < 1e-6 and np.linalg.norm(v2 - v) < 1e-9
    # Angular momentum points to the southern hemisphere-ish retrograde side: cos i' = h_z / |h| < 0.
    h = np.cross(r, v)
    assert h[2] / np.linalg.norm(h) == pytest.approx(np.cos(3.42), abs=1e-12)


def test_rv_to_elements_against_curtis_example_4_3():
    """Curtis, *Orbital Mechanics for Engineering Students*, Example 4.3 (mu = 398600 km^3/s^2):
    r = (-6045, -3490, 2500) km, v = (-3.457, 6.618, 2.533) km/s -> a = 8788 km, e = 0.1712,
    i = 153.2 deg, raan = 255.3 deg, argp = 20.07 deg, true anomaly 28.45 deg (printed digits)."""
    el = kepler.rv_to_elements(np.array([-6045e3, -3490e3, 2500e3]), np.array([-3457.0, 6618.0, 2533.0]), 398600e9)
    assert el[0] == pytest.approx(8788e3, abs=0.5e3)
    assert el[1] == pytest.approx(0.1712, abs=0.5e-4)
    assert np.all(np.abs(np.degrees(el[2:5]) - [153.2, 255.3, 20.07]) <= [0.05, 0.05, 0.005])
    ecc_anomaly = kepler.solve_kepler(el[5], el[1])
    nu = 2 * np.arctan(np.sqrt((1 + el[1]) / (1 - el[1])) * np.tan(ecc_anomaly / 2))
    assert np.degrees(nu) == pytest.approx(28.45, abs=0.005)


def test_rv_to_elements_shapes_and_escape_orbits():
    """Any leading shape (and r, v broadcast together); an escape state gives NaN a and M but its
    plane (i, raan) as for any state."""
    el = np.array(ORBITS["eccentric_e0.2"])
    r, v = kepler.elements_to_rv(el, MU)
    grid = kepler.rv_to_elements(np.broadcast_to(r, (2, 3, 3)), v, MU)
    assert grid.shape == (2, 3, 6) and np.allclose(grid, kepler.rv_to_elements(r, v, MU), rtol=0, atol=0)
    escape = kepler.rv_to_elements(r, 1.5 * v * np.sqrt(2.0), MU)
    assert np.isnan(escape[0]) and np.isnan(escape[5]) and escape[1] > 1.0
    assert escape[2] == pytest.approx(kepler.rv_to_elements(r, v, MU)[2], abs=1e-12)
