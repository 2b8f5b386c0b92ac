"""Write the re-screening example of docs/operations.md: a CDM and a catalog with a trap.

    python tools/rescreen_example.py OUT_DIR

OUT_DIR/threat.cdm: a conjunction of the real Starlink 44714 (CelesTrak element set of
tests/data/catalog) with a threat planted on it 0.5 day after its element epoch (150 m miss,
60 deg crossing; tests/sgp4_synth.plant), written into the TERRA CDM's layout and covariances.

OUT_DIR/catalog.csv: the real catalog (15,985 objects) plus the threat (NORAD 90001) and a trap
(NORAD 90002, "TRAP B"): an object planted 100 m from the trajectory the plan of
``spacenav cdm threat.cdm --optimize`` (ce-out-of-plane-auto, seed 0, no catalog) flies, 0.03 day
(43 min) after the threat, inside the situation (which ends one orbit after the TCA).
Re-screening that plan against the catalog must find the trap.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.sgp4_synth import cdm_from_states, plant  # noqa: E402

from spacenav.catalog import Catalog, load_catalog, write_omm_csv  # noqa: E402
from spacenav.cli.main import app  # noqa: E402
from spacenav.engine import Environment  # noqa: E402
from spacenav.epochs import julian_date_split  # noqa: E402
from spacenav.io.cdm import read_cdm, situation_from_cdms  # noqa: E402
from spacenav.io.plans import plan_from_json_data  # noqa: E402
from spacenav.propagation.sgp4 import sgp4_eme2000  # noqa: E402
from spacenav.rescreen import ManeuveredSatrec  # noqa: E402

CATALOG = ROOT / "tests" / "data" / "catalog" / "celestrak_active_omm_2026-07-10.csv"
#: RTN position sigmas (m) of each object in the written CDMs (TLE-level, as catalog objects get)
SIGMA_RTN_M = (200.0, 1000.0, 200.0)
TERRA = ROOT / "tests" / "data" / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
PROTECTED, THREAT, TRAP = 44714, 90001, 90002


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("rescreen_example")
    out.mkdir(parents=True, exist_ok=True)
    catalog = load_catalog(CATALOG)
    index = catalog.index_of(PROTECTED)
    protected = catalog.satrecs[index]
    start = float(catalog.epoch_mjd2000[index])
    tca = start + 0.5
    threat, _ = plant(protected, *julian_date_split(tca), 150.0, 60.0, np.random.default_rng(1))
    t = np.array([(tca - start) * 86400.0])
    states = tuple(sgp4_eme2000([s], start, t)[0, 0] / 1e3 for s in (protected, threat))
    cdm = out / "threat.cdm"
    cdm.write_text(cdm_from_states(TERRA.read_text(), tca, start, states, (str(PROTECTED), str(THREAT)),
                                   ("STARLINK-1008", "THREAT A"), SIGMA_RTN_M))

    run = CliRunner().invoke(app, ["cdm", str(cdm), "--optimize", "--json"])
    if run.exit_code != 0:
        raise SystemExit(run.output)
    plan = plan_from_json_data(json.loads(run.stdout)["plan"])
    env = Environment(situation_from_cdms([read_cdm(cdm)]))
    motion = ManeuveredSatrec(protected, env, plan)
    trap, _ = plant(motion, *julian_date_split(tca + 0.03), 100.0, 90.0, np.random.default_rng(7))

    extra = Catalog.from_satrecs([threat, trap], [THREAT, TRAP], ["THREAT A", "TRAP B"])
    full = catalog.concatenate(extra)
    write_omm_csv(full, out / "catalog.csv")
    print(f"wrote {cdm} and {out / 'catalog.csv'} ({len(full)} objects); round-1 plan {plan}")


if __name__ == "__main__":
    main()
