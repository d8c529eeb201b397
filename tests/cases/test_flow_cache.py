"""The on-disk flow cache: written atomically through ``replacing``; an unreadable entry is a
cache miss with a one-line notice (never a traceback) and is rewritten."""

from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from valvedep.cases import results
from valvedep.cases.runner import run_case

from tinycase import tiny

CASE = {"numerics": {"particles": 30, "seed": 2}}


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VALVEDEP_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _entries(cache: Path) -> list[Path]:
    return sorted(cache.glob("flow-*.npz"))


def test_a_cache_entry_is_written_through_replacing(cache, monkeypatch):
    written = []
    real = results.replacing

    @contextmanager
    def spy(path):
        with real(path) as tmp:
            yield tmp
        written.append(Path(path))
    monkeypatch.setattr(results, "replacing", spy)
    s = run_case(tiny(**CASE), write=False)
    assert not s["flow_cached"]
    assert written == _entries(cache) and len(written) == 1
    assert [p.name for p in cache.iterdir()] == [written[0].name]      # no temporary file left


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty", "missing-array"])
def test_an_unreadable_cache_entry_is_a_miss_with_a_notice_and_is_rewritten(cache, capsys,
                                                                             damage):
    first = run_case(tiny(**CASE), write=False)
    [entry] = _entries(cache)
    good = entry.read_bytes()
    with np.load(entry) as data:
        u = data["u"]
    if damage == "garbage":
        entry.write_bytes(b"not a numpy archive\n" * 40)
    elif damage == "truncated":
        entry.write_bytes(good[: len(good) // 2])
    elif damage == "empty":
        entry.write_bytes(b"")
    else:
        with np.load(entry) as data:
            np.savez(entry, u=data["u"])
    capsys.readouterr()
    again = run_case(tiny(**CASE), write=False)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"valvedep: notice: the flow cache entry {entry} is unreadable (")
    assert err.rstrip().endswith("solving the flow again")
    assert not again["flow_cached"]
    assert again["leakage_m3_per_s"] == pytest.approx(first["leakage_m3_per_s"], rel=1e-12)
    # rewritten: a complete entry that the next run reads, without a notice
    assert _entries(cache) == [entry] and [p.name for p in cache.iterdir()] == [entry.name]
    with np.load(entry) as data:
        assert sorted(data.files) == ["p", "report", "u"]
        # the same flow (the sparse solve may differ in the last bits between two solves)
        np.testing.assert_allclose(data["u"], u, rtol=1e-12, atol=1e-12 * np.abs(u).max())
    third = run_case(tiny(**CASE), write=False)
    assert third["flow_cached"] and capsys.readouterr().err == ""
    assert third["deposited_mass_kg"] == again["deposited_mass_kg"]     # the rewritten flow
