"""The Python run is the library's run: the CLI's numbers to every printed digit."""
import math

import numpy as np

import granseg


def test_default_case_reproduces_cli_id(default_run):
    ref = granseg.read_csv(default_run + "/id.csv")
    sim = granseg.Simulation()          # the CLI's default case and resolution
    assert sim.params == granseg.load(default_run).simulation().params
    every = 10                          # --output-every 0.05 of 200 steps
    m = sim.params["steps_per_rotation"]
    assert round(0.05 * m) == every
    rows = [sim.diag()]
    while sim.steps < 8 * m:
        sim.step(every)
        rows.append(sim.diag())
    assert len(rows) == len(ref)
    for d, r in zip(rows, ref):        # id.csv prints %.10g (mass: %.6e)
        for name, fmt in (("Id", "%.10g"), ("t", "%.10g"), ("c_min", "%.10g"),
                          ("c_max", "%.10g"), ("mass_rel_err", "%.6e")):
            got = fmt % getattr(d, {"Id": "id"}.get(name, name))
            assert got == fmt % r[name], (name, d.t, got, r[name])
    final = granseg.load(default_run).final
    assert "%.10g" % sim.id == "%.10g" % final["Id"] == "0.2987837426"
    # the error bar of the CLI's id.csv (%.3e): the same companion runs
    assert "%.3e" % sim.id_error().err == "%.3e" % ref["Id_err"][-1]


def test_run_and_simulation_api():
    s = granseg.run(lambda_=1, pe=5, eps=0.1, rotations=0.5, cells=10, columns=16,
                    steps_per_rotation=40)
    assert s.steps == 20 and math.isclose(s.rotation, 0.5)
    c = s.c
    assert c.shape == (s.ncells,) and c.dtype == np.float64
    c[:] = 0                            # a copy: the simulation is untouched
    assert s.c.max() > 0
    d = s.diag()
    assert 0 < d.id < 1 and abs(d.mass_rel_err) < 1e-12 and d.c_min <= d.c_max
    # any initial condition: the small grains below z = -0.5
    g = s.grid
    c0 = np.where(g.z < -0.5, 1.0, 0.0)
    s.set_c(c0)
    assert s.t == 0 and np.array_equal(s.c, c0)
    # that field's mean is the mixture's now: Id measured against it
    m = np.sum(g.area * c0) / np.sum(g.area)
    idc = np.sum(g.area * (c0 - m) ** 2) / (np.sum(g.area) * m * (1 - m))
    assert abs(s.params["mean"] - m) < 1e-15 and abs(s.id - idc) < 1e-12 * idc
    s.run_to(granseg.TWO_PI / 4)
    mass = np.sum(g.area * s.c)
    assert abs(mass - np.sum(g.area * c0)) < 1e-12 * mass
    assert s.locate(0, -0.5) >= 0 and s.locate(0, 0.5) == -1


def test_free_on_gc():
    import gc
    import weakref
    s = granseg.Simulation(cells=10, columns=16, steps_per_rotation=40)
    fin = s._fin
    r = weakref.ref(s)
    del s
    gc.collect()
    assert r() is None and not fin.alive   # gs_sim_free has run
    s = granseg.Simulation(cells=10, columns=16, steps_per_rotation=40)
    s.close()
    try:
        s.id
    except granseg.Error as e:
        assert "closed" in str(e)
    else:
        raise AssertionError("a closed simulation answered")


def test_params_matches_cli(cli):
    d = granseg.params(ds="1mm", dl="3mm", omega=0.4, radius="140mm", delta0="21.98mm")
    out = cli("params", "--ds", "1mm", "--dl", "3mm", "--omega", "0.4", "--radius", "140mm",
              "--delta0", "21.98mm", "--json").stdout
    import json
    j = json.loads(out)
    flat = {}

    def walk(o):
        for k, v in o.items():
            if isinstance(v, dict):
                walk(v)
            else:
                flat[k] = v
    walk(j)
    for mine, theirs in ((d.eps, "eps"), (d.Lambda, "Lambda"), (d.Pe, "Pe"),
                         (d.Fr, "Fr"), (d.D, "D"), (d.S, "S"), (d.gamma_dot, "gamma_dot")):
        assert theirs in flat, (theirs, sorted(flat))
        assert math.isclose(mine, flat[theirs], rel_tol=1e-12), (theirs, mine, flat[theirs])
    assert d.warnings == []
    assert math.isclose(d.eps, 0.157) and d.lambda_pe == flat["LambdaPe"]
    w = granseg.params(ds=1e-3, dl=1.2e-3, omega="4 rpm", radius=0.14, delta0=0.02198)
    assert any("dl/ds" in t for t in w.warnings)
