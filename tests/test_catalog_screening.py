"""Catalog screening with SGP4 (spacenav.catalog_screening) and the inertial frames it reports in.

What must hold (and how it is checked):

- No approach under the threshold is missed and none is invented: against a brute
  force that knows nothing of the screening's filters, grids or bounds. It samples
  the distance to *every* object of a subset every second (SGP4 positions), takes
  every sampled local minimum that could lie under the threshold and refines it with
  scipy's brentq on the range-rate of SGP4 positions (central difference, 0.01 s);
  subsets of ~300 real objects around the ISS and a Starlink (including objects the
  radial filter rejects) plus planted conjunctions, over four hours.
- TCA to < 1 ms, miss to < 1 m: planted synthetic conjunctions whose TCA and miss
  distance are known by construction (``tests/sgp4_synth.py``), from head-on to
  0.5 deg crossings, in the whole real catalog.
- The radial filter rejects only objects that never come radially within the
  threshold (true SGP4 radii every 30 s).
- Frames: Vallado's published TEME/ITRF -> J2000 example and skyfield.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import erfa
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar
from sgp4.api import SatrecArray

from spacenav.catalog import JD_MJD2000, Catalog, load_catalog
from spacenav.catalog_screening import screen, secular_radius_bounds
from spacenav.core.frames import TT_MINUS_UTC_S, itrf_to_eme2000, teme_to_eme2000, teme_to_eme2000_matrix
from spacenav.epochs import mjd2000_to_iso
from spacenav.errors import ScenarioError

from .sgp4_synth import plant, random_debris

DATA = Path(__file__).parent / "data" / "catalog"
DAY = 86400.0
START = 9687.0  # 2026-07-10 00:00 UTC, the catalog's median epoch
ISS, STARLINK, SSO = 25544, 49730, 39084  # 39084: LANDSAT 8, sun-synchronous


@pytest.fixture(scope="module")
def real() -> Catalog:
    return load_catalog(DATA / "celestrak_active_omm_2026-07-10.csv")


def _jd(start: float, t_s: float = 0.0) -> tuple[float, float]:
    day0 = math.floor(start)
    return JD_MJD2000 + day0, start - day0 + t_s / DAY


# ----------------------------------------------------------------------------- brute force

FD_TAU_REF = 0.01  # s, different from the screening's 0.1 s


def brute_force(cat: Catalog, pi: int, start: float, span: float, threshold: float, indices: np.ndarray):
    """(approaches [(index, t_s, miss_m)], co-located indices) by 1 s sampling of every object."""
    jd0, fr0 = _jd(start)
    p = cat.satrecs[pi]
    t = np.arange(-2.0, span + 3.0, 1.0)
    _, rp, _ = p.sgp4_array(np.full(t.shape, jd0), fr0 + t / DAY)
    inside = (t >= 0) & (t <= span)
    out, coloc = [], []

    def pos(sat, tt: float) -> np.ndarray:
        return np.array(sat.sgp4(jd0, fr0 + tt / DAY)[1]) * 1000.0

    for c in range(0, len(indices), 60):
        sub = indices[c:c + 60]
        err, r, _ = SatrecArray([cat.satrecs[i] for i in sub]).sgp4(np.full(t.shape, jd0), fr0 + t / DAY)
        d = np.linalg.norm(r - rp, axis=2) * 1000.0
        d[err != 0] = np.inf
        for j in np.nonzero((d[:, inside] < threshold).all(axis=1))[0]:
            coloc.append(int(sub[j]))
        # a sampled minimum can be up to v * 0.5 s (< 8 km) above the true one
        m = (d[:, 1:-1] <= d[:, :-2]) & (d[:, 1:-1] < d[:, 2:]) & (d[:, 1:-1] < threshold + 10e3)
        for a, b in zip(*np.nonzero(m), strict=True):
            i = int(sub[a])
            if i in coloc:
                continue
            s = cat.satrecs[i]

            def dist(tt: float, s=s) -> float:
                return float(np.linalg.norm(pos(s, tt) - pos(p, tt)))

            def g(tt: float, s=s) -> float:
                dr = pos(s, tt) - pos(p, tt)
                drdt = ((pos(s, tt + FD_TAU_REF) - pos(p, tt + FD_TAU_REF))
                        - (pos(s, tt - FD_TAU_REF) - pos(p, tt - FD_TAU_REF))) / (2 * FD_TAU_REF)
                return float(dr @ drdt)

            lo, hi = t[b + 1] - 1.0, t[b + 1] + 1.0
            if g(lo) < 0.0 < g(hi):
                tca = brentq(g, lo, hi, xtol=1e-9, rtol=1e-15)
            else:
                tca = minimize_scalar(dist, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7}).x
            miss = dist(tca)
            if 0.0 < tca < span and miss < threshold:
                out.append((i, float(tca), miss))
    return sorted(set(out), key=lambda x: (x[0], x[1])), sorted(coloc)


def neighbours(cat: Catalog, pi: int, n_overlap: int, n_near: int) -> np.ndarray:
    """Objects whose mean radial range overlaps the protected one's (closest in a first),
    plus objects just outside it (60-400 km gap: around the radial filter's boundary)."""
    q, big_q = cat.perigee_radius_m, cat.apogee_radius_m
    gap = np.maximum(np.maximum(q - big_q[pi], q[pi] - big_q), 0.0)
    da = np.abs(0.5 * (q + big_q) - 0.5 * (q[pi] + big_q[pi]))
    idx = np.arange(len(cat))
    over = idx[(gap == 0) & (idx != pi)]
    over = over[np.argsort(da[over])][:n_overlap]
    near = idx[(gap > 60e3) & (gap < 400e3)]
    near = near[np.argsort(gap[near])]
    near = near[np.unique(np.linspace(0, len(near) - 1, n_near).astype(int))]  # spread over the gaps
    return np.concatenate([over, near])


def with_planted(base: Catalog, protected: list[int], start: float, span: float, n_each: int, seed: int,
                 t_margin: float = 600.0):
    """Base catalog plus planted conjunctions (ids from 400,000,000: beyond Alpha-5)."""
    rng = np.random.default_rng(seed)
    sats, ids, names, truth = [], [], [], []
    crossings = [0.5, 178.0, 2.0, 10.0, 30.0, 60.0, 90.0, 120.0, 150.0, 5.0]
    for norad in protected:
        p = base.satrecs[base.index_of(norad)]
        for k in range(n_each):
            t_c = float(rng.uniform(t_margin, span - t_margin))
            miss = float(10 ** rng.uniform(np.log10(5.0), np.log10(9900.0)))
            s, resid = plant(p, *_jd(start, t_c), miss, crossings[k % len(crossings)], rng)
            assert resid < 1e-4  # m: TCA known to resid / v_rel < 2e-6 s
            nid = 400_000_000 + len(ids)
            sats.append(s)
            ids.append(nid)
            names.append(f"PLANT-{norad}-{k}")
            truth.append(dict(protected=norad, norad=nid, t=t_c, miss=miss, cross=crossings[k % len(crossings)]))
    return base.concatenate(Catalog.from_satrecs(sats, ids, names)), truth


# ----------------------------------------------------------------------------- completeness


@pytest.mark.parametrize("norad", [ISS, STARLINK])
def test_agrees_with_brute_force(real, norad):
    span, threshold = 4 * 3600.0, 50e3
    pi0 = real.index_of(norad)
    chosen = neighbours(real, pi0, 250, 50)
    base = real.subset([pi0, *chosen])
    cat, _ = with_planted(base, [norad], START, span, 8, seed=norad)
    pi = 0
    res = screen(cat, pi, START, span / DAY, threshold_m=threshold)
    ref, ref_coloc = brute_force(cat, pi, START, span, threshold, np.arange(1, len(cat)))
    got = [(a.index, (a.tca_mjd2000 - START) * DAY, a.miss_m) for a in res.approaches]
    unmatched = list(got)
    dt, dmiss = [], []
    for i, t, miss in ref:
        m = [x for x in unmatched if x[0] == i and abs(x[1] - t) < 0.5]
        assert m, f"missed: object {cat.norad[i]} {cat.names[i]} t={t:.3f} s miss={miss:.1f} m"
        unmatched.remove(m[0])
        dt.append(abs(m[0][1] - t))
        dmiss.append(abs(m[0][2] - miss))
    assert not unmatched, f"not in the brute force: {unmatched}"
    assert sorted(c.index for c in res.colocated) == ref_coloc
    assert max(dt) < 1e-3 and max(dmiss) < 1e-3
    # the subset exercises the filters: some objects are rejected radially, some approaches are real
    assert res.n_after_radial < len(cat) - 1
    assert sum(1 for a in res.approaches if a.norad < 400_000_000) >= 1
    # shown with pytest -s
    print(f"\n  brute force {norad}: {len(ref)} approaches < {threshold / 1e3:.0f} km in {span / 3600:.0f} h "
          f"among {len(cat) - 1} objects ({res.n_after_radial} after the radial filter, "
          f"{len(ref_coloc)} co-located): all found, none extra; max |dTCA| {max(dt) * 1e3:.2e} ms, "
          f"max |dmiss| {max(dmiss) * 1e3:.2e} mm")


def test_planted_conjunctions_in_the_real_catalog(real):
    span = DAY
    cat, truth = with_planted(real, [ISS, STARLINK, SSO], START, span, 10, seed=7)
    worst_t = worst_m = 0.0
    for norad in (ISS, STARLINK, SSO):
        res = screen(cat, cat.index_of(norad), START, 1.0)
        for p in (x for x in truth if x["protected"] == norad):
            m = [a for a in res.approaches if a.norad == p["norad"] and abs((a.tca_mjd2000 - START) * DAY - p["t"]) < 1]
            assert len(m) == 1, f"planted conjunction not found: {p}"
            a = m[0]
            dt = abs((a.tca_mjd2000 - START) * DAY - p["t"])
            assert dt < 1e-3 and abs(a.miss_m - p["miss"]) < 1.0, (p, dt, a.miss_m)
            worst_t, worst_m = max(worst_t, dt), max(worst_m, abs(a.miss_m - p["miss"]))
    # shown with pytest -s
    print(f"\n  planted: {len(truth)} of {len(truth)} found; max |dTCA| {worst_t * 1e3:.2e} ms, "
          f"max |dmiss| {worst_m * 1e3:.2e} mm")


def test_radial_filter_rejects_only_far_objects(real):
    threshold = 10e3
    for norad in (ISS, STARLINK):
        pi = real.index_of(norad)
        res = screen(real, pi, START, 1.0, threshold_m=threshold)
        jd0, fr0 = _jd(START)
        q_lo, q_hi, *_ = secular_radius_bounds(real, jd0, fr0, DAY)
        t = np.arange(0.0, DAY + 1.0, 30.0)
        _, rp, _ = real.satrecs[pi].sgp4_array(np.full(t.shape, jd0), fr0 + t / DAY)
        rn = np.linalg.norm(rp, axis=1) * 1000.0
        lo, hi = rn.min(), rn.max()
        rejected = np.nonzero(~((q_lo <= hi + 1e3 + threshold) & (q_hi >= lo - 1e3 - threshold)))[0]
        assert len(rejected) == len(real) - 1 - res.n_after_radial
        # the rejected objects closest to the protected radius range
        gap = np.maximum(q_lo[rejected] - hi, lo - q_hi[rejected])
        near = rejected[np.argsort(gap)][:400]
        _, r, _ = SatrecArray([real.satrecs[i] for i in near]).sgp4(np.full(t.shape, jd0), fr0 + t / DAY)
        rr = np.linalg.norm(r, axis=2) * 1000.0
        true_gap = np.maximum(rr.min(axis=1) - hi, lo - rr.max(axis=1))
        assert true_gap.min() > threshold + 20e3, (norad, true_gap.min())


def test_same_approaches_whatever_the_grid_step(real):
    """Planted misses just under the threshold, in the middle of grid steps where the
    Hermite interpolant is worst: without the interpolation-error bound most of them
    are lost at long steps."""
    pi0 = real.index_of(STARLINK)
    base = real.subset([pi0, *neighbours(real, pi0, 300, 0)])
    rng = np.random.default_rng(5)
    p = base.satrecs[0]
    sats, truth = [], []
    for k in range(12):
        # mid-step of the 1200 s grid (k < 6) or of the 1800 s grid (k >= 6)
        t_c = (600.0 + 1200.0 * (5 * k + 1) if k < 6 else 900.0 + 1800.0 * (4 * (k - 6) + 1)) + rng.uniform(-30, 30)
        miss = rng.uniform(9.0e3, 9.99e3)
        s, _ = plant(p, *_jd(START, t_c), miss, [3.0, 20.0, 60.0, 100.0, 140.0, 177.0][k % 6], rng)
        sats.append(s)
        truth.append((t_c, miss))
    cat = base.concatenate(Catalog.from_satrecs(sats, 500_000_000 + np.arange(12), ["NEAR-THRESHOLD"] * 12))
    runs = [screen(cat, 0, START, 1.0, threshold_m=10e3, step_s=h) for h in (300.0, None, 1200.0, 1800.0)]
    keys = [[(a.norad, a.tca_mjd2000) for a in r.approaches] for r in runs]
    for r in runs:
        for k, (t_c, miss) in enumerate(truth):
            m = [a for a in r.approaches if a.norad == 500_000_000 + k and abs((a.tca_mjd2000 - START) * DAY - t_c) < 1]
            assert len(m) == 1, (r.step_s, k)
            assert abs((m[0].tca_mjd2000 - START) * DAY - t_c) < 1e-3 and abs(m[0].miss_m - miss) < 1.0
    for k in keys[1:]:
        assert [n for n, _ in k] == [n for n, _ in keys[0]]
        assert np.abs(np.array([t for _, t in k]) - [t for _, t in keys[0]]).max() * DAY < 1e-4
    assert [r.step_s for r in runs] == [300.0, 600.0, 1200.0, 1800.0]


def test_workers_give_the_same_result_and_report_their_progress(real):
    pi = real.index_of(ISS)
    calls: dict[int, list] = {1: [], 2: []}
    one = screen(real, pi, START, 1.0, progress=lambda *c: calls[1].append(c))
    two = screen(real, pi, START, 1.0, workers=2, progress=lambda *c: calls[2].append(c))
    assert [(a.norad, a.tca_mjd2000, a.miss_m) for a in one.approaches] == \
        [(a.norad, a.tca_mjd2000, a.miss_m) for a in two.approaches]
    assert one.colocated == two.colocated and one.n_after_radial == two.n_after_radial
    # the progress of `spacenav screen`'s bar (issue 14, item 12): every chunk, then every window, counted up
    for reported, result in ((calls[1], one), (calls[2], two)):
        coarse = [(d, t) for stage, d, t in reported if stage == "coarse"]
        refine = [(d, t) for stage, d, t in reported if stage == "refine"]
        assert [stage for stage, _, _ in reported] == ["coarse"] * len(coarse) + ["refine"] * len(refine)
        assert [d for d, _ in coarse] == list(range(1, len(coarse) + 1)) and coarse[-1][0] == coarse[-1][1] > 1
        assert [d for d, _ in refine] == list(range(1, result.n_windows + 1))


# ----------------------------------------------------------------------------- what is reported


def test_colocated_objects(real):
    pi = real.index_of(ISS)
    twin = Catalog.from_satrecs([real.satrecs[pi]], [999_999_999], ["ISS COPY"])
    cat = real.concatenate(twin)
    res = screen(cat, pi, START, 1.0)
    coloc = {c.norad: c for c in res.colocated}
    assert 999_999_999 in coloc and coloc[999_999_999].max_distance_m == 0.0
    # vehicles docked to the ISS have their own element sets in the catalog
    names = {cat.names[c.index] for c in res.colocated}
    assert any("SOYUZ" in n or "PROGRESS" in n or "DRAGON" in n for n in names), names
    assert all(c.max_distance_m < 10e3 for c in res.colocated)
    assert not {a.norad for a in res.approaches} & set(coloc)


def test_objects_sgp4_cannot_propagate_are_reported():
    f9 = load_catalog(DATA / "f9_upper_stage_62878_decay_2025-02.txt", duplicates="latest")
    epoch = float(f9.epoch_mjd2000[0])
    prot = random_debris(1, JD_MJD2000 + epoch, np.random.default_rng(1))
    cat = Catalog.from_satrecs(prot, [1], ["PROTECTED"]).concatenate(f9)
    res = screen(cat, 0, epoch, 2.0, threshold_m=1e7)
    assert [s.norad for s in res.skipped] == [62878]
    s = res.skipped[0]
    assert s.code == 1 and "eccentricity" in s.message
    # SGP4 fails 28.8 h after the epoch (first failing grid point)
    assert 1.19 < s.first_error_mjd2000 - epoch < 1.21
    with pytest.raises(ScenarioError, match="SGP4 cannot propagate the protected object"):
        screen(cat, 1, epoch, 2.0)


def test_approach_contents(real):
    cat, _ = with_planted(real.subset([real.index_of(ISS)]), [ISS], START, DAY, 3, seed=11)
    res = screen(cat, 0, START, 1.0)
    assert res.protected_norad == ISS and res.protected_name == "ISS (ZARYA)"
    assert len(res.approaches) >= 3 and res.n_objects == 4
    assert all(res.approaches[k].tca_mjd2000 <= res.approaches[k + 1].tca_mjd2000
               for k in range(len(res.approaches) - 1))
    for a in res.approaches:
        assert a.norad >= 400_000_000 and a.name.startswith("PLANT")  # ids beyond Alpha-5 kept
        assert a.tca_utc == mjd2000_to_iso(a.tca_mjd2000, digits=6) and a.tca_utc.startswith("2026-07-1")
        assert np.linalg.norm(a.r_object_m - a.r_protected_m) == pytest.approx(a.miss_m, abs=1e-6)
        assert np.linalg.norm(a.v_object_mps - a.v_protected_mps) == pytest.approx(a.relative_speed_mps, rel=1e-12)
        fr = a.tca_mjd2000 - math.floor(a.tca_mjd2000)
        _, r, v = cat.satrecs[0].sgp4(JD_MJD2000 + math.floor(a.tca_mjd2000), fr)
        r_e, v_e = teme_to_eme2000(np.array(r) * 1e3, np.array(v) * 1e3,
                                   JD_MJD2000 + a.tca_mjd2000 + TT_MINUS_UTC_S / DAY)
        assert np.abs(r_e - a.r_protected_m).max() < 1e-3 and np.abs(v_e - a.v_protected_mps).max() < 1e-6
        assert np.linalg.norm(np.array(r) * 1e3 - a.r_protected_m) > 10e3  # really rotated (~44 km)
    data = json.loads(json.dumps(res.to_json_dict(states=True), allow_nan=False))
    assert data["approaches"][0]["v_protected_mps"] == [float(x) for x in res.approaches[0].v_protected_mps]


def test_bad_arguments(real):
    for kwargs, field in ((dict(protected_index=len(real)), "protected_index"),
                          (dict(protected_index=True), "protected_index"),
                          (dict(days=0.0), "days"), (dict(days=math.nan), "days"),
                          (dict(threshold_m=-1.0), "threshold_m"), (dict(step_s=0.0), "step_s"),
                          (dict(workers=0), "workers")):
        args = dict(catalog=real, protected_index=0, start_mjd2000=START, days=1.0) | kwargs
        with pytest.raises(ScenarioError, match=f"field '{field}'"):
            screen(**args)


# ----------------------------------------------------------------------------- frames

# Vallado, Crawford, Hujsak & Kelso, "Revisiting Spacetrack Report #3", AIAA 2006-6753, and
# Vallado's Fundamentals, Example 3-15: 2004-04-06 07:51:28.386009 UTC, dUT1 = -0.4399619 s,
# TT - UTC = 64.184 s (JD_TT 2453101.828154745), xp = -0.140682", yp = 0.333309".
V_JD_UTC = 2453101.5 + (7 * 3600 + 51 * 60 + 28.386009) / DAY
V_JD_TT = 2453101.828154745
V_R_TEME = np.array([5094.18016210, 6127.64465950, 6380.34453270]) * 1e3
V_V_TEME = np.array([-4.746131487, 0.785818041, 5.531931288]) * 1e3
V_R_ITRF = np.array([-1033.4793830, 7901.2952754, 6380.3565958]) * 1e3
V_V_ITRF = np.array([-3.225636520, -2.872451450, 5.531924446]) * 1e3
V_R_PEF = np.array([-1033.4750312, 7901.3055856, 6380.3445328]) * 1e3  # ITRF after polar motion
V_V_PEF = np.array([-3.225632747, -2.872442511, 5.531931288]) * 1e3
V_R_J2000 = np.array([5102.5096, 6123.01152, 6378.1363]) * 1e3  # IAU-76/FK5 without dPsi/dEps, 0.1 m printed
V_V_J2000 = np.array([-4.7432196, 0.7905366, 5.53375619]) * 1e3


def test_teme_to_eme2000_vallado():
    r, v = teme_to_eme2000(V_R_TEME, V_V_TEME, V_JD_TT)
    assert np.abs(r - V_R_J2000).max() < 0.1  # m, the printed resolution
    assert np.abs(v - V_V_J2000).max() < 1e-4  # m/s


def test_itrf_to_eme2000_vallado():
    # with UT1 and without polar motion (PEF input) the published J2000 state is reproduced
    r, v = itrf_to_eme2000(V_R_PEF, V_V_PEF, V_JD_UTC, ut1_minus_utc_s=-0.4399619, tt_minus_utc_s=64.184)
    assert np.abs(r - V_R_J2000).max() < 0.1 and np.abs(v - V_V_J2000).max() < 1e-4
    # offline defaults (UT1 = UTC, no polar motion): the documented error of a few hundred metres
    r, v = itrf_to_eme2000(V_R_ITRF, V_V_ITRF, V_JD_UTC)
    err = np.linalg.norm(r - V_R_J2000)
    assert 100.0 < err < 400.0  # 0.44 s of Earth rotation at 8000 km from the axis: ~0.26 km
    assert np.linalg.norm(v - V_V_J2000) < 0.5


# skyfield 1.55 (offline, builtin timescale with delta_t = 69.184 s so that UT1 = UTC), run in
# /tmp/sgp4_research/venv: TEME.rotation_at(t).T @ r and, for ITRS, itrs.rotation_at(t).T @ r with
# the velocity from a +-0.5 s central difference of that rotation, at 2026-07-10 12:00 UTC
# (TT = UTC + 69.184 s). skyfield works in GCRS (IAU 2006/2000A): compare after erfa's frame bias.
SKY_JD_UTC = 2461232.0
SKY_R_TEME = np.array([-4396.1234567, 4251.3456789, 3104.9876543]) * 1e3
SKY_V_TEME = np.array([-3.9876543, -5.4321098, 3.6543210]) * 1e3
SKY_R_GCRS_FROM_TEME = np.array([-4362.765287668, 4277.4347429118, 3116.1869209427]) * 1e3
SKY_V_GCRS_FROM_TEME = np.array([-4.0103130733, -5.4082571792, 3.6648886756]) * 1e3
SKY_R_GCRS_FROM_ITRS = np.array([-7173.4475641736, -3435.2501201041, 6399.0783406745]) * 1e3
SKY_V_GCRS_FROM_ITRS = np.array([3.9967963915, -2.6986340305, 5.5216574914]) * 1e3


def test_frames_against_skyfield():
    jd_tt = SKY_JD_UTC + TT_MINUS_UTC_S / DAY
    bias = erfa.bp00(2451545.0, jd_tt - 2451545.0)[0]  # GCRS -> J2000 mean equator and equinox
    r, v = teme_to_eme2000(SKY_R_TEME, SKY_V_TEME, jd_tt)
    assert np.linalg.norm(r - bias @ SKY_R_GCRS_FROM_TEME) < 2.0  # m: IAU-80 vs IAU-2000A nutation
    assert np.linalg.norm(v - bias @ SKY_V_GCRS_FROM_TEME) < 2e-3
    r, v = itrf_to_eme2000(V_R_ITRF, V_V_ITRF, SKY_JD_UTC)
    assert np.linalg.norm(r - bias @ SKY_R_GCRS_FROM_ITRS) < 2.5
    assert np.linalg.norm(v - bias @ SKY_V_GCRS_FROM_ITRS) < 0.05  # precession rate left out of omega


def test_teme_rotation_magnitude_and_shapes():
    # 2026: ~26.5 years of precession (50.3"/yr) plus nutation -> ~0.37 deg, ~44 km at the ISS
    m = teme_to_eme2000_matrix(SKY_JD_UTC)
    angle = math.degrees(math.acos((np.trace(m) - 1) / 2))
    assert 0.36 < angle < 0.38
    assert np.abs(m @ m.T - np.eye(3)).max() < 1e-15
    assert 0.0005 < math.degrees(math.acos(min(1.0, (np.trace(teme_to_eme2000_matrix(2451545.0)) - 1) / 2))) < 0.01
    r = np.tile(SKY_R_TEME, (4, 5, 1))
    jd = np.full((4, 5), SKY_JD_UTC) + np.arange(5) * 0.1
    r2, v2 = teme_to_eme2000(r, r, jd)
    assert r2.shape == (4, 5, 3) and np.allclose(r2, v2)
    assert np.allclose(np.linalg.norm(r2, axis=-1), np.linalg.norm(SKY_R_TEME))
    assert 40e3 < np.linalg.norm(r2[0, 0] - SKY_R_TEME) < 48e3
    r3, _ = itrf_to_eme2000(r, r, jd)
    assert r3.shape == (4, 5, 3)
