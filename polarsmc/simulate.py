"""One entry point, :func:`simulate`, and its result object, :class:`SimResult`.

``simulate`` validates its inputs once, packs every run of a batch onto one axis, and hands
blocks of control steps to the compiled kernel (:mod:`polarsmc.kernel`), which runs the
batch in parallel, one run per thread.  Disturbances are drawn here, block by block, from
one NumPy ``Generator`` per run, so a run's draws depend only on its own seed and a batch
equals its runs simulated one by one, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from . import kernel as K
from .disturbance import fill, streams
from .params import Disturbance, Gains, Options, Switching, check_finite, check_positive
from .reference import Posture, Reference

__all__ = ["Case", "SimResult", "simulate"]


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
    velocity : tuple of float
        Initial ``(v_c, omega_c)``; the paper does not give them, we start at rest.
    duration : float
        Horizon (s) used when :func:`simulate` is not given one.
    label : str
        Name carried into the result's tables.
    """

    reference: Reference
    robot: Posture
    velocity: tuple = (0.0, 0.0)
    duration: float = 30.0
    label: str = ""

    def __post_init__(self):
        if not isinstance(self.reference, Reference):
            raise ValueError("case reference must be a Reference")
        if not isinstance(self.robot, Posture):
            raise ValueError("case robot must be a Posture")
        vel = tuple(check_finite("initial velocity", x) for x in self.velocity)
        if len(vel) != 2:
            raise ValueError("initial velocity must be a pair (v_c, omega_c)")
        object.__setattr__(self, "velocity", vel)
        object.__setattr__(self, "duration", check_positive("duration", self.duration))


def _as_list(x, n, name, typ):
    if isinstance(x, typ):
        return [x] * n
    x = list(x)
    if len(x) != n or not all(isinstance(g, typ) for g in x):
        raise ValueError(f"{name} must be one {typ.__name__} or a sequence of {n} of them")
    return x


def _seed_sequences(seed, n):
    if isinstance(seed, np.random.SeedSequence):
        return [seed] * n if n == 1 else seed.spawn(n)
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed!r}")
        return np.random.SeedSequence(int(seed)).spawn(n)
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed must be an int, a SeedSequence or a sequence of {n} of them")
    out = []
    for s in seeds:
        if isinstance(s, np.random.SeedSequence):
            out.append(s)
        elif isinstance(s, (int, np.integer)) and not isinstance(s, bool) and s >= 0:
            out.append(np.random.SeedSequence(int(s)))
        else:
            raise ValueError(f"each seed must be an int >= 0 or a SeedSequence, got {s!r}")
    return out


def _options_vector(options: Options, switching: Switching) -> np.ndarray:
    opt = np.zeros(K.N_OPT)
    opt[K.OPT_SIGN] = 1.0 if options.signum == "sign" else 0.0
    opt[K.OPT_WIDTH] = options.boundary_layer
    opt[K.OPT_RHOEPS] = options.rho_eps
    opt[K.OPT_EXACT] = 1.0 if options.derivative == "exact" else 0.0
    opt[K.OPT_DETTOL] = options.det_tol
    opt[K.OPT_ENTER_D] = switching.enter_distance
    opt[K.OPT_EXIT_D] = switching.exit_distance
    opt[K.OPT_ENTER_V] = switching.enter_speed
    opt[K.OPT_STILL_V] = switching.still_speed
    opt[K.OPT_BOUND] = options.diverge_bound
    opt[K.OPT_FREEZE] = {"cartesian": 0.0, "freeze": 1.0, "joint": 2.0}[options.origin]
    opt[K.OPT_SETTLE_D] = options.settle_distance
    opt[K.OPT_SETTLE_H] = options.settle_heading
    opt[K.OPT_DT] = options.dt
    opt[K.OPT_SUB] = float(options.substeps)
    opt[K.OPT_BRAKE] = 1.0 if switching.brake else 0.0
    opt[K.OPT_USE_N] = 1.0 if switching.n_surface else 0.0
    opt[K.OPT_CTRL] = 1.0 if options.controller == "kanayama" else 0.0
    kg = options.kanayama
    opt[K.OPT_KX], opt[K.OPT_KY], opt[K.OPT_KTH], opt[K.OPT_KV] = kg.kx, kg.ky, kg.kth, kg.kv
    opt[K.OPT_G1], opt[K.OPT_G2] = options.input_gain
    return opt


def _gains_vector(g: Gains) -> np.ndarray:
    return np.array([g.k0, g.k1, g.k2, g.k3, g.k3_heading, g.q1, g.q2, g.p1, g.p2])


def _steps(duration, dt, name):
    n = int(round(duration / dt))
    if n < 1 or abs(n * dt - duration) > 1e-9 * max(duration, 1.0):
        raise ValueError(f"{name} must be a positive whole number of control periods dt={dt}, "
                         f"got {duration!r}")
    return n


def simulate(cases, *, gains: Gains | Sequence[Gains] | None = None,
             options: Options | None = None, switching: Switching | None = None,
             disturbance: Disturbance | None = None, seed=0, duration: float | None = None,
             record_interval: float | None = 0.01, block: int = 2000) -> "SimResult":
    """Simulate the closed loop of Table I for one case or a batch of cases.

    Parameters
    ----------
    cases : Case or sequence of Case
        The runs; a :class:`~polarsmc.scenarios.Scenario` is a Case.
    gains : Gains or sequence of Gains, optional
        One set for every run, or one per run.  Default: the paper's.
    options : Options, optional
        Step, integrator, reading of the implicit derivative, saturation, origin handling.
    switching : Switching, optional
        Thresholds of the supervisor (Table I).
    disturbance : Disturbance, optional
        Input disturbance; default Section IV's Gaussian (variance 0.5).
    seed : int, SeedSequence or sequence of them
        One int seeds the whole batch: run ``i`` draws from the ``i``-th child of
        ``SeedSequence(seed)`` (so run 0 of a batch equals the same case run alone with the
        same int); a sequence gives each run its own.  ``result.seeds[i]``
        reproduces run ``i`` alone.
    duration : float, optional
        Horizon (s); default the cases' own (which must then agree).
    record_interval : float or None
        Spacing (s) of the recorded time series, a multiple of ``dt``; ``None`` keeps only the
        summary (the integration step is unaffected).
    block : int
        Control steps per call into the compiled kernel (memory for the disturbance draws).

    Returns
    -------
    SimResult

    Examples
    --------
    >>> from polarsmc import simulate, scenario
    >>> r = simulate(scenario(1), duration=1.0, record_interval=0.5)
    >>> r.time.tolist(), r.status
    ([0.0, 0.5, 1.0], ['ok'])
    """
    if isinstance(cases, Case):
        cases = [cases]
    cases = list(cases)
    if not cases or not all(isinstance(c, Case) for c in cases):
        raise ValueError("cases must be a Case or a non-empty sequence of Case")
    n = len(cases)
    options = Options() if options is None else options
    switching = Switching() if switching is None else switching
    disturbance = Disturbance() if disturbance is None else disturbance
    for name, obj, typ in (("options", options, Options), ("switching", switching, Switching),
                           ("disturbance", disturbance, Disturbance)):
        if not isinstance(obj, typ):
            raise ValueError(f"{name} must be a {typ.__name__}")
    gains_list = _as_list(Gains() if gains is None else gains, n, "gains", Gains)
    seeds = _seed_sequences(seed, n)
    if duration is None:
        durations = {c.duration for c in cases}
        if len(durations) != 1:
            raise ValueError("cases have different durations; pass duration=")
        duration = durations.pop()
    duration = check_positive("duration", duration)
    dt = options.dt
    n_steps = _steps(duration, dt, "duration")
    if record_interval is None:
        rec_every, n_rec = 0, 0
    else:
        rec_every = _steps(check_positive("record_interval", record_interval), dt,
                           "record_interval")
        n_rec = n_steps // rec_every + 1
    if isinstance(block, bool) or not isinstance(block, int) or block < 1:
        raise ValueError(f"block must be an integer >= 1, got {block!r}")

    # pack the batch
    state = np.zeros((n, K.N_ST))
    n_seg = np.array([len(c.reference.times) for c in cases], dtype=np.int64)
    seg_t = np.zeros((n, n_seg.max()))
    seg_v = np.zeros_like(seg_t)
    seg_w = np.zeros_like(seg_t)
    for i, c in enumerate(cases):
        x, y, th = c.robot.cartesian()
        xr, yr, thr = c.reference.start.cartesian()
        state[i, [K.ST_X, K.ST_Y, K.ST_TH, K.ST_V, K.ST_W]] = x, y, th, *c.velocity
        state[i, K.ST_RHO] = c.robot.rho
        state[i, K.ST_PHI] = c.robot.phi
        state[i, [K.ST_XR, K.ST_YR, K.ST_THR, K.ST_PHIR]] = xr, yr, thr, c.reference.start.phi
        m = n_seg[i]
        seg_t[i, :m], seg_v[i, :m], seg_w[i, :m] = (c.reference.times, c.reference.v,
                                                   c.reference.omega)
    par = np.stack([_gains_vector(g) for g in gains_list])
    opt = _options_vector(options, switching)
    acc = np.zeros((n, K.N_ACC))
    acc[:, K.ACC_MIN_DET] = np.inf
    rec = np.full((n, max(n_rec, 1), K.N_SIG), np.nan)
    final = np.full((n, K.N_SIG), np.nan)
    gens = streams(seeds)
    dist = np.zeros((n, min(block, n_steps), 2))

    k = 0
    while k <= n_steps:
        k_stop = min(k + block - 1, n_steps)
        m = min(k_stop, n_steps - 1) - k + 1           # disturbance periods in this block
        fill(dist, gens, m, disturbance)
        K.run_block(k, k_stop, n_steps, rec_every, state, par, opt, seg_t, seg_v, seg_w, n_seg,
                    dist, acc, rec, final)
        k = k_stop + 1

    time = np.arange(n_rec) * (rec_every * dt) if n_rec else np.zeros(0)
    return SimResult(
        time=time, signals=rec[:, :n_rec], final=final, acc=acc,
        status=[K.STATUS[int(s)] for s in state[:, K.ST_STATUS]],
        t_end=state[:, K.ST_TEND].copy(), labels=[c.label for c in cases], cases=cases,
        gains=gains_list, options=options, switching=switching, disturbance=disturbance,
        seeds=seeds, duration=duration)


@dataclass(frozen=True, eq=False)
class SimResult:
    """What :func:`simulate` returns, whatever the options.

    Attributes
    ----------
    time : ndarray, shape (n_time,)
        Recording instants (s); empty when only the summary was kept.
    signals : ndarray, shape (n_runs, n_time, n_signals)
        Recorded signals, columns :attr:`names`; NaN after a run stopped (see ``status``).
    status : list of str
        Per run: ``"ok"``, ``"diverged"`` or ``"singular"`` (the ``exact`` reading's
        determinant vanished).
    t_end : ndarray
        Last instant each run reached.
    final : ndarray, shape (n_runs, n_signals)
        Signals at ``t_end``.
    """

    time: np.ndarray
    signals: np.ndarray
    final: np.ndarray
    acc: np.ndarray
    status: list
    t_end: np.ndarray
    labels: list
    cases: list
    gains: list
    options: Options
    switching: Switching
    disturbance: Disturbance
    seeds: list
    duration: float
    names: tuple = field(default=K.SIGNALS)

    @property
    def n_runs(self) -> int:
        return self.final.shape[0]

    def __getitem__(self, name: str) -> np.ndarray:
        """Recorded signal ``name`` as an array of shape (n_runs, n_time)."""
        if name not in K.SIG:
            raise KeyError(f"unknown signal {name!r}; signals are {', '.join(K.SIGNALS)}")
        return self.signals[:, :, K.SIG[name]]

    @property
    def states(self) -> np.ndarray:
        """Robot state ``(x, y, theta, v, omega)``, shape (n_runs, n_time, 5)."""
        return self.signals[:, :, [K.SIG[s] for s in ("x", "y", "theta", "v", "omega")]]

    @property
    def reference_states(self) -> np.ndarray:
        """Reference ``(x_r, y_r, theta_r, v_r, omega_r)``, shape (n_runs, n_time, 5)."""
        return self.signals[:, :, [K.SIG[s] for s in ("x_r", "y_r", "theta_r", "v_r", "omega_r")]]

    @property
    def errors(self) -> np.ndarray:
        """Tracking errors (13) ``(rho_e, phi_e, theta_e)`` (angles wrapped), (n_runs, n_time, 3)."""
        return self.signals[:, :, [K.SIG[s] for s in ("rho_e", "phi_e", "theta_e")]]

    @property
    def inputs(self) -> np.ndarray:
        """Velocity-level inputs ``(u1, u2)`` of (22), shape (n_runs, n_time, 2)."""
        return self.signals[:, :, [K.SIG["u1"], K.SIG["u2"]]]

    def final_value(self, name: str) -> np.ndarray:
        """Signal ``name`` at each run's ``t_end``."""
        return self.final[:, K.SIG[name]]

    def to_frame(self):
        """Long table: one row per run and recorded instant, one column per signal.

        Rows after a run stopped are dropped.
        """
        import pandas as pd

        n_t = self.time.size
        run = np.repeat(np.arange(self.n_runs), n_t)
        frame = pd.DataFrame(self.signals.reshape(self.n_runs * n_t, -1), columns=list(self.names))
        frame.insert(0, "t", np.tile(self.time, self.n_runs))
        frame.insert(0, "label", np.repeat(np.array(self.labels, dtype=object), n_t))
        frame.insert(0, "run", run)
        frame["mode"] = frame["mode"].astype("Int64")
        keep = frame["t"].to_numpy() <= np.repeat(self.t_end, n_t) + 1e-12
        return frame[keep].reset_index(drop=True)

    def summary_records(self) -> list[dict]:
        """:meth:`summary` as a list of dicts (no pandas needed)."""
        from .metrics import summary_records

        return summary_records(self)

    def summary(self):
        """One row of metrics per run (see :func:`polarsmc.metrics.summary_records`)."""
        import pandas as pd

        return pd.DataFrame(self.summary_records())
