"""A mission's report from its bag: `report.json`, `map.png`, `trajectories.png`, `timeline.png`.

Everything comes from the recorded topics (the mission's state, the agents' reports, the rescued
persons, the Rover's map, the estimated and the true paths, the simulator's contact reports); the
world (for the map's accuracy and the no-fly zones) is the one the mission ran in (`world.yaml`
beside the bag, written by `./sar mission`, or --world). Ground truth is read here, for evaluation
only."""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from launch_py import evaluation as ev

TERMINAL = ("complete", "aborted")


def read_bag(path: str | Path) -> dict:
    """The parts of a mission bag the report needs, as plain Python data (times: sim seconds)."""
    import rosbag

    d = {"states": [], "rescued": [], "agent_events": [], "truth": {}, "estimate": {}, "collisions": [],
         "rtf": [], "map": None, "costmap": None, "last_t": None, "sightings_first": {}, "last_state": None}
    est_topics = {"/rover1/odometry/map": "rover1", "/uav1/odom": "uav1"}
    last_detail: dict[str, str] = {}
    with rosbag.Bag(str(path)) as bag:
        for topic, msg, t in bag.read_messages():
            stamp = msg.header.stamp.to_sec() if hasattr(msg, "header") else t.to_sec()
            d["last_t"] = t.to_sec()   # the recorder's clock (sim time): the bag's end
            if topic == "/mission/state":
                if not d["states"] or d["states"][-1][1] != msg.state:
                    d["states"].append((stamp, msg.state))
                d["last_state"] = msg
                for s in msg.sightings:
                    d["sightings_first"].setdefault(s.color, (stamp, s.agent))
            elif topic == "/mission/rescued":
                d["rescued"].append((stamp, msg.color, msg.position.x, msg.position.y, msg.agent))
            elif topic in ("/rover1/agent_state", "/uav1/agent_state"):
                last = last_detail.get(msg.name)
                if msg.detail and msg.detail != last:
                    d["agent_events"].append((stamp, msg.name, msg.detail))
                last_detail[msg.name] = msg.detail
            elif topic == "/sim/ground_truth":   # every body in one message (TFMessage)
                for tf in msg.transforms:
                    p, t_s = tf.transform.translation, tf.header.stamp.to_sec()
                    d["truth"].setdefault(tf.child_frame_id, []).append((t_s, p.x, p.y, p.z))
            elif topic.startswith("/sim/ground_truth/"):   # one Odometry per body (bags before 2026-12-25)
                p = msg.pose.pose.position
                d["truth"].setdefault(topic.rsplit("/", 1)[1], []).append((stamp, p.x, p.y, p.z))
            elif topic in est_topics:
                p = msg.pose.pose.position
                d["estimate"].setdefault(est_topics[topic], []).append((stamp, p.x, p.y, p.z))
            elif topic == "/sim/collisions":
                d["collisions"].append({"t_s": round(stamp, 3), "kind": msg.kind, "body": msg.body,
                                        "other": msg.other,
                                        "approach_speed_mps": round(msg.approach_speed, 3)})
            elif topic == "/sim/rtf":
                d["rtf"].append(msg.data)
            elif topic == "/rover1/map":
                d["map"] = msg
            elif topic == "/rover1/global_costmap/costmap":
                d["costmap"] = msg
    for track in list(d["truth"].values()) + list(d["estimate"].values()):
        track.sort()
    return d


def _unique_times(track, min_dt=0.05):
    out, last = [], -1e9
    for p in track:
        if p[0] - last >= min_dt:
            out.append(p)
            last = p[0]
    return out


def build_report(d: dict, world=None, outcome: str | None = None, wall_time_s: float | None = None,
                 persons: int | None = None) -> dict:
    states = d["states"]
    start = next((t for t, s in states if s != "init"), states[0][0] if states else 0.0)
    end_state = states[-1][1] if states else "init"
    end = next((t for t, s in states if s in TERMINAL), None)
    if end is None:
        end = max([start] + ([d["last_t"]] if d["last_t"] is not None else []) + [t for t, _ in states])
    if outcome is None:
        outcome = end_state if end_state in TERMINAL else "timeout"
    sim_time = max(0.0, end - start)
    rtf = float(np.median(d["rtf"])) if d["rtf"] else None
    if wall_time_s is None and rtf:
        wall_time_s = sim_time / rtf
    out = {"outcome": outcome, "final_state": end_state, "sim_time_s": round(sim_time, 2),
           "wall_time_s": round(wall_time_s, 2) if wall_time_s is not None else None,
           "rtf": round(sim_time / wall_time_s, 3) if wall_time_s else (round(rtf, 3) if rtf else None),
           "mission_start_s": round(start, 3)}
    # persons
    found = {}
    for t, agent, detail in d["agent_events"]:
        words = detail.split()
        if len(words) >= 2 and words[0] in ("person_found", "arrived"):
            found.setdefault(words[1], (t, agent))
    for color, (t, agent) in d["sightings_first"].items():
        if color not in found:
            found[color] = (t, agent)
    rescued = {c: (t, x, y) for t, c, x, y, _ in d["rescued"]}
    plist = []
    for color in sorted(set(found) | set(rescued)):
        rec = {"color": color, "found_by": found.get(color, (None, None))[1],
               "found_at_s": round(found[color][0] - start, 2) if color in found else None,
               "rescued_at_s": None, "estimate_error_m": None}
        if color in rescued:
            t, x, y = rescued[color]
            rec["rescued_at_s"] = round(t - start, 2)
            rec["estimate"] = [round(x, 3), round(y, 3)]
            truth = ev.position_at(d["truth"].get(f"person_{color}", []), t)
            if truth is not None:
                rec["truth"] = [round(truth[0], 3), round(truth[1], 3)]
                rec["estimate_error_m"] = round(math.hypot(x - truth[0], y - truth[1]), 3)
        plist.append(rec)
    out["persons"] = plist
    out["persons_rescued"] = len(rescued)
    if persons is not None:
        out["persons_expected"] = persons
    out["states"] = [{"t_s": round(t - start, 2), "state": s} for t, s in states]
    out["events"] = [{"t_s": round(t - start, 2), "agent": a, "detail": det}
                     for t, a, det in d["agent_events"]]
    # map, no-fly zones, collisions
    out["map"] = None
    if d["map"] is not None and world is not None:
        m = d["map"]
        grid = np.array(m.data, dtype=np.int8).reshape(m.info.height, m.info.width)
        out["map"] = ev.map_precision_recall(world, grid, m.info.resolution, m.info.origin.position.x,
                                             m.info.origin.position.y)
    zones = [z.polygon for z in world.no_fly_zones] if world is not None else []
    incursions = ev.nofly_incursions(d["truth"].get("uav1", []), zones)
    out["nofly_incursions"] = len(incursions)
    out["nofly_incursion_list"] = incursions
    crashes = [c for c in d["collisions"] if c["kind"] != "landing"]
    out["collisions"] = len(crashes)
    out["collision_list"] = crashes[:50]
    return out


# plots -------------------------------------------------------------------------------------------
def _grid_image(msg):
    g = np.array(msg.data, dtype=np.int16).reshape(msg.info.height, msg.info.width)
    img = np.full(g.shape, 0.75)
    img[g == 0] = 1.0
    img[g > 0] = 1.0 - np.clip(g[g > 0], 0, 100) / 100.0
    res, ox, oy = msg.info.resolution, msg.info.origin.position.x, msg.info.origin.position.y
    return img, [ox, ox + msg.info.width * res, oy, oy + msg.info.height * res]


def _world_outline(ax, world):
    if world is None:
        return
    from matplotlib.patches import Polygon
    sx, sy = world.arena.size
    ax.plot([0, sx, sx, 0, 0], [0, 0, sy, sy, 0], color="0.3", lw=1)
    for box in world.obstacles:
        ax.add_patch(Polygon(box.corners_xy(), closed=True, fill=False, ec="tab:brown", lw=1))
    for z in world.no_fly_zones:
        ax.add_patch(Polygon(z.polygon, closed=True, fc="tab:red", alpha=0.2, ec="tab:red"))


def plot_map(d, world, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 6))
    if d["map"] is not None:
        img, extent = _grid_image(d["map"])
        ax.imshow(img, cmap="gray", origin="lower", extent=extent, vmin=0, vmax=1)
        ax.set_title(f"/rover1/map ({d['map'].info.resolution * 100:.0f} cm cells) over the world's faces")
    else:
        ax.set_title("no /rover1/map in the bag")
    _world_outline(ax, world)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_trajectories(d, world, report, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 6.5))
    if d["map"] is not None:
        img, extent = _grid_image(d["map"])
        ax.imshow(img, cmap="gray", origin="lower", extent=extent, vmin=0, vmax=1, alpha=0.6)
    _world_outline(ax, world)
    colors = {"rover1": "tab:green", "uav1": "tab:purple"}
    for body, track in sorted(d["truth"].items()):
        xy = np.array([p[1:3] for p in _unique_times(track)])
        if len(xy) == 0:
            continue
        if body.startswith("person_"):
            c = body.split("_")[1]
            ax.plot(xy[:, 0], xy[:, 1], color=c if c in ("blue", "yellow") else "k", lw=1, alpha=0.7,
                    label=f"{body} (true)")
        else:
            ax.plot(xy[:, 0], xy[:, 1], color=colors.get(body, "k"), lw=1.5, label=f"{body} (true)")
    for body, track in sorted(d["estimate"].items()):
        xy = np.array([p[1:3] for p in _unique_times(track)])
        if len(xy):
            ax.plot(xy[:, 0], xy[:, 1], "--", color=colors.get(body, "k"), lw=1, label=f"{body} (estimated)")
    for p in report["persons"]:
        if p.get("estimate"):
            ax.plot(*p["estimate"], "x", color="k", ms=9)
            ax.annotate(f"{p['color']} at rescue ({p['estimate_error_m']} m)", p["estimate"], fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("paths: true (solid) and estimated (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


STATE_ORDER = ["init", "take_off", "search", "drive_rover_to_dp", "collect_supplies", "deliver_supplies",
               "complete", "aborted"]


def plot_timeline(report, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(10, 4.5))
    st = report["states"]
    end = max([report["sim_time_s"]] + [s["t_s"] for s in st])
    ts = [s["t_s"] for s in st] + [end]
    ys = [STATE_ORDER.index(s["state"]) if s["state"] in STATE_ORDER else -1 for s in st]
    if ys:
        ax.step(ts, ys + [ys[-1]], where="post", color="tab:blue", lw=2)
    for e in report["events"]:
        word = e["detail"].split()[0] if e["detail"] else ""
        if word in ("person_found", "arrived", "person_lost", "supplies_collected", "supplies_delivered",
                    "exploration_complete", "landed", "took_off"):
            y = -0.6 if e["agent"] == "rover1" else -0.9
            ax.plot(e["t_s"], y, "v" if e["agent"] == "uav1" else "^",
                    color="tab:purple" if e["agent"] == "uav1" else "tab:green")
            ax.annotate(e["detail"], (e["t_s"], y), rotation=60, fontsize=6)
    ax.set_yticks(range(-1, len(STATE_ORDER)), ["events"] + STATE_ORDER)
    ax.set_xlabel("sim time since take-off [s]")
    ax.set_title(f"mission states and events (outcome {report['outcome']})")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_report(bag: str | Path, out_dir: str | Path, world=None, outcome=None, wall_time_s=None,
                 persons=None, extra: dict | None = None) -> dict:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    d = read_bag(bag)
    report = build_report(d, world, outcome, wall_time_s, persons)
    report.update(extra or {})
    (out_dir / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    plot_map(d, world, out_dir / "map.png")
    plot_trajectories(d, world, report, out_dir / "trajectories.png")
    plot_timeline(report, out_dir / "timeline.png")
    return report


def load_world_for(bag: Path, name: str = ""):
    from sim.world import load_world
    if name:
        return load_world(name)
    beside = Path(bag).parent / "world.yaml"
    return load_world(beside) if beside.exists() else None


def main(args) -> int:
    bag = Path(args.bag)
    if not bag.is_file():
        print(f"sar report: no bag {bag}", file=sys.stderr)
        return 2
    world = load_world_for(bag, args.world)
    if world is None:
        print("sar report: no world.yaml beside the bag and no --world: map accuracy and no-fly zones "
              "are left out", file=sys.stderr)
    report = write_report(bag, args.out, world)
    print(json.dumps({k: report[k] for k in ("outcome", "sim_time_s", "persons_rescued", "nofly_incursions",
                                             "collisions")}))
    print(f"[report] written to {args.out}", file=sys.stderr)
    return 0
