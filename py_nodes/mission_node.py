"""mission (/base/mission, TR §4.1): the Base Station's state machine. Commands the agents on
/rover1/command and /uav1/command (sar_msgs/AgentCommand, latched), listens to their
/<agent>/agent_state and to the trackers' /<agent>/dp_state, publishes /mission/state
(MissionState) and /mission/rescued (DistressedPerson), serves ~command (MissionCommand: takeoff,
search, abort, status). The logic is py_nodes/mission (no rospy); docs/mission.md."""
import os
import threading
from pathlib import Path

import rospy
from sar_msgs.msg import AgentCommand, AgentState, DistressedPerson, DistressedPersonArray, MissionState
from sar_msgs.srv import MissionCommand, MissionCommandResponse

from py_nodes.mission.coordinator import AgentReport, Coordinator, Outcome
from py_nodes.mission.machine import ROVER, UAV, Command, MachineConfig, MissionMachine, Sighting
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = Path(__file__).resolve().parent / "config" / "mission.yaml"


def state_file(p) -> Path:
    if p.state_file:
        return Path(p.state_file)
    run_dir = os.environ.get("SAR_RUN_DIR")
    base = Path(run_dir) if run_dir else Path(os.environ.get("ROS_HOME", Path.home() / ".ros"))
    return base / "mission_state.json"


class MissionNode:
    def __init__(self, p):
        self.p = p
        self.lock = threading.Lock()
        cfg = MachineConfig(persons=p.persons, reacquire_timeout_s=p.reacquire_timeout_s,
                            sighting_max_age_s=p.sighting_max_age_s)
        self.path = state_file(p)
        machine = None
        if p.resume and self.path.exists():
            try:
                machine = MissionMachine.load(self.path, cfg)
                rospy.loginfo(f"mission: resumed in state {machine.state} from {self.path}")
            except (ValueError, KeyError, TypeError) as err:
                rospy.logwarn(f"mission: cannot resume from {self.path} ({err}); starting in init")
        self.c = Coordinator(machine, cfg)
        self.agent_msgs: dict[str, AgentState] = {}
        self.person_msgs: dict[str, DistressedPerson] = {}
        self.cmd_pubs = {a: rospy.Publisher(f"/{a}/command", AgentCommand, queue_size=10, latch=True)
                         for a in (ROVER, UAV)}
        self.state_pub = rospy.Publisher("/mission/state", MissionState, queue_size=10, latch=True)
        self.rescued_pub = rospy.Publisher("/mission/rescued", DistressedPerson, queue_size=10, latch=True)
        for a in (ROVER, UAV):
            rospy.Subscriber(f"/{a}/agent_state", AgentState, self.on_agent_state, queue_size=20)
        for t in p.dp_state_topics:
            rospy.Subscriber(t, DistressedPersonArray, self.on_dp_state, queue_size=10)
        rospy.Service("~command", MissionCommand, self.on_command)
        for cmd in self.c.m.commands.values():  # a resumed machine re-sends what the agents must do
            self.send(cmd)
        self.save()
        self.publish_state()
        rospy.Timer(rospy.Duration(1.0 / p.publish_rate_hz), self.on_timer)
        rospy.loginfo(f"mission: {p.persons} persons to rescue; state {self.c.m.state}; saved in {self.path}")

    # inputs ------------------------------------------------------------------------------------
    def on_agent_state(self, msg: AgentState) -> None:
        pos = msg.pose.position
        r = AgentReport(msg.name, msg.state, msg.mode, msg.busy, msg.task_succeeded, msg.detail,
                        pos.x, pos.y, pos.z, msg.header.stamp.to_sec())
        with self.lock:
            self.agent_msgs[msg.name] = msg
            before = (self.c.m.state, len(self.c.m.rescued))
            out = self.c.on_report(r, self.now())
            self.after(out, before)

    def on_dp_state(self, msg: DistressedPersonArray) -> None:
        with self.lock:
            for dp in msg.persons:
                if not dp.color:
                    continue
                stamp = dp.header.stamp.to_sec() or msg.header.stamp.to_sec()
                if not dp.lost:
                    self.person_msgs[dp.color] = dp
                before = (self.c.m.state, len(self.c.m.rescued))
                out = self.c.on_sighting(Sighting(dp.color, dp.agent, dp.position.x, dp.position.y,
                                                  stamp - dp.seconds_since_seen, dp.visible, dp.lost,
                                                  at_s=None if dp.visible else stamp),
                                         self.now())
                self.after(out, before)

    def on_command(self, req):
        cmd = req.command.strip().lower()
        with self.lock:
            if cmd == "status":
                res_ok, text = True, self.status_text()
            elif cmd in ("takeoff", "search", "abort"):
                before = (self.c.m.state, len(self.c.m.rescued))
                res = self.c.command(cmd, self.now())
                self.after_result(res, before)
                res_ok, text = res.accepted, res.reason
            else:
                res_ok = False
                text = f"unknown command {req.command!r}; commands: takeoff, search, abort, status"
            level = rospy.loginfo if res_ok else rospy.logwarn
            level(f"mission: command {cmd}: {'accepted' if res_ok else 'refused'}: {text}")
            return MissionCommandResponse(success=res_ok, message=text, state=self.state_msg())

    def on_timer(self, _event) -> None:
        with self.lock:
            before = (self.c.m.state, len(self.c.m.rescued))
            self.after(self.c.tick(self.now()), before)
            self.save()  # the sightings too
            self.publish_state()

    # outputs -----------------------------------------------------------------------------------
    def after_result(self, res, before) -> None:
        self.after(Outcome(results=[res], commands=list(res.commands)), before)

    def after(self, out, before) -> None:
        for res in out.results:
            if res.accepted:
                rospy.loginfo(f"mission: {res.reason}")
            else:
                rospy.logdebug(f"mission: refused: {res.reason}")
        for cmd in out.commands:
            self.send(cmd)
        m = self.c.m
        if len(m.rescued) > before[1]:
            self.publish_rescued(m.rescued[-1])
        if out.commands or any(r.accepted for r in out.results) or (m.state, len(m.rescued)) != before:
            self.save()
            self.publish_state()

    def send(self, cmd: Command) -> None:
        msg = AgentCommand(agent=cmd.agent, command=cmd.command, target_color=cmd.target_color)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "map"
        if cmd.target is not None:
            msg.target.x, msg.target.y, msg.target.z = cmd.target
        self.cmd_pubs[cmd.agent].publish(msg)
        rospy.loginfo(f"mission: {cmd.agent} <- {cmd.command} {cmd.target_color}".rstrip())

    def publish_rescued(self, color: str) -> None:
        dp = self.person_msgs.get(color)
        msg = DistressedPerson(color=color)
        if dp is not None:
            msg = dp
        rec = self.c.m.persons.get(color)
        if rec is not None and rec.rescue_estimate is not None:
            msg.position.x, msg.position.y = rec.rescue_estimate
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "map"
        self.rescued_pub.publish(msg)

    def state_msg(self) -> MissionState:
        m = self.c.m
        msg = MissionState(state=m.state, current_color=m.current_color, persons_found=m.persons_found,
                           persons_rescued=len(m.rescued), rescued_colors=list(m.rescued))
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "map"
        msg.agents = [self.agent_msgs[a] for a in sorted(self.agent_msgs)]
        sightings = []
        for color, s in sorted(m.sightings.items()):
            dp = self.person_msgs.get(color) or DistressedPerson(color=color, agent=s.agent)
            dp.position.x, dp.position.y = s.x, s.y
            sightings.append(dp)
        msg.sightings = sightings
        return msg

    def publish_state(self) -> None:
        self.state_pub.publish(self.state_msg())

    def status_text(self) -> str:
        m = self.c.m
        agents = ", ".join(f"{a.name} {a.state}{' (busy)' if a.busy else ''}"
                           for a in self.agent_msgs.values())
        seen = ", ".join(f"{c} ({s.x:.1f}, {s.y:.1f})" for c, s in sorted(m.sightings.items()))
        return (f"state {m.state}" + (f" serving {m.current_color}" if m.current_color else "")
                + f"; found {m.persons_found}, rescued {len(m.rescued)}/{self.p.persons}"
                + (f" ({', '.join(m.rescued)})" if m.rescued else "")
                + f"; agents: {agents or 'none reported'}; sightings: {seen or 'none'}")

    def save(self) -> None:
        try:
            self.c.m.save(self.path)
        except OSError as err:
            rospy.logwarn_throttle(30, f"mission: cannot save the state to {self.path}: {err}")

    @staticmethod
    def now() -> float:
        return rospy.Time.now().to_sec()


def main() -> None:
    init_node("mission")
    MissionNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
