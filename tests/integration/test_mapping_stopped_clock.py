"""The mapper when the clock stops while a scan waits for its pose (a simulator that stopped, a
paused bag): the scan is given up once the clock has stood still for the stall
(cpp_nodes/common/include/sar_common/tf_wait.h), and ~save_map answers with the map so far. A feed
(tests/support/stopped_clock_feed.py) publishes the clock, TF and two scans, the second past the
last pose, and then no more clock."""
from __future__ import annotations

import subprocess

import cv2
import numpy as np
import yaml

from tests.support.procs import REPO, wait_for

FEED = REPO / "tests" / "support" / "stopped_clock_feed.py"


def test_save_map_answers_with_the_clock_stopped_and_a_scan_waiting(ros_master, tmp_path):
    ros_master.master().setParam("/use_sim_time", True)
    mapper = ros_master.start_cpp("mapper", "mapper", "__ns:=/rover1")
    wait_for(lambda: ros_master.service_up("/rover1/mapper/save_map") or mapper.poll() is not None, 30,
             "the mapper's save_map")
    assert mapper.poll() is None, ros_master.procs.log("mapper")
    done = tmp_path / "fed"
    ros_master.start_python("feed", FEED, "--scan-topic", "/rover1/scan", "--done-file", str(done))
    wait_for(done.exists, 60, "the feed")

    prefix = tmp_path / "saved" / "map"
    call = subprocess.run(["rosservice", "call", "/rover1/mapper/save_map",
                           f"filename: {{data: '{prefix}'}}"],
                          env=ros_master.env(), capture_output=True, text=True, timeout=20)
    log = ros_master.procs.log("mapper")
    assert call.returncode == 0, call.stdout + call.stderr + log[-2000:]
    assert "scan dropped (1 so far)" in log, log[-2000:]  # the second scan given up
    for suffix in (".yaml", ".pgm", ".bt"):
        assert (tmp_path / "saved" / f"map{suffix}").stat().st_size > 0
    # The first scan is in the map: its round room of 2 m radius, occupied (black in map_server's
    # trinary PGM) in a ring round (3, 3).
    meta = yaml.safe_load((tmp_path / "saved" / "map.yaml").read_text())
    img = cv2.imread(str(prefix) + ".pgm", cv2.IMREAD_GRAYSCALE)
    rows, cols = np.nonzero(img == 0)
    res, (ox, oy, _) = meta["resolution"], meta["origin"]
    x = ox + (cols + 0.5) * res
    y = oy + (img.shape[0] - rows - 0.5) * res  # row 0 is the top
    r = np.hypot(x - 3.0, y - 3.0)
    assert len(r) > 100 and np.all(np.abs(r - 2.0) < 2 * res), (len(r), r.min(), r.max())
