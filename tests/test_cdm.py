"""CCSDS CDM input: the seven reference CDMs, their known Pc, bad messages, situations from CDMs.

Expected values come from tests/data/cdm/SOURCES.md (CARA's spreadsheet and CDMs, Orekit's tests).
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from spacenav.cli.main import app
from spacenav.engine import Environment
from spacenav.errors import FormatError, ScenarioError
from spacenav.io.cdm import CdmWarning, assess, loads_cdm, parse_cdm, read_cdm, situation_from_cdms

DATA = Path(__file__).parent / "data" / "cdm"
TERRA = DATA / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
WORLDVIEW = DATA / "cara_000035946_conj_000030648_20221210_140311_20221206_003234.cdm"
ALFANO = DATA / "cara_AlfanoTestCase01.cdm"
OMITRON08 = DATA / "cara_OmitronTestCase_Test08_3DNc.cdm"
ION = DATA / "orekit_ION_SCV8_vs_STARLINK_1233.txt"
EXAMPLE1 = DATA / "orekit_CDMExample1.txt"
EXAMPLE2 = DATA / "orekit_CDMExample2.txt"
ALL = (TERRA, WORLDVIEW, ALFANO, OMITRON08, ION, EXAMPLE1, EXAMPLE2)


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CdmWarning)
        return read_cdm(path)


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.name[:30])
def test_every_reference_cdm_parses(path):
    c = _read(path)
    assert c.primary.designator and c.secondary.designator
    assert c.miss_distance_m >= 0
    # the miss distance written in the CDM is the distance between the two states (to its rounding)
    assert np.linalg.norm(c.secondary.r_eci_m - c.primary.r_eci_m) == pytest.approx(c.miss_distance_m, abs=1.0)
    for obj in (c.primary, c.secondary):
        assert obj.covariance_eci.shape == (6, 6)
        cov = obj.covariance_eci
        np.testing.assert_allclose(cov, cov.T, atol=1e-9 * np.abs(cov).max())


def test_terra_pc_matches_the_cdm_and_caras_spreadsheet():
    a = assess(_read(TERRA))
    assert a.hbr_m == 15.0 and a.hbr_source == "COMMENT HBR"
    assert a.pc == pytest.approx(2.117e-2, rel=5e-4)  # the CDM's COLLISION_PROBABILITY (4 digits)
    assert a.pc == pytest.approx(0.021173811560368256, rel=1e-6)  # CARA Pc2D
    assert a.valid_2d


def test_ion_vs_starlink_itrf_matches_orekit():
    # Orekit's test (Laas 2015 with radii 5 + 5 m, its ITRF frames) gives 0.0034965176443840897; the CDM
    # says 0.004450713 because CSpOC integrates the Gaussian over the square circumscribing the hard-body
    # disc (Orekit's test notes): that is ~4/pi = 1.27 times the disc's probability for a small disc, and
    # 0.004450713 / 0.0034965 = 1.273. Our ITRF -> EME2000 conversion (no EOP) rotates both objects alike,
    # so the relative geometry, and the Pc, are exact; the RTN frames use v + w x r (docs/design.md, Frames).
    c = _read(ION)
    assert c.primary.ref_frame == "ITRF"
    a = assess(c)
    assert a.hbr_m == 10.0 and "Exclusion Volume Radius" in a.hbr_source
    assert a.pc == pytest.approx(0.0034965176443840897, rel=1e-6)
    assert c.cdm_pc / a.pc == pytest.approx(4 / np.pi, rel=0.01)


def test_alfano_case_1_as_a_cdm():
    c = _read(ALFANO)
    assert c.warnings  # NaN optional keywords dropped, [m] on relative velocities (not used) reported
    a = assess(c)
    assert a.pc == pytest.approx(0.146749549, abs=1e-6)  # Orekit's AbsTol; the CDM rounds the states
    assert not a.valid_2d  # a slow GEO encounter: the 2D Pc is flagged


def test_slow_encounters_are_flagged_and_fast_ones_not():
    assert not assess(_read(WORLDVIEW)).valid_2d
    omitron = assess(_read(OMITRON08), hbr_m=20.0)  # no HBR comment: CARA runs it with 20 m
    assert omitron.hbr_source == "--hbr"
    assert omitron.pc == pytest.approx(2.2660816e-20, rel=1e-3)
    assert not omitron.valid_2d
    assert assess(_read(TERRA)).valid_2d and assess(_read(ION)).valid_2d


def test_worldview_pc_matches_the_cdm():
    a = assess(_read(WORLDVIEW))
    assert a.pc == pytest.approx(4.454537276414265e-23, rel=1e-5)


def test_hbr_order_comment_then_given_then_area():
    example2 = _read(EXAMPLE2)  # no HBR comment, AREA_PC 5.2 and 0.9 m^2
    assert example2.hbr_m(7.0) == (7.0, "--hbr")
    hbr, source = example2.hbr_m(None)
    assert source == "AREA_PC of both objects"
    assert hbr == pytest.approx(np.sqrt(5.2 / np.pi) + np.sqrt(0.9 / np.pi))
    assert _read(TERRA).hbr_m(7.0) == (15.0, "COMMENT HBR")  # the CDM's own HBR comes first
    with pytest.raises(ScenarioError, match="hard-body radius"):
        assess(_read(EXAMPLE1))  # minimal example: no comment, no AREA_PC


def test_xml_cdm_gives_the_same_numbers():
    import ccsds_ndm

    xml = ccsds_ndm.Cdm.from_str(TERRA.read_text()).to_str("xml")
    assert xml.lstrip().startswith("<")
    a_xml, a_kvn = assess(parse_cdm(xml, "terra.xml")), assess(_read(TERRA))
    assert a_xml.pc == pytest.approx(a_kvn.pc, rel=1e-12)
    assert a_xml.hbr_m == 15.0


# ----------------------------------------------------------------------------- bad messages

def _bad(text: str, tmp_path: Path, name: str = "bad.cdm") -> str:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(FormatError) as err:
        read_cdm(path)
    message = str(err.value)
    assert str(path) in message
    return message


def test_truncated_cdm_names_the_file_and_the_missing_keyword(tmp_path):
    lines = TERRA.read_text().splitlines()
    message = _bad("\n".join(lines[: len(lines) - 20]) + "\n", tmp_path)
    assert "Missing required field" in message and "C" in message


def test_missing_mandatory_keyword(tmp_path):
    text = re.sub(r"^TCA\s*=.*$", "", TERRA.read_text(), count=1, flags=re.MULTILINE)
    assert "TCA" in _bad(text, tmp_path)


def test_wrong_unit_on_a_used_value(tmp_path):
    text = TERRA.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("X_DOT"))
    message = _bad(text.replace(line, line.replace("[km/s]", "[km]"), 1), tmp_path)
    assert "X_DOT" in message and "[km]" in message and "[km/s]" in message and "line" in message


def test_garbage_number_names_the_line(tmp_path):
    text = TERRA.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("X "))
    message = _bad(text.replace(line, "X = abc [km]", 1), tmp_path)
    assert "line" in message


def test_not_positive_semidefinite_covariance(tmp_path):
    text = TERRA.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("CT_R"))
    value = float(line.split("=")[1].split("[")[0])
    cr_r = float(next(ln for ln in text.splitlines() if ln.startswith("CR_R")).split("=")[1].split("[")[0])
    ct_t = float(next(ln for ln in text.splitlines() if ln.startswith("CT_T")).split("=")[1].split("[")[0])
    bad = line.replace(line.split("=")[1].split("[")[0].strip(), f"{10 * np.sqrt(cr_r * ct_t) + abs(value):.6e}")
    message = _bad(text.replace(line, bad, 1), tmp_path)
    assert "positive semi-definite" in message and "OBJECT1" in message


def test_not_a_cdm_at_all(tmp_path):
    assert "not a valid CDM" in _bad("hello\n", tmp_path)


def test_cli_reports_good_files_and_errors_with_status_1(tmp_path):
    bad = tmp_path / "truncated.cdm"
    bad.write_text("\n".join(TERRA.read_text().splitlines()[:30]) + "\n")
    result = CliRunner().invoke(app, ["cdm", str(TERRA), str(bad), str(ION), "--json"])
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert [c["object"] for c in data["conjunctions"]] == ["IRIDIUM 33 DEB (37558)", "STARLINK-1233 (45214)"]
    assert set(data["conjunctions"][0]) >= {"file", "primary", "object", "tca_utc", "miss_distance_m",
                                            "relative_speed_mps", "hbr_m", "pc", "cdm_pc"}
    assert data["conjunctions"][0]["pc"] == pytest.approx(0.021173811560368256, rel=1e-6)
    assert len(data["errors"]) == 1 and data["errors"][0]["file"] == str(bad)
    assert str(bad) in data["errors"][0]["message"]


def test_cli_table_output():
    result = CliRunner().invoke(app, ["cdm", str(TERRA), str(ION)])
    assert result.exit_code == 0, result.output
    assert "0.02117" in result.stdout and "0.003497" in result.stdout and "0.004451" in result.stdout


# ----------------------------------------------------------------------------- situations

def _variant(text: str, *, designator: str | None = None, name: str | None = None, tca: str | None = None,
             creation: str | None = None, primary: str | None = None) -> str:
    """The TERRA CDM with some keywords changed (a synthetic series of CDMs of one primary)."""
    if tca:
        text = re.sub(r"^TCA\s*=.*$", f"TCA = {tca}", text, count=1, flags=re.MULTILINE)
    if creation:
        text = re.sub(r"^CREATION_DATE\s*=.*$", f"CREATION_DATE = {creation}", text, count=1, flags=re.MULTILINE)
    designators = list(re.finditer(r"^OBJECT_DESIGNATOR\s*=.*$", text, flags=re.MULTILINE))
    if designator:
        d = designators[1]
        text = text[: d.start()] + f"OBJECT_DESIGNATOR = {designator}" + text[d.end():]
    if primary:
        d = designators[0]
        text = text[: d.start()] + f"OBJECT_DESIGNATOR = {primary}" + text[d.end():]
    if name:
        names = list(re.finditer(r"^OBJECT_NAME\s*=.*$", text, flags=re.MULTILINE))
        text = text[: names[1].start()] + f"OBJECT_NAME = {name}" + text[names[1].end():]
    return text


def test_situation_from_several_cdms_reproduces_each_conjunction():
    text = TERRA.read_text()
    single = assess(_read(TERRA))
    cdms = [
        parse_cdm(text, "a.cdm"),
        parse_cdm(_variant(text, designator="90001", name="DEB A", tca="2021-03-24T21:40:00.000"), "b.cdm"),
        # two CDMs of one secondary: the newer one (later creation date, other TCA) is used
        parse_cdm(_variant(text, designator="90002", name="DEB B", tca="2021-03-25T02:00:00.000",
                           creation="2021-03-22T00:00:00.000"), "c-old.cdm"),
        parse_cdm(_variant(text, designator="90002", name="DEB B", tca="2021-03-25T03:30:00.000",
                           creation="2021-03-23T20:00:00.000"), "c-new.cdm"),
    ]
    situation = situation_from_cdms(cdms, lead_days=0.5)
    assert [o.name for o in situation.objects] == ["IRIDIUM 33 DEB (37558)", "DEB A (90001)", "DEB B (90002)"]
    assert situation.start_mjd2000 == pytest.approx(cdms[0].tca_mjd2000 - 0.5)
    outcome = Environment(situation).evaluate(None)[0]
    by_object = {}
    for conj in outcome.conjunctions:
        by_object.setdefault(conj.object, []).append(conj)
    for name, tca in (("IRIDIUM 33 DEB (37558)", cdms[0].tca_mjd2000), ("DEB A (90001)", cdms[1].tca_mjd2000),
                      ("DEB B (90002)", cdms[3].tca_mjd2000)):
        conj = min(by_object[name], key=lambda c: abs(c.tca_mjd2000 - tca))
        assert abs(conj.tca_mjd2000 - tca) * 86400 < 1e-3  # TCA kept to 1 ms
        assert conj.miss_distance_m == pytest.approx(107.5, abs=0.5)
        assert conj.pc == pytest.approx(single.pc, rel=1e-4)


def test_situation_needs_one_primary():
    text = TERRA.read_text()
    cdms = [parse_cdm(text, "a.cdm"), parse_cdm(_variant(text, primary="12345", designator="90001"), "other.cdm")]
    with pytest.raises(ScenarioError, match="same primary") as err:
        situation_from_cdms(cdms)
    assert "other.cdm" in str(err.value) and "12345" in str(err.value)


# ----------------------------------------------------------------------------- plans out

def test_cdm_optimize_writes_opm_and_oem_that_read_back(tmp_path):
    import ccsds_ndm

    opm, oem = tmp_path / "plan.opm", tmp_path / "trajectory.oem"
    result = CliRunner().invoke(app, ["cdm", str(TERRA), "--optimize", "--earliest", "2021-03-24T06:00:00",
                                      "--opm", str(opm), "--oem", str(oem), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["outcome_without_maneuver"]["total_pc"] == pytest.approx(0.021173811560368256, rel=1e-5)
    assert data["outcome"]["total_pc"] < 1e-4
    (burn,) = data["plan"]
    tca = _read(TERRA).tca_mjd2000
    earliest = 7753.25  # 2021-03-24T06:00:00 in MJD2000
    assert earliest <= burn["epoch_mjd2000"] < tca  # after the earliest execution time, before the TCA

    message = ccsds_ndm.from_file(str(opm))
    (man,) = message.segment.data.maneuver_parameters
    np.testing.assert_allclose([man.man_dv_1, man.man_dv_2, man.man_dv_3], np.array(burn["dv_rtn_mps"]) / 1e3,
                               rtol=1e-12)
    assert str(man.man_ref_frame).split(".")[-1] == "RTN" and man.man_duration == 0
    dv = np.linalg.norm(burn["dv_rtn_mps"])
    assert man.man_delta_mass == pytest.approx(-1000.0 * (1 - np.exp(-dv / (220.0 * 9.80665))), rel=1e-12)

    trajectory = ccsds_ndm.from_file(str(oem)).segments[0].data
    states = np.asarray(trajectory.state_vector_numpy) * 1e3
    assert states.shape[1] == 6 and len(states) > 100
    # the OEM is the maneuvered trajectory from the burn on (the post-burn orbit), sampled every 60 s
    # (km -> m, microsecond epochs)
    from spacenav.engine import Environment
    from spacenav.epochs import iso_to_mjd2000
    from spacenav.io.cdm import situation_from_cdms
    from spacenav.io.plans import plan_from_json_data

    situation = situation_from_cdms([_read(TERRA)])
    env = Environment(situation)
    plan = plan_from_json_data(data["plan"])
    epochs = np.array([iso_to_mjd2000(str(e)) for e in trajectory.state_vector_epochs])
    expected = env.protected_states(plan, (epochs - situation.start_mjd2000) * 86400.0)
    at_burn = np.abs(epochs - burn["epoch_mjd2000"]) * 86400.0 < 1e-3  # written post-burn; read back 1 us early
    assert at_burn.sum() == 1
    # epochs are written to the microsecond: 7.5 km/s x 0.5 us <= 4 mm
    np.testing.assert_allclose(states[~at_burn], expected[~at_burn], rtol=0, atol=1e-2)
    after = epochs > burn["epoch_mjd2000"]
    unmaneuvered = env.protected_states(None, (epochs - situation.start_mjd2000) * 86400.0)
    assert np.all(np.linalg.norm(states[~after, :3] - unmaneuvered[~after, :3], axis=1) < 1e-2)
    assert np.linalg.norm(states[after][-1, :3] - unmaneuvered[after][-1, :3]) > 100.0  # the burn moved it


def test_opm_and_oem_state_their_model_its_error_and_the_cdm_names(tmp_path):
    """Issue 14, item 3: the OPM's state is the one just before the first burn (not 24 h back at the
    situation start), the OEM starts there, both carry the CDM's OBJECT_NAME and INTERNATIONAL_DESIGNATOR
    and say in COMMENT lines that the states are two-body motion and how far J2 moves them."""
    import ccsds_ndm

    from spacenav.engine import Environment
    from spacenav.epochs import iso_to_mjd2000
    from spacenav.io.ccsds_plan import opm_text
    from spacenav.io.cdm import situation_from_cdms
    from spacenav.model import ManeuverPlan
    from spacenav.propagation.model_error import two_body_departure_m

    terra = _read(TERRA).primary
    opm, oem = tmp_path / "plan.opm", tmp_path / "trajectory.oem"
    result = CliRunner().invoke(app, ["cdm", str(TERRA), "--optimize", "--earliest", "2021-03-24T12:00:00",
                                      "--opm", str(opm), "--oem", str(oem), "--json"])
    assert result.exit_code == 0, result.output
    (burn,) = json.loads(result.stdout)["plan"]
    message = ccsds_ndm.from_file(str(opm)).segment
    trajectory = ccsds_ndm.from_file(str(oem)).segments[0]
    for meta in (message.metadata, trajectory.metadata):
        assert (meta.object_name, meta.object_id) == ("TERRA", "1999-068A")
    state_epoch = iso_to_mjd2000(str(message.data.state_vector.epoch))
    assert abs(state_epoch - burn["epoch_mjd2000"]) * 86400.0 < 1e-3
    assert abs(iso_to_mjd2000(str(trajectory.metadata.start_time)) - burn["epoch_mjd2000"]) * 86400.0 < 1e-3

    env = Environment(situation_from_cdms([_read(TERRA)]))
    t = (state_epoch - env.situation.start_mjd2000) * 86400.0
    before_burn = env.protected_states(ManeuverPlan(()), np.array([t]))[0]
    np.testing.assert_allclose(_opm_state_m(message), before_burn, rtol=0, atol=1e-2)

    comments = " ".join(message.metadata.comment)
    assert "two-body motion" in comments and "2021-03-24T15:10:47" in comments  # the model and the CDM's TCA
    since_tca_s = np.array([(state_epoch - _read(TERRA).tca_mjd2000) * 86400.0])
    expected_km = two_body_departure_m(np.concatenate([terra.r_eci_m, terra.v_eci_mps]), since_tca_s,
                                       env.situation.model.mu)[0] / 1e3
    assert f"differs by {expected_km:.1f} km" in comments
    assert 1.0 < expected_km < 1000.0  # the burn 3 h before TCA: J2 has moved TERRA kilometres already

    # without burns the OPM state is the CDM's own (the TCA state), which no model has moved
    bare = ccsds_ndm.Opm.from_str(opm_text(env, ManeuverPlan(()))).segment
    np.testing.assert_allclose(_opm_state_m(bare), np.concatenate([terra.r_eci_m, terra.v_eci_mps]), rtol=0,
                               atol=1e-3)
    assert "differs by 0.0 km" in " ".join(bare.metadata.comment)


def _opm_state_m(segment) -> np.ndarray:
    v = segment.data.state_vector
    return np.array([v.x, v.y, v.z, v.x_dot, v.y_dot, v.z_dot]) * 1e3


def test_two_body_departure_from_j2_for_the_terra_cdm():
    """The J2 check the OPM/OEM comments quote, against outside facts: TERRA is sun-synchronous (its
    node advances 360 deg / 365.2422 d = 0.9856 deg/day) and the issue measured ~2,000 km between
    two-body motion and a J2 propagation 24 h before the TCA."""
    from spacenav.constants import MU_EARTH
    from spacenav.core import kepler
    from spacenav.propagation.model_error import j2_states, two_body_departure_m

    terra = _read(TERRA).primary
    state = np.concatenate([terra.r_eci_m, terra.v_eci_mps])
    days = np.array([-2.0, 0.0, 2.0])
    flown = j2_states(state, days * 86400.0, MU_EARTH)
    raan = np.degrees(kepler.rv_to_elements(flown[:, :3], flown[:, 3:], MU_EARTH)[:, 3])
    assert (raan[2] - raan[0]) / 4.0 == pytest.approx(360.0 / 365.2422, rel=0.02)
    np.testing.assert_allclose(flown[1], state, rtol=0, atol=1e-9)  # t = 0 is the state itself
    departure_km = two_body_departure_m(state, np.array([-86400.0, 0.0]), MU_EARTH) / 1e3
    assert 1500.0 < departure_km[0] < 2500.0 and departure_km[1] < 1e-6


def test_opm_in_xml_reads_back():
    import tempfile

    import ccsds_ndm

    from spacenav.engine import Environment
    from spacenav.io.ccsds_plan import write_opm
    from spacenav.io.cdm import situation_from_cdms
    from spacenav.model import Impulse, ManeuverPlan

    env = Environment(situation_from_cdms([_read(TERRA)]))
    plan = ManeuverPlan((Impulse(env.situation.start_mjd2000 + 0.1, (0.01, -0.02, 0.03)),
                         Impulse(env.situation.start_mjd2000 + 0.2, (0.0, 0.05, 0.0))))
    with tempfile.TemporaryDirectory() as tmp:
        path = write_opm(Path(tmp) / "plan.xml", env, plan, mass_kg=500.0, isp_s=300.0)
        assert path.read_text().lstrip().startswith("<")
        blocks = ccsds_ndm.from_file(str(path)).segment.data.maneuver_parameters
    assert len(blocks) == 2
    np.testing.assert_allclose([blocks[1].man_dv_1, blocks[1].man_dv_2, blocks[1].man_dv_3], [0.0, 5e-5, 0.0])
    assert blocks[0].man_delta_mass < 0 and blocks[1].man_delta_mass < 0


def test_cdm_optimize_rejects_an_earliest_epoch_after_the_tca():
    result = CliRunner().invoke(app, ["cdm", str(TERRA), "--optimize", "--earliest", "2021-03-25T00:00:00"])
    assert result.exit_code == 2
    assert "--earliest" in result.stderr and "2021-03-25T00:00:00" in result.stderr


def test_slow_encounters_with_the_3d_method_match_caras_nc3d():
    # SOURCES.md: CARA's Nc3D 1.521114715408984e-4 (WORLDVIEW 2) and Pc3D_Hall 1.9271201e-05 (Omitron 08,
    # HBR 20 m), RelTol 1e-3; our residual (~8e-4) is CARA's trapezoid time integration (collision-probability.md)
    result = CliRunner().invoke(app, ["cdm", str(WORLDVIEW), str(OMITRON08), "--method", "nc3d", "--hbr", "20",
                                      "--json"])
    assert result.exit_code == 0, result.output
    worldview, omitron = json.loads(result.stdout)["conjunctions"]
    assert worldview["pc"] == pytest.approx(1.521114715408984e-4, rel=1e-3)
    assert omitron["pc"] == pytest.approx(1.9271201e-05, rel=1e-3)
    assert not worldview["pc_2d_valid"] and not omitron["pc_2d_valid"]


def test_cdm_json_has_the_danger_flag_and_flags_a_pc_far_from_the_cdms():
    """CDMExample2's HBR comes from AREA_PC; the originator's Pc (4.835e-05) is 3.5e4 times ours: the
    JSON and the warning say so and name the likely cause. TERRA agrees with its CDM (no flag)."""
    result = CliRunner().invoke(app, ["cdm", str(TERRA), str(EXAMPLE2), "--json", "--pc-max", "1e-3"])
    assert result.exit_code == 0, result.output
    terra, example2 = json.loads(result.stdout)["conjunctions"]
    assert terra["pc_disagreement"] is None and terra["pc_ratio_to_cdm"] == pytest.approx(1.0, abs=1e-3)
    assert terra["dangerous"] and terra["pc_threshold"] == 1e-3
    assert terra["tca_mjd2000"] == pytest.approx(_read(TERRA).tca_mjd2000, abs=1e-9)
    assert example2["hbr_source"].startswith("AREA_PC") and not example2["dangerous"]
    assert example2["pc_ratio_to_cdm"] > 2.0 and "AREA_PC" in example2["pc_disagreement"]
    text = CliRunner().invoke(app, ["cdm", str(TERRA), str(EXAMPLE2)])
    assert "AREA_PC" in text.stderr and "differ by a factor" in text.stderr
    assert "differ by" not in text.stderr.split("orekit_CDMExample2")[0]  # nothing about TERRA


# ----------------------------------------------------------------------------- hostile CDMs (issue 15)

def _set(text: str, key: str, value: str, occurrence: int = 1, unit: str | None = None) -> str:
    """The CDM text with the ``occurrence``-th ``key = ...`` line's value replaced (keeping its unit)."""
    lines = text.splitlines()
    seen = 0
    for k, line in enumerate(lines):
        if re.match(rf"^{key}\s*=", line):
            seen += 1
            if seen == occurrence:
                old_unit = re.search(r"\[([^\]]*)\]\s*$", line)
                shown = unit if unit is not None else (old_unit.group(1) if old_unit else None)
                lines[k] = f"{key} = {value}" + (f" [{shown}]" if shown else "")
                return "\n".join(lines) + "\n"
    raise AssertionError(f"no {key} in the CDM")


@pytest.mark.parametrize(("key", "value", "occurrence", "words"), [
    ("TCA", "1800-01-01T00:00:00.000", 1, "1957-01-01"),
    ("TCA", "3000-01-01T00:00:00.000", 1, "2100-01-01"),
    ("RELATIVE_SPEED", "-11073.0", 1, "relative speed"),
    ("MISS_DISTANCE", "1" + "0" * 5000, 1, "finite"),
    ("CNDOT_NDOT", "1e308", 1, "variance must be at most"),
    ("CTDOT_R", "1e308", 2, "larger than its variances allow"),
    ("X", "1.0e6", 1, "|r| must be"),
    ("X_DOT", "300.0", 2, "|v| must be"),
], ids=["tca-1800", "tca-3000", "negative-speed", "huge-miss", "huge-velocity-variance", "huge-cross-term",
        "inside-the-earth", "faster-than-escape"])
def test_values_outside_the_accepted_ranges_are_errors(tmp_path, key, value, occurrence, words):
    message = _bad(_set(TERRA.read_text(), key, value, occurrence), tmp_path)
    where = "covariance" if key.startswith("C") and key != "CNDOT" else key.split("_")[0]
    assert words in message and where in message and "\n" not in message


def test_an_hbr_comment_of_1e308_is_an_error_and_a_huge_hbr_option_too(tmp_path):
    text = re.sub(r"HBR\s*=\s*[0-9.]+", "HBR = 1e308", TERRA.read_text(), count=1)
    assert "the radius must be between 0 and 1000 m" in _bad(text, tmp_path)
    result = CliRunner().invoke(app, ["cdm", str(EXAMPLE1), "--hbr", "1e308", "--json"])
    assert result.exit_code == 1 and "--hbr" in json.loads(result.stdout)["errors"][0]["message"]


def test_zero_relative_velocity_is_an_error_not_a_nan_pc(tmp_path):
    """The secondary's state equal to the primary's: no encounter (before: Pc NaN in --json)."""
    text = TERRA.read_text()
    primary = {k: re.findall(rf"^{k}\s*=\s*([-+0-9.eE]+)", text, flags=re.MULTILINE)[0]
               for k in ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")}
    for key, value in primary.items():
        text = _set(text, key, value, 2)
    message = _bad(text, tmp_path)
    assert "same velocity" in message and "OBJECT2" in message


def test_a_partial_drag_covariance_row_does_not_panic(tmp_path):
    """ccsds-ndm-py panics (pyo3 PanicException, a BaseException) on the whole-matrix accessor when
    only part of the optional drag rows is given; the reader reads the 6x6 element by element."""
    lines = TERRA.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("CNDOT_NDOT"))
    path = tmp_path / "partial_drag.cdm"
    path.write_text("\n".join([*lines[: k + 1], "CDRG_R = 1.0", *lines[k + 1:]]) + "\n")
    c = _read(path)
    np.testing.assert_array_equal(c.primary.covariance_rtn, _read(TERRA).primary.covariance_rtn)


def test_json_is_strict_when_the_cdm_has_no_relative_speed():
    """RELATIVE_SPEED is optional in CDM 1.0 (Orekit's CDMExample1 has none): null, never NaN."""
    result = CliRunner().invoke(app, ["cdm", str(EXAMPLE1), "--hbr", "5", "--json"])
    assert result.exit_code == 0
    strict = json.loads(result.stdout, parse_constant=lambda name: pytest.fail(f"{name} in the JSON"))
    assert strict["conjunctions"][0]["relative_speed_mps"] is None


def test_xml_cdms_get_the_unit_and_nan_checks_of_kvn(tmp_path):
    """XML CDM (ccsds-ndm-py writes TERRA as XML): MISS_DISTANCE NaN or in km is an error, as in KVN."""
    import ccsds_ndm

    xml = ccsds_ndm.Cdm.from_str(TERRA.read_text()).to_str("xml")
    good = tmp_path / "terra.xml"
    good.write_text(xml)
    assert _read(good).miss_distance_m == pytest.approx(108.0)
    nan = re.sub(r"(<MISS_DISTANCE[^>]*>)[^<]*<", r"\1NaN<", xml, count=1)
    assert "MISS_DISTANCE is NaN" in _bad(nan, tmp_path, "nan.xml")
    km = re.sub(r"<MISS_DISTANCE[^>]*>", '<MISS_DISTANCE units="km">', xml, count=1)
    assert "MISS_DISTANCE is in [km]" in _bad(km, tmp_path, "km.xml")


@pytest.mark.parametrize("kind", ["kvn", "xml"])
def test_loads_cdm_is_read_cdm_of_the_text(tmp_path, kind):
    """The text form of the CDM reader (parse_cdm is its earlier name) gives what the path form gives,
    and its messages name the source it is given."""
    import ccsds_ndm

    text = TERRA.read_text() if kind == "kvn" else ccsds_ndm.Cdm.from_str(TERRA.read_text()).to_str("xml")
    path = tmp_path / f"terra.{'cdm' if kind == 'kvn' else 'xml'}"
    path.write_text(text)
    from_path, from_text = _read(path), loads_cdm(text, str(path))
    assert from_text.file == from_path.file == str(path)
    assert assess(from_text).to_json_dict() == assess(from_path).to_json_dict()
    for a, b in ((from_text.primary, from_path.primary), (from_text.secondary, from_path.secondary)):
        np.testing.assert_array_equal(a.r_eci_m, b.r_eci_m)
        np.testing.assert_array_equal(a.covariance_eci, b.covariance_eci)
    assert loads_cdm(text, "mine.cdm").file == "mine.cdm"
    assert parse_cdm is loads_cdm
    lines = text.splitlines()
    with pytest.raises(FormatError) as err:
        loads_cdm("\n".join(lines[: len(lines) - 20]) + "\n", "mine.cdm")
    assert str(err.value).startswith("mine.cdm")
    km = re.sub(r"^(MISS_DISTANCE\s*=\s*\S+)\s*\[m\]", r"\1 [km]", TERRA.read_text(), count=1, flags=re.MULTILINE)
    with pytest.raises(FormatError, match=r"^mine\.cdm, field 'MISS_DISTANCE'"):
        loads_cdm(km, "mine.cdm")


def test_a_cdm_situation_with_the_numerical_propagator_keeps_the_cdms_geometry():
    """With J2..J6 and drag (the CDMs' CD_AREA_OVER_MASS) the situation still meets the secondary at the
    CDM's TCA with its miss distance and Pc: each object is integrated from its own TCA state."""
    from spacenav.engine import Environment
    from spacenav.io.cdm import assess, read_cdm, situation_from_cdms

    terra = read_cdm(TERRA)
    sit = situation_from_cdms([terra], propagator="numerical")
    assert sit.model.propagator == "numerical"
    assert sit.protected.ballistic_coefficient_m2_kg == terra.primary.cd_area_over_mass_m2_kg == 0.023827
    assert sit.objects[0].ballistic_coefficient_m2_kg == terra.secondary.cd_area_over_mass_m2_kg
    (tca,) = [c for c in Environment(sit).evaluate(None)[0].conjunctions if c.kind == "tca"]
    assert abs(tca.tca_mjd2000 - terra.tca_mjd2000) * 86400.0 < 1e-3
    assert tca.miss_distance_m == pytest.approx(np.linalg.norm(terra.secondary.r_eci_m - terra.primary.r_eci_m),
                                                abs=0.01)
    assert tca.pc == pytest.approx(assess(terra).pc, rel=1e-6)


def test_cdm_optimize_with_the_numerical_propagator():
    """`spacenav cdm --optimize --propagator numerical` plans in the numerical situation and mitigates it;
    an unknown propagator is a usage error naming the option."""
    import json

    res = CliRunner().invoke(app, ["cdm", str(TERRA), "--optimize", "--propagator", "numerical", "--json",
                                   "--earliest", "2021-03-24T06:00:00"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["verdict"]["status"] == "mitigated" and data["plan"]
    assert data["outcome_without_maneuver"]["total_pc"] == pytest.approx(data["conjunctions"][0]["pc"], rel=1e-6)
    bad = CliRunner().invoke(app, ["cdm", str(TERRA), "--propagator", "sgp5"])
    assert bad.exit_code == 2 and "--propagator" in bad.output and "sgp5" in bad.output


def test_cdm_optimize_with_an_execution_error_plans_for_the_wider_covariance():
    """cdm --optimize --execution-error: the plan's Pc includes the burn's execution error (the same
    plan simulated without it has a smaller Pc), and the plan still mitigates."""
    from spacenav.engine import Environment
    from spacenav.io.cdm import situation_from_cdms
    from spacenav.io.plans import plan_from_json_data

    result = CliRunner().invoke(app, ["cdm", str(TERRA), "--optimize", "--earliest", "2021-03-24T06:00:00",
                                      "--execution-error", "5,2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["outcome"]["total_pc"] < 1e-4
    situation = situation_from_cdms([_read(TERRA)], earliest_mjd2000=7753.25)
    plan = plan_from_json_data(data["plan"])
    exact = Environment(situation).evaluate([plan])[0].total_pc
    assert exact < data["outcome"]["total_pc"]


def test_cdm_optimize_in_nrlmsise00():
    """cdm --optimize --propagator numerical --density-model nrlmsise00: the situation's atmosphere is
    NRLMSISE-00 (the space weather of 2021-03-24) and the OPM says so; still the CDM's geometry at TCA;
    an unknown model is a usage error naming the option."""
    from spacenav.io.cdm import situation_from_cdms

    res = CliRunner().invoke(app, ["cdm", str(TERRA), "--optimize", "--propagator", "numerical", "--density-model",
                                   "nrlmsise00", "--json", "--earliest", "2021-03-24T06:00:00"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["verdict"]["status"] == "mitigated" and data["plan"]
    assert data["outcome_without_maneuver"]["total_pc"] == pytest.approx(data["conjunctions"][0]["pc"], rel=1e-6)
    situation = situation_from_cdms([_read(TERRA)], propagator="numerical", density_model="nrlmsise00")
    assert situation.model.density_model == "nrlmsise00"
    bad = CliRunner().invoke(app, ["cdm", str(TERRA), "--density-model", "msis"])
    assert bad.exit_code != 0 and "--density-model" in bad.output and "Traceback" not in bad.output
