"""The propagator interface and the two-body propagator (model ``"kepler"``).

See :mod:`spacenav.propagation` for the interface's three questions; a subclass answers them for
one situation.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..core import frames, kepler

if TYPE_CHECKING:  # a plug-in takes the domain's Situation but never imports the domain
    from ..model import Situation


class Propagator:
    """Base class. Subclasses implement :meth:`propagate` and :meth:`acceleration`."""

    name = "base"
    #: True when :meth:`propagate` is two-body motion for every state: then the engine builds the
    #: maneuvered grid and the auto agent's model flies plans with the compiled loops of
    #: :mod:`spacenav.core.impulsive` instead
    protected_two_body = False
    #: True when every other object moves on a Kepler orbit from ``object_states0`` (then the engine
    #: refines TCAs in one compiled loop, :mod:`spacenav.core.tca`)
    objects_two_body = False
    #: how much farther than two-body dynamics a burn can move the protected object from its
    #: unmaneuvered trajectory, as a factor on :func:`spacenav.core.impulsive.deviation_bound`: the
    #: maneuvered screening examines only the grid steps that bound can reach. 1 where the deviation is
    #: two-body's (kepler; sgp4 carries the two-body deviation), above 1 for a propagator whose
    #: deviations feel other forces
    deviation_bound_scale = 1.0
    #: True when :meth:`propagate` carries maneuvers by an expansion that :meth:`integrating` can
    #: replace by full integration (the numerical propagator): the optimizer confirms its plan so
    approximates_maneuvers = False

    def __init__(self, situation: Situation) -> None:
        self.situation = situation
        self.mu = situation.model.mu
        start = situation.start_mjd2000
        self.protected_state0 = self._state_at_start(situation.protected, start)
        self.object_states0 = (
            np.array([self._state_at_start(o, start) for o in situation.objects])
            if situation.objects else np.zeros((0, 6))
        )

    def _state_at_start(self, obj, start_mjd2000: float) -> np.ndarray:
        state = obj.state_vector(self.mu)
        t0 = (obj.epoch_mjd2000 - start_mjd2000) * SECONDS_PER_DAY
        return self._two_body(state[None, :], np.array([t0]), np.zeros((1, 1)))[0, 0]

    def _two_body(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
        return kepler.propagate(states, np.asarray(t, float) - np.asarray(t0, float)[:, None], self.mu)

    def propagate(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Protected-object states (B, 6) given at times t0 (B,), evaluated at times t (B, T)
        -> (B, T, 6); times in s from the situation start, NaN in t gives NaN rows."""
        raise NotImplementedError

    def segment_states(self, seg_state: np.ndarray, seg_t: np.ndarray, plan: np.ndarray, seg: np.ndarray,
                       t: np.ndarray) -> np.ndarray:
        """:meth:`propagate` of plans' trajectory segments: states (C, 6) at times t (C,) s on segment
        ``seg`` (C,) of plan ``plan`` (C,), the segments starting from seg_state (P, S, 6) at seg_t
        (P, S) s (the engine's TCA refinement asks this again and again for one evaluation's segments,
        which must not change in place between calls)."""
        return self.propagate(seg_state[plan, seg], seg_t[plan, seg], np.asarray(t, dtype=float)[:, None])[:, 0]

    def refinement_terms(self, seg_state: np.ndarray, seg_t: np.ndarray, t_min: float, t_max: float):
        """The terms of :func:`spacenav.core.tca.refine_expanded`, the compiled TCA refinement of
        numerically integrated trajectories, for TCAs between t_min and t_max s on the segments
        seg_state (P, S, 6) at seg_t (P, S) s; None when the propagator has none (then the engine
        refines with :meth:`segment_states`). Here None."""
        return None

    def screening_states(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray, tolerance_m: float) -> np.ndarray:
        """:meth:`propagate` for the screening grid, whose states may be off by up to ``tolerance_m``
        (m) where that saves work (the TCAs are refined with :meth:`propagate`). Here: propagate."""
        return self.propagate(states, t0, t)

    def screening_expansion(self, seg_state: np.ndarray, seg_t: np.ndarray, tolerance_m: float):
        """The compiled model of :meth:`screening_states` that the screening kernel evaluates at the
        grid points it reads, for maneuvered segments starting from seg_state (P, S, 6) at seg_t (P, S)
        s; None when the propagator has none (then the engine asks :meth:`screening_states` first).
        Here None."""
        return None

    def prepare_grid(self, t: np.ndarray) -> None:
        """The engine's screening grid, times t (K,) s from start, at which it asks for states on every
        evaluation: a propagator may precompute what it needs there. Here nothing."""

    def acceleration(self, states: np.ndarray) -> np.ndarray:
        """Acceleration (..., 3) in m/s^2 of states (..., 6): used to refine TCAs."""
        raise NotImplementedError

    def object_states(self, t: np.ndarray) -> np.ndarray:
        """All objects at times t (T,) s from start -> (N, T, 6)."""
        t = np.asarray(t, dtype=float)
        n = self.object_states0.shape[0]
        return self._two_body(self.object_states0, np.zeros(n), np.broadcast_to(t, (n, t.size)))

    def object_states_at(self, index: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Objects ``index`` (C,) at times ``t`` (C,) s from start -> (C, 6)."""
        index = np.asarray(index, dtype=np.intp)
        return self._two_body(self.object_states0[index], np.zeros(index.size), np.asarray(t, float)[:, None])[:, 0]

    def integrating(self) -> contextlib.AbstractContextManager:
        """A context within which :meth:`propagate` integrates maneuvered states in full, for a
        propagator that :attr:`approximates_maneuvers`; here :meth:`propagate` is already its model."""
        return contextlib.nullcontext(self)

    def transition(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
        """State transition matrices ``d s(t) / d s(t0)`` (C, 6, 6) of the protected trajectories
        through ``states`` (C, 6) at times t0 (C,), to times t (C,) s. Here two-body
        (:func:`spacenav.core.kepler.transition_matrices`): exact for ``kepler``, an approximation
        of the perturbed motion for the others unless they override it."""
        return kepler.transition_matrices(states, np.asarray(t, float) - np.asarray(t0, float), self.mu)

    def epoch_transition(self, k: int, t: np.ndarray) -> np.ndarray:
        """State transition matrices ``d s(t) / d s(t_epoch)`` (T, 6, 6) of one object's unmaneuvered
        trajectory from its own epoch to times t (T,) s from start; ``k`` 0 is the protected object,
        ``1 + i`` object ``i``. Here two-body from the object's state at its epoch (for SGP4 objects
        the osculating state at the element epoch: an approximation)."""
        obj = self.situation.protected if k == 0 else self.situation.objects[k - 1]
        t = np.asarray(t, dtype=float).reshape(-1)
        epoch_s = (obj.epoch_mjd2000 - self.situation.start_mjd2000) * SECONDS_PER_DAY
        state = obj.state_vector(self.mu)
        return self.transition(np.broadcast_to(state, (t.size, 6)), np.full(t.size, epoch_s), t)


class KeplerPropagator(Propagator):
    """Two-body motion around a point mass (the paper's and the original's model)."""

    name = "kepler"
    protected_two_body = True
    objects_two_body = True

    def propagate(self, states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
        return self._two_body(states, t0, t)

    def acceleration(self, states: np.ndarray) -> np.ndarray:
        return kepler.two_body_acceleration(np.asarray(states)[..., :3], self.mu)


def reference_plus_two_body_deviation(reference: Callable[[np.ndarray], np.ndarray],
                                      two_body: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
                                      states: np.ndarray, t0: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Protected states (B, 6) given at times t0 (B,), at times t (B, T) -> (B, T, 6): the
    unmaneuvered ``reference(t)`` (SGP4, numerical) moved by the deviation that two-body dynamics
    ``two_body(states, t0, t)`` predicts for the rows off the reference (after a burn), the
    deviation carried in the orbit's local frame (:func:`spacenav.core.frames.carry_deviation`):
    ``s_ref(t) + Q_ref^T Q_K [K(s, t0 -> t) - K(s_ref(t0), t0 -> t)]``. Rows on the reference are
    the reference exactly."""
    states = np.asarray(states, dtype=float)
    t0 = np.asarray(t0, dtype=float)
    t = np.asarray(t, dtype=float)
    ref0 = reference(t0)
    out = reference(t)
    rows = np.nonzero(np.any(states - ref0 != 0.0, axis=1))[0]
    if rows.size:
        out[rows] = frames.carry_deviation(out[rows], two_body(ref0[rows], t0[rows], t[rows]),
                                           two_body(states[rows], t0[rows], t[rows]))
    return out
