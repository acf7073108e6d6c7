"""The compiled-code warm-up that `make book` runs before the notebooks."""

import subprocess
import sys

import pytest

from polarsmc.sim import warm


def test_each_loop_runs_and_an_unknown_system_is_refused(capsys):
    assert warm.main(["sampled", "continuous"]) == 0       # compiled or loaded, and ran
    assert warm.main(["discrete"]) == 2
    assert "unknown system 'discrete'" in capsys.readouterr().err


def test_a_loop_whose_run_does_not_end_ok_fails_the_warm_up(monkeypatch):
    """The check can fail: a run that ends other than ok is an error, not a warm cache."""
    from polarsmc.sim import simulate as module

    real = module.simulate

    def stopped(*args, **kwargs):
        result = real(*args, **kwargs)
        result.status[:] = ["diverged"]
        return result

    monkeypatch.setattr(module, "simulate", stopped)
    with pytest.raises(RuntimeError, match="the sampled loop ran, but its run ended"):
        warm.compile_loop("sampled")


def test_the_command_compiles_both_loops_in_children():
    out = subprocess.run([sys.executable, "-m", "polarsmc.sim.warm"], capture_output=True,
                         text=True, check=True).stdout
    assert "sampled, continuous loops ready in" in out
