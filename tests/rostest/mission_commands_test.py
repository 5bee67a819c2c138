"""rostest node of mission.test: the terminal's commands refused and accepted as TR §4.1 allows,
and a whole two-person mission with the fake agents, through /base/mission/command."""
import sys
import time
import unittest

import rospy
import rostest
from sar_msgs.msg import MissionState
from sar_msgs.srv import MissionCommand


class MissionCommands(unittest.TestCase):
    def setUp(self):
        rospy.wait_for_service("/base/mission/command", timeout=30)
        self.cmd = rospy.ServiceProxy("/base/mission/command", MissionCommand)

    def wait_state(self, state, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            msg = rospy.wait_for_message("/mission/state", MissionState, timeout=10)
            if msg.state == state:
                return msg
        self.fail(f"no state {state} within {timeout_s} s (last {msg.state})")

    def test_whole_mission(self):
        refused = self.cmd("search")
        self.assertFalse(refused.success)
        self.assertEqual(refused.state.state, "init")
        self.assertTrue(self.cmd("takeoff").success)
        self.assertFalse(self.cmd("takeoff").success)
        deadline = time.monotonic() + 20
        while not self.cmd("search").success:
            self.assertLess(time.monotonic(), deadline, "search never accepted after the take-off")
            time.sleep(0.2)
        done = self.wait_state("complete", 60)
        self.assertEqual(done.persons_rescued, 2)
        self.assertEqual(sorted(done.rescued_colors), ["blue", "yellow"])
        status = self.cmd("status")
        self.assertTrue(status.success)
        self.assertIn("rescued 2/2", status.message)


if __name__ == "__main__":
    rospy.init_node("mission_commands_test", anonymous=True)
    rostest.rosrun("sar", "mission_commands", MissionCommands, sys.argv)
