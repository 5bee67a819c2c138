"""The simulated QTM RT server against the official qtm-rt SDK, with a fake pose source and a clock
the test advances (sim time runs as fast as the test drives it; no wall-clock timing asserted)."""
import asyncio
import math
import statistics
import xml.etree.ElementTree as ET

import pytest
import qtm_rt
from qtm_rt.packet import QRTComponentType, QRTEvent

from py_nodes.qualisys.client import body_names, frame_from_packet
from sim.qtm.server import QtmFaults, QtmServer, QtmServerConfig

RATE_HZ = 100.0


class FakeWorld:
    """A pose source whose poses depend on a clock the test owns."""

    def __init__(self):
        self.t = 0.0
        self.hidden: set[str] = set()

    def pose(self, name: str, t: float):
        if name == "rover1":
            yaw = 0.3 * t
            return ((2.0 * math.cos(0.2 * t), 1.5 * math.sin(0.2 * t), 0.12),
                    (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))
        roll = 0.1 * math.sin(t)
        return ((0.5 * t, -1.0, 1.5 + 0.1 * math.sin(t)), (math.sin(roll / 2), 0.0, 0.0, math.cos(roll / 2)))

    def __call__(self):
        return {n: (None if n in self.hidden else self.pose(n, self.t)) for n in ("rover1", "uav1")}


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 60.0))


async def wait_until(pred, timeout_s=10.0, what="condition"):
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout_s
    while not pred():
        if loop.time() > deadline:
            raise TimeoutError(f"timed out waiting for {what}")
        await asyncio.sleep(0.002)


async def drive(server, world, t_from, t_to, step_s=1.0 / RATE_HZ, batch=10):
    """Advances sim time tick by tick, yielding to the client every `batch` ticks."""
    n = int(round((t_to - t_from) / step_s))
    for i in range(1, n + 1):
        world.t = t_from + i * step_s
        server.advance_to(world.t)
        if i % batch == 0:
            await asyncio.sleep(0.001)


async def start_stream(conn, server, got, frames="allframes", components=("6d",)):
    """StreamFrames returns on the first frame, so the stream is set up while the test waits for
    the server to register it; the returned future completes on the next advance."""
    stream_started = asyncio.ensure_future(conn.stream_frames(frames=frames, components=list(components),
                                                    on_packet=got.append))
    await wait_until(lambda: server.streaming_count() > 0, 5.0, "stream registered")
    return stream_started


@pytest.fixture
def world():
    return FakeWorld()


def make_server(world, **kw):
    faults = kw.pop("faults", QtmFaults())
    return QtmServer(world, QtmServerConfig(port=0, rate_hz=RATE_HZ, faults=faults, **kw)).start()


def test_version_state_and_6d_parameters(world):
    async def main():
        with make_server(world) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port, version="1.25")
            assert conn is not None
            assert (await conn.byte_order()) == b"Byte order is little endian"
            assert (await conn.qtm_version()).startswith(b"QTM Version is")
            xml6d = await conn.get_parameters(parameters=["6d"])
            root = ET.fromstring(xml6d)
            assert root.tag == "QTM_Parameters_Ver_1.25"
            assert body_names(xml6d) == ["rover1", "uav1"]
            assert [e.text for e in root.findall("*/Body/Enabled")] == ["true", "true"]
            everything = ET.fromstring(await conn.get_parameters())
            assert everything.find("General/Frequency").text == "100"
            assert everything.find("The_6D") is not None
            assert (await conn.get_state()) == QRTEvent.EventConnected
            with pytest.raises(qtm_rt.QRTCommandException):
                await conn._protocol.send_command("frobnicate")
            conn.disconnect()
            # A version the server does not speak is refused as QTM refuses it.
            assert await qtm_rt.connect("127.0.0.1", port=srv.port, version="9.99") is None
    run(main())


def test_stream_5s_at_100hz_positions_match_pose_source(world):
    """5 s of sim time at 100 Hz: >= 95 % of frames arrive, positions equal the pose source in mm
    (float32 exact, no noise), rotations are QTM's column-major matrices of the source quaternions."""
    async def main():
        with make_server(world) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            names = body_names(await conn.get_parameters(parameters=["6d"]))
            got = []
            stream_started = await start_stream(conn, srv, got, "frequency:100")
            await drive(srv, world, 0.0, 5.0)
            await stream_started
            await wait_until(lambda: len(got) >= srv.frames_released - 1, 5.0, "last frames")
            await conn.stream_frames_stop()
            conn.disconnect()
            assert len(got) >= 0.95 * 5.0 * RATE_HZ
            numbers = [p.framenumber for p in got]
            assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
            for packet in got:
                assert QRTComponentType.Component6d in packet.components
                frame = frame_from_packet(packet, names, 0.0)
                t = packet.timestamp * 1e-6
                for body in frame.bodies:
                    xyz, q = world.pose(body.name, t)
                    assert body.tracked
                    for got_mm, want_m in zip(body.position_mm, xyz, strict=True):
                        assert got_mm == pytest.approx(want_m * 1000.0, abs=1e-3)
                    # Same rotation as the source quaternion (up to sign).
                    dot = abs(sum(a * b for a, b in zip(body.orientation, q, strict=True)))
                    assert dot == pytest.approx(1.0, abs=1e-6)
    run(main())


def test_noise_is_within_configured_sigma(world):
    sigma = 1.0

    async def main():
        with make_server(world, faults=QtmFaults(position_noise_mm=sigma), seed=7) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            got = []
            stream_started = await start_stream(conn, srv, got, "allframes")
            await drive(srv, world, 0.0, 5.0)
            await stream_started
            await wait_until(lambda: len(got) >= srv.frames_released - 1, 5.0, "last frames")
            conn.disconnect()
            errors = []
            for packet in got:
                t = packet.timestamp * 1e-6
                _, bodies = packet.get_6d()
                xyz, _ = world.pose("rover1", t)
                errors += [bodies[0][0][i] - xyz[i] * 1000.0 for i in range(3)]
            assert len(got) >= 0.95 * 5.0 * RATE_HZ
            assert max(abs(e) for e in errors) < 6 * sigma
            assert 0.8 * sigma < statistics.pstdev(errors) < 1.2 * sigma
            assert abs(statistics.fmean(errors)) < 0.2 * sigma
    run(main())


def test_body_not_seen_is_nan_and_6dres(world):
    async def main():
        with make_server(world) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            world.hidden = {"uav1"}
            srv.advance_to(0.01)
            packet = await conn.get_current_frame(components=["6dres"])
            _, bodies = packet.get_6d_residual()
            (pos_r, rot_r, res_r), (pos_u, rot_u, res_u) = bodies
            assert math.isfinite(pos_r.x) and res_r.residual >= 0
            assert all(math.isnan(v) for v in (*pos_u, *rot_u.matrix, res_u.residual))
            frame = frame_from_packet(await conn.get_current_frame(components=["6d"]), ["rover1", "uav1"], 0)
            assert [b.tracked for b in frame.bodies] == [True, False]
            conn.disconnect()
    run(main())


@pytest.mark.parametrize("frames, expected", [("allframes", 200), ("frequency:50", 100),
                                              ("frequencydivisor:4", 50)])
def test_stream_rates(world, frames, expected):
    async def main():
        with make_server(world) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            got = []
            stream_started = await start_stream(conn, srv, got, frames)
            first = len(got)
            await drive(srv, world, 0.0, 2.0)
            await stream_started
            await asyncio.sleep(0.2)
            conn.disconnect()
            assert abs((len(got) - first) - expected) <= 1
    run(main())


@pytest.mark.parametrize("faults, low, high", [
    (QtmFaults(drop_probability=0.2), 0.72, 0.88),
    (QtmFaults(rate_limit_hz=20.0), 0.19, 0.21),
    (QtmFaults(outage=True), 0.0, 0.0),
])
def test_frame_faults(world, faults, low, high):
    async def main():
        with make_server(world, faults=faults, seed=3) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            got = []
            stream_started = await start_stream(conn, srv, got, "allframes")
            await drive(srv, world, 0.0, 5.0)
            if not faults.outage:
                await stream_started
            await asyncio.sleep(0.3)
            conn.disconnect()
            share = len(got) / (5.0 * RATE_HZ)
            assert low <= share <= high
    run(main())


def test_occlusion_and_latency(world):
    async def main():
        with make_server(world, faults=QtmFaults(occlusion_probability=0.3, latency_s=0.05), seed=5) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            got = []
            stream_started = await start_stream(conn, srv, got, "allframes")
            world.t = 1.0
            srv.advance_to(1.0)
            assert srv.frames_released == 0  # held back for 50 ms of sim time
            srv.advance_to(1.04)
            assert srv.frames_released == 0
            assert srv.advance_to(1.05) == 1
            await drive(srv, world, 1.05, 6.05)
            await stream_started
            await asyncio.sleep(0.3)
            conn.disconnect()
            nan = sum(math.isnan(b[0].x) for p in got for b in p.get_6d()[1])
            share = nan / (2 * len(got))
            assert 0.25 < share < 0.35
            srv.set_faults(latency_s=0.0, occlusion_probability=0.0)
            assert srv.faults.latency_s == 0.0
    run(main())


def test_events_measurement_and_shutdown(world):
    async def main():
        srv = make_server(world)
        events = []
        conn = await qtm_rt.connect("127.0.0.1", port=srv.port, on_event=events.append)
        got = []
        stream_started = await start_stream(conn, srv, got, "allframes")
        srv.stop_measurement()
        await wait_until(lambda: QRTEvent.EventConnectionClosed in events, 5.0, "closed event")
        await stream_started  # StreamFrames answered by NoMoreData
        assert (await conn.get_state()) == QRTEvent.EventConnectionClosed
        srv.start_measurement()
        await wait_until(lambda: QRTEvent.EventConnected in events, 5.0, "connected event")
        await drive(srv, world, 10.0, 10.5)
        await wait_until(lambda: len(got) > 0, 5.0, "frames after restart")
        # A master client may close and open the measurement, as in QTM.
        assert await conn.take_control("") == b"You are now master"
        assert await conn.close() == b"Closing connection"
        assert await conn.new() == b"Creating new connection"
        lost = asyncio.get_running_loop().create_future()
        conn._protocol.on_disconnect = lambda exc: lost.done() or lost.set_result(exc)
        await asyncio.get_running_loop().run_in_executor(None, srv.stop)
        await asyncio.wait_for(lost, 5.0)
        assert QRTEvent.EventQTMShuttingDown in events
    run(main())


def test_drop_connections_and_config_checks(world):
    async def main():
        with make_server(world) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            await wait_until(lambda: srv.client_count() == 1, 5.0, "client registered")
            srv.drop_connections()
            await wait_until(lambda: not conn.has_transport(), 5.0, "connection cut")
            assert await qtm_rt.connect("127.0.0.1", port=srv.port) is not None
    run(main())
    with pytest.raises(ValueError):
        QtmServerConfig(rate_hz=0).check()
    with pytest.raises(ValueError):
        QtmServerConfig(bodies=("a", "a")).check()
    with pytest.raises(ValueError):
        QtmFaults(drop_probability=1.5).check()


def test_each_component_is_built_once_per_frame_for_all_clients(world):
    """Three clients streaming overlapping component sets: every component of a frame is encoded
    once, and clients asking for the same set get the same packet bytes."""
    async def main():
        with make_server(world) as srv:
            built = []
            component = srv._component
            srv._component = lambda frame, name, cache: built.append((frame.number, name)) or \
                component(frame, name, cache)
            conns = [await qtm_rt.connect("127.0.0.1", port=srv.port) for _ in range(3)]
            got = [[], [], []]
            sets = (["6d", "3d"], ["6d", "3d"], ["3d"])
            started = [asyncio.ensure_future(c.stream_frames("allframes", list(s), g.append))
                       for c, s, g in zip(conns, sets, got, strict=True)]
            await wait_until(lambda: srv.streaming_count() == 3, 5.0, "streams")
            await drive(srv, world, 0.0, 0.5)
            await asyncio.gather(*started)
            await wait_until(lambda: min(len(g) for g in got) >= 50, 5.0, "frames")
            for c in conns:
                c.disconnect()
            return built, got

    built, got = run(main())
    frames = {n for n, _ in built}
    assert len(frames) == 50
    assert sorted(built) == sorted((n, name) for n in frames for name in ("6d", "3d"))
    assert [p.data for p in got[0]] == [p.data for p in got[1]]
    assert all(set(p.components) == {QRTComponentType.Component3d} for p in got[2])


def _schema_params(**given):
    from pathlib import Path

    from sar_common.params import ParamSchema
    from sim.qtm.profile import apply_profile
    schema = ParamSchema.from_yaml(Path(__file__).resolve().parents[2] / "sim/qtm/config/qtm.yaml")
    return apply_profile(schema.resolve(given), given)


def test_default_profile_is_a_realistic_small_lab_system():
    f = QtmServerConfig.from_params(_schema_params()).faults
    assert 0.1 <= f.position_noise_mm <= 0.5          # Miqus/Oqus static noise, mm RMS
    assert 0.0 < f.rotation_noise_deg <= 0.5
    assert 0.001 <= f.latency_s <= 0.010               # a few ms
    assert 0.0 < f.occlusion_probability < 0.01         # sub-percent body dropouts
    ideal = QtmServerConfig.from_params(_schema_params(profile="ideal")).faults
    assert ideal == QtmFaults()
    with pytest.raises(ValueError, match="ideal"):
        _schema_params(profile="ideal", position_noise_mm=0.5)


def test_realistic_defaults_measured_through_the_sdk(world):
    """Seeded: the noise and dropout rate a client sees are the configured ones."""
    faults = QtmServerConfig.from_params(_schema_params()).faults

    async def main():
        with make_server(world, faults=faults, seed=11) as srv:
            conn = await qtm_rt.connect("127.0.0.1", port=srv.port)
            got = []
            stream_started = await start_stream(conn, srv, got, "allframes")
            await drive(srv, world, 0.0, 20.0)
            await stream_started
            await wait_until(lambda: len(got) >= srv.frames_released - 1, 5.0, "last frames")
            conn.disconnect()
            errors, seen, hidden = [], 0, 0
            for packet in got:
                t = packet.timestamp * 1e-6
                _, bodies = packet.get_6d()
                pos = bodies[0][0]
                if not math.isfinite(pos[0]):
                    hidden += 1
                    continue
                seen += 1
                xyz, _ = world.pose("rover1", t)
                errors += [pos[i] - xyz[i] * 1000.0 for i in range(3)]
            sigma = faults.position_noise_mm
            assert 0.8 * sigma < statistics.pstdev(errors) < 1.2 * sigma
            share = hidden / (seen + hidden)
            assert 0.3 * faults.occlusion_probability < share < 2.5 * faults.occlusion_probability
    run(main())


def test_a_client_that_stops_reading_gets_whole_frames_in_order_and_never_blocks_the_caller(world):
    """Frames go out from the caller's thread (sim/qtm/server.py, Threads) while the socket takes
    them; a client that stops reading fills its socket, the rest waits on the server's thread (and
    past the high-water mark is dropped for it), and advance_to never blocks. Reading again, the
    client gets whole packets, frame numbers increasing, and new frames flow again at once."""
    import socket
    import time

    from sim.qtm import protocol as P
    srv = make_server(world)
    sock = socket.create_connection(("127.0.0.1", srv.port))
    try:
        sock.sendall(P.command("StreamFrames AllFrames 6D"))
        t0 = time.monotonic()
        while srv.streaming_count() == 0:
            assert time.monotonic() - t0 < 10.0, "stream not registered"
            time.sleep(0.002)
        client = next(iter(srv._clients))
        client.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)   # fills at once
        n_frames = 12000
        for i in range(1, n_frames + 1):   # nobody reads meanwhile
            world.t = i / RATE_HZ
            srv.advance_to(world.t)
        time.sleep(0.3)
        assert client.frames_lost_backlog > 0   # ~1 MB waited, the rest was dropped for it
        reader, numbers, t0 = P.PacketReader(), [], time.monotonic()
        sock.settimeout(0.5)

        def read_for(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                try:
                    chunk = sock.recv(1 << 16)
                except TimeoutError:
                    continue
                assert chunk, "the server closed the connection"
                for ptype, payload in reader.feed(chunk):
                    if ptype == P.PACKET_DATA:
                        _, number, count = P.DATA_HEADER.unpack_from(payload)
                        assert count == 1
                        numbers.append(number)
        read_for(3.0)
        assert len(numbers) > 1000 and numbers == sorted(set(numbers))
        assert client.queued == 0 and client.backlog() == 0
        before = len(numbers)
        for i in range(n_frames + 1, n_frames + 51):
            world.t = i / RATE_HZ
            srv.advance_to(world.t)
        read_for(1.0)
        assert numbers[before:] == list(range(n_frames + 1, n_frames + 51))   # frame i is number i
    finally:
        sock.close()
        srv.stop()
