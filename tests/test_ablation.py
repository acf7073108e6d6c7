"""The repaired law's ablations and its k0 sweep, on small maps."""

import numpy as np

from polarsmc import Options, Repaired
from polarsmc.studies.ablation import ablation, k0_sweep, point_at_horizon
from polarsmc.studies.regions import map_verdict

CONT = dict(system="continuous")


def test_the_ablation_counts_what_each_variant_converges():
    t, maps = ablation({"paper, exact": Options(derivative="exact", **CONT),
                        "repaired": Options(controller="repaired", **CONT)}, n=2)
    assert list(t.index) == ["paper, exact", "repaired"] == list(maps)
    assert t.loc["paper, exact", "six converged"] == 2      # the exact reading stops
    assert t.loc["repaired", "six converged"] == 6
    for name, table in maps.items():
        v = map_verdict(table)
        assert len(table) == 16
        assert t.loc[name, "line map"] == v["converged"]
        assert [t.loc[name, k] for k in ("diverged", "singular", "stalled")] == \
            [v["diverged"], v["singular"], v["stalled"]]


def test_the_k0_sweep_runs_each_k0_in_each_system():
    t, maps = k0_sweep([0.0, 0.7], {"continuous": CONT, "1 kHz": {}}, n=2,
                       point_k0s=(0.0,))
    assert list(t.index) == ["0.00", "0.70"] and t.index.name == "k0"
    assert set(maps) == {(k, s) for k in (0.0, 0.7) for s in ("continuous", "1 kHz")}
    assert np.allclose(t["1 - sqrt(2) k0"], [1.0, 1 - np.sqrt(2) * 0.7])
    for (k0, sy), table in maps.items():
        assert t.loc[f"{k0:.2f}", f"line, {sy}"] == map_verdict(table)["converged"]
        assert (table["D0"] >= 1 - np.sqrt(2) * k0 - 1e-12).all()   # the k0 was used
    assert np.isnan(t.loc["0.70", "point, continuous"])
    assert 0 <= t.loc["0.00", "point, continuous"] <= 1
    assert Repaired().k0 != 0.7


def test_the_point_map_at_a_longer_horizon_adds_only_runs_that_settle_late():
    from polarsmc.studies.refinement import longer_horizon
    from polarsmc.studies.regions import region_map

    t = point_at_horizon([0.0, 0.5], n=4, system="continuous")
    assert list(t.index) == ["0.00", "0.50"] and t.index.name == "k0"
    for k0 in (0.0, 0.5):
        row = t.loc[f"{k0:.2f}"]
        opt = Options(controller="repaired", repaired=Repaired(k0=k0), **CONT)
        table = region_map("point", n=4, options=opt)
        ns = int((table["kind"] == "not settled").sum())
        late = longer_horizon(table, "point", opt, n=4) if ns else \
            {"not settled at 15 s": 0, "converged by 60 s": 0}
        assert row["converged at 15 s"] == map_verdict(table)["converged"]
        assert row["converged by 60 s"] == row["converged at 15 s"] + \
            late["converged by 60 s"] / len(table)
        assert row["not settled at 60 s"] == \
            late["not settled at 15 s"] - late["converged by 60 s"]
        assert row["converged by 60 s"] <= 1.0


def test_the_point_map_labels_the_kinematic_reading_and_runs_it():
    t = point_at_horizon([0.0], n=2, kinematic=(0.0, 0.5), system="continuous")
    assert list(t.index) == ["0.00", "0.00, kinematic", "0.50, kinematic"]
    assert (t.loc["0.00"] == t.loc["0.00, kinematic"]).all()      # A = I: one law
    from polarsmc.studies.regions import region_map
    opt = Options(controller="repaired", system="continuous",
                  repaired=Repaired(k0=0.5, reading="kinematic"))
    table = region_map("point", n=2, options=opt)
    assert t.loc["0.50, kinematic", "converged at 15 s"] == \
        map_verdict(table)["converged"]
