"""load(DIR) reads what `granseg run` wrote into the same objects."""
import math

import numpy as np
import pytest

import granseg
from granseg import files


def test_load_round_trips(default_run):
    r = granseg.load(default_run)
    assert r.complete and r.params["lambda"] == 1 and r.params["pe"] == 5
    assert r.id["Id"][-1] == r.final["Id"] or "%.10g" % r.final["Id"] == "%.10g" % r.id["Id"][-1]
    sim = r.simulation()
    g = r.grid
    assert g.ncells == sim.ncells
    if files.h5py is None:
        assert "h5py" in r.fields_note
        pytest.skip(r.fields_note)
    # the file's grid is the library's grid
    assert np.array_equal(g.area, sim.grid.area) and np.array_equal(g.x, sim.grid.x)
    assert np.array_equal(g.band, sim.grid.band) and np.array_equal(g.layer, sim.grid.layer)
    # each snapshot is the field of the same run made again in Python
    for rot, c in zip(r.rotation, r.snapshots):
        sim.run_to(rot * granseg.TWO_PI)
        assert np.array_equal(sim.c, c), rot
    assert "%.10g" % sim.id == "%.10g" % r.final["Id"]


def test_load_refuses_non_run(tmp_path):
    with pytest.raises(granseg.FileError, match="run.json"):
        granseg.load(str(tmp_path))


def test_fields_h5_describes_itself(default_run):
    h5py = pytest.importorskip("h5py")
    with h5py.File(default_run + "/fields.h5", "r") as f:
        assert f.attrs["format_version"] == 2 and "description" in f.attrs
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        assert {"grid/polygon/x", "grid/polygon/offsets", "snapshots/t"} <= set(names)
        for n in names:
            a = f[n].attrs
            assert "units" in a and "description" in a and len(a["description"]) > 5, n
        t, rot = f["snapshots/t"][:], f["snapshots/rotation"][:]
        assert np.allclose(t, rot * granseg.TWO_PI, rtol=1e-15)
    r = granseg.load(default_run)
    sim = r.simulation()
    v, off = r.grid.polygons()          # the file's
    v8, off8 = sim.grid.polygons(8)     # the library's, nseg = 8 as written
    assert np.array_equal(off, off8) and np.array_equal(v, v8)


def test_old_fields_h5_still_reads(default_run, tmp_path, cli):
    """A version-1 fields.h5 (no polygons, units, /snapshots/t or
    format_version) is drawn by `granseg plot` and loaded, with the grid
    rebuilt from the parameters."""
    h5py = pytest.importorskip("h5py")
    import shutil
    d = tmp_path / "old"
    shutil.copytree(default_run, d)
    with h5py.File(d / "fields.h5", "a") as f:
        del f["grid/polygon"], f["snapshots/t"]
        del f.attrs["format_version"], f.attrs["description"]
        f.visititems(lambda n, o: [o.attrs.__delitem__(k) for k in list(o.attrs)])
    cli("plot", d, "--quiet")
    assert (d / "map-r8.png").exists()
    r = granseg.load(str(d))
    assert r.grid.ncells == 4308 and r.grid._sim is not None   # rebuilt
    assert abs(r.grid.polygon_areas().sum() - math.pi / 2) < 1e-5


def test_load_species_run(cli, tmp_path):
    """`run --sizes`: every species and the mean diameter per snapshot, on the
    streamline grid of the file (sum 1 in every cell, masses kept)."""
    pytest.importorskip("h5py")
    d = str(tmp_path / "ms")
    cli("run", "--sizes", "1,1.5,2", "--fractions", "0.3,0.3,0.4", "--rotations", "0.5",
        "--snapshots", "0.25", "--no-figures", "--quiet", "--out", d)
    r = granseg.load(d)
    assert r.solver == "species" and len(r.species) == 3 and r.snapshots is None
    assert np.allclose(r.rotation, [0.25, 0.5], atol=1e-12)
    a = r.grid.area
    assert r.species[0].shape == (2, a.size) and r.dbar.shape == (2, a.size)
    assert np.abs(sum(r.species) - 1).max() < 1e-12
    assert np.allclose(r.dbar, sum(s * c for s, c in zip(r.sizes, r.species)), rtol=0, atol=1e-12)
    for c, f in zip(r.species, r.fractions):
        assert abs((a * c[-1]).sum() / a.sum() - f) < 1e-12


def test_load_drum_run(cli, tmp_path):
    """`run --shape square`: drum-frame cells, each snapshot's angle, and the
    lab picture by turning the cells by it."""
    pytest.importorskip("h5py")
    d = str(tmp_path / "sq")
    cli("run", "--shape", "square", "--grid", "16", "--rotations", "0.5", "--snapshots",
        "0.125", "--no-figures", "--quiet", "--out", d)
    r = granseg.load(d)
    assert r.solver == "drum" and r.drum["shape"] == "square"
    a = r.drum["area"]
    assert abs(a.sum() - 2) < 1e-12 and r.snapshots.shape == (2, a.size)
    assert np.allclose(r.angle, [math.pi / 4, math.pi], atol=1e-3)
    x, z = r.lab_cells(0)
    # at 45 degrees the square's corners point down and up: |x| + |z| <= 1
    assert np.all(np.abs(x) + np.abs(z) <= 1 + 1e-12)
    m = (a * r.snapshots).sum(axis=1)
    assert abs(m[-1] / m[0] - 1) < 1e-12
    with pytest.raises(granseg.Error, match="no streamline grid"):
        r.grid


def test_simulation_keeps_advection(cli, tmp_path):
    """Run.simulation() rebuilds a run made with --advection 2 at order 2
    (was: order 1, another Id)."""
    d = tmp_path / "a2"
    cli("run", "--advection", "2", "--rotations", "1", "--no-figures", "--no-error-estimate",
        "--quiet", "--out", d)
    r = granseg.load(str(d))
    s = r.simulation()
    assert s.params["advection"] == 2
    s.run_rotations(1)
    assert "%.12g" % s.id == "%.12g" % r.final["Id"]
