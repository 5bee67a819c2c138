"""Benchmark of the whole mission as users run it: `./sar mission` on the default world over 10
seeds (SAR_BENCH_MISSION_SEEDS overrides the list, e.g. "1,2"; SAR_BENCH_MISSION_RATE the rate),
one after the other, each with its own master, bag and report under runs/bench/mission/seed-N/.

Keys: runs, successes (outcome complete), outcomes (per seed), median_mission_s (sim seconds from
take-off to the end, completed runs), median_wall_s (wall seconds of the same), median_rtf,
worst_estimate_error_m (largest distance between a rescued person's estimate and its true
position at the rescue, over every run), nofly_incursions and collisions (sums over the runs),
map_precision_min / map_recall_min, seeds, rate, load_avg (1-min load before and after), cpus;
median_cpu_s_per_sim_s and, per seed, cpu_s_per_sim_s (CPU seconds of every process of the run
between take-off and the end, from /proc, per sim second: what a machine must supply for RTF 1;
at RTF r the run needs r times this many cores), cpu_per_process (each process's median share).
"""
from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import time
from pathlib import Path

from tests.bench._proc_cpu import TreeCpu

REPO = Path(__file__).resolve().parents[2]
VENV_PYTHON = REPO / ".venv" / "bin" / "python"


def _median(values):
    return round(statistics.median(values), 3) if values else None


def _median_per_process(rows: list[dict]) -> dict:
    """Each process's median CPU s per sim s over the runs (0 in a run it was not in)."""
    names = {k for row in rows for k in row}
    return {k: _median([row.get(k, 0.0) for row in rows]) for k in names}


def run() -> dict:
    seeds = [int(s) for s in os.environ.get("SAR_BENCH_MISSION_SEEDS", "1,2,3,4,5,6,7,8,9,10").split(",")]
    rate = os.environ.get("SAR_BENCH_MISSION_RATE", "")
    out_root = REPO / "runs" / "bench" / "mission"
    load_before = os.getloadavg()[0]
    reports = {}
    for seed in seeds:
        out = out_root / f"seed-{seed}"
        if out.exists():   # the previous benchmark's run of this seed: regenerated
            shutil.rmtree(out)
        argv = [str(VENV_PYTHON), "-m", "launch_py.cli", "mission", "--seed", str(seed), "--out", str(out),
                "--no-snapshot"] + (["--rate", rate] if rate else [])
        t0 = time.monotonic()
        out_root.mkdir(parents=True, exist_ok=True)
        with open(out_root.parent / f"mission-seed-{seed}.log", "wb") as log:
            proc = subprocess.Popen(argv, cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
            with TreeCpu(proc.pid) as cpu:
                rc = proc.wait()
        try:
            r = json.loads((out / "report.json").read_text())
        except (OSError, ValueError):
            r = {"outcome": f"no report (exit {rc})"}
        r["bench_wall_s"] = round(time.monotonic() - t0, 1)
        if r.get("wall_time_s") and r.get("startup_wall_s") is not None:
            # the report's window (take-off to the end) on this clock; startup_wall_s counts from
            # the launcher's own clock, started after its imports, so the window opens < 1 s early
            t_a = t0 + r["startup_wall_s"]
            per = cpu.window(t_a, t_a + r["wall_time_s"])
            r["cpu_s_per_sim_s"] = round(sum(per.values()) / r["sim_time_s"], 3)
            r["cpu_per_process"] = {k: round(v / r["sim_time_s"], 4) for k, v in per.items()}
        reports[seed] = r
    done = [r for r in reports.values() if r.get("outcome") == "complete"]
    errors = [p["estimate_error_m"] for r in reports.values() for p in r.get("persons", [])
              if p.get("estimate_error_m") is not None]
    maps = [r["map"] for r in reports.values() if r.get("map")]
    return {
        "runs": len(seeds),
        "successes": len(done),
        "outcomes": {str(s): r.get("outcome") for s, r in reports.items()},
        "median_mission_s": _median([r["sim_time_s"] for r in done]),
        "median_wall_s": _median([r["wall_time_s"] for r in done]),
        "median_rtf": _median([r["rtf"] for r in done if r.get("rtf")]),
        "median_cpu_s_per_sim_s": _median([r["cpu_s_per_sim_s"] for r in done if r.get("cpu_s_per_sim_s")]),
        "cpu_s_per_sim_s": {str(s): r.get("cpu_s_per_sim_s") for s, r in reports.items()},
        "cpu_per_process": _median_per_process([r["cpu_per_process"] for r in done
                                                if r.get("cpu_per_process")]),
        "worst_estimate_error_m": max(errors) if errors else None,
        "nofly_incursions": sum(r.get("nofly_incursions", 0) for r in reports.values()),
        "collisions": sum(r.get("collisions", 0) for r in reports.values()),
        "map_precision_min": min((m["precision"] for m in maps), default=None),
        "map_recall_min": min((m["recall"] for m in maps), default=None),
        "seeds": seeds,
        "rate": rate or "default",
        "load_avg": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "cpus": os.cpu_count(),
    }
