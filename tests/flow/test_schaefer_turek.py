"""DFG 2D-1: the coarse levels run by default, the finest levels behind `slow`."""

import pytest

from valvedep.cases.verification.flow import ST_DEFAULT_LEVELS, schaefer_turek_level


def test_coarse_levels_approach_reference():
    coarse = schaefer_turek_level(8)
    fine = schaefer_turek_level(16)
    assert coarse["cd_rel_error"] <= 1e-3
    assert fine["cd_rel_error"] <= 1e-4
    assert fine["cl_rel_error"] <= 1e-2
    assert fine["dp_rel_error"] <= 1e-2
    assert fine["dp_rel_error"] < coarse["dp_rel_error"]
    assert fine["cl_rel_error"] < coarse["cl_rel_error"]


@pytest.mark.slow
def test_finest_default_level_meets_targets():
    r = schaefer_turek_level(ST_DEFAULT_LEVELS[-1])
    assert r["cd_rel_error"] <= 1e-3
    assert r["dp_rel_error"] <= 1e-3
    assert r["cl_rel_error"] <= 2e-2
