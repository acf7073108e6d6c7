"""Frozen, validated parameter sets: controller gains, switching rule, disturbance, options.

Each dataclass checks its fields once, in ``__post_init__``, and raises :class:`ValueError`
naming the parameter and the rule it breaks.  Defaults are the paper's (Section IV) where the
paper gives a value and a documented choice of ours where it does not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

__all__ = ["Gains", "Switching", "Disturbance", "Options", "Kanayama", "check_finite",
           "check_positive"]


def check_finite(name: str, value) -> float:
    """Return ``float(value)`` or raise ``ValueError`` if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return x


def check_positive(name: str, value) -> float:
    """Return ``float(value)`` or raise ``ValueError`` unless it is finite and > 0."""
    x = check_finite(name, value)
    if not x > 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return x


def _coerce(obj, checks):
    for f in fields(obj):
        rule = checks.get(f.name)
        if rule is not None:
            object.__setattr__(obj, f.name, rule(f.name, getattr(obj, f.name)))


def _nonneg(name, value):
    x = check_finite(name, value)
    if x < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return x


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
        Disturbance bounds ``f_mi`` of Assumption 1 (``Pf``); ``eta_i = p_i - f_mi`` is ``P0``.

    Examples
    --------
    >>> Gains().k0
    1.1
    >>> Gains(k0=0.9)
    Traceback (most recent call last):
    ...
    ValueError: k0 must be > 1 (the surface (17) requires it), got 0.9
    """

    k0: float = 1.1
    k1: float = 2.0
    k2: float = 2.0
    k3: float = 0.002
    k3_heading: float = 2.0
    q1: float = 10.0
    q2: float = 10.0
    p1: float = 1.0
    p2: float = 1.0
    fm1: float = 0.5
    fm2: float = 0.5

    def __post_init__(self):
        k0 = check_finite("k0", self.k0)
        if not k0 > 1.0:
            raise ValueError(f"k0 must be > 1 (the surface (17) requires it), got {self.k0!r}")
        object.__setattr__(self, "k0", k0)
        pos = {n: check_positive for n in ("k1", "k2", "k3", "k3_heading", "q1", "q2", "p1", "p2")}
        pos.update(fm1=_nonneg, fm2=_nonneg)
        _coerce(self, pos)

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
    controller) when the reference moves or the distance exceeds ``exit_distance``; since (35)
    sets ``u1 = 0``, the disturbance can push the robot away while it turns, and this
    hysteresis band is what brings the position controller back.

    ``brake=True`` (the default) departs from (35): in the heading mode it sets
    ``u1 = -q1 v_c - p1 sat(v_c)``, the sliding law of (35) applied to ``s_1 = v_c - v_r``,
    so that the robot stops instead of coasting at the speed it had when the mode began.
    ``n_surface=False`` keeps the surface (17) and law (20) for ``v_r < 0`` too (Table I's
    second row switched off), to show what the N-surface is for.

    With ``brake=False`` (the literal (35)) Scenario 2's final posture depends on the seed;
    the book's reproducibility chapter shows both.

    Examples
    --------
    >>> Switching(enter_distance=0.2, exit_distance=0.1)
    Traceback (most recent call last):
    ...
    ValueError: exit_distance must be > enter_distance (hysteresis), got 0.1 <= 0.2
    """

    enter_distance: float = 0.05
    exit_distance: float = 0.25
    enter_speed: float = 0.02
    still_speed: float = 1e-9
    brake: bool = True
    n_surface: bool = True

    def __post_init__(self):
        _coerce(self, {"enter_distance": check_positive, "exit_distance": check_positive,
                       "enter_speed": check_positive, "still_speed": _nonneg})
        for name in ("brake", "n_surface"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not self.exit_distance > self.enter_distance:
            raise ValueError(
                "exit_distance must be > enter_distance (hysteresis), "
                f"got {self.exit_distance!r} <= {self.enter_distance!r}")


DISTURBANCE_KINDS = ("gaussian", "clipped", "none")


@dataclass(frozen=True)
class Disturbance:
    """Input disturbance ``f`` of (18)/(22), held constant over each control period.

    ``kind="gaussian"`` is Section IV's: independent normal draws, mean 0, variance
    ``variance`` (0.5).  A Gaussian is unbounded, so it breaks Assumption 1; ``kind="clipped"``
    clips the same draws to ``|f_i| <= bound`` and satisfies it.  ``kind="none"`` is f = 0.
    """

    kind: str = "gaussian"
    variance: float = 0.5
    bound: float = 0.5

    def __post_init__(self):
        if self.kind not in DISTURBANCE_KINDS:
            raise ValueError(f"disturbance kind must be one of {DISTURBANCE_KINDS}, got {self.kind!r}")
        _coerce(self, {"variance": _nonneg, "bound": _nonneg})


@dataclass(frozen=True)
class Kanayama:
    """Gains of the classical baseline, Kanayama et al.'s tracking law with a velocity loop.

    ``v_k = v_r cos e_theta + kx e_x``, ``omega_k = omega_r + v_r (ky e_y + kth sin e_theta)``
    with the errors in the robot's frame, and ``u = kv (z_k - z)`` drives the velocity-level
    plant (22) to them.  ``ky = kth**2 / 4`` is the critically damped choice for the
    linearised heading/lateral loop.
    """

    kx: float = 1.0
    ky: float = 1.0
    kth: float = 2.0
    kv: float = 10.0

    def __post_init__(self):
        _coerce(self, {n: check_positive for n in ("kx", "ky", "kth", "kv")})


CONTROLLERS = ("chwa", "kanayama")
DERIVATIVES = ("kinematic", "exact")
SIGNUMS = ("sat", "sign")
ORIGIN_RULES = ("joint", "cartesian", "freeze")


@dataclass(frozen=True)
class Options:
    """Simulation and implementation choices the paper leaves open.

    Parameters
    ----------
    dt : float
        Control period (s); the controller is sampled every ``dt`` and held (zero-order hold).
    substeps : int
        RK4 steps per control period (the integration step is ``dt / substeps``).
    derivative : {"kinematic", "exact"}
        Reading of ``d/dt |s_theta|`` in (20), (33): ``"exact"`` keeps ``omega_c_dot`` (which
        is the control ``u2`` itself) and solves the resulting 2x2 linear system;
        ``"kinematic"`` differentiates along the kinematics only (drops ``omega_dot_e``).
    signum : {"sat", "sign"}
        ``"sat"`` replaces every signum in the laws and surfaces by ``sat(x / boundary_layer)``,
        as Section IV does; ``"sign"`` keeps the signum of the theory.
    boundary_layer : float
        Width of the saturation (used when ``signum="sat"``).
    rho_eps : float
        ``rho_epsilon`` of Section III: below it the reference stops (``v_r = omega_r = 0``),
        and the controller divides by ``max(rho, rho_eps)`` instead of ``rho``.
    origin : {"joint", "cartesian", "freeze"}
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
        status ``"diverged"``.
    settle_distance, settle_heading : float
        Tolerances for the settling times of the summary (m, rad).
    controller : {"chwa", "kanayama"}
        ``"chwa"``: Table I's three controllers.  ``"kanayama"``: the classical baseline of
        :class:`Kanayama` instead (for comparisons; it ignores ``derivative`` and ``signum``).
    kanayama : Kanayama
        Gains of the baseline.
    input_gain : tuple of float
        Multiplies ``u`` in the plant, ``z_dot = z_r_dot + diag(input_gain) u - f``: what a
        computed torque (19) built on a wrong ``H`` does (e.g. a mass error scales ``u1``).
        Both entries must be > 0; (1, 1) is the paper's exact model.
    """

    dt: float = 1e-3
    substeps: int = 1
    derivative: str = "kinematic"
    signum: str = "sat"
    boundary_layer: float = 0.05
    rho_eps: float = 0.01
    origin: str = "joint"
    det_tol: float = 1e-3
    diverge_bound: float = 1e6
    settle_distance: float = 0.05
    settle_heading: float = 0.02
    controller: str = "chwa"
    kanayama: Kanayama = Kanayama()
    input_gain: tuple = (1.0, 1.0)

    def __post_init__(self):
        _coerce(self, {n: check_positive for n in ("dt", "boundary_layer", "rho_eps", "det_tol",
                                                   "diverge_bound", "settle_distance",
                                                   "settle_heading")})
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1:
            raise ValueError(f"substeps must be an integer >= 1, got {self.substeps!r}")
        gain = tuple(check_positive("input_gain", g) for g in self.input_gain)
        if len(gain) != 2:
            raise ValueError(f"input_gain must be a pair of numbers > 0, got {self.input_gain!r}")
        object.__setattr__(self, "input_gain", gain)
        if not isinstance(self.kanayama, Kanayama):
            raise ValueError("kanayama must be a Kanayama")
        for name, allowed in (("derivative", DERIVATIVES), ("signum", SIGNUMS),
                              ("origin", ORIGIN_RULES), ("controller", CONTROLLERS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
