"""rover_navigator (TR §5.3): move_base_msgs/MoveBaseAction on /rover1/move_base and
/rover1/move_base_simple/goal → the planner's /rover1/planner/make_plan → regulated pure pursuit on
the pose of TF map → rover1/base_link → /rover1/cmd_vel, with replanning and recoveries;
/rover1/navigation/status (py_nodes/navigation/navigator.py holds the logic; docs/navigation.md)."""
import math

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import OccupancyGrid, Odometry
from sar_msgs.msg import NavigationStatus
from sar_msgs.srv import PlanPath, PlanPathRequest
from std_srvs.srv import Empty

from py_nodes.navigation.geometry import CostGrid, Pose2D
from py_nodes.navigation.navigator import (
    FAILED,
    SCHEMA,
    SUCCEEDED,
    Goal,
    Navigator,
    PlanResult,
    config_from_params,
)
from sar_common.frames import quat_from_yaw, yaw_of_quat
from sar_common.ros_publish import StreamPublisher
from sar_common.ros_subscribe import ON_DEMAND_POLL_S, StreamSubscriber, StreamTransformListener
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node


def grid_of(msg: OccupancyGrid) -> CostGrid:
    i = msg.info
    return CostGrid(i.resolution, i.origin.position.x, i.origin.position.y, i.width, i.height, msg.data,
                    msg.header.stamp.to_sec())


def pose_stamped(frame: str, x: float, y: float, yaw: float | None) -> PoseStamped:
    ps = PoseStamped()
    ps.header.frame_id = frame
    ps.header.stamp = rospy.Time.now()
    ps.pose.position.x, ps.pose.position.y = x, y
    q = ps.pose.orientation
    if yaw is None:
        q.x = q.y = q.z = q.w = 0.0  # the contract's "any final heading"
    else:
        q.x, q.y, q.z, q.w = quat_from_yaw(yaw)
    return ps


class NavigatorNode:
    def __init__(self, p):
        self.p = p
        self.server = actionlib.SimpleActionServer(p.action_ns, MoveBaseAction, auto_start=False)
        # one lock for the navigator and the action server: actionlib calls the goal and preempt
        # callbacks holding its lock, and the control loop calls the server (feedback, results)
        # holding the navigator's; two locks taken in opposite orders deadlock the node
        self.lock = self.server.action_server.lock
        self.tf = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
        self.tf_listener = StreamTransformListener(self.tf)
        self.nav = Navigator(config_from_params(p), planner=self.plan, clear_local=self.clear_local,
                             log=self.log)
        self.v_meas = 0.0
        self.global_msg = self.local_msg = None
        self.global_grid = self.local_grid = None
        self._action_goal_active = False
        self._last_state = None
        self._last_status_t = 0.0
        self._zero_left = 0
        self.cmd_pub = StreamPublisher(p.cmd_vel_topic, Twist)   # sar_common/ros_publish.py
        self.status_pub = rospy.Publisher(p.status_topic, NavigationStatus, queue_size=5, latch=True)
        self.planner = rospy.ServiceProxy(p.planner_service, PlanPath)
        self.clearer = rospy.ServiceProxy(p.clear_service, Empty) if p.clear_service else None
        # the measured speed is wanted at each control step (15 Hz), the odometry comes at 50 Hz: read
        # on demand, the newest only (sar_common/ros_subscribe.py)
        self._odom_stream = StreamSubscriber(p.odom_topic, Odometry, self.on_odom, queue_size=1,
                                             poll_s=ON_DEMAND_POLL_S)
        rospy.Subscriber(p.global_costmap_topic, OccupancyGrid, self.on_global, queue_size=1)
        rospy.Subscriber(p.local_costmap_topic, OccupancyGrid, self.on_local, queue_size=1)
        rospy.Subscriber(p.simple_goal_topic, PoseStamped, self.on_simple_goal, queue_size=1)
        self.server.register_goal_callback(self.on_action_goal)
        self.server.register_preempt_callback(self.on_action_preempt)
        self.server.start()
        self.publish_status()
        rospy.Timer(rospy.Duration(1.0 / p.control_rate_hz), self.on_timer)
        rospy.loginfo(f"rover_navigator: {p.action_ns} and {p.simple_goal_topic} -> {p.planner_service} "
                      f"-> {p.cmd_vel_topic} at {p.control_rate_hz:g} Hz")

    # ROS plumbing --------------------------------------------------------------------------------
    def log(self, level: str, msg: str) -> None:
        {"info": rospy.loginfo, "warn": rospy.logwarn}.get(level, rospy.loginfo)(f"rover_navigator: {msg}")

    def on_odom(self, msg: Odometry) -> None:
        self.v_meas = msg.twist.twist.linear.x

    def on_global(self, msg: OccupancyGrid) -> None:
        self.global_msg = msg

    def on_local(self, msg: OccupancyGrid) -> None:
        self.local_msg = msg

    def robot_pose(self, fresh: bool = True) -> Pose2D | None:
        """The Rover's pose from TF; None if there is none (or, with `fresh`, if it is stale)."""
        try:
            t = self.tf.lookup_transform(self.p.map_frame, self.p.base_frame, rospy.Time(0),
                                         rospy.Duration(self.p.tf_timeout_s))
        except tf2_ros.TransformException as err:
            rospy.logwarn_throttle(5.0, f"rover_navigator: no pose of {self.p.base_frame}: {err}")
            return None
        age = (rospy.Time.now() - t.header.stamp).to_sec()
        if fresh and self.p.max_pose_age_s > 0 and age > self.p.max_pose_age_s:
            # a frozen pose would keep the last command going (a turn that never ends): stop instead
            rospy.logwarn_throttle(2.0, f"rover_navigator: the pose of {self.p.base_frame} is {age:.2f} s "
                                   "old: stopping until it is fresh")
            return None
        tr, q = t.transform.translation, t.transform.rotation
        return Pose2D(tr.x, tr.y, yaw_of_quat((q.x, q.y, q.z, q.w)))

    def goal_of(self, ps: PoseStamped) -> Goal | None:
        """The goal in the map frame (a zero quaternion: any heading), or None if it cannot be had."""
        q = ps.pose.orientation
        any_heading = q.x == 0.0 and q.y == 0.0 and q.z == 0.0 and q.w == 0.0
        yaw = None if any_heading else yaw_of_quat((q.x, q.y, q.z, q.w))
        x, y = ps.pose.position.x, ps.pose.position.y
        frame = ps.header.frame_id.lstrip("/") or self.p.map_frame
        if frame != self.p.map_frame:
            try:
                t = self.tf.lookup_transform(self.p.map_frame, frame, rospy.Time(0), rospy.Duration(1.0))
            except tf2_ros.TransformException as err:
                rospy.logwarn(f"rover_navigator: goal in {frame} not usable: {err}")
                return None
            tq = t.transform.rotation
            a = yaw_of_quat((tq.x, tq.y, tq.z, tq.w))
            x, y = (t.transform.translation.x + math.cos(a) * x - math.sin(a) * y,
                    t.transform.translation.y + math.sin(a) * x + math.cos(a) * y)
            yaw = None if yaw is None else yaw + a
        return Goal(x, y, yaw)

    def start_goal(self, ps: PoseStamped, source: str) -> bool:
        goal, pose = self.goal_of(ps), self.robot_pose(fresh=False)
        if goal is None or pose is None:
            return False
        with self.lock:
            self.nav.set_goal(goal, pose, rospy.get_time())
        self.publish_status()
        rospy.loginfo(f"rover_navigator: new goal from {source}")
        return True

    def on_simple_goal(self, ps: PoseStamped) -> None:
        with self.lock:
            if self._action_goal_active:
                self._action_goal_active = False
                self.server.set_preempted(MoveBaseResult(), "preempted by a goal on move_base_simple/goal")
        self.start_goal(ps, "move_base_simple/goal")

    def on_action_goal(self) -> None:
        with self.lock:
            goal = self.server.accept_new_goal()
            if not self.start_goal(goal.target_pose, "move_base action"):
                self.server.set_aborted(MoveBaseResult(), "goal not usable: no Rover pose or goal frame")
                self._action_goal_active = False
                return
            self._action_goal_active = True

    def on_action_preempt(self) -> None:
        with self.lock:
            if self.server.is_new_goal_available():
                return  # a new goal replaces it (on_action_goal): no stop in between
            self.nav.cancel("preempted")
            if self._action_goal_active:
                self._action_goal_active = False
                self.server.set_preempted(MoveBaseResult(), "preempted")
        self.send(0.0, 0.0)

    # the planner and the costmap's clearing, for the navigator -------------------------------------
    def plan(self, pose: Pose2D, goal: Goal) -> PlanResult:
        req = PlanPathRequest()
        req.start = pose_stamped(self.p.map_frame, pose.x, pose.y, pose.yaw)
        req.goal = pose_stamped(self.p.map_frame, goal.x, goal.y, goal.yaw)
        req.tolerance_m = -1.0
        req.planner = self.p.planner_name
        req.time_budget_s = 0.0
        try:
            self.planner.wait_for_service(timeout=self.p.planner_timeout_s)
            res = self.planner(req)
        except (rospy.ROSException, rospy.ServiceException) as err:
            return PlanResult(False, [], f"planner {self.p.planner_service}: {err}")
        if not res.success:
            return PlanResult(False, [], res.message or "the planner found no path")
        xy = [(ps.pose.position.x, ps.pose.position.y) for ps in res.path.poses]
        if res.message:
            rospy.loginfo(f"rover_navigator: planner: {res.message}")
        return PlanResult(True, xy, res.message)

    def clear_local(self) -> bool:
        if self.clearer is None:
            return False
        try:
            self.clearer.wait_for_service(timeout=0.5)
            self.clearer()
            return True
        except (rospy.ROSException, rospy.ServiceException):
            return False

    # the control loop ----------------------------------------------------------------------------
    def send(self, v: float, w: float) -> None:
        t = Twist()
        t.linear.x, t.angular.z = v, w
        self.cmd_pub.publish(t)

    def on_timer(self, _event) -> None:
        self.global_grid = self.fresh_grid(self.global_msg, self.global_grid)
        self.local_grid = self.fresh_grid(self.local_msg, self.local_grid)
        with self.lock:
            if not self.nav.active:
                if self._zero_left > 0:  # a few zeros after a goal ends; then silence (others may drive)
                    self._zero_left -= 1
                    self.send(0.0, 0.0)
                self.maybe_status()
                return
            pose = self.robot_pose()
            if pose is None:
                self.send(0.0, 0.0)
                return
            self._odom_stream.drain()
            v, w = self.nav.step(rospy.get_time(), pose, self.v_meas, self.global_grid, self.local_grid)
            self.send(v, w)
            if self.nav.active and self._action_goal_active:
                fb = MoveBaseFeedback()
                fb.base_position = pose_stamped(self.p.map_frame, pose.x, pose.y, pose.yaw)
                self.server.publish_feedback(fb)
            if not self.nav.active:
                self._zero_left = 5
                state, reason = self.nav.result
                if self._action_goal_active:
                    self._action_goal_active = False
                    if state == SUCCEEDED:
                        self.server.set_succeeded(MoveBaseResult(), reason)
                    elif state == FAILED:
                        self.server.set_aborted(MoveBaseResult(), reason)
            self.maybe_status()

    @staticmethod
    def fresh_grid(msg: OccupancyGrid | None, grid: CostGrid | None) -> CostGrid | None:
        """The grid of the latest message (converted once per message)."""
        if msg is None or (grid is not None and grid.stamp == msg.header.stamp.to_sec()):
            return grid
        return grid_of(msg)

    def maybe_status(self) -> None:
        now = rospy.get_time()
        if self.nav.state != self._last_state or (self.nav.active and now - self._last_status_t
                                                  >= 1.0 / self.p.status_rate_hz):
            self.publish_status()

    def publish_status(self) -> None:
        s = self.nav.status()
        msg = NavigationStatus()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.p.map_frame
        msg.state = s.state
        if s.goal is not None:
            msg.goal = pose_stamped(self.p.map_frame, s.goal.x, s.goal.y, s.goal.yaw)
        msg.distance_to_goal_m = s.distance_to_goal_m
        msg.cross_track_error_m = s.cross_track_error_m
        msg.replans = s.replans
        msg.recovery_names = list(s.recovery_counts)
        msg.recovery_counts = list(s.recovery_counts.values())
        msg.detail = s.detail
        self.status_pub.publish(msg)
        self._last_state = s.state
        self._last_status_t = rospy.get_time()


def main() -> None:
    init_node("rover_navigator")
    NavigatorNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
