"""DrumSimulation / run(shape=...): the library's non-circular drum (gs_drum)
from Python, against the CLI's `granseg run --shape` and the model's
invariants."""
import json
import math

import numpy as np
import pytest

import granseg


def test_square_matches_cli_and_keeps_mass(cli, tmp_path):
    d = str(tmp_path / "sq")
    cli("run", "--shape", "square", "--lambda", "1", "--pe", "5", "--grid", "20",
        "--rotations", "1.5", "--no-figures", "--quiet", "--out", d)
    js = json.load(open(d + "/run.json"))
    sim = granseg.run(lambda_=1, pe=5, rotations=1.5, shape="square", grid=20)
    assert isinstance(sim, granseg.DrumSimulation)
    assert sim.ncells == js["resolution"]["cells"]
    assert sim.steps_per_rotation == js["resolution"]["steps_per_rotation"]
    # the same library, the same steps: the CLI's Id exactly (run.json: %.17g)
    assert sim.id == js["result"]["Id"] and sim.id > 0
    a, c = sim.area, sim.c
    assert abs(a.sum() - 2) < 1e-12 and abs(sim.drum_area - 2) < 1e-12
    m = (a * c).sum()
    assert abs(m / sim.mass0 - 1) < 1e-12 and abs(sim.mass0 - 0.5 * 2) < 1e-12
    assert abs(sim.diag().mass_rel_err) < 1e-12
    assert 0 <= c.min() <= c.max() <= 1
    # Id from the cells' field (eq. 5.1 over the whole drum): at most the
    # run's, which the layer-fitted method takes over its finer pieces (the
    # cells' field is their area-weighted mean, docs/formats.md)
    idf = (a * (c - 0.5) ** 2).sum() / (a.sum() * 0.25)
    assert 0.9 * sim.id < idf <= sim.id * (1 + 1e-9)  # measured 3% below at grid 20


def test_mass_over_rotations_and_uniform_stays_uniform():
    sim = granseg.DrumSimulation("ellipse:1.5", lambda_=0, pe=5, grid=16)
    sim.run_rotations(1)
    assert np.abs(sim.c - 0.5).max() < 1e-12  # no segregation: mixed stays mixed
    sim = granseg.DrumSimulation("polygon:6", lambda_=2, pe=10, grid=16)
    for r in (0.5, 1, 2):
        sim.run_rotations(r)
        assert abs(sim.diag().mass_rel_err) < 1e-12, r
    assert sim.steps == 2 * sim.steps_per_rotation


def test_chord_off_the_axis():
    # a triangle half full and a square at fill 0.3: the drum above the
    # chord is empty (NaN), the material's cells in [0, 1], mass kept
    for shape, fill in (("polygon:3", 0.5), ("square", 0.3)):
        sim = granseg.DrumSimulation(shape, lambda_=1, pe=5, fill=fill, grid=16)
        sim.run_rotations(1)
        c = sim.c
        full = ~np.isnan(c)
        assert 0.2 < full.mean() < 0.8, (shape, full.mean())
        assert np.all((c[full] >= 0) & (c[full] <= 1)) and np.ptp(c[full]) > 0.1
        assert abs(sim.diag().mass_rel_err) < 1e-12 and 0 < sim.id < 1
        # the chord: the material's cells lie below it (their centroids, to a cell)
        h, xl, xr = sim.chord()
        t = sim.t
        z = -math.sin(t) * sim.x + math.cos(t) * sim.y
        assert xl > 0 and xr > 0 and np.all(z[full] < h + 2 / 16) and np.all(z[~full] > h - 2 / 16)
    sq = granseg.DrumSimulation("square", grid=16)
    h, xl, xr = sq.chord(0)
    assert h == 0 and xl == xr and abs(xl - math.sqrt(0.5)) < 1e-14


def test_bad_shapes_and_options():
    with pytest.raises(granseg.ParameterError, match="3 to 4096"):
        granseg.DrumSimulation("polygon:2")
    with pytest.raises(granseg.ParameterError, match="not known"):
        granseg.DrumSimulation("hexagon")
    with pytest.raises(granseg.ParameterError, match="fill"):
        granseg.DrumSimulation("square", fill=0.99)
    with pytest.raises(granseg.ParameterError, match="method"):
        granseg.DrumSimulation("square", fill=0.3, method=0)
    with pytest.raises(TypeError, match="unknown parameter 'cells'"):
        granseg.DrumSimulation("square", cells=40)
    # shape="circle" is the circular solver
    assert isinstance(granseg.run(rotations=0.1, shape="circle", cells=12, columns=24,
                                  steps_per_rotation=60), granseg.Simulation)


def test_lobes_square_match_cli(cli, tmp_path):
    # tests/test_drum_cli.sh's square (eps = 0.2, grid 30, 4 rotations): 4 lobes;
    # the binding gives run.json's lobes exactly (the same library, the same steps)
    d = str(tmp_path / "lob")
    cli("run", "--shape", "square", "--eps", "0.2", "--rotations", "4", "--grid", "30",
        "--no-figures", "--quiet", "--out", d)
    js = json.load(open(d + "/run.json"))["lobes"]
    sim = granseg.run(lambda_=1, pe=5, eps=0.2, rotations=4, shape="square", grid=30)
    lb = sim.lobes()
    assert isinstance(lb, granseg.Lobes)
    assert lb.dominant_mode == 4 == js["dominant_mode"], lb
    assert lb.peak_mode == js["peak_mode"] and lb.strength == js["mode_strength"]
    assert lb.rms == js["rms"] and lb.rms > 0.15
    s = lb.shares
    assert s.shape == (17,) and s[0] == 0 and abs(s.sum() - 1) < 1e-12
    assert s[4] == lb.strength == s.max() and s[4] >= 0.42
    # central symmetry: odd modes all but vanish (measured 1.4e-6 each: the
    # sampling points take cell values, which the point image does not hit exactly)
    assert np.all(s[1::2] < 1e-4) and s[2::2].sum() > 0.999
    # a uniform field has no lobes at all
    u = granseg.DrumSimulation("square", lambda_=0, grid=16)
    assert u.lobes().dominant_mode == 0 and u.lobes().rms < 1e-12


def test_lobes_ellipse_mode_2():
    # docs/method.md s.14: the ellipse B = 2 (same parameters) has mode 2
    sim = granseg.run(lambda_=1, pe=5, eps=0.2, rotations=4, shape="ellipse:2", grid=30)
    lb = sim.lobes()
    assert lb.dominant_mode == 2 and lb.shares[2] > 0.6, lb


def test_shape_from_vertex_file(tmp_path):
    """file:PATH as `granseg run --shape file:PATH`: the square given scaled,
    shifted and clockwise runs as the square; a kite (no central symmetry)
    runs about its centroid; a non-convex one is refused."""
    f = tmp_path / "sq.csv"
    th = [math.pi / 4 - math.pi / 2 * k for k in range(4)]
    f.write_text("# a square\nx,z\n" + "".join(
        "%.17g,%.17g\n" % (0.3 + 2.5 * math.cos(t), -0.2 + 2.5 * math.sin(t)) for t in th))
    a = granseg.DrumSimulation("file:%s" % f, lambda_=2, eps=0.2, grid=16)
    b = granseg.DrumSimulation("square", lambda_=2, eps=0.2, grid=16)
    a.run_to(math.pi / 2)
    b.run_to(math.pi / 2)
    assert a.ncells == b.ncells and np.max(np.abs(a.c - b.c)) < 1e-9 and a.id > 0.01
    k = tmp_path / "kite.csv"
    k.write_text("x,z\n1,0\n0,2\n-1,0\n0,-1\n")
    kite = granseg.DrumSimulation("file:%s" % k, grid=16)
    kite.run_rotations(0.5)
    assert abs(kite.diag().mass_rel_err) < 1e-12 and np.isnan(kite.c).any()
    k.write_text("x,z\n2,0\n0.2,0.2\n-1,1\n-2,0\n-0.2,-0.2\n1,-1\n")
    with pytest.raises(granseg.ParameterError, match="turning the same way"):
        granseg.DrumSimulation("file:%s" % k, grid=16)
    with pytest.raises(granseg.FileError):
        granseg.DrumSimulation("file:%s" % (tmp_path / "none.csv"), grid=16)
