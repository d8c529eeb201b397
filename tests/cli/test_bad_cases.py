"""Every broken case file of tests/bad_cases gives exit code 2, one stderr line naming the
problem (the file's '# expect:' text), and writes nothing."""

from pathlib import Path

import pytest

from valvedep.cli import main

CORPUS = sorted((Path(__file__).parent.parent / "bad_cases").glob("*.toml"))


def test_the_corpus_is_large_enough():
    assert len(CORPUS) >= 40


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.stem)
def test_bad_case_exits_2_with_one_line_and_writes_nothing(path, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("VALVEDEP_CACHE", str(tmp_path / "cache"))
    expect = path.read_text(encoding="utf-8").splitlines()[0].removeprefix("# expect:").strip()
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--quiet"])
    stdout, stderr = capsys.readouterr()
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0], stderr
    assert "Traceback" not in stderr and stdout == ""
    assert not out.exists() or not any(out.iterdir())
    assert not (tmp_path / "cache").exists()          # no flow was solved either
