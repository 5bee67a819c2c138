"""MAVLink 2 endpoint of the simulated flight controller, over UDP, as PX4 SITL exposes it.

Links (configurable, bound to 127.0.0.1 by default):
- onboard: bound to UDP 14580, sending to the companion computer on 14540 (PX4 SITL's offboard link,
  PX4's "onboard" stream set);
- gcs: bound to UDP 18570, sending to 14550, where ground stations listen (PX4's "normal" set).
Ports are exclusive (a second bind fails with an error naming the port). Like PX4, a link sends to
its configured peer until a packet arrives, then locks on to that first sender; packets from
anyone are still handled. Streams and rates per link as PX4's defaults, changed per link with
SET_MESSAGE_INTERVAL. Every COMMAND_LONG / COMMAND_INT for this system gets a COMMAND_ACK; NaN in a
parameter means "unused" (MAVLink's rule). Telemetry is scheduled on the vehicle's clock
(sim time): the endpoint never reads the wall clock except for MAVLink 2 signing timestamps, which
the protocol defines in wall time. Call `update()` after each vehicle step.

Fault hooks (tests, fault suite): `set_link_down`, `set_link_delay`, `set_link_drop`,
`inject_garbage`; see docs/flight_controller.md.
"""
from __future__ import annotations

import math
import socket
import struct
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import common as mavlink2

from sar_common.frames import (
    euler_to_matrix,
    matrix_to_quat,
    quat_from_wxyz,
    quat_normalize,
    quat_to_wxyz,
    yaw_of_quat,
)
from sim.uav.commander import ACCEPTED, DENIED, FAILED, SEV_WARNING, TEMPORARILY_REJECTED, UNSUPPORTED, Nav
from sim.uav.control import Setpoint

M = mavlink2
MAV_CMD_NAV_LAND, MAV_CMD_NAV_TAKEOFF = 21, 22
MAV_CMD_DO_SET_MODE, MAV_CMD_COMPONENT_ARM_DISARM = 176, 400
MAV_CMD_SET_MESSAGE_INTERVAL, MAV_CMD_REQUEST_MESSAGE = 511, 512
MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES = 520
MAV_CMD_DO_FLIGHTTERMINATION = 185
MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_CMD_NAV_LOITER_UNLIM = 20, 17
MAV_CMD_MISSION_START, MAV_CMD_DO_SET_MISSION_CURRENT = 300, 224
MAV_CMD_GET_HOME_POSITION, MAV_CMD_GET_MESSAGE_INTERVAL = 410, 510
MAV_CMD_DO_CHANGE_SPEED, MAV_CMD_DO_SET_HOME = 178, 179
MAV_CMD_DO_PAUSE_CONTINUE, MAV_CMD_DO_REPOSITION = 193, 192
FORCE_MAGIC = 21196

# SET_POSITION_TARGET_LOCAL_NED type_mask bits (POSITION_TARGET_TYPEMASK)
TM_X, TM_Y, TM_Z = 1, 2, 4
TM_VX, TM_VY, TM_VZ = 8, 16, 32
TM_ACC = 64 | 128 | 256
TM_FORCE = 512
TM_YAW, TM_YAW_RATE = 1024, 2048
MASK_POSITION = 0b110111111000   # 3576: x y z only
MASK_VELOCITY = 0b110111000111   # 3527: vx vy vz only

FRAME_LOCAL_NED, FRAME_BODY_NED, MAV_FRAME_BODY_FRD = 1, 8, 12
# ODOMETRY frame_id → the external frame (PX4's POSE_FRAME_NED / POSE_FRAME_FRD): MAV_FRAME_LOCAL_NED
# and MAV_FRAME_LOCAL_FRD, plus VISION_NED / MOCAP_NED, older names of a NED frame
ODOMETRY_FRAMES = {1: "ned", 16: "ned", 18: "ned", 20: "frd"}

# SYS_STATUS sensor bits
_S = {"gyro": 1, "accel": 2, "mag": 4, "baro": 8, "gps": 32, "vision": 128, "rate": 1024, "att": 2048,
      "yaw": 4096, "z": 8192, "xy": 16384, "motors": 32768, "rc": 65536, "fence": 0x100000, "ahrs": 0x200000,
      "battery": 0x2000000}
_UNSIGNED_OK = {M.MAVLINK_MSG_ID_HEARTBEAT, M.MAVLINK_MSG_ID_RADIO_STATUS}

# PX4's default stream rates [Hz] (src/modules/mavlink/mavlink_main.cpp, configure_streams_to_default:
# MAVLINK_MODE_ONBOARD for the companion link, MAVLINK_MODE_NORMAL for ground stations), limited to
# the messages this FC produces. ATTITUDE / ATTITUDE_QUATERNION / LOCAL_POSITION_NED on the onboard
# link come from the configuration (rate_attitude_hz, rate_local_position_hz).
_ID = {n: getattr(M, "MAVLINK_MSG_ID_" + n) for n in (
    "HEARTBEAT", "SYS_STATUS", "ATTITUDE", "ATTITUDE_QUATERNION", "LOCAL_POSITION_NED", "ODOMETRY",
    "EXTENDED_SYS_STATE", "ALTITUDE", "BATTERY_STATUS", "ESTIMATOR_STATUS", "POSITION_TARGET_LOCAL_NED",
    "HOME_POSITION", "TIMESYNC", "GLOBAL_POSITION_INT", "SYSTEM_TIME", "VFR_HUD", "MISSION_CURRENT",
    "AUTOPILOT_VERSION", "GPS_GLOBAL_ORIGIN")}
STREAMS_ONBOARD = {"HEARTBEAT": 1.0, "SYS_STATUS": 5.0, "ATTITUDE": 100.0, "ATTITUDE_QUATERNION": 50.0,
                   "LOCAL_POSITION_NED": 30.0, "ODOMETRY": 30.0, "EXTENDED_SYS_STATE": 5.0, "ALTITUDE": 10.0,
                   "BATTERY_STATUS": 0.5, "ESTIMATOR_STATUS": 1.0, "POSITION_TARGET_LOCAL_NED": 10.0,
                   "HOME_POSITION": 0.5, "TIMESYNC": 10.0, "GLOBAL_POSITION_INT": 50.0, "SYSTEM_TIME": 1.0,
                   "VFR_HUD": 10.0, "GPS_GLOBAL_ORIGIN": 1.0, "MISSION_CURRENT": 1.0}
STREAMS_NORMAL = {"HEARTBEAT": 1.0, "SYS_STATUS": 1.0, "ATTITUDE": 15.0, "ATTITUDE_QUATERNION": 10.0,
                  "LOCAL_POSITION_NED": 1.0, "EXTENDED_SYS_STATE": 1.0, "ALTITUDE": 1.0,
                  "BATTERY_STATUS": 0.5, "ESTIMATOR_STATUS": 0.5, "POSITION_TARGET_LOCAL_NED": 1.5,
                  "HOME_POSITION": 0.5, "GLOBAL_POSITION_INT": 5.0, "GPS_GLOBAL_ORIGIN": 1.0, "VFR_HUD": 4.0,
                  "MISSION_CURRENT": 1.0}
# (MISSION_CURRENT is PX4's mission manager's, about 1 Hz on every link, not a configured stream)
# messages that can be requested (REQUEST_MESSAGE) or streamed (SET_MESSAGE_INTERVAL)
REQUESTABLE = set(_ID.values())
# ESTIMATOR_STATUS flags (ESTIMATOR_STATUS_FLAGS)
_EST_ATT, _EST_VEL_H, _EST_VEL_V, _EST_POS_REL, _EST_POS_ABS, _EST_POS_V_ABS = 1, 2, 4, 8, 16, 32
_EST_PRED_REL, _EST_PRED_ABS = 256, 512


# MAVLink FTP opcodes and errors (the FTP microservice)
_FTP_TERMINATE_SESSION, _FTP_RESET_SESSIONS, _FTP_ACK, _FTP_NAK = 1, 2, 128, 129
_FTP_FILE_OPS = {3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}
_FTP_ERR_UNKNOWN, _FTP_ERR_FILE_NOT_FOUND = 7, 10


class PortInUseError(OSError):
    """A flight-controller port is bound by another process."""


@dataclass
class EndpointConfig:
    host: str = "127.0.0.1"              # address the links bind to
    onboard_port: int = 14580            # FC listens here (companion link)
    companion_host: str = "127.0.0.1"
    companion_port: int = 14540          # FC sends here until the companion has spoken
    gcs_enabled: bool = True
    gcs_local_port: int = 18570          # FC listens here (ground-station link)
    gcs_host: str = "127.0.0.1"
    gcs_port: int = 14550                # ground stations listen here
    sysid: int = 1
    compid: int = 1
    signing_key: str = ""                # 64 hex digits (32 bytes) or a passphrase (sha256); "" = off
    # onboard link (the other streams: STREAMS_ONBOARD / STREAMS_NORMAL, PX4's defaults)
    rate_attitude_hz: float = 50.0
    rate_local_position_hz: float = 30.0
    seed: int = 0
    px4_params: dict | None = None       # PX4 parameters to set at start (name: value)


def signing_secret(key: str) -> bytes:
    """The 32-byte secret of a configured key: 64 hex digits as is, anything else hashed."""
    import hashlib
    k = key.strip()
    if len(k) == 64:
        try:
            return bytes.fromhex(k)
        except ValueError:
            pass
    return hashlib.sha256(k.encode()).digest()


class UdpLink:
    """One UDP MAVLink link with its own parser/sequence/signing state and fault injection."""

    def __init__(self, name: str, bind: tuple[str, int], remote: tuple[str, int], sysid: int, compid: int,
                 rng: np.random.Generator, streams: dict | None = None):
        self.name = name
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind(bind)      # exclusive: no SO_REUSEADDR, a second FC on the port fails here
        except OSError as err:
            self.sock.close()
            raise PortInUseError(err.errno, f"flight controller {name} link: cannot bind UDP "
                                            f"{bind[0]}:{bind[1]} ({err.strerror}); is another FC running?"
                                 ) from err
        self.sock.setblocking(False)
        self.remote = remote
        self.peer: tuple[str, int] | None = None    # locked on to the first sender (PX4)
        self.intervals = {_ID[n]: r for n, r in (streams or {}).items()}   # msg id → Hz
        self.default_rates = dict(self.intervals)
        self.next_due = {k: 0.0 for k in self.intervals}
        self.earliest_due = 0.0   # no stream is due before this (send_due skips the link until then)
        self.mav = M.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.mav.robust_parsing = True
        self.rng = rng
        self.down = False
        self.delay_s = 0.0
        self.drop_prob = 0.0
        self._out: deque = deque()   # (release_t, bytes)
        self._in: deque = deque()
        self.rx_packets = self.tx_packets = self.bad_packets = self.dropped = 0
        self.last_rx_s: float | None = None
        self.last_peer_heartbeat_s: float | None = None

    @property
    def port(self) -> int:
        return self.sock.getsockname()[1]

    def _lost(self) -> bool:
        if self.down:
            return True
        return self.drop_prob > 0 and self.rng.random() < self.drop_prob

    def send(self, data: bytes, now: float) -> None:
        if self._lost():
            self.dropped += 1
            return
        if self.delay_s > 0:
            self._out.append((now + self.delay_s, data))
        else:
            self._sendto(data)

    def _sendto(self, data: bytes) -> None:
        try:
            self.sock.sendto(data, self.remote)
            self.tx_packets += 1
        except OSError:
            self.dropped += 1

    def receive(self, now: float) -> list[bytes]:
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break
            if self._lost():
                self.dropped += 1
                continue
            if self.peer is None:       # PX4: the first sender becomes the link's partner
                self.peer = self.remote = addr
            self._in.append((now + self.delay_s, data))
        out = []
        while self._in and self._in[0][0] <= now + 1e-9:
            out.append(self._in.popleft()[1])
        while self._out and self._out[0][0] <= now + 1e-9:
            self._sendto(self._out.popleft()[1])
        return out

    def close(self) -> None:
        self.sock.close()


class MavlinkEndpoint:
    def __init__(self, vehicle, cfg: EndpointConfig | None = None):
        self.vehicle = vehicle
        self.cfg = cfg = cfg or EndpointConfig()
        self.rng = np.random.default_rng(cfg.seed)
        self.links: dict[str, UdpLink] = {}
        onboard = dict(STREAMS_ONBOARD, ATTITUDE=cfg.rate_attitude_hz,
                       ATTITUDE_QUATERNION=cfg.rate_attitude_hz,
                       LOCAL_POSITION_NED=cfg.rate_local_position_hz)
        self.links["onboard"] = UdpLink("onboard", (cfg.host, cfg.onboard_port),
                                        (cfg.companion_host, cfg.companion_port), cfg.sysid, cfg.compid,
                                        self.rng, onboard)
        if cfg.gcs_enabled:
            try:
                self.links["gcs"] = UdpLink("gcs", (cfg.host, cfg.gcs_local_port),
                                            (cfg.gcs_host, cfg.gcs_port), cfg.sysid, cfg.compid, self.rng,
                                            STREAMS_NORMAL)
            except OSError:
                self.links["onboard"].close()
                raise
        self.signing = bool(cfg.signing_key)
        if self.signing:
            secret = signing_secret(cfg.signing_key)
            for i, link in enumerate(self.links.values()):
                s = link.mav.signing
                s.secret_key = secret
                s.sign_outgoing = True
                s.link_id = i
                s.timestamp = int((max(time.time(), 1420070400) - 1420070400) * 100000)
                s.allow_unsigned_callback = lambda mav, msg_id: True   # judged per message below
        self.unsigned_rejected = 0
        # each status text also goes here as (severity, text), like PX4's console: what the FC said
        # is on record where a lossy link cannot lose it (the plugin prints it to the simulator's log)
        self.console: Callable[[int, str], None] | None = None
        self.counts: dict[str, int] = {}
        self._warned: set = set()
        from sim.uav.mission import MissionProtocol
        from sim.uav.params import ParamTable
        self.params = ParamTable(vehicle)
        for name, value in (cfg.px4_params or {}).items():
            if name not in self.params:
                self.close()
                raise ValueError(f"px4_params: {name} is not a parameter of this flight controller")
            err = self.params.set(name, value)
            if err:
                self.close()
                raise ValueError(f"px4_params: {err}")
        self.nav = vehicle.navigator
        self._cmd_relative_alt = False
        self.mission = MissionProtocol(self)

    # ------------------------------------------------------------------ ports
    @property
    def onboard_port(self) -> int:
        return self.links["onboard"].port

    def gcs_port(self) -> int | None:
        return self.links["gcs"].port if "gcs" in self.links else None

    # ------------------------------------------------------------------ fault hooks
    def _sel(self, link: str) -> list[UdpLink]:
        if link == "all":
            return list(self.links.values())
        return [self.links[link]]

    def set_link_down(self, down: bool = True, link: str = "all") -> None:
        """Drop every packet in both directions (a cut cable / Wi-Fi loss)."""
        for lk in self._sel(link):
            lk.down = down

    def set_link_delay(self, delay_s: float, link: str = "all") -> None:
        """Delay every packet in both directions by delay_s of sim time."""
        for lk in self._sel(link):
            lk.delay_s = max(0.0, float(delay_s))

    def set_link_drop(self, probability: float, link: str = "all") -> None:
        """Drop each packet with this probability (seeded)."""
        for lk in self._sel(link):
            lk.drop_prob = min(1.0, max(0.0, float(probability)))

    def inject_garbage(self, n_bytes: int = 64, direction: str = "in", link: str = "onboard") -> None:
        """Random bytes: "in" into the FC's parser as if received, "out" sent to the peer."""
        data = self.rng.integers(0, 256, n_bytes, dtype=np.uint8).tobytes()
        for lk in self._sel(link):
            if direction == "in":
                self._parse(lk, data)
            else:
                lk.send(data, self.vehicle.time_s)

    # ------------------------------------------------------------------ main entry
    def update(self) -> None:
        """Receives and handles what arrived, then sends what is due at the vehicle's sim time."""
        self.receive()
        self.send_due()

    def receive(self) -> None:
        """Receives and handles what arrived up to the vehicle's sim time."""
        now = self.vehicle.time_s
        for lk in self.links.values():
            for data in lk.receive(now):
                lk.rx_packets += 1
                lk.last_rx_s = now
                self._parse(lk, data)

    def send_due(self) -> None:
        """Sends what is due at the vehicle's sim time: status texts, events, the streams."""
        now = self.vehicle.time_s
        for sev, text in self.vehicle.take_messages():
            self.statustext(sev, text)
            if self.console is not None:
                self.console(sev, text)
        nav = self.nav
        if nav.home_changed:                   # PX4 sends HOME_POSITION when it changes
            nav.home_changed = False
            self._send_stream(M.MAVLINK_MSG_ID_HOME_POSITION)
        if nav.current_changed:
            nav.current_changed = False
            self._send_stream(M.MAVLINK_MSG_ID_MISSION_CURRENT)
        while nav.reached:
            self._send(self._mav().mission_item_reached_encode(nav.reached.pop(0)))
        self.mission.update(now)
        for lk in self.links.values():
            if now + 1e-9 < lk.earliest_due:   # (most steps: nothing due on this link)
                continue
            due = lk.next_due
            earliest = math.inf
            for msg_id, rate in lk.intervals.items():
                if rate > 0:
                    if now + 1e-9 >= due[msg_id]:
                        due[msg_id] = max(due[msg_id] + 1.0 / rate, now)
                        self._send_stream(msg_id, lk)
                    earliest = min(earliest, due[msg_id])
            lk.earliest_due = earliest

    def close(self) -> None:
        for lk in self.links.values():
            lk.close()

    # ------------------------------------------------------------------ sending
    def _send(self, msg, link: UdpLink | None = None) -> None:
        now = self.vehicle.time_s
        for lk in [link] if link is not None else self.links.values():
            lk.send(msg.pack(lk.mav), now)

    def _mav(self):
        return next(iter(self.links.values())).mav   # for *_encode only (no state used)

    def statustext(self, severity: int, text: str, link: UdpLink | None = None) -> None:
        self._send(self._mav().statustext_encode(severity, text.encode()[:50]), link)

    def time_boot_ms(self) -> int:
        return int(self.vehicle.time_s * 1000) & 0xFFFFFFFF

    def heartbeat_fields(self) -> tuple[int, int, int]:
        v = self.vehicle
        nav = v.nav
        base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | M.MAV_MODE_FLAG_STABILIZE_ENABLED
        if nav in (Nav.MANUAL, Nav.STABILIZED, Nav.ALTCTL, Nav.POSCTL):
            base |= M.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
        auto = (Nav.OFFBOARD, Nav.AUTO_LOITER, Nav.AUTO_LAND, Nav.AUTO_TAKEOFF, Nav.DESCEND, Nav.AUTO_MISSION,
                Nav.AUTO_RTL)
        if nav is Nav.POSCTL or nav in auto:
            base |= M.MAV_MODE_FLAG_GUIDED_ENABLED
        if nav in auto:
            base |= M.MAV_MODE_FLAG_AUTO_ENABLED
        if v.armed:
            base |= M.MAV_MODE_FLAG_SAFETY_ARMED
        if nav is Nav.TERMINATION or v.commander.failsafe:
            status = M.MAV_STATE_CRITICAL
        elif v.armed:
            status = M.MAV_STATE_ACTIVE
        else:
            status = M.MAV_STATE_STANDBY
        return base, nav.custom_mode, status

    def _sys_status_bits(self) -> tuple[int, int, int]:
        """(present, enabled, health) as PX4 reports them: the position bits follow the estimator,
        MAV_SYS_STATUS_PREARM_CHECK is healthy while arming would be accepted."""
        v = self.vehicle
        present = sum(_S.values()) | M.MAV_SYS_STATUS_PREARM_CHECK
        gps = v.cfg.position_source == "gps"
        xy_ok = v.estimator.xy_valid(v.time_s)
        if not gps:
            # vision: the GPS bit stands for "global position valid" (vision + a global origin), the
            # one bit clients (MAVSDK's is_global_position_ok) read it from; absent without an origin
            present &= ~_S["gps"] if self.nav.origin is None else ~0
        health = present
        if not xy_ok:
            health &= ~(_S["vision"] | _S["gps"] | _S["xy"])
        if not v.estimator.z_valid:
            health &= ~_S["z"]
        if not v.commander.rc_ok:
            health &= ~_S["rc"]
        if v.armed or v.commander.arm_refusal(v.time_s, v.pos_ok(), v.alt_ok()):
            health &= ~M.MAV_SYS_STATUS_PREARM_CHECK
        enabled = present if v.armed else present & ~_S["motors"]
        return present, enabled, health

    def _send_stream(self, msg_id: int, link: UdpLink | None = None) -> bool:
        """Sends one message of a stream (or on request); False if there is nothing to send now
        (PX4 sends no position before the estimate is valid, no home before it is set)."""
        v, mav = self.vehicle, self._mav()
        if msg_id == M.MAVLINK_MSG_ID_HEARTBEAT:
            base, custom, status = self.heartbeat_fields()
            msg = mav.heartbeat_encode(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, base, custom, status, 3)
        elif msg_id == M.MAVLINK_MSG_ID_SYS_STATUS:
            present, enabled, health = self._sys_status_bits()
            volt, rem = v.battery()
            dropped = sum(lk.dropped for lk in self.links.values())
            sent = sum(lk.tx_packets for lk in self.links.values()) + dropped
            drop_rate = int(10000 * dropped / sent) if sent else 0
            msg = mav.sys_status_encode(present, enabled, health, 250, int(volt * 1000), -1, rem,
                                        min(drop_rate, 10000),
                                        sum(lk.bad_packets for lk in self.links.values()),
                                        0, 0, 0, 0)
        elif msg_id == M.MAVLINK_MSG_ID_ATTITUDE:
            roll, pitch, yaw = v.euler_local()
            w = v.body_rates_frd()
            msg = mav.attitude_encode(self.time_boot_ms(), roll, pitch, yaw, w[0], w[1], w[2])
        elif msg_id == M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION:
            q = quat_to_wxyz(matrix_to_quat(v.attitude_local()))      # MAVLink: w, x, y, z
            w = v.body_rates_frd()
            msg = mav.attitude_quaternion_encode(self.time_boot_ms(), *q, *w)
        elif msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
            if not v.estimator.xy_valid(v.time_s):      # PX4: only with a valid horizontal position
                return False
            p, vel = v.estimator.position, v.estimator.velocity
            msg = mav.local_position_ned_encode(self.time_boot_ms(), *p, *vel)
        elif msg_id == M.MAVLINK_MSG_ID_ODOMETRY:
            if not v.estimator.xy_valid(v.time_s):
                return False
            p = v.estimator.position
            r = v.attitude_local()
            vel_body = r.T @ v.estimator.velocity
            q = quat_to_wxyz(matrix_to_quat(r))
            w = v.body_rates_frd()
            nan21 = [math.nan] * 21
            msg = mav.odometry_encode(int(v.time_s * 1e6), FRAME_LOCAL_NED, MAV_FRAME_BODY_FRD, *p, q,
                                      *vel_body, *w, nan21, nan21, 0, M.MAV_ESTIMATOR_TYPE_VIO, 100)
        elif msg_id == M.MAVLINK_MSG_ID_ALTITUDE:
            if not v.estimator.z_valid:
                return False
            z = float(v.estimator.position[2])
            home_z = nav_home_z(self.nav)
            amsl = (self.nav.origin[2] - z) if self.nav.origin is not None else math.nan
            msg = mav.altitude_encode(int(v.time_s * 1e6), -z, amsl, -z, home_z - z, math.nan, math.nan)
        elif msg_id == M.MAVLINK_MSG_ID_BATTERY_STATUS:
            volt, rem = v.battery()
            cell = int(volt * 1000 / 3)
            msg = mav.battery_status_encode(0, M.MAV_BATTERY_FUNCTION_ALL, M.MAV_BATTERY_TYPE_LIPO, 32767,
                                            [cell] * 3 + [65535] * 7, -1, -1, -1, rem)
        elif msg_id == M.MAVLINK_MSG_ID_ESTIMATOR_STATUS:
            flags = _EST_ATT if v.estimator.yaw_aligned else 0
            if v.estimator.xy_valid(v.time_s):
                flags |= _EST_VEL_H | _EST_POS_REL | _EST_PRED_REL
                if self.nav.origin is not None:
                    flags |= _EST_POS_ABS | _EST_PRED_ABS
            if v.estimator.z_valid:
                flags |= _EST_VEL_V | _EST_POS_V_ABS
            msg = mav.estimator_status_encode(int(v.time_s * 1e6), flags, 0, 0, 0, 0, 0, 0, 0.05, 0.05)
        elif msg_id == M.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED:
            sp = v.last_setpoint
            if not v.armed or sp is None:
                return False
            mask = sum(bit for bit, val in ((TM_X, sp.position[0]), (TM_Y, sp.position[1]),
                                            (TM_Z, sp.position[2]), (TM_VX, sp.velocity[0]),
                                            (TM_VY, sp.velocity[1]), (TM_VZ, sp.velocity[2]),
                                            (TM_YAW, sp.yaw), (TM_YAW_RATE, sp.yaw_rate))
                       if not math.isfinite(val))
            mask |= TM_ACC
            vals = [x if math.isfinite(x) else 0.0 for x in (*sp.position, *sp.velocity)]
            msg = mav.position_target_local_ned_encode(self.time_boot_ms(), FRAME_LOCAL_NED, mask, *vals,
                                                       0.0, 0.0, 0.0,
                                                       sp.yaw if math.isfinite(sp.yaw) else 0.0,
                                                       sp.yaw_rate if math.isfinite(sp.yaw_rate) else 0.0)
        elif msg_id == M.MAVLINK_MSG_ID_HOME_POSITION:
            home = self.nav.home
            if home is None:
                return False
            geo = self.nav.local_to_global(home) or (0.0, 0.0, 0.0)
            q = quat_to_wxyz(matrix_to_quat(euler_to_matrix(0.0, 0.0, self.nav.home_yaw)))
            msg = mav.home_position_encode(int(geo[0] * 1e7), int(geo[1] * 1e7), int(geo[2] * 1000),
                                           *home, q, 0.0, 0.0, 0.0, int(v.time_s * 1e6))
        elif msg_id == M.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN:
            o = self.nav.origin
            if o is None:
                return False
            msg = mav.gps_global_origin_encode(int(o[0] * 1e7), int(o[1] * 1e7), int(o[2] * 1000),
                                               int(v.time_s * 1e6))
        elif msg_id == M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            if self.nav.origin is None or not v.estimator.xy_valid(v.time_s):
                return False
            p, vel = v.estimator.position, v.estimator.velocity
            lat, lon, alt = self.nav.local_to_global(p)
            hdg = int(math.degrees(v.euler_local()[2]) % 360.0 * 100)
            msg = mav.global_position_int_encode(self.time_boot_ms(), int(lat * 1e7), int(lon * 1e7),
                                                 int(alt * 1000), int((nav_home_z(self.nav) - p[2]) * 1000),
                                                 *(int(c * 100) for c in vel), hdg)
        elif msg_id == M.MAVLINK_MSG_ID_VFR_HUD:
            vel = v.estimator.velocity
            hdg = int(math.degrees(v.euler_local()[2]) % 360.0)
            thr = int(round(100 * v._collective / v.cfg.airframe.max_thrust_n))
            alt = (self.nav.origin[2] if self.nav.origin else 0.0) - v.estimator.position[2]
            msg = mav.vfr_hud_encode(0.0, math.hypot(vel[0], vel[1]), hdg, thr, alt, -vel[2])
        elif msg_id == M.MAVLINK_MSG_ID_SYSTEM_TIME:
            msg = mav.system_time_encode(0, self.time_boot_ms())      # no UTC time without GPS
        elif msg_id == M.MAVLINK_MSG_ID_TIMESYNC:
            msg = mav.timesync_encode(0, int(v.time_s * 1e9))         # a request; peers answer
        elif msg_id == M.MAVLINK_MSG_ID_MISSION_CURRENT:
            n = len(self.nav.items)
            msg = mav.mission_current_encode(min(self.nav.current, max(0, n - 1)), n)

        elif msg_id == M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
            msg = mav.extended_sys_state_encode(M.MAV_VTOL_STATE_UNDEFINED, v.landed_state())
        elif msg_id == M.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            caps = (M.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | M.MAV_PROTOCOL_CAPABILITY_MISSION_INT
                    | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                    | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT | M.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE)
            version = (1 << 24) | (14 << 16) | (0 << 8) | 255     # reports itself as a PX4 v1.14 release
            msg = mav.autopilot_version_encode(caps, version, version, 0, 0, [0] * 8, [0] * 8, [0] * 8,
                                               0, 0, 0x5341520000000001)
        else:
            raise KeyError(msg_id)
        self._send(msg, link)
        return True

    # ------------------------------------------------------------------ receiving
    def _parse(self, lk: UdpLink, data: bytes) -> None:
        try:
            msgs = lk.mav.parse_buffer(data) or []
        except Exception:   # noqa: BLE001  (a corrupt packet must never stop the FC)
            lk.bad_packets += 1
            return
        for m in msgs:
            if m.get_type() == "BAD_DATA":
                lk.bad_packets += 1
                continue
            try:
                self._handle(lk, m)
            except Exception as err:   # noqa: BLE001
                lk.bad_packets += 1
                self._warn_once(("exc", m.get_type()), f"Rejected {m.get_type()}: {type(err).__name__}")

    def _warn_once(self, key, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.statustext(SEV_WARNING, text)

    def _for_us(self, m) -> bool:
        ts = getattr(m, "target_system", 0)
        tc = getattr(m, "target_component", 0)
        return ts in (0, self.cfg.sysid) and tc in (0, self.cfg.compid)

    def _handle(self, lk: UdpLink, m) -> None:
        t = m.get_type()
        self.counts[t] = self.counts.get(t, 0) + 1
        mid = m.get_msgId()
        signed_ok = not self.signing or getattr(m, "_signed", False) or mid in _UNSIGNED_OK
        if t == "HEARTBEAT":
            lk.last_peer_heartbeat_s = self.vehicle.time_s
            return
        if not signed_ok:
            self.unsigned_rejected += 1
            if t in ("COMMAND_LONG", "COMMAND_INT") and self._for_us(m):
                self._ack(lk, m, m.command, DENIED, "Unsigned command refused (signing on)")
            elif t == "SET_MODE":
                self._ack(lk, m, MAV_CMD_DO_SET_MODE, DENIED, "Unsigned command refused (signing on)")
            return
        handler = getattr(self, "_on_" + t.lower(), None)
        if handler is not None:
            handler(lk, m)

    def _ack(self, lk: UdpLink, m, command: int, result: int, reason: str = "") -> None:
        if reason and result != UNSUPPORTED:      # PX4 answers an unknown command with the ACK alone
            self.statustext(SEV_WARNING, reason)
        ack = self._mav().command_ack_encode(command, result, 0, 0, m.get_srcSystem(), m.get_srcComponent())
        self._send(ack, lk)

    # -- commands
    def _on_command_long(self, lk, m) -> None:
        self._cmd_relative_alt = False          # COMMAND_LONG positions: degrees, altitude AMSL
        self._on_any_command(lk, m, [m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7])

    def _on_command_int(self, lk, m) -> None:
        # x, y: degrees * 1e7 in a global frame (PX4 takes those), z: AMSL or relative to home
        self._cmd_relative_alt = m.frame in (3, 6)         # GLOBAL_RELATIVE_ALT(_INT)
        x, y = (m.x * 1e-7, m.y * 1e-7) if m.frame in (0, 3, 5, 6) else (math.nan, math.nan)
        self._on_any_command(lk, m, [m.param1, m.param2, m.param3, m.param4, x, y, m.z])

    def _on_any_command(self, lk, m, params: list) -> None:
        """COMMAND_LONG and COMMAND_INT: the same commands, params 5–7 as floats or as x, y, z."""
        if not self._for_us(m):
            return
        try:
            result, reason = self._command(lk, m.command, params)
        except Exception as err:   # noqa: BLE001  (a bad parameter must still get its answer)
            result, reason = FAILED, f"Command {m.command} failed: {type(err).__name__}"
        if result is not None:
            self._ack(lk, m, m.command, result, reason)

    def _command(self, lk, cmd: int, p: list) -> tuple[int | None, str]:
        v = self.vehicle
        p = [float(x) for x in p]

        def num(i: int, default: float = 0.0) -> float:   # NaN = unused (MAVLink's rule)
            return p[i] if math.isfinite(p[i]) else default

        if cmd == MAV_CMD_COMPONENT_ARM_DISARM:
            force = int(round(num(1))) == FORCE_MAGIC
            return v.arm(force) if num(0) > 0.5 else v.disarm(force)
        if cmd == MAV_CMD_DO_SET_MODE:
            if not int(num(0)) & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
                return UNSUPPORTED, "Set mode: only PX4 custom modes are supported"
            return v.set_mode(int(num(1)), int(num(2)))
        if cmd == MAV_CMD_NAV_LAND:
            return v.land()
        if cmd == MAV_CMD_NAV_TAKEOFF:
            # param7: altitude AMSL; without a global origin, height above home (see the docs)
            alt = None
            if math.isfinite(p[6]):
                if self.nav.origin is not None and self.nav.home is not None:
                    alt = p[6] - (self.nav.origin[2] - self.nav.home[2])
                else:
                    alt = p[6]
                alt = max(0.5, alt)
            return v.takeoff(alt)
        if cmd == MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return v.set_mode(4, 5)
        if cmd == MAV_CMD_NAV_LOITER_UNLIM:
            return v.set_mode(4, 3)
        if cmd == MAV_CMD_DO_REPOSITION:
            return self._reposition(p)
        if cmd == MAV_CMD_MISSION_START:
            if self.nav.items and math.isfinite(p[0]) and int(p[0]) > 0:
                self.nav.set_current(int(p[0]))
            return v.set_mode(4, 4)
        if cmd == MAV_CMD_DO_SET_MISSION_CURRENT:
            return (ACCEPTED, "") if self.nav.set_current(int(num(0))) else (DENIED, "Mission: no such item")
        if cmd == MAV_CMD_DO_CHANGE_SPEED:
            if num(1, -1.0) > 0:
                self.nav.p.mpc_xy_cruise = num(1)
            return ACCEPTED, ""
        if cmd == MAV_CMD_DO_SET_HOME:
            if num(0) > 0.5 and v.pos_ok():
                self.nav.set_home(v.estimator.position, v.euler_local()[2])
                return ACCEPTED, ""
            return UNSUPPORTED, "Set home: only the current position"
        if cmd == MAV_CMD_DO_PAUSE_CONTINUE:
            return v.set_mode(4, 3) if num(0) < 0.5 else v.set_mode(4, 4)
        if cmd == MAV_CMD_GET_HOME_POSITION:
            if self.nav.home is None:
                return TEMPORARILY_REJECTED, ""
            self._send_stream(M.MAVLINK_MSG_ID_HOME_POSITION, lk)
            return ACCEPTED, ""
        if cmd == MAV_CMD_GET_MESSAGE_INTERVAL:
            rate = lk.intervals.get(int(num(0)), 0.0)
            us = int(1e6 / rate) if rate > 0 else (-1 if int(num(0)) in lk.intervals else 0)
            self._send(self._mav().message_interval_encode(int(num(0)), us), lk)
            return ACCEPTED, ""
        if cmd == MAV_CMD_DO_FLIGHTTERMINATION:
            if p[0] > 0.5:
                v.commander._failsafe(v.time_s, None, "flight termination commanded", v.pos_ok(), v.alt_ok(),
                                      terminate=True)
            return ACCEPTED, ""
        if cmd == MAV_CMD_SET_MESSAGE_INTERVAL:       # per link, as PX4
            msg_id, interval_us = int(num(0)), num(1)
            if msg_id not in REQUESTABLE or msg_id == M.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
                return UNSUPPORTED, ""
            if interval_us < 0:
                lk.intervals[msg_id] = 0.0
            elif interval_us == 0:
                lk.intervals[msg_id] = lk.default_rates.get(msg_id, 0.0)
            else:
                lk.intervals[msg_id] = 1e6 / interval_us
            lk.next_due[msg_id] = v.time_s
            lk.earliest_due = min(lk.earliest_due, v.time_s)
            return ACCEPTED, ""
        if cmd in (MAV_CMD_REQUEST_MESSAGE, MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES):
            msg_id = int(num(0)) if cmd == MAV_CMD_REQUEST_MESSAGE else M.MAVLINK_MSG_ID_AUTOPILOT_VERSION
            if msg_id not in REQUESTABLE:
                return UNSUPPORTED, ""
            # PX4 sends the message, then the ACK; a message with nothing to say yet (no home, no
            # position) is answered TEMPORARILY_REJECTED without a STATUSTEXT
            return (ACCEPTED, "") if self._send_stream(msg_id, lk) else (TEMPORARILY_REJECTED, "")
        return UNSUPPORTED, ""

    def _reposition(self, p: list) -> tuple[int, str]:
        """DO_REPOSITION (PX4: Hold at the given position): latitude/longitude need a global
        origin; NaN keeps the current horizontal position, altitude or yaw."""
        v, nav = self.vehicle, self.nav
        here = v.estimator.position.copy()
        target = here.copy()
        if math.isfinite(p[4]) and math.isfinite(p[5]):
            if nav.origin is None:
                return TEMPORARILY_REJECTED, "Reposition: no global position (set the global origin)"
            target[0], target[1] = nav.global_to_local_xy(p[4], p[5])
        if math.isfinite(p[6]):
            if self._cmd_relative_alt:
                target[2] = nav_home_z(nav) - p[6]
            elif nav.origin is not None:
                target[2] = nav.origin[2] - p[6]
        if not v.armed or v.landed:
            return TEMPORARILY_REJECTED, "Reposition: not flying"
        result, reason = v.set_mode(4, 3)
        if result == ACCEPTED:
            yaw = math.radians(p[3]) if math.isfinite(p[3]) else None
            v.reposition(target, yaw)
        return result, reason

    def _on_set_mode(self, lk, m) -> None:
        if m.target_system not in (0, self.cfg.sysid):
            return
        if not m.base_mode & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            self._ack(lk, m, MAV_CMD_DO_SET_MODE, UNSUPPORTED,
                      "Set mode: only PX4 custom modes are supported")
            return
        result, reason = self.vehicle.set_mode((m.custom_mode >> 16) & 0xFF, (m.custom_mode >> 24) & 0xFF)
        self._ack(lk, m, MAV_CMD_DO_SET_MODE, result, reason)

    # -- setpoints and external position
    def _on_set_position_target_local_ned(self, lk, m) -> None:
        if not self._for_us(m):
            return
        mask = m.type_mask
        if m.coordinate_frame not in (FRAME_LOCAL_NED, FRAME_BODY_NED):
            self._warn_once(("frame", m.coordinate_frame),
                            f"Offboard: frame {m.coordinate_frame} not supported")
            return
        pos = [math.nan if mask & bit else val for bit, val in ((TM_X, m.x), (TM_Y, m.y), (TM_Z, m.z))]
        vel = [math.nan if mask & bit else val for bit, val in ((TM_VX, m.vx), (TM_VY, m.vy), (TM_VZ, m.vz))]
        if all(math.isnan(x) for x in pos + vel):
            self._warn_once(("mask", mask), f"Offboard: type_mask {mask} without position/velocity")
            return
        if m.coordinate_frame == FRAME_BODY_NED:
            # velocity given in the body's heading frame; positions relative to the vehicle
            yaw = self.vehicle.euler_local()[2]
            c, s = math.cos(yaw), math.sin(yaw)
            est = self.vehicle.estimator.position
            if not math.isnan(vel[0]) and not math.isnan(vel[1]):
                vel[0], vel[1] = c * vel[0] - s * vel[1], s * vel[0] + c * vel[1]
            if not math.isnan(pos[0]) and not math.isnan(pos[1]):
                pos[0], pos[1] = est[0] + c * pos[0] - s * pos[1], est[1] + s * pos[0] + c * pos[1]
            if not math.isnan(pos[2]):
                pos[2] = est[2] + pos[2]
        sp = Setpoint(position=tuple(pos), velocity=tuple(vel),
                      yaw=math.nan if mask & TM_YAW else m.yaw,
                      yaw_rate=math.nan if mask & TM_YAW_RATE else m.yaw_rate)
        if not all(map(math.isfinite, [x for x in pos + vel if not math.isnan(x)])):
            return
        self.vehicle.offboard_setpoint(sp)

    # The external frame is what the message says, as PX4 takes it: VISION_POSITION_ESTIMATE and
    # ATT_POS_MOCAP are NED; ODOMETRY names its frame in frame_id. Its child_frame_id must be
    # MAV_FRAME_BODY_FRD (the orientation is that of body FRD in frame_id, the velocity is in body FRD).
    def _on_vision_position_estimate(self, lk, m) -> None:
        self.vehicle.vision_sample((m.x, m.y, m.z), m.yaw if math.isfinite(m.yaw) else None, "ned")

    def _on_odometry(self, lk, m) -> None:
        frame = ODOMETRY_FRAMES.get(m.frame_id)
        if frame is None:
            self._warn_once(("odom", m.frame_id), f"ODOMETRY frame_id {m.frame_id} not supported")
            return
        if m.child_frame_id != MAV_FRAME_BODY_FRD:
            self._warn_once(("odom_child", m.child_frame_id),
                            f"ODOMETRY child_frame_id {m.child_frame_id} not supported")
            return
        self.vehicle.vision_sample((m.x, m.y, m.z), _yaw_of_wxyz(m.q), frame, (m.vx, m.vy, m.vz))

    def _on_att_pos_mocap(self, lk, m) -> None:
        self.vehicle.vision_sample((m.x, m.y, m.z), _yaw_of_wxyz(m.q), "ned")

    def _on_manual_control(self, lk, m) -> None:
        if m.target not in (0, self.cfg.sysid):
            return
        self.vehicle.set_sticks(roll=m.y / 1000.0, pitch=m.x / 1000.0, yaw=m.r / 1000.0,
                                throttle=m.z / 1000.0)

    def _on_set_gps_global_origin(self, lk, m) -> None:
        if m.target_system not in (0, self.cfg.sysid):
            return
        self.nav.set_origin(m.latitude * 1e-7, m.longitude * 1e-7, m.altitude * 1e-3)
        self._send_stream(M.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN)

    def _on_mission_count(self, lk, m) -> None:
        self.mission.on_count(lk, m)

    def _on_mission_item_int(self, lk, m) -> None:
        self.mission.on_item(lk, m)

    def _on_mission_item(self, lk, m) -> None:
        self.mission.on_item(lk, m, legacy=True)

    def _on_mission_request_list(self, lk, m) -> None:
        self.mission.on_request_list(lk, m)

    def _on_mission_request_int(self, lk, m) -> None:
        self.mission.on_request(lk, m)

    def _on_mission_request(self, lk, m) -> None:
        self.mission.on_request(lk, m)

    def _on_mission_ack(self, lk, m) -> None:
        self.mission.on_ack(lk, m)

    def _on_mission_clear_all(self, lk, m) -> None:
        self.mission.on_clear_all(lk, m)

    def _on_mission_set_current(self, lk, m) -> None:
        if self._for_us(m):
            self.nav.set_current(m.seq)

    def _on_file_transfer_protocol(self, lk, m) -> None:
        """MAVLink FTP: this FC has no file system; every request is answered at once (NAK
        FileNotFound, or ACK for session resets) so that clients fall back without a timeout
        (MAVProxy then fetches parameters with PARAM_REQUEST_LIST)."""
        if m.target_system not in (0, self.cfg.sysid) or m.target_component not in (0, self.cfg.compid):
            return
        req = bytes(m.payload)
        seq, session, opcode = struct.unpack_from("<HBB", req)
        if opcode in (_FTP_ACK, _FTP_NAK):
            return
        ack = opcode in (_FTP_TERMINATE_SESSION, _FTP_RESET_SESSIONS)
        err = _FTP_ERR_FILE_NOT_FOUND if opcode in _FTP_FILE_OPS else _FTP_ERR_UNKNOWN
        body = b"" if ack else bytes([err])
        hdr = struct.pack("<HBBBBBBI", (seq + 1) & 0xFFFF, session, _FTP_ACK if ack else _FTP_NAK, len(body),
                          opcode, 0, 0, 0)
        payload = list((hdr + body).ljust(251, b"\0"))
        msg = self._mav().file_transfer_protocol_encode(0, m.get_srcSystem(), m.get_srcComponent(), payload)
        self._send(msg, lk)

    def _on_ping(self, lk, m) -> None:
        if m.target_system == 0 and m.target_component == 0:     # a request: answer it (PX4)
            msg = self._mav().ping_encode(m.time_usec, m.seq, m.get_srcSystem(), m.get_srcComponent())
            self._send(msg, lk)

    def _on_timesync(self, lk, m) -> None:
        if m.tc1 == 0:
            self._send(self._mav().timesync_encode(int(self.vehicle.time_s * 1e9), m.ts1), lk)

    # -- parameters
    def _param_value(self, lk, name: str) -> None:
        idx, value, ptype = self.params.get(name)
        if ptype == M.MAV_PARAM_TYPE_INT32:
            value = struct.unpack("<f", struct.pack("<i", int(value)))[0]   # PX4's bytewise encoding
        msg = self._mav().param_value_encode(name.encode(), float(value), ptype, len(self.params), idx)
        self._send(msg, lk)

    def _on_param_request_list(self, lk, m) -> None:
        if self._for_us(m):
            for name in self.params.names():
                self._param_value(lk, name)

    def _on_param_request_read(self, lk, m) -> None:
        if not self._for_us(m):
            return
        name = _pid(m.param_id) if m.param_index < 0 else self.params.name_at(m.param_index)
        if name in self.params:
            self._param_value(lk, name)
        else:
            self._warn_once(("param", name), f"[pm] unknown param: {name}")

    def _on_param_set(self, lk, m) -> None:
        if not self._for_us(m):
            return
        name = _pid(m.param_id)
        if name not in self.params:
            self._warn_once(("param", name), f"[pm] unknown param: {name}")
            return
        value = m.param_value
        if m.param_type == M.MAV_PARAM_TYPE_INT32:
            value = struct.unpack("<i", struct.pack("<f", value))[0]
        err = self.params.set(name, value)
        if err:
            self.statustext(SEV_WARNING, err)
        self._param_value(lk, name)


def nav_home_z(nav) -> float:
    return float(nav.home[2]) if nav.home is not None else 0.0


def _pid(raw) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode(errors="replace")
    return raw.split("\x00", 1)[0]


def _yaw_of_wxyz(q) -> float | None:
    """Heading of a MAVLink (w, x, y, z) quaternion; None if it is not a rotation (NaN, zero)."""
    if not all(map(math.isfinite, q)) or sum(c * c for c in q) < 1e-6:
        return None
    return yaw_of_quat(quat_normalize(quat_from_wxyz(q)))


__all__ = ["MavlinkEndpoint", "EndpointConfig", "MASK_POSITION", "MASK_VELOCITY", "FAILED"]
