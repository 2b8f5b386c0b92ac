"""`spacenav batch` on Dask: one line per situation, resume, failures, a killed worker."""

from __future__ import annotations

import json
import os
import shutil
import signal
from pathlib import Path

import pytest
from typer.testing import CliRunner

from spacenav.batch import batch_inputs, run_batch
from spacenav.cli.main import app
from spacenav.engine import Environment
from spacenav.generator import generate_situations
from spacenav.io.inputs import situation_from_files
from spacenav.io.plans import plan_from_json_data
from spacenav.io.scenario import write_scenario

DATA = Path(__file__).parent / "data"
TERRA = DATA / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
AGENT = "ce-out-of-plane-auto"


def _situations(folder: Path, count: int, seed: int = 11) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for situation in generate_situations(seed, count, 4):
        path = folder / f"{situation.name}.toml"
        write_scenario(situation, path)
        paths.append(path)
    return paths


def _lines(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("inputs")
    _situations(folder, 3)
    (folder / "broken.toml").write_text("schema_version = 1\nstart_mjd2000 = 'x'\n")
    shutil.copy(TERRA, folder / "terra.cdm")
    return folder


def test_batch_writes_each_result_once_and_resumes(inputs, tmp_path):
    items = batch_inputs([inputs])
    assert sorted(i.key for i in items) == sorted([*(str(p) for p in inputs.glob("gen-*.toml")),
                                                   str(inputs / "broken.toml"), "cdm:TERRA (25994)"])
    seen = []
    summary = run_batch(items, AGENT, tmp_path, on_result=lambda record, done, total: seen.append((done, total)))
    assert summary.done == 4 and [s for s, _ in summary.failed] == [str(inputs / "broken.toml")]
    assert "field 'protected'" in summary.failed[0][1] and "broken.toml" in summary.failed[0][1]
    assert seen == [(k, 5) for k in range(1, 6)]
    lines = _lines(tmp_path)
    assert sorted(r["situation"] for r in lines) == sorted(i.key for i in items)
    for record in lines:
        assert {"situation", "agent", "status", "wall_s"} <= set(record)
        if record["status"] != "done":
            continue
        assert {"plan", "outcome"} <= set(record)
        # the stored plan reproduces the stored outcome
        item = next(i for i in items if i.key == record["situation"])
        env = Environment(situation_from_files(item.files).situation)
        outcome = env.evaluate(plan_from_json_data(record["plan"], env))[0]
        assert outcome.total_pc == pytest.approx(record["outcome"]["total_pc"], rel=1e-12, abs=1e-300)
        plan_files = list((tmp_path / "plans").glob(f"*.{AGENT}.json"))
        assert len(plan_files) == 4
    terra = next(r for r in lines if r["situation"] == "cdm:TERRA (25994)")
    assert terra["outcome"]["total_pc"] < 1e-4 < terra["outcome_without_maneuver"]["total_pc"]

    # a rerun into the same directory skips everything; --retry-failed runs the failed one again
    again = run_batch(items, AGENT, tmp_path)
    assert (again.done, again.failed, again.skipped) == (0, [], 5)
    assert len(_lines(tmp_path)) == 5
    retried = run_batch(items, AGENT, tmp_path, retry_failed=True)
    assert (retried.done, len(retried.failed), retried.skipped) == (0, 1, 4)
    assert sorted(r["situation"] for r in _lines(tmp_path)) == sorted(i.key for i in items)  # still once each


def test_a_killed_worker_loses_and_duplicates_nothing(tmp_path):
    """Kill one worker process of a LocalCluster while it runs a situation: Dask reruns the task,
    the nanny replaces the worker, and every situation is in the results exactly once."""
    from dask.distributed import Client, LocalCluster

    paths = _situations(tmp_path / "in", 8, seed=5)
    items = batch_inputs(paths)
    killed: list[int] = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:

        def kill_a_busy_worker(record, done, total):
            if killed:
                return
            busy = [address for address, keys in client.processing().items() if keys]
            assert busy, "no worker is running a task: the test cannot kill one mid-task"
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

        summary = run_batch(items, AGENT, tmp_path / "out", client=client, on_result=kill_a_busy_worker)
        survivors = set(client.run(os.getpid).values())
    assert killed and killed[0] not in survivors
    assert summary.done == 8 and not summary.failed
    lines = _lines(tmp_path / "out")
    assert sorted(r["situation"] for r in lines) == sorted(str(p) for p in paths)  # exactly once each
    assert all(r["status"] == "done" for r in lines)


def test_results_do_not_depend_on_where_they_run(tmp_path):
    paths = _situations(tmp_path / "in", 2, seed=9)
    items = batch_inputs(paths)
    run_batch(items, AGENT, tmp_path / "embedded")
    run_batch(items, AGENT, tmp_path / "two", workers=2)
    plans = [{r["situation"]: r["plan"] for r in _lines(tmp_path / name)} for name in ("embedded", "two")]
    assert plans[0] == plans[1]


def test_batch_command(inputs, tmp_path):
    result = CliRunner().invoke(app, ["batch", str(inputs), "--out", str(tmp_path), "--agent", AGENT, "--json"])
    assert result.exit_code == 1, result.output  # one input is broken: reported, the rest done
    summary = json.loads(result.stdout)
    assert summary["done"] == 4 and len(summary["failed"]) == 1
    assert summary["results"] == str(tmp_path / "results.jsonl")
    both = CliRunner().invoke(app, ["batch", str(inputs), "--out", str(tmp_path), "--workers", "2",
                                    "--scheduler", "tcp://127.0.0.1:1"])
    assert both.exit_code == 2 and "--workers" in both.stderr
    missing = CliRunner().invoke(app, ["batch", str(tmp_path / "nope.toml"), "--out", str(tmp_path)])
    assert missing.exit_code == 2 and "nope.toml" in missing.stderr


def test_batch_joins_a_running_cluster(tmp_path):
    """--scheduler: the batch runs on a cluster started elsewhere (here a LocalCluster's TCP scheduler)."""
    from dask.distributed import LocalCluster

    paths = _situations(tmp_path / "in", 2, seed=21)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        result = CliRunner().invoke(app, ["batch", *map(str, paths), "--out", str(tmp_path / "out"),
                                          "--scheduler", address, "--json"])
        assert result.exit_code == 0, result.output
        assert json.loads(result.stdout)["done"] == 2
    pids = {r["worker_pid"] for r in _lines(tmp_path / "out")}
    assert os.getpid() not in pids  # the cluster's worker process ran them, not this one
    unreachable = CliRunner().invoke(app, ["batch", str(paths[0]), "--out", str(tmp_path / "x"),
                                           "--scheduler", "tcp://127.0.0.1:9"])
    assert unreachable.exit_code == 2 and "--scheduler" in unreachable.stderr


def test_batch_prints_no_python_warnings_and_records_the_readers(tmp_path):
    """The Alfano CDM has non-standard units (CdmWarning): the record keeps them, stderr shows no
    raw Python warning."""
    alfano = DATA / "cdm" / "cara_AlfanoTestCase01.cdm"
    result = CliRunner().invoke(app, ["batch", str(alfano), "--out", str(tmp_path / "out"), "--agent", AGENT])
    assert result.exit_code in (0, 3), result.output
    assert "Warning" not in result.stderr and "warnings.warn" not in result.stderr
    (record,) = [json.loads(line) for line in (tmp_path / "out" / "results.jsonl").read_text().splitlines()]
    assert record["status"] in ("done", "unmitigated")
    assert any("RELATIVE_VELOCITY_R" in w for w in record["warnings"])


def test_batch_plans_with_the_nn_agent(tmp_path):
    """The learning agent in a batch: the shipped network's plans, each reproduced by the engine."""
    items = batch_inputs(_situations(tmp_path / "in", 2, seed=13))
    run_batch(items, "nn", tmp_path / "out", maneuvers=2)
    lines = _lines(tmp_path / "out")
    assert len(lines) == 2 and all(r["status"] in ("done", "unmitigated") and r["agent"] == "nn" for r in lines)
    for record in lines:
        item = next(i for i in items if i.key == record["situation"])
        env = Environment(situation_from_files(item.files).situation)
        outcome = env.evaluate(plan_from_json_data(record["plan"], env))[0]
        assert outcome.reward == pytest.approx(record["outcome"]["reward"], rel=1e-12)
        assert outcome.reward >= env.evaluate(None)[0].reward
