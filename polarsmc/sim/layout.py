"""Named data passed between Python and the compiled loop.

* :class:`LawGains` -- one run's controller gains, as the compiled laws take them;
* :class:`KernelOptions` -- the options every run of a batch shares, with integer enums
  (:mod:`polarsmc.base.enums`) for the discrete choices;
* :data:`STATE` -- the per-run state carried from one block of steps to the next;
* :data:`TALLY` -- the per-run running metrics (peaks, integrals, settling bookkeeping);
* :data:`SIGNALS` -- the recorded signals, one name per column, and :data:`SIGNAL`, the
  record type the loop writes them through.

All are NamedTuples or NumPy structured dtypes, which numba compiles to fixed offsets: the
loop reads ``st.rho`` and ``opt.rho_eps``, never an index constant into a float vector.
One array is the exception, ``KernelOptions.law``: each controller's own gains, packed by
its registry entry and read back into that controller's NamedTuple by the ``unpack`` next
to its ``pack`` (:mod:`polarsmc.laws.dixon`), so that one compiled loop serves every
controller and a gain is named everywhere but in that pair.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["LawGains", "KernelOptions", "GAINS", "STATE", "TALLY", "SIGNALS", "SIGNAL", "N_LAW",
           "N_STATES"]

#: Floats a controller packs its own gains into (``KernelOptions.law``).
N_LAW = 6
#: Most controller states a controller may carry (``STATE.xc1``, ``xc2``).
N_STATES = 2


class LawGains(NamedTuple):
    """Gains of the laws (17)/(20), (32)/(33), (34)/(35) for one run."""

    k0: float
    k1: float
    k2: float
    k3: float
    k3_heading: float
    q1: float
    q2: float
    p1: float
    p2: float
    #: width of the smoothed ``|s_theta|`` in the position surfaces
    #: (:func:`~polarsmc.laws.surfaces.abs_smooth`); 0 for the paper's ``|s_theta|``
    w_theta: float = 0.0


class KernelOptions(NamedTuple):
    """Options shared by the runs of a batch (see :class:`polarsmc.sim.params.Options`)."""

    dt: float               #: control period (s)
    substeps: int           #: integration steps per control period
    signum: int             #: :class:`~polarsmc.base.enums.Signum`
    width: float            #: boundary-layer width of sat
    derivative: int         #: :class:`~polarsmc.base.enums.Derivative`
    det_tol: float
    rho_eps: float
    origin: int             #: :class:`~polarsmc.base.enums.Origin`
    controller: int         #: :class:`~polarsmc.base.enums.Controller`
    diverge_bound: float
    settle_distance: float
    settle_heading: float
    g1: float               #: input gain on u1 (model error)
    g2: float               #: input gain on u2
    enter_distance: float   #: supervisor thresholds (Table I)
    exit_distance: float
    enter_speed: float
    still_speed: float
    brake: bool
    n_surface: bool
    system: int             #: :class:`~polarsmc.base.enums.System`
    rtol: float             #: continuous system: tolerances and largest step
    atol: float
    max_step: float
    crawl_steps: int        #: accepted steps below H_CRAWL in a row that stall a run
    f_period: float         #: the disturbance's sample period (s); 0 when f = 0
    worst: bool             #: the disturbance is Disturbance(kind="worst"), set in the loop
    f_bound: float          #: its bound f_m
    hold: float             #: stop once settled this long (s); 0 runs to the horizon
    tau_m: float            #: wheel torques (19) for the summary: r m / 2
    tau_i: float            #: r I0 / (2 b)
    tau_f: float            #: r m d / 2
    tau_b: float            #: b
    wheel_r: float          #: r, the wheel radius (wheel accelerations (u1 -+ b u2) / r)
    limited: bool           #: any bound of :class:`~polarsmc.sim.params.Actuators` is set
    v_max: float            #: actuator bounds (inf: none): |v_c| (m/s)
    w_max: float            #: |omega_c| (rad/s)
    alpha_max: float        #: each wheel's |angular acceleration| (rad/s^2)
    tau_max: float          #: each wheel's |torque| (N m)
    supervised: bool        #: Table I's supervisor drives the controller (the paper's laws)
    n_states: int           #: how many controller states (``xc1``, ``xc2``) it integrates
    law: np.ndarray         #: the controller's own gains, packed by its registry entry
    #: (:data:`polarsmc.sim.registry.REGISTRY`; :data:`N_LAW` floats)

#: Per-run state carried between blocks of control steps.
STATE = np.dtype([
    ("x", "f8"), ("y", "f8"), ("theta", "f8"), ("v", "f8"), ("omega", "f8"),
    ("rho", "f8"), ("phi", "f8"),
    ("x_r", "f8"), ("y_r", "f8"), ("theta_r", "f8"), ("phi_r", "f8"),
    ("frozen", "?"),          # the reference has stopped inside rho_eps (Section III)
    ("mode", "i8"),           # enums.Mode
    ("status", "i8"),         # enums.Status
    ("done", "?"),            # the run has stopped
    ("t_end", "f8"),          # last instant reached
    ("t", "f8"),              # continuous system: where the integration stands
    ("h", "f8"),              # continuous system: the next step to try
    ("abs_st_prev", "f8"),    # derivative="backward": |s_theta| at the previous sample
    ("f1", "f8"), ("f2", "f8"),   # disturbance="worst": the value held
    ("f_index", "f8"),        # ... and the sample it was set at (-1: none yet)
    ("xc1", "f8"), ("xc2", "f8"),   # the controller's own state (Dixon et al.'s z_d)
    ("pc1", "f8"),            # ... and a constant of the run (Dixon et al.'s alpha0)
], align=True)

#: Per-run running metrics (see :func:`polarsmc.sim.metrics.summary_records`).
TALLY = np.dtype([
    ("peak_distance", "f8"), ("peak_heading", "f8"),
    ("iae", "f8"), ("ise", "f8"), ("effort", "f8"),
    ("tv_v", "f8"), ("tv_omega", "f8"), ("prev_v", "f8"), ("prev_omega", "f8"),
    ("switches", "i8"),
    ("unsettled_distance", "f8"), ("unsettled_heading", "f8"),
    ("peak_u1", "f8"), ("peak_u2", "f8"), ("peak_v", "f8"), ("peak_omega", "f8"),
    ("peak_torque", "f8"),    # of the applied input
    ("time_heading", "f8"), ("min_det", "f8"),
    ("steps", "i8"),          # continuous system: steps tried, accepted or not
    ("time_saturated", "f8"),  # time with an actuator bound active
], align=True)

#: Names of the recorded signals, in column order.  ``u1, u2`` are the input the law
#: commands; ``u1_applied, u2_applied`` what the actuators deliver
#: (:class:`~polarsmc.sim.params.Actuators`; equal to ``u1, u2`` without bounds),
#: ``tau_left, tau_right`` the wheel torques (19) of the applied input and ``saturated``
#: 1.0 where a bound is active (0.0 elsewhere).  ``zd1, zd2`` are the controller's own
#: state (``STATE.xc1``, ``xc2``): the oscillator of Dixon et al.'s controller, 0.0 for
#: the controllers that carry none.
SIGNALS = ("x", "y", "theta", "v", "omega", "rho", "phi",
           "x_r", "y_r", "theta_r", "rho_r", "phi_r", "v_r", "omega_r",
           "rho_e", "phi_e", "theta_e", "distance",
           "u1", "u2", "s1", "s2", "s_theta", "det", "mode", "f1", "f2",
           "u1_applied", "u2_applied", "tau_left", "tau_right", "saturated", "zd1", "zd2")

#: One record of the signals, all float64, so that an array of them views as a float matrix.
SIGNAL = np.dtype([(name, "f8") for name in SIGNALS])

#: Per-run gains, one field per :class:`LawGains` entry.
GAINS = np.dtype([(name, "f8") for name in LawGains._fields])
