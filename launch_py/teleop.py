"""`./sar teleop AGENT`: the keyboard as a simulated RC transmitter (TR §5.6). Publishes
sar_msgs/RcInput on /AGENT/rc_in at 20 Hz against the master of ROS_MASTER_URI (the simulator's
or the real Rover's); the Rover's mode mux (with `rc_receiver` true) drives from it in manual mode
and hands over to the autonomy when the mode switch says autonomous.

Keys: w / s or ↑ / ↓ throttle ± 0.1; a / d or ← / → steering ± 0.1 (a = left); space: sticks
centred (stop); m: toggle the mode switch; q or Ctrl-C: quit (sticks centred, then the transmitter
goes silent: the mux's RC timeout stops the Rover).

`TeleopState` (keys → sticks and switch) has no terminal or ROS in it."""
from __future__ import annotations

import os
import select
import sys
import time
from dataclasses import dataclass

RATE_HZ = 20.0
STEP = 0.1
KEYS_HELP = "w/s throttle, a/d steer, space stop, m mode, q quit"
ARROWS = {"\x1b[A": "w", "\x1b[B": "s", "\x1b[D": "a", "\x1b[C": "d"}


@dataclass
class TeleopState:
    throttle: float = 0.0
    steering: float = 0.0
    mode: str = "manual"
    quit: bool = False

    def key(self, k: str) -> None:
        k = ARROWS.get(k, k)
        if k == "w":
            self.throttle = _step(self.throttle, STEP)
        elif k == "s":
            self.throttle = _step(self.throttle, -STEP)
        elif k == "a":
            self.steering = _step(self.steering, STEP)
        elif k == "d":
            self.steering = _step(self.steering, -STEP)
        elif k == " ":
            self.throttle = self.steering = 0.0
        elif k == "m":
            self.mode = "autonomous" if self.mode == "manual" else "manual"
        elif k in ("q", "\x03", "\x04"):
            self.quit = True

    def line(self, mux_mode: str | None) -> str:
        shown = mux_mode if mux_mode is not None else "?"
        return (f"switch {self.mode:<10} throttle {self.throttle:+.1f} steering {self.steering:+.1f} | "
                f"Rover mode: {shown:<10} | {KEYS_HELP}")


def _step(x: float, d: float) -> float:
    return round(max(-1.0, min(1.0, x + d)), 2)


def read_keys(fd: int, timeout_s: float) -> list[str]:
    """Keys typed within timeout_s (arrow keys as their escape sequences)."""
    ready, _, _ = select.select([fd], [], [], timeout_s)
    if not ready:
        return []
    data = os.read(fd, 64).decode(errors="ignore")
    while "\x1b" in data[-2:] and select.select([fd], [], [], 0.05)[0]:  # the rest of an arrow key
        data += os.read(fd, 64).decode(errors="ignore")
    keys, i = [], 0
    while i < len(data):
        if data[i] == "\x1b":  # an escape sequence: an arrow key, or skipped
            seq = data[i:i + 3]
            if seq in ARROWS:
                keys.append(seq)
            i += 3
        else:
            keys.append(data[i])
            i += 1
    return keys


def main(agent: str) -> int:
    if not sys.stdin.isatty():
        print("sar teleop: stdin is not a terminal: teleop reads single key presses; run it in an "
              "interactive terminal (not through a pipe or a script)", file=sys.stderr)
        return 2
    import rosgraph
    master_uri = os.environ.get("ROS_MASTER_URI", "http://localhost:11311")
    if not rosgraph.is_master_online(master_uri):
        print(f"sar teleop: no ROS master at {master_uri} (set ROS_MASTER_URI to the simulator's or the "
              "Rover's master)", file=sys.stderr)
        return 1
    import termios
    import tty

    import rospy
    from sar_msgs.msg import RcInput
    from std_msgs.msg import String

    rospy.init_node("teleop", anonymous=True, disable_signals=True)
    topic = f"/{agent}/rc_in"
    pub = rospy.Publisher(topic, RcInput, queue_size=1, tcp_nodelay=True)
    mux_mode = {"mode": None}
    rospy.Subscriber(f"/{agent}/mode", String, lambda m: mux_mode.update(mode=m.data), queue_size=1)
    receiver = rospy.get_param(f"/{agent}/mode_mux/rc_receiver", None)
    print(f"sar teleop: RC transmitter on {topic} at {RATE_HZ:g} Hz ({master_uri})")
    if receiver is False:
        print(f"sar teleop: warning: /{agent}/mode_mux has rc_receiver false and ignores {topic}; launch "
              "the Rover with rc_receiver:=true", file=sys.stderr)
    state = TeleopState()
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    period = 1.0 / RATE_HZ
    try:
        tty.setcbreak(fd)
        next_t = time.monotonic()
        while not state.quit and not rospy.is_shutdown():
            for k in read_keys(fd, max(0.0, next_t - time.monotonic())):
                state.key(k)
            if time.monotonic() >= next_t:
                next_t += period
                msg = RcInput()
                msg.header.stamp = rospy.Time.now()
                msg.throttle, msg.steering = state.throttle, state.steering
                msg.mode_switch, msg.failsafe = state.mode, False
                pub.publish(msg)
                sys.stdout.write("\r" + state.line(mux_mode["mode"]) + "\x1b[K")
                sys.stdout.flush()
    except KeyboardInterrupt:
        pass
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        for _ in range(3):  # centred sticks before going silent
            msg = RcInput()
            msg.mode_switch = state.mode
            pub.publish(msg)
            time.sleep(period)
        print("\nsar teleop: transmitter off (the Rover stops on RC loss)")
        rospy.signal_shutdown("quit")
    return 0
