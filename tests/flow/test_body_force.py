"""An element-wise body force drives the clearance flow like a pressure gradient."""

import numpy as np
import pytest

from valvedep import InputError
from valvedep.flow.fuel import Fluid
from valvedep.flow.solver import PressureDrive, solve
from valvedep.geometry.scenes import plain_land


def test_axial_force_on_the_land_adds_its_poiseuille_flow():
    """f on the land elements only adds Q = w h³ f / (12 μ) (lubrication), and the response is
    linear (Stokes): the increment does not depend on the pressure drive."""
    h, L, mu = 3e-6, 1e-3, 5e-4
    d = plain_land(gap=h, land_length=L)
    fl = Fluid(rho=719.0, mu=mu)
    cx = d.vertices[d.triangles].mean(axis=1)[:, 0]
    fe = np.zeros((d.n_elements, 2))
    fe[(cx > 0) & (cx < L), 0] = 1e8
    q = {}
    for dp in (0.0, 1e5):
        base = solve(d, fl, PressureDrive(dp), navier_stokes=False).leakage_flow_rate()
        forced = solve(d, fl, PressureDrive(dp), navier_stokes=False, body_force=fe).leakage_flow_rate()
        q[dp] = forced - base
    expected = d.width * h**3 * 1e8 / (12 * mu)
    assert q[0.0] == pytest.approx(expected, rel=0.01)
    assert q[1e5] == pytest.approx(q[0.0], rel=1e-8)


def test_bad_body_force_shape():
    d = plain_land()
    with pytest.raises(InputError, match="body_force"):
        solve(d, Fluid(rho=719.0, mu=5e-4), PressureDrive(1e5), navier_stokes=False,
              body_force=np.zeros((3, 2)))
