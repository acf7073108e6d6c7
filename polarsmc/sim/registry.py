"""The controllers the simulator can run, one entry each: :data:`REGISTRY`.

An entry (:class:`ControllerSpec`) says everything the simulator needs to know about a
controller: its name (``Options.controller``) and integer code, which field of
:class:`~polarsmc.sim.params.Options` holds its own gains, how those are packed into the
floats of ``KernelOptions.law``, how many controller states it integrates and where they
start, to which cases it applies, and whether Table I's supervisor drives it.  The
compiled loops reach a controller only through the four switches at the end of this
module (:func:`comparison_control`, :func:`state_rate`, :func:`state_step`,
:func:`state_project`; a supervised controller with laws of its own, the velocity
surface, also :func:`own_laws`, :func:`supervised_control` and
:func:`supervised_worst`), so adding a controller is its law module under
:mod:`polarsmc.laws`, its gains record, its code in :class:`~polarsmc.base.enums.Controller`,
and here its entry and its branch of each switch.

The paper's law and the repaired one share the supervisor and the laws of
:mod:`polarsmc.laws.sliding`; the repaired entry differs only in its ``k0`` and
smoothing width (:meth:`ControllerSpec.law_gains`), in solving the position law exactly
(``exact``) and in refusing gains whose ``P`` does not dominate the amplified
disturbance (``check``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from numba import njit

from ..base.enums import Controller
from ..base.validation import ParameterError
from ..laws import aicardi, dixon, kanayama, velocity
from .layout import N_STATES

__all__ = ["ControllerSpec", "REGISTRY", "spec", "applies", "comparison_control",
           "own_laws", "supervised_control", "supervised_worst", "state_rate",
           "state_step", "state_project"]


@dataclass(frozen=True)
class ControllerSpec:
    """One registered controller.

    Parameters
    ----------
    name : str
        Its ``Options.controller`` name.
    code : Controller
        Its integer code in compiled code.
    title : str
        Who it is, for tables and messages.
    option : str or None
        The field of :class:`~polarsmc.sim.params.Options` that holds its own gains
        record (``None``: it uses only :class:`~polarsmc.sim.params.Gains`).
    supervised : bool
        Table I's supervisor picks its mode (the paper's laws); the others run in
        ``Mode.BASELINE`` throughout.
    n_states : int
        Controller states it integrates: 0 or :data:`~polarsmc.sim.layout.N_STATES`
        (a controller with fewer pads them with a state of rate zero).
    pack : callable, optional
        ``pack(record) -> tuple of float``: its gains as ``KernelOptions.law``.
    start : callable, optional
        ``start(case, record) -> (xc1, xc2, pc1)``: its states at t = 0 and the run's
        constant.
    applies_to : callable, optional
        ``applies_to(case) -> bool``; default every case.
    exact : bool
        It ignores ``Options.derivative`` and solves the position law exactly, unless
        its record's ``reading`` says otherwise (:meth:`derivative`).
    check : callable, optional
        ``check(record, gains)`` raises :class:`~polarsmc.ParameterError` on gains the
        controller cannot use.
    """

    name: str
    code: Controller
    title: str
    option: str | None
    supervised: bool
    n_states: int = 0
    pack: Callable | None = None
    start: Callable | None = None
    applies_to: Callable | None = None
    exact: bool = False
    check: Callable | None = None

    def __post_init__(self):
        if self.n_states not in (0, N_STATES):
            raise ValueError(f"controller {self.name!r}: n_states must be 0 or {N_STATES}")

    def record(self, options):
        """Its own gains record in ``options`` (``None`` if it has none)."""
        return None if self.option is None else getattr(options, self.option)

    def derivative(self, options) -> str:
        """The reading of ``d/dt |s_theta|`` the compiled laws use: ``Options.derivative``,
        or for a controller that solves exactly (``exact``) its record's ``reading``
        (``"exact"`` unless the record says otherwise, :attr:`Repaired.reading`)."""
        if not self.exact:
            return options.derivative
        return getattr(self.record(options), "reading", "exact")

    def law_gains(self, lg, options):
        """The compiled laws' gains ``lg`` (:class:`~polarsmc.sim.layout.LawGains`) as
        this controller uses them: the repaired controller takes its own ``k0`` and
        smoothing width; the others leave them as they are."""
        if self.code != Controller.REPAIRED:
            return lg
        r = options.repaired
        return lg._replace(k0=float(r.k0), w_theta=r.w_theta)


def _repaired_check(record, gains):
    record.check(gains)


#: Every controller the simulator runs, by ``Options.controller`` name.
REGISTRY: dict[str, ControllerSpec] = {s.name: s for s in (
    ControllerSpec("chwa", Controller.CHWA, "Chwa (2004), the paper's law", None, True),
    ControllerSpec("repaired", Controller.REPAIRED, "the repaired law (k0 < 1/sqrt 2)",
                   "repaired", True, exact=True, check=_repaired_check),
    ControllerSpec("kanayama", Controller.KANAYAMA, "Kanayama et al. (1990)", "kanayama",
                   False, pack=kanayama.pack),
    ControllerSpec("dixon", Controller.DIXON, "Dixon et al. (2001), the paper's [9]",
                   "dixon", False, n_states=2, pack=dixon.pack, start=dixon.dixon_start),
    ControllerSpec("aicardi", Controller.AICARDI, "Aicardi et al. (1995)", "aicardi", False,
                   pack=aicardi.pack, applies_to=aicardi.applies),
    ControllerSpec("velocity", Controller.VELOCITY,
                   "a sliding surface on the velocity error (Kanayama, Aicardi)",
                   "velocity", True, pack=velocity.pack),
)}


def spec(name: str) -> ControllerSpec:
    """The entry of controller ``name``.

    Parameters
    ----------
    name : str
        ``Options.controller``.

    Returns
    -------
    ControllerSpec

    Examples
    --------
    >>> spec("dixon").n_states, spec("chwa").supervised
    (2, True)
    """
    try:
        return REGISTRY[name]
    except KeyError:
        raise ParameterError(f"controller must be one of {tuple(REGISTRY)}, "
                             f"got {name!r}") from None


def applies(controller: str, case) -> bool:
    """Whether ``controller`` is defined for ``case``.

    Aicardi et al.'s law stabilises a posture: it applies only to a reference that never
    moves (``v_r = omega_r = 0`` in every segment; Scenario 2 of Table II).  The other
    controllers apply to every case (whether they converge there is another matter: no
    smooth time-invariant law, Kanayama et al.'s included, stabilises a posture).

    Parameters
    ----------
    controller : str
        One of the names in :data:`REGISTRY`.
    case : Case
        The run.

    Returns
    -------
    bool

    Examples
    --------
    >>> from polarsmc import scenario
    >>> applies("aicardi", scenario(2)), applies("aicardi", scenario(1))
    (True, False)
    """
    s = spec(controller)
    return True if s.applies_to is None else bool(s.applies_to(case))


# ------------------------------------------------------------------ the compiled switches


@njit(cache=True, inline="always")
def comparison_control(controller, x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r,
                       xc1, xc2, pc1, t, law):
    """The input ``(u1, u2, aux)`` of the unsupervised controller ``controller``;
    ``aux`` feeds its state's rate (Dixon et al.'s rotation rate ``beta``; 0 for the
    others)."""
    if controller == Controller.DIXON:
        return dixon.control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, xc1,
                             xc2, pc1, t, law)
    if controller == Controller.AICARDI:
        return aicardi.control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r,
                               xc1, xc2, pc1, t, law)
    return kanayama.control(x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r, xc1,
                            xc2, pc1, t, law)


@njit(cache=True, inline="always")
def state_rate(controller, xc1, xc2, pc1, aux, t, law):
    """The continuous system's rate of the controller's states (zero without any)."""
    if controller == Controller.DIXON:
        return dixon.state_rate(xc1, xc2, pc1, aux, t, law)
    return 0.0, 0.0


@njit(cache=True, inline="always")
def state_step(controller, xc1, xc2, pc1, aux, t, dt, law):
    """The sampled controller's states one control period on."""
    if controller == Controller.DIXON:
        return dixon.state_step(xc1, xc2, pc1, aux, t, dt, law)
    return xc1, xc2


@njit(cache=True, inline="always")
def state_project(controller, xc1, xc2, pc1, t, law):
    """The continuous system's states after an accepted step, put back on the set the
    controller keeps them on (Dixon et al.'s radius ``delta_d``)."""
    if controller == Controller.DIXON:
        return dixon.state_project(xc1, xc2, pc1, t, law)
    return xc1, xc2


@njit(cache=True, inline="always")
def own_laws(controller):
    """Whether the supervised controller ``controller`` runs laws of its own in Table I's
    modes (the velocity surface) instead of the paper's (17)-(35)."""
    return controller == Controller.VELOCITY


@njit(cache=True, inline="always")
def supervised_control(controller, mode, x, y, theta, v, omega, x_r, y_r, theta_r, v_r,
                       omega_r, gains, opt):
    """The input ``(u1, u2, s1, s2)`` of a supervised controller with its own laws
    (:func:`own_laws`) in ``mode``."""
    return velocity.control(mode, x, y, theta, v, omega, x_r, y_r, theta_r, v_r, omega_r,
                            gains, opt)


@njit(cache=True, inline="always")
def supervised_worst(controller, mode, s1, s2, bound):
    """``Disturbance(kind="worst")`` for a supervised controller with its own laws: the
    ``f`` of the box that makes ``d/dt |s|^2 / 2`` largest."""
    return velocity.worst_disturbance(s1, s2, bound)
