import json
import subprocess
import sys

import numpy as np
import pytest

from polarsmc.outputs.cli import main


def run_cli(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_run_all_json(capsys):
    code, out, err = run_cli(["run", "--scenario", "all", "--json", "--duration", "5"], capsys)
    assert code == 0 and err == ""
    rows = json.loads(out)
    assert [r["scenario"] for r in rows] == [1, 2, 3, 4, 5, 6]
    for r in rows:
        assert {"scenario", "position_error", "heading_error", "final_v", "final_omega", "status",
                "mode_switches"} <= set(r)
        assert r["status"] == "ok"
        assert -3.1416 < r["heading_error"] <= 3.1416


def test_run_one_json_matches_api(capsys):
    from polarsmc import scenario, simulate

    code, out, _ = run_cli(["run", "--scenario", "4", "--json", "--duration", "3", "--seed", "9"],
                           capsys)
    row = json.loads(out)
    api = simulate(scenario(4), seed=9, duration=3.0, record_interval=None).summary_records()[0]
    assert row["position_error"] == api["position_error"]
    assert row["final_v"] == api["final_v"]


def test_custom_case_and_csv(tmp_path, capsys):
    csv = tmp_path / "run.csv"
    code, out, err = run_cli(["run", "--vr", "1", "--wr", "0.1", "--reference", "5,0,1.57",
                              "--robot", "3,1,0", "--duration", "2", "--no-disturbance",
                              "--csv", str(csv)], capsys)
    assert code == 0, err
    assert "custom: status=ok" in out
    import pandas as pd

    frame = pd.read_csv(csv)
    assert len(frame) == 201 and frame["f1"].abs().max() == 0.0


def test_exact_derivative_option_reports_singular_or_diverged(capsys):
    code, out, _ = run_cli(["run", "--scenario", "4", "--derivative", "exact", "--json",
                            "--duration", "5"], capsys)
    assert code == 0 and json.loads(out)["status"] == "diverged"


@pytest.mark.parametrize("args, fragment", [
    (["run", "--scenario", "7"], "scenario must be 1-6"),
    (["run", "--scenario", "x"], "scenario must be 1-6"),
    (["run", "--vr", "1", "--wr", "0", "--reference", "1,2", "--robot", "1,0,0"], "RHO,PHI,THETA"),
    (["run", "--vr", "1", "--wr", "0", "--reference", "1,2,a", "--robot", "1,0,0"], "three numbers"),
    (["run", "--vr", "nan", "--wr", "0", "--reference", "1,2,3", "--robot", "1,0,0"], "finite"),
    (["run", "--vr", "1", "--wr", "0", "--reference", "1,2,3", "--robot=-1,0,0"], "rho must be >= 0"),
    (["run", "--scenario", "1", "--dt", "0"], "dt must be > 0"),
    (["run", "--scenario", "1", "--dt", "-0.001"], "dt must be > 0"),
    (["run", "--scenario", "1", "--duration", "0"], "duration must be > 0"),
    (["run", "--scenario", "1", "--duration", "-3"], "duration must be > 0"),
    (["run", "--scenario", "1", "--k0", "1"], "k0 must be > 1"),
    (["run", "--scenario", "1", "--seed", "-2"], "seed must be an integer >= 0"),
    (["run", "--scenario", "1", "--csv", "/nonexistent-dir/x.csv"], "cannot write"),
    (["run", "--vr", "1"], "give --scenario N, or all of"),
    (["run", "--scenario", "1", "--vr", "1"], "not both"),
    (["reproduce", "--out", "/proc/polarsmc-nope"], "cannot"),
    (["fly"], "invalid choice"),
])
def test_bad_input_exits_2_with_one_line(args, fragment, capsys):
    code, out, err = run_cli(args, capsys)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("polarsmc: error: ")
    assert fragment in err
    assert "Traceback" not in err


def test_module_entry_point_subprocess():
    p = subprocess.run([sys.executable, "-m", "polarsmc", "run", "--scenario", "0"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "scenario must be 1-6" in p.stderr


def test_reproduce_writes_csv_summary_and_figures(tmp_path, capsys):
    code, out, err = run_cli(["reproduce", "--out", str(tmp_path)], capsys)
    assert code == 0, err
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([f"scenario_{n}.{e}" for n in range(1, 7) for e in ("csv", "png")]
                           + ["summary.csv", "manifest.json"])
    import pandas as pd

    from polarsmc.outputs.files import sha256

    summary = pd.read_csv(tmp_path / "summary.csv")
    assert summary["status"].tolist() == ["ok"] * 6
    assert summary["seed"].tolist() == [0] * 6 and "options" in summary
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["seed"] == 0 and manifest["options"]["dt"] == 0.001
    assert set(manifest["files"]) == set(names) - {"manifest.json"}
    assert all(sha256(tmp_path / n) == h for n, h in manifest["files"].items())
    assert (tmp_path / "scenario_1.png").stat().st_size > 20_000


def test_a_bug_is_a_traceback_not_a_usage_error(monkeypatch, capsys):
    """Only ParameterError (bad input) becomes exit 2 and one line; an internal ValueError
    propagates, so a bug is not reported as the user's mistake."""
    import importlib

    module = importlib.import_module("polarsmc.sim.simulate")

    def broken(*args, **kwargs):
        raise ValueError("an internal bug")

    monkeypatch.setattr(module, "simulate", broken)
    with pytest.raises(ValueError, match="an internal bug"):
        main(["run", "--scenario", "1", "--duration", "1"])


def test_bad_parameter_is_one_line_exit_2(capsys):
    code, out, err = run_cli(["run", "--scenario", "1", "--k0", "0.5"], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "k0 must be > 1" in err


def test_run_continuous_system_matches_api(capsys):
    from polarsmc import Options, scenario, simulate

    code, out, err = run_cli(["run", "--scenario", "3", "--json", "--duration", "3",
                              "--system", "continuous", "--no-disturbance"], capsys)
    assert code == 0, err
    row = json.loads(out)
    api = simulate(scenario(3), duration=3.0, record_interval=None,
                   options=Options(system="continuous", atol=1e-9),
                   disturbance=__import__("polarsmc").Disturbance(kind="none"))
    assert row["position_error"] == api.summary_records()[0]["position_error"]


def test_reproduce_animate_writes_the_scenario_as_a_gif_in_the_manifest(tmp_path, capsys):
    from PIL import Image

    from polarsmc.outputs.files import sha256

    code, out, err = run_cli(["reproduce", "--out", str(tmp_path), "--animate", "2"],
                             capsys)
    assert code == 0, err
    gif = tmp_path / "scenario_2.gif"
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 301     # 30 s, a frame per 0.1 s
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["files"]["scenario_2.gif"] == sha256(gif)
    assert "scenario_2.gif" in out


@pytest.mark.parametrize("bad", ["0", "7", "x"])
def test_reproduce_animate_refuses_a_scenario_that_does_not_exist(tmp_path, bad):
    done = subprocess.run([sys.executable, "-m", "polarsmc", "reproduce", "--out",
                           str(tmp_path / "o"), "--animate", bad], capture_output=True,
                          text=True)
    assert done.returncode == 2 and "--animate" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_sweep_settle_stops_runs_early_with_the_same_verdicts(tmp_path, capsys):
    import pandas as pd

    from polarsmc.outputs.cli import SETTLE

    tables, verdicts = [], []
    for extra in ([], ["--settle", str(SETTLE)]):
        out = tmp_path / f"m{len(extra)}.parquet"
        code, printed, err = run_cli(["sweep", "--map", "line", "--grid", "3", "--headings",
                                      "2", "--no-progress", "--out", str(out)] + extra,
                                     capsys)
        assert code == 0, err
        verdicts.append(json.loads(printed))
        tables.append(pd.read_parquet(out))
    full, early = tables
    assert verdicts[0] == verdicts[1]
    assert (full["kind"] == early["kind"]).all()
    assert (early["t_end"] < full["t_end"]).any()        # some runs did stop early
    code, _, err = run_cli(["sweep", "--map", "line", "--grid", "2", "--system", "sampled",
                            "--settle", "0.5", "--out", str(tmp_path / "s.csv")], capsys)
    assert code == 2 and "--settle needs --system continuous" in err


def test_run_passes_the_sampled_loop_the_whole_horizon_with_the_same_numbers(capsys):
    from polarsmc import Disturbance, Options, scenarios, simulate
    from polarsmc.outputs import cli

    few = cli._block(Options(), 6)["block"]
    assert few >= 30_001 and cli._block(Options(), 10 ** 6)["block"] == 2000
    assert cli._block(Options(system="continuous"), 6) == {}
    code, out, err = run_cli(["run", "--scenario", "all", "--json", "--duration", "5"],
                             capsys)
    assert code == 0, err
    api = simulate(scenarios(), duration=5.0, record_interval=None, block=2000,
                   disturbance=Disturbance())
    for row, ref in zip(json.loads(out), api.summary_records()):
        assert row["position_error"] == ref["position_error"]
        assert row["heading_error"] == ref["heading_error"]
    a = simulate(scenarios(), duration=5.0, block=2000)
    b = simulate(scenarios(), duration=5.0, block=few)
    np.testing.assert_array_equal(a.signals, b.signals)
