"""Randomized stress test of the engine's close-approach search against the brute force.

    .venv/bin/python tools/stress_tca.py SEED COUNT

Draws COUNT random situations (LEO to MEO protected orbits, some eccentric; 1-5
objects, mostly near co-orbital slow encounters, some crossing, some eccentric;
0.1-1 day; gates of 20 or 50 km) with an unmaneuvered plan and three random plans
of 1-3 impulses (some placed within seconds of an encounter), and checks every
approach with tests/test_tca_bruteforce.check_against_brute_force (TCA 1 ms, miss
1 cm, none missed, none spurious). Prints failures and a summary line.
"""

from __future__ import annotations

import contextlib
import io
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import test_tca_bruteforce as T  # noqa: N812 (the tests module, short name)


def random_case(rng: np.random.Generator):
    a = rng.uniform(6700e3, 12000e3)
    e = rng.uniform(0, 0.3) if rng.random() < 0.3 else rng.uniform(0, 0.02)
    if a * (1 - e) < 6600e3:
        e = max(0.0, 1 - 6600e3 / a)
    prot, s0 = T.protected((a, e, rng.uniform(0, np.pi), rng.uniform(0, 2 * np.pi), rng.uniform(0, 2 * np.pi),
                            rng.uniform(0, 2 * np.pi)))
    dur = rng.uniform(0.1, 1.0) * T.DAY
    objs, t_conj = [], []
    for k in range(rng.integers(1, 6)):
        t_c = rng.uniform(-300, dur + 300)
        kw = {"offset_rtn": tuple(rng.normal(0, 15000, 3)), "gamma": rng.normal(0, 2e-4)}
        r = rng.random()
        if r < 0.1:
            kw.update(theta=rng.uniform(-np.pi, np.pi), speed_ratio=rng.uniform(0.95, 1.08))
        elif r < 0.95:
            kw.update(theta=rng.normal(0, 1e-3), speed_ratio=1 + rng.normal(0, 1e-4))
        else:
            kw.update(theta=rng.uniform(-np.pi, np.pi), a_e=(rng.uniform(7000e3, 15000e3), rng.uniform(0.05, 0.4)))
        try:
            objs.append(T.crossing(f"O{k}", s0, t_c, **kw))
            t_conj.append(t_c)
        except Exception:  # an unusable random geometry (e.g. a non-elliptic orbit): skip it
            continue
    sit = T.situation(prot, objs, dur / T.DAY, float(rng.choice([20e3, 50e3])))
    plans = [T.ManeuverPlan()]
    for _ in range(3):
        times = list(rng.uniform(0, dur, rng.integers(1, 4)))
        times += [t + rng.uniform(-3, 3) for t in t_conj if rng.random() < 0.5 and 0 < t < dur]
        times = sorted(min(max(t, 0.0), dur) for t in times)
        plans.append(T.ManeuverPlan(tuple(
            T.Impulse(T.tc(t), tuple(rng.normal(0, 1.0, 3) * rng.choice([0.1, 1, 5]))) for t in times)))
    return sit, plans


def main(seed: int, count: int) -> int:
    rng = np.random.default_rng(seed)
    fails = 0
    t0 = time.time()
    for it in range(count):
        sit, plans = random_case(rng)
        try:
            with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                T.check_against_brute_force(sit, plans)
        except AssertionError as err:
            fails += 1
            print(f"FAIL case {it}: {str(err).splitlines()[0][:200]}")
    print(f"seed {seed}: {count} situations x 4 plans, {fails} failures, {time.time() - t0:.0f} s")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]), int(sys.argv[2])))
