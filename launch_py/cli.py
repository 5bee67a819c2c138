"""`./sar COMMAND …`: the user's entry point (the `sar` script runs this with the venv's python,
after set-up, inside the catkin workspace's environment)."""
from __future__ import annotations

import argparse
import datetime as dt
import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

from launch_py.model import REPO, ProfileError

RUNS = REPO / "runs"


def _stamp() -> str:
    return dt.datetime.now().strftime("%Y%m%d-%H%M%S")


# launch ------------------------------------------------------------------------------------------
def cmd_launch(args: argparse.Namespace) -> int:
    from launch_py.profiles_index import available, load_profile
    from launch_py.runner import Runner

    if args.list:
        for name in available():
            try:
                doc = load_profile(name).doc
            except Exception as err:  # a broken profile is listed with its error
                doc = f"(cannot load: {err})"
            print(f"{name:<14} {doc}")
        return 0
    if not args.profile:
        print("sar launch: give a PROFILE (or --list)", file=sys.stderr)
        return 2
    try:
        profile = load_profile(args.profile)
        pargs = profile.parse_args(args.overrides)
        nodes = profile.nodes(pargs)
    except ProfileError as err:
        print(f"sar launch: {err}", file=sys.stderr)
        return 2
    run_dir = Path(args.run_dir) if args.run_dir else RUNS / "launch" / f"{profile.name}-{_stamp()}"
    params = dict(profile.global_params)
    if profile.use_sim_time:
        params["/use_sim_time"] = True
    join = (args.join or args.machine is not None) and not args.master_port
    master_uri = os.environ.get("ROS_MASTER_URI") if join else None
    if join and not master_uri:
        print("sar launch: --join/--machine need ROS_MASTER_URI (the master's host)", file=sys.stderr)
        return 2
    try:
        runner = Runner(nodes, run_dir, machine=args.machine, master_uri=master_uri,
                        master_port=args.master_port, global_params=params)
    except ProfileError as err:
        print(f"sar launch: {err}", file=sys.stderr)
        return 2
    print(f"[launch] profile {profile.name}; logs in {run_dir}", flush=True)
    return runner.run()


# test --------------------------------------------------------------------------------------------
def build_gtests() -> int:
    """Builds the C++ unit tests (catkin's `tests` target)."""
    import fcntl

    log = RUNS / "setup" / "gtests_build.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    print("[test] building the C++ unit tests", flush=True)
    with open(log, "w") as f, open("/tmp/sar-build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        rc = subprocess.run(["make", "-C", str(REPO / "catkin_ws" / "build"), "-j2", "tests"],
                            stdout=f, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        tail = log.read_text(errors="replace").splitlines()[-20:]
        print("[test] building the C++ unit tests failed:\n  " + "\n  ".join(tail), file=sys.stderr)
    return rc


def cmd_test(args: argparse.Namespace) -> int:
    if build_gtests() != 0:
        return 1
    suites = [REPO / "tests" / s for s in ("lint", "cpp", "unit", "integration")]
    paths = [str(p) for p in suites if p.exists()] if not args.paths else args.paths
    # the 25 slowest tests in the summary: where the suite's time goes, in every run and in CI's log
    cmd = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-ra", "--durations=25",
           *paths, *args.pytest_args]
    if args.k:
        cmd += ["-k", args.k]
    if args.x:
        cmd.append("-x")
    print(f"[test] {' '.join(cmd[2:])}", flush=True)
    return subprocess.run(cmd, cwd=REPO).returncode


# bench -------------------------------------------------------------------------------------------
def cmd_bench(args: argparse.Namespace) -> int:
    benches = {}  # name -> module, for every tests/bench/*.py that defines run()
    for path in sorted((REPO / "tests" / "bench").glob("*.py")):
        if not path.name.startswith("_"):
            mod = importlib.import_module(f"tests.bench.{path.stem}")
            if callable(getattr(mod, "run", None)):
                benches[path.stem] = mod
    if args.list or not args.name:
        for name, mod in benches.items():
            print(f"{name:<12} {(mod.__doc__ or '').strip().splitlines()[0] if mod.__doc__ else ''}")
        if not args.list:
            print("sar bench: give a benchmark NAME (one of the above)", file=sys.stderr)
        return 0 if args.list else 2
    if args.name not in benches:
        print(f"sar bench: no benchmark {args.name!r}; benchmarks: {', '.join(benches) or 'none'}",
              file=sys.stderr)
        return 2
    result = benches[args.name].run()
    out = Path(args.out) if args.out else RUNS / "bench" / f"{args.name}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(result, indent=2, sort_keys=True)
    out.write_text(text + "\n")
    print(text)
    print(f"[bench] written to {out}", file=sys.stderr)
    return 0


# world -------------------------------------------------------------------------------------------
def cmd_world(args: argparse.Namespace) -> int:
    try:
        from sim.world import WorldError, load_world
    except ImportError as err:
        print(f"sar world: the simulator's world module is not available: {err}", file=sys.stderr)
        return 1
    try:
        world = load_world(args.file)
    except WorldError as err:
        print(f"{args.file}: invalid world: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        print(f"{args.file}: {err}", file=sys.stderr)
        return 1
    print(f"{args.file}: valid world" + (f" ({world.summary()})" if hasattr(world, "summary") else ""))
    return 0


# map ---------------------------------------------------------------------------------------------
def cmd_map(args: argparse.Namespace) -> int:
    exe = REPO / "catkin_ws" / "devel" / "lib" / "sar" / "slam_offline"
    if not exe.exists():
        print(f"sar map: {exe} is not built (run ./sar setup)", file=sys.stderr)
        return 1
    if not Path(args.bag).is_file():
        print(f"sar map: no bag {args.bag}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else RUNS / "map" / f"{Path(args.bag).stem}-{_stamp()}"
    cmd = [str(exe), args.bag, "--out", str(out)]
    if args.scan:
        cmd += ["--scan", args.scan]
    if args.odom:
        cmd += ["--odom", args.odom]
    for kv in args.param:
        cmd += ["--param", kv]
    return subprocess.run(cmd).returncode


# docs --------------------------------------------------------------------------------------------
def cmd_docs(args: argparse.Namespace) -> int:
    from launch_py.docs_gen import update_readme

    changed = update_readme()
    print("README.md parameter tables " + ("updated" if changed else "already current"))
    return 0


# teleop ------------------------------------------------------------------------------------------
def cmd_teleop(args: argparse.Namespace) -> int:
    from launch_py.teleop import main as teleop_main

    return teleop_main(args.agent)


# mission -----------------------------------------------------------------------------------------
def cmd_cmd(args: argparse.Namespace) -> int:
    from launch_py.mission_cmd import main as mission_cmd

    return mission_cmd(args.mission_command)


def cmd_mission(args: argparse.Namespace) -> int:
    from launch_py.mission import main as mission_main

    return mission_main(args)


def cmd_replay(args: argparse.Namespace) -> int:
    from launch_py.mission import replay

    return replay(args)


def cmd_report(args: argparse.Namespace) -> int:
    from launch_py.report import main as report_main

    return report_main(args)


def cmd_snapshot(args: argparse.Namespace) -> int:
    from launch_py.mission import snapshot

    return snapshot(args)


def add_mission_parsers(sub) -> None:
    p = sub.add_parser("cmd", help="send a command to the running mission (takeoff, search, abort, status)",
                       description=(
                           "Send a terminal command (TR §4.1) to the mission state machine through "
                           "/base/mission/command of the master in ROS_MASTER_URI. Exit 0 accepted, 1 "
                           "refused (with the reason), 3 no mission runs."))
    p.add_argument("mission_command", choices=("takeoff", "search", "abort", "status"))
    p.set_defaults(func=cmd_cmd)
    p = sub.add_parser("mission", help="the whole simulated mission, unattended; report in DIR",
                       description=(
                           "Launch the simulator, Base Station, Rover, UAV and mission, send take-off and "
                           "search, show progress, record mission.bag and write report.json and plots into "
                           "DIR. Exit 0 only if the mission completes."))
    p.add_argument("--world", default="visionen", help="world name or file (default visionen)")
    p.add_argument("--seed", type=int, default=-1, help="seed of every noise; -1 = the world's")
    p.add_argument("--rate", type=float, default=None, help="sim seconds per wall second (0 = as fast as "
                   "possible; default the mission profile's)")
    p.add_argument("--out", metavar="DIR", help="output folder (default runs/mission-DATE-TIME)")
    p.add_argument("--timeout", type=float, default=900.0, help="give up after this many sim seconds")
    p.add_argument("--persons", type=int, default=None,
                   help="persons to rescue (a mission parameter the operator gives; default: as many as the "
                        "simulated world has)")
    p.add_argument("--no-bag", action="store_true", help="do not record mission.bag")
    p.add_argument("--no-snapshot", action="store_true", help="do not take the rviz snapshot (rviz.png)")
    p.add_argument("--profile", default="mission", help="launch profile (name or .py file) with the "
                   "mission's nodes; default mission")
    p.add_argument("--arg", action="append", default=[], metavar="NAME:=VALUE",
                   help="a further argument of the profile (repeatable), e.g. localization_source:=slam")
    p.set_defaults(func=cmd_mission)
    p = sub.add_parser("replay", help="play a bag on its own clock", description=(
        "Play BAG with its /clock (rosbag play --clock) on a master of its own or ROS_MASTER_URI "
        "with --join, for rviz or nodes run against it."))
    p.add_argument("bag")
    p.add_argument("--rate", type=float, default=1.0)
    p.add_argument("--join", action="store_true", help="use the master in ROS_MASTER_URI")
    p.set_defaults(func=cmd_replay)
    p = sub.add_parser("report", help="report.json and plots from a mission bag alone")
    p.add_argument("bag")
    p.add_argument("--out", metavar="DIR", required=True)
    p.add_argument("--world", default="", help="world for the map's precision/recall (default: the "
                   "world recorded in the bag)")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("snapshot", help="an rviz snapshot (PNG) under Xvfb")
    p.add_argument("--bag", help="play this bag for the snapshot (default: the running master)")
    p.add_argument("--out", metavar="PNG", required=True)
    p.set_defaults(func=cmd_snapshot)


# main --------------------------------------------------------------------------------------------
def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="sar", description=(
        "sar: a Rover and a UAV search an arena for distressed persons and deliver supplies. "
        "Every command first installs or builds whatever is missing (see `sar setup --help`)."))
    sub = ap.add_subparsers(dest="command", metavar="COMMAND")

    sub.add_parser("setup", help="install Debian packages, the venv and build the workspace (idempotent)")

    p = sub.add_parser("launch", help="run a launch profile", description=(
        "Run a launch profile: start a master (or join ROS_MASTER_URI), start the nodes in dependency "
        "order once what they depend on is ready, keep a log per node, respawn, and stop everything "
        "on Ctrl-C."))
    p.add_argument("profile", nargs="?", help="profile name (see --list) or path to a profile .py")
    p.add_argument("overrides", nargs="*", metavar="name:=value", help="profile arguments")
    p.add_argument("--list", action="store_true", help="list the profiles, one line each")
    p.add_argument("--machine", help="run only the nodes of this machine (base, rover, uav, …) and join "
                   "the master in ROS_MASTER_URI (unless --master-port starts one here)")
    p.add_argument("--run-dir", help="folder for the logs (default runs/launch/PROFILE-TIME)")
    p.add_argument("--master-port", type=int, help="start a master on this port (ignores ROS_MASTER_URI)")
    p.add_argument("--join", action="store_true", help="join the master in ROS_MASTER_URI instead of "
                   "starting one on a free port")
    p.set_defaults(func=cmd_launch)

    p = sub.add_parser("test", help="run the whole test suite", description=(
        "Run the whole test suite in order: lint (ruff, clang-format), C++ unit tests (gtest), Python "
        "unit tests, integration tests with their own masters. Ends with pytest's summary line; "
        "non-zero on any failure."))
    p.add_argument("paths", nargs="*", help="only these test files or folders")
    p.add_argument("-k", help="only tests matching this pytest expression")
    p.add_argument("-x", action="store_true", help="stop at the first failure")
    p.add_argument("--pytest-args", dest="pytest_args", nargs=argparse.REMAINDER, default=[],
                   help="further arguments for pytest")
    p.set_defaults(func=cmd_test)

    p = sub.add_parser("bench", help="run a benchmark, JSON out", description=(
        "Run benchmark NAME; write one JSON object to FILE (default runs/bench/NAME.json) and print it."))
    p.add_argument("name", nargs="?")
    p.add_argument("--out", help="output file")
    p.add_argument("--list", action="store_true", help="list the benchmarks")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("world", help="world files: check", description="World file tools.")
    wsub = p.add_subparsers(dest="world_command", metavar="SUBCOMMAND", required=True)
    pc = wsub.add_parser("check", help="validate a world file; non-zero with the field and reason if bad")
    pc.add_argument("file")
    pc.set_defaults(func=cmd_world)
    p = sub.add_parser("map", help="SLAM on a recorded bag: map, trajectory, graph", description=(
        "Run the SLAM (cpp_nodes/slam, docs/slam.md) on a bag as fast as it goes, with a progress bar. "
        "Frames come from the bag (the scan's frame_id, the odometry's frames, /tf_static). Writes "
        "map.png + map.yaml (map_server format), trajectory.txt (stamp x y yaw of the base in the map "
        "frame, one line per scan) and graph.png into DIR; prints a JSON summary."))
    p.add_argument("bag")
    p.add_argument("--scan", help="sensor_msgs/LaserScan topic (default: the bag's LaserScan topic)")
    p.add_argument("--odom", help="nav_msgs/Odometry topic (default: the bag's Odometry topic; none: "
                   "scan matching alone)")
    p.add_argument("--out", metavar="DIR", help="output folder (default runs/map/BAG-TIME)")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a SLAM parameter of cpp_nodes/slam/config/slam.yaml (repeatable)")
    p.set_defaults(func=cmd_map)
    p = sub.add_parser("docs", help="regenerate the README's parameter tables from the schemas")
    p.set_defaults(func=cmd_docs)
    p = sub.add_parser("teleop", help="drive a Rover from the keyboard as an RC transmitter", description=(
        "The keyboard as a simulated RC transmitter: sar_msgs/RcInput on /AGENT/rc_in at 20 Hz against the "
        "master of ROS_MASTER_URI (simulator or the real Rover; its mode mux needs rc_receiver:=true). "
        "Keys: w/s or up/down throttle, a/d or left/right steering (steps of 0.1), space stop, m toggles the "
        "mode switch (manual/autonomous), q quits. Needs an interactive terminal."))
    p.add_argument("agent", help="the Rover's namespace, e.g. rover1")
    p.set_defaults(func=cmd_teleop)
    add_mission_parsers(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = parser()
    args = ap.parse_args(argv)
    if not getattr(args, "func", None):
        ap.print_help()
        return 0 if args.command is None else 2
    try:
        return args.func(args)
    except BrokenPipeError:
        # the reader went away (`./sar launch --list | head`): no traceback, and nothing more to
        # write at exit either
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
