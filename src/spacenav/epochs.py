"""Epoch conversions: MJD2000 days (the paper's unit) and UTC calendar dates.

MJD2000 = days since 2000-01-01 00:00 (= JD - 2451544.5). Leap seconds are not
modelled: the conversion treats every day as 86,400 s, as the original project did.
"""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

MJD2000_ORIGIN = datetime(2000, 1, 1, tzinfo=UTC)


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
    return (dt - MJD2000_ORIGIN).total_seconds() / 86400.0
