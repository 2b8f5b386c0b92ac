"""Check the two bounds the SGP4 screening (``spacenav.catalog_screening``) rests on.

    python benchmarks/calibrate_screen.py [--catalog PATH] [--sample 30]

1. Radial margins: for every object, the radius SGP4 reaches over a window
   (sampled every ``--sample`` s) against the secular mean-element perigee/apogee
   the filter uses (``secular_radius_bounds`` without its margin). Printed: the
   largest excursion per class and the margin the module uses (must be >= 1.5x).
2. Hermite error bound: the largest distance between SGP4 and the cubic Hermite
   interpolant of its grid states (steps 60, 300, 600, 900 s), divided by
   ``hermite_error_bound`` (must stay below 1).

Windows: one day from the catalog's median epoch, and two days starting five days
later (older elements, more drag). Objects: the real catalog plus synthetic
eccentric orbits (e up to 0.9, perigee 200-800 km) that the active-payload
catalog lacks. Takes about two minutes.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from sgp4.api import WGS72, Satrec, SatrecArray

from spacenav.catalog import Catalog, load_catalog
from spacenav.catalog_screening import (
    JD_MJD2000,
    hermite_error_bound,
    probe_offsets,
    radial_margin,
    secular_radius_bounds,
    velocity_error_bound,
    velocity_inconsistency,
)
from spacenav.constants import SECONDS_PER_DAY

CATALOG = "tests/data/catalog/celestrak_active_omm_2026-07-10.csv"
RE = 6378.135
MU_KM = 398600.8


def eccentric_objects(epoch_mjd2000: float, rng: np.random.Generator) -> list[Satrec]:
    sats = []
    for e in (0.05, 0.1, 0.3, 0.5, 0.7, 0.9):
        for hp in (200.0, 400.0, 800.0):
            for _ in range(4):
                a = (RE + hp) / (1.0 - e)
                s = Satrec()
                s.sgp4init(WGS72, "i", 0, epoch_mjd2000 + 18262.5, 1e-4, 0.0, 0.0, e, rng.uniform(0, 2 * math.pi),
                           math.radians(rng.uniform(0, 100)), rng.uniform(0, 2 * math.pi),
                           math.sqrt(MU_KM / a**3) * 60.0, rng.uniform(0, 2 * math.pi))
                sats.append(s)
    return sats


def measure(cat: Catalog, start: float, days: float, sample: float, steps=(60, 300, 600, 900)):
    span = days * SECONDS_PER_DAY
    day0 = math.floor(start)
    jd0, fr0 = JD_MJD2000 + day0, start - day0
    n = round(span / sample) + 1
    t = np.linspace(0.0, span, n)
    rmin = np.full(len(cat), np.inf)
    rmax = np.zeros(len(cat))
    herr = {h: np.zeros(len(cat)) for h in steps}
    for c in range(0, len(cat), 400):
        sub = SatrecArray(cat.satrecs[c:c + 400])
        err, r, v = sub.sgp4(np.full(n, jd0), fr0 + t / SECONDS_PER_DAY)
        r = r * 1000.0
        v = v * 1000.0
        r[err != 0] = np.nan
        rn = np.linalg.norm(r, axis=2)
        rmin[c:c + 400] = np.nanmin(np.where(np.isnan(rn), np.inf, rn), axis=1)
        rmax[c:c + 400] = np.nanmax(np.where(np.isnan(rn), 0.0, rn), axis=1)
        for h in steps:
            k = round(h / sample)
            i0 = np.arange(0, n - k, k)
            worst = np.zeros(r.shape[0])
            for j in range(1, k):
                s = j / k
                h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
                p = h00 * r[:, i0] + h10 * h * v[:, i0] + h01 * r[:, i0 + k] + h11 * h * v[:, i0 + k]
                d = np.linalg.norm(p - r[:, i0 + j], axis=2)
                worst = np.maximum(worst, np.nanmax(np.where(np.isnan(d), 0.0, d), axis=1))
            herr[h][c:c + 400] = worst
    return rmin, rmax, herr


def main() -> None:
    np.seterr(invalid="ignore")  # inf - inf for objects SGP4 cannot propagate
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catalog", default=CATALOG)
    ap.add_argument("--sample", type=float, default=30.0)
    args = ap.parse_args()
    real = load_catalog(args.catalog)
    start0 = float(np.median(real.epoch_mjd2000))
    syn = eccentric_objects(start0, np.random.default_rng(1))
    cat = real.concatenate(Catalog.from_satrecs(syn, np.arange(10**6, 10**6 + len(syn)), ["SYN"] * len(syn)))
    print(f"{len(real)} catalog objects + {len(syn)} synthetic eccentric ones; sampling every {args.sample:.0f} s")
    for start, days in ((math.floor(start0), 1.0), (math.floor(start0) + 5.0, 2.0)):
        t0 = time.perf_counter()
        day0 = math.floor(start)
        jd0, fr0 = JD_MJD2000 + day0, start - day0
        q_lo, q_hi, e_max, deep, ok = secular_radius_bounds(cat, jd0, fr0, days * SECONDS_PER_DAY)
        margin = radial_margin(e_max, deep, 0.5 * (q_lo + q_hi))
        q_sec, big_q_sec = q_lo + margin, q_hi - margin  # the secular extremes
        tp = probe_offsets(days * SECONDS_PER_DAY)
        _, rpr, vpr = cat.satrec_array.sgp4(np.full(tp.shape, jd0), fr0 + tp / SECONDS_PER_DAY)
        dv_err = velocity_error_bound(velocity_inconsistency(rpr * 1e3, vpr * 1e3), deep)
        rmin, rmax, herr = measure(cat, start, days, args.sample)
        low = q_sec - rmin
        high = rmax - big_q_sec
        good = ok & np.isfinite(rmin) & (rmax > 0)
        print(f"\nwindow MJD2000 {start:.1f} + {days:.0f} d ({time.perf_counter() - t0:.0f} s)")
        a = 0.5 * (q_sec + big_q_sec)
        classes = (("e < 0.01", good & (e_max < 0.01) & ~deep), ("e >= 0.01", good & (e_max >= 0.01) & ~deep),
                   ("deep space", good & deep))
        for label, m in classes:
            if not m.any():
                continue
            worst = np.maximum(low, high)
            j = np.nonzero(m)[0][np.argmax((worst / margin)[m])]
            print(f"  radial {label:10s} n={m.sum():6d}: max excursion below perigee {low[m].max() / 1e3:7.2f} km, "
                  f"above apogee {high[m].max() / 1e3:7.2f} km ({(worst[m] / a[m]).max():.2%} of a); "
                  f"smallest margin/excursion {margin[j] / worst[j]:.1f} (object {cat.norad[j]})")
        for h, e in herr.items():
            bound = hermite_error_bound(q_lo, e_max, float(h), dv_err)
            ratio = np.where(good, e / bound, 0.0)
            j = int(np.argmax(ratio))
            print(f"  hermite h={h:4d} s: max error {e[good].max() / 1e3:8.3f} km, max error/bound {ratio.max():.3f} "
                  f"(object {cat.norad[j]} {cat.names[j]}, e={e_max[j]:.3f})")

if __name__ == "__main__":
    main()
