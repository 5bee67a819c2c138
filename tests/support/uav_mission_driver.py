"""Test support: drives the UAV agent through a scenario and records the simulator's ground truth
(tests and benchmarks may read it; autonomy never does).

    uav_mission_driver.py OUT_JSON --steps "take_off;search;collect;deliver blue;land_site 3,1.5;
                                            take_off;land_rover" [--step-timeout S] [--wall-timeout S]

Steps: take_off, search, land_rover (AgentCommand on /uav1/command, done at the agent's event),
track COLOR SECONDS (AgentCommand "track" for that long in sim time; ok unless the agent
reports a failure), collect, deliver COLOR (the actions /uav1/collect_supplies,
/uav1/deliver_supplies; the time of the "signalling" feedback is recorded), land_site X,Y (the
service /uav1/land). Writes JSON: steps
[{name, arg, t0, t1, ok, message, t_signal}], uav [[t, x, y, z, roll, pitch, yaw]], persons
{color: [[t, x, y]]}, rover [[t, x, y]], events [[t, state, detail]], fc [[t, armed, landed_state,
mode]], collisions [[t, kind, other]]; t in sim seconds.
"""
import argparse
import json
import math
import sys
import threading
import time

import actionlib
import rospy
from nav_msgs.msg import Odometry
from sar_msgs.msg import (
    AgentCommand,
    AgentState,
    CollectSuppliesAction,
    CollectSuppliesGoal,
    Collision,
    DeliverSuppliesAction,
    DeliverSuppliesGoal,
    FlightControllerState,
)
from sar_msgs.srv import Land

from sar_common.frames import quat_to_euler


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.uav, self.rover, self.persons = [], [], {}
        self.events, self.fc, self.collisions = [], [], []
        self.fc_last: FlightControllerState | None = None
        rospy.Subscriber("/sim/ground_truth/uav1", Odometry, self.on_uav, queue_size=200)
        rospy.Subscriber("/sim/ground_truth/rover1", Odometry, self.on_rover, queue_size=50)
        for c in ("blue", "yellow"):
            rospy.Subscriber(f"/sim/ground_truth/person_{c}", Odometry, lambda m, c=c: self.on_person(c, m),
                             queue_size=200)
        rospy.Subscriber("/uav1/agent_state", AgentState, self.on_state, queue_size=50)
        rospy.Subscriber("/uav1/fc_state", FlightControllerState, self.on_fc, queue_size=50)
        rospy.Subscriber("/sim/collisions", Collision, self.on_collision, queue_size=50)

    def on_uav(self, m):
        p, q = m.pose.pose.position, m.pose.pose.orientation
        r, pi, y = quat_to_euler((q.x, q.y, q.z, q.w))
        with self.lock:
            self.uav.append([m.header.stamp.to_sec(), p.x, p.y, p.z, r, pi, y])

    def on_rover(self, m):
        p = m.pose.pose.position
        with self.lock:
            self.rover.append([m.header.stamp.to_sec(), p.x, p.y])

    def on_person(self, color, m):
        p = m.pose.pose.position
        with self.lock:
            self.persons.setdefault(color, []).append([m.header.stamp.to_sec(), p.x, p.y])

    def on_state(self, m):
        with self.lock:
            if not self.events or self.events[-1][1:] != [m.state, m.detail]:
                self.events.append([rospy.get_time(), m.state, m.detail])

    def on_fc(self, m):
        with self.lock:
            self.fc_last = m
            if not self.fc or self.fc[-1][1:] != [m.armed, m.landed_state, m.mode]:
                self.fc.append([rospy.get_time(), m.armed, m.landed_state, m.mode])

    def on_collision(self, m):
        with self.lock:
            self.collisions.append([m.header.stamp.to_sec(), m.kind, m.other])

    def dump(self) -> dict:
        with self.lock:
            return {"uav": self.uav, "rover": self.rover, "persons": self.persons, "events": self.events,
                    "fc": self.fc, "collisions": self.collisions}


def wait_until(pred, timeout_s: float, wall_deadline: float) -> bool:
    t_end = rospy.get_time() + timeout_s
    while not rospy.is_shutdown():
        if pred():
            return True
        if rospy.get_time() > t_end or time.monotonic() > wall_deadline:
            return False
        time.sleep(0.05)
    return False


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--steps", required=True)
    ap.add_argument("--step-timeout", type=float, default=240.0, help="sim seconds per step")
    ap.add_argument("--wall-timeout", type=float, default=900.0)
    args = ap.parse_args()
    rospy.init_node("uav_mission_driver", disable_signals=True)
    wall_deadline = time.monotonic() + args.wall_timeout
    rec = Recorder()
    cmd_pub = rospy.Publisher("/uav1/command", AgentCommand, queue_size=5, latch=False)
    collect = actionlib.SimpleActionClient("/uav1/collect_supplies", CollectSuppliesAction)
    deliver = actionlib.SimpleActionClient("/uav1/deliver_supplies", DeliverSuppliesAction)
    land = rospy.ServiceProxy("/uav1/land", Land)
    out = {"steps": [], "ready": False}

    def ready():
        fc = rec.fc_last
        return (fc is not None and fc.connected and fc.mocap_health == "ok" and rec.events
                and cmd_pub.get_num_connections() > 0)

    out["ready"] = wait_until(ready, 120.0, wall_deadline) and collect.wait_for_server(rospy.Duration(30)) \
        and deliver.wait_for_server(rospy.Duration(30))
    ok_all = out["ready"]
    for step in (s.strip() for s in args.steps.split(";") if s.strip()) if ok_all else ():
        name, _, arg = step.partition(" ")
        rec_step = {"name": name, "arg": arg, "t0": rospy.get_time(), "ok": False, "message": "",
                    "t_signal": None}
        n_events = len(rec.events)

        def event(prefixes, n0=n_events):
            with rec.lock:
                for _, _, detail in rec.events[n0:]:
                    if any(detail.startswith(p) for p in prefixes):
                        return detail
            return None

        def command(cmd, color=""):
            m = AgentCommand()
            m.header.stamp, m.agent, m.command, m.target_color = rospy.Time.now(), "uav1", cmd, color
            cmd_pub.publish(m)

        if name in ("take_off", "search", "land_rover"):
            cmd, want = {"take_off": ("take_off", "took_off"), "search": ("search", "search_complete"),
                         "land_rover": ("land", "landed")}[name]
            command(cmd, "rover1" if name == "land_rover" else "")
            wait_until(lambda want=want, cmd=cmd: event([want, f"failed {cmd}"]), args.step_timeout,
                       wall_deadline)
            detail = event([want, f"failed {cmd}"])
            rec_step["ok"], rec_step["message"] = detail == want, detail or "timed out"
        elif name == "track":
            color, _, secs = arg.partition(" ")
            command("track", color)
            t_end = rospy.get_time() + float(secs)
            wait_until(lambda t_end=t_end: rospy.get_time() >= t_end or event(["failed track"]),
                       float(secs) + 10.0, wall_deadline)
            failed = event(["failed track"])
            rec_step["ok"] = not failed and rospy.get_time() >= t_end
            rec_step["message"] = failed or ("tracked" if rec_step["ok"] else "timed out")
        elif name in ("collect", "deliver"):
            client = collect if name == "collect" else deliver
            goal = (CollectSuppliesGoal() if name == "collect"
                    else DeliverSuppliesGoal(color=arg, radius_m=0.0))
            if name == "collect":
                goal.supply_point.x = math.nan

            def on_feedback(fb, r=rec_step):
                if fb.phase == "signalling" and r["t_signal"] is None:
                    r["t_signal"] = rospy.get_time()

            client.send_goal(goal, feedback_cb=on_feedback)
            done = wait_until(lambda c=client: c.get_state() not in (actionlib.GoalStatus.PENDING,
                                                                     actionlib.GoalStatus.ACTIVE),
                              args.step_timeout, wall_deadline)
            result = client.get_result()
            if not done:
                client.cancel_goal()
            rec_step["ok"] = bool(done and result is not None and result.success)
            rec_step["message"] = result.message if result is not None else "timed out"
        elif name == "land_site":
            x, y = (float(v) for v in arg.split(","))
            site = Land._request_class().landing_site
            site.x, site.y = x, y
            try:
                r = land(site, False)
                rec_step["ok"], rec_step["message"] = r.success, r.message
            except rospy.ServiceException as err:
                rec_step["message"] = str(err)
        else:
            rec_step["message"] = f"unknown step {name}"
        if name.startswith("land"):   # landed means disarmed too
            wait_until(lambda: rec.fc_last is not None and not rec.fc_last.armed, 20.0, wall_deadline)
            rec_step["disarmed"] = rec.fc_last is not None and not rec.fc_last.armed
        rec_step["t1"] = rospy.get_time()
        out["steps"].append(rec_step)
        print(f"step {step}: ok={rec_step['ok']} {rec_step['message']} "
              f"({rec_step['t1'] - rec_step['t0']:.1f} s sim)", flush=True)
        if not rec_step["ok"]:
            ok_all = False
            break
    out.update(rec.dump())
    with open(args.out, "w") as f:
        json.dump(out, f)
    rospy.signal_shutdown("done")
    return 0 if ok_all else 3


if __name__ == "__main__":
    sys.exit(main())
