"""Helpers of the book's notebooks that are not plots: glue numbers for the prose."""

from __future__ import annotations

import numpy as np

__all__ = ["plain", "keep"]


def plain(value):
    """``value`` as a Python ``int`` (for integers, NumPy's included) or ``float``.

    Parameters
    ----------
    value : int, float or NumPy scalar
        A number.

    Returns
    -------
    int or float
        What myst-nb's ``glue`` renders without a NumPy type in the text.

    Examples
    --------
    >>> plain(np.int64(3)), plain(np.float32(0.5)), plain(True)
    (3, 0.5, 1)
    """
    return int(value) if isinstance(value, (int, np.integer)) else float(value)


def keep(**values):
    """Glue each number under its keyword for the prose (myst-nb, ``display=False``).

    Parameters
    ----------
    **values
        Name -> number (:func:`plain` converts it).

    Returns
    -------
    dict
        Name -> the glued value.
    """
    from myst_nb import glue

    glued = {key: plain(value) for key, value in values.items()}
    for key, value in glued.items():
        glue(key, value, display=False)
    return glued
