"""Bad input raises granseg.Error subclasses with the library's message and
never crashes Python (the wrapper's argument checking fuzzed)."""
import math
import random

import numpy as np
import pytest

import granseg


def test_bad_parameter_raises_with_library_message():
    with pytest.raises(granseg.ParameterError) as e:
        granseg.Simulation(pe=-1)
    # gs_params_check's message: the field, the value, the accepted range
    assert str(e.value) == "pe = -1 is out of range: accepted 1e-6 <= pe <= 1e6"
    assert e.value.status == 1 and isinstance(e.value, ValueError)
    with pytest.raises(granseg.ParameterError, match=r"eps = 0.7 is out of range"):
        granseg.run(eps=0.7)
    with pytest.raises(granseg.ParameterError, match="cells"):
        granseg.Simulation(cells=0)
    with pytest.raises(granseg.ParameterError, match="ds"):
        granseg.params(ds="-1mm", dl="3mm", omega=0.4, radius="140mm", delta0="21.98mm")
    with pytest.raises(granseg.ParameterError, match="unknown unit"):
        granseg.params(ds="1furlong", dl="3mm", omega=0.4, radius="140mm", delta0="21.98mm")
    with pytest.raises(TypeError, match="unknown parameter"):
        granseg.Simulation(cels=10)


def test_bad_field_and_time():
    s = granseg.Simulation(cells=10, columns=16, steps_per_rotation=40)
    with pytest.raises(granseg.ParameterError, match=r"c\[3\] = nan"):
        c = np.full(s.ncells, 0.5)
        c[3] = math.nan
        s.set_c(c)
    with pytest.raises(granseg.ParameterError, match="shape"):
        s.set_c(np.zeros(s.ncells + 1))
    for t in (-1, math.nan, math.inf, 1e300):
        with pytest.raises(granseg.ParameterError):
            s.run_to(t)
    with pytest.raises(granseg.ParameterError):
        s.grid.polygons(0)
    with pytest.raises(granseg.ParameterError):
        s.grid.polygons(65)


JUNK = [0, -1, 1, 0.5, 2**31, -2**31 - 1, 2**63, 1e308, -1e-300, math.nan, math.inf,
        -math.inf, 1e-7, 3, 1000, "1", None, [], True, 1.5]


def test_fuzz_arguments():
    """Random values for every parameter: an Error or a TypeError, or a
    simulation that runs; never a crash."""
    rng = random.Random(13)
    names = ["lambda_", "pe", "eps", "mean", "fill", "cells", "columns",
             "steps_per_rotation", "bed_cells_per_step", "quad_nodes", "max_substeps",
             "threads", "focus_cells", "focus_x", "focus_width"]
    ran = 0
    for _ in range(300):
        kw = {"cells": 8, "columns": 8, "steps_per_rotation": 20}
        for n in rng.sample(names, rng.randint(1, 3)):
            kw[n] = rng.choice(JUNK)
        try:
            s = granseg.Simulation(**kw)
        except (granseg.Error, TypeError):
            continue
        if s.ncells > 20000:          # a legal but large grid: enough
            continue
        s.step()
        assert math.isfinite(s.id)
        ran += 1
    assert ran > 0


def test_fuzz_methods():
    """Junk for every method's arguments: an Error or TypeError, never a crash."""
    s = granseg.Simulation(cells=8, columns=8, steps_per_rotation=20)
    n = s.ncells
    fields = [np.full(n, 0.5), np.full(n, -0.1), np.full(n + 1, 0.5), np.zeros((n, 2)),
              np.array([]), "c", None, [0.5] * n, np.full(n, math.inf), np.full(n, 1 + 1e-16)]
    for c in fields:
        try:
            s.set_c(c)
        except (granseg.Error, TypeError, ValueError):
            pass
    # (a legal large time or step count would just run for long: left out)
    small = [v for v in JUNK if not (isinstance(v, (int, float)) and not isinstance(v, bool)
                                     and 50 < v < 1e17)]
    for v in small:
        for call in (lambda: s.run_to(v), lambda: s.step(v), lambda: s.locate(v, v),
                     lambda: s.grid.polygons(v), lambda: s.grid.polygon(0, v)):
            try:
                call()
            except (granseg.Error, TypeError, ValueError):
                pass
    assert 0 <= s.id < 1


def test_audit_refusals():
    """Values the wrapper used to pass on to a bare "invalid argument", a
    silent no-op or a ctypes error now raise with the value and the range."""
    s = granseg.Simulation(1, 5, cells=8, columns=16, steps_per_rotation=40)
    for v in (-1, math.nan, 2e6):
        with pytest.raises(granseg.ParameterError, match="max_rotations = .* accepted 0 .. 1e6"):
            s.steady(v)
    with pytest.raises(granseg.Error, match="call steady"):
        s.steady_error()
    with pytest.raises(granseg.Error, match="call steady"):
        s.relaxation()
    for n in (0, 65, -1):
        with pytest.raises(granseg.ParameterError, match="nseg = %d is out of range" % n):
            s.grid.polygons(n)
    s.close()
    assert repr(s).endswith("t=nan, closed)")
    with pytest.raises(granseg.ParameterError, match="advection = 2"):
        granseg.Simulation(1, 5, cells=8, columns=16, steps_per_rotation=40,
                           advection=2).steady()
    with pytest.raises(granseg.ParameterError, match="streamline solver"):
        granseg.DrumSimulation("circle")
    with pytest.raises(granseg.ParameterError, match="a drum's resolution is its own"):
        granseg.run(shape="square", auto=False, grid=10, rotations=0.1)
    d = granseg.DrumSimulation("square", grid=10)
    m = granseg.MultiSimulation([1, 2], [0.5, 0.5], cells=8, columns=16, steps_per_rotation=40)
    for sim in (d, m):
        for t in (1e22, 1e300):
            with pytest.raises(granseg.ParameterError, match="2\\^53 steps"):
                sim.run_to(t)
        assert sim.t == 0
    with pytest.raises(granseg.ParameterError, match="species 1.5"):
        m.c(1.5)
    with pytest.raises(granseg.ParameterError, match="size law only"):
        granseg.MultiSimulation([1, 2], [0.5, 0.5], law=[1, 0.5])


def test_steady_then_stepped():
    """steady_error and relaxation follow steady(); a step or a new field
    ends that."""
    s = granseg.Simulation(1, 5, cells=8, columns=16, steps_per_rotation=40)
    s.steady()
    assert s.steady_error().err > 0 and s.relaxation()["efold_rotations"] > 0
    s.step()
    with pytest.raises(granseg.Error, match="call steady"):
        s.steady_error()


def test_focus_given_stays():
    p = granseg.make_params(10, 10, focus_cells=20, focus_x=0.3, focus_width=0.05)
    assert (p.focus_cells, p.focus_x, p.focus_width) == (20, 0.3, 0.05)
    a = granseg.make_params(10, 10)
    p = granseg.make_params(10, 10, focus_x=0.7)
    assert p.focus_cells == a.focus_cells and p.focus_x == 0.7 and p.focus_width == a.focus_width
    assert granseg.make_params(10, 10, refine=np.int64(2)).cells == 2 * a.cells
