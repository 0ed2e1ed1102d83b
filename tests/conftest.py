"""Shared tiny fixtures."""

import warnings
from pathlib import Path

import numpy as np
import pytest

warnings.filterwarnings("ignore", message=".*settotalmass.*")


@pytest.fixture
def rng():
    """A seeded generator (seed 1234)."""
    return np.random.default_rng(1234)


def _champion_file(path, config: str, team_root: bool):
    """A small champion of the obstacle task saved with ``save_champion``: the MATPG one is
    the team root reaching most vertices after a few rounds of team mutation (nested
    teams), the MAPLE one an action root."""
    from matpg.config import load_config
    from matpg.core.champion import save_champion
    from matpg.core.population import Population, build_params

    cfg = load_config(Path(__file__).resolve().parents[1] / config,
                      {"env.obstacles": [0, 1], "graph.p_destination_is_action": 0.5,
                       "program.init_max_lines": 30})
    pp, gp = build_params(cfg, 19, 6)
    pop = Population(pp, gp)
    rng = np.random.default_rng(11)
    pop.initialise(rng)
    from tests.helpers import grown_root

    root = grown_root(pop, rng, team_root)
    save_champion(path, pop, root, cfg, generation=3, n_obs=19, n_actions=6)
    return path


@pytest.fixture(scope="session")
def champions(tmp_path_factory):
    """``{"matpg": path, "maple": path}`` of two small obstacle-task champions."""
    folder = tmp_path_factory.mktemp("champions")
    return {"matpg": _champion_file(folder / "matpg.npz",
                                    "experiments/obstacles/smoke_lexi_matpg.yaml", True),
            "maple": _champion_file(folder / "maple.npz",
                                    "experiments/obstacles/smoke_tourn_maple.yaml", False)}


def hard_observations(rng, n: int, n_obs: int) -> np.ndarray:
    """``(n, n_obs)`` observations over many scales, with nan, ±inf, ±0 and huge values."""
    obs = rng.standard_normal((n, n_obs)) * rng.choice([1e-300, 1e-3, 1.0, 10.0, 1e3, 1e300],
                                                        (n, n_obs))
    u = rng.random((n, n_obs))
    obs[u < 0.03] = np.nan
    obs[(u >= 0.03) & (u < 0.05)] = np.inf
    obs[(u >= 0.05) & (u < 0.07)] = -np.inf
    obs[(u >= 0.07) & (u < 0.09)] = 0.0
    obs[(u >= 0.09) & (u < 0.10)] = -0.0
    obs[(u >= 0.10) & (u < 0.11)] = 1.7976931348623157e308
    return obs


@pytest.fixture(scope="session")
def reference_report(tmp_path_factory):
    """``(folder, written files)`` of ``write_reference_report`` on the authors' data."""
    from matpg.analysis.reference import write_reference_report
    from tests.helpers import NO_REFERENCE
    from tests.helpers import REFERENCE as reference

    if not (reference / "eurogp2026" / "dataMultiObstacle.csv").is_file():
        pytest.skip(NO_REFERENCE)
    out = tmp_path_factory.mktemp("reference_report")
    return out, write_reference_report(reference, out)


@pytest.fixture
def tiny(tmp_path):
    """The tiny HalfCheetah config (``tests.helpers.TINY``) as a file."""
    from tests.helpers import TINY

    path = tmp_path / "tiny.yaml"
    path.write_text(TINY)
    return path
