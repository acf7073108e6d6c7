"""Figures in the paper's layout.  Plot functions take a result and an optional ``ax``,
return the matplotlib objects, and never simulate."""

from __future__ import annotations

import numpy as np

from ..base.enums import Mode

__all__ = ["xy_plot", "errors_plot", "velocities_plot", "torques_plot", "modes_plot",
           "scenario_figure", "transient_window", "unwrapped", "use_book_style",
           "region_map_plot", "region_share_plot", "sensitivity_plot", "FAILURE_STYLE",
           "ANGLES", "REF_STYLE", "ROBOT_STYLE"]

#: The paper's convention: reference dashed, robot solid.
REF_STYLE = dict(color="k", linestyle="--", linewidth=1.3, label="reference", zorder=3)
ROBOT_STYLE = dict(color="C0", linestyle="-", linewidth=1.6, label="robot")


def use_book_style():
    """One look for every figure of the book (fonts, grid, size).

    Returns
    -------
    dict
        The matplotlib rc settings applied.
    """
    import matplotlib as mpl

    style = {"figure.figsize": (7.0, 3.6), "figure.dpi": 100, "savefig.dpi": 100,
             "axes.grid": True, "grid.alpha": 0.3, "axes.spines.top": False,
             "axes.spines.right": False, "font.size": 11, "legend.frameon": False,
             "figure.constrained_layout.use": True}
    mpl.rcParams.update(style)
    return style


def _ax(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def _valid(result, run, window=None):
    """Samples of ``run`` up to its ``t_end`` and, with ``window = (t0, t1)``, inside it."""
    t = result.time
    keep = t <= result.t_end[run] + 1e-12
    if window is not None:
        keep &= (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
    return keep


def _set_window(ax, result, run, window):
    lo, hi = (0.0, float(result.t_end[run])) if window is None else window
    ax.set_xlim(lo, hi)


#: The recorded signals that are angles: the errors (13) and the postures' angles.
ANGLES = ("phi_e", "theta_e", "phi", "theta", "phi_r", "theta_r")


def unwrapped(result, name: str, run: int = 0):
    """Signal ``name`` of ``run`` up to ``t_end``, unwrapped along time if it is an angle.

    The recorded errors (13) are wrapped to (-pi, pi], so a curve through +-pi jumps by
    2 pi between two samples.  ``numpy.unwrap`` removes the jumps; the curve keeps its
    initial value, and its final value may differ from the wrapped one by a whole
    number of turns (a robot that turned once more than its reference ends at
    ``theta_e = -2 pi``, the same heading as 0).

    Parameters
    ----------
    result : SimResult
        A recorded result.
    name : str
        A recorded signal; those in :data:`ANGLES` are unwrapped, others returned as is.
    run : int
        Which run.

    Returns
    -------
    ndarray
        The samples with ``time <= t_end[run]``.

    Examples
    --------
    >>> from polarsmc import scenario, simulate
    >>> r = simulate(scenario(4), duration=1.0)
    >>> raw, line = r["theta_e"][0], unwrapped(r, "theta_e")
    >>> bool(np.abs(np.diff(raw)).max() > np.pi), bool(np.abs(np.diff(line)).max() < 1.0)
    (True, True)
    >>> round(float(line[-1] - raw[-1]) / (2 * np.pi))
    -1
    """
    y = np.asarray(result[name][run], dtype=float)[_valid(result, run)]
    if name in ANGLES:
        ok = np.isfinite(y)
        y = y.copy()
        y[ok] = np.unwrap(y[ok])
    return y


def _turn_ticks(ax, lo, hi):
    """Dotted lines and pi-labelled ticks at whole turns when an angle spans more than pi."""
    from matplotlib.ticker import FuncFormatter, MultipleLocator

    if not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo <= np.pi:
        return
    for k in range(int(np.ceil(lo / (2 * np.pi))), int(np.floor(hi / (2 * np.pi))) + 1):
        if k:
            ax.axhline(2 * np.pi * k, color="0.5", linestyle=":", linewidth=0.9)
    ax.yaxis.set_major_locator(MultipleLocator(np.pi))
    ax.yaxis.set_major_formatter(FuncFormatter(
        lambda y, _: {0: "0", 1: r"$\pi$", -1: r"$-\pi$"}.get(
            round(y / np.pi), rf"${round(y / np.pi)}\pi$")))


def transient_window(result, run: int = 0, *, margin: float = 1.25,
                     step: float = 1.0) -> float:
    """End (s) of the transient of ``run``, read from its settling times.

    The later of the position and heading settling times of
    :meth:`SimResult.summary` (errors below ``Options.settle_distance`` and
    ``settle_heading`` for good), times ``margin``, rounded up to a multiple of
    ``step``; the run's ``t_end`` if it never settled or the window would reach it.

    Parameters
    ----------
    result : SimResult
        Any result of :func:`~polarsmc.sim.simulate.simulate`.
    run : int
        Which run.
    margin : float
        Factor (> 0) applied to the settling time.
    step : float
        The window ends on a multiple of this (s, > 0).

    Returns
    -------
    float
        Seconds from t = 0.

    Examples
    --------
    >>> from polarsmc import scenario, simulate
    >>> transient_window(simulate(scenario(4), duration=5.0, record_interval=None))
    2.0
    """
    if not (margin > 0 and step > 0):
        raise ValueError(f"margin and step must be > 0, got {margin!r}, {step!r}")
    row = result.summary_records()[run]
    t_end = float(result.t_end[run])
    settle = max(row["settling_time"], row["heading_settling_time"])
    if not np.isfinite(settle):
        return t_end
    return float(min(t_end, step * np.ceil(margin * settle / step - 1e-9)))


def xy_plot(result, run: int = 0, ax=None, *, mark=None):
    """x-y plane: reference dashed, robot solid, start markers.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    ax : matplotlib Axes, optional
        Where to draw; a new figure otherwise.
    mark : float, optional
        An instant (s) to mark on both paths with a cross, e.g. the end of the
        transient drawn by :func:`scenario_figure`.

    Returns
    -------
    matplotlib Axes
    """
    ax = _ax(ax)
    k = _valid(result, run)
    ax.plot(result["x_r"][run][k], result["y_r"][run][k], **REF_STYLE)
    ax.plot(result["x"][run][k], result["y"][run][k], **ROBOT_STYLE)
    ax.plot(result["x_r"][run][0], result["y_r"][run][0], "o", color="k", ms=4)
    ax.plot(result["x"][run][0], result["y"][run][0], "o", color="C0", ms=4)
    if mark is not None:
        j = min(int(np.searchsorted(result.time, mark)), int(np.count_nonzero(k)) - 1)
        ax.plot([result["x_r"][run][j], result["x"][run][j]],
                [result["y_r"][run][j], result["y"][run][j]], "x", color="C3",
                ms=7, label=f"t = {result.time[j]:g} s")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


_ERROR_LABELS = {"rho_e": r"$\rho_e$ (m)", "phi_e": r"$\phi_e$ (rad)",
                 "theta_e": r"$\theta_e$ (rad)"}


def errors_plot(result, run: int = 0, which: str = "rho_e", ax=None, *, window=None):
    """One tracking error (13) against time; the angles unwrapped.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    which : {"rho_e", "phi_e", "theta_e"}
        The error.  ``phi_e`` and ``theta_e`` are drawn unwrapped along time
        (:func:`unwrapped`), with dotted lines at whole turns when they span more
        than pi.
    ax : matplotlib Axes, optional
        Where to draw.
    window : (float, float), optional
        Draw only ``t0 <= t <= t1`` (s), the x-axis limited to it; the whole run
        otherwise.  Angles are unwrapped over the whole run first.

    Returns
    -------
    matplotlib Axes
    """
    if which not in _ERROR_LABELS:
        raise ValueError(f"which must be one of {', '.join(_ERROR_LABELS)}, got {which!r}")
    ax = _ax(ax)
    y = unwrapped(result, which, run)               # the whole run, then the window
    valid = _valid(result, run)
    t, keep = result.time[valid], _valid(result, run, window)[valid]
    y, label, spans = y[keep], _ERROR_LABELS[which], None
    if which != "rho_e" and np.isfinite(y).any():
        lo, hi = np.nanmin(y), np.nanmax(y)
        turns = round(float(np.nanmedian(y)) / (2 * np.pi))
        if hi - lo < np.pi and turns:
            # a narrow window near a whole turn: draw it next to 0, say so in the label
            y = y - 2 * np.pi * turns
            sign = "-" if turns > 0 else "+"
            count = "" if abs(turns) == 1 else str(abs(turns))
            label = label.replace(r"$ (rad)", rf" {sign} {count}2\pi$ (rad)")
        else:
            spans = (lo, hi)
    ax.plot(t[keep], y, label=which)          # the data first: ax.lines[0]
    ax.axhline(0.0, color="0.7", linewidth=0.8)
    if spans is not None:
        _turn_ticks(ax, *spans)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(label)
    _set_window(ax, result, run, window)
    return ax


def velocities_plot(result, run: int = 0, ax=None, *, window=None):
    """``v`` and ``omega`` of the robot, with the reference's dashed.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    ax : matplotlib Axes, optional
        Where to draw.
    window : (float, float), optional
        Draw only ``t0 <= t <= t1`` (s); the whole run otherwise.

    Returns
    -------
    matplotlib Axes
    """
    ax = _ax(ax)
    k = _valid(result, run, window)
    t = result.time[k]
    ax.plot(t, result["v"][run][k], color="C0", label="$v_c$")
    ax.plot(t, result["v_r"][run][k], color="C0", linestyle="--", label="$v_r$")
    ax.plot(t, result["omega"][run][k], color="C1", label=r"$\omega_c$")
    ax.plot(t, result["omega_r"][run][k], color="C1", linestyle="--", label=r"$\omega_r$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$v$ (m/s), $\omega$ (rad/s)")
    ax.legend(loc="best", fontsize="small", ncol=2)
    _set_window(ax, result, run, window)
    return ax


def torques_plot(result, torques, run: int = 0, ax=None, *, window=None, linthresh=None):
    """Wheel torques of (19) against time.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    torques : array of shape (n_time, 2)
        Left and right wheel torques (N m) at ``result.time``
        (see :func:`polarsmc.model.dynamics.wheel_torques`).
    run : int
        Which run.
    ax : matplotlib Axes, optional
        Where to draw.
    window : (float, float), optional
        Draw only ``t0 <= t <= t1`` (s); the whole run otherwise.
    linthresh : float, optional
        Draw the torque on a symmetric-log axis, linear within ``+-linthresh`` (N m),
        so that peaks of thousands and a steady state of a few N m both show.

    Returns
    -------
    matplotlib Axes
    """
    ax = _ax(ax)
    tau = np.asarray(torques, dtype=float)
    k = _valid(result, run, window)[: tau.shape[0]]
    t = result.time[: tau.shape[0]][k]
    ax.plot(t, tau[k, 0], label=r"$\tau_l$")
    ax.plot(t, tau[k, 1], label=r"$\tau_r$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("torque (N m)")
    if linthresh is not None and np.isfinite(tau[k]).any():
        ax.set_yscale("symlog", linthresh=linthresh)
        top = int(np.ceil(np.log10(max(np.nanmax(np.abs(tau[k])), linthresh) / linthresh)))
        ups = linthresh * 10.0 ** np.arange(top, -1, -2 if top > 2 else -1)
        ax.set_yticks(np.concatenate([ups, [0.0], -ups[::-1]]))
    ax.legend(fontsize="small")
    _set_window(ax, result, run, window)
    return ax


_MODE_TICKS = {Mode.POSITION: "position\n(17)/(20)", Mode.REVERSE: "position\n(32)/(33)",
               Mode.HEADING: "heading\n(34)/(35)"}


def modes_plot(result, run: int = 0, ax=None, *, window=None):
    """Which controller of Table I is in use, against time.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    ax : matplotlib Axes, optional
        Where to draw.
    window : (float, float), optional
        Draw only ``t0 <= t <= t1`` (s); the whole run otherwise.

    Returns
    -------
    matplotlib Axes
        A step line at the :class:`~polarsmc.base.enums.Mode` code, the y-ticks naming the
        controllers.
    """
    ax = _ax(ax)
    k = _valid(result, run, window)
    ax.step(result.time[k], result["mode"][run][k], where="post", color="C2")
    ax.set_yticks(list(_MODE_TICKS), list(_MODE_TICKS.values()), fontsize="small")
    ax.set_ylim(-0.4, 2.4)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("controller")
    _set_window(ax, result, run, window)
    return ax


_PANELS = (("rho_e", r"$\rho_e$"), ("phi_e", r"$\phi_e$"), ("theta_e", r"$\theta_e$"),
           ("velocities", "velocities"), ("torques", "wheel torques (19)"))


def _panel(result, run, name, ax, window, torques, part):
    if name == "velocities":
        return velocities_plot(result, run, ax, window=window)
    if name == "torques":
        # the transient's torque peaks are 10^3 times the steady state: a log axis
        return torques_plot(result, torques, run, ax, window=window,
                            linthresh=1.0 if part == "transient" else None)
    return errors_plot(result, run, name, ax, window=window)


def scenario_figure(result, run: int = 0, torques=None, *, transient="auto"):
    """The paper's panels for one run, the transient drawn on its own time axis.

    Parameters
    ----------
    result : SimResult
        A recorded result (``record_interval`` not None).
    run : int
        Which run of the batch.
    torques : array of shape (n_time, 2), optional
        Wheel torques to plot in the last panel (see :func:`polarsmc.model.dynamics.wheel_torques`).
    transient : "auto", float or None
        End ``t_z`` (s) of the transient.  ``"auto"`` takes :func:`transient_window`
        (from the settling times).  Each time panel is then drawn twice: on the left
        over ``[0, t_z]``, on the right over ``[t_z, t_end]`` with its own y-scale, so
        that neither the spikes of the first seconds nor the steady state are
        squeezed.  ``None`` draws each panel once over the whole run.

    Returns
    -------
    matplotlib.figure.Figure
        Panels (a) x-y (reference dashed, robot solid, the instant ``t_z`` crossed),
        (b)-(d) rho_e, phi_e, theta_e (angles unwrapped), (e) v and omega with the
        reference's, (f) the torques if given (symmetric-log axis over the
        transient), and last the controller in use (:func:`modes_plot`).  Every axes
        carries a ``label`` ``"<panel> transient"``, ``"<panel> rest"`` or
        ``"<panel> whole"`` (e.g. ``"theta_e transient"``; ``"xy"`` for the plane,
        ``"modes whole"``) to find it by.
    """
    import matplotlib.pyplot as plt

    t_end = float(result.t_end[run])
    if transient is None:
        t_z = None
    elif isinstance(transient, str) and transient == "auto":
        t_z = transient_window(result, run)
    elif not isinstance(transient, str) and float(transient) > 0.0:
        t_z = float(transient)
    else:
        raise ValueError(f"transient must be 'auto', None or a time > 0, got {transient!r}")
    names = [p for p in _PANELS if p[0] != "torques" or torques is not None]
    split = t_z is not None and t_z < t_end
    fig = plt.figure(figsize=(8.5, 2.0 + 1.9 * len(names)), layout="constrained")
    grid = fig.add_gridspec(1 + len(names), 2, height_ratios=[1.6] + [1.0] * len(names))
    ax = fig.add_subplot(grid[0, 0])
    xy_plot(result, run, ax, mark=t_z if split else None)
    ax.set_title("(a) x-y")
    ax.set_label("xy")
    ax = modes_plot(result, run, fig.add_subplot(grid[0, 1]))
    ax.set_title(f"({'bcdefg'[len(names)]}) controller in use (Table I)",
                 fontsize="medium")
    ax.set_label("modes whole")
    windows = ([("transient", (0.0, t_z)), ("rest", (t_z, t_end))]
               if split else [("whole", None)])
    for row, ((name, title), tag) in enumerate(zip(names, "bcdef"), start=1):
        for col, (part, window) in enumerate(windows):
            cell = grid[row, col] if split else grid[row, :]
            ax = _panel(result, run, name, fig.add_subplot(cell), window, torques, part)
            span = "" if window is None else f", {window[0]:g}-{window[1]:g} s"
            ax.set_title(f"({tag}) {title}{span}", fontsize="medium")
            ax.set_label(f"{name} {part}")
            if part == "rest" and ax.get_legend() is not None:
                ax.get_legend().remove()
    fig.suptitle(result.labels[run] or f"run {run}")
    return fig


#: How each failure kind is drawn on a region map.
FAILURE_STYLE = {"diverged": dict(marker="x", color="C3"),
                 "singular": dict(marker="+", color="C4"),
                 "stalled": dict(marker="^", color="C1"),
                 "not settled": dict(marker="s", color="0.4")}


def region_map_plot(table, theta0: float, ax=None, vmax: float = 10.0):
    """One heading's slice of a region-of-attraction map.

    Parameters
    ----------
    table : DataFrame
        From :func:`polarsmc.studies.regions.region_map`.
    theta0 : float
        The initial heading to draw (one of the table's ``theta0``).
    ax : matplotlib Axes, optional
        Where to draw.
    vmax : float
        Top of the settling-time colour scale (s).

    Returns
    -------
    matplotlib Axes
        Converged starts coloured by settling time, each failure marked by its kind,
        starts where ``D < 0`` at t = 0 ringed in black, the reference's start a star.
    """
    import numpy as np

    ax = _ax(ax)
    t = table[np.isclose(table["theta0"], theta0)]
    ok = t["kind"] == "converged"
    sc = ax.scatter(t.loc[ok, "x0"], t.loc[ok, "y0"], c=t.loc[ok, "settling_time"],
                    cmap="viridis", vmin=0.0, vmax=vmax, s=14, marker="s", linewidths=0)
    for kind, style in FAILURE_STYLE.items():
        k = t["kind"] == kind
        if k.any():
            ax.scatter(t.loc[k, "x0"], t.loc[k, "y0"], s=22, label=f"{kind} ({k.sum()})",
                       **style)
    neg = t["D0"] < 0
    ax.scatter(t.loc[neg, "x0"], t.loc[neg, "y0"], s=30, facecolors="none",
               edgecolors="k", linewidths=0.4, label="D < 0 at t = 0")
    ax.plot(0.0, 0.0, "k+", ms=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x0 (m)")
    ax.set_ylabel("y0 (m)")
    ax.set_title(rf"$\theta_c(0) = {theta0:.2f}$ rad")
    ax.legend(loc="upper left", fontsize="x-small", framealpha=0.8)
    ax.figure.colorbar(sc, ax=ax, label="settling time (s)", shrink=0.8)
    return ax


def region_share_plot(table, ax=None, *, title: str | None = None):
    """A whole region-of-attraction map on one axes: at each initial position, the share
    of its initial headings from which the run converged.

    Parameters
    ----------
    table : DataFrame
        From :func:`polarsmc.studies.regions.region_map` (columns ``x0``, ``y0`` and
        ``kind``; every heading of the map, or the cells that were run).
    ax : matplotlib Axes, optional
        Where to draw.
    title : str, optional
        Drawn above the map.

    Returns
    -------
    matplotlib QuadMesh
        One square per initial position, coloured from 0 (no heading converges) to 1
        (every heading does), x along the columns and y along the rows; a position
        without runs is left blank.  The reference's start, the centre of the map's
        square, is a star and the origin a cross drawn over it.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"x0": [0.0, 0.0, 1.0, 1.0], "y0": [0.0] * 4,
    ...                   "kind": ["converged", "diverged", "converged", "converged"]})
    >>> region_share_plot(t).get_array().tolist()
    [[0.5, 1.0]]
    """
    ax = _ax(ax)
    share = (table["kind"] == "converged").groupby([table["y0"], table["x0"]]).mean()
    grid = share.unstack("x0")
    xs, ys = grid.columns.to_numpy(float), grid.index.to_numpy(float)
    mesh = ax.pcolormesh(xs, ys, grid.to_numpy(float), shading="nearest",
                         cmap="viridis", vmin=0.0, vmax=1.0)
    ax.plot(0.5 * (xs.min() + xs.max()), 0.5 * (ys.min() + ys.max()), "*",
            color="w", mec="k", ms=11, label="reference's start")
    ax.plot(0.0, 0.0, "k+", ms=9, mew=1.5, label="origin")
    ax.set_aspect("equal")
    ax.set_xlabel("x0 (m)")
    ax.set_ylabel("y0 (m)")
    ax.grid(False)
    if title is not None:
        ax.set_title(title)
    return mesh


def sensitivity_plot(frame, column: str, ax=None, mark=None, label: str | None = None,
                     log_color: bool = False, fmt: str = "{:.3g}"):
    """One column of a :func:`polarsmc.studies.sensitivity.sensitivity_map` as a heat map.

    Parameters
    ----------
    frame : DataFrame
        Indexed by the two parameters (x first).
    column : str
        What to colour by (``"settling_time"``, ``"chattering"``, ``"converged"``...).
    ax : matplotlib Axes, optional
        Where to draw.
    mark : tuple, optional
        ``(x, y)`` of a point to outline (the paper's choice).
    label : str, optional
        Colour bar label; default ``column``.
    log_color : bool
        A logarithmic colour scale (for a column spanning decades).
    fmt : str
        Format of the value written in each cell.

    Returns
    -------
    matplotlib Axes
        Cells in grid order (equally spaced whatever the values), each with its value;
        runs that did not all converge are hatched.
    """
    import matplotlib.colors as mcolors

    ax = _ax(ax)
    xn, yn = frame.index.names
    grid = frame[column].unstack(yn)
    xs, ys = list(grid.index), list(grid.columns)
    values = grid.to_numpy(dtype=float).T
    finite = values[np.isfinite(values)]
    norm = None
    if log_color and finite.size and (finite > 0).any():
        low = max(finite[finite > 0].min(), finite.max() * 1e-12)
        norm = mcolors.LogNorm(vmin=low, vmax=finite.max())
        values = np.where(values > 0, values, low)
    im = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    short = (frame["converged"] < frame["runs"]).unstack(yn).to_numpy().T
    colours = im.cmap(im.norm(values))
    for j in range(len(ys)):
        for i in range(len(xs)):
            v = grid.iloc[i, j]
            r, g, b, _ = colours[j, i]
            ink = "k" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "w"
            ax.text(i, j, "-" if not np.isfinite(v) else fmt.format(v), ha="center",
                    va="center", fontsize="x-small", color=ink)
            if short[j, i]:
                ax.add_patch(_hatch(i, j))
    if mark is not None:
        i, j = xs.index(mark[0]), ys.index(mark[1])
        ax.add_patch(_outline(i, j))
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
    ax.set_xlabel(xn)
    ax.set_ylabel(yn)
    ax.grid(False)
    ax.figure.colorbar(im, ax=ax, label=label or column, shrink=0.9)
    return ax


def _hatch(i, j):
    from matplotlib.patches import Rectangle

    return Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, hatch="///", edgecolor="r",
                     linewidth=0)


def _outline(i, j):
    from matplotlib.patches import Rectangle

    return Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, edgecolor="r", linewidth=2.5)


__all__ += ["map_share_plot"]


def map_share_plot(table, ax=None, *, reference=None, title: str | None = None):
    """A region map seen from above: at each initial position, the share of its
    headings that converged.

    Parameters
    ----------
    table : DataFrame
        From :func:`polarsmc.studies.regions.region_map` (``x0, y0, kind``).
    ax : matplotlib Axes, optional
        Where to draw.
    reference : tuple of float, optional
        ``(x, y)`` of the reference's start, drawn as a star.
    title : str, optional
        The panel's title.

    Returns
    -------
    matplotlib Axes
        Each position a square coloured from 0 (no heading converged) to 1 (every
        heading), a grey cross where some run's outcome is undetermined (stalled), the
        origin a plus.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"x0": [0.0, 0.0, 1.0, 1.0], "y0": [0.0, 0.0, 0.0, 0.0],
    ...                   "kind": ["converged", "diverged", "converged", "stalled"]})
    >>> ax = map_share_plot(t)
    >>> ax.collections[0].get_array().tolist()
    [0.5, 0.5]
    """
    ax = _ax(ax)
    by = table.assign(ok=table["kind"] == "converged",
                      open_=table["kind"] == "stalled").groupby(["x0", "y0"], sort=True)
    share, undetermined = by["ok"].mean(), by["open_"].any()
    xy = share.index.to_frame(index=False)
    sc = ax.scatter(xy["x0"], xy["y0"], c=share.to_numpy(dtype=float), cmap="viridis",
                    vmin=0.0, vmax=1.0, s=16, marker="s", linewidths=0)
    u = undetermined.to_numpy()
    if u.any():
        ax.scatter(xy["x0"][u], xy["y0"][u], marker="x", s=10, color="0.5", linewidths=0.6,
                   label=f"undetermined ({int(u.sum())} positions)")
        ax.legend(loc="upper left", fontsize="x-small", framealpha=0.8)
    ax.plot(0.0, 0.0, "k+", ms=10)
    if reference is not None:
        ax.plot(*reference, marker="*", color="r", ms=11, linestyle="none")
    ax.set_aspect("equal")
    ax.set_xlabel("x0 (m)")
    ax.set_ylabel("y0 (m)")
    if title:
        ax.set_title(title, fontsize="small")
    ax.figure.colorbar(sc, ax=ax, label="share of headings converged", shrink=0.8)
    return ax
