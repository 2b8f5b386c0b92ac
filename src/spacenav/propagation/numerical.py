"""Numerical propagation (model ``"numerical"``): Earth's zonal harmonics and atmospheric drag,
integrated by heyoka's Taylor method.

Forces on every object, in EME2000 (m, m/s, s):

- **gravity**: EGM2008 to degree ``gravity_degree`` and order 0 (the zonal harmonics J2..Jn;
  degree 0: a point mass), with the situation's mu and EGM2008's reference radius
  (``heyoka.model.egm2008_acc``, its tide-free coefficients). The zonal field is taken about the
  Earth's rotation axis: positions are rotated into the true-of-date frame of the situation's start
  (IAU-76/80 precession-nutation, :func:`spacenav.core.frames.tod_to_eme2000_matrix`) and the
  acceleration back. That frame is frozen over the situation (the pole moves 1" in a week);
- **drag**, for an object with a ballistic coefficient ``B = Cd A / m``
  (``SpaceObject.ballistic_coefficient_m2_kg``): ``a = -1/2 B rho |v_r| v_r`` with the velocity
  relative to the atmosphere ``v_r = v - omega x r``, the atmosphere turning with the Earth at
  :data:`~spacenav.constants.EARTH_ROTATION_RATE_RAD_S` about the same axis, and the density of
  ``density_model`` (:mod:`spacenav.propagation.atmosphere`: the exponential atmosphere).

Each object, the protected one included, is integrated once per situation from its own epoch
state, forward and backward over the interval and a day either side, with heyoka's continuous
output (the Taylor polynomials of every step: states at any time to the integrator's accuracy,
machine precision per step). An object that comes down to 80 km is an error naming it and the
epoch. The protected object's maneuvered states are its numerical reference plus the burn's effect
computed with two-body dynamics, the deviation carried in the orbit's local frame
(:func:`spacenav.propagation.propagator.reference_plus_two_body_deviation`, as for SGP4): the
reference has the perturbations, the deviation has them to first order only (measured:
``tests/test_numerical_propagator.py``).

Why heyoka: a Taylor integrator compiled (LLVM) from the force model's expressions — machine
precision at ~2 ms per object-day for J2..J6 and drag, continuous output, runtime parameters (one
compiled integrator serves every object and situation), variational equations for the state
transition matrix (the next steps of issue 17), MPL-2.0. The integrator is compiled on first use
(~2 s; heyoka keeps a disk cache, ``~/.cache/heyoka``).
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from ..constants import (
    EARTH_EQUATORIAL_RADIUS_M,
    EARTH_FLATTENING,
    EARTH_ROTATION_RATE_RAD_S,
    SECONDS_PER_DAY,
)
from ..core.frames import TT_MINUS_UTC_S, tod_to_eme2000_matrix
from ..epochs import JD_MJD2000, mjd2000_to_iso
from ..errors import ScenarioError
from .atmosphere import DENSITY_MODELS, EXPONENTIAL_TABLE
from .propagator import KeplerPropagator, reference_plus_two_body_deviation

if TYPE_CHECKING:  # a plug-in takes the domain's Situation but never imports the domain
    from ..model import Situation

__all__ = ["MAX_GRAVITY_DEGREE", "REENTRY_ALTITUDE_M", "NumericalPropagator", "Trajectory", "integrator"]

#: highest degree of the zonal field (the integrator's size grows with it)
MAX_GRAVITY_DEGREE = 20
#: an object whose geocentric altitude falls below this has re-entered (m)
REENTRY_ALTITUDE_M = 80e3
#: each trajectory reaches this far beyond the situation's interval (s)
MARGIN_S = SECONDS_PER_DAY
#: density bands the integrator holds: from 100 km up (an orbit below re-enters within minutes)
_BANDS = tuple(row for row in EXPONENTIAL_TABLE if row[0] >= 100.0)
#: runtime parameters: [0] B = Cd A / m (m^2/kg), [1:10] the EME2000 -> true-of-date rotation, row-major
_N_PARS = 10


def _density_expression(hy, h):
    """The exponential atmosphere's density (kg/m^3) at the altitude expression ``h`` (m)."""
    h0, rho0, scale = _BANDS[0]
    density = rho0 * hy.exp(-(h - h0 * 1e3) / (scale * 1e3))
    for h0, rho0, scale in _BANDS[1:]:
        density = hy.select(hy.gte(h, h0 * 1e3), rho0 * hy.exp(-(h - h0 * 1e3) / (scale * 1e3)), density)
    return density


@functools.cache
def integrator(gravity_degree: int, density_model: str, mu: float):
    """The compiled heyoka integrator (``heyoka.taylor_adaptive``) of the force model; runtime
    parameters: ``[B, M00, M01, ..., M22]`` with ``M`` the EME2000 -> true-of-date rotation; a
    terminal event at :data:`REENTRY_ALTITUDE_M`. Built once per process and force model."""
    import heyoka as hy

    x, y, z, vx, vy, vz = hy.make_vars("x", "y", "z", "vx", "vy", "vz")
    m = [hy.par[1 + k] for k in range(9)]
    r_tod = [m[3 * i] * x + m[3 * i + 1] * y + m[3 * i + 2] * z for i in range(3)]
    v_tod = [m[3 * i] * vx + m[3 * i + 1] * vy + m[3 * i + 2] * vz for i in range(3)]
    acc = hy.model.egm2008_acc(r_tod, gravity_degree, 0, mu=mu, a=hy.model.get_egm2008_a())
    if density_model == "exponential":
        radius = hy.sqrt(r_tod[0] ** 2 + r_tod[1] ** 2 + r_tod[2] ** 2)
        h = radius - EARTH_EQUATORIAL_RADIUS_M * (1.0 - EARTH_FLATTENING * (r_tod[2] / radius) ** 2)
        w = EARTH_ROTATION_RATE_RAD_S
        v_rel = [v_tod[0] + w * r_tod[1], v_tod[1] - w * r_tod[0], v_tod[2]]
        k = -0.5 * hy.par[0] * _density_expression(hy, h) * hy.sqrt(sum(c**2 for c in v_rel))
        acc = [a + k * c for a, c in zip(acc, v_rel, strict=True)]
    acc_eme2000 = [m[i] * acc[0] + m[3 + i] * acc[1] + m[6 + i] * acc[2] for i in range(3)]  # M^T a
    floor = EARTH_EQUATORIAL_RADIUS_M + REENTRY_ALTITUDE_M
    reentry = hy.t_event(x**2 + y**2 + z**2 - floor**2)
    return hy.taylor_adaptive([(x, vx), (y, vy), (z, vz), (vx, acc_eme2000[0]), (vy, acc_eme2000[1]),
                               (vz, acc_eme2000[2])], np.zeros(6), pars=np.zeros(_N_PARS), t_events=[reentry])


class Trajectory:
    """One object's numerical trajectory: integrated from its state at ``epoch_s`` (s from the
    situation start) forward to ``end_s`` and backward to ``start_s``, kept as continuous output.

    ``states(t)`` gives (T, 6) EME2000 states (m, m/s) at times t (T,) s; times outside
    [start_s, end_s] are integrated on demand.
    """

    def __init__(self, ta, pars: np.ndarray, state: np.ndarray, epoch_s: float, start_s: float, end_s: float,
                 label: str, start_mjd2000: float) -> None:
        self._ta, self._pars, self._state0, self.epoch_s = ta, np.array(pars), np.array(state, float), float(epoch_s)
        self.label, self._start_mjd2000 = label, start_mjd2000
        self.start_s, self.end_s = min(start_s, self.epoch_s), max(end_s, self.epoch_s)
        self._forward = self._dense(self.end_s)
        self._backward = self._dense(self.start_s)

    def _reset(self) -> None:
        self._ta.time = self.epoch_s
        self._ta.state[:] = self._state0
        self._ta.pars[:] = self._pars

    def _check(self, outcome) -> None:
        import heyoka as hy

        if outcome[0] not in (hy.taylor_outcome.time_limit, hy.taylor_outcome.success):
            when = mjd2000_to_iso(self._start_mjd2000 + self._ta.time / SECONDS_PER_DAY)
            raise ScenarioError(f"{self.label} re-enters (altitude below {REENTRY_ALTITUDE_M / 1e3:g} km) at {when}: "
                                "the numerical propagator cannot follow it", field="state", value=self.label)

    def _dense(self, until_s: float):
        self._reset()
        if until_s == self.epoch_s:
            return None
        outcome = self._ta.propagate_until(until_s, c_output=True)
        self._check(outcome)
        return outcome[4]

    def states(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        out = np.full((t.size, 6), np.nan)
        for part, lo, hi in ((self._forward, self.epoch_s, self.end_s), (self._backward, self.start_s, self.epoch_s)):
            rows = np.nonzero((t >= lo) & (t <= hi))[0]
            if rows.size:
                out[rows] = self._state0 if part is None else np.atleast_2d(part(t[rows]))
        outside = np.nonzero(np.isfinite(t) & ((t < self.start_s) | (t > self.end_s)))[0]
        for sign in (1.0, -1.0):
            rows = outside[np.sign(t[outside] - self.epoch_s) == sign]
            if rows.size:
                order = rows[np.argsort(sign * t[rows], kind="stable")]
                self._reset()
                grid = np.concatenate([[self.epoch_s], t[order]])
                outcome = self._ta.propagate_grid(grid)
                self._check(outcome)
                out[order] = outcome[-1][1:]
        return out


class NumericalPropagator(KeplerPropagator):
    """Every object integrated numerically (J2..Jn and drag, see the module text); the protected
    object's maneuvers carried as two-body deviations from its numerical reference."""

    name = "numerical"
    protected_two_body = False
    objects_two_body = False

    def __init__(self, situation: Situation) -> None:
        model = situation.model
        self.situation = situation
        self.mu = model.mu
        degree, density = model.gravity_degree, model.density_model
        if density not in DENSITY_MODELS:
            raise ScenarioError(f"unknown density model (known: {', '.join(DENSITY_MODELS)})", field="density_model",
                                value=density)
        ta = integrator(int(degree), density, float(model.mu))
        start = situation.start_mjd2000
        jd_tt = JD_MJD2000 + start + TT_MINUS_UTC_S / SECONDS_PER_DAY
        to_tod = tod_to_eme2000_matrix(jd_tt).T  # EME2000 -> true of date at the start
        span = (-MARGIN_S, situation.duration_s + MARGIN_S)

        def trajectory(obj, label: str) -> Trajectory:
            drag = obj.ballistic_coefficient_m2_kg if density != "none" else None
            pars = np.concatenate([[0.0 if drag is None else drag], to_tod.ravel()])
            epoch_s = (obj.epoch_mjd2000 - start) * SECONDS_PER_DAY
            return Trajectory(ta, pars, obj.state_vector(self.mu), epoch_s, *span, label, start)

        self.protected = trajectory(situation.protected, f"the protected object ({situation.protected.name})")
        self.objects = [trajectory(o, f"objects[{k}] ({o.name})") for k, o in enumerate(situation.objects)]
        self.protected_state0 = self.protected.states(np.zeros(1))[0]
        self.object_states0 = (np.array([o.states(np.zeros(1))[0] for o in self.objects]) if self.objects
                               else np.zeros((0, 6)))

    def _reference(self, t: np.ndarray) -> np.ndarray:
        """Unmaneuvered states (..., 6) of the protected object at times t (...,) s (NaN -> NaN)."""
        t = np.asarray(t, dtype=float)
        out = np.full((*t.shape, 6), np.nan)
        finite = np.isfinite(t)
        times, inverse = np.unique(t[finite], return_inverse=True)
        if times.size:
            out[finite] = self.protected.states(times)[inverse]
        return out

    def propagate(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
        return reference_plus_two_body_deviation(self._reference, self._two_body, states, t0, t)

    def object_states(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if not self.objects:
            return np.zeros((0, t.size, 6))
        return np.stack([o.states(t) for o in self.objects])

    def object_states_at(self, index: np.ndarray, t: np.ndarray) -> np.ndarray:
        index, t = np.asarray(index, dtype=np.intp), np.asarray(t, dtype=float)
        out = np.empty((index.size, 6))
        for k in np.unique(index):
            rows = np.nonzero(index == k)[0]
            out[rows] = self.objects[k].states(t[rows])
        return out
