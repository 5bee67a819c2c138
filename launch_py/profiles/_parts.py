"""Node groups the profiles are made of. Each function returns the nodes of one part of the
system for the profile arguments `a`; profiles combine them."""
from __future__ import annotations

from pathlib import Path

import yaml

from launch_py.model import Arg, Node, ProfileError, service, topic

SIM_ARGS = [
    Arg("world", "visionen", "world name (sim/worlds/NAME.yaml) or path to a world file"),
    Arg("seed", -1, "seed of every noise and drift; -1 = the world's seed", type="int", min=-1),
    Arg("rate", 1.0, "sim seconds per wall second: 1 = real time, 0 = as fast as possible",
        type="float", min=0.0),
    Arg("qtm_port", 22223, "TCP port of the simulated Qualisys Track Manager (QTM RT protocol)",
        type="int", min=1, max=65535),
    Arg("uav", True, "simulate the UAV and its PX4-like flight controller (MAVLink)", type="bool"),
    Arg("fc_port", 14580, "UDP port the simulated flight controller listens on (PX4 SITL onboard)",
        type="int", min=1, max=65535),
    Arg("offboard_port", 14540, "UDP port the flight controller sends to (the companion computer)",
        type="int", min=1, max=65535),
    Arg("gcs_local_port", 18570, "UDP port the flight controller listens on for ground stations",
        type="int", min=1, max=65535),
    Arg("gcs_port", 14550, "UDP port ground stations listen on", type="int", min=1, max=65535),
    Arg("fc_signing_key", "", "MAVLink 2 signing key of the flight controller: 64 hex digits or a "
        "passphrase; empty = signing off"),
    Arg("fc_position_source", "vision", "position source of the flight controller: vision (external, from "
        "the companion) or gps (simulated on-board GPS)", choices=("vision", "gps")),
    Arg("fc_params", "", "further flight-controller parameters, NAME=VALUE[,NAME=VALUE...]: any PX4 "
        "parameter of sim/uav/px4_params.py (e.g. COM_OBL_RC_ACT=5) or any sim/uav/config/fc.yaml name"),
]

BASE_ARGS = [
    Arg("qtm_host", "127.0.0.1", "address of the QTM host: the simulator or a real Qualisys"),
    Arg("qtm_port", 22223, "QTM RT little-endian TCP port", type="int", min=1, max=65535),
]

ESTIMATION_ARGS = [
    Arg("localization_source", "mocap", "owner of the TF map -> rover1/odom: mocap (the state estimator's "
        "map EKF), slam (the SLAM node) or none (identity: map anchored at the odom origin)",
        choices=("mocap", "slam", "none")),
]

QTM_PLUGIN = "sim.qtm.plugin:QtmPlugin"
UAV_PLUGIN = "sim.uav.plugin:UavPlugin"


def fc_params(text: str) -> dict:
    """`NAME=VALUE,NAME=VALUE` → {NAME: value} (values read as YAML), names checked against the
    flight controller's schema and its PX4 parameter table."""
    from sar_common.params import ParamSchema
    from sim.uav.px4_params import TABLE
    schema = ParamSchema.from_yaml(Path(__file__).resolve().parents[2] / "sim" / "uav" / "config" / "fc.yaml")
    out = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        name, sep, raw = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ProfileError(f"argument fc_params: {item!r} is not NAME=VALUE")
        if name not in TABLE and name not in schema.specs:
            raise ProfileError(f"argument fc_params: {name} is neither a PX4 parameter of "
                               "sim/uav/px4_params.py nor a sim/uav/config/fc.yaml parameter")
        out[name] = yaml.safe_load(raw) if raw.strip() else ""
    return out


def sim_nodes(a) -> list[Node]:
    """The simulator: world, Rover, persons, sensors, /clock, the simulated QTM server and, with
    `uav`, the UAV with its flight controller behind MAVLink."""
    plugins = [QTM_PLUGIN]
    plugin_params = {QTM_PLUGIN: {"port": a.qtm_port}}
    if a.uav:
        plugins.append(UAV_PLUGIN)
        plugin_params[UAV_PLUGIN] = {"onboard_port": a.fc_port, "companion_port": a.offboard_port,
                                     "gcs_local_port": a.gcs_local_port, "gcs_port": a.gcs_port,
                                     "signing_key": a.fc_signing_key, "position_source": a.fc_position_source,
                                     **fc_params(a.fc_params)}
    return [
        Node("simulator", py="sim/sim_node.py", ns="/sim", machine="sim", schema="sim/config/sim.yaml",
             params={"world": a.world, "seed": a.seed, "rate": a.rate, "plugins": plugins,
                     "plugin_params": plugin_params},
             ready=[topic("/clock"), topic("/rover1/scan")], required=True, ready_timeout_s=60.0),
    ]


MOCAP_NODE = "qualisys_bridge"   # ready = motion capture flows to the agents' topics


def base_nodes(a, after: list[str] | None = None) -> list[Node]:
    """Base Station: the Qualisys bridge, which also routes the bodies to the agents (`split`: the
    work of qualisys_data_split in the bridge's process, without a 100 Hz hop between two; the
    splitter's own node remains for a frame topic from elsewhere, e.g. a bag)."""
    return [
        Node(MOCAP_NODE, py="py_nodes/qualisys_bridge_node.py", ns="/base", machine="base",
             schema="py_nodes/config/qualisys_bridge.yaml", after=list(after or []),
             params={"host": a.qtm_host, "port": a.qtm_port, "split": True},
             ready=[topic("/rover1/mocap/odom"), topic("/uav1/mocap/visual_odometry")],
             respawn=True, respawn_delay_s=2.0),
    ]


def tracker_node(agent: str, mode: str, machine: str, after: list[str] | None = None) -> Node:
    """The distressed-person tracker of one agent (C++ dp_tracker, TR §3)."""
    return Node("dp_tracker", cpp="dp_tracker", ns=f"/{agent}", machine=machine,
                schema="cpp_nodes/vision/config/dp_tracker.yaml", params={"mode": mode, "agent": agent},
                after=list(after or []), ready=[topic("dp_state")], respawn=True, respawn_delay_s=1.0)


def estimator_node(a, after: list[str] | None = None, params: dict | None = None) -> Node:
    """The Rover's state estimation (TR §5.2.2): odom EKF and, with localization_source mocap, the
    map EKF that owns map -> rover1/odom."""
    return Node("state_estimator", cpp="state_estimator", ns="/rover1", machine="rover",
                schema="cpp_nodes/estimation/config/state_estimator.yaml", after=list(after or []),
                params={"localization_source": a.localization_source, **(params or {})},
                ready=[topic("/rover1/odometry/filtered")], respawn=True, respawn_delay_s=1.0)


def slam_node(a, after: list[str] | None = None) -> Node:
    """The Rover's graph SLAM (TR §5.2): with localization_source slam it matches scans, closes loops
    and owns map -> rover1/odom; otherwise it only maps at the pose TF gives (/rover1/slam/map)."""
    return Node("slam", cpp="slam", ns="/rover1", machine="rover", schema="cpp_nodes/slam/config/slam.yaml",
                params={"localization_source": a.localization_source}, after=list(after or []),
                respawn=True, respawn_delay_s=1.0)


MAPPING_ARGS = [
    Arg("keepout_map", "", "map_server YAML of no-go zones for the costmaps (sim/world.py write_no_fly_map "
        "writes a world's no-fly zones as one); empty = none"),
]


def mapping_nodes(a, after: list[str] | None = None) -> list[Node]:
    """The Rover's mapping (TR §5.2): the mapper (LaserScan + TF → OctoMap → /rover1/map) and the
    global (whole map, 10 cm) and local (4 m rolling window, 2.5 cm) costmaps (TR §5.2.3), with
    `keepout_map` as their keep-out layer when set."""
    keepout = {"keepout_map": a.keepout_map} if getattr(a, "keepout_map", "") else {}
    schema = "cpp_nodes/mapping/config/costmap.yaml"
    return [
        Node("mapper", cpp="mapper", ns="/rover1", machine="rover",
             schema="cpp_nodes/mapping/config/mapper.yaml", after=list(after or []),
             ready=[topic("/rover1/map")], respawn=True, respawn_delay_s=1.0),
        Node("global_costmap", cpp="costmap", ns="/rover1", machine="rover", schema=schema, after=["mapper"],
             params={"kind": "global", "resolution_m": 0.1, "publish_rate_hz": 1.0, **keepout},
             ready=[topic("/rover1/global_costmap/costmap")], respawn=True, respawn_delay_s=1.0),
        Node("local_costmap", cpp="costmap", ns="/rover1", machine="rover", schema=schema, after=["mapper"],
             params={"kind": "local", "resolution_m": 0.025, "window_size_m": 4.0, "publish_rate_hz": 5.0,
                     **keepout},
             ready=[topic("/rover1/local_costmap/costmap")], respawn=True, respawn_delay_s=1.0),
    ]


NAVIGATION_ARGS = [
    Arg("rc_receiver", False, "the Rover has an RC receiver: its mode switch chooses manual/autonomous and "
        "losing it stops the Rover (true on the real Rover and for ./sar teleop; the simulated unattended "
        "mission has none: always autonomous)", type="bool"),
]


def navigation_nodes(a, after: list[str] | None = None) -> list[Node]:
    """The Rover's navigation (TR §5.3, §5.6): the navigator (move_base action, path following,
    recoveries → /rover1/cmd_vel) and the mode mux (the only writer of /rover1/motor_cmd: cmd_vel
    through the motor controller's PIDs, or RC in manual mode)."""
    return [
        Node("mode_mux", py="py_nodes/mode_mux_node.py", ns="/rover1", machine="rover",
             schema="py_nodes/config/mode_mux.yaml", after=list(after or []),
             params={"rc_receiver": bool(getattr(a, "rc_receiver", False))},
             ready=[topic("/rover1/mode")], respawn=True, respawn_delay_s=0.5),
        Node("rover_navigator", py="py_nodes/rover_navigator_node.py", ns="/rover1", machine="rover",
             schema="py_nodes/config/rover_navigator.yaml", after=["mode_mux", *(after or [])],
             ready=[topic("/rover1/navigation/status")], respawn=True, respawn_delay_s=1.0),
    ]


MISSION_ARGS = [
    Arg("persons", 2, "distressed persons to rescue before the mission is complete (a mission parameter)",
        type="int", min=1),
    Arg("reacquire_timeout_s", 60.0, "how long the Rover searches a lost person's last known area before "
        "the mission returns to search [s]", type="float", min=0.0),
]


def mission_nodes(a, after: list[str] | None = None) -> list[Node]:
    """The Base Station's mission state machine (TR §4.1): /base/mission, /mission/state."""
    return [
        Node("mission", py="py_nodes/mission_node.py", ns="/base", machine="base",
             schema="py_nodes/config/mission.yaml", after=list(after or []),
             params={"persons": a.persons, "reacquire_timeout_s": a.reacquire_timeout_s},
             ready=[topic("/mission/state")], respawn=True, respawn_delay_s=1.0),
    ]


UAV_NAV_ARGS = [
    Arg("world", "visionen", "world name (sim/worlds/NAME.yaml) or path to a world file: its no-fly zones "
        "and supply point stand for the operator's no-fly map and supply point"),
    Arg("no_fly_map", "", "map_server YAML of the UAV's no-fly zones (TR 6.7.2); empty = the world's, "
        "written by sim/world.py write_no_fly_map under runs/maps/"),
]


def no_fly_map_file(a) -> str:
    """The UAV's no-fly map: `no_fly_map` if given, else the world's zones written as a map_server
    map (once per world content, under runs/maps/<world>-<hash>/; the files are replaced
    atomically, so concurrent launches of one world read whole files)."""
    import hashlib
    import os
    import tempfile

    from sim.world import load_world, resolve_world_path, write_no_fly_map

    if getattr(a, "no_fly_map", ""):
        return str(Path(a.no_fly_map).resolve())
    path = resolve_world_path(a.world)
    digest = hashlib.sha1(path.read_bytes()).hexdigest()[:10]
    out = Path(__file__).resolve().parents[2] / "runs" / "maps" / f"{path.stem}-{digest}"
    yml = out / "no_fly.yaml"
    if not yml.exists():
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=out) as tmp:
            write_no_fly_map(load_world(path), tmp)
            for name in ("no_fly.png", "no_fly.yaml"):   # the image first: the YAML names it
                os.replace(Path(tmp) / name, out / name)
    return str(yml)


def uav_navigation_nodes(a, after: list[str] | None = None) -> list[Node]:
    """The UAV's navigation (TR §6.6–6.10): its costmap (no-fly map + walls, inflated), the grid
    planner on it (A*, TR 6.7) and the UAV agent (pure pursuit, search, tracking, supplies,
    landing, the Base Station's commands)."""
    from sim.world import load_world

    no_fly = no_fly_map_file(a)
    supply = load_world(a.world).supply_point if not getattr(a, "no_fly_map", "") else None
    return [
        Node("uav_costmap", py="py_nodes/uav_costmap_node.py", ns="/uav1", machine="uav",
             schema="py_nodes/config/uav_costmap.yaml", after=list(after or []),
             params={"no_fly_map": no_fly}, ready=[topic("/uav1/costmap")], respawn=True,
             respawn_delay_s=1.0),
        Node("planner", cpp="planner", ns="/uav1", machine="uav",
             schema="cpp_nodes/planning/config/planner.yaml", after=["uav_costmap"],
             params={"costmap_topic": "/uav1/costmap", "planner": "astar", "base_frame": "uav1/base_link",
                     "inscribed_radius_m": 0.35, "goal_tolerance_m": 1.0},
             ready=[topic("/uav1/planner/plan")], respawn=True, respawn_delay_s=1.0),
        Node("uav_agent", py="py_nodes/uav_agent_node.py", ns="/uav1", machine="uav",
             schema="py_nodes/config/uav_agent.yaml", after=["uav_costmap", *(after or [])],
             params={"no_fly_map": no_fly, "supply_point": list(supply) if supply else []},
             ready=[topic("/uav1/agent_state")], respawn=True, respawn_delay_s=1.0),
    ]


UAV_OFFBOARD_ARGS = [
    Arg("fcu_url", "udp://:14540@127.0.0.1:14580", "the UAV's flight controller link, MAVROS' fcu_url: "
        "udp://:BIND@HOST:PORT (the simulator's FC and PX4 SITL: udp://:14540@127.0.0.1:14580), "
        "tcp://HOST:PORT, /dev/ttyACM0:921600 (a Pixhawk); left at this default in a profile with the "
        "simulator, the simulated FC's fc_port and offboard_port"),
    Arg("offboard_params", "", "further uav_offboard parameters, NAME=VALUE[,NAME=VALUE...] "
        "(py_nodes/config/uav_offboard.yaml, e.g. degraded_action=hold)"),
]


def offboard_node(a, after: list[str] | None = None) -> Node:
    """The UAV's offboard control (TR §6.3–6.5, §6.9): MAVLink to the flight controller at `fcu_url`,
    setpoints, mocap forwarding and health, take-off/land/supply-signal services. It gets the
    operator's no-fly map (`no_fly_map`, else the world's zones written as one by no_fly_map_file)
    whose extent is the arena; nothing else of the world."""
    from sar_common.params import ParamSchema

    schema = "py_nodes/config/uav_offboard.yaml"
    extra = {}
    known = ParamSchema.from_yaml(Path(__file__).resolve().parents[2] / schema).specs
    for item in filter(None, (part.strip() for part in getattr(a, "offboard_params", "").split(","))):
        name, sep, raw = item.partition("=")
        if not sep or name.strip() not in known:
            raise ProfileError(f"argument offboard_params: {item!r} is not NAME=VALUE of {schema}")
        extra[name.strip()] = yaml.safe_load(raw)
    url = a.fcu_url
    if url == UAV_OFFBOARD_ARGS[0].default and hasattr(a, "fc_port") and hasattr(a, "offboard_port"):
        url = f"udp://:{a.offboard_port}@127.0.0.1:{a.fc_port}"   # with the simulator: its FC's ports
    return Node("uav_offboard", py="py_nodes/uav_offboard_node.py", ns="/uav1", machine="uav", schema=schema,
                after=list(after or []),
                params={"fcu_url": url, "no_fly_map": no_fly_map_file(a), **extra},
                ready=[topic("/uav1/fc_state"), service("/uav1/offboard/takeoff")], respawn=True,
                respawn_delay_s=1.0)


def exploration_nodes(a, after: list[str] | None = None, explorer_params: dict | None = None,
                      agent_params: dict | None = None) -> list[Node]:
    """The Rover's explorer (TR §5.4, §8.2: frontiers, then the camera sweep; ~start/~stop) and its
    agent (TR §4.1.1: /rover1/command → map_area, track, drive_to_dp, idle; /rover1/agent_state),
    both move_base clients of the navigator."""
    return [
        Node("explorer", py="py_nodes/explorer_node.py", ns="/rover1", machine="rover",
             schema="py_nodes/config/explorer.yaml", after=list(after or []),
             params=dict(explorer_params or {}),
             ready=[service("/rover1/explorer/start"), topic("/rover1/explorer/status")],
             respawn=True, respawn_delay_s=1.0),
        Node("rover_agent", py="py_nodes/rover_agent_node.py", ns="/rover1", machine="rover",
             schema="py_nodes/config/rover_agent.yaml", after=["explorer"], params=dict(agent_params or {}),
             ready=[topic("/rover1/agent_state")], respawn=True, respawn_delay_s=1.0),
    ]


def planner_node(agent: str, machine: str, params: dict | None = None,
                 after: list[str] | None = None) -> Node:
    """The path planner of one agent (C++ `planner`, cpp_nodes/planning): service
    /<agent>/planner/make_plan (sar_msgs/PlanPath) on its costmap, the latest plan on
    /<agent>/planner/plan. The Rover's plans with OMPL on its global costmap (TR §5.3.1, the schema's
    defaults); the UAV's passes e.g. {"planner": "astar", "costmap_topic": "/uav1/costmap"} (TR §6.7)."""
    return Node("planner", cpp="planner", ns=f"/{agent}", machine=machine,
                schema="cpp_nodes/planning/config/planner.yaml", params=dict(params or {}),
                after=list(after or []), respawn=True, respawn_delay_s=1.0)
