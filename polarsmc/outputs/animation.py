"""One run in motion: the robot and its reference in the x-y plane.

:func:`animate` turns a recorded :class:`~polarsmc.sim.result.SimResult` into a matplotlib
animation (the robot a filled triangle pointing along its heading, the reference a dashed
one, each with the path it has travelled so far, and the time); :func:`write_gif` writes
it as a GIF, whole or not at all.  Like :mod:`polarsmc.outputs.plotting`, nothing here simulates:
both take a result.
"""

from __future__ import annotations

import hashlib
import re
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.animation import FuncAnimation, HTMLWriter, PillowWriter
from matplotlib.patches import Polygon

from .files import atomic_file
from .plotting import REF_STYLE, ROBOT_STYLE

__all__ = ["animate", "frame_indices", "jshtml", "write_gif", "RobotAnimation", "triangle"]


def _positive(name, value, what="a positive number"):
    """``value`` as a float if it is a finite number > 0; else a ValueError naming it."""
    try:
        ok = isinstance(value, (int, float, np.number)) and not isinstance(value, bool) \
            and bool(np.isfinite(value) and value > 0)
    except TypeError:
        ok = False
    if not ok:
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return float(value)


def _check_run(result, run):
    if not result.recorded:
        raise ValueError("result kept only the summary (record_interval=None); "
                         "simulate with a record_interval to animate it")
    if isinstance(run, bool) or not isinstance(run, (int, np.integer)) \
            or not -result.n_runs <= run < result.n_runs:
        raise ValueError(f"run must be an index below n_runs = {result.n_runs}, "
                         f"got {run!r}")
    return int(run) % result.n_runs


def frame_indices(result, run: int = 0, *, step: float = 0.1, window=None) -> np.ndarray:
    """Indices into ``result.time`` of the frames: one every ``step`` seconds.

    Frame ``k`` shows the first recorded instant at or after ``t0 + k * step``, for
    every such instant up to the window's end and the run's ``t_end``.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    step : float
        Simulated seconds between frames; at least the record interval.
    window : (float, float), optional
        Only ``t0 <= t <= t1`` (s); the whole run otherwise.

    Returns
    -------
    ndarray of int

    Examples
    --------
    >>> from polarsmc import scenario, simulate
    >>> r = simulate(scenario(4), duration=30.0)
    >>> len(frame_indices(r)), len(frame_indices(r, step=0.05, window=(0, 10)))
    (301, 201)
    """
    run = _check_run(result, run)
    t = result.time
    spacing = float(np.min(np.diff(t))) if t.size > 1 else np.inf
    step = _positive("step", step, "a positive number of seconds")
    if t.size > 1 and step < spacing - 1e-9:
        raise ValueError(f"step must be at least the record interval {spacing:g} s "
                         f"(one recorded sample per frame), got {step!r}")
    t_end = float(result.t_end[run])
    if window is None:
        lo, hi = float(t[0]), t_end
    else:
        try:
            lo, hi = (float(w) for w in window)
        except (TypeError, ValueError):
            lo = hi = np.nan
        if not (t[0] - 1e-12 <= lo < hi):
            raise ValueError(f"window must be (t0, t1) with {t[0]:g} <= t0 < t1 (s), "
                             f"got {window!r}")
    hi = min(hi, t_end, float(t[-1]))
    if lo > hi:
        raise ValueError(f"window {window!r} starts after the run ended "
                         f"(t_end = {t_end:g} s)")
    wanted = lo + step * np.arange(int(np.floor((hi - lo) / step + 1e-9)) + 1)
    return np.searchsorted(t, wanted - 1e-9)


def triangle(x: float, y: float, theta: float, size: float) -> np.ndarray:
    """The robot's marker: a triangle with its centroid at the position.

    Parameters
    ----------
    x, y : float
        Position (m), the triangle's centroid.
    theta : float
        Heading (rad): the nose points along it.
    size : float
        Length from the rear edge to the nose (m).

    Returns
    -------
    ndarray, shape (3, 2)
        The vertices, nose first.

    Examples
    --------
    >>> triangle(0.0, 0.0, 0.0, 3.0).mean(axis=0).round(12) + 0.0
    array([0., 0.])
    """
    body = size * np.array([[2 / 3, 0.0], [-1 / 3, 0.4], [-1 / 3, -0.4]])
    c, s = np.cos(theta), np.sin(theta)
    return body @ np.array([[c, s], [-s, c]]) + (x, y)


class RobotAnimation(FuncAnimation):
    """What :func:`animate` returns: a :class:`matplotlib.animation.FuncAnimation`.

    Attributes
    ----------
    figure : matplotlib Figure
    ax : matplotlib Axes
    indices : ndarray of int
        Frame ``k`` shows ``result.time[indices[k]]``.
    times : ndarray
        The instants of the frames (s).
    fps : float
        Frames per second when played.
    artists : dict
        ``"robot"``, ``"reference"`` (Polygons), ``"robot_path"``,
        ``"reference_path"`` (Line2D, the samples from the first frame up to the
        current one) and ``"time"`` (Text).
    """

    def __init__(self, fig, ax, xy, ref, indices, times, size, interval):
        self.figure, self.ax, self.fps = fig, ax, 1000.0 / interval
        self.indices, self.times = indices, times
        self._xy, self._ref, self._size = xy, ref, size
        self._first = int(indices[0])
        line = {k: v for k, v in REF_STYLE.items() if k != "label"}
        self.artists = {
            "reference_path": ax.plot([], [], **line)[0],
            "robot_path": ax.plot([], [], **{**ROBOT_STYLE, "label": None})[0],
            "reference": ax.add_patch(Polygon(
                triangle(*ref[self._first], size), closed=True, facecolor="0.85",
                edgecolor="k", linestyle="--", linewidth=1.3, zorder=4,
                label="reference")),
            "robot": ax.add_patch(Polygon(
                triangle(*xy[self._first], size), closed=True, facecolor="C0",
                edgecolor="C0", alpha=0.85, zorder=5, label="robot")),
            "time": ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top",
                            ha="left", family="monospace"),
        }
        super().__init__(fig, self.draw_frame, frames=len(indices), interval=interval,
                         blit=False, cache_frame_data=False, repeat=True)

    def _post_draw(self, framedata, blit):
        # While saving, matplotlib draws each frame twice: here (draw_idle) and again in
        # the writer's grab_frame (savefig, at the writer's dpi), whose drawing is the
        # one written.  The first is skipped then: the same files, half the drawing.
        if getattr(self._fig.canvas, "_is_saving", False):
            return
        super()._post_draw(framedata, blit)

    def draw_frame(self, k: int):
        """Set the artists to frame ``k``; returns them."""
        self._draw_was_started = True           # drawn: no "deleted without rendering"
        j = int(self.indices[k])
        a = self.artists
        a["robot"].set_xy(triangle(*self._xy[j], self._size))
        a["reference"].set_xy(triangle(*self._ref[j], self._size))
        a["robot_path"].set_data(self._xy[self._first:j + 1, 0],
                                 self._xy[self._first:j + 1, 1])
        a["reference_path"].set_data(self._ref[self._first:j + 1, 0],
                                     self._ref[self._first:j + 1, 1])
        a["time"].set_text(f"t = {self.times[k]:6.2f} s")
        return tuple(a.values())


def animate(result, run: int = 0, *, step: float = 0.1, fps: float | None = None,
            window=None, size: float | None = None, ax=None) -> RobotAnimation:
    """Animate one run in the x-y plane: robot solid, reference dashed.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    step : float
        Simulated seconds between frames (default 0.1: a 30 s run is 301 frames).
    fps : float, optional
        Frames per second when played; default ``1 / step``, real time.
    window : (float, float), optional
        Only ``t0 <= t <= t1`` (s); the whole run otherwise.
    size : float, optional
        Length of the robot triangles (m); default 6 % of the larger side of the
        region the paths cover.
    ax : matplotlib Axes, optional
        Where to draw; a new figure otherwise.

    Returns
    -------
    RobotAnimation
        A :class:`matplotlib.animation.FuncAnimation`; ``anim.to_jshtml()`` embeds it
        in a page, ``anim.save(...)`` or :func:`write_gif` writes it.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from polarsmc import scenario, simulate
    >>> anim = animate(simulate(scenario(4), duration=2.0), step=0.5)
    >>> anim.times.tolist()
    [0.0, 0.5, 1.0, 1.5, 2.0]
    >>> plt.close(anim.figure)
    """
    indices = frame_indices(result, run, step=step, window=window)
    run = _check_run(result, run)
    if fps is None:
        fps = 1.0 / step
    fps = _positive("fps", fps)
    if size is not None:
        size = _positive("size", size, "a positive length (m)")
    names = ("x", "y", "theta"), ("x_r", "y_r", "theta_r")
    xy, ref = (np.stack([result[n][run] for n in group], axis=1) for group in names)
    shown = np.concatenate([xy[indices[0]:indices[-1] + 1, :2],
                            ref[indices[0]:indices[-1] + 1, :2]])
    lo, hi = np.nanmin(shown, axis=0), np.nanmax(shown, axis=0)
    span = max(float(np.max(hi - lo)), 1e-6)
    size = 0.06 * span if size is None else size

    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(5.0, 4.4))
    pad = 0.05 * span + size
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(result.labels[run], fontsize="medium")
    anim = RobotAnimation(ax.figure, ax, xy, ref, indices, result.time[indices], size,
                          interval=1000.0 / fps)
    ax.legend(handles=[anim.artists["robot"], anim.artists["reference"]],
              loc="upper right", fontsize="small")
    anim.draw_frame(0)
    return anim


_PLAYERS: list = []          # players made so far: each gets its own element ids

#: matplotlib's player links its buttons' icon font from a CDN; the book serves its own.
_REMOTE_LINK = re.compile(r"<link\b[^>]*\bhref=[\"']?(https?:)?//[^>]*>\s*", re.IGNORECASE)


def jshtml(anim, *, dpi: float | None = None, fps: float | None = None,
           default_mode: str = "loop") -> str:
    """Matplotlib's JavaScript player for ``anim``, frames embedded, nothing fetched.

    The same HTML as ``anim.to_jshtml()`` less the ``<link>`` to the Font Awesome
    stylesheet on a CDN, so a page that embeds it makes no request: the player's
    buttons then take their icons from the page's own Font Awesome (the book's theme
    loads one), or show none.  The player's element ids, random in matplotlib's, are
    made from the content and the number of players made before, so a notebook
    re-executed from the top gives the same HTML.

    Parameters
    ----------
    anim : matplotlib.animation.Animation
        What to play, e.g. from :func:`animate`.
    dpi : float, optional
        Resolution of the embedded PNG frames; default :rc:`savefig.dpi`.  The page
        grows with the square of it.
    fps : float, optional
        Frames per second; default the animation's own.
    default_mode : {"loop", "once", "reflect"}
        What the player does at the last frame.

    Returns
    -------
    str
        The HTML fragment (``IPython.display.HTML(...)`` shows it in a notebook).
    """
    if dpi is not None:
        dpi = _positive("dpi", dpi)
    if fps is None:
        fps = getattr(anim, "fps", None) or 1000.0 / anim._interval
    fps = _positive("fps", fps)
    if default_mode not in ("loop", "once", "reflect"):
        raise ValueError(f"default_mode must be 'loop', 'once' or 'reflect', "
                         f"got {default_mode!r}")
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp, "player.html")
        anim.save(str(page), dpi=dpi, writer=HTMLWriter(
            fps=fps, embed_frames=True, default_mode=default_mode))
        html = page.read_text()
    html = _REMOTE_LINK.sub("", html)
    # matplotlib names the player's elements by a random uuid; name them by content and
    # call count instead, so the same animation gives the same HTML in every run
    # (a notebook's outputs can then be compared with a fresh execution's)
    found = re.search(r"_anim_img([0-9a-f]{32})", html)
    if found:
        _PLAYERS.append(None)
        digest = hashlib.sha256(html.replace(found.group(1), "").encode()).hexdigest()
        html = html.replace(found.group(1), f"{digest[:24]}{len(_PLAYERS):08x}")
    return html


class _GifWriter(PillowWriter):
    """Matplotlib's PillowWriter, told the format: the temporary name ends in .tmp."""

    def finish(self):
        self._frames[0].save(self.outfile, format="GIF", save_all=True,
                             append_images=self._frames[1:],
                             duration=int(1000 / self.fps), loop=0)


def write_gif(result, path, run: int = 0, *, fps: float = 10.0, step: float = 0.1,
              window=None, dpi: float = 80.0, size: float | None = None):
    """Write :func:`animate`'s animation of ``run`` as a GIF, whole or not at all.

    The frames go to a temporary file beside ``path`` that replaces it when complete
    (:func:`polarsmc.outputs.files.atomic_file`): an error or an interruption leaves ``path``
    as it was.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    path : str or Path
        The GIF to write.
    run : int
        Which run.
    fps : float
        Frames per second when played (default 10: with ``step = 0.1``, real time).
    step : float
        Simulated seconds between frames.
    window : (float, float), optional
        Only ``t0 <= t <= t1`` (s).
    dpi : float
        Resolution of the frames (the figure is 5 by 4.4 inches).
    size : float, optional
        Length of the robot triangles (m), as in :func:`animate`.

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from PIL import Image
    >>> from polarsmc import scenario, simulate
    >>> r = simulate(scenario(4), duration=1.0)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     gif = write_gif(r, pathlib.Path(d) / "s4.gif", step=0.25, dpi=40)
    ...     with Image.open(gif) as im:
    ...         im.n_frames
    5
    """
    import matplotlib.pyplot as plt

    fps, dpi = _positive("fps", fps), _positive("dpi", dpi)
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"path must end in .gif, got {str(path)!r}")
    anim = animate(result, run, step=step, fps=fps, window=window, size=size)
    try:
        with atomic_file(path) as tmp:
            anim.save(str(tmp), writer=_GifWriter(fps=fps), dpi=dpi)
    finally:
        plt.close(anim.figure)
    return path
