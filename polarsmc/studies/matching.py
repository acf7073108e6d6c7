"""Gains of the comparison controllers matched to the paper's by settling time.

:mod:`polarsmc.laws.kanayama` states one rule for the gains of every comparison
controller: a one-parameter family is scaled by ``lambda`` until its settling time (the
distance stays within 5 cm; f = 0; continuous system) on the scenario it is compared on
equals the paper's controller's there, found by bisection.  This module is that rule:

* :data:`FAMILIES`, the one-parameter family of each controller
  (:func:`family_options` builds the options of one member);
* :func:`settling_time` of one run without disturbance;
* :func:`match_lambda`, the bisection (:func:`scipy.optimize.brentq`);
* :func:`matched_default`, ``lambda`` rounded to two digits, which is how the defaults of
  :class:`~polarsmc.sim.params.Dixon` and :class:`~polarsmc.sim.params.Aicardi` were
  chosen (``MATCHED_ON`` names the scenario of each).
"""

from __future__ import annotations

from dataclasses import replace

from ..model.scenarios import scenario
from ..sim.params import Aicardi, Dixon, Disturbance, Kanayama, Options
from ..sim.simulate import simulate
from .store import stored

__all__ = ["CONT", "NO_DISTURBANCE", "FAMILIES", "MATCHED_ON", "family_options",
           "settling_time", "match_lambda", "matched_default"]

CONT = Options(system="continuous")
NO_DISTURBANCE = Disturbance(kind="none")


def _kanayama(lam):
    return {"kanayama": Kanayama(kx=lam, ky=lam**2, kth=2 * lam, kv=10 * lam)}


def _dixon(lam):
    return {"dixon": Dixon(k1=lam, k2=lam, alpha1=lam, eps1=0.02, kv=100 * lam)}


def _aicardi(lam):
    return {"aicardi": Aicardi(gamma=lam, k=2 * lam, h=1.0, kv=10 * lam)}


#: controller -> ``lambda -> {field of Options: gains}``, the rule of each family:
#: Kanayama ``kx = lambda, kth = 2 lambda, ky = kth**2 / 4, kv = 10 lambda``; Dixon
#: ``k1 = k2 = alpha1 = lambda, eps1 = 0.02, kv = 100 lambda``; Aicardi ``gamma =
#: lambda, k = 2 lambda, h = 1, kv = 10 lambda``.
FAMILIES = {"kanayama": _kanayama, "dixon": _dixon, "aicardi": _aicardi}

#: controller -> number of the scenario its family is matched on.
MATCHED_ON = {"kanayama": 1, "dixon": 1, "aicardi": 2}


def family_options(controller: str, lam: float, options: Options = CONT) -> Options:
    """Options that run ``controller`` with the member ``lam`` of its family.

    Parameters
    ----------
    controller : {"kanayama", "dixon", "aicardi"}
        A key of :data:`FAMILIES`.
    lam : float
        The family's scale ``lambda`` (> 0).
    options : Options
        Everything else (default: the continuous system).

    Returns
    -------
    Options
        ``options`` with ``controller`` and its gains replaced.

    Examples
    --------
    >>> family_options("aicardi", 2.0).aicardi
    Aicardi(gamma=2.0, k=4.0, h=1.0, kv=20.0)
    """
    if controller not in FAMILIES:
        raise ValueError(f"controller must be one of {sorted(FAMILIES)}, got {controller!r}")
    return replace(options, controller=controller, **FAMILIES[controller](lam))


def settling_time(options: Options, case, *,
                  disturbance: Disturbance = NO_DISTURBANCE) -> float:
    """Settling time (s) of one run of ``case``, by default without disturbance.

    Parameters
    ----------
    options : Options
        The controller and system.
    case : Case
        The run.
    disturbance : Disturbance
        Default: none.

    Returns
    -------
    float
        The summary's ``settling_time`` (the distance stays within 5 cm).
    """
    res = simulate(case, options=options, disturbance=disturbance, record_interval=None)
    return float(res.summary()["settling_time"].iloc[0])


@stored("match_lambda")
def match_lambda(controller: str, case=None, *, options: Options = CONT,
                 bracket: tuple[float, float] = (1.0, 3.0), xtol: float = 1e-3) -> float:
    """The ``lambda`` at which ``controller``'s family settles on ``case`` when the paper's
    controller does (bisection by :func:`scipy.optimize.brentq`).

    Parameters
    ----------
    controller : {"kanayama", "dixon", "aicardi"}
        The family (:data:`FAMILIES`).
    case : Case, optional
        Default: the scenario of :data:`MATCHED_ON`.
    options : Options
        The system both controllers run in (default: continuous); its own controller is
        the reference, usually the paper's.
    bracket : (float, float)
        Interval of ``lambda`` with a sign change of the difference of settling times.
    xtol : float
        Absolute tolerance on ``lambda``.

    Returns
    -------
    float
        The matched ``lambda``.
    """
    from scipy.optimize import brentq

    case = scenario(MATCHED_ON[controller]) if case is None else case
    target = settling_time(options, case)
    return brentq(lambda x: settling_time(family_options(controller, x, options), case)
                  - target, *bracket, xtol=xtol)


def matched_default(controller: str) -> float:
    """``lambda`` of the package's default gains re-derived from the rule: the family
    matched on its scenario (:data:`MATCHED_ON`), rounded to two digits.

    Parameters
    ----------
    controller : {"kanayama", "dixon", "aicardi"}
        The family.

    Returns
    -------
    float
        ``round(match_lambda(controller), 2)``.
    """
    return round(match_lambda(controller, xtol=1e-4), 2)
