"""The plugin interface: loading by name, lifecycle, kinematic bodies, cameras, ground truth."""
import math

import numpy as np
import pytest

from sim.camera import CameraModel
from sim.engine import Simulator, config
from sim.outputs import ImageOut, OdomOut
from sim.plugins import PluginError, SimPlugin, load_plugin_class

SPEC = "tests.unit.test_sim_plugins:DemoPlugin"


class DemoPlugin(SimPlugin):
    """Flies a box in a circle at 2 m with a downward camera (as a UAV plugin would)."""

    name = "demo"

    def __init__(self, radius_m=1.0, body="uav1"):
        self.radius_m, self.body_name = radius_m, body
        self.calls = []

    def attach(self, sim):
        self.sim = sim
        self.start = sim.world.agents["uav1"].start
        self.body = sim.add_kinematic_body(self.body_name, (0.15, 0.15, 0.05), rgba=(0.1, 0.1, 0.1, 1),
                                           xyz=(self.start[0], self.start[1], 2.0))
        self.camera = sim.add_camera(f"/{self.body_name}/camera", f"{self.body_name}/camera", self.body_name,
                                     CameraModel(160, 120, 62.2, 48.8), rate_hz=10.0,
                                     xyz=(0.0, 0.0, -0.06), quat_xyzw=(1.0, 0.0, 0.0, 0.0))
        self.calls.append(("attach", sim.time_s))

    def step(self, t_s, dt_s):
        self.calls.append(("step", t_s))
        a = t_s * 0.5
        x, y = self.start[0] + self.radius_m * math.cos(a), self.start[1] + self.radius_m * math.sin(a)
        v = 0.5 * self.radius_m
        self.body.set_pose((x, y, 2.0), (0.0, 0.0, 0.0, 1.0), linear=(-v * math.sin(a), v * math.cos(a), 0.0))

    def close(self):
        self.calls.append(("close", None))


def test_plugin_lifecycle_bodies_and_sensors():
    outs = []
    cfg = config(plugins=[SPEC], plugin_params={SPEC: {"radius_m": 1.5}})
    with Simulator(cfg, sink=outs.append) as sim:
        plugin = sim.plugins[0]
        assert type(plugin).__name__ == "DemoPlugin" and plugin.radius_m == 1.5
        sim.run_for(1.0)
        steps = [t for kind, t in plugin.calls if kind == "step"]
        assert plugin.calls[0] == ("attach", 0.0) and len(steps) == 200
        assert steps[0] == 0.0 and steps[-1] == pytest.approx(1.0 - sim.dt_s)  # before each step
        xyz, quat = sim.body_pose("uav1")
        a = steps[-1] * 0.5
        start = sim.world.agents["uav1"].start
        assert xyz == pytest.approx((start[0] + 1.5 * math.cos(a), start[1] + 1.5 * math.sin(a), 2.0))
        assert "uav1" in sim.ground_truth_bodies
        assert ("uav1/base_link", "uav1/camera") in {(t.parent, t.child) for t in sim.static_transforms}
    assert plugin.calls[-1] == ("close", None)
    images = [o for o in outs if isinstance(o, ImageOut) and o.topic == "/uav1/camera"]
    # the world's second camera (after the Rover's): captured at half a period past every 0.1 s
    # (cameras are not synchronised: sim.engine.Simulator.add_camera), each published
    # camera_latency_ms (50) later: by t = 1.0 all ten, 0.05 to 0.95 (published at 1.0)
    assert cfg["camera_latency_ms"] == 50.0
    assert [round(o.stamp_s, 3) for o in images] == [round(0.05 + 0.1 * k, 3) for k in range(10)]
    assert images[0].bgr.shape == (120, 160, 3) and images[0].frame_id == "uav1/camera"
    # the downward camera sees the white floor in the middle of the image
    assert images[-1].bgr[60, 80].min() > 200
    gt = [o for o in outs if isinstance(o, OdomOut) and o.topic == "/sim/ground_truth/uav1"]
    assert gt[-1].frame_id == "map" and gt[-1].child_frame_id == "uav1"
    assert np.hypot(*gt[-1].linear[:2]) == pytest.approx(0.75, rel=1e-6)


def test_bad_plugin_names_are_refused():
    with pytest.raises(PluginError, match="module:Class"):
        load_plugin_class("sim.plugins.SimPlugin")
    with pytest.raises(PluginError, match="cannot import"):
        load_plugin_class("sim.no_such_module:Thing")
    with pytest.raises(PluginError, match="not a SimPlugin"):
        load_plugin_class("sim.world:World")
    with pytest.raises(PluginError):
        Simulator(config(plugins=["sim.world:World"]))


def test_body_pose_of_an_unknown_body_raises_keyerror():
    with Simulator(config(world="empty")) as sim:
        with pytest.raises(KeyError):
            sim.body_pose("uav1")
        xyz, quat = sim.body_pose("rover1")
        assert xyz[:2] == pytest.approx((5.0, 4.0)) and len(quat) == 4
