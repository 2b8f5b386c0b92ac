"""The spacenav command, end to end in a subprocess (as a user runs it)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ORIGINAL = Path(__file__).parent / "data" / "original"


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "spacenav.cli.main", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def test_simulate_prints_appendix_tables():
    res = run("simulate", str(EXAMPLES / "five_debris.toml"), "--plan", str(EXAMPLES / "five_debris_plan.json"))
    assert res.returncode == 0, res.stderr
    out = res.stdout
    for words in ("Conjunctions without maneuvers", "Conjunctions with the plan", "Maneuver plan", "Result values",
                  "DEBRIS4", "danger", "reward"):
        assert words in out


def test_simulate_json_is_one_object():
    res = run("simulate", str(EXAMPLES / "five_debris.toml"), "--plan", str(EXAMPLES / "five_debris_plan.json"),
              "--json")
    assert res.returncode == 0, res.stderr
    answer = json.loads(res.stdout)
    assert set(answer) == {"plan", "outcome", "outcome_without_maneuver", "warnings"}
    assert answer["plan"] == json.loads((EXAMPLES / "five_debris_plan.json").read_text())
    assert answer["outcome"]["total_pc"] < answer["outcome_without_maneuver"]["total_pc"]
    data = answer["outcome"]
    assert set(data) >= {"conjunctions", "total_pc", "fuel_mps", "deviations", "reward", "reward_components"}
    assert set(data["deviations"]) == {"a", "e", "i", "raan", "argp", "mean_anomaly", "e_vector", "arg_latitude"}
    for conj in data["conjunctions"]:
        assert set(conj) >= {"object", "tca_mjd2000", "miss_distance_m", "relative_speed_mps", "pc"}
    # 3 passes inside the 2 km gate; the 2 others are unmaneuvered passes the plan moved past it,
    # still followed and counted (the gate is a screening filter, not a boundary of the reward)
    assert sum(c["miss_distance_m"] <= 2000.0 for c in data["conjunctions"]) == 3
    assert len(data["conjunctions"]) == 5
    assert data["fuel_mps"] == pytest.approx(0.1449, abs=1e-4)


def test_simulate_env_with_action_table():
    res = run("simulate", str(ORIGINAL / "examples" / "test.env"), "--plan",
              str(ORIGINAL / "retimed" / "in-plane_all_obj_act.csv"), "--json")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)["outcome"]
    assert data["total_pc"] == pytest.approx(4.3213410222731063e-05, rel=1e-3)


def test_user_error_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((EXAMPLES / "sun_synchronous_covariance.toml").read_text().replace("e = 0.0012", "e = 1.2"))
    res = run("simulate", str(bad))
    assert res.returncode == 2
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert str(bad) in lines[0] and "protected.elements.e" in lines[0] and "1.2" in lines[0]


@pytest.mark.parametrize("args", [
    ("simulate", "missing.toml"),
    ("simulate", "examples/five_debris.toml", "--plan", "nope.json"),
    ("simulate", "README.md"),
])
def test_missing_or_unknown_files_are_user_errors(args):
    res = run(*args, cwd=ROOT)
    assert res.returncode == 2 and "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_plan_outside_interval_names_the_plan_file(tmp_path):
    plan = tmp_path / "late.json"
    plan.write_text('[{"epoch_mjd2000": 6700.0, "dv_rtn_mps": [0, 0.1, 0]}]')
    res = run("simulate", str(EXAMPLES / "five_debris.toml"), "--plan", str(plan))
    assert res.returncode == 2
    assert str(plan) in res.stderr and "6700.0" in res.stderr and "impulses[0].epoch_mjd2000" in res.stderr


def test_convert_env_to_toml(tmp_path):
    target = tmp_path / "x.toml"
    res = run("convert", str(ORIGINAL / "examples" / "test.env"), str(target))
    assert res.returncode == 0, res.stderr
    assert 'pc_method = "chen-bai"' in target.read_text()


def test_model_overrides_on_the_command_line():
    env_file = str(ORIGINAL / "examples" / "test.env")
    chen = json.loads(run("simulate", env_file, "--json").stdout)["outcome"]
    foster = json.loads(run("simulate", env_file, "--json", "--pc-method", "foster").stdout)["outcome"]
    # the original's scenarios are exact collisions: Foster and Chen-Bai agree closely there
    assert foster["total_pc"] == pytest.approx(chen["total_pc"], rel=1e-2)
    assert foster["total_pc"] != chen["total_pc"]
    wide = json.loads(run("simulate", env_file, "--json", "--screening-distance-m", "1e6").stdout)["outcome"]
    assert len(wide["conjunctions"]) > len(chen["conjunctions"])
    bad = run("simulate", env_file, "--pc-method", "guess")
    assert bad.returncode == 2 and "pc_method" in bad.stderr and "guess" in bad.stderr


def test_version():
    res = run("--version")
    assert res.returncode == 0 and res.stdout.startswith("spacenav ")


def test_escape_plan_is_a_user_error(tmp_path):
    plan = tmp_path / "escape.json"
    plan.write_text('[{"epoch_mjd2000": 6601.0, "dv_rtn_mps": [0, 5000, 0]}]')
    res = run("simulate", str(EXAMPLES / "five_debris.toml"), "--plan", str(plan))
    assert res.returncode == 2 and "escape orbit" in res.stderr and str(plan) in res.stderr


def test_names_are_not_markup(tmp_path):
    scen = tmp_path / "markup.toml"
    scen.write_text((EXAMPLES / "five_debris.toml").read_text().replace('name = "DEBRIS4"', 'name = "DEB[/]RIS[red]"'))
    res = run("simulate", str(scen))
    assert res.returncode == 0, res.stderr
    assert "DEB[/]RIS[red]" in res.stdout


def test_convert_to_an_unwritable_path_is_a_user_error(tmp_path):
    res = run("convert", str(EXAMPLES / "five_debris.toml"), str(tmp_path / "missing_dir" / "x.toml"))
    assert res.returncode == 2 and "cannot write" in res.stderr and "Traceback" not in res.stderr


def test_simulate_warns_when_the_2d_pc_is_not_valid(tmp_path):
    """A slow encounter (~3 m/s relative, 50 m sigmas): the short-encounter Pc is flagged,
    on stderr for tables and in "warnings" for --json; a fast one is not."""
    from spacenav.io.scenario import write_scenario
    from tests.test_tca_bruteforce import crossing, protected, situation

    prot, s0 = protected()
    slow = crossing("SLOW", s0, 3000.0, offset_rtn=(40.0, 0.0, 0.0), theta=np.radians(0.02))
    fast = crossing("FAST", s0, 9000.0, offset_rtn=(30.0, 0.0, 20.0), theta=np.radians(95))
    path = tmp_path / "slow.toml"
    write_scenario(situation(prot, [slow, fast], 0.2, 5000.0), path)
    res = run("simulate", str(path), "--json")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    speeds = {c["object"]: c["relative_speed_mps"] for c in data["outcome"]["conjunctions"] if c["kind"] == "tca"}
    assert speeds["SLOW"] < 20 < speeds["FAST"]
    assert len(data["warnings"]) >= 1
    assert all(w.startswith("SLOW at ") for w in data["warnings"])
    tables = run("simulate", str(path))
    assert tables.returncode == 0, tables.stderr
    assert "warning: SLOW" in tables.stderr and "nc3d" in tables.stderr
    quiet = run("simulate", str(path), "--json", "--pc-method", "nc3d")
    assert json.loads(quiet.stdout)["warnings"] == []


def test_optimize_json_and_plan_file(tmp_path):
    plan_path = tmp_path / "plan.json"
    res = run("optimize", str(EXAMPLES / "five_debris.toml"), "--agent", "ce-out-of-plane-auto", "--seed", "4",
              "--json", "--out", str(plan_path))
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert set(data) == {"agent", "objective", "pc_max", "plan", "outcome", "outcome_without_maneuver", "verdict",
                         "reward", "evaluations", "wall_s", "message", "stopped", "confirmation", "rescreen"}
    assert set(data["stopped"]) <= {"iterations", "sigma_min"} and data["stopped"]  # why cross-entropy stopped
    assert data["agent"] == "ce-out-of-plane-auto" and data["evaluations"] > 100
    assert data["plan"] and set(data["plan"][0]) == {"epoch_mjd2000", "dv_rtn_mps"}
    nominal = json.loads(run("simulate", str(EXAMPLES / "five_debris.toml"), "--json").stdout)["outcome"]
    assert data["outcome"]["reward"] > nominal["reward"]
    assert data["outcome_without_maneuver"] == nominal
    # the written plan simulates to the same outcome
    again = json.loads(run("simulate", str(EXAMPLES / "five_debris.toml"), "--plan", str(plan_path),
                           "--json").stdout)["outcome"]
    assert again["reward"] == pytest.approx(data["outcome"]["reward"], rel=1e-9)
    tables = run("optimize", str(EXAMPLES / "five_debris.toml"), "--agent", "gs")
    assert tables.returncode == 0 and "Maneuver plan" in tables.stdout and "Conjunctions with the plan" in tables.stdout
    bad = run("optimize", str(EXAMPLES / "five_debris.toml"), "--agent", "guess")
    assert bad.returncode == 2 and "guess" in bad.stderr and "ce-out-of-plane-auto" in bad.stderr


def test_generate_is_reproducible(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        res = run("generate", "--count", "3", "--objects", "4", "--seed", "9", "--out", str(out))
        assert res.returncode == 0, res.stderr
    files = sorted(p.name for p in a.iterdir())
    assert len(files) == 3
    for name in files:
        assert (a / name).read_text() == (b / name).read_text()
    res = run("simulate", str(a / files[0]), "--json")
    assert res.returncode == 0 and len(json.loads(res.stdout)["outcome"]["conjunctions"]) >= 1


def test_benchmark_writes_table_and_records(tmp_path):
    common = ("benchmark", "--situations", "2", "--objects", "4", "--seed", "3", "--agents",
              "baseline,gs,ce-in-plane-half", "--json")
    res = run(*common, "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["situations"] == 2 and set(data["agents"]) == {"baseline", "gs", "ce-in-plane-half"}
    row = data["agents"]["ce-in-plane-half"]
    assert set(row) == {"top10", "within_thresholds", "over_baseline", "over_gs", "pc_le_1e-4", "pc_le_2e-4",
                        "pc_le_1e-3", "mean_wall_s", "mean_fuel_mps"}
    assert data["agents"]["baseline"]["over_baseline"] is None and 0 <= row["top10"] <= 100
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    assert len(lines) == 6 and {json.loads(x)["agent"] for x in lines} == set(data["agents"])
    assert (tmp_path / "distributions.png").stat().st_size > 10_000
    assert (tmp_path / "table3.csv").read_text().startswith("agent,top10,")
    # one worker or two: the same records
    again = run(*common, "--workers", "2")
    assert json.loads(again.stdout)["agents"]["ce-in-plane-half"]["mean_fuel_mps"] == row["mean_fuel_mps"]


def test_unusable_output_directories_are_one_line_errors(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for args in (("generate", "--count", "1", "--out", str(blocker / "sub")),
                 ("benchmark", "--situations", "1", "--agents", "gs", "--out", str(blocker / "sub"))):
        res = run(*args)
        assert res.returncode == 2 and "Traceback" not in res.stderr
        assert "--out" in res.stderr and "cannot create the directory" in res.stderr


def test_a_plan_that_does_not_mitigate_says_so_and_exits_3(tmp_path):
    """Issue 14, bug 2: with a 1 mm/s dv cap every conjunction of five_debris stays dangerous, and
    optimize exited 0 without a word, batch recorded "done". Now a verdict line names the conjunctions
    above the threshold and the dv cap, the exit status is 3 (documented in the README), the JSON
    carries the verdict, and batch records "unmitigated"."""
    text = (EXAMPLES / "five_debris.toml").read_text()
    assert "max_dv_per_impulse_mps" in text
    capped = tmp_path / "capped.toml"
    capped.write_text("\n".join("max_dv_per_impulse_mps = 0.001" if line.startswith("max_dv_per_impulse_mps")
                                else line for line in text.splitlines()) + "\n")
    res = run("optimize", str(capped), "--agent", "gs")
    assert res.returncode == 3, res.stderr
    assert "verdict: NOT mitigated" in res.stdout and "dv cap per impulse, 0.001 m/s" in res.stdout
    assert "DEBRIS" in res.stdout.split("verdict:")[1]
    data = json.loads(run("optimize", str(capped), "--agent", "gs", "--json").stdout)
    assert data["verdict"]["status"] == "unmitigated" and len(data["verdict"]["above_threshold"]) == 5
    good = run("optimize", str(EXAMPLES / "five_debris.toml"), "--agent", "gs")
    assert good.returncode == 0 and "verdict: mitigated" in good.stdout
    batch = run("batch", str(capped), str(EXAMPLES / "five_debris.toml"), "--agent", "gs", "--out", str(tmp_path / "b"))
    assert batch.returncode == 3, batch.stderr
    lines = [json.loads(line) for line in (tmp_path / "b" / "results.jsonl").read_text().splitlines()]
    assert sorted(r["status"] for r in lines) == ["done", "unmitigated"]
    assert "1 not mitigated" in batch.stdout


# ----------------------------------------------------------------------------- start-up (issue 14, item 8)

_HEAVY = ("numba", "scipy", "cma", "matplotlib", "dask", "spacenav.engine", "spacenav.agents")


def test_help_and_version_import_no_numerical_module():
    """--help and --version answer without numba, scipy, cma or matplotlib (~2 s of imports;
    timings in benchmarks/bench_cli.py, docs/performance.md)."""
    code = ("import sys\nfrom spacenav.cli.main import app\nfrom typer.testing import CliRunner\n"
            "for args in (['--help'], ['--version'], ['optimize', '--help'], ['cdm', '--help']):\n"
            "    assert CliRunner().invoke(app, args).exit_code == 0, args\n"
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {_HEAVY!r} or m in {_HEAVY!r}))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]", done.stdout


def test_the_help_lists_the_registered_agents_and_pc_methods():
    """The names the help shows without importing the registries are the registries' own."""
    from spacenav.agents import AGENTS, DEFAULT_AGENT
    from spacenav.collision import PC_METHODS
    from spacenav.plugin_names import AGENT_NAMES, PC_METHOD_NAMES, PROPAGATOR_NAMES
    from spacenav.propagation import PROPAGATORS

    assert tuple(AGENTS) == AGENT_NAMES and tuple(PC_METHODS) == PC_METHOD_NAMES
    assert tuple(PROPAGATORS) == PROPAGATOR_NAMES
    assert DEFAULT_AGENT in AGENTS
    text = run("optimize", "--help").stdout
    assert all(name in text.replace("\n", " ") for name in ("auto", "gs-ce", "cmaes"))


def test_the_first_run_says_it_is_compiling(tmp_path):
    """With an empty kernel cache a module's kernels count as uncompiled until first called, and
    the command says it compiles (a tiny kernel, its own cache directory)."""
    (tmp_path / "tiny_kernels.py").write_text("from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n"
                                              "    return 2.0 * x\n")
    code = ("import sys, tiny_kernels\nfrom spacenav.kernel_cache import uncompiled_modules\n"
            "before = uncompiled_modules([tiny_kernels])\ntiny_kernels.twice(1.0)\n"
            "print(before, uncompiled_modules([tiny_kernels]))\n")
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert done.stdout.split() == ["['tiny_kernels']", "[]"]


def test_a_command_says_when_it_compiles_the_kernels(monkeypatch):
    from typer.testing import CliRunner

    import spacenav.kernel_cache
    from spacenav.cli.main import app

    example = EXAMPLES / "five_debris.toml"
    monkeypatch.setattr(spacenav.kernel_cache, "uncompiled_modules", lambda modules: ["spacenav.core.kepler"])
    result = CliRunner().invoke(app, ["simulate", str(example), "--json"])
    assert result.exit_code == 0
    assert "compiling numerical kernels (first run only" in result.stderr
    monkeypatch.setattr(spacenav.kernel_cache, "uncompiled_modules", lambda modules: [])
    assert "compiling" not in CliRunner().invoke(app, ["simulate", str(example), "--json"]).stderr


# ----------------------------------------------------------------------------- terminal width (issue 14, item 7)

def _at_width(columns: int, *args: str) -> str:
    import os

    done = subprocess.run([sys.executable, "-m", "spacenav.cli.main", *args], capture_output=True, text=True,
                          env={**os.environ, "COLUMNS": str(columns)}, timeout=300)
    assert done.returncode in (0, 3), done.stderr
    lines = done.stdout.splitlines()
    assert max(len(line.rstrip()) for line in lines) <= columns, [line for line in lines if len(line) > columns]
    return done.stdout


@pytest.mark.parametrize("columns", [80, 200])
def test_tables_show_pc_miss_tca_and_dv_in_full_at_any_width(columns):
    """At 80 columns the secondary columns go (and the caption says so), never a digit of a Pc, a
    miss distance, a TCA or a delta-v; at 200 everything is there."""
    from spacenav.epochs import mjd2000_to_iso

    example = str(EXAMPLES / "five_debris.toml")
    optimized = json.loads(run("optimize", example, "--json").stdout)
    text = _at_width(columns, "optimize", example)
    for c in optimized["outcome"]["conjunctions"]:
        for cell in (f"{c['pc']:.4g}", f"{c['miss_distance_m']:.3f}", mjd2000_to_iso(c["tca_mjd2000"])):
            assert cell in text, cell
    for impulse in optimized["plan"]:
        assert " ".join(f"{x:+.4f}" for x in impulse["dv_rtn_mps"]) in text
        assert mjd2000_to_iso(impulse["epoch_mjd2000"]) in text
    first = optimized["outcome"]["conjunctions"][0]
    wide = f"{first['tca_mjd2000']:.7f}" in text and f"{first['relative_speed_mps']:.1f}" in text
    assert wide == (columns == 200)
    assert ("left out at 80 columns" in text) == (columns == 80)

    cdms = [str(p) for p in sorted((Path(__file__).parent / "data" / "cdm").glob("cara_0*.cdm"))]
    assessed = json.loads(run("cdm", *cdms, "--json").stdout)["conjunctions"]
    text = _at_width(columns, "cdm", *cdms)
    for a in assessed:
        for cell in (f"{a['pc']:.4g}", f"{a['cdm_pc']:.4g}", f"{a['miss_distance_m']:.1f}", a["tca_utc"]):
            assert cell in text, cell


# ----------------------------------------------------------------------------- machine output (issue 14, item 10)

def test_json_conjunctions_carry_utc_danger_and_threshold_and_optimize_the_unmaneuvered_outcome():
    from spacenav.epochs import mjd2000_to_iso
    from spacenav.io.scenario import read_scenario

    example = str(EXAMPLES / "five_debris.toml")
    threshold = read_scenario(EXAMPLES / "five_debris.toml").danger_pc
    simulated = json.loads(run("simulate", example, "--json").stdout)["outcome"]
    optimized = json.loads(run("optimize", example, "--json").stdout)
    for outcome in (simulated, optimized["outcome"], optimized["outcome_without_maneuver"]):
        assert outcome["conjunctions"]
        for c in outcome["conjunctions"]:
            assert c["tca_utc"] == mjd2000_to_iso(c["tca_mjd2000"])
            assert c["pc_threshold"] == threshold and c["dangerous"] == (c["pc"] > threshold)
    assert optimized["outcome_without_maneuver"]["total_pc"] == simulated["total_pc"]
    assert all(c["dangerous"] for c in simulated["conjunctions"])  # five dangerous debris
    assert not any(c["dangerous"] for c in optimized["outcome"]["conjunctions"])


# ----------------------------------------------------------------------------- CDMs everywhere (issue 14, item 9)

def test_convert_writes_the_situation_of_cdms(tmp_path):
    """The converted CDM situation is the one `cdm` builds: same Pc (the CDM's geometry)."""
    terra = Path(__file__).parent / "data" / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
    target = tmp_path / "terra.toml"
    assert run("convert", str(terra), str(target)).returncode == 0
    simulated = json.loads(run("simulate", str(target), "--json").stdout)["outcome"]
    assessed = json.loads(run("cdm", str(terra), "--json").stdout)["conjunctions"][0]
    assert simulated["total_pc"] == pytest.approx(assessed["pc"], rel=1e-6)
    mixed = run("convert", str(terra), str(EXAMPLES / "five_debris.toml"), str(tmp_path / "x.toml"))
    assert mixed.returncode == 2 and "SOURCES" in mixed.stderr


def test_batch_writes_an_opm_and_an_oem_per_situation(tmp_path):
    import ccsds_ndm

    terra = Path(__file__).parent / "data" / "cdm" / "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
    out = tmp_path / "out"
    done = run("batch", str(terra), str(EXAMPLES / "five_debris.toml"), "--out", str(out), "--ccsds",
               "--agent", "ce-out-of-plane-auto")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(records) == 2
    for record in records:
        opm, oem = (Path(p) for p in record["written"])
        assert opm.suffix == ".opm" and oem.suffix == ".oem" and opm.with_suffix(".json").exists()
        blocks = ccsds_ndm.from_file(str(opm)).segment.data.maneuver_parameters
        assert len(blocks) == len(record["plan"])
        dv = [[b.man_dv_1 * 1e3, b.man_dv_2 * 1e3, b.man_dv_3 * 1e3] for b in blocks]
        np.testing.assert_allclose(dv, [i["dv_rtn_mps"] for i in record["plan"]], rtol=1e-12)
        assert len(ccsds_ndm.from_file(str(oem)).segments[0].data.state_vector_numpy) > 10
    cdm_record = next(r for r in records if r["situation"].startswith("cdm:"))
    assert ccsds_ndm.from_file(cdm_record["written"][0]).segment.metadata.object_id == "1999-068A"


def test_simulate_and_optimize_take_the_propagator_from_the_command_line():
    """--propagator numerical moves the example by J2..J6 (the example's debris were placed for two-body
    motion: its passes move away); an unknown name is a usage error with the closest known one."""
    kepler = json.loads(run("simulate", str(EXAMPLES / "five_debris.toml"), "--json").stdout)["outcome"]
    numerical = run("simulate", str(EXAMPLES / "five_debris.toml"), "--json", "--propagator", "numerical")
    assert numerical.returncode == 0, numerical.stderr
    moved = json.loads(numerical.stdout)["outcome"]
    assert moved["total_pc"] < kepler["total_pc"] and moved["conjunctions"] != kepler["conjunctions"]
    bad = run("optimize", str(EXAMPLES / "five_debris.toml"), "--propagator", "sgp5")
    assert bad.returncode == 2 and "did you mean 'sgp4'" in bad.stderr and "command line" in bad.stderr

