"""Checking :func:`~polarsmc.sim.simulate.simulate`'s arguments, once, at the boundary.

Every failure raises :class:`~polarsmc.sim.params.ParameterError` naming the argument and the
rule; past this module the compiled core assumes valid input.
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral

import numpy as np

from ..model.case import Case
from .params import Actuators, Disturbance, Gains, Options, ParameterError, Switching, \
    check_positive, show

__all__ = ["Limits", "as_cases", "as_gains", "as_seed_sequences", "as_block", "steps",
           "common_duration", "defaults", "within_limits", "as_actuators", "within_bound"]


def as_cases(cases) -> list:
    """One Case, or a non-empty sequence of them, as a list."""
    if isinstance(cases, Case):
        return [cases]
    try:
        cases = list(cases)
    except TypeError:
        cases = None
    if not cases or not all(isinstance(c, Case) for c in cases):
        raise ParameterError("cases must be a Case or a non-empty sequence of Case")
    return cases


def defaults(options, switching, disturbance):
    """Fill in the defaults and check the types of the shared parameter sets."""
    options = Options() if options is None else options
    switching = Switching() if switching is None else switching
    disturbance = Disturbance() if disturbance is None else disturbance
    for name, obj, typ in (("options", options, Options), ("switching", switching, Switching),
                           ("disturbance", disturbance, Disturbance)):
        if not isinstance(obj, typ):
            raise ParameterError(f"{name} must be a {typ.__name__}")
    return options, switching, disturbance


def as_actuators(actuators, cases) -> Actuators:
    """``actuators`` (default: no bounds), refusing a case that starts beyond a bound."""
    actuators = Actuators() if actuators is None else actuators
    if not isinstance(actuators, Actuators):
        raise ParameterError(f"actuators must be an Actuators, got {show(actuators)}")
    for bound, j, what in ((actuators.speed, 0, "v_c"), (actuators.turn_rate, 1, "omega_c")):
        if bound is None:
            continue
        for c in cases:
            if abs(c.velocity[j]) > bound:
                field = "speed" if j == 0 else "turn_rate"
                raise ParameterError(
                    f"case {c.label!r} starts at {what} = {c.velocity[j]:g}, beyond "
                    f"actuators.{field} = {bound:g}; the actuators could not have "
                    "produced it (start within the bound)")
    return actuators


def within_bound(cases, options: Options) -> None:
    """Refuse a case that starts beyond ``options.diverge_bound``, which a run would
    report as ``"diverged"`` at ``t = 0`` without having simulated anything.

    Checked: the distance ``rho`` of the reference's start and of the robot, the
    reference's velocities ``v_r``, ``omega_r`` and the robot's initial ``(v_c, omega_c)``.

    Parameters
    ----------
    cases : list of Case
        The runs.
    options : Options
        Holds the bound.

    Raises
    ------
    ParameterError
        Naming the case, the quantity (``reference rho``, ``robot rho``, ``reference v_r``,
        ``reference omega_r``, ``initial v_c``, ``initial omega_c``) and the bound.

    Examples
    --------
    >>> from polarsmc import Posture, Reference
    >>> far = Case(Reference.constant(Posture(1e8, 0, 0), v=1, omega=0), Posture(1, 0, 0))
    >>> within_bound([far], Options())
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: reference rho = 1e+08 of case '' is beyond the divergence bound ...
    """
    bound = options.diverge_bound
    for c in cases:
        ref = c.reference
        for what, values in (("reference rho", (ref.start.rho,)), ("robot rho", (c.robot.rho,)),
                             ("reference v_r", ref.v), ("reference omega_r", ref.omega),
                             ("initial v_c", (c.velocity[0],)),
                             ("initial omega_c", (c.velocity[1],))):
            worst = max(abs(float(x)) for x in values)
            if not worst <= bound:
                raise ParameterError(
                    f"{what} = {worst:.3g} of case {c.label!r} is beyond the divergence "
                    f"bound {bound:g} (Options.diverge_bound): the run would stop "
                    "'diverged' at once; scale the problem down")


def as_gains(gains, n: int) -> list:
    """One Gains for every run, or a sequence of ``n``."""
    gains = Gains() if gains is None else gains
    if isinstance(gains, Gains):
        return [gains] * n
    try:
        gains = list(gains)
    except TypeError:
        gains = []
    if len(gains) != n or not all(isinstance(g, Gains) for g in gains):
        raise ParameterError(f"gains must be one Gains or a sequence of {n} of them")
    return gains


def _is_int(x) -> bool:
    return isinstance(x, Integral) and not isinstance(x, (bool, np.bool_))


def _children(root: np.random.SeedSequence, n: int) -> list:
    """The first ``n`` children of ``root``, derived without spawning (``root`` unchanged)."""
    return [np.random.SeedSequence(root.entropy, spawn_key=root.spawn_key + (i,),
                                   pool_size=root.pool_size) for i in range(n)]


def as_seed_sequences(seed, n: int) -> list:
    """One SeedSequence per run.

    An int or a SeedSequence is a root: run ``i`` draws from its ``i``-th child, whatever
    ``n`` is, so run 0 of a batch equals the same case run alone with the same seed.  A
    sequence gives each run its own (used as given).  Nothing passed in is modified.
    """
    if isinstance(seed, np.random.SeedSequence):
        return _children(seed, n)
    if _is_int(seed):
        if seed < 0:
            raise ParameterError(f"seed must be >= 0, got {show(seed)}")
        return _children(np.random.SeedSequence(int(seed)), n)
    try:
        seeds = list(seed)
    except TypeError:
        seeds = None
    if seeds is None or len(seeds) != n:
        raise ParameterError(
            f"seed must be an int, a SeedSequence or a sequence of {n} of them")
    out = []
    for s in seeds:
        if isinstance(s, np.random.SeedSequence):
            out.append(s)
        elif _is_int(s) and s >= 0:
            out.append(np.random.SeedSequence(int(s)))
        else:
            raise ParameterError(
                f"each seed must be an int >= 0 or a SeedSequence, got {show(s)}")
    return out


def steps(duration, dt, name) -> int:
    """``duration`` as a whole positive number of control periods ``dt``."""
    ratio = duration / dt
    if not ratio < 2.0**62:
        raise ParameterError(f"{name} / dt = {ratio:.3g} control periods is beyond any "
                             "simulation; check dt and duration")
    n = int(round(ratio))
    if n < 1 or abs(n * dt - duration) > 1e-9 * max(duration, 1.0):
        raise ParameterError(f"{name} must be a positive whole number of control periods "
                             f"dt={dt}, got {show(duration)}")
    return n


def common_duration(cases, duration) -> float:
    """``duration``, or the cases' own horizon when they agree."""
    if duration is None:
        durations = {c.duration for c in cases}
        if len(durations) != 1:
            raise ParameterError("cases have different durations; pass duration=")
        duration = durations.pop()
    return check_positive("duration", duration)


def as_block(block) -> int:
    """Control steps per call into the compiled loop."""
    if not _is_int(block) or block < 1:
        raise ParameterError(f"block must be an integer >= 1, got {show(block)}")
    return int(block)


@dataclass(frozen=True)
class Limits:
    """Bounds checked before a simulation starts, so that a typo in ``dt`` or ``duration``
    is refused at once instead of running for hours or failing on memory.

    Parameters
    ----------
    max_steps : float or None
        Largest number of robot-steps (runs x control periods).  The default, 1e10, is
        about 20 minutes on a 2-core machine at the measured 9e6 robot-steps/s.
        ``None`` lifts the bound.
    max_bytes : float or None
        Largest memory for the recorded signals and the disturbance buffer (bytes);
        default 4 GiB.  ``None`` lifts the bound.

    Examples
    --------
    >>> Limits().max_steps
    10000000000.0
    """

    max_steps: float | None = 1e10
    max_bytes: float | None = 4 * 2**30

    def __post_init__(self):
        for name in ("max_steps", "max_bytes"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_positive(name, getattr(self, name)))


def within_limits(limits: Limits, n_runs: int, n_steps: int, n_rec: int, block: int):
    """Refuse a simulation whose estimated size breaks ``limits``."""
    from .layout import SIGNALS

    steps = n_runs * n_steps
    if limits.max_steps is not None and steps > limits.max_steps:
        raise ParameterError(
            f"the simulation would take {steps:.3g} robot-steps ({n_runs} runs x {n_steps:.3g}"
            f" control periods), beyond the limit of {limits.max_steps:.3g}; check dt and "
            "duration, or pass limits=Limits(max_steps=None) to lift it")
    need = 8.0 * n_runs * ((max(n_rec, 1) + 1) * len(SIGNALS) + 2 * min(block, n_steps))
    if limits.max_bytes is not None and need > limits.max_bytes:
        raise ParameterError(
            f"the simulation would need {need / 2**30:.3g} GiB for its records, beyond the "
            f"limit of {limits.max_bytes / 2**30:.3g} GiB; record less often "
            "(record_interval), keep only the summary (record_interval=None), or pass "
            "limits=Limits(max_bytes=None) to lift it")
