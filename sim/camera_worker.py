"""Camera frames rendered in a worker process, beside the simulation (no rospy).

A frame is a pure function of the camera's pose and motion, the posed shapes of the scene and the
caster's own random streams (sim.camera.RayCaster), so another process can render it from those
inputs while the simulator steps on: the simulator sends a request when a frame is captured and
collects the image when the frame is due for delivery (`camera_latency_ms` later, sim.engine).
The worker holds a copy of each camera's caster, random streams and drift state included, made
when it starts; it renders the requests in order, so the images are the same, bit for bit, as
the simulator's own caster would give in-process.

The images come back through shared memory (a memfd both processes map: `SLOTS` slots of the
largest frame): the request names a free slot, the worker writes the image there and answers with
a few bytes. A 230 kB image through the socket instead took several round trips of the socket's
buffer, each waking the other process (py-spy: ~12 % of the simulator's main thread in the
socket's recv and send). With every slot in use, the image comes through the socket (slot -1).

    worker = CameraWorker([caster_a, caster_b])   # RayCasters of the simulator's cameras
    worker.request(0, pos, rot, posed, skip, t_s, twist)   # posed = BulletScene.posed(skip)
    bgr, cpu_s = worker.result()                  # the oldest request's image, the worker's CPU time
"""
from __future__ import annotations

import mmap
import os
import socket
import subprocess
import sys
import time
from collections import deque
from multiprocessing.connection import Connection
from pathlib import Path

import numpy as np

_REPO = Path(__file__).resolve().parents[1]
SLOTS = 8   # frames in flight at once: 2 cameras at 15 Hz with 50 ms latency have at most 4


class _PosedScene:
    """The worker's stand-in for sim.camera.BulletScene: the shapes posed by the simulator for the
    current request (room, walls and floor as in the simulator's scene)."""

    def __init__(self, room, walls, floor_body):
        self.room, self.walls, self.floor_body = room, walls, floor_body
        self.arrays = None

    def posed(self, skip_bodies):
        (bc, br, bh, brgb, bid), (sc, sr, srgb, sid) = self.arrays
        if skip_bodies:
            keep = [k for k, b in enumerate(bid) if b not in skip_bodies]
            if len(keep) < len(bid):
                bc, br, bh, brgb, bid = bc[keep], br[keep], bh[keep], brgb[keep], [bid[k] for k in keep]
            keep = [k for k, b in enumerate(sid) if b not in skip_bodies]
            if len(keep) < len(sid):
                sc, sr, srgb, sid = sc[keep], sr[keep], srgb[keep], [sid[k] for k in keep]
        return (bc, br, bh, brgb, bid), (sc, sr, srgb, sid)


def _caster_state(caster) -> dict:
    state = dict(caster.__dict__)
    scene = state.pop("scene")
    state["_scene_layout"] = (scene.room, scene.walls, scene.floor_body)
    return state


def _serve(conn, shm_fd: int) -> None:
    from sim.camera import RayCaster
    try:
        states, slot_bytes = conn.recv()
    except (EOFError, OSError):
        return
    shm = mmap.mmap(shm_fd, slot_bytes * SLOTS)
    casters = []
    for state in states:
        caster = RayCaster.__new__(RayCaster)
        layout = state.pop("_scene_layout")
        caster.__dict__.update(state)
        caster.scene = _PosedScene(*layout)
        casters.append(caster)
    while True:
        try:
            req = conn.recv()
        except (EOFError, OSError):   # the simulator is gone
            return
        if req is None:
            return
        index, slot, pos, rot, posed, skip, t_s, twist = req
        t0 = time.thread_time()
        caster = casters[index]
        caster.scene.arrays = posed
        m = caster.model
        out = np.ndarray((m.height, m.width, 3), np.uint8, shm, slot * slot_bytes) if slot >= 0 else None
        bgr = caster.render(pos, rot, skip_bodies=skip, t_s=t_s, twist=twist, out=out).bgr
        conn.send((bgr.shape, time.thread_time() - t0))
        if slot < 0:
            conn.send_bytes(np.ascontiguousarray(bgr).reshape(-1))


class CameraWorker:
    """One worker process rendering the frames of several cameras, in the order requested."""

    def __init__(self, casters):
        # a fresh interpreter (not fork: the simulator has threads and a Bullet server; not
        # multiprocessing's spawn, which would run the parent's main script again)
        mine, theirs = socket.socketpair()
        for sock in (mine, theirs):   # blocking even if a default timeout is set (rospy sets one)
            sock.settimeout(None)
        self._slot_bytes = max(c.model.width * c.model.height * 3 for c in casters) if casters else 1
        shm_fd = os.memfd_create("sar-camera-frames")
        os.ftruncate(shm_fd, self._slot_bytes * SLOTS)
        self._shm = mmap.mmap(shm_fd, self._slot_bytes * SLOTS)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(_REPO), *filter(None, [os.environ.get("PYTHONPATH")])]))
        self.proc = subprocess.Popen([sys.executable, "-m", "sim.camera_worker", str(theirs.fileno()),
                                      str(shm_fd)],
                                     pass_fds=[theirs.fileno(), shm_fd], env=env, cwd=str(_REPO))
        theirs.close()
        os.close(shm_fd)
        self._conn = Connection(mine.detach())
        self._conn.send(([_caster_state(c) for c in casters], self._slot_bytes))
        self._free = list(range(SLOTS))
        self._slots: deque[int] = deque()   # the slot of each pending request, oldest first
        self.pending = 0

    def request(self, index: int, pos, rot, posed, skip, t_s: float, twist) -> None:
        slot = self._free.pop() if self._free else -1
        self._conn.send((index, slot, pos, rot, posed, set(skip), t_s, twist))
        self._slots.append(slot)
        self.pending += 1

    def result(self) -> tuple[np.ndarray, float]:
        """(bgr image, worker CPU s) of the oldest request not collected yet (waits for it)."""
        shape, cpu_s = self._conn.recv()
        slot = self._slots.popleft()
        if slot >= 0:
            n = shape[0] * shape[1] * shape[2]
            bgr = np.frombuffer(self._shm, np.uint8, n, slot * self._slot_bytes).reshape(shape).copy()
            self._free.append(slot)
        else:
            bgr = np.frombuffer(self._conn.recv_bytes(), np.uint8).reshape(shape)
        self.pending -= 1
        return bgr, cpu_s

    def cpu_s(self) -> float:
        """The worker process's CPU time so far [s] (0 if it cannot be read)."""
        try:
            with open(f"/proc/{self.proc.pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except (OSError, IndexError, ValueError):
            return 0.0

    def close(self) -> None:
        try:
            self._conn.send(None)
        except (OSError, ValueError):
            pass
        try:
            self.proc.wait(2.0)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            self.proc.wait(2.0)
        self._conn.close()
        self._shm.close()


if __name__ == "__main__":
    _serve(Connection(int(sys.argv[1])), int(sys.argv[2]))
