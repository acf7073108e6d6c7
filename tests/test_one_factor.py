"""The one-factor-at-a-time maps: each family changes one factor and holds the others."""

import numpy as np
import pytest

from polarsmc.studies.one_factor import (VARIANTS, Variant, one_factor_maps,
                                         one_factor_table, variant_spec)
from polarsmc.studies.regions import MAPS, map_cases, map_verdict


def grid(v):
    return map_cases(variant_spec(v), n=3, headings=2)[2]


def family(name):
    return [v for v in VARIANTS if v.factor == name]


def test_the_square_fixed_family_moves_only_the_reference():
    vs = family("square fixed")
    first = grid(vs[0])
    refs = {variant_spec(v).reference.start.rho for v in vs}
    assert len(refs) == len(vs)                      # the reference moves ...
    for v in vs[1:]:                                 # ... the starts do not
        assert np.allclose(grid(v).to_numpy(), first.to_numpy())
    # the foil: the moved-out family's starts move with the reference
    a, b = (grid(v) for v in family("moved out"))
    assert not np.allclose(a[["x0", "y0"]].to_numpy(), b[["x0", "y0"]].to_numpy())


def test_the_moved_out_family_keeps_the_starts_relative_to_the_reference():
    a, b = family("moved out")
    sa, sb = variant_spec(a), variant_spec(b)
    shift = np.subtract(sb.reference.start.cartesian()[:2], sa.reference.start.cartesian()[:2])
    ga, gb = grid(a), grid(b)
    assert np.allclose(gb[["x0", "y0"]].to_numpy() - ga[["x0", "y0"]].to_numpy(), shift)
    assert np.allclose(ga["theta0"], gb["theta0"])   # both radial: the same headings
    assert sa.reference.start.theta == sb.reference.start.theta


@pytest.mark.parametrize("name", ["turned, 1 m", "turned, 50 m"])
def test_the_turned_families_turn_only_the_reference_s_heading(name):
    specs = [variant_spec(v) for v in family(name)]
    starts = {(s.reference.start.rho, s.reference.start.phi) for s in specs}
    assert len(starts) == 1
    turns = [s.reference.start.theta - s.reference.start.phi for s in specs]
    assert turns == pytest.approx([0, np.pi / 4, np.pi / 2])
    # the heading errors at the start are the same in every map of the family
    errs = [np.mod(grid(v)["theta0"] - s.reference.start.theta, 2 * np.pi).to_numpy()
            for v, s in zip(family(name), specs)]
    assert all(np.allclose(e, errs[0]) for e in errs)


def test_the_tangential_line_50_m_out_is_the_far_line_map():
    far = variant_spec(family("turned, 50 m")[-1])
    ref, ours = MAPS["far-line"].reference.start, far.reference.start
    assert (ours.rho, ours.phi) == (ref.rho, ref.phi) and ours.theta == pytest.approx(ref.theta)
    assert variant_spec(family("moved out")[0]).reference == MAPS["line"].reference


def test_shared_maps_are_one_study():
    """Two families' common map (Scenario 1's line) has one name, so one stored entry."""
    names = {variant_spec(v).name for v in VARIANTS}
    assert len(names) == len(VARIANTS) - 3     # the 1 m line thrice, the 50 m ray twice


def test_the_table_reads_each_variant_s_own_map():
    vs = [family("moved out")[0], family("turned, 1 m")[-1]]
    maps = one_factor_maps(n=2, headings=2, variants=vs)
    t = one_factor_table(maps, vs)
    for v in vs:
        m = map_verdict(maps[(v.factor, v.level)])
        row = t.loc[(v.factor, v.level)]
        assert row["converged"] == m["converged"] and row["undetermined"] == m["undetermined"]
        assert row["rho_r0"] == v.distance and row["heading turn"] == v.turn
    # the foil: a variant that is not in the maps is not made up
    with pytest.raises(KeyError):
        one_factor_table(maps, [Variant("moved out", "7 m", 7.0)])
