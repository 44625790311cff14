"""granseg.sweep matches `granseg sweep` (summary.csv) on a 4-case grid, with
another law (--law) and with N species (--sizes --fractions); bad law and
species arguments are refused before any case runs."""
import math

import numpy as np
import pytest

import granseg


def _same(got, ref, extra=()):
    cols = granseg.SUMMARY_COLUMNS + tuple(extra)
    assert got.dtype.names == cols == ref.dtype.names
    assert len(got) == len(ref)
    fmt = {"mass_rel_err": "%.6e", "Id_err": "%.3e"}
    for a, b in zip(got, ref):
        for n in cols:
            if n == "wall_s":
                continue
            if n in ("status", "reason", "shape"):
                assert a[n] == b[n], n
            elif math.isnan(b[n]):
                assert math.isnan(a[n]), n
            else:
                f = fmt.get(n, "%.10g")
                assert f % a[n] == f % b[n], (n, a[n], b[n])


RES = ["--cells", "16", "--columns", "32", "--steps-per-rotation", "80"]
RES_KW = dict(cells=16, columns=32, steps_per_rotation=80)


def test_sweep_law_matches_cli(cli, tmp_path):
    # g = 2c - 1 in the size-density law (A = 1, B = -2): c* = 1/2, opposite
    # directions at mean 0.3 and 0.7
    ids = []
    for m in (0.3, 0.7):
        out = tmp_path / str(m)
        cli("sweep", "--lambda", "2", "--pe", "5", "--mean", m, "--law", "size-density:1,-2",
            "--max-rotations", "8", "--threads", "1", "--quiet", "--no-progress", "--out",
            out, *RES)
        ref = granseg.read_csv(str(out / "summary.csv"))
        got = granseg.sweep([{"lambda": 2, "pe": 5, "mean": m}], max_rotations=8,
                            law=("size-density", 1, -2), **RES_KW)
        _same(got, ref)
        ids.append(got["Id_steady"][0])
    # the mirror images segregate alike; the size law's Id differs
    size = granseg.sweep([{"lambda": 2, "pe": 5, "mean": 0.3}], max_rotations=8, **RES_KW)
    assert ids[0] > 0.01 and abs(ids[0] - ids[1]) < 1e-9 and abs(size["Id_steady"][0] - ids[0]) > 0.01


def test_sweep_species_matches_cli(cli, tmp_path):
    cli("sweep", "--lambda", "1", "--pe", "2,8", "--sizes", "1,1.5,2", "--fractions",
        "0.2,0.3,0.5", "--max-rotations", "8", "--threads", "1", "--quiet",
        "--no-progress", "--out", tmp_path, *RES)
    ref = granseg.read_csv(str(tmp_path / "summary.csv"))
    got = granseg.sweep([(1, 2), (1, 8)], max_rotations=8, sizes=[1, 1.5, 2],
                        fractions=[0.2, 0.3, 0.5], **RES_KW)
    _same(got, ref)
    assert np.all(np.isnan(got["c_max"])) and np.all(np.isnan(got["Id_err"]))
    assert np.all(got["Id_steady"] > 0.01) and np.all(np.abs(got["mass_rel_err"]) < 1e-12)


def test_sweep_refuses():
    bad = [dict(law="nonsense"),
           dict(law=("size-density", 1, 2000)),
           dict(sizes=[1, 2]),
           dict(sizes=[1, 2], fractions=[0.5, 0.6]),
           dict(sizes=[1, 2], fractions=[0.5, 0.5], law="density")]
    for kw in bad:
        with pytest.raises(granseg.ParameterError):
            granseg.sweep([(1, 5)], **kw)
    with pytest.raises(granseg.ParameterError, match="mean"):
        granseg.sweep([{"lambda": 1, "pe": 5, "mean": 0.3}], sizes=[1, 2], fractions=[0.5, 0.5])
    phys = dict(ds=1e-3, dl=2e-3, radius=0.14, omega=1.0, delta0=0.014)
    with pytest.raises(granseg.ParameterError, match="physical"):
        granseg.sweep([phys], law="density")


def test_sweep_matches_cli(cli, tmp_path):
    res = ["--cells", "16", "--columns", "32", "--steps-per-rotation", "80"]
    cli("sweep", "--lambda", "0.5,2", "--pe", "2,8", "--max-rotations", "12",
        "--threads", "1", "--quiet", "--no-progress", "--out", tmp_path, *res)
    ref = granseg.read_csv(str(tmp_path / "summary.csv"))
    cases = [{"lambda": l, "pe": p} for l in (0.5, 2) for p in (2, 8)]   # Pe fastest
    got = granseg.sweep(cases, processes=2, max_rotations=12, cells=16, columns=32,
                        steps_per_rotation=80)
    assert len(ref) == 4
    _same(got, ref)
    assert set(got["status"]) <= {"ok", "not_steady"}


def test_sweep_shapes_match_cli(cli, tmp_path):
    # a case file with a shape column (an empty field: --shape) against
    # granseg.sweep with per-case shapes and shape= for the rest
    f = tmp_path / "cases.csv"
    f.write_text("lambda,pe,eps,shape\n1,5,0.2,square\n1,5,0.2,\n2,10,0.2,ellipse:2\n"
                 "1,5,0.1,circle\n")
    drum = ["--grid", "16", "--max-rotations", "6", "--min-rotations", "2"]
    cli("sweep", "--cases", f, "--shape", "polygon:6", "--threads", "1", "--quiet",
        "--no-progress", "--out", tmp_path / "o", *(RES + drum))
    ref = granseg.read_csv(str(tmp_path / "o" / "summary.csv"))
    cases = [dict(lambda_=1, pe=5, eps=0.2, shape="square"), dict(lambda_=1, pe=5, eps=0.2),
             dict(lambda_=2, pe=10, eps=0.2, shape="ellipse:2"),
             dict(lambda_=1, pe=5, eps=0.1, shape="circle")]
    got = granseg.sweep(cases, shape="polygon:6", grid=16, max_rotations=6, min_rotations=2,
                        **RES_KW)
    _same(got, ref, extra=("shape",))
    assert list(got["shape"]) == ["square", "polygon:6", "ellipse:2", "circle"]
    assert np.all(np.isnan(got["Id_err"][:3])) and got["Id_err"][3] > 0  # drums: no Id_err
    assert np.all(got["Id_steady"] > 0.005)
    # the square's Id is DrumSimulation's after the same rotations
    sim = granseg.DrumSimulation("square", lambda_=1, pe=5, eps=0.2, grid=16)
    sim.run_rotations(got["rotations"][0])
    assert sim.id == got["Id_steady"][0]
    # a sweep of circles keeps its columns; shape="circle" is the circle
    c = granseg.sweep([(1, 5)], shape="circle", max_rotations=4, error_estimate=False, **RES_KW)
    assert c.dtype.names == granseg.SUMMARY_COLUMNS


def test_sweep_bad_shapes_refused():
    with pytest.raises(granseg.ParameterError, match="'hexagon' is not known"):
        granseg.sweep([(1, 5)], shape="hexagon")
    with pytest.raises(granseg.ParameterError, match="case 1: shape polygon:2: .*3 to 4096"):
        granseg.sweep([(1, 5), dict(lambda_=1, pe=5, shape="polygon:2")])
    with pytest.raises(granseg.ParameterError, match="size law"):
        granseg.sweep([(1, 5)], shape="square", law="density")
    with pytest.raises(granseg.ParameterError, match="size law"):
        granseg.sweep([(1, 5)], shape="square", sizes=[1, 2], fractions=[0.5, 0.5])
    with pytest.raises(granseg.ParameterError, match="grid = 4"):
        granseg.sweep([(1, 5)], shape="square", grid=4)


def test_sweep_processes_after_openmp():
    """Two worker processes after this process has built grids on an OpenMP
    team (was: the N-species sweep never finished; libgomp hangs in a forked
    child whose parent ran a team).  Run in a child interpreter with a
    timeout, so that a hang fails the test instead of stalling it; the rows
    are those of one process."""
    import os
    import subprocess
    import sys
    code = ("import granseg, numpy as np\n"
            "granseg.Simulation(1, 5, cells=8, columns=16, steps_per_rotation=40, threads=2)\n"
            "res = dict(max_rotations=4, cells=16, columns=32, steps_per_rotation=80)\n"
            "sp = dict(sizes=[1, 1.5, 2], fractions=[0.2, 0.3, 0.5])\n"
            "for kw in (sp, {}):\n"
            "    a = granseg.sweep([(1, 2), (1, 8)], processes=2, **kw, **res)\n"
            "    b = granseg.sweep([(1, 2), (1, 8)], processes=1, **kw, **res)\n"
            "    print(len(a), bool(np.all(a['Id_steady'] == b['Id_steady'])))\n")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(granseg.__file__)))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                       env=env)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["2", "True", "2", "True"], p.stdout
    with pytest.raises(granseg.ParameterError, match="threads = 2 with processes = 2"):
        granseg.sweep([(1, 2), (1, 8)], processes=2, threads=2)


def test_sweep_numpy_integers():
    a = granseg.sweep([(1, 5)], max_rotations=np.int64(8), window=np.int64(2),
                      min_rotations=np.int32(4), **RES_KW)
    b = granseg.sweep([(1, 5)], max_rotations=8, window=2, min_rotations=4, **RES_KW)
    assert a["Id_steady"][0] == b["Id_steady"][0] and a["Id_steady"][0] > 0.1
