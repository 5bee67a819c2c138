"""uav_agent: the UAV's navigation and agent (TR §4.1.1, §6.6–6.10). Pure pursuit on the planner's
paths → velocity setpoints for the offboard node; the search sweep, tracking, collect/deliver
supplies (actions), landing with the planner (service /uav1/land, on the floor or the Rover's
deck); the Base Station's AgentCommand in, AgentState out. The logic is py_nodes/uav_nav/
(no rospy); this node converts messages and calls services (docs/uav.md)."""
from __future__ import annotations

import math
import threading
from pathlib import Path

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PointStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from sar_msgs.msg import (
    AgentCommand,
    AgentState,
    CollectSuppliesAction,
    CollectSuppliesFeedback,
    CollectSuppliesResult,
    DeliverSuppliesAction,
    DeliverSuppliesFeedback,
    DeliverSuppliesResult,
    DistressedPersonArray,
    FlightControllerState,
)
from sar_msgs.srv import Land, LandResponse, PlanPath, PlanPathRequest, SupplySignal, TakeOff
from sensor_msgs.msg import CameraInfo

from py_nodes.uav_nav.agent import COLLECT, DELIVER, LAND, Agent
from py_nodes.uav_nav.grid import Grid, Validity, load_no_fly
from py_nodes.uav_nav.safety import PersonWays
from py_nodes.uav_nav.search import fov_from_intrinsics
from py_nodes.uav_nav.tasks import Estimate, Nav, Pose, collect_task, deliver_task, land_task, nav_config
from sar_common.frames import yaw_of_quat
from sar_common.ros_publish import StreamPublisher
from sar_common.ros_subscribe import ON_DEMAND_POLL_S, StreamSubscriber, StreamTransformListener
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = Path(__file__).resolve().parent / "config" / "uav_agent.yaml"
ROVER_SITE_RADIUS_M = 0.3   # a /uav1/land site this close to the Rover's mocap position means its deck


class RosCall:
    """A service call on its own thread (the tasks poll `done`)."""

    def __init__(self, run, on_end=None):
        self.done, self.ok, self.message, self.value = False, False, "", None
        self._on_end = on_end
        threading.Thread(target=self._run, args=(run,), daemon=True).start()

    def _run(self, run) -> None:
        try:
            self.ok, self.message, self.value = run()
        except Exception as err:  # rospy.ServiceException, ROSException (timeout), ROSInterruptException
            self.ok, self.message = False, f"{type(err).__name__}: {err}"
        finally:
            if self._on_end:
                self._on_end()
            self.done = True


class RosIo:
    """The tasks' Io (py_nodes/uav_nav/tasks.py) on ROS."""

    def __init__(self, p):
        self.p = p
        no_fly, forbidden = load_no_fly(p.no_fly_map)
        self.validity = Validity(no_fly, forbidden, None, p.max_cost)
        self.lock = threading.Lock()
        self.tf = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
        self._tf_listener = StreamTransformListener(self.tf)
        self.dp: dict[str, dict[str, Estimate]] = {"uav": {}, "rover": {}}
        self.ways = PersonWays(p.way_spacing_m)
        self.rover: tuple[float, float, float, float] | None = None   # x, y, z, stamp
        self.supply = tuple(p.supply_point) if len(p.supply_point) == 2 else None
        self.fov = (math.radians(p.camera_hfov_deg), math.radians(p.camera_vfov_deg))
        self.fc: FlightControllerState | None = None
        self.offboard_calls = 0
        self.twist_pub = StreamPublisher(p.twist_topic, TwistStamped)   # sar_common/ros_publish.py
        self.plan_srv = rospy.ServiceProxy(p.planner_service, PlanPath)
        self.takeoff_srv = rospy.ServiceProxy(p.takeoff_service, TakeOff)
        self.land_srv = rospy.ServiceProxy(p.offboard_land_service, Land)
        self.supply_srv = rospy.ServiceProxy(p.supply_service, SupplySignal)
        rospy.Subscriber(p.costmap_topic, OccupancyGrid, self.on_costmap, queue_size=1)
        # the Rover's position is wanted at the task steps (20 Hz), the mocap brings it at 100 Hz:
        # read on demand, the newest only (sar_common/ros_subscribe.py)
        self._rover_stream = StreamSubscriber(p.rover_odom_topic, Odometry, self.on_rover, queue_size=1,
                                              poll_s=ON_DEMAND_POLL_S)
        rospy.Subscriber(p.camera_info_topic, CameraInfo, self.on_camera_info, queue_size=1)
        rospy.Subscriber(p.supply_point_topic, PointStamped, self.on_supply_point, queue_size=1)
        rospy.Subscriber(p.fc_state_topic, FlightControllerState, self.on_fc, queue_size=5)
        rospy.Subscriber(p.rover_dp_topic, DistressedPersonArray, lambda m: self.on_dp("rover", m),
                         queue_size=5)

    # ---- inputs ---------------------------------------------------------------------------------
    def on_costmap(self, msg: OccupancyGrid) -> None:
        import numpy as np
        data = np.asarray(msg.data, np.int8).reshape(msg.info.height, msg.info.width)
        o = msg.info.origin.position
        self.validity.costmap = Grid(data, msg.info.resolution, (o.x, o.y))

    def on_rover(self, msg: Odometry) -> None:
        q = msg.pose.pose.position
        if all(math.isfinite(v) for v in (q.x, q.y, q.z)):
            self.rover = (q.x, q.y, q.z, msg.header.stamp.to_sec())

    def on_camera_info(self, msg: CameraInfo) -> None:
        if msg.K[0] > 0 and msg.K[4] > 0 and msg.width and msg.height:
            self.fov = fov_from_intrinsics(msg.width, msg.height, msg.K[0], msg.K[4])

    def on_supply_point(self, msg: PointStamped) -> None:
        if math.isfinite(msg.point.x) and math.isfinite(msg.point.y):
            self.supply = (msg.point.x, msg.point.y)
            rospy.loginfo(f"uav_agent: supply point now ({msg.point.x:.2f}, {msg.point.y:.2f})")

    def on_fc(self, msg: FlightControllerState) -> None:
        self.fc = msg

    def on_dp(self, source: str, msg: DistressedPersonArray) -> dict[str, tuple[bool, bool]]:
        seen = {}
        with self.lock:
            for d in msg.persons:
                # the tracker's EKF is predicted to the image's stamp, seen or not
                self.dp[source][d.color] = Estimate(d.position.x, d.position.y, d.velocity.x, d.velocity.y,
                                                    msg.header.stamp.to_sec(), d.visible, d.lost)
                seen[d.color] = (d.visible, d.lost)
                if d.visible:
                    self.ways.add(d.color, d.position.x, d.position.y)
        return seen

    # ---- Io ---------------------------------------------------------------------------------------
    def now(self) -> float:
        return rospy.get_time()

    def pose(self) -> Pose | None:
        try:
            t = self.tf.lookup_transform(self.p.map_frame, self.p.base_frame, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            return None
        tr, q = t.transform.translation, t.transform.rotation
        return Pose(tr.x, tr.y, tr.z, yaw_of_quat((q.x, q.y, q.z, q.w)))

    def velocity(self, vx: float, vy: float, vz: float) -> None:
        if self.offboard_calls:
            return  # the offboard node flies its own manoeuvre
        msg = TwistStamped()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.p.map_frame
        msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = vx, vy, vz
        self.twist_pub.publish(msg)

    def person(self, color: str, source: str) -> Estimate | None:
        with self.lock:
            return self.dp[source].get(color)

    def _known(self) -> list[Estimate]:
        """Every estimate of either tracker young enough to count for safety (lock held)."""
        now = self.now()
        return [e for src in self.dp.values() for e in src.values()
                if now - e.stamp <= self.p.safety_person_timeout_s]

    def persons_xy(self) -> list[tuple[float, float]]:
        with self.lock:
            return [(e.x, e.y) for e in self._known()]

    def person_ways(self) -> list[tuple[float, float]]:
        with self.lock:
            heading = [(e.x, e.y, e.vx, e.vy) for e in self._known() if not e.lost]
            return self.ways.points(heading, self.p.way_horizon_s)

    def rover_position(self) -> tuple[float, float, float] | None:
        self._rover_stream.drain()
        r = self.rover
        if r is None or self.now() - r[3] > 1.0:
            return None
        return r[:3]

    def supply_point(self):
        return self.supply

    def camera_fov(self):
        return self.fov

    def airborne(self) -> bool:
        fc = self.fc
        if fc is not None:
            return fc.armed and fc.landed_state in (FlightControllerState.IN_AIR,
                                                    FlightControllerState.TAKEOFF)
        p = self.pose()
        return p is not None and p.z > 0.3

    def call(self, name: str, **req):
        p = self.p
        if name == "plan":
            return RosCall(lambda: self._plan(req["start"], req["goal"]))
        with self.lock:
            self.offboard_calls += 1

        def end():
            with self.lock:
                self.offboard_calls -= 1

        def run():
            if name == "takeoff":
                srv, args = self.takeoff_srv, (req.get("altitude", 0.0),)
            elif name == "land":
                site = PointStamped().point
                if req.get("site") is not None:
                    site.x, site.y, site.z = req["site"]
                srv, args = self.land_srv, (site, bool(req.get("here", True)))
            elif name == "supply_signal":
                srv = self.supply_srv
                args = (req["kind"], req.get("low_altitude", 0.0), req.get("hover_s", 0.0))
            else:
                raise ValueError(f"unknown call {name}")
            srv.wait_for_service(timeout=p.service_timeout_s)
            r = srv(*args)
            return r.success, r.message, None

        return RosCall(run, on_end=end)

    def _plan(self, start, goal):
        p = self.p
        self.plan_srv.wait_for_service(timeout=p.plan_timeout_s)
        req = PlanPathRequest()
        for ps, xy in ((req.start, start), (req.goal, goal)):
            ps.header.frame_id, ps.header.stamp = p.map_frame, rospy.Time.now()
            ps.pose.position.x, ps.pose.position.y = xy
        req.start.pose.orientation.w = 1.0   # the goal's zero quaternion: any final heading
        req.tolerance_m, req.planner, req.time_budget_s = -1.0, p.planner, 0.0
        r = self.plan_srv(req)
        if not r.success:
            rospy.logwarn(f"uav_agent: no plan ({start[0]:.2f}, {start[1]:.2f}) -> "
                          f"({goal[0]:.2f}, {goal[1]:.2f}): {r.message}")
            return False, r.message, None
        return True, r.message, [(q.pose.position.x, q.pose.position.y) for q in r.path.poses]


class UavAgentNode:
    def __init__(self, p):
        self.p = p
        self.io = RosIo(p)
        self.nav = Nav(self.io, nav_config(p))
        self.state_pub = rospy.Publisher(p.state_topic, AgentState, queue_size=10)
        self.agent = Agent(self.nav, self.publish_state, self.io.airborne, log=rospy.loginfo)
        rospy.Subscriber(p.uav_dp_topic, DistressedPersonArray, self.on_uav_dp, queue_size=5)
        rospy.Subscriber(p.command_topic, AgentCommand, self.on_command, queue_size=10)
        rospy.Service(p.land_service, Land, self.srv_land)
        self.collect_as = actionlib.SimpleActionServer(p.collect_action, CollectSuppliesAction,
                                                       self.exec_collect, auto_start=False)
        self.deliver_as = actionlib.SimpleActionServer(p.deliver_action, DeliverSuppliesAction,
                                                       self.exec_deliver, auto_start=False)
        self.collect_as.start()
        self.deliver_as.start()
        rospy.Timer(rospy.Duration(1.0 / p.control_rate_hz), lambda _e: self.agent.tick())
        rospy.Timer(rospy.Duration(1.0 / p.state_rate_hz), lambda _e: self.publish_state(self.agent.report()))
        rospy.loginfo(f"uav_agent: arena {tuple(round(v, 2) for v in self.io.validity.arena)} from "
                      f"{p.no_fly_map}; planner {p.planner_service}")

    def on_uav_dp(self, msg: DistressedPersonArray) -> None:
        self.agent.persons_seen(self.io.on_dp("uav", msg))

    def on_command(self, msg: AgentCommand) -> None:
        if msg.agent and msg.agent != self.p.agent:
            return
        rospy.loginfo(f"uav_agent: command {msg.command} {msg.target_color} "
                      f"({msg.target.x:.2f}, {msg.target.y:.2f}, {msg.target.z:.2f})")
        self.agent.command(msg.command, msg.target_color, (msg.target.x, msg.target.y, msg.target.z))

    def publish_state(self, r) -> None:
        msg = AgentState()
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.p.map_frame
        msg.name, msg.state, msg.mode = self.p.agent, r.state, "autonomous"
        msg.busy, msg.task_succeeded, msg.detail = r.busy, r.task_succeeded, r.detail
        pose = self.io.pose()
        if pose is not None:
            msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = pose.x, pose.y, pose.z
            msg.pose.orientation.z, msg.pose.orientation.w = math.sin(pose.yaw / 2), math.cos(pose.yaw / 2)
        else:
            msg.pose.orientation.w = 1.0
        self.state_pub.publish(msg)

    # ---- services and actions ---------------------------------------------------------------------
    def _wait(self, handle, server=None, timeout_s: float = 600.0) -> None:
        t_end = rospy.get_time() + timeout_s
        while not handle.done.wait(0.1):
            if rospy.is_shutdown() or rospy.get_time() > t_end:
                self.agent.exec.cancel("timed out" if not rospy.is_shutdown() else "shutdown")
                return
            if server is not None and server.is_preempt_requested():
                self.agent.exec.cancel("preempted")
                return

    def srv_land(self, req):
        site, on_rover = None, False
        if not req.here:
            site = (req.landing_site.x, req.landing_site.y)
            r = self.io.rover_position()
            on_rover = r is not None and math.hypot(site[0] - r[0], site[1] - r[1]) <= ROVER_SITE_RADIUS_M
        h = self.agent.run(LAND, land_task(self.nav, None if on_rover else site, on_rover))
        self._wait(h)
        return LandResponse(h.ok, h.message)

    def exec_collect(self, goal) -> None:
        pt = goal.supply_point
        point = (pt.x, pt.y) if math.isfinite(pt.x) and math.isfinite(pt.y) and (pt.x or pt.y) else None

        def feedback(phase, d):
            self.collect_as.publish_feedback(CollectSuppliesFeedback(phase=phase, distance_m=d))

        h = self.agent.run(COLLECT, collect_task(self.nav, point, feedback))
        self._wait(h, self.collect_as)
        result = CollectSuppliesResult(success=h.ok, message=h.message)
        if self.collect_as.is_preempt_requested():
            self.collect_as.set_preempted(result)
        elif h.ok:
            self.collect_as.set_succeeded(result)
        else:
            self.collect_as.set_aborted(result)

    def exec_deliver(self, goal) -> None:
        def feedback(phase, d):
            self.deliver_as.publish_feedback(DeliverSuppliesFeedback(phase=phase, distance_m=d))

        h = self.agent.run(DELIVER, deliver_task(self.nav, goal.color, goal.radius_m, feedback),
                           color=goal.color)
        self._wait(h, self.deliver_as)
        result = DeliverSuppliesResult(success=h.ok, message=h.message)
        if self.deliver_as.is_preempt_requested():
            self.deliver_as.set_preempted(result)
        elif h.ok:
            self.deliver_as.set_succeeded(result)
        else:
            self.deliver_as.set_aborted(result)


def main() -> None:
    init_node("uav_agent")
    UavAgentNode(read_node_params(SCHEMA))
    rospy.spin()


if __name__ == "__main__":
    main()
