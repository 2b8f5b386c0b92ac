"""A maneuver plan as CCSDS messages (CCSDS 502.0-B-3): OPM with maneuver blocks, OEM trajectory.

    opm_text(environment, plan, mass_kg=1000.0, isp_s=220.0) -> str; write_opm(path, environment, plan, ...)
    oem_text(environment, plan, step_s=60.0) -> str; write_oem(path, environment, plan, ...)

Written with ``ccsds-ndm-py`` in KVN (``.opm``/``.oem``/``.txt``/``.kvn``) or XML (``.xml``).
The OPM carries the protected object's EME2000 state just before the first burn (without burns:
at the protected object's own epoch, e.g. a CDM's TCA) and one maneuver block per impulse:
MAN_EPOCH_IGNITION (UTC), MAN_DURATION 0 (impulsive), MAN_DELTA_MASS from the rocket equation
with the given mass and specific impulse (the library requires a MASS when maneuvers are
present; SpaceNav has no mass model, so both are options with documented defaults), MAN_REF_FRAME
RTN, MAN_DV_1..3 (km/s, R/T/N). The OEM samples the maneuvered trajectory of the protected
object with the situation's propagator (EME2000, km and km/s) from the first burn (without
burns: the situation start) to the situation end.

Both files say in COMMENT lines which model made their states. For two-body motion they give how
far it strays from a J2 propagation of the protected object's own state
(:func:`spacenav.propagation.model_error.two_body_departure_m`): for the TERRA CDM 24 h before
the TCA, about 2,000 km. OBJECT_NAME and OBJECT_ID default to the protected object's name and
NORAD number; the CDM path passes the CDM's OBJECT_NAME and INTERNATIONAL_DESIGNATOR.
"""

from __future__ import annotations

import math
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..engine import Environment
from ..epochs import mjd2000_to_iso
from ..errors import SpaceNavError
from ..model import ManeuverPlan
from ..propagation.model_error import two_body_departure_m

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


def _object_id(environment: Environment, object_id: str | None) -> str:
    norad = environment.situation.protected.norad
    return object_id or (str(norad) if norad is not None else "UNKNOWN")


def first_state_epoch(environment: Environment, plan: ManeuverPlan) -> float:
    """MJD2000 epoch of the OPM's state: the first burn, or without burns the protected object's
    own epoch (the state it was given at) within the situation."""
    situation = environment.situation
    if plan.impulses:
        return min(i.epoch_mjd2000 for i in plan.impulses)
    return min(max(situation.protected.epoch_mjd2000, situation.start_mjd2000), situation.end_mjd2000)


def model_comments(environment: Environment, epochs_mjd2000: np.ndarray) -> list[str]:
    """COMMENT lines naming the model of the protected object's states at ``epochs_mjd2000`` (E,)
    and, for two-body motion, how far it strays there from a J2 propagation of the object's own
    state (the largest departure and where)."""
    situation = environment.situation
    protected = situation.protected
    given_epoch = _epoch(protected.epoch_mjd2000)
    given = f"{protected.name} as given at {given_epoch} UTC"
    model = situation.model
    if model.propagator == "numerical":
        forces = [f"EGM2008 zonal harmonics to degree {model.gravity_degree}" if model.gravity_degree else
                  "a point-mass Earth"]
        if protected.ballistic_coefficient_m2_kg and model.density_model != "none":
            forces.append(f"drag ({model.density_model} atmosphere, Cd A/m {protected.ballistic_coefficient_m2_kg:g} "
                          "m2/kg)")
        if protected.srp_coefficient_m2_kg:
            forces.append(f"solar radiation pressure (Cr A/m {protected.srp_coefficient_m2_kg:g} m2/kg)")
        return [f"States by numerical integration ({', '.join(forces)}) from the state of {given}."]
    if not environment.propagator.protected_two_body:
        return [f"States by the {model.propagator} propagator from the state of {given}."]
    epochs_mjd2000 = np.atleast_1d(np.asarray(epochs_mjd2000, dtype=float))
    own_t = (epochs_mjd2000 - protected.epoch_mjd2000) * SECONDS_PER_DAY
    departure = two_body_departure_m(protected.state_vector(situation.model.mu), own_t, situation.model.mu)
    worst = int(np.argmax(departure))
    where = "at this epoch" if departure.size == 1 else f"at most, at {_epoch(epochs_mjd2000[worst])}"
    return [f"States by two-body motion (no J2, drag or solar pressure) from the state of {given}.",
            f"A J2 propagation of that state differs by {departure[worst] / 1e3:.1f} km {where}.",
            f"Trust these states near {given_epoch} only, or plan with the numerical propagator (J2..J6, drag)."]


def delta_mass_kg(dv_mps: float, mass_kg: float, isp_s: float) -> float:
    """Propellant mass of an impulse (kg, negative as MAN_DELTA_MASS): -m (1 - exp(-dv / (Isp g0)))."""
    return -mass_kg * (1.0 - math.exp(-dv_mps / (isp_s * G0)))


def opm_text(environment: Environment, plan: ManeuverPlan, *, mass_kg: float = 1000.0, isp_s: float = 220.0,
             object_name: str | None = None, object_id: str | None = None, fmt: str = "kvn") -> str:
    """The plan as an OPM, ``fmt`` "kvn" or "xml": the protected object's state at
    :func:`first_state_epoch`, one maneuver block per impulse (the mass decreases burn by burn, each
    MAN_DELTA_MASS from the mass before that burn) and the model's COMMENT lines."""
    import ccsds_ndm

    if not (mass_kg > 0 and isp_s > 0):
        raise SpaceNavError("mass and specific impulse must be positive", field="--mass/--isp",
                            value=[mass_kg, isp_s])
    situation = environment.situation
    epoch = first_state_epoch(environment, plan)
    t = np.array([(epoch - situation.start_mjd2000) * SECONDS_PER_DAY])
    state = environment.protected_states(None, t)[0] / 1e3  # before any burn; m -> km
    vector = ccsds_ndm.StateVector(epoch=_epoch(epoch), x=state[0], y=state[1], z=state[2],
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
    meta = ccsds_ndm.OpmMetadata(object_name=object_name or situation.protected.name,
                                 object_id=_object_id(environment, object_id), center_name="EARTH",
                                 ref_frame="EME2000", time_system="UTC",
                                 comment=model_comments(environment, np.array([epoch])))
    opm = ccsds_ndm.Opm(header=_header(), segment=ccsds_ndm.OpmSegment(metadata=meta, data=data))
    return opm.to_str(_check_format(fmt))


def oem_text(environment: Environment, plan: ManeuverPlan, *, step_s: float = 60.0,
             object_name: str | None = None, object_id: str | None = None, fmt: str = "kvn") -> str:
    """The maneuvered trajectory of the protected object as an OEM, ``fmt`` "kvn" or "xml":
    every ``step_s`` seconds from :func:`first_state_epoch` (without burns: the situation start)
    to the situation end, plus each burn epoch (the post-burn state), with the model's COMMENT lines."""
    import ccsds_ndm

    if not step_s > 0:
        raise SpaceNavError("must be positive", field="step_s", value=step_s)
    situation = environment.situation
    first = (first_state_epoch(environment, plan) - situation.start_mjd2000) * SECONDS_PER_DAY if plan.impulses \
        else 0.0
    duration = situation.duration_s
    burns = [(i.epoch_mjd2000 - situation.start_mjd2000) * SECONDS_PER_DAY for i in plan.impulses]
    t = np.unique(np.concatenate([np.arange(first, duration, step_s), [duration], burns]))
    states = environment.protected_states(plan, t) / 1e3
    epochs = situation.start_mjd2000 + t / SECONDS_PER_DAY
    vectors = [ccsds_ndm.StateVectorAcc(_epoch(e), *map(float, s)) for e, s in zip(epochs, states, strict=True)]
    sampled = epochs[:: max(1, epochs.size // 200)]  # the model's departure, checked at ~200 epochs
    meta = ccsds_ndm.OemMetadata(object_name=object_name or situation.protected.name,
                                 object_id=_object_id(environment, object_id), start_time=_epoch(epochs[0]),
                                 stop_time=_epoch(epochs[-1]), center_name="EARTH", ref_frame="EME2000",
                                 time_system="UTC",
                                 comment=model_comments(environment, np.append(sampled, epochs[-1])))
    oem = ccsds_ndm.Oem(header=_header(), segments=[ccsds_ndm.OemSegment(metadata=meta,
                                                                        data=ccsds_ndm.OemData(state_vectors=vectors))])
    return oem.to_str(_check_format(fmt))


def write_opm(path: str | Path, environment: Environment, plan: ManeuverPlan, **options) -> Path:
    """:func:`opm_text` written to ``path`` (XML for ``.xml``, else KVN); returns the path."""
    path = Path(path)
    return _write(opm_text(environment, plan, fmt=_format(path), **options), path)


def write_oem(path: str | Path, environment: Environment, plan: ManeuverPlan, **options) -> Path:
    """:func:`oem_text` written to ``path`` (XML for ``.xml``, else KVN); returns the path."""
    path = Path(path)
    return _write(oem_text(environment, plan, fmt=_format(path), **options), path)


def _check_format(fmt: str) -> str:
    if fmt not in ("kvn", "xml"):
        raise SpaceNavError("must be 'kvn' or 'xml'", field="fmt", value=fmt)
    return fmt


def _write(text: str, path: Path) -> Path:
    try:
        path.write_text(text)
    except OSError as err:
        raise SpaceNavError(f"cannot write the file: {err.strerror}", field="path", value=str(path)) from None
    return path
