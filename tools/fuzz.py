"""Deterministic mutation fuzzer of SpaceNav's input readers.

    .venv/bin/python tools/fuzz.py --inputs 10000 --seed 0
    .venv/bin/python tools/fuzz.py --inputs 2000 --seed 1 --formats cdm-kvn,cdm-xml --timeout 5 --cli 300
    .venv/bin/python tools/fuzz.py --make-seeds          # (re)write tests/data/fuzz/ from the repository's files

Stages:

1. **generate**: input *i* is a seed of format ``formats[i % len(formats)]`` changed by one to three
   mutation operators (``tools/fuzz_mutations.py``), all drawn from ``random.Random(f"{seed}:{i}")``:
   the same ``--seed`` gives the same inputs.
2. **run**: each input runs through its reader (and what the command line does next) in one of
   ``--workers`` child processes, which handle many inputs each and are restarted every
   ``--max-tasks`` inputs; an alarm stops an input after ``--timeout`` s, and a worker that does not
   answer ``--timeout`` + 5 s after (or that dies) is killed and replaced.
3. **classify**: ``clean`` (SpaceNavError, or accepted and sane), ``crash`` (any other exception,
   BaseExceptions included, or a dead worker), ``hang`` (timeout), ``garbage`` (accepted, not sane).
   Crashes and garbage are grouped in classes (exception type + message pattern + location).
4. **minimize** each class's smallest input by deleting lines while the class stays the same, and
   **save** one reproducer per class under ``--save`` (default /tmp/spacenav-fuzz) with a ``.txt``
   beside it naming the class and the command line that reproduces it.
5. **cli** (``--cli N``): run the real command line on N of the mutated files and count tracebacks
   and stdout that is not strict JSON.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import json
import multiprocessing as mp
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_mutations as fm  # tools/ is not a package: imported from this directory

ROOT = fm.ROOT
VENV_BIN = ROOT / ".venv" / "bin"
SUFFIX = {"toml": ".toml", "json": ".json", "env": ".env", "cdm-kvn": ".cdm", "cdm-xml": ".xml", "omm-csv": ".csv",
          "omm-json": ".json", "omm-xml": ".xml", "tle": ".tle"}


# ============================================================================= stage 1: generate


@dataclasses.dataclass(frozen=True)
class Case:
    """One mutated input."""

    index: int
    fmt: str
    seed: fm.Seed
    chain: tuple[str, ...]
    data: bytes
    extra: tuple[tuple[str, bytes], ...] = ()  # more uploaded files (a second CDM)

    @property
    def name(self) -> str:
        return self.seed.name


def make_case(index: int, seed: int, formats: list[str], seeds: dict[str, list[fm.Seed]]) -> Case:
    """Input ``index`` of run ``seed`` (deterministic)."""
    rng = random.Random(f"{seed}:{index}")
    fmt = formats[index % len(formats)]
    base = rng.choice(seeds[fmt])
    inner = {".toml": "toml", ".json": "json", ".env": "env", ".xml": "cdm-xml"}.get(Path(base.name).suffix, "cdm-kvn")
    chain = fm.random_chain(rng, inner if fmt == "upload" else fmt)
    data = fm.mutate(rng, base.data, inner if fmt == "upload" else fmt, chain)
    extra: tuple[tuple[str, bytes], ...] = ()
    if fmt == "upload" and inner.startswith("cdm") and rng.random() < 0.25:
        extra = (("second" + Path(base.name).suffix, base.data),)
    return Case(index, fmt, base, tuple(chain), data, extra)


# ============================================================================= stage 2: run (workers)


def _alarm(signum, frame):
    raise fm.FuzzTimeout()


def run_one(fmt: str, name: str, data: bytes, scenario: str | None, extra, workdir: Path,
            timeout: float) -> tuple[str, tuple[str, str, str] | None, str]:
    """(status, class key, detail) of one input, run in this process with an alarm."""
    from spacenav.errors import SpaceNavError

    probe = fm.Probe()
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        fm.run_target(fmt, name, data, workdir, probe, scenario=scenario, extra_uploads=extra)
    except fm.FuzzTimeout as err:
        signal.setitimer(signal.ITIMER_REAL, 0)
        where = f"{probe.stage} @ {fm.top_frame(err.__traceback__)}"
        return "hang", ("timeout", f"no answer within {timeout:g} s", where), ""
    except SpaceNavError as err:
        signal.setitimer(signal.ITIMER_REAL, 0)
        if probe.problems:  # accepted, garbage found, then an error later (e.g. assess): the garbage counts
            return "garbage", fm.garbage_key(probe.problems[0], probe.stages[0]), "; ".join(probe.problems[:3])
        return "clean", None, ("rejected: " if not probe.accepted else "rejected later: ") + str(err)[:200]
    except BaseException as err:  # pyo3's PanicException is a BaseException
        signal.setitimer(signal.ITIMER_REAL, 0)
        if isinstance(err, KeyboardInterrupt):
            raise
        tb = "".join(traceback.format_exception(type(err), err, err.__traceback__)[-6:])
        return "crash", fm.crash_key(err, probe.stage), f"{type(err).__name__}: {str(err)[:300]}\n{tb[-1500:]}"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        for p in workdir.iterdir():
            p.unlink()
    if probe.problems:
        return "garbage", fm.garbage_key(probe.problems[0], probe.stages[0]), "; ".join(probe.problems[:3])
    return "clean", None, "accepted"


def worker_main(conn, timeout: float) -> None:
    """A worker: warm up (imports, numerical kernels), then answer tasks until told to stop."""
    warnings.simplefilter("ignore")
    signal.signal(signal.SIGALRM, _alarm)
    workdir = Path(tempfile.mkdtemp(prefix="spacenav-fuzz-"))
    try:
        for seed in ("examples/five_debris.toml", "tests/data/original/vr/examples/test.env"):
            env = fm.plan_environment(seed)  # compile / load the kernels outside any input's time
            env.evaluate(None)
        for plan in ("examples/five_debris_plan.csv", "tests/data/original/retimed/in-plane_all_obj_act.csv"):
            scenario = "examples/five_debris.toml" if plan.startswith("examples") else \
                "tests/data/original/vr/examples/test.env"
            run_one("plan", Path(plan).name, (ROOT / plan).read_bytes(), scenario, (), workdir, 600.0)
        run_one("cdm-kvn", "a.cdm", (ROOT / "tests/data/cdm/cara_AlfanoTestCase01.cdm").read_bytes(), None, (),
                workdir, 600.0)
        conn.send(("ready",))
        while True:
            task = conn.recv()
            if task is None:
                break
            index, fmt, name, data, scenario, extra = task
            t0 = time.perf_counter()
            status, key, detail = run_one(fmt, name, data, scenario, extra, workdir, timeout)
            conn.send((index, status, key, detail, time.perf_counter() - t0))
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


class Pool:
    """``n`` worker processes with per-input deadlines; hung or dead workers are replaced."""

    def __init__(self, n: int, timeout: float, max_tasks: int) -> None:
        self.n, self.timeout, self.max_tasks = n, timeout, max_tasks
        self.ctx = mp.get_context("fork")
        self.workers: list[dict[str, Any]] = []

    def _spawn(self) -> dict[str, Any]:
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=worker_main, args=(child, self.timeout), daemon=True)
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "ready": False, "task": None, "deadline": 0.0, "done": 0}

    def _retire(self, w: dict[str, Any], kill: bool) -> None:
        try:
            if kill:
                w["proc"].kill()
            else:
                w["conn"].send(None)
        except (OSError, BrokenPipeError):
            pass
        w["proc"].join(5)
        if w["proc"].is_alive():
            w["proc"].kill()
            w["proc"].join()
        w["conn"].close()

    def start(self) -> Pool:
        self.workers = [self._spawn() for _ in range(self.n)]
        return self

    def close(self) -> None:
        for w in self.workers:
            self._retire(w, kill=False)
        self.workers = []

    def run(self, tasks, on_result) -> None:
        """Run ``tasks`` (an iterator of (index, fmt, name, data, scenario, extra)); ``on_result(index, status,
        key, detail, seconds)`` is called for each."""
        tasks = iter(tasks)
        if not self.workers:
            self.start()
        pending = True
        while pending or any(w["task"] is not None for w in self.workers):
            for w in self.workers:
                if w["ready"] and w["task"] is None and pending:
                    task = next(tasks, None)
                    if task is None:
                        pending = False
                        continue
                    w["task"], w["deadline"] = task, time.monotonic() + self.timeout + 5.0
                    w["conn"].send(task)
            busy = [w for w in self.workers if w["task"] is not None or not w["ready"]]
            if not busy:
                continue
            deadline = min((w["deadline"] for w in busy if w["task"] is not None), default=time.monotonic() + 60)
            ready = wait([w["conn"] for w in busy], timeout=max(0.0, deadline - time.monotonic()))
            now = time.monotonic()
            for k, w in enumerate(list(self.workers)):
                replace = False
                if w["conn"] in ready:
                    try:
                        msg = w["conn"].recv()
                    except (EOFError, OSError):
                        msg = None
                    if msg is None:  # the worker died
                        if w["task"] is not None:
                            code = w["proc"].exitcode if not w["proc"].is_alive() else None
                            w["proc"].join(1)
                            code = w["proc"].exitcode
                            on_result(w["task"][0], "crash", ("worker died", f"exit code {code}", "native code"),
                                      f"the worker process died (exit code {code}: a negative code is the signal)",
                                      0.0)
                        replace = True
                    elif msg[0] == "ready":
                        w["ready"] = True
                    else:
                        on_result(*msg)
                        w["task"] = None
                        w["done"] += 1
                        replace = w["done"] >= self.max_tasks
                elif w["task"] is not None and now >= w["deadline"]:
                    on_result(w["task"][0], "hang", ("timeout", "worker killed after the hard deadline",
                                                     "native code or a blocked alarm"), "", self.timeout + 5.0)
                    self._retire(w, kill=True)
                    self.workers[k] = self._spawn()
                    continue
                if replace:
                    self._retire(w, kill=w["task"] is not None or not w["proc"].is_alive())
                    self.workers[k] = self._spawn()


# ============================================================================= stage 3: classify


@dataclasses.dataclass
class Tally:
    """Per-format counts and classes."""

    counts: dict[str, collections.Counter] = dataclasses.field(default_factory=lambda: collections.defaultdict(
        collections.Counter))
    #: (fmt, status, key) -> list of (size, index, detail)
    classes: dict[tuple, list] = dataclasses.field(default_factory=lambda: collections.defaultdict(list))
    seconds: float = 0.0


def task_of(case: Case) -> tuple:
    return (case.index, case.fmt, case.name, case.data, case.seed.scenario, case.extra)


# ============================================================================= stage 4: minimize and save


def minimize(pool_run, cases: dict[tuple, Case], budget: int) -> dict[tuple, bytes]:
    """Delete line chunks of each class's input while the class stays the same (``budget`` tries per class)."""
    state = {}
    for cls, case in cases.items():
        lines = case.data.splitlines(keepends=True)
        state[cls] = {"lines": lines, "chunk": max(1, len(lines) // 2), "pos": 0, "tries": 0}
    active = {cls for cls in state if len(state[cls]["lines"]) > 1}
    while active:
        trial: dict[int, tuple] = {}
        tasks = []
        for n, cls in enumerate(sorted(active, key=str)):
            s = state[cls]
            cand = s["lines"][:s["pos"]] + s["lines"][s["pos"] + s["chunk"]:]
            case = cases[cls]
            trial[n] = (cls, cand)
            tasks.append((n, case.fmt, case.name, b"".join(cand), case.seed.scenario, case.extra))
        results: dict[int, tuple] = {}

        def record(i, status, key, detail, seconds, _results=results):
            _results[i] = (status, key)

        pool_run(tasks, record)
        for n, (cls, cand) in trial.items():
            s = state[cls]
            s["tries"] += 1
            status, key = results.get(n, (None, None))
            if (status, key) == (cls[1], cls[2]) and cand:
                s["lines"] = cand  # keep the deletion, retry at the same position
            else:
                s["pos"] += s["chunk"]
            if s["pos"] >= len(s["lines"]):
                if s["chunk"] == 1:
                    active.discard(cls)
                s["chunk"], s["pos"] = max(1, s["chunk"] // 2), 0
            if s["tries"] >= budget or len(s["lines"]) <= 1:
                active.discard(cls)
    return {cls: b"".join(s["lines"]) for cls, s in state.items()}


def cli_command(fmt: str, path: Path, seed: fm.Seed) -> list[str] | None:
    """The command line that reads this file as the format's reader does (None: none does)."""
    exe = str(VENV_BIN / "spacenav")
    suffix = path.suffix.lower()
    if fmt in ("toml", "json", "env") or (fmt == "upload" and suffix in (".toml", ".json", ".env")):
        return [exe, "simulate", str(path), "--json"]
    if fmt == "plan":
        return [exe, "simulate", str(ROOT / (seed.scenario or "examples/five_debris.toml")), "--plan", str(path),
                "--json"]
    if fmt.startswith("cdm") or fmt == "upload":
        return [exe, "cdm", str(path), "--json", "--hbr", str(fm.DEFAULT_HBR_M)]
    if fmt.startswith("omm") or fmt == "tle":
        return [exe, "screen", "--catalog", str(path), "--protected", str(seed.protected or 25544), "--days", "0.05",
                "--json"]
    return None


def shell(cmd: list[str]) -> str:
    return " ".join(c if c and all(ch.isalnum() or ch in "/._-=+:," for ch in c) else repr(c) for c in cmd).replace(
        str(VENV_BIN) + "/", "")


def save_reproducers(save: Path, tally: Tally, cases: dict[tuple, Case], minimal: dict[tuple, bytes]) -> list[dict]:
    """Write one file per class (and a .txt describing it); return the class records for the report."""
    records = []
    for n, (cls, case) in enumerate(sorted(cases.items(), key=lambda kv: (kv[0][0], kv[0][1], str(kv[0][2])))):
        fmt, status, key = cls
        folder = save / fmt
        folder.mkdir(parents=True, exist_ok=True)
        suffix = Path(case.name).suffix or SUFFIX.get(fmt, ".txt")
        path = folder / f"{status}_{n:03d}_{Path(case.name).stem}{suffix}"
        path.write_bytes(minimal.get(cls, case.data))
        for extra_name, extra_data in case.extra:
            (folder / f"{status}_{n:03d}_{extra_name}").write_bytes(extra_data)
        cmd = cli_command(fmt, path, case.seed)
        members = tally.classes[cls]
        record = {"format": fmt, "status": status, "type": key[0], "pattern": key[1], "location": key[2],
                  "count": len(members), "reproducer": str(path), "seed_file": case.seed.name,
                  "mutations": list(case.chain), "input_index": case.index, "bytes": path.stat().st_size,
                  "command": shell(cmd) if cmd else None, "detail": members[0][2][:1500]}
        path.with_suffix(path.suffix + ".txt").write_text(json.dumps(record, indent=2) + "\n")
        records.append(record)
    return records


# ============================================================================= stage 5: command line


def run_cli(save: Path, cases: list[Case], workers: int, timeout: float = 120.0) -> dict:
    """Run the command line on the cases' files; count tracebacks and stdout that is not strict JSON."""
    folder = save / "cli"
    folder.mkdir(parents=True, exist_ok=True)
    jobs = []
    for case in cases:
        path = folder / f"{case.index:05d}_{Path(case.name).stem}{Path(case.name).suffix or SUFFIX.get(case.fmt, '')}"
        path.write_bytes(case.data)
        cmd = cli_command(case.fmt, path, case.seed)
        if cmd:
            jobs.append((case, path, cmd))
    env = dict(os.environ, COLUMNS="200", NO_COLOR="1")
    results: list[dict] = []
    running: list[tuple] = []
    queue = list(jobs)

    def strict(text: str) -> bool:
        def no_constant(name):
            raise ValueError(name)
        try:
            json.loads(text, parse_constant=no_constant)
            return True
        except ValueError:
            return False

    while queue or running:
        while queue and len(running) < workers:
            case, path, cmd = queue.pop(0)
            out, err = tempfile.TemporaryFile(), tempfile.TemporaryFile()  # noqa: SIM115 (closed below)
            running.append((case, path, cmd, subprocess.Popen(cmd, stdout=out, stderr=err, env=env, cwd=ROOT),
                            out, err, time.monotonic()))
        time.sleep(0.05)
        for item in list(running):
            case, path, cmd, proc, out, err, t0 = item
            timed_out = proc.poll() is None and time.monotonic() - t0 > timeout
            if proc.poll() is None and not timed_out:
                continue
            if timed_out:
                proc.kill()
                proc.wait()
            running.remove(item)
            out.seek(0)
            err.seek(0)
            stdout, stderr = out.read().decode("utf-8", "replace"), err.read().decode("utf-8", "replace")
            out.close()
            err.close()
            traceback_seen = "Traceback" in stderr
            valid = strict(stdout) if stdout.strip() else proc.returncode == 2  # a user error prints no JSON
            results.append({"file": str(path), "format": case.fmt, "command": shell(cmd), "rc": proc.returncode,
                            "timeout": timed_out, "traceback": traceback_seen, "invalid_json": not valid,
                            "stderr_tail": stderr.strip().splitlines()[-1][:300] if stderr.strip() else ""})
    summary = {"runs": len(results), "tracebacks": sum(r["traceback"] for r in results),
               "invalid_json": sum(r["invalid_json"] and not r["timeout"] for r in results),
               "timeouts": sum(r["timeout"] for r in results),
               "exit_codes": dict(collections.Counter(str(r["rc"]) for r in results)),
               "by_format": {}, "problems": [r for r in results if r["traceback"] or r["invalid_json"]]}
    for r in results:
        f = summary["by_format"].setdefault(r["format"], {"runs": 0, "tracebacks": 0, "invalid_json": 0})
        f["runs"] += 1
        f["tracebacks"] += r["traceback"]
        f["invalid_json"] += r["invalid_json"] and not r["timeout"]
        f["timeouts"] = f.get("timeouts", 0) + r["timeout"]
    (folder / "results.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


# ============================================================================= seeds of tests/data/fuzz


def make_seeds() -> None:
    """Write the generated seeds of ``tests/data/fuzz/`` (XML CDMs, small OMM CSV/JSON/XML, extra scenarios)."""
    import csv
    import io
    import xml.dom.minidom

    import ccsds_ndm

    from spacenav.catalog import dumps_omm_xml
    from spacenav.io import cdm as cdm_reader
    from spacenav.io.scenario import dumps_json, dumps_toml, read_scenario

    out = fm.FUZZ_DATA
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted((ROOT / "tests/data/cdm").glob("*")):
        if path.suffix not in (".cdm", ".txt"):
            continue
        text = cdm_reader._check_kvn(path.read_text(), str(path), [])  # NaN optional keywords dropped
        xml_text = ccsds_ndm.Cdm.from_str(text).to_str("xml")
        pretty = xml.dom.minidom.parseString(xml_text).toprettyxml(indent="  ")
        (out / f"{path.stem}_cdm.xml").write_text(pretty)
    with open(ROOT / "tests/data/catalog/celestrak_active_omm_2026-07-10.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = [r for _, r in zip(range(20), reader, strict=False)]
        header = list(reader.fieldnames or [])
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=header, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    (out / "omm_small.csv").write_text(buf.getvalue())

    def typed(key: str, value: str) -> Any:
        if key in ("NORAD_CAT_ID", "ELEMENT_SET_NO", "REV_AT_EPOCH", "EPHEMERIS_TYPE"):
            return int(value)
        if key in ("OBJECT_NAME", "OBJECT_ID", "EPOCH", "CLASSIFICATION_TYPE"):
            return value
        return float(value)

    (out / "omm_small.json").write_text(json.dumps([{k: typed(k, v) for k, v in r.items()} for r in rows],
                                                   indent=1) + "\n")
    (out / "omm_small.xml").write_text(dumps_omm_xml(rows))  # as CelesTrak serves it, one element per line
    (out / "sun_synchronous_covariance.json").write_text(
        dumps_json(read_scenario(ROOT / "examples/sun_synchronous_covariance.toml")))
    (out / "stations_mean_elements.toml").write_text(dumps_toml(_mean_elements_situation()))


def _mean_elements_situation():
    """ISS (TLE) and Tiangong 1 (OMM keywords) of stations.tle, SGP4-propagated for a tenth of a day."""
    from spacenav.catalog import omm_record, satrec_from_tle
    from spacenav.model import MeanElements, ModelSettings, Situation, SpaceObject, Uncertainty

    lines = [ln.rstrip() for ln in (ROOT / "tests/data/catalog/stations.tle").read_text().splitlines()]
    iss = MeanElements(tle=(lines[1], lines[2]))
    tiangong = MeanElements(omm=omm_record(satrec_from_tle(lines[4], lines[5]), 37820, "TIANGONG 1"))
    protected = SpaceObject("ISS", iss.epoch_mjd2000, iss, 50.0, Uncertainty(sigma_rtn_m=(100.0, 300.0, 100.0)),
                            iss.norad)
    other = SpaceObject("TIANGONG 1", tiangong.epoch_mjd2000, tiangong, 10.0,
                        Uncertainty(sigma_rtn_m=(200.0, 1000.0, 200.0)), tiangong.norad)
    start = max(protected.epoch_mjd2000, other.epoch_mjd2000)
    return Situation(protected, (other,), start, start + 0.1, model=ModelSettings(propagator="sgp4"),
                     name="stations mean elements")


# ============================================================================= report


def table(tally: Tally, formats: list[str]) -> str:
    head = (f"{'format':<9} {'inputs':>7} {'clean':>7} {'crash':>6} {'hang':>5} {'garbage':>8} {'classes':>8}"
            f"   (clean = rejected + accepted)")
    rows = [head, "-" * len(head)]
    total = collections.Counter()
    for fmt in formats:
        c = tally.counts[fmt]
        n_cls = sum(1 for (f, status, _) in tally.classes if f == fmt and status in ("crash", "hang", "garbage"))
        rows.append(f"{fmt:<9} {c['inputs']:>7} {c['clean']:>7} {c['crash']:>6} {c['hang']:>5} {c['garbage']:>8} "
                    f"{n_cls:>8}   ({c['rejected']} + {c['accepted']})")
        total.update(c)
        total["classes"] += n_cls
    rows.append(f"{'total':<9} {total['inputs']:>7} {total['clean']:>7} {total['crash']:>6} {total['hang']:>5} "
                f"{total['garbage']:>8} {total['classes']:>8}   ({total['rejected']} + {total['accepted']})")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--inputs", type=int, default=1000, help="number of mutated inputs")
    parser.add_argument("--seed", type=int, default=0, help="seed of the mutations")
    parser.add_argument("--formats", default=",".join(fm.FORMATS), help="comma-separated formats")
    parser.add_argument("--timeout", type=float, default=5.0, help="seconds per input")
    parser.add_argument("--save", type=Path, default=Path("/tmp/spacenav-fuzz"), help="reproducer directory")
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    parser.add_argument("--max-tasks", type=int, default=500, help="inputs per worker before it is replaced")
    parser.add_argument("--minimize", type=int, default=60, help="deletion tries per class (0: none)")
    parser.add_argument("--cli", type=int, default=0, help="also run the command line on this many mutated files")
    parser.add_argument("--make-seeds", action="store_true", help="write tests/data/fuzz/ and exit")
    args = parser.parse_args(argv)
    if args.make_seeds:
        make_seeds()
        print(f"wrote {fm.FUZZ_DATA}")
        return 0
    formats = [f.strip() for f in args.formats.split(",") if f.strip()]
    unknown = sorted(set(formats) - set(fm.FORMATS))
    if unknown:
        parser.error(f"unknown format(s) {', '.join(unknown)} (known: {', '.join(fm.FORMATS)})")
    seeds = fm.load_seeds()
    save = args.save / f"seed{args.seed}"
    if save.exists():
        shutil.rmtree(save)
    save.mkdir(parents=True)

    # stages 1-3: generate, run, classify
    tally = Tally()
    t0 = time.perf_counter()
    fmt_of: dict[int, str] = {}

    def tasks():
        for i in range(args.inputs):
            case = make_case(i, args.seed, formats, seeds)
            fmt_of[i] = case.fmt
            yield task_of(case)

    def on_result(index, status, key, detail, seconds):
        fmt = fmt_of.pop(index)
        tally.counts[fmt]["inputs"] += 1
        tally.counts[fmt][status] += 1
        if status == "clean":
            tally.counts[fmt]["accepted" if detail == "accepted" else "rejected"] += 1  # "rejected later" too
        if status != "clean":
            tally.classes[(fmt, status, tuple(key))].append((len(detail), index, detail))
        done = sum(c["inputs"] for c in tally.counts.values())
        if done % 1000 == 0:
            print(f"  {done} inputs, {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)

    pool = Pool(args.workers, args.timeout, args.max_tasks).start()
    log = (save / "results.jsonl").open("w")

    def logged(index, status, key, detail, seconds):
        log.write(json.dumps({"index": index, "format": fmt_of[index], "status": status, "key": key,
                              "detail": detail[:300], "seconds": round(seconds, 3)}) + "\n")
        on_result(index, status, key, detail, seconds)

    pool.run(tasks(), logged)
    log.close()
    tally.seconds = time.perf_counter() - t0

    # stage 4: minimize and save one reproducer per class (the smallest input of the class)
    chosen: dict[tuple, Case] = {}
    for cls, members in tally.classes.items():
        cases = [make_case(i, args.seed, formats, seeds) for _, i, _ in members[:50]]
        chosen[cls] = min(cases, key=lambda c: (len(c.data), c.index))
    minimal: dict[tuple, bytes] = {}
    to_minimize = {cls: c for cls, c in chosen.items() if cls[1] != "hang" and cls[2][0] != "worker died"}
    if args.minimize and to_minimize:
        minimal = minimize(pool.run, to_minimize, args.minimize)
    pool.close()
    records = save_reproducers(save, tally, chosen, minimal)

    # stage 5: the command line on a sample of mutated files (every reproducer first)
    cli = None
    if args.cli:
        rng = random.Random(f"cli:{args.seed}")
        picked = {c.index: c for c in chosen.values()}
        extra = rng.sample(range(args.inputs), min(args.inputs, args.cli * 2))
        for i in extra:
            if len(picked) >= args.cli:
                break
            picked.setdefault(i, make_case(i, args.seed, formats, seeds))
        cli = run_cli(save, list(picked.values())[:args.cli], args.workers)

    summary = {"inputs": args.inputs, "seed": args.seed, "formats": formats, "timeout_s": args.timeout,
               "seconds": round(tally.seconds, 1), "counts": {f: dict(tally.counts[f]) for f in formats},
               "classes": records, "cli": cli}
    (save / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"\n{args.inputs} inputs, seed {args.seed}, {tally.seconds:.0f} s with {args.workers} workers\n")
    print(table(tally, formats))
    print()
    for r in records:
        command = f"\n    $ {r['command']}" if r["command"] else ""
        print(f"[{r['format']}] {r['status']} x{r['count']}: {r['type']}: {r['pattern']}\n    at {r['location']}\n"
              f"    reproducer {r['reproducer']} ({r['bytes']} bytes){command}")
    if cli:
        print(f"\ncommand line on {cli['runs']} mutated files: {cli['tracebacks']} tracebacks, "
              f"{cli['invalid_json']} invalid JSON, {cli['timeouts']} timeouts; exit codes {cli['exit_codes']}")
    print(f"\nsummary: {save / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
