"""The accepted ranges of the physical inputs: one table, checked by the domain model and the readers.

Every value that comes from a user's file goes through :func:`check` (or
:func:`check_number` for a plain finite number) before SpaceNav computes with it, whatever the
reader (scenario TOML/JSON, the original's .env, plans, CDM KVN/XML, OMM CSV/JSON/XML, TLE), so
a value outside the table is the same one-line error everywhere, naming the file, the field and
the value. The table is documented in docs/scenario-format.md ("Accepted ranges"); its bounds are
physical (nothing below the Earth's surface or beyond the Moon, nothing faster than escape speed
there) or keep every computed number finite (the Pc threshold's floor keeps the reward finite).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ScenarioError, SpaceNavError


@dataclass(frozen=True)
class AcceptedRange:
    """A closed interval [low, high] of a quantity, in ``unit``, and why these bounds."""

    low: float
    high: float
    unit: str
    why: str

    def describe(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        return f"between {_number_text(self.low)} and {_number_text(self.high)}{unit}"


def _number_text(x: float) -> str:
    """A bound as people read it: 6,300,000 and 999,999,999, not 6.3e+06 and 1e+09; 1e-15 stays."""
    return f"{x:,.0f}" if float(x).is_integer() and 1e5 <= abs(x) < 1e10 else f"{x:g}"


#: The table (docs/scenario-format.md, "Accepted ranges").
RANGES: dict[str, AcceptedRange] = {
    "epoch_mjd2000": AcceptedRange(-15705.0, 36525.0, "MJD2000 days",
                                   "1957-01-01 (the first satellite flew in October 1957) to 2100-01-01"),
    "position_m": AcceptedRange(6.3e6, 4.0e8, "m", "distance from the Earth's centre: above the surface (polar "
                                                   "radius 6,357 km) and inside the Moon's distance (384,400 km)"),
    "semi_major_axis_m": AcceptedRange(3.0e6, 4.0e8, "m", "an orbit of the Earth: any orbit through a point above "
                                                         "the surface has a >= r/2 (orbits whose perigee dips into the "
                                                         "Earth pass: the paper's generator draws such debris)"),
    "speed_mps": AcceptedRange(0.0, 1.2e4, "m/s", "inertial speed: escape speed at 6,300 km is 11.25 km/s"),
    "relative_speed_mps": AcceptedRange(0.0, 2.4e4, "m/s", "two objects at most at escape speed each"),
    "miss_distance_m": AcceptedRange(0.0, 8.0e8, "m", "two objects inside the Moon's distance"),
    "radius_m": AcceptedRange(0.0, 1000.0, "m", "an object's radius or a hard-body radius (the ISS spans ~110 m)"),
    "sigma_m": AcceptedRange(0.0, 1.0e8, "m", "a position standard deviation"),
    "sigma_mps": AcceptedRange(0.0, 1.0e4, "m/s", "a velocity standard deviation"),
    "pc_threshold": AcceptedRange(1e-15, 1.0, "", "a probability; the floor keeps the Pc term of the reward "
                                                   "finite (Pc / threshold <= 1e15)"),
    "dv_mps": AcceptedRange(0.0, 1.0e4, "m/s", "an impulse, a delta-v cap or a fuel budget"),
    "execution_magnitude_percent": AcceptedRange(0.0, 100.0, "%", "a 1-sigma error of a burn's magnitude, in % of "
                                                 "it (thrusters: ~1-5 %)"),
    "execution_pointing_deg": AcceptedRange(0.0, 45.0, "deg", "a 1-sigma error of a burn's direction per "
                                            "perpendicular axis (attitude control: ~0.1-2 deg)"),
    "norad": AcceptedRange(1, 999_999_999, "", "a NORAD catalog number (OMM allows nine digits)"),
    "ballistic_coefficient_m2_kg": AcceptedRange(0.0, 10.0, "m^2/kg", "Cd A / m: about 0.002 (a dense satellite) to "
                                                 "0.1 (a light panel); 10 is a sheet of foil"),
    "srp_coefficient_m2_kg": AcceptedRange(0.0, 10.0, "m^2/kg", "Cr A / m: about 0.002 (a dense satellite) to "
                                           "0.1 (a light panel); 10 is a sheet of foil"),
    "mu_m3_s2": AcceptedRange(3.98e14, 3.99e14, "m^3/s^2", "the Earth's gravitational parameter (3.986004418e14, "
                                                           "EGM2008); another value is a unit slip (km^3/s^2?)"),
}


def check_number(value: Any, name: str, *, cls: type[SpaceNavError] = ScenarioError, source: str | None = None
                 ) -> float:
    """``value`` as a float; anything but a finite real number raises ``cls`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise cls("must be a number", field=name, value=shown(value), source=source)
    try:
        x = float(value)
    except OverflowError:
        raise cls("must be a finite number (this one is too large)", field=name, value=shown(value),
                  source=source) from None
    if not math.isfinite(x):
        raise cls("must be finite (not NaN or inf)", field=name, value=value, source=source)
    return x


def check(quantity: str, value: Any, name: str, *, cls: type[SpaceNavError] = ScenarioError,
          source: str | None = None, what: str = "") -> float:
    """``value`` as a float checked against ``RANGES[quantity]``; raises ``cls`` naming the field
    ``name`` (and ``source``) otherwise. ``what`` words the quantity in the message (e.g. "|r|")."""
    x = check_number(value, name, cls=cls, source=source)
    accepted = RANGES[quantity]
    if not accepted.low <= x <= accepted.high:
        raise cls(f"{what or 'must be'} {accepted.describe()}: {accepted.why}", field=name, value=shown(value),
                  source=source)
    return x


def check_covariance_bounds(cov: np.ndarray, name: str, *, cls: type[SpaceNavError] = ScenarioError,
                            source: str | None = None, rtol: float = 1e-6) -> None:
    """A (3, 3) or (6, 6) state covariance (m^2, m^2/s, m^2/s^2) within the table: position
    variances at most ``sigma_m``'s bound squared, velocity variances ``sigma_mps``'s, and every
    off-diagonal term within what its variances allow (|c_jk| <= sqrt(c_jj c_kk), true of every
    covariance; ``rtol`` for rounded input). Raises ``cls`` naming the element ``name[j][k]``."""
    cov = np.asarray(cov, dtype=float)
    diag = np.diag(cov)
    limits = np.array([RANGES["sigma_m"].high ** 2] * 3 + [RANGES["sigma_mps"].high ** 2] * 3)[: len(diag)]
    if np.any(diag > limits):
        k = int(np.argmax(diag - limits))
        unit, sigma_unit = ("m^2", "m") if k < 3 else ("m^2/s^2", "m/s")
        raise cls(f"variance must be at most {limits[k]:g} {unit} (a standard deviation of "
                  f"{math.sqrt(limits[k]):g} {sigma_unit})", field=f"{name}[{k}][{k}]", value=float(cov[k, k]),
                  source=source)
    bound = np.sqrt(np.outer(np.maximum(diag, 0.0), np.maximum(diag, 0.0))) * (1.0 + rtol)
    bound += 1e-12 * max(float(np.abs(cov).max()), 1e-300)
    if np.any(np.abs(cov) > bound):
        j, k = np.unravel_index(int(np.argmax(np.abs(cov) - bound)), cov.shape)
        raise cls("is larger than its variances allow (|c_jk| > sqrt(c_jj c_kk)): not a covariance",
                  field=f"{name}[{j}][{k}]", value=float(cov[j, k]), source=source)


def shown(value: Any) -> Any:
    """A value as messages show it: a huge integer by its size, not its 5000 digits."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        return f"an integer of {len(str(abs(value)))} digits" if abs(value) < 10**4000 else "a huge integer"
    if isinstance(value, str) and len(value) > 80:
        return value[:40] + "..."
    return value
