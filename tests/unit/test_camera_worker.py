"""The camera worker (sim/camera_worker.py) renders the same images, bit for bit, as the
simulator's own cameras in its process, through its shared-memory slots and, with every slot in
use, through the socket; the Rover drives and turns so that motion blur and the drifts are in."""
import numpy as np

from sim import camera_worker, engine
from sim.outputs import ImageOut
from sim.world import load_world
from tests.support.uav_pilot import uav_simulator


def _images(process: bool, seconds: float) -> list[tuple[str, float, bytes]]:
    out = []

    def sink(o):
        if isinstance(o, ImageOut):
            out.append((o.topic, o.stamp_s, o.bgr.shape, o.bgr.tobytes()))

    with uav_simulator(load_world("visionen"), camera_process=process, seed=3) as sim:
        sim.sink = sink
        sim.set_motor_cmd("rover1", 0.6, 0.9)
        sim.run_for(seconds)
    return out


def test_the_worker_gives_the_images_of_the_simulators_own_cameras():
    worker, local = _images(True, 2.0), _images(False, 2.0)
    assert {t for t, *_ in local} == {"/rover1/camera", "/uav1/camera"}
    assert len(local) >= 2 * 28   # 15 Hz each, the first 50 ms later
    assert [(t, s, sh) for t, s, sh, _ in worker] == [(t, s, sh) for t, s, sh, _ in local]
    for (_, _, _, a), (_, _, _, b) in zip(worker, local, strict=True):
        assert a == b


def test_with_every_slot_in_use_the_images_come_through_the_socket():
    with engine.Simulator(engine.config(camera_process=False, seed=5), world=load_world("visionen")) as sim:
        sim.run_for(0.2)
        cam = sim.cameras[0]
        n = camera_worker.SLOTS + 3
        worker = camera_worker.CameraWorker([cam.caster])   # a copy of the caster as it is now
        try:
            pos, rot = cam.pose()
            skip = {cam.body}
            for k in range(n):
                worker.request(0, pos, rot, sim.scene.posed(skip), skip, 1.0 + k / 15, None)
            assert worker.pending == n
            got = [worker.result()[0] for _ in range(n)]
        finally:
            worker.close()
        want = [cam.caster.render(pos, rot, skip_bodies=skip, t_s=1.0 + k / 15).bgr for k in range(n)]
    assert len({g.tobytes() for g in got}) > 1   # the noise differs frame to frame
    for g, w in zip(got, want, strict=True):
        assert g.dtype == np.uint8 and np.array_equal(g, w)
