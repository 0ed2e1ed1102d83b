"""Every bound of the obstacle file's checks at its edge: the last value refused, with its
one-line error, and the first value accepted (the obstacle loads)."""

import pytest

from obstacles.catalogue import (
    GROUND_Z,
    MAX_OBSTACLES,
    NAMES,
    START_ZONE,
    ObstacleFileError,
    flat_intervals,
    obstacles_from_data,
)

EPS = 1e-9


def _bar(**changes) -> dict:
    """A board across the track 0.1 m high, at the centre (outside the start zone)."""
    return {"name": "bar", "type": "box", "size": [0.05, 0.6, 0.05],
            "pos": [0.0, 0.0, GROUND_Z + 0.05], **changes}


def _hurdle(geoms=None, floor=None) -> list[dict]:
    return [{"name": "hurdle", "floor": {} if floor is None else floor,
             "geoms": [_bar()] if geoms is None else geoms}]


EDGES = [  # (key, refused definitions, accepted definitions)
    ("size: must be positive", _hurdle([_bar(size=[0.05, 0.0, 0.05])]),
     _hurdle([_bar(size=[0.05, EPS, 0.05])])),
    ("friction: must be >= 0", _hurdle([_bar(friction=[-EPS, 0.1, 0.1])]),
     _hurdle([_bar(friction=[0.0, 0.0, 0.0])])),
    ("rgba: expected numbers", _hurdle([_bar(rgba=[1 + EPS, 0, 0, 1])]),
     _hurdle([_bar(rgba=[1, 0, 0, 1])])),
    ("rgba: expected numbers", _hurdle([_bar(rgba=[-EPS, 0, 0, 1])]),
     _hurdle([_bar(rgba=[0, 0, 0, 0])])),
    ("mass: expected a number >= 0", _hurdle([_bar(mass=-EPS)]), _hurdle([_bar(mass=0)])),
    ("length: expected a number > 0", _hurdle(floor={"length": 0}),
     _hurdle(floor={"length": 12.0 + EPS})),
    ("open[0]: need from < to", _hurdle(floor={"open": [[1.0, 1.0]]}),
     _hurdle(floor={"open": [[1.0, 1.0 + EPS]]})),
    ("floor: friction: must be >= 0", _hurdle(floor={"friction": [0.4, -EPS, 0.1]}),
     _hurdle(floor={"friction": [0.0, 0.0, 0.0]})),
    # The start zone: a part that reaches into it, or rises above the ground surface there.
    # (a board 0.5 m long: its ends are exact in binary, so touching the zone is exact too)
    ("rises", _hurdle([_bar(size=[0.25, 0.6, 0.05], pos=[START_ZONE[1] + 0.25 - EPS, 0.0,
                                                          GROUND_Z + 0.05])]),
     _hurdle([_bar(size=[0.25, 0.6, 0.05], pos=[START_ZONE[1] + 0.25, 0.0, GROUND_Z + 0.05])])),
    ("rises", _hurdle([_bar(size=[0.25, 0.6, 0.05], pos=[START_ZONE[0] - 0.25 + EPS, 0.0,
                                                          GROUND_Z + 0.05])]),
     _hurdle([_bar(size=[0.25, 0.6, 0.05], pos=[START_ZONE[0] - 0.25, 0.0, GROUND_Z + 0.05])])),
    ("rises", _hurdle([_bar(pos=[-4.5, 0.0, GROUND_Z - 0.05 + 1e-6])]),
     _hurdle([_bar(pos=[-4.5, 0.0, GROUND_Z - 0.05])])),
    # The floor must cover all of the start zone, from its first metre to its last.
    ("no floor under", _hurdle(floor={"open": [[START_ZONE[1] - EPS, 0.0]]}),
     _hurdle(floor={"open": [[START_ZONE[1], 0.0]]})),
    ("no floor under", _hurdle(floor={"open": [[-10.0, START_ZONE[0] + EPS]]}),
     _hurdle(floor={"open": [[-10.0, START_ZONE[0]]]})),
]


@pytest.mark.parametrize("key, refused, accepted", EDGES,
                         ids=[f"{i}-{e[0].split(':')[0]}" for i, e in enumerate(EDGES)])
def test_each_bound_refuses_its_edge_and_accepts_the_next_value(key, refused, accepted):
    with pytest.raises(ObstacleFileError) as e:
        obstacles_from_data(refused, "f.yaml")
    message = str(e.value)
    assert key in message and len(message.splitlines()) == 1, message
    (obstacle,) = obstacles_from_data(accepted, "f.yaml")
    assert obstacle.name == "hurdle"


def test_the_registry_takes_obstacles_up_to_its_last_index():
    free = MAX_OBSTACLES - len(NAMES)
    many = [{"name": f"o{i}", "floor": {}} for i in range(free)]
    assert len(obstacles_from_data(many, "f.yaml")) == free
    with pytest.raises(ObstacleFileError, match=f"at most {free} next"):
        obstacles_from_data([*many, {"name": "one_more", "floor": {}}], "f.yaml")


def test_a_gap_at_either_end_of_the_floor_leaves_one_floor_box():
    """A gap that starts where the floor starts (or ends where it ends) leaves no empty box."""
    (start,) = obstacles_from_data(_hurdle(floor={"length": 50, "open": [[-25.0, -20.0]]}), "f")
    (end,) = obstacles_from_data(_hurdle(floor={"length": 50, "open": [[20.0, 25.0]]}), "f")
    for obstacle, (lo, hi) in ((start, (-20.0, 25.0)), (end, (-25.0, 20.0))):
        floors = [p for p in obstacle.parts if p.ground]
        assert len(floors) == 1
        assert floors[0].pos[0] - floors[0].size[0] == pytest.approx(lo)
        assert floors[0].pos[0] + floors[0].size[0] == pytest.approx(hi)


def test_ground_boxes_that_touch_make_one_floor_under_the_start_zone():
    """No ``floor``: two ground boxes meeting at x = -4.5, inside the start zone, cover it."""
    boxes = [{"name": n, "type": "box", "size": [1.5, 0.5, 0.1], "pos": [x, 0.0, GROUND_Z - 0.1],
              "ground": True} for n, x in (("left", -6.0), ("right", -3.0))]
    (obstacle,) = obstacles_from_data([{"name": "boxes", "geoms": boxes}], "f")
    assert [p.name for p in obstacle.parts] == ["left", "right"]
    apart = [dict(b) for b in boxes]
    apart[1]["pos"] = [-3.0 + 1e-6, 0.0, GROUND_Z - 0.1]
    with pytest.raises(ObstacleFileError, match="no floor under"):
        obstacles_from_data([{"name": "boxes", "geoms": apart}], "f")


def test_a_flat_piece_is_a_default_box_whose_top_is_the_ground_across_the_track():
    """``is_flat`` (what ``ground: plane`` replaces by the plane): each condition broken alone
    leaves a box that is not flat; the x positions differ from the y extents on purpose."""
    def box(name, x, y=0.0, half_y=0.5, **extra):
        return {"name": name, "type": "box", "size": [1.0, half_y, 0.1],
                "pos": [x, y, GROUND_Z - 0.1], "ground": True, **extra}

    geoms = [box("flat", 10.0), box("narrow", -10.0, half_y=0.05),
             box("aside", 20.0, y=0.3, half_y=0.25), box("other_side", 30.0, y=-0.3, half_y=0.25),
             box("rough", 40.0, friction=[0.9, 0.1, 0.1]),
             box("turned", 50.0, axisangle=[0, 0, 1, 0.1]),
             {**box("low", 60.0), "pos": [60.0, 0.0, GROUND_Z - 0.1 - 1e-9]}]
    (obstacle,) = obstacles_from_data([{"name": "pieces", "floor": {"length": 14},
                                        "geoms": geoms}], "f")
    flat = flat_intervals(obstacle)
    assert (9.0, 11.0) in flat
    for x in (-10.0, 20.0, 30.0, 40.0, 50.0, 60.0):
        assert not any(lo <= x <= hi for lo, hi in flat), (x, flat)
