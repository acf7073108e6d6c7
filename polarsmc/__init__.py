"""polarsmc: Chwa (2004), sliding-mode tracking control of wheeled mobile robots in polar
coordinates, as a tested package.

>>> from polarsmc import simulate, scenario
>>> result = simulate(scenario(1), duration=2.0)
>>> result.status
['ok']
"""

import os as _os
import sys as _sys


def _is_worker() -> bool:
    """Whether this process is a multiprocessing child (a worker of ``sweep --workers``):
    a spawned child is given its parent's ``sys.argv``, so it would pass for the command
    line, and must not answer signals as if it were."""
    mp = _sys.modules.get("multiprocessing")
    if mp is None:
        return False
    current = mp.current_process()
    return (getattr(current, "_inheriting", False) or current.name != "MainProcess"
            or mp.parent_process() is not None)


def _is_cli_process() -> bool:
    """Whether this process is the command line (``python -m polarsmc`` or the
    ``polarsmc`` script), not one of its workers: its imports (numba's, a few seconds
    cold) run before :func:`polarsmc.outputs.cli.main` can handle a signal, so this
    module does it meanwhile."""
    argv = getattr(_sys, "orig_argv", [])
    return not _is_worker() and (
        argv[1:3] == ["-m", "polarsmc"]
        or bool(_sys.argv) and _os.path.basename(_sys.argv[0]) == "polarsmc")


def _end_process(status: int):
    """End the command line's process with ``status`` now, after the exit handlers.

    Not ``SystemExit``: once a KeyboardInterrupt has passed through some C-level frames
    (numba's import, compiled code), CPython ends the process by SIGINT (status -2)
    however the interrupt was handled afterwards (measured: 4 of 40 interrupted runs)."""
    import atexit

    for stream in (_sys.stdout, _sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):
            pass
    atexit._run_exitfuncs()
    _os._exit(status)


def _starting_up(status: int, what: str):
    try:
        print(f"polarsmc: {what} while starting; nothing was written", file=_sys.stderr)
    except OSError:
        pass
    _end_process(status)


try:
    import signal as _signal

    if _is_cli_process():               # cli.main installs its own handlers later
        # SIGINT too ends the process from its handler, not by a KeyboardInterrupt: one
        # raised inside an extension's import can come out as another exception (numpy's
        # C import of datetime turned it into an ImportError, a traceback and status 1)
        _signal.signal(_signal.SIGINT, lambda *_: _starting_up(130, "interrupted"))
        _signal.signal(_signal.SIGTERM, lambda *_: _starting_up(143, "terminated"))
    from .base.numba_cache import configure as _configure_cache

    CACHE_DIR = _configure_cache()      # before any compiled function is defined

    from .model.case import Case
    from .sim.arguments import Limits
    from .sim.params import Actuators, Disturbance, Gains, Options, ParameterError, \
        Repaired, Switching
    from .model.reference import Posture, Reference
    from .model.scenarios import Scenario, scenario, scenario5_toward_origin, scenarios
    from .sim.result import SimResult
    from .sim.simulate import simulate
except KeyboardInterrupt:
    if not _is_cli_process():           # a library import: Ctrl-C is the caller's
        raise
    _starting_up(130, "interrupted")

__all__ = ["Actuators", "Case", "Disturbance", "Gains", "Limits", "Options", "ParameterError",
           "Posture", "Reference", "Repaired", "Scenario", "SimResult", "Switching", "scenario",
           "scenario5_toward_origin", "scenarios", "simulate"]
__version__ = "0.1.0"
