"""What the learning-curve figures draw, read back from the figure: the mean line and a
band of mean ± sd (ddof=1 over the seeds, :func:`matpg.analysis.stats.mean_sd_curve`), not
only that a file was written."""

import numpy as np
import pandas as pd
import pytest

from matpg.analysis.plots import plot_mean_sd_curves, plot_run_curves
from matpg.analysis.stats import mean_sd_curve


def _drawn(ax):
    """``(line x, line y, {x: (band low, band high)})`` of an axis with one curve."""
    (line,) = ax.get_lines()
    (band,) = ax.collections
    vertices = np.concatenate([p.vertices for p in band.get_paths()])
    spans = {}
    for x in np.unique(line.get_xdata()):
        ys = vertices[np.isclose(vertices[:, 0], x), 1]
        spans[float(x)] = (float(ys.min()), float(ys.max()))
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float), spans


def _runs():
    """Hand-made Lexi. MATPG runs of seeds 10, 20, 30 over generations 0..2: the best
    training root scores ``seed * g / 2`` (last generation: 10, 20, 30); validation at
    generations 0 and 2 only (the others empty)."""
    rows = []
    for seed in (10, 20, 30):
        for g in range(3):
            rows.append({"run": f"s{seed}", "configuration": "Lexi. MATPG", "generation": g,
                         "train_max": seed * g / 2,
                         "valid_main": np.nan if g == 1 else seed + 2.0 * g})
    return pd.DataFrame(rows)


def test_band_is_mean_plus_minus_sd_of_the_seeds():
    training, validation = plot_run_curves(_runs(), title="curves_obs01").axes[:2]
    assert training.get_title() == "Training (best root)"
    x, y, spans = _drawn(training)
    assert x.tolist() == [0, 1, 2] and y.tolist() == [0.0, 10.0, 20.0]
    # generation 2: seeds 10, 20, 30 -> mean 20, sd (ddof=1) 10 -> band [10, 30]
    assert spans[2.0] == pytest.approx((10.0, 30.0))
    # generation 1: 5, 10, 15 -> [5, 15]; generation 0: all 0 -> [0, 0]
    assert spans[1.0] == pytest.approx((5.0, 15.0))
    assert spans[0.0] == pytest.approx((0.0, 0.0))
    # validation, through the validated generations only (0 and 2): 10, 20, 30 then
    # 14, 24, 34 -> [10, 30] and [14, 34]
    assert validation.get_title() == "Validation"
    x, y, spans = _drawn(validation)
    assert x.tolist() == [0, 2] and y.tolist() == [20.0, 24.0]
    assert sorted(spans) == [0.0, 2.0]
    assert spans[0.0] == pytest.approx((10.0, 30.0))
    assert spans[2.0] == pytest.approx((14.0, 34.0))


def test_band_is_symmetric_about_the_mean_and_absent_for_one_seed():
    data = pd.DataFrame({"configuration": "c", "run": [0, 1, 2, 3, 0, 1, 2, 3],
                         "generation": [0, 0, 0, 0, 1, 1, 1, 1],
                         "value": [1.0, 2.0, 3.0, 10.0, -4.0, 0.0, 4.0, 8.0]})
    _, y, spans = _drawn(plot_mean_sd_curves(data, panel=None).axes[0])
    for g, values in ((0, [1.0, 2.0, 3.0, 10.0]), (1, [-4.0, 0.0, 4.0, 8.0])):
        mean, sd = np.mean(values), np.std(values, ddof=1)
        assert y[g] == pytest.approx(mean)
        assert spans[float(g)] == pytest.approx((mean - sd, mean + sd))
    ax = plot_mean_sd_curves(data[data["run"] == 0], panel=None).axes[0]
    assert len(ax.get_lines()) == 1 and not ax.collections  # one seed: no band


def test_a_seed_logged_twice_at_one_generation_counts_once():
    """``mean_sd_curve``: a unit's rows at one x are averaged first, so a seed logged
    twice at a generation (a resumed log, or several episodes) is one sample."""
    data = pd.DataFrame({"run": [0, 0, 1, 2, 0, 1, 2], "generation": [0, 0, 0, 0, 1, 1, 1],
                         "value": [2.0, 4.0, 6.0, 9.0, 1.0, 2.0, np.nan]})
    curve = mean_sd_curve(data, "generation", "value", "run")
    assert curve.index.tolist() == [0, 1]
    assert curve["n"].tolist() == [3, 2]  # the empty value skipped
    # generation 0: seeds 3 (mean of 2 and 4), 6, 9 -> mean 6, sd 3
    assert curve.loc[0, "mean"] == pytest.approx(6.0) and curve.loc[0, "sd"] == pytest.approx(3.0)
    assert curve.loc[1, "mean"] == pytest.approx(1.5)
    assert curve.loc[1, "sd"] == pytest.approx(np.std([1.0, 2.0], ddof=1))
