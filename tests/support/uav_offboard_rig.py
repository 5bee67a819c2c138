"""Integration rig of the UAV offboard node: `sar launch` of tests/support/profiles/uav_offboard_sim.py
(simulator + mocap chain + uav_offboard) on free ports, a MAVLink tap between the offboard node
and the simulated flight controller that records every message both ways (what the FC was sent
is checked on the traffic itself), and the ROS client tests/support/uav_offboard_client.py."""
from __future__ import annotations

import json
import os
import select
import socket
import subprocess
import threading
import time
from contextlib import contextmanager
from pathlib import Path

os.environ.setdefault("MAVLINK20", "1")
import pytest  # noqa: E402
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from tests.support import netns  # noqa: E402
from tests.support.launch import LaunchProc  # noqa: E402
from tests.support.procs import REPO, VENV_PYTHON, RosMaster, free_port, stop_process  # noqa: E402
from tests.support.uav_pilot import free_udp_port  # noqa: E402


class MavlinkTap:
    """UDP relay FC ⇄ offboard node that decodes and records both directions.

    The FC sends to `fc_side_port` (its companion port); the node sends to `node_side_port` (its
    fcu_url's remote). Records (wall time, direction, message) with direction "to_fc"/"from_fc"."""

    def __init__(self, fc_port: int, node_port: int, ns: str | None = None):
        """`ns`: relay inside that network namespace (tests/support/netns.py), its own hop lossless."""
        self.fc_addr = ("127.0.0.1", fc_port)
        self.node_addr = ("127.0.0.1", node_port)

        def pair():
            socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
            for s in socks:
                s.bind(("127.0.0.1", 0))
            return socks
        self.fc_side, self.node_side = netns.sockets_in(ns, pair) if ns else pair()
        self.fc_side_port = self.fc_side.getsockname()[1]
        self.node_side_port = self.node_side.getsockname()[1]
        if ns:
            netns.exempt(ns, (self.fc_side_port, self.node_side_port))
        self.lock = threading.Lock()
        self.records: list[tuple[float, str, object]] = []
        self.parsers = {"to_fc": mavlink.MAVLink(None), "from_fc": mavlink.MAVLink(None)}
        for p in self.parsers.values():
            p.robust_parsing = True
        self.forward = True
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self.fc_side, self.node_side], [], [], 0.1)
            for sock in ready:
                try:
                    data, _addr = sock.recvfrom(65535)
                except OSError:
                    continue
                direction = "to_fc" if sock is self.node_side else "from_fc"
                if self.forward:
                    out, dest = (self.fc_side, self.fc_addr) if direction == "to_fc" else (self.node_side,
                                                                                          self.node_addr)
                    try:
                        out.sendto(data, dest)
                    except OSError:
                        pass
                try:
                    msgs = self.parsers[direction].parse_buffer(data) or []
                except Exception:
                    msgs = []
                now = time.monotonic()
                with self.lock:
                    self.records.extend((now, direction, m) for m in msgs)

    def messages(self, direction: str, mtype: str, since: float = 0.0) -> list:
        with self.lock:
            return [m for t, d, m in self.records if d == direction and m.get_type() == mtype and t >= since]

    def close(self) -> None:
        self._stop.set()
        self.thread.join(2.0)
        self.fc_side.close()
        self.node_side.close()


class UavRig:
    def __init__(self, tmp: Path, *overrides: str, tap: bool = True, ns: str | None = None,
                 relay: bool = False):
        """`ns`: everything (launch, client, tap) in that network namespace (tests/support/netns.py)."""
        self.tmp = Path(tmp)
        fc_port, node_port = free_udp_port(), free_udp_port()
        self.ns = ns
        self.tap = MavlinkTap(fc_port, node_port, ns) if tap else None
        prefix, env = (netns.prefix(ns), netns.env()) if ns else (None, None)
        companion = self.tap.fc_side_port if tap else node_port
        remote = self.tap.node_side_port if tap else fc_port
        args = [f"qtm_port:={free_port()}", f"fc_port:={fc_port}", f"offboard_port:={companion}",
                f"gcs_local_port:={free_udp_port()}", f"gcs_port:={free_udp_port()}", "rate:=1.0",
                f"fcu_url:=udp://127.0.0.1:{node_port}@127.0.0.1:{remote}"]
        params = [o.split(":=", 1)[1] for o in overrides if o.startswith("offboard_params:=")]
        extra = [o for o in overrides if not o.startswith("offboard_params:=")]
        if relay:
            params.append("mocap_topic=/test/uav1/mocap")
        if params:
            args.append("offboard_params:=" + ",".join(params))
        self.prefix = prefix or []
        self.env = env
        self.launch = LaunchProc(self.tmp, str(REPO / "tests/support/profiles/uav_offboard_sim.py"), *args,
                                 *extra, env=env, prefix=prefix)
        self.client = None

    def start(self, timeout_s: float = 240.0) -> None:
        try:
            m = self.launch.wait_output(r"master up at (\S+) ", 120)
            self.launch.wait_output(r"/uav1/uav_offboard ready", timeout_s)
        except TimeoutError as err:
            raise TimeoutError(f"{err}; launch output:\n{self.launch.output()[-3000:]}") from err
        master = RosMaster(self.tmp / "clients")
        master.uri = m.group(1)
        env = master.env(**({} if self.env is None else {k: v for k, v in self.env.items()
                                                          if k in ("ROS_IP", "ROS_HOSTNAME")}))
        argv = [*self.prefix, str(VENV_PYTHON), str(REPO / "tests/support/uav_offboard_client.py")]
        self.client = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                       stderr=subprocess.DEVNULL, env=env, cwd=REPO, text=True,
                                       start_new_session=True)
        assert self.read(30.0).get("ready"), "client did not start"

    def read(self, timeout_s: float) -> dict:
        ready, _, _ = select.select([self.client.stdout], [], [], timeout_s)
        if not ready:
            raise TimeoutError(f"no answer from the client within {timeout_s} s")
        line = self.client.stdout.readline()
        if not line:
            raise RuntimeError("the client exited")
        return json.loads(line)

    def send(self, timeout_s: float = 120.0, **req) -> dict:
        self.client.stdin.write(json.dumps(req) + "\n")
        self.client.stdin.flush()
        out = self.read(timeout_s)
        assert "error" not in out, out
        return out

    def wait_state(self, pred, timeout_s: float, what: str) -> dict:
        deadline = time.monotonic() + timeout_s
        while True:
            s = self.send(cmd="state")
            if s["state"] is not None and pred(s):
                return s
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out after {timeout_s} s waiting for {what}: {s['state']}")
            time.sleep(0.1)

    def wait_ready(self, timeout_s: float = 120.0) -> dict:
        """The FC connected, the mocap ok, the UAV on the ground and its ground truth flowing."""
        return self.wait_state(lambda s: s["truth"] is not None and s["state"]["connected"]
                               and s["state"]["health"] == "ok" and s["state"]["landed"] == "on_ground",
                               timeout_s, "FC connected, mocap ok, on the ground")

    def node_pid(self, name: str = "/uav1/uav_offboard") -> int:
        return self.launch.node_pids()[name][-1]

    def close(self) -> list[int]:
        if self.client is not None:
            try:
                self.client.stdin.close()
            except OSError:
                pass
            stop_process(self.client)
        if self.tap is not None:
            self.tap.close()
        return self.launch.close()


@contextmanager
def lossy_rig(tmp: Path, *overrides: str, loss_percent: int = 5, **kw):
    """A started, ready rig whose MAVLink link loses `loss_percent` % of its UDP packets both ways
    (everything in a network namespace, tests/support/netns.py); where no namespace can be made, a
    lossless one with the reason in `rig.no_loss_because`. Asserts that nothing is left running."""
    with netns.lossy_netns(loss_percent, skip=False) as ns:
        rig = UavRig(tmp, *overrides, ns=ns, **kw)
        rig.no_loss_because = netns.why_not[0]
        try:
            rig.start()
            rig.wait_ready()
            yield rig
        finally:
            assert rig.close() == []


def udp_dropped(rig: UavRig) -> int:
    """UDP packets the rig's namespace has dropped so far; skips the calling test without one."""
    if rig.ns is None:
        pytest.skip(f"flown without loss: {rig.no_loss_because}")
    return netns.dropped(rig.ns)
