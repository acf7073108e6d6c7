"""The results store (polarsmc.studies.store): computed once, recomputed when anything
it depends on changes, never served damaged, and checked in verify mode."""

import json
import multiprocessing
import os
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from polarsmc.sim.params import Options
from polarsmc.studies import store


@pytest.fixture
def where(tmp_path, monkeypatch):
    monkeypatch.setenv("POLARSMC_STORE", str(tmp_path / "results"))
    monkeypatch.delenv("POLARSMC_STORE_MODE", raising=False)
    monkeypatch.setattr(store, "_VERIFIED", set())
    return tmp_path / "results"


def counting(calls):
    @store.stored("test-counting", ignore=("note",))
    def study(x, options=Options(), note=None):
        calls.append(x)
        return np.arange(3) * x
    return study


def test_the_same_question_is_computed_once(where):
    calls = []
    study = counting(calls)
    first = study(2.0)
    again = study(2.0, options=Options(), note="ignored")   # defaults filled in: same key
    assert calls == [2.0]
    np.testing.assert_array_equal(first, again)
    assert len(list(where.glob("test-counting-*.pkl"))) == 1


def test_another_argument_is_another_question(where):
    calls = []
    study = counting(calls)
    study(2.0)
    study(2.0 + 1e-12)
    study(2.0, options=Options(dt=5e-4))
    assert len(calls) == 3


def test_a_change_to_what_the_study_runs_recomputes(where, monkeypatch):
    calls = []
    study = counting(calls)
    study(1.0)
    monkeypatch.setattr(store, "study_key", lambda path: "another version")
    study(1.0)
    assert len(calls) == 2


def test_the_key_follows_the_files_a_study_runs_and_no_others(tmp_path, monkeypatch):
    import shutil

    copy = tmp_path / "polarsmc"
    shutil.copytree(store.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(store, "PACKAGE", copy)
    regions = copy / "studies" / "regions.py"
    names = {p.relative_to(copy).as_posix() for p in store.dependencies(regions)}
    assert {"studies/regions.py", "sim/sampled.py", "laws/sliding.py",
            "sim/registry.py", "laws/velocity.py"} <= names
    assert "outputs/plotting.py" not in names and "studies/claims.py" not in names
    first = store.study_key.__wrapped__(regions)
    with open(copy / "outputs" / "plotting.py", "a") as f:        # not run by the map
        f.write("\n# an edit\n")
    assert store.study_key.__wrapped__(regions) == first
    with open(copy / "laws" / "sliding.py", "a") as f:            # the law: run
        f.write("\n# an edit\n")
    assert store.study_key.__wrapped__(regions) != first


def test_a_damaged_entry_is_computed_again(where):
    calls = []
    study = counting(calls)
    study(3.0)
    path, = where.glob("test-counting-*.pkl")
    blob = bytearray(path.read_bytes())
    blob[-1] ^= 0xFF
    path.write_bytes(bytes(blob))
    np.testing.assert_array_equal(study(3.0), np.arange(3) * 3.0)
    assert calls == [3.0, 3.0]
    path.write_bytes(b"not an entry")
    study(3.0)
    assert calls == [3.0, 3.0, 3.0]


def test_off_computes_every_time(where, monkeypatch):
    monkeypatch.setenv("POLARSMC_STORE", "off")
    calls = []
    study = counting(calls)
    study(1.0), study(1.0)
    assert calls == [1.0, 1.0] and not where.exists()


def test_verify_recomputes_once_and_catches_a_different_result(where, monkeypatch):
    state = {"n": 0}

    @store.stored("test-drifting")
    def drifting(x):
        state["n"] += 1
        return x + (state["n"] if state.get("drift") else 0)

    assert drifting(1) == 1
    monkeypatch.setenv("POLARSMC_STORE_MODE", "verify")
    assert drifting(1) == 1 and state["n"] == 2       # recomputed and matched
    assert drifting(1) == 1 and state["n"] == 2       # verified once: now read
    monkeypatch.setattr(store, "_VERIFIED", set())     # a new process reads the record
    assert drifting(1) == 1 and state["n"] == 2
    state["drift"] = True                              # the foil: not reproducible
    assert drifting(2) == 2 + 3
    monkeypatch.setattr(store, "_VERIFIED", set())
    meta, = [p for p in where.glob("test-drifting-*.json")
             if json.loads(p.read_text()).get("arguments", "").find("2") >= 0]
    record = json.loads(meta.read_text())
    record.pop("verified", None)
    meta.write_text(json.dumps(record))
    with pytest.raises(store.StoreMismatch, match="test-drifting"):
        drifting(2)


def test_canonical_separates_what_differs_and_refuses_code():
    c = store.canonical
    assert c(Options()) == c(Options())
    assert c(Options()) != c(Options(dt=5e-4))
    assert c(np.zeros(3)) != c(np.zeros(4)) and c(np.zeros(3)) != c(np.zeros(3, int))
    assert c({"a": 1, "b": 2}) == c({"a": 1, "b": 2})
    assert c({"a": 1, "b": 2}) != c({"b": 2, "a": 1})    # the order shapes a table
    assert c((1, 2)) != c([1, 2])
    with pytest.raises(TypeError, match="must be data"):
        c(lambda: None)


def _ask(where, log):
    os.environ["POLARSMC_STORE"] = where

    @store.stored("test-slow")
    def slow(x):
        with open(log, "a") as f:
            f.write("computed\n")
        time.sleep(0.5)
        return x * 2
    assert slow(21) == 42


def test_two_processes_asking_at_once_compute_once(where, tmp_path):
    log = tmp_path / "log"
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_ask, args=(str(where), str(log))) for _ in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
    assert [p.exitcode for p in procs] == [0, 0]
    assert log.read_text().splitlines() == ["computed"]
    assert not list(where.glob(".*tmp"))


def test_records_say_who_computed_and_who_read(where):
    store.label("chapter A")
    try:
        calls = []
        study = counting(calls)
        study(5.0)
        store.label("chapter B")
        study(5.0)
    finally:
        store.label("")
    table = store.records()
    row = table[table.study == "test-counting"].iloc[0]
    assert row.computed_by == "chapter A" and "chapter B" in row.read_by


def test_prune_deletes_only_outdated_entries(where, monkeypatch):
    calls = []
    study = counting(calls)
    study(1.0)
    monkeypatch.setattr(store, "study_key", lambda path: "another version")
    study(2.0)
    assert store.prune() == 1                      # the first version's entry
    study(2.0)
    assert calls == [1.0, 2.0]                     # the current entry was kept
    monkeypatch.undo()
    assert store.prune(where) == 1


def test_the_records_page_lists_each_study_once(where, tmp_path):
    calls = []
    study = counting(calls)
    store.label("09_region")
    try:
        study(1.0)
        store.label("01_introduction")
        study(1.0)
    finally:
        store.label("")
    out = tmp_path / "records.md"
    assert store.main(["records", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0].startswith("| study |")
    rows = [l for l in lines[2:] if "test-counting" in l]
    assert len(rows) == 1 and "09_region" in rows[0] and "01_introduction" in rows[0]
    store.label("09_region")
    try:
        study(2.0)                               # a second entry of the same chapter
    finally:
        store.label("")
    rows = [l for l in store.records_markdown().splitlines() if "test-counting" in l]
    assert len(rows) == 1 and "| 2 |" in rows[0]
    assert store.main(["bogus"]) == 2


def test_an_empty_store_says_so(where):
    assert "holds nothing" in store.records_markdown(where)


def _store_instead(where, study, bad):
    """Put ``bad`` in place of the one stored entry of ``study`` (a whole, checksummed
    entry, as the store writes it) and forget that it was verified, so that verify mode
    checks it again."""
    import hashlib
    import pickle

    path, = where.glob(f"{study}-*.pkl")
    payload = pickle.dumps(bad, protocol=5)
    path.write_bytes(store.MAGIC + hashlib.sha256(payload).digest() + payload)
    meta = path.with_suffix(".json")
    record = json.loads(meta.read_text())
    record.pop("verified")
    meta.write_text(json.dumps(record))
    store._VERIFIED.clear()


def test_verify_checks_a_stored_map_by_a_sample_and_catches_a_changed_run(where,
                                                                          monkeypatch):
    from polarsmc.studies import regions

    table = regions.region_map("point", n=4, headings=1, options=Options(dt=1e-2))
    monkeypatch.setenv("POLARSMC_STORE_MODE", "verify")
    assert regions.region_map("point", n=4, headings=1, options=Options(dt=1e-2)).equals(
        table)                                       # re-run by sample, matched
    meta, = where.glob("region_map-*.json")
    assert "runs re-run" in json.loads(meta.read_text())["verified_how"]
    # the foil: a stored table with one changed number fails its check
    bad = table.copy()
    bad.iloc[0, bad.columns.get_loc("x0")] += 1e-12
    _store_instead(where, "region_map", bad)
    monkeypatch.setattr(regions, "RECHECK_MIN", 16)  # the whole 16-run map
    with pytest.raises(store.StoreMismatch, match="16 of its 16 runs re-run"):
        regions.region_map("point", n=4, headings=1, options=Options(dt=1e-2))


def test_the_command_line_never_uses_the_store(where, tmp_path, capsys):
    from polarsmc.outputs.cli import main
    from polarsmc.studies import regions

    regions.region_map("point", n=2, headings=1, options=Options(dt=1e-2))
    entries = sorted(where.glob("region_map-*.pkl"))
    assert len(entries) == 1
    with store.disabled():
        assert store.directory() is None
    assert store.directory() == where
    code = main(["sweep", "--map", "point", "--grid", "2", "--headings", "1",
                 "--no-progress", "--out", str(tmp_path / "m.csv")])
    assert code == 0, capsys.readouterr().err
    assert sorted(where.glob("region_map-*.pkl")) == entries   # nothing new written


def test_verify_checks_a_stored_sensitivity_map_by_a_sample_of_its_points(where,
                                                                          monkeypatch):
    from polarsmc.model.scenarios import scenario
    from polarsmc.studies import sensitivity

    args = dict(cases=[scenario(1, duration=1.0)], after=0.5, options=Options(dt=1e-2))
    table = sensitivity.sensitivity_map(("k0", [1.5, 2.0]), ("k3", [0.002, 0.01]),
                                        **args)
    monkeypatch.setenv("POLARSMC_STORE_MODE", "verify")
    calls = []
    real = sensitivity.sensitivity_map.uncached

    def counted(*a, **kw):
        calls.append(kw["x"][1] + kw["y"][1])
        return real(*a, **kw)

    monkeypatch.setattr(sensitivity.sensitivity_map, "uncached", counted)
    assert sensitivity.sensitivity_map(("k0", [1.5, 2.0]), ("k3", [0.002, 0.01]),
                                       **args).equals(table)
    assert len(calls) == 3 and all(len(c) == 2 for c in calls)   # 3 one-point maps
    meta, = where.glob("sensitivity_map-*.json")
    assert json.loads(meta.read_text())["verified_how"] == "3 of its 4 points re-run"
    # the foil: one changed chattering index in the stored map fails its check
    monkeypatch.setattr(sensitivity, "RECHECK_MIN", 4)            # every point
    bad = table.copy()
    bad.iloc[3, bad.columns.get_loc("chattering")] *= 1 + 1e-15
    _store_instead(where, "sensitivity_map", bad)
    with pytest.raises(store.StoreMismatch, match="k0 = 2.0, k3 = 0.01 of 4 re-run"):
        sensitivity.sensitivity_map(("k0", [1.5, 2.0]), ("k3", [0.002, 0.01]), **args)


def test_verify_checks_a_stored_posture_study_by_a_sample_of_its_runs(where, monkeypatch):
    """Each sampled run gets its own stream of the batch's seed, so the sample matches
    under the default (Gaussian) disturbance; one changed number fails it."""
    from polarsmc.model.scenarios import scenario
    from polarsmc.studies import experiments

    monkeypatch.setattr(experiments, "RECHECK_MIN", 4)
    args = dict(reference=scenario(1, duration=2.0).reference,
                postures=experiments.random_postures(12, seed=3), seed=5, label="P")
    study = experiments.initial_posture_study(**args)
    monkeypatch.setenv("POLARSMC_STORE_MODE", "verify")
    assert experiments.initial_posture_study(**args)["summary"].equals(study["summary"])
    meta, = where.glob("initial_posture_study-*.json")
    assert json.loads(meta.read_text())["verified_how"] == "4 of its 12 runs re-run"
    # the foil: every run rechecked, one final distance changed by one part in 1e15
    monkeypatch.setattr(experiments, "RECHECK_MIN", 12)
    bad = {**study, "summary": study["summary"].copy()}
    col = bad["summary"].columns.get_loc("position_error")
    bad["summary"].iloc[7, col] *= 1 + 1e-15
    _store_instead(where, "initial_posture_study", bad)
    with pytest.raises(store.StoreMismatch, match="12 of its 12 runs re-run"):
        experiments.initial_posture_study(**args)
