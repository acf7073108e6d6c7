"""Refinement checks of region maps: the same system leaves every outcome unchanged, and
the check sees a changed one."""

import numpy as np
import pytest

from polarsmc import Options
from polarsmc.studies.refinement import (longer_horizon, map_sweep, moved_cells, refine_map,
                                         refine_maps, refinement_cells, region_maps,
                                         verdict_table)
from polarsmc.studies.regions import map_verdict, region_map

CELLS = [0, 3, 5, 9]


@pytest.fixture(scope="module")
def line():
    return region_map("line", n=2)


def test_refinement_cells_are_distinct_reproducible_and_in_range():
    a, b = refinement_cells(64, 20, seed=3), refinement_cells(64, 20, seed=3)
    assert np.array_equal(a, b) and len(set(a)) == 20 and a.max() < 64
    assert not np.array_equal(a, refinement_cells(64, 20, seed=4))


def test_the_same_system_changes_no_outcome_and_a_changed_outcome_is_seen(line):
    refined, share = refine_map(line, "line", Options(), n=2, cells=CELLS)
    assert share == 1.0 and list(refined.index) == CELLS
    assert moved_cells(line, refined).empty
    # the foil: one cell's recorded outcome altered
    altered = line.copy()
    altered.loc[3, "kind"] = "bogus"
    assert refine_map(altered, "line", Options(), n=2, cells=CELLS)[1] == 0.75
    moved = moved_cells(altered, refined)
    assert list(moved.index) == [3]
    assert list(moved.iloc[0][["before", "after"]]) == ["bogus", line.loc[3, "kind"]]
    assert moved.iloc[0]["theta_e0"] == line.loc[3, "theta_e0"]


def test_many_maps_keep_what_is_known_and_refine_only_the_named_variants(line):
    tables = region_maps({("1 kHz",): Options()}, n=2, maps=("line", "circle"),
                         known={("line", "1 kHz"): line})
    assert tables[("line", "1 kHz")] is line and len(tables[("circle", "1 kHz")]) == 16
    v = verdict_table(tables, ["map", "system"])
    assert v.index.names == ["map", "system"]
    assert v.loc[("circle", "1 kHz"), "converged"] == \
        map_verdict(tables[("circle", "1 kHz")])["converged"]
    refined, unchanged = refine_maps(tables, {("1 kHz",): Options()}, n=2, cells=CELLS)
    assert set(unchanged) == set(tables) and set(unchanged.values()) == {1.0}
    assert refine_maps(tables, {("other",): Options()}, n=2, cells=CELLS) == ({}, {})


def test_a_longer_horizon_counts_the_late_convergers(line):
    table = line.copy()
    slow = table.index[table["kind"] == "converged"][:2]
    table.loc[slow, "kind"] = "not settled"
    late = longer_horizon(table, "line", Options(), n=2, factor=2)
    assert late == {"not settled at 10 s": 2, "converged by 20 s": 2}
    # the foil: a horizon too short to converge in
    short = longer_horizon(table, "line", Options(), n=2, factor=0.01)
    assert short["converged by 0.1 s"] == 0


def test_a_map_sweep_gives_each_variants_verdict(line):
    v = map_sweep("line", {"1 ms": Options(), "tight bound": Options(diverge_bound=100.0)},
                  n=2)
    assert list(v.index) == ["1 ms", "tight bound"]
    assert v.loc["1 ms", "converged"] == map_verdict(line)["converged"]
    # the variant is used: with inputs beyond 100 counted as divergence, runs diverge
    # (a bound below the starts themselves is refused: simulate checks it first)
    assert v.loc["tight bound", "diverged"] > v.loc["1 ms", "diverged"]
