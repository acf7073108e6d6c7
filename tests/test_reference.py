"""The reference model's exact step against a high-precision evaluation, for every omega."""

import math

import mpmath
import numpy as np
import pytest

from polarsmc.model.reference import reference_step

def _exact(x, y, th, v, w, h):
    """The arc (or segment) as (12) integrates it, in enough digits that
    ``sin(th') - sin(th)`` keeps 40 significant ones however small ``w h`` is."""
    digits = 40 + (int(-mpmath.log10(abs(mpmath.mpf(w) * h))) if w != 0 else 0)
    with mpmath.workdps(max(digits, 40)):
        x, y, th, v, w, h = (mpmath.mpf(a) for a in (x, y, th, v, w, h))
        if w == 0:
            out = x + v * h * mpmath.cos(th), y + v * h * mpmath.sin(th), th
        else:
            th2 = th + w * h
            out = (x + v / w * (mpmath.sin(th2) - mpmath.sin(th)),
                   y - v / w * (mpmath.cos(th2) - mpmath.cos(th)), th2)
        return [float(c) for c in out]


OMEGAS = [0.0, 5e-324, 1e-320, 1e-300, 1e-100, 1e-17, -5.55e-17, 1e-14, 1e-12, 1e-9,
          1e-6, 1e-3, -0.1, 0.8, 3.0, -12.0, 1e3, 1e6]


@pytest.mark.parametrize("w", OMEGAS)
@pytest.mark.parametrize("h", [1e-3, 0.5, 30.0])
def test_reference_step_is_accurate_for_every_omega(w, h):
    x, y, th, v = 5.0 * math.cos(0.5), 5.0 * math.sin(0.5), 1.0, 1.0
    got = reference_step(x, y, th, v, w, h)
    want = _exact(x, y, th, v, w, h)
    scale = 1.0 + abs(v * h)
    for g, e in zip(got, want):
        assert math.isfinite(g)
        assert abs(g - e) <= 4e-16 * scale * (1 + abs(e)), (w, h, got, want)


def test_old_form_cancels_where_the_new_one_does_not():
    """What the issue reported: v / omega (sin th' - sin th) at omega = 1e-14 is off by
    orders of magnitude more than rounding; the chord form is not."""
    x, th, v, w, h = 0.0, 1.0, 1.0, 1e-14, 1e-3
    old = x + v / w * (math.sin(th + w * h) - math.sin(th))
    want = _exact(x, 0.0, th, v, w, h)[0]
    assert abs(old - want) > 1e-8
    assert abs(reference_step(x, 0.0, th, v, w, h)[0] - want) < 1e-18


def test_tiny_omega_run_matches_omega_zero():
    """The CLI case of the report: --wr 1e-14 must behave like --wr 0."""
    from polarsmc import Case, Disturbance, Posture, Reference, simulate

    runs = [Case(Reference.constant(Posture(5, 0.5, 1), v=1.0, omega=w), Posture(5, 0.5, 1))
            for w in (0.0, 1e-14, 1e-12, -5.55e-17, 1e-320)]
    r = simulate(runs, disturbance=Disturbance(kind="none"), record_interval=None,
                 duration=10.0)
    rows = r.summary_records()
    assert all(row["status"] == "ok" for row in rows)
    base = rows[0]
    for row in rows[1:]:
        assert abs(row["position_error"] - base["position_error"]) < 1e-9, row
        assert abs(row["final_v"] - base["final_v"]) < 1e-9, row
