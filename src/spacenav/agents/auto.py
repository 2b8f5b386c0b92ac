"""The default agent ``auto``: physics-based starts over the whole maneuver window, refined on
the true evaluator by several CMA-ES searches, for 1..M impulses in turn (issue 13).

Stages, for M impulses (``AutoAgent``; ``auto_runs`` runs M = 1, 2, ... in turn, each larger
search started from the smaller one's answer, so allowing one more impulse never gives a worse
plan):

1. **Linear map** (:class:`LinearEncounters`, no evaluation of the environment): for burn
   epochs every 1/16 orbit across the window, the state transition of the protected orbit from
   the burn to each unmaneuvered TCA, by central differences of the situation's own propagator,
   projected on that conjunction's encounter plane: a 2x3 matrix G per (epoch, conjunction),
   miss(dv) = miss0 - G dv (Alfano 2007's linear encounter; Bombardelli & Hernando-Ayuso 2015
   use the same map to place optimal impulses).
2. **Surrogate search**: per epoch, impulses along a set of directions (RTN axes, a Fibonacci
   sphere and, per conjunction, the direction that moves its miss farthest in its covariance's
   metric: the top right singular vector of C^-1/2 G) at log-spaced magnitudes, scored by the
   situation's own reward with the linearized Pc (each conjunction's unmaneuvered Pc times
   exp(-(q(dv) - q0)/2), q the squared Mahalanobis miss), the exact fuel and the exact element
   deviations of the post-burn orbit. The same scan scores *burn + return pairs*: the burn, and
   minus it a whole number of the new orbit's periods later after the last dangerous
   conjunction, which restores a, e, i, Omega, omega (only the phase stays shifted). Single burns
   are also placed where an element's deviation crosses zero between two epochs (``valley_burns``:
   the reward is V-shaped in burn epoch there).
3. **Search on the known conjunctions** (:class:`KnownConjunctions`: the unmaneuvered passes
   followed on the maneuvered trajectory, burns applied exactly): a lockstep CMA-ES
   (:class:`~spacenav.agents.cma_batch.BatchCMA`) from each of the best surrogate candidates of
   distinct epochs, burn + return pairs (the return as late as the window allows, and the first
   whole period after the next conjunction) and, for M > 1, the best (M - 1)-impulse plan with
   each single burn added, and large burns with a *repair burn* after the last conjunction
   (``_repairs``: Gauss-Newton on the end deviations, the weighted L1 norm of the reward below
   its thresholds minimized by reweighted least squares).
4. **True evaluation** of those starts and the searches' bests, each at the dv scale factors of
   ``LADDER`` (a start the models put just at a threshold may be just past it): one
   ``evaluate`` call.
5. **Relook and local refinement**: long CMA-ES searches on the known-conjunction model from the
   best true starts (each at its best rung) with small first steps (the optimum usually lies
   in a narrow valley of the reward: a deviation at zero, a Pc at its threshold), for one impulse
   also searches along the valleys in burn epoch (``_valleys``: dv searched, the epoch solved to
   the deviation's zero), their bests evaluated truly, then CMA-ES searches on the true evaluator
   from the best few, in the
   out-of-plane, auto-timed space (any epoch in the window, any RTN dv), all asked and told
   together.
6. **Polish**: the common magnitude of the best plan's impulses, two rounds of ``POLISH``
   factors (the min-dv objective's optimum lies exactly on its Pc limit).

The result is never worse than "no maneuver" (the loop's first candidate) nor than the
(M - 1)-impulse answer (a candidate of the M search).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import ELEMENT_NAMES, SECONDS_PER_DAY
from ..core import frames, impulsive, kepler, linear_pc
from ..engine import PlanBatch
from ..engine.environment import Environment, deviation_values
from ..engine.outcome import APPROACH_KINDS
from ..model import ManeuverPlan
from ..reward import DEFAULT_PC_MAX
from .base import Agent
from .cma_batch import BatchCMA
from .space import Danger, ManeuverSpace

#: a pass a maneuver creates joins the known-conjunction model when its Pc is at least this fraction
#: of the Pc threshold (below, it costs less than 1e-3 of the paper's reward)
LEARN_PC_FRACTION = 1e-3
#: passes of one object closer in time than this fraction of an orbit are the same pass
SAME_PASS_PERIODS = 0.1
#: created passes the model learns at most
LEARN_MAX = 32
#: when the first true evaluation teaches the model created passes, the relook also starts from
#: this many of the starts the model rated best before
RELEARN_STARTS = 4
#: burn epochs of the surrogate scan per orbital period
EPOCHS_PER_PERIOD = 16
#: single burns at the zero of a deviation between two scan epochs kept per epoch, and the
#: regula-falsi steps to that zero (``valley_burns``)
VALLEYS_PER_EPOCH = 4
VALLEY_BURN_STEPS = 2
#: dv magnitudes of the surrogate scan (log-spaced, fractions of the largest impulse allowed)
MAGNITUDES = np.geomspace(1e-4, 1.0, 25)
#: central-difference step of the state transition (m/s)
_FD_DV = 1e-3
#: dv scale factors at which each start is evaluated on the true evaluator: a start the linear
#: model puts just at a threshold (the reward's knee, the min-dv Pc limit) may be just past it
LADDER = (1.0, 1.01, 1.03, 1.1)
#: most burn epochs tried for the correcting burn (every 1/16 orbit from the last conjunction to
#: the window's end, or fewer)
CORRECTION_EPOCHS = 32
#: Gauss-Newton steps and reweighted least-squares iterations of a repair burn, and the scales
#: tried of each
REPAIR_ITERATIONS = 4
REPAIR_NEWTON = 3
REPAIR_SCALES = (0.5, 0.8, 1.0)
#: the repair burn's epochs per orbit about the best of the coarse ones
REPAIR_FINE_PER_PERIOD = 64
#: single burns searched again as starts of the M > 1 searches (the M = 1 search had them all),
#: and half as many burn + return pairs (up to two plans each) in the M > 2 searches (the M = 2
#: search had them all, and the repaired single burns)
SINGLES_AGAIN = 8
#: burn + return pairs whose burn is also tried with a free correcting burn (``_corrected``)
CORRECTED_BASES = 6
#: generations and first-step scale (of ``_stds``) of the long searches on the known-conjunction
#: model from the best true starts (stage 5a)
RELOOK_GENERATIONS = 60
RELOOK_POPSIZE = 64
RELOOK_STD = 0.3
#: generations, population and regula-falsi steps of the valley searches of one-impulse plans (stage 5a)
VALLEY_GENERATIONS = 30
VALLEY_POPSIZE = 16
VALLEY_STEPS = 3
#: scan candidates (best first) searched along valleys too, beside the best true starts
VALLEY_STARTS = 8
#: first-step scale of the refinement on the true evaluator (stage 5b)
REFINE_STD = 0.3
#: Settings of the searches for M >= 3 impulses, which start from the (M - 1)-impulse answer: a
#: third impulse improved the two-impulse answer by at most 0.8 % in every case measured (the
#: benchmark's 120 cases: issue 13's closing note), so its searches are lighter — half the merged
#: starts, half the relooks, half the true refinement.
LATER_IMPULSES = {"starts": 16, "relook_starts": 6, "evaluations": 600}
#: Settings of the searches of ``nn-auto``, started from the policy network's candidates (``warm``):
#: fewer starts of the scan, relooks and true refinement (docs/learning.md: their choice and measure)
WARM_STARTED = {"starts": 8, "relook_starts": 4, "evaluations": 150}
#: dv scale factors of the final polish, two rounds (the second about the first's best): the
#: common magnitude of the best plan's impulses, to meet a threshold exactly
POLISH = np.concatenate([np.geomspace(0.85, 1.0, 12), np.geomspace(1.0, 1.15, 12)[1:]])


def fibonacci_sphere(n: int) -> np.ndarray:
    """n unit vectors (n, 3) spread evenly over the sphere (the golden-angle spiral)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5.0**0.5) * k
    rho = np.sqrt(1.0 - z**2)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)


def encounter_reference(env: Environment, outcomes, row: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """One approach (a row of ``outcomes``) as the linear encounter model sees it: the encounter
    plane's axes (2, 3) (ECI rows: the miss direction perpendicular to the relative velocity, and
    w x that), the miss there (2,) (m), the inverse of the combined position covariance
    projected on it (2, 2) (m^-2) and the log of the approach's Pc (of the small-disc form where
    the Pc underflows)."""
    p_state, o_state, cov_p, cov_o, hbr = env._approach_inputs(outcomes, row)
    dr, w = o_state[:3] - p_state[:3], o_state[3:] - p_state[3:]
    w_hat = w / np.linalg.norm(w)
    e1 = dr - (dr @ w_hat) * w_hat
    if np.linalg.norm(e1) < 1e-6 * max(np.linalg.norm(dr), 1.0):  # a head-on hit: any axis
        e1 = np.cross(w_hat, p_state[:3])
    e1 /= np.linalg.norm(e1)
    basis = np.array([e1, np.cross(w_hat, e1)])
    miss = basis @ dr
    cov = basis @ (cov_p[:3, :3] + cov_o[:3, :3]) @ basis.T
    cov_inv = np.linalg.inv(cov)
    pc = float(outcomes.approach_pc[row])
    small_disc = np.log(max(hbr, 1e-3) ** 2 / (2.0 * np.sqrt(np.linalg.det(cov)))) - 0.5 * (miss @ cov_inv @ miss)
    return basis, miss, cov_inv, float(np.log(pc)) if pc > 1e-300 else float(small_disc)


@dataclass
class LinearEncounters:
    """The unmaneuvered conjunctions linearized about the nominal orbit, for burns at epochs.

    t_burn_s : (B,) burn epochs (s from the situation start).
    pre : (B, 6) protected ECI state just before each burn (m, m/s).
    gain : (B, K, 2, 3) encounter-plane displacement of the miss per RTN dv (m per m/s):
        miss_k(dv) = miss0_k - gain[b, k] @ dv for a burn at t_burn_s[b] (zero when the burn is
        after that TCA).
    miss0 : (K, 2) unmaneuvered miss in each encounter plane (m).
    cov_inv : (K, 2, 2) inverse of the combined position covariance projected on the plane (m^-2).
    log_pc0 : (K,) log of the unmaneuvered Pc (of the small-disc form where the Pc underflows).
    tca_s : (K,) unmaneuvered TCAs (s from start).
    pre_elements : (B, 6) osculating elements of ``pre``.
    basis : (K, 2, 3) each encounter plane's axes (ECI rows).
    q0 : (K,) squared Mahalanobis norm of each unmaneuvered miss.
    """

    t_burn_s: np.ndarray
    pre: np.ndarray
    gain: np.ndarray
    miss0: np.ndarray
    cov_inv: np.ndarray
    log_pc0: np.ndarray
    tca_s: np.ndarray
    pre_elements: np.ndarray
    basis: np.ndarray
    q0: np.ndarray

    @classmethod
    def build(cls, env: Environment, t_burn_s: np.ndarray) -> LinearEncounters:
        nominal = env.evaluate(None)
        rows = np.nonzero(nominal.approach_kind == APPROACH_KINDS.index("tca"))[0]
        k = rows.size
        miss0, basis, cov_inv, log_pc0 = np.zeros((k, 2)), np.zeros((k, 2, 3)), np.zeros((k, 2, 2)), np.zeros(k)
        for i, r in enumerate(rows):
            basis[i], miss0[i], cov_inv[i], log_pc0[i] = encounter_reference(env, nominal, r)
        tca = nominal.approach_tca_s[rows]
        prop = env.propagator
        b = t_burn_s.size
        pre = prop.propagate(prop.protected_state0[None], np.zeros(1), t_burn_s[None])[0]
        gain = np.zeros((b, k, 2, 3))
        if k and b:
            # central differences: +-eps along R, T, N at each burn epoch
            rtn = frames.rtn_basis(pre[:, :3], pre[:, 3:])  # (B, 3, 3) rows R, T, N
            kicks = np.concatenate([rtn, -rtn], axis=1) * _FD_DV  # (B, 6, 3) ECI
            states = np.repeat(pre[:, None], 6, axis=1)
            states[..., 3:] += kicks
            t0 = np.repeat(t_burn_s, 6)
            moved = prop.propagate(states.reshape(-1, 6), t0, np.broadcast_to(tca, (6 * b, k)).copy())
            moved = moved.reshape(b, 6, k, 6)[..., :3]
            dr_dv = (moved[:, :3] - moved[:, 3:]) / (2 * _FD_DV)  # (B, 3 dv axes, K, 3 position)
            gain = np.einsum("kpx,bjkx->bkpj", basis, dr_dv)
            gain[t_burn_s[:, None] >= tca[None, :]] = 0.0
        elements = kepler.rv_to_elements(pre[:, :3], pre[:, 3:], env.situation.model.mu)
        return cls(t_burn_s, pre, gain, miss0, cov_inv, log_pc0, tca, elements, basis,
                   linear_pc.quadratic_forms(miss0, cov_inv))

    def total_pc(self, b: np.ndarray, dv: np.ndarray, dt: np.ndarray | None = None) -> np.ndarray:
        """Linearized total Pc (N,) of burns dv (N, 3) RTN m/s at burn-epoch indices b (N,), moved
        by dt (N,) s towards the next (dt > 0) or the previous grid epoch (the gains interpolated
        linearly)."""
        if self.miss0.shape[0] == 0:
            return np.zeros(len(b))
        if dt is None:
            return linear_pc.burn_total_pc(self.miss0, self.gain, b, dv, self.cov_inv, self.log_pc0, self.q0)
        step = self.t_burn_s[1] - self.t_burn_s[0] if self.t_burn_s.size > 1 else 1.0
        other = np.clip(b + np.sign(dt).astype(int), 0, self.t_burn_s.size - 1)
        return linear_pc.burn_total_pc(self.miss0, self.gain, b, dv, self.cov_inv, self.log_pc0, self.q0, other,
                                       np.abs(dt) / step)

    def best_directions(self) -> np.ndarray:
        """Per burn epoch and conjunction, the unit RTN dv (B, K, 3) that moves the miss farthest
        in the covariance's metric: the top right singular vector of C^-1/2 G (any unit vector
        where the burn cannot move it)."""
        w, v = np.linalg.eigh(self.cov_inv)
        half = np.einsum("kij,kj,klj->kil", v, np.sqrt(np.clip(w, 0, None)), v)  # C^-1/2
        _, _, vt = np.linalg.svd(np.einsum("kij,bkjl->bkil", half, self.gain))
        return vt[:, :, 0, :]


class KnownConjunctions:
    """The reward of plans counting only the known conjunctions, each followed to its TCA on the
    maneuvered trajectory (the situation's own propagator, burns applied exactly): a model ~20
    times cheaper than ``Environment.evaluate``, exact for those passes to first order in the TCA
    shift. The known passes are the unmaneuvered ones and those the true evaluations showed a
    maneuver to create (:meth:`learn`); a pass no evaluated plan has created yet it does not see.

    Each pass k: the miss at its reference TCA projected on its encounter plane, Pc = its
    reference Pc x exp(-(q - q0)/2) (q the squared Mahalanobis miss, q0 that of the reference
    miss); fuel and the element deviations as the environment computes them.
    """

    def __init__(self, env: Environment, lin: LinearEncounters) -> None:
        self.env = env
        nominal = env.evaluate(None)
        rows = np.nonzero(nominal.approach_kind == APPROACH_KINDS.index("tca"))[0]
        states = nominal.approach_states[rows]  # (K, 2, 6) protected, other
        #: per pass (K, time order): object, reference TCA (s), the other object's position there
        #: and the unmaneuvered protected one (m), the encounter plane's axes, its inverse covariance,
        #: the reference log Pc and squared Mahalanobis miss
        self.objects = nominal.approach_object[rows].astype(np.int64)
        self.tca_s = lin.tca_s.copy()
        self.r_other = states[:, 1, :3].copy()
        self.r_protected = states[:, 0, :3].copy()
        self.basis, self.cov_inv = lin.basis.copy(), lin.cov_inv.copy()
        self.log_pc0, self.q0 = lin.log_pc0.copy(), lin.q0.copy()
        self.learned = 0
        sit = env.situation
        self._learn_pc = LEARN_PC_FRACTION * (sit.requirements.thresholds.get("pc") or DEFAULT_PC_MAX)
        self._same_pass_s = SAME_PASS_PERIODS * float(kepler.orbital_period(env._nominal_end_elements[0], sit.model.mu))

    def learn(self, outcomes) -> int:
        """Add the passes the plans of ``outcomes`` (an OutcomeBatch) create: TCA approaches with a
        Pc of at least ``LEARN_PC_FRACTION`` of the Pc threshold that are no known pass (another
        object, or more than ``SAME_PASS_PERIODS`` orbit from its known passes), the most probable
        first, each approach its own reference; at most ``LEARN_MAX`` in all. Returns how many."""
        rows = np.nonzero((outcomes.approach_kind == APPROACH_KINDS.index("tca"))
                          & (outcomes.approach_pc >= self._learn_pc))[0]
        if rows.size == 0 or self.learned >= LEARN_MAX:
            return 0
        rows = rows[~self._known(outcomes.approach_object[rows], outcomes.approach_tca_s[rows])]
        env = self.env
        added = 0
        for r in rows[np.argsort(-outcomes.approach_pc[rows], kind="stable")]:
            obj, t = int(outcomes.approach_object[r]), float(outcomes.approach_tca_s[r])
            if self._known(np.array([obj]), np.array([t]))[0]:
                continue  # one of this batch, learned already
            basis, miss, cov_inv, log_pc = encounter_reference(env, outcomes, r)
            prop = env.propagator
            r_nominal = prop.propagate(prop.protected_state0[None], np.zeros(1), np.array([[t]]))[0, 0, :3]
            k = int(np.searchsorted(self.tca_s, t))
            for name, value in (("objects", obj), ("tca_s", t), ("r_other", outcomes.approach_states[r, 1, :3]),
                                ("r_protected", r_nominal), ("basis", basis), ("cov_inv", cov_inv),
                                ("log_pc0", log_pc), ("q0", miss @ cov_inv @ miss)):
                setattr(self, name, np.insert(getattr(self, name), k, value, axis=0))
            added += 1
            self.learned += 1
            if self.learned >= LEARN_MAX:
                break
        return added

    def _known(self, obj: np.ndarray, t_s: np.ndarray) -> np.ndarray:
        """Whether each (object (N,), TCA (N,) s) is one of the known passes."""
        near = np.abs(t_s[:, None] - self.tca_s[None, :]) < self._same_pass_s
        return ((obj[:, None] == self.objects[None, :]) & near).any(axis=1)

    def rewards(self, plans: PlanBatch) -> np.ndarray:
        """Rewards (P,) of feasible plans (-inf for a burn onto an escape orbit)."""
        env = self.env
        sit = env.situation
        tau = (plans.epoch_mjd2000 - sit.start_mjd2000) * SECONDS_PER_DAY
        dv = plans.dv_rtn_mps
        fly = self._fly_two_body if env.propagator.protected_two_body else self._fly_propagator
        r_pass, deviations, escape = fly(tau, dv)
        values = {"fuel": np.linalg.norm(dv, axis=2).sum(axis=1)}
        if self.tca_s.size:
            values["pc"] = linear_pc.positions_total_pc(r_pass, self.r_other, self.basis, self.cov_inv, self.log_pc0,
                                                        self.q0)
        else:
            values["pc"] = np.zeros(len(tau))
        values.update(deviation_values(deviations, env._nominal_end_elements))
        _, total = env.reward_function(values, sit.requirements.thresholds)
        total = np.where(escape, -np.inf, np.asarray(total, dtype=float))
        return np.nan_to_num(total, nan=-np.inf, neginf=-np.inf)

    def _fly_two_body(self, tau: np.ndarray, dv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_fly_propagator` for a two-body protected orbit, in one compiled loop
        (:func:`spacenav.core.impulsive.fly`; the same states as the propagator's)."""
        env = self.env
        r_pass, final, escape = impulsive.fly(env.propagator.protected_state0, tau, dv, self.tca_s, env.duration_s,
                                              env.situation.model.mu, self.r_protected)
        return r_pass, env.end_deviations(final), escape

    def _fly_propagator(self, tau: np.ndarray, dv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Plans of burns at tau (P, M) s, dv (P, M, 3) RTN m/s flown with the situation's propagator:
        the protected positions (P, K, 3) at the known passes' TCAs (before a plan's first burn the
        unmaneuvered ones), the element deviations (P, 6) at the end, and whether a burn leaves an
        escape orbit (P,)."""
        env = self.env
        seg_state, seg_t, _, post = env._segments(tau, dv)
        p, m = tau.shape
        r_pass = np.broadcast_to(self.r_protected, (p, self.tca_s.size, 3)).copy()
        segment = np.sum(tau[:, :, None] < self.tca_s[None, None, :], axis=1)  # (P, K) burns before
        for j in range(1, m + 1):  # per segment, each plan's passes in it as one row
            inside = segment == j
            rows = np.nonzero(inside.any(axis=1))[0]
            if rows.size:
                times = np.where(inside[rows], self.tca_s[None, :], np.nan)
                states = env.propagator.propagate(seg_state[rows, j], seg_t[rows, j], times)[..., :3]
                r_pass[rows] = np.where(inside[rows][..., None], states, r_pass[rows])
        energy = 0.5 * np.sum(post[..., 3:] ** 2, axis=-1) - env.situation.model.mu / np.linalg.norm(post[..., :3],
                                                                                                   axis=-1)
        return r_pass, env._deviations(seg_state, seg_t), np.any(energy >= 0.0, axis=1)


def element_deviations(env: Environment, pre: np.ndarray, dv_rtn: np.ndarray, t_burn_s: np.ndarray,
                       before: np.ndarray | None = None) -> np.ndarray:
    """Deviations (N, 6) of the orbit after a burn dv (N, 3) RTN from the unmaneuvered one, at
    the end of the situation (two-body: the elements stay; the mean anomaly drifts with the new
    mean motion), as Environment._deviations measures them. ``before``: the elements (N, 6) of
    ``pre`` when known."""
    mu = env.situation.model.mu
    post = pre.copy()
    post[:, 3:] += frames.rtn_to_eci(dv_rtn, pre[:, :3], pre[:, 3:])
    if before is None:
        before = kepler.rv_to_elements(pre[:, :3], pre[:, 3:], mu)
    after = kepler.rv_to_elements(post[:, :3], post[:, 3:], mu)
    dev = after - before
    n_before = np.sqrt(mu / np.abs(before[:, 0]) ** 3)
    n_after = np.sqrt(mu / np.abs(after[:, 0]) ** 3)
    dev[:, 5] += (n_after - n_before) * (env.duration_s - t_burn_s)
    dev[:, 3:] = kepler.wrap_angle(dev[:, 3:])
    return dev


def burn_deviations(env: Environment, states: np.ndarray, t0_s: np.ndarray, t_s: np.ndarray,
                    dv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deviations (N, 6) of burns dv (N, 3) RTN m/s at times t_s (N,) s on the unmaneuvered orbit,
    given by its states (N, 6) at t0_s (N,) s, and the elements (N, 6) of the state just before each
    burn."""
    pre = env.propagator.propagate(states, t0_s, t_s[:, None])[:, 0]
    reference = kepler.rv_to_elements(pre[:, :3], pre[:, 3:], env.situation.model.mu)
    return element_deviations(env, pre, dv, t_s, reference), reference


def moved_deviations(env: Environment, lin: LinearEncounters, b: np.ndarray, dv: np.ndarray,
                     dt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`burn_deviations` of burns at burn-epoch indices b (N,) moved by dt (N,) s: from the
    exact nominal state at the moved epoch (the deviations are sharp in epoch)."""
    return burn_deviations(env, lin.pre[b], lin.t_burn_s[b], lin.t_burn_s[b] + dt, dv)


def _regula_falsi(f, lo: np.ndarray, hi: np.ndarray, f_lo: np.ndarray, f_hi: np.ndarray, steps: int) -> np.ndarray:
    """Zeros (N,) of a vectorized f in brackets [lo, hi] (N,) where it changes sign (f_lo, f_hi its
    values there): ``steps`` regula-falsi steps, then the secant of the last bracket."""
    for _ in range(steps):
        mid = lo + (hi - lo) * f_lo / (f_lo - f_hi)
        f_mid = f(mid)
        left = f_lo * f_mid < 0
        hi, f_hi = np.where(left, mid, hi), np.where(left, f_mid, f_hi)
        lo, f_lo = np.where(left, lo, mid), np.where(left, f_lo, f_mid)
    return lo + (hi - lo) * f_lo / (f_lo - f_hi)


def surrogate_values(env: Environment, lin: LinearEncounters, b: np.ndarray, dv: np.ndarray,
                     pair: bool, dt: np.ndarray | None = None, repaired: bool = False,
                     pc: np.ndarray | None = None, dev: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The reward function's inputs (N,) of single burns (pair=False) or of burn + return pairs
    (pair=True: twice the fuel, the orbit restored; the phase shift is not scored here; with
    ``repaired`` once the fuel: a burn whose deviations a cheap later burn repairs) with the
    linearized Pc, for burns dv (N, 3) RTN m/s at burn-epoch indices b (N,), dt (N,) s after them
    (``pc``, ``dev``: the Pc and the deviations when already known)."""
    values = {"pc": lin.total_pc(b, dv, dt) if pc is None else pc,
              "fuel": np.linalg.norm(dv, axis=1) * (2.0 if pair and not repaired else 1.0)}
    reference = lin.pre_elements[b]
    if pair:
        dev = np.zeros((len(b), 6))
    elif dev is None and dt is None:
        dev = element_deviations(env, lin.pre[b], dv, lin.t_burn_s[b], reference)
    elif dev is None:
        dev, reference = moved_deviations(env, lin, b, dv, dt)
    values.update(deviation_values(dev, reference))
    return values


def surrogate_rewards(env: Environment, lin: LinearEncounters, b: np.ndarray, dv: np.ndarray,
                      pair: bool, dt: np.ndarray | None = None, repaired: bool = False,
                      pc: np.ndarray | None = None) -> np.ndarray:
    """The situation's reward (N,) of the burns of :func:`surrogate_values`."""
    values = surrogate_values(env, lin, b, dv, pair, dt, repaired, pc)
    _, total = env.reward_function(values, env.situation.requirements.thresholds)
    return np.nan_to_num(np.asarray(total, dtype=float), nan=-np.inf, neginf=-np.inf)


def valley_burns(env: Environment, lin: LinearEncounters, dv: np.ndarray, dev: np.ndarray,
                 scores: dict[str, np.ndarray], total: np.ndarray) -> tuple[np.ndarray, ...]:
    """Single burns at the epochs where one of their element deviations crosses zero: the V-shaped
    valleys of the reward in burn epoch (|d argp| of a near-circular orbit grows by ~1e-4 rad per
    second of epoch away from its zero, so the optimum lies between two epochs of the scan).

    dv (B, D, 3) the scan's RTN burns at each burn epoch, dev (B * D, 6) their deviations, scores
    and total (B, D) their reward components and reward. For each burn and each element with a threshold
    whose deviation changes sign between two neighbouring epochs, the zero is found by two
    regula-falsi steps on the exact deviation; a burn is kept only if the reward without that
    element's score (at either epoch) could beat the best of both epochs.

    Returns (b (N,) burn-epoch indices, dv (N, 3), dt (N,) s from the epoch, surrogate reward (N,)).
    """
    n_b, n_d, _ = dv.shape
    thresholds = env.situation.requirements.thresholds
    names = [n for n in ELEMENT_NAMES if thresholds.get(n)]
    empty = (np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0), np.zeros(0))
    if n_b < 2 or not names:
        return empty
    step = lin.t_burn_s[1] - lin.t_burn_s[0]
    best = total.max(axis=1)
    bound = np.maximum(best[:-1], best[1:])[:, None]  # (B-1, 1): the best of both epochs
    found_b, found_j, found_c = [], [], []
    for name in names:
        if name not in scores:
            continue  # a reward plug-in that does not score this element
        c = ELEMENT_NAMES.index(name)
        sd = dev[:, c].reshape(n_b, n_d)
        score = np.asarray(scores[name], dtype=float).reshape(n_b, n_d)
        without = np.maximum(total[:-1] - score[:-1], total[1:] - score[1:])
        cross = (sd[:-1] * sd[1:] < 0) & (np.abs(sd[:-1] - sd[1:]) < np.pi) & (without > bound)
        bb, jj = np.nonzero(cross)
        found_b.append(bb)
        found_j.append(jj)
        found_c.append(np.full(bb.size, c))
    if not found_b or sum(x.size for x in found_b) == 0:
        return empty
    bb, jj, cc = (np.concatenate(x) for x in (found_b, found_j, found_c))
    burn = dv[bb, jj]
    grid_dev = dev.reshape(n_b, n_d, 6)
    dt = _regula_falsi(lambda mid: moved_deviations(env, lin, bb, burn, mid)[0][np.arange(bb.size), cc],
                       np.zeros(bb.size), np.full(bb.size, step), grid_dev[bb, jj, cc], grid_dev[bb + 1, jj, cc],
                       VALLEY_BURN_STEPS)
    later = dt > 0.5 * step  # measured from the nearer epoch
    bb, dt = np.where(later, bb + 1, bb), np.where(later, dt - step, dt)
    return bb, burn, dt, surrogate_rewards(env, lin, bb, burn, False, dt)


@dataclass
class Candidate:
    """A burn of the surrogate scan: epoch index, RTN dv (m/s), surrogate reward, pair or not,
    burn time (s from the situation start; within half a grid step of epoch index b)."""

    b: int
    dv: np.ndarray
    reward: float
    pair: bool
    t_s: float


def _limit(dv: np.ndarray, dv_max: float) -> np.ndarray:
    norm = np.linalg.norm(dv, axis=-1, keepdims=True)
    return dv * np.minimum(1.0, dv_max / np.maximum(norm, 1e-300))


def scan(env: Environment, lin: LinearEncounters, dv_max: float, pairs: bool, rng: np.random.Generator,
         iterations: int = 12, population: int = 16) -> tuple[list[Candidate], list[Candidate], list[Candidate]]:
    """The best surrogate single burns and (if ``pairs``) burn + return pairs and repaired burns
    (``surrogate_rewards(repaired=True)``) of every burn epoch (the best, and the best pointing the
    other way), each list best first.

    A grid of directions (the RTN axes and each conjunction's best direction, both signs) x
    magnitudes per epoch, then a (1 + lambda) evolution strategy per epoch on the surrogate, the
    burn time free within half a grid step (all epochs at once; steps doubled on success, shrunk
    otherwise).
    """
    n_b = lin.t_burn_s.size
    if n_b == 0:
        return [], []
    axes = np.vstack([np.eye(3), -np.eye(3)])
    conj = lin.best_directions() if lin.tca_s.size else np.zeros((n_b, 0, 3))
    directions = np.concatenate([np.broadcast_to(axes, (n_b, 6, 3)), conj, -conj], axis=1)
    dv = directions[:, :, None, :] * (MAGNITUDES * min(dv_max, 1e3))[None, None, :, None]  # (B, D, mags, 3)
    per = dv.shape[1] * dv.shape[2]
    dv = dv.reshape(n_b, per, 3)
    kinds = [(False, False), (True, False), (True, True)] if pairs else [(False, False)]
    out = []
    grid_b = np.repeat(np.arange(n_b), per)
    grid_pc = lin.total_pc(grid_b, dv.reshape(-1, 3))  # the same for every kind
    thresholds = env.situation.requirements.thresholds
    for pair, repaired in kinds:
        burns, burn_dt = dv, np.zeros((n_b, per))
        if pair:
            r = surrogate_rewards(env, lin, grid_b, dv.reshape(-1, 3), pair, repaired=repaired,
                                  pc=grid_pc).reshape(n_b, per)
        else:  # single burns: and those at the zero of a deviation between two epochs
            dev = element_deviations(env, lin.pre[grid_b], dv.reshape(-1, 3), lin.t_burn_s[grid_b],
                                     lin.pre_elements[grid_b])
            scores, total = env.reward_function(
                surrogate_values(env, lin, grid_b, dv.reshape(-1, 3), False, pc=grid_pc, dev=dev), thresholds)
            r = np.nan_to_num(np.asarray(total, dtype=float), nan=-np.inf, neginf=-np.inf).reshape(n_b, per)
            r, burns, burn_dt = _with_valleys(r, dv, valley_burns(env, lin, dv, dev, scores, r))
        j = np.argmax(r, axis=1)
        first = burns[np.arange(n_b), j]
        # and the best burn pointing the other way (a local search cannot turn a burn around)
        opposite = np.where(np.einsum("bpj,bj->bp", burns, first) < 0.0, r, -np.inf)
        k = np.argmax(opposite, axis=1)
        rows = np.concatenate([np.arange(n_b), np.arange(n_b)])  # epoch index of each searched burn
        best_dv = np.concatenate([first, burns[np.arange(n_b), k]])
        best_r = np.concatenate([r[np.arange(n_b), j], opposite[np.arange(n_b), k]])
        n_b2 = rows.size
        step = 0.3 * np.linalg.norm(best_dv, axis=1) + 1e-6
        grid = lin.t_burn_s[1] - lin.t_burn_s[0] if n_b > 1 else 0.0
        best_dt = np.concatenate([burn_dt[np.arange(n_b), j], burn_dt[np.arange(n_b), k]])
        step_t = np.full(n_b2, 0.25 * grid)
        idx = np.repeat(rows, population)
        t_b = lin.t_burn_s[rows]
        for _ in range(iterations):
            noise = rng.standard_normal((n_b2, population, 4))
            trial = _limit(best_dv[:, None, :] + step[:, None, None] * noise[..., :3], dv_max)
            dt = np.clip(best_dt[:, None] + step_t[:, None] * noise[..., 3], -0.5 * grid, 0.5 * grid)
            dt = np.clip(dt, -t_b[:, None] + lin.t_burn_s[0], lin.t_burn_s[-1] - t_b[:, None])
            r = surrogate_rewards(env, lin, idx, trial.reshape(-1, 3), pair, dt.ravel(),
                                  repaired).reshape(n_b2, population)
            j = np.argmax(r, axis=1)
            top = r[np.arange(n_b2), j]
            better = top > best_r
            won = np.nonzero(better)[0]
            best_dv[better] = trial[won, j[better]]
            best_dt[better] = dt[won, j[better]]
            best_r[better] = top[better]
            step = np.where(better, 2.0 * step, 0.6 * step)
            step_t = np.where(better, 2.0 * step_t, 0.6 * step_t)
        found = [Candidate(int(rows[i]), best_dv[i], float(best_r[i]), pair, float(t_b[i] + best_dt[i]))
                 for i in range(n_b2) if np.isfinite(best_r[i])]
        found.sort(key=lambda c: -c.reward)
        out.append(found)
    return out[0], (out[1] if pairs else []), (out[2] if pairs else [])


def _with_valleys(r: np.ndarray, dv: np.ndarray, valleys: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """The scan's grid rewards r (B, D) and burns dv (B, D, 3) with the best ``VALLEYS_PER_EPOCH``
    valley burns (``valley_burns``) of each epoch as extra columns; returns (r, dv, dt (s))."""
    n_b = r.shape[0]
    vb, vdv, vdt, vr = valleys
    keep = np.isfinite(vr)
    vb, vdv, vdt, vr = vb[keep], vdv[keep], vdt[keep], vr[keep]
    extra_r = np.full((n_b, VALLEYS_PER_EPOCH), -np.inf)
    extra_dv = np.zeros((n_b, VALLEYS_PER_EPOCH, 3))
    extra_dt = np.zeros((n_b, VALLEYS_PER_EPOCH))
    order = np.lexsort((-vr, vb))  # by epoch, best first
    vb, vdv, vdt, vr = vb[order], vdv[order], vdt[order], vr[order]
    rank = np.arange(vb.size) - np.searchsorted(vb, vb)  # place within its epoch
    sel = rank < VALLEYS_PER_EPOCH
    extra_r[vb[sel], rank[sel]] = vr[sel]
    extra_dv[vb[sel], rank[sel]] = vdv[sel]
    extra_dt[vb[sel], rank[sel]] = vdt[sel]
    return (np.concatenate([r, extra_r], axis=1), np.concatenate([dv, extra_dv], axis=1),
            np.concatenate([np.zeros(r.shape), extra_dt], axis=1))


def distinct(candidates: list[Candidate], lin: LinearEncounters, period_s: float, count: int) -> list[Candidate]:
    """The best ``count`` candidates whose epochs are at least an eighth of a period apart, or whose
    burns point away from each other."""
    chosen: list[Candidate] = []
    for c in candidates:
        if all(abs(o.t_s - c.t_s) >= 0.125 * period_s or o.dv @ c.dv < 0.0 for o in chosen):
            chosen.append(c)
        if len(chosen) >= count:
            break
    return chosen


@dataclass
class Survey:
    """What the auto agent learns of a situation before any true evaluation (stages 1-2), shared
    by its searches for 1, 2, ... impulses: the linear map on a grid of burn epochs (every
    1/16 orbit from the window's start to the last dangerous TCA), the known-conjunction model,
    and the best surrogate single burn and burn + return pair of every epoch."""

    lin: LinearEncounters
    model: KnownConjunctions
    singles: list[Candidate]
    pairs: list[Candidate]
    repaired: list[Candidate]
    last_mjd2000: float

    @classmethod
    def build(cls, space: ManeuverSpace, rng: np.random.Generator, pairs: bool = True,
              surrogate: bool = True) -> Survey:
        """The survey of ``space``'s situation; ``surrogate=False``: the linear map and the model only,
        no surrogate scan (the searches start from warm starts: ``nn-auto``)."""
        env = space.env
        sit = env.situation
        lo, hi = space.window
        t_lo, t_hi = ((lo - sit.start_mjd2000) * SECONDS_PER_DAY, (hi - sit.start_mjd2000) * SECONDS_PER_DAY)
        last = last_conjunction(space)
        t_hi = min(t_hi, (last - sit.start_mjd2000) * SECONDS_PER_DAY)
        lin = LinearEncounters.build(env, np.arange(t_lo, max(t_hi, t_lo) + 1e-9, space.period_s / EPOCHS_PER_PERIOD))
        singles, pair_list, repaired = scan(env, lin, min(space.dv_scale, _cap(env)), pairs, rng) if surrogate \
            else ([], [], [])
        return cls(lin, KnownConjunctions(env, lin), singles, pair_list, repaired, last)


def last_conjunction(space: ManeuverSpace) -> float:
    """MJD2000 of the last conjunction a burn must come before: the last dangerous one, or the last
    unmaneuvered pass with a Pc above 1e-12 (its Pc costs reward too), else the window's end."""
    env = space.env
    nominal = env.evaluate(None)
    tca = nominal.approach_tca_s[nominal.approach_pc > 1e-12]
    last = [env.situation.start_mjd2000 + tca.max() / SECONDS_PER_DAY] if tca.size else []
    last += list(space.danger.tca_mjd2000[-1:])
    return max(last) if last else space.window[1]


class AutoAgent(Agent):
    """Physics-based starts, a search on the known conjunctions, then the true evaluator, on an
    out-of-plane, auto-timed space of M impulses.

    Parameters
    ----------
    space : ``ManeuverSpace(env, "out-of-plane", "auto", M)`` (no return impulse).
    rng : seeds the searches.
    previous : the best plan with fewer impulses (a candidate and a start), or None.
    starts : surrogate candidates (single burns, and burn + return pairs when M > 1) searched on
        the known-conjunction model.
    model_generations : generations of those searches.
    refine_starts, evaluations : searches on the true evaluator from the best true candidates, and
        their budget (plans).
    survey : the situation's :class:`Survey` (built here when not given; share it between the
        searches for 1..M impulses).
    warm : decision vectors (W, dim) of more starts, searched first (a learned policy's candidates:
        the ``nn-auto`` agent).
    """

    summary = "physics-based starts over the whole window, refined on the true evaluator (default)"

    def __init__(self, space: ManeuverSpace, rng: np.random.Generator, *, previous: ManeuverPlan | None = None,
                 starts: int = 32, model_generations: int = 80, model_popsize: int = 16, refine_starts: int = 4,
                 relook_starts: int = 12,
                 refine_popsize: int = 16, evaluations: int = 1200, epoch_std_periods: float = 0.1, dv_std: float = 0.5,
                 survey: Survey | None = None, warm: np.ndarray | None = None) -> None:
        super().__init__(space, rng)
        self.previous = previous
        self.warm = np.zeros((0, space.dim)) if warm is None else np.asarray(warm, dtype=float).reshape(-1, space.dim)
        self.n_starts = int(starts)
        self.refine_starts = int(refine_starts)
        self.relook_starts = int(relook_starts)
        self.refine_popsize = int(refine_popsize)
        self.evaluations = int(evaluations)
        self.epoch_std_periods = float(epoch_std_periods)
        self.dv_std = float(dv_std)
        self.used = 0
        self.survey = survey if survey is not None else Survey.build(space, rng, pairs=space.maneuvers > 1)
        self.lin, self.model = self.survey.lin, self.survey.model
        starts_x = self._candidates(self.n_starts)
        self._starts_x = starts_x
        self.candidate_x = self._search_model(starts_x, int(model_generations), int(model_popsize))
        # the model's own ranking of its results, before the true evaluation teaches it created passes
        self._model_rewards = self.model.rewards(self.space.decode(self.candidate_x)) if len(starts_x) else None
        self._learned_before = self.model.learned  # passes learned before the ladder (see score)
        self.model_popsize = int(model_popsize)
        self.refine: BatchCMA | None = None
        self._stopped: dict[str, Any] = {}  # why the search ended: Agent.stop()
        self.stage = "ladder"  # then "relook", "repair" (M > 1), "refine", "polish" (two rounds), "done"
        self.polish_round = 0

    # ------------------------------------------------------------------ stages 1-2: starts
    def _burn_of(self, c: Candidate) -> ManeuverPlan:
        """The one-impulse plan of a surrogate candidate's burn (without a pair's return)."""
        return ManeuverPlan((_impulse(self.space.env.situation.start_mjd2000 + c.t_s / SECONDS_PER_DAY, c.dv),))

    def _pair_plans(self, c: Candidate) -> list[ManeuverPlan]:
        """The plans of a burn + return pair candidate: the burn and its return as late as the
        window allows and, when earlier, at the first whole period after the next conjunction (the
        phase shift stays after the return, and may protect later conjunctions too); none that
        does not fit."""
        env, space = self.space.env, self.space
        sit = env.situation
        first = self._burn_of(c)
        epoch = first.impulses[0].epoch_mjd2000
        _, _, post = env.burn_states(first)
        a = kepler.rv_to_elements(post[0, 0, :3], post[0, 0, 3:], sit.model.mu)[0]
        if not a > 0:
            return []
        period_d = float(kepler.orbital_period(a, sit.model.mu)) / SECONDS_PER_DAY
        # as late as a whole number of periods allows: the along-track offset grows until the return
        # and stays after it (only the drift stops), and the elements are restored at any whole period
        late = np.floor((space.window[1] - epoch) / period_d)
        after = space.danger.tca_mjd2000[space.danger.tca_mjd2000 > epoch]
        early = min(late, np.ceil((after[0] - epoch) / period_d)) if after.size else late
        return [ManeuverPlan((first.impulses[0], _impulse(epoch + k * period_d, -c.dv)))
                for k in dict.fromkeys((late, early)) if k >= 1]

    def _candidates(self, count: int) -> np.ndarray:
        """Decision vectors of the starts: the smaller answer, the best single burns of distinct
        epochs, burn + return pairs, and the smaller answer with each single burn added."""
        space = self.space
        plans = []
        fewer = self.previous is not None and bool(self.previous.impulses)
        if fewer:
            plans.append(self.previous)
        # with a smaller answer, the smaller runs (up to M - 1 impulses) have searched the starts
        # of fewer impulses: the best few of those again
        searched = space.maneuvers - 1 if fewer else 0
        singles = distinct(self.survey.singles, self.lin, space.period_s, count)
        plans += [self._burn_of(c) for c in (singles if searched < 1 else singles[:SINGLES_AGAIN])]
        if space.maneuvers > 1:
            pairs = distinct(self.survey.pairs, self.lin, space.period_s, count)
            for c in pairs if searched < 2 else pairs[:SINGLES_AGAIN // 2]:
                plans += self._pair_plans(c)
            repaired = distinct(self.survey.repaired, self.lin, space.period_s, CORRECTED_BASES)
            bases = [self._burn_of(c) for c in repaired] if searched < 2 else []  # each with a repair: 2 impulses
            if fewer:
                bases.append(self.previous)
            plans += self._corrected(bases)
            if self.previous is not None and self.previous.impulses:
                for c in singles[: count // 2]:
                    merged = sorted(self.previous.impulses + self._burn_of(c).impulses, key=lambda i: i.epoch_mjd2000)
                    if len(merged) <= space.maneuvers:
                        plans.append(ManeuverPlan(tuple(merged)))
        x = [space.encode(p) for p in plans if len(p.impulses) <= space.maneuvers]
        return np.concatenate([self.warm, np.array(x).reshape(-1, space.dim)])

    def _corrected(self, bases: list[ManeuverPlan]) -> list[ManeuverPlan]:
        """Each base plan with one more impulse after the last conjunction, the one the
        known-conjunction model scores best: burn epochs every 1/16 orbit from that conjunction to
        the window's end (at most ``CORRECTION_EPOCHS``), at each the RTN axes and a Fibonacci
        sphere of directions at 13 magnitudes and the ``_repairs`` burns: the burn that repairs
        the orbit a large avoidance burn leaves, cheaper than its exact return when only part of
        the deviation costs reward."""
        space, env = self.space, self.space.env
        period_d = space.period_s / SECONDS_PER_DAY
        lo = self.survey.last_mjd2000 + 1e-6
        step = max(period_d / EPOCHS_PER_PERIOD, (space.window[1] - lo) / CORRECTION_EPOCHS)
        epochs = np.arange(lo, space.window[1] + 1e-12, step)
        directions = np.vstack([np.eye(3), -np.eye(3), fibonacci_sphere(20)])
        dv = (directions[:, None, :] * (MAGNITUDES[::2] * min(space.dv_scale, _cap(env)))[None, :, None]).reshape(-1, 3)
        out = []
        for base in bases:
            m0 = len(base.impulses)
            if not 0 < m0 < space.maneuvers or epochs.size == 0 or base.impulses[-1].epoch_mjd2000 >= lo:
                continue
            fit_epochs, fit_dv = self._repairs(base, epochs)
            # the grid, then the repairs
            added = PlanBatch(np.concatenate([np.repeat(epochs, len(dv)), fit_epochs])[:, None],
                              np.concatenate([np.tile(dv, (epochs.size, 1)), fit_dv])[:, None])
            rewards = self.model.rewards(_appended(base, added))
            k = int(np.argmax(rewards))
            if not np.isfinite(rewards[k]):
                continue
            # the repair's cost changes with its orbital phase: its epoch again, finer, about the best
            centre = added.epoch_mjd2000[k, 0]
            fine = np.arange(centre - step, centre + step, period_d / REPAIR_FINE_PER_PERIOD)
            fine = fine[(fine >= lo) & (fine <= space.window[1])]
            if fine.size:
                fine_added = PlanBatch(*(x[:, None] for x in self._repairs(base, fine)))
                fine_rewards = self.model.rewards(_appended(base, fine_added))
                j = int(np.argmax(fine_rewards))
                if fine_rewards[j] > rewards[k]:
                    added, k = fine_added, j
            out.append(ManeuverPlan((*base.impulses, _impulse(added.epoch_mjd2000[k, 0], added.dv_rtn_mps[k, 0]))))
        return out

    def _repairs(self, base: ManeuverPlan, epochs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Burns at each of ``epochs`` (E,) MJD2000 after ``base`` that cancel the deviations of
        its orbit at the end of the situation, to first order: the end deviations' Jacobian D
        (6 x 3 per epoch, central differences of the environment's own propagation), and dv
        minimizing sum_i |dev_i + (D dv)_i| / threshold_i (the paper's reward below the
        thresholds) by iteratively reweighted least squares; each at ``REPAIR_SCALES``.

        Returns (epochs (N,), dv (N, 3) RTN m/s)."""
        env = self.space.env
        sit = env.situation
        thresholds = sit.requirements.thresholds
        weight = np.array([1.0 / thresholds[n] if thresholds.get(n) else 0.0 for n in ELEMENT_NAMES])
        if not weight.any():
            return np.zeros(0), np.zeros((0, 3))
        n_e = epochs.size
        kicks = np.concatenate([np.zeros((1, 3)), _FD_DV * np.eye(3), -_FD_DV * np.eye(3)])  # (7, 3)
        first = np.array([[i.epoch_mjd2000 for i in base.impulses]])
        tau = (np.concatenate([np.repeat(first, 7 * n_e, axis=0), np.repeat(epochs, 7)[:, None]], axis=1)
               - sit.start_mjd2000) * SECONDS_PER_DAY
        base_dv = np.repeat(np.array([[i.dv_rtn_mps for i in base.impulses]]), 7 * n_e, axis=0)
        x = np.zeros((n_e, 3))
        solutions = []
        for _ in range(REPAIR_NEWTON):  # Gauss-Newton: the Jacobian again about the last solution
            dv = np.concatenate([base_dv, (np.repeat(x, 7, axis=0) + np.tile(kicks, (n_e, 1)))[:, None]], axis=1)
            seg_state, seg_t, _, _ = env._segments(tau, dv)
            dev = env._deviations(seg_state, seg_t).reshape(n_e, 7, 6)
            dev[..., 3:] = kepler.wrap_angle(dev[..., 3:] - dev[:, :1, 3:]) + dev[:, :1, 3:]
            jac = np.transpose((dev[:, 1:4] - dev[:, 4:7]) / (2.0 * _FD_DV), (0, 2, 1))  # (E, 6, 3)
            dev0 = dev[:, 0] - np.einsum("eij,ej->ei", jac, x)  # the linear model's value at dv = 0
            w = np.broadcast_to(weight**2, (n_e, 6))
            for _ in range(REPAIR_ITERATIONS):  # L1 by iteratively reweighted least squares
                lhs = np.einsum("eij,ei,eik->ejk", jac, w, jac) + 1e-12 * np.eye(3) * np.max(weight) ** 2
                x = -_solve(lhs, np.einsum("eij,ei,ei->ej", jac, w, dev0))
                x = np.where(np.isfinite(x), x, 0.0)
                residual = np.abs(dev0 + np.einsum("eij,ej->ei", jac, x))
                w = weight / np.maximum(residual, 1e-6 / np.where(weight > 0, weight, 1.0))
            solutions.append(x)
        x = np.concatenate([np.concatenate(solutions) * f for f in REPAIR_SCALES])
        x = _limit(x, min(self.space.dv_scale, _cap(env)))
        return np.tile(epochs, len(solutions) * len(REPAIR_SCALES)), x

    def _stds(self, x: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """Initial standard deviations (S, dim) of searches started at x (S, dim)."""
        space = self.space
        m = space.maneuvers
        window_s = max(space.window[1] - space.window[0], 1e-12) * SECONDS_PER_DAY
        size = np.linalg.norm(x[:, m:].reshape(len(x), m, 3), axis=2)
        largest = np.maximum(size.max(axis=1, keepdims=True), 1e-4)
        dv_std = self.dv_std * np.where(size > 0, size, largest)
        epoch_std = np.full((len(x), m), self.epoch_std_periods * space.period_s / window_s)
        return scale * np.concatenate([epoch_std, np.repeat(dv_std, 3, axis=1)], axis=1)

    def _search_model(self, x0: np.ndarray, generations: int, popsize: int) -> np.ndarray:
        """The best vectors of CMA-ES searches on the known-conjunction model from each start,
        with the starts themselves (the true evaluation judges them all)."""
        if len(x0) == 0:
            return x0
        best = self._on_model(x0, self._stds(x0), generations, popsize=popsize, tolx=1e-7, tolfun=1e-6)
        return np.concatenate([best, x0])

    def _on_model(self, x0: np.ndarray, stds: np.ndarray, generations: int, **settings) -> np.ndarray:
        """The best vectors (S, dim) of lockstep CMA-ES searches (``BatchCMA(**settings)``) on the
        known-conjunction model from x0 (S, dim) with first steps ``stds`` (S, dim)."""
        lower, upper = self.space.bounds()
        cma = BatchCMA(x0, stds, lower, upper, self.rng, **settings)
        for _ in range(generations):
            if cma.stop():
                break
            x = cma.clipped(cma.ask())
            a, lam, d = x.shape
            cma.tell(self.model.rewards(self.space.decode(x.reshape(-1, d))).reshape(a, lam))
        return cma.best_x

    # ------------------------------------------------------------------ stage 3: the true evaluator
    def _scaled(self, x: np.ndarray, factors) -> np.ndarray:
        return scaled(self.space, x, factors)

    def _best_rungs(self, x: np.ndarray, rewards: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
        """The ``count`` best starts of a ladder evaluation (x: ``_scaled(starts, LADDER)``), each
        at its best rung (not several rungs of one start), best first, and their rewards."""
        n = len(x) // len(LADDER)
        rung = np.argmax(rewards.reshape(len(LADDER), n), axis=0)
        best = rung * n + np.arange(n)
        order = [best[i] for i in np.argsort(-rewards[best], kind="stable") if np.isfinite(rewards[best[i]])]
        return x[order[:count]], rewards[order[:count]]

    def _relook(self, x0: np.ndarray) -> np.ndarray:
        """Stage 5a: long CMA-ES searches on the known-conjunction model from the best true
        starts x0 (S, dim), small first steps: the optimum usually lies in a narrow valley of
        the reward (a deviation at zero, a Pc at its threshold) that a short search from a wide
        start does not reach (~0.02 s per start at ~4 us per model plan)."""
        return self._on_model(x0, self._stds(x0, RELOOK_STD), RELOOK_GENERATIONS, popsize=RELOOK_POPSIZE, tolx=1e-9,
                              patience=RELOOK_GENERATIONS // 4)

    def _valley_epochs(self, t_s: np.ndarray, dv: np.ndarray, element: np.ndarray, half_s: float) -> np.ndarray:
        """Epochs (N,) s within half_s of t_s (N,) where a single burn dv (N, 3) RTN leaves the
        deviation of ``element`` (N,) (an ELEMENT_NAMES index) at zero: regula falsi on the
        bracket [t - half, t + half]; where it holds no zero, t itself."""
        env = self.space.env
        prop = env.propagator

        def deviation(t, rows):
            if prop.protected_two_body:  # the environment's own end deviations, in one compiled loop
                _, final, _ = impulsive.fly(prop.protected_state0, t[:, None], dv[rows, None, :], np.zeros(0),
                                            env.duration_s, env.situation.model.mu)
                dev = env.end_deviations(final)
            else:
                dev = burn_deviations(env, np.broadcast_to(prop.protected_state0, (len(t), 6)), np.zeros(len(t)), t,
                                      dv[rows])[0]
            return dev[np.arange(len(rows)), element[rows]]

        every = np.arange(len(t_s))
        lo, hi = t_s - half_s, t_s + half_s
        f_lo, f_hi = deviation(lo, every), deviation(hi, every)
        ok = np.nonzero((f_lo * f_hi < 0) & (np.abs(f_lo - f_hi) < np.pi))[0]
        epochs = t_s.copy()
        epochs[ok] = _regula_falsi(lambda t: deviation(t, ok), lo[ok], hi[ok], f_lo[ok], f_hi[ok], VALLEY_STEPS)
        return epochs

    def _valleys(self, x0: np.ndarray) -> np.ndarray:
        """Stage 5a for one impulse: CMA-ES searches along the reward's valleys in burn epoch. The
        reward is V-shaped in epoch where an element's deviation crosses zero (argp of a
        near-circular orbit), too narrow for a search in (epoch, dv) to follow as dv changes: here
        each search moves dv only, its epoch solved to the zero (``_valley_epochs``, in a bracket of
        1/16 orbit either side of the search's best so far), one search per start of x0 (S, dim)
        and element with a threshold whose deviation changes sign within 1/16 orbit of the start's
        epoch. The known-conjunction model scores; returns the best (S', dim)."""
        space, env = self.space, self.space.env
        sit = env.situation
        thresholds = sit.requirements.thresholds
        elements = [k for k, n in enumerate(ELEMENT_NAMES) if thresholds.get(n)]
        if space.maneuvers != 1 or len(x0) == 0 or not elements:
            return np.zeros((0, space.dim))
        lo, hi = space.window
        t_lo, span = (lo - sit.start_mjd2000) * SECONDS_PER_DAY, max(hi - lo, 1e-12) * SECONDS_PER_DAY
        half = space.period_s / EPOCHS_PER_PERIOD
        plans = space.decode(x0)
        t0 = (plans.epoch_mjd2000[:, 0] - sit.start_mjd2000) * SECONDS_PER_DAY
        dv0 = plans.dv_rtn_mps[:, 0]
        starts, which = [], []
        for k in elements:  # the valleys crossing each start's bracket
            epochs = self._valley_epochs(t0, dv0, np.full(len(t0), k), half)
            moved = np.nonzero(epochs != t0)[0]
            starts.append(moved)
            which.append(np.full(moved.size, k))
        starts, which = np.concatenate(starts), np.concatenate(which)
        if starts.size == 0:
            return np.zeros((0, space.dim))
        centre = t0[starts]
        y0 = dv0[starts] / space.dv_scale
        stds = np.maximum(RELOOK_STD * self.dv_std * np.linalg.norm(y0, axis=1, keepdims=True), 1e-6) * np.ones((1, 3))
        cma = BatchCMA(y0, stds, -np.ones(3), np.ones(3), self.rng, popsize=VALLEY_POPSIZE, tolx=1e-9,
                       patience=VALLEY_GENERATIONS // 4)

        def vectors(y: np.ndarray, rows: np.ndarray) -> np.ndarray:
            dv = space.decode(np.column_stack([np.full(len(y), 0.5), y])).dv_rtn_mps[:, 0]
            t = self._valley_epochs(centre[rows], dv, which[rows], half)
            return np.column_stack([np.clip((t - t_lo) / span, 0.0, 1.0), y])

        for _ in range(VALLEY_GENERATIONS):
            if cma.stop():
                break
            y = cma.clipped(cma.ask())
            a, lam, _ = y.shape
            rows = np.repeat(np.nonzero(cma.active)[0], lam)
            cma.tell(self.model.rewards(space.decode(vectors(y.reshape(-1, 3), rows))).reshape(a, lam))
            # the bracket follows each search's best (the valley moves with dv)
            centre = t_lo + span * vectors(cma.best_x, np.arange(len(starts)))[:, 0]
        return vectors(cma.best_x, np.arange(len(starts)))

    def _rerepaired(self, x: np.ndarray) -> np.ndarray:
        """Stage 5b for M > 1: the plans x (S, dim) whose last impulse comes after the last
        conjunction (a repair burn) with that impulse found again for the rest of the plan
        (``_corrected``): the searches move the first burns, and the repair that suits them best
        may lie at another orbital phase than the one they were started with, where a local search
        does not go (S', dim)."""
        space = self.space
        plans = space.decode(x)
        bases = []
        for k in range(len(x)):
            plan = plans.plan(k)
            if len(plan.impulses) >= 2 and plan.impulses[-1].epoch_mjd2000 > self.survey.last_mjd2000:
                bases.append(ManeuverPlan(plan.impulses[:-1]))
        return np.array([space.encode(p) for p in self._corrected(bases)]).reshape(-1, space.dim)

    def ask(self) -> np.ndarray:
        if self.stage in ("ladder", "relook", "repair"):
            return self._scaled(self.candidate_x, LADDER)
        if self.stage == "polish":
            span = POLISH if self.polish_round == 0 else POLISH ** (1.0 / 8.0)
            return self._scaled(self.best_x[None], span)
        x = self.refine.clipped(self.refine.ask())
        self._shape = x.shape
        return x.reshape(-1, self.space.dim)

    def score(self, outcomes, rewards: np.ndarray) -> np.ndarray:
        """The situation's rewards; the known-conjunction model learns the passes the evaluated
        plans create (:meth:`KnownConjunctions.learn`)."""
        self.model.learn(outcomes)
        return rewards

    def tell(self, x: np.ndarray, rewards: np.ndarray) -> None:
        super().tell(x, rewards)
        self.used += len(x)
        if self.stage == "ladder":
            x0, _ = self._best_rungs(x, rewards, self.relook_starts)
            self._stopped = {"ladder": "no feasible start"}
            self._ladder_best = x0
            if self.model.learned > self._learned_before:
                # a maneuver created passes: relook also from the starts the model rated best, which
                # may have been judged by such a pass the model now sees and can steer away from
                rated = self.candidate_x[np.argsort(-self._model_rewards, kind="stable")[:RELEARN_STARTS]]
                x0 = np.concatenate([x0, rated])
            if len(x0):
                valley_x = np.concatenate([x0, self._starts_x[:VALLEY_STARTS]])
                self.candidate_x = np.concatenate([self._relook(x0), self._valleys(valley_x)])
                self.stage = "relook"
            else:
                self.stage = "done"
            return
        if self.stage in ("relook", "repair"):
            x0, r0 = self._best_rungs(x, rewards, self.refine_starts)
            if self.stage == "relook":
                x0 = np.concatenate([x0, self._ladder_best])[: self.refine_starts]  # too few finite: the ladder's
                r0 = np.concatenate([r0, np.full(len(x0) - len(r0), -np.inf)])
                self._relook_best = x0, r0
                self.candidate_x = self._rerepaired(x0)
                if len(self.candidate_x):
                    self.stage = "repair"
                    return
            else:  # the refinement starts from the best of both evaluations
                x0, r0 = (np.concatenate([a, b]) for a, b in zip(self._relook_best, (x0, r0), strict=True))
                x0 = x0[np.argsort(-r0, kind="stable")[: self.refine_starts]]
            lower, upper = self.space.bounds()
            self.refine = BatchCMA(x0, self._stds(x0, REFINE_STD), lower, upper, self.rng,
                                   popsize=self.refine_popsize, tolx=1e-8)
            self._budget = self.used + self.evaluations
            self.stage = "refine"
            return
        if self.stage == "polish":
            self.polish_round += 1
            if self.polish_round >= 2:
                self._stopped = {**self._stopped, "polish_rounds": self.polish_round}
                self.stage = "done"
            return
        a, lam, _ = self._shape
        self.refine.tell(rewards.reshape(a, lam))
        if self.refine.stop() or self.used >= self._budget:
            self._stopped = ({"refine": "every CMA-ES search converged (tolx or tolfun)"} if self.refine.stop()
                             else {"refine_evaluations": self.evaluations})
            self.stage = "polish" if self.best_x is not None else "done"

    def stop(self) -> dict[str, Any]:
        if self.stage == "ladder" and len(self.candidate_x) == 0:
            return {"ladder": "no candidate plan"}
        return (self._stopped or {"stage": "done"}) if self.stage == "done" else {}


def scaled(space: ManeuverSpace, x: np.ndarray, factors) -> np.ndarray:
    """The rows of x (N, dim) of an auto-timed ``space`` with their impulses scaled by each factor
    (F * N, dim), factor-major, clipped to the box (the ladder and the polish)."""
    m = space.maneuvers
    lower, upper = space.bounds()
    out = np.tile(x, (len(factors), 1))
    out[:, m:] *= np.repeat(np.asarray(factors, dtype=float), len(x))[:, None]
    return np.clip(out, lower, upper)


def _appended(base: ManeuverPlan, added: PlanBatch) -> PlanBatch:
    """The plans (N,) of ``base`` with each one-impulse plan of ``added`` (N,) after its impulses."""
    n = len(added)
    epochs = np.tile([i.epoch_mjd2000 for i in base.impulses], (n, 1))
    dv = np.tile(np.array([i.dv_rtn_mps for i in base.impulses]).reshape(1, -1, 3), (n, 1, 1))
    return PlanBatch(np.concatenate([epochs, added.epoch_mjd2000], axis=1),
                     np.concatenate([dv, added.dv_rtn_mps], axis=1))


def _solve(lhs: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x (E, 3) with lhs x = rhs for symmetric lhs (E, 3, 3); where one is singular to working
    precision (the reweighting can make some weights 10^12 times others), every system gets a
    ridge of 1e-10 of its mean diagonal."""
    try:
        return np.linalg.solve(lhs, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        ridge = 1e-10 * np.trace(lhs, axis1=1, axis2=2) / 3.0 + 1e-300
        return np.linalg.solve(lhs + ridge[:, None, None] * np.eye(3), rhs[..., None])[..., 0]


def _impulse(epoch: float, dv: np.ndarray):
    from ..model import Impulse

    return Impulse(float(epoch), tuple(float(v) for v in dv))


def _cap(env: Environment) -> float:
    """The largest single impulse allowed (m/s): the per-impulse maximum and the budget, else inf."""
    req = env.situation.requirements
    limits = [v for v in (req.max_dv_per_impulse_mps, req.fuel_budget_mps) if v is not None]
    return float(min(limits)) if limits else np.inf


def auto_space(env: Environment, maneuvers: int, danger: Danger) -> ManeuverSpace:
    return ManeuverSpace(env, "out-of-plane", "auto", maneuvers, False, danger)


__all__ = [
    "AutoAgent",
    "KnownConjunctions",
    "LinearEncounters",
    "PlanBatch",
    "auto_space",
    "burn_deviations",
    "element_deviations",
    "fibonacci_sphere",
    "scaled",
    "scan",
    "surrogate_rewards",
]
