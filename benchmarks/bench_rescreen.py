"""SGP4 situations and re-screening against the real catalog: wall times (docs/performance.md).

    python benchmarks/bench_rescreen.py [--protected 44714] [--agent ce-out-of-plane-auto] [--repeat 3]

1. Engine cost with the "sgp4" propagator: the situation ``spacenav screen --out`` writes for the
   protected Starlink against the whole real catalog (tests/data/catalog, 15,985 objects, one day,
   10 km), evaluated in batches of 96 random one-burn plans; the same situation with the
   "kepler" propagator beside it. Microseconds per plan, best of ``--repeat``.
2. From 5 CDMs to a re-screened OPM plan: five threats planted on the protected object
   (tests/sgp4_synth.plant, TCAs 0.3-0.9 day after the element epoch, misses 100-300 m) written
   as CDMs (the TERRA CDM's covariances), the catalog = the real one plus the five; times for
   reading the CDMs, building the situation, optimizing with re-screening
   (spacenav.rescreen.optimize_rescreened: plan, screen the plan and the unmaneuvered orbit
   against all 15,990 objects, plan again if needed) and writing the OPM and the OEM. Best of
   ``--repeat`` after a warm-up (numba compilation excluded).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.sgp4_synth import cdm_from_states, plant  # noqa: E402

from spacenav.agents import optimize  # noqa: E402
from spacenav.catalog import Catalog, load_catalog  # noqa: E402
from spacenav.catalog_screening import screen, situation_from_screen  # noqa: E402
from spacenav.engine import Environment  # noqa: E402
from spacenav.epochs import julian_date_split  # noqa: E402
from spacenav.io.ccsds_plan import write_oem, write_opm  # noqa: E402
from spacenav.io.cdm import CdmWarning, read_cdm, situation_from_cdms  # noqa: E402
from spacenav.model import Impulse, ManeuverPlan  # noqa: E402
from spacenav.propagation.sgp4 import sgp4_eme2000  # noqa: E402
from spacenav.rescreen import optimize_rescreened  # noqa: E402

CATALOG = ROOT / "tests" / "data" / "catalog" / "celestrak_active_omm_2026-07-10.csv"
#: RTN position sigmas (m) of each object in the written CDMs (TLE-level, as catalog objects get)
SIGMA_RTN_M = (200.0, 1000.0, 200.0)
TERRA = ROOT / "tests" / "data" / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"


def engine_cost(catalog: Catalog, index: int, repeat: int) -> dict[str, float]:
    start = float(catalog.epoch_mjd2000[index])
    situation = situation_from_screen(screen(catalog, index, start, 1.0, threshold_m=10e3), catalog)
    rng = np.random.default_rng(0)
    plans = [ManeuverPlan((Impulse(float(rng.uniform(start, start + 0.5)), tuple(rng.normal(0.0, 0.3, 3))),))
             for _ in range(96)]
    out = {"objects": len(situation.objects)}
    for name in ("sgp4", "kepler"):
        env = Environment(situation.with_model(propagator=name))
        env.evaluate(plans)
        best = math.inf
        for _ in range(repeat):
            t = time.perf_counter()
            for _ in range(5):
                env.evaluate(plans)
            best = min(best, (time.perf_counter() - t) / (5 * len(plans)))
        out[f"{name} us/plan"] = best * 1e6
    return out


def cdm_case(catalog: Catalog, index: int, directory: Path) -> tuple[list[Path], Catalog]:
    rng = np.random.default_rng(3)
    start = float(catalog.epoch_mjd2000[index])
    template = TERRA.read_text()
    satrecs, paths = [], []
    for k in range(5):
        tca = start + 0.3 + 0.15 * k
        threat, _ = plant(catalog.satrecs[index], *julian_date_split(tca), 100.0 + 50.0 * k, 30.0 + 30.0 * k, rng)
        satrecs.append(threat)
        t = np.array([(tca - start) * 86400.0])
        states = tuple(sgp4_eme2000([s], start, t)[0, 0] / 1e3 for s in (catalog.satrecs[index], threat))
        path = directory / f"cdm_{k}.cdm"
        path.write_text(cdm_from_states(template, tca, start, states, (str(int(catalog.norad[index])), str(95000 + k)),
                                        (catalog.names[index], f"THREAT {k}"), SIGMA_RTN_M))
        paths.append(path)
    extra = Catalog.from_satrecs(satrecs, [95000 + k for k in range(5)], [f"THREAT {k}" for k in range(5)])
    return paths, catalog.concatenate(extra)


def cdm_run(paths: list[Path], catalog: Catalog, agent: str, out: Path) -> dict[str, float]:
    times: dict[str, float] = {}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CdmWarning)
        conjunctions = [read_cdm(p) for p in paths]
    times["read CDMs"] = time.perf_counter() - t0
    t = time.perf_counter()
    env = Environment(situation_from_cdms(conjunctions, lead_days=0.25))
    times["situation"] = time.perf_counter() - t
    t = time.perf_counter()
    rescreened = optimize_rescreened(env, catalog, lambda e: optimize(e, agent, seed=0))
    times["optimize + re-screen"] = time.perf_counter() - t
    t = time.perf_counter()
    write_opm(out / "plan.opm", rescreened.environment, rescreened.result.plan)
    write_oem(out / "trajectory.oem", rescreened.environment, rescreened.result.plan)
    times["OPM + OEM"] = time.perf_counter() - t
    times["total"] = time.perf_counter() - t0
    times["rounds"] = len(rescreened.reports)
    times["added"] = "; ".join(", ".join(names) for names in rescreened.added) or "-"
    times["re-screened approaches"] = len(rescreened.report.approaches)
    times["uncounted dangerous"] = len(rescreened.report.uncounted_dangerous)
    times["re-screened total Pc"] = rescreened.report.total_pc
    times["pc after"] = rescreened.result.outcome.total_pc
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--protected", type=int, default=44714)
    parser.add_argument("--agent", default="ce-out-of-plane-auto")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    catalog = load_catalog(CATALOG)
    index = catalog.index_of(args.protected)
    print(f"protected {catalog.names[index]} ({args.protected}), catalog {len(catalog)} objects")
    cost = engine_cost(catalog, index, args.repeat)
    print(f"1. engine, 1-day SGP4 situation from the screen ({cost['objects']} objects), batches of 96 plans:")
    print(f"   sgp4 {cost['sgp4 us/plan']:.0f} us/plan, kepler {cost['kepler us/plan']:.0f} us/plan")
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)
        paths, full = cdm_case(catalog, index, directory)
        cdm_run(paths, full, args.agent, directory)  # warm-up
        best = min((cdm_run(paths, full, args.agent, directory) for _ in range(args.repeat)),
                   key=lambda r: r["total"])
    print(f"2. 5 CDMs -> re-screened OPM plan ({args.agent}, catalog {len(full)} objects, best of {args.repeat}):")
    for key, value in best.items():
        text = value if isinstance(value, str) else f"{value:.3g}"
        print(f"   {key:24s} {text}" + (" s" if key in ("read CDMs", "situation", "optimize + re-screen",
                                                      "OPM + OEM", "total") else ""))


if __name__ == "__main__":
    main()
