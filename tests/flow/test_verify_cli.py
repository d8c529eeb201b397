"""`valvedep verify NAME --json`: table on stdout, one JSON object on the last line."""

import json

import pytest

from valvedep.cli import main
from valvedep.cases.verification import REGISTRY


@pytest.mark.parametrize("name", ["poiseuille", "couette-poiseuille"])
def test_verify_json_last_line(name, capsys):
    assert main(["verify", name, "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    data = json.loads(out[-1])
    assert data["max_rel_error"] <= 1e-10
    if name == "poiseuille":
        assert data["flow_rate_rel_error"] <= 1e-10


def test_flow_verifications_registered():
    for name in ("poiseuille", "couette-poiseuille", "convergence", "schaefer-turek",
                 "leakage"):
        assert name in REGISTRY


@pytest.mark.slow
def test_verify_schaefer_turek_cli(capsys):
    assert main(["verify", "schaefer-turek", "--json"]) == 0
    data = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    finest = data["levels"][-1]
    for key in ("dofs", "seconds", "cd", "cl", "dp", "cd_rel_error", "cl_rel_error",
                "dp_rel_error"):
        assert key in finest
    assert finest["cd_rel_error"] <= 1e-3 and finest["dp_rel_error"] <= 1e-3
    assert finest["cl_rel_error"] <= 2e-2


@pytest.mark.slow
def test_verify_convergence_and_leakage_cli(capsys):
    assert main(["verify", "convergence", "--json"]) == 0
    data = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert data["rate_velocity_L2"] == pytest.approx(3, abs=0.2)
    assert data["rate_velocity_H1"] == pytest.approx(2, abs=0.2)
    assert data["rate_pressure_L2"] == pytest.approx(2, abs=0.25)
    assert main(["verify", "leakage", "--json"]) == 0
    data = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert data["error_falls_with_L_over_h"] is True
