"""The scenario figures show the transient and draw angles without wrap jumps.

Each check is made on the matplotlib objects the plot functions return (Agg backend), and
each names the input that would make it fail: a wrapping signal, a spike at t = 0.
"""

import dataclasses
import inspect

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from numpydoc.docscrape import NumpyDocString  # noqa: E402

from polarsmc.outputs import plotting
from polarsmc import scenario, simulate  # noqa: E402
from polarsmc.model.dynamics import Robot, wheel_torques  # noqa: E402
from polarsmc.base.enums import Mode  # noqa: E402
from polarsmc.sim.layout import SIGNALS  # noqa: E402
from polarsmc.outputs.plotting import (errors_plot, modes_plot, scenario_figure,  # noqa: E402
                               torques_plot, transient_window, unwrapped,
                               velocities_plot, xy_plot)


@pytest.fixture(scope="module")
def runs():
    """Scenario 2 (heading mode after 4 s) and Scenario 4 (v_c down to -218 m/s, theta_e
    through -pi), 12 s each."""
    return simulate([scenario(2), scenario(4)], seed=0, duration=12.0, record_interval=0.01)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _axes(fig, label):
    found = [ax for ax in fig.axes if ax.get_label() == label]
    assert len(found) == 1, f"{label!r}: {[a.get_label() for a in fig.axes]}"
    return found[0]


def _sawtooth(result, run=0):
    """``result`` with theta_e and phi_e replaced by angles that wrap every pi seconds."""
    signals = result.signals.copy()
    t = result.time
    signals[run, :, SIGNALS.index("theta_e")] = np.angle(np.exp(2j * t))
    signals[run, :, SIGNALS.index("phi_e")] = np.angle(np.exp(-3j * t))
    return dataclasses.replace(result, signals=signals)


def test_the_recorded_theta_e_wraps(runs):
    """The precondition of the checks below: the input does jump by about 2 pi."""
    for run in (0, 1):
        assert np.abs(np.diff(runs["theta_e"][run])).max() > 6.0


def test_theta_e_is_drawn_without_jumps(runs):
    for run in (0, 1):
        fig = scenario_figure(runs, run)
        for part in ("transient", "rest"):
            y = _axes(fig, f"theta_e {part}").lines[0].get_ydata()
            assert np.abs(np.diff(y)).max() < np.pi, (run, part)
        ax = errors_plot(runs, run, "theta_e")
        assert np.abs(np.diff(ax.lines[0].get_ydata())).max() < np.pi


def test_every_drawn_angle_is_the_unwrapped_signal(runs):
    """A sawtooth that wraps every pi s (2 pi/3 s) is drawn as a line of slope 2 (-3)."""
    r = _sawtooth(runs)
    raw = r["theta_e"][0]
    assert (np.abs(np.diff(raw)) > np.pi).sum() >= 3
    for which, slope in (("theta_e", 2.0), ("phi_e", -3.0)):
        y = errors_plot(r, 0, which).lines[0].get_ydata()
        np.testing.assert_allclose(np.diff(y), slope * np.diff(r.time), atol=1e-9)
        np.testing.assert_allclose(y, unwrapped(r, which), atol=0)
    rho = unwrapped(r, "rho_e")            # not an angle: returned as recorded
    np.testing.assert_array_equal(rho, r["rho_e"][0])


def test_unwrapping_keeps_the_start_and_ends_a_whole_turn_off(runs):
    line, raw = unwrapped(runs, "theta_e", 1), runs["theta_e"][1]
    assert line[0] == raw[0]
    turns = (line[-1] - raw[-1]) / (2 * np.pi)
    assert abs(turns - round(turns)) < 1e-9 and round(turns) == -1


def test_a_window_near_a_whole_turn_is_drawn_next_to_zero_and_labelled(runs):
    fig = scenario_figure(runs, 1)
    ax = _axes(fig, "theta_e rest")
    assert r"2\pi" in ax.get_ylabel()
    assert np.abs(ax.lines[0].get_ydata()).max() < 0.01
    assert r"2\pi" not in _axes(fig, "theta_e transient").get_ylabel()


def test_the_zoom_covers_the_transient(runs):
    summary = runs.summary()
    for run in (0, 1):
        t_z = transient_window(runs, run)
        settle = summary.loc[run, ["settling_time", "heading_settling_time"]].max()
        assert settle <= t_z < runs.t_end[run]
        fig = scenario_figure(runs, run)
        for name in ("rho_e", "phi_e", "theta_e", "velocities"):
            left, right = _axes(fig, f"{name} transient"), _axes(fig, f"{name} rest")
            assert left.get_xlim() == (0.0, t_z)
            assert right.get_xlim() == (t_z, runs.t_end[run])
            assert left.lines[0].get_xdata().max() <= t_z + 1e-9
            assert right.lines[0].get_xdata().min() >= t_z - 1e-9


def test_the_spike_is_inside_the_zoom_and_the_rest_is_not_squeezed(runs):
    """Scenario 4's v_c dips to about -218 m/s in the first 0.1 s and then holds -12."""
    fig = scenario_figure(runs, 1)
    left, right = _axes(fig, "velocities transient"), _axes(fig, "velocities rest")
    v = runs["v"][1]
    assert v.min() < -200.0
    lo, hi = left.get_ylim()
    assert lo <= v.min() and hi >= v.max()
    lo, hi = right.get_ylim()
    assert hi - lo < 0.2 * np.abs(v).max()        # its own scale, not the spike's
    assert lo < -12.0 < hi


def test_the_heading_switch_of_scenario_2_is_inside_the_zoom(runs):
    t_switch = runs.time[np.argmax(runs["mode"][0] == Mode.HEADING)]
    assert 0.0 < t_switch < transient_window(runs, 0)


def test_the_torque_transient_has_a_log_axis(runs):
    tau = wheel_torques(runs, 1, Robot())
    assert np.abs(tau).max() > 1000.0
    fig = scenario_figure(runs, 1, torques=tau)
    assert _axes(fig, "torques transient").get_yscale() == "symlog"
    assert _axes(fig, "torques rest").get_yscale() == "linear"
    assert torques_plot(runs, tau, 1).get_ylabel() == "torque (N m)"


def test_without_a_transient_every_panel_spans_the_run(runs):
    fig = scenario_figure(runs, 1, transient=None)
    for name in ("rho_e", "phi_e", "theta_e", "velocities"):
        assert _axes(fig, f"{name} whole").get_xlim() == (0.0, runs.t_end[1])
    fig = scenario_figure(runs, 1, transient=5.0)
    assert _axes(fig, "rho_e transient").get_xlim() == (0.0, 5.0)
    with pytest.raises(ValueError, match="transient"):
        scenario_figure(runs, 1, transient=-1.0)


def test_transient_window_of_a_run_that_never_settles_is_the_run():
    short = simulate(scenario(4), seed=0, duration=0.5, record_interval=None)
    assert np.isnan(short.summary().loc[0, "settling_time"])
    assert transient_window(short) == 0.5
    with pytest.raises(ValueError, match="margin"):
        transient_window(short, margin=0.0)


def test_transient_window_rounds_up_the_later_settling_time(runs):
    row = runs.summary().loc[0]
    settle = max(row["settling_time"], row["heading_settling_time"])
    assert transient_window(runs, 0, margin=1.0, step=0.5) == np.ceil(settle / 0.5) * 0.5
    assert transient_window(runs, 0, margin=100.0) == runs.t_end[0]


def test_the_older_calls_still_work(runs):
    """Chapters and the CLI call these positionally."""
    _, axes = plt.subplots(1, 3)
    assert xy_plot(runs, 0, axes[0]) is axes[0]
    assert errors_plot(runs, 0, "rho_e", axes[1]) is axes[1]
    assert velocities_plot(runs, 0, axes[2]) is axes[2]
    assert scenario_figure(runs, run=0).get_suptitle() == "Scenario 2"
    with pytest.raises(ValueError, match="which"):
        errors_plot(runs, 0, "rho")


def test_every_axis_has_a_unit(runs):
    fig = scenario_figure(runs, 1, torques=wheel_torques(runs, 1, Robot()))
    for ax in fig.axes:
        if ax.get_label().startswith("modes"):
            continue                             # a categorical axis: the controller
        assert "(s)" in ax.get_xlabel() or "(m)" in ax.get_xlabel(), ax.get_label()
        assert "(" in ax.get_ylabel() and ")" in ax.get_ylabel(), ax.get_label()


def test_modes_plot_draws_the_switch(runs):
    ax = modes_plot(runs, 0)
    y = ax.lines[0].get_ydata()
    assert y[0] == Mode.POSITION and y[-1] == Mode.HEADING


PUBLIC = [getattr(plotting, n) for n in plotting.__all__
          if inspect.isfunction(getattr(plotting, n))]


@pytest.mark.parametrize("func", PUBLIC, ids=lambda f: f.__name__)
def test_every_plotting_function_documents_its_arguments(func):
    doc = NumpyDocString(inspect.getdoc(func) or "")
    documented = {n.strip() for p in doc["Parameters"] for n in p.name.split(",")}
    missing = set(inspect.signature(func).parameters) - documented
    assert not missing, f"{func.__name__}: {missing}"
    assert doc["Returns"], func.__name__


def test_sensitivity_plot_writes_each_cell_and_marks_the_paper_and_the_short_cells():
    import pandas as pd

    from polarsmc.outputs.plotting import sensitivity_plot

    idx = pd.MultiIndex.from_product([[1.0, 2.0], [0.1, 0.2, 0.3]], names=["q", "p"])
    frame = pd.DataFrame({"converged": [6, 6, 6, 6, 5, 6], "runs": 6,
                          "chattering": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]}, index=idx)
    fig, ax = plt.subplots()
    sensitivity_plot(frame, "chattering", ax, mark=(2.0, 0.3), fmt="{:.0f}")
    texts = {(round(t.get_position()[0]), round(t.get_position()[1])): t.get_text()
             for t in ax.texts}
    # x = q along columns, y = p along rows, in grid order
    assert texts == {(0, 0): "0", (0, 1): "1", (0, 2): "2", (1, 0): "3", (1, 1): "4",
                     (1, 2): "5"}
    hatched = [p for p in ax.patches if p.get_hatch()]
    outlined = [p for p in ax.patches if not p.get_hatch()]
    assert [p.get_xy() for p in hatched] == [(0.5, 0.5)]      # q = 2, p = 0.2: 5 of 6
    assert [p.get_xy() for p in outlined] == [(0.5, 1.5)]     # the mark
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "2"]
    plt.close(fig)


def test_region_share_plot_colours_each_start_by_its_share_of_converged_headings():
    import pandas as pd

    from polarsmc.outputs.plotting import region_share_plot

    # a 3 x 2 grid of starts, two headings each; the reference starts at (1, 1)
    xs, ys, headings = [0.0, 1.0, 2.0], [-1.0, 3.0], [0.0, np.pi]
    rows = [(x, y, th) for th in headings for x in xs for y in ys]
    table = pd.DataFrame(rows, columns=["x0", "y0", "theta0"])
    table["kind"] = "converged"
    table.loc[(table.x0 == 2.0) & (table.y0 == -1.0) & (table.theta0 == 0.0),
              "kind"] = "diverged"                    # one of its two headings
    table.loc[(table.x0 == 0.0) & (table.y0 == 3.0), "kind"] = "not settled"
    fig, ax = plt.subplots()
    mesh = region_share_plot(table, ax, title="a map")
    shares = np.asarray(mesh.get_array())
    # rows are y (upwards), columns x: a transposed or flattened grid would differ
    assert shares.tolist() == [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0]]
    assert mesh.get_clim() == (0.0, 1.0)
    marks = {ln.get_label(): (ln.get_xdata()[0], ln.get_ydata()[0]) for ln in ax.lines}
    assert marks == {"origin": (0.0, 0.0), "reference's start": (1.0, 1.0)}
    assert ax.get_title() == "a map"
    # a start that was not run is left blank, not counted as a failure
    fewer = region_share_plot(table[~((table.x0 == 1.0) & (table.y0 == 3.0))])
    assert np.ma.is_masked(np.ma.masked_invalid(fewer.get_array())[1, 1])
    plt.close(fig)
