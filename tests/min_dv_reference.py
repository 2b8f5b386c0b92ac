"""An independent minimum single-impulse dv for one conjunction, for the min-dv objective's tests
and benchmark (issue 13, item 6). Shares no code with SpaceNav's engine or agents.

Model: two-body motion of the primary (the model SpaceNav's CDM situations use), integrated
with scipy's DOP853 together with its variational equations, so that for a burn dv (ECI, m/s)
at epoch t_b the primary's position at TCA moves by Phi_rv(t_tca, t_b) dv; projected on the
encounter plane (normal to the relative velocity; the TCA shift is the along-velocity part) the
miss becomes m(dv) = m0 - G dv with G = P Phi_rv (2 x 3) — the linear encounter of Alfano 2007
and of the optimal-impulse method of Bombardelli & Hernando-Ayuso (2015, JGCD 38(11)).

The minimum: the Pc of a miss m (the 2D Gaussian of the combined covariance over the
hard-body disc about m) falls along every ray from the origin (Anderson's theorem: a centred
symmetric unimodal density, a symmetric convex set), so {Pc <= X} is the outside of a
star-shaped curve m*(theta), found by bisection per ray. The smallest burn reaching a point m*
is the minimum-norm solution |G^+ (m0 - m*)|, and the smallest that brings the Pc to X is the
least of those over the curve and over the burn epochs. Brute force checks it: random burns of
smaller magnitude never reach Pc <= X (``brute_force_check``), and the burn, propagated without
linearization to the new TCA, reaches X (``nonlinear_pc``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize, minimize_scalar

from .pc_reference import reference_pc

MU = 3.986004418e14  # m^3/s^2, the value of SpaceNav's model (docs/design.md, Constants)

_GL_R, _GL_WR = np.polynomial.legendre.leggauss(48)
_N_ANGLE = 96


def disc_pc(miss: np.ndarray, cov: np.ndarray, hbr: float) -> np.ndarray:
    """Pc (N,) of misses (N, 2): the mass of N(0, cov) in the disc of radius hbr about each miss,
    by Gauss-Legendre in radius x the trapezoidal rule in angle (exact for the periodic angle)."""
    inv = np.linalg.inv(cov)
    norm = 1.0 / (2.0 * np.pi * np.sqrt(np.linalg.det(cov)))
    r = 0.5 * hbr * (_GL_R + 1.0)
    wr = 0.5 * hbr * _GL_WR * r
    phi = np.arange(_N_ANGLE) * (2.0 * np.pi / _N_ANGLE)
    offsets = np.stack([np.outer(r, np.cos(phi)).ravel(), np.outer(r, np.sin(phi)).ravel()])  # (2, R * A)
    m = np.atleast_2d(np.asarray(miss, dtype=float))
    # (m + o)^T inv (m + o), expanded: one (N, 2) x (2, R * A) product
    q = (np.einsum("ni,ij,nj->n", m, inv, m)[:, None] + 2.0 * (m @ inv) @ offsets
         + np.einsum("ik,ij,jk->k", offsets, inv, offsets)[None])
    weights = np.repeat(wr, _N_ANGLE) * (2.0 * np.pi / _N_ANGLE)
    return norm * (np.exp(-0.5 * q) @ weights)


def _rhs(t: float, y: np.ndarray) -> np.ndarray:
    r = y[:3]
    rn = np.linalg.norm(r)
    gravity = -MU * r / rn**3
    grad = MU / rn**3 * (3.0 * np.outer(r, r) / rn**2 - np.eye(3))
    phi = y[6:].reshape(6, 6)
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3:, :3] = grad
    return np.concatenate([y[3:6], gravity, (a @ phi).ravel()])


class Trajectory:
    """The primary's two-body trajectory and its state transitions, integrated once backward from
    the TCA state over [earliest_s, 0] s (state and variational equations, DOP853, rtol 1e-12,
    dense output)."""

    def __init__(self, state_tca: np.ndarray, earliest_s: float) -> None:
        y0 = np.concatenate([state_tca, np.eye(6).ravel()])
        self._sol = solve_ivp(_rhs, (0.0, float(earliest_s) - 1.0), y0, method="DOP853", dense_output=True,
                              rtol=1e-12, atol=1e-9)
        if not self._sol.success:
            raise RuntimeError(self._sol.message)

    def transitions(self, times_s: np.ndarray) -> np.ndarray:
        """Phi(t_tca, t) (N, 6, 6) at times (N,) s from TCA."""
        back = self._sol.sol(np.asarray(times_s, dtype=float)).T[:, 6:].reshape(-1, 6, 6)  # Phi(t, t_tca)
        return np.linalg.inv(back)


@dataclass
class Encounter:
    """One conjunction at TCA: ECI states of both objects (m, m/s), combined 3x3 position
    covariance (m^2), hard-body radius (m)."""

    primary: np.ndarray
    secondary: np.ndarray
    covariance: np.ndarray
    hbr_m: float

    @classmethod
    def from_cdm(cls, conj) -> Encounter:
        """The encounter a parsed CDM (``spacenav.io.cdm.CdmConjunction``) states: its two EME2000
        states, the sum of its two position covariances, its hard-body radius."""
        hbr, _ = conj.required_hbr_m(None)
        return cls(np.concatenate([conj.primary.r_eci_m, conj.primary.v_eci_mps]),
                   np.concatenate([conj.secondary.r_eci_m, conj.secondary.v_eci_mps]),
                   (conj.primary.covariance_eci + conj.secondary.covariance_eci)[:3, :3], hbr)

    def plane(self) -> np.ndarray:
        """Encounter-plane axes (2, 3): normal to the relative velocity, the first along the miss."""
        dr = self.secondary[:3] - self.primary[:3]
        w = self.secondary[3:] - self.primary[3:]
        w_hat = w / np.linalg.norm(w)
        e1 = dr - (dr @ w_hat) * w_hat
        e1 /= np.linalg.norm(e1)
        return np.array([e1, np.cross(w_hat, e1)])

    def miss_and_cov(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.plane()
        return p @ (self.secondary[:3] - self.primary[:3]), p @ self.covariance @ p.T

    def pc(self) -> float:
        miss, cov = self.miss_and_cov()
        return float(reference_pc(miss, cov, self.hbr_m))


def boundary(cov: np.ndarray, hbr: float, pc_max: float, theta: np.ndarray) -> np.ndarray:
    """Points m*(theta) (N, 2) of the curve Pc = pc_max around the origin, on the rays
    m = r L (cos theta, sin theta), C = L L^T (rays even in the covariance's metric, where the
    curve is near a circle), by bisection on r per ray."""
    chol = np.linalg.cholesky(cov)
    u = np.stack([np.cos(theta), np.sin(theta)], axis=1) @ chol.T
    lo = np.zeros(theta.size)
    hi = np.full(theta.size, 1.0)
    while np.any(disc_pc(u * hi[:, None], cov, hbr) > pc_max):
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        above = disc_pc(u * mid[:, None], cov, hbr) > pc_max
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    return u * hi[:, None]


@dataclass
class MinimumBurn:
    """The cheapest single burn found: epoch (s from TCA, < 0), dv (ECI m/s), |dv|, the targeted
    miss, and the cheapest |dv| per epoch of the grid."""

    t_s: float
    dv_eci: np.ndarray
    dv_mps: float
    target_miss: np.ndarray
    grid_t_s: np.ndarray
    grid_dv_mps: np.ndarray
    trajectory: Trajectory


def minimum_burn(enc: Encounter, pc_max: float, earliest_s: float, latest_s: float = -1.0,
                 step_s: float = 10.0, n_rays: int = 2880) -> MinimumBurn:
    """The smallest single impulse with burn epoch in [earliest_s, latest_s] s from TCA that brings
    the linearized Pc to pc_max: every ``step_s`` of the window x ``n_rays`` points of the Pc = X
    curve, then Nelder-Mead on (epoch, ray angle) from the best of them."""
    miss0, cov = enc.miss_and_cov()
    theta = np.arange(n_rays) * (2.0 * np.pi / n_rays)
    curve = boundary(cov, enc.hbr_m, pc_max, theta)
    plane = enc.plane()

    path = Trajectory(enc.primary, earliest_s)

    def burns(times: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Minimum-norm burns (N, K, 3) at times (N,) reaching targets (K, 2)."""
        pinv = np.linalg.pinv(np.einsum("pi,nij->npj", plane, path.transitions(times)[:, :3, 3:]))  # (N, 3, 2)
        return np.einsum("nij,kj->nki", pinv, miss0[None] - targets)

    grid = np.arange(earliest_s, latest_s + 1e-9, step_s)
    chunks = np.array_split(grid, 1 + grid.size // 500)
    norms = np.concatenate([np.linalg.norm(burns(chunk, curve), axis=2) for chunk in chunks])
    i, k = np.unravel_index(int(np.argmin(norms)), norms.shape)

    def cost(x: np.ndarray) -> float:
        t = float(np.clip(x[0], earliest_s, latest_s))
        return float(np.linalg.norm(burns(np.array([t]), boundary(cov, enc.hbr_m, pc_max, np.array([x[1]])))))

    simplex = np.array([[grid[i], theta[k]], [grid[i] + 0.5 * step_s, theta[k]], [grid[i], theta[k] + np.pi / n_rays]])
    best = minimize(cost, simplex[0], method="Nelder-Mead",
                    options={"xatol": 1e-6, "fatol": 1e-12, "initial_simplex": simplex})
    t, th = (float(np.clip(best.x[0], earliest_s, latest_s)), float(best.x[1])) if best.fun < norms[i, k] \
        else (float(grid[i]), float(theta[k]))
    target = boundary(cov, enc.hbr_m, pc_max, np.array([th]))
    dv = burns(np.array([t]), target)[0, 0]
    return MinimumBurn(t, dv, float(np.linalg.norm(dv)), target[0], grid, norms.min(axis=1), path)


def linear_pc(enc: Encounter, path: Trajectory, t_s: float, dv_eci: np.ndarray) -> np.ndarray:
    """Linearized Pc (N,) of burns dv_eci (N, 3) at t_s s from TCA."""
    miss0, cov = enc.miss_and_cov()
    gain = enc.plane() @ path.transitions(np.array([t_s]))[0, :3, 3:]
    return disc_pc(miss0[None] - np.atleast_2d(dv_eci) @ gain.T, cov, enc.hbr_m)


def brute_force_check(enc: Encounter, burn: MinimumBurn, pc_max: float, rng: np.random.Generator,
                      samples: int = 20000, epochs: int = 8) -> float:
    """The smallest |dv| / burn.dv_mps among random burns that reach Pc <= pc_max (linearized),
    sampled uniformly in the ball of radius 1.2 |dv| at the optimal epoch and at random epochs of
    the grid (inf when none does): a value below 1 would disprove the minimum."""
    times = np.concatenate([[burn.t_s], rng.choice(burn.grid_t_s, size=epochs - 1, replace=False)])
    best = np.inf
    for t in times:
        d = rng.standard_normal((samples, 3))
        d *= (1.2 * burn.dv_mps * rng.uniform(0, 1, samples) ** (1 / 3) / np.linalg.norm(d, axis=1))[:, None]
        ok = linear_pc(enc, burn.trajectory, float(t), d) <= pc_max
        if np.any(ok):
            best = min(best, float(np.linalg.norm(d[ok], axis=1).min() / burn.dv_mps))
    return best


def _two_body(state: np.ndarray, dt_s: float) -> np.ndarray:
    sol = solve_ivp(lambda t, y: np.concatenate([y[3:], -MU * y[:3] / np.linalg.norm(y[:3]) ** 3]), (0.0, dt_s),
                    state, method="DOP853", rtol=1e-13, atol=1e-9)
    return sol.y[:, -1]


def nonlinear_pc(enc: Encounter, t_s: float, dv_eci: np.ndarray) -> float:
    """Pc of a burn dv_eci at t_s s from TCA without linearization: the primary propagated back to
    the burn, kicked, propagated to the new TCA with the secondary (both two-body, DOP853), the
    miss projected on that TCA's encounter plane, the Pc by ``pc_reference.reference_pc``."""
    burn_state = _two_body(enc.primary, t_s)
    burn_state[3:] += dv_eci
    primary_tca = _two_body(burn_state, -t_s)

    def distance(tau: float) -> float:
        p = _two_body(primary_tca, tau)
        s = _two_body(enc.secondary, tau)
        return float(np.linalg.norm(s[:3] - p[:3]))

    tau = minimize_scalar(distance, bounds=(-5.0, 5.0), method="bounded", options={"xatol": 1e-7}).x
    moved = Encounter(_two_body(primary_tca, tau), _two_body(enc.secondary, tau), enc.covariance, enc.hbr_m)
    return moved.pc()
