"""The figures' PNGs (``--plot PNG``, ``ttbot figures``): each draw function on a result built here
with known values gives a PNG of the figure's size that is not blank, the plotted data are the
input's (read back from the figure's artists, and for the heat map from the PNG's pixels), and
``ttbot figures`` redraws every figure of a data directory and names the file it cannot use."""

import json

import matplotlib.image as mpimg
import numpy as np
import pytest

from ttbot import cli, evaluate
from ttbot.plots import cue_plot, figures, launcher_plot, perception_plot, rallies_plot, reaction_curve_plot, wilson95

# --- results as the commands write them ------------------------------------------------------


def _eval(region, pose, returned, serves=20, react_at=float("nan"), seed=1):
    return evaluate.EvalResult(region=region, pose=pose, react_at=react_at, seed=seed, serves=serves,
                               hit=min(serves, returned + 1), over_net=returned, returned=returned, refused=0,
                               success_rate=returned / serves, hit_rate=min(serves, returned + 1) / serves,
                               mean_reward=0.5, landing_error_mean_m=0.1, max_torque_ratio=0.9)


def _json(obj):
    """What the command writes with --json, read back (NaN included)."""
    return json.loads(evaluate.to_json(obj))


# success [%] per pose (rows) x region (columns); all distinct, so the colour order is testable
MATRIX_RETURNED = {"forehand": [19, 4, 1, 7], "middle": [15, 20, 6, 14], "backhand": [8, 18, 17, 12],
                   "oracle": [16, 13, 10, 9]}


def matrix_result():
    return _json({pose: {r: _eval(r, pose, k) for r, k in zip(evaluate.REGIONS, row)}
                  for pose, row in MATRIX_RETURNED.items()})


def single_result():
    return _json(_eval("forehand", "forehand", 18))


REACTION = [(0.0, 19), (0.1, 16), (0.2, 9), (0.3, 2)]


def reaction_result():
    return _json([_eval("spread", "oracle", k, react_at=t) for t, k in REACTION])


def cue_result():
    return [{"t_before_hit_s": t, "train": 600, "test": 172, "x_error_mean_m": x, "z_error_mean_m": 0.5 * x,
             "middle_pose_x_distance_m": 0.3}
            for t, x in ((0.4, 0.3), (0.24, 0.25), (0.16, 0.2), (0.08, 0.12), (0.0, 0.08))]


def _hist(edges, counts, over=0):
    return {"edges": list(edges), "counts": list(counts), "over": over}


def perception_result():
    return {
        "serves": 10, "seed": 1, "ball_source": "images", "points": 1000, "ball_rms_mm": 1.0,
        "ball_rms_mm_one_camera_dead": 1.5, "velocity_rms_mps_after_50ms": 0.08,
        "racket_center_error_cm_median": 0.1, "racket_normal_error_deg_median": 1.5, "racket_source": "vision",
        "return_rate_perception": 0.95, "return_rate_truth_plus_noise": 1.0,
        "ball_error_hist_mm": _hist(np.arange(0, 5.01, 0.5), [10, 40, 30, 10, 5, 3, 1, 1, 0, 0]),
        "ball_error_hist_mm_one_camera_dead": _hist(np.arange(0, 5.01, 0.5), [5, 20, 30, 20, 10, 5, 5, 3, 1, 1], 2),
        "ball_error_by_x": [{"x_m": -1.5, "rms_mm": 1.2, "n": 50}, {"x_m": 0.3, "rms_mm": 0.8, "n": 60}],
        "velocity_error_curve": [{"age_s": 0.005, "rms_mps": 2.0, "n": 10}, {"age_s": 0.105, "rms_mps": 0.05, "n": 30}],
        "hit_point_curve": [{"time_to_hit_s": 0.3, "error_cm": 3.0, "n": 5}, {"time_to_hit_s": 0.15, "error_cm": 0.5, "n": 5}],
        "racket_center_error_hist_cm": _hist([0, 0.1, 0.2, 0.3], [5, 3, 1], 1),
        "racket_normal_error_hist_deg": _hist([0, 1, 2, 3], [2, 5, 3]),
    }


def rallies_result():
    return json.loads(json.dumps({
        "A": {"rallies": 4, "length_histogram": {1: 2, 3: 2}, "mean_length": 2.0, "robot_returns": 6,
              "opponent_strokes": 8, "true_hit_regions": {"forehand": 3, "middle": 3, "backhand": 2}},
        "B": {"rallies": 3, "length_histogram": {2: 3}, "mean_length": 2.0, "robot_returns": 2,
              "opponent_strokes": 6, "true_hit_regions": {"forehand": 1, "middle": 4, "backhand": 1}},
        "C": {},  # a player whose run had no rally
    }))


DRAWS = [
    ("launcher_matrix", launcher_plot.draw, matrix_result),
    ("launcher_single", launcher_plot.draw, single_result),
    ("reaction_curve", reaction_curve_plot.draw, reaction_result),
    ("cues", cue_plot.draw, cue_result),
    ("perception", perception_plot.draw, perception_result),
    ("rallies", rallies_plot.draw, rallies_result),
]


def _not_blank(png):
    img = mpimg.imread(png)[:, :, :3]
    return img.std() > 0.05 and (img.reshape(-1, 3).std(axis=0) > 0).any()


@pytest.mark.parametrize("name,draw,result", DRAWS, ids=[d[0] for d in DRAWS])
def test_each_figure_draws_a_png_of_its_size(tmp_path, name, draw, result, monkeypatch):
    sizes = []
    from matplotlib.figure import Figure

    real = Figure.savefig

    def spy(self, *a, **k):
        sizes.append(tuple(self.get_size_inches() * k.get("dpi", self.dpi)))
        return real(self, *a, **k)

    monkeypatch.setattr(Figure, "savefig", spy)
    png = tmp_path / "sub" / f"{name}.png"
    draw(result(), png)
    img = mpimg.imread(png)
    assert (img.shape[1], img.shape[0]) == tuple(round(s) for s in sizes[-1])
    assert img.shape[0] > 200 and img.shape[1] > 300
    assert _not_blank(png)
    assert [p.name for p in png.parent.iterdir()] == [png.name]  # the partial file is gone


def _figure_of(draw, result, tmp_path, monkeypatch):
    """The Figure a draw function saved (spied on savefig)."""
    from matplotlib.figure import Figure

    saved = []
    real = Figure.savefig
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: (saved.append(self), real(self, *a, **k))[1])
    draw(result, tmp_path / "f.png")
    return saved[-1]


def test_matrix_heat_map_cells_are_coloured_in_the_order_of_their_values(tmp_path, monkeypatch):
    """Read each cell's colour from the PNG at the cell's centre (through the Axes transform):
    viridis brightens with the value, so the cells' brightness is ordered like their success rate;
    and the image's array is the matrix, rows = poses, columns = regions."""
    r = matrix_result()
    fig = _figure_of(launcher_plot.draw, r, tmp_path, monkeypatch)
    ax = fig.axes[0]
    expected = np.array([[100 * k / 20 for k in row] for row in MATRIX_RETURNED.values()])
    np.testing.assert_allclose(np.asarray(ax.images[0].get_array()), expected)
    assert [t.get_text() for t in ax.get_yticklabels()] == list(MATRIX_RETURNED)
    assert [t.get_text() for t in ax.get_xticklabels()] == list(evaluate.REGIONS)

    img = mpimg.imread(tmp_path / "f.png")[:, :, :3]
    h = img.shape[0]
    scale = img.shape[1] / (fig.get_size_inches()[0] * fig.dpi)  # the PNG's dpi over the figure's
    lum = np.zeros_like(expected)
    for i in range(expected.shape[0]):
        for j in range(expected.shape[1]):
            # near the cell's upper-left corner, clear of the cell's text
            x, y = scale * ax.transData.transform((j - 0.35, i - 0.3))
            lum[i, j] = img[int(round(h - y)), int(round(x))] @ [0.299, 0.587, 0.114]
    order = np.argsort(expected, axis=None)
    assert np.all(np.diff(lum.flat[order]) > 0), (expected, lum)
    # each cell's text: its rate and Wilson interval
    lo, hi = wilson95(19, 20)
    assert f"95 %\n[{100 * lo:.0f}, {100 * hi:.0f}]" in [t.get_text() for t in ax.texts]


def test_reaction_curve_plots_the_rates_at_the_reaction_times(tmp_path, monkeypatch):
    fig = _figure_of(reaction_curve_plot.draw, reaction_result(), tmp_path, monkeypatch)
    ax = fig.axes[0]
    line = next(l for l in ax.get_lines() if l.get_label() == "returned")
    np.testing.assert_allclose(line.get_xdata(), [t for t, _ in REACTION])
    np.testing.assert_allclose(line.get_ydata(), [100 * k / 20 for _, k in REACTION])
    band = ax.collections[0].get_paths()[0].vertices  # the Wilson band's outline holds both bounds
    lo, hi = wilson95(np.array([k for _, k in REACTION]), 20)
    for bound in (lo, hi):
        for t, b in zip([t for t, _ in REACTION], 100 * bound):
            assert np.min(np.hypot(band[:, 0] - t, band[:, 1] - b)) < 1e-9


def test_cue_curve_is_in_cm_with_time_running_to_the_hit(tmp_path, monkeypatch):
    rows = cue_result()
    fig = _figure_of(cue_plot.draw, rows, tmp_path, monkeypatch)
    ax = fig.axes[0]
    x_line = next(l for l in ax.get_lines() if l.get_label() == "ridge reference, X")
    np.testing.assert_allclose(x_line.get_xdata(), [r["t_before_hit_s"] for r in rows])
    np.testing.assert_allclose(x_line.get_ydata(), [100 * r["x_error_mean_m"] for r in rows])
    flat = next(l for l in ax.get_lines() if l.get_label().startswith("middle pose"))
    np.testing.assert_allclose(flat.get_ydata(), 30.0)
    assert ax.get_xlim() == (0.4, 0.0)


def test_perception_panels_hold_the_curves_and_say_when_one_is_missing(tmp_path, monkeypatch):
    r = perception_result()
    fig = _figure_of(perception_plot.draw, r, tmp_path, monkeypatch)
    hit = fig.axes[3].get_lines()[0]
    np.testing.assert_allclose(hit.get_xdata(), [300, 150])
    np.testing.assert_allclose(hit.get_ydata(), [3.0, 0.5])
    cdf = fig.axes[4].get_lines()[0]  # the centre error's cumulative share, the 'over' frame included
    np.testing.assert_allclose(cdf.get_xdata(), [0, 0.1, 0.2, 0.3])
    np.testing.assert_allclose(cdf.get_ydata(), [0, 50, 80, 90])
    dens = fig.axes[0].patches[0].get_data()  # density in % per mm: 10 of 100 points in a 0.5 mm bin = 20 %/mm
    assert dens.values[:2] == pytest.approx([20.0, 80.0])
    np.testing.assert_allclose(dens.edges, np.arange(0, 5.01, 0.5))
    del r["velocity_error_curve"]  # a JSON from before the curves
    fig = _figure_of(perception_plot.draw, r, tmp_path, monkeypatch)
    assert any("no velocity_error_curve" in t.get_text() for t in fig.axes[2].texts)


def test_rallies_return_rates_per_player(tmp_path, monkeypatch):
    fig = _figure_of(rallies_plot.draw, rallies_result(), tmp_path, monkeypatch)
    bars = fig.axes[0].patches
    assert [b.get_height() for b in bars] == pytest.approx([75.0, 100 * 2 / 6])
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["A", "B"]  # C had no rally
    lengths = fig.axes[1].patches  # A's bars, then B's, over lengths 1, 2, 3
    assert [b.get_height() for b in lengths] == [2, 0, 2, 0, 3, 0]


# --- ttbot figures ---------------------------------------------------------------------------


def _data_dir(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    for name, result in (("launcher_matrix", matrix_result()), ("launcher_forehand", single_result()),
                         ("reaction_curve", reaction_result()), ("cues", cue_result()),
                         ("perception", perception_result()), ("rallies", rallies_result())):
        (data / f"{name}.json").write_text(json.dumps(result))
    return data


NEW_FIGURES = ["launcher_matrix", "launcher_forehand", "reaction_curve", "cues", "perception", "rallies"]


def test_figures_redraws_every_png_named_in_the_data_dir(tmp_path, capsys):
    data, out = _data_dir(tmp_path), tmp_path / "out"
    assert cli.main(["figures", "--data", str(data), "--out", str(out), "--only", *NEW_FIGURES]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{n}.png" for n in NEW_FIGURES)
    assert all(_not_blank(out / f"{n}.png") for n in NEW_FIGURES)


def test_figures_names_a_missing_or_malformed_json(tmp_path, caplog):
    data, out = _data_dir(tmp_path), tmp_path / "out"
    # every figure is expected by default: the learning jobs' JSONs are missing here
    assert cli.main(["figures", "--data", str(data), "--out", str(out)]) == 2
    assert f"{data}/gp_fig7.json: missing" in caplog.text
    assert (out / "cues.png").is_file()  # the others are still drawn
    caplog.clear()
    (data / "cues.json").write_text("[{\"t_before_hit_s\": 0.1,")
    (data / "rallies.json").write_text(json.dumps({"A": {"rallies": 1}}))
    (data / "typo.json").write_text("{}")
    assert cli.main(["figures", "--data", str(data), "--out", str(out), "--only", "cues", "rallies", "typo"]) == 2
    assert f"{data}/cues.json: not JSON" in caplog.text
    assert f"{data}/rallies.json: not a rallies result (lacks 'robot_returns')" in caplog.text
    assert f"{data}/typo.json: no figure is named 'typo'" in caplog.text
    assert not list(out.glob(".*partial*"))


def test_every_figure_of_docs_has_its_json_and_draw_function():
    """The shipped data directory and the registry agree: `make figures` draws them all."""
    from pathlib import Path

    data = Path(__file__).resolve().parents[2] / "docs" / "figures" / "data"
    assert sorted(p.stem for p in data.glob("*.json")) == sorted(figures.FIGURES)
    assert set(figures.RERUN) <= set(figures.FIGURES)


def test_rerun_writes_the_json_then_draws_it(tmp_path, monkeypatch):
    """--rerun runs the figure's evaluation into DATA (here a 2-serve launcher run in place of
    README's 100) and draws from what it wrote."""
    monkeypatch.setitem(figures.RERUN, "launcher_forehand", ["eval", "launcher", "--serves", "2"])
    data, out = tmp_path / "data", tmp_path / "out"
    assert cli.main(["figures", "--data", str(data), "--out", str(out), "--only", "launcher_forehand",
                     "--rerun"]) == 0
    r = json.loads((data / "launcher_forehand.json").read_text())
    assert r["serves"] == 2 and r["region"] == "forehand"
    assert _not_blank(out / "launcher_forehand.png")


def test_a_commands_plot_is_the_redraw_of_its_json(tmp_path):
    """`--plot` draws from the JSON the command writes: `ttbot figures` on that JSON gives the same PNG."""
    data, out = tmp_path / "data", tmp_path / "out"
    png = tmp_path / "direct.png"
    assert cli.main(["--no-progress", "eval", "launcher", "--serves", "2", "--workers", "1",
                     "--json", str(data / "launcher_forehand.json"), "--plot", str(png)]) == 0
    assert cli.main(["figures", "--data", str(data), "--out", str(out), "--only", "launcher_forehand"]) == 0
    assert png.read_bytes() == (out / "launcher_forehand.png").read_bytes()


def test_wilson_interval_is_the_projects():
    from ttbot.anticipation.cross_validation import wilson95 as reference

    k, n = np.array([0, 3, 17, 20, 99]), np.array([20, 20, 20, 20, 100])
    lo, hi = wilson95(k, n)
    np.testing.assert_allclose(np.c_[lo, hi], [reference(int(a), int(b)) for a, b in zip(k, n)], atol=1e-12)
