"""Table II of the paper as data: the six scenarios."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..base.validation import ParameterError, show
from .reference import Posture, Reference
from .case import Case

__all__ = ["Scenario", "scenario", "scenarios", "scenario5_toward_origin", "TABLE_II"]

_PI = math.pi

#: Table II as printed: (v_r, omega_r, reference posture, robot posture, description, figure).
TABLE_II = {
    1: (5.0, 0.0, (1.0, _PI / 4, _PI / 4), (27.3, 2.38, -0.38), "a straight line", "Fig. 1"),
    2: (0.0, 0.0, (20.0, 0.0, _PI / 2), (37.3, 2.38, -0.38), "a point outside the origin",
        "Fig. 2"),
    3: (5.0, -0.1, (1.0, _PI / 4, _PI / 2), (7.3, 2.38, -0.38), "a curve", "Fig. 3(a)"),
    4: (-12.0, 0.8, (35.0, _PI / 4, -_PI / 4), (37.3, 2.38, -0.38), "a circle", "Fig. 3(b)"),
    5: (5.0, 0.0, (30.0, _PI / 4, _PI / 4), (17.3, 2.38, -0.38), "a path toward the origin",
        "Fig. 3(c)"),
    6: (4.0, 0.0, (25.0, _PI / 2, 0.0), (0.0, 0.0, 0.0),
        "a straight line with initial robot position at origin", "Fig. 3(d)"),
}


@dataclass(frozen=True)
class Scenario(Case):
    """A row of Table II: a :class:`~polarsmc.model.case.Case` with its number and figure.

    Parameters
    ----------
    reference, robot, velocity, duration, label
        As in :class:`~polarsmc.model.case.Case`.
    number : int
        The row of Table II (1 to 6).
    description : str
        The paper's words for the reference ("a straight line", ...).
    figure : str
        The figure of the paper that shows it ("Fig. 1", ...).

    Examples
    --------
    >>> s = scenario(2)
    >>> s.number, s.description, s.label
    (2, 'a point outside the origin', 'Scenario 2')
    """

    number: int = 0
    description: str = ""
    figure: str = ""


def scenario(number: int, *, duration: float = 30.0) -> Scenario:
    """Scenario ``number`` of Table II.

    Parameters
    ----------
    number : int
        1 to 6.
    duration : float
        Horizon (s); the paper's figures show 30 s.

    Returns
    -------
    Scenario

    Examples
    --------
    >>> s = scenario(4)
    >>> s.reference.v, s.robot.rho, s.figure
    ((-12.0,), 37.3, 'Fig. 3(b)')
    """
    if isinstance(number, bool) or number not in TABLE_II:
        raise ParameterError(f"scenario must be one of 1-6, got {show(number)}")
    v, w, ref, robot, text, fig = TABLE_II[number]
    return Scenario(reference=Reference.constant(Posture(*ref), v, w), robot=Posture(*robot),
                    duration=duration, label=f"Scenario {number}", number=number,
                    description=text, figure=fig)


def scenarios(numbers=range(1, 7), *, duration: float = 30.0) -> list[Scenario]:
    """Several scenarios of Table II.

    Parameters
    ----------
    numbers : iterable of int
        Which (default all six).
    duration : float
        Horizon (s).

    Returns
    -------
    list of Scenario
    """
    return [scenario(n, duration=duration) for n in numbers]


def scenario5_toward_origin(*, duration: float = 30.0) -> Scenario:
    """Scenario 5 with the reference heading *toward* the origin (theta_r(0) = 5 pi / 4).

    As printed, Table II gives theta_r(0) = phi_r(0) = pi/4, so the reference drives radially
    *away* from the origin, although the text calls it "a path toward the origin" and says the
    distance from the origin becomes small.  Turning the heading by pi is the smallest change
    that matches the text; the reference then reaches ``rho_eps`` after about 6 s and stops.

    Parameters
    ----------
    duration : float
        Horizon (s).

    Returns
    -------
    Scenario
    """
    v, w, ref, robot, _, fig = TABLE_II[5]
    return Scenario(reference=Reference.constant(Posture(ref[0], ref[1], ref[2] + _PI), v, w),
                    robot=Posture(*robot), duration=duration,
                    label="Scenario 5 (toward the origin)", number=5,
                    description="a path toward the origin (theta_r(0) turned by pi)", figure=fig)
