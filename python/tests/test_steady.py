"""Simulation.steady(): the same steady state and error bar as `granseg steady`,
and a fixed point of the time stepping."""
import json
import os

import numpy as np
import pytest

import granseg

RES = dict(cells=20, columns=32, steps_per_rotation=100)


def test_steady_matches_cli(cli, tmp_path):
    d = tmp_path / "s"
    cli("steady", "--lambda", 2, "--pe", 5, "--cells", 20, "--columns", 32,
        "--steps-per-rotation", 100, "--no-figures", "--quiet", "--out", d)
    js = json.load(open(os.path.join(d, "run.json")))
    sim = granseg.Simulation(lambda_=2, pe=5, **RES)
    info = sim.steady()
    assert not info["fallback"] and info["residual"] < 1e-11
    assert sim.id == js["final"]["Id"]
    err = sim.steady_error()
    assert err.err == js["final"]["Id_err"]
    assert err.id_space_half == js["final"]["error_estimate"]["Id_space_half"]
    rx = sim.relaxation()
    assert abs(rx["efold_rotations"] - js["steady"]["slowest_mode"]["efold_rotations"]) < 1e-9
    # a fixed point: one more time step leaves it
    c = sim.c.copy()
    sim.step()
    assert np.max(np.abs(sim.c - c)) < 1e-11


def test_steady_keeps_mass():
    sim = granseg.Simulation(lambda_=1, pe=5, fill=0.7, mean=1 / 3, **RES)
    sim.steady()
    assert abs(sim.mass_rel_err) < 1e-12


def test_auto_steady_is_the_cli_steady_resolution(cli, tmp_path):
    """auto="steady" chooses what `granseg steady` chooses: under the focus
    (Lambda Pe > 20) 40 bands and 64 columns whatever Pe; the time stepping's
    choice (auto=True) takes its base from Pe there."""
    d = tmp_path / "s"
    cli("steady", "--lambda", 0.1, "--pe", 1000, "--no-error-estimate", "--no-relaxation",
        "--no-figures", "--quiet", "--out", d)
    res = json.load(open(os.path.join(d, "run.json")))["parameters"]
    st = granseg.make_params(lambda_=0.1, pe=1000, auto="steady")
    tr = granseg.make_params(lambda_=0.1, pe=1000)
    assert (st.cells, st.columns, st.focus_cells) == (res["cells"], res["columns"],
                                                      res["focus_cells"])
    assert (st.cells, st.columns) == (40, 64) and st.focus_cells > 0
    assert (tr.cells, tr.columns) == (160, 256) and tr.focus_cells > 0
    with pytest.raises(granseg.ParameterError, match="auto"):
        granseg.make_params(auto="fast")


def test_refine_is_the_cli_refine(cli, tmp_path):
    """refine=K multiplies the chosen counts as `--refine K` does (the focus
    in its place); a count given stays; K outside 1 .. 16 is refused."""
    d = tmp_path / "r"
    cli("steady", "--lambda", 10, "--pe", 10, "--refine", 2, "--no-error-estimate",
        "--no-relaxation", "--no-figures", "--quiet", "--out", d)
    res = json.load(open(os.path.join(d, "run.json")))["parameters"]
    names = ("cells", "focus_cells", "columns", "steps_per_rotation", "max_substeps")
    r = granseg.make_params(lambda_=10, pe=10, auto="steady", refine=2)
    a = granseg.make_params(lambda_=10, pe=10, auto="steady")
    assert tuple(getattr(r, k) for k in names) == tuple(res[k] for k in names)
    assert tuple(getattr(r, k) for k in names) == tuple(2 * getattr(a, k) for k in names)
    assert (r.focus_x, r.focus_width) == (a.focus_x, a.focus_width)
    g = granseg.make_params(lambda_=10, pe=10, refine=3, cells=50)
    assert (g.cells, g.columns) == (50, 3 * granseg.make_params(lambda_=10, pe=10).columns)
    for bad in (0, 17, 2.5, True):
        with pytest.raises(granseg.ParameterError, match="refine"):
            granseg.make_params(refine=bad)
    with pytest.raises(granseg.ParameterError, match="auto"):
        granseg.make_params(refine=2, auto=False)
