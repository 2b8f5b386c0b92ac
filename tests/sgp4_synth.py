"""Synthetic SGP4 objects for the screening tests and benchmark.

- :func:`random_debris`: LEO objects with random mean elements, a mixture that
  resembles the debris population (perigee 300-2000 km, e < 0.08, clustered
  inclinations).
- :func:`plant`: an object that meets a given SGP4 object at a chosen epoch with
  a chosen miss distance and crossing angle. Its elements (epoch = the encounter)
  are iterated until SGP4 itself puts it at ``r_P + delta`` there, with ``delta``
  perpendicular to the time derivative of the relative position (a central
  difference of SGP4 positions). That is the definition of a distance minimum,
  so the TCA and the miss distance are known by construction.
"""

from __future__ import annotations

import math

import numpy as np
from sgp4.api import WGS72, Satrec

MU_KM = 398600.8  # km^3/s^2, WGS-72 as SGP4 uses
RE_KM = 6378.135
JD_SGP4_EPOCH0 = 2433281.5  # 1949-12-31 00:00 UTC, origin of sgp4init's epoch
FD_TAU_S = 0.1


def random_debris(n: int, epoch_jd: float, rng: np.random.Generator) -> list[Satrec]:
    """n random LEO objects (sgp4init, WGS-72, epoch ``epoch_jd`` UTC)."""
    comp = rng.choice(4, size=n, p=[0.2, 0.4, 0.25, 0.15])
    hp = np.select([comp == 0, comp == 1, comp == 2, comp == 3],
                   [rng.uniform(350, 600, n), rng.normal(800, 80, n), rng.uniform(900, 1500, n),
                    rng.uniform(300, 2000, n)])
    hp = np.clip(hp, 300, 2000)
    ecc = np.clip(rng.exponential(0.006, n), 1e-5, 0.08)
    a = (RE_KM + hp) / (1 - ecc)
    incl = np.where(rng.random(n) < 0.75,
                    rng.choice([53.0, 65.0, 71.0, 74.0, 82.0, 86.4, 98.5], n) + rng.normal(0, 1.5, n),
                    rng.uniform(0, 110, n))
    incl = np.clip(np.abs(incl), 0.1, 179.9)
    bstar = 10 ** rng.uniform(-5, -3, n)
    sats = []
    for k in range(n):
        s = Satrec()
        s.sgp4init(WGS72, "i", 0, epoch_jd - JD_SGP4_EPOCH0, bstar[k], 0.0, 0.0, ecc[k], rng.uniform(0, 2 * math.pi),
                   math.radians(incl[k]), rng.uniform(0, 2 * math.pi), math.sqrt(MU_KM / a[k] ** 3) * 60.0,
                   rng.uniform(0, 2 * math.pi))
        sats.append(s)
    return sats


def _rv2coe(r: np.ndarray, v: np.ndarray) -> tuple[float, ...]:
    h = np.cross(r, v)
    node = np.cross([0, 0, 1.0], h)
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    ev = ((vn**2 - MU_KM / rn) * r - (r @ v) * v) / MU_KM
    e = np.linalg.norm(ev)
    a = 1 / (2 / rn - vn**2 / MU_KM)
    hn = np.linalg.norm(h)
    i = math.acos(h[2] / hn)
    raan = math.atan2(node[1], node[0]) % (2 * math.pi)
    argp = math.atan2((np.cross(node, ev) @ h) / hn, node @ ev) % (2 * math.pi)
    nu = math.atan2((np.cross(ev, r) @ h) / hn, ev @ r) % (2 * math.pi)
    ecc_anom = 2 * math.atan2(math.sqrt(1 - e) * math.sin(nu / 2), math.sqrt(1 + e) * math.cos(nu / 2))
    mean_anom = (ecc_anom - e * math.sin(ecc_anom)) % (2 * math.pi)
    return a, e, i, raan, argp, mean_anom


def _from_rv(r: np.ndarray, v: np.ndarray, jd: float, fr: float, bstar: float) -> Satrec:
    a, e, i, raan, argp, m = _rv2coe(r, v)
    s = Satrec()
    s.sgp4init(WGS72, "i", 0, (jd - JD_SGP4_EPOCH0) + fr, bstar, 0.0, 0.0, max(e, 1e-6), argp, i, m,
               math.sqrt(MU_KM / a**3) * 60.0, raan)
    return s


def _pos(s: Satrec, jd: float, fr: float) -> np.ndarray:
    err, r, _ = s.sgp4(jd, fr)
    assert err == 0
    return np.array(r)


def plant(p: Satrec, jd: float, fr: float, miss_m: float, cross_deg: float, rng: np.random.Generator,
          bstar: float = 1e-4) -> tuple[Satrec, float]:
    """An object at distance ``miss_m`` from ``p`` at the minimum of their distance,
    at UTC Julian date ``jd + fr``, its velocity turned by ``cross_deg`` about p's
    radius. Returns (satrec, residual in m of the constructed geometry)."""
    _, rp, vp = p.sgp4(jd, fr)
    rp, vp = np.array(rp), np.array(vp)
    u = rp / np.linalg.norm(rp)
    ang = math.radians(cross_deg)
    vt = vp * math.cos(ang) + np.cross(u, vp) * math.sin(ang) + u * (u @ vp) * (1 - math.cos(ang))
    w = vt - vp
    d = rng.normal(size=3)
    dtau = FD_TAU_S / 86400.0
    s = None
    for _outer in range(4):
        d -= (d @ w) / (w @ w) * w
        d *= miss_m / 1000.0 / np.linalg.norm(d)
        rt = rp + d
        rin, vin = rt.copy(), vt.copy()
        for _ in range(10):
            s = _from_rv(rin, vin, jd, fr, bstar)
            _, r1, v1 = s.sgp4(jd, fr)
            rin -= np.array(r1) - rt
            vin -= np.array(v1) - vt
        s = _from_rv(rin, vin, jd, fr, bstar)
        # time derivative of the relative position from SGP4 positions
        w = ((_pos(s, jd, fr + dtau) - _pos(p, jd, fr + dtau)) - (_pos(s, jd, fr - dtau) - _pos(p, jd, fr - dtau))) \
            / (2 * FD_TAU_S)
    dr = _pos(s, jd, fr) - rp
    resid_pos = abs(np.linalg.norm(dr) - miss_m / 1000.0) * 1000.0
    resid_perp = abs(dr @ w) / np.linalg.norm(w) * 1000.0  # m along the relative velocity
    return s, max(resid_pos, resid_perp)


def cdm_from_states(template: str, tca_mjd2000: float, creation_mjd2000: float,
                    states_km: tuple[np.ndarray, np.ndarray], designators: tuple[str, str],
                    names: tuple[str, str] = ("PRIMARY", "SECONDARY"),
                    sigma_rtn_m: tuple[float, float, float] | None = None) -> str:
    """A CDM (KVN) text: ``template`` (a real CDM, EME2000) with the TCA, creation date, both
    objects' designators, names and EME2000 states (km, km/s) replaced, MISS_DISTANCE and
    RELATIVE_SPEED recomputed and the template's COLLISION_PROBABILITY lines dropped. With
    ``sigma_rtn_m`` both covariances become diagonal RTN position sigmas (m), velocity terms 0;
    otherwise they stay the template's."""
    import re

    from spacenav.epochs import mjd2000_to_iso

    text = re.sub(r"^COLLISION_PROBABILITY.*\n", "", template, flags=re.M)
    text = re.sub(r"^TCA\s*=.*$", f"TCA = {mjd2000_to_iso(tca_mjd2000, digits=6)[:-1]}", text, count=1, flags=re.M)
    text = re.sub(r"^CREATION_DATE\s*=.*$", f"CREATION_DATE = {mjd2000_to_iso(creation_mjd2000)[:-1]}", text,
                  count=1, flags=re.M)
    p, s = (np.asarray(x, dtype=float) for x in states_km)
    text = re.sub(r"^MISS_DISTANCE\s*=.*$", f"MISS_DISTANCE = {np.linalg.norm(s[:3] - p[:3]) * 1e3:.3f} [m]", text,
                  count=1, flags=re.M)
    text = re.sub(r"^RELATIVE_SPEED\s*=.*$", f"RELATIVE_SPEED = {np.linalg.norm(s[3:] - p[3:]) * 1e3:.3f} [m/s]",
                  text, count=1, flags=re.M)
    for key, k in (("OBJECT_DESIGNATOR", None), ("OBJECT_NAME", None), ("X", 0), ("Y", 1), ("Z", 2), ("X_DOT", 3),
                   ("Y_DOT", 4), ("Z_DOT", 5)):
        hits = list(re.finditer(rf"^{key}\s*=.*$", text, flags=re.M))
        assert len(hits) == 2, key
        for obj in (1, 0):  # the second object first: the first one's offsets stay valid
            state = (p, s)[obj]
            if k is None:
                value = (designators if key == "OBJECT_DESIGNATOR" else names)[obj]
            else:
                value = f"{state[k]:.15e} [{'km/s' if k >= 3 else 'km'}]"
            text = text[:hits[obj].start()] + f"{key} = {value}" + text[hits[obj].end():]
    if sigma_rtn_m is not None:
        variances = {"CR_R": sigma_rtn_m[0] ** 2, "CT_T": sigma_rtn_m[1] ** 2, "CN_N": sigma_rtn_m[2] ** 2}

        text = re.sub(r"^(C[RTN](DOT)?_[RTN](DOT)?)\s*=\s*\S+\s*(\[.*\])$",
                      lambda m: f"{m.group(1)} = {variances.get(m.group(1), 0.0):.6e} {m.group(4)}", text, flags=re.M)
    return text
