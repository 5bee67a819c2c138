"""The MAVLink link to the flight controller (pymavlink; no rospy): opens the `fcu_url`, reads
and decodes the FC's telemetry, and sends heartbeats, setpoints, commands, external position and
TIMESYNC. Thread-safe for sending; `poll()` is called by one reader thread. The clock is injected
(`now()`, seconds: ROS time in the node, so that TIMESYNC maps ROS stamps onto the FC's clock).
"""
from __future__ import annotations

import math
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

from py_nodes.uav.conversions import LocalSetpoint  # noqa: E402
from py_nodes.uav.fcu_url import FcuUrl  # noqa: E402
from py_nodes.uav.timesync import TimeSync  # noqa: E402
from sar_common.frames import quat_from_wxyz, quat_to_euler, quat_to_wxyz  # noqa: E402

M = mavutil.mavlink
NAN = math.nan
PX4_MAIN = {1: "MANUAL", 2: "ALTCTL", 3: "POSCTL", 4: "AUTO", 5: "ACRO", 6: "OFFBOARD", 7: "STABILIZED",
            8: "RATTITUDE"}
PX4_AUTO_SUB = {1: "READY", 2: "TAKEOFF", 3: "LOITER", 4: "MISSION", 5: "RTL", 6: "LAND", 7: "RTGS",
                8: "FOLLOW_TARGET", 9: "PRECLAND"}
LANDED = {M.MAV_LANDED_STATE_UNDEFINED: "undefined", M.MAV_LANDED_STATE_ON_GROUND: "on_ground",
          M.MAV_LANDED_STATE_IN_AIR: "in_air", M.MAV_LANDED_STATE_TAKEOFF: "takeoff",
          M.MAV_LANDED_STATE_LANDING: "landing"}
COMMANDS = {  # name → (MAV_CMD, params)
    "offboard": (M.MAV_CMD_DO_SET_MODE, (float(M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), 6.0, 0.0, 0, 0, 0, 0)),
    "arm": (M.MAV_CMD_COMPONENT_ARM_DISARM, (1.0, 0, 0, 0, 0, 0, 0)),
    "disarm": (M.MAV_CMD_COMPONENT_ARM_DISARM, (0.0, 0, 0, 0, 0, 0, 0)),
    "land": (M.MAV_CMD_NAV_LAND, (0.0, 0.0, 0.0, NAN, NAN, NAN, NAN)),
}


STREAM_RETRY_S = 1.0    # a stream switched off that still arrives this long after the request: asked again


def message_id(name: str, dialect=None) -> int:
    """The MAVLink message id of NAME in `dialect` (a pymavlink dialect module; default: the one
    pymavlink loaded, MAVLink 2); ValueError for a name it does not have."""
    mid = getattr(dialect or M, f"MAVLINK_MSG_ID_{name}", None)
    if not isinstance(mid, int):
        raise ValueError(f"no MAVLink message {name!r} (MAVLink 2, common dialect)")
    return mid


def px4_mode_name(custom_mode: int) -> str:
    main, sub = (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF
    name = PX4_MAIN.get(main, f"MODE{main}")
    if main == 4:
        return f"AUTO.{PX4_AUTO_SUB.get(sub, sub)}"
    return name


@dataclass
class FcStatus:
    """What the FC last said (times are the link clock `now()`)."""

    heartbeat_t: float | None = None
    armed: bool = False
    mode: str = ""
    system_status: int = 0
    landed_state: str = "undefined"
    local_t: float | None = None
    position: tuple[float, float, float] = (NAN, NAN, NAN)      # local frame
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    attitude_t: float | None = None
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)   # body FRD → local, x y z w
    rates: tuple[float, float, float] = (0.0, 0.0, 0.0)
    battery_voltage_v: float = NAN
    battery_remaining: float = -1.0
    healthy: bool = False
    status_text: str = ""
    texts: list[str] = field(default_factory=list)
    acks: dict[int, int] = field(default_factory=dict)           # command → last result
    fc_time_s: float | None = None


class FcLink:
    def __init__(self, url: FcuUrl, now: Callable[[], float], sysid: int = 1, compid: int = 191,
                 target_sysid: int = 1, target_compid: int = 1, vision_message: str = "odometry",
                 local_frame: str = "frd", log: Callable[[str, str], None] | None = None,
                 streams_off: Iterable[str] = ()):
        """`streams_off`: telemetry this link does not read, switched off on the FC's side
        (MAV_CMD_SET_MESSAGE_INTERVAL, interval -1, per link as PX4 keeps them) when it first
        arrives, and asked again while it keeps arriving (a lost command, a rebooted FC)."""
        if url.ids is not None:
            sysid, compid = url.ids
        self.now = now
        self.log = log or (lambda level, text: None)
        self.target = (target_sysid, target_compid)
        self.vision_message = vision_message
        self.local_frame = local_frame
        kwargs = {"source_system": sysid, "source_component": compid, "dialect": "common"}
        if url.kind == "serial":
            kwargs["baud"] = url.baud
        self.conn = mavutil.mavlink_connection(url.device, **kwargs)
        dialect = sys.modules[type(self.conn.mav).__module__]
        try:
            self._streams_off = {name: (message_id(name, dialect), None) for name in streams_off}
        except ValueError:
            self.conn.close()
            raise
        if url.kind == "udp" and url.remote is not None:      # send to the remote before it speaks
            self.conn.clients.add(url.remote)
            self.conn.clients_last_alive[url.remote] = time.time()
        self.send_lock = threading.Lock()
        self.status = FcStatus()
        self.timesync = TimeSync()
        self.sent = {"setpoint": 0, "vision": 0, "command": 0, "stream_off": 0}
        self.listeners: list[Callable] = []          # called with each decoded message, after handling

    def close(self) -> None:
        self.conn.close()

    # ------------------------------------------------------------------ receiving
    def poll(self, timeout_s: float = 0.05) -> int:
        """Reads what arrived (waiting up to timeout_s for the first message); returns the count."""
        n = 0
        m = self.conn.recv_match(blocking=timeout_s > 0, timeout=timeout_s if timeout_s > 0 else None)
        while m is not None:
            self.handle(m)
            n += 1
            m = self.conn.recv_match(blocking=False)
        return n

    def handle(self, m) -> None:
        t = m.get_type()
        if t == "BAD_DATA":
            return
        if m.get_srcSystem() != self.target[0]:
            return
        now = self.now()
        st = self.status
        if hasattr(m, "time_boot_ms") and t != "SET_POSITION_TARGET_LOCAL_NED":
            st.fc_time_s = m.time_boot_ms * 1e-3
            self.timesync.on_fc_time(st.fc_time_s, now)
        if t in self._streams_off:
            self._stop_stream(t, now)
        if t == "HEARTBEAT":
            if m.get_srcComponent() != self.target[1] or m.type == M.MAV_TYPE_GCS:
                return
            st.heartbeat_t = now
            st.armed = bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
            px4 = m.autopilot == M.MAV_AUTOPILOT_PX4
            st.mode = px4_mode_name(m.custom_mode) if px4 else str(m.custom_mode)
            st.system_status = m.system_status
        elif t == "LOCAL_POSITION_NED":
            st.local_t = now
            st.position, st.velocity = (m.x, m.y, m.z), (m.vx, m.vy, m.vz)
        elif t == "ATTITUDE_QUATERNION":
            st.attitude_t = now
            st.quaternion = quat_from_wxyz((m.q1, m.q2, m.q3, m.q4))
            st.rates = (m.rollspeed, m.pitchspeed, m.yawspeed)
        elif t == "EXTENDED_SYS_STATE":
            st.landed_state = LANDED.get(m.landed_state, "undefined")
        elif t == "SYS_STATUS":
            if m.voltage_battery != 65535:
                st.battery_voltage_v = m.voltage_battery * 1e-3
            st.battery_remaining = m.battery_remaining / 100.0 if m.battery_remaining >= 0 else -1.0
            need = m.onboard_control_sensors_present & m.onboard_control_sensors_enabled
            st.healthy = (need & ~m.onboard_control_sensors_health) == 0
        elif t == "STATUSTEXT":
            st.status_text = m.text
            st.texts.append(m.text)
            del st.texts[:-50]
            self.log("info", f"FC: {m.text}")
        elif t == "COMMAND_ACK":
            st.acks[m.command] = m.result
            if m.result != M.MAV_RESULT_ACCEPTED:
                self.log("warn", f"FC refused command {m.command}: result {m.result}")
        elif t == "TIMESYNC":
            if m.tc1 == 0:                                   # the FC's request: answer it
                with self.send_lock:
                    self.conn.mav.timesync_send(int(now * 1e9), m.ts1)
            else:
                self.timesync.on_answer(m.tc1, m.ts1, now)
        for listener in self.listeners:
            listener(m)

    def _stop_stream(self, name: str, now: float) -> None:
        mid, asked = self._streams_off[name]
        if asked is not None and 0.0 <= now - asked < STREAM_RETRY_S:
            return
        self._streams_off[name] = (mid, now)
        with self.send_lock:
            self.conn.mav.command_long_send(*self.target, M.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                            float(mid), -1.0, 0, 0, 0, 0, 0)
            self.sent["stream_off"] += 1

    # ------------------------------------------------------------------ state
    def connected(self, timeout_s: float) -> bool:
        t = self.status.heartbeat_t
        return t is not None and self.now() - t <= timeout_s

    def position_valid(self, timeout_s: float = 0.5) -> bool:
        st = self.status
        return st.local_t is not None and self.now() - st.local_t <= timeout_s and all(
            math.isfinite(v) for v in st.position)

    # ------------------------------------------------------------------ sending
    def _boot_ms(self) -> int:
        us = self.timesync.to_fc_us(self.now())
        return int(us // 1000) & 0xFFFFFFFF if us is not None else 0

    def send_heartbeat(self) -> None:
        with self.send_lock:
            self.conn.mav.heartbeat_send(M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID, 0, 0,
                                         M.MAV_STATE_ACTIVE)

    def send_setpoint(self, sp: LocalSetpoint) -> None:
        with self.send_lock:
            self.conn.mav.set_position_target_local_ned_send(
                self._boot_ms(), *self.target, M.MAV_FRAME_LOCAL_NED, sp.type_mask, *sp.position,
                *sp.velocity, 0.0, 0.0, 0.0, sp.yaw, sp.yaw_rate)
            self.sent["setpoint"] += 1

    def send_command(self, name: str) -> None:
        cmd, params = COMMANDS[name]
        with self.send_lock:
            self.conn.mav.command_long_send(*self.target, cmd, 0, *params)
            self.sent["command"] += 1
        self.log("info", f"sent {name} (MAV_CMD {cmd})")

    def send_timesync(self) -> None:
        ts1 = self.timesync.request(self.now())
        with self.send_lock:
            self.conn.mav.timesync_send(0, ts1)

    def send_vision(self, time_usec: int, pos_local, quat_local) -> None:
        """External position (the mocap) in the local frame, at the FC's time time_usec."""
        x, y, z = (float(v) for v in pos_local)
        with self.send_lock:
            if self.vision_message == "vision_position_estimate":
                self.conn.mav.vision_position_estimate_send(time_usec, x, y, z, *quat_to_euler(quat_local))
            else:
                frame = M.MAV_FRAME_LOCAL_FRD if self.local_frame == "frd" else M.MAV_FRAME_LOCAL_NED
                self.conn.mav.odometry_send(time_usec, frame, M.MAV_FRAME_BODY_FRD, x, y, z,
                                            [float(v) for v in quat_to_wxyz(quat_local)],
                                            NAN, NAN, NAN, NAN, NAN, NAN, [NAN] * 21, [NAN] * 21, 0,
                                            M.MAV_ESTIMATOR_TYPE_MOCAP)
            self.sent["vision"] += 1
