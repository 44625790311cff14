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
