"""Error paths of the obstacle package that no other test reaches: type and message."""

import re

import mujoco
import numpy as np
import pytest

from obstacles import HalfCheetahObstaclesEnv, task
from obstacles.body import body_scales, half_cheetah_xml, scale_xml
from obstacles.catalogue import CATALOGUE, Obstacle, Part
from obstacles.floor import cheetah_reach
from obstacles.layout import Layout, WorldTree
from obstacles.model import FLAT_BODY, FLOOR_BODY, asset_path, body_name, build_xml

ORIGIN = (0.0, 0.0, 0.0)

# ------------------------------------------------------------------------------- body.py


@pytest.mark.parametrize("body", [1.2, ["foot", 1.2], ("foot", "big"), 0])
def test_a_body_that_is_neither_a_label_nor_a_mapping_is_refused(body):
    with pytest.raises(ValueError, match=re.escape("body: expected a label or a mapping part "
                                                   f"-> factor, found {body!r}")):
        body_scales(body)


def test_labels_and_mappings_are_bodies():
    assert body_scales({"foot": 1.3}) == {"foot": 1.3}
    assert body_scales("foot,big") == {"foot": 1.2}
    assert body_scales(None) == {} == body_scales("classic")


def test_scaling_a_part_the_model_lacks_is_refused():
    xml = half_cheetah_xml()
    assert xml.count('<body name="bfoot"') == 1
    renamed = xml.replace('<body name="bfoot"', '<body name="back_foot"')
    with pytest.raises(ValueError, match="body: the model has no body 'bfoot' "
                                         r"\(part 'foot'\)"):
        scale_xml(renamed, "foot,big")
    # The parts it has are scaled; so are the feet of the model that has them.
    assert scale_xml(renamed, "thigh,big") != renamed
    assert scale_xml(xml, "foot,big") != xml


# -------------------------------------------------------------------------- catalogue.py


@pytest.mark.parametrize("shape", ["cone", "plane", "Box", ""])
def test_a_part_of_an_unknown_shape_is_refused(shape):
    with pytest.raises(ValueError, match=f"Part 'p': shape must be one of box, cylinder, "
                                         f"capsule, ellipsoid, sphere, found {shape!r}"):
        Part("p", shape, (0.1, 0.1, 0.1), ORIGIN)


@pytest.mark.parametrize("shape,size", [("box", (0.1, 0.1)), ("box", (0.1,) * 4),
                                        ("sphere", (0.1, 0.1)), ("capsule", (0.1,)),
                                        ("cylinder", ())])
def test_a_part_with_another_number_of_sizes_is_refused(shape, size):
    n = {"box": 3, "sphere": 1, "capsule": 2, "cylinder": 2}[shape]
    with pytest.raises(ValueError, match=f"Part 'p': a {shape} needs {n} sizes, "
                                         f"found {len(size)}"):
        Part("p", shape, size, ORIGIN)


@pytest.mark.parametrize("size", [(0.1, 0.0, 0.1), (-0.1, 0.1, 0.1)])
def test_a_part_with_a_size_that_is_not_positive_is_refused(size):
    with pytest.raises(ValueError, match=r"Part 'p': sizes must be positive, found \("):
        Part("p", "box", size, ORIGIN)


def test_parts_of_the_right_sizes_are_made():
    assert Part("p", "box", (1e-9, 0.1, 0.1), ORIGIN).size == (1e-9, 0.1, 0.1)
    assert Part("p", "sphere", (0.1,), ORIGIN).shape == "sphere"
    assert Part("p", "capsule", (0.1, 0.2), ORIGIN).shape == "capsule"


def test_an_obstacle_with_two_parts_of_one_name_is_refused():
    a = Part("a", "sphere", (0.1,), ORIGIN)
    with pytest.raises(ValueError, match=r"Obstacle 'o': part names must be unique, found "
                                         r"\['a', 'b', 'a'\]"):
        Obstacle("o", (a, Part("b", "sphere", (0.1,), ORIGIN), a))
    assert len(Obstacle("o", (a, Part("b", "sphere", (0.1,), ORIGIN))).parts) == 2


def test_an_obstacle_without_parts_is_refused():
    with pytest.raises(ValueError, match="Obstacle 'o' has no parts"):
        Obstacle("o", ())
    assert Obstacle("o", (Part("a", "sphere", (0.1,), ORIGIN),)).name == "o"


# ------------------------------------------------------------------------------ floor.py


def test_the_reach_of_a_body_the_model_lacks_is_refused():
    model = mujoco.MjModel.from_xml_string(build_xml((0,)))
    with pytest.raises(ValueError, match="the model has no body 'nose'"):
        cheetah_reach(model, "nose")
    assert cheetah_reach(model) > cheetah_reach(model, "bfoot") > 0


# --------------------------------------------------------------- half_cheetah_obstacles.py


def test_mujoco210_inertia_with_a_model_file_is_refused():
    with pytest.raises(ValueError, match="capsule_inertia='mujoco210' builds its own model: "
                                         "it cannot be used with xml_file"):
        HalfCheetahObstaclesEnv(obstacles=["down"], xml_file=str(asset_path()),
                                capsule_inertia="mujoco210")
    HalfCheetahObstaclesEnv(obstacles=["down"], xml_file=str(asset_path()),
                            capsule_inertia="exact").close()
    HalfCheetahObstaclesEnv(obstacles=["down"], capsule_inertia="mujoco210").close()


@pytest.fixture(scope="module")
def env():
    env = HalfCheetahObstaclesEnv(obstacles=[0, 1])
    yield env
    env.close()


@pytest.mark.parametrize("options,names", [({"obstacle": [0]}, "['obstacle']"),
                                           ({"obstacles": [1], "seed": 3}, "['seed']"),
                                           ({"x": 1, "a": 2}, "['a', 'x']")])
def test_an_unknown_reset_option_is_refused(env, options, names):
    with pytest.raises(ValueError, match=re.escape(f"unknown reset options {names}; expected "
                                                   "'obstacles'")):
        env.reset(seed=0, options=options)


def test_the_obstacles_reset_option_is_taken(env):
    obs, _ = env.reset(seed=0, options={"obstacles": [1]})
    assert obs[17] == 1
    obs, _ = env.reset(seed=0, options={})
    assert obs[17] in (0, 1)


# ----------------------------------------------------------------------------- layout.py


def _model(body: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{body}</worldbody></mujoco>")


FREE_BALL = '<body name="ball" pos="0 0 1"><freejoint/><geom type="sphere" size="0.1"/></body>'


def test_the_tree_of_a_world_without_geoms_is_refused():
    with pytest.raises(ValueError, match="the world body has no bounding-volume tree"):
        WorldTree.from_model(_model(FREE_BALL))
    tree = WorldTree.from_model(_model('<geom name="g" type="box" size="1 1 1"/>' + FREE_BALL))
    assert tree.leaf_geom.tolist() == [0]


@pytest.mark.parametrize("name", [body_name(0), body_name(4), FLAT_BODY])
def test_an_obstacle_body_that_moves_is_refused(name):
    moving = f'<body name="{name}"><freejoint/><geom type="box" size="1 1 1"/></body>'
    with pytest.raises(ValueError, match=f"Body '{name}' must be static "
                                         r"\(welded to the world\)"):
        Layout.from_model(_model(moving))
    static = f'<body name="{name}"><geom type="box" size="1 1 1"/></body>'
    layout = Layout.from_model(_model(static))
    assert (layout.body_ids >= 0).sum() == 1 and not layout.world


def test_a_model_of_obstacle_bodies_and_obstacle_world_geoms_is_refused():
    part = CATALOGUE[1].parts[0]
    world_geom = f'<geom name="{body_name(1)}_{part.name}" type="box" size="1 1 1"/>'
    body = f'<body name="{body_name(0)}"><geom type="box" size="1 1 1"/></body>'
    with pytest.raises(ValueError, match="the model mixes obstacle bodies and obstacle world "
                                         "geoms"):
        Layout.from_model(_model(world_geom + body))
    assert Layout.from_model(_model(world_geom)).world
    assert not Layout.from_model(_model(world_geom.replace('name="', 'name="x') + body)).world


def test_a_floor_body_that_moves_is_refused():
    floor = f'<body name="{FLOOR_BODY}"><freejoint/><geom type="box" size="1 1 1"/></body>'
    with pytest.raises(ValueError, match=f"Body '{FLOOR_BODY}' must be static "
                                         r"\(welded to the world\)"):
        Layout.from_model(_model(floor))
    static = f'<body name="{FLOOR_BODY}"><geom type="box" size="1 1 1"/></body>'
    assert Layout.from_model(_model(static)).floor_id == 1


# ------------------------------------------------------------------------------ model.py


@pytest.mark.parametrize("index", [5, -1, 99])
def test_build_xml_refuses_an_index_outside_the_catalogue(index):
    with pytest.raises(ValueError, match=rf"Obstacle index must be in \[0, 5\), found {index}"):
        build_xml((0, index))


def test_build_xml_takes_the_catalogues_first_and_last_index():
    for index in (0, 4):
        model = mujoco.MjModel.from_xml_string(build_xml((index,)))
        assert Layout.from_model(model).geom_owner.tolist()[0] == index


def test_the_reference_layout_without_bodies_is_refused():
    with pytest.raises(ValueError, match=r"optimise=False is the reference's layout, with "
                                         r"bodies \(bodies=False is for optimised models\)"):
        build_xml(None, optimise=False, bodies=False)
    for bodies in (None, True):
        assert f'name="{body_name(0)}"' in build_xml(None, optimise=False, bodies=bodies)
    assert f'name="{body_name(0)}"' not in build_xml((0,), optimise=True, bodies=False)


# ------------------------------------------------------------------------------- task.py


@pytest.fixture(scope="module")
def world():
    """A model of obstacles 0 and 1 as world geoms, and its layout."""
    model = mujoco.MjModel.from_xml_string(build_xml((0, 1)))
    return model, Layout.from_model(model)


def test_place_obstacles_takes_the_arrays_by_name(world):
    model, layout = world
    with pytest.raises(TypeError, match="place_obstacles takes the model arrays by name"):
        task.place_obstacles(model, layout, 0, 5.0)
    with pytest.raises(TypeError, match="by name"):
        task.place_obstacles(list(layout.model_arrays(model).values()), layout, 0, 5.0)


@pytest.mark.parametrize("given,missing", [((), "['bvh_aabb', 'geom_pos']"),
                                           (("geom_pos",), "['bvh_aabb']"),
                                           (("bvh_aabb", "body_pos"), "['geom_pos']")])
def test_place_obstacles_needs_every_array_the_layout_writes(world, given, missing):
    model, layout = world
    arrays = {name: getattr(model, name).copy() for name in given}
    with pytest.raises(ValueError, match=re.escape("place_obstacles needs the model arrays "
                                                   f"['bvh_aabb', 'geom_pos'], missing {missing}")):
        task.place_obstacles(arrays, layout, 0, 5.0)


def test_place_obstacles_moves_the_active_obstacle(world):
    model, layout = world
    arrays = {name: getattr(model, name).copy() for name in layout.fields}
    task.place_obstacles(arrays, layout, 1, 5.0)
    geoms = layout.geoms_of(model, 1)
    part = CATALOGUE[1].parts[0]
    np.testing.assert_allclose(arrays["geom_pos"][geoms[0]], np.add(part.pos, (5.0, 0, 0)))
