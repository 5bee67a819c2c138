"""`./sar mission`: the whole simulated mission, unattended, and its record; `./sar replay`,
`./sar snapshot`.

`./sar mission` starts the `mission` profile through the launcher (its own master on a free
port, logs in DIR/launch/), records the mission into a bag (DIR/mission.bag; the topics a
replay and the report need, no camera images), sends take-off and search through the mission's
terminal service, shows one progress line (state, persons found and rescued, sim time, real-time
factor) until the mission is complete, aborted or out of time, takes an rviz snapshot, stops
everything and writes the report (launch_py/report.py). Ctrl-C aborts the mission (the UAV is told
to land), closes the bag and still writes the report, with outcome aborted."""
from __future__ import annotations

import datetime as dt
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from launch_py.model import REPO
from launch_py.runner import CPP_BIN
from sar_common.procs import stop_group

RUNS = REPO / "runs"
VENV_PYTHON = REPO / ".venv" / "bin" / "python"
RVIZ_CONFIG = REPO / "launch_py" / "rviz" / "mission.rviz"
DEFAULT_RATE = 2.5  # sim seconds per wall second (docs/mission.md: how it was chosen)

# what a replay and the report need; camera images are left out (the trackers' estimates are in),
# and so is /clock: `rosbag play --clock` publishes it from the messages' times (a recorded one
# would be played beside it), and at 100 Hz it was a tenth of what the recorder wrote. Ground
# truth is the one message per sample of every body (/sim/ground_truth), not a topic per body.
RECORD_TOPICS = [
    "/tf", "/tf_static", "/rosout_agg",
    "/mission/.*", "/rover1/agent_state", "/uav1/agent_state", "/rover1/command", "/uav1/command",
    "/rover1/dp_state", "/uav1/dp_state", "/rover1/dp_detections", "/uav1/dp_detections",
    "/sim/ground_truth", "/sim/collisions", "/sim/rtf",
    "/rover1/scan", "/rover1/wheel_odom", "/rover1/imu", "/rover1/mocap/odom", "/uav1/mocap/visual_odometry",
    "/rover1/odometry/filtered", "/rover1/odometry/map", "/uav1/odom", "/uav1/fc_state",
    "/rover1/map", "/rover1/global_costmap/costmap", "/uav1/costmap",
    "/rover1/planner/plan", "/uav1/planner/plan", "/rover1/cmd_vel", "/rover1/motor_cmd", "/rover1/mode",
    "/rover1/navigation/status", "/rover1/explorer/status", "/rover1/explorer/complete",
    "/uav1/uav_trajectory_setpoint_pose",
]


def _stamp() -> str:
    return dt.datetime.now().strftime("%Y%m%d-%H%M%S")


def stop_proc(p: subprocess.Popen | None, sigint_s: float = 10.0, progress=None) -> None:
    """SIGINT, then SIGTERM, then SIGKILL to the process's own group (started with a new session),
    each waiting for the whole group (a launcher's nodes may still be closing)."""
    def escalated(sig, members):
        if progress is not None:
            progress.say(f"[mission] {' '.join(p.args[:2])} (pid {p.pid}; left: {members}) still running "
                         f"after {signal.Signals(sig).name}")
    stop_group(p, ((signal.SIGINT, sigint_s), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)), escalated)


class Progress:
    """One line, rewritten in place on a terminal; a line every `period_s` (or on a change) in a log."""

    def __init__(self, out=sys.stdout, period_s: float = 10.0):
        self.out, self.tty, self.period_s = out, out.isatty(), period_s
        self.last_text, self.last_t = "", 0.0

    def show(self, text: str, force: bool = False) -> None:
        now = time.monotonic()
        if self.tty:
            self.out.write("\r\x1b[2K" + text)
            self.out.flush()
        elif (force or now - self.last_t >= self.period_s
              or text.split("|")[0] != self.last_text.split("|")[0]):
            print(text, file=self.out, flush=True)
            self.last_t = now
        self.last_text = text

    def say(self, text: str) -> None:
        if self.tty and self.last_text:
            self.out.write("\n")
        print(text, file=self.out, flush=True)
        self.last_text = ""


class Monitor:
    """This process's view of the running mission (a rospy node of its own)."""

    def __init__(self):
        import rospy
        from sar_msgs.msg import MissionState
        from std_msgs.msg import Float64

        from launch_py.report import TERMINAL
        from sar_common.simclock import COARSE_CLOCK
        # the progress line's sim time needs no more than the coarse clock (sar_common/simclock.py)
        rospy.init_node("sar_mission_monitor", argv=["sar_mission_monitor", f"/clock:={COARSE_CLOCK}"],
                        anonymous=True, disable_signals=True, log_level=rospy.WARN)
        self.state = None
        self.rtf = None
        # wall time of the states the report's sim time runs between (the first after init, the
        # terminal one), so that its RTF divides the same interval's sim and wall seconds
        self.wall_start: float | None = None
        self.wall_end: float | None = None
        self._terminal = TERMINAL
        rospy.Subscriber("/mission/state", MissionState, self._on_state, queue_size=5)
        rospy.Subscriber("/sim/rtf", Float64, self._on_rtf, queue_size=5)

    def _on_state(self, msg):
        now = time.monotonic()
        if self.wall_start is None and msg.state != "init":
            self.wall_start = now
        if self.wall_end is None and msg.state in self._terminal:
            self.wall_end = now
        self.state = msg

    def wall_time_s(self) -> float | None:
        """Wall seconds from the first state after init to the terminal one, once both came."""
        if self.wall_start is None or self.wall_end is None:
            return None
        return self.wall_end - self.wall_start

    def _on_rtf(self, msg):
        self.rtf = msg.data

    @staticmethod
    def sim_time() -> float:
        import rospy
        return rospy.get_time()

    def line(self, wall_s: float, persons: int) -> str:
        s = self.state
        if s is None:
            return (f"state ?  | sim {self.sim_time():7.1f} s  wall {wall_s:6.1f} s  "
                    "waiting for /mission/state")
        agents = "  ".join(f"{a.name} {a.state}{'*' if a.busy else ''}" for a in s.agents)
        rtf = f"{self.rtf:4.2f}" if self.rtf is not None else "  ? "
        serving = f" ({s.current_color})" if s.current_color else ""
        return (f"state {s.state}{serving}  found {s.persons_found}  rescued {s.persons_rescued}/{persons} "
                f"| sim {self.sim_time():7.1f} s  wall {wall_s:6.1f} s  rtf {rtf}  {agents}")


def main(args) -> int:
    from launch_py.mission_cmd import call
    from launch_py.report import write_report
    from launch_py.runner import free_port
    from sim.world import WorldError, load_world

    try:
        world = load_world(args.world)
    except (WorldError, OSError) as err:
        print(f"sar mission: world {args.world}: {err}", file=sys.stderr)
        return 2
    if args.persons is None:   # the operator's count for this arena; the mission node is told it
        args.persons = len(world.persons)
        if args.persons == 0:
            print(f"sar mission: world {world.name} has no persons: nothing to rescue, so the mission "
                  f"could never complete (give --persons N to run it anyway)", file=sys.stderr)
            return 2
    if args.persons < 1:
        print(f"sar mission: --persons {args.persons}: at least 1", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else RUNS / f"mission-{_stamp()}"
    earlier = [n for n in ("report.json", "mission.bag", "mission.bag.active", "launch")
               if (out / n).exists()]
    if earlier:
        # a new mission there would resume the old one's saved state (launch/mission_state.json)
        # and overwrite its bag and report
        print(f"sar mission: {out} holds an earlier mission ({', '.join(earlier)}); give another --out "
              f"or remove it", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    shutil.copy(world.source, out / "world.yaml")
    rate = DEFAULT_RATE if args.rate is None else args.rate
    port = free_port()
    uri = f"http://127.0.0.1:{port}/"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(out / "launch" / "ros"))
    env.pop("ROS_HOSTNAME", None)
    os.environ.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1")
    os.environ.pop("ROS_HOSTNAME", None)
    progress = Progress()
    progress.say(f"[mission] world {world.name}, seed {args.seed}, rate {rate}, {args.persons} persons; "
                 f"output in {out}")

    stop = {"signal": None}

    def on_signal(signum, _frame):
        if stop["signal"] is None:
            stop["signal"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    launch_log = open(out / "launch.out", "wb")
    launcher = subprocess.Popen(
        [str(VENV_PYTHON), "-m", "launch_py.cli", "launch", args.profile, f"world:={args.world}", *args.arg,
         f"seed:={args.seed}", f"rate:={rate}", f"persons:={args.persons}", *_free_ports(args.profile),
         "--master-port", str(port),
         "--run-dir", str(out / "launch")],
        stdout=launch_log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env, cwd=REPO,
        start_new_session=True)
    recorder = None
    outcome, reason = "aborted", ""
    wall0 = time.monotonic()
    monitor = None
    try:
        outcome, reason, recorder, monitor = _run(args, out, env, uri, launcher, progress, stop, call,
                                                  Monitor, wall0)
    finally:
        wall_s = time.monotonic() - stop.get("takeoff_wall", wall0)
        if monitor is not None and monitor.wall_time_s() is not None:
            wall_s = monitor.wall_time_s()
        startup_s = stop.get("takeoff_wall", time.monotonic()) - wall0
        progress.say(f"[mission] {outcome}{': ' + reason if reason else ''}; stopping")
        if outcome != "complete" and monitor is not None and launcher.poll() is None:
            try:
                call("abort", uri, timeout_s=3.0)  # the UAV lands, the Rover stops
            except Exception:
                pass
        if monitor is not None and launcher.poll() is None and not args.no_snapshot:
            _snapshot_live(out / "rviz.png", env, progress, str(out / "world.yaml"))
        stop_proc(recorder, sigint_s=20.0, progress=progress)
        stop_proc(launcher, sigint_s=60.0, progress=progress)
        launch_log.close()
        if monitor is not None:
            import rospy
            rospy.signal_shutdown("mission over")
        for s, h in old.items():
            signal.signal(s, h)
    state_file = out / "launch" / "mission_state.json"
    bag = out / "mission.bag"
    if not bag.exists():
        _recover_bag(bag, env, progress)
    if bag.exists():
        report = write_report(bag, out, world, outcome=outcome, wall_time_s=wall_s, persons=args.persons,
                              extra={"world": world.name, "seed": args.seed, "rate": rate,
                                     "startup_wall_s": round(startup_s, 2),
                                     "reason": reason, "mission_state_file": str(state_file)})
        progress.say(f"[mission] report: {out / 'report.json'} (outcome {report['outcome']}, "
                     f"{report['persons_rescued']} rescued, sim {report['sim_time_s']} s, "
                     f"wall {report['wall_time_s']} s)")
    else:
        progress.say(f"[mission] no bag was recorded; see {out / 'launch.out'}")
    return 0 if outcome == "complete" else 1


def _recover_bag(bag: Path, env: dict, progress) -> None:
    """A recorder stopped before it closed its bag leaves BAG.active without an index: rosbag's
    own repair (`rosbag reindex`) rebuilds the index, and the bag gets its final name."""
    active = bag.with_name(bag.name + ".active")
    if not active.exists():
        return
    progress.say(f"[mission] the recorder left {active.name} unclosed: rosbag reindex")
    res = subprocess.run(["rosbag", "reindex", "-q", str(active)], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    if res.returncode != 0:
        progress.say(f"[mission] rosbag reindex failed: {res.stdout.strip()[-300:]}")
        return
    active.rename(bag)
    backup = bag.with_name(bag.name + ".orig.active")
    if backup.exists():
        backup.unlink()


def _free_ports(profile: str) -> list[str]:
    """Ports of the simulated QTM server and flight controller links that nothing else uses, so that
    a mission runs beside another simulator on the same host (the UAV's fcu_url follows)."""
    from launch_py.profiles_index import load_profile
    from launch_py.runner import free_port

    known = {a.name for a in load_profile(profile).args}
    ports: set[int] = set()
    while len(ports) < 5:
        ports.add(free_port())
    names = ("qtm_port", "fc_port", "offboard_port", "gcs_local_port", "gcs_port")
    chosen = dict(zip(names, sorted(ports), strict=True))
    out = [f"{n}:={p}" for n, p in chosen.items() if n in known]
    if "fcu_url" in known:
        out.append(f"fcu_url:=udp://:{chosen['offboard_port']}@127.0.0.1:{chosen['fc_port']}")
    return out


def _run(args, out, env, uri, launcher, progress, stop, call, monitor_cls, wall0):
    """Start-up, take-off, search and the wait for the end. Returns (outcome, reason, recorder,
    monitor)."""
    import rosgraph

    master = rosgraph.Master("/sar_mission", master_uri=uri)
    recorder = monitor = None
    last_launch = ""

    def launcher_line() -> str:
        try:
            lines = (out / "launch" / "launch.log").read_text(errors="replace").splitlines()
            return lines[-1].split("] ", 1)[-1] if lines else ""
        except OSError:
            return ""

    def alive() -> str:
        if stop["signal"] is not None:
            return f"{signal.Signals(stop['signal']).name} received"
        if launcher.poll() is not None:
            return f"the launch ended (exit code {launcher.returncode}; see {out / 'launch' / 'launch.log'})"
        return ""

    # the master, then the recorder, then the mission's service
    while not _up(master):
        if (why := alive()):
            return "aborted", why, recorder, monitor
        time.sleep(0.2)
    while not _has_param(master, "/use_sim_time"):
        if (why := alive()):
            return "aborted", why, recorder, monitor
        time.sleep(0.1)
    if not args.no_bag:
        regex = "|".join(f"^{t}$" for t in RECORD_TOPICS)
        argv = [str(CPP_BIN / "recorder"), "--lz4", "-O", str(out / "mission.bag"), "-e", regex,
                "__name:=mission_recorder"]
        with open(out / "recorder.log", "wb") as log:
            recorder = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                        env=env, start_new_session=True)
    monitor = monitor_cls()
    while True:
        if (why := alive()):
            return "aborted", why, recorder, monitor
        try:
            master.lookupService("/base/mission/command")
            break
        except Exception:
            pass
        line = launcher_line()
        if line != last_launch:
            progress.show(f"starting | {line}")
            last_launch = line
        time.sleep(0.3)
    stop["takeoff_wall"] = time.monotonic()
    progress.say(f"[mission] every node is up after {time.monotonic() - wall0:.1f} s: take-off")
    ok, msg, _ = call("takeoff", uri)
    if not ok:
        return "aborted", f"take-off refused: {msg}", recorder, monitor
    sim0 = monitor.sim_time()
    searching = False
    while True:
        if (why := alive()):
            return "aborted", why, recorder, monitor
        wall_s = time.monotonic() - wall0
        if not searching:
            ok, msg, _ = call("search", uri)
            if ok:
                searching = True
                progress.say("[mission] airborne: search")
        s = monitor.state
        if s is not None and s.state == "complete":
            progress.show(monitor.line(wall_s, args.persons), force=True)
            return "complete", "", recorder, monitor
        if s is not None and s.state == "aborted":
            return "aborted", "the mission was aborted", recorder, monitor
        if args.timeout and monitor.sim_time() - sim0 > args.timeout:
            return "timeout", f"not complete after {args.timeout:.0f} sim s", recorder, monitor
        progress.show(monitor.line(wall_s, args.persons))
        time.sleep(0.5)


def _up(master) -> bool:
    try:
        master.getPid()
        return True
    except Exception:
        return False


def _has_param(master, name) -> bool:
    try:
        return bool(master.hasParam(name))
    except Exception:
        return False


def start_master(env: dict) -> subprocess.Popen:
    """A rosmaster on a free port (set into env), waited for; stopped by the caller with stop_proc."""
    import rosgraph

    from launch_py.runner import free_port

    port = free_port()
    env.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}/", ROS_IP="127.0.0.1")
    env.pop("ROS_HOSTNAME", None)
    proc = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    master = rosgraph.Master("/sar_replay", master_uri=env["ROS_MASTER_URI"])
    deadline = time.monotonic() + 30
    while not _up(master):
        if time.monotonic() > deadline or proc.poll() is not None:
            stop_proc(proc)
            raise RuntimeError(f"the ROS master did not come up on port {port}")
        time.sleep(0.1)
    master.setParam("/use_sim_time", True)
    return proc


# rviz snapshot -----------------------------------------------------------------------------------
def _free_display() -> int:
    for n in range(90, 200):
        if not Path(f"/tmp/.X{n}-lock").exists() and not Path(f"/tmp/.X11-unix/X{n}").exists():
            return n
    raise RuntimeError("no free X display number")


def take_snapshot(png: Path, env: dict, settle_s: float = 8.0, size=(1280, 900), world: str = "",
                  attempts: int = 3) -> str:
    """`_snapshot_once`, again when rviz crashed (rviz 1.14 with Mesa's software GL under Xvfb
    dies now and then at start, "free(): invalid next size", SIGABRT). Returns "" or the reason
    the last attempt failed."""
    why = ""
    for _ in range(max(1, attempts)):
        why = _snapshot_once(png, env, settle_s, size, world)
        if not why.startswith("rviz exited with code -"):
            return why
    return why


def _snapshot_once(png: Path, env: dict, settle_s: float, size, world: str) -> str:
    """Starts Xvfb and rviz with the shipped config against the master in env (and the marker
    publisher, launch_py/rviz/markers.py), waits `settle_s`, grabs the screen into `png`. Returns ""
    or the reason it failed."""
    from PIL import ImageGrab

    n = _free_display()
    xvfb = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", f"{size[0]}x{size[1]}x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    rviz = None
    markers = subprocess.Popen([str(VENV_PYTHON), str(REPO / "launch_py" / "rviz" / "markers.py")]
                               + (["--world", world] if world else []), env=env, cwd=REPO,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 10
        while not Path(f"/tmp/.X11-unix/X{n}").exists():
            if time.monotonic() > deadline or xvfb.poll() is not None:
                return "Xvfb did not start"
            time.sleep(0.1)
        renv = dict(env, DISPLAY=f":{n}", LIBGL_ALWAYS_SOFTWARE="1", QT_X11_NO_MITSHM="1")
        log = open(png.with_suffix(".rviz.log"), "wb")
        rviz = subprocess.Popen(["rviz", "-d", str(RVIZ_CONFIG), "--fullscreen", "__name:=sar_snapshot_rviz"],
                                stdout=log, stderr=subprocess.STDOUT, env=renv, start_new_session=True)
        # rviz subscribes once its displays exist (past its splash screen); then let data arrive
        import rosgraph
        master = rosgraph.Master("/sar_snapshot", master_uri=env["ROS_MASTER_URI"])
        deadline = time.monotonic() + 120
        while not _subscribed(master, "/sar_snapshot_rviz", "/mission/markers"):
            if rviz.poll() is not None:
                return f"rviz exited with code {rviz.returncode} (see {log.name})"
            if time.monotonic() > deadline:
                return "rviz did not come up within 120 s"
            time.sleep(0.3)
        end = time.monotonic() + settle_s
        while time.monotonic() < end:
            if rviz.poll() is not None:
                return f"rviz exited with code {rviz.returncode} (see {log.name})"
            time.sleep(0.2)
        img = ImageGrab.grab(xdisplay=f":{n}")
        png.parent.mkdir(parents=True, exist_ok=True)
        img.save(png)
        return ""
    finally:
        stop_proc(rviz, sigint_s=3.0)
        stop_proc(markers, sigint_s=3.0)
        stop_proc(xvfb, sigint_s=3.0)


def _subscribed(master, node: str, topic: str) -> bool:
    try:
        _, subs, _ = master.getSystemState()
    except Exception:
        return False
    return any(t == topic and node in nodes for t, nodes in subs)


def _snapshot_live(png: Path, env: dict, progress, world: str) -> None:
    progress.say("[mission] rviz snapshot")
    try:
        why = take_snapshot(png, env, world=world)
    except Exception as err:  # a snapshot must never lose the mission's report
        why = str(err)
    if why:
        progress.say(f"[mission] no rviz snapshot: {why}")


def snapshot(args) -> int:
    """`./sar snapshot [--bag BAG] --out PNG`: against ROS_MASTER_URI, or a bag played on a master of
    its own."""

    png = Path(args.out)
    procs = []
    env = dict(os.environ)
    try:
        if args.bag:
            procs.append(start_master(env))
            procs.append(subprocess.Popen(["rosbag", "play", "--clock", "-q", "-r", "4", args.bag], env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                          start_new_session=True))
        world = ""
        if args.bag and (Path(args.bag).parent / "world.yaml").exists():
            world = str(Path(args.bag).parent / "world.yaml")
        why = take_snapshot(png, env, settle_s=12.0 if args.bag else 8.0, world=world)
    finally:
        for p in reversed(procs):
            stop_proc(p, sigint_s=5.0)
    if why:
        print(f"sar snapshot: {why}", file=sys.stderr)
        return 1
    print(f"[snapshot] {png}")
    return 0


def replay(args) -> int:
    """`./sar replay BAG [--rate R]`: rosbag play --clock on a master of its own (printed, for rviz or
    nodes to join) or the one in ROS_MASTER_URI with --join."""

    if not Path(args.bag).is_file():
        print(f"sar replay: no bag {args.bag}", file=sys.stderr)
        return 2
    env = dict(os.environ)
    master = None
    if not args.join:
        master = start_master(env)
    print(f"[replay] master {env['ROS_MASTER_URI']} (use_sim_time); playing {args.bag} at rate {args.rate}",
          flush=True)
    try:
        if args.join:
            subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=env, check=False)
        argv = ["rosbag", "play", "--clock", "-r", str(args.rate), args.bag]
        return subprocess.run(argv, env=env).returncode
    except KeyboardInterrupt:
        return 130
    finally:
        stop_proc(master, sigint_s=5.0)
