"""explorer (TR §5.4, §8.2): frontier exploration of the global costmap, then the camera sweep of
the explored space, through move_base goals. Services ~start, ~stop (std_srvs/Trigger); publishes
/rover1/explorer/status (sar_msgs/ExplorationStatus), the latched /rover1/explorer/complete
(std_msgs/Bool) and every goal it sends (py_nodes/exploration holds the logic;
docs/exploration.md)."""
import math
import threading

import actionlib
import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid
from sar_msgs.msg import ExplorationStatus
from std_msgs.msg import Bool
from std_srvs.srv import Trigger, TriggerResponse

from py_nodes.exploration.conversions import grid_of, planar_of_transform, pose_stamped
from py_nodes.exploration.explorer import SCHEMA, Explorer, ExplorerConfig
from sar_common.ros_subscribe import StreamTransformListener
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

OUTCOMES = {GoalStatus.SUCCEEDED: "succeeded", GoalStatus.ABORTED: "aborted", GoalStatus.REJECTED: "rejected",
            GoalStatus.PREEMPTED: "preempted", GoalStatus.RECALLED: "preempted", GoalStatus.LOST: "lost"}


def planar_pose(tf_buffer, parent: str, child: str, optical: bool = False):
    """(x, y, yaw) of `child` in `parent` from TF (latest), or None."""
    try:
        t = tf_buffer.lookup_transform(parent, child, rospy.Time(0), rospy.Duration(0.0))
    except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
        return None
    return planar_of_transform(t, optical)


class ExplorerNode:
    def __init__(self, p):
        self.p = p
        self.ex = Explorer(ExplorerConfig.from_params(vars(p)))
        self.lock = threading.Lock()
        self.tf = tf2_ros.Buffer(rospy.Duration(10.0))
        self._tf_listener = StreamTransformListener(self.tf)
        self.client = actionlib.SimpleActionClient(p.move_base_action, MoveBaseAction)
        self.status_pub = rospy.Publisher(p.status_topic, ExplorationStatus, queue_size=5)
        self.complete_pub = rospy.Publisher(p.complete_topic, Bool, queue_size=1, latch=True)
        self.complete_pub.publish(Bool(False))
        self.goal_pub = rospy.Publisher(p.goals_topic, PoseStamped, queue_size=20) if p.goals_topic else None
        self._seq = 0
        self._done: list[tuple[int, str]] = []
        self._completed = False
        rospy.Subscriber(p.costmap_topic, OccupancyGrid, self.on_costmap, queue_size=1, buff_size=2 ** 24)
        rospy.Service("~start", Trigger, self.on_start)
        rospy.Service("~stop", Trigger, self.on_stop)
        rospy.Timer(rospy.Duration(1.0 / p.rate_hz), self.on_timer)
        rospy.Timer(rospy.Duration(1.0 / p.camera_rate_hz), self.on_camera)
        if p.autostart:
            self.on_start(None)
        rospy.loginfo(f"explorer: {p.costmap_topic} -> goals on {p.move_base_action}")

    # ------------------------------------------------------------------------------------ inputs
    def on_costmap(self, msg: OccupancyGrid) -> None:
        grid = grid_of(msg)
        pose = planar_pose(self.tf, self.p.map_frame, self.p.base_frame)
        with self.lock:
            if pose is not None:
                self.ex.on_pose(pose)
            self.ex.on_costmap(grid, rospy.Time.now().to_sec())

    def on_camera(self, _evt) -> None:
        pose = planar_pose(self.tf, self.p.map_frame, self.p.camera_frame, self.p.camera_frame_is_optical)
        if pose is None:
            base = planar_pose(self.tf, self.p.map_frame, self.p.base_frame)
            if base is None:
                return
            off = self.p.camera_offset_m
            pose = (base[0] + off * math.cos(base[2]), base[1] + off * math.sin(base[2]), base[2])
        with self.lock:
            self.ex.on_camera_pose(pose)

    def on_start(self, _req) -> TriggerResponse:
        with self.lock:
            msg = self.ex.start(rospy.Time.now().to_sec())
        rospy.loginfo(f"explorer: {msg}")
        return TriggerResponse(success=True, message=msg)

    def on_stop(self, _req) -> TriggerResponse:
        with self.lock:
            cmd = self.ex.stop()
            self._seq += 1
        if cmd is not None:
            self.client.cancel_goal()
        rospy.loginfo("explorer: stopped")
        return TriggerResponse(success=True, message="stopped")

    def on_goal_done(self, seq: int, state: int) -> None:
        with self.lock:
            self._done.append((seq, OUTCOMES.get(state, "aborted")))

    # -------------------------------------------------------------------------------------- step
    def on_timer(self, _evt) -> None:
        now = rospy.Time.now().to_sec()
        pose = planar_pose(self.tf, self.p.map_frame, self.p.base_frame)
        with self.lock:
            if pose is not None:
                self.ex.on_pose(pose)
            for seq, outcome in self._done:
                if seq == self._seq:
                    self.ex.goal_done(now, outcome)
            self._done.clear()
            cmd = None
            if self.ex.status.phase != "idle" and self.client.wait_for_server(rospy.Duration(0.01)):
                cmd = self.ex.step(now)
            status = self.ex.status
            msg = ExplorationStatus(phase=status.phase, explored_fraction=status.explored_fraction,
                                    frontiers_left=status.frontiers_left,
                                    frontiers_blacklisted=status.frontiers_blacklisted,
                                    exploration_complete=status.exploration_complete,
                                    swept_fraction=status.swept_fraction)
            completed_now = status.exploration_complete and not self._completed
            self._completed = status.exploration_complete
        if cmd is not None:
            self.execute(cmd)
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.p.map_frame
        self.status_pub.publish(msg)
        if completed_now:
            rospy.loginfo(f"explorer: exploration complete ({status.explored_fraction:.3f}); sweeping")
            self.complete_pub.publish(Bool(True))

    def execute(self, cmd) -> None:
        if cmd.kind == "cancel":
            self._seq += 1
            self.client.cancel_goal()
            return
        g = cmd.goal
        target = pose_stamped(self.p.map_frame, rospy.Time.now(), g.x, g.y, g.yaw)
        self._seq += 1
        seq = self._seq
        self.client.send_goal(MoveBaseGoal(target_pose=target),
                              done_cb=lambda state, _result: self.on_goal_done(seq, state))
        if self.goal_pub is not None:
            self.goal_pub.publish(target)
        yaw = "any" if g.yaw is None else f"{g.yaw:+.2f}"
        rospy.loginfo(f"explorer: {g.purpose} goal ({g.x:.2f}, {g.y:.2f}, {yaw})")


def main() -> None:
    init_node("explorer")
    ExplorerNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
