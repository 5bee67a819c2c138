"""The mode mux on the simulator (tests/support/profiles/mode_mux_sim.py, an RC receiver fitted):
manual mode drives from RC input, the mode switch takes effect within 0.2 s, RC loss stops the
Rover, and the mux is the only publisher of /rover1/motor_cmd. The probe (tests/support/rc_probe.py)
plays the transmitter and an autonomy publishing cmd_vel (0, 0.6) throughout, and measures the
Rover's ground truth."""
import json
import math

from tests.support.launch import LaunchProc
from tests.support.procs import REPO, VENV_PYTHON, RosMaster, free_port

PROFILE = REPO / "tests" / "support" / "profiles" / "mode_mux_sim.py"


def _truth_at(rec, t):
    return min(rec["truth"], key=lambda s: abs(s[0] - t))


def test_manual_and_autonomous_modes_and_rc_loss(tmp_path):
    lp = LaunchProc(tmp_path, str(PROFILE), "world:=empty", "rate:=1", f"qtm_port:={free_port()}")
    clients = RosMaster(tmp_path / "clients")
    try:
        clients.uri = lp.wait_output(r"master up at (\S+) ", 60).group(1)
        lp.wait_output(r"/rover1/mode_mux ready", 120)
        probe = clients.start_python("probe", REPO / "tests" / "support" / "rc_probe.py",
                                     str(tmp_path / "rc.json"))
        assert probe.wait(timeout=90) == 0, clients.procs.log("probe")
        publishers = dict(clients.master().getSystemState()[0])
    finally:
        clients.procs.stop_all()
        left = lp.close()
    assert left == [], f"processes left running: {left}"
    assert publishers["/rover1/motor_cmd"] == ["/rover1/mode_mux"]
    rec = json.loads((tmp_path / "rc.json").read_text())
    ph = rec["phases"]

    def motor(name, skip_s=0.3):
        a, b = ph[name]
        return [m for m in rec["motor"] if a + skip_s <= m[0] <= b]

    def moved(name):
        """Mean speed and yaw rate [per s of sim time: on a loaded machine the simulator runs slower
        than the probe's wall-clock phases]."""
        a, b = ph[name]
        ta, tb = _truth_at(rec, a + 0.3), _truth_at(rec, b)
        dt = tb[4] - ta[4]
        return (math.hypot(tb[1] - ta[1], tb[2] - ta[2]) / dt,
                abs(math.atan2(math.sin(tb[3] - ta[3]), math.cos(tb[3] - ta[3]))) / dt)

    # manual: the sticks (throttle 0.7) drive both tracks; the autonomy's cmd_vel is ignored
    manual = motor("manual")
    assert manual and all(abs(m[1] - 0.7) < 1e-3 and abs(m[2] - 0.7) < 1e-3 for m in manual)
    speed, rate = moved("manual")
    print(f"manual: {speed:.3f} m/s forward, {rate:.3f} rad/s")
    assert speed > 0.15 and rate < 0.05  # 0.7 on both tracks: ~0.26 m/s straight
    # the switch to autonomous takes effect within 0.2 s: tracks opposite (turning in place)
    a = ph["auto"][0]
    first = next(m for m in rec["motor"] if m[0] >= a and m[1] < -0.1 and m[2] > 0.1)
    mode_auto = next(t for t, m in rec["mode"] if m == "autonomous")
    print(f"switch to autonomous: motor_cmd after {first[0] - a:.3f} s, "
          f"/rover1/mode after {mode_auto - a:.3f} s")
    assert first[0] - a <= 0.2 and 0 <= mode_auto - a <= 0.2
    speed, rate = moved("auto")
    print(f"autonomous, cmd_vel (0, 0.6): {speed:.3f} m/s, {rate:.3f} rad/s")
    assert 0.4 < rate < 0.8 and speed < 0.05  # in place (the yaw-rate PID on the measured rate)
    # and back to manual within 0.2 s
    b = ph["manual2"][0]
    first = next(m for m in rec["motor"] if m[0] >= b and abs(m[1] - 0.5) < 1e-3 and abs(m[2] - 0.5) < 1e-3)
    assert first[0] - b <= 0.2
    # RC lost: stopped within the 0.5 s timeout (+ 0.2 s), and stays stopped
    c = ph["lost"][0]
    stop = next(m for m in rec["motor"] if m[0] >= c and m[1] == 0.0 and m[2] == 0.0)
    print(f"RC lost: stopped {stop[0] - c:.3f} s after the last RC message")
    assert stop[0] - c <= 0.7
    assert all(m[1] == 0.0 and m[2] == 0.0 for m in rec["motor"] if m[0] >= stop[0])


def test_teleop_is_an_rc_transmitter_on_a_terminal(ros_master, tmp_path):
    """`./sar teleop rover1` in a pseudo-terminal: key presses become RcInput at ~20 Hz; without a
    terminal it refuses with a clear error."""
    import os
    import subprocess
    import threading
    import time

    from tests.support.procs import capture, stop_process

    env = ros_master.env()
    cli = [str(VENV_PYTHON), "-m", "launch_py.cli", "teleop", "rover1"]  # what ./sar teleop runs
    off = subprocess.run(cli, stdin=subprocess.DEVNULL, env=env, cwd=REPO,
                         capture_output=True, text=True, timeout=60)
    assert off.returncode == 2 and "not a terminal" in off.stderr
    master_fd, slave_fd = os.openpty()
    proc = subprocess.Popen(cli, stdin=slave_fd, stdout=slave_fd,
                            stderr=slave_fd, env=env, cwd=REPO, start_new_session=True)
    os.close(slave_fd)
    got, screen = {}, []

    def drain():  # the terminal's output (the status line): read it, or teleop blocks on a full pty
        while True:
            try:
                data = os.read(master_fd, 4096)
            except OSError:
                return
            if not data:
                return
            screen.append(data.decode(errors="replace"))
    threading.Thread(target=drain, daemon=True).start()
    try:
        cap = threading.Thread(target=lambda: got.update(
            msgs=capture(ros_master, "/rover1/rc_in", "sar_msgs/RcInput", count=120, timeout_s=40)))
        cap.start()
        deadline = time.monotonic() + 30
        while not ros_master.topic_advertised("/rover1/rc_in") and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.5)
        for k in ["w", "w", "w", "\x1b[D", "m"]:  # throttle 0.3, steering +0.1 (left arrow), autonomous
            os.write(master_fd, k.encode())
            time.sleep(0.2)
        cap.join(60)
        os.write(master_fd, b"q")
        assert proc.wait(timeout=20) == 0
    finally:
        stop_process(proc)
        os.close(master_fd)
    msgs = got["msgs"]
    assert len(msgs) == 120
    stamps = [m.header.stamp.to_sec() for m in msgs]
    rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    print(f"teleop: {rate:.1f} Hz")
    assert 15.0 < rate < 25.0
    last = msgs[-1]
    assert abs(last.throttle - 0.3) < 1e-6 and abs(last.steering - 0.1) < 1e-6
    assert last.mode_switch == "autonomous" and not last.failsafe
    assert msgs[0].mode_switch == "manual"
    assert "throttle +0.3 steering +0.1" in "".join(screen)
