"""The cells' polygons tile the filled region (half disk at fill 0.5).

Tolerances as tests/test_polygon.c: curved edges are chords (nseg per
edge), so the polygon areas sum to pi/2 to about 2e-6 at nseg = 8 (the
issue's 1e-12 would need exact curves: the cells are not polygons), and
each matches `area` to 0.6 / nseg^2 + 2e-4 of its own, or 1e-4 of the mean
cell area for slivers below 1% of it."""
import math

import numpy as np
import pytest

import granseg


@pytest.fixture(scope="module")
def grid():
    return granseg.Simulation().grid   # the default case's grid, 4308 cells


def test_areas_sum_to_half_disk(grid):
    assert math.isclose(grid.area.sum(), math.pi / 2, rel_tol=1e-13)
    a = grid.polygon_areas(8)
    assert np.all(a > 0)                # counter-clockwise
    assert abs(a.sum() - math.pi / 2) < 1e-5 * math.pi / 2
    err = np.abs(a - grid.area)
    mean = grid.area.mean()
    sliver = (grid.area < 0.01 * mean) & (err < 1e-4 * mean)
    rel = np.where(sliver, 0, err / grid.area)
    assert rel.max() < 0.6 / 64 + 2e-4
    # nseg^-2: twice the chords, about a quarter of the error
    rel16 = np.abs(grid.polygon_areas(16) - grid.area) / grid.area
    assert rel16.max() < 0.35 * rel.max()


def test_points_lie_in_their_cells_polygon(grid):
    from matplotlib.path import Path
    sim = grid._sim
    rng = np.random.default_rng(3)
    v, off = grid.polygons(8)
    n = far = 0
    while n < 3000:
        x, z = rng.uniform(-1, 1), rng.uniform(-1, 0)
        i = sim.locate(x, z)
        if i < 0:
            assert x * x + z * z >= 1 - 1e-12
            continue
        n += 1
        poly = v[off[i]:off[i + 1]]
        if not Path(poly).contains_point((x, z)):
            d = np.min(np.hypot(poly[:, 0] - x, poly[:, 1] - z))
            far += d > 2e-3            # near a vertex: a chord's sagitta
    assert far == 0


def test_plot(grid, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    pc = grid.plot(ax, grid.z * 0 + 0.5)
    assert len(pc.get_paths()) == grid.ncells
    fig.savefig(tmp_path / "map.png")
    plt.close(fig)
    with pytest.raises(granseg.ParameterError, match="shape"):
        grid.plot(ax, np.zeros(3))
