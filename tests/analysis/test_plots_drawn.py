"""What every figure of :mod:`matpg.analysis.plots` draws, read back from its artists."""

import struct

import matplotlib
import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from matpg.analysis.plots import (
    case_label,
    plot_body_size,
    plot_boxes,
    plot_decision_trace,
    plot_final_boxes,
    plot_gecco_curves,
    plot_run_curves,
    plot_sample_efficiency,
    plot_single_obstacle_curves,
    plot_transfer_matrix,
    save,
)
from matpg.analysis.tables import OBSTACLE_NAMES

TAB10 = matplotlib.colormaps["tab10"].colors
"""The paper configurations' fixed colours: Tourn. MAPLE 0, ..., Lexi. MATPG 3."""


# ----------------------------------------------------------------------------- helpers


def _suptitle(fig):
    return fig._suptitle.get_text() if fig._suptitle is not None else None


def _ticks(labels):
    return [t.get_text() for t in labels]


def _legend(fig):
    (legend,) = fig.legends
    return [t.get_text() for t in legend.get_texts()]


def _expected_box(values):
    """Independent box statistics (linear quartiles, whiskers at 1.5 IQR)."""
    v = np.sort(np.asarray(values, float))
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    iqr = q3 - q1
    inside_hi = v[v <= q3 + 1.5 * iqr]
    inside_lo = v[v >= q1 - 1.5 * iqr]
    hi = max(inside_hi.max(), q3) if inside_hi.size else q3
    lo = min(inside_lo.min(), q1) if inside_lo.size else q1
    return {"q1": q1, "median": med, "q3": q3, "low": lo, "high": hi}


def _drawn_boxes(ax):
    """``{x position: box statistics and colour}`` of a box-plot axis."""
    boxes = {}
    for patch in ax.patches:
        vx = patch.get_path().vertices
        left, right = vx[:, 0].min(), vx[:, 0].max()
        pos = round((left + right) / 2, 6)
        horizontal = [ln for ln in ax.lines if np.allclose(ln.get_xdata(), [left, right])]
        (median,) = horizontal
        whiskers = [ln for ln in ax.lines
                    if np.allclose(ln.get_xdata(), [pos, pos])]
        ends = [float(y) for w in whiskers for y in w.get_ydata()]
        boxes[pos] = {"q1": vx[:, 1].min(), "median": float(median.get_ydata()[0]),
                      "q3": vx[:, 1].max(), "low": min(ends), "high": max(ends),
                      "color": tuple(patch.get_facecolor()[:3])}
    return boxes


def _curves(ax):
    """``{legend label: (x, y)}`` of the lines of an axis (vertical / horizontal rules left out)."""
    return {ln.get_label(): (np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float))
            for ln in ax.get_lines() if not ln.get_label().startswith("_")}


def _band(collection):
    """``{x: (low, high)}`` of a ``fill_between`` band."""
    vertices = np.concatenate([p.vertices for p in collection.get_paths()])
    spans = {}
    for x in np.unique(vertices[:, 0]):
        ys = vertices[np.isclose(vertices[:, 0], x), 1]
        spans[float(x)] = (float(ys.min()), float(ys.max()))
    return spans


# ------------------------------------------------------------------------------- boxes


def _box_data():
    """Two panels, Wall first (not alphabetical); configurations given out of the paper's
    order plus two unknown ones; an empty value that must be skipped."""
    rows = []
    wall = {"Zeta": [20.0, 22.0], "Lexi. MATPG": [1.0, 2.0, 3.0, 10.0],
            "Alpha": [-1.0, 0.0, 4.0, 9.0, 30.0], "Tourn. MAPLE": [5.0, 6.0, 7.0]}
    down = {"Alpha": [3.0, np.nan, 5.0], "Lexi. MATPG": [0.0, 100.0, 40.0]}
    for panel, groups in (("Wall", wall), ("Down", down)):
        for conf, values in groups.items():
            rows += [{"panel": panel, "configuration": conf, "value": v} for v in values]
    return pd.DataFrame(rows), {"Wall": wall, "Down": down}


def test_each_box_holds_its_configurations_values():
    """Quartiles, median and whiskers of box k are those of the k-th configuration (paper
    order first, then the others sorted), labelled with it and its count."""
    data, groups = _box_data()
    fig = plot_boxes(data, ylabel="Final score", title="Boxes of the test")
    wall, down = fig.axes[:2]
    assert wall.get_title() == "Wall" and down.get_title() == "Down"
    assert wall.get_ylabel() == down.get_ylabel() == "Final score"
    assert _suptitle(fig) == "Boxes of the test"
    for ax, name, order in ((wall, "Wall", ["Tourn. MAPLE", "Lexi. MATPG", "Alpha", "Zeta"]),
                            (down, "Down", ["Lexi. MATPG", "Alpha"])):
        values = [[v for v in groups[name][c] if not np.isnan(v)] for c in order]
        assert _ticks(ax.get_xticklabels()) == [f"{c}\n(n={len(v)})"
                                                 for c, v in zip(order, values, strict=True)]
        assert list(ax.get_xticks()) == list(range(1, len(order) + 1))
        drawn = _drawn_boxes(ax)
        assert sorted(drawn) == list(range(1, len(order) + 1))
        for k, v in enumerate(values, start=1):
            want = _expected_box(v)
            got = {key: drawn[k][key] for key in want}
            assert got == pytest.approx(want), (name, order[k - 1])


def test_points_sit_on_their_box_in_its_colour():
    """Every seed is a point at its box's x (jittered by < 0.12), in that box's colour; the
    paper configurations keep their fixed colours whatever else is drawn."""
    data, groups = _box_data()
    ax = plot_boxes(data).axes[0]
    order = ["Tourn. MAPLE", "Lexi. MATPG", "Alpha", "Zeta"]
    drawn = _drawn_boxes(ax)
    assert len(ax.collections) == len(order)
    for k, (conf, points) in enumerate(zip(order, ax.collections, strict=True), start=1):
        xy = points.get_offsets()
        assert np.all(np.abs(xy[:, 0] - k) <= 0.12)
        assert sorted(xy[:, 1]) == sorted(groups["Wall"][conf])
        assert tuple(points.get_facecolor()[0][:3]) == pytest.approx(drawn[k]["color"])
    assert drawn[1]["color"] == pytest.approx(TAB10[0])  # Tourn. MAPLE
    assert drawn[2]["color"] == pytest.approx(TAB10[3])  # Lexi. MATPG
    # the others take the colours after the six paper configurations', in order
    assert drawn[3]["color"] == pytest.approx(TAB10[6])  # Alpha
    assert drawn[4]["color"] == pytest.approx(TAB10[7])  # Zeta
    # Lexi. MATPG has the same colour in the second panel, where it is the first box
    assert _drawn_boxes(plot_boxes(data).axes[1])[1]["color"] == pytest.approx(TAB10[3])


def test_panel_order_and_no_panel():
    """``panel_order`` sets the panels' order; ``panel=None`` draws everything in one."""
    data, _ = _box_data()
    fig = plot_boxes(data, panel_order=["Down", "Wall"])
    assert [ax.get_title() for ax in fig.axes if ax.get_visible()] == ["Down", "Wall"]
    one = plot_boxes(data, panel=None)
    assert len([ax for ax in one.axes if ax.get_visible()]) == 1
    assert _ticks(one.axes[0].get_xticklabels())[0] == "Tourn. MAPLE\n(n=3)"
    assert _ticks(one.axes[0].get_xticklabels())[1] == "Lexi. MATPG\n(n=7)"


def _finals():
    """Final scores of five runs: each case column is distinct (main 1xx, wall 2xx, mixed 3xx)."""
    return pd.DataFrame({
        "configuration": ["Lexi. MATPG", "Tourn. MAPLE", "Lexi. MATPG", "Tourn. MAPLE",
                          "Lexi. MATPG"],
        "valid_main": [101.0, 110.0, 103.0, 120.0, 105.0],
        "valid_mixed": [301.0, 330.0, 302.0, 340.0, 309.0],
        "valid_wall": [201.0, 250.0, np.nan, 260.0, 209.0],
        "valid_seconds": [5.0, 6.0, 7.0, 8.0, 9.0],
    })


def test_final_boxes_draw_one_panel_per_case_from_its_column():
    """Default cases: obstacles, then mixed, then main; each panel's boxes are that case's
    column of each configuration."""
    finals = _finals()
    fig = plot_final_boxes(finals, title="Final")
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == ["Wall", "Mixed (all trained obstacles)",
                                               "Validation"]
    assert _suptitle(fig) == "Final"
    for ax, col in zip(axes, ["valid_wall", "valid_mixed", "valid_main"], strict=True):
        assert ax.get_ylabel() == "Final validation score"
        drawn = _drawn_boxes(ax)
        for k, conf in enumerate(["Tourn. MAPLE", "Lexi. MATPG"], start=1):
            values = finals.loc[finals["configuration"] == conf, col].dropna().to_numpy()
            assert drawn[k]["median"] == pytest.approx(np.median(values)), (col, conf)
            assert drawn[k]["q3"] == pytest.approx(np.percentile(values, 75)), (col, conf)
        assert _ticks(ax.get_xticklabels())[1] == (
            "Lexi. MATPG\n(n=2)" if col == "valid_wall" else "Lexi. MATPG\n(n=3)")


def test_final_boxes_follow_the_given_cases():
    """``cases`` picks the panels and their order."""
    finals = _finals()
    main, wall = [ax for ax in plot_final_boxes(finals, cases=["main", "wall"]).axes
                  if ax.get_visible()]
    assert (main.get_title(), wall.get_title()) == ("Validation", "Wall")
    assert _drawn_boxes(main)[1]["median"] == pytest.approx(115.0)  # Tourn. MAPLE main
    assert _drawn_boxes(wall)[1]["median"] == pytest.approx(255.0)  # Tourn. MAPLE wall


# --------------------------------------------------------------------------- body size


def _ratios():
    return pd.DataFrame(
        {"mean": [1234.6, 900.0, 1300.0, 700.0, 1700.0, -250.0],
         "ratio": [1.0, 0.8, 1.1, 0.55, 1.4, -0.2]},
        index=["classic", "foot,big", "foot,small", "thigh,small", "torso,big", "torso,small"])


def test_body_size_bars_stand_at_their_body_part_and_size():
    """Big bars left of the part's tick, small bars right, heights the ratios, a missing
    variant (thigh, big) leaves a gap; the ratio is written above each bar."""
    ax = plot_body_size(_ratios()).axes[0]
    assert list(ax.get_xticks()) == [0, 1, 2]
    assert _ticks(ax.get_xticklabels()) == ["Foot", "Thigh", "Torso"]
    big, small = ax.containers
    assert big.get_label() == "big body part" and small.get_label() == "small body part"

    def bars(container):
        return [(round(p.get_x() + p.get_width() / 2, 6), p.get_height()) for p in container]

    assert bars(big) == [(-0.19, pytest.approx(0.8)), (1.81, pytest.approx(1.4))]
    assert bars(small) == [(0.19, pytest.approx(1.1)), (1.19, pytest.approx(0.55)),
                           (2.19, pytest.approx(-0.2))]
    assert to_rgb(big.patches[0].get_facecolor()) == pytest.approx(TAB10[0])
    assert to_rgb(small.patches[0].get_facecolor()) == pytest.approx(TAB10[1])
    written = {round(float(t.xy[0]), 6): t.get_text() for t in ax.texts}
    assert written == {-0.19: "0.80", 1.81: "1.40", 0.19: "1.10", 1.19: "0.55", 2.19: "-0.20"}


def test_body_size_reference_line_labels_and_limits():
    """Dashed line at 1 for the reference body, whose mean is in the title; the y range
    reaches below the lowest (negative) ratio and above the highest."""
    fig = plot_body_size(_ratios())
    ax = fig.axes[0]
    (rule,) = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert list(rule.get_ydata()) == [1.0, 1.0]
    assert rule.get_label() == "classic body (= 1)"
    assert sorted(_ticks(ax.get_legend().get_texts())) == sorted(
        ["big body part", "small body part", "classic body (= 1)"])
    assert ax.get_xlabel() == "Body part changed"
    assert ax.get_ylabel() == "Mean score / classic mean"
    assert ax.get_title() == ("MAPLE trained on plain Half Cheetah, tested on changed bodies\n"
                              "(classic body mean score 1235)")
    assert ax.get_ylim() == pytest.approx((-0.3, 1.55))
    # all ratios in [0, 1.1]: the range is [0, 1.3]
    other = pd.DataFrame({"mean": [50.0, 40.0], "ratio": [1.0, 0.8]},
                         index=["plain", "leg,small"])
    ax = plot_body_size(other, reference="plain").axes[0]
    assert ax.get_ylim() == pytest.approx((0.0, 1.3))
    assert ax.get_ylabel() == "Mean score / plain mean"
    assert ax.get_title().endswith("(plain body mean score 50)")
    assert [p.get_height() for c in ax.containers for p in c] == [pytest.approx(0.8)]


# ----------------------------------------------------------------------------- transfer


_TRAIN = ["0", "1", "2", "3", "4", "none"]


def _transfer():
    """raw[test, train] = 100 * test + 10 * train (none: 9), and its row min-max."""
    raw = pd.DataFrame([[100.0 * t + 10.0 * (9 if c == "none" else int(c)) for c in _TRAIN]
                        for t in range(5)], index=range(5), columns=_TRAIN)
    lo, hi = raw.min(axis=1), raw.max(axis=1)
    normalised = raw.sub(lo, axis=0).div(hi - lo, axis=0)
    return raw, normalised


def test_transfer_matrix_draws_raw_then_normalised_in_difficulty_order():
    """Panel 1 the raw matrix, panel 2 the normalised one, rows (tested) and columns
    (trained) in difficulty order Wall, Down, Maze, Jump, Stairs, ``none`` last."""
    raw, normalised = _transfer()
    fig = plot_transfer_matrix(raw, normalised)
    left, right = fig.axes[:2]
    rows, cols = [0, 1, 4, 2, 3], ["0", "1", "4", "2", "3", "none"]
    for ax, mat, title in ((left, raw, "Mean test score"),
                           (right, normalised, "Row min-max normalised")):
        assert ax.get_title() == title
        want = np.array([[mat.loc[r, c] for c in cols] for r in rows])
        np.testing.assert_allclose(np.asarray(ax.images[0].get_array()), want)
        assert _ticks(ax.get_yticklabels()) == ["Wall", "Down", "Maze", "Jump", "Stairs"]
        assert _ticks(ax.get_xticklabels()) == ["Wall", "Down", "Maze", "Jump", "Stairs",
                                                "None (plain)"]
        assert ax.get_xlabel() == "Obstacle trained on"
        assert ax.get_ylabel() == "Obstacle tested on"
    assert _suptitle(fig) == "Single-obstacle MAPLE agents: train on one, test on all"
    # one cell: tested on Maze (row 2), trained on Jump (column 3)
    assert left.images[0].get_array()[2, 3] == 420.0


def test_transfer_matrix_writes_each_value_in_its_cell():
    """The number in cell (row i, column j) is that cell's value (raw: no decimals,
    normalised: two), white on the dark (low) cells and black on the bright ones."""
    raw, normalised = _transfer()
    fig = plot_transfer_matrix(raw, normalised)
    rows, cols = [0, 1, 4, 2, 3], ["0", "1", "4", "2", "3", "none"]
    for ax, mat, fmt in ((fig.axes[0], raw, ".0f"), (fig.axes[1], normalised, ".2f")):
        cells = {(round(t.get_position()[1]), round(t.get_position()[0])): t for t in ax.texts}
        assert len(cells) == len(rows) * len(cols)
        for i, r in enumerate(rows):
            for j, c in enumerate(cols):
                assert cells[i, j].get_text() == format(mat.loc[r, c], fmt), (r, c)
    # raw: 0 (tested and trained on Wall) is the lowest, 390 (Stairs, none) the highest
    raw_cells = {(round(t.get_position()[1]), round(t.get_position()[0])): t
                 for t in fig.axes[0].texts}
    assert raw_cells[0, 0].get_text() == "0" and raw_cells[0, 0].get_color() == "white"
    assert raw_cells[4, 5].get_text() == "390" and raw_cells[4, 5].get_color() == "black"


def test_transfer_matrix_index_order_own_names_and_raw_only():
    """``order=None`` keeps the index order; obstacles outside the order come after it,
    named by ``names``; without a normalised matrix there is one panel."""
    raw = pd.DataFrame([[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0], [9.0, 10.0, 11.0, 12.0]],
                       index=[5, 3, 0], columns=["none", "0", "5", "3"])
    names = {**OBSTACLE_NAMES, 5: "Hurdle"}
    fig = plot_transfer_matrix(raw, names=names)
    assert len(fig.axes[0].images) == 1 and not fig.axes[1].images  # the other is the colorbar
    ax = fig.axes[0]
    assert ax.get_title() == "Mean test score"
    # difficulty order: Wall (0), Stairs (3), then Hurdle (5); none last
    assert _ticks(ax.get_yticklabels()) == ["Wall", "Stairs", "Hurdle"]
    assert _ticks(ax.get_xticklabels()) == ["Wall", "Stairs", "Hurdle", "None (plain)"]
    np.testing.assert_allclose(ax.images[0].get_array(),
                               [[10.0, 12.0, 11.0, 9.0], [6.0, 8.0, 7.0, 5.0],
                                [2.0, 4.0, 3.0, 1.0]])
    ax = plot_transfer_matrix(raw, order=None, names=names).axes[0]
    assert _ticks(ax.get_yticklabels()) == ["Hurdle", "Stairs", "Wall"]
    assert _ticks(ax.get_xticklabels()) == ["Hurdle", "Stairs", "Wall", "None (plain)"]
    np.testing.assert_allclose(ax.images[0].get_array(),
                               [[3.0, 4.0, 2.0, 1.0], [7.0, 8.0, 6.0, 5.0],
                                [11.0, 12.0, 10.0, 9.0]])


def test_transfer_matrix_with_an_obstacle_never_trained_on():
    """Rows and columns are labelled separately: Down is tested on but has no training
    column, so the row and column labels differ."""
    raw = pd.DataFrame([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],
                       index=[3, 1, 0], columns=["3", "none", "0"])
    ax = plot_transfer_matrix(raw).axes[0]
    assert _ticks(ax.get_yticklabels()) == ["Wall", "Down", "Stairs"]
    assert _ticks(ax.get_xticklabels()) == ["Wall", "Stairs", "None (plain)"]
    np.testing.assert_allclose(ax.images[0].get_array(),
                               [[9.0, 7.0, 8.0], [6.0, 4.0, 5.0], [3.0, 1.0, 2.0]])


# -------------------------------------------------------------------------------- GECCO


def _gecco():
    """GECCO logs: seeds 1, 2, 3 over generations 0..3, train_max = 10 seed + g, valid_max
    = 100 seed + g at generations 0, 2, 3 only; matpg overlay: Tourn. MAPLE runs a, b
    (train 1000 + 100 k + g, valid 2000 + 10 k + g; b stops after generation 2) and one
    Lexi. MATPG run c."""
    logs = pd.DataFrame([{"seed": s, "generation": g, "train_max": 10.0 * s + g,
                          "valid_max": np.nan if g == 1 else 100.0 * s + g}
                         for s in (1, 2, 3) for g in range(4)])
    overlay = pd.DataFrame(
        [{"run": r, "configuration": "Tourn. MAPLE", "generation": g,
          "train_max": 1000.0 + 100 * k + g, "valid_main": 2000.0 + 10 * k + g}
         for k, r in ((1, "a"), (3, "b")) for g in range(4) if (r, g) != ("b", 3)]
        + [{"run": "c", "configuration": "Lexi. MATPG", "generation": g,
            "train_max": 5000.0 - g, "valid_main": 6000.0 - g} for g in range(4)])
    return logs, overlay


def test_gecco_panels_train_then_valid_with_the_seed_mean():
    """Panel 1 Train Max, panel 2 Valid Max (validated generations only): mean ± sd over
    the seeds, drawn in black; the titles, labels and figure title say so."""
    logs, _ = _gecco()
    fig = plot_gecco_curves(logs)
    train, valid = fig.axes[:2]
    assert train.get_title() == "Training: best root (Train Max)"
    assert valid.get_title() == "Validation: best root (Valid Max)"
    for ax in (train, valid):
        assert ax.get_xlabel() == "Generation"
        assert ax.get_ylabel() == "Score (episode return)"
    assert train.get_shared_y_axes().joined(train, valid)
    label = "GECCO-2025 MAPLE (C++) (n=3)"
    x, y = _curves(train)[label]
    assert x.tolist() == [0, 1, 2, 3] and y == pytest.approx([20.0, 21.0, 22.0, 23.0])
    assert _band(train.collections[0])[3.0] == pytest.approx((13.0, 33.0))  # sd 10
    x, y = _curves(valid)[label]
    assert x.tolist() == [0, 2, 3] and y == pytest.approx([200.0, 202.0, 203.0])
    assert _band(valid.collections[0])[2.0] == pytest.approx((102.0, 302.0))  # sd 100
    assert to_rgb(train.get_lines()[0].get_color()) == (0.0, 0.0, 0.0)
    assert valid.get_lines()[0].get_marker() == "o"
    assert train.get_lines()[0].get_marker() in (None, "None", "")
    assert _suptitle(fig) == "MAPLE on Half Cheetah: mean ± sd over seeds"
    assert _legend(fig) == [label]


def test_gecco_overlay_draws_each_configuration_from_its_column():
    """The overlay: per configuration, train_max on panel 1 and valid_main on panel 2, in
    the configuration's colour; one run gives a line without a band; the label counts
    the most runs at any generation (b missing at the last one)."""
    logs, overlay = _gecco()
    train, valid = plot_gecco_curves(logs, overlay).axes[:2]
    for ax, base in ((train, 1000.0), (valid, 2000.0)):
        curves = _curves(ax)
        assert set(curves) == {"GECCO-2025 MAPLE (C++) (n=3)", "matpg: Tourn. MAPLE (n=2)",
                               "matpg: Lexi. MATPG (n=1)"}
        x, y = curves["matpg: Tourn. MAPLE (n=2)"]
        # runs a (k=1) and b (k=3): mean 2 steps above base; generation 3: a alone
        step = 100.0 if base == 1000.0 else 10.0
        assert x.tolist() == [0, 1, 2, 3]
        assert y == pytest.approx([base + 2 * step + g for g in range(3)] + [base + step + 3])
        x, y = curves["matpg: Lexi. MATPG (n=1)"]
        assert y == pytest.approx([base * (5 if base == 1000.0 else 3) - g for g in range(4)])
        colors = {ln.get_label(): to_rgb(ln.get_color()) for ln in ax.get_lines()}
        assert colors["matpg: Tourn. MAPLE (n=2)"] == pytest.approx(TAB10[0])
        assert colors["matpg: Lexi. MATPG (n=1)"] == pytest.approx(TAB10[3])
        assert len(ax.collections) == 2  # GECCO and Tourn. MAPLE bands, not Lexi. MATPG
        assert _band(ax.collections[1])[0.0] == pytest.approx(
            (base + 2 * step - np.std([step, 3 * step], ddof=1),
             base + 2 * step + np.std([step, 3 * step], ddof=1)))


def test_gecco_max_generation_cuts_the_curves_inclusively():
    """``max_generation`` keeps the generations up to and including it, sets the x range
    and names the range in the title."""
    logs, overlay = _gecco()
    fig = plot_gecco_curves(logs, overlay, max_generation=2)
    train, valid = fig.axes[:2]
    for ax in (train, valid):
        for x, _ in _curves(ax).values():
            assert x.max() == 2.0
        assert ax.get_xlim() == pytest.approx((-0.04, 2.04))
    assert _curves(valid)["GECCO-2025 MAPLE (C++) (n=3)"][0].tolist() == [0, 2]
    assert _suptitle(fig) == "MAPLE on Half Cheetah: mean ± sd over seeds (generations 0-2)"


# ------------------------------------------------------------------------ single obstacle


def test_single_obstacle_curves_divide_by_D_in_the_tables_order():
    """One panel per obstacle in the difficulty table's order, titled with its name, AUC
    and coefficient; the curve is the validation score / D_t, cut at its last generation."""
    logs = {
        0: pd.DataFrame({"run": ["r1"] * 4 + ["r2"] * 4, "Gen": [0, 1, 2, 3] * 2,
                         "ValidationScoreObs0": [10.0, 20.0, 30.0, 40.0,
                                                 30.0, 40.0, 50.0, 60.0]}),
        3: pd.DataFrame({"run": ["s1", "s1", "s2", "s2"], "Gen": [0, 5, 0, 5],
                         "ValidationScoreObs3": [2.0, 6.0, 4.0, 10.0]}),
        4: pd.DataFrame({"run": ["m1", "m2"], "Gen": [0, 0], "ValidationScoreObs4": [7.0, 9.0]}),
        1: pd.DataFrame({"run": ["x"], "Gen": [0], "ValidationScoreObs1": [1.0]}),
    }
    # the table's order (Stairs, Wall, Maze) is neither the index order nor the names'
    difficulty = pd.DataFrame({"name": ["Stairs", "Wall", "Maze"], "auc": [12.345, 3.21, 1.0],
                               "coefficient": [1.0, 0.26, 0.081], "D": [4.0, 20.0, 2.0],
                               "last_generation": [5, 2, 0]}, index=[3, 0, 4])
    fig = plot_single_obstacle_curves(logs, difficulty, configuration="Lexi. MATPG")
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == ["Stairs: AUC 12.3, coef. 1.00",
                                               "Wall: AUC 3.2, coef. 0.26",
                                               "Maze: AUC 1.0, coef. 0.08"]
    stairs, wall, maze = axes
    (x, y), = _curves(maze).values()
    assert x.tolist() == [0] and y == pytest.approx([4.0])  # (7 + 9) / 2 / 2
    (x, y), = _curves(stairs).values()
    assert x.tolist() == [0, 5] and y == pytest.approx([3.0 / 4.0, 8.0 / 4.0])
    (x, y), = _curves(wall).values()
    assert x.tolist() == [0, 1, 2] and y == pytest.approx([1.0, 1.5, 2.0])  # (20, 30, 40) / 20
    sd = np.std([20.0 / 20.0, 40.0 / 20.0], ddof=1)  # generation 1, runs r1 and r2
    assert _band(wall.collections[0])[1.0] == pytest.approx((1.5 - sd, 1.5 + sd))
    assert _legend(fig) == ["Lexi. MATPG (n=2)"]
    assert stairs.get_ylabel() == "Validation score / final mean"
    assert stairs.get_xlabel() == "Generation"
    assert _suptitle(fig).replace("\n", " ") == (
        "Single-obstacle training: validation score normalised by its final mean "
        "(difficulty AUC)")


# ---------------------------------------------------------------------- sample efficiency


def _efficiency():
    """Wall (0) and Stairs (3), two configurations; rows out of order."""
    rows = []
    for t, conf, scale in ((3, "Lexi. MATPG", 3.0), (0, "Lexi. MATPG", 2.0),
                           (0, "Tourn. MAPLE", 1.0)):
        for g in (2, 0, 1):
            rows.append({"configuration": conf, "obstacle": t, "generation": g,
                         "env_steps": scale * 1000.0 * (g + 1), "seconds": 3600.0 * (g + 1) * t
                         if t else 1800.0 * (g + 1), "mean": scale * 0.1 * (g + 1),
                         "sd": 0.01 * (g + 1), "n": 4 if conf == "Tourn. MAPLE" else 3})
    return pd.DataFrame(rows)


def test_sample_efficiency_panels_steps_then_hours_per_obstacle():
    """Per obstacle (easiest first) a panel over env steps, then one over hours (seconds /
    3600), log x; each configuration's mean in order of x, band mean ± sd."""
    fig = plot_sample_efficiency(_efficiency())
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    assert [ax.get_title() for ax in axes] == ["Wall", "Wall", "Stairs", "Stairs"]
    assert [ax.get_xlabel() for ax in axes] == ["Training environment steps",
                                                "Wall-clock hours"] * 2
    assert {ax.get_ylabel() for ax in axes} == {"Validation score / D"}
    assert {ax.get_xscale() for ax in axes} == {"log"}
    wall_steps, wall_hours, stairs_steps, stairs_hours = axes
    curves = _curves(wall_steps)
    assert list(curves) == ["Tourn. MAPLE (n=4)", "Lexi. MATPG (n=3)"]
    x, y = curves["Tourn. MAPLE (n=4)"]
    assert x.tolist() == [1000.0, 2000.0, 3000.0] and y == pytest.approx([0.1, 0.2, 0.3])
    x, y = curves["Lexi. MATPG (n=3)"]
    assert x.tolist() == [2000.0, 4000.0, 6000.0] and y == pytest.approx([0.2, 0.4, 0.6])
    x, y = _curves(wall_hours)["Tourn. MAPLE (n=4)"]
    assert x == pytest.approx([0.5, 1.0, 1.5]) and y == pytest.approx([0.1, 0.2, 0.3])
    assert _band(wall_hours.collections[0])[1.5] == pytest.approx((0.27, 0.33))
    curves = _curves(stairs_steps)
    assert list(curves) == ["Lexi. MATPG (n=3)"]
    assert curves["Lexi. MATPG (n=3)"][0].tolist() == [3000.0, 6000.0, 9000.0]
    x, y = _curves(stairs_hours)["Lexi. MATPG (n=3)"]
    assert x == pytest.approx([3.0, 6.0, 9.0]) and y == pytest.approx([0.3, 0.6, 0.9])
    assert _legend(fig) == ["Tourn. MAPLE (n=4)", "Lexi. MATPG (n=3)"]


# ------------------------------------------------------------------------ decision trace


def test_decision_trace_puts_each_step_on_its_paths_row():
    """Paths sorted short first then by name, one row each (tick labels); every step a point
    at its torso x on its path's row; obstacles dashed at their centres and named."""
    trace = pd.DataFrame({"step": range(6), "x": [0.1, 0.5, 0.9, 1.3, 2.0, 2.4],
                          "path": ["r2/a1", "r0/a3", "r10/a0", "r0/a3", "r2/a1", "r0/a3"]})
    centres = pd.DataFrame({"obstacle": [3, 0, 7], "centre": [1.0, 2.2, 3.0]})
    fig = plot_decision_trace(trace, centres)
    ax = fig.axes[0]
    paths = ["r0/a3", "r2/a1", "r10/a0"]  # by name alone r10/a0 would come before r2/a1
    assert _ticks(ax.get_yticklabels()) == paths
    assert list(ax.get_yticks()) == [0, 1, 2]
    assert [c.get_label() for c in ax.collections] == paths
    for row, (path, points) in enumerate(zip(paths, ax.collections, strict=True)):
        xy = points.get_offsets()
        assert xy[:, 0].tolist() == trace.loc[trace["path"] == path, "x"].tolist()
        assert xy[:, 1].tolist() == [row] * len(xy)
    rules = sorted(float(ln.get_xdata()[0]) for ln in ax.get_lines())
    assert rules == [1.0, 2.2, 3.0]
    assert {(t.get_text(), float(t.xy[0])) for t in ax.texts} == {
        ("Stairs", 1.0), ("Wall", 2.2), ("7", 3.0)}
    assert ax.get_xlabel() == "torso x position (m)"
    assert ax.get_ylabel() == "path"
    assert ax.get_title() == "Which root-to-action path acts (obstacle centres dashed)"


def test_decision_trace_without_torso_x_runs_over_steps():
    """A task without a torso x (x all NaN) is drawn over the step; ``title`` and ``names``
    are used."""
    trace = pd.DataFrame({"x": [np.nan] * 4, "step": [0, 1, 2, 3],
                          "path": ["b", "a", "a", "b"]})
    centres = pd.DataFrame({"obstacle": [0], "centre": [2.0]})
    ax = plot_decision_trace(trace, centres, title="Pendulum", names={0: "Gate"}).axes[0]
    a, b = ax.collections
    assert a.get_offsets()[:, 0].tolist() == [1.0, 2.0]
    assert b.get_offsets()[:, 0].tolist() == [0.0, 3.0]
    assert b.get_offsets()[:, 1].tolist() == [1.0, 1.0]
    assert ax.get_xlabel() == "step"
    assert ax.get_title() == "Pendulum"
    assert [t.get_text() for t in ax.texts] == ["Gate"]


# ----------------------------------------------------------------------------- run curves


def _runs():
    """Tourn. MAPLE seeds 1, 2 and Lexi. MATPG seeds 3, 4, 5 over generations 0, 1; each
    column its own range (train 1xx, main 2xx, wall 3xx, mixed 4xx), + seed, + 50 g."""
    rows = []
    for conf, seeds in (("Lexi. MATPG", (3, 4, 5)), ("Tourn. MAPLE", (1, 2))):
        for s in seeds:
            for g in (0, 1):
                rows.append({"run": f"r{s}", "configuration": conf, "generation": g,
                             "train_max": 100.0 + s + 50 * g, "valid_main": 200.0 + s + 50 * g,
                             "valid_mixed": 400.0 + s + 50 * g, "valid_wall": 300.0 + s + 50 * g,
                             "valid_seconds": 9.0, "valid_sections_wall": 1.0})
    return pd.DataFrame(rows)


def test_run_curves_one_panel_per_case_from_its_column():
    """Panels: training, then the cases (obstacles, mixed, main); each configuration's line
    in a panel is the mean of that panel's column; labels carry the seed count."""
    fig = plot_run_curves(_runs(), title="Runs of the test")
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == [
        "Training (best root)", "Validation: Wall",
        "Validation: Mixed (all trained obstacles)", "Validation"]
    for ax, base in zip(axes, (100.0, 300.0, 400.0, 200.0), strict=True):
        assert ax.get_xlabel() == "Generation"
        assert ax.get_ylabel() == "Score (episode return)"
        curves = _curves(ax)
        assert list(curves) == ["Tourn. MAPLE (n=2)", "Lexi. MATPG (n=3)"]
        x, y = curves["Tourn. MAPLE (n=2)"]
        assert x.tolist() == [0, 1] and y == pytest.approx([base + 1.5, base + 51.5])
        x, y = curves["Lexi. MATPG (n=3)"]
        assert y == pytest.approx([base + 4.0, base + 54.0])
        colors = [to_rgb(ln.get_color()) for ln in ax.get_lines()]
        assert colors == [pytest.approx(TAB10[0]), pytest.approx(TAB10[3])]
    assert _legend(fig) == ["Tourn. MAPLE (n=2)", "Lexi. MATPG (n=3)"]
    assert _suptitle(fig) == "Runs of the test"


def test_run_curves_without_training_panel():
    """``include_training=False`` drops the training panel only; no title, no suptitle."""
    fig = plot_run_curves(_runs(), include_training=False)
    assert [ax.get_title() for ax in fig.axes if ax.get_visible()] == [
        "Validation: Wall", "Validation: Mixed (all trained obstacles)", "Validation"]
    assert _suptitle(fig) in (None, "")


# --------------------------------------------------------------------- case_label, save


@pytest.mark.parametrize(("case", "label"), [
    ("main", "Validation"), ("mixed", "Mixed (all trained obstacles)"), ("wall", "Wall"),
    ("stairs", "Stairs"), ("maze", "Maze")])
def test_case_label_names_each_case(case, label):
    """The display names of the validation cases."""
    assert case_label(case) == label


def _small_figure():
    fig = Figure(figsize=(2.0, 1.2))
    fig.subplots().plot([0, 1, 2], [2, 0, 1], label="a line")
    return fig


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_save_writes_png_then_pdf_under_the_given_name(tmp_path):
    """Both formats next to each other, PNG first, parent folders created; a ``.png`` or
    ``.pdf`` suffix is replaced; PNG at 150 dpi; no date or software stamp."""
    fig = _small_figure()
    written = save(fig, tmp_path / "a" / "b" / "fig3")
    assert written == [tmp_path / "a" / "b" / "fig3.png", tmp_path / "a" / "b" / "fig3.pdf"]
    assert sorted(p.name for p in (tmp_path / "a" / "b").iterdir()) == ["fig3.pdf", "fig3.png"]
    assert _png_size(written[0]) == (2 * 150, round(1.2 * 150))
    pdf = written[1].read_bytes()
    assert pdf.startswith(b"%PDF") and b"CreationDate" not in pdf
    assert b"Software" not in written[0].read_bytes()
    for suffix in (".png", ".PDF"):
        again = save(fig, tmp_path / f"other{suffix}")
        assert [p.name for p in again] == ["other.png", "other.pdf"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "other.pdf", "other.png"]


def test_save_gives_the_same_bytes_for_the_same_figure(tmp_path):
    """No creation date: saving the same figure twice gives identical files."""
    fig = _small_figure()
    first = [p.read_bytes() for p in save(fig, tmp_path / "one")]
    second = [p.read_bytes() for p in save(fig, tmp_path / "two")]
    assert first == second
