"""A maneuver plan as CCSDS messages (CCSDS 502.0-B-3): OPM with maneuver blocks, OEM trajectory.

    write_opm(path, environment, plan, mass_kg=1000.0, isp_s=220.0)
    write_oem(path, environment, plan, step_s=60.0)

Written with ``ccsds-ndm-py`` in KVN (``.opm``/``.oem``/``.txt``/``.kvn``) or XML (``.xml``).
The OPM carries the protected object's EME2000 state at the situation start and one maneuver
block per impulse: MAN_EPOCH_IGNITION (UTC), MAN_DURATION 0 (impulsive), MAN_DELTA_MASS from
the rocket equation with the given mass and specific impulse (the library requires a MASS when
maneuvers are present; SpaceNav has no mass model, so both are options with documented
defaults), MAN_REF_FRAME RTN, MAN_DV_1..3 (km/s, R/T/N). The OEM samples the maneuvered
trajectory of the protected object with the situation's propagator (EME2000, km and km/s).
"""

from __future__ import annotations

import math
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from ..engine import Environment
from ..epochs import mjd2000_to_iso
from ..errors import SpaceNavError
from ..model import SECONDS_PER_DAY, ManeuverPlan

G0 = 9.80665  #: standard gravity (m/s^2), for the rocket equation

_OPM_TEMPLATE = (  # a minimal OPM with one maneuver: how ccsds-ndm-py 0.0.9 exposes its OPM maneuver class
    "CCSDS_OPM_VERS = 3.0\nCREATION_DATE = 2026-01-01T00:00:00\nORIGINATOR = X\nOBJECT_NAME = X\nOBJECT_ID = X\n"
    "CENTER_NAME = EARTH\nREF_FRAME = EME2000\nTIME_SYSTEM = UTC\nEPOCH = 2021-01-01T00:00:00\nX = 1\nY = 1\n"
    "Z = 1\nX_DOT = 1\nY_DOT = 1\nZ_DOT = 1\nMASS = 1\nMAN_EPOCH_IGNITION = 2021-01-01T00:00:00\nMAN_DURATION = 0\n"
    "MAN_DELTA_MASS = -0.001\nMAN_REF_FRAME = RTN\nMAN_DV_1 = 0\nMAN_DV_2 = 0\nMAN_DV_3 = 0\n")


def _format(path: Path) -> str:
    return "xml" if path.suffix.lower() == ".xml" else "kvn"


def _epoch(mjd2000: float) -> str:
    return mjd2000_to_iso(mjd2000, digits=6).rstrip("Z")


def _header():
    import ccsds_ndm

    return ccsds_ndm.OdmHeader(creation_date=datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%S"), originator="SPACENAV")


def delta_mass_kg(dv_mps: float, mass_kg: float, isp_s: float) -> float:
    """Propellant mass of an impulse (kg, negative as MAN_DELTA_MASS): -m (1 - exp(-dv / (Isp g0)))."""
    return -mass_kg * (1.0 - math.exp(-dv_mps / (isp_s * G0)))


def write_opm(path: str | Path, environment: Environment, plan: ManeuverPlan, *, mass_kg: float = 1000.0,
              isp_s: float = 220.0, object_name: str | None = None, object_id: str = "UNKNOWN") -> Path:
    """Write the plan as an OPM (KVN, or XML for ``.xml``); returns the path.

    The mass decreases burn by burn (each MAN_DELTA_MASS from the mass before that burn).
    """
    import ccsds_ndm

    path = Path(path)
    if mass_kg <= 0 or isp_s <= 0:
        raise SpaceNavError("mass and specific impulse must be positive", field="--mass/--isp",
                            value=[mass_kg, isp_s])
    situation = environment.situation
    state = environment.propagator.protected_state0 / 1e3  # m -> km
    vector = ccsds_ndm.StateVector(epoch=_epoch(situation.start_mjd2000), x=state[0], y=state[1], z=state[2],
                                   x_dot=state[3], y_dot=state[4], z_dot=state[5])
    data = ccsds_ndm.OpmData(state_vector=vector)
    maneuver_type = type(ccsds_ndm.Opm.from_str(_OPM_TEMPLATE).segment.data.maneuver_parameters[0])
    blocks, mass = [], mass_kg
    for impulse in plan.impulses:
        dv = np.asarray(impulse.dv_rtn_mps, dtype=float)
        dm = delta_mass_kg(float(np.linalg.norm(dv)), mass, isp_s)
        mass += dm
        blocks.append(maneuver_type(_epoch(impulse.epoch_mjd2000), 0.0, min(dm, -1e-12), "RTN",
                                    *(float(x) for x in dv / 1e3)))
    if blocks:
        data.maneuver_parameters = blocks
        data.spacecraft_parameters = ccsds_ndm.ccsds_ndm.SpacecraftParameters(mass=float(mass_kg))
    meta = ccsds_ndm.OpmMetadata(object_name=object_name or situation.protected.name, object_id=object_id,
                                 center_name="EARTH", ref_frame="EME2000", time_system="UTC")
    opm = ccsds_ndm.Opm(header=_header(), segment=ccsds_ndm.OpmSegment(metadata=meta, data=data))
    _write(opm, path)
    return path


def write_oem(path: str | Path, environment: Environment, plan: ManeuverPlan, *, step_s: float = 60.0,
              object_name: str | None = None, object_id: str = "UNKNOWN") -> Path:
    """Write the maneuvered trajectory of the protected object as an OEM (KVN, or XML for ``.xml``),
    sampled every ``step_s`` seconds over the situation plus each burn epoch."""
    import ccsds_ndm

    path = Path(path)
    if not step_s > 0:
        raise SpaceNavError("must be positive", field="step_s", value=step_s)
    situation = environment.situation
    duration = situation.duration_s
    burns = [(i.epoch_mjd2000 - situation.start_mjd2000) * SECONDS_PER_DAY for i in plan.impulses]
    t = np.unique(np.concatenate([np.arange(0.0, duration, step_s), [duration], burns]))
    states = environment.protected_states(plan, t) / 1e3
    epochs = situation.start_mjd2000 + t / SECONDS_PER_DAY
    vectors = [ccsds_ndm.StateVectorAcc(_epoch(e), *map(float, s)) for e, s in zip(epochs, states, strict=True)]
    meta = ccsds_ndm.OemMetadata(object_name=object_name or situation.protected.name, object_id=object_id,
                                 start_time=_epoch(epochs[0]), stop_time=_epoch(epochs[-1]), center_name="EARTH",
                                 ref_frame="EME2000", time_system="UTC")
    oem = ccsds_ndm.Oem(header=_header(), segments=[ccsds_ndm.OemSegment(metadata=meta,
                                                                        data=ccsds_ndm.OemData(state_vectors=vectors))])
    _write(oem, path)
    return path


def _write(message, path: Path) -> None:
    try:
        message.to_file(str(path), _format(path))
    except OSError as err:
        raise SpaceNavError(f"cannot write the file: {err.strerror}", field="path", value=str(path)) from None
