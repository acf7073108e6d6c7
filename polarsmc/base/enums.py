"""Integer codes for every discrete choice and outcome, shared by Python and compiled code.

numba compiles :class:`enum.IntEnum` members to plain integers, so the kernel compares
``mode == Mode.HEADING`` rather than a magic number, and a result's integer columns decode
with the same names.

Examples
--------
>>> Mode(2).label
'heading'
>>> Status.DIVERGED.label
'diverged'
>>> Derivative.from_name("exact") is Derivative.EXACT
True
>>> Origin.names()
('cartesian', 'freeze', 'joint')

Each discrete option's names are defined here once: the parameters validate against
:meth:`~_Named.names` (:data:`polarsmc.sim.params.DERIVATIVES` and its siblings are these
tuples), the compiled code receives :meth:`~_Named.from_name`'s integer, and the command
line offers the same names as its ``choices``.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = ["Mode", "Status", "Signum", "Derivative", "Origin", "Controller", "System",
           "DisturbanceKind", "Provenance", "about"]


class _Named(IntEnum):
    """An IntEnum whose lower-case name is the word the Python API uses."""

    @property
    def label(self) -> str:
        """The member's word in the Python API (its name in lower case)."""
        return self.name.lower()

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The members' :attr:`label`, in the order of their codes.

        Returns
        -------
        tuple of str
        """
        return tuple(m.label for m in cls)

    @classmethod
    def from_name(cls, name: str):
        """The member whose name is ``name`` in any case (:exc:`KeyError` if none).

        Parameters
        ----------
        name : str
            One of :meth:`names`.

        Returns
        -------
        _Named
        """
        return cls[name.upper()]


class Mode(_Named):
    """Table I's rows, and the baseline that bypasses the supervisor."""

    POSITION = 0    #: position controller (17)/(20), v_r >= 0
    REVERSE = 1     #: position controller (32)/(33), v_r < 0 (the N-surface)
    HEADING = 2     #: heading-direction controller (34)/(35)
    BASELINE = 3    #: a comparison controller; no supervisor

    @property
    def label(self) -> str:
        return _MODE_LABELS[self]


_MODE_LABELS = {0: "position (v_r >= 0)", 1: "position (v_r < 0)", 2: "heading",
                3: "baseline"}


class Status(_Named):
    """How a run ended."""

    OK = 0          #: reached the horizon with finite, bounded state and input
    DIVERGED = 1    #: state or input non-finite or beyond ``Options.diverge_bound``
    SINGULAR = 2    #: the exact reading's determinant fell below ``Options.det_tol``
    STALLED = 3     #: the continuous system's step collapsed (floor or budget)


class Signum(_Named):
    """What replaces sgn(x) in the surfaces and laws."""

    SAT = 0         #: sat(x / boundary_layer), Section IV
    SIGN = 1        #: the signum of the theory


class Derivative(_Named):
    """Reading of the implicit d/dt |s_theta| in (20), (33)."""

    KINEMATIC = 0   #: along the kinematics only (drops omega_e_dot)
    EXACT = 1       #: keeps omega_c_dot = u2 - f2 and solves for u
    BACKWARD = 2    #: a backward difference of |s_theta| over one control period


class Origin(_Named):
    """Reading of Section IV's rule "all rates zero for rho_c, rho_r < rho_eps"."""

    CARTESIAN = 0   #: never hold the robot
    FREEZE = 1      #: integrate (11), rates zero while rho_c < rho_eps
    JOINT = 2       #: hold only while robot and stopped reference are both inside


class Controller(_Named):
    """Which controller drives the plant."""

    CHWA = 0        #: Table I's three sliding-mode controllers
    KANAYAMA = 1    #: Kanayama et al.'s tracking law (:mod:`polarsmc.laws.kanayama`)
    DIXON = 2       #: Dixon et al.'s unified tracking and regulation controller
    AICARDI = 3     #: Aicardi et al.'s polar posture stabiliser
    REPAIRED = 4    #: Table I with k0 < 1/sqrt(2) and the exact reading (a repair)
    VELOCITY = 5    #: a sliding surface on the velocity error (:mod:`polarsmc.laws.velocity`)


class System(_Named):
    """Which closed loop is simulated."""

    SAMPLED = 0     #: the law sampled every dt with a zero-order hold
    CONTINUOUS = 1  #: the law at every instant, adaptive Dormand-Prince 5(4)


class DisturbanceKind(_Named):
    """Which disturbance ``f`` acts (:class:`polarsmc.sim.params.Disturbance`)."""

    GAUSSIAN = 0    #: Section IV's independent normal draws
    CLIPPED = 1     #: the same draws clipped to ``|f_i| <= bound``
    NONE = 2        #: f = 0
    CONSTANT = 3    #: f = (bound, bound)
    SINE = 4        #: f = bound (sin w t, cos w t)
    WORST = 5       #: f = -bound sgn(A^T s), set by the loop from the state


class Provenance(_Named):
    """Where a parameter's value comes from, against the paper (the parameter table,
    :func:`polarsmc.sim.params.parameter_table`)."""

    STATED = 0       #: the paper gives the value and our default equals it
    DEPARTS = 1      #: the paper gives a value and we deliberately use another
    UNSPECIFIED = 2  #: a simulation needs it, the paper does not give it: our choice
    OURS_ONLY = 3    #: a parameter of a tool beyond the paper
    TABLE_II = 4     #: a scenario's data, compared with Table II entry by entry

    @property
    def label(self) -> str:
        return _PROVENANCE_LABELS[self]


_PROVENANCE_LABELS = {0: "stated", 1: "departs", 2: "unspecified", 3: "ours only",
                      4: "Table II"}


def about(symbol: str, unit: str, provenance: Provenance, source: str, paper=None) -> dict:
    """The metadata of a parameter's dataclass field: its row of the parameter table
    (:func:`polarsmc.sim.params.parameter_table`).

    Parameters
    ----------
    symbol : str
        The paper's symbol, or what the parameter is where the paper has none.
    unit : str
        Its unit (the radian counts as 1).
    provenance : Provenance
        Where its value comes from.
    source : str
        Where the paper gives it, or what it says instead.
    paper : object, optional
        The paper's value, for ``STATED`` and ``DEPARTS``.

    Returns
    -------
    dict
        ``symbol``, ``unit``, ``provenance``, ``source`` and ``paper``.

    Examples
    --------
    >>> about("k_1", "1/s", Provenance.STATED, "Sec. IV", 2.0)["provenance"].label
    'stated'
    """
    return {"symbol": symbol, "unit": unit, "provenance": Provenance(provenance),
            "source": source, "paper": paper}
