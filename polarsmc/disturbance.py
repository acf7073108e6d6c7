"""The input disturbance f of (18)/(22): one seeded NumPy stream per run, drawn block by block.

Each run owns a ``Generator(PCG64(seed_sequence))``; its draws depend only on its own seed
and on how many control periods came before, so a batch equals its runs one by one.  Draws
are held constant over each control period (zero-order hold), as the controller is.
"""

from __future__ import annotations

import numpy as np

from . import params

__all__ = ["streams", "fill"]


def streams(seed_sequences) -> list[np.random.Generator]:
    """One PCG64 generator per run."""
    return [np.random.Generator(np.random.PCG64(s)) for s in seed_sequences]


def fill(out: np.ndarray, gens, m: int, disturbance: params.Disturbance) -> None:
    """Write the next ``m`` control periods of every run into ``out[:, :m, :]``.

    Gaussian draws have mean 0 and variance ``disturbance.variance``; ``"clipped"`` clips them
    to ``+-disturbance.bound``; ``"none"`` leaves ``out`` at zero.

    Examples
    --------
    >>> from polarsmc import Disturbance
    >>> out = np.zeros((1, 4, 2))
    >>> fill(out, streams([np.random.SeedSequence(0)]), 4, Disturbance(kind="clipped"))
    >>> bool(np.abs(out).max() <= 0.5)
    True
    """
    if disturbance.kind == "none" or m <= 0:
        return
    for i, g in enumerate(gens):
        g.standard_normal(out=out[i, :m])          # the same stream as g.normal(0, 1, (m, 2))
    out[:, :m] *= float(np.sqrt(disturbance.variance))
    if disturbance.kind == "clipped":
        np.clip(out[:, :m], -disturbance.bound, disturbance.bound, out=out[:, :m])
