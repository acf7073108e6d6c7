"""The one-factor maps' figure: each position coloured by the share of its headings that
converged, undetermined positions marked."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from polarsmc.outputs.plotting import map_share_plot  # noqa: E402


def table(kinds):
    xs = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
    return pd.DataFrame({"x0": xs, "y0": [2.0] * 6, "kind": kinds})


def test_each_position_shows_the_share_of_its_headings_that_converged():
    fig, ax = plt.subplots()
    t = table(["converged", "diverged", "converged", "not settled", "diverged", "converged"])
    map_share_plot(t, ax, reference=(0.5, 2.0), title="x")
    shares = ax.collections[0].get_array()
    assert np.allclose(shares, [2 / 3, 1 / 3])
    assert np.allclose(ax.collections[0].get_offsets(), [[0.0, 2.0], [1.0, 2.0]])
    assert len(ax.collections) == 1 and ax.get_legend() is None    # nothing undetermined
    plt.close(fig)


def test_a_stalled_run_marks_its_position_undetermined():
    fig, ax = plt.subplots()
    map_share_plot(table(["converged"] * 4 + ["stalled", "converged"]), ax)
    assert len(ax.collections) == 2
    assert np.allclose(ax.collections[1].get_offsets(), [[1.0, 2.0]])
    assert "1 positions" in ax.get_legend().get_texts()[0].get_text()
    plt.close(fig)
