"""Figures in the paper's layout.  Plot functions take a result and an optional ``ax``,
return the matplotlib objects, and never simulate."""

from __future__ import annotations

import numpy as np

__all__ = ["xy_plot", "errors_plot", "velocities_plot", "scenario_figure", "use_book_style",
           "region_map_plot", "FAILURE_STYLE",
           "REF_STYLE", "ROBOT_STYLE"]

#: The paper's convention: reference dashed, robot solid.
REF_STYLE = dict(color="k", linestyle="--", linewidth=1.3, label="reference", zorder=3)
ROBOT_STYLE = dict(color="C0", linestyle="-", linewidth=1.6, label="robot")


def use_book_style():
    """One look for every figure of the book (fonts, grid, size); returns the rc dict."""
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


def _valid(result, run):
    t = result.time
    keep = t <= result.t_end[run] + 1e-12
    return keep


def xy_plot(result, run: int = 0, ax=None):
    """x-y plane: reference dashed, robot solid, start markers.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    ax : matplotlib Axes, optional
        Where to draw; a new figure otherwise.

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
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize="small")
    return ax


def _lines(result, run, names, labels, ax, ylabel):
    ax = _ax(ax)
    k = _valid(result, run)
    lines = [ax.plot(result.time[k], result[n][run][k], label=lab)[0]
             for n, lab in zip(names, labels)]
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.axhline(0.0, color="0.7", linewidth=0.8)
    if len(lines) > 1:
        ax.legend(loc="best", fontsize="small")
    return ax


def errors_plot(result, run: int = 0, which: str = "rho_e", ax=None):
    """One tracking error (13) against time.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    which : {"rho_e", "phi_e", "theta_e"}
        The error.
    ax : matplotlib Axes, optional
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    units = {"rho_e": r"$\rho_e$ (m)", "phi_e": r"$\phi_e$ (rad)", "theta_e": r"$\theta_e$ (rad)"}
    return _lines(result, run, [which], [which], ax, units[which])


def velocities_plot(result, run: int = 0, ax=None):
    """``v`` and ``omega`` of the robot, with the reference's dashed.

    Parameters
    ----------
    result : SimResult
        A recorded result.
    run : int
        Which run.
    ax : matplotlib Axes, optional
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    ax = _ax(ax)
    k = _valid(result, run)
    t = result.time[k]
    ax.plot(t, result["v"][run][k], color="C0", label="$v_c$ (m/s)")
    ax.plot(t, result["v_r"][run][k], color="C0", linestyle="--", label="$v_r$")
    ax.plot(t, result["omega"][run][k], color="C1", label=r"$\omega_c$ (rad/s)")
    ax.plot(t, result["omega_r"][run][k], color="C1", linestyle="--", label=r"$\omega_r$")
    ax.set_xlabel("t (s)")
    ax.legend(loc="best", fontsize="small", ncol=2)
    return ax


def scenario_figure(result, run: int = 0, torques=None):
    """The paper's panels for one run, in a 3x2 grid.

    Parameters
    ----------
    result : SimResult
        A recorded result (``record_interval`` not None).
    run : int
        Which run of the batch.
    torques : array of shape (n_time, 2), optional
        Wheel torques to plot in the last panel (see :func:`polarsmc.dynamics.wheel_torques`).

    Returns
    -------
    matplotlib.figure.Figure
        Panels (a) x-y (reference dashed, robot solid), (b)-(d) rho_e, phi_e, theta_e,
        (e) v and omega with the reference's, (f) the torques or nothing.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(8.5, 9.0), layout="constrained")
    axes = axes.ravel()
    xy_plot(result, run, axes[0])
    axes[0].set_title("(a) x-y")
    for ax, which, tag in zip(axes[1:4], ("rho_e", "phi_e", "theta_e"), "bcd"):
        errors_plot(result, run, which, ax)
        ax.set_title(f"({tag}) {which}")
    velocities_plot(result, run, axes[4])
    axes[4].set_title("(e) velocities")
    if torques is not None:
        k = _valid(result, run)
        axes[5].plot(result.time[k], np.asarray(torques)[k, 0], label=r"$\tau_l$")
        axes[5].plot(result.time[k], np.asarray(torques)[k, 1], label=r"$\tau_r$")
        axes[5].set_xlabel("t (s)")
        axes[5].set_ylabel("N m")
        axes[5].legend(fontsize="small")
        axes[5].set_title("(f) wheel torques (19)")
    else:
        axes[5].set_visible(False)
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
        From :func:`polarsmc.regions.region_map`.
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
