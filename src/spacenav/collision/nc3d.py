"""Hall's 3D expected number of collisions (Nc3D): Pc for slow, long and curved encounters.

The 2D (short-encounter) Pc of Foster & Estes assumes straight-line relative
motion, constant covariances and an encounter much shorter than the orbit. For
slow encounters (co-orbital objects, GEO neighbours, relative speeds of m/s to a
few tens of m/s) those assumptions fail and the 2D Pc can be wrong by many
orders of magnitude. This module implements the method of

    D. T. Hall, "Expected Collision Rates for Tracked Satellites",
    Journal of Spacecraft and Rockets 58(3), 715-728, 2021 (hereafter H21),

as implemented by NASA CARA in ``Pc3D_Hall.m`` (CARA_Analysis_Tools), written
here from the equations:

1. Each object's state at TCA (mean and 6x6 covariance) is converted to
   equinoctial elements ``E = (n, af, ag, chi, psi, lam)`` (Vallado & Alfano
   2015, AAS 15-537) with covariance ``Q = K P K^T``, ``K = dE/dX``. The density
   is taken Gaussian in these elements at TCA and follows two-body motion, so
   that at any other time t it is curved along the orbit ("curvilinear")
   instead of the straight-line, constant-covariance model of 2D Pc.
2. At each time t the two densities are linearised about their peak-overlap
   point (POP), giving a Gaussian relative state (mean ``ru, vu``,
   covariance ``Ps``).
3. The collision rate dNc/dt is the inward flux of that density through the
   hard-body sphere of radius R (H21; Coppola 2012a, AAS 12-247, eqs. 31-39),
   integrated over the sphere with Lebedev's 5810-point rule (as CARA does);
   where that rule cannot resolve the flux (a hard-body radius large against a
   position sigma) a finer Gauss product rule takes over.
4. ``Nc`` is the time integral of dNc/dt over the conjunction. By default (as
   CARA) the span starts from Coppola's linear-motion conjunction bounds
   (Coppola 2012b, AAS 12-248) and is widened while the rate at an edge is still
   significant, never past the encounter segment (the maxima of the mean
   separation that bracket TCA, or +-half the shorter period). A given window
   is integrated whole. Globally adaptive Simpson quadrature refines the samples
   until the estimated error is below ``rtol`` (default 1e-6) of Nc.

For an isolated encounter Nc equals Pc (H21, abstract); CARA's ``Pc3D_Hall``
returns ``Pc = min(1, Nc)`` and so does :func:`pc_nc3d` (not 1 - exp(-Nc)).

Validation (``tools/validate_nc3d.py``): all 16 CARA ``Pc3D_Hall`` vectors and the
two CARA CDMs with a published Nc3D agree within the sources' tolerance (1e-3;
5e-3 against Alfano's Monte Carlo). Where CARA's own time sum is converged
(Alfano cases 1, 3-5, 7-12 with CARA's windows) the agreement is 2e-6 or better;
the other differences (4e-4 to 9e-4) come from CARA's trapezoid sums on its
non-uniformly refined time grid, and for Alfano case 6 from its s^2 <= 0 branch
(see :func:`spacenav.core.nc3d_kernels.sphere_flux`).

Retrograde orbits: the prograde equinoctial set is singular at 180 deg
inclination (``chi, psi = tan(i/2) (sin, cos) Omega`` map the orbit normal by a
stereographic projection from that pole), and it is strongly non-linear well
before the pole: a tilt delta (rad) of the orbit plane turns the node by
~delta / i', i' = 180 deg - i, which the mean longitude compensates to first
order only, so the linearisation about the peak-overlap point errs in position
by about ``|r| delta^2 / (2 (1 + cos i))``. The kernels' tilts are those of the
position and velocity spread and of the peak-overlap offset (sigma / |r|: 4e-5
rad for 300 m in LEO), so at i = 179.5 deg (1 + cos i = 4e-5) the error is of the
order of a sigma: on such a fast LEO encounter, linearising in the input frame
gives Nc = 4.9e-5 against Foster's 1.03e-4 and a Monte Carlo 1.07e-4 (test
``test_near_retrograde_equatorial_fast_encounter``). CARA's ``RetrogradeReorientation``
rotates the frame only within 1e-6 of the pole (``1 + h_z/|h| < 1e-6``, i >
179.92 deg); here both states and covariances are rotated whenever either orbit
has ``1 + cos i < RETRO_MARGIN`` (0.25, i > 138.6 deg), into the frame whose x,
y, z axes are the original y, z, x axes (CARA's choice), or else z, x, y. One of
the two always leaves both orbits with ``1 + cos i >= RETRO_MARGIN``, and Pc does
not depend on the frame. None of the CARA vectors is affected except the Alfano
(2009) GEO cases 1-4, which CARA reorients the same way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..constants import MU_EARTH
from ..core import kepler
from ..core import nc3d_kernels as kern
from ..core.sphere_quadrature import gauss_product_rule, sphere_rule
from ..errors import SpaceNavError
from .inputs import check_array, check_hbr, scalar_or_array
from .registry import register_pc_method

__all__ = [
    "Nc3DResult",
    "coppola_bounds",
    "encounter_segment",
    "equinoctial_gaussian",
    "nc3d_single",
    "orbit_period",
    "pc_nc3d",
    "prepare",
    "validate_states",
]

#: Gamma of Coppola's conjunction bounds (probability mass left outside), CARA's default.
COPPOLA_GAMMA = 1e-16
#: Eigenvalue clipping factor: position-covariance eigenvalues below (FCLIP * HBR)^2 are raised to it (CARA).
FCLIP = 1e-4
#: A rate below RATE_CUT times the peak rate is negligible at a window edge:
#: the normal density at sqrt(2) erfcinv(1e-6) sigma relative to its peak (CARA's Ncdot cutoff).
#: Written out so that importing the kernels does not import scipy.special (~0.1 s at every start-up);
#: tests/test_collision_basic.py checks it against scipy.
RATE_CUT = 2.5408750670668796e-06
#: Largest relative difference, at the peak rate, between the Lebedev sum and a rule of
#: four times its order before the finer rule is used for the whole integral.
SPHERE_RTOL = 1e-4
#: Smallest ``1 + cos i`` (i the inclination) either orbit may have in the frame the kernels
#: work in; below it the frame is rotated (module docstring). 0.25 is i = 138.6 deg, and a
#: round value below 1 - 1/sqrt(2) = 0.29, the largest margin one of the two rotated frames
#: can always give both orbits (:func:`_working_frame`).
RETRO_MARGIN = 0.25
_REORIENT = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class Nc3DResult:
    """Outcome of one Nc3D evaluation (all times in s from TCA).

    Attributes
    ----------
    nc : expected number of collisions (NaN when not converged).
    pc : ``min(1, nc)``, CARA's Pc3D.
    converged : every time point that matters had a converged peak-overlap point
        and the time integral met ``rtol``.
    times, rates : the time grid (s) and the collision rate dNc/dt there (1/s).
    window : (start, end) of the integration span (s).
    segment : (start, end) of the encounter segment (s): the mean-separation maxima
        bracketing TCA, or ``window_s`` when given.
    coppola : Coppola's linear-motion conjunction bounds (tau0, tau1) (s).
    reoriented : the frame was rotated because an orbit was retrograde, ``1 + cos i < RETRO_MARGIN``
        (inclination above 138.6 deg; see the module docstring).
    other_encounters : (default window only) a coarse scan found a significant rate
        elsewhere in the segment, outside the integrated conjunction.
    sphere_nodes : rate-weighted mean number of sphere-rule nodes carrying more than
        1e-3 of the largest node's share; a few tens or less means the hard-body
        sphere is large against a position sigma and the sphere rule is coarse
        (CARA's ``AvgLebNumb`` diagnostic).
    sphere_rule : the unit-sphere rule the integral used (see :func:`nc3d_single`).
    message : why the result did not converge, or "".
    """

    nc: float
    pc: float
    converged: bool
    times: np.ndarray = field(repr=False)
    rates: np.ndarray = field(repr=False)
    window: tuple[float, float] = (math.nan, math.nan)
    segment: tuple[float, float] = (math.nan, math.nan)
    coppola: tuple[float, float] = (math.nan, math.nan)
    reoriented: bool = False
    other_encounters: bool = False
    sphere_nodes: float = math.nan
    sphere_rule: str = ""
    message: str = ""

    @property
    def n_evaluations(self) -> int:
        """Number of time points at which the rate was evaluated."""
        return int(self.times.size)


# ----------------------------------------------------------------------------- building blocks

def coppola_bounds(dr: np.ndarray, dv: np.ndarray, cov: np.ndarray, hbr: float,
                   gamma: float = COPPOLA_GAMMA) -> tuple[float, float]:
    """Conjunction time bounds (tau0, tau1) in s from TCA for straight-line relative motion.

    Coppola (2012b), "Evaluating the short encounter assumption of the probability
    of collision formula", AAS 12-248, eqs. 12-16 (as cited by CARA): in the frame with x along the
    relative velocity v, the along-track offset of a colliding relative position,
    conditioned on its encounter-plane offset, is Gaussian with mean
    ``q0 = b . r_yz`` (``b = P_yz^-1 A_yz,x``) and variance
    ``s^2 = A_xx - b . A_yz,x``; the sphere adds at most ``R sqrt(1 + b.b)``. So
    with probability 1 - gamma a collision happens between

        tau0,1 = (q0 - x0 -/+ R sqrt(1 + b.b) -/+ erfcinv(gamma) sqrt(2) s) / |v|,

    x0 being the along-track component of the relative position (0 at an exact TCA).

    (CARA's ``conj_bounds_Coppola`` uses ``R sqrt(b.b)`` for the upper HBR term;
    the difference is at most R/|v|.)

    Parameters
    ----------
    dr, dv : (3,) relative position (m) and velocity (m/s) at TCA, object 2 minus object 1.
    cov : (3, 3) or (6, 6) relative covariance (m^2...); the position block is used.
    hbr : combined hard-body radius (m).
    gamma : probability mass outside the bounds.

    Returns
    -------
    (tau0, tau1) in s; (-inf, inf) for a zero relative velocity.
    """
    dr = np.asarray(dr, float)
    dv = np.asarray(dv, float)
    a = np.asarray(cov, float)[:3, :3]
    speed = float(np.linalg.norm(dv))
    if not speed > 1e-10:  # CARA's 100 eps km/s
        return -math.inf, math.inf
    x = dv / speed
    y = dr - x * (x @ dr)
    if np.linalg.norm(y) <= 1e-12 * max(1.0, float(np.linalg.norm(dr))):
        y = np.cross(x, np.eye(3)[np.argmin(np.abs(x))])
    y = y / np.linalg.norm(y)
    rot = np.stack([x, y, np.cross(x, y)])
    ae = rot @ a @ rot.T
    re = rot @ dr
    w = ae[1:, 0]
    b = np.linalg.solve(ae[1:, 1:], w)
    s_sqrt2 = math.sqrt(max(0.0, 2.0 * (ae[0, 0] - b @ w)))
    centre = float(b @ re[1:]) - re[0]  # q0, and any along-track offset of a state not exactly at TCA
    from scipy.special import erfcinv  # here: scipy.special costs ~0.1 s at every start-up otherwise

    half = hbr * math.sqrt(1.0 + b @ b) + float(erfcinv(gamma)) * s_sqrt2
    return (centre - half) / speed, (centre + half) / speed


def _pole_margin(r: np.ndarray, v: np.ndarray) -> float:
    """``1 + cos i = 1 + h_z/|h|`` of the orbit (r, v): its distance from the prograde set's singular pole.

    0 for a retrograde equatorial orbit, 1 for a polar one, 2 for a prograde equatorial one.
    """
    h = np.cross(r, v)
    return float(1.0 + h[2] / np.linalg.norm(h))


def _working_frame(r1: np.ndarray, v1: np.ndarray, r2: np.ndarray, v2: np.ndarray) -> np.ndarray | None:
    """Rotation (3, 3) into the frame the kernels use, or None when the input frame will do.

    None when both orbits have ``1 + cos i >= RETRO_MARGIN``; otherwise the axes
    (y, z, x) (CARA's ``RetrogradeReorientation``) if that leaves both orbits at or
    above the margin, else (z, x, y), which then does: an orbit that fails the margin in
    the input frame has ``h_z < -0.75 |h|``, so ``|h_x|, |h_y| <= 0.66 |h|`` and it
    passes on the new z axes x and y; an orbit cannot fail on both of those (that
    needs ``h_x, h_y < -0.75 |h|``).
    """
    def margin(rot: np.ndarray) -> float:
        return min(_pole_margin(rot @ r1, rot @ v1), _pole_margin(rot @ r2, rot @ v2))

    if margin(np.eye(3)) >= RETRO_MARGIN:
        return None
    return _REORIENT if margin(_REORIENT) >= RETRO_MARGIN else _REORIENT.T


def equinoctial_gaussian(r: np.ndarray, v: np.ndarray, cov: np.ndarray, mu: float,
                         label: str = "") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Equinoctial mean elements, their covariance and dE/dX for one state.

    Parameters
    ----------
    r, v : (3,) position (m) and velocity (m/s), inertial.
    cov : (6, 6) state covariance (m^2, m^2/s, m^2/s^2).
    mu : gravitational parameter (m^3/s^2).
    label : object number for error messages ("1" names fields r1, v1).

    Returns
    -------
    elements (6,) ``(n, af, ag, chi, psi, lam)``; covariance Q (6, 6) = K cov K^T;
    K = dE/dX (6, 6). Raises SpaceNavError for an unbound or exactly retrograde
    equatorial state.
    """
    el = np.empty(6)
    if not kern.cartesian_to_equinoctial(np.ascontiguousarray(r, float), np.ascontiguousarray(v, float),
                                         float(mu), el):
        raise SpaceNavError("state is not a bound (elliptic) orbit; Nc3D needs two-body elliptic motion",
                            field=f"r{label}, v{label}", value=np.concatenate([r, v]).tolist())
    x0 = np.empty(6)
    jac = np.empty((6, 6))
    kern.state_and_jacobian(el, 0.0, float(mu), x0, jac)
    k = np.linalg.inv(jac)
    q = k @ np.asarray(cov, float) @ k.T
    return el, 0.5 * (q + q.T), k


def orbit_period(r: np.ndarray, v: np.ndarray, mu: float = MU_EARTH) -> float:
    """Keplerian period (s) of the state (r, v) in m, m/s; inf for an unbound orbit."""
    inv_a = 2.0 / np.linalg.norm(r) - (v @ v) / mu
    return float(kepler.orbital_period(1.0 / inv_a, mu)) if inv_a > 0 else math.inf


def encounter_segment(r1: np.ndarray, v1: np.ndarray, r2: np.ndarray, v2: np.ndarray, mu: float,
                      centre: float = 0.0) -> tuple[float, float]:
    """Time limits (s from TCA) of the encounter: the mean-separation maxima bracketing TCA.

    Both mean states follow two-body motion (:func:`spacenav.core.kepler.propagate`);
    the separation |r2(t) - r1(t)| is sampled over +-min(1.1 max period, 2.2 min
    period) and its local maxima nearest before min(0, centre) and after
    max(0, centre) are refined to 1/1000 of the shorter period (CARA's
    conjunction segment). Falls back to +-half the shorter period.
    """
    p1, p2 = orbit_period(r1, v1, mu), orbit_period(r2, v2, mu)
    p0 = min(p1, p2)
    fallback = (-0.5 * p0, 0.5 * p0)
    span = min(1.1 * max(p1, p2), 2.2 * p0)
    ts = np.linspace(-span, span, 401)
    states = np.stack([np.concatenate([r1, v1]), np.concatenate([r2, v2])])

    def sep2(t):
        t = np.atleast_1d(np.asarray(t, float))
        xs = kepler.propagate(states, np.stack([t, t]), mu)
        d = xs[1, :, :3] - xs[0, :, :3]
        return np.einsum("ij,ij->i", d, d)

    d2 = sep2(ts)
    interior = np.flatnonzero((d2[1:-1] > d2[:-2]) & (d2[1:-1] >= d2[2:])) + 1
    lo_idx = interior[ts[interior] < min(0.0, centre)]
    hi_idx = interior[ts[interior] > max(0.0, centre)]
    if lo_idx.size == 0 or hi_idx.size == 0:
        return fallback

    from scipy.optimize import minimize_scalar  # here: scipy.optimize costs ~0.2 s at every start-up otherwise

    def refine(i):
        res = minimize_scalar(lambda t: -float(sep2(t)[0]), bounds=(ts[i - 1], ts[i + 1]), method="bounded",
                              options={"xatol": p0 / 1000.0})
        return float(res.x)

    ta, tb = refine(lo_idx[-1]), refine(hi_idx[0])
    return (ta, tb) if ta < tb else fallback


@dataclass
class _Problem:
    """One conjunction prepared for the kernels (after any frame reorientation)."""

    e1: np.ndarray
    q1: np.ndarray
    g1: np.ndarray
    e2: np.ndarray
    q2: np.ndarray
    g2: np.ndarray
    s12: float
    hbr: float
    mu: float
    r1: np.ndarray
    v1: np.ndarray
    r2: np.ndarray
    v2: np.ndarray
    cov_rel: np.ndarray
    reoriented: bool

    def evaluate(self, times: np.ndarray, nodes: np.ndarray, weights: np.ndarray, flux: bool = True) -> np.ndarray:
        """Kernel rows [rate, MD2, log det A, |v|, min eig A, status, sphere nodes] at ``times`` (s from TCA)."""
        return kern.encounter_rates(np.ascontiguousarray(times, float), self.e1, self.q1, self.g1, self.e2,
                                    self.q2, self.g2, self.s12, self.hbr, self.mu, FCLIP, nodes, weights, flux)


def prepare(r1, v1, cov1, r2, v2, cov2, hbr: float, mu: float = MU_EARTH,
            cross_correlation: tuple | None = None) -> _Problem:
    """Equinoctial Gaussians of both objects (and the frame reorientation) for the kernels.

    Arguments as :func:`nc3d_single` (one conjunction, no batch axes).
    """
    r1, v1, r2, v2 = (np.asarray(a, float).copy() for a in (r1, v1, r2, v2))
    c1, c2 = np.asarray(cov1, float), np.asarray(cov2, float)
    g1 = np.zeros(6)
    g2 = np.zeros(6)
    s12 = 0.0
    if cross_correlation is not None:
        sig1, gv1, sig2, gv2 = cross_correlation
        s12 = float(sig1) * float(sig2)
        g1, g2 = np.asarray(gv1, float).copy(), np.asarray(gv2, float).copy()
    reoriented = False
    rot = _working_frame(r1, v1, r2, v2)
    if rot is not None:  # keep both orbits far from the prograde set's pole (module docstring)
        r1, v1, r2, v2 = rot @ r1, rot @ v1, rot @ r2, rot @ v2
        big = np.kron(np.eye(2), rot)
        c1, c2 = big @ c1 @ big.T, big @ c2 @ big.T
        g1, g2 = big @ g1, big @ g2
        reoriented = True
    e1, q1, k1 = equinoctial_gaussian(r1, v1, c1, mu, label="1")
    e2, q2, k2 = equinoctial_gaussian(r2, v2, c2, mu, label="2")
    cov_rel = c1 + c2 - s12 * (np.outer(g2, g1) + np.outer(g1, g2))
    return _Problem(e1, q1, k1 @ g1, e2, q2, k2 @ g2, s12, float(hbr), float(mu), r1, v1, r2, v2, cov_rel,
                    reoriented)


# ----------------------------------------------------------------------------- time integration

class _Sampler:
    """Evaluates the collision rate at batches of times and keeps every row for the diagnostics."""

    def __init__(self, problem: _Problem, nodes: np.ndarray, weights: np.ndarray, max_points: int):
        self.problem, self.nodes, self.weights, self.max_points = problem, nodes, weights, max_points
        self._t: list[np.ndarray] = []
        self._rows: list[np.ndarray] = []
        self.count = 0

    def __call__(self, times: np.ndarray) -> np.ndarray:
        """dNc/dt (1/s) at ``times``; a failed peak-overlap point reads as 0 (and is remembered)."""
        times = np.asarray(times, float)
        rows = self.problem.evaluate(times, self.nodes, self.weights)
        self._t.append(times)
        self._rows.append(rows)
        self.count += times.size
        return np.nan_to_num(rows[:, 0], nan=0.0)

    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """All evaluated times (sorted) and their kernel rows."""
        t = np.concatenate(self._t)
        rows = np.concatenate(self._rows)
        t, idx = np.unique(t, return_index=True)
        return t, rows[idx]


def _grow_window(sample: _Sampler, t: np.ndarray, f: np.ndarray, segment: tuple[float, float],
                 n_fill: int) -> tuple[np.ndarray, np.ndarray]:
    """Widen (t, f) while the rate is significant at an edge, up to the segment limits.

    Steps of max(half the current span, 1/83 of the segment half-widths), as
    CARA's ephemeris extension, each filled with ``n_fill // 2`` points.
    """
    ta, tb = segment
    for _ in range(200):
        fmax = f.max()
        if fmax <= 0.0:
            break
        imax = int(np.argmax(f))
        step = max(0.5 * (t[-1] - t[0]), abs(ta) / 83.0, abs(tb) / 83.0)
        new = []
        if (imax == 0 or f[0] > RATE_CUT * fmax) and t[0] > ta:
            new.append(np.linspace(max(t[0] - step, ta), t[0], n_fill // 2 + 1)[:-1])
        if (imax == f.size - 1 or f[-1] > RATE_CUT * fmax) and t[-1] < tb:
            new.append(np.linspace(t[-1], min(t[-1] + step, tb), n_fill // 2 + 1)[1:])
        if not new:
            break
        tn = np.concatenate(new)
        t, f = _merge(t, f, tn, sample(tn))
    return t, f


def _merge(t, f, tn, fn):
    t = np.concatenate([t, tn])
    f = np.concatenate([f, fn])
    order = np.argsort(t, kind="stable")
    return t[order], f[order]


def _zoom_on_closest_approach(sample: _Sampler, t: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All rates zero: bisect around the smallest Mahalanobis distance until a rate shows or none can."""
    for _ in range(60):
        if f.max() > 0.0:
            break
        tt, rows = sample.table()
        md2 = np.where(np.isfinite(rows[:, 1]), rows[:, 1], np.inf)
        i = int(np.argmin(md2))
        if not md2[i] < kern.MD2_CUT + 200.0:
            break  # the densities never come close: Nc = 0 to float64 underflow
        j = int(np.searchsorted(t, tt[i]))
        lo, hi = max(j - 1, 0), min(j + 1, t.size - 1)
        tn = np.array([0.5 * (t[lo] + t[j]), 0.5 * (t[j] + t[hi])])
        tn = tn[(tn != t[j])]
        if tn.size == 0 or (t[hi] - t[lo]) <= 1e-9 * max(1.0, t[-1] - t[0]):
            break
        t, f = _merge(t, f, tn, sample(tn))
    return t, f


def _adaptive_simpson(sample: _Sampler, t: np.ndarray, f: np.ndarray, rtol: float,
                      min_levels: int = 1) -> tuple[float, bool]:
    """Integral of the rate over [t0, t-1] by globally adaptive Simpson quadrature on the intervals of ``t``.

    Each interval carries Simpson sums on one (S1) and two (S2) panels; its
    value is the Richardson-corrected S2 + (S2 - S1) / 15 and its error estimate
    the deliberately conservative |S2 - S1|. The first ``min_levels`` passes halve
    every interval where the rate is significant (so that coarse samples cannot
    hide structure); after that, while the summed error estimate exceeds
    rtol |Nc|, the intervals with the largest errors are halved until the rest
    are within half that budget. Each pass is one parallel batch of rate
    evaluations. Returns (Nc, converged).
    """
    span = t[-1] - t[0]
    a, b, fa, fb = t[:-1], t[1:], f[:-1], f[1:]
    m = 0.5 * (a + b)
    fm = sample(m)
    done_value = 0.0
    done_error = 0.0
    for level in range(60):
        if a.size == 0:
            return max(done_value, 0.0), True
        h = b - a
        q1, q3 = 0.5 * (a + m), 0.5 * (m + b)
        fq = sample(np.concatenate([q1, q3]))
        fq1, fq3 = fq[: a.size], fq[a.size:]
        s1 = h * (fa + 4.0 * fm + fb) / 6.0
        s2 = h * (fa + 4.0 * fq1 + 2.0 * fm + 4.0 * fq3 + fb) / 12.0
        err = np.abs(s2 - s1)  # conservative: the Richardson-corrected value is usually far better
        err[h <= 1e-9 * span] = 0.0  # cannot usefully split further
        value = s2 + (s2 - s1) / 15.0
        total = done_value + float(np.sum(value))
        budget = rtol * abs(total)
        peak = max(float(np.max(np.maximum.reduce([fa, fq1, fm, fq3, fb]))), 1e-300)
        if level < min_levels:  # resolve everything significant before trusting the estimates
            split = np.maximum.reduce([fa, fq1, fm, fq3, fb]) > RATE_CUT * peak
        else:
            if done_error + float(np.sum(err)) <= budget:
                return max(total, 0.0), True
            order = np.argsort(-err)
            rest = float(np.sum(err)) - np.cumsum(err[order])
            n_split = int(np.argmax(done_error + rest <= 0.5 * budget)) + 1
            split = np.zeros(a.size, bool)
            split[order[:n_split]] = True
        if sample.count > sample.max_points:
            return max(total, 0.0), False
        done_value += float(np.sum(value[~split]))
        done_error += float(np.sum(err[~split]))
        a, m, b = (np.concatenate([a[split], m[split]]), np.concatenate([q1[split], q3[split]]),
                   np.concatenate([m[split], b[split]]))
        fa, fm, fb = (np.concatenate([fa[split], fm[split]]), np.concatenate([fq1[split], fq3[split]]),
                      np.concatenate([fm[split], fb[split]]))
    return max(done_value + float(np.sum(value[split])), 0.0), False


def _rates_trusted(t: np.ndarray, rows: np.ndarray) -> bool:
    """No failed peak-overlap point next to a significant rate (CARA's convergence rule)."""
    failed = rows[:, 5] != kern.STATUS_OK
    if not failed.any():
        return True
    f = np.nan_to_num(rows[:, 0], nan=0.0)
    if f.max() <= 0.0:
        return not np.all(failed)
    big = f >= RATE_CUT * f.max()
    near = big.copy()
    near[1:] |= big[:-1]
    near[:-1] |= big[1:]
    return not np.any(failed & near)


def _integrate(problem: _Problem, nodes: np.ndarray, weights: np.ndarray, tau: tuple[float, float],
               window_s, rtol: float, n_initial: int, max_points: int):
    """Sample and integrate the rate with one sphere rule. Returns (nc, integrated, sampler, span, segment)."""
    sample = _Sampler(problem, nodes, weights, max_points)
    if window_s is None:
        # CARA's conjunction: start from Coppola's span, widen while the rate is significant at an edge,
        # never past the encounter segment.
        centre = 0.5 * (tau[0] + tau[1]) if all(map(math.isfinite, tau)) else 0.0
        segment = encounter_segment(problem.r1, problem.v1, problem.r2, problem.v2, problem.mu, centre)
        lo, hi = max(tau[0], segment[0]), min(tau[1], segment[1])
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            lo, hi = segment
        t = np.unique(np.concatenate([np.linspace(lo, hi, n_initial), [0.0] if lo < 0.0 < hi else []]))
        t, f = _grow_window(sample, t, f=sample(t), segment=segment, n_fill=n_initial)
    else:
        segment = window_s
        # the whole window coarsely, Coppola's linear-motion span (a fast encounter's) as finely, and TCA
        lo, hi = window_s
        grids = [np.linspace(lo, hi, n_initial)]
        if max(tau[0], lo) < min(tau[1], hi):
            grids.append(np.linspace(max(tau[0], lo), min(tau[1], hi), n_initial))
        if lo < 0.0 < hi:
            grids.append(np.zeros(1))
        t = np.unique(np.concatenate(grids))
        f = sample(t)
    t, f = _zoom_on_closest_approach(sample, t, f)
    nc, integrated = _adaptive_simpson(sample, t, f, rtol)
    return nc, integrated, sample, (float(t[0]), float(t[-1])), segment


def _peak_rate(sample: _Sampler) -> tuple[float, float]:
    """(time, rate) of the largest sampled rate."""
    t, rows = sample.table()
    f = np.nan_to_num(rows[:, 0], nan=0.0)
    i = int(np.argmax(f))
    return float(t[i]), float(f[i])


def nc3d_single(r1, v1, cov1, r2, v2, cov2, hbr: float, *, mu: float = MU_EARTH,
                window_s: float | tuple[float, float] | None = None, rtol: float = 1e-6, n_initial: int = 101,
                lebedev_order: int = 131, cross_correlation: tuple | None = None,
                max_points: int = 20000) -> Nc3DResult:
    """Nc3D of one conjunction with its diagnostics (see :func:`pc_nc3d` for the arguments).

    Inputs have no batch axes: r, v (3,), cov (6, 6), hbr a number. ``max_points``
    caps the number of rate evaluations (beyond it the result is marked not converged).

    Sphere-rule check: at the time of the peak rate the Lebedev sum is compared
    with a Gauss product rule of four times its order. If they differ by more
    than SPHERE_RTOL (the hard-body radius is large against a position sigma, so
    the flux lives on a small patch of the sphere) the whole integral is redone
    with the product rule, and the product rule itself is checked against one of
    twice its order; a difference beyond 1e-3 there marks the result unconverged.
    """
    if window_s is not None:
        lo, hi = (-abs(float(window_s)), abs(float(window_s))) if np.ndim(window_s) == 0 else map(float, window_s)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise SpaceNavError("window must be (start, end) with start < end, in s from TCA",
                                field="window_s", value=window_s)
        window_s = (lo, hi)
    problem = prepare(r1, v1, cov1, r2, v2, cov2, hbr, mu, cross_correlation)
    dr, dv = problem.r2 - problem.r1, problem.v2 - problem.v1
    tau = coppola_bounds(dr, dv, problem.cov_rel, hbr)
    nodes, weights = sphere_rule(lebedev_order)
    nc, integrated, sample, window, segment = _integrate(problem, nodes, weights, tau, window_s, rtol, n_initial,
                                                        max_points)
    rule = f"Lebedev {nodes.shape[0]}"
    sphere_ok = True
    t_peak, f_peak = _peak_rate(sample)
    if f_peak > 0.0:
        fine = gauss_product_rule(4 * lebedev_order + 1)
        f_fine = float(problem.evaluate(np.array([t_peak]), *fine)[0, 0])
        if abs(f_peak - f_fine) > SPHERE_RTOL * f_fine:
            nc, integrated, sample, window, segment = _integrate(problem, *fine, tau, window_s, rtol, n_initial,
                                                                max_points)
            rule = f"Gauss product {fine[0].shape[0]}"
            t_peak, f_peak = _peak_rate(sample)
            finer = gauss_product_rule(8 * lebedev_order + 1)
            f_finer = float(problem.evaluate(np.array([t_peak]), *finer)[0, 0])
            sphere_ok = abs(f_peak - f_finer) <= 1e-3 * f_finer
    other = False
    if window_s is None:
        # Look for further encounters inside the segment (not integrated: they are other conjunctions).
        scan = np.linspace(segment[0], segment[1], 2 * n_initial)
        scan = scan[(scan < window[0]) | (scan > window[1])]
        other = bool(scan.size and f_peak > 0.0 and np.max(sample(scan)) > RATE_CUT * f_peak)
    times, rows = sample.table()
    trusted = _rates_trusted(times, rows)
    message = ""
    if not trusted:
        message = "peak-overlap point did not converge next to a significant collision rate"
    elif not integrated:
        message = f"time integral did not reach rtol={rtol} within {max_points} rate evaluations"
    elif not sphere_ok:
        message = "the hard-body sphere is too large against the position uncertainty for the sphere rule"
    converged = trusted and integrated and sphere_ok
    f = np.nan_to_num(rows[:, 0], nan=0.0)
    nodes_used = float(np.sum(f * rows[:, 6]) / np.sum(f)) if np.sum(f) > 0 else math.nan
    nc = nc if converged else math.nan
    return Nc3DResult(nc=nc, pc=min(1.0, nc) if converged else math.nan, converged=converged, times=times,
                      rates=rows[:, 0], window=window, segment=(float(segment[0]), float(segment[1])),
                      coppola=tau, other_encounters=other, sphere_nodes=nodes_used, sphere_rule=rule,
                      reoriented=problem.reoriented, message=message)


# ----------------------------------------------------------------------------- public API

def validate_states(r1, v1, cov1, r2, v2, cov2, hbr) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """Check and broadcast state inputs; returns the batch shape and the arrays broadcast to it.

    Raises SpaceNavError naming the field for wrong shapes, non-finite values or
    a negative hard-body radius.
    """
    arrs = [check_array(r1, "r1", (3,)), check_array(v1, "v1", (3,)), check_array(cov1, "cov1", (6, 6)),
            check_array(r2, "r2", (3,)), check_array(v2, "v2", (3,)), check_array(cov2, "cov2", (6, 6)),
            check_hbr(hbr, allow_inf=False)]
    tails = (1, 1, 2, 1, 1, 2, 0)
    try:
        shape = np.broadcast_shapes(*(a.shape[:a.ndim - k] for a, k in zip(arrs, tails, strict=True)))
    except ValueError:
        raise SpaceNavError("batch shapes do not broadcast",
                            field="r1, v1, cov1, r2, v2, cov2, hbr",
                            value=[a.shape for a in arrs]) from None
    out = [np.broadcast_to(a, shape + a.shape[a.ndim - k:]) for a, k in zip(arrs, tails, strict=True)]
    return shape, out


def pc_nc3d(r1, v1, cov1, r2, v2, cov2, hbr, *, mu: float = MU_EARTH,
            window_s: float | tuple[float, float] | None = None, rtol: float = 1e-6, n_initial: int = 101,
            lebedev_order: int = 131,
            cross_correlation: tuple[float, Sequence[float], float, Sequence[float]] | None = None,
            ) -> np.ndarray | float:
    """Pc = min(1, Nc3D), Hall's (2021) 3D expected number of collisions, from states at TCA.

    Parameters
    ----------
    r1, v1, r2, v2 : (..., 3) arrays
        Positions (m) and velocities (m/s) of both objects at TCA, one inertial frame.
    cov1, cov2 : (..., 6, 6) arrays
        State covariances [r v] (m^2, m^2/s, m^2/s^2), same frame, uncorrelated
        (unless ``cross_correlation``).
    hbr : (...) array
        Combined hard-body radius (m), >= 0.
    mu : float
        Gravitational parameter (m^3/s^2).
    window_s : None, float or (start, end)
        Integration span in s from TCA. None (default): found automatically
        (Coppola bounds, widened where the rate is significant, within the
        encounter segment). A number T means (-T, T); a pair is used as given
        (CARA's Tmin/Tmax limits, e.g. for the Alfano 2009 cases).
    rtol : float
        Relative tolerance of the time integral.
    n_initial : int
        Time points of the first grid (CARA's Neph default 101).
    lebedev_order : int
        Order of the unit-sphere rule (131: 5810 Lebedev nodes, CARA's default).
    cross_correlation : (sigma1, g1, sigma2, g2) or None
        Covariance cross-correlation from a common atmospheric-density error
        (Casali et al. 2018, AAS 18-272, eq. 11): DCP sigmas and (6,) sensitivity
        vectors [m, m/s] in the same inertial frame; one conjunction only.

    Returns
    -------
    Pc (...) as an array, or a float for scalar input. NaN where the peak-overlap
    iteration failed next to a significant rate (CARA's non-convergence).
    Conjunctions are evaluated one after the other, each with about 1000 rate
    evaluations in parallel batches: ~0.1 s per conjunction on two cores.

    Raises
    ------
    SpaceNavError for wrong shapes, non-finite values, a negative ``hbr`` or an
    unbound orbit.
    """
    shape, (r1, v1, c1, r2, v2, c2, h) = validate_states(r1, v1, cov1, r2, v2, cov2, hbr)
    if cross_correlation is not None and shape != ():
        raise SpaceNavError("cross_correlation is supported for a single conjunction only",
                            field="cross_correlation", value=shape)
    out = np.empty(shape)
    for idx in np.ndindex(shape):
        if h[idx] == 0.0:
            out[idx] = 0.0
            continue
        res = nc3d_single(r1[idx], v1[idx], c1[idx], r2[idx], v2[idx], c2[idx], float(h[idx]), mu=mu,
                          window_s=window_s, rtol=rtol, n_initial=n_initial, lebedev_order=lebedev_order,
                          cross_correlation=cross_correlation)
        out[idx] = res.pc
    return scalar_or_array(out)


register_pc_method(
    "nc3d", pc_nc3d,
    "3D expected number of collisions (curvilinear, long/slow encounters)",
    "Hall 2021, J. Spacecraft and Rockets 58(3) 715-728 (CARA Pc3D_Hall)",
    inputs="states",
    validity="any single, isolated conjunction of two bound orbits under two-body motion, including slow, "
             "long-duration encounters where the 2D Pc fails; Pc = min(1, Nc) for an isolated encounter",
)
