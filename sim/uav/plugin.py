"""Simulator plugin: the UAV — a kinematic body moved by the quadrotor model, a downward RPi
camera, and the simulated PX4 flight controller on its MAVLink/UDP links, all on sim time.

Load it with the simulator parameters
    plugins: ["sim.uav.plugin:UavPlugin"]
    plugin_params: {"sim.uav.plugin:UavPlugin": {position_source: vision, onboard_port: 14580}}
Parameters: sim/uav/config/uav_plugin.yaml (body, camera) and sim/uav/config/fc.yaml (flight
controller). The start pose is the world's `agents.<name>.start` unless start_x/start_y/start_yaw
are given; the seed is the simulator's unless `seed` is given.

Each physics step (called before Bullet steps, with the step's start time t_s), the surface under
the UAV becomes the model's ground and the flight controller advances to t_s + dt_s and services
its links. After Bullet stepped, the UAV is carried by a Rover it stands on, the body is put at the
model's pose and its contacts with the world are found: crashes and landings, reported to the
flight controller and emitted on /sim/collisions (sim.uav.world_body). The model's position is the
body centre, resting at half the body height above the floor (or the deck).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sar_common.frames import matrix_to_quat
from sar_common.params import ParamSchema
from sim.camera import CameraModel
from sim.plugins import SimPlugin
from sim.uav.fc import SCHEMA_PATH, FlightController, configs_from_params, console_printer
from sim.uav.world_body import UavWorldBody

PLUGIN_SCHEMA = Path(__file__).resolve().parent / "config" / "uav_plugin.yaml"
_STANDALONE_ONLY = {"realtime_rate", "step_s"}

# optical frame (z forward, x right, y down) of a camera looking down, image top = body front:
# optical x = body -y, optical y = body -x, optical z = body -z (columns: optical axes in FLU)
R_BODY_OPTICAL_DOWN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


class UavPlugin(SimPlugin):
    name = "uav"

    def __init__(self, **params):
        plugin_schema = ParamSchema.from_yaml(PLUGIN_SCHEMA)
        mine = {k: v for k, v in params.items() if k in plugin_schema.specs}
        self.fc_params = {k: v for k, v in params.items() if k not in plugin_schema.specs}
        self.params = plugin_schema.resolve(mine, where="UavPlugin: ")
        unknown = set(self.fc_params) - set(ParamSchema.from_yaml(SCHEMA_PATH).specs)
        if unknown:   # checked now, with both schemas named, rather than at attach
            configs_from_params(self.fc_params)
        self.fc: FlightController | None = None
        self.body = None
        self.camera = None

    def attach(self, sim) -> None:
        name = self.params["name"]
        values = {k: v for k, v in self.fc_params.items() if k not in _STANDALONE_ONLY}
        agent = sim.world.agents.get(name)
        if agent is not None:
            values.setdefault("start_x", float(agent.start[0]))
            values.setdefault("start_y", float(agent.start[1]))
            values.setdefault("start_yaw", float(agent.start[2]))
        values.setdefault("seed", int(sim.seed))
        vc, ec, _ = configs_from_params(values)
        half = tuple(s / 2 for s in vc.airframe.body_size_m)
        vc.ground_z_m = vc.start_position_m[2] + half[2]
        vc.start_position_m = (vc.start_position_m[0], vc.start_position_m[1], vc.ground_z_m)
        self.fc = FlightController(vc, ec)
        # the MAVLink side's share of the plugin's time, apart (sim.timer: "mavlink")
        ep = self.fc.endpoint
        ep.console = console_printer(name)      # what the FC says, in the simulator's log
        ep.receive, ep.send_due = (sim.timer.timed("mavlink", f) for f in (ep.receive, ep.send_due))
        p = self.params
        self.body = UavWorldBody(sim, self.fc.vehicle, name, half, p["landing_speed_max_mps"])
        model = CameraModel(p["camera_width"], p["camera_height"], p["camera_hfov_deg"], p["camera_vfov_deg"])
        q = matrix_to_quat(R_BODY_OPTICAL_DOWN)
        self.camera = sim.add_camera(f"/{name}/camera", f"{name}/camera", name, model,
                                     rate_hz=p["camera_rate_hz"], xyz=(0.0, 0.0, p["camera_offset_z_m"]),
                                     quat_xyzw=q)  # photometrics: the simulator's camera_*
        self._t0 = sim.time_s - self.fc.time_s

    @property
    def records(self):
        """Every crash and landing so far (sim.outputs.CollisionOut), oldest first."""
        return self.body.records

    def step(self, t_s: float, dt_s: float) -> None:
        self.body.update_support()
        target = t_s + dt_s - self._t0
        dt = target - self.fc.time_s
        if dt > 1e-9:
            self.fc.step(dt)

    def after_step(self, t_s: float) -> None:
        self.body.after_physics(t_s)     # carried by a deck, contacts; the body put at the model's pose

    def close(self) -> None:
        if self.fc is not None:
            self.fc.close()
            self.fc = None
