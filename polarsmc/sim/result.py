"""What :func:`~polarsmc.sim.simulate.simulate` returns: :class:`SimResult`."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..base.enums import Status
from .layout import SIGNALS
from ..model.dynamics import Robot
from .params import Actuators, Disturbance, Options, Switching

__all__ = ["SimResult"]

_COLUMN = {name: j for j, name in enumerate(SIGNALS)}


@dataclass(frozen=True, eq=False)
class SimResult:
    """What :func:`~polarsmc.sim.simulate.simulate` returns, whatever the options.

    A user does not build one: :func:`~polarsmc.sim.simulate.simulate` does, and each
    parameter below is also the attribute of that name.

    Parameters
    ----------
    time : ndarray, shape (n_time,)
        Recording instants (s); empty when only the summary was kept.
    signals : ndarray, shape (n_runs, n_time, n_signals)
        Recorded signals, columns :attr:`names`; NaN after a run stopped (see ``status``).
    final : ndarray, shape (n_runs, n_signals)
        Signals at ``t_end``.
    tally : ndarray of :data:`~polarsmc.sim.layout.TALLY`, shape (n_runs,)
        Running metrics by name (``tally["iae"]``); :meth:`summary` reports them.
    status : list of str
        Per run: ``"ok"``, ``"diverged"`` or ``"singular"`` (the ``exact`` reading's
        determinant vanished); the codes of :class:`~polarsmc.base.enums.Status`.
    t_end : ndarray
        Last instant each run reached.
    labels : list of str
        The cases' labels.
    cases, gains : list
        What each run simulated.
    options, switching, disturbance
        The shared parameter sets.
    seeds : list of numpy.random.SeedSequence
        Run ``i``'s disturbance stream; ``simulate(case, seed=[result.seeds[i]])`` replays it.
    duration : float
        The horizon (s).
    names : tuple of str
        Signal names, the columns of ``signals``.
    actuators : Actuators
        The actuator bounds the runs had (:class:`~polarsmc.sim.params.Actuators`).
    robot : Robot
        The robot whose torques the records report.
    settle : float or None
        The dwell of ``simulate(settle=...)``'s stop once settled for good, if asked.
    """

    time: np.ndarray
    signals: np.ndarray
    final: np.ndarray
    tally: np.ndarray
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
    names: tuple = field(default=SIGNALS)
    actuators: Actuators = field(default_factory=Actuators)
    robot: Robot = field(default_factory=Robot)
    settle: float | None = None

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return self.final.shape[0]

    @property
    def recorded(self) -> bool:
        """Whether time series were kept (``record_interval`` was not None)."""
        return self.time.size > 0

    @property
    def success(self) -> np.ndarray:
        """Per run: True if it ended with status ``"ok"`` (at the horizon, or settled with
        ``Options.early_exit``).

        This says how the run ended, not whether it converged:
        :func:`polarsmc.sim.metrics.converged` applies a tolerance to the final errors.
        """
        return np.array([s == Status.OK.label for s in self.status])

    @property
    def message(self) -> list[str]:
        """Per run, one sentence on how it ended (as SciPy's ``OdeResult.message``)."""
        out = []
        for s, t in zip(self.status, self.t_end):
            if s == Status.OK.label and t < self.duration - 1e-9:
                how = (f"settle = {self.settle:g} s" if self.settle is not None
                       else f"early_exit = {self.options.early_exit:g} s")
                out.append(f"stopped at t = {t:g} s, settled for {how}")
            elif s == Status.OK.label:
                out.append(f"reached the horizon t = {t:g} s")
            elif s == Status.DIVERGED.label:
                out.append(f"diverged at t = {t:g} s: the state or the input became "
                           f"non-finite or exceeded {self.options.diverge_bound:g}")
            elif s == Status.SINGULAR.label:
                out.append(f"stopped at t = {t:g} s: the determinant D of the exact reading "
                           f"fell below det_tol = {self.options.det_tol:g}")
            else:
                out.append(f"stalled at t = {t:g} s: the continuous system's step "
                           "collapsed (below 1e-10 s, or past its budget of steps)")
        return out

    def __getitem__(self, name: str) -> np.ndarray:
        """Recorded signal ``name`` as an array of shape (n_runs, n_time)."""
        if name not in _COLUMN:
            raise KeyError(f"unknown signal {name!r}; signals are {', '.join(SIGNALS)}")
        return self.signals[:, :, _COLUMN[name]]

    def _columns(self, names):
        return self.signals[:, :, [_COLUMN[s] for s in names]]

    @property
    def states(self) -> np.ndarray:
        """Robot state ``(x, y, theta, v, omega)``, shape (n_runs, n_time, 5)."""
        return self._columns(("x", "y", "theta", "v", "omega"))

    @property
    def reference_states(self) -> np.ndarray:
        """Reference ``(x_r, y_r, theta_r, v_r, omega_r)``, shape (n_runs, n_time, 5)."""
        return self._columns(("x_r", "y_r", "theta_r", "v_r", "omega_r"))

    @property
    def errors(self) -> np.ndarray:
        """Tracking errors (13) ``(rho_e, phi_e, theta_e)`` (angles wrapped)."""
        return self._columns(("rho_e", "phi_e", "theta_e"))

    @property
    def inputs(self) -> np.ndarray:
        """Velocity-level inputs ``(u1, u2)`` of (22) as the law commands them, shape
        (n_runs, n_time, 2)."""
        return self._columns(("u1", "u2"))

    @property
    def applied_inputs(self) -> np.ndarray:
        """The inputs the actuators deliver, ``(u1_applied, u2_applied)`` (equal to
        :attr:`inputs` without bounds), shape (n_runs, n_time, 2)."""
        return self._columns(("u1_applied", "u2_applied"))

    def final_value(self, name: str) -> np.ndarray:
        """Signal ``name`` at each run's ``t_end``."""
        if name not in _COLUMN:
            raise KeyError(f"unknown signal {name!r}; signals are {', '.join(SIGNALS)}")
        return self.final[:, _COLUMN[name]]

    def select(self, *which) -> "SimResult":
        """The runs named by label (str) or index (int), in the order given.

        Examples
        --------
        >>> from polarsmc import simulate, scenarios
        >>> r = simulate(scenarios([1, 2]), duration=0.1, record_interval=None)
        >>> r.select("Scenario 2").labels
        ['Scenario 2']
        """
        idx = []
        for w in which:
            if isinstance(w, str):
                hits = [i for i, lab in enumerate(self.labels) if lab == w]
                if not hits:
                    raise KeyError(f"no run is labelled {w!r}")
                idx.extend(hits)
            elif isinstance(w, (int, np.integer)) and not isinstance(w, bool) \
                    and -self.n_runs <= w < self.n_runs:
                idx.append(int(w) % self.n_runs)
            else:
                raise KeyError(f"runs are selected by label or index, got {w!r}")
        pick = lambda seq: [seq[i] for i in idx]   # noqa: E731
        return replace(self, signals=self.signals[idx], final=self.final[idx],
                       tally=self.tally[idx], status=pick(self.status),
                       t_end=self.t_end[idx], labels=pick(self.labels),
                       cases=pick(self.cases), gains=pick(self.gains),
                       seeds=pick(self.seeds))

    def to_frame(self):
        """Long table: one row per run and recorded instant, one column per signal.

        Rows after a run stopped are dropped; an empty selection (``select()``) gives no
        rows and the same columns.  Raises ``ValueError`` if only the summary was kept
        (``record_interval=None``).
        """
        import pandas as pd

        if not self.recorded:
            raise ValueError("this result kept only the summary (record_interval=None); "
                             "simulate with a record_interval to get time series")
        n_t = self.time.size
        frame = pd.DataFrame(self.signals.reshape(self.n_runs * n_t, len(self.names)),
                             columns=list(self.names))    # an empty selection: no rows
        frame.insert(0, "t", np.tile(self.time, self.n_runs))
        labels = np.repeat(np.array(self.labels, dtype=object), n_t)
        # an empty selection: the column type pandas infers for labels (it infers none)
        frame.insert(0, "label", labels if labels.size else pd.Series([], dtype=str))
        frame.insert(0, "run", np.repeat(np.arange(self.n_runs), n_t))
        frame["mode"] = frame["mode"].astype("Int64")
        keep = frame["t"].to_numpy() <= np.repeat(self.t_end, n_t) + 1e-12
        return frame[keep].reset_index(drop=True)

    def summary_records(self) -> list[dict]:
        """:meth:`summary` as a list of dicts (no pandas needed)."""
        from .metrics import summary_records

        return summary_records(self)

    def summary(self):
        """One row of metrics per run (see :func:`polarsmc.sim.metrics.summary_records`)."""
        import pandas as pd

        return pd.DataFrame(self.summary_records())
