"""The web server under load: concurrent clients mixing simulations and optimization jobs (docs/web-api.md, "Load").

    python benchmarks/bench_web.py [--seconds 60] [--clients 32] [--optimize-share 0.25] [--agent gs]

Starts ``spacenav serve`` in a subprocess on 127.0.0.1 and a free port, on a temporary SQLite file,
sends one warm-up simulation and job (numba's compilation is not timed), then runs ``--clients``
concurrent clients for ``--seconds``. Each client loops: with probability ``--optimize-share`` it
starts an optimization job (multipart ``examples/five_debris.toml`` with ``--agent``) and polls
``GET /api/jobs/{id}`` until the job is final, otherwise it uploads the same file to
``POST /api/simulate``. Every client's situation has its own name (``bench-07``), so that at the end
``GET /api/runs?name=bench-07`` must list exactly the runs that client created, each once, every job
final: a missing, unfinished or extra run is a lost or duplicated job.

Prints requests/s, p50/p99 latency per route, the answers by status, the job wall times (created to
seen final) and the lost/duplicated count; the last line is one JSON object. Exits 1 when a 5xx was
answered or a job was lost or duplicated.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import socket
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "examples" / "five_debris.toml"
FINAL = ("done", "unmitigated", "failed")
POLL_S = 0.2
#: After the time is up, how long a client may still wait for its last job.
GRACE_S = 60.0


@dataclass
class Tally:
    """What the clients saw: each request's route, status and latency, each job's wall time."""

    latencies_s: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    statuses: Counter = field(default_factory=Counter)
    job_walls_s: list[float] = field(default_factory=list)

    async def request(self, client: httpx.AsyncClient, route: str, method: str, url: str, **kwargs) -> httpx.Response:
        start = time.perf_counter()
        response = await client.request(method, url, **kwargs)
        self.latencies_s[route].append(time.perf_counter() - start)
        self.statuses[response.status_code] += 1
        return response


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def start_server(db: Path, port: int, log: Path) -> subprocess.Popen:
    """``spacenav serve`` on 127.0.0.1:``port``, its output in ``log``; returns once it answers."""
    command = [sys.executable, "-m", "spacenav.cli.main", "serve", "--host", "127.0.0.1", "--port", str(port),
               "--db", str(db)]
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    env.pop("SPACENAV_TOKEN", None)
    server = subprocess.Popen(command, stdout=log.open("w"), stderr=subprocess.STDOUT, env=env)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if server.poll() is not None:
            raise RuntimeError(f"the server exited ({server.returncode}): {log.read_text()[-2000:]}")
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                return server
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    server.kill()
    raise RuntimeError("the server did not answer within 60 s")


async def client_loop(index: int, client: httpx.AsyncClient, tally: Tally, args, stop_at: float) -> dict[str, str]:
    """One client until ``stop_at``: the ids it created and their kinds."""
    rng = random.Random(index)
    name = f"bench-{index:02d}"
    upload = SCENARIO.read_text().replace('name = "five_debris"', f'name = "{name}"', 1).encode()
    created: dict[str, str] = {}
    while time.monotonic() < stop_at:
        files = {"file": (f"{name}.toml", upload)}
        if rng.random() < args.optimize_share:
            answer = await tally.request(client, "POST /api/optimize", "POST", "/api/optimize", files=files,
                                         data={"agent": args.agent, "seed": str(rng.randrange(1000))})
            if answer.status_code == 429:
                await asyncio.sleep(float(answer.headers.get("retry-after", "1")))
                continue
            if answer.status_code != 202:
                continue
            job_id = answer.json()["id"]
            created[job_id] = "optimize"
            start = time.monotonic()
            while time.monotonic() < stop_at + GRACE_S:
                await asyncio.sleep(POLL_S)
                job = await tally.request(client, "GET /api/jobs/{id}", "GET", f"/api/jobs/{job_id}")
                if job.status_code == 200 and job.json()["status"] in FINAL:
                    tally.job_walls_s.append(time.monotonic() - start)
                    break
        else:
            answer = await tally.request(client, "POST /api/simulate", "POST", "/api/simulate", files=files)
            if answer.status_code == 200:
                created[answer.json()["run_id"]] = "simulate"
    return created


def lost_or_duplicated(listed: list[dict], created: dict[str, str]) -> list[str]:
    """What is wrong with one client's run list: missing, repeated, extra or unfinished runs."""
    ids = [r["id"] for r in listed]
    problems = [f"{i} listed {n} times" for i, n in Counter(ids).items() if n > 1]
    problems += [f"{i} ({kind}) missing" for i, kind in created.items() if i not in ids]
    problems += [f"{i} not created by this client" for i in set(ids) - set(created)]
    problems += [f"{r['id']} is {r['status']}" for r in listed if r["status"] not in ("done", "unmitigated")]
    return problems


async def run_load(base_url: str, args) -> dict:
    tally = Tally()
    limits = httpx.Limits(max_connections=args.clients + 4, max_keepalive_connections=args.clients + 4)
    async with httpx.AsyncClient(base_url=base_url, limits=limits, timeout=120) as client:
        warm = {"file": ("warm.toml", SCENARIO.read_bytes())}
        assert (await client.post("/api/simulate", files=warm)).status_code == 200
        job = (await client.post("/api/optimize", files=warm, data={"agent": args.agent})).json()["id"]
        while (await client.get(f"/api/jobs/{job}")).json()["status"] not in FINAL:
            await asyncio.sleep(POLL_S)
        start = time.monotonic()
        created = await asyncio.gather(*(client_loop(k, client, tally, args, start + args.seconds)
                                         for k in range(args.clients)))
        wall = time.monotonic() - start
        problems = []
        for index, mine in enumerate(created):
            listed = (await client.get("/api/runs", params={"name": f"bench-{index:02d}", "limit": 1000})).json()
            problems += lost_or_duplicated(listed["runs"], mine)
    requests = sum(len(v) for v in tally.latencies_s.values())
    routes = {route: {"requests": len(times), "p50_ms": round(1e3 * float(np.percentile(times, 50)), 1),
                      "p99_ms": round(1e3 * float(np.percentile(times, 99)), 1)}
              for route, times in sorted(tally.latencies_s.items())}
    jobs = sum(kind == "optimize" for mine in created for kind in mine.values())
    return {
        "clients": args.clients, "seconds": round(wall, 1), "agent": args.agent, "optimize_share": args.optimize_share,
        "requests": requests, "requests_per_s": round(requests / wall, 1), "routes": routes,
        "statuses": {str(k): v for k, v in sorted(tally.statuses.items())},
        "server_errors": sum(v for k, v in tally.statuses.items() if k >= 500),
        "simulations": sum(kind == "simulate" for mine in created for kind in mine.values()), "jobs": jobs,
        "job_wall_p50_s": round(float(np.percentile(tally.job_walls_s, 50)), 2) if tally.job_walls_s else None,
        "job_wall_p99_s": round(float(np.percentile(tally.job_walls_s, 99)), 2) if tally.job_walls_s else None,
        "lost_or_duplicated": len(problems), "problems": problems[:20],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--clients", type=int, default=32)
    parser.add_argument("--optimize-share", type=float, default=0.25, help="share of the clients' actions that "
                        "start a job (the rest simulate)")
    parser.add_argument("--agent", default="gs", help="the jobs' agent (a cheap one: gs, baseline)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="spacenav-bench-web-") as tmp:
        port = free_port()
        server = start_server(Path(tmp) / "runs.sqlite", port, Path(tmp) / "server.log")
        try:
            result = asyncio.run(run_load(f"http://127.0.0.1:{port}", args))
        finally:
            server.terminate()
            server.wait(timeout=30)
    for route, figures in result["routes"].items():
        print(f"{route:22s} {figures['requests']:6d} requests  p50 {figures['p50_ms']:8.1f} ms  "
              f"p99 {figures['p99_ms']:8.1f} ms")
    print(f"{result['requests']} requests in {result['seconds']} s by {result['clients']} clients: "
          f"{result['requests_per_s']} requests/s; statuses {result['statuses']}; {result['simulations']} simulations, "
          f"{result['jobs']} jobs (wall p50 {result['job_wall_p50_s']} s, p99 {result['job_wall_p99_s']} s); "
          f"5xx: {result['server_errors']}; lost or duplicated: {result['lost_or_duplicated']}")
    print(json.dumps(result))
    if result["server_errors"] or result["lost_or_duplicated"]:
        sys.exit(1)


if __name__ == "__main__":
    main()
