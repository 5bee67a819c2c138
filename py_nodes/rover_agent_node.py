"""rover_agent (TR §4.1.1): executes the Base Station's commands for the Rover (/rover1/command,
sar_msgs/AgentCommand): map_area (the explorer's ~start), track (follows a colour, TR §5.5.2),
drive_to_dp (to another agent's estimate until the own camera sees the person), idle; publishes
/rover1/agent_state (sar_msgs/AgentState) at state_rate_hz and on every event
(py_nodes/rover_agent holds the logic; docs/exploration.md)."""
import threading

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid
from sar_msgs.msg import AgentCommand, AgentState, DistressedPersonArray
from std_msgs.msg import Bool, String
from std_srvs.srv import Trigger

from py_nodes.exploration.conversions import grid_of, pose_stamped
from py_nodes.explorer_node import planar_pose
from py_nodes.rover_agent.agent import SCHEMA, AgentConfig, Estimate, RoverAgent
from sar_common.frames import quat_from_yaw
from sar_common.ros_subscribe import StreamTransformListener
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node


def estimates(msg: DistressedPersonArray, default_agent: str) -> list[Estimate]:
    stamp = msg.header.stamp.to_sec()
    return [Estimate(p.color, p.agent or default_agent, p.position.x, p.position.y, p.velocity.x,
                     p.velocity.y, p.visible, p.lost, (p.header.stamp.to_sec() or stamp))
            for p in msg.persons]


class Ports:
    """The agent's way to the explorer and the navigator."""

    def __init__(self, p):
        self.p = p
        self.client = actionlib.SimpleActionClient(p.move_base_action, MoveBaseAction)
        self.goal_pub = (rospy.Publisher(p.follow_goal_topic, PoseStamped, queue_size=20)
                         if p.follow_goal_topic else None)
        self.on_done = None

    def _trigger(self, name: str) -> bool:
        try:
            rospy.wait_for_service(name, timeout=5.0)
            r = rospy.ServiceProxy(name, Trigger)()
            return r.success
        except (rospy.ROSException, rospy.ServiceException) as err:
            rospy.logwarn(f"rover_agent: {name}: {err}")
            return False

    def explorer_start(self) -> bool:
        return self._trigger(self.p.explorer_start_service)

    def explorer_stop(self) -> bool:
        return self._trigger(self.p.explorer_stop_service)

    def send_goal(self, x, y, yaw, purpose) -> None:
        target = pose_stamped(self.p.map_frame, rospy.Time.now(), x, y, yaw)
        self.client.send_goal(MoveBaseGoal(target_pose=target), done_cb=lambda s, r: self.on_done(s))
        if self.goal_pub is not None:
            self.goal_pub.publish(target)
        rospy.logdebug(f"rover_agent: {purpose} goal ({x:.2f}, {y:.2f})")

    def cancel_goal(self) -> None:
        self.client.cancel_goal()


class RoverAgentNode:
    def __init__(self, p):
        self.p = p
        self.name = p.name or rospy.get_namespace().strip("/") or "rover1"
        self.lock = threading.RLock()
        self.ports = Ports(p)
        self.ports.on_done = self.on_nav_done
        self.agent = RoverAgent(AgentConfig.from_params(vars(p)), self.ports)
        self.mode = ""
        self.tf = tf2_ros.Buffer(rospy.Duration(10.0))
        self._tf_listener = StreamTransformListener(self.tf)
        self.state_pub = rospy.Publisher(p.state_topic, AgentState, queue_size=20)
        rospy.Subscriber(p.command_topic, AgentCommand, self.on_command, queue_size=10)
        rospy.Subscriber(p.dp_topic, DistressedPersonArray, self.on_own, queue_size=5)
        for t in p.other_dp_topics:
            rospy.Subscriber(t, DistressedPersonArray, self.on_other, queue_size=5)
        rospy.Subscriber(p.mode_topic, String, self.on_mode, queue_size=5)
        rospy.Subscriber(p.costmap_topic, OccupancyGrid, self.on_costmap, queue_size=1, buff_size=2 ** 24)
        rospy.Subscriber(p.explorer_complete_topic, Bool, self.on_complete, queue_size=5)
        rospy.Timer(rospy.Duration(1.0 / p.step_rate_hz), self.on_step)
        rospy.Timer(rospy.Duration(1.0 / p.state_rate_hz), lambda _e: self.publish_state())
        rospy.loginfo(f"rover_agent: {self.name} listening on {p.command_topic}")

    def on_command(self, msg: AgentCommand) -> None:
        if msg.agent and msg.agent != self.name:
            return
        target = (msg.target.x, msg.target.y)
        with self.lock:
            why = self.agent.on_command(msg.command, msg.target_color, target, rospy.Time.now().to_sec())
            if why:
                self.agent.detail = f"refused: {why}"
        rospy.loginfo(f"rover_agent: command {msg.command} {msg.target_color}"
                      + (f" refused: {why}" if why else ""))
        self.publish_state()

    def on_own(self, msg) -> None:
        with self.lock:
            self.agent.on_own_estimates(estimates(msg, self.name), rospy.Time.now().to_sec())
        self.flush_events()

    def on_other(self, msg) -> None:
        with self.lock:
            self.agent.on_other_estimates(estimates(msg, "other"), rospy.Time.now().to_sec())

    def on_mode(self, msg) -> None:
        self.mode = msg.data

    def on_costmap(self, msg) -> None:
        grid = grid_of(msg)
        with self.lock:
            self.agent.on_costmap(grid)

    def on_complete(self, msg) -> None:
        if msg.data:
            with self.lock:
                self.agent.on_exploration_complete()
            self.flush_events()

    def on_nav_done(self, _state) -> None:
        with self.lock:
            self.agent.on_nav_done("done")

    def on_step(self, _evt) -> None:
        pose = planar_pose(self.tf, self.p.map_frame, self.p.base_frame)
        with self.lock:
            if pose is not None:
                self.agent.on_pose(pose)
            self.agent.step(rospy.Time.now().to_sec())
        self.flush_events()

    def flush_events(self) -> None:
        with self.lock:
            events = self.agent.take_events()
        for e in events:
            rospy.loginfo(f"rover_agent: {e}")
            self.publish_state(detail=e)

    def publish_state(self, detail: str | None = None) -> None:
        with self.lock:
            a = self.agent
            msg = AgentState(name=self.name, state=a.state, mode=self.mode, busy=a.busy,
                             task_succeeded=a.task_succeeded, detail=a.detail if detail is None else detail)
            pose = a.pose
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.p.map_frame
        if pose is not None:
            msg.pose.position.x, msg.pose.position.y = pose[0], pose[1]
            q = msg.pose.orientation
            q.x, q.y, q.z, q.w = quat_from_yaw(pose[2])
        else:
            msg.pose.orientation.w = 1.0
        self.state_pub.publish(msg)


def main() -> None:
    init_node("rover_agent")
    RoverAgentNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
