"""Benchmark of the planner (`./sar bench planning`): plan time and path length against the grid-A*
optimum on every shipped world's map.

Each world (sim/worlds/*.yaml) is rasterised as the map a mapper makes of it (tests/support/
world_raster.py: walls and boxes occupied, outside the walls unknown, 5 cm) and inflated into the
global costmap by the costmap node's code and schema (10 cm, as the rover profile). The C++
planning_bench draws seeded start/goal pairs in free space connected to each other (>= 1 m apart,
random headings) and plans each with the grid A* of cost weight 0 (the shortest 8-connected path:
the reference) and with each planner variant (OMPL planner, attempts, time budget); the default
variant is the planner schema's. A path's clearance is the least distance, every 1 cm along it, to
the nearest lethal cell's centre (the costmap's own distance). It also plans to goals on obstacles
(to be moved within the tolerance) and to goals that must fail with a reason: in unknown space
beyond the tolerance, and inside a pocket walled in on a copy of the map.
Goals (`goal_met`): every reachable pair planned, every path's clearance >= the inscribed radius,
median plan time <= 20 ms, median length <= 1.10 x the A* optimum, every unreachable goal refused.
"""
from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import yaml

from sim.world import load_world
from tests.support.procs import DEVEL_LIB, REPO
from tests.support.world_raster import write_map_server

GOAL_MEDIAN_MS = 20.0
GOAL_LENGTH_RATIO = 1.10
PAIRS = 60
SEED = 7
# OMPL planner:attempts:time budget [s] compared against each other; the first is the schema's.
ALTERNATIVES = ["rrtconnect:1:0.05", "rrtconnect:4:0.05", "grid_seed:1:0.05", "informed_rrtstar:1:0.02",
                "bitstar:1:0.02", "prmstar:1:0.02"]


def default_variant() -> str:
    schema = yaml.safe_load((REPO / "cpp_nodes" / "planning" / "config" / "planner.yaml").read_text())
    return (f"{schema['ompl_planner']['default']}:{schema['ompl_attempts']['default']}:"
            f"{float(schema['time_budget_s']['default']):g}")


def _stats(v: dict, astar_len: list[float], inscribed: float) -> dict:
    ok = np.array(v["ok"], bool)
    ms = np.array(v["ms"])
    ratio = np.array(v["length_m"])[ok] / np.array(astar_len)[ok]
    clearance = np.array(v["clearance_m"])[ok]
    los = np.array(v["line_of_sight"], bool)
    searched = ms[~los]  # pairs out of each other's sight: the planner searched
    ratio_searched = np.array(v["length_m"])[ok & ~los] / np.array(astar_len)[ok & ~los]
    return {
        "pairs": int(ok.size), "success": int(ok.sum()), "success_rate": float(ok.mean()),
        "median_ms": round(float(np.median(ms)), 3), "p95_ms": round(float(np.percentile(ms, 95)), 3),
        "max_ms": round(float(ms.max()), 3),
        "median_length_ratio": round(float(np.median(ratio)), 4) if ratio.size else None,
        "p95_length_ratio": round(float(np.percentile(ratio, 95)), 4) if ratio.size else None,
        "max_length_ratio": round(float(ratio.max()), 4) if ratio.size else None,
        "clearance_ok": int((clearance >= inscribed - 1e-9).sum()),
        "line_of_sight": int(np.array(v["line_of_sight"], bool).sum()),
        "median_ms_searched": round(float(np.median(searched)), 3) if searched.size else None,
        "p95_ms_searched": round(float(np.percentile(searched, 95)), 3) if searched.size else None,
        "median_length_ratio_searched": (round(float(np.median(ratio_searched)), 4)
                                         if ratio_searched.size else None),
        "min_clearance_m": round(float(clearance.min()), 4) if clearance.size else None,
        "failures": v["failures"][:5],
    }


def run(pairs: int = PAIRS, seed: int = SEED) -> dict:
    variants = [default_variant(), *(a for a in ALTERNATIVES if a != default_variant())]
    worlds = sorted((REPO / "sim" / "worlds").glob("*.yaml"))
    raw = {}
    with tempfile.TemporaryDirectory(prefix="sar-bench-planning-") as tmp:
        for i, path in enumerate(worlds):
            world = load_world(path)
            yml = write_map_server(world, Path(tmp) / world.name)
            out = subprocess.run([str(DEVEL_LIB / "planning_bench"), str(yml), str(pairs), str(seed + i),
                                  *variants], check=True, capture_output=True, text=True, timeout=900)
            raw[world.name] = json.loads(out.stdout)
    result: dict = {"pairs_per_world": pairs, "seed": seed, "variant": variants[0], "worlds": {},
                    "variants": {}}
    inscribed = next(iter(raw.values()))["inscribed_radius_m"]
    for name in variants:
        merged = {k: [] for k in ("ok", "ms", "length_m", "clearance_m", "failures", "line_of_sight")}
        astar = []
        for r in raw.values():
            for k in merged:
                merged[k] += r["variants"][name][k]
            astar += r["astar_length_m"]
        result["variants"][name] = _stats(merged, astar, inscribed)
    for wname, r in raw.items():
        s = _stats(r["variants"][variants[0]], r["astar_length_m"], inscribed)
        astar_node = r["astar_node"]
        s.update({
            "costmap_cells": r["width"] * r["height"], "inflate_ms": round(r["inflate_ms"], 3),
            "set_costmap_ms": round(r["set_costmap_ms"], 3),
            "astar_reference_median_ms": round(float(np.median(r["astar_ms"])), 3),
            "astar_node_success": int(sum(astar_node["ok"])),
            "astar_node_median_ms": round(float(np.median(astar_node["ms"])), 3),
            "adjusted_goals": len(r["adjusted"]),
            "adjusted_ok": sum(1 for a in r["adjusted"] if a["ok"] and a["adjusted"]),
            "adjusted_max_moved_m": round(max((a["moved_m"] for a in r["adjusted"] if a["ok"]), default=0),
                                          3),
            "adjusted_clearance_ok": sum(1 for a in r["adjusted"]
                                         if a["ok"] and a["clearance_m"] >= inscribed - 1e-9),
            "unreachable": len(r["refused"]),
            "unreachable_refused": sum(1 for u in r["refused"] if not u["ok"]),
            "unreachable_reasons": sorted({u["message"].split(":")[0] for u in r["refused"]}),
        })
        result["worlds"][wname] = s
    top = result["variants"][variants[0]]
    result.update({k: top[k] for k in ("success_rate", "median_ms", "p95_ms", "median_length_ratio",
                                       "max_length_ratio", "clearance_ok", "min_clearance_m", "pairs",
                                       "line_of_sight", "median_ms_searched", "p95_ms_searched",
                                       "median_length_ratio_searched")})
    result["inscribed_radius_m"] = inscribed
    result["unreachable"] = sum(w["unreachable"] for w in result["worlds"].values())
    result["unreachable_refused"] = sum(w["unreachable_refused"] for w in result["worlds"].values())
    result["goal_met"] = bool(top["success_rate"] == 1.0 and top["clearance_ok"] == top["success"]
                              and top["median_ms"] <= GOAL_MEDIAN_MS
                              and top["median_length_ratio"] <= GOAL_LENGTH_RATIO
                              and result["unreachable_refused"] == result["unreachable"])
    return result


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
