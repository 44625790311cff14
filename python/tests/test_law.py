"""Segregation laws from Python: the same Id as `granseg run --law`, and a
mixture at the law's no-segregation composition stays mixed."""
import json
import os

import granseg
import pytest

RES = dict(cells=20, columns=32, steps_per_rotation=100)


def test_law_matches_cli(cli, tmp_path):
    d = tmp_path / "l"
    cli("run", "--law", "1,-2", "--mean", 0.3, "--rotations", 0.5, "--cells", 20, "--columns",
        32, "--steps-per-rotation", 100, "--no-figures", "--no-error-estimate", "--quiet",
        "--out", d)
    js = json.load(open(os.path.join(d, "run.json")))
    assert js["parameters"]["law1"] == -2
    sim = granseg.run(mean=0.3, rotations=0.5, law=[1, -2], **RES)
    assert sim.id == js["final"]["Id"]
    assert granseg.load(str(d)).simulation().params["law1"] == -2


def test_no_segregation_composition():
    sim = granseg.run(mean=0.5, rotations=1, law=[1, -2], **RES)
    assert abs(sim.id) < 1e-20


def test_bad_law():
    with pytest.raises(granseg.ParameterError, match="law"):
        granseg.Simulation(law=[1, 2, 3, 4, 5])
    with pytest.raises(granseg.ParameterError, match="law\\[0\\]"):
        granseg.Simulation(law=[5e3])
