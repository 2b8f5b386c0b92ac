"""Situations to learn from: the paper's generator, and CDM-like ones.

:func:`cdm_like_situation` draws what a conjunction data message usually brings an operator: a
near-circular LEO satellite, one to three conjunctions with one secondary each, combined
covariances with the along-track sigma largest (as in the repository's CARA and Orekit CDMs:
radial 25-40 m, along-track 35-5,400 m, normal 40-700 m), hard-body radii of metres, and a
warning between half an orbit and a day and a half before the first TCA. It builds them as the
CDM path does (:func:`spacenav.io.cdm.situation_from_encounters`): the secondaries placed at
their TCAs, each counting only during its own pass, burns allowed from the situation's start to
one second before the first TCA, the paper's thresholds (no limit on a single impulse).

Distributions (per situation; U uniform, logU log-uniform):

- primary: altitude U(400, 900) km, e U(0, 0.003), inclination U(95, 100) deg (sun-synchronous)
  half the time else U(40, 100) deg, RAAN, argument of perigee and mean anomaly U(0, 360) deg;
- conjunctions: 1, 2 or 3 (probabilities 0.6, 0.3, 0.1); the first ``lead`` after the start,
  lead U(0.5 orbit, 1.5 days); the others U(0, 1) day after it;
- each: crossing angle U(10, 170) deg (a low-speed, near co-planar pass, 0.2-5 deg, one time in
  ten), the secondary's speed the primary's, miss logU(10, 1,500) m in a random direction of the
  encounter plane, combined sigmas R logU(10, 100) m, T logU(30, 5,000) m, N logU(10, 700) m,
  R-T correlation U(-0.5, 0.5), hard-body radius U(5, 20) m;
- drawn again until the unmaneuvered total Pc exceeds the Pc threshold (1e-4): a situation to
  plan for.
"""

from __future__ import annotations

import numpy as np

from ..constants import EARTH_EQUATORIAL_RADIUS_M, MU_EARTH, SECONDS_PER_DAY
from ..core import frames, kepler
from ..engine.environment import Environment
from ..generator import generate_situation
from ..io.cdm import Encounter, situation_from_encounters
from ..model import Situation

#: most draws of :func:`cdm_like_situation` before it gives up finding a dangerous one
MAX_DRAWS = 200
#: the situation kinds of the training mixture (:func:`draw_situation`)
KINDS = ("paper", "cdm-like")


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))


def _encounter(rng: np.random.Generator, name: str, tca_mjd2000: float, primary: np.ndarray) -> Encounter:
    """One CDM-like encounter of a secondary with the primary state ``primary`` (6,) at its TCA."""
    r, v = primary[:3], primary[3:]
    q = frames.rtn_basis(r, v)  # rows R, T, N
    co_planar = rng.uniform() < 0.1
    alpha = np.radians(rng.uniform(0.2, 5.0) if co_planar else rng.uniform(10.0, 170.0))
    speed = float(np.linalg.norm(v))
    v_secondary = speed * (np.cos(alpha) * q[1] + np.sin(alpha) * q[2] * rng.choice((-1.0, 1.0)))
    w = v_secondary - v
    w_hat = w / np.linalg.norm(w)
    e1 = np.cross(w_hat, q[0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(w_hat, e1)
    angle = rng.uniform(0.0, 2.0 * np.pi)
    miss = _log_uniform(rng, 10.0, 1500.0) * (np.cos(angle) * e1 + np.sin(angle) * e2)
    sigma = np.array([_log_uniform(rng, 10.0, 100.0), _log_uniform(rng, 30.0, 5000.0), _log_uniform(rng, 10.0, 700.0)])
    rho = rng.uniform(-0.5, 0.5)
    cov_rtn = np.diag(sigma**2)
    cov_rtn[0, 1] = cov_rtn[1, 0] = rho * sigma[0] * sigma[1]
    cov6 = np.zeros((6, 6))
    cov6[:3, :3] = q.T @ cov_rtn @ q
    cov6[3:, 3:] = q.T @ np.diag((sigma * 1e-3) ** 2) @ q  # a velocity part of ~1e-3 of the position's per s
    return Encounter(name, tca_mjd2000, r.copy(), v.copy(), r + miss, v_secondary, cov6, rng.uniform(5.0, 20.0))


def _cdm_like_draw(rng: np.random.Generator, start_mjd2000: float, name: str) -> Situation:
    inclination = rng.uniform(95.0, 100.0) if rng.uniform() < 0.5 else rng.uniform(40.0, 100.0)
    elements = np.array([EARTH_EQUATORIAL_RADIUS_M + rng.uniform(400e3, 900e3), rng.uniform(0.0, 0.003),
                         np.radians(inclination), *rng.uniform(0.0, 2.0 * np.pi, 3)])
    period_s = float(kepler.orbital_period(elements[0], MU_EARTH))
    lead_s = rng.uniform(0.5 * period_s, 1.5 * SECONDS_PER_DAY)
    count = int(rng.choice((1, 2, 3), p=(0.6, 0.3, 0.1)))
    offsets_s = np.concatenate([[0.0], np.sort(rng.uniform(0.0, SECONDS_PER_DAY, count - 1))])
    r0, v0 = kepler.elements_to_rv(elements, MU_EARTH)
    states = kepler.propagate(np.concatenate([r0, v0])[None], offsets_s[None], MU_EARTH)[0]
    first_tca = start_mjd2000 + lead_s / SECONDS_PER_DAY
    encounters = [_encounter(rng, f"SECONDARY{k}", first_tca + dt / SECONDS_PER_DAY, state)
                  for k, (dt, state) in enumerate(zip(offsets_s, states, strict=True))]
    situation = situation_from_encounters("PRIMARY", encounters, lead_days=lead_s / SECONDS_PER_DAY, name=name)
    return situation.with_requirements(maneuver_window_mjd2000=(situation.start_mjd2000,
                                                                first_tca - 1.0 / SECONDS_PER_DAY))


def cdm_like_situation(rng: np.random.Generator, *, start_mjd2000: float = 8000.0, name: str = "cdm-like") -> Situation:
    """A dangerous CDM-like situation (see the module's docstring); the same generator state gives
    the same situation."""
    for _ in range(MAX_DRAWS):
        situation = _cdm_like_draw(rng, start_mjd2000, name)
        if float(Environment(situation).evaluate(None).total_pc[0]) > situation.danger_pc:
            return situation
    raise RuntimeError(f"no dangerous CDM-like situation in {MAX_DRAWS} draws")  # (practically never)


def draw_situation(kind: str, rng: np.random.Generator, name: str = "") -> Situation:
    """One situation of ``kind`` ("paper": :func:`spacenav.generator.generate_situation` with 10
    objects; "cdm-like": :func:`cdm_like_situation`)."""
    if kind == "paper":
        return generate_situation(rng, 10, name=name or "paper")
    if kind == "cdm-like":
        return cdm_like_situation(rng, name=name or "cdm-like")
    raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")


def training_situations(seed: int, count: int, kinds: tuple[str, ...] = KINDS) -> list[Situation]:
    """``count`` situations, the kinds in turn, situation k drawn from its own generator
    ``default_rng([seed, k])``: the same (seed, k) gives the same situation whatever the count, so a
    data set can be made in parts or in parallel. Named ``<kind>-<seed>-<k>``."""
    out = []
    for k in range(count):
        kind = kinds[k % len(kinds)]
        out.append(draw_situation(kind, np.random.default_rng([seed, k]), name=f"{kind}-{seed}-{k}"))
    return out


__all__ = ["KINDS", "cdm_like_situation", "draw_situation", "training_situations"]
