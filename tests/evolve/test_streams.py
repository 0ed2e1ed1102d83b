"""The wiring of the named random streams (``matpg.rng``) in a training run: each step of
a generation draws from its own stream, at its own generation, and no step shares one.

Stream names used for the wrong step (the refill drawing from "selection", say) give a
run that is still deterministic and resumable, so no comparison of matpg with itself
shows it; only the wiring does."""

from matpg import rng as streams
from matpg.config import load_config
from matpg.core.population import Population
from matpg.evolve import train as train_module
from matpg.evolve.train import Run


def test_each_step_of_a_generation_draws_from_its_own_stream(tiny, tmp_path, monkeypatch):
    requests, made, used = [], {}, []
    real_generator, real_seeds = streams.generator, streams.episode_seeds

    def generator(seed, name, *indices):
        g = real_generator(seed, name, *indices)
        made[id(g)] = (g, (name, *indices))  # the generator kept: its id stays its own
        requests.append((name, *indices))
        return g

    def episode_seeds(seed, name, generation, *sizes):
        requests.append((name, generation))
        return real_seeds(seed, name, generation, *sizes)

    def stream_of(rng):
        return made[id(rng)][1]

    def spy(step, method, rng_at, name="rng"):
        """``method`` recording which stream the generator it is given (argument
        ``rng_at``, or keyword ``name``) comes from."""
        def wrapper(*args, **kwargs):
            rng = args[rng_at] if len(args) > rng_at else kwargs.get(name)
            if rng is not None:
                used.append((step, stream_of(rng)))
            return method(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(streams, "generator", generator)
    monkeypatch.setattr(streams, "episode_seeds", episode_seeds)
    monkeypatch.setattr(Population, "initialise", spy("initialise", Population.initialise, 1))
    monkeypatch.setattr(Run, "_jobs", spy("capture", Run._jobs, 3, "capture_rng"))
    monkeypatch.setattr(Run, "_archive", spy("archive", Run._archive, 4))
    monkeypatch.setattr(train_module, "select", spy("select", train_module.select, 4))
    monkeypatch.setattr(Population, "refill", spy("refill", Population.refill, 4))

    cfg = load_config(tiny)
    assert cfg.generations == 2
    Run(cfg, tmp_path / "run", workers=1).run(progress=False)

    expected_used = [("initialise", ("init",))]
    expected_requests = [("init",)]
    for g in range(2):
        expected_used += [("capture", ("archive", g)), ("archive", ("archive", g)),
                          ("select", ("selection", g)), ("refill", ("variation", g))]
        # validation plays the same episodes (generation 0's) every time it validates
        expected_requests += [("evaluation", g), ("archive", g), ("selection", g),
                              ("validation", 0), ("variation", g)]
    assert used == expected_used
    assert requests == expected_requests
