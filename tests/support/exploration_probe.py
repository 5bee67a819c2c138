"""Test probe (reads ground truth and the world file: tests and benchmarks only) for the explorer
and the Rover agent in the simulator. It commands the agent over /rover1/command and records:

- every goal the explorer and the agent send (/rover1/explorer/goal, /rover1/follower/goal) with
  the global costmap's value at the goal cell in the costmap last received before it;
- the agent's events (/rover1/agent_state detail) and the explorer's status;
- `--mode explore`: after every /rover1/map, the share of the world's reachable free space that
  the map knows as free (tests/support/exploration_world.py), against sim time;
- `--mode follow`: at every /rover1/dp_state, whether the colour is visible, the true positions of
  the Rover and that person and their distance (ground truth).

Ends when the explorer has completed and sent `--sweep-goals` sweep goals (explore) or after
`--duration-s` of sim time (follow), or at `--timeout-s`; writes JSON to --out.
"""
import argparse
import json
import math
import sys
import threading
from pathlib import Path

import rospy

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from geometry_msgs.msg import PoseStamped, Twist  # noqa: E402
from nav_msgs.msg import OccupancyGrid, Odometry  # noqa: E402
from sar_msgs.msg import AgentCommand, AgentState, DistressedPersonArray, ExplorationStatus  # noqa: E402
from std_msgs.msg import Bool  # noqa: E402

from py_nodes.exploration.conversions import grid_of  # noqa: E402
from sar_common.frames import yaw_of_quat  # noqa: E402
from sim.world import load_world  # noqa: E402
from tests.support.exploration_world import explored_truth_fraction, reachable_truth  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", required=True)
    ap.add_argument("--mode", choices=("explore", "follow"), required=True)
    ap.add_argument("--color", default="yellow")
    ap.add_argument("--sweep-goals", type=int, default=2)
    ap.add_argument("--duration-s", type=float, default=60.0)
    ap.add_argument("--timeout-s", type=float, default=900.0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--ready-file", default="", help="written once the agent has taken the command")
    args = ap.parse_args()
    rospy.init_node("exploration_probe")
    truth = reachable_truth(load_world(args.world), 0.05) if args.mode == "explore" else None
    lock = threading.Lock()
    rec = {"goals": [], "events": [], "status": [], "fractions": [], "follow": [], "complete_t": None,
           "states": [], "cmd_vel": []}
    costmap = {"grid": None}
    gt = {}

    def now():
        return rospy.Time.now().to_sec()

    def on_costmap(msg):
        g = grid_of(msg)
        with lock:
            costmap["grid"] = g

    def on_goal(source):
        def cb(msg: PoseStamped):
            with lock:
                g = costmap["grid"]
                cost = g.value_at(msg.pose.position.x, msg.pose.position.y) if g is not None else None
                rec["goals"].append({"t": now(), "source": source, "x": msg.pose.position.x,
                                     "y": msg.pose.position.y, "cost": cost})
        return cb

    def on_state(msg: AgentState):
        with lock:
            rec["states"].append((now(), msg.state, msg.busy, msg.task_succeeded))
            if msg.detail and (not rec["events"] or rec["events"][-1][1] != msg.detail):
                rec["events"].append((now(), msg.detail))

    def on_status(msg: ExplorationStatus):
        with lock:
            rec["status"].append((now(), msg.phase, msg.explored_fraction, msg.frontiers_left,
                                  msg.frontiers_blacklisted, msg.swept_fraction))

    def on_complete(msg: Bool):
        with lock:
            if msg.data and rec["complete_t"] is None:
                rec["complete_t"] = now()

    def on_map(msg: OccupancyGrid):
        f = explored_truth_fraction(truth, grid_of(msg))
        with lock:
            rec["fractions"].append((now(), f))

    def on_gt(name):
        def cb(msg: Odometry):
            q = msg.pose.pose.orientation    # (x, y, yaw): the yaw for diagnosis
            gt[name] = (msg.pose.pose.position.x, msg.pose.pose.position.y, yaw_of_quat((q.x, q.y, q.z, q.w)))
        return cb

    def on_dp(msg: DistressedPersonArray):
        r, p = gt.get("rover1"), gt.get(f"person_{args.color}")
        if r is None or p is None:
            return
        est = next((e for e in msg.persons if e.color == args.color), None)
        with lock:
            rec["follow"].append({"t": now(), "visible": bool(est is not None and est.visible),
                                  "distance": math.hypot(p[0] - r[0], p[1] - r[1]), "rover": r, "person": p,
                                  "est_distance": (math.hypot(est.position.x - r[0], est.position.y - r[1])
                                                   if est is not None else None)})

    rospy.Subscriber("/rover1/global_costmap/costmap", OccupancyGrid, on_costmap, queue_size=1,
                     buff_size=2 ** 24)
    rospy.Subscriber("/rover1/explorer/goal", PoseStamped, on_goal("explorer"), queue_size=50)
    rospy.Subscriber("/rover1/follower/goal", PoseStamped, on_goal("agent"), queue_size=50)
    rospy.Subscriber("/rover1/agent_state", AgentState, on_state, queue_size=50)
    rospy.Subscriber("/rover1/explorer/status", ExplorationStatus, on_status, queue_size=20)
    rospy.Subscriber("/rover1/explorer/complete", Bool, on_complete, queue_size=5)
    if args.mode == "explore":
        rospy.Subscriber("/rover1/map", OccupancyGrid, on_map, queue_size=1, buff_size=2 ** 24)
    else:
        rospy.Subscriber("/sim/ground_truth/rover1", Odometry, on_gt("rover1"), queue_size=5)
        rospy.Subscriber(f"/sim/ground_truth/person_{args.color}", Odometry, on_gt(f"person_{args.color}"),
                         queue_size=5)
        rospy.Subscriber("/rover1/dp_state", DistressedPersonArray, on_dp, queue_size=5)

        def on_cmd(msg: Twist):   # what the navigator commanded (speed, yaw rate), for diagnosis
            with lock:
                rec["cmd_vel"].append((now(), round(msg.linear.x, 3), round(msg.angular.z, 3)))
        rospy.Subscriber("/rover1/cmd_vel", Twist, on_cmd, queue_size=20)
    pub = rospy.Publisher("/rover1/command", AgentCommand, queue_size=5, latch=True)
    wanted = "map_area" if args.mode == "explore" else "track"
    while not rospy.is_shutdown() and now() <= 0.0:
        rospy.sleep(0.05)
    # the command, repeated until the agent has taken it
    t_cmd = None
    while not rospy.is_shutdown():
        with lock:
            taken = any(s[1] == wanted and s[2] for s in rec["states"])
        if taken:
            break
        pub.publish(AgentCommand(agent="rover1", command=wanted,
                                 target_color=args.color if wanted == "track" else ""))
        t_cmd = now()
        rospy.sleep(1.0)
    rec["command_t"] = t_cmd
    if args.ready_file:
        Path(args.ready_file).write_text(f"{now()}\n")
    t0 = now()
    while not rospy.is_shutdown():
        rospy.sleep(0.5)
        with lock:
            t = now()
            if args.mode == "explore" and rec["complete_t"] is not None:
                sweeps = [g for g in rec["goals"] if g["t"] > rec["complete_t"] and g["source"] == "explorer"]
                if len(sweeps) >= args.sweep_goals:
                    break
            if args.mode == "follow" and t - t0 >= args.duration_s:
                break
            if t - t0 >= args.timeout_s:
                rec["timed_out"] = True
                break
    with lock:
        rec["end_t"] = now()
        Path(args.out).write_text(json.dumps(rec))
    return 0


if __name__ == "__main__":
    sys.exit(main())
