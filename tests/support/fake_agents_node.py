"""Fake Rover and UAV agents for the mission's tests: they answer AgentCommands on /<agent>/command
with plausible AgentState reports and events on /<agent>/agent_state (2 Hz and on every event)
and put a found person on /<agent>/dp_state, after short delays, from a script:

    ~finds: [[agent, colour, x, y], ...]   who finds whom, in order, while searching (map_area/search)
    ~delay_s: seconds each task takes
    ~lose: colour the Rover loses once while tracking it ("" = none); it finds it again on the drive
"""
import threading

import rospy
from sar_msgs.msg import AgentCommand, AgentState, DistressedPerson, DistressedPersonArray


class FakeAgents:
    def __init__(self):
        self.finds = [tuple(f) for f in rospy.get_param("~finds", [["uav1", "blue", 7.5, 4.5],
                                                                   ["rover1", "yellow", 3.0, 7.0]])]
        self.delay = float(rospy.get_param("~delay_s", 0.6))
        self.lose = rospy.get_param("~lose", "")
        self.lost = ""
        self.lock = threading.Lock()
        self.done: set[str] = set()  # colours whose supplies were delivered
        self.state = {a: AgentState(name=a, state="idle", mode="autonomous") for a in ("rover1", "uav1")}
        self.pubs = {a: rospy.Publisher(f"/{a}/agent_state", AgentState, queue_size=10) for a in self.state}
        self.dp_pubs = {a: rospy.Publisher(f"/{a}/dp_state", DistressedPersonArray, queue_size=10)
                        for a in self.state}
        self.task_id = {a: 0 for a in self.state}
        for a in self.state:
            rospy.Subscriber(f"/{a}/command", AgentCommand, self.on_command, a, queue_size=10)
        rospy.Timer(rospy.Duration(0.5), lambda _e: self.publish_all())

    def publish_all(self):
        with self.lock:
            for a, s in self.state.items():
                s.header.stamp = rospy.Time.now()
                self.pubs[a].publish(s)

    def report(self, agent, state=None, busy=None, ok=None, detail=None):
        with self.lock:
            s = self.state[agent]
            s.state = s.state if state is None else state
            s.busy = s.busy if busy is None else busy
            s.task_succeeded = s.task_succeeded if ok is None else ok
            s.detail = s.detail if detail is None else detail
            s.header.stamp = rospy.Time.now()
            self.pubs[agent].publish(s)

    def later(self, agent, task, fn, factor=1.0):
        def run(_e):
            if self.task_id[agent] == task:
                fn()
        rospy.Timer(rospy.Duration(self.delay * factor), run, oneshot=True)

    def person(self, agent, color, x, y):
        dp = DistressedPerson(color=color, agent=agent, visible=True)
        dp.header.stamp = rospy.Time.now()
        dp.header.frame_id = "map"
        dp.position.x, dp.position.y = x, y
        msg = DistressedPersonArray(persons=[dp])
        msg.header = dp.header
        self.dp_pubs[agent].publish(msg)

    def next_find(self, agent):
        for a, color, x, y in self.finds:
            if color not in self.done:
                return (color, x, y) if a == agent else None
        return None

    def on_command(self, cmd, agent):
        self.task_id[agent] += 1
        task = self.task_id[agent]
        c, color = cmd.command, cmd.target_color
        rospy.loginfo(f"fake {agent}: {c} {color}")
        self.report(agent, state=c, busy=c not in ("idle",), ok=False, detail=f"start {c}")
        if c == "take_off":
            self.later(agent, task, lambda: self.report(agent, busy=False, ok=True, detail="took_off"))
        elif c in ("search", "map_area"):
            found = self.next_find(agent)
            if found is not None:
                def find(found=found):
                    self.person(agent, *found)
                    self.report(agent, detail=f"person_found {found[0]}")
                self.later(agent, task, find)
            elif c == "map_area":
                self.later(agent, task, lambda: self.report(agent, busy=False, ok=True,
                                                            detail="exploration_complete"))
        elif c == "drive_to_dp":
            pos = [f for f in self.finds if f[1] == color]

            def arrive():
                if pos:
                    self.person(agent, color, pos[0][2], pos[0][3])
                self.report(agent, detail=f"arrived {color}")
            self.later(agent, task, arrive, 0.3 if color == self.lost else 1.0)  # lost: it is near
        elif c == "track" and agent == "rover1" and self.lose == color:
            self.lose, self.lost = "", color
            self.later(agent, task, lambda: self.report(agent, detail=f"person_lost {color}"), 0.3)
        elif c == "collect_supplies":
            self.later(agent, task, lambda: self.report(agent, busy=False, ok=True,
                                                        detail="supplies_collected"))
        elif c == "deliver_supplies":
            def deliver():
                self.done.add(color)
                self.report(agent, busy=False, ok=True, detail=f"supplies_delivered {color}")
            self.later(agent, task, deliver)
        elif c == "land":
            self.later(agent, task, lambda: self.report(agent, busy=False, ok=True, detail="landed"))


def main():
    rospy.init_node("fake_agents")
    FakeAgents()
    rospy.spin()


if __name__ == "__main__":
    main()
