"""`./sar cmd takeoff|search|abort|status`: the terminal's commands to a running mission (TR §4.1),
through the service /base/mission/command of the master in ROS_MASTER_URI."""
from __future__ import annotations

import os
import sys

SERVICE = "/base/mission/command"
COMMANDS = ("takeoff", "search", "abort", "status")


def describe(state) -> str:
    """One line of a sar_msgs/MissionState."""
    agents = ", ".join(f"{a.name}: {a.state}{' (busy)' if a.busy else ''}"
                       + (f" [{a.detail}]" if a.detail else "") for a in state.agents)
    text = f"state {state.state}"
    if state.current_color:
        text += f" serving {state.current_color}"
    text += f"; persons found {state.persons_found}, rescued {state.persons_rescued}"
    if state.rescued_colors:
        text += f" ({', '.join(state.rescued_colors)})"
    if agents:
        text += f"; {agents}"
    return text


def call(command: str, master_uri: str | None = None, timeout_s: float = 5.0):
    """Sends `command`; returns (success, message, MissionState). Raises ConnectionError when no
    master or no mission answers."""
    import rosgraph
    import rospy
    from sar_msgs.srv import MissionCommand

    uri = master_uri or os.environ.get("ROS_MASTER_URI", "")
    if not uri:
        raise ConnectionError("ROS_MASTER_URI is not set: no master to send the command to")
    master = rosgraph.Master("/sar_cmd", master_uri=uri)
    try:
        master.getPid()
    except Exception as err:
        raise ConnectionError(f"no ROS master answers at {uri} ({err}); is a mission running? (./sar "
                              "mission, or ./sar launch mission; set ROS_MASTER_URI to its master)") from None
    try:
        master.lookupService(SERVICE)
    except Exception:
        raise ConnectionError(f"no mission runs on the master at {uri}: the service {SERVICE} is not "
                              "available (./sar launch mission starts it)") from None
    os.environ["ROS_MASTER_URI"] = uri
    try:
        rospy.wait_for_service(SERVICE, timeout=timeout_s)
        res = rospy.ServiceProxy(SERVICE, MissionCommand)(command)
    except (rospy.ROSException, rospy.ServiceException) as err:
        raise ConnectionError(f"the mission at {uri} did not answer {command!r}: {err}") from err
    return res.success, res.message, res.state


def main(command: str) -> int:
    """Exit status: 0 accepted, 1 refused, 3 no mission to talk to."""
    try:
        ok, message, state = call(command)
    except ConnectionError as err:
        print(f"sar cmd: {err}", file=sys.stderr)
        return 3
    if command == "status":
        print(message)
        print(describe(state))
        return 0
    print(f"{command}: {'accepted' if ok else 'refused'}: {message}")
    print(describe(state))
    return 0 if ok else 1
