"""Checking values at the package's boundary: :class:`ParameterError` and the rules.

Every layer validates its inputs with these; a message names the parameter and the rule
and quotes the offending value through :func:`show`, which keeps it short whatever was
passed.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import fields

import numpy as np

__all__ = ["ParameterError", "show", "check_finite", "check_positive", "check_nonnegative",
           "check_int", "check_bool", "check_choice"]


class ParameterError(ValueError):
    """Invalid input to polarsmc; the message names the parameter and the rule.

    A subclass of :class:`ValueError`, so ``except ValueError`` still catches it.

    Examples
    --------
    >>> issubclass(ParameterError, ValueError)
    True
    """


# tracebacks name it as users import it, whichever layer raised it
ParameterError.__module__ = "polarsmc"


SHOW_LIMIT = 60


def show(value, limit: int = SHOW_LIMIT) -> str:
    """``repr(value)`` cut to at most ``limit`` characters (ending in ``"..."`` when cut).

    Error messages quote values through this, so that a huge argument (a long list, a large
    array) does not produce a huge message.

    Examples
    --------
    >>> show(0.5)
    '0.5'
    >>> s = show(list(range(1000)))
    >>> len(s), s[-3:]
    (60, '...')
    """
    try:
        text = repr(value)
    except Exception:  # a broken __repr__ must not hide the validation error
        text = f"<{type(value).__name__} object>"
    if len(text) > limit:
        text = text[:max(limit - 3, 0)] + "..."
    return text


def _is_real(value) -> bool:
    """Python/NumPy integer or floating scalar; not bool, str, bytes, arrays or containers."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _type_note(value) -> str:
    return f"{type(value).__name__} {show(value)}"


def check_finite(name: str, value) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` unless it is a finite number.

    A number is a Python ``int``/``float`` or a NumPy integer/floating scalar
    (:class:`numbers.Real`); ``bool``, ``numpy.bool_``, ``str`` and ``bytes`` are rejected,
    even when ``float()`` would accept them.

    Examples
    --------
    >>> check_finite("x", 2)
    2.0
    >>> check_finite("x", "2")
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: x must be a finite number, got str '2'
    """
    if not _is_real(value):
        raise ParameterError(f"{name} must be a finite number, got {_type_note(value)}")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name} must be a finite number, got {show(value)}") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be a finite number, got {show(value)}")
    return x


def check_positive(name: str, value) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` unless it is finite and > 0."""
    x = check_finite(name, value)
    if not x > 0.0:
        raise ParameterError(f"{name} must be > 0, got {show(value)}")
    return x


def check_nonnegative(name: str, value) -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` unless it is finite and >= 0."""
    x = check_finite(name, value)
    if x < 0.0:
        raise ParameterError(f"{name} must be >= 0, got {show(value)}")
    return x




def check_int(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``int(value)`` or raise :class:`ParameterError` unless it is an integer in
    ``[lo, hi]`` (a bound of ``None`` is no bound).

    Python ``int`` and NumPy integer scalars are accepted; ``bool``, ``numpy.bool_``, floats
    (even ``2.0``) and strings are not.

    Examples
    --------
    >>> check_int("n", 3, 1, 10)
    3
    >>> check_int("n", 0, 1, 10)
    Traceback (most recent call last):
    ...
    polarsmc.ParameterError: n must be an integer >= 1 and <= 10, got 0
    """
    bounds = [f"{op} {b}" for op, b in ((">=", lo), ("<=", hi)) if b is not None]
    rule = " ".join(["an integer", " and ".join(bounds)]).rstrip()
    message = f"{name} must be {rule}, got {show(value)}"
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise ParameterError(message)
    n = int(value)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        raise ParameterError(message)
    return n


def check_bool(name: str, value) -> bool:
    """Return ``bool(value)`` or raise :class:`ParameterError` unless it is ``True`` or
    ``False`` (a Python ``bool`` or a ``numpy.bool_``; not ``0``/``1``, not a string).
    """
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name} must be True or False, got {show(value)}")
    return bool(value)


def check_choice(name: str, value, allowed: tuple[str, ...]) -> str:
    """Return ``value`` or raise :class:`ParameterError` unless it is one of the strings
    ``allowed`` (anything that is not a string, hashable or not, is rejected).
    """
    if not isinstance(value, str) or value not in allowed:
        raise ParameterError(f"{name} must be one of {allowed}, got {show(value)}")
    return value


def _coerce(obj, checks):
    """Replace each field of the frozen dataclass ``obj`` named in ``checks`` by
    ``checks[name](name, value)``."""
    for f in fields(obj):
        rule = checks.get(f.name)
        if rule is not None:
            object.__setattr__(obj, f.name, rule(f.name, getattr(obj, f.name)))
