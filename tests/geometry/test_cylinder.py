import numpy as np

from valvedep.geometry.cylinder import CENTRE, RADIUS, cylinder_channel


def test_cylinder_mesh_curved_and_tagged():
    d = cylinder_channel(8)
    m = d.mesh
    D = m.dofs.get_facet_dofs(d.boundaries["cylinder"]).flatten()
    r = np.hypot(m.doflocs[0, D] - CENTRE[0], m.doflocs[1, D] - CENTRE[1])
    assert np.allclose(r, RADIUS, rtol=1e-14)          # P2 midpoints on the circle
    assert np.allclose(d.vertices[d.info["front"]], [0.15, 0.2])
    assert np.allclose(d.vertices[d.info["back"]], [0.25, 0.2])
    assert {"inlet", "outlet", "wall", "cylinder"} <= set(d.boundaries)
