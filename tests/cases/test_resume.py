"""A run killed with SIGKILL mid-way and resumed ends identical to an uninterrupted run."""

import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from tinycase import tiny_toml

CASE = tiny_toml("resume-me", numerics={"particles": 6000, "seed": 11,
                                        "checkpoint_interval": 0})


def _run(args, env, **kw):
    return subprocess.Popen([sys.executable, "-m", "valvedep.cli", "run", *args, "--quiet"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    env = {**os.environ, "VALVEDEP_CACHE": str(tmp_path / "cache")}
    full = _run([str(case), "--out", str(tmp_path / "full")], env)
    assert full.wait(timeout=600) == 0, full.stderr.read()

    out = tmp_path / "killed"
    proc = _run([str(case), "--out", str(out)], env)
    ckpt = out / "checkpoint.h5"
    deadline = time.time() + 300
    window = -1
    while time.time() < deadline and proc.poll() is None:
        if ckpt.is_file():
            try:
                with h5py.File(ckpt, "r") as f:
                    window = int(f.attrs["window"])
            except OSError:
                window = -1   # being replaced right now
            if window >= 2:
                break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run finished before it could be killed"
    assert window >= 2 and not (out / "results.h5").exists()
    resumed = _run([str(case), "--out", str(out), "--resume"], env)
    assert resumed.wait(timeout=600) == 0, resumed.stderr.read()
    assert not ckpt.exists()

    a = json.loads((tmp_path / "full" / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    assert a["resumed_from_window"] is None and b["resumed_from_window"] >= 2
    drop = {"seconds", "timings", "out_dir", "flow_cached", "resumed_from_window"}
    assert {k: v for k, v in a.items() if k not in drop} == {k: v for k, v in b.items() if k not in drop}
    with h5py.File(tmp_path / "full" / "results.h5") as f, h5py.File(out / "results.h5") as g:
        for name in ("particles/fate_pos", "particles/status", "particles/weight", "events/time",
                     "events/vn", "deposition/volume"):
            assert np.array_equal(f[name][:], g[name][:], equal_nan=True), name


def test_a_checkpoint_of_another_state_layout_is_not_resumed(tmp_path):
    """A checkpoint written by a version whose particle state or event log differs (e.g.
    before ``ParticleSet.ghost``) carries another layout hash in its key: it is not loaded."""
    from tinycase import tiny
    from valvedep.cases.checkpoint import Checkpointer, state_layout
    case = tiny()
    ck = Checkpointer(tmp_path, case, 0.0)
    ck.callback(0, 0)({"window": 3, "injected": 10, "stats": {}, "weight": np.ones(3)})
    assert ck.stored_pass() == (0, 0) and ck.load(0, 0)["window"] == 3
    with h5py.File(tmp_path / "checkpoint.h5", "r+") as f:
        f.attrs["key"] = f.attrs["key"].replace(state_layout(), "00000000")
    assert ck.stored_pass() is None and ck.load(0, 0) is None
