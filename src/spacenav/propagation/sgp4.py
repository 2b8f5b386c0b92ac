"""SGP4 propagation of objects given by mean elements (TLE / OMM), as an engine plug-in.

Model ``"sgp4"`` (``ModelSettings(propagator="sgp4")``):

- every object given by :class:`~spacenav.model.MeanElements` moves by SGP4 (the
  ``sgp4`` library's C++ kernel, vectorized with ``SatrecArray``), its TEME states
  rotated to EME2000 at each instant (:func:`spacenav.core.frames.teme_to_eme2000`,
  TT = UTC + 69.184 s); objects given by a state or Keplerian elements move by two-body
  motion from that state, as with ``"kepler"``;
- the protected object, when it has mean elements, follows its SGP4 trajectory
  ``s_ref(t)`` until its first burn; after a burn its state is the SGP4 reference plus the
  burn's effect computed with two-body dynamics (:func:`add_two_body_deviation`):
  ``s_ref(t) + Q_ref(t)^T Q_K(t) [K(s, t0 -> t) - K(s_ref(t0), t0 -> t)]``, ``s`` being the
  state at the segment start ``t0`` (post-burn), ``K`` two-body propagation and ``Q`` the
  RTN axes of the SGP4 reference and of its two-body twin ``K(s_ref(t0))``. The deviation
  is thus kept in the orbit's local frame, which matters: the two-body twin's orbit plane
  does not regress with J2 (4 deg/day at 53 deg inclination), so the deviation taken in
  inertial axes turns away from the true one (12 % of a along-track drift after a day).
  Without a burn the deviation is exactly zero and the trajectory is SGP4's. Measured
  against a numerical J2 integration (``tests/test_sgp4_propagator.py``): after 0.1 m/s
  along-track, 0.15-0.6 % of the deviation at 1 to 24 h (69-153 m of 26 km after a
  day); radial and normal burns 1-26 m after a day.

Accelerations (used only as the derivative in the TCA Newton iteration; the TCA itself
is the root of the range rate computed from the states above) are two-body.
"""

from __future__ import annotations

import numpy as np

from ..core import frames
from ..model import MeanElements, Situation
from ..teme import TemeRotation, sgp4_eme2000
from .propagator import KeplerPropagator, reference_plus_two_body_deviation

__all__ = ["SGP4Propagator", "TemeRotation", "add_two_body_deviation", "sgp4_eme2000"]


def add_two_body_deviation(reference: np.ndarray, twin: np.ndarray, maneuvered_twin: np.ndarray) -> np.ndarray:
    """A reference trajectory moved by the deviation that two-body dynamics predicts.

    Parameters
    ----------
    reference : (..., 6) states (m, m/s) of the unmaneuvered reference (e.g. SGP4), ECI.
    twin : (..., 6) two-body propagation of the reference's state at the segment start.
    maneuvered_twin : (..., 6) two-body propagation of the maneuvered state at the segment start.

    Returns
    -------
    (..., 6) ``reference + Q_ref^T Q_twin (maneuvered_twin - twin)``, position and velocity
    deviation each rotated from the twin's RTN axes to the reference's
    (:func:`spacenav.core.frames.rtn_basis`).
    """
    return frames.carry_deviation(reference, twin, maneuvered_twin)


class SGP4Propagator(KeplerPropagator):
    """SGP4 for objects with mean elements, two-body for the others and for the maneuver's
    effect on the protected object (see the module text)."""

    name = "sgp4"

    def __init__(self, situation: Situation) -> None:
        self.situation = situation
        self.mu = situation.model.mu
        self.start_mjd2000 = situation.start_mjd2000
        prot = situation.protected
        self._protected_satrec = prot.state.satrec() if isinstance(prot.state, MeanElements) else None
        objs = situation.objects
        self._sgp4_rows = np.array([k for k, o in enumerate(objs) if isinstance(o.state, MeanElements)], dtype=np.intp)
        self._satrecs = [objs[k].state.satrec() for k in self._sgp4_rows]
        self._names = [f"objects[{k}] ({objs[k].name})" for k in self._sgp4_rows]
        start = situation.start_mjd2000
        self._rotation = TemeRotation(start, situation.duration_s)
        # two-body states at the start for the objects without mean elements (rows of the others unused)
        self.object_states0 = np.zeros((len(objs), 6))
        for k, o in enumerate(objs):
            if not isinstance(o.state, MeanElements):
                self.object_states0[k] = self._state_at_start(o, start)
        if self._satrecs:
            self.object_states0[self._sgp4_rows] = self._sgp4_objects(np.zeros(1))[:, 0]
        self.protected_two_body = self._protected_satrec is None
        self.objects_two_body = self._sgp4_rows.size == 0
        if self._protected_satrec is not None:
            self.protected_state0 = self._reference(np.zeros(1))[0]
        else:
            self.protected_state0 = self._state_at_start(prot, start)

    # ------------------------------------------------------------------ SGP4 evaluations

    def _sgp4_objects(self, t: np.ndarray) -> np.ndarray:
        return sgp4_eme2000(self._satrecs, self.start_mjd2000, t, self._names, self._rotation)

    def _reference(self, t: np.ndarray) -> np.ndarray:
        """Unmaneuvered SGP4 states of the protected object at times t (any shape; NaN -> NaN)."""
        t = np.asarray(t, dtype=float)
        out = np.full((*t.shape, 6), np.nan)
        finite = np.isfinite(t)
        times, inverse = np.unique(t[finite], return_inverse=True)
        if times.size:
            states = sgp4_eme2000([self._protected_satrec], self.start_mjd2000, times,
                                  [f"the protected object ({self.situation.protected.name})"], self._rotation)[0]
            out[finite] = states[inverse]
        return out

    # ------------------------------------------------------------------ the interface

    def propagate(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
        if self._protected_satrec is None:
            return self._two_body(states, t0, t)
        return reference_plus_two_body_deviation(self._reference, self._two_body, states, t0, t)

    def object_states(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        out = super().object_states(t)
        if self._satrecs:
            out[self._sgp4_rows] = self._sgp4_objects(t)
        return out

    def object_states_at(self, index: np.ndarray, t: np.ndarray) -> np.ndarray:
        index = np.asarray(index, dtype=np.intp)
        t = np.asarray(t, dtype=float)
        out = super().object_states_at(index, t)
        for j, k in enumerate(self._sgp4_rows):
            rows = np.nonzero(index == k)[0]
            if rows.size:
                out[rows] = sgp4_eme2000([self._satrecs[j]], self.start_mjd2000, t[rows], [self._names[j]],
                                         self._rotation)[0]
        return out
