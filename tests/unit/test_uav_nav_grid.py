"""The UAV's costmap from the operator's no-fly map (as sim/world.py write_no_fly_map writes a
world's) and the arena's walls, with costmap_2d's inflation; allowed points."""
import math

import pytest

from py_nodes.uav_nav.grid import INSCRIBED, LETHAL, Validity, build_costmap, inflate, load_no_fly
from sim.world import load_world, write_no_fly_map


@pytest.fixture
def maps(tmp_path):
    nf, forb = load_no_fly(write_no_fly_map(load_world("visionen"), tmp_path))
    cm = build_costmap(nf, forb, 0.5, 0.35, 0.8, 6.0)
    return nf, forb, cm


def test_costmap_has_the_zone_and_the_walls_lethal_and_inflated(maps):
    nf, forb, cm = maps
    assert nf.extent == pytest.approx((0.0, 0.0, 10.0, 8.0))
    assert cm.extent == pytest.approx((-0.5, -0.5, 10.5, 8.5))
    assert cm.value(1.0, 7.0) == LETHAL                 # inside the zone [0.3, 2] x [6.2, 7.7]
    assert cm.value(-0.2, 4.0) == LETHAL and cm.value(5.0, 8.2) == LETHAL   # the walls and beyond
    assert cm.value(2.2, 7.0) == INSCRIBED              # 0.2 m from the zone
    assert cm.value(5.0, 0.2) == INSCRIBED              # 0.2 m from the south wall
    a, b, c = cm.value(2.42, 7.0), cm.value(2.6, 7.0), cm.value(2.75, 7.0)
    assert INSCRIBED > a > b > c > 0                    # decaying beyond the inscribed radius
    assert cm.value(5.0, 4.0) == 0


def test_inflation_matches_costmap_2ds_formula():
    import numpy as np
    lethal = np.zeros((1, 40), bool)
    lethal[0, 0] = True
    out = inflate(lethal, 0.05, 0.35, 0.8, 6.0)
    for j in range(1, 40):
        d = j * 0.05
        if d <= 0.35:
            assert out[0, j] == INSCRIBED
        elif d <= 0.8:
            cost = math.floor(252 * math.exp(-6.0 * (d - 0.35)))
            assert out[0, j] == (1 + math.floor(97 * (cost - 1) / 251) if cost > 0 else 0)
        else:
            assert out[0, j] == 0


def test_validity_nearest_point_and_the_offboard_margin(maps):
    nf, forb, cm = maps
    v = Validity(nf, forb, cm)
    assert v.in_zone(1.0, 7.0) and not v(1.0, 7.0) and not v(2.2, 7.0) and v(3.0, 7.0)
    assert not v(0.2, 4.0) and v(0.5, 4.0)
    q = v.nearest_valid(1.0, 7.0)
    # out of the zone's south side (0.8 m + 0.35 m inflation from y = 6.2; the east side is farther)
    assert v(*q) and abs(q[0] - 1.0) < 0.05 and 5.8 <= q[1] <= 5.85
    assert v.segment_free((3.0, 1.0), (9.0, 1.0)) and not v.segment_free((3.0, 7.0), (0.5, 7.0))
    assert v.setpoint_ok(0.4, 4.0, 0.35) and not v.setpoint_ok(0.3, 4.0, 0.35)
    assert not v.setpoint_ok(1.0, 7.0, 0.35)
