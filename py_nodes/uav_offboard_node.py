"""uav_offboard (TR §6.3–6.5, §6.9, §6.1.2, §8.3): the UAV's companion-computer link to its flight
controller over MAVLink (pymavlink, MAVROS-style `~fcu_url`). Streams setpoints from
/uav1/uav_trajectory_setpoint_pose|_twist, forwards the mocap as external position (stamps mapped
through TIMESYNC), watches the mocap's rate, publishes /uav1/odom, TF and /uav1/fc_state, and
offers take-off, land and supply-signal services. Logic in py_nodes/uav/ (docs/uav.md)."""
import json
import math
import sys
import threading
from pathlib import Path

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped, TwistStamped
from nav_msgs.msg import Odometry
from sar_msgs.msg import FlightControllerState, VisualOdometry
from sar_msgs.srv import Land, LandResponse, SupplySignal, SupplySignalResponse, TakeOff, TakeOffResponse
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from py_nodes.uav.conversions import local_to_map_state, mocap_to_local, rotate_vector, setpoint_to_local
from py_nodes.uav.fcu_url import FcuUrlError, parse_fcu_url
from py_nodes.uav.link import FcLink
from py_nodes.uav.mocap_health import HealthConfig, MocapHealth
from py_nodes.uav.nofly import Bounds, MapError, NoFlyMap
from py_nodes.uav.offboard import OffboardConfig, OffboardCore, Telemetry
from sar_common.frames import LocalFrame, quat_from_yaw, quat_multiply, quat_rotate, yaw_of_quat
from sar_common.ros_publish import StreamPublisher
from sar_common.ros_subscribe import StreamSubscriber, StreamTransformListener
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = Path(__file__).resolve().parent / "config" / "uav_offboard.yaml"


def fatal(text: str) -> None:
    rospy.logfatal(text)
    print(f"{rospy.get_name()}: {text}", file=sys.stderr)
    sys.exit(2)


def load_map(p) -> NoFlyMap:
    if p.no_fly_map:
        try:
            m = NoFlyMap.load(p.no_fly_map)
        except MapError as err:
            fatal(f"no_fly_map: {err}")
    elif len(p.arena_bounds) == 4:
        m = NoFlyMap.empty(Bounds(*[float(v) for v in p.arena_bounds]))
    else:
        fatal("give no_fly_map (map_server YAML over the arena) or arena_bounds [x_min, y_min, x_max, y_max]")
    if len(p.arena_bounds) == 4:
        m.bounds = Bounds(*[float(v) for v in p.arena_bounds])
    return m


class OffboardNode:
    def __init__(self, p):
        self.p = p
        self.frame = LocalFrame(p.fc_local_frame)
        try:
            url = parse_fcu_url(p.fcu_url)
        except FcuUrlError as err:
            fatal(f"fcu_url: {err}")
        self.nofly = load_map(p)
        self.core = OffboardCore(OffboardConfig.from_params(vars(p)), self.nofly, log=self.log)
        self.health = MocapHealth(HealthConfig(**{k: getattr(p, "mocap_" + k)
                                                  for k in HealthConfig.__dataclass_fields__}))
        try:
            self.link = FcLink(url, rospy.get_time, sysid=p.system_id, compid=p.component_id,
                               target_sysid=p.target_system_id, target_compid=p.target_component_id,
                               vision_message=p.vision_message, local_frame=p.fc_local_frame, log=self.log,
                               streams_off=[str(name) for name in p.streams_off])
        except ValueError as err:
            fatal(f"streams_off: {err}")
        self.link.listeners.append(self.on_mavlink)
        self.mocap_lock = threading.Lock()
        self.forwarded = 0
        self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(5.0))
        self.tf_listener = StreamTransformListener(self.tf_buffer)
        self.tf_pub = StreamPublisher("/tf", TFMessage)   # high-rate streams: sar_common/ros_publish.py
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.odom_pub = StreamPublisher(p.odom_topic, Odometry)
        self.state_pub = rospy.Publisher(p.state_topic, FlightControllerState, queue_size=5, latch=True)
        self.stats_pub = rospy.Publisher("~stats", String, queue_size=2)
        self.publish_static_tf()
        rospy.Subscriber(p.pose_topic, PoseStamped, self.on_pose, queue_size=5)
        rospy.Subscriber(p.twist_topic, TwistStamped, self.on_twist, queue_size=5)
        StreamSubscriber(p.mocap_topic, VisualOdometry, self.on_mocap, queue_size=20)
        rospy.Service(p.takeoff_service, TakeOff, self.srv_takeoff)
        rospy.Service(p.land_service, Land, self.srv_land)
        rospy.Service(p.supply_service, SupplySignal, self.srv_supply)
        self.reader = threading.Thread(target=self.read_loop, daemon=True)
        self.reader.start()
        rospy.loginfo(f"uav_offboard: waiting for the flight controller's heartbeat on {p.fcu_url} "
                      f"({url.device}); local frame {p.fc_local_frame}, mocap as {p.vision_message}; "
                      f"arena {self.nofly.bounds}, no-fly area {self.nofly.area_m2():.2f} m^2")
        self.was_connected = False
        rospy.Timer(rospy.Duration(1.0 / p.setpoint_rate_hz), self.on_tick)
        rospy.Timer(rospy.Duration(1.0 / p.heartbeat_rate_hz), lambda _: self.link.send_heartbeat())
        rospy.Timer(rospy.Duration(1.0 / p.timesync_rate_hz), lambda _: self.link.send_timesync())
        rospy.Timer(rospy.Duration(1.0 / p.state_rate_hz), self.publish_state)

    def log(self, level: str, text: str) -> None:
        {"info": rospy.loginfo, "warn": rospy.logwarn, "error": rospy.logerr}.get(level, rospy.loginfo)(
            f"uav_offboard: {text}")

    # ------------------------------------------------------------------ MAVLink side
    def read_loop(self) -> None:
        while not rospy.is_shutdown():
            try:
                self.link.poll(0.05)
            except Exception as err:  # a broken serial port or socket: keep trying, say why
                rospy.logwarn_throttle(5.0, f"uav_offboard: link read failed: {err}")
                rospy.sleep(0.1)

    def on_mavlink(self, m) -> None:
        if m.get_type() == "LOCAL_POSITION_NED":
            self.publish_odom(m.time_boot_ms)

    def telemetry(self) -> Telemetry:
        st, link = self.link.status, self.link
        state = local_to_map_state(st.position, st.velocity, st.quaternion, st.rates, self.frame)
        return Telemetry(connected=link.connected(self.p.fc_timeout_s), armed=st.armed, mode=st.mode,
                         landed_state=st.landed_state,
                         position_valid=link.position_valid(self.p.position_timeout_s),
                         position=state.position, velocity=state.velocity_map,
                         yaw=yaw_of_quat(state.orientation))

    def on_tick(self, _event) -> None:
        now = rospy.get_time()
        with self.mocap_lock:
            health = self.health.update(now)
        tel = self.telemetry()
        if tel.connected != self.was_connected:
            self.was_connected = tel.connected
            self.log("info" if tel.connected else "warn",
                     f"flight controller {'connected' if tel.connected else 'lost'} (mode {tel.mode})")
        out = self.core.tick(now, tel, health)
        if out.setpoint is not None:
            self.link.send_setpoint(setpoint_to_local(out.setpoint, self.frame))
        for cmd in out.commands:
            self.link.send_command(cmd)

    # ------------------------------------------------------------------ mocap → FC
    def on_mocap(self, msg: VisualOdometry) -> None:
        now = rospy.get_time()
        stamp = msg.header.stamp.to_sec()
        pos = (msg.position.x, msg.position.y, msg.position.z)
        q = (msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w)
        if msg.header.frame_id and msg.header.frame_id != self.p.mocap_frame:
            rospy.logwarn_throttle(10.0, f"uav_offboard: mocap frame {msg.header.frame_id!r}, expected "
                                   f"{self.p.mocap_frame!r}: ignored")
            return
        with self.mocap_lock:
            reason = self.health.check(stamp, pos, q, now)
        if reason is not None:
            rospy.logwarn_throttle(2.0, f"uav_offboard: mocap sample rejected ({reason}); rejected so far "
                                   f"{self.health.rejected}")
            return
        t_us = self.link.timesync.to_fc_us(stamp)
        if t_us is None:
            return                                      # no FC time yet: the FC has not spoken
        p_local, q_local = mocap_to_local(pos, q, self.frame)
        self.link.send_vision(t_us, p_local, q_local)
        self.forwarded += 1

    # ------------------------------------------------------------------ ROS outputs
    def publish_static_tf(self) -> None:
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = self.p.map_frame, self.p.odom_frame
        x, y, z, yaw = (float(v) for v in self.p.map_to_odom)
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
        r = t.transform.rotation
        r.x, r.y, r.z, r.w = quat_from_yaw(yaw)
        self.static_tf.sendTransform(t)

    def fc_stamp(self, time_boot_ms: int) -> rospy.Time:
        off = self.link.timesync.offset_s()
        t = time_boot_ms * 1e-3 - off if off is not None else rospy.get_time()
        return rospy.Time.from_sec(max(t, 0.0))

    def publish_odom(self, time_boot_ms: int) -> None:
        st = self.link.status
        s = local_to_map_state(st.position, st.velocity, st.quaternion, st.rates, self.frame)
        if not all(math.isfinite(v) for v in s.position):
            return
        # map → odom is a fixed transform: odom coordinates = its inverse applied to the map pose
        ox, oy, oz, oyaw = (float(v) for v in self.p.map_to_odom)
        c, sn = math.cos(-oyaw), math.sin(-oyaw)
        dx, dy = s.position[0] - ox, s.position[1] - oy
        pos = (c * dx - sn * dy, sn * dx + c * dy, s.position[2] - oz)
        q_odom = quat_from_yaw(-oyaw)
        quat = quat_multiply(q_odom, s.orientation)
        stamp = self.fc_stamp(time_boot_ms)
        msg = Odometry()
        msg.header.stamp, msg.header.frame_id = stamp, self.p.odom_frame
        msg.child_frame_id = self.p.base_frame
        pp, pq = msg.pose.pose.position, msg.pose.pose.orientation
        pp.x, pp.y, pp.z = pos
        pq.x, pq.y, pq.z, pq.w = quat
        tw = msg.twist.twist
        tw.linear.x, tw.linear.y, tw.linear.z = s.velocity_body
        tw.angular.x, tw.angular.y, tw.angular.z = s.rates_body
        self.odom_pub.publish(msg)
        t = TransformStamped()
        t.header = msg.header
        t.child_frame_id = self.p.base_frame
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = pos
        t.transform.rotation = msg.pose.pose.orientation
        self.tf_pub.publish(TFMessage([t]))

    def publish_state(self, _event) -> None:
        st, now = self.link.status, rospy.get_time()
        with self.mocap_lock:
            rate = self.health.rate_hz(now)
            rejected = dict(self.health.rejected)
        m = FlightControllerState()
        m.header.stamp = rospy.Time.now()
        m.connected = self.link.connected(self.p.fc_timeout_s)
        m.armed, m.mode, m.landed_state = st.armed, st.mode, st.landed_state
        m.battery_voltage_v = st.battery_voltage_v if math.isfinite(st.battery_voltage_v) else 0.0
        m.battery_remaining = st.battery_remaining
        m.healthy = st.healthy
        m.mocap_health, m.mocap_rate_hz = self.core.health, rate
        m.last_status_text = st.status_text
        self.state_pub.publish(m)
        ts = self.link.timesync
        self.stats_pub.publish(String(json.dumps({
            "refused": self.core.refused, "ignored": self.core.ignored, "mocap_rejected": rejected,
            "mocap_forwarded": self.forwarded, "sent": self.link.sent, "task": self.core.task_name,
            "timesync_offset_s": ts.offset_s(), "timesync_rtt_s": ts.rtt_s(), "timesync_synced": ts.synced})))

    # ------------------------------------------------------------------ setpoints
    def to_map(self, frame_id: str):
        """(translation, rotation) of frame_id in the map, or None (logged)."""
        if frame_id in ("", self.p.map_frame):
            return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
        try:
            tr = self.tf_buffer.lookup_transform(self.p.map_frame, frame_id, rospy.Time(0),
                                                 rospy.Duration(0.05))
        except tf2_ros.TransformException as err:
            rospy.logwarn_throttle(5.0, f"uav_offboard: setpoint in {frame_id!r} dropped: no TF to "
                                   f"{self.p.map_frame}: {err}")
            return None
        t, r = tr.transform.translation, tr.transform.rotation
        return (t.x, t.y, t.z), (r.x, r.y, r.z, r.w)

    def on_pose(self, msg: PoseStamped) -> None:
        tf = self.to_map(msg.header.frame_id)
        if tf is None:
            return
        (tx, ty, tz), q_frame = tf
        p, o = msg.pose.position, msg.pose.orientation
        v = quat_rotate(q_frame, (p.x, p.y, p.z))
        pos = (v[0] + tx, v[1] + ty, v[2] + tz)
        q = (o.x, o.y, o.z, o.w)
        if all(c == 0.0 for c in q):
            yaw = math.nan                                       # zero quaternion: keep the heading
        elif not all(math.isfinite(c) for c in q):
            yaw = math.inf                                       # refused as not finite
        else:
            yaw = yaw_of_quat(quat_multiply(q_frame, q))
        self.core.on_pose(rospy.get_time(), pos, yaw)

    def on_twist(self, msg: TwistStamped) -> None:
        tf = self.to_map(msg.header.frame_id)
        if tf is None:
            return
        lin, ang = msg.twist.linear, msg.twist.angular
        vel = rotate_vector(tf[1], (lin.x, lin.y, lin.z))
        self.core.on_twist(rospy.get_time(), vel, ang.z)

    # ------------------------------------------------------------------ services
    def _wait(self, result, timeout_s: float):
        deadline = rospy.get_time() + timeout_s
        while not result.done.wait(0.05):
            if rospy.is_shutdown():
                return False, "shutting down"
            if rospy.get_time() > deadline:
                return False, f"no result within {timeout_s:.0f} s"
        return result.success, result.message

    def srv_takeoff(self, req):
        ok, text = self._wait(self.core.takeoff(req.altitude), self.p.takeoff_timeout_s + 10.0)
        return TakeOffResponse(success=ok, message=text)

    def srv_land(self, req):
        site = None if req.here else (req.landing_site.x, req.landing_site.y, req.landing_site.z)
        ok, text = self._wait(self.core.land(site), 2 * self.p.land_timeout_s + 10.0)
        return LandResponse(success=ok, message=text)

    def srv_supply(self, req):
        ok, text = self._wait(self.core.supply_signal(req.low_altitude, req.hover_s),
                              2 * self.p.takeoff_timeout_s + req.hover_s + 10.0)
        return SupplySignalResponse(success=ok, message=text)


def main() -> None:
    init_node("uav_offboard")
    params = read_node_params(SCHEMA)
    while not rospy.is_shutdown() and rospy.get_time() == 0.0:    # sim time: wait for the first /clock
        rospy.sleep(0.01)
    node = OffboardNode(params)
    rospy.spin()
    node.link.close()


if __name__ == "__main__":
    main()
