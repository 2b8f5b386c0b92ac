"""Reference trajectories for the numerical propagator (``spacenav.propagation.numerical``), made
with an independent integrator: scipy's DOP853 on a force model written here in plain numpy.

    .venv/bin/python tools/make_propagation_reference.py            # writes tests/data/propagation/*.npz
    .venv/bin/python tools/make_propagation_reference.py --check    # also the convergence runs (slower)

The force model is the one ``spacenav.propagation.numerical`` documents, re-implemented from its
definition (nothing of heyoka's or spacenav's integrator is called):

- zonal gravity to degree N: the gradient of ``U = mu/r (1 - sum_n J_n (a/r)^n P_n(z/r))`` in the
  true-of-date (TOD) frame of the situation start, ``J_n = -sqrt(2n+1) Cbar_n0`` (EGM2008
  tide-free normalized zonal coefficients), Legendre polynomials and their derivatives by
  recurrence; ``mu`` = ``spacenav.constants.MU_EARTH`` (the situation's default), ``a`` = EGM2008's
  reference radius 6378136.3 m;
- drag ``a = -1/2 B rho |v_r| v_r`` with ``v_r = v - omega z x r`` (TOD, omega = 7.292115e-5 rad/s)
  and ``rho`` the piecewise-exponential atmosphere (Vallado 2013 Table 8-4, the bands from 100 km
  up; below 100 km the 100 km band goes on) at the altitude ``h = |r| - R_e (1 - f (z/r)^2)``
  (WGS-84 R_e, f);
- the TOD frame: ``M = tod_to_eme2000_matrix(jd_tt)`` at the start's TT Julian date, frozen;
  the acceleration computed in TOD from ``M^T r``, ``M^T v`` and rotated back with ``M``.

The density's scale height changes from band to band (its derivative jumps, and the 4-digit table
leaves jumps of <1e-4 in the density itself), so the integration stops at every band crossing
(terminal scipy events on the altitude) and restarts in the new band; it also restarts at every
output time (every 10 minutes and the end), so every stored state is an integrator step's end,
not an interpolation.

Data taken from elsewhere (data only): ``heyoka.model.get_egm2008_CS()`` (rows ``[C, S]`` from
degree 2, by degree then order: ``Cbar_n0`` is row ``n(n+1)/2 - 3``) and
``heyoka.model.get_egm2008_a()``; ``spacenav.propagation.atmosphere.EXPONENTIAL_TABLE``;
``spacenav.core.frames.tod_to_eme2000_matrix``; ``spacenav.constants`` (MU_EARTH,
EARTH_EQUATORIAL_RADIUS_M, EARTH_FLATTENING, EARTH_ROTATION_RATE_RAD_S). Defined here: the JD of
MJD2000 0 (2451544.5) and TT - UTC = 69.184 s (37 leap seconds + 32.184 s, since 2017).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import heyoka
import numpy as np
import scipy
from scipy.integrate import solve_ivp

from spacenav.constants import (
    EARTH_EQUATORIAL_RADIUS_M,
    EARTH_FLATTENING,
    EARTH_ROTATION_RATE_RAD_S,
    MU_EARTH,
)
from spacenav.core.frames import tod_to_eme2000_matrix
from spacenav.propagation.atmosphere import EXPONENTIAL_TABLE

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "propagation"

DAY = 86400.0
JD_OF_MJD2000_0 = 2451544.5  #: Julian date of 2000-01-01 00:00 (MJD2000 = 0)
TT_MINUS_UTC = 69.184  #: s, 37 leap seconds + 32.184 s (valid since 2017-01-01)
STEP_OUT = 600.0  #: output spacing (s)

#: the reference's tolerances: rtol on every component, atol in m and m/s
RTOL = 1e-13
ATOL = np.array([1e-8] * 3 + [1e-11] * 3)

EGM_A = float(heyoka.model.get_egm2008_a())
_CS = np.asarray(heyoka.model.get_egm2008_CS())
#: unnormalized zonal harmonics J_n (index n; J_0 = J_1 = 0)
J = np.zeros(21)
for _n in range(2, 21):
    J[_n] = -np.sqrt(2 * _n + 1) * _CS[_n * (_n + 1) // 2 - 3, 0]
#: the bands the integrator holds (base km, rho0 kg/m^3, scale height km), from 100 km up
BANDS = np.array([row for row in EXPONENTIAL_TABLE if row[0] >= 100.0])
BASE_M = BANDS[:, 0] * 1e3

R_E = EARTH_EQUATORIAL_RADIUS_M


def _sun_synchronous_inclination(a: float, e: float) -> float:
    """Inclination (deg) whose J2 node rate is the Sun's mean motion (360 deg per 365.2422 days)."""
    rate = 2 * np.pi / (365.2422 * DAY)
    n = np.sqrt(MU_EARTH / a**3)
    cos_i = -rate * 2 * (a * (1 - e**2)) ** 2 / (3 * n * J[2] * EGM_A**2)
    return float(np.degrees(np.arccos(cos_i)))


_A_ECC = R_E + (400e3 + 2000e3) / 2
_E_ECC = (2000e3 - 400e3) / (2 * _A_ECC)
#: name -> the case: epoch (MJD2000 UTC) and its date, TOD elements (a m, e, i, raan, argp,
#: true anomaly; angles deg), gravity degree, B (m^2/kg; None: no drag), duration (days)
CASES = {
    "a_leo500_j2": dict(epoch=8187.0, date="2022-06-01T00:00Z", elements=(R_E + 500e3, 0.0, 53.0, 30.0, 0.0, 10.0),
                        degree=2, B=None, days=1.0),
    "b_leo500_j6": dict(epoch=8187.0, date="2022-06-01T00:00Z", elements=(R_E + 500e3, 0.0, 53.0, 30.0, 0.0, 10.0),
                        degree=6, B=None, days=1.0),
    "c_iss450_j6_drag": dict(epoch=8780.5, date="2024-01-15T12:00Z",
                             elements=(R_E + 450e3, 0.0005, 51.6, 120.0, 0.0, 200.0), degree=6, B=0.022, days=1.0),
    "d_sso700_j6_drag": dict(epoch=9375.25, date="2025-09-01T06:00Z",
                             elements=(R_E + 700e3, 0.001, _sun_synchronous_inclination(R_E + 700e3, 0.001),
                                       250.0, 0.0, 0.0), degree=6, B=0.01, days=3.0),
    "e_ecc400x2000_j6_drag": dict(epoch=9537.75, date="2026-02-10T18:00Z",
                                  elements=(_A_ECC, _E_ECC, 63.0, 300.0, 270.0, 0.0), degree=6, B=0.02, days=1.0),
}


def elements_to_state(a, e, i, raan, argp, nu):
    """Cartesian state (6,) from elements (angles in deg), in the frame the elements refer to."""
    i, raan, argp, nu = np.radians([i, raan, argp, nu])
    p = a * (1 - e**2)
    r_pf = p / (1 + e * np.cos(nu)) * np.array([np.cos(nu), np.sin(nu), 0.0])
    v_pf = np.sqrt(MU_EARTH / p) * np.array([-np.sin(nu), e + np.cos(nu), 0.0])

    def rot3(x):
        c, s = np.cos(x), np.sin(x)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    c, s = np.cos(i), np.sin(i)
    q = rot3(raan) @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]) @ rot3(argp)
    return np.concatenate([q @ r_pf, q @ v_pf])


def tod_matrix(epoch_mjd2000: float) -> np.ndarray:
    """TOD -> EME2000 rotation at the epoch (UTC MJD2000), TT = UTC + 69.184 s."""
    return np.asarray(tod_to_eme2000_matrix(JD_OF_MJD2000_0 + epoch_mjd2000 + TT_MINUS_UTC / DAY))


def zonal_acceleration(r: np.ndarray, degree: int) -> np.ndarray:
    """Acceleration (3,) of the point mass and J2..J_degree at the TOD position r (3,)."""
    rn = np.sqrt(r @ r)
    rhat = r / rn
    s = rhat[2]
    acc = -MU_EARTH / rn**2 * rhat
    p_prev, p = 1.0, s  # P_0, P_1
    dp_prev, dp = 0.0, 1.0  # P_0', P_1'
    for n in range(1, degree):  # make P_{n+1}, P'_{n+1}
        p_next = ((2 * n + 1) * s * p - n * p_prev) / (n + 1)
        dp_next = dp_prev + (2 * n + 1) * p
        p_prev, p, dp_prev, dp = p, p_next, dp, dp_next
        m = n + 1
        k = MU_EARTH * J[m] * (EGM_A / rn) ** m / rn**2
        acc = acc + k * (((m + 1) * p + s * dp) * rhat - dp * np.array([0.0, 0.0, 1.0]))
    return acc


def altitude(r_tod: np.ndarray) -> float:
    rn = np.sqrt(r_tod @ r_tod)
    return rn - R_E * (1.0 - EARTH_FLATTENING * (r_tod[2] / rn) ** 2)


def band_of(h: float) -> int:
    return int(np.clip(np.searchsorted(BASE_M, h, side="right") - 1, 0, len(BASE_M) - 1))


def density(h: float, band: int) -> float:
    h0, rho0, scale = BANDS[band]
    return rho0 * np.exp(-(h - h0 * 1e3) / (scale * 1e3))


def make_rhs(m_t2e: np.ndarray, degree: int, B: float | None, band_box: list[int]):
    """The ODE right-hand side in EME2000; ``band_box[0]``: the density band of the segment."""
    m_e2t = m_t2e.T
    w = EARTH_ROTATION_RATE_RAD_S

    def rhs(_t, y):
        r = m_e2t @ y[:3]
        acc = zonal_acceleration(r, degree)
        if B is not None:
            v = m_e2t @ y[3:]
            v_rel = np.array([v[0] + w * r[1], v[1] - w * r[0], v[2]])
            acc = acc - 0.5 * B * density(altitude(r), band_box[0]) * np.sqrt(v_rel @ v_rel) * v_rel
        return np.concatenate([y[3:], m_t2e @ acc])

    return rhs


def integrate(state0, epoch, degree, B, t_out, rtol=RTOL, atol=ATOL):
    """States (T, 6) EME2000 at the times t_out (T,) s (increasing, t_out[0] = 0) from state0 at 0."""
    m_t2e = tod_matrix(epoch)
    m_e2t = m_t2e.T
    band_box = [band_of(altitude(m_e2t @ state0[:3]))]
    rhs = make_rhs(m_t2e, degree, B, band_box)

    def crossing(level: float, direction: float):
        def event(_t, y):
            return altitude(m_e2t @ y[:3]) - level

        event.terminal, event.direction = True, direction
        return event

    out = [np.array(state0, float)]
    y, t, n_events, n_fev = np.array(state0, float), 0.0, 0, 0
    for t_next in t_out[1:]:
        while t < t_next:
            band = band_box[0]
            events = []
            if B is not None:
                if band > 0:
                    events.append(crossing(BASE_M[band], -1.0))
                if band < len(BASE_M) - 1:
                    events.append(crossing(BASE_M[band + 1], 1.0))
            sol = solve_ivp(rhs, (t, t_next), y, method="DOP853", rtol=rtol, atol=atol, events=events or None)
            if not sol.success:
                raise RuntimeError(sol.message)
            n_fev += sol.nfev
            t, y = float(sol.t[-1]), sol.y[:, -1].copy()
            if sol.status == 1:  # a band crossing: continue in the next band
                hit = next(k for k, te in enumerate(sol.t_events) if te.size)
                up = events[hit].direction > 0
                band_box[0] = band + (1 if up else -1)
                n_events += 1
                t, y = float(sol.t_events[hit][0]), sol.y_events[hit][0].copy()
        out.append(y)
    return np.array(out), n_events, n_fev


def output_times(days: float) -> np.ndarray:
    end = days * DAY
    return np.append(np.arange(0.0, end, STEP_OUT), end)


def make_case(name: str, case: dict, check: bool) -> dict:
    m_t2e = tod_matrix(case["epoch"])
    s_tod = elements_to_state(*case["elements"])
    state0 = np.concatenate([m_t2e @ s_tod[:3], m_t2e @ s_tod[3:]])
    t_out = output_times(case["days"])
    tic = time.perf_counter()
    states, n_events, n_fev = integrate(state0, case["epoch"], case["degree"], case["B"], t_out)
    elapsed = time.perf_counter() - tic
    result = dict(
        t_s=t_out, states=states, state0=state0, epoch_mjd2000=np.float64(case["epoch"]),
        epoch_utc=np.array(case["date"]), elements_tod=np.array(case["elements"], float),
        gravity_degree=np.int64(case["degree"]),
        ballistic_coefficient_m2_kg=np.float64(np.nan if case["B"] is None else case["B"]),
        density_model=np.array("none" if case["B"] is None else "exponential"),
        mu=np.float64(MU_EARTH), egm2008_a=np.float64(EGM_A), rtol=np.float64(RTOL), atol=ATOL,
        scipy_version=np.array(scipy.__version__), band_crossings=np.int64(n_events),
    )
    info = f"{name}: {t_out.size} states, {n_fev} evaluations, {n_events} band crossings, {elapsed:.1f} s"
    if case["B"] is not None:
        free, _, _ = integrate(state0, case["epoch"], case["degree"], None, t_out[[0, -1]])
        result["nodrag_final_state"] = free[-1]
        info += f"; drag displacement {np.linalg.norm(free[-1, :3] - states[-1, :3]):.1f} m"
    if check:  # the reference's own convergence: a looser and a tighter run
        for label, rtol, atol in (("loose", 1e-12, ATOL * 10), ("tight", 3e-14, ATOL / 10)):
            other, _, _ = integrate(state0, case["epoch"], case["degree"], case["B"], t_out, rtol, atol)
            diff = float(np.max(np.linalg.norm(other[:, :3] - states[:, :3], axis=1)))
            result[f"convergence_{label}_m"] = np.float64(diff)
            info += f"; {label} (rtol {rtol:g}) max |dr| {diff * 1e3:.3f} mm"
    print(info, flush=True)
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="also run rtol 1e-12 and 3e-14 and store the spread")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, heyoka {heyoka.__version__} (data only); "
          f"rtol {RTOL:g}, atol {ATOL[0]:g} m / {ATOL[3]:g} m/s", flush=True)
    for name, case in CASES.items():
        np.savez_compressed(args.out / f"{name}.npz", **make_case(name, case, args.check))
    return 0


if __name__ == "__main__":
    sys.exit(main())
