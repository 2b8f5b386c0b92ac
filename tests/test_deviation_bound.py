"""The bound on how far a burn moves a two-body orbit (spacenav.core.impulsive.deviation_bound),
against exact deviations: two Kepler propagations, with and without the burn, sampled every
~15 s for a week. The engine's screening skips the grid steps this bound puts out of reach, so a
bound that fails would hide conjunctions (the brute-force tests of test_tca_bruteforce.py check
the screening as a whole)."""

from __future__ import annotations

import numpy as np

from spacenav.core import frames, impulsive, kepler

MU = 3.986004418e14


def random_burns(rng: np.random.Generator, count: int):
    """(pre, post) states (count, 6): LEO to GEO, e < 0.55, burns 1 mm/s to 50 m/s in any
    direction."""
    pre, post = [], []
    while len(pre) < count:
        a = rng.uniform(6.6e6, 4.3e7) if rng.random() < 0.2 else rng.uniform(6.6e6, 8.0e6)
        e = rng.choice([0.0, 1e-3, 1e-2, 0.1, 0.3, 0.55]) * rng.random()
        if a * (1.0 - e) < 6.5e6:
            continue
        el = np.array([[a, e, rng.uniform(0, np.pi), *rng.uniform(0, 2 * np.pi, 3)]])
        r, v = (x[0] for x in kepler.elements_to_rv(el, MU))
        dv = rng.normal(size=3)
        dv *= 10 ** rng.uniform(-3, 1.7) / np.linalg.norm(dv)
        s0 = np.concatenate([r, v])
        s1 = s0.copy()
        s1[3:] += frames.rtn_to_eci(dv, r, v)
        pre.append(s0)
        post.append(s1)
    return np.array(pre), np.array(post)


def test_the_bound_holds_for_a_week_and_is_not_vacuous():
    pre, post = random_burns(np.random.default_rng(11), 300)
    t = np.linspace(0.0, 7 * 86400.0, 40001)
    times = np.broadcast_to(t, (len(pre), t.size))
    deviation = np.linalg.norm(kepler.propagate(post, times, MU)[..., :3] - kepler.propagate(pre, times, MU)[..., :3],
                               axis=-1)
    bound = impulsive.deviation_bound(pre, post, times, MU)
    ratio = deviation / bound
    print(f"largest deviation / bound {ratio.max():.3f}, median of each burn's largest {np.median(ratio.max(1)):.3f}")
    assert np.all(deviation <= bound)
    assert np.median(ratio.max(axis=1)) > 0.3  # tight enough to prune with


def test_no_bound_for_escape_or_very_eccentric_orbits():
    r = np.array([7.0e6, 0.0, 0.0])
    v = np.array([0.0, 7546.0, 0.0])
    pre = np.concatenate([r, v])
    escape = pre.copy()
    escape[4] += 4000.0
    eccentric = pre.copy()
    eccentric[4] *= 1.3  # e ~ 0.69
    bound = impulsive.deviation_bound(np.stack([pre, pre]), np.stack([escape, eccentric]), np.ones((2, 1)), MU)
    assert np.all(np.isinf(bound))
