"""The simulated flight controller as one object: vehicle (model + PX4-like control) + MAVLink
endpoint, stepped in sim time. Used by the simulator plugin (sim.uav.plugin), by the standalone
real-time driver (sim/uav/fc_standalone.py) and by tests (stepping it faster than real time)."""
from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink2

from sar_common.params import ParamError, ParamSchema
from sim.uav.mavlink_endpoint import EndpointConfig, MavlinkEndpoint
from sim.uav.px4_params import TABLE
from sim.uav.vehicle import SimulatedVehicle, VehicleConfig

SCHEMA_PATH = Path(__file__).resolve().parent / "config" / "fc.yaml"
def console_printer(name: str):
    """A MavlinkEndpoint.console that prints each status text to stderr, as PX4 prints its own to
    its console: `uav1 FC CRITICAL: Failsafe: offboard control signal lost` (MAV_SEVERITY's name)."""
    names = mavlink2.enums["MAV_SEVERITY"]

    def show(severity: int, text: str) -> None:
        label = names[severity].name.removeprefix("MAV_SEVERITY_") if severity in names else str(severity)
        print(f"{name} FC {label}: {text}", file=sys.stderr, flush=True)
    return show


def configs_from_params(values: dict | None = None) -> tuple[VehicleConfig, EndpointConfig, dict]:
    """The vehicle and endpoint configurations of a parameter dict checked against config/fc.yaml
    (unknown or out-of-range names raise sar_common.params.ParamError). Returns also the
    resolved dict (for the driver-only keys)."""
    schema = ParamSchema.from_yaml(SCHEMA_PATH)
    values = dict(values or {})
    # any PX4 parameter of the table (sim/uav/px4_params.py) may be given by its name, as px4_params
    px4 = dict(values.pop("px4_params", None) or {})
    for name in [k for k in values if k in TABLE and k not in schema.specs]:
        px4[name] = values.pop(name)
    values["px4_params"] = px4
    p = schema.resolve(values, "sim/uav/config/fc.yaml: ")
    bad = sorted(k for k in px4 if k not in TABLE)
    if bad:
        raise ParamError(f"sim/uav/config/fc.yaml: px4_params: {', '.join(bad)} not a PX4 parameter of "
                         "sim/uav/px4_params.py")
    for k, val in px4.items():
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise ParamError(f"sim/uav/config/fc.yaml: px4_params: {k}: expected a number, got {val!r}")
    vc = VehicleConfig(position_source=p["position_source"],
                       gps_rate_hz=p["gps_rate_hz"], gps_noise_m=p["gps_noise_m"], seed=p["seed"],
                       mag_noise_deg=p["mag_noise_deg"], mag_bias_deg=p["mag_bias_deg"],
                       start_position_m=(p["start_x"], p["start_y"], p["start_z"]),
                       start_yaw_rad=p["start_yaw"],
                       ground_z_m=p["start_z"])
    vc.commander.com_rc_in_mode = 0 if p["rc_enabled"] else 4
    # PX4-named schema entries and px4_params go through the parameter table (PARAM_SET's semantics)
    px4_set = {name: p[name] for name in TABLE if name in schema.specs}
    px4_set.update(px4)
    ec = EndpointConfig(host=p["host"], onboard_port=p["onboard_port"], companion_host=p["companion_host"],
                        companion_port=p["companion_port"], gcs_enabled=p["gcs_enabled"],
                        gcs_local_port=p["gcs_local_port"], gcs_host=p["gcs_host"], gcs_port=p["gcs_port"],
                        sysid=p["sysid"], signing_key=p["signing_key"],
                        rate_attitude_hz=p["rate_attitude_hz"],
                        rate_local_position_hz=p["rate_local_position_hz"], seed=p["seed"],
                        px4_params=px4_set)
    return vc, ec, p


class FlightController:
    """`step(dt_s)` advances the vehicle by dt_s of sim time, then services the MAVLink links."""

    def __init__(self, vehicle_cfg: VehicleConfig | None = None, endpoint_cfg: EndpointConfig | None = None):
        self.vehicle = SimulatedVehicle(vehicle_cfg)
        self.endpoint = MavlinkEndpoint(self.vehicle, endpoint_cfg)
        self._stop = threading.Event()

    @classmethod
    def from_params(cls, values: dict | None = None) -> FlightController:
        vc, ec, _ = configs_from_params(values)
        return cls(vc, ec)

    @property
    def time_s(self) -> float:
        return self.vehicle.time_s

    def step(self, dt_s: float) -> None:
        self.endpoint.receive()         # inputs that arrived up to now (what was due then is sent)
        self.vehicle.step(dt_s)
        self.endpoint.send_due()        # telemetry due at the new time

    def run_realtime(self, duration_s: float | None = None, rate: float = 1.0, step_s: float = 0.004) -> None:
        """Steps at `rate` sim seconds per wall second (0 = as fast as possible) until `stop()` or
        until duration_s of sim time has passed. The sim clock is the model's; the wall clock only
        paces it."""
        t0_wall, t0_sim = time.monotonic(), self.time_s
        while not self._stop.is_set():
            if duration_s is not None and self.time_s - t0_sim >= duration_s - 1e-9:
                break
            self.step(step_s)
            if rate > 0:
                ahead = (self.time_s - t0_sim) / rate - (time.monotonic() - t0_wall)
                if ahead > 0:
                    self._stop.wait(ahead)

    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        self.stop()
        self.endpoint.close()

    # -- fault hooks, gathered (see docs/flight_controller.md)
    def cut_rc(self, cut: bool = True) -> None:
        self.vehicle.cut_rc(cut)

    def kill_switch(self, engaged: bool = True) -> None:
        self.vehicle.kill_switch(engaged)

    def position_source_fault(self, mode: str | None) -> None:
        self.vehicle.position_source_fault(mode)

    def set_link_down(self, down: bool = True, link: str = "all") -> None:
        self.endpoint.set_link_down(down, link)

    def set_link_delay(self, delay_s: float, link: str = "all") -> None:
        self.endpoint.set_link_delay(delay_s, link)

    def set_link_drop(self, probability: float, link: str = "all") -> None:
        self.endpoint.set_link_drop(probability, link)

    def inject_garbage(self, n_bytes: int = 64, direction: str = "in", link: str = "onboard") -> None:
        self.endpoint.inject_garbage(n_bytes, direction, link)
