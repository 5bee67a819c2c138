"""Simulator plugin: the simulated Qualisys Track Manager (QTM RT server, sim.qtm.server) serving
the simulator's bodies on sim time.

Load it with the simulator parameters
    plugins: ["sim.qtm.plugin:QtmPlugin"]
    plugin_params: {"sim.qtm.plugin:QtmPlugin": {port: 22223, profile: ideal}}
Its parameters are those of sim/qtm/config/qtm.yaml (by default a small lab system's noise, latency
and body dropouts; `profile: ideal` = exact ground truth); `bodies: []` serves every agent of the world
(rover1, uav1, ... in the world file's order). Every physics step it captures the frames due at
the step's start time from `sim.body_pose` (map frame); a body the simulator does not have (yet)
is reported as not seen (NaN), as QTM reports a body it cannot find.
"""
from __future__ import annotations

import time
from pathlib import Path

from sar_common.params import ParamError, ParamSchema
from sim.plugins import SimPlugin
from sim.qtm.profile import apply_profile
from sim.qtm.server import QtmServer, QtmServerConfig

SCHEMA = Path(__file__).with_name("config") / "qtm.yaml"


class QtmPlugin(SimPlugin):
    name = "qtm"

    def __init__(self, **params):
        try:
            self.params = apply_profile(ParamSchema.from_yaml(SCHEMA).resolve(params, where="QtmPlugin: "),
                                        params)
        except ValueError as err:
            raise ParamError(f"QtmPlugin: {err}") from None
        self.config = QtmServerConfig.from_params(self.params)
        self.server: QtmServer | None = None
        self._sim = None

    def _poses(self) -> dict:
        out = {}
        for name in self.config.bodies:
            try:
                out[name] = self._sim.body_pose(name)
            except KeyError:
                out[name] = None
        return out

    def attach(self, sim) -> None:
        self._sim = sim
        if not self.config.bodies:
            self.config.bodies = tuple(sim.world.agents)
        self.server = QtmServer(self._poses, self.config)
        # frames the server's thread sends (sim.qtm.server, Threads: most go out from this thread,
        # within "qtm"): accounted apart (sim.timer: "qtm_send")
        self.server._deliver_queued = sim.timer.timed("qtm_send", self.server._deliver_queued,
                                                      clock=time.thread_time)
        self.server.start()

    def step(self, t_s: float, dt_s: float) -> None:
        self.server.advance_to(t_s)

    def close(self) -> None:
        if self.server is not None:
            self.server.stop()
            self.server = None
