"""Sweep checkpoints: a sweep killed with SIGKILL and resumed ends identical to an uninterrupted
one (1 and 2 workers); a checkpoint of another sweep or a damaged one is one line and exit code
2; the checkpoint under its final name is never partial."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from valvedep.cases import checkpoint as ck
from valvedep.cases import sweep as sw
from valvedep.cases.results import replacing
from valvedep.cases.sweep import build_axes, run_sweep
from valvedep.cli import main

from tinycase import tiny, tiny_toml

# 1500 parcels: about 0.3 s a point on this machine, time enough to kill between two points
SLOW = {"particles": 1500, "seed": 5}
SLOW_AXIS = "colloid.concentration=1e-4,2e-4,3e-4,4e-4"
N_SLOW = 4
FAST = {"particles": 60, "seed": 3}


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, flow_cache):
    """The reference: the slow sweep in one go (one worker; workers do not change results)."""
    out = tmp_path_factory.mktemp("uninterrupted")
    case = tiny(numerics=SLOW)
    run_sweep(case, build_axes(case, [SLOW_AXIS]), out, figures=False)
    return out


def _sweep(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "valvedep.cli", "sweep", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _completed(path: Path) -> int:
    try:
        with h5py.File(path, "r") as f:
            return len(f["done/id"])
    except (OSError, KeyError):
        return -1        # not written yet


def _live_members(pgid: int) -> list[int]:
    """Processes of a process group that still run (zombies do not count)."""
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            pids.append(int(stat.parent.name))
    return pids


def _columns(path: Path) -> dict:
    """Every dataset of sweep.h5 except the timing columns (they measure the machine)."""
    out = {}
    with h5py.File(path) as f:
        def visit(name, obj):
            col = name.rsplit("/", 1)[-1]
            if isinstance(obj, h5py.Dataset) and col not in sw.TIMING_COLUMNS \
                    and not col.startswith("timings."):
                out[name] = obj[()]
        f.visititems(visit)
    return out


@pytest.mark.parametrize("workers", [1, 2])
def test_sigkill_then_resume_equals_an_uninterrupted_sweep(tmp_path, flow_cache, uninterrupted, workers):
    case = tmp_path / "case.toml"
    case.write_text(tiny_toml("tiny", numerics=SLOW))
    out = tmp_path / "killed"
    args = [str(case), "--set", SLOW_AXIS, "--out", str(out), "--workers", str(workers),
            "--checkpoint-interval", "0"]
    proc = _sweep(args, start_new_session=True)      # its own process group, with its workers
    try:
        deadline, done = time.time() + 120, -1
        while time.time() < deadline and proc.poll() is None:
            done = _completed(out / "sweep-checkpoint.h5")
            if done >= 1:
                break
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)             # the sweep process only, as a crash would
        proc.wait()
        assert proc.returncode == -signal.SIGKILL, "the sweep finished before it could be killed"
        assert 1 <= done < N_SLOW and not (out / "sweep.csv").exists()
        # its workers notice that the sweep is gone and end (no orphans waiting for work)
        deadline = time.time() + 30
        while _live_members(proc.pid) and time.time() < deadline:
            time.sleep(0.05)
        assert not _live_members(proc.pid)
    finally:
        if _live_members(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
    stored = _completed(out / "sweep-checkpoint.h5")
    assert stored >= done

    resumed = _sweep(args + ["--resume", "--json"])
    stdout, stderr = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, stderr
    assert (f"resuming from {out / 'sweep-checkpoint.h5'}: {stored} of {N_SLOW} points completed"
            in stderr)
    assert f"({N_SLOW - stored} run now, {stored} from the checkpoint" in stdout
    assert _completed(out / "sweep-checkpoint.h5") == N_SLOW

    def rows(path):
        drop = set(sw.TIMING_COLUMNS)
        return [{k: v for k, v in r.items() if k not in drop and not k.startswith("timings.")}
                for r in sw.read_csv(path)]
    assert rows(out / "sweep.csv") == rows(uninterrupted / "sweep.csv")
    a, b = _columns(uninterrupted / "sweep.h5"), _columns(out / "sweep.h5")
    assert a.keys() == b.keys() and "grid/deposition_rate_kg_per_h" in a
    for name in a:
        if a[name].dtype.kind == "f":
            assert np.array_equal(a[name], b[name], equal_nan=True), name
        else:
            assert np.array_equal(a[name], b[name]), name
    assert not [p for p in out.iterdir() if ".tmp" in p.name]


# --- what --resume refuses, in one line ------------------------------------------------------
@pytest.fixture(scope="module")
def _finished(tmp_path_factory, flow_cache):
    where = tmp_path_factory.mktemp("finished")
    case = where / "case.toml"
    case.write_text(tiny_toml("tiny", numerics=FAST))
    args = ["sweep", str(case), "--set", "colloid.concentration=1e-4,2e-4", "--quiet"]
    assert main(args + ["--out", str(where / "s")]) == 0
    return args, where / "s"


@pytest.fixture
def fast_sweep(_finished, tmp_path):
    """A copy of a finished two-point sweep and the CLI arguments that made it."""
    import shutil
    args, folder = _finished
    shutil.copytree(folder, tmp_path / "s")
    return args + ["--out", str(tmp_path / "s")], tmp_path / "s" / "sweep-checkpoint.h5"


def _one_line(capsys):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("valvedep: error: ") and "Traceback" not in err
    return err


def test_resuming_another_sweep_is_one_line_and_exit_code_2(fast_sweep, capsys):
    args, path = fast_sweep
    capsys.readouterr()
    before = path.read_bytes()
    other = [a.replace("2e-4", "3e-4") for a in args]
    assert main(other + ["--resume"]) == 2
    err = _one_line(capsys)
    assert "different sweep" in err and "axes" in err and "0.0003" in err
    assert main(args + ["--resume", "--seed", "9"]) == 2
    assert "base seed (checkpoint: 3; now: 9)" in _one_line(capsys)
    assert path.read_bytes() == before          # a refused resume leaves the checkpoint alone
    assert main(args + ["--resume"]) == 0       # the same sweep resumes: nothing left to run
    assert "(0 run now, 2 from the checkpoint" in capsys.readouterr().out


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty", "run-checkpoint", "no-points"])
def test_a_damaged_checkpoint_is_one_line_and_exit_code_2(fast_sweep, capsys, damage):
    args, path = fast_sweep
    data = path.read_bytes()
    if damage == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        path.write_bytes(b"not an HDF5 file\n" * 50)
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "run-checkpoint":
        with h5py.File(path, "w") as f:
            f.attrs["key"] = "abc:0:0"
    else:
        with h5py.File(path, "a") as f:
            del f["done"]
    capsys.readouterr()
    assert main(args + ["--resume"]) == 2
    err = _one_line(capsys)
    assert str(path) in err and "without --resume" in err
    assert ("'valvedep run'" if damage == "run-checkpoint" else "damaged or truncated") in err
    if damage == "truncated":      # without --resume the sweep starts afresh, replacing the file
        assert main(args) == 0
        assert _completed(path) == 2


def test_resume_without_a_checkpoint_starts_from_scratch(tmp_path, flow_cache, capsys):
    case = tmp_path / "case.toml"
    case.write_text(tiny_toml("tiny", numerics=FAST))
    assert main(["sweep", str(case), "--set", "colloid.concentration=1e-4", "--out",
                 str(tmp_path / "s"), "--resume"]) == 0
    assert "resuming from scratch: no sweep checkpoint in" in capsys.readouterr().err
    assert _completed(tmp_path / "s" / "sweep-checkpoint.h5") == 1


@pytest.mark.parametrize("value, words", [("-1", ">= 0"), ("3 kg", "unit of time"),
                                          ("soon", "--checkpoint-interval")])
def test_a_bad_checkpoint_interval_is_one_line(tmp_path, capsys, value, words):
    rc = main(["sweep", "servo-land", "--set", "fuel.temperature=60", "--out", str(tmp_path / "s"),
               "--checkpoint-interval", value])
    assert rc == 2 and words in _one_line(capsys)
    assert not (tmp_path / "s" / "sweep-checkpoint.h5").exists()


# --- the file under its final name is complete --------------------------------------------------
def test_replacing_writes_a_temporary_file_flushes_and_renames(tmp_path, monkeypatch):
    import valvedep.cases.results as results
    target = tmp_path / "checkpoint.h5"
    target.write_text("old")
    calls = []
    real_replace, real_fsync = os.replace, os.fsync
    monkeypatch.setattr(results.os, "fsync", lambda fd: (calls.append(("fsync", fd)), real_fsync(fd)))

    def replace(src, dst):
        calls.append(("replace", Path(src), Path(dst)))
        assert target.read_text() == "old"          # the final name holds the old file until now
        real_replace(src, dst)
    monkeypatch.setattr(results.os, "replace", replace)
    with replacing(target) as tmp:
        assert tmp.parent == target.parent and tmp.name != target.name and tmp.suffix == ".h5"
        tmp.write_text("new")
    assert calls[0][0] == "fsync" and calls[1] == ("replace", tmp, target)
    assert calls[2][0] == "fsync"                     # the folder entry
    assert target.read_text() == "new" and not tmp.exists()
    # a write that fails (or is interrupted) leaves the old file and no temporary one
    with pytest.raises(KeyboardInterrupt):
        with replacing(target) as tmp:
            tmp.write_text("half")
            raise KeyboardInterrupt
    assert target.read_text() == "new" and list(tmp_path.iterdir()) == [target]


def test_an_interrupted_checkpoint_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    ckpt = ck.SweepCheckpoint(tmp_path, {"axes": "a=1,2"}, 0)
    ckpt.write(2, [("id0", 0, 11, {"x": 1.5})], [("id1", 1, 12, "it failed")])
    before = (tmp_path / "sweep-checkpoint.h5").read_bytes()
    calls = []

    def interrupted(summary):
        calls.append(summary)
        if len(calls) == 2:
            raise KeyboardInterrupt               # in the middle of writing the HDF5 file
        return "{}"
    monkeypatch.setattr(ck, "_summary_json", interrupted)
    with pytest.raises(KeyboardInterrupt):
        ckpt.write(2, [("id0", 0, 11, {"x": 1.5}), ("id1", 1, 12, {"x": 2.5})], [])
    assert (tmp_path / "sweep-checkpoint.h5").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["sweep-checkpoint.h5"]
    monkeypatch.undo()
    done, failed = ckpt.read()
    assert done == {"id0": (11, {"x": 1.5})} and failed == {"id1": (12, "it failed")}


# --- a run and a sweep in one folder ------------------------------------------------------------
RUN = {"particles": 300, "seed": 7, "checkpoint_interval": 0}


def _run_case_file(tmp_path) -> str:
    path = tmp_path / "run.toml"
    path.write_text(tiny_toml("tiny", numerics=RUN))
    return str(path)


def _interrupted_run(monkeypatch, args) -> None:
    """``valvedep run ARGS`` stopped (Ctrl-C) once its checkpoint holds window 2."""
    real = ck.Checkpointer._write

    def write(self, key, state):
        real(self, key, state)
        if state["window"] >= 2:
            raise KeyboardInterrupt
    with monkeypatch.context() as m:
        m.setattr(ck.Checkpointer, "_write", write)
        assert main(["run", *args, "--quiet"]) == 130


def test_a_run_and_a_sweep_in_one_folder_keep_their_own_checkpoints(fast_sweep, tmp_path,
                                                                    monkeypatch, capsys):
    import json
    args, sweep_ckpt = fast_sweep
    folder = sweep_ckpt.parent
    run = [_run_case_file(tmp_path), "--out", str(folder)]
    run_ckpt = folder / "checkpoint.h5"
    sweep_bytes = sweep_ckpt.read_bytes()
    _interrupted_run(monkeypatch, run)
    assert ck.checkpoint_kind(run_ckpt) == "run" and sweep_ckpt.read_bytes() == sweep_bytes
    run_bytes = run_ckpt.read_bytes()
    capsys.readouterr()
    assert main(args + ["--resume"]) == 0                 # the sweep resumes from its own
    assert "(0 run now, 2 from the checkpoint" in capsys.readouterr().out
    assert run_ckpt.read_bytes() == run_bytes and sweep_ckpt.read_bytes() == sweep_bytes
    assert main(args) == 0                                # and a fresh sweep replaces only its own
    assert run_ckpt.read_bytes() == run_bytes and ck.checkpoint_kind(sweep_ckpt) == "sweep"
    sweep_bytes = sweep_ckpt.read_bytes()
    capsys.readouterr()
    assert main(["run", *run, "--resume", "--quiet", "--json"]) == 0    # the run from its own
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["resumed_from_window"] == 2
    assert not run_ckpt.exists() and sweep_ckpt.read_bytes() == sweep_bytes
    assert (folder / "results.h5").is_file() and (folder / "sweep.csv").is_file()


def test_a_sweep_checkpoint_under_the_old_name_resumes_and_a_run_never_overwrites_it(
        fast_sweep, tmp_path, capsys):
    """Earlier versions kept the sweep's checkpoint in checkpoint.h5: a sweep resumes from it
    (then moves to sweep-checkpoint.h5); a run refuses to start over it, in one line."""
    args, sweep_ckpt = fast_sweep
    folder = sweep_ckpt.parent
    old = folder / "checkpoint.h5"
    sweep_ckpt.rename(old)
    before = old.read_bytes()
    run = ["run", _run_case_file(tmp_path), "--out", str(folder), "--quiet"]
    capsys.readouterr()
    assert main(run) == 2
    err = _one_line(capsys)
    assert str(old) in err and "'valvedep sweep'" in err and "sweep-checkpoint.h5" in err
    assert old.read_bytes() == before and not (folder / "results.h5").exists()
    assert main([a for a in args if a != "--quiet"] + ["--resume"]) == 0
    captured = capsys.readouterr()
    assert f"resuming from {old}: 2 of 2 points completed" in captured.err
    assert "(0 run now, 2 from the checkpoint" in captured.out
    assert not old.exists() and ck.checkpoint_kind(sweep_ckpt) == "sweep"
    assert _completed(sweep_ckpt) == 2
    assert main(run) == 0 and (folder / "results.h5").is_file()      # now the run may start
    assert ck.checkpoint_kind(sweep_ckpt) == "sweep"


def test_a_run_checkpoint_is_never_read_nor_touched_by_a_sweep(fast_sweep, tmp_path, capsys):
    args, sweep_ckpt = fast_sweep
    folder = sweep_ckpt.parent
    sweep_ckpt.unlink()
    run_ckpt = folder / "checkpoint.h5"
    writer = ck.Checkpointer(folder, tiny(numerics=RUN), 0.0)
    writer.callback(0, 0, 3e-6)({"window": 3, "injected": 10, "stats": {}, "weight": np.ones(3)})
    before = run_ckpt.read_bytes()
    capsys.readouterr()
    assert main([a for a in args if a != "--quiet"] + ["--resume"]) == 0
    captured = capsys.readouterr()
    assert "resuming from scratch: no sweep checkpoint in" in captured.err
    assert "(2 run now, 0 from the checkpoint" in captured.out
    assert main(args) == 0
    assert run_ckpt.read_bytes() == before and _completed(sweep_ckpt) == 2
