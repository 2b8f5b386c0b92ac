"""Two-body Monte Carlo collision probability, sampled at TCA.

Method (after CARA's ``Pc_MC_Kep2body_parallel.m``, NASA CARA_Analysis_Tools,
DistributedMatlab/MonteCarloPc, and Hall 2021, "Expected Collision Rates for
Tracked Satellites", JSR 58(3), section on two-body Monte Carlo): draw
``trials`` pairs of states at TCA from the two objects' Gaussian state
uncertainties (independent objects), follow each sampled pair in two-body motion
over the window ``[-window_s, +window_s]`` around TCA, and count a hit when the
minimum distance between the two trajectories over the window is below the
combined hard-body radius. Pc is hits / trials with a Clopper-Pearson interval.

Choices made here, in detail:

- **Sampling space.** Cartesian: each object's state is drawn from
  N(state, cov) in the inertial frame. (CARA's ``Pc_MC_Kep2body_parallel``
  samples equinoctial elements, their covariance mapped from the Cartesian one
  with the linear Jacobian; the two agree to first order in the uncertainty,
  and on the 14 test vectors the difference stays below the statistical error,
  see ``tools/validate_monte_carlo.py``.)
- **Factorization.** The covariance is symmetrized, scaled to a correlation
  matrix by its standard deviations (so the m^2 and m^2/s^2 blocks are on the
  same footing), eigen-decomposed, and negative eigenvalues are clipped to 0, as
  CARA does. A non-positive-definite covariance is therefore sampled as the
  nearest positive-semidefinite one; a zero covariance gives the nominal state.
- **Random numbers.** ``numpy.random.default_rng`` on one child of
  ``SeedSequence(seed).spawn(n)`` per batch element (a scalar call uses child 0,
  so it equals element 0 of a batch call with the same seed). Draws are made in
  blocks of ``BLOCK`` trials before the (parallel) kernel runs, so the result
  depends only on the inputs and the seed.
- **Default window** (half-width, s): see :func:`monte_carlo_window`.
- **Closest approach.** :func:`spacenav.core.monte_carlo.closest_approach`:
  grid spaced by ``STEP_ANGLE`` of the faster object's angular motion, every
  range-rate sign change bracketed and refined by Newton on exact two-body
  states, the window's ends included.
- **Interval.** Clopper-Pearson (exact binomial, MATLAB ``binofit``, which CARA
  uses), 95 %, from ``scipy.stats.beta``.
- **Hit rule** (``count``). ``"entry"`` (default): the objects come within HBR
  during the window after being apart at its start, i.e. trials already in
  contact at ``-window_s`` are not counted; this is CARA's rule (it bins the times of first
  contact inside the window and keeps overlaps at the start apart), and the
  rule of the 3D-Nc collision-rate integral. The two differ by the probability
  of contact at ``-window_s``: nil for short encounters, but 0.084 for
  Alfano's case 9 and 0.0019 for his cases 11 and 12, where a window of a
  quarter period cuts a slow encounter that is already under way.
  ``"contact"``: the minimum distance over the window is below HBR (the
  conservative reading: it also counts contacts that began before the window).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ..constants import MU_EARTH
from ..core import kepler
from ..core.monte_carlo import closest_approach
from ..errors import SpaceNavError
from .inputs import check_array, check_hbr
from .registry import register_pc_method

__all__ = ["MonteCarloPc", "clopper_pearson", "monte_carlo_window", "pc_monte_carlo"]

HitRule = Literal["contact", "entry"]

WINDOW_SIGMAS = 8.0  #: standard deviations spanned by the default window (two-sided tail ~1e-15)
STEP_ANGLE = 2.0 * np.pi / 64  #: rad of angular motion per grid step of the closest-approach search
MIN_STEPS = 4  #: fewest grid steps over the window
RATE_SAMPLES = 1025  #: samples of the nominal angular rates used to space the grid
BLOCK = 1 << 16  #: trials drawn and propagated per block


@dataclass(frozen=True)
class MonteCarloPc:
    """Result of :func:`pc_monte_carlo`; arrays have the batch shape (floats/ints for scalar input).

    Attributes
    ----------
    pc : hits / trials.
    low95, high95 : Clopper-Pearson 95 % interval of Pc.
    hits : number of trials counted as hits (under the hit rule ``count``).
    trials : number of trials per conjunction.
    window_s : half-width of the window used (s), the window being [-window_s, +window_s].
    """

    pc: Any
    low95: Any
    high95: Any
    hits: Any
    trials: int
    window_s: Any


def clopper_pearson(hits, trials, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Exact (Clopper-Pearson) binomial interval of hits / trials at ``confidence``."""
    from scipy.stats import beta  # imported here: scipy.stats costs ~0.35 s at every start-up otherwise

    k = np.asarray(hits, dtype=float)
    n = np.asarray(trials, dtype=float)
    alpha = 1.0 - confidence
    with np.errstate(invalid="ignore"):
        low = np.where(k > 0, beta.ppf(alpha / 2, k, n - k + 1), 0.0)
        high = np.where(k < n, beta.ppf(1 - alpha / 2, k + 1, n - k), 1.0)
    return low, high


def monte_carlo_window(r1, v1, cov1, r2, v2, cov2, hbr, mu: float = MU_EARTH) -> np.ndarray:
    """Default half-width W (s) of the Monte Carlo window [-W, +W] around TCA.

    In the linear-motion picture a trial's closest approach lies at
    t = -x / v, x and v being the relative position and speed along the nominal
    relative velocity u. With the combined covariance C = cov1 + cov2,
    ``sigma_x^2 = u' C_rr u`` and ``sigma_v^2 = u' C_vv u``::

        W = (|dr . u| + K sigma_x + hbr) / (|dv| - K sigma_v),   K = WINDOW_SIGMAS = 8

    which holds the closest approach of all but ~1e-15 of the trials, then
    ``W <= P_min / 4`` (a total window of half the shorter orbital period), which
    is also the cap when |dv| - K sigma_v <= 0 (slow, long encounters). The cap is
    about the time bound of 11 of Alfano's (2009) 12 test cases (a quarter
    period; case 10 uses half a period); beyond it "one encounter" stops being
    meaningful, as a wider window counts later passes of the same pair.

    Shapes as :func:`pc_monte_carlo` (inputs assumed valid); returns (...) in s.
    """
    r1, v1, r2, v2 = (np.asarray(x, dtype=float) for x in (r1, v1, r2, v2))
    cov = np.asarray(cov1, dtype=float) + np.asarray(cov2, dtype=float)
    dr = r2 - r1
    dv = v2 - v1
    speed = np.linalg.norm(dv, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = dv / speed[..., None]
        sig_x = np.sqrt(np.maximum(np.einsum("...i,...ij,...j->...", u, cov[..., :3, :3], u), 0.0))
        sig_v = np.sqrt(np.maximum(np.einsum("...i,...ij,...j->...", u, cov[..., 3:, 3:], u), 0.0))
        slow = speed - WINDOW_SIGMAS * sig_v
        linear = (np.abs(np.einsum("...i,...i->...", dr, u)) + WINDOW_SIGMAS * sig_x + hbr) / slow
    linear = np.where((speed > 0) & (slow > 0), linear, np.inf)
    period = np.minimum(_period(r1, v1, mu), _period(r2, v2, mu))
    return np.minimum(linear, period / 4.0)


def pc_monte_carlo(r1, v1, cov1, r2, v2, cov2, hbr, *, trials: int = 100_000,
                   window_s=None, seed: int = 0, mu: float = MU_EARTH,
                   count: HitRule = "entry") -> MonteCarloPc:
    """Two-body Monte Carlo Pc of two objects from their states at TCA.

    Parameters
    ----------
    r1, v1, r2, v2 : (..., 3) arrays
        Inertial positions (m) and velocities (m/s) of the two objects at TCA.
    cov1, cov2 : (..., 6, 6) arrays
        State covariances [r v] in m^2, m^2/s, m^2/s^2, same inertial frame;
        the objects are independent. Non-positive-definite ones are clipped.
    hbr : (...) array
        Combined hard-body radius (m), >= 0.
    trials : int
        Monte Carlo trials per conjunction, >= 1.
    window_s : None or (...) array
        Half-width (s) of the window [-window_s, +window_s] around TCA;
        None: :func:`monte_carlo_window`.
    seed : int
        Seed (>= 0); the same seed gives the same result.
    mu : float
        Gravitational parameter (m^3/s^2).
    count : ``"contact"`` or ``"entry"``
        Hit rule (module docstring): minimum distance over the window below HBR,
        or, as CARA counts, first contact inside the window (trials already in
        contact at ``-window_s`` excluded).

    Leading batch axes broadcast. Returns :class:`MonteCarloPc` (floats for
    scalar input). Raises :class:`spacenav.errors.SpaceNavError` for invalid input,
    for a nominal state off an elliptic orbit, and when sampled states leave the
    elliptic regime (covariance too large for two-body sampling).
    """
    trials = _check_trials(trials)
    if count not in ("contact", "entry"):
        raise SpaceNavError("hit rule must be 'contact' or 'entry'", field="count", value=count)
    seed = _check_seed(seed)
    mu = _check_positive(mu, "mu")
    r1 = check_array(r1, "r1", (3,))
    v1 = check_array(v1, "v1", (3,))
    r2 = check_array(r2, "r2", (3,))
    v2 = check_array(v2, "v2", (3,))
    cov1 = check_array(cov1, "cov1", (6, 6))
    cov2 = check_array(cov2, "cov2", (6, 6))
    hbr = check_hbr(hbr, allow_inf=False)
    fields = {"r1": r1.shape[:-1], "v1": v1.shape[:-1], "cov1": cov1.shape[:-2], "r2": r2.shape[:-1],
              "v2": v2.shape[:-1], "cov2": cov2.shape[:-2], "hbr": hbr.shape}
    if window_s is not None:
        window_s = check_array(window_s, "window_s")
        if np.any(window_s <= 0):
            raise SpaceNavError("window half-width must be > 0 (s)", field="window_s", value=_scalar_or(window_s))
        fields["window_s"] = window_s.shape
    try:
        shape = np.broadcast_shapes(*fields.values())
    except ValueError:
        raise SpaceNavError("batch shapes do not broadcast", field=", ".join(fields),
                            value={k: tuple(s) for k, s in fields.items()}) from None
    for name, r, v in (("1", r1, v1), ("2", r2, v2)):
        energy = 0.5 * np.einsum("...i,...i->...", v, v) - mu / np.linalg.norm(r, axis=-1)
        if not np.all(energy < 0):
            raise SpaceNavError("state is not on an elliptic orbit (two-body Monte Carlo needs bound orbits)",
                                field=f"v{name}", value=_scalar_or(v))
    if window_s is None:
        window_s = monte_carlo_window(r1, v1, cov1, r2, v2, cov2, hbr, mu)

    r1, v1, r2, v2 = (np.broadcast_to(x, (*shape, 3)) for x in (r1, v1, r2, v2))
    cov1, cov2 = (np.broadcast_to(c, (*shape, 6, 6)) for c in (cov1, cov2))
    hbr, window = (np.broadcast_to(x, shape) for x in (hbr, window_s))
    children = np.random.SeedSequence(seed).spawn(max(1, math.prod(shape)))
    hits = np.zeros(shape, dtype=np.int64)
    for n, idx in enumerate(np.ndindex(shape)):
        contacts, entries = _simulate(np.concatenate([r1[idx], v1[idx]]), np.concatenate([r2[idx], v2[idx]]),
                                      cov1[idx], cov2[idx], float(hbr[idx]), float(window[idx]), trials,
                                      children[n], mu)
        hits[idx] = contacts if count == "contact" else entries
    low, high = clopper_pearson(hits, trials)
    pc = hits / trials
    if shape == ():
        return MonteCarloPc(float(pc), float(low), float(high), int(hits), trials, float(window))
    return MonteCarloPc(pc, low, high, hits, trials, np.array(window, dtype=float))


def _simulate(x1, x2, cov1, cov2, hbr, window, trials, seed_seq, mu):
    """Run one conjunction: hits under both rules, (contacts, entries).

    x1, x2 : (6,) nominal states at TCA; cov1, cov2 : (6, 6); seed_seq : SeedSequence.
    """
    rng = np.random.default_rng(seed_seq)
    f1 = _factor(cov1)
    f2 = _factor(cov2)
    times = _grid_times(x1, x2, window, mu)
    contacts = 0
    entries = 0
    for start in range(0, trials, BLOCK):
        n = min(BLOCK, trials - start)
        z = rng.standard_normal((n, 12))
        s1 = x1 + np.einsum("ij,nj->ni", f1, z[:, :6])
        s2 = x2 + np.einsum("ij,nj->ni", f2, z[:, 6:])
        for name, s in (("cov1", s1), ("cov2", s2)):
            energy = 0.5 * np.einsum("ni,ni->n", s[:, 3:], s[:, 3:]) - mu / np.linalg.norm(s[:, :3], axis=1)
            bad = int(np.count_nonzero(~(energy < 0)))
            if bad:
                raise SpaceNavError(f"{bad} of {n} sampled states are not on elliptic orbits: the covariance is "
                                    "too large for two-body Monte Carlo", field=name, value=cov1 if name == "cov1"
                                    else cov2)
        d_min = np.empty(n)
        t_min = np.empty(n)
        d_start = np.empty(n)
        closest_approach(s1, s2, times, mu, d_min, t_min, d_start)
        hit = d_min < hbr
        contacts += int(np.count_nonzero(hit))
        entries += int(np.count_nonzero(hit & (d_start >= hbr)))
    return contacts, entries


def _factor(cov: np.ndarray) -> np.ndarray:
    """(6, 6) F with F F' = cov (symmetrized, negative eigenvalues of its correlation matrix clipped)."""
    c = 0.5 * (cov + cov.T)
    sd = np.sqrt(np.maximum(np.diag(c), 0.0))
    scale = np.where(sd > 0, sd, 1.0)
    corr = c / np.outer(scale, scale)
    lam, vec = np.linalg.eigh(corr)
    return scale[:, None] * vec * np.sqrt(np.maximum(lam, 0.0))


def _grid_times(x1, x2, window, mu) -> np.ndarray:
    """Grid over [-window, window] with steps of STEP_ANGLE of the faster nominal angular motion."""
    t = np.linspace(-window, window, RATE_SAMPLES)
    states = kepler.propagate(np.stack([x1, x2]), np.broadcast_to(t, (2, t.size)), mu)
    r = states[..., :3]
    rate = np.linalg.norm(np.cross(r, states[..., 3:]), axis=-1) / np.einsum("...i,...i->...", r, r)
    rate = rate.max(axis=0)  # rad/s
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    steps = max(MIN_STEPS, math.ceil(angle[-1] / STEP_ANGLE))
    times = np.interp(np.linspace(0.0, angle[-1], steps + 1), angle, t)
    times[0], times[-1] = -window, window
    return times


def _period(r, v, mu):
    alpha = 2.0 / np.linalg.norm(r, axis=-1) - np.einsum("...i,...i->...", v, v) / mu  # 1/a
    return 2.0 * np.pi / np.sqrt(mu * alpha**3)


def _scalar_or(x):
    x = np.asarray(x)
    return x.item() if x.size == 1 else x


def _check_trials(trials) -> int:
    whole = isinstance(trials, (int, np.integer, float, np.floating)) and not isinstance(trials, bool)
    if not whole or not float(trials).is_integer():
        raise SpaceNavError("must be a whole number of trials", field="trials", value=trials)
    if trials < 1:
        raise SpaceNavError("must be >= 1", field="trials", value=trials)
    return int(trials)


def _check_seed(seed) -> int:
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise SpaceNavError("must be an integer", field="seed", value=seed)
    if seed < 0:
        raise SpaceNavError("must be >= 0", field="seed", value=seed)
    return int(seed)


def _check_positive(x, field: str) -> float:
    value = check_array(x, field)
    if value.ndim != 0 or not value > 0:
        raise SpaceNavError("must be a positive number", field=field, value=x)
    return float(value)


def _registry_function(r1, v1, cov1, r2, v2, cov2, hbr, **options) -> np.ndarray:
    """Registry entry: the point estimate of :func:`pc_monte_carlo` (options passed on)."""
    return np.asarray(pc_monte_carlo(r1, v1, cov1, r2, v2, cov2, hbr, **options).pc)


register_pc_method(
    "monte-carlo",
    _registry_function,
    "Two-body Monte Carlo sampled at TCA: hits / trials, minimum distance over a window",
    "CARA Pc_MC_Kep2body_parallel (NASA CARA_Analysis_Tools); Hall 2021, JSR 58(3); Alfano 2009, AAS 09-233",
    inputs="states",
    validity="Any encounter geometry (short, long or slow encounters, several passes in the window) with "
             "two-body motion and Gaussian Cartesian state uncertainty at TCA, independent objects, elliptic "
             "orbits; statistical error about sqrt(Pc (1 - Pc) / trials), so Pc well below 10/trials is unresolved "
             "(options: trials, window_s, seed, mu, count)",
)
