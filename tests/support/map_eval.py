"""Map accuracy of an OccupancyGrid message against a world, for tests: the measure of
launch_py/evaluation.py (occupied cells against the cells the arena's wall faces and the boxes'
faces cross, within one cell)."""
from __future__ import annotations

import numpy as np

from launch_py.evaluation import map_precision_recall


def precision_recall(world, msg) -> tuple[float, float, int]:
    """(precision, recall, number of occupied cells) of the OccupancyGrid `msg` against `world`."""
    grid = np.array(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    r = map_precision_recall(world, grid, msg.info.resolution, msg.info.origin.position.x,
                             msg.info.origin.position.y)
    return r["precision"], r["recall"], r["occupied_cells"]
