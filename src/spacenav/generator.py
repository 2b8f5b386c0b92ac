"""Random dangerous situations, drawn as in the paper's experiment.

The paper (section "Experiment description" and Appendix A, "generator
distributions") evaluates its agents on situations drawn so: a protected object
with random elements; a warning one orbital period before the first dangerous
conjunction; nine more objects whose orbits almost cross the protected one at
random times; a simulated interval of 24 h plus one orbital period.

Decisions where the paper is loose (docs/design.md, The paper's experiment):

- inclination i ~ U(0, pi), not the paper's U(0, 2 pi), so elements stay valid;
- a debris velocity is horizontal at its conjunction point: the protected
  object's horizontal direction of motion turned about the radial direction by
  the angle between the planes alpha, so the debris plane makes exactly alpha
  with the protected plane; the random sign lets it fly the opposite way;
- the debris speed spread "0.05" is relative (5 %, ~370 m/s), as in the
  original code: it is what the paper's Appendices B and D show (debris
  eccentricities up to 0.2, one conjunction per object); read as 0.05 m/s every
  debris object would share the protected period and meet it every half orbit.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .constants import EARTH_EQUATORIAL_RADIUS_M
from .core import kepler
from .model import (
    MU_EARTH,
    PAPER_THRESHOLDS,
    SECONDS_PER_DAY,
    CartesianState,
    KeplerianElements,
    ModelSettings,
    Requirements,
    Situation,
    SpaceObject,
    Uncertainty,
)
from .propagation.numerical import NumericalPropagator

#: what the generator can place its conjunctions for
GENERATOR_PROPAGATORS = ("kepler", "numerical")
#: with the numerical propagator: the range of the objects' ballistic coefficients Cd A / m (m^2/kg),
#: and the lowest perigee radius a debris orbit may have (m; 200 km above the equator)
NUMERICAL_BALLISTIC_M2_KG = (0.005, 0.05)
NUMERICAL_PERIGEE_FLOOR_M = EARTH_EQUATORIAL_RADIUS_M + 200e3

#: Per-axis RTN position sigmas (m) of the paper's Chen-Bai setting (docs/design.md, The paper's experiment).
PROTECTED_SIGMA_M = 50.0
OBJECT_SIGMA_M = 300.0


def _protected_object(rng: np.random.Generator, start_mjd2000: float) -> tuple[SpaceObject, np.ndarray, float]:
    """The protected object drawn as the paper's Appendix A says (elements at ``start_mjd2000``).
    Returns (it, its Keplerian elements (6,) (a in m, angles in rad), its period in s)."""
    two_pi = 2.0 * np.pi
    elements = np.array([
        rng.uniform(7e6, 8e6),
        rng.uniform(0.0, 0.003),
        rng.uniform(0.0, np.pi),
        rng.uniform(0.0, two_pi),
        rng.uniform(0.0, two_pi),
        rng.uniform(0.0, two_pi),
    ])
    period_s = float(kepler.orbital_period(elements[0], MU_EARTH))
    protected = SpaceObject(
        "PROTECTED", start_mjd2000, KeplerianElements(*elements),
        radius_m=rng.uniform(0.3, 55.0), uncertainty=Uncertainty((PROTECTED_SIGMA_M,) * 3),  # RTN sigmas
    )
    return protected, elements, period_s


def _debris_object(rng: np.random.Generator, k: int, epoch_mjd2000: float, protected_state: np.ndarray,
                   speed_spread: float, perigee_floor_m: float | None = None) -> SpaceObject:
    """Debris object k in conjunction with the protected object, whose state there is
    ``protected_state`` (6,) (m, m/s), at ``epoch_mjd2000``, drawn as :func:`generate_situation` says;
    with ``perigee_floor_m`` drawn again until its perigee radius is at least that."""
    while True:
        obj = _draw_debris(rng, k, epoch_mjd2000, protected_state, speed_spread)
        if perigee_floor_m is None:
            return obj
        a, e = kepler.rv_to_elements(np.array(obj.state.r_m), np.array(obj.state.v_mps), MU_EARTH)[:2]
        if a * (1.0 - e) >= perigee_floor_m:
            return obj


def _draw_debris(rng: np.random.Generator, k: int, epoch_mjd2000: float, protected_state: np.ndarray,
                 speed_spread: float) -> SpaceObject:
    r_p, v_p = protected_state[:3], protected_state[3:]
    r = r_p + rng.normal(0.0, 50.0 if k == 0 else 500.0, 3)
    # Horizontal frame at the debris position: radial, along-track, normal.
    radial = r / np.linalg.norm(r)
    along = v_p - (v_p @ radial) * radial
    along /= np.linalg.norm(along)
    normal = np.cross(radial, along)
    alpha = rng.uniform(0.5, 2.64)
    direction = np.cos(alpha) * along + np.sin(alpha) * normal
    speed_p = float(np.linalg.norm(v_p))
    speed = speed_p * rng.normal(1.0, speed_spread)
    sign = rng.choice((-1.0, 1.0))
    return SpaceObject(
        f"DEBRIS{k}", epoch_mjd2000,
        CartesianState(tuple(r), tuple(sign * speed * direction)),
        radius_m=rng.uniform(0.05, 1.0), uncertainty=Uncertainty((OBJECT_SIGMA_M,) * 3),  # RTN sigmas
    )


def generate_situation(
    rng: np.random.Generator,
    n_objects: int = 10,
    *,
    start_mjd2000: float = 6600.0,
    name: str = "",
    speed_spread: float = 0.05,
    propagator: str = "kepler",
) -> Situation:
    """Draw one dangerous situation from the distributions of the paper's Appendix A.

    Protected object (elements at ``start_mjd2000``): a ~ U(7e6, 8e6) m,
    e ~ U(0, 0.003), i ~ U(0, pi), raan, argp, M ~ U(0, 2 pi), radius ~ U(0.3, 55) m.
    The interval lasts one protected period T plus 24 h; the first conjunction is at
    start + T (the warning comes one period before the first dangerous conjunction), the
    others at epochs uniform over the 24 h after it. (Drawing them over the whole interval,
    as the original project's generator did, contradicts "the first": 3 of 100 situations
    then had a conjunction within 4 minutes of the warning, which no maneuver can avoid.)

    Each debris object is given by its Cartesian state at its own conjunction epoch:
    position = protected position + N(0, 50 m) per axis (first conjunction) or
    N(0, 500 m) (others); velocity horizontal, in a plane at alpha ~ U(0.5, 2.64) rad
    from the protected plane, speed +-|v_protected| * N(1, speed_spread) with a random
    sign; radius ~ U(0.05, 1) m. Appendix A writes the speed as N(v_protected, 0.05);
    we read 0.05 as a relative spread, as the original code did (5 %, ~370 m/s): it
    gives the debris the eccentric orbits of Appendix B (e up to 0.2) and one
    conjunction per object as in Appendix D, whereas 0.05 m/s would put every
    debris object on the protected period, meeting it every half orbit.

    Uncertainties: 50 m (protected) and 300 m (others) per RTN axis; Pc by Chen-Bai,
    2 km screening gate; the paper's thresholds (Table 2), at most 10 m/s per impulse,
    no fuel budget.

    Parameters
    ----------
    rng : random generator; the same generator state gives the same situation.
    n_objects : number of debris objects (the paper uses 10).
    start_mjd2000 : start of the interval (MJD2000 days).
    name : situation name.
    speed_spread : relative standard deviation of the debris speed, see above.
    propagator : "kepler" (the paper's) or "numerical" (J2..J6, drag; the protected object's states
        at the conjunction epochs are then its numerical ones, so the conjunctions happen under those
        forces; every object takes a ballistic coefficient ~ U(0.005, 0.05) m^2/kg, drawn after the
        paper's values; a debris orbit whose perigee is below :data:`NUMERICAL_PERIGEE_FLOOR_M`
        would re-enter and is drawn again: of 1,000 debris orbits of the paper's generator
        (seed 0), 21.5 % dip into the Earth and 27.5 % below 200 km, which two-body motion ignores).
    """
    if n_objects < 0:
        raise ValueError(f"n_objects must be non-negative, got {n_objects}")
    if propagator not in GENERATOR_PROPAGATORS:
        raise ValueError(f"propagator must be one of {', '.join(GENERATOR_PROPAGATORS)}, got {propagator!r}")
    numerical = propagator == "numerical"
    protected, elements, period_s = _protected_object(rng, start_mjd2000)
    duration_s = period_s + SECONDS_PER_DAY

    # conjunction epochs (s from the start): the first after one period (the warning time), the
    # others uniform over the 24 h after it, so that the first is the first (see the docstring)
    t_conj = np.concatenate([[period_s], rng.uniform(period_s, duration_s, n_objects - 1)]) if n_objects \
        else np.zeros(0)
    model = ModelSettings(propagator=propagator, pc_method="chen-bai", screening_distance_m=2000.0)
    end_mjd2000 = start_mjd2000 + duration_s / SECONDS_PER_DAY
    if numerical:
        protected = replace(protected, ballistic_coefficient_m2_kg=float(rng.uniform(*NUMERICAL_BALLISTIC_M2_KG)))
        alone = Situation(protected, (), start_mjd2000, end_mjd2000, model=model)
        propagation = NumericalPropagator(alone)
        states = propagation.propagate(propagation.protected_state0[None], np.zeros(1), t_conj[None])[0]
    else:
        r0, v0 = kepler.elements_to_rv(elements, MU_EARTH)
        states = kepler.propagate(np.concatenate([r0, v0])[None], t_conj[None], MU_EARTH)[0]
    objects = tuple(_debris_object(rng, k, start_mjd2000 + t / SECONDS_PER_DAY, state, speed_spread,
                                   NUMERICAL_PERIGEE_FLOOR_M if numerical else None)
                    for k, (t, state) in enumerate(zip(t_conj, states, strict=True)))
    if numerical:
        objects = tuple(replace(o, ballistic_coefficient_m2_kg=float(rng.uniform(*NUMERICAL_BALLISTIC_M2_KG)))
                        for o in objects)

    return Situation(
        protected=protected,
        objects=objects,
        start_mjd2000=start_mjd2000,
        end_mjd2000=end_mjd2000,
        requirements=Requirements(thresholds=dict(PAPER_THRESHOLDS), max_dv_per_impulse_mps=10.0),
        model=model,
        name=name,
    )


def generate_situations(seed: int, count: int, n_objects: int = 10, propagator: str = "kepler") -> list[Situation]:
    """``count`` situations of the paper's experiment (Appendix A), reproducible:
    the same seed gives the same situations. Named ``gen-<seed>-<k>``; ``propagator`` as
    :func:`generate_situation`."""
    rng = np.random.default_rng(seed)
    return [generate_situation(rng, n_objects, name=f"gen-{seed}-{k}", propagator=propagator) for k in range(count)]
