"""The merged-ground model (``ground="merged"``): the same surface with fewer pieces."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import obstacles  # noqa: F401  (registers the environment)
from matpg.envs.batch import EnvSpec
from matpg.envs.obstacle_batch import ENV_ID, ObstacleBatchEnv
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from obstacles.catalogue import CATALOGUE, Obstacle, Part, ground_catalogue, merge_ground
from tests.envs.test_obstacle_engine import Gait


def _surface(obstacle: Obstacle) -> dict:
    """Per (height, depth, thickness, friction) of its ground boxes: the union of their x
    extents as sorted disjoint intervals (computed here independently of merge_ground)."""
    groups: dict = {}
    for p in obstacle.parts:
        if p.ground and p.shape == "box" and p.axisangle is None:
            key = (p.pos[1], p.pos[2], p.size[1], p.size[2], p.friction)
            groups.setdefault(key, []).append((p.pos[0] - p.size[0], p.pos[0] + p.size[0]))
    out = {}
    for key, spans in groups.items():
        union: list[list[float]] = []
        for lo, hi in sorted(spans):
            if union and lo <= union[-1][1] + 1e-9:
                union[-1][1] = max(union[-1][1], hi)
            else:
                union.append([lo, hi])
        out[key] = np.array(union)
    return out


def _others(obstacle: Obstacle) -> list[Part]:
    return sorted((p for p in obstacle.parts
                   if not (p.ground and p.shape == "box" and p.axisangle is None)),
                  key=lambda p: p.name)


@pytest.mark.parametrize("index", range(len(CATALOGUE)))
def test_merged_ground_keeps_every_surface(index):
    ref = CATALOGUE[index]
    merged = merge_ground(ref)
    a, b = _surface(ref), _surface(merged)
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_allclose(b[key], a[key], rtol=0, atol=1e-12)
        # Joined pieces never overlap or touch any more.
        assert len(b[key]) == sum(1 for p in merged.parts if p.ground and p.shape == "box"
                                  and p.axisangle is None
                                  and (p.pos[1], p.pos[2], p.size[1], p.size[2],
                                       p.friction) == key)
    assert _others(merged) == _others(ref)
    assert sum(p.mass for p in merged.parts) == pytest.approx(sum(p.mass for p in ref.parts))


def test_merged_ground_removes_the_overlaps():
    pieces = {o.name: len(merge_ground(o).parts) for o in CATALOGUE}
    assert pieces == {"wall": 2, "down": 2, "jump": 3, "stairs": 4, "maze": 9}
    assert [merge_ground(o) for o in CATALOGUE[:2]] == list(CATALOGUE[:2])


def test_pieces_of_different_heights_or_friction_stay_apart():
    a = Part("a", "box", (1.0, 0.5, 0.1), (0.0, 0.0, -0.4), ground=True)
    b = Part("b", "box", (1.0, 0.5, 0.1), (1.5, 0.0, -0.5), ground=True)  # lower
    c = Part("c", "box", (1.0, 0.5, 0.1), (1.5, 0.0, -0.4), friction=(1.0, 0.1, 0.1),
             ground=True)
    d = Part("d", "box", (1.0, 0.5, 0.1), (2.0, 0.0, -0.4), ground=True)  # touches a's end
    e = Part("e", "box", (1.0, 0.5, 0.1), (5.0, 0.0, -0.4), ground=True)  # apart
    merged = merge_ground(Obstacle("t", (a, b, c, d, e)))
    names = sorted(p.name for p in merged.parts)
    assert names == ["a+d", "b", "c", "e"]
    joined = next(p for p in merged.parts if p.name == "a+d")
    assert joined.pos == pytest.approx((1.0, 0.0, -0.4)) and joined.size[0] == pytest.approx(2.0)


def test_ground_option_is_checked():
    with pytest.raises(ValueError, match="ground must be one of"):
        ground_catalogue(CATALOGUE, "planar")
    with pytest.raises(ValueError, match="ground must be one of"):
        gym.make(ENV_ID, ground="planar")


# The observation is unbounded on purpose (the obstacle distance); the checker says so.
@pytest.mark.filterwarnings(
    "ignore:.*A Box observation space (minimum|maximum) value is:UserWarning")
def test_merged_env_passes_check_env():
    env = gym.make(ENV_ID, ground="merged").unwrapped
    check_env(env, skip_render_check=True)
    assert env.model.ngeom == 8 + sum(len(merge_ground(o).parts) for o in CATALOGUE)


def test_merged_engine_equals_merged_environment():
    spec = EnvSpec(ENV_ID, {"obstacles": [2, 3, 4], "ground": "merged"}, max_steps=200)
    gait = Gait()
    seeds = np.array([3, 17, 41, 99], dtype=np.int64)
    jobs = Jobs(np.zeros(4, np.int32), seeds, np.zeros(4, np.int32), np.full(4, -1, np.int32))
    batch = ObstacleBatchEnv(spec, 4)
    res = rollout(batch, gait, jobs, [None])
    for k, seed in enumerate(seeds):
        env = gym.make(ENV_ID, obstacles=[2, 3, 4], ground="merged", max_episode_steps=200)
        obs, _ = env.reset(seed=int(seed))
        total, steps = 0.0, 0
        while True:
            obs, r, term, trunc, _ = env.step(gait.act(None, obs[None, :])[0])
            total, steps = total + r, steps + 1
            if term or trunc:
                break
        assert res.lengths[k] == steps
        assert res.returns[k] == total


@pytest.mark.slow
def test_merged_ground_returns_are_indistinguishable():
    """100 episodes of the fixed gait per obstacle under both models: Welch and KS tests
    keep the null (alpha = 0.05); Wall and Down have nothing to merge and stay identical."""
    from matpg.bench.ground_check import compare_grounds, play_grounds

    spec = EnvSpec(ENV_ID, {}, max_steps=1000)
    table = compare_grounds(play_grounds(Gait(), 0, spec, episodes=100)).set_index("obstacle")
    assert table.loc[["wall", "down"], "identical"].tolist() == [1.0, 1.0]
    assert table.loc[["jump", "stairs", "maze"], "identical"].max() < 1.0  # they do differ
    assert table["indistinguishable"].all(), table[["welch_p", "ks_p"]]
