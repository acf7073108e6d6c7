"""One closed-loop run: :class:`Case`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..base.validation import ParameterError, check_finite, check_positive
from .reference import Posture, Reference

__all__ = ["Case"]


@dataclass(frozen=True)
class Case:
    """One closed-loop run: a reference, the robot's initial posture and velocities.

    Parameters
    ----------
    reference : Reference
        The reference robot of (12).
    robot : Posture
        The robot's initial posture ``(rho_c, phi_c, theta_c)``.  At ``rho_c = 0`` the polar
        angle is undefined; the given ``phi_c`` is then taken as its initial value.
    velocity : sequence of float
        Initial ``(v_c, omega_c)``, a sequence (or 1-D array) of two finite numbers (not
        a mapping, set or string); the paper does not give them, we start at rest.
    duration : float
        Horizon (s) used when :func:`~polarsmc.sim.simulate.simulate` is not given one.
    label : str
        Name carried into the result's tables.

    Examples
    --------
    >>> from polarsmc import Posture, Reference
    >>> c = Case(Reference.constant(Posture(1, 0, 0), v=1, omega=0), Posture(2, 0, 0))
    >>> c.velocity, c.duration
    ((0.0, 0.0), 30.0)
    """

    reference: Reference
    robot: Posture
    velocity: tuple = (0.0, 0.0)
    duration: float = 30.0
    label: str = ""

    def __post_init__(self):
        if not isinstance(self.reference, Reference):
            raise ParameterError("case reference must be a Reference")
        if not isinstance(self.robot, Posture):
            raise ParameterError("case robot must be a Posture")
        raw = self.velocity
        ordered = (isinstance(raw, np.ndarray) and raw.ndim == 1
                   or isinstance(raw, Sequence) and not isinstance(raw, (str, bytes)))
        if not ordered or len(raw) != 2:
            raise ParameterError("initial velocity must be a sequence of two numbers "
                                 f"(v_c, omega_c), got {type(raw).__name__} {raw!r:.60}")
        vel = tuple(check_finite("initial velocity", x) for x in raw)
        if not isinstance(self.label, str):
            raise ParameterError("case label must be a str")
        object.__setattr__(self, "velocity", vel)
        object.__setattr__(self, "duration", check_positive("duration", self.duration))
