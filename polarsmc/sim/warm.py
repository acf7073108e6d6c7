"""Compile the simulator's two loops into the compiled-code cache, one process each.

``python -m polarsmc.sim.warm`` runs one tiny simulation of the sampled system in one
process and one of the continuous system in another, side by side, so that each loop is
compiled once, on its own core (about 35 s each on the 2-core build machine, cold).
``make book`` runs it before the notebooks: otherwise the first two notebooks, started
together on a cold cache, would both compile both loops, twice the work on the same two
cores.  With a warm cache it only loads them (about a second).  A loop that fails to
compile fails the command, with the child's own message.
"""

from __future__ import annotations

import subprocess
import sys
import time

__all__ = ["SYSTEMS", "compile_loop", "main"]

#: The systems whose loops are compiled (``Options.system``).
SYSTEMS = ("sampled", "continuous")


def compile_loop(system: str) -> None:
    """Run 0.01 s of Scenario 1 in ``system``: the loop is compiled, or loaded from the
    cache, on the way."""
    from ..model.scenarios import scenario
    from .params import Options
    from .simulate import simulate

    result = simulate(scenario(1), duration=0.01, options=Options(system=system))
    if result.status != ["ok"]:
        raise RuntimeError(f"the {system} loop ran, but its run ended {result.status[0]!r}")


def main(argv: list[str] | None = None) -> int:
    """Compile the loops named in ``argv`` here, or with no argument every loop of
    :data:`SYSTEMS`, each in a child process, and print the seconds it took."""
    argv = sys.argv[1:] if argv is None else argv
    if argv:
        for system in argv:
            if system not in SYSTEMS:
                print(f"polarsmc.sim.warm: unknown system {system!r}; one of {SYSTEMS}",
                      file=sys.stderr)
                return 2
            compile_loop(system)
        return 0
    t0 = time.perf_counter()
    children = [subprocess.Popen([sys.executable, "-m", "polarsmc.sim.warm", s])
                for s in SYSTEMS]
    codes = [child.wait() for child in children]
    print(f"compiled-code cache: {', '.join(SYSTEMS)} loops ready in "
          f"{time.perf_counter() - t0:.1f} s")
    return max(codes)


if __name__ == "__main__":
    sys.exit(main())
