"""A Qualisys Track Manager real-time server fed by a pose source and a clock.

The server speaks the QTM RT protocol (sim.qtm.protocol) on TCP, so a client on the official
`qtm-rt` SDK (or the C++ SDK) sees a QTM that is measuring: version negotiation, GetParameters in
the layout of the negotiated version, GetCurrentFrame, StreamFrames AllFrames / Frequency:N /
FrequencyDivisor:N / Stop over TCP or UDP for 6D(Res), 6DEuler(Res), 3D(Res), 3DNoLabels(Res),
Timecode (the components of devices it has none of are sent empty), GetState, events, and QTM's
control commands for the one master client (TakeControl with the project's password,
ReleaseControl, New, Close, Start, Start rtfromfile, Stop, Load, Save, LoadProject, Trig, Event,
Calibrate). It answers QTM discovery datagrams on UDP (port 22226 by default).

Measurement states, as in QTM: "preview" (real time; frames flow), "waiting" (a capture waits for
the software trigger; frames flow), "capture" (frames flow; ends after capture_time_s of clock time
or Stop), "captured" (a capture not yet closed; no frames), "file" (a measurement loaded; no
frames), "rtfromfile" (RT from file: frames of the live scene flow, no file is read) and "closed".
Memory per client is bounded: the server stops reading a client's commands while more than
REPLY_HIGH_WATER_BYTES of answers wait to be sent (TCP backpressure), and frames past
WRITE_HIGH_WATER_BYTES are dropped for that client.

Threads: the protocol runs on the server's own thread (an asyncio loop); `advance_to` runs on the
caller's. A frame streamed over TCP to a client with nothing else waiting for it is sent from the
caller's thread at once, with a non-blocking send on the client's socket; anything else (a
client's first frames of GetCurrentFrame, UDP streams, a socket that does not take the whole
frame, or frames behind such a one) goes to the server's thread in order. Each client's writes
hold its lock, so the bytes of a frame and of an answer never interleave. Handing every frame to
the server's thread cost a wake-up of that thread per frame (the simulator's main thread spent
~5 % of its time waking it, py-spy).

Time: the server captures a frame at every instant k / rate_hz of its clock (sim time), and
stamps it with that instant [us]. It is driven either by `advance_to(t_s)` (the simulator calls
it every physics step) or, when given a `clock` callable, by a thread that polls the clock.
Poses come from `pose_source()`: {body_name: ((x, y, z) [m], (qx, qy, qz, qw)) or None} in the
map frame; None, or a body missing from the dict, is sent as QTM sends a body it does not see:
every float NaN. The pose source is called once per `advance_to`; every frame captured in that
call uses that sample.

Faults (QtmFaults, changeable at run time with `set_faults`): Gaussian position and rotation
noise, a fixed latency (frames are released `latency_s` of clock time after capture), random
frame drops, random per-body occlusions (NaN), a delivered-rate limit (rate drop) and a full
outage (no frames, connections stay up). `drop_connections()` cuts every client like a pulled
cable; `stop()` shuts down like QTM does (QTMShuttingDown event, then close).
"""
from __future__ import annotations

import asyncio
import collections
import dataclasses
import ipaddress
import logging
import math
import os
import random
import socket
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from sar_common.frames import quat_multiply
from sim.qtm import protocol as P

LOG = logging.getLogger("sim.qtm")

Pose = tuple[Sequence[float], Sequence[float]]
PoseSource = Callable[[], Mapping[str, Pose | None]]

SUPPORTED_VERSIONS = (1, 8), (1, 25)  # inclusive range of RT protocol versions served
QTM_VERSION_TEXT = "QTM Version is 2.21 (build 1, sar simulated QTM)"
WRITE_HIGH_WATER_BYTES = 1 << 20  # a client that stops reading loses frames past this backlog
REPLY_HIGH_WATER_BYTES = 1 << 18  # past this backlog of answers the client's commands are not read
MAX_PENDING_CURRENT_FRAMES = 256  # GetCurrentFrame requests waiting for the first frame, per client
UDP_MAX_DATAGRAM = 65507          # larger Data packets cannot go over UDP and are not sent
_FLOWING = frozenset({"preview", "waiting", "capture", "rtfromfile"})  # states in which frames flow


@dataclass
class QtmFaults:
    position_noise_mm: float = 0.0      # std dev of Gaussian noise on each position axis [mm]
    rotation_noise_deg: float = 0.0     # std dev of a random body-frame rotation, per axis [deg]
    latency_s: float = 0.0              # frame release delay after capture [s of clock time]
    drop_probability: float = 0.0       # probability that a captured frame is never sent
    occlusion_probability: float = 0.0  # probability, per body and frame, of "not seen" (NaN)
    rate_limit_hz: float = 0.0          # deliver at most this many frames per second; 0 = off
    outage: bool = False                # no frames at all while True (connections stay up)

    def check(self) -> QtmFaults:
        for name in ("position_noise_mm", "rotation_noise_deg", "latency_s", "rate_limit_hz"):
            if getattr(self, name) < 0:
                raise ValueError(f"faults.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("drop_probability", "occlusion_probability"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"faults.{name} must be in [0, 1], got {getattr(self, name)}")
        return self


@dataclass
class QtmServerConfig:
    host: str = "127.0.0.1"
    port: int = 22223                    # 0 = any free port (see QtmServer.port)
    rate_hz: float = 100.0               # capture rate [Hz of clock time]
    bodies: tuple[str, ...] = ("rover1", "uav1")
    seed: int = 0
    residual_mm: float = 0.5             # residual reported in 6DRes for a tracked body [mm]
    password: str = ""                   # RT control password; "" = none set, any password is taken
    capture_time_s: float = 60.0         # capture period of Start (General/Capture_Time) [s of clock]
    start_on_trigger: bool = False       # Start waits for Trig (software trigger) before capturing
    discovery_port: int = 22226          # UDP discovery port; 0 = any free port; -1 = no discovery
    event_delay_s: float = 0.05          # a command's events follow its answer after this [s wall]
    faults: QtmFaults = field(default_factory=QtmFaults)

    def check(self) -> QtmServerConfig:
        if not self.rate_hz > 0:
            raise ValueError(f"rate_hz must be > 0, got {self.rate_hz}")
        if not 0 <= self.port <= 65535:
            raise ValueError(f"port must be in [0, 65535], got {self.port}")
        if len(set(self.bodies)) != len(self.bodies) or not all(self.bodies):
            raise ValueError(f"bodies must be distinct non-empty names, got {self.bodies}")
        if not self.capture_time_s > 0:
            raise ValueError(f"capture_time_s must be > 0, got {self.capture_time_s}")
        if not self.event_delay_s >= 0:
            raise ValueError(f"event_delay_s must be >= 0, got {self.event_delay_s}")
        if not -1 <= self.discovery_port <= 65535:
            raise ValueError(f"discovery_port must be in [-1, 65535], got {self.discovery_port}")
        self.faults.check()
        return self

    @classmethod
    def from_params(cls, p: Mapping) -> QtmServerConfig:
        """From the values of sim/qtm/config/qtm.yaml (already checked against that schema)."""
        faults = QtmFaults(
            position_noise_mm=p["position_noise_mm"], rotation_noise_deg=p["rotation_noise_deg"],
            latency_s=p["latency_s"], drop_probability=p["drop_probability"],
            occlusion_probability=p["occlusion_probability"], rate_limit_hz=p["rate_limit_hz"])
        return cls(host=p["host"], port=p["port"], rate_hz=p["rate_hz"], bodies=tuple(p["bodies"]),
                   seed=p["seed"], password=p["password"], capture_time_s=p["capture_time_s"],
                   start_on_trigger=p["start_on_trigger"], discovery_port=p["discovery_port"],
                   event_delay_s=p["event_delay_s"], faults=faults).check()


@dataclass
class _Frame:
    number: int
    timestamp_us: int
    t_s: float
    bodies: list          # per body: (position_mm[3], rotation[9], residual_mm)
    release_s: float


@dataclass
class _Stream:
    mode: str             # "allframes" | "frequency" | "divisor"
    value: float
    components: tuple[str, ...]
    last_bucket: int = -(1 << 62)
    udp: tuple[str, int] | None = None  # (address, port) for UDP streaming; None = on the TCP link

    def wants(self, frame: _Frame) -> bool:
        if self.mode == "allframes":
            return True
        if self.mode == "divisor":
            return frame.number % int(self.value) == 0
        bucket = math.floor(frame.t_s * self.value + 1e-6)
        if bucket <= self.last_bucket:
            return False
        self.last_bucket = bucket
        return True


class _Client:
    def __init__(self, writer: asyncio.StreamWriter, peer):
        self.writer = writer
        self.peer = peer
        self.version = "1.25"
        self.stream: _Stream | None = None
        self.current_requests: list[tuple[str, ...]] = []
        self.frames_sent = 0
        self.frames_lost_backlog = 0
        self.lock = threading.RLock()   # every write to the client, from either thread
        self.queued = 0                 # deliveries handed to the server's thread, not yet run
        self.sock: socket.socket | None = None   # the connection's socket, for sends off the loop
        raw = writer.get_extra_info("socket")
        if raw is not None:
            try:
                self.sock = socket.socket(fileno=os.dup(raw.fileno()))
                self.sock.setblocking(False)
            except OSError:
                self.sock = None

    def send(self, data: bytes) -> None:
        """On the server's thread."""
        with self.lock:
            if not self.writer.is_closing():
                self.writer.write(data)

    def send_now(self, data: bytes) -> int:
        """Off the server's thread, with the lock held and nothing waiting to be written: the bytes
        of `data` the socket took (-1: the connection is gone)."""
        try:
            return self.sock.send(data)
        except (BlockingIOError, InterruptedError):
            return 0
        except OSError:
            return -1

    def close_socket(self) -> None:
        with self.lock:
            if self.sock is not None:
                self.sock.close()
                self.sock = None

    def backlog(self) -> int:
        transport = self.writer.transport
        return transport.get_write_buffer_size() if transport is not None else 0



def _small_rotation(rng: random.Random, sigma_rad: float):
    rx, ry, rz = (rng.gauss(0.0, sigma_rad) for _ in range(3))
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    if angle < 1e-12:
        return (0.0, 0.0, 0.0, 1.0)
    s = math.sin(angle / 2) / angle
    return (rx * s, ry * s, rz * s, math.cos(angle / 2))


class QtmServer:
    """See the module docstring. Use start()/stop() or as a context manager."""

    def __init__(self, pose_source: PoseSource, config: QtmServerConfig | None = None,
                 clock: Callable[[], float] | None = None, poll_max_s: float = 0.001):
        self.config = (config or QtmServerConfig()).check()
        self.faults = dataclasses.replace(self.config.faults)
        self._pose_source = pose_source
        self._clock = clock
        self._poll_max_s = poll_max_s
        self._rng = random.Random(self.config.seed)
        self._lock = threading.Lock()
        self._measuring = True
        self._state = "preview"
        self._last_state_event = P.EVENT_CONNECTED
        self._capture_end_s = math.inf
        self._loaded_file: str | None = None
        self._master: _Client | None = None
        self.qtm_events: collections.deque = collections.deque(maxlen=1000)  # (clock s, label) of Event
        self._udp: asyncio.DatagramTransport | None = None
        self._discovery: asyncio.DatagramTransport | None = None
        self.discovery_port: int | None = None
        self._k0: int | None = None
        self._last_k: int | None = None
        self._last_t = -math.inf
        self._rate_bucket = -(1 << 62)
        self._pending: list[_Frame] = []
        self._latest: _Frame | None = None
        self._clients: set[_Client] = set()
        self._handlers: set[asyncio.Task] = set()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server: asyncio.base_events.Server | None = None
        self._thread: threading.Thread | None = None
        self._poller: threading.Thread | None = None
        self._stop_polling = threading.Event()
        self.port: int | None = None
        self.frames_captured = 0
        self.frames_released = 0
        self.frames_dropped = 0

    # Life cycle -------------------------------------------------------------------------------
    def start(self) -> QtmServer:
        ready = threading.Event()
        failure: list[BaseException] = []
        self._loop = asyncio.new_event_loop()

        def run():
            asyncio.set_event_loop(self._loop)
            try:
                self._server = self._loop.run_until_complete(
                    asyncio.start_server(self._handle, self.config.host, self.config.port,
                                         reuse_address=True))
            except OSError as err:
                failure.append(err)
                ready.set()
                return
            self.port = self._server.sockets[0].getsockname()[1]
            self._loop.run_until_complete(self._open_udp())
            ready.set()
            self._loop.run_forever()

        self._thread = threading.Thread(target=run, name="qtm-server", daemon=True)
        self._thread.start()
        ready.wait()
        if failure:
            self._thread.join()
            self._loop.close()
            raise failure[0]
        LOG.info("QTM RT server on %s:%d, %g Hz, bodies %s", self.config.host, self.port,
                 self.config.rate_hz, ", ".join(self.config.bodies))
        if self._clock is not None:
            self._poller = threading.Thread(target=self._poll, name="qtm-clock", daemon=True)
            self._poller.start()
        return self

    def stop(self) -> None:
        """Shuts down as QTM does: QTMShuttingDown to every client, then closes."""
        self._stop_polling.set()
        if self._poller is not None:
            self._poller.join()
            self._poller = None
        if self._loop is None or self._thread is None:
            return
        fut = asyncio.run_coroutine_threadsafe(self._shutdown(), self._loop)
        try:
            fut.result(timeout=5.0)
        finally:
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join()
            self._loop.close()
            self._loop = None
            self._thread = None

    def __enter__(self) -> QtmServer:
        return self if self._thread is not None else self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    async def _open_udp(self) -> None:
        """The UDP socket frames are streamed from, and the discovery responder."""
        loop = asyncio.get_running_loop()
        self._udp, _ = await loop.create_datagram_endpoint(asyncio.DatagramProtocol,
                                                           local_addr=(self.config.host, 0))
        if self.config.discovery_port < 0:
            return
        try:
            self._discovery, _ = await loop.create_datagram_endpoint(
                lambda: _DiscoveryResponder(self), local_addr=(self.config.host, self.config.discovery_port))
        except OSError as err:
            LOG.warning("QTM discovery off: cannot bind UDP %s:%d (%s)", self.config.host,
                        self.config.discovery_port, err)
            return
        self.discovery_port = self._discovery.get_extra_info("sockname")[1]

    def discovery_info(self) -> str:
        return f"{socket.gethostname()}, {QTM_VERSION_TEXT.split(' is ', 1)[1]}, 0 cameras"

    async def _shutdown(self) -> None:
        self._server.close()
        for transport in (self._udp, self._discovery):
            if transport is not None:
                transport.close()
        for c in list(self._clients):
            c.send(P.event(P.EVENT_QTM_SHUTTING_DOWN))
            if c.backlog() > REPLY_HIGH_WATER_BYTES and c.writer.transport is not None:
                c.writer.transport.abort()  # a client that does not read would hold the close
            else:
                c.writer.close()
        if self._handlers:
            await asyncio.wait(list(self._handlers), timeout=2.0)

    # Fault hooks --------------------------------------------------------------------------------
    def set_faults(self, **changes) -> QtmFaults:
        """Changes fault settings at run time, e.g. set_faults(outage=True)."""
        with self._lock:
            self.faults = dataclasses.replace(self.faults, **changes).check()
            return self.faults

    def drop_connections(self) -> None:
        """Cuts every client connection at once (no event, like a pulled cable)."""
        if self._loop is not None:
            self._loop.call_soon_threadsafe(self._abort_all)

    def _abort_all(self) -> None:
        for c in list(self._clients):
            if c.writer.transport is not None:
                c.writer.transport.abort()

    def client_count(self) -> int:
        return len(self._clients)

    def streaming_count(self) -> int:
        """Clients that asked for a stream (StreamFrames) and have not stopped it."""
        return sum(1 for c in list(self._clients) if c.stream is not None)

    def stats(self) -> dict:
        return {"frames_captured": self.frames_captured, "frames_released": self.frames_released,
                "frames_dropped": self.frames_dropped, "clients": len(self._clients),
                "frames_sent": [c.frames_sent for c in list(self._clients)],
                "write_backlog_bytes": [c.backlog() for c in list(self._clients)], "state": self._state}

    # Measurement ------------------------------------------------------------------------------
    def start_measurement(self) -> None:
        """A new real-time measurement (QTM's New): event Connected."""
        if self._state != "preview":
            self._transition("preview", P.EVENT_CONNECTED)

    def stop_measurement(self) -> None:
        """Closes whatever is open (QTM's Close): event ConnectionClosed."""
        if self._state != "closed":
            self._transition("closed", P.EVENT_CONNECTION_CLOSED)

    @property
    def state(self) -> str:
        return self._state

    def _transition(self, state: str, *events: int, restart: bool = False, later: bool = False) -> None:
        """Enters a measurement state and announces it with `events` (`later`: after event_delay_s,
        as QTM's events follow a command's answer); frames (re)start numbering at 1 when they start
        to flow (or on `restart`), and streaming clients get NoMoreData when they stop."""
        with self._lock:
            was = self._measuring
            self._state = state
            self._measuring = state in _FLOWING
            if self._measuring and (restart or not was):
                self._k0 = self._last_k = None
            if not self._measuring:
                self._pending.clear()
                self._latest = None
            if events:
                self._last_state_event = events[-1]
        if later:  # one event after the other, as QTM's come (a client may await each in turn)
            self._later(self._announce_in_turn, list(events), was and not self._measuring)
        else:
            self._post(self._announce, events, was and not self._measuring)

    def _announce_in_turn(self, events: list[int], frames_stopped: bool) -> None:
        if len(events) > 1:
            self._broadcast_event(events[0])
            self._loop.call_later(self.config.event_delay_s, self._announce_in_turn, events[1:],
                                  frames_stopped)
        else:
            self._announce(events, frames_stopped)

    def _later(self, fn, *args) -> None:
        """Runs fn(*args) on the event loop after event_delay_s (any thread)."""
        self._post(lambda: self._loop.call_later(self.config.event_delay_s, fn, *args))

    def set_bodies(self, bodies: Sequence[str]) -> None:
        """Redefines the 6-DOF bodies; the measurement restarts, as in QTM when its project's
        settings change (ConnectionClosed, then Connected)."""
        bodies = tuple(bodies)
        dataclasses.replace(self.config, bodies=bodies).check()
        self.stop_measurement()
        with self._lock:
            self.config.bodies = bodies
        self.start_measurement()

    @property
    def measuring(self) -> bool:
        return self._measuring

    # Capture ----------------------------------------------------------------------------------
    def advance_to(self, t_s: float) -> int:
        """Captures every frame due up to clock time `t_s` and releases those whose latency has
        passed. Returns the number of frames released. Thread-safe."""
        released: list[_Frame] = []
        if self._state == "capture" and t_s >= self._capture_end_s - 1e-9:
            self._transition("captured", P.EVENT_CAPTURE_STOPPED)  # the capture period is over
        with self._lock:
            if not self._measuring:
                return 0
            rate = self.config.rate_hz
            k_now = math.floor(t_s * rate + 1e-9)
            if t_s < self._last_t - 1e-9:  # the clock went back (simulation reset): start over
                self._k0 = self._last_k = None
                self._pending.clear()
                self._rate_bucket = -(1 << 62)
            self._last_t = t_s
            if self._last_k is None:
                self._k0, self._last_k = k_now, k_now - 1
            if k_now > self._last_k:
                poses = self._pose_source() or {}
                first = max(self._last_k + 1, k_now - int(math.ceil(rate)))  # at most 1 s of backlog
                for k in range(first, k_now + 1):
                    self._capture(k, poses)
                self._last_k = k_now
            if self._pending:
                keep = []
                for f in self._pending:
                    (released if f.release_s <= t_s + 1e-9 else keep).append(f)
                self._pending = keep
            if released:   # still holding the lock: a state change (and its NoMoreData) follows
                self.frames_released += len(released)
                if self._clients:
                    self._deliver_now(released)
                else:   # nobody to send to: no wake-up of the server's thread, only the latest kept
                    self._latest = released[-1]
        return len(released)

    def next_due_s(self) -> float:
        """Clock time of the next capture or release."""
        with self._lock:
            nxt = ((self._last_k + 1) / self.config.rate_hz if self._last_k is not None
                   else self._last_t)
            if self._pending:
                nxt = min(nxt, min(f.release_s for f in self._pending))
            return nxt

    def _capture(self, k: int, poses: Mapping[str, Pose | None]) -> None:
        faults, rng = self.faults, self._rng
        rate = self.config.rate_hz
        t_k = k / rate
        self.frames_captured += 1
        if faults.outage:
            self.frames_dropped += 1
            return
        if faults.drop_probability > 0 and rng.random() < faults.drop_probability:
            self.frames_dropped += 1
            return
        if faults.rate_limit_hz > 0:
            bucket = math.floor(t_k * faults.rate_limit_hz + 1e-6)
            if bucket <= self._rate_bucket:
                self.frames_dropped += 1
                return
            self._rate_bucket = bucket
        bodies = []
        sigma_rot = math.radians(faults.rotation_noise_deg)
        for name in self.config.bodies:
            pose = poses.get(name)
            occluded = faults.occlusion_probability > 0 and rng.random() < faults.occlusion_probability
            if pose is None or occluded:
                bodies.append(P.NAN_BODY)
                continue
            xyz, quat = pose
            pos = [float(v) * 1000.0 for v in xyz]
            if faults.position_noise_mm > 0:
                pos = [v + rng.gauss(0.0, faults.position_noise_mm) for v in pos]
            quat = tuple(float(q) for q in quat)
            if sigma_rot > 0:
                quat = quat_multiply(quat, _small_rotation(rng, sigma_rot))
            bodies.append((tuple(pos), P.rotation_matrix_column_major(quat), self.config.residual_mm))
        self._pending.append(_Frame(number=k - self._k0 + 1, timestamp_us=int(round(t_k * 1e6)),
                                    t_s=t_k, bodies=bodies, release_s=t_k + faults.latency_s))

    def _poll(self) -> None:
        while not self._stop_polling.is_set():
            t = self._clock()
            self.advance_to(t)
            wait = min(max(self.next_due_s() - t, 0.0001), self._poll_max_s)
            self._stop_polling.wait(wait)

    # Event-loop side --------------------------------------------------------------------------
    def _post(self, fn, *args) -> None:
        loop = self._loop
        if loop is not None and not loop.is_closed():
            try:
                loop.call_soon_threadsafe(fn, *args)
            except RuntimeError:  # loop closed meanwhile
                pass

    def _deliver_now(self, frames: list[_Frame]) -> None:
        """On the caller's thread: each frame to each client, sent at once where it can be (see
        the module's docstring, Threads), else handed to the server's thread in order."""
        for frame in frames:
            self._latest = frame
            cache: dict = {}
            for c in list(self._clients):
                with c.lock:
                    stream = c.stream
                    if stream is None and not c.current_requests:
                        continue
                    if (c.queued or c.current_requests or stream.udp is not None or c.sock is None
                            or c.writer.is_closing() or c.backlog()):
                        c.queued += 1
                        self._post(self._deliver_queued, c, frame, cache)
                        continue
                    if not stream.wants(frame):
                        continue
                    pkt = self._encode(frame, stream.components, cache)
                    n = c.send_now(pkt)
                    if n < 0:
                        continue   # gone: the server's thread sees the connection close
                    c.frames_sent += 1
                    if n < len(pkt):   # the rest, and whatever follows, through the transport
                        c.queued += 1
                        self._post(self._write_queued, c, pkt[n:])

    def _write_queued(self, c: _Client, rest: bytes) -> None:
        with c.lock:
            c.queued -= 1
            c.send(rest)

    def _deliver_queued(self, c: _Client, frame: _Frame, cache: dict) -> None:
        with c.lock:
            c.queued -= 1
            self._deliver_to(c, frame, cache)

    def _deliver_to(self, c: _Client, frame: _Frame, cache: dict) -> None:
        """On the server's thread, with c's lock held."""
        if c.current_requests:
            for comps in c.current_requests:
                c.send(self._encode(frame, comps, cache))
            c.current_requests = []
        stream = c.stream
        if stream is None or not stream.wants(frame):
            return
        if stream.udp is not None:
            pkt = self._encode(frame, stream.components, cache)
            if self._udp is not None and len(pkt) <= UDP_MAX_DATAGRAM:
                self._udp.sendto(pkt, stream.udp)
                c.frames_sent += 1
        elif c.backlog() > WRITE_HIGH_WATER_BYTES:
            c.frames_lost_backlog += 1
        else:
            c.send(self._encode(frame, stream.components, cache))
            c.frames_sent += 1

    def _encode(self, frame: _Frame, components: tuple[str, ...], cache: dict | None = None) -> bytes:
        """The Data packet of `frame` with `components`; `cache` (one per frame) keeps every
        component and packet built, so each is built once however many clients ask for it."""
        cache = {} if cache is None else cache
        pkt = cache.get(components)
        if pkt is None:
            parts = []
            for name in components:
                part = cache.get(name)
                if part is None:
                    part = cache[name] = self._component(frame, name, cache)
                parts.append(part)
            pkt = cache[components] = P.data(frame.timestamp_us, frame.number, parts)
        return pkt

    def _component(self, frame: _Frame, name: str, cache: dict) -> bytes:
        if name in ("6d", "6dres"):
            return P.sixd_component(frame.bodies, with_residual=(name == "6dres"))
        if name in ("6deuler", "6deulerres"):
            if "#euler" not in cache:
                cache["#euler"] = [(pos, P.euler_deg(rot), res) for pos, rot, res in frame.bodies]
            return P.sixd_euler_component(cache["#euler"], with_residual=(name == "6deulerres"))
        if name in ("3d", "3dres", "3dnolabels", "3dnolabelsres"):
            if "#markers" not in cache:  # labelled markers, NaN with their body
                cache["#markers"] = [(m, res) for pos, rot, res in frame.bodies
                                     for m in P.body_markers(pos, rot)]
            markers = cache["#markers"]
            if name in ("3d", "3dres"):
                return P.threed_component(markers, with_residual=(name == "3dres"))
            seen = [(m, i, res) for i, (m, res) in enumerate(markers, 1) if math.isfinite(m[0])]
            return P.threed_nolabels_component(seen, with_residual=(name == "3dnolabelsres"))
        if name == "timecode":
            return P.timecode_component(frame.timestamp_us)
        return P.empty_component(name)

    def _broadcast_event(self, code: int) -> None:
        for c in list(self._clients):
            c.send(P.event(code))

    def _announce(self, events: Sequence[int], frames_stopped: bool) -> None:
        for code in events:
            self._broadcast_event(code)
        if frames_stopped:
            for c in list(self._clients):
                if (c.stream is not None and c.stream.udp is None) or c.current_requests:
                    c.send(P.no_more_data())
                c.current_requests = []

    async def _handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        me = asyncio.current_task()
        self._handlers.add(me)
        client = _Client(writer, writer.get_extra_info("peername"))
        self._clients.add(client)
        LOG.info("QTM RT client connected from %s", client.peer)
        client.send(P.command("QTM RT Interface connected"))
        packets = P.PacketReader()
        try:
            while True:
                chunk = await reader.read(65536)
                if not chunk:
                    break
                for ptype, payload in packets.feed(chunk):
                    self._on_packet(client, ptype, payload)
                    if client.backlog() > REPLY_HIGH_WATER_BYTES:
                        await writer.drain()  # backpressure: read no more until the client reads
        except (ConnectionError, ValueError, asyncio.CancelledError):
            pass
        finally:
            self._clients.discard(client)
            client.close_socket()
            self._handlers.discard(me)
            if self._master is client:
                self._master = None
            writer.close()
            LOG.info("QTM RT client %s disconnected", client.peer)

    def _on_packet(self, c: _Client, ptype: int, payload: bytes) -> None:
        if ptype == P.PACKET_XML:
            if self._require_master(c):
                c.send(P.error("Setting parameters failed"))
            return
        if ptype != P.PACKET_COMMAND:
            c.send(P.error("Parse error"))
            return
        text = P.decode_string(payload).strip()
        words = text.split()
        if not words:
            c.send(P.error("Parse error"))
            return
        name, args = words[0].lower(), words[1:]
        handler = getattr(self, f"_cmd_{name}", None)
        if handler is None:
            c.send(P.error("Parse error"))
            return
        handler(c, args)

    def _require_master(self, c: _Client) -> bool:
        if self._master is not c:
            c.send(P.error("Command not allowed in client mode"))
            return False
        return True

    # Commands (QTM names, case-insensitive) -----------------------------------------------------
    def _cmd_version(self, c: _Client, args: list[str]) -> None:
        if not args:
            c.send(P.command(f"Version is {c.version}"))
            return
        try:
            major, minor = (int(v) for v in args[0].split("."))
        except ValueError:
            c.send(P.error("Version NOT supported"))
            return
        lo, hi = SUPPORTED_VERSIONS
        if not lo <= (major, minor) <= hi:
            c.send(P.error("Version NOT supported"))
            return
        c.version = f"{major}.{minor}"
        c.send(P.command(f"Version set to {c.version}"))

    def _cmd_qtmversion(self, c: _Client, args) -> None:
        c.send(P.command(QTM_VERSION_TEXT))

    def _cmd_byteorder(self, c: _Client, args) -> None:
        c.send(P.command("Byte order is little endian"))

    def _cmd_getstate(self, c: _Client, args) -> None:
        c.send(P.event(self._last_state_event))

    def _cmd_getparameters(self, c: _Client, args: list[str]) -> None:
        sections = [a.lower() for a in args] or ["all"]
        bad = [s for s in sections if s not in P.PARAMETER_SECTIONS]
        if bad:
            c.send(P.error("Parse error"))
            return
        c.send(P.xml(P.parameters_xml(c.version, sections, self.config.bodies, self.config.rate_hz,
                                      self.config.capture_time_s, self.config.start_on_trigger)))

    def _components(self, c: _Client, args: list[str]) -> tuple[str, ...] | None:
        comps = tuple(a.lower() for a in args)
        if not comps or any(comp not in P.KNOWN_COMPONENTS for comp in comps):
            c.send(P.error("Parse error"))
            return None
        return comps

    def _cmd_getcurrentframe(self, c: _Client, args: list[str]) -> None:
        comps = self._components(c, args)
        if comps is None:
            return
        if not self._measuring:
            c.send(P.no_more_data())
        elif self._latest is not None:
            c.send(self._encode(self._latest, comps))
        elif len(c.current_requests) < MAX_PENDING_CURRENT_FRAMES:
            with c.lock:
                c.current_requests.append(comps)  # answered with the next frame
        else:
            c.send(P.no_more_data())

    def _udp_target(self, c: _Client, spec: str) -> tuple[str, int] | None:
        """UDP:port or UDP:address:port. The address must be the client's own or a loopback one
        (the simulated QTM sends frames nowhere else)."""
        parts = spec.split(":")
        if len(parts) not in (2, 3):
            raise ValueError(spec)
        port = int(parts[-1])
        host = parts[1] if len(parts) == 3 else c.peer[0]
        if not 0 < port <= 65535:
            raise ValueError(spec)
        if host != c.peer[0] and not ipaddress.ip_address(host).is_loopback:
            return None
        return (host, port)

    def _cmd_streamframes(self, c: _Client, args: list[str]) -> None:
        if not args:
            c.send(P.error("Parse error"))
            return
        spec = args[0].lower()
        if spec == "stop":
            with c.lock:   # no frame sent after this command
                c.stream = None
            return
        rest = args[1:]
        udp = None
        try:
            if rest and rest[0].lower().startswith("udp"):
                udp = self._udp_target(c, rest[0])
                if udp is None:
                    c.send(P.error("UDP streaming only to the client's own or a loopback address"))
                    return
                rest = rest[1:]
            if spec == "allframes":
                stream = _Stream("allframes", 0.0, ())
            elif spec.startswith("frequency:"):
                stream = _Stream("frequency", float(spec.split(":", 1)[1]), ())
            elif spec.startswith("frequencydivisor:"):
                stream = _Stream("divisor", float(int(spec.split(":", 1)[1])), ())
            else:
                raise ValueError(spec)
            if not stream.value > 0 and stream.mode != "allframes":
                raise ValueError(spec)
        except ValueError:
            c.send(P.error("Parse error"))
            return
        comps = self._components(c, rest)
        if comps is None:
            return
        stream.components = comps
        stream.udp = udp
        with c.lock:
            c.stream = stream
        if not self._measuring:
            c.send(P.no_more_data())

    def _cmd_takecontrol(self, c: _Client, args: list[str]) -> None:
        password = " ".join(args)
        if self._master is not None and self._master is not c:
            c.send(P.error("Client already in control"))
        elif self.config.password and password != self.config.password:
            c.send(P.error("Wrong or missing password"))
        else:
            self._master = c
            c.send(P.command("You are now master"))

    def _cmd_releasecontrol(self, c: _Client, args) -> None:
        if self._master is c:
            self._master = None
        c.send(P.command("You are now a regular client"))

    def _cmd_new(self, c: _Client, args) -> None:
        if not self._require_master(c):
            return
        if self._state in ("preview", "waiting", "capture"):
            c.send(P.command("Already connected"))
            return
        events = (P.EVENT_RT_FROM_FILE_STOPPED,) if self._state == "rtfromfile" else ()
        c.send(P.command("Creating new connection"))
        self._loaded_file = None
        self._transition("preview", *events, P.EVENT_CONNECTED, later=True)

    def _cmd_close(self, c: _Client, args) -> None:
        if not self._require_master(c):
            return
        state = self._state
        if state == "closed":
            c.send(P.command("No connection to close"))
        elif state in ("preview", "waiting", "capture"):
            c.send(P.command("Closing connection"))
            events = (P.EVENT_CAPTURE_STOPPED,) if state == "capture" else ()
            self._transition("closed", *events, P.EVENT_CONNECTION_CLOSED, later=True)
        else:  # a capture, or a loaded file (RT from file or not)
            c.send(P.command("Closing file"))
            events = (P.EVENT_RT_FROM_FILE_STOPPED,) if state == "rtfromfile" else ()
            self._loaded_file = None
            self._transition("closed", *events, P.EVENT_CONNECTION_CLOSED, later=True)

    def _cmd_start(self, c: _Client, args: list[str]) -> None:
        if not self._require_master(c):
            return
        state = self._state
        if args and args[0].lower() == "rtfromfile":
            if state == "rtfromfile":
                c.send(P.error("RT from file already running"))
            elif state != "file":
                c.send(P.error("No file open"))
            else:
                c.send(P.command("Starting RT from file"))
                self._transition("rtfromfile", P.EVENT_RT_FROM_FILE_STARTED, restart=True, later=True)
        elif args:
            c.send(P.error("Parse error"))
        elif state in ("waiting", "capture"):
            c.send(P.error("Measurement is already running"))
        elif state != "preview":
            c.send(P.error("Not connected"))
        else:
            c.send(P.command("Starting measurement"))
            if self.config.start_on_trigger:
                self._transition("waiting", P.EVENT_WAITING_FOR_TRIGGER, later=True)
            else:
                self._start_capture()

    def _start_capture(self, *events: int) -> None:
        self._capture_end_s = max(self._last_t, 0.0) + self.config.capture_time_s
        self._transition("capture", *events, P.EVENT_CAPTURE_STARTED, restart=True, later=True)

    def _cmd_stop(self, c: _Client, args) -> None:
        if not self._require_master(c):
            return
        if self._state in ("waiting", "capture"):
            c.send(P.command("Stopping measurement"))
            self._transition("captured", P.EVENT_CAPTURE_STOPPED, later=True)
        elif self._state == "rtfromfile":
            c.send(P.command("Stopping measurement"))
            self._transition("file", P.EVENT_RT_FROM_FILE_STOPPED, later=True)
        else:
            c.send(P.error("No measurement is running"))

    def _cmd_load(self, c: _Client, args: list[str]) -> None:
        """Accepts any name: no file is read (RT from file serves the live scene)."""
        if not self._require_master(c):
            return
        if not args:
            c.send(P.error("Parse error"))
        elif self._state in ("waiting", "capture"):
            c.send(P.error("Measurement is running"))
        else:
            events = {"rtfromfile": (P.EVENT_RT_FROM_FILE_STOPPED,),
                      "preview": (P.EVENT_CONNECTION_CLOSED,)}.get(self._state, ())
            self._loaded_file = " ".join(args)
            c.send(P.command("Measurement loaded"))
            self._transition("file", *events, later=True)

    def _cmd_save(self, c: _Client, args: list[str]) -> None:
        """Answers as QTM; nothing is written."""
        if not self._require_master(c):
            return
        if not args:
            c.send(P.error("Parse error"))
        elif self._state not in ("captured", "file"):
            c.send(P.error("No measurement to save"))
        else:
            c.send(P.command("Measurement saved"))
            self._later(self._broadcast_event, P.EVENT_CAPTURE_SAVED)

    def _cmd_loadproject(self, c: _Client, args: list[str]) -> None:
        """Answers as QTM; the simulated project (bodies, rate) stays as configured."""
        if not self._require_master(c):
            return
        if not args:
            c.send(P.error("Parse error"))
        elif self._state in ("waiting", "capture"):
            c.send(P.error("Measurement is running"))
        else:
            c.send(P.command("Project loaded"))

    def _cmd_trig(self, c: _Client, args) -> None:
        if not self._require_master(c):
            return
        c.send(P.command("Trig ok"))
        if self._state == "waiting":
            self._start_capture(P.EVENT_TRIGGER)
        else:
            self._later(self._broadcast_event, P.EVENT_TRIGGER)

    def _cmd_event(self, c: _Client, args: list[str]) -> None:
        if not self._require_master(c):
            return
        if self._state not in ("capture", "rtfromfile"):
            c.send(P.error("Event only allowed during capture"))
            return
        self.qtm_events.append((max(self._last_t, 0.0), " ".join(args) or "Manual event"))
        c.send(P.command("Event set"))

    def _cmd_calibrate(self, c: _Client, args: list[str]) -> None:
        """A calibration that ends after 2 event_delay_s with always the same result."""
        if not self._require_master(c):
            return
        if self._state != "preview":
            c.send(P.error("Calibration only possible in preview"))
            return
        c.send(P.command("Starting calibration"))
        self._later(self._broadcast_event, P.EVENT_CALIBRATION_STARTED)

        def finished():
            self._broadcast_event(P.EVENT_CALIBRATION_STOPPED)
            c.send(P.xml(P.calibration_result_xml()))

        self._later(lambda: self._later(finished))

    def _cmd_getcapturec3d(self, c: _Client, args) -> None:
        c.send(P.error("No capture to get"))

    def _cmd_getcaptureqtm(self, c: _Client, args) -> None:
        c.send(P.error("No capture to get"))

    def _cmd_quit(self, c: _Client, args) -> None:
        c.send(P.command("Bye bye"))
        c.writer.close()


class _DiscoveryResponder(asyncio.DatagramProtocol):
    """Answers QTM discovery datagrams with the server's info text and base port (TCP port - 1)."""

    def __init__(self, server: QtmServer):
        self.server = server
        self.transport: asyncio.DatagramTransport | None = None

    def connection_made(self, transport) -> None:
        self.transport = transport

    def datagram_received(self, data: bytes, addr) -> None:
        reply_port = P.parse_discover_request(data)
        if reply_port is None or self.transport is None or not reply_port:
            return
        answer = P.discover_answer(self.server.discovery_info(), max(self.server.port - 1, 0))
        self.transport.sendto(answer, (addr[0], reply_port))
