"""Re-tests of champions, one row per episode in the format of the published CSVs.

``matpg evaluate CHAMPIONS --tests 0,1,2,3,4 --episodes 10 --out retest.csv`` plays every
champion x test x body variant x episode seed and writes the rows of the authors'
``dataOneObstacle.csv`` / ``dataMultiObstacle.csv`` / ``dataBodyChanged.csv`` in one table
(:data:`COLUMNS`), so that :mod:`matpg.analysis.report` computes Fig. 3, Fig. 6 and Table 1 (second
half) from matpg's champions with the functions that reproduce the published numbers from
the authors' rows (:mod:`matpg.analysis.stats`).

Tests (:func:`parse_tests`): an obstacle index ``k`` (every section holds obstacle k; 0..4
built-in, 5..9 a champion's own obstacles from its config's obstacle file),
digits ``"01234"`` (sections drawn among those obstacles, the published ``obstacleTest``
1234), ``mixed`` (among the champion's trained obstacles: its validation case), ``plain``
(the champion's own obstacle-free environment: for an obstacle champion, the obstacle env's
flat ground, observed obstacle index -1). A champion trained on plain
``HalfCheetah-v5`` (17 observations) is tested on obstacles through the first 17
observations of the obstacle env, which are HalfCheetah-v5's (qpos[1:9], qvel), with the
obstacle env's reward (forward velocity only): the published ``obstacleTrain = none``
condition. Sections passed (``success``) on the plain environment are the 10 m sections the
torso passed, as the obstacle env counts them (0 for a task whose model has no torso x,
such as Pendulum-v1).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from matpg.analysis.tables import mixed_test_code
from matpg.evaluate.jobs import Jobs
from matpg.evaluate.rollout import rollout
from matpg.variant import Variant

__all__ = ["COLUMNS", "MIXED", "PLAIN", "SectionCounter", "champion_identity", "find_champions",
           "parse_tests", "retest"]

COLUMNS = ["environment", "tasksTrained", "folder", "obstacleTrain", "obstacleTest",
           "seedTraining", "seedTesting", "score", "success", "bodyChanged", "bodyScale",
           "steps", "run", "generation"]
"""Columns of a re-test table: the published files' (dataMultiObstacle.csv's, with
``obstacleTrain`` of dataOneObstacle.csv and ``bodyChanged`` of dataBodyChanged.csv), then
matpg's ``bodyScale`` (the linear factor of the changed part, 1 for the classic body),
``steps`` (episode length), ``run`` (the champion's run folder) and ``generation`` (of
the champion). ``obstacleTest`` is empty for episodes on the plain environment."""

PLAIN = "plain"
MIXED = "mixed"
SECTION_LENGTH = 10.0
_TASK_GROUPS = {0: "none", 1: "oneTask", 2: "twoTasks", 3: "threeTasks", 4: "fourTasks",
                5: "fiveTasks"}
_PLAIN_OBS = {"HalfCheetah-v5": 17}  # plain envs whose observation starts the obstacle env's


def parse_tests(text: str | None) -> list[str | tuple[int, ...]]:
    """The tests of ``--tests``: comma-separated ``k``, digits (``01234``), ``mixed``, ``plain``.

    Digits keep their order: sections draw among the obstacles by position, so ``01`` and
    ``10`` are the same test (same ``obstacleTest``) with other episodes.

    Returns:
        Each test as ``mixed``, ``plain`` or a tuple of obstacle indices; ``[mixed]`` when
        ``text`` is None (each champion on its trained obstacles, or its plain env). A
        champion of an obstacle-free env has no trained obstacles: its ``mixed`` is its
        ``plain`` (one test); an obstacle champion plays both.

    Raises:
        ValueError: An unknown token. (Whether a champion has the obstacles is checked
            when it plays: :func:`retest`.)
    """
    if text is None:
        return [MIXED]
    out: list[str | tuple[int, ...]] = []
    for token in (t.strip() for t in text.split(",")):
        if token in (MIXED, PLAIN):
            out.append(token)
        elif token.isdigit():
            out.append(tuple(dict.fromkeys(int(c) for c in token)))
        else:
            raise ValueError(f"--tests: expected obstacle indices (0..4, and a champion's own "
                             f"5..9), digits such as 01234, mixed or plain, found {token!r}")
    if not out:
        raise ValueError("--tests: no test given")
    return list(dict.fromkeys(out))


def find_champions(paths: Iterable[str | Path]) -> list[Path]:
    """Champion files from champion files, run folders and folders of run folders.

    A path that is not a folder is taken as a champion file (loading it says what is
    wrong with it).

    Raises:
        ValueError: A folder without champion.npz or run folders holding one.
    """
    out: list[Path] = []
    for p in map(Path, paths):
        if not p.is_dir():
            out.append(p)
        elif (p / "champion.npz").is_file():
            out.append(p / "champion.npz")
        elif sorted(p.glob("*/champion.npz")):
            out += sorted(p.glob("*/champion.npz"))
        else:
            raise ValueError(f"{p}: no champion.npz, nor run folders holding one")
    return out


def _environment(env_id: str) -> str:
    return "half_cheetah" if env_id in ("HalfCheetah-v5", "Obstacles/HalfCheetahObstacles-v0") \
        else env_id


def champion_identity(cfg, path: Path, generation: int) -> dict:
    """The training columns of a champion's rows (``environment`` .. ``seedTraining``).

    ``folder`` is ``naive_<selection>_<algorithm>`` (the published file's names), with
    ``_episodes`` for lexicase on episode cases and ``_<observation>`` for agents that do
    not observe the obstacle's index (``naive_lexicase_matpg_structure``): configurations
    the published names do not have stay apart. ``obstacleTrain`` ``none`` for a plain
    environment or the trained indices as digits (``"0"``, ``"01"``), ``tasksTrained``
    ``none``, ``oneTask`` .. ``fiveTasks``.
    """
    obstacles = list(cfg.env.obstacles)
    run = path.parent.name if path.name == "champion.npz" else path.stem
    folder = Variant(cfg.graph.algorithm, cfg.selection.method,
                     cfg.selection.cases == "episodes", cfg.env.observation).folder
    return {
        "environment": _environment(cfg.env.id),
        "tasksTrained": _TASK_GROUPS.get(len(obstacles), f"{len(obstacles)}Tasks"),
        "folder": folder,
        "obstacleTrain": "".join(map(str, obstacles)) if obstacles else "none",
        "seedTraining": int(cfg.seed),
        "run": run,
        "generation": int(generation),
    }


class _FirstObservations:
    """A policy acting on the first ``n_obs`` observations of a larger observation."""

    def __init__(self, policy, n_obs: int):
        self.policy, self.n_obs, self.n_actions = policy, n_obs, policy.n_actions

    def act(self, roots: np.ndarray, observations: np.ndarray) -> np.ndarray:
        return self.policy.act(roots, np.ascontiguousarray(observations[:, :self.n_obs]))


class SectionCounter:
    """A batched plain environment that also counts the 10 m sections each episode passed.

    Args:
        env: A batched environment (``matpg.envs.batch``) of a Half Cheetah model.
    """

    def __init__(self, env):
        self.env = env
        self.n_sims, self.n_obs, self.max_steps = env.n_sims, env.n_obs, env.max_steps
        self.best = np.zeros(env.n_sims)

    @staticmethod
    def fits(env) -> bool:
        """Whether ``env`` has a torso x to count sections on: a batched MuJoCo model, or
        Gymnasium MuJoCo environments (not a classic-control task such as Pendulum-v1)."""
        if hasattr(env, "qpos"):
            return True
        envs = getattr(env, "envs", [])
        return bool(envs) and all(hasattr(e.unwrapped, "data") for e in envs)

    def _x(self) -> np.ndarray:
        if hasattr(self.env, "qpos"):
            return self.env.qpos[:, 0]
        return np.array([e.unwrapped.data.qpos[0] for e in self.env.envs])

    def reset(self, sim: int, seed: int, options=None) -> None:
        """Start an episode in slot ``sim`` (as the wrapped env)."""
        self.env.reset(sim, seed, options)
        self.best[sim] = self._x()[sim]

    def observations(self) -> np.ndarray:
        """The wrapped env's ``(n_sims, n_obs)`` observations."""
        return self.env.observations()

    def step(self, actions, active=None):
        """Step as the wrapped env, then record each slot's furthest x."""
        out = self.env.step(actions, active)
        np.maximum(self.best, self._x(), out=self.best)
        return out

    def episode_info(self, sim: int) -> int:
        """10 m sections the torso of slot ``sim`` passed in its episode."""
        return max(int(np.floor(self.best[sim] / SECTION_LENGTH)), 0)


@dataclass(frozen=True)
class _Group:
    """Episodes of one champion on one environment: the spec and the tests it plays."""

    spec: object
    tests: list
    policy: object


def _groups(champ, tests, body) -> list[_Group]:
    """The environments a champion's tests need (with a body variant, or None)."""
    from matpg.envs.batch import EnvSpec, env_spec
    from matpg.envs.obstacle_batch import ENV_ID
    from obstacles.catalogue import NAMES

    cfg = champ.config
    if body is not None and cfg.env.id not in ("HalfCheetah-v5", ENV_ID):
        raise ValueError(f"--body: the body-size variants are the Half Cheetah's; a champion "
                         f"of {cfg.env.id} has only its own body (classic)")
    plain, obstacle = [], []
    for t in tests:
        if t == MIXED and not cfg.is_obstacles:
            t = PLAIN  # no trained obstacles: its mixed test is its plain env
        (plain if t == PLAIN else obstacle).append(t)
    plain = plain[:1]
    groups = []
    extra = {} if body is None else {"body": body}
    if plain:
        spec = env_spec(cfg)
        if cfg.is_obstacles:  # the obstacle env's flat ground (obstacle index -1)
            spec = replace(spec, kwargs={**spec.kwargs, "obstacles": []})
        groups.append(_Group(replace(spec, kwargs={**spec.kwargs, **extra}), plain,
                             champ.policy))
    if obstacle:
        # mixed: in the training order, so that these are the validation's episodes.
        resolved = list(dict.fromkeys(tuple(cfg.env.obstacles) if t == MIXED else t
                                      for t in obstacle))
        wanted = list(dict.fromkeys(o for t in resolved for o in t))
        names = cfg.env.obstacle_names if cfg.is_obstacles else NAMES
        bad = [o for o in wanted if o >= len(names)]
        if bad:
            raise ValueError(f"--tests: no obstacle {bad[0]} for this champion (indices "
                             f"0..{len(names) - 1}: {', '.join(names)})")
        if cfg.is_obstacles:
            spec = env_spec(cfg)
            own = list(cfg.env.obstacles)
            # Obstacles the champion never trained on join the model after its own, so that
            # episodes on its own obstacles are those of its validation.
            kwargs = {**spec.kwargs, "obstacles": own + [o for o in wanted if o not in own]}
            policy = champ.policy
        else:
            n = _PLAIN_OBS.get(cfg.env.id)
            if n is None:
                raise ValueError(f"a champion of {cfg.env.id} cannot be tested on obstacles "
                                 f"(only HalfCheetah-v5 champions can)")
            spec = EnvSpec(ENV_ID, {"obstacles": wanted}, cfg.env.max_steps)
            kwargs = dict(spec.kwargs)
            policy = _FirstObservations(champ.policy, n)
        groups.append(_Group(replace(spec, kwargs={**kwargs, **extra}), resolved, policy))
    return groups


def retest(
    champions: Sequence[str | Path],
    tests: Sequence[str | tuple[int, ...]] = (MIXED,),
    episodes: int = 10,
    seed: int = 0,
    bodies: Sequence[str] = ("classic",),
    factors: Mapping[str, float] | None = None,
    sims: int = 64,
) -> pd.DataFrame:
    """Plays champions x tests x body variants x episodes; one row per episode.

    Episode ``e`` of every (champion, test, body) has the reset seed ``seed + e``
    (``seedTesting``), so every champion plays the same episodes.

    Args:
        champions: Champion files.
        tests: Tests (:func:`parse_tests`).
        episodes: Episodes per (champion, test, body).
        seed: Seed of the first episode.
        bodies: Body variants by label (``classic``, ``foot,big``, ...; ``obstacles.body``).
        factors: Size name -> linear factor of the labels (default
            ``obstacles.body.SIZE_FACTORS``).
        sims: Simulations stepped together.

    Returns:
        The rows, columns :data:`COLUMNS`.

    Raises:
        ValueError: A file that is no champion, a bad body label, an obstacle the champion's
            registry lacks, or obstacle tests for a champion of an environment whose
            observations the obstacle env does not extend.
    """
    from matpg.core.champion import load_champion
    from matpg.envs.batch import make_batch_env
    from obstacles.body import SIZE_FACTORS, body_scales

    factors = dict(SIZE_FACTORS if factors is None else factors)
    scales = {b: body_scales(b, factors) for b in bodies}  # checks every label first
    rows: list[dict] = []
    for path in map(Path, champions):
        champ = load_champion(path)
        ident = champion_identity(champ.config, path, champ.generation)
        for body in bodies:
            for group in _groups(champ, tests, scales[body] or None):
                options = [None if t == PLAIN else {"obstacles": list(t)} for t in group.tests]
                n_jobs = len(group.tests) * episodes
                jobs = Jobs(np.full(n_jobs, champ.root, np.int32),
                            np.tile(np.arange(seed, seed + episodes, dtype=np.int64),
                                    len(group.tests)),
                            np.repeat(np.arange(len(group.tests), dtype=np.int32), episodes),
                            np.full(n_jobs, -1, np.int32))
                env = make_batch_env(group.spec, min(sims, n_jobs), champ.config.env.backend)
                if options[0] is None and not hasattr(env, "episode_info") \
                        and SectionCounter.fits(env):
                    env = SectionCounter(env)
                res = rollout(env, group.policy, jobs, options)
                for j in range(n_jobs):
                    test = group.tests[jobs.tasks[j]]
                    rows.append({**ident,
                                 "obstacleTest": None if test == PLAIN else mixed_test_code(test),
                                 "seedTesting": int(jobs.seeds[j]),
                                 "score": float(res.returns[j]),
                                 "success": int(res.info[j]),
                                 "bodyChanged": body,
                                 "bodyScale": next(iter(scales[body].values()), 1.0),
                                 "steps": int(res.lengths[j])})
    table = pd.DataFrame(rows, columns=COLUMNS)
    table["obstacleTest"] = table["obstacleTest"].astype("Int64")
    return table
