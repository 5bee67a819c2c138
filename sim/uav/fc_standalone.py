"""Runs the simulated flight controller alone, stepping its model at wall-clock rate, with the
MAVLink links of PX4 SITL (FC 14580 ← → companion 14540, ground station 14550).

    /work/main/.venv/bin/python sim/uav/fc_standalone.py [--param NAME=VALUE ...] [--duration S]

Parameters are those of sim/uav/config/fc.yaml (values parsed as YAML). Prints one line
`ready onboard_port=P gcs_port=G` when listening. SIGINT/SIGTERM stop it cleanly.
"""
from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

import yaml

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from sar_common.params import ParamError  # noqa: E402
from sim.uav.fc import FlightController, configs_from_params, console_printer  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--param", "-p", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--duration", type=float, default=None,
                    help="sim seconds to run (default: until stopped)")
    args = ap.parse_args(argv)
    values = {}
    for item in args.param:
        name, sep, raw = item.partition("=")
        if not sep:
            print(f"fc_standalone: --param {item!r}: expected NAME=VALUE", file=sys.stderr)
            return 2
        values[name] = yaml.safe_load(raw) if raw != "" else ""
    try:
        vc, ec, p = configs_from_params(values)
    except ParamError as err:
        print(f"fc_standalone: bad parameters: {err}", file=sys.stderr)
        return 2
    try:
        fc = FlightController(vc, ec)
    except OSError as err:            # a port taken by another flight controller (PortInUseError)
        print(f"fc_standalone: {err}", file=sys.stderr)
        return 2
    fc.endpoint.console = console_printer("fc_standalone")
    signal.signal(signal.SIGINT, lambda *_: fc.stop())
    signal.signal(signal.SIGTERM, lambda *_: fc.stop())
    print(f"ready onboard_port={fc.endpoint.onboard_port} gcs_port={fc.endpoint.gcs_port()}", flush=True)
    try:
        fc.run_realtime(args.duration, rate=p["realtime_rate"], step_s=p["step_s"])
    finally:
        fc.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
