"""The input disturbance f of (18)/(22), filled block by block into the loop's buffer.

Every kind is a signal on its own grid of ``sample_period`` (a multiple of the control
period), held between its samples, so the same case sees the same f whatever the sampled
system's control period or the continuous system's steps.  Random kinds draw from one
``Generator(PCG64(seed_sequence))`` per run: a run's draws depend only on its own seed and
on how many samples came before, so a batch equals its runs one by one.  The
state-dependent ``"worst"`` kind is set by the compiled loop itself
(:func:`polarsmc.laws.sliding.worst_disturbance`); its buffer stays zero.
"""

from __future__ import annotations

import math

import numpy as np

from . import params

__all__ = ["streams", "Draws"]


def streams(seed_sequences) -> list[np.random.Generator]:
    """One PCG64 generator per run."""
    return [np.random.Generator(np.random.PCG64(s)) for s in seed_sequences]


class Draws:
    """The disturbance of a batch, control period by control period.

    Parameters
    ----------
    seed_sequences : sequence of SeedSequence
        One per run.
    disturbance : Disturbance
        What to draw.
    dt : float
        The control period (s); ``disturbance.sample_period`` is ``every`` of them.
    every : int
        Control periods per sample of the disturbance.

    Examples
    --------
    >>> from polarsmc import Disturbance
    >>> d = Draws([np.random.SeedSequence(0)], Disturbance(kind="clipped"), 1e-3, 2)
    >>> out = np.zeros((1, 4, 2))
    >>> d.fill(out, 0, 4)
    >>> bool(np.abs(out).max() <= 0.5), bool((out[0, 0] == out[0, 1]).all())
    (True, True)
    """

    def __init__(self, seed_sequences, disturbance: params.Disturbance, dt: float,
                 every: int = 1):
        # only the random kinds draw: a generator per run is 15 us, 0.3 s for a map
        self.gens = streams(seed_sequences) if disturbance.random else []
        self.d = disturbance
        self.dt = dt
        self.every = every
        self.drawn = -1                                    # last sample index drawn
        self.last = np.zeros((len(self.gens), 2))

    def fill(self, out: np.ndarray, k: int, m: int) -> None:
        """Write control periods ``k .. k + m - 1`` of every run into ``out[:, :m, :]``.

        Parameters
        ----------
        out : ndarray, shape (n_runs, >= m, 2)
            The buffer.
        k, m : int
            First control period and how many.

        Returns
        -------
        None
        """
        d = self.d
        if m <= 0:
            return
        if d.zero_buffer:
            out[:, :m] = 0.0
            return
        j = (k + np.arange(m)) // self.every                # sample index of each period
        if d.kind == "constant":
            out[:, :m] = d.bound
        elif d.kind == "sine":
            w = 2.0 * math.pi / d.period
            t = j * (self.every * self.dt)
            out[:, :m, 0] = d.bound * np.sin(w * t)
            out[:, :m, 1] = d.bound * np.cos(w * t)
        else:
            self._random(out, j, m)

    def _random(self, out, j, m):
        d = self.d
        first, count = self.drawn + 1, int(j[-1]) - self.drawn
        new = np.empty((len(self.gens), max(count, 0), 2))
        for i, g in enumerate(self.gens):
            g.standard_normal(out=new[i])                  # as g.normal(0, 1, (count, 2))
        new *= float(np.sqrt(d.variance))
        if d.kind == "clipped":
            np.clip(new, -d.bound, d.bound, out=new)
        table = np.concatenate([self.last[:, None, :], new], axis=1)
        out[:, :m] = table[:, j - first + 1]
        if count > 0:
            self.last = new[:, -1].copy()
            self.drawn = int(j[-1])
