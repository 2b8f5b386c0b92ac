"""The paper's benchmark (Table 3): every agent on generated dangerous situations.

``run_benchmark(situations, agents, seed, workers)`` optimizes each situation with each
agent and returns one record per (situation, agent); ``table3(records)`` computes the
paper's columns (docs/design.md, Table 3), in percent (``report_markdown`` prints them, with the paper's
agents alone beside the paper's rows when agents beyond the paper's ran too):

- ``top10``: the agent's reward is within 10 % of the best agent's on that situation;
- ``within_thresholds``: every reward component within its threshold;
- ``over_baseline`` / ``over_gs``: reward strictly better than ``baseline`` / ``gs``;
- ``pc_le_1e-4``, ``pc_le_2e-4``, ``pc_le_1e-3``: total Pc at most that;

plus ``mean_wall_s`` (one run of the agent on one situation, its repeats included) and
``mean_fuel_mps``. Situations run in parallel over ``workers`` Dask worker processes (or a
cluster); the results do not depend on the number of workers (each (situation, agent) has its
own seed).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from . import strict_json
from .agents import get_agent, optimize
from .batch import map_tasks
from .engine import Environment
from .model import Situation

PAPER_TABLE3 = {  # the paper's Table 3 (percent)
    "baseline": (0, 20, None, 31, 70, 89, 97),
    "gs": (3, 23, 83, None, 68, 84, 97),
    "gs-ce": (53, 66, 100, 100, 99, 100, 100),
    "ce-in-track-half": (3, 18, 57, 20, 66, 90, 93),
    "ce-in-plane-half": (47, 46, 91, 88, 96, 100, 100),
    "ce-out-of-plane-half": (48, 54, 86, 80, 99, 99, 100),
    "ce-in-track-auto": (64, 55, 94, 96, 91, 98, 100),
    "ce-in-plane-auto": (66, 57, 95, 92, 94, 98, 100),
    "ce-out-of-plane-auto": (72, 68, 97, 96, 96, 99, 100),
}
COLUMNS = ("top10", "within_thresholds", "over_baseline", "over_gs", "pc_le_1e-4", "pc_le_2e-4", "pc_le_1e-3")


def agent_seed(seed: int, situation_index: int, agent: str) -> int:
    """The seed of one (situation, agent) run: independent of the order and of the workers."""
    return int(np.random.SeedSequence([seed, situation_index, sum(map(ord, agent)) * 7919 + len(agent)])
               .generate_state(1)[0])


def within_thresholds(outcome) -> bool:
    """Every reward component within its threshold (a score of at least -1, docs/design.md, Reward)."""
    return all(v >= -1.0 - 1e-12 for v in outcome.reward_components.values())


def _run_one(args: tuple[int, Situation, Sequence[str], int]) -> list[dict]:
    index, situation, agents, seed = args
    env = Environment(situation)
    records = []
    for agent in agents:
        result = optimize(env, agent, seed=agent_seed(seed, index, agent))
        answer = result.to_json_dict()
        records.append({
            "situation": situation.name, "index": index, "agent": agent, "reward": result.reward,
            "total_pc": result.outcome.total_pc, "fuel_mps": result.outcome.fuel_mps,
            "within_thresholds": within_thresholds(result.outcome), "wall_s": result.wall_s,
            "evaluations": result.evaluations, "impulses": len(result.plan.impulses),
            "plan": answer["plan"], "stopped": answer["stopped"], "mitigated": result.verdict.mitigated,
        })
    return records


def run_benchmark(situations: Sequence[Situation], agents: Sequence[str], seed: int = 0, workers: int = 1,
                  progress: Callable[[int], None] | None = None, scheduler: str | None = None) -> list[dict]:
    """One record per (situation, agent), in situation order; ``progress(done)`` after each situation.

    Each situation is one Dask task (:func:`spacenav.batch.map_tasks`, the engine of
    ``spacenav batch``): ``workers`` > 1 local worker processes, or a running cluster at ``scheduler``.
    """
    for agent in agents:
        get_agent(agent)
    jobs = [(k, s, tuple(agents), seed) for k, s in enumerate(situations)]
    out: list[list[dict]] = [[] for _ in jobs]
    for done, (k, records, error) in enumerate(
            map_tasks(_run_one, jobs, workers=workers if workers > 1 else None, scheduler=scheduler), 1):
        if error is not None:
            raise error
        out[k] = records
        if progress:
            progress(done)
    return [r for records in out for r in records]


def table3(records: Sequence[dict]) -> dict[str, dict[str, float]]:
    """The paper's Table 3 columns per agent (percent), plus mean wall time and fuel."""
    by_situation: dict[int, dict[str, dict]] = {}
    for r in records:
        by_situation.setdefault(r["index"], {})[r["agent"]] = r
    agents = list(dict.fromkeys(r["agent"] for r in records))
    n = len(by_situation)
    table = {}
    for agent in agents:
        counts = dict.fromkeys(COLUMNS, 0)
        walls, fuels = [], []
        for runs in by_situation.values():
            r = runs[agent]
            best = max(x["reward"] for x in runs.values())
            counts["top10"] += r["reward"] >= best - 0.1 * abs(best)
            counts["within_thresholds"] += r["within_thresholds"]
            counts["over_baseline"] += "baseline" in runs and r["reward"] > runs["baseline"]["reward"]
            counts["over_gs"] += "gs" in runs and r["reward"] > runs["gs"]["reward"]
            for column, limit in (("pc_le_1e-4", 1e-4), ("pc_le_2e-4", 2e-4), ("pc_le_1e-3", 1e-3)):
                counts[column] += r["total_pc"] <= limit
            walls.append(r["wall_s"])
            fuels.append(r["fuel_mps"])
        row = {c: 100.0 * counts[c] / n for c in COLUMNS}
        if agent == "baseline":
            row["over_baseline"] = None
        if agent == "gs":
            row["over_gs"] = None
        row["mean_wall_s"] = float(np.mean(walls))
        row["mean_fuel_mps"] = float(np.mean(fuels))
        table[agent] = row
    return table


def markdown_table(table: dict[str, dict[str, float]], with_paper: bool = True) -> str:
    """Table 3 as markdown; with the paper's row under each of its agents."""
    head = ("| agent | top 10 % | ≤ thr | o/c baseline | o/c GS | Pc ≤ 1e-4 | Pc ≤ 2e-4 | Pc ≤ 1e-3 "
            "| wall (s) | fuel (m/s) |")
    lines = [head, "|" + "---|" * 10]

    def cell(v):
        return "-" if v is None else f"{v:.0f}"

    for agent, row in table.items():
        lines.append(f"| {agent} | " + " | ".join(cell(row[c]) for c in COLUMNS)
                     + f" | {row['mean_wall_s']:.3f} | {row['mean_fuel_mps']:.3f} |")
        if with_paper and agent in PAPER_TABLE3:
            lines.append("| *paper* | " + " | ".join(cell(v) for v in PAPER_TABLE3[agent]) + " | | |")
    return "\n".join(lines)


def paper_records(records: Sequence[dict]) -> list[dict]:
    """The records of the paper's nine agents only: *top 10 %* is relative to the field, so the
    comparison with the paper's Table 3 is made against the same field as the paper's."""
    return [r for r in records if r["agent"] in PAPER_TABLE3]


def report_markdown(records: Sequence[dict]) -> str:
    """Table 3 of every agent run and, when agents beyond the paper's ran too, Table 3 of the
    paper's agents alone with the paper's rows beside them."""
    table = table3(records)
    extra = [a for a in table if a not in PAPER_TABLE3]
    ours = paper_records(records)
    if not extra or not ours:
        return markdown_table(table)
    return ("All agents (top 10 % relative to the best of all of them):\n\n" + markdown_table(table, with_paper=False)
            + "\n\nThe paper's agents alone (top 10 % relative to the best of them), the paper's rows in italics:\n\n"
            + markdown_table(table3(ours)))


def write_outputs(records: Sequence[dict], table: dict, out: Path) -> list[Path]:
    """table3.md (:func:`report_markdown`), table3.csv (``table``), results.jsonl and
    distributions.png in ``out``; returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "table3.md", out / "table3.csv", out / "results.jsonl", out / "distributions.png"]
    paths[0].write_text(report_markdown(records) + "\n")
    with paths[1].open("w") as f:
        f.write("agent," + ",".join(COLUMNS) + ",mean_wall_s,mean_fuel_mps\n")
        for agent, row in table.items():
            f.write(agent + "," + ",".join("" if row[c] is None else f"{row[c]:g}" for c in COLUMNS)
                    + f",{row['mean_wall_s']:.6g},{row['mean_fuel_mps']:.6g}\n")
    with paths[2].open("w") as f:
        for r in records:
            f.write(strict_json.dumps(r) + "\n")
    _figure(records, paths[3])
    return paths


def _figure(records: Sequence[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    agents = list(dict.fromkeys(r["agent"] for r in records))
    data = {key: [[r[key] for r in records if r["agent"] == a] for a in agents]
            for key in ("reward", "fuel_mps", "total_pc")}
    fig, axes = plt.subplots(1, 3, figsize=(16, 0.45 * len(agents) + 2.5), sharey=True)
    for ax, (key, label) in zip(axes, (("reward", "reward (higher is better)"), ("fuel_mps", "fuel (m/s)"),
                                        ("total_pc", "total Pc")), strict=True):
        values = data[key]
        if key == "reward":
            values = [np.maximum(v, -100.0) for v in values]
            label += ", clipped at -100"
        if key == "total_pc":
            values = [np.maximum(v, 1e-12) for v in values]
            ax.set_xscale("log")
            for limit in (1e-4, 1e-3):
                ax.axvline(limit, color="0.6", lw=0.8, ls="--")
        ax.boxplot(values, orientation="horizontal")
        ax.set_yticks(range(1, len(agents) + 1), agents)
        ax.set_xlabel(label)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(f"{len({r['index'] for r in records})} situations, {len(agents)} agents")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
