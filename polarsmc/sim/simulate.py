"""One entry point, :func:`simulate`: check, pack, drive the compiled loop, wrap the result.

The arguments are checked once (:mod:`polarsmc.sim.arguments`) and packed into the loop's named
data (:mod:`polarsmc.sim.packing`); blocks of control steps then go to the compiled loop
(:mod:`polarsmc.sim.sampled`), which runs the batch in parallel, one run per thread.  Disturbances
are drawn here, block by block, from one NumPy ``Generator`` per run, so a run's draws depend
only on its own seed and a batch equals its runs simulated one by one, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import arguments
from ..model.case import Case
from .disturbance import Draws
from ..model.dynamics import Robot
from ..base.enums import Status
from .layout import SIGNAL, SIGNALS
from .continuous import run_continuous_block
from .sampled import run_block
from .packing import empty_tally, gains_records, initial_state, kernel_options, segments
from .params import Actuators, Disturbance, Gains, Options, ParameterError, Switching, \
    check_positive
from .registry import REGISTRY, applies, spec
from .result import SimResult

__all__ = ["Case", "SimResult", "simulate"]

#: ``simulate``'s default ``block``: control steps per call into the compiled loop.
BLOCK = 2000


def _signal_matrix(records: np.ndarray) -> np.ndarray:
    """A SIGNAL record array as a float array with one column per signal."""
    return records.view(np.float64).reshape(records.shape + (len(SIGNALS),))


def simulate(cases, *, gains: Gains | Sequence[Gains] | None = None,
             options: Options | None = None, switching: Switching | None = None,
             disturbance: Disturbance | None = None, seed=0, duration: float | None = None,
             record_interval: float | None = 0.01, block: int = BLOCK,
             limits: arguments.Limits | None = None, robot: Robot | None = None,
             actuators: Actuators | None = None, settle: float | None = None) -> SimResult:
    """Simulate the closed loop of Table I for one case or a batch of cases.

    Parameters
    ----------
    cases : Case or sequence of Case
        The runs; a :class:`~polarsmc.model.scenarios.Scenario` is a Case.
    gains : Gains or sequence of Gains, optional
        One set for every run, or one per run.  Default: the paper's.
    options : Options, optional
        Step, integrator, reading of the implicit derivative, saturation, origin handling.
    switching : Switching, optional
        Thresholds of the supervisor (Table I).
    disturbance : Disturbance, optional
        Input disturbance; default Section IV's Gaussian (variance 0.5).
    seed : int, SeedSequence or sequence of them
        An int or a SeedSequence is the root of the batch: run ``i`` draws from its
        ``i``-th child, so run 0 of a batch equals the same case run alone with the same
        seed; the SeedSequence passed in is not modified.  A sequence gives each run its
        own.  ``simulate(case, seed=[result.seeds[i]])`` replays run ``i`` alone.
    duration : float, optional
        Horizon (s); default the cases' own (which must then agree).
    record_interval : float or None
        Spacing (s) of the recorded time series, a multiple of ``dt``; ``None`` keeps only the
        summary (the integration step is unaffected).
    block : int
        Control steps per call into the compiled loop (memory for the disturbance draws).
    limits : Limits, optional
        Bounds on the number of robot-steps and the memory, checked before anything runs
        (default :class:`~polarsmc.sim.arguments.Limits`: 1e10 steps, 4 GiB);
        ``Limits(None, None)`` lifts them.
    robot : Robot, optional
        The robot whose wheel torques (19) the records (``tau_left``, ``tau_right``) and
        the summary (``peak_torque``) report; default :class:`~polarsmc.model.dynamics.Robot`.
        The closed loop depends on it only through the ``torque`` and
        ``wheel_acceleration`` bounds of ``actuators``.
    actuators : Actuators, optional
        Bounds on speed, turning rate, wheel accelerations and wheel torques, applied to
        every controller's input (:class:`~polarsmc.sim.params.Actuators`); default none, as
        in the paper.  The records keep the commanded input (``u1``, ``u2``) and the
        applied one (``u1_applied``, ``u2_applied``); a case whose initial velocity is
        beyond a bound is refused.
    settle : float, optional
        For maps and sweeps that need only each run's verdict: stop a run (status
        ``"ok"``) once it has been settled for good for ``settle`` s.  Settled means
        within ``settle_distance`` and ``settle_heading`` of the reference, with speeds
        within those tolerances per second of the reference's, the sliding variables
        inside the boundary layer, no actuator bound active and a mode the supervisor
        keeps; for good means that nothing ahead can move it: no disturbance (the kind
        must be ``"none"``), no change of the reference's velocity before the horizon,
        and the reference's path kept clear of the origin by
        :data:`~polarsmc.sim.continuous.CLEARANCE`.  A controller with states of its own
        never stops early.  Needs ``system="continuous"``.  Default ``None``: every run
        goes to the horizon, whatever ``Options.early_exit`` (which stops on the errors
        alone) says.

    Returns
    -------
    SimResult

    Examples
    --------
    >>> from polarsmc import simulate, scenario
    >>> r = simulate(scenario(1), duration=1.0, record_interval=0.5)
    >>> r.time.tolist(), r.status, r.success.tolist()
    ([0.0, 0.5, 1.0], ['ok'], [True])
    """
    cases = arguments.as_cases(cases)
    n = len(cases)
    options, switching, disturbance = arguments.defaults(options, switching, disturbance)
    gains_list = arguments.as_gains(gains, n)
    seeds = arguments.as_seed_sequences(seed, n)
    duration = arguments.common_duration(cases, duration)
    dt = options.dt
    n_steps = arguments.steps(duration, dt, "duration")
    if record_interval is None:
        rec_every, n_rec = 0, 0
    else:
        rec_every = arguments.steps(check_positive("record_interval", record_interval), dt,
                                 "record_interval")
        n_rec = n_steps // rec_every + 1
    block = arguments.as_block(block)
    limits = arguments.Limits() if limits is None else limits
    if not isinstance(limits, arguments.Limits):
        raise ParameterError("limits must be a Limits")
    arguments.within_limits(limits, n, n_steps, n_rec, block)
    arguments.within_bound(cases, options)     # else "diverged" at t = 0, having run nothing

    state = initial_state(cases, options)
    seg_t, seg_v, seg_w, n_seg = segments(cases)
    entry = spec(options.controller)
    if entry.check is not None:
        for g in gains_list:
            entry.check(entry.record(options), g)
    gains_rec = gains_records(gains_list, options)
    if robot is not None and not isinstance(robot, Robot):
        raise ParameterError("robot must be a Robot")
    actuators = arguments.as_actuators(actuators, cases)
    every = 1
    if disturbance.sample_period is not None:
        every = arguments.steps(disturbance.sample_period, dt, "disturbance sample_period")
    moving = [c.label for c in cases if not applies(options.controller, c)]
    if moving:
        raise ParameterError(f"controller '{options.controller}' stabilises a fixed "
                             f"posture; the reference of case {moving[0]!r} moves "
                             "(polarsmc.sim.registry.applies)")
    if disturbance.kind == "worst" and not entry.supervised:
        supervised = " or ".join(repr(n) for n, s in REGISTRY.items() if s.supervised)
        raise ParameterError("disturbance kind 'worst' is defined by the paper's sliding "
                             f"variables; it needs controller={supervised}")
    if settle is not None:
        settle = check_positive("settle", settle)
        if options.system != "continuous":
            raise ParameterError("settle needs system='continuous'")
        if disturbance.kind != "none":
            raise ParameterError("settle needs disturbance kind 'none': a disturbance "
                                 "ahead could move a settled run")
    opt = kernel_options(options, switching, disturbance, robot=robot, actuators=actuators)
    kernel = run_continuous_block if options.system == "continuous" else run_block
    tally = empty_tally(n)
    rec = _nan_signals((n, max(n_rec, 1)))
    final = _nan_signals((n,))
    draws = Draws(seeds, disturbance, dt, every)
    # f = 0 of these kinds in continuous time: its loop reads 0 past the buffer's end, so
    # it needs none (zeroing one took 0.4 s of a 2 x 10^4-run map)
    quiet = kernel is run_continuous_block and disturbance.zero_buffer
    dist = np.zeros((n, 0 if quiet else min(block, n_steps), 2))

    k = 0
    while k <= n_steps:
        k_stop = min(k + block - 1, n_steps)
        m = min(k_stop, n_steps - 1) - k + 1           # disturbance periods in this block
        if not quiet:
            draws.fill(dist, k, m)
        if kernel is run_block:
            kernel(k, k_stop, n_steps, rec_every, state, gains_rec, opt, seg_t, seg_v, seg_w,
                   n_seg, dist, tally, rec, final)
        else:
            kernel(k, k_stop, n_steps, rec_every, state, gains_rec, opt, seg_t, seg_v, seg_w,
                   n_seg, dist, tally, rec, final, 0.0 if settle is None else settle)
        k = k_stop + 1

    time = np.arange(n_rec) * (rec_every * dt) if n_rec else np.zeros(0)
    return SimResult(
        time=time, signals=_signal_matrix(rec)[:, :n_rec], final=_signal_matrix(final),
        tally=tally, status=[Status(int(s)).label for s in state["status"]],
        t_end=state["t_end"].copy(), labels=[c.label for c in cases], cases=cases,
        gains=gains_list, options=options, switching=switching, disturbance=disturbance,
        seeds=seeds, duration=duration, actuators=actuators,
        robot=Robot() if robot is None else robot, settle=settle)


def _nan_signals(shape) -> np.ndarray:
    out = np.empty(shape, dtype=SIGNAL)
    _signal_matrix(out)[...] = np.nan
    return out
