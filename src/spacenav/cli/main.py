"""The ``spacenav`` command."""

from __future__ import annotations

import contextlib
import functools
import os
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape as escape_markup
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from .. import __version__, strict_json
from ..constants import DENSITY_MODELS
from ..errors import ScenarioError, SpaceNavError
from ..plugin_names import AGENT_NAMES, DEFAULT_AGENT, PC_METHOD_NAMES, PROPAGATOR_NAMES

if TYPE_CHECKING:
    from ..engine import Environment

# The numerical modules (numba, scipy, cma, matplotlib: ~2 s) are imported by the commands that use
# them, so that --help and --version answer at once (benchmarks/bench_cli.py).

#: exit status of a command whose plan leaves a conjunction dangerous (spacenav.verdict, README)
EXIT_NOT_MITIGATED = 3

app = typer.Typer(
    name="spacenav",
    help="SpaceNav: plan satellite collision-avoidance maneuvers.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _console() -> Console:
    """The terminal's console; when output is piped, 150 columns (or $COLUMNS when set). Tables
    fit it without cutting a number (spacenav.cli.render.fitted_table)."""
    return Console() if sys.stdout.isatty() or os.environ.get("COLUMNS") else Console(width=150)


def _check_agent(name: str) -> None:
    from ..agents import get_agent

    get_agent(name)


def _note_first_compile() -> None:
    """Say so on stderr when the numerical kernels are about to compile (the first run after an
    install, about a minute; spacenav.kernel_cache)."""
    from ..collision import encounter
    from ..core import frames, kepler
    from ..kernel_cache import uncompiled_modules

    if uncompiled_modules([kepler, frames, encounter]):  # what every command that computes uses
        Console(stderr=True).print("compiling numerical kernels (first run only, about a minute)", style="yellow",
                                   highlight=False)


def user_errors(func):
    """Print a SpaceNavError as one line on stderr and exit with status 2."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except SpaceNavError as err:
            print(f"spacenav: error: {err}", file=sys.stderr)
            raise typer.Exit(2) from None

    return wrapper


PROPAGATOR_OVERRIDE = typer.Option("--propagator", help="Override the scenario's propagator "
                                   f"({', '.join(PROPAGATOR_NAMES)}; numerical: J2..J6, drag, solar pressure)")


MODEL_OPTION = typer.Option("--model", help="The policy network of the nn and nn-auto agents (a spacenav "
                            "train model; default the shipped one)")


OBJECT_PARAMETERS_OPTION = typer.Option("--object-parameters", help="Object files (spacenav tune --out) whose "
                                         "ballistic and solar-pressure coefficients replace those of the "
                                         "situation's objects of the same NORAD number (or name); repeatable")


def _object_parameters(paths: list[Path] | None, propagator: str, density_model: str) -> list:
    """The objects of --object-parameters files (:func:`spacenav.io.scenario.read_object_file`); a
    warning on stderr when the situation will not use their coefficients as they were tuned: a
    propagator without drag, or another density model (docs/tuning.md: B is biased by up to 4x)."""
    from ..io.scenario import read_object_file

    out = []
    for path in paths or []:
        obj, provenance = read_object_file(path, with_provenance=True)
        tuned_with = provenance.get("density_model")
        note = None
        if propagator != "numerical":
            note = f"the {propagator} propagator has no drag or solar pressure: its coefficients are not used"
        elif tuned_with and tuned_with != density_model:
            note = (f"its coefficients were tuned with the {tuned_with} atmosphere and this situation uses "
                    f"{density_model}: a B is only right in the density model it was fitted with (docs/tuning.md)")
        if note:
            Console(stderr=True).print(f"warning: {escape_markup(str(path))}: {escape_markup(note)}", style="yellow",
                                       highlight=False, soft_wrap=True)  # one line, whatever the width
        out.append(obj)
    return out


EXECUTION_ERROR_OPTION = typer.Option("--execution-error", help="The burns' execution error, 1-sigma, as "
                                       "MAGNITUDE_PERCENT,POINTING_DEG (e.g. 3,1): it widens the protected "
                                       "object's covariance after each burn (replaces the scenario's)")


@app.command()
@user_errors
def simulate(
    scenario: Annotated[Path, typer.Argument(help="Scenario file: .toml, .json or the original's .env")],
    plan: Annotated[Path | None, typer.Option("--plan", help="Plan file: .json, .csv or an action table")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables")] = False,
    pc_method: Annotated[str | None, typer.Option("--pc-method", help="Override the scenario's Pc method "
                                                  f"({', '.join(sorted(PC_METHOD_NAMES))})")] = None,
    screening_distance_m: Annotated[float | None, typer.Option("--screening-distance-m", help="Override the "
                                                               "screening distance (m)")] = None,
    propagator: Annotated[str | None, PROPAGATOR_OVERRIDE] = None,
    execution_error: Annotated[str | None, EXECUTION_ERROR_OPTION] = None,
    object_parameters: Annotated[list[Path] | None, OBJECT_PARAMETERS_OPTION] = None,
) -> None:
    """Simulate a situation, without or with a maneuver plan: conjunctions and result values."""
    from ..io.plans import read_plan
    from ..planning import simulate as simulate_plan
    from .render import print_simulation

    overrides = {k: v for k, v in (("pc_method", pc_method), ("screening_distance_m", screening_distance_m),
                                   ("propagator", propagator)) if v is not None}
    _, env = _load(scenario, overrides, execution_error=execution_error, object_parameters=object_parameters)
    sim = simulate_plan(env, read_plan(plan, env) if plan is not None else None, source=str(plan))
    if as_json:
        print(strict_json.dumps(sim.to_json_dict()))
        return
    print_simulation(_console(), env, sim.plan, sim.outcome, sim.outcome_without_maneuver)
    for note in sim.warnings:
        Console(stderr=True).print(f"warning: {escape_markup(note)}", style="yellow", highlight=False)


def _make_directory(path: Path) -> None:
    """Create an output directory, or say in one line why it cannot be."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SpaceNavError(f"cannot create the directory: {err.strerror}", field="--out", value=str(path)) from None


def _load(scenario: Path, overrides: dict, objective: str = "reward", pc_max: float | None = None,
          execution_error: str | None = None, object_parameters: list[Path] | None = None) -> tuple:
    """Read a scenario, apply command-line model overrides, the objective, an --execution-error and
    --object-parameters files, build its Environment."""
    from ..engine import Environment, model_plugins
    from ..io.scenario import read_scenario

    _check_objective(objective, pc_max)
    execution = _execution_error(execution_error)
    situation = read_scenario(scenario).with_objective(objective, pc_max)
    if execution is not None:
        situation = situation.with_requirements(execution_error=execution)
    if overrides:
        try:
            situation = situation.with_model(**overrides)
            model_plugins(situation.model)
        except SpaceNavError as err:
            raise err.with_source("command line") from None
    tuned = _object_parameters(object_parameters, situation.model.propagator, situation.model.density_model)
    for path, obj in zip(object_parameters or [], tuned, strict=True):
        situation = situation.with_object_parameters([obj], source=str(path))
    _note_first_compile()
    try:
        return situation, Environment(situation)
    except SpaceNavError as err:
        raise err.with_source(str(scenario)) from None


OBJECTIVE_OPTION = typer.Option("--objective", help="What the plan is made for: 'reward' (the situation's "
                                 "reward, the paper's by default) or 'min-dv' (the smallest total dv that brings the "
                                 "total Pc to --pc-max or below within the deviation limits)")
PC_MAX_OPTION = typer.Option("--pc-max", help="Pc the plan must reach: replaces the situation's Pc threshold "
                             "(default: the scenario's, 1e-4 for CDMs)")


def _execution_error(text: str | None):
    """The ExecutionError of an --execution-error value, or None; a usage error naming the option."""
    from ..model import ExecutionError

    if text is None:
        return None
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        magnitude, pointing = (float(x) for x in parts)
    except ValueError:
        raise SpaceNavError("must be MAGNITUDE_PERCENT,POINTING_DEG, e.g. 3,1", field="--execution-error",
                            value=text) from None
    try:
        return ExecutionError(magnitude, pointing)
    except SpaceNavError as err:  # the option's own name and text, the model's reason
        raise SpaceNavError(f"{err.field}: {err.reason}", field="--execution-error", value=text) from None


def _check_objective(objective: str, pc_max: float | None) -> None:
    """A bad --objective or --pc-max is a usage error naming the option, before any file is read."""
    from ..model import check_objective

    try:
        check_objective(objective, pc_max)
    except SpaceNavError as err:
        option = {"objective": "--objective", "pc_max": "--pc-max"}.get(err.field or "", err.field)
        raise SpaceNavError(err.reason, field=option, value=err.value) from None


PROPAGATOR_OPTION = typer.Option("--propagator", help="How the plan's situation moves: kepler (two-body) or "
                                  "numerical (J2..J6 and drag, with the CDMs' CD_AREA_OVER_MASS; docs/engine.md)")
CATALOG_OPTION = typer.Option("--catalog", help="Re-screen the plan against this TLE/OMM catalog (the protected "
                              "object must be in it, by its NORAD id)")
RESCREEN_KM_OPTION = typer.Option("--rescreen-km", min=0.01, help="Screening distance of the re-screen (km)")
DUPLICATES_OPTION = typer.Option("--duplicates", help="A catalog with several element sets of one NORAD id (a TLE "
                                  "history): error (default), latest (the newest set of each object) or keep (all)")
MAX_ROUNDS_OPTION = typer.Option("--max-rounds", min=1, max=10, help="Most plans made while re-screening finds new "
                                 "dangerous objects")


@app.command()
@user_errors
def optimize(
    scenario: Annotated[Path, typer.Argument(help="Scenario file: .toml, .json or the original's .env")],
    agent: Annotated[str, typer.Option("--agent", help=f"Agent ({', '.join(AGENT_NAMES)})")] = DEFAULT_AGENT,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of every random choice")] = 0,
    maneuvers: Annotated[int, typer.Option("--maneuvers", min=1, max=10, help="Impulses per plan")] = 1,
    return_impulse: Annotated[bool, typer.Option("--return", help="Add the impulse that brings the orbit "
                                                 "back after the last dangerous conjunction")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write the plan (.json or .csv)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables")] = False,
    pc_method: Annotated[str | None, typer.Option("--pc-method", help="Override the scenario's Pc method")] = None,
    catalog: Annotated[Path | None, CATALOG_OPTION] = None,
    duplicates: Annotated[str, DUPLICATES_OPTION] = "error",
    rescreen_km: Annotated[float, RESCREEN_KM_OPTION] = 10.0,
    max_rounds: Annotated[int, MAX_ROUNDS_OPTION] = 3,
    objective: Annotated[str, OBJECTIVE_OPTION] = "reward",
    pc_max: Annotated[float | None, PC_MAX_OPTION] = None,
    propagator: Annotated[str | None, PROPAGATOR_OVERRIDE] = None,
    execution_error: Annotated[str | None, EXECUTION_ERROR_OPTION] = None,
    object_parameters: Annotated[list[Path] | None, OBJECT_PARAMETERS_OPTION] = None,
    model: Annotated[Path | None, MODEL_OPTION] = None,
) -> None:
    """Find the maneuver plan that maximizes the situation's reward, or with --objective min-dv the
    cheapest that meets --pc-max (with --catalog: re-screened against the whole catalog, planning
    again while it meets a dangerous object outside the situation)."""
    from ..io.plans import write_plan

    _check_agent(agent)
    _use_model(model)
    overrides = {k: v for k, v in (("pc_method", pc_method), ("propagator", propagator)) if v is not None}
    _, env = _load(scenario, overrides, objective, pc_max, execution_error, object_parameters)
    from ..planning import plan_situation

    run, rescreen = _planner(agent, seed, maneuvers, return_impulse, as_json, catalog, duplicates, rescreen_km,
                             max_rounds)
    planned = plan_situation(env, run, **rescreen)
    if out is not None:
        write_plan(planned.result.plan, out)
    if as_json:
        print(strict_json.dumps(planned.to_json_dict()))
    else:
        _print_result(planned)
        if out is not None:
            Console(stderr=True).print(f"wrote {out}")
    if not planned.result.verdict.mitigated:
        raise typer.Exit(EXIT_NOT_MITIGATED)


def _use_model(model: Path | None) -> None:
    """Make ``model`` the nn agents' network, in this process and in the processes it starts (the
    ``SPACENAV_MODEL`` variable: batch workers); an error naming the file if it is not a model."""
    if model is None:
        return
    from ..rl.agent import MODEL_VARIABLE, use_network

    use_network(model)  # read now: a bad file is reported before any work
    os.environ[MODEL_VARIABLE] = str(model.resolve())


def _planner(agent: str, seed: int, maneuvers: int, return_impulse: bool, quiet: bool, catalog: Path | None,
             duplicates: str, rescreen_km: float, max_rounds: int) -> tuple:
    """What :func:`spacenav.planning.plan_situation` needs from the options: the optimizer (with a
    progress bar unless ``quiet``) and the re-screen options (the catalog read with --duplicates,
    the distance, the rounds, a line per round on stderr); no catalog: a note that there is none."""
    def run(on: Environment):
        return _run_agent(on, agent, seed, maneuvers, return_impulse, quiet)

    if catalog is None:
        if not quiet:
            Console(stderr=True).print("note: the plan is not re-screened against a catalog (give --catalog)",
                                       style="dim", highlight=False)
        return run, {}
    from ..catalog import load_catalog

    objects = load_catalog(catalog, duplicates=duplicates, option="--duplicates")
    err = Console(stderr=True)

    def on_round(k: int, report, added: list[str]) -> None:
        if quiet:
            return
        bad = report.uncounted_dangerous
        if not bad:
            err.print(f"re-screen {k}: every dangerous approach is counted in the reward (re-screened total Pc "
                      f"{report.total_pc:.3g})", highlight=False)
            return
        worst = max(bad, key=lambda a: a.pc)
        text = (f"re-screen {k}: {len(bad)} dangerous approach(es) not counted in the reward (worst "
                f"{worst.name} ({worst.norad}) at {worst.tca_utc}, Pc {worst.pc:.3g}"
                f"{', created by the maneuver' if worst.created else ''})")
        err.print(escape_markup(text + (f"; added {', '.join(added)}; planning again" if added else
                                        f"; stopping after {k} round(s)")), style="yellow", highlight=False)

    return run, {"catalog": objects, "rescreen_m": rescreen_km * 1e3, "max_rounds": max_rounds,
                 "on_round": on_round}


def _print_result(planned) -> None:
    """The plan, the before/after tables and result values, the re-screen, a one-line summary and
    the verdict of a :class:`spacenav.planning.Planned`."""
    from .render import print_rescreen, print_simulation

    env, result, rescreened = planned.environment, planned.result, planned.rescreened
    console = _console()
    print_simulation(console, env, result.plan if result.plan.impulses else None, result.outcome,
                     result.outcome_without_maneuver)
    if rescreened is not None:
        print_rescreen(console, rescreened)
        left = rescreened.report.uncounted_dangerous
        if left:
            Console(stderr=True).print(f"warning: after {len(rescreened.reports)} round(s) the plan still has "
                                       f"{len(left)} dangerous approach(es) not counted in its reward (see the "
                                       "re-screen table; --max-rounds)", style="yellow", highlight=False)
    summary = (f"{result.agent}: reward {result.reward:.6g}, {result.evaluations} plans evaluated in "
               f"{result.wall_s:.2f} s")
    console.print(summary + (f"; {escape_markup(result.message)}" if result.message else ""), highlight=False)
    judged = result.verdict
    console.print(escape_markup(judged.line()), style="green" if judged.mitigated else "bold red", highlight=False)


def _counted_progress(name: str, *, disable: bool = False, info: bool = False) -> Progress:
    """A progress bar on stderr for counted work: done/total, elapsed and remaining time (and the
    task's ``info`` field when ``info``)."""
    columns = [TextColumn(f"[bold]{name}[/] {{task.description}}"), BarColumn(), MofNCompleteColumn(),
               *([TextColumn("{task.fields[info]}")] if info else []), TimeElapsedColumn(), TextColumn("ETA"),
               TimeRemainingColumn()]
    return Progress(*columns, console=Console(stderr=True), transient=True, disable=disable)


def _run_agent(env: Environment, agent: str, seed: int, maneuvers: int, return_impulse: bool, quiet: bool):
    """Optimize with a rich progress bar on stderr (iteration, best reward), none when ``quiet``."""
    from ..agents import optimize as run_optimize

    if quiet:
        return run_optimize(env, agent, seed=seed, maneuvers=maneuvers, return_impulse=return_impulse)
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.fields[info]}"),
                  TimeElapsedColumn(), console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(agent, total=None, info="")

        def progress(iteration: int, best: float, evaluations: int) -> None:
            bar.update(task, advance=1, info=f"iteration {iteration}, best reward {best:.4g}, {evaluations} plans")

        return run_optimize(env, agent, seed=seed, maneuvers=maneuvers, return_impulse=return_impulse,
                            progress=progress)


@app.command()
@user_errors
def generate(
    count: Annotated[int, typer.Option("--count", min=1, help="Situations to draw")] = 10,
    objects: Annotated[int, typer.Option("--objects", min=1, max=1000, help="Objects per situation")] = 10,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed (same seed, same files)")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Directory for the TOML scenarios")] = Path("situations"),
    propagator: Annotated[str, typer.Option("--propagator", help="kepler (the paper's two-body motion) or "
                                            "numerical (J2..J6 and drag: the conjunctions are placed on the "
                                            "numerical trajectory)")] = "kepler",
) -> None:
    """Draw dangerous situations of the paper's experiment (Appendix A) and write them as TOML."""
    from ..generator import GENERATOR_PROPAGATORS, generate_situations
    from ..io.scenario import write_scenario

    if propagator not in GENERATOR_PROPAGATORS:
        raise ScenarioError(f"unknown propagator for the generator (known: {', '.join(GENERATOR_PROPAGATORS)})",
                            field="--propagator", value=propagator)
    _make_directory(out)
    for situation in generate_situations(seed, count, objects, propagator):
        write_scenario(situation, out / f"{situation.name}.toml")
    Console(stderr=True).print(f"wrote {count} situations to {out}")


@app.command()
@user_errors
def benchmark(
    situations: Annotated[int, typer.Option("--situations", min=1, help="Generated situations")] = 100,
    objects: Annotated[int, typer.Option("--objects", min=1, max=1000, help="Objects per situation")] = 10,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of the situations and the agents")] = 0,
    agents: Annotated[str | None, typer.Option("--agents", help="Comma-separated agents (default: all)")] = None,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Dask worker processes (1: in this "
                                         "process)")] = 1,
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="Run on a running Dask cluster, e.g. "
                                                  "tcp://10.0.0.5:8786")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Directory for table3.md/.csv, results.jsonl "
                                             "and distributions.png")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of the table")] = False,
) -> None:
    """The paper's Table 3: every agent on generated dangerous situations."""
    from .. import benchmark as bench
    from ..generator import generate_situations

    names = list(AGENT_NAMES) if agents is None else [a.strip() for a in agents.split(",") if a.strip()]
    for name in names or [agents]:  # an empty list names no agent: report the value given
        _check_agent(name)
    if out is not None:
        _make_directory(out)  # before the work, not after it
    cases = generate_situations(seed, situations, objects)
    with _counted_progress("benchmark", disable=as_json) as bar:
        task = bar.add_task("situations", total=len(cases))
        records = bench.run_benchmark(cases, names, seed=seed, workers=workers, scheduler=scheduler,
                                      progress=lambda done: bar.update(task, completed=done))
    table = bench.table3(records)
    if out is not None:
        try:
            bench.write_outputs(records, table, out)
        except OSError as err:
            raise SpaceNavError(f"cannot write the results: {err.strerror}", field="--out", value=str(out)) from None
    if as_json:
        print(strict_json.dumps({"situations": situations, "agents": table}))
        return
    print(bench.report_markdown(records))
    if out is not None:
        Console(stderr=True).print(f"wrote {out}/table3.md, table3.csv, results.jsonl, distributions.png")


@app.command()
@user_errors
def cdm(
    files: Annotated[list[Path], typer.Argument(help="CCSDS CDM files (KVN or XML)")],
    method: Annotated[str, typer.Option("--method",
                                        help=f"Pc method ({', '.join(sorted(PC_METHOD_NAMES))})")] = "foster",
    hbr: Annotated[float | None, typer.Option("--hbr", min=0.0, help="Hard-body radius (m) for CDMs that give none "
                                              "(no HBR or Exclusion Volume Radius comment)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables")] = False,
    plan_it: Annotated[bool, typer.Option("--optimize", help="Plan the avoidance of the situation the CDMs "
                                          "describe (one primary; the newest CDM per secondary)")] = False,
    agent: Annotated[str, typer.Option("--agent", help=f"Agent ({', '.join(AGENT_NAMES)})")] = DEFAULT_AGENT,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of every random choice")] = 0,
    earliest: Annotated[str | None, typer.Option("--earliest", help="Earliest maneuver epoch: UTC "
                                                 "(2021-03-24T06:00:00) or MJD2000 days (default: the start)")] = None,
    lead_days: Annotated[float, typer.Option("--lead-days", min=0.01, help="The situation starts this long "
                                             "before the earliest TCA (days)")] = 1.0,
    opm: Annotated[Path | None, typer.Option("--opm", help="Write the plan as a CCSDS OPM (.xml: XML)")] = None,
    oem: Annotated[Path | None, typer.Option("--oem", help="Write the maneuvered trajectory as a CCSDS OEM")] = None,
    mass_kg: Annotated[float, typer.Option("--mass", min=0.001, help="Spacecraft mass for MAN_DELTA_MASS "
                                           "(kg)")] = 1000.0,
    isp_s: Annotated[float, typer.Option("--isp", min=1.0, help="Specific impulse for MAN_DELTA_MASS (s)")] = 220.0,
    catalog: Annotated[Path | None, CATALOG_OPTION] = None,
    duplicates: Annotated[str, DUPLICATES_OPTION] = "error",
    rescreen_km: Annotated[float, RESCREEN_KM_OPTION] = 10.0,
    max_rounds: Annotated[int, MAX_ROUNDS_OPTION] = 3,
    objective: Annotated[str, OBJECTIVE_OPTION] = "reward",
    pc_max: Annotated[float | None, PC_MAX_OPTION] = None,
    propagator: Annotated[str, PROPAGATOR_OPTION] = "kepler",
    execution_error: Annotated[str | None, EXECUTION_ERROR_OPTION] = None,
    density_model: Annotated[str, typer.Option("--density-model", help="With --propagator numerical: the "
                                               "atmosphere (exponential, nrlmsise00: NRLMSISE-00 with the space "
                                               "weather of the day, none)")] = "exponential",
    object_parameters: Annotated[list[Path] | None, OBJECT_PARAMETERS_OPTION] = None,
) -> None:
    """Our Pc of each CDM's conjunction beside the CDM's own numbers; bad files are reported and skipped.
    With --optimize: the maneuver plan for the situation they describe (and --opm / --oem files)."""
    from ..collision import get_pc_method
    from ..io.cdm import CdmWarning, assess, read_cdm
    from ..model import DEFAULT_DANGER_PC

    get_pc_method(method, "--method")  # an unknown method is a usage error before any file is read
    _check_objective(objective, pc_max)
    execution = _execution_error(execution_error)
    if propagator not in ("kepler", "numerical"):
        raise SpaceNavError("a CDM situation moves by kepler or numerical", field="--propagator", value=propagator)
    if density_model not in DENSITY_MODELS:
        raise SpaceNavError(f"unknown density model (known: {', '.join(DENSITY_MODELS)})", field="--density-model",
                            value=density_model)
    numerical = {"propagator": propagator, "density_model": density_model,
                 "object_parameters": _object_parameters(object_parameters, propagator, density_model)}
    _note_first_compile()
    results, errors = [], []
    for path in files:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", CdmWarning)  # kept in the conjunction's warnings
                results.append(assess(read_cdm(path), method, hbr))
        except SpaceNavError as err:
            errors.append({"file": str(path), "message": str(err)})
    if as_json:
        danger_pc = DEFAULT_DANGER_PC if pc_max is None else pc_max
        out = {"conjunctions": [a.to_json_dict(danger_pc) for a in results], "errors": errors}
        if plan_it and results:
            out.update(_plan_from_cdms(results, hbr, agent, seed, earliest, lead_days, opm, oem, mass_kg, isp_s,
                                       True, method, catalog, duplicates, rescreen_km, max_rounds, objective, pc_max,
                                       numerical, execution))
        print(strict_json.dumps(out))
        if errors:
            raise typer.Exit(1)
        if plan_it and results and out["verdict"]["status"] != "mitigated":
            raise typer.Exit(EXIT_NOT_MITIGATED)
        return
    from .render import print_cdm_assessments

    print_cdm_assessments(_console(), results)
    err_console = Console(stderr=True)
    for a in results:
        for note in a.notes():
            err_console.print(f"warning: {escape_markup(a.conjunction.file)}: {escape_markup(note)}", style="yellow",
                              highlight=False)
    for e in errors:
        print(f"spacenav: error: {e['message']}", file=sys.stderr)
    planned = None
    if plan_it and results:
        planned = _plan_from_cdms(results, hbr, agent, seed, earliest, lead_days, opm, oem, mass_kg, isp_s, False,
                                  method, catalog, duplicates, rescreen_km, max_rounds, objective, pc_max, numerical,
                                  execution)
    if errors:
        raise typer.Exit(1)
    if planned is not None and planned["verdict"]["status"] != "mitigated":
        raise typer.Exit(EXIT_NOT_MITIGATED)


def _plan_from_cdms(results, hbr, agent, seed, earliest, lead_days, opm, oem, mass_kg, isp_s, quiet,
                    method, catalog, duplicates, rescreen_km, max_rounds, objective="reward", pc_max=None,
                    dynamics=None, execution_error=None) -> dict:
    """Plan the situation of the CDMs (:func:`spacenav.planning.plan_cdms`); print it (unless
    ``quiet``) and write the OPM / OEM; the JSON fields."""
    from ..planning import plan_cdms

    _check_agent(agent)
    run, rescreen = _planner(agent, seed, 1, False, quiet, catalog, duplicates, rescreen_km, max_rounds)
    with _cdm_options(earliest):
        planned = plan_cdms([a.conjunction for a in results], run, hbr_m=hbr, earliest_mjd2000=_epoch(earliest),
                            lead_days=lead_days, pc_method=method, objective=objective, pc_max=pc_max,
                            execution_error=execution_error, **(dynamics or {}), **rescreen)
    written = []
    if opm is not None:
        written.append(str(planned.write_opm(opm, mass_kg=mass_kg, isp_s=isp_s)))
    if oem is not None:
        written.append(str(planned.write_oem(oem)))
    if not quiet:
        _print_result(planned)
        for path in written:
            Console(stderr=True).print(f"wrote {path}")
    return {**planned.to_json_dict(), "written": written}


def _read_cdms(paths: list[Path]) -> list:
    """The CDMs' conjunctions (:func:`spacenav.io.cdm.read_cdm`); what the reader noticed is printed as
    one warning line per note on stderr, not as Python warnings. A bad file raises (exit status 2)."""
    from ..io.cdm import CdmWarning, read_cdm

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CdmWarning)  # kept in each conjunction's warnings
        cdms = [read_cdm(path) for path in paths]
    for conjunction in cdms:
        for note in conjunction.warnings:
            Console(stderr=True).print(f"warning: {escape_markup(conjunction.file)}: {escape_markup(note)}",
                                       style="yellow", highlight=False)
    return cdms


def _epoch(earliest: str | None) -> float | None:
    """--earliest (UTC or MJD2000 text) in MJD2000 days; a bad epoch names --earliest."""
    from ..epochs import parse_epoch

    return None if earliest is None else parse_epoch(earliest, "--earliest")


@contextlib.contextmanager
def _cdm_options(earliest: str | None):
    """An error about the earliest maneuver epoch names the option the user gave (--earliest)."""
    try:
        yield
    except SpaceNavError as err:
        if err.field == "earliest":
            raise SpaceNavError(err.reason.replace("a longer lead time", "--lead-days"), field="--earliest",
                                value=earliest) from None
        raise


def _situation_of_cdms(conjunctions, hbr: float | None, earliest: str | None, lead_days: float, method: str):
    """:func:`spacenav.io.cdm.situation_from_cdms` with the options of ``cdm`` and ``report``: --hbr (m),
    --earliest (UTC or MJD2000 text), --lead-days (days), --method; a bad epoch names --earliest."""
    from ..io.cdm import situation_from_cdms

    with _cdm_options(earliest):
        return situation_from_cdms(conjunctions, hbr_m=hbr, lead_days=lead_days, pc_method=method,
                                   earliest_mjd2000=_epoch(earliest))


@app.command()
@user_errors
def screen(
    catalog: Annotated[Path, typer.Option("--catalog", help="TLE file or OMM catalog (CelesTrak CSV, JSON, XML)")],
    protected: Annotated[int, typer.Option("--protected", help="NORAD catalog number of the protected object")],
    duplicates: Annotated[str, DUPLICATES_OPTION] = "error",
    start: Annotated[str | None, typer.Option("--start", help="Start: UTC (2026-07-10T00:00:00) or MJD2000 days "
                                              "(default: the protected object's element epoch)")] = None,
    days: Annotated[float, typer.Option("--days", min=1e-4, max=30.0, help="Length of the screening (days)")] = 1.0,
    threshold_km: Annotated[float, typer.Option("--threshold-km", min=1e-3, help="Report approaches closer than "
                                                "this (km)")] = 10.0,
    out: Annotated[Path | None, typer.Option("--out", help="Write the situation of the objects within the "
                                             "threshold (.toml or .json)")] = None,
    sigma_rtn_m: Annotated[str, typer.Option("--sigma-rtn-m", help="R,T,N position sigmas (m) given to every object "
                                             "in the situation (catalogs carry no covariance)")] = "200,1000,200",
    hbr: Annotated[float, typer.Option("--hbr", min=0.0, help="Hard-body radius (m) in the situation")] = 10.0,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Processes")] = 1,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of the table")] = False,
) -> None:
    """Screen one catalog object against all the others: every approach within the threshold, its
    true TCA and miss distance (SGP4)."""
    from ..catalog import load_catalog
    from ..catalog_screening import screen as run_screen
    from ..catalog_screening import situation_from_screen
    from ..epochs import parse_epoch
    from ..io.scenario import write_scenario

    try:
        sigmas = tuple(float(x) for x in sigma_rtn_m.split(","))
        if len(sigmas) != 3 or not all(0 <= x < 1e8 for x in sigmas):
            raise ValueError
    except ValueError:
        raise SpaceNavError("must be three non-negative numbers R,T,N (m)", field="--sigma-rtn-m",
                            value=sigma_rtn_m) from None
    objects = load_catalog(catalog, duplicates=duplicates, option="--duplicates")
    index = objects.index_of(protected)
    start_mjd = float(objects.epoch_mjd2000[index]) if start is None else parse_epoch(start, "--start")
    if out is not None and out.suffix.lower() not in (".toml", ".json"):
        raise SpaceNavError("the situation is written as .toml or .json", field="--out", value=str(out))
    _note_first_compile()
    with _counted_progress("screen", disable=as_json) as bar:
        task = bar.add_task("coarse grid", total=None)
        stages = {"coarse": "coarse grid (object chunks)", "refine": "refine (candidate windows)"}

        def progress(stage: str, done: int, total: int) -> None:
            bar.update(task, description=stages[stage], completed=done, total=total)

        result = run_screen(objects, index, start_mjd, days, threshold_m=threshold_km * 1e3, workers=workers,
                            progress=progress)
    if out is not None and result.approaches:
        write_scenario(situation_from_screen(result, objects, sigma_rtn_m=sigmas, hbr_m=hbr), out)
    written = out is not None and bool(result.approaches)
    if as_json:
        print(strict_json.dumps({**result.to_json_dict(), "written": str(out) if written else None}))
        return
    from .render import print_screen

    print_screen(_console(), result)
    if out is not None:
        Console(stderr=True).print(f"wrote {out}" if written else f"no approach: {out} not written")


@app.command()
@user_errors
def batch(
    inputs: Annotated[list[Path], typer.Argument(help="Scenario files (.toml, .json, .env), CCSDS CDMs (grouped by "
                                                 "primary object) or directories of them")],
    out: Annotated[Path, typer.Option("--out", help="Directory for results.jsonl and plans/ (a rerun resumes)")],
    agent: Annotated[str, typer.Option("--agent", help=f"Agent ({', '.join(AGENT_NAMES)})")] = DEFAULT_AGENT,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of every situation's agent")] = 0,
    maneuvers: Annotated[int, typer.Option("--maneuvers", min=1, max=10, help="Impulses per plan")] = 1,
    workers: Annotated[int | None, typer.Option("--workers", min=1, help="Start a Dask LocalCluster of this many "
                                                "worker processes")] = None,
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="Join a running Dask cluster, e.g. "
                                                  "tcp://10.0.0.5:8786")] = None,
    retry_failed: Annotated[bool, typer.Option("--retry-failed", help="Run the situations that failed in an "
                                               "earlier run into --out again")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as one JSON object")] = False,
    objective: Annotated[str, OBJECTIVE_OPTION] = "reward",
    pc_max: Annotated[float | None, PC_MAX_OPTION] = None,
    ccsds: Annotated[bool, typer.Option("--ccsds", help="Also write each plan as a CCSDS OPM and its maneuvered "
                                        "trajectory as an OEM (plans/*.opm, plans/*.oem)")] = False,
    model: Annotated[Path | None, MODEL_OPTION] = None,
) -> None:
    """Optimize many situations, one Dask task each; results stream to --out as JSON lines."""
    from ..batch import batch_inputs, check_pool, run_batch

    _check_agent(agent)
    _use_model(model)
    _check_objective(objective, pc_max)
    check_pool(workers, scheduler)
    items = batch_inputs(inputs)
    _note_first_compile()
    with _counted_progress("batch", disable=as_json, info=True) as bar:
        task = bar.add_task("situations", total=len(items), info="")

        def progress(record: dict, finished: int, total: int) -> None:
            bar.update(task, completed=finished, total=total, info=f"{record['situation']}: {record['status']}")

        summary = run_batch(items, agent, out, seed=seed, maneuvers=maneuvers, objective=objective, pc_max=pc_max,
                            workers=workers, scheduler=scheduler, retry_failed=retry_failed, ccsds=ccsds,
                            on_result=progress)
    if as_json:
        print(strict_json.dumps(summary.to_json_dict()))
    else:
        console = _console()
        console.print(f"{summary.done} done (mitigated), {len(summary.unmitigated)} not mitigated, "
                      f"{len(summary.failed)} failed, {summary.skipped} skipped (already in "
                      f"{escape_markup(str(out))}), {summary.wall_s:.1f} s", highlight=False)
        for situation, line in summary.unmitigated:
            console.print(f"  not mitigated: {escape_markup(situation)}: {escape_markup(line)}", highlight=False,
                          style="red")
        for situation, error in summary.failed:
            console.print(f"  failed: {escape_markup(situation)}: {escape_markup(error)}", highlight=False)
    if summary.failed:
        raise typer.Exit(1)
    if summary.unmitigated:
        raise typer.Exit(EXIT_NOT_MITIGATED)


@app.command()
@user_errors
def report(
    inputs: Annotated[list[Path], typer.Argument(help="One scenario file (.toml, .json or the original's .env) or "
                                                 "CCSDS CDM files of one primary object (.cdm, .kvn, .txt, .xml)")],
    out: Annotated[Path, typer.Option("--out", help="Directory for report.html and the PNG figures")],
    plan: Annotated[Path | None, typer.Option("--plan", help="Plan file to report (.json, .csv or an action "
                                              "table)")] = None,
    agent: Annotated[str | None, typer.Option("--agent", help="Optimize with this agent and report its plan "
                                              f"({', '.join(AGENT_NAMES)})")] = None,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of the agent")] = 0,
    method: Annotated[str | None, typer.Option("--method", help="Pc method (default: the scenario's; foster for "
                                               f"CDMs; {', '.join(sorted(PC_METHOD_NAMES))})")] = None,
    hbr: Annotated[float | None, typer.Option("--hbr", min=0.0, help="CDMs: hard-body radius (m) for CDMs that "
                                              "give none, as spacenav cdm --hbr")] = None,
    earliest: Annotated[str | None, typer.Option("--earliest", help="CDMs: earliest maneuver epoch, UTC or "
                                                 "MJD2000 days (default: the start)")] = None,
    lead_days: Annotated[float | None, typer.Option("--lead-days", min=0.01, help="CDMs: the situation starts "
                                                    "this long before the earliest TCA (days; default 1)")] = None,
) -> None:
    """A self-contained HTML report with figures: distances, encounter planes, the maneuver trade
    space, reward components, the plan and the report's provenance. The inputs are read as
    ``spacenav simulate`` reads a scenario and ``spacenav cdm`` reads CDMs."""
    from ..collision import get_pc_method
    from ..engine import Environment
    from ..io.inputs import ACCEPTED, CDM_SUFFIXES, SCENARIO_SUFFIXES
    from ..io.plans import read_plan
    from ..report import gather_provenance, make_report

    if plan is not None and agent is not None:
        raise SpaceNavError("give --plan or --agent, not both", field="--plan", value=str(plan))
    if agent is not None:
        _check_agent(agent)
    if method is not None:
        get_pc_method(method, "--method")  # an unknown method is a usage error before any file is read
    suffixes = {path.suffix.lower() for path in inputs}
    cdms = []
    if suffixes <= set(CDM_SUFFIXES):
        cdms = _read_cdms(inputs)
        situation = _situation_of_cdms(cdms, hbr, earliest, 1.0 if lead_days is None else lead_days,  # cdm's default
                                       method or "foster")
        env = Environment(situation)
    elif len(inputs) == 1 and suffixes <= set(SCENARIO_SUFFIXES):
        for option, value in (("--hbr", hbr), ("--earliest", earliest), ("--lead-days", lead_days)):
            if value is not None:
                raise SpaceNavError("applies to CDM inputs only (a scenario sets its own)", field=option, value=value)
        situation, env = _load(inputs[0], {"pc_method": method} if method else {})
    else:
        raise SpaceNavError(f"give {ACCEPTED}", field="INPUTS", value=[str(path) for path in inputs])
    maneuver = None
    if plan is not None:
        maneuver = read_plan(plan, env)
        maneuver.check(situation, source=str(plan))
    elif agent is not None:
        maneuver = _run_agent(env, agent, seed, 1, False, quiet=False).plan
    provenance = gather_provenance(inputs, env, plan_file=plan, agent=agent, seed=seed if agent else None, cdms=cdms,
                                   hbr_option_m=hbr)
    report = make_report(env, maneuver, title=situation.name or inputs[0].stem, agent=agent, provenance=provenance)
    _make_directory(out)
    Console(stderr=True).print(f"wrote {report.write(out)}")
    if maneuver is not None:  # a plan was reported: say whether it mitigates (exit status 3 if not)
        judged = report.data.verdict
        _console().print(escape_markup(judged.line()), style="green" if judged.mitigated else "bold red",
                         highlight=False)
        if not judged.mitigated:
            raise typer.Exit(EXIT_NOT_MITIGATED)


@app.command()
@user_errors
def tune(
    track: Annotated[Path, typer.Argument(help="The object's track: a CCSDS OEM, a TLE/OMM history of one object, "
                                          "or a CSV of epoch, x_km..vz_km_s (EME2000)")],
    parameter: Annotated[str, typer.Option("--parameter", help="What to fit besides the state: "
                                           "ballistic-coefficient (Cd A/m), srp-coefficient (Cr A/m) or both")]
    = "ballistic-coefficient",
    density_model: Annotated[str, typer.Option("--density", help="The atmosphere: exponential or nrlmsise00 "
                                               "(NRLMSISE-00 with the space weather of the arc's start)")]
    = "exponential",
    method: Annotated[str, typer.Option("--method", help="least-squares (the exact Jacobian), ce (the paper's "
                                        "cross-entropy method) or cmaes")] = "least-squares",
    start: Annotated[str | None, typer.Option("--start", help="Fit from this epoch on: UTC or MJD2000")] = None,
    end: Annotated[str | None, typer.Option("--end", help="Fit up to this epoch (the later samples are "
                                            "predicted): UTC or MJD2000")] = None,
    predict_days: Annotated[float, typer.Option("--predict-days", min=0.0, help="Fly the fitted model this "
                                                "long past the track's last sample (a re-entry within is "
                                                "reported)")] = 1.0,
    gravity_degree: Annotated[int, typer.Option("--gravity-degree", min=0, help="Zonal harmonics J2..Jn")] = 6,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of ce and cmaes")] = 0,
    out: Annotated[Path | None, typer.Option("--out", help="Write the object with its fitted state and "
                                             "coefficient (TOML; --object-parameters of simulate, optimize, cdm)")]
    = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the residuals and predictions as a PNG")]
    = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables")] = False,
) -> None:
    """Simulation tuning: fit an object's drag (and/or solar pressure) coefficient and its state to its
    observed track; residuals, the prediction of the track's later samples, the object file."""
    from ..tuning import METHODS, PARAMETERS, read_track
    from ..tuning import tune as tune_track

    if parameter not in PARAMETERS or parameter == "none":
        raise SpaceNavError(f"unknown parameter (known: {', '.join(p for p in PARAMETERS if p != 'none')})",
                            field="--parameter", value=parameter)
    if method not in METHODS:
        raise SpaceNavError(f"unknown method (known: {', '.join(METHODS)})", field="--method", value=method)
    if density_model not in ("exponential", "nrlmsise00"):
        raise SpaceNavError("unknown density model (known: exponential, nrlmsise00)", field="--density",
                            value=density_model)
    from ..epochs import parse_epoch

    span = [None if v is None else parse_epoch(v, name) for v, name in ((start, "--start"), (end, "--end"))]
    observed = read_track(track)
    with Console(stderr=True).status(f"fitting {escape_markup(observed.name)} ({len(observed)} samples)",
                                     spinner="dots") if not as_json else contextlib.nullcontext():
        result = tune_track(observed, parameter=parameter, method=method, density_model=density_model,
                            gravity_degree=gravity_degree, start_mjd2000=span[0], end_mjd2000=span[1],
                            predict_days=predict_days, seed=seed)
    written = []
    if out is not None:
        written.append(str(result.write_object(out)))
    if plot is not None:
        written.append(str(result.plot(plot)))
    if as_json:
        print(strict_json.dumps({**result.to_json_dict(), "written": written}))
        return
    from .render import print_tuning

    print_tuning(_console(), result)
    err = Console(stderr=True)
    for message in result.messages:
        err.print(f"note: {escape_markup(message)}", style="yellow", highlight=False, soft_wrap=True)
    for path in written:
        err.print(f"wrote {path}")


@app.command()
@user_errors
def train(
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seeds the situations, auto's plans and the network")]
    = 1,
    situations: Annotated[int, typer.Option("--situations", min=2, help="Generated situations to learn from "
                                            "(the paper's and CDM-like in turn)")] = 2000,
    workers: Annotated[int, typer.Option("--workers", min=1, help="Processes planning the situations")] = 2,
    epochs: Annotated[int, typer.Option("--epochs", min=1, help="Training epochs")] = 300,
    hypotheses: Annotated[int, typer.Option("--hypotheses", min=1, help="Candidate plans per head")] = 8,
    hidden: Annotated[str, typer.Option("--hidden", help="Hidden layer widths, comma-separated")] = "256,256",
    work: Annotated[Path, typer.Option("--work", help="Folder of the planned situations (kept: a run that "
                                       "stops takes up where it was)")] = Path(".spacenav-train"),
    out: Annotated[Path, typer.Option("--out", help="The model file (.npz; its card beside it as .md)")]
    = Path("policy.npz"),
    plot: Annotated[Path | None, typer.Option("--plot", help="The learning curve as a PNG (default: beside "
                                              "the model)")] = None,
    no_validation: Annotated[bool, typer.Option("--no-validation", help="Skip the nn agent's run on the "
                                                "validation situations")] = False,
) -> None:
    """Train the nn agent's policy network: generated situations planned by auto, then a network fitted
    to those plans (PyTorch); the model, its card and its learning curve."""
    try:
        widths = tuple(int(w) for w in hidden.split(",") if w.strip())
    except ValueError:
        raise SpaceNavError("must be whole numbers separated by commas", field="--hidden", value=hidden) from None
    if not widths or min(widths) < 1:
        raise SpaceNavError("must be whole numbers >= 1 separated by commas", field="--hidden", value=hidden)
    from ..rl.training import TrainingSettings, train_policy

    command = "spacenav train " + " ".join(sys.argv[2:]) if len(sys.argv) > 2 else "spacenav train"
    settings = TrainingSettings(hidden=widths, hypotheses=hypotheses, epochs=epochs, seed=seed)
    with _counted_progress("train", info=True) as bar:
        data_task = bar.add_task("situations planned by auto", total=situations, info="")
        fit_task = bar.add_task("epochs", total=epochs, info="", visible=False)

        def data_progress(done: int, total: int) -> None:
            bar.update(data_task, completed=done)

        def fit_progress(epoch: int, total: int, train_loss: float, validation_loss: float) -> None:
            bar.update(fit_task, completed=epoch, visible=True,
                       info=f"loss {train_loss:.3g}, validation {validation_loss:.3g}")

        result = train_policy(seed, situations, settings=settings, workers=workers, work_dir=work,
                              validate=not no_validation, command=command, data_progress=data_progress,
                              fit_progress=fit_progress)
    written = [result.network.save(out), result.network.write_card(out.with_suffix(".md"))]
    curve = plot if plot is not None else out.with_name(out.stem + "_learning_curve.png")
    result.history.plot(curve)
    written.append(curve)
    from .render import print_training

    print_training(_console(), result, written)


@app.command()
@user_errors
def serve(
    host: Annotated[str, typer.Option("--host", help="Address to listen on")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", min=1, max=65535, help="Port")] = 8000,
    db: Annotated[Path, typer.Option("--db", help="SQLite file for situations, jobs and results (created on "
                                     "first start)")] = Path("spacenav.sqlite"),
    token: Annotated[str | None, typer.Option("--token", envvar="SPACENAV_TOKEN", show_envvar=True,
                                              help="Access token every /api request must send (Authorization: "
                                              "Bearer); required with a --host other than loopback")] = None,
    max_queued_jobs: Annotated[int, typer.Option("--max-queued-jobs", min=1, help="Jobs that may wait behind the "
                                                 "running one (HTTP 429 beyond)")] = 64,
) -> None:
    """The web application: 3D view, conjunction tables, agents as background jobs, REST API."""
    from ..web import serve as run_server

    run_server(host=host, port=port, db_path=db, token=token, max_queued_jobs=max_queued_jobs)


@app.command()
@user_errors
def convert(
    sources: Annotated[list[Path], typer.Argument(help="Scenario to read (.toml, .json or .env), or CCSDS CDM files "
                                                  "of one primary object (.cdm, .kvn, .txt, .xml)")],
    target: Annotated[Path, typer.Argument(help="Scenario to write: .toml or .json")],
    hbr: Annotated[float | None, typer.Option("--hbr", min=0.0, help="CDMs: hard-body radius (m) for CDMs that "
                                              "give none, as spacenav cdm --hbr")] = None,
    earliest: Annotated[str | None, typer.Option("--earliest", help="CDMs: earliest maneuver epoch, UTC or "
                                                 "MJD2000 days (default: the start)")] = None,
    lead_days: Annotated[float, typer.Option("--lead-days", min=0.01, help="CDMs: the situation starts this long "
                                             "before the earliest TCA (days)")] = 1.0,
    method: Annotated[str, typer.Option("--method", help="CDMs: Pc method of the situation")] = "foster",
) -> None:
    """Convert a scenario between formats (e.g. an original .env to TOML), or write the situation
    CDMs describe (as spacenav cdm --optimize builds it) as a scenario file."""
    from ..io.inputs import ACCEPTED, CDM_SUFFIXES, SCENARIO_SUFFIXES
    from ..io.scenario import read_scenario, write_scenario

    suffixes = {path.suffix.lower() for path in sources}
    if len(sources) == 1 and suffixes <= set(SCENARIO_SUFFIXES):
        situation = read_scenario(sources[0])
    elif suffixes <= set(CDM_SUFFIXES):
        cdms = _read_cdms(sources)
        situation = _situation_of_cdms(cdms, hbr, earliest, lead_days, method)
    else:
        raise SpaceNavError(f"give {ACCEPTED}", field="SOURCES", value=[str(path) for path in sources])
    write_scenario(situation, target)
    Console(stderr=True).print(f"wrote {target}")


def _version(value: bool) -> None:
    if value:
        print(f"spacenav {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit")] = False,
) -> None:
    """SpaceNav: plan satellite collision-avoidance maneuvers."""


def main() -> None:
    """Entry point. Input errors are one line on stderr with exit status 2 (usage
    errors keep the usual usage text, also with status 2)."""
    warnings.filterwarnings("ignore", category=RuntimeWarning)  # values are checked; no numpy noise
    app()


if __name__ == "__main__":
    main()
