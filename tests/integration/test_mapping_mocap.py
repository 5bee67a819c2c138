"""Mapping with the real localisation chain (tests/support/mapping_mocap.py): the simulator's
realistic motion capture through the Qualisys bridge and splitter, the state estimator owning TF
map -> rover1/odom -> rover1/base_link (no ground truth in the loop), the mapper and costmaps; the
Rover driven round the default world's boxes by motor_cmd. The driver steers on ground truth: it
stands in for the planner and is not the system under test. Checks /rover1/map's occupied cells
against the world's walls and boxes within one cell: precision and recall >= 0.9."""
from tests.support import mapping_mocap


def test_map_with_mocap_localisation_matches_the_world(tmp_path):
    r = mapping_mocap.drive_and_map(tmp_path, rate=2.0)
    m = r["map"]
    print(f"map {m.info.width} x {m.info.height}, {r['occupied_cells']} occupied cells, "
          f"precision {r['precision_mocap']:.3f}, recall {r['recall_mocap']:.3f}; drive "
          f"{r['drive_sim_s']:.0f} s sim in {r['drive_wall_s']:.0f} s wall")
    assert r["occupied_cells"] > 500  # the arena's inner wall faces alone cross 720 cells at 5 cm
    assert r["precision_mocap"] >= 0.9 and r["recall_mocap"] >= 0.9
