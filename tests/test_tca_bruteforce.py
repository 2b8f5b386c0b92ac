"""Every close approach the engine reports, against a brute-force search.

The brute force knows nothing of the engine's grid, brackets or Newton steps. It
builds each trajectory itself, applying a plan's impulses on its own (dv rotated
from RTN to ECI with the pre-burn state, propagation continued from the post-burn
state). It samples the distance every second over the whole interval with
:func:`spacenav.core.kepler.propagate` (validated against DOP853 in
``test_propagation_dop853.py``), takes every sampled local minimum (and the
interval's ends when the distance increases from the start or decreases to the
end) that could lie within the screening distance, and refines each one by bounded
scalar minimization of the distance in +-2 s around the sample (xatol 1e-6 s).
The refinement evaluates the distance with its own universal-variable propagator
in extended precision (np.longdouble): in float64, rounding noise of ~1e-7 m in
the distance alone would move the minimum of a metre-per-second encounter by
milliseconds. A second between samples is far shorter than the time between two
distance minima in all cases here, so no minimum can hide between samples.

Required agreement (the issue's acceptance criteria): for every plan and every
object, the engine's approaches and the brute-force minima within the screening
distance are the same set (none missed, none spurious), with TCA within 1 ms,
miss distance within 1 cm and the same kind ("tca", "start", "end", "impulse").
Each check prints what it compared (run with ``-s``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from spacenav.core import frames, kepler
from spacenav.engine import APPROACH_KINDS, Environment
from spacenav.model import (
    CartesianState,
    Impulse,
    KeplerianElements,
    ManeuverPlan,
    ModelSettings,
    Situation,
    SpaceObject,
    Uncertainty,
)

MU = 3.986004418e14
DAY = 86400.0
START = 7000.0  # MJD2000 of every synthetic situation
SIGMA = Uncertainty(sigma_rtn_m=(50.0, 50.0, 50.0))

TCA_TOL_S = 1e-3
MISS_TOL_M = 1e-2
SCAN_STEP_S = 1.0
REFINE_HALF_WIDTH_S = 2.0


# ----------------------------------------------------------------------------- brute force

LD = np.longdouble
#: The refinement evaluates distances in extended precision: in float64 the distance
#: of two positions ~7e6 m carries ~1e-7 m of rounding noise, which alone moves the
#: minimum of a slow (m/s) encounter by milliseconds. x86-64 long double has 64 bits.
EXTENDED = np.finfo(LD).eps < 1e-18


def _stumpff(z):
    """Stumpff functions C(z), S(z) (Curtis, eq. 3.52-3.53) in extended precision."""
    if abs(z) < LD(1e-3):
        c = LD(1) / 2 - z / 24 + z * z / 720 - z**3 / 40320 + z**4 / 3628800
        s_ = LD(1) / 6 - z / 120 + z * z / 5040 - z**3 / 362880 + z**4 / 39916800
        return c, s_
    if z > 0:
        sz = np.sqrt(z)
        return 2 * np.sin(sz / 2) ** 2 / z, (sz - np.sin(sz)) / (sz * z)
    sz = np.sqrt(-z)
    return (np.cosh(sz) - 1) / -z, (np.sinh(sz) - sz) / (sz * -z)


def propagate_extended(state0, dt, mu: float) -> np.ndarray:
    """Two-body state after dt seconds, universal-variable Lagrange coefficients (Curtis,
    Algorithms 3.3-3.4) in np.longdouble: written here independently of the engine's
    eccentric-anomaly kernel, used to refine the minima."""
    r0 = np.asarray(state0[:3], dtype=LD)
    v0 = np.asarray(state0[3:], dtype=LD)
    mu = LD(mu)
    dt = LD(dt)
    smu = np.sqrt(mu)
    r0n = np.sqrt(np.sum(r0 * r0))
    vr0 = np.sum(r0 * v0) / r0n
    alpha = 2 / r0n - np.sum(v0 * v0) / mu
    chi = smu * abs(alpha) * dt
    for _ in range(60):
        z = alpha * chi * chi
        c, s_ = _stumpff(z)
        f = r0n * vr0 / smu * chi * chi * c + (1 - alpha * r0n) * chi**3 * s_ + r0n * chi - smu * dt
        fp = r0n * vr0 / smu * chi * (1 - z * s_) + (1 - alpha * r0n) * chi * chi * c + r0n
        step = f / fp
        chi -= step
        if abs(step) <= LD(4e-19) * max(abs(chi), LD(1)):
            break
    z = alpha * chi * chi
    c, s_ = _stumpff(z)
    f_l = 1 - chi * chi / r0n * c
    g_l = dt - chi**3 / smu * s_
    r = f_l * r0 + g_l * v0
    rn = np.sqrt(np.sum(r * r))
    fd = smu / (rn * r0n) * (z * s_ - 1) * chi
    gd = 1 - chi * chi / rn * c
    return np.concatenate([r, fd * r0 + gd * v0])


@dataclass
class Minimum:
    t: float  # s from start
    d: float  # m
    kind: str  # "tca", "start", "end", "impulse", or "tca|impulse" (smooth minimum at a burn epoch)
    speed: float  # relative speed at t (m/s), post-burn side at an impulse
    tca_tol: float  # s: TCA tolerance (1 ms unless the geometry limits the brute force itself)


class Trajectory:
    """Piecewise two-body trajectory: segment k starts at seg_t[k] (s from start) in seg_state[k]."""

    def __init__(self, t0: float, state0: np.ndarray, mu: float):
        self.mu = mu
        self.seg_t = [float(t0)]
        self.seg_state = [np.asarray(state0, dtype=LD)]

    @classmethod
    def of(cls, obj: SpaceObject, start_mjd2000: float, mu: float) -> Trajectory:
        if isinstance(obj.state, KeplerianElements):
            r, v = kepler.elements_to_rv(obj.state.as_array(), mu)
            state = np.concatenate([r, v])
        else:
            state = obj.state.as_array()
        return cls((obj.epoch_mjd2000 - start_mjd2000) * DAY, state, mu)

    def with_impulses(self, plan: ManeuverPlan, start_mjd2000: float) -> Trajectory:
        out = Trajectory(self.seg_t[0], self.seg_state[0], self.mu)
        for imp in plan.impulses:
            tau = (imp.epoch_mjd2000 - start_mjd2000) * DAY
            pre = out.state_extended(tau)
            pre64 = pre.astype(float)
            dv_eci = frames.rtn_to_eci(np.array(imp.dv_rtn_mps), pre64[:3], pre64[3:])
            post = pre.copy()
            post[3:] += dv_eci.astype(LD)
            out.seg_t.append(tau)
            out.seg_state.append(post)
        return out

    def states(self, t: np.ndarray) -> np.ndarray:
        """(T, 6) float64 states at times t (s from start) with kepler.propagate; at an
        impulse epoch the post-burn state."""
        t = np.asarray(t, dtype=float)
        out = np.empty((t.size, 6))
        seg = np.searchsorted(np.array(self.seg_t[1:]), t, side="right")
        for k in np.unique(seg):
            m = seg == k
            s0 = self.seg_state[k].astype(float)
            out[m] = kepler.propagate(s0[None], (t[m] - self.seg_t[k])[None], self.mu)[0]
        return out

    def state_extended(self, t_ref: float, u: float = 0.0, pre_burn: bool = False) -> np.ndarray:
        """(6,) long-double state at t_ref + u (s from start; u kept apart for precision);
        at an impulse epoch the post-burn state, or the pre-burn one with ``pre_burn``."""
        k = int(np.searchsorted(np.array(self.seg_t[1:]), t_ref + u, side="left" if pre_burn else "right"))
        return propagate_extended(self.seg_state[k], (LD(t_ref) - LD(self.seg_t[k])) + LD(u), self.mu)


def brute_force_minima(prot: Trajectory, obj: Trajectory, duration: float, gate: float,
                       impulse_times: tuple[float, ...] = ()) -> list[Minimum]:
    """Every local minimum of the distance over [0, duration] that may lie within the gate."""
    t = np.append(np.arange(0.0, duration, SCAN_STEP_S), duration)
    rel = obj.states(t) - prot.states(t)
    d = np.linalg.norm(rel[:, :3], axis=1)
    speed = np.linalg.norm(rel[:, 3:], axis=1)
    idx = [k for k in range(1, d.size - 1) if d[k] <= d[k - 1] and d[k] < d[k + 1]]
    if d[0] < d[1]:
        idx.insert(0, 0)
    if d[-1] < d[-2]:
        idx.append(d.size - 1)
    # A true minimum within the gate is at most half a step from a sample: that sample is
    # closer than gate + speed * step / 2. Refine every such sampled minimum.
    idx = [k for k in idx if d[k] <= gate + 0.5 * SCAN_STEP_S * 1.01 * speed[k] + 1.0]

    def rel_state(tk, u):
        return obj.state_extended(tk, u) - prot.state_extended(tk, u)

    def dist(tk, u):
        r = rel_state(tk, u)[:3]
        return float(np.sqrt(np.sum(r * r)))

    found: list[Minimum] = []
    for k in idx:
        tk = float(t[k])
        lo = max(0.0, tk - REFINE_HALF_WIDTH_S) - tk
        hi = min(duration, tk + REFINE_HALF_WIDTH_S) - tk
        # Minimize over the offset u from the sample: scipy's bounded method adds a relative
        # tolerance sqrt(eps) |x| to xatol, which at x ~ 5e4 s would be 0.7 ms.
        res = minimize_scalar(lambda u, tk=tk: dist(tk, u), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-6})
        um, dm = float(res.x), float(res.fun)
        kind = "tca"
        if lo == -tk and dist(tk, lo) <= dm:
            um, dm, kind = lo, dist(tk, lo), "start"
        elif hi == duration - tk and dist(tk, hi) <= dm:
            um, dm, kind = hi, dist(tk, hi), "end"
        else:
            at_burn = [ti for ti in impulse_times if abs(tk + um - ti) < 1e-4]
            if at_burn:
                # A kink minimum when the range rate is negative before the burn and positive
                # after it; when the pre-burn range rate is ~0 the smooth minimum merely
                # coincides with the burn and either label is right.
                ti = at_burn[0]
                pre = obj.state_extended(ti) - prot.state_extended(ti, pre_burn=True)
                post = obj.state_extended(ti) - prot.state_extended(ti)
                f_pre = float(np.sum(pre[:3] * pre[3:]))
                f_post = float(np.sum(post[:3] * post[3:]))
                eps = 1e-6 * dm
                um, dm = ti - tk, float(np.sqrt(np.sum(post[:3] ** 2)))
                kind = "impulse" if f_pre < -eps and f_post > eps else "tca|impulse"
        tm = tk + um
        if found and abs(found[-1].t - tm) < 0.5:  # the same minimum seen from two samples
            if dm < found[-1].d:
                found.pop()
            else:
                continue
        rs = rel_state(tk, um).astype(float)
        v = float(np.linalg.norm(rs[3:]))
        # Without extended precision the brute force cannot resolve a slow minimum to 1 ms:
        # distance noise sigma ~1e-7 m moves the minimum of sqrt(d^2 + v^2 dt^2) by
        # ~sqrt(2 d sigma) / v; widen the TCA tolerance to that there (and only there).
        tol = TCA_TOL_S
        if not EXTENDED and kind == "tca":
            tol = max(TCA_TOL_S, 3.0 * np.sqrt(2.0 * dm * 1e-7) / max(v, 1e-9))
        found.append(Minimum(tm, dm, kind, v, tol))
    # A burn can start a minimum of its own: when the range rate is negative just after it,
    # the distance dips for a moment (milliseconds for a slow pass) before growing again, a
    # minimum the 1 s scan cannot see; and a burn that reverses the range rate is a kink.
    for ti in impulse_times:
        if not 0.0 < ti < duration:
            continue
        pre = obj.state_extended(ti) - prot.state_extended(ti, pre_burn=True)
        post = obj.state_extended(ti) - prot.state_extended(ti)
        f_pre = float(np.sum(pre[:3] * pre[3:]))
        f_post = float(np.sum(post[:3] * post[3:]))
        extra = None
        if f_pre < 0.0 < f_post:
            extra = (ti, float(np.sqrt(np.sum(post[:3] ** 2))), "impulse")
        elif f_post < 0.0:
            hi = min(duration, ti + REFINE_HALF_WIDTH_S) - ti
            res = minimize_scalar(lambda u, ti=ti: dist(ti, u), bounds=(1e-9, hi), method="bounded",
                                  options={"xatol": 1e-7})
            if float(res.x) < hi - 1e-3:  # an interior minimum after the burn
                extra = (ti + float(res.x), float(res.fun), "tca")
        if extra is None or extra[1] > gate + 1.0 or any(abs(m.t - extra[0]) < 1e-2 for m in found):
            continue
        v = float(np.linalg.norm(rel_state(extra[0], 0.0).astype(float)[3:]))
        found.append(Minimum(extra[0], extra[1], extra[2], v, TCA_TOL_S))
    found.sort(key=lambda m: m.t)
    return found


def check_against_brute_force(situation: Situation, plans: list[ManeuverPlan]) -> dict:
    """Evaluate the plans with the engine and compare every approach; return statistics."""
    mu = situation.model.mu
    gate = situation.model.screening_distance_m
    duration = situation.duration_s
    env = Environment(situation)
    batch = env.evaluate(plans)
    nominal = env.evaluate(None)
    unmaneuvered = [np.append(nominal.approach_tca_s[nominal.approach_object == n], np.inf)
                    for n in range(len(situation.objects))]
    objects = [Trajectory.of(o, situation.start_mjd2000, mu) for o in situation.objects]
    base = Trajectory.of(situation.protected, situation.start_mjd2000, mu)
    if not EXTENDED:
        warnings.warn("no extended precision: slow-encounter TCA tolerances widened", stacklevel=2)
    stats = {"approaches": 0, "max_dt": 0.0, "max_dd": 0.0, "kinds": set(), "min_speed": np.inf,
             "max_speed": 0.0, "max_tol": 0.0}
    for p, plan in enumerate(plans):
        prot = base.with_impulses(plan, situation.start_mjd2000)
        taus = tuple((imp.epoch_mjd2000 - situation.start_mjd2000) * DAY for imp in plan.impulses)
        for n, obj in enumerate(objects):
            label = f"plan {p}, object {situation.objects[n].name}"
            rows = np.nonzero((batch.approach_plan == p) & (batch.approach_object == n))[0]
            eng_t = batch.approach_tca_s[rows]
            eng_d = batch.approach_miss_m[rows]
            eng_kind = [APPROACH_KINDS[k] for k in batch.approach_kind[rows]]
            eng_speed = batch.approach_speed_mps[rows]
            bf = brute_force_minima(prot, obj, duration, gate, taus)
            # none missed
            for m in bf:
                if m.d > gate - MISS_TOL_M:
                    continue
                j = int(np.argmin(np.abs(eng_t - m.t))) if rows.size else -1
                assert j >= 0 and abs(eng_t[j] - m.t) < 1.0, (
                    f"{label}: missed approach at t={m.t:.4f} s, d={m.d:.3f} m ({m.kind})")
                dt_err, dd_err = abs(eng_t[j] - m.t), abs(eng_d[j] - m.d)
                assert dt_err < m.tca_tol, f"{label}: TCA {eng_t[j]:.6f} s vs brute force {m.t:.6f} s"
                assert dd_err < MISS_TOL_M, f"{label}: miss {eng_d[j]:.4f} m vs brute force {m.d:.4f} m"
                assert eng_kind[j] in m.kind.split("|"), (
                    f"{label}: kind {eng_kind[j]} vs brute force {m.kind} at {m.t:.3f}")
                if m.kind in ("tca", "start", "end"):
                    assert abs(eng_speed[j] - m.speed) < 1e-4 * max(1.0, m.speed), label
                stats["approaches"] += 1
                stats["max_dt"] = max(stats["max_dt"], dt_err)
                stats["max_dd"] = max(stats["max_dd"], dd_err)
                stats["kinds"].add(m.kind)
                stats["max_tol"] = max(stats["max_tol"], m.tca_tol)
                stats["min_speed"] = min(stats["min_speed"], m.speed)
                stats["max_speed"] = max(stats["max_speed"], m.speed)
            # none spurious: each reported approach is a brute-force minimum within the gate, or
            # beyond it an unmaneuvered pass the plan moved past the gate (followed, still counted)
            wide = None
            for te, de, ke in zip(eng_t, eng_d, eng_kind, strict=True):
                if de > gate:
                    wide = wide or brute_force_minima(prot, obj, duration, float(eng_d.max()) + 1.0, taus)
                    same = [m for m in wide if abs(m.t - te) < m.tca_tol and abs(m.d - de) < MISS_TOL_M]
                    assert same, f"{label}: approach beyond the gate at t={te:.4f} s, d={de:.3f} m is no minimum"
                    assert np.min(np.abs(unmaneuvered[n] - te)) < env.grid_step_s, (
                        f"{label}: approach beyond the gate at t={te:.4f} s follows no unmaneuvered pass")
                    continue
                near = [m for m in bf if abs(m.t - te) < m.tca_tol and m.d <= gate + MISS_TOL_M]
                assert near, f"{label}: spurious approach at t={te:.4f} s, d={de:.3f} m ({ke})"
            assert len(set(np.round(eng_t, 3))) == len(eng_t), f"{label}: duplicated approaches {eng_t}"
    # totals are consistent with the per-approach Pc
    for p in range(len(plans)):
        pcs = batch.approach_pc[batch.approach_plan == p]
        assert batch.total_pc[p] == pytest.approx(-np.expm1(np.sum(np.log1p(-pcs))), rel=1e-9, abs=1e-300)
    print(f"{situation.name or 'situation'}: {stats['approaches']} approaches checked, kinds {sorted(stats['kinds'])}, "
          f"max |dTCA| {stats['max_dt'] * 1e3:.3g} ms, max |dmiss| {stats['max_dd'] * 1e3:.3g} mm, "
          f"speeds {stats['min_speed']:.3g}-{stats['max_speed']:.4g} m/s, max TCA tol {stats['max_tol'] * 1e3:.3g} ms")
    return stats


# ----------------------------------------------------------------------------- scenario builders

def state_at(obj_state: np.ndarray, t: float) -> np.ndarray:
    return kepler.propagate(obj_state[None], np.array([[t]]), MU)[0, 0]


def crossing(name: str, prot_state0: np.ndarray, t_c: float, *, offset_rtn=(0.0, 0.0, 0.0),
             theta: float = np.pi / 2, speed_ratio: float = 1.0, gamma: float = 0.0,
             a_e: tuple[float, float] | None = None) -> SpaceObject:
    """An object passing the protected object's position at t_c (s from start) plus an offset.

    Its velocity at t_c has ``speed_ratio`` x the protected speed and flight-path
    angle ``gamma`` (or, with ``a_e``, the speed and |gamma| of an orbit of that
    semi-major axis and eccentricity through that point, gamma's sign kept), and is
    turned by ``theta`` about the local vertical from the protected velocity's
    horizontal direction. The object's state is given at its own epoch t_c.
    """
    p = state_at(prot_state0, t_c)
    r, v = p[:3], p[3:]
    r_hat = r / np.linalg.norm(r)
    n_hat = np.cross(r, v)
    n_hat /= np.linalg.norm(n_hat)
    t_hat = np.cross(n_hat, r_hat)
    pos = r + offset_rtn[0] * r_hat + offset_rtn[1] * t_hat + offset_rtn[2] * n_hat
    mag = speed_ratio * np.linalg.norm(v)
    if a_e is not None:
        a, e = a_e
        rn = np.linalg.norm(pos)
        mag = np.sqrt(MU * (2 / rn - 1 / a))
        gamma = np.copysign(np.arccos(np.sqrt(MU * a * (1 - e * e)) / (rn * mag)), gamma)
    vel = mag * (np.sin(gamma) * r_hat + np.cos(gamma) * (np.cos(theta) * t_hat + np.sin(theta) * n_hat))
    return SpaceObject(name, START + t_c / DAY, CartesianState(tuple(pos), tuple(vel)), 1.0, SIGMA)


def protected(elements=(7000e3, 0.001, 0.9, 0.4, 1.1, 2.0)) -> tuple[SpaceObject, np.ndarray]:
    obj = SpaceObject("PROT", START, KeplerianElements(*elements), 2.0, SIGMA)
    return obj, obj.state_vector(MU)


def situation(prot: SpaceObject, objects, duration_days: float, gate: float) -> Situation:
    return Situation(prot, tuple(objects), START, START + duration_days,
                     model=ModelSettings(pc_method="foster", screening_distance_m=gate))


def tc(seconds: float) -> float:
    return START + seconds / DAY


# ----------------------------------------------------------------------------- cases

def test_fast_crossing():
    prot, s0 = protected()
    objs = [crossing("FAST1", s0, 20000.3, offset_rtn=(120.0, -40.0, 300.0), theta=np.radians(100)),
            crossing("HEADON", s0, 41234.567, offset_rtn=(-60.0, 10.0, 25.0), theta=np.radians(178))]
    stats = check_against_brute_force(situation(prot, objs, 1.0, 10e3), [ManeuverPlan()])
    assert stats["approaches"] >= 4
    assert stats["max_speed"] > 10e3
    assert stats["min_speed"] > 10e3


def test_slow_encounter():
    """Nearly identical orbits a few hundred metres apart: relative speed of metres per second."""
    prot, s0 = protected()
    objs = [crossing("SLOW1", s0, 30000.0, offset_rtn=(300.0, 150.0, 0.0), theta=1e-3),
            crossing("SLOW2", s0, 52000.0, offset_rtn=(-250.0, 0.0, 80.0), theta=2.5e-3, speed_ratio=1 + 3e-6)]
    stats = check_against_brute_force(situation(prot, objs, 1.0, 5e3), [ManeuverPlan()])
    assert stats["approaches"] >= 4
    assert stats["min_speed"] < 10.0


def test_near_co_orbital_long_drift():
    """Same plane, semi-major axes ~2 km apart: a drifting encounter lasting about an orbit."""
    prot, s0 = protected((7000e3, 0.0, 0.9, 0.4, 0.0, 2.0))
    objs = [crossing("COORB", s0, 40000.0, offset_rtn=(-400.0, 0.0, 150.0), theta=0.0, speed_ratio=1 + 1.4e-4),
            crossing("COORB_E", s0, 45000.0, offset_rtn=(200.0, 500.0, 0.0), theta=0.0, speed_ratio=1 - 1e-4,
                     gamma=3e-4)]
    stats = check_against_brute_force(situation(prot, objs, 1.0, 20e3), [ManeuverPlan()])
    assert stats["approaches"] >= 3
    assert stats["min_speed"] < 5.0


def test_several_objects_in_the_gate_at_once():
    """Like the original's branch_comparison/simple.env: four objects meet the protected object
    at the same instant, from different directions (the original crashed on this)."""
    prot, s0 = protected()
    t_c = 12345.0
    objs = [crossing("A", s0, t_c, offset_rtn=(100.0, -50.0, 30.0), theta=np.radians(90)),
            crossing("B", s0, t_c, offset_rtn=(-20.0, 40.0, -120.0), theta=np.radians(135)),
            crossing("C", s0, t_c + 0.05, offset_rtn=(0.0, 0.0, 300.0), theta=np.radians(179.5)),
            crossing("D", s0, t_c - 0.2, offset_rtn=(500.0, 200.0, 0.0), theta=np.radians(10)),
            crossing("E", s0, t_c + 30.0, offset_rtn=(50.0, 0.0, 0.0), theta=np.radians(0.5))]
    stats = check_against_brute_force(situation(prot, objs, 0.5, 10e3), [ManeuverPlan()])
    assert stats["approaches"] >= 10


def test_retrograde_copies_like_simple_env():
    """The original's simple.env geometry built from elements: retrograde copies of the orbit
    (inclination + pi, semi-major axes tens of metres apart), all at the node at once."""
    el = (7066938.5, 0.00145, 4.857539287, 5.8471113029, 5.0373483431, 1.245212136)
    prot = SpaceObject("PROT", START, KeplerianElements(*el), 20.0, SIGMA)
    objs = [SpaceObject(f"D{k}", START, KeplerianElements(a, *el[1:2], el[2] - np.pi, *el[3:]), 0.1, SIGMA)
            for k, a in enumerate((7066970.5, 7066928.8, 7067023.4, 7066952.1))]
    sit = Situation(prot, tuple(objs), START - 0.03, START + 0.001,
                    model=ModelSettings(pc_method="foster", screening_distance_m=2000.0))
    stats = check_against_brute_force(sit, [ManeuverPlan()])
    assert stats["approaches"] == 4


def test_eccentric_object_crossing():
    """An e = 0.15 object (a = 8000 km, perigee 6800 km) crossing a 7000 km orbit."""
    prot, s0 = protected()
    objs = [crossing("ECC", s0, 33333.3, offset_rtn=(-200.0, 0.0, 700.0), theta=np.radians(60),
                     a_e=(8000e3, 0.15), gamma=1.0),
            crossing("ECC_IN", s0, 60000.0, offset_rtn=(0.0, 300.0, -300.0), theta=np.radians(150),
                     a_e=(8000e3, 0.15), gamma=-1.0)]
    el = kepler.rv_to_elements(np.array(objs[0].state.r_m), np.array(objs[0].state.v_mps), MU)
    assert el[1] == pytest.approx(0.15, abs=1e-3)
    stats = check_against_brute_force(situation(prot, objs, 1.0, 15e3), [ManeuverPlan()])
    assert stats["approaches"] >= 2


def test_boundary_minima_start_and_end():
    """A pass just before the start (distance increasing there) and one just after the end
    (distance still decreasing): reported at the boundaries as kinds "start" and "end"."""
    prot, s0 = protected()
    duration = 20000.0
    objs = [crossing("BEFORE", s0, -25.0, offset_rtn=(400.0, 0.0, 300.0), theta=np.radians(1.0)),
            crossing("AFTER", s0, duration + 40.0, offset_rtn=(-300.0, 100.0, 0.0), theta=np.radians(0.8)),
            crossing("FAST_AFTER", s0, duration + 0.3, offset_rtn=(100.0, 0.0, 100.0), theta=np.radians(120))]
    sit = situation(prot, objs, duration / DAY, 8e3)
    batch = Environment(sit).evaluate([ManeuverPlan()])
    kinds = {(batch.object_names[o], APPROACH_KINDS[k])
             for o, k in zip(batch.approach_object, batch.approach_kind, strict=True)}
    assert ("BEFORE", "start") in kinds
    assert ("AFTER", "end") in kinds
    assert ("FAST_AFTER", "end") in kinds
    stats = check_against_brute_force(sit, [ManeuverPlan()])
    assert {"start", "end"} <= stats["kinds"]


def _rtn_of_eci(vec, state):
    return frames.eci_to_rtn(np.asarray(vec), state[:3], state[3:])


def kink_burn(prot: SpaceObject, s0: np.ndarray, slow_obj: SpaceObject) -> tuple[float, ManeuverPlan]:
    """The closest pass with ``slow_obj`` (brute force, unmaneuvered) and a plan burning 3 s
    before it, pushing the protected object away along the line of sight: the range rate
    flips sign at the burn (a kink minimum, kind "impulse"). Returns (t_min, plan)."""
    slow = Trajectory.of(slow_obj, START, MU)
    t_min = min(brute_force_minima(Trajectory.of(prot, START, MU), slow, DAY, 10e3), key=lambda m: m.d).t
    t_kink = t_min - 3.0
    p_burn = state_at(s0, t_kink)
    o_burn = slow.states(np.array([t_kink]))[0]
    dr = o_burn[:3] - p_burn[:3]
    away = -dr / np.linalg.norm(dr) * 2.0 * np.linalg.norm(o_burn[3:] - p_burn[3:])
    return t_min, ManeuverPlan((Impulse(tc(t_kink), tuple(float(x) for x in _rtn_of_eci(away, p_burn))),))


def test_maneuvered_plans():
    """Plans with impulses far from, right inside and across encounters, several per plan, in
    one batch (plans of different lengths are padded by the engine)."""
    prot, s0 = protected()
    t_fast, t_slow = 20000.3, 50000.0
    objs = [crossing("FAST", s0, t_fast, offset_rtn=(120.0, -40.0, 300.0), theta=np.radians(100)),
            crossing("SLOW", s0, t_slow, offset_rtn=(300.0, 150.0, 0.0), theta=1e-3)]
    sit = situation(prot, objs, 1.0, 10e3)
    t_min, kink_plan = kink_burn(prot, s0, objs[1])
    plans = [
        ManeuverPlan(),
        ManeuverPlan((Impulse(tc(1000.0), (0.0, 0.3, 0.0)),)),
        ManeuverPlan((Impulse(tc(t_fast - 0.4), (0.5, -1.0, 2.0)),)),  # inside the fast encounter
        kink_plan,
        ManeuverPlan((  # several impulses, two inside the same encounter, two at one epoch
            Impulse(tc(0.0), (0.0, 0.05, 0.0)),
            Impulse(tc(500.0), (0.0, 0.2, 0.0)),
            Impulse(tc(t_fast - 0.2), (0.0, 0.0, 1.5)),
            Impulse(tc(t_fast + 0.3), (1.0, 0.0, 0.0)),
            Impulse(tc(30000.0), (0.0, -0.1, 0.0)),
            Impulse(tc(30000.0), (0.0, 0.0, 0.4)),
            Impulse(tc(t_min - 2.0), (0.0, 0.0, -3.0)),
            Impulse(tc(DAY), (0.0, 1.0, 0.0)),
        )),
    ]
    stats = check_against_brute_force(sit, plans)
    assert "impulse" in stats["kinds"]
    assert stats["approaches"] >= 20


def test_randomized_crossings():
    """20 random crossing geometries (fixed seed) in four situations of five objects each."""
    rng = np.random.default_rng(20240611)
    total = 0
    for _ in range(4):
        a = rng.uniform(6800e3, 8000e3)
        el = (a, rng.uniform(0.0, 0.05), rng.uniform(0.0, np.pi), rng.uniform(0, 2 * np.pi),
              rng.uniform(0, 2 * np.pi), rng.uniform(0, 2 * np.pi))
        prot, s0 = protected(el)
        duration = 0.5 * DAY
        objs = []
        for k in range(5):
            objs.append(crossing(
                f"R{k}", s0, rng.uniform(-600.0, duration + 600.0),
                offset_rtn=tuple(rng.normal(0.0, 1500.0, 3)),
                theta=rng.uniform(-np.pi, np.pi) if rng.random() < 0.8 else rng.normal(0.0, 0.01),
                speed_ratio=rng.uniform(0.97, 1.05), gamma=rng.normal(0.0, 0.05)))
        stats = check_against_brute_force(situation(prot, objs, duration / DAY, 10e3), [ManeuverPlan()])
        total += stats["approaches"]
    assert total >= 20


def test_extended_propagator_agrees_with_kepler_propagate():
    """The brute force's own long-double propagator and the engine's kernel describe the same
    motion (to well under the 1 cm miss tolerance) over a day, both directions, e up to 0.7."""
    for el in [(7000e3, 0.0, 0.9, 0.4, 0.0, 2.0), (7000e3, 0.001, 2.5, 0.4, 1.1, 2.0),
               (26600e3, 0.7, 1.1, 5.0, 4.7, 0.1)]:
        s0 = np.concatenate(kepler.elements_to_rv(np.array(el), MU))
        t = np.array([-DAY, -1234.5, 0.0, 1e-3, 60.0, 5000.0, 43210.0, DAY])
        ref = kepler.propagate(s0[None], t[None], MU)[0]
        ext = np.array([propagate_extended(s0, x, MU).astype(float) for x in t])
        assert np.abs(ext[:, :3] - ref[:, :3]).max() < 1e-5
        assert np.abs(ext[:, 3:] - ref[:, 3:]).max() < 1e-8


def _slow_situation(grid_step_s=None):
    prot, s0 = protected()
    slow = crossing("SLOW", s0, 50000.0, offset_rtn=(300.0, 150.0, 0.0), theta=1e-3)
    fast = crossing("FAST", s0, 20000.0, offset_rtn=(120.0, -40.0, 300.0), theta=np.radians(100))
    sit = situation(prot, [slow, fast], 1.0, 10e3)
    if grid_step_s is not None:
        sit = sit.with_model(grid_step_s=grid_step_s)
    traj = Trajectory.of(slow, START, MU)
    t_min = min(brute_force_minima(Trajectory.of(prot, START, MU), traj, DAY, 10e3), key=lambda m: m.d).t

    def away(t, scale=2.0):
        """RTN dv at t pushing the protected object away from SLOW at scale x the relative speed."""
        p, o = state_at(s0, t), traj.states(np.array([t]))[0]
        dr = o[:3] - p[:3]
        return tuple(_rtn_of_eci(-dr / np.linalg.norm(dr) * scale * np.linalg.norm(o[3:] - p[3:]), p))

    return sit, t_min, away


def test_impulses_on_grid_points_at_tca_and_at_the_ends():
    """Burns exactly on the engine's grid (step forced to 100 s), exactly at a TCA, at the
    start and at the end of the interval."""
    sit, t_min, away = _slow_situation(grid_step_s=100.0)
    t_grid = np.floor(t_min / 100.0) * 100.0
    plans = [
        ManeuverPlan((Impulse(tc(20000.0), (0.0, 0.0, 1.0)),)),  # on a grid point, at the FAST TCA
        ManeuverPlan((Impulse(tc(t_grid), away(t_grid)),)),  # on a grid point, inside the SLOW pass
        ManeuverPlan((Impulse(tc(t_min), away(t_min)),)),  # exactly at the SLOW TCA
        ManeuverPlan((Impulse(tc(0.0), (0.0, 0.0, 5.0)), Impulse(tc(DAY), (0.0, 1.0, 0.0)))),
    ]
    stats = check_against_brute_force(sit, plans)
    assert stats["approaches"] >= 15


def test_two_impulses_at_one_epoch_cancelling():
    """Two burns at the same epoch inside a slow pass: the first reverses the range rate, the
    second undoes it, so the trajectory is the unmaneuvered one and the only minimum is the
    smooth TCA one second later. (The kink test must compare the range rate before the first
    burn with the one after the last: judged after the first burn alone, a spurious "impulse"
    approach appeared with a Pc 1000 times the true one.)"""
    sit, t_min, away = _slow_situation()
    t_burn = t_min - 1.0
    pre = state_at(protected()[1], t_burn)
    dv_eci = frames.rtn_to_eci(np.array(away(t_burn)), pre[:3], pre[3:])
    env = Environment(sit)
    plan = env.plan_from_eci([(tc(t_burn), dv_eci), (tc(t_burn), -dv_eci)])  # cancel exactly in ECI
    batch = env.evaluate([ManeuverPlan(), plan])
    check_against_brute_force(sit, [plan])
    assert batch.total_pc[1] == pytest.approx(batch.total_pc[0], rel=1e-6)


def test_shallow_minimum_and_maximum_within_one_grid_step():
    """A slow (1.4 m/s), nearly co-orbital pass found by a randomized search: the distance has
    a local minimum of 3563.064 m at t = 264.75 s and a local maximum of 3564.214 m at ~368 s,
    both inside the engine's grid step [198.17, 396.33] s (step = period / 32), where the range
    rate is negative at both ends: only the slow-step sampling of the interpolant finds it."""
    prot = SpaceObject("PROT", START, KeplerianElements(
        7420865.350158177, 0.0066522869028502706, 0.4748394997412644, 4.7519233742798805,
        3.6499721279332538, 3.4011189971219133), 2.0, SIGMA)
    obj = SpaceObject("O3", 7000.033127501542, CartesianState(
        (-3126611.2395024896, 6512661.657727651, -1472712.0545584795),
        (-5769.4263505503095, -3455.2881519536413, -3034.3232011292007)), 1.0, SIGMA)
    check_against_brute_force(situation(prot, [obj], 0.5, 5e3), [ManeuverPlan()])


def test_shallow_pair_misplaced_by_the_interpolation():
    """Found by tools/stress_tca.py (seed 7, case 388): at 38 m/s a 2 cm deep minimum at
    32688.3 s with its maximum 33 s later. The interpolant puts the zero of f 17 s late,
    where the true f does not change sign: the engine must find the bracket again on the
    true f rather than drop the minimum."""
    prot = SpaceObject("PROT", START, KeplerianElements(
        6853250.914985802, 0.003349936469724073, 0.1829833778995092, 1.8113288172316295,
        4.719933614540298, 3.450735564626004), 2.0, SIGMA)
    obj = SpaceObject("O0", 7000.541374062106, CartesianState(
        (4677633.401583157, -4953969.574181459, -626009.2053980972),
        (5392.056334502175, 5272.3267576387325, -1215.8440992294168)), 1.0, SIGMA)
    stats = check_against_brute_force(situation(prot, [obj], 0.7021886951015, 50e3), [ManeuverPlan()])
    assert stats["approaches"] == 17


def test_quiet_compilation_ignores_only_numbas_inliner_warning_and_only_before_compiling():
    """``tca.quiet_compilation`` hides numba's NumbaIRAssumptionWarning (its inliner's "internal
    pedantic check", raised once when the TCA kernels compile) and nothing else, and only while the
    kernel has not been compiled in this process."""
    from types import SimpleNamespace

    from numba.core.errors import NumbaIRAssumptionWarning

    from spacenav.core import tca

    for compiled, expected in ((False, ["other"]), (True, ["inliner", "other"])):
        kernel = SimpleNamespace(signatures=["(float64,)"] if compiled else [])
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            with tca.quiet_compilation(kernel):
                warnings.warn("inliner", NumbaIRAssumptionWarning, stacklevel=1)
                warnings.warn("other", UserWarning, stacklevel=1)
        assert [str(w.message).split("\n")[0] for w in seen] == expected
