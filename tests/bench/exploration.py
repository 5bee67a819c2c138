"""Exploration of each shipped world from an empty map: explored fraction against sim time.

For every sim/worlds/*.yaml: the whole Rover chain in the simulator (tests/support/exploration_sim.py:
realistic mocap, state estimator, mapper and costmaps, planner, navigator, mode mux, explorer,
agent; no ground truth in the loop) told map_area, run until the explorer reports completion and
has sent one sweep goal. After each /rover1/map the share of the world's reachable free space
(cells more than the 0.15 m inscribed radius from walls and boxes, connected to the Rover's start;
tests/support/exploration_world.py) that the map knows as free. Keys per world (`worlds.NAME`):
`explored_fraction` (at the end), `explored_fraction_at_complete`, `sim_s_to_95` (sim seconds from
the command to 95 %, null if never), `sim_s_to_complete`, `goals`, `goals_in_inflation`,
`estimated_fraction` (the explorer's own figure), `wall_s`; and the worst of them over the worlds
(`explored_fraction`, `sim_s_to_95`). A PNG plot of every world's fraction against sim time is
written next to the JSON (`plot`).
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from tests.support import exploration_sim
from tests.support.procs import REPO

WORLDS = sorted(p.stem for p in (REPO / "sim" / "worlds").glob("*.yaml"))


def _out_dir() -> Path:
    """The folder of the JSON `./sar bench` writes (its --out, else runs/bench)."""
    argv = sys.argv
    if "--out" in argv and argv.index("--out") + 1 < len(argv):
        return Path(argv[argv.index("--out") + 1]).resolve().parent
    return REPO / "runs" / "bench"


def world_figures(world: str, rate: float = 1.0, timeout_s: float = 900.0) -> tuple[dict, list]:
    with tempfile.TemporaryDirectory(prefix=f"sar-bench-exploration-{world}-") as tmp:
        r = exploration_sim.explore(Path(tmp), world, rate=rate, sweep_goals=1, timeout_s=timeout_s)
    t0 = r["command_t"]
    series = [(t - t0, f) for t, f in r["fractions"] if t >= t0]
    to95 = next((t for t, f in series if f >= 0.95), None)
    complete = r["complete_t"]
    at_complete = [f for t, f in r["fractions"] if complete is not None and t <= complete]
    figures = {
        "explored_fraction": round(series[-1][1], 4) if series else 0.0,
        "explored_fraction_at_complete": round(at_complete[-1], 4) if at_complete else None,
        "sim_s_to_95": round(to95, 1) if to95 is not None else None,
        "sim_s_to_complete": round(complete - t0, 1) if complete is not None else None,
        "goals": len(r["goals"]),
        "goals_in_inflation": sum(1 for g in r["goals"] if g["cost"] not in (0, None)),
        "estimated_fraction": round(r["status"][-1][2], 4) if r["status"] else None,
        "timed_out": bool(r.get("timed_out")),
        "wall_s": round(r["wall_s"], 1),
        "planner": r["planner"],
    }
    return figures, series


def plot(series: dict[str, list], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for world, s in series.items():
        if s:
            ax.plot([t for t, _ in s], [f for _, f in s], label=world)
    ax.axhline(0.95, color="grey", linestyle="--", linewidth=0.8)
    ax.set_xlabel("sim time since map_area [s]")
    ax.set_ylabel("explored fraction of reachable free space")
    ax.set_ylim(0.0, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title("Frontier exploration from an empty map")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(worlds: list[str] | None = None, rate: float = 1.0) -> dict:
    per, series = {}, {}
    for w in worlds or WORLDS:
        per[w], series[w] = world_figures(w, rate)
    png = _out_dir() / "exploration.png"
    plot(series, png)
    fractions = [p["explored_fraction"] for p in per.values()]
    to95 = [p["sim_s_to_95"] for p in per.values()]
    return {"worlds": per, "explored_fraction": min(fractions),
            "sim_s_to_95": None if any(t is None for t in to95) else max(to95),
            "rate": rate, "plot": str(png)}
