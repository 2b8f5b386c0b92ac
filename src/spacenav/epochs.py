"""Epoch conversions: MJD2000 days (the paper's unit) and UTC calendar dates.

MJD2000 = days since 2000-01-01 00:00 (= JD - 2451544.5). Leap seconds are not
modelled: the conversion treats every day as 86,400 s, as the original project did.
"""

from __future__ import annotations

import math
from datetime import UTC, datetime, timedelta

from .constants import SECONDS_PER_DAY

MJD2000_ORIGIN = datetime(2000, 1, 1, tzinfo=UTC)
JD_MJD2000 = 2451544.5  #: Julian date of MJD2000 = 0


def julian_date_split(mjd2000: float) -> tuple[float, float]:
    """``(jd, fraction)``: the Julian date of the epoch's 00:00 UTC (``JD_MJD2000`` + whole days) and
    the fraction of the day, the two-part form SGP4 (``Satrec.sgp4(jd, fr)``) takes without losing
    precision."""
    day = math.floor(mjd2000)
    return JD_MJD2000 + day, float(mjd2000) - day


def mjd2000_to_datetime(mjd2000: float) -> datetime:
    """UTC datetime of an MJD2000 epoch."""
    return MJD2000_ORIGIN + timedelta(days=float(mjd2000))


def mjd2000_to_iso(mjd2000: float, digits: int = 3) -> str:
    """ISO-8601 UTC string, e.g. ``2018-01-26T00:00:00.000Z``."""
    dt = mjd2000_to_datetime(mjd2000)
    text = dt.strftime("%Y-%m-%dT%H:%M:%S.%f")
    cut = len(text) - 6 + digits if digits else len(text) - 7
    return text[:cut] + "Z"


def datetime_to_mjd2000(dt: datetime) -> float:
    """MJD2000 days of a datetime (naive datetimes are taken as UTC)."""
    if dt.tzinfo is None:
        dt = dt.replace(tzinfo=UTC)
    return (dt - MJD2000_ORIGIN).total_seconds() / SECONDS_PER_DAY


ISO_FORMATS = ("%Y-%m-%dT%H:%M:%S.%f", "%Y-%m-%dT%H:%M:%S", "%Y-%m-%d", "%Y-%jT%H:%M:%S.%f", "%Y-%jT%H:%M:%S")


def iso_to_mjd2000(text: str) -> float | None:
    """MJD2000 of a UTC date ``YYYY-MM-DDThh:mm:ss[.f][Z]`` or day-of-year ``YYYY-DDDThh:mm:ss[.f]``
    (CCSDS), None when ``text`` is neither."""
    value = text.strip().rstrip("Z")
    for fmt in ISO_FORMATS:
        try:
            return datetime_to_mjd2000(datetime.strptime(value, fmt).replace(tzinfo=UTC))
        except ValueError:
            continue
    return None


def parse_epoch(text: str, field: str) -> float:
    """An epoch given by a user: UTC (see :func:`iso_to_mjd2000`) or MJD2000 days; SpaceNavError
    naming ``field`` otherwise."""
    from .errors import SpaceNavError

    mjd = iso_to_mjd2000(text)
    if mjd is None:
        try:
            mjd = float(text)
        except ValueError:
            raise SpaceNavError("is not an epoch (UTC YYYY-MM-DDThh:mm:ss[.f] or MJD2000 days)", field=field,
                                value=text) from None
    if not -36525.0 <= mjd <= 73050.0:
        raise SpaceNavError("epoch must lie between 1900 and 2200", field=field, value=text)
    return mjd
