"""The six scenarios of Table II run under several laws, systems or disturbances, as
one table: the loops of the book's chapters that compare laws on the same six runs.

* :func:`six_scenarios`: the summaries of the six scenarios for each variant, with the
  book's verdict ``converged``, stacked and indexed by the variant's name and the
  scenario's number;
* :func:`disturbance_verdicts`: for each law and each kind of disturbance at a bound,
  the status and verdict of each scenario, as text (``"ok (yes)"``).
"""

from __future__ import annotations

from ..model.scenarios import scenarios
from ..sim.params import Disturbance
from ..sim.simulate import simulate
from .experiments import CONVERGED, Tolerance

__all__ = ["six_scenarios", "disturbance_verdicts"]


def six_scenarios(variants: dict, *, names=("variant",), disturbance: Disturbance | None = None,
                  tolerance: Tolerance = CONVERGED, numbers=range(1, 7),
                  index: str = "scenario"):
    """Run the scenarios ``numbers`` for each variant and stack their summaries.

    Parameters
    ----------
    variants : dict
        Keys name the variants (a tuple of as many parts as ``names``, or a string when
        ``names`` has one), values are their :class:`~polarsmc.sim.params.Options`.
    names : tuple of str
        The names of the key's parts, the first levels of the result's index.
    disturbance : Disturbance, optional
        Default: none.
    tolerance : Tolerance
        What counts as converged.
    numbers : iterable of int
        Which scenarios.
    index : str
        The last level of the index: ``"scenario"`` (the scenario's number) or
        ``"label"`` (``"Scenario i"``).

    Returns
    -------
    DataFrame
        The summary columns of :meth:`~polarsmc.sim.result.SimResult.summary` and
        ``converged``, indexed by ``names`` and ``index``.

    Examples
    --------
    >>> from polarsmc import Options
    >>> t = six_scenarios({"1 kHz": Options()}, numbers=[1])
    >>> t.index.names, bool(t.loc[("1 kHz", 1), "converged"])
    (FrozenList(['variant', 'scenario']), True)
    """
    import pandas as pd

    disturbance = Disturbance(kind="none") if disturbance is None else disturbance
    numbers = list(numbers)
    parts = []
    for key, options in variants.items():
        s = simulate(scenarios(numbers), options=options, disturbance=disturbance,
                     record_interval=None).summary()
        s["converged"] = tolerance.met(s)
        for name, value in zip(names, key if isinstance(key, tuple) else (key,)):
            s[name] = value
        s["scenario"] = numbers
        parts.append(s)
    if index not in ("scenario", "label"):
        raise ValueError(f"index must be 'scenario' or 'label', got {index!r}")
    return pd.concat(parts).set_index([*names, index])


def disturbance_verdicts(laws: dict, kinds, *, bound: float = 0.5,
                         tolerance: Tolerance = CONVERGED, numbers=range(1, 7)):
    """Each scenario's status and verdict under each kind of disturbance, for each law.

    Parameters
    ----------
    laws : dict
        Names of laws to their :class:`~polarsmc.sim.params.Options`.
    kinds : iterable of str
        Disturbance kinds, each at ``bound`` and with the ``Disturbance`` defaults.
    bound : float
        The disturbance's bound ``f_m``.
    tolerance : Tolerance
        What counts as converged.
    numbers : iterable of int
        Which scenarios.

    Returns
    -------
    DataFrame
        Indexed by ``law`` and ``disturbance``, one column per scenario (``"Scenario
        i"``), each cell ``"<status> (yes)"`` if the run converged, ``"<status> (no)"``
        if not.
    """
    import pandas as pd

    numbers = list(numbers)
    rows = {}
    for name, options in laws.items():
        for kind in kinds:
            s = simulate(scenarios(numbers), options=options,
                         disturbance=Disturbance(kind=kind, bound=bound),
                         record_interval=None).summary()
            rows[(name, kind)] = [f"{st} ({'yes' if ok else 'no'})" for st, ok
                                  in zip(s["status"], tolerance.met(s))]
    out = pd.DataFrame(rows, index=[f"Scenario {i}" for i in numbers]).T
    out.index.names = ["law", "disturbance"]
    return out
