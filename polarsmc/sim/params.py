"""Frozen, validated parameter sets: controller gains, switching rule, disturbance, options.

Each dataclass checks its fields once, in ``__post_init__``, and raises
:class:`ParameterError` (a :class:`ValueError`) naming the parameter and the rule it breaks.
Defaults are the paper's (Section IV) where the paper gives a value and a documented choice of
ours where it does not.  Each field carries, as ``dataclasses.field(metadata=...)``
(:func:`polarsmc.base.enums.about`), the paper's symbol, the unit, where the value comes
from and the paper's value; :func:`parameter_table` tabulates them.

The checks are strict about types: a number is a Python or NumPy integer or float (not a
string, not a bool), an integer is a Python or NumPy integer (not a bool, not a float with a
whole value), a flag is ``True`` or ``False`` (Python or NumPy), and a choice is one of the
listed strings (the names of the enums of :mod:`polarsmc.base.enums`, e.g.
:data:`DERIVATIVES`).  Messages quote the offending value through :func:`show`, which keeps
them short whatever was passed.

"Check" in this module means an argument check: ``check_finite`` and its siblings
(re-exported from :mod:`polarsmc.base.validation`) and :meth:`Repaired.check` refuse a
value with :class:`ParameterError`.  They are not the claim checks of
:mod:`polarsmc.studies.claims`, statements that a build's numbers make true or false.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, is_dataclass

import numpy as np

from ..base.enums import Controller, Derivative, DisturbanceKind, Origin, Signum, System
from ..base.enums import Provenance as _P
from ..base.enums import about as _about

__all__ = ["ParameterError", "Gains", "Switching", "Disturbance", "Options", "Kanayama",
           "Dixon", "Aicardi", "Velocity", "Repaired", "REPAIRED_K0_MAX", "REPAIRED_READINGS", "SETTLE",
           "CRAWL_STEPS",
           "amplified_bounds", "Actuators",
           "CONTROLLERS", "DERIVATIVES", "SIGNUMS", "ORIGIN_RULES", "SYSTEMS",
           "DISTURBANCE_KINDS", "parameter_table",
           "check_finite", "check_positive", "check_nonnegative", "check_int", "check_bool", "check_choice"]


from ..base.validation import (ParameterError, _coerce, check_bool, check_choice,  # noqa: F401
                               check_finite, check_int, check_nonnegative, check_positive,
                               show)


@dataclass(frozen=True)
class Gains:
    """Gains of the position controllers (17)/(20), (32)/(33) and the heading controller (34)/(35).

    Parameters
    ----------
    k0 : float
        Weight of ``|s_theta|`` in the surfaces (17), (32); the paper requires ``k0 > 1``.
    k1, k2, k3 : float
        Gains of the sliding variables (14) used by the position controllers, all > 0.
    k3_heading : float
        ``k3`` of the heading-direction controller (34), (35); the paper uses 2.
    q1, q2 : float
        Diagonal of ``Q > 0`` in (20), (33), (35).
    p1, p2 : float
        Diagonal of ``P = P0 + Pf > 0``.
    fm1, fm2 : float
        Disturbance bounds ``f_mi >= 0`` of Assumption 1 (``Pf``); ``eta_i = p_i - f_mi`` is
        ``P0``, which Theorem 1 needs > 0, so ``fm1 < p1`` and ``fm2 < p2`` are required.

    Examples
    --------
    >>> Gains().k0
    1.1
    >>> Gains(k0=0.9)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: k0 must be > 1 (the surface (17) requires it), got 0.9
    >>> Gains(fm1=2.0)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: fm1 must be < p1 (eta_1 = p1 - fm1 > 0, Theorem 1), got fm1=2.0 >= p1=1.0
    """

    k0: float = field(default=1.1, metadata=_about(
        'k_0', 'm', _P.STATED, 'Sec. IV; (17) needs k_0 > 1', 1.1))
    k1: float = field(default=2.0, metadata=_about('k_1', '1/s', _P.STATED, 'Sec. IV', 2.0))
    k2: float = field(default=2.0, metadata=_about('k_2', '1/s', _P.STATED, 'Sec. IV', 2.0))
    k3: float = field(default=0.002, metadata=_about(
        'k_3 of (17), (32)', '1/s', _P.STATED, 'Sec. IV', 0.002))
    k3_heading: float = field(default=2.0, metadata=_about(
        'k_3 of (34), (35)', '1/s', _P.STATED, 'Sec. IV', 2.0))
    q1: float = field(default=10.0, metadata=_about('Q_1', '1/s', _P.STATED, 'Sec. IV', 10.0))
    q2: float = field(default=10.0, metadata=_about('Q_2', '1/s', _P.STATED, 'Sec. IV', 10.0))
    p1: float = field(default=1.0, metadata=_about('P_1', 'm/s²', _P.STATED, 'Sec. IV', 1.0))
    p2: float = field(default=1.0, metadata=_about('P_2', 'rad/s²', _P.STATED, 'Sec. IV', 1.0))
    fm1: float = field(default=0.5, metadata=_about(
        'f_m1', 'm/s²', _P.STATED, 'Sec. IV, which prints the unit N', 0.5))
    fm2: float = field(default=0.5, metadata=_about(
        'f_m2', 'rad/s²', _P.STATED, 'Sec. IV, which prints the unit N', 0.5))

    def __post_init__(self):
        k0 = check_finite("k0", self.k0)
        if not k0 > 1.0:
            raise ParameterError(
                f"k0 must be > 1 (the surface (17) requires it), got {show(self.k0)}")
        object.__setattr__(self, "k0", k0)
        pos = {n: check_positive for n in ("k1", "k2", "k3", "k3_heading", "q1", "q2", "p1", "p2")}
        pos.update(fm1=check_nonnegative, fm2=check_nonnegative)
        _coerce(self, pos)
        for i in (1, 2):
            fm, p = getattr(self, f"fm{i}"), getattr(self, f"p{i}")
            if not fm < p:
                raise ParameterError(
                    f"fm{i} must be < p{i} (eta_{i} = p{i} - fm{i} > 0, Theorem 1), "
                    f"got fm{i}={show(fm)} >= p{i}={show(p)}")

    @property
    def eta(self) -> tuple[float, float]:
        """``(eta_1, eta_2) = diag(P0) = diag(P - Pf)``; Theorem 1 needs both > 0."""
        return (self.p1 - self.fm1, self.p2 - self.fm2)


@dataclass(frozen=True)
class Switching:
    """Thresholds of Table I's supervisor, which the paper does not give.

    The heading-direction controller is entered when the reference is still
    (``|v_r| <= still_speed``), the planar distance to the reference is below ``enter_distance``
    and the robot's speed ``|v_c|`` is below ``enter_speed``.  It is left (back to the position
    controller) when the reference moves or the distance exceeds ``exit_distance``.  The
    heading mode has no position feedback (the literal (35) sets ``u1 = 0``; the default
    brakes), so a disturbance can push the robot away while it turns, and this hysteresis
    band is what brings the position controller back; under a persistent disturbance the
    distance then cycles between the two thresholds (the book's "Beyond the paper").

    Parameters
    ----------
    enter_distance : float
        Planar distance to the (still) reference below which the heading mode is entered
        (m, > 0).
    exit_distance : float
        Distance above which the heading mode is left (m); must be > ``enter_distance``.
    enter_speed : float
        Robot speed ``|v_c|`` below which the heading mode is entered (m/s, > 0).
    still_speed : float
        The reference counts as still when ``|v_r| <= still_speed`` (m/s, >= 0).
    brake : bool
        ``True`` (the default) departs from (35): in the heading mode it sets
        ``u1 = -q1 v_c - p1 sat(v_c)``, the sliding law of (35) applied to ``s_1 = v_c - v_r``,
        so that the robot stops instead of coasting at the speed it had when the mode began
        (under a zero-mean disturbance; a persistent one holds it at a drift speed).
        With ``brake=False`` (the literal (35)) Scenario 2's final posture depends on the
        seed; the book's reproducibility chapter shows both.
    n_surface : bool
        ``False`` keeps the surface (17) and law (20) for ``v_r < 0`` too (Table I's second
        row switched off), to show what the N-surface is for.

    Examples
    --------
    >>> Switching(enter_distance=0.2, exit_distance=0.1)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: exit_distance must be > enter_distance (hysteresis), got 0.1 <= 0.2
    """

    enter_distance: float = field(default=0.05, metadata=_about(
        'distance to enter (34)/(35)', 'm', _P.UNSPECIFIED, "Table I: 'sufficiently small'"))
    exit_distance: float = field(default=0.25, metadata=_about(
        'distance to leave (34)/(35)', 'm', _P.UNSPECIFIED, 'no hysteresis in the paper'))
    enter_speed: float = field(default=0.02, metadata=_about(
        '|v_c| to enter (34)/(35)', 'm/s', _P.UNSPECIFIED, 'not in the paper'))
    still_speed: float = field(default=1e-9, metadata=_about(
        '|v_r| counted as still', 'm/s', _P.UNSPECIFIED, "Table I: 'does not change'"))
    brake: bool = field(default=True, metadata=_about(
        'braking in the heading mode', '—', _P.DEPARTS, '(35) has u_1 = 0; we brake (chapter 5)',
        False))
    n_surface: bool = field(default=True, metadata=_about(
        '(32)/(33) for v_r < 0', '—', _P.STATED, 'Table I', True))

    def __post_init__(self):
        _coerce(self, {"enter_distance": check_positive, "exit_distance": check_positive,
                       "enter_speed": check_positive, "still_speed": check_nonnegative,
                       "brake": check_bool, "n_surface": check_bool})
        if not self.exit_distance > self.enter_distance:
            raise ParameterError(
                "exit_distance must be > enter_distance (hysteresis), "
                f"got {show(self.exit_distance)} <= {show(self.enter_distance)}")


#: The disturbance kinds: :meth:`DisturbanceKind.names`.
DISTURBANCE_KINDS = DisturbanceKind.names()


@dataclass(frozen=True)
class Disturbance:
    """Input disturbance ``f`` of (18)/(22), an acceleration (m/s², rad/s²).

    ``f`` enters the velocity-level plant (22), ``z_dot = z_r_dot + u - f`` with
    ``z = (v, omega)``, so it is an acceleration; the paper calls its units N, an
    erratum.  Every kind is piecewise constant on its own grid of ``sample_period``: it is
    a signal of time (or, for ``"worst"``, of the state sampled on that grid), the same
    whatever the control period of the sampled system or the steps of the continuous one.

    Parameters
    ----------
    kind : {"gaussian", "clipped", "none", "constant", "sine", "worst"}
        ``"gaussian"`` is Section IV's: independent normal draws, mean 0, variance
        ``variance``, one per sample period.  A Gaussian is unbounded, so it breaks
        Assumption 1; ``"clipped"`` clips the same draws to ``|f_i| <= bound`` and
        satisfies it.  ``"none"`` is f = 0.  The three bounded classes of Assumption 1 at
        its bound: ``"constant"`` is ``f = (bound, bound)``; ``"sine"`` is ``f =
        bound (sin w t, cos w t)`` with ``w = 2 pi / period``, slowly varying;
        ``"worst"`` is ``f = -bound sgn(A^T s)``, the disturbance within the bound that
        makes ``d/dt |s|^2 / 2`` largest at the sampled state (``s`` the sliding variable of
        the current mode and ``A = I + k0 sgn(s_theta) g e_2^T`` the factor by which ``f``
        enters its derivative; in the heading mode ``s = (v_c - v_r, s_theta)``, ``A = I``).
    variance : float
        Variance of each Gaussian draw (>= 0, (m/s²)²); the paper's 0.5.
    bound : float
        ``f_m`` of Assumption 1 for ``"clipped"``, ``"constant"``, ``"sine"`` and
        ``"worst"`` (>= 0, m/s² and rad/s²).
    sample_period : float or None
        The grid on which ``f`` is drawn or evaluated and then held (s); a multiple of the
        control period ``Options.dt``.  ``None``: the control period (1 ms by default).
    period : float
        Period of ``"sine"`` (s, > 0).

    Examples
    --------
    >>> Disturbance(kind="worst", bound=0.5).kind
    'worst'
    """

    kind: str = field(default=DisturbanceKind.GAUSSIAN.label, metadata=_about(
        'law of f', '—', _P.STATED, 'Sec. IV, mean 0', 'gaussian'))
    variance: float = field(default=0.5, metadata=_about(
        'variance of f_i', '(m/s²)², (rad/s²)²', _P.STATED, 'Sec. IV', 0.5))
    bound: float = field(default=0.5, metadata=_about(
        'f_m of the bounded kinds', 'm/s², rad/s²', _P.STATED, 'f_mi of Sec. IV', 0.5))
    sample_period: float | None = field(default=None, metadata=_about(
        'hold of each draw', 's', _P.UNSPECIFIED, 'None: the control period'))
    period: float = field(default=10.0, metadata=_about(
        "period of kind 'sine'", 's', _P.OURS_ONLY, 'a test signal'))

    def __post_init__(self):
        check_choice("disturbance kind", self.kind, DISTURBANCE_KINDS)
        _coerce(self, {"variance": check_nonnegative, "bound": check_nonnegative,
                       "period": check_positive})
        if self.sample_period is not None:
            object.__setattr__(self, "sample_period",
                               check_positive("sample_period", self.sample_period))

    @property
    def random(self) -> bool:
        """Whether the kind is drawn from each run's generator (``gaussian``, ``clipped``)."""
        return self.kind in ("gaussian", "clipped")

    @property
    def zero_buffer(self) -> bool:
        """Whether the loop's buffer of ``f`` stays zero: ``none`` (f = 0) and ``worst``
        (set by the loop itself from the state)."""
        return self.kind in ("none", "worst")


@dataclass(frozen=True)
class Kanayama:
    """Gains of the classical baseline, Kanayama et al.'s tracking law with a velocity loop.

    ``v_k = v_r cos e_theta + kx e_x``, ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)``
    with the errors in the robot's frame, and ``u = kv (z_k - z)`` drives the velocity-level
    plant (22) to them.  ``ky = kth**2 / 4`` is the critically damped choice for the
    linearised heading/lateral loop.

    Parameters
    ----------
    kx : float
        Gain of the along-track error ``e_x`` (> 0).
    ky : float
        Gain of the cross-track error ``e_y`` (> 0).
    kth : float
        Gain of the heading error ``sin e_theta`` (> 0).
    kv : float
        Gain of the velocity loop ``u = kv (z_k - z)`` (> 0).
    """

    kx: float = field(default=1.0, metadata=_about(
        'k_x', '1/s', _P.OURS_ONLY, 'baseline (chapter 8)'))
    ky: float = field(default=1.0, metadata=_about(
        'k_y', '1/m²', _P.OURS_ONLY, 'baseline (chapter 8)'))
    kth: float = field(default=2.0, metadata=_about(
        'k_θ', '1/m', _P.OURS_ONLY, 'baseline (chapter 8)'))
    kv: float = field(default=10.0, metadata=_about(
        'k_v of u = k_v (z_k − z)', '1/s', _P.OURS_ONLY, 'baseline'))

    def __post_init__(self):
        _coerce(self, {n: check_positive for n in ("kx", "ky", "kth", "kv")})


@dataclass(frozen=True)
class Dixon:
    """Gains of Dixon et al.'s unified tracking and regulation controller with a velocity
    loop (:func:`polarsmc.laws.dixon.control`).

    The defaults follow one rule, stated in :mod:`polarsmc.laws.kanayama`: ``k1 = k2 =
    alpha1 = lambda``, ``kv = 100 lambda``, ``eps1 = 0.02`` and ``alpha0`` from the
    initial error, with ``lambda = 2.55`` so that the settling time on Scenario 1 (f = 0,
    continuous system) equals the paper's controller's.

    Parameters
    ----------
    k1 : float
        Gain of the auxiliary error ``w`` (> 0).
    k2 : float
        Gain of ``z_tilde = z_d - z`` (> 0).
    alpha0 : float or None
        Initial excess of the oscillator's radius, ``delta_d(0) = alpha0 + eps1`` (> 0);
        ``None`` (default): the size of the run's initial error, ``|(w, z1, z2)(0)|``
        (:func:`polarsmc.laws.dixon.dixon_start`).
    alpha1 : float
        Decay rate of ``delta_d = alpha0 exp(-alpha1 t) + eps1`` (1/s, > 0).
    eps1 : float
        Final radius of the oscillator, ``|z_d| -> eps1`` (> 0): the persistent
        excitation, and the ultimate bound of ``|z| = |(theta_tilde, z2)|``.
    kv : float
        Gain of the velocity loop ``u = kv (z_k - z)`` (> 0).
    """

    k1: float = field(default=2.55, metadata=_about(
        'k_1, gain of w', '1/s', _P.OURS_ONLY, 'comparison chapter'))
    k2: float = field(default=2.55, metadata=_about(
        'k_2, gain of z̃', '1/s', _P.OURS_ONLY, 'comparison chapter'))
    alpha0: float | None = field(default=None, metadata=_about(
        "α_0, oscillator's initial excess", '—', _P.OURS_ONLY, "None: the initial error's size"))
    alpha1: float = field(default=2.55, metadata=_about(
        'α_1, its decay rate', '1/s', _P.OURS_ONLY, 'comparison chapter'))
    eps1: float = field(default=0.02, metadata=_about(
        'ε_1, excitation and ultimate bound', '—', _P.OURS_ONLY, 'comparison chapter'))
    kv: float = field(default=255.0, metadata=_about(
        'k_v of u = k_v (z_k − z)', '1/s', _P.OURS_ONLY, 'comparison chapter'))

    def __post_init__(self):
        _coerce(self, {n: check_positive for n in ("k1", "k2", "alpha1", "eps1", "kv")})
        _coerce(self, {"alpha0": _bound})


@dataclass(frozen=True)
class Aicardi:
    """Gains of Aicardi et al.'s polar-coordinate posture stabiliser with a velocity loop
    (:func:`polarsmc.laws.aicardi.control`).

    ``v = gamma cos(alpha) e``, ``omega = k alpha + gamma cos(alpha) sin(alpha) / alpha
    (alpha + h theta)``.  The defaults follow one rule, stated in
    :mod:`polarsmc.laws.kanayama`: ``gamma = lambda``, ``k = 2 lambda``, ``kv = 10 lambda``
    and ``h = 1``, with ``lambda = 2.16`` so that the settling time on Scenario 2 (f = 0,
    continuous system) equals the paper's controller's.

    Parameters
    ----------
    gamma : float
        Gain of the distance ``e`` (1/s, > 0).
    k : float
        Gain of the heading angle ``alpha`` (1/s, > 0).
    h : float
        Weight of the goal angle ``theta`` (> 0).
    kv : float
        Gain of the velocity loop ``u = kv (z_k - z)`` (> 0).
    """

    gamma: float = field(default=2.16, metadata=_about(
        'γ', '1/s', _P.OURS_ONLY, 'comparison chapter'))
    k: float = field(default=4.32, metadata=_about(
        'k, gain of α', '1/s', _P.OURS_ONLY, 'comparison chapter'))
    h: float = field(default=1.0, metadata=_about(
        'h, weight of θ', '—', _P.OURS_ONLY, 'comparison chapter'))
    kv: float = field(default=21.6, metadata=_about(
        'k_v of u = k_v (z_k − z)', '1/s', _P.OURS_ONLY, 'comparison chapter'))

    def __post_init__(self):
        _coerce(self, {n: check_positive for n in ("gamma", "k", "h", "kv")})


@dataclass(frozen=True)
class Velocity:
    """Gains of the kinematic laws under the velocity-error sliding surface
    (``Options(controller="velocity")``, :mod:`polarsmc.laws.velocity`).

    The sliding loop ``u = z_d_dot - Q s - P sat(s)`` on ``s = z - z_d`` takes ``Q`` and
    ``P`` from :class:`Gains` (``q1, q2, p1, p2``; ``p_i > fm_i`` there is its reaching
    condition, the velocity surface's ``A`` being ``I``); this record holds the gains of
    the two kinematic laws that give ``z_d``: Kanayama et al.'s tracking law with
    ``|v_r|`` on the heading term (a moving reference) and Aicardi et al.'s posture law
    (a still one).  In Table I's heading row ``z_d`` is Kanayama et al.'s law at the
    still reference with :attr:`Gains.k3_heading` as its heading gain.  The defaults
    are those of :class:`Kanayama` and :class:`Aicardi`, so that the velocity loop is
    the only difference from those comparison controllers.

    Parameters
    ----------
    kx : float
        Gain of the along-track error ``e_x`` (1/s, > 0).
    ky : float
        Gain of the cross-track error ``e_y`` (1/m², > 0).
    kth : float
        Gain of ``|v_r| sin e_theta`` (1/m, > 0).
    gamma : float
        Aicardi et al.'s gain of the distance ``e`` (1/s, > 0).
    k : float
        Aicardi et al.'s gain of the angle ``alpha`` (1/s, > 0).
    h : float
        Aicardi et al.'s weight of the goal angle ``theta`` (> 0).

    Examples
    --------
    >>> Velocity().kth
    2.0
    >>> Velocity(ky=0.0)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: ky must be > 0, got 0.0
    """

    kx: float = field(default=1.0, metadata=_about(
        'k_x of the velocity law', '1/s', _P.OURS_ONLY, 'velocity chapter (14)'))
    ky: float = field(default=1.0, metadata=_about(
        'k_y of the velocity law', '1/m²', _P.OURS_ONLY, 'velocity chapter (14)'))
    kth: float = field(default=2.0, metadata=_about(
        'k_θ of the velocity law', '1/m', _P.OURS_ONLY, 'velocity chapter (14)'))
    gamma: float = field(default=2.16, metadata=_about(
        'γ of the velocity law', '1/s', _P.OURS_ONLY, 'velocity chapter (14)'))
    k: float = field(default=4.32, metadata=_about(
        'k (gain of α) of the velocity law', '1/s', _P.OURS_ONLY,
        'velocity chapter (14)'))
    h: float = field(default=1.0, metadata=_about(
        'h (weight of θ) of the velocity law', '—', _P.OURS_ONLY,
        'velocity chapter (14)'))

    def __post_init__(self):
        _coerce(self, {n: check_positive for n in ("kx", "ky", "kth", "gamma", "k", "h")})


def amplified_bounds(k0: float, fm1: float, fm2: float) -> tuple[float, float]:
    """Bounds of ``|(A f)_i|``, ``A = I + k0 sgn(s_theta) g e_2^T``, for ``|f_i| <= fm_i``:
    ``(fm1 + sqrt(2) k0 fm2, (1 + sqrt(2) k0) fm2)``, since ``(A f)_1 = f1 + k0
    sgn(s_theta) g1 f2``, ``(A f)_2 = (1 + k0 sgn(s_theta) g2) f2`` and ``|g1|, |g2| <=
    |cos a| + |sin a| <= sqrt(2)``.

    Examples
    --------
    >>> [round(b, 4) for b in amplified_bounds(0.5, 0.5, 0.5)]
    [0.8536, 0.8536]
    """
    r = math.sqrt(2.0) * k0
    return (fm1 + r * fm2, (1.0 + r) * fm2)


#: The repaired controller's bound on ``k0``: ``|g2| <= sqrt(2)``, so ``k0 < 1/sqrt(2)``
#: keeps ``D = 1 + k0 sgn(s_theta) g2 >= 1 - sqrt(2) k0 > 0``.
REPAIRED_K0_MAX = 1.0 / math.sqrt(2.0)

#: The readings of ``d/dt |s_theta|`` :class:`Repaired` accepts (:attr:`Repaired.reading`).
REPAIRED_READINGS = ("exact", "kinematic")


@dataclass(frozen=True)
class Repaired:
    """The gain of the repaired controller (``Options(controller="repaired")``).

    The repaired controller is Table I's: the surfaces (17)/(32), the laws (20)/(33) read
    exactly (the 2x2 system in ``u`` solved, ``derivative="exact"`` whatever
    ``Options.derivative`` says; ``reading="kinematic"`` is the ablation that does not)
    and the heading controller (34)/(35), with ``k0`` taken from here instead of
    :attr:`Gains.k0`.  ``D = 1 + k0 sgn(s_theta) g2`` with ``|g2| <=
    sqrt(2)`` (``g = R(a) (sat rho_e, sat phi_e)``, the switches bounded by 1), so
    ``k0 < 1/sqrt(2)`` keeps ``D >= 1 - sqrt(2) k0 > 0`` in every state and both modes
    (the N-surface (32) negates ``g2``, which leaves the bound unchanged).  The price: the
    paper's ``k0 > 1``, which (29) uses to make the position errors converge whatever
    ``s_theta`` does, is given up.

    The disturbance enters ``ds/dt`` as ``-A f`` with ``A = I + k0 sgn(s_theta) g e_2^T``,
    ``|(A f)_1| <= fm1 + sqrt(2) k0 fm2`` and ``|(A f)_2| <= (1 + sqrt(2) k0) fm2``; the
    reaching argument (28) needs ``P`` to dominate these bounds (:meth:`check`).

    ``|s_theta|`` makes the exact law jump where ``s_theta`` changes sign (``A`` holds
    ``sgn(s_theta)``); with ``f != 0`` a sliding motion on ``s_theta = 0`` appears, which
    an adaptive integrator cannot step across.  ``smooth_width = w > 0`` replaces
    ``|s_theta|`` by the Huber function ``h`` (:func:`~polarsmc.laws.surfaces.abs_smooth`):
    ``|s_theta|`` for ``|s_theta| >= w``, ``s_theta^2 / (2 w) + w / 2`` inside, with ``h' =
    sat(s_theta / w)``, ``|h'| <= 1``, so ``A = I + k0 h'(s_theta) g e_2^T`` is
    continuous and ``D = 1 + k0 h' g2 >= 1 - sqrt(2) k0`` still.  The default is
    the smoothed surface with ``w = 0.05`` (the width of ``Options.boundary_layer``): with
    ``|s_theta|`` the closed loop's solutions are Filippov solutions whose sliding motion
    on ``s_theta = 0`` the reaching argument does not cover, and the continuous system
    stalls there (Scenario 6 under the disturbance at the bound; refinement checks that
    leave fewer of a map's cells unchanged, ``benchmarks/repaired.json``); with ``h`` the law is
    continuous, ``ds/dt = -Q s - P sat(s) - A f`` holds at every instant, and the maps
    are as large or larger (``benchmarks/repaired.json``).  The cost: inside the band the
    surface is not (17); it exceeds it by at most ``k0 (w / 2) |g|``.  ``None`` keeps the
    surfaces' ``|s_theta|``.

    Parameters
    ----------
    k0 : float
        Weight of ``|s_theta|`` in the surfaces, ``0 <= k0 < 1/sqrt(2)``
        (:data:`REPAIRED_K0_MAX`).  The default 0.5 is a round value inside the range
        of a sweep of the line map where every start converges (chapter "A repaired
        controller").  k0 = 0, an explicit law with ``A = I``, converges there too, so
        lowering the paper's k0 does the work there; k0 > 0 helps only the point map.
        From 0.6 on some far starts cross the default ``Options.diverge_bound`` in a
        transient during reaching: in continuous time they converge with a higher
        guard (no finite escape is possible during reaching while ``rho_c > 0``), at
        1 kHz they diverge.
    smooth_width : float or None
        A finite number ``> 0`` (default 0.05): the width ``w`` of the smoothed
        ``h(s_theta)``; ``None``: the surfaces' ``|s_theta|``.
    reading : {"exact", "kinematic"}
        ``"exact"`` (default, the repaired law): the 2x2 system in ``u`` is solved.
        ``"kinematic"``: an ablation, not a controller with a proof; the law drops the
        ``omega_dot_e`` term of ``d/dt |s_theta|`` as ``Options(derivative="kinematic")``
        does for the paper's law, so ``ds/dt = u + b`` with ``A`` left out and the
        residual ``(A - I) u`` not cancelled.  At ``k0 = 0`` the two readings are the
        same law (``A = I``).  ``Options.derivative`` is ignored either way.

    Examples
    --------
    >>> round(Repaired().margin, 4)
    0.2929
    >>> Repaired(k0=0.75)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: repaired k0 must be >= 0 and < 1/sqrt(2) = 0.70711 (D = 1 + k0 sgn(s_theta) g2 >= 1 - sqrt(2) k0 > 0), got 0.75
    >>> Repaired().w_theta, Repaired(smooth_width=None).w_theta
    (0.05, 0.0)
    >>> Repaired(reading="backward")
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: repaired reading must be one of ('exact', 'kinematic'), got 'backward'
    """

    k0: float = field(default=0.5, metadata=_about(
        'k_0 of the repaired law, < 1/√2', 'm', _P.OURS_ONLY, 'repaired law (chapter 13)'))
    smooth_width: float | None = field(default=0.05, metadata=_about(
        'w_θ of the smoothed |s_θ| (None: |s_θ|)', 'rad/s', _P.OURS_ONLY,
        'repaired law (chapter 13)'))
    reading: str = field(default="exact", metadata=_about(
        'reading of d|s_θ|/dt (kinematic: an ablation)', '—', _P.OURS_ONLY,
        'repaired law (chapter 13)'))

    def __post_init__(self):
        check_choice("repaired reading", self.reading, REPAIRED_READINGS)
        k0 = check_finite("repaired k0", self.k0)
        if not 0.0 <= k0 < REPAIRED_K0_MAX:
            raise ParameterError(
                f"repaired k0 must be >= 0 and < 1/sqrt(2) = {REPAIRED_K0_MAX:.5f} "
                f"(D = 1 + k0 sgn(s_theta) g2 >= 1 - sqrt(2) k0 > 0), got {show(self.k0)}")
        object.__setattr__(self, "k0", k0)
        if self.smooth_width is not None:
            object.__setattr__(self, "smooth_width",
                               check_positive("repaired smooth_width", self.smooth_width))

    @property
    def w_theta(self) -> float:
        """The compiled laws' width of the smoothed ``|s_theta|``: 0 for ``None``."""
        return 0.0 if self.smooth_width is None else self.smooth_width

    @property
    def margin(self) -> float:
        """``1 - sqrt(2) k0``, the lower bound of ``D`` in every state."""
        return 1.0 - math.sqrt(2.0) * self.k0

    def amplified(self, gains: Gains) -> tuple[float, float]:
        """Bounds of ``|(A f)_1|`` and ``|(A f)_2|`` for ``|f_i| <= fm_i`` of ``gains``
        (:func:`amplified_bounds` with this ``k0``)."""
        return amplified_bounds(self.k0, gains.fm1, gains.fm2)

    def check(self, gains: Gains) -> Gains:
        """Raise :class:`ParameterError` unless ``p_i`` exceeds the bound of ``|(A f)_i|``
        (:meth:`amplified`): the reaching condition of the repaired law.

        An argument check (it refuses gains, as ``__post_init__`` refuses fields), which
        :func:`~polarsmc.sim.simulate.simulate` runs for ``controller="repaired"``; not a
        claim check of :mod:`polarsmc.studies.claims`.

        Parameters
        ----------
        gains : Gains
            The gains the repaired law would run with.

        Returns
        -------
        Gains
            ``gains`` itself, when they pass.

        Examples
        --------
        >>> Repaired().check(Gains(p2=0.7))
        Traceback (most recent call last):
        ...
        polarsmc.ParameterError: p2 must be > (1 + sqrt(2) k0) fm2 = 0.8536 (the disturbance amplified by A = I + k0 sgn(s_theta) g e_2^T, repaired controller with k0=0.5), got p2=0.7
        """
        rules = ("fm1 + sqrt(2) k0 fm2", "(1 + sqrt(2) k0) fm2")
        for i, (bound, rule) in enumerate(zip(self.amplified(gains), rules), start=1):
            p = getattr(gains, f"p{i}")
            if not p > bound:
                raise ParameterError(
                    f"p{i} must be > {rule} = {bound:.4g} (the disturbance amplified by "
                    f"A = I + k0 sgn(s_theta) g e_2^T, repaired controller with "
                    f"k0={show(self.k0)}), got p{i}={show(p)}")
        return gains


def _bound(name: str, value):
    """``None`` (no bound) or a finite number > 0."""
    return None if value is None else check_positive(name, value)


@dataclass(frozen=True)
class Actuators:
    """Bounds of the actuators, which the paper leaves to further study (Section V).

    Every bound is ``None`` (unbounded, the paper's assumption and the default) or a finite
    number > 0.  The loop applies them to the input ``u`` of every controller, in the
    sampled and in the continuous system, in this order (:mod:`polarsmc.sim.actuators`):

    1. ``torque``: the computed torque (19), ``tau = H u + F(z)``, is clipped per wheel
       and the plant receives the acceleration those torques produce,
       ``u = H^{-1} (tau_clipped - F(z))``;
    2. ``wheel_acceleration``: if a wheel's angular acceleration ``(u1 -+ b u2) / r``
       exceeds the bound, both are scaled down by the factor that brings the larger to it.
       The ratio of the wheels' accelerations (the commanded turn) is kept, and the
       torques stay within their bound, being a convex combination of the clipped torques
       and ``F(z)`` (provided ``|F_i(z)|`` alone is within it); a per-wheel clip would
       not ensure that, since the wheels' torques couple through ``H``;
    3. ``speed``, ``turn_rate``: the plant is a saturated integrator,
       ``z_dot = diag(input_gain) u - f`` with a component zeroed while ``|v_c|``
       (``|omega_c|``) is at its bound and the acceleration would push it beyond, and
       the velocity clamped to the bound.  This acts on the plant's acceleration, the
       disturbance included, not on the recorded input: ``u1_applied``, ``u2_applied``
       are the input after steps 1-2, and their torques (``tau_left``, ``tau_right``)
       are within the torque bound.  A zeroing of the input itself, before or after the
       torque clip, makes the closed loop chatter across the bound (the step of the
       continuous system collapses) or breaks the torque bound by up to ``2 |F(z)|``.

    ``r``, ``b`` and ``H``, ``F`` are those of the ``robot`` passed to
    :func:`~polarsmc.sim.simulate.simulate`.  A case whose initial velocity is beyond a bound
    is refused (:class:`ParameterError`): the actuators could not have produced it.

    Parameters
    ----------
    speed : float or None
        Bound on ``|v_c|`` (m/s).
    turn_rate : float or None
        Bound on ``|omega_c|`` (rad/s).
    wheel_acceleration : float or None
        Bound on each wheel's ``|angular acceleration|`` (rad/s^2).
    torque : float or None
        Bound on each wheel's ``|torque|`` (N m).

    Examples
    --------
    >>> Actuators(speed=1.0, turn_rate=2.0, torque=5.0).bounded
    True
    >>> Actuators().bounded
    False
    >>> Actuators(torque=0.0)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: torque must be > 0, got 0.0
    """

    speed: float | None = field(default=None, metadata=_about(
        '|v| bound', 'm/s', _P.OURS_ONLY, 'None: unbounded, as in the paper'))
    turn_rate: float | None = field(default=None, metadata=_about(
        '|ω| bound', 'rad/s', _P.OURS_ONLY, 'None: unbounded, as in the paper'))
    wheel_acceleration: float | None = field(default=None, metadata=_about(
        'wheel acceleration bound', 'rad/s²', _P.OURS_ONLY, 'None: unbounded, as in the paper'))
    torque: float | None = field(default=None, metadata=_about(
        'wheel torque bound', 'N m', _P.OURS_ONLY, 'None: unbounded, as in the paper'))

    def __post_init__(self):
        _coerce(self, {n: _bound for n in ("speed", "turn_rate", "wheel_acceleration",
                                           "torque")})

    @property
    def bounded(self) -> bool:
        """Whether any bound is set."""
        return any(getattr(self, f.name) is not None for f in fields(self))


#: The names each choice of :class:`Options` accepts, from the enums that give the
#: compiled code its integer codes (:mod:`polarsmc.base.enums`), so they are written once.
CONTROLLERS = Controller.names()
DERIVATIVES = Derivative.names()
SIGNUMS = Signum.names()
ORIGIN_RULES = Origin.names()
SYSTEMS = System.names()

MAX_SUBSTEPS = 1000
#: ``Options.crawl_steps``' default: the accepted steps under 10 us in a row after which
#: a continuous run is "stalled".  A lower crawl is a choice per study, measured where it
#: is made: at 200 the exact reading's four 16 x 16 x 8 maps of chapter 09 (4,649 stalls,
#: half of them within 1.3e-5 s of the start) give every run the same status, and every
#: run that does not stall the same bits, in a sixth of the solver steps; but the repaired
#: law's line map with the 1e10 guard at k0 = 0.65 (chapter 13) has a run whose large
#: transient takes more than 200 steps under 10 us and then converges.
CRAWL_STEPS = 2000
MAX_CRAWL_STEPS = 10**6

#: The range of :attr:`Options.rtol` in which a relative tolerance means something.
RTOL_RANGE = (1e-13, 1e-2)

#: The dwell (s) of ``simulate(settle=...)`` that the refinement checks
#: (benchmarks/settle.py on the 50 x 50 x 8 line map, tests/test_continuous.py and
#: tests/test_regions.py on small maps) find leaves every verdict as it is for runs to
#: the horizon: ``sweep --settle``'s suggestion and the headline maps' dwell.
SETTLE = 0.5


@dataclass(frozen=True)
class Options:
    """Simulation and implementation choices the paper leaves open.

    Parameters
    ----------
    dt : float
        Control period (s); the controller is sampled every ``dt`` and held (zero-order hold).
    substeps : int
        RK4 steps per control period (the integration step is ``dt / substeps``); an integer
        from 1 to 1000.
    derivative : {"kinematic", "exact", "backward"}
        Reading of ``d/dt |s_theta|`` in (20), (33): ``"exact"`` keeps ``omega_c_dot`` (which
        is the control ``u2`` itself) and solves the resulting 2x2 linear system;
        ``"kinematic"`` differentiates along the kinematics only (drops ``omega_dot_e``);
        ``"backward"`` takes ``(|s_theta(t)| - |s_theta(t - dt)|) / dt`` from the previous
        sample, as a digital implementation would (sampled system only; the kinematic
        value at a run's first sample and after a change of mode).
    signum : {"sat", "sign"}
        ``"sat"`` replaces every signum in the laws and surfaces by ``sat(x / boundary_layer)``,
        as Section IV does; ``"sign"`` keeps the signum of the theory.
    boundary_layer : float
        Width of the saturation (used when ``signum="sat"``).
    rho_eps : float
        ``rho_epsilon`` of Section III: below it the reference stops (``v_r = omega_r = 0``),
        and the controller divides by ``max(rho, rho_eps)`` instead of ``rho``.
    origin : {"cartesian", "freeze", "joint"}
        How Section IV's rule "all rates zero for rho_c, rho_r < rho_eps" is read.
        ``"joint"`` (default): the robot is integrated in Cartesian form (10), which has no
        singularity at the origin, and its posture is held only while *both* the robot and the
        (stopped) reference are inside ``rho_eps``.  ``"cartesian"``: never held.
        ``"freeze"``: (11) is integrated with the robot's rates zero whenever
        ``rho_c < rho_eps``, whatever the reference does; a robot starting at the origin, as in
        Scenario 6, then never moves.
    det_tol : float
        With ``derivative="exact"``, a run whose determinant falls below this in magnitude
        stops with status ``"singular"``.
    diverge_bound : float
        A run whose state or input leaves this bound (or becomes non-finite) stops with
        status ``"diverged"``; a case that starts beyond it is refused by
        :func:`~polarsmc.sim.simulate.simulate` (:func:`~polarsmc.sim.arguments.within_bound`).
    settle_distance, settle_heading : float
        Tolerances for the settling times of the summary (m, rad).
    controller : {"chwa", "kanayama", "dixon", "aicardi", "repaired", "velocity"}
        ``"chwa"``: Table I's three controllers.  ``"repaired"``: the same with ``k0``
        from ``repaired`` (``k0 < 1/sqrt(2)``, so that ``D`` stays away from zero) and
        the position laws read exactly, whatever ``derivative`` says (:class:`Repaired`);
        :func:`~polarsmc.sim.simulate.simulate` refuses gains whose ``P`` does not dominate
        the amplified disturbance (:meth:`Repaired.check`).  The others are the comparison
        controllers of :mod:`polarsmc.laws.kanayama`, each a kinematic law with a velocity
        loop ``u = kv (z_k - z)`` on the same plant (22), bypassing the supervisor and
        ignoring ``derivative`` and ``signum``: ``"kanayama"``, Kanayama et al.'s tracking
        law (:class:`Kanayama`); ``"dixon"``, Dixon et al.'s unified tracking and
        regulation controller, the paper's [9], with its oscillator ``z_d``
        (:class:`Dixon`); ``"aicardi"``, Aicardi et al.'s polar posture stabiliser
        (:class:`Aicardi`), which applies only to a reference that never moves
        (:func:`polarsmc.sim.registry.applies`; :func:`~polarsmc.sim.simulate.simulate` refuses
        other cases).
        ``"velocity"``: a sliding surface on the velocity error, ``s = z - z_d``, over
        Kanayama et al.'s law with ``|v_r|`` (a moving reference), Aicardi et al.'s (a
        still one) or, in Table I's heading row, the turn to the reference's heading,
        under Table I's supervisor, with ``Q``, ``P`` and ``k3_heading`` of
        :class:`Gains` and the kinematic gains of :class:`Velocity`
        (:mod:`polarsmc.laws.velocity`).
    kanayama : Kanayama
        Gains of Kanayama et al.'s law.
    dixon : Dixon
        Gains of Dixon et al.'s controller.
    aicardi : Aicardi
        Gains of Aicardi et al.'s stabiliser.
    repaired : Repaired
        ``k0`` of the repaired controller.
    velocity : Velocity
        Gains of the kinematic laws of the velocity-surface controller.
    input_gain : tuple of float
        Multiplies ``u`` in the plant, ``z_dot = z_r_dot + diag(input_gain) u - f``: what a
        computed torque (19) built on a wrong ``H`` does (e.g. a mass error scales ``u1``).
        A pair of numbers, both > 0; (1, 1) is the paper's exact model.
    system : {"sampled", "continuous"}
        ``"sampled"``: the controller is sampled every ``dt`` and held (a digital
        controller; its verdicts depend on ``dt``).  ``"continuous"``: the law is
        evaluated at every instant, as in Theorem 1, and the closed loop is integrated by
        an adaptive Dormand-Prince 5(4) method with ``rtol``, ``atol`` and ``max_step``;
        ``dt`` is then only the hold period of the disturbance and the grid of the
        records.  The continuous system needs ``signum="sat"``: with the signum its
        right-hand side is discontinuous (a Filippov system), which an adaptive
        Runge-Kutta method does not solve.
    rtol, atol : float
        Relative and absolute tolerances of the continuous system's steps; ``atol > 0``
        and ``RTOL_RANGE[0] <= rtol <= RTOL_RANGE[1]`` (1e-13 to 1e-2): below, the
        tolerance is beneath the rounding of double precision; above, the error estimate
        accepts any step up to ``max_step`` and error control is in effect off.
    max_step : float
        Largest step of the continuous system (s); it also bounds how late a switch of
        the supervisor can be seen.
    crawl_steps : int
        A continuous run whose accepted steps stay below 10 µs for this many steps in a
        row ends "stalled": its step has collapsed onto a discontinuity of the
        right-hand side, or a transient needs such steps.  1 to ``MAX_CRAWL_STEPS``;
        the default :data:`CRAWL_STEPS` (2,000).
    early_exit : float or None
        If set, a run stops (status ``"ok"``) once its errors have stayed within
        ``settle_distance`` and ``settle_heading`` for this long (s): for sweeps that only
        need the verdict.  ``None`` (default) runs every case to the horizon.

    Examples
    --------
    >>> Options(substeps=0)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: substeps must be an integer >= 1 and <= 1000, got 0
    """

    dt: float = field(default=1e-3, metadata=_about(
        'control period Δt', 's', _P.UNSPECIFIED, 'zero-order hold'))
    substeps: int = field(default=1, metadata=_about(
        'RK4 steps per Δt', '—', _P.UNSPECIFIED, 'integrator not given'))
    derivative: str = field(default=Derivative.KINEMATIC.label, metadata=_about(
        'reading of d/dt|s_θ| in (20)', '—', _P.UNSPECIFIED, 'implicit; chapter 4'))
    signum: str = field(default=Signum.SAT.label, metadata=_about(
        'sgn replaced by', '—', _P.STATED, 'Sec. IV', 'sat'))
    boundary_layer: float = field(default=0.05, metadata=_about(
        'saturation width', 'that of its argument', _P.UNSPECIFIED, 'width not given'))
    rho_eps: float = field(default=0.01, metadata=_about(
        'ρ_ε', 'm', _P.STATED, 'Sec. III, IV', 0.01))
    origin: str = field(default=Origin.JOINT.label, metadata=_about(
        'rule for ρ < ρ_ε', '—', _P.UNSPECIFIED,
        "'for ρ_c, ρ_r < ρ_ε': both or either? chapter 7"))
    det_tol: float = field(default=1e-3, metadata=_about(
        '|D| below which a run stops', '—', _P.OURS_ONLY, 'exact reading only'))
    diverge_bound: float = field(default=1e6, metadata=_about(
        'bound of a diverged run', 'SI', _P.OURS_ONLY, 'a guard'))
    settle_distance: float = field(default=0.05, metadata=_about(
        'settling tolerance', 'm', _P.OURS_ONLY, 'a metric'))
    settle_heading: float = field(default=0.02, metadata=_about(
        'settling tolerance', 'rad', _P.OURS_ONLY, 'a metric'))
    controller: str = field(default=Controller.CHWA.label, metadata=_about(
        'control law', '—', _P.STATED, 'Table I', 'chwa'))
    kanayama: Kanayama = field(default=Kanayama(), metadata=_about(
        'baseline gains', '—', _P.OURS_ONLY, 'the Kanayama rows'))
    dixon: Dixon = field(default=Dixon(), metadata=_about(
        'gains of [9]', '—', _P.OURS_ONLY, 'the Dixon rows'))
    aicardi: Aicardi = field(default=Aicardi(), metadata=_about(
        'posture stabiliser gains', '—', _P.OURS_ONLY, 'the Aicardi rows'))
    repaired: Repaired = field(default=Repaired(), metadata=_about(
        "repaired law's k0", '—', _P.OURS_ONLY, 'the Repaired row'))
    velocity: Velocity = field(default=Velocity(), metadata=_about(
        "velocity-surface law's gains", '—', _P.OURS_ONLY, 'the Velocity rows'))
    input_gain: tuple = field(default=(1.0, 1.0), metadata=_about(
        'gain error of (19)', '—', _P.STATED, 'H, F known (Assumption 1)', (1.0, 1.0)))
    system: str = field(default=System.SAMPLED.label, metadata=_about(
        'sampled or continuous law', '—', _P.UNSPECIFIED, 'not said'))
    rtol: float = field(default=1e-6, metadata=_about(
        'relative tolerance', '—', _P.OURS_ONLY, 'continuous system only'))
    atol: float = field(default=1e-9, metadata=_about(
        'absolute tolerance', 'SI', _P.OURS_ONLY, 'continuous system only'))
    max_step: float = field(default=0.01, metadata=_about(
        'largest step', 's', _P.OURS_ONLY, 'continuous system only'))
    crawl_steps: int = field(default=CRAWL_STEPS, metadata=_about(
        'steps under 10 µs that stall a run', '—', _P.OURS_ONLY,
        'continuous system only'))
    early_exit: float | None = field(default=None, metadata=_about(
        'stop once settled this long', 's', _P.OURS_ONLY, 'for sweeps'))

    def __post_init__(self):
        if self.early_exit is not None:
            object.__setattr__(self, "early_exit", check_positive("early_exit",
                                                                  self.early_exit))
        rtol = check_positive("rtol", self.rtol)
        if not RTOL_RANGE[0] <= rtol <= RTOL_RANGE[1]:
            raise ParameterError(
                f"rtol must be >= {RTOL_RANGE[0]:g} and <= {RTOL_RANGE[1]:g} (below, beneath "
                "double precision's rounding; above, no error control), got "
                f"{show(self.rtol)}")
        _coerce(self, {n: check_positive for n in ("dt", "boundary_layer", "rho_eps", "det_tol",
                                                   "diverge_bound", "settle_distance",
                                                   "settle_heading", "rtol", "atol",
                                                   "max_step")})
        object.__setattr__(self, "substeps", check_int("substeps", self.substeps, 1, MAX_SUBSTEPS))
        object.__setattr__(self, "crawl_steps", check_int("crawl_steps", self.crawl_steps, 1,
                                                          MAX_CRAWL_STEPS))
        raw = self.input_gain
        if isinstance(raw, np.ndarray):
            pair = raw.shape == (2,)
        else:
            pair = isinstance(raw, Sequence) and not isinstance(raw, (str, bytes)) and len(raw) == 2
        if not pair:
            raise ParameterError(f"input_gain must be a pair of numbers > 0, got {show(raw)}")
        object.__setattr__(self, "input_gain", tuple(check_positive("input_gain", g) for g in raw))
        for name, cls in (("kanayama", Kanayama), ("dixon", Dixon), ("aicardi", Aicardi),
                          ("repaired", Repaired), ("velocity", Velocity)):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(f"{name} must be a {cls.__name__}, "
                                     f"got {show(getattr(self, name))}")
        for name, allowed in (("derivative", DERIVATIVES), ("signum", SIGNUMS),
                              ("origin", ORIGIN_RULES), ("controller", CONTROLLERS),
                              ("system", SYSTEMS)):
            check_choice(name, getattr(self, name), allowed)
        if self.system == "continuous" and self.signum != "sat":
            raise ParameterError("system='continuous' needs signum='sat': with the signum "
                                 "the right-hand side is discontinuous; use the sampled "
                                 "system for it")
        if self.controller == "repaired" and not self.repaired.margin > self.det_tol:
            raise ParameterError(
                f"repaired k0 must keep 1 - sqrt(2) k0 > det_tol = {show(self.det_tol)} "
                f"(else a run may stop 'singular'), got k0={show(self.repaired.k0)}")
        if self.system == "continuous" and self.derivative == "backward":
            raise ParameterError("derivative='backward' needs system='sampled': a backward "
                                 "difference over one control period has no meaning in "
                                 "the continuous system")


#: Parameters of the table that are not fields of this module's or the robot's
#: dataclasses: the case's (Table II) and ``simulate``'s seed.
_OUTSIDE = {
    ("Case", "reference"): _about("reference posture, v_r, ω_r", "m, rad; m/s, rad/s",
                                  _P.TABLE_II, "compared below"),
    ("Case", "robot"): _about("robot posture ρ_c, φ_c, θ_c", "m, rad, rad", _P.TABLE_II,
                              "compared below"),
    ("Case", "velocity"): _about("z_c(0) = (v_c, ω_c)", "m/s, rad/s", _P.UNSPECIFIED,
                                 "not given"),
    ("Case", "duration"): _about("horizon", "s", _P.UNSPECIFIED,
                                 "not in the text (figures only)"),
    ("Case", "label"): _about("run label", "—", _P.OURS_ONLY, "a name for tables"),
    ("simulate()", "seed"): _about("seed of the draws", "—", _P.UNSPECIFIED, "not given"),
}


def _sources() -> dict:
    """The parameter table's groups: name -> the instance whose values are ours."""
    from ..model.case import Case
    from ..model.dynamics import Robot
    from ..model.scenarios import scenario

    return {"Gains": Gains(), "Switching": Switching(), "Disturbance": Disturbance(),
            "Options": Options(), "Kanayama": Kanayama(), "Dixon": Dixon(),
            "Aicardi": Aicardi(), "Repaired": Repaired(), "Actuators": Actuators(),
            "Robot": Robot(), "Case": (Case, scenario(1))}


def _show(value) -> str:
    if isinstance(value, (Kanayama, Dixon, Aicardi, Repaired)):
        return f"the {type(value).__name__} rows"
    if is_dataclass(value):
        return "Table II below"
    return f"{value:g}" if isinstance(value, float) else str(value)


def parameter_table(sources: dict | None = None, *, values: bool = False):
    """Every parameter a simulation needs, with the paper's symbol, unit and value beside
    ours: one row per field of the parameter classes, and ``simulate``'s ``seed``.

    The rows come from each field's metadata (:func:`polarsmc.base.enums.about`); a field
    without it is refused, so a new parameter cannot miss its row.  The case's fields
    (its reference and posture, from Table II) and the seed have theirs here.

    Parameters
    ----------
    sources : dict, optional
        Group name -> a dataclass instance whose field values are "ours", or a pair
        (dataclass, instance) to tabulate only the fields of the first; default the
        package's defaults: ``Gains``, ``Switching``, ``Disturbance``, ``Options``,
        ``Kanayama``, ``Dixon``, ``Aicardi``, ``Repaired``, ``Actuators``, ``Robot`` and
        ``Case`` (the fields of a case, with Scenario 1's values).
    values : bool
        Also return the raw values, columns ``paper value`` and ``our value`` (to compare
        them; the other columns are for reading).

    Returns
    -------
    DataFrame
        Indexed by ``parameter`` (``"Gains.k0"``); columns ``symbol``, ``unit``,
        ``paper`` (the paper's value where it states one, else "—"), ``polarsmc``,
        ``status`` (a :class:`~polarsmc.base.enums.Provenance` label) and ``source, or
        where the paper is silent``.

    Raises
    ------
    ValueError
        If a field has no metadata; the message lists every such field.

    Examples
    --------
    >>> t = parameter_table(values=True)
    >>> t.loc["Gains.k0", ["paper", "polarsmc", "status"]].tolist()
    ['1.1', '1.1', 'stated']
    >>> t.loc["Switching.brake", ["paper value", "our value"]].tolist()
    [False, True]
    """
    import inspect

    import pandas as pd

    from .simulate import simulate

    sources = _sources() if sources is None else sources
    rows, missing = [], []
    pairs = {g: (o if isinstance(o, tuple) else (type(o), o)) for g, o in sources.items()}
    entries = [((group, f.name), f.metadata or _OUTSIDE.get((group, f.name)),
                getattr(obj, f.name))
               for group, (cls, obj) in pairs.items() for f in fields(cls)]
    entries.append((("simulate()", "seed"), _OUTSIDE[("simulate()", "seed")],
                    inspect.signature(simulate).parameters["seed"].default))
    for key, meta, ours in entries:
        if not meta:
            missing.append(".".join(key))
            continue
        stated = meta["provenance"] in (_P.STATED, _P.DEPARTS)
        row = {"parameter": ".".join(key), "symbol": meta["symbol"], "unit": meta["unit"],
               "paper": _show(meta["paper"]) if stated else "—", "polarsmc": _show(ours),
               "status": meta["provenance"].label,
               "source, or where the paper is silent": meta["source"]}
        if values:
            row.update({"paper value": meta["paper"], "our value": ours})
        rows.append(row)
    if missing:
        raise ValueError(f"parameters without metadata (dataclasses.field(metadata="
                         f"about(...))): {missing}")
    return pd.DataFrame(rows).set_index("parameter")
