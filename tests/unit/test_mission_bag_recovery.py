"""A recorder stopped before it closed its bag leaves BAG.active without an index; `./sar mission`
repairs it with rosbag's own reindex and gives it its final name, so the report still has its bag."""
import os

import rosbag
import rospy
from std_msgs.msg import Int32

from launch_py.mission import _recover_bag


class Say:
    def __init__(self):
        self.lines = []

    def say(self, line):
        self.lines.append(line)


def test_an_unclosed_bag_is_reindexed_and_renamed(tmp_path):
    active = tmp_path / "mission.bag.active"
    bag = rosbag.Bag(str(active), "w", chunk_threshold=1024)
    for i in range(500):
        bag.write("/count", Int32(i), rospy.Time(1 + i * 0.01))
    bag._file.flush()   # written chunks on disk, no index: as a recorder killed mid-run leaves it
    os.fsync(bag._file.fileno())
    _recover_bag(tmp_path / "mission.bag", dict(os.environ), Say())
    assert (tmp_path / "mission.bag").exists() and not active.exists()
    with rosbag.Bag(str(tmp_path / "mission.bag")) as repaired:
        values = [m.data for _, m, _ in repaired.read_messages(topics=["/count"])]
    assert len(values) >= 400 and values == sorted(values)


def test_nothing_happens_without_an_active_bag(tmp_path):
    say = Say()
    _recover_bag(tmp_path / "mission.bag", dict(os.environ), say)
    assert not (tmp_path / "mission.bag").exists() and say.lines == []
