"""The UAV's navigation as launched (tests/support/uav_mission.py; `./sar bench uav`): the default
world at rate 0 with the flight controller behind MAVLink, realistic mocap, the offboard node, the
costmap, the C++ grid planner and uav_agent, a stand-in for the Rover's tracker; take off, search,
collect, deliver to the moving blue person, land on the Rover. A UDP relay between the offboard
node and the flight controller (tests/support/mavlink_tap.py) times each velocity setpoint from
its ROS message to its MAVLink packet.

Keys: coverage (fraction of the arena outside the no-fly zones seen by the camera footprint at the
end of the search, from the true pose and attitude), sim_s_to_95 (sim seconds of search to 95 %),
coverage_curve ([sim s, fraction] every 5 s), search_sim_s, delivery_error_m (true horizontal
distance UAV - person when the deliver signal began), setpoint_latency_ms (mean, p50, p95, max,
count), no_fly_entries, floor_violations, steps (ok, sim s each), sim_s, wall_s, rtf, planner."""
import math
import tempfile
from pathlib import Path

import numpy as np

from tests.support import uav_mission as um

WORLD = "visionen"
STEPS = "take_off;search;collect;deliver blue;land_rover"


def run() -> dict:
    with tempfile.TemporaryDirectory(prefix="bench_uav_") as tmp:
        r = um.run_mission(Path(tmp), STEPS, world=WORLD, rate=0.0, wall_timeout_s=1200.0, tap=True)
    steps = {s["name"]: {"ok": s["ok"], "sim_s": round(s["t1"] - s["t0"], 2), "message": s["message"]}
             for s in r["steps"]}
    out: dict = {"planner": r["planner"], "steps": steps}
    names = [s["name"] for s in r["steps"]]
    if "search" in names:
        st = um.step(r, "search")
        curve = um.coverage_curve(r, WORLD, st["t0"], st["t1"])
        to95 = next((t for t, f in curve if f >= 0.95), None)
        out.update(coverage=round(curve[-1][1], 4), sim_s_to_95=None if to95 is None else round(to95, 2),
                   search_sim_s=round(st["t1"] - st["t0"], 2),
                   coverage_curve=[[round(t, 1), round(f, 4)] for t, f in curve[::250]] + [list(curve[-1])])
    else:
        out.update(coverage=None, sim_s_to_95=None)
    if "deliver" in names and um.step(r, "deliver")["t_signal"] is not None:
        out["delivery_error_m"] = round(um.delivery_error(r, "blue"), 4)
    else:
        out["delivery_error_m"] = None
    lat = np.asarray((r.get("tap") or {}).get("latencies_ms", []), float)
    out["setpoint_latency_ms"] = None
    if lat.size:
        out["setpoint_latency_ms"] = {
            "mean": round(float(lat.mean()), 2), "p50": round(float(np.median(lat)), 2),
            "p95": round(float(np.percentile(lat, 95)), 2), "max": round(float(lat.max()), 2),
            "count": int(lat.size), "twists": r["tap"]["twists"], "mavlink_setpoints": r["tap"]["setpoints"]}
    t0, t1 = r["steps"][0]["t0"], r["steps"][-1]["t1"]
    out["no_fly_entries"] = um.zone_entries(r, WORLD)
    out["floor_violations"] = len(um.floor_violations(r, t0, t1))
    out["sim_s"], out["wall_s"] = round(t1 - t0, 2), round(r["wall_s"], 2)
    out["rtf"] = round((t1 - t0) / r["wall_s"], 3) if r["wall_s"] > 0 else math.nan
    return out
