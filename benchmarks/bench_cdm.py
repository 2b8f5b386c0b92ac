"""From CDMs to an OPM plan: wall time of each step (docs/performance.md).

    python benchmarks/bench_cdm.py [--cdms 5] [--agent ce-out-of-plane-auto] [--repeat 3]

Writes a series of CDMs of one primary into a temporary directory (the real CARA TERRA CDM of
tests/data/cdm and copies of it with other secondaries and TCAs spread over the next ~14 hours,
the same relative geometry), then times, best of ``--repeat``, in one process after a warm-up
run (numba compilation excluded): reading and checking the CDMs, building the situation,
optimizing, writing the OPM and the OEM.
"""

from __future__ import annotations

import argparse
import re
import tempfile
import time
import warnings
from pathlib import Path

from spacenav.agents import optimize
from spacenav.engine import Environment
from spacenav.epochs import mjd2000_to_iso
from spacenav.io.ccsds_plan import write_oem, write_opm
from spacenav.io.cdm import CdmWarning, assess, read_cdm, situation_from_cdms

TERRA = Path(__file__).resolve().parents[1] / "tests" / "data" / "cdm" / (
    "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm")


def cdm_series(directory: Path, count: int) -> list[Path]:
    """``count`` CDM files: TERRA's and copies with secondary 9000k and a TCA k * 2.9 h later."""
    text = TERRA.read_text()
    tca = read_cdm(TERRA).tca_mjd2000
    paths = []
    for k in range(count):
        variant = text
        if k:
            variant = re.sub(r"^TCA\s*=.*$", f"TCA = {mjd2000_to_iso(tca + k * 0.12).rstrip('Z')}", variant,
                             count=1, flags=re.MULTILINE)
            second = list(re.finditer(r"^OBJECT_DESIGNATOR\s*=.*$", variant, flags=re.MULTILINE))[1]
            variant = variant[: second.start()] + f"OBJECT_DESIGNATOR = {90000 + k}" + variant[second.end():]
        path = directory / f"cdm_{k}.cdm"
        path.write_text(variant)
        paths.append(path)
    return paths


def run(paths: list[Path], agent: str, out: Path) -> dict[str, float]:
    times = {}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CdmWarning)
        conjunctions = [read_cdm(p) for p in paths]
    assessments = [assess(c) for c in conjunctions]
    times["read + Pc + 2D check"] = time.perf_counter() - t0
    t = time.perf_counter()
    env = Environment(situation_from_cdms(conjunctions, lead_days=0.5))
    times["situation"] = time.perf_counter() - t
    t = time.perf_counter()
    result = optimize(env, agent, seed=0)
    times["optimize"] = time.perf_counter() - t
    t = time.perf_counter()
    write_opm(out / "plan.opm", env, result.plan)
    write_oem(out / "trajectory.oem", env, result.plan)
    times["OPM + OEM"] = time.perf_counter() - t
    times["total"] = time.perf_counter() - t0
    times["pc before"] = 1 - __import__("math").prod(1 - a.pc for a in assessments)
    times["pc after"] = result.outcome.total_pc
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cdms", type=int, default=5)
    parser.add_argument("--agent", default="ce-out-of-plane-auto")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)
        paths = cdm_series(directory, args.cdms)
        run(paths, args.agent, directory)  # warm-up: numba compilation
        best = min((run(paths, args.agent, directory) for _ in range(args.repeat)), key=lambda r: r["total"])
    print(f"{args.cdms} CDMs -> OPM with {args.agent} (best of {args.repeat}):")
    for key, value in best.items():
        print(f"  {key:22s} {value:.3g}" + (" s" if not key.startswith("pc") else ""))


if __name__ == "__main__":
    main()
