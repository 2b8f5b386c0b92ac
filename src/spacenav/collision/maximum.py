"""Maximum collision probability when covariances are unknown or suspect.

- :func:`pc_max` (registry ``"max"``): the largest Pc over a scale factor applied
  to the combined covariance (Alfano 2005, "Relating position uncertainty to
  maximum conjunction probability", J. Astronaut. Sci. 53(2)), found numerically
  with the exact ``foster`` Pc: an upper bound whatever the covariance's size.
- :func:`pc_max_alfriend`: the closed form of that maximum for a small hard-body
  radius (Alfriend, Akella et al. 1999, "Probability of collision error analysis",
  Space Debris 1(1), eq. 21): Pc_max = R^2 / (e s1 s2 d^2), d the Mahalanobis
  distance of the miss.
- :func:`dilution_max_pc`: CARA's dilution-region analysis (Hejduk 2019; CARA
  DilutionMaxPc / PcDilution): scale the primary, the secondary or both
  covariances; an event is *diluted* when shrinking the covariance would raise Pc.
- :func:`frisbee_max_pc`: only one covariance known (Frisbee 2015, "Maximum
  probability of collision when only one covariance is available", as CARA's
  FrisbeeMaxPc): the unknown one is the worst-case rank-one covariance along the
  miss vector.

Scale factors follow CARA: ``Sf`` multiplies the sigmas, the covariance by Sf^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .encounter import project_to_encounter_plane
from .inputs import scalar_or_array
from .methods import pc_foster
from .registry import register_pc_method

_GOLDEN = 0.5 * (np.sqrt(5.0) - 1.0)


def _mahalanobis2(miss: np.ndarray, cov: np.ndarray) -> np.ndarray:
    a, b, c = cov[..., 0, 0], 0.5 * (cov[..., 0, 1] + cov[..., 1, 0]), cov[..., 1, 1]
    det = a * c - b * b
    x, y = miss[..., 0], miss[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        return (c * x * x - 2 * b * x * y + a * y * y) / det


def pc_max_alfriend(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray) -> np.ndarray:
    """Alfriend et al. 1999 eq. 21: max over covariance scaling of the small-disc Pc, capped at 1.

    miss (..., 2) m, cov (..., 2, 2) m^2, hbr (...) m. Valid for HBR small against
    the miss distance and the scaled sigmas.
    """
    miss, cov, hbr = (np.asarray(a, dtype=float) for a in (miss, cov, hbr))
    d2 = _mahalanobis2(miss, cov)
    det = cov[..., 0, 0] * cov[..., 1, 1] - cov[..., 0, 1] * cov[..., 1, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        pc = hbr**2 / (np.e * np.sqrt(det) * d2)
    return np.minimum(np.where(d2 > 0, pc, 1.0), 1.0)


def _maximize_over_scale(pc_of_k, k_guess: np.ndarray, decades: float = 8.0, iterations: int = 60):
    """Maximize pc_of_k(k) (k = Sf^2, vectorized over a batch) by a log grid then golden sections.

    Returns (Pc max, k at max). The grid spans k_guess * 10^(+-decades), 8 points per decade.
    """
    log_k0 = np.log10(k_guess)
    grid = np.linspace(-decades, decades, int(16 * decades) + 1)
    values = np.stack([pc_of_k(10.0 ** (log_k0 + g)) for g in grid], axis=-1)
    best = np.argmax(values, axis=-1)
    lo = log_k0 + grid[np.maximum(best - 1, 0)]
    hi = log_k0 + grid[np.minimum(best + 1, grid.size - 1)]
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1, f2 = pc_of_k(10.0**x1), pc_of_k(10.0**x2)
    for _ in range(iterations):
        left = f1 >= f2  # maximum in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        x1_new = hi - _GOLDEN * (hi - lo)
        x2_new = lo + _GOLDEN * (hi - lo)
        x1, x2 = np.where(left, x1_new, x2), np.where(left, x1, x2_new)
        f_new = pc_of_k(10.0 ** np.where(left, x1, x2))
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
    grid_best = np.take_along_axis(values, best[..., None], axis=-1)[..., 0]
    refined = np.maximum(f1, f2)
    use_refined = refined >= grid_best
    k_refined = 10.0 ** np.where(f1 >= f2, x1, x2)
    k_grid = 10.0 ** (log_k0 + grid[best])
    return np.where(use_refined, refined, grid_best), np.where(use_refined, k_refined, k_grid)


def _scale_guess(miss, cov, hbr):
    """Alfriend's maximizing covariance scale k = d^2 / 2, kept away from 0 and inf."""
    d2 = _mahalanobis2(miss, cov)
    guess = np.where(np.isfinite(d2) & (d2 > 0), 0.5 * d2, 1.0)
    return np.clip(guess, 1e-12, 1e12)


def pc_max(miss: np.ndarray, cov: np.ndarray, hbr: np.ndarray) -> np.ndarray:
    """Maximum of the Foster Pc over a scale factor on the combined covariance (Alfano 2005).

    miss (..., 2) m, cov (..., 2, 2) m^2, hbr (...) m. When the miss is inside the
    disc the supremum is 1 (the covariance shrunk to nothing; 0.5 on its edge).
    """
    miss, cov, hbr = (np.asarray(a, dtype=float) for a in (miss, cov, hbr))
    miss, hbr = np.broadcast_arrays(miss, hbr[..., None])
    hbr = hbr[..., 0]
    cov = np.broadcast_to(cov, (*miss.shape[:-1], 2, 2))
    best, _ = _maximize_over_scale(lambda k: pc_foster(miss, cov * k[..., None, None], hbr),
                                   _scale_guess(miss, cov, hbr))
    dist = np.linalg.norm(miss, axis=-1)
    inside = np.where(hbr > 0, np.where(dist < hbr, 1.0, np.where(dist == hbr, 0.5, 0.0)), 0.0)
    return np.maximum(best, inside)


@dataclass(frozen=True)
class DilutionPc:
    """Result of :func:`dilution_max_pc` (arrays of the batch shape, or scalars).

    pc_unscaled: the nominal Pc (scale factor 1). pc_max: the maximum over the
    scale factor (equal to pc_unscaled when not diluted). scale_factor: the sigma
    scale factor Sf of the maximum. diluted: CARA's flag, 0 none, 1 secondary,
    10 primary, 11 both (or combined).
    """

    pc_unscaled: np.ndarray | float
    pc_max: np.ndarray | float
    scale_factor: np.ndarray | float
    diluted: np.ndarray | int


def _dilution_one(miss, c1p, c2p, hbr, scale_primary: bool, scale_secondary: bool, tol: float):
    def combined(k):
        a = k if scale_primary else 1.0
        b = k if scale_secondary else 1.0
        return np.asarray(a)[..., None, None] * c1p + np.asarray(b)[..., None, None] * c2p

    one = np.ones(miss.shape[:-1])
    pc_one = pc_foster(miss, combined(one), hbr)
    best, k_best = _maximize_over_scale(lambda k: pc_foster(miss, combined(k), hbr),
                                        _scale_guess(miss, combined(one), hbr))
    # the limit of the scaled covariance going to zero
    k_zero = np.full(miss.shape[:-1], 1e-30)
    pc_zero = pc_foster(miss, combined(k_zero), hbr)
    use_zero = pc_zero > best
    best = np.where(use_zero, pc_zero, best)
    k_best = np.where(use_zero, 0.0, k_best)
    diluted = (k_best < 1.0) & (best > pc_one * (1.0 + tol))
    return pc_one, np.where(diluted, best, pc_one), np.where(diluted, np.sqrt(k_best), 1.0), diluted


def dilution_max_pc(r1, v1, cov1, r2, v2, cov2, hbr, *, scaling: str = "both", tol: float = 1e-3) -> DilutionPc:
    """CARA's dilution-region maximum Pc (Hejduk 2019; Alfano 2005).

    r, v: (..., 3) m, m/s at TCA; cov: (..., 3, 3) or (..., 6, 6) inertial, m^2;
    hbr (...) m. ``scaling``: ``"both"`` (one factor on both covariances, CARA's
    current default), ``"primary"``, ``"secondary"``, or ``"separate"`` (each on
    its own, the larger diluted maximum reported: CARA's earlier default). A Pc
    is diluted when the maximum lies at a smaller covariance (Sf < 1) and exceeds
    the nominal Pc by more than ``tol`` relative.
    """
    dr = np.asarray(r2, dtype=float) - np.asarray(r1, dtype=float)
    dv = np.asarray(v2, dtype=float) - np.asarray(v1, dtype=float)
    miss, c1p = project_to_encounter_plane(dr, dv, np.asarray(cov1, dtype=float)[..., :3, :3])
    _, c2p = project_to_encounter_plane(dr, dv, np.asarray(cov2, dtype=float)[..., :3, :3])
    hbr = np.broadcast_to(np.asarray(hbr, dtype=float), miss.shape[:-1])
    modes = {"both": [(True, True, 11)], "primary": [(True, False, 10)], "secondary": [(False, True, 1)],
             "separate": [(True, False, 10), (False, True, 1)]}
    if scaling not in modes:
        raise ValueError(f"scaling must be one of {', '.join(modes)}, got {scaling!r}")
    pc_one = pc_max_all = sf = None
    flag = np.zeros(miss.shape[:-1], dtype=int)
    for scale_p, scale_s, code in modes[scaling]:
        one, best, factor, diluted = _dilution_one(miss, c1p, c2p, hbr, scale_p, scale_s, tol)
        flag = flag + np.where(diluted, code, 0)
        if pc_max_all is None:
            pc_one, pc_max_all, sf = one, best, factor
        else:
            higher = best > pc_max_all
            pc_max_all, sf = np.where(higher, best, pc_max_all), np.where(higher, factor, sf)
    if np.ndim(pc_one) == 0:
        return DilutionPc(float(pc_one), float(pc_max_all), float(sf), int(flag))
    return DilutionPc(pc_one, pc_max_all, sf, flag)


def frisbee_max_pc(r1, v1, cov1, r2, v2, cov2, hbr):
    """Maximum Pc when only one object's covariance is known (Frisbee 2015; CARA FrisbeeMaxPc).

    r, v: (..., 3) m, m/s at TCA; cov1, cov2: (..., 3, 3) or (..., 6, 6) inertial
    in m^2, the unknown one given as zeros; hbr (...) m. The unknown covariance is
    taken as V u u^T along the unit miss vector u in the encounter plane with
    V = |m|^2 (K^2 - 1) / K^2, K the Mahalanobis distance of the miss under the
    known covariance (the V that maximizes the Pc of a small disc); when K <= 1
    no addition raises the Pc and the known covariance alone is used. With both
    covariances known the one giving the larger K is kept, as CARA does.
    """
    dr = np.asarray(r2, dtype=float) - np.asarray(r1, dtype=float)
    dv = np.asarray(v2, dtype=float) - np.asarray(v1, dtype=float)
    c1 = np.asarray(cov1, dtype=float)[..., :3, :3]
    c2 = np.asarray(cov2, dtype=float)[..., :3, :3]
    miss, c1p = project_to_encounter_plane(dr, dv, c1)
    _, c2p = project_to_encounter_plane(dr, dv, c2)
    k1, k2 = np.sqrt(_mahalanobis2(miss, c1p)), np.sqrt(_mahalanobis2(miss, c2p))
    zero1 = np.all(c1 == 0, axis=(-2, -1))
    zero2 = np.all(c2 == 0, axis=(-2, -1))
    use_first = (np.nan_to_num(k1, nan=-1) >= np.nan_to_num(k2, nan=-1)) & ~zero1 | zero2
    known = np.where(use_first[..., None, None], c1p, c2p)
    ka = np.where(use_first, k1, k2)
    dist2 = np.sum(miss * miss, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = miss / np.sqrt(dist2)[..., None]
        v_c = np.where(ka > 1, dist2 * (ka**2 - 1) / ka**2, 0.0)
    added = np.nan_to_num(v_c)[..., None, None] * unit[..., :, None] * unit[..., None, :]
    out = pc_foster(miss, known + np.nan_to_num(added), hbr)
    return scalar_or_array(out)


register_pc_method(
    "max", pc_max,
    "maximum Pc over a scale factor on the combined covariance (an upper bound)",
    "Alfano 2005, J. Astronaut. Sci. 53(2); Alfriend et al. 1999",
    validity="any 2D geometry; use when the covariances are unknown or suspect (not a probability estimate)",
)
