"""granseg.sweep matches `granseg sweep` (summary.csv) on a 4-case grid."""
import math

import numpy as np

import granseg


def test_sweep_matches_cli(cli, tmp_path):
    res = ["--cells", "16", "--columns", "32", "--steps-per-rotation", "80"]
    cli("sweep", "--lambda", "0.5,2", "--pe", "2,8", "--max-rotations", "12",
        "--threads", "1", "--quiet", "--no-progress", "--out", tmp_path, *res)
    ref = granseg.read_csv(str(tmp_path / "summary.csv"))
    cases = [{"lambda": l, "pe": p} for l in (0.5, 2) for p in (2, 8)]   # Pe fastest
    got = granseg.sweep(cases, processes=2, max_rotations=12, cells=16, columns=32,
                        steps_per_rotation=80)
    assert got.dtype.names == granseg.SUMMARY_COLUMNS == ref.dtype.names
    assert len(got) == len(ref) == 4
    fmt = {"mass_rel_err": "%.6e", "Id_err": "%.3e"}
    for a, b in zip(got, ref):
        for n in granseg.SUMMARY_COLUMNS:
            if n == "wall_s":
                continue
            if n in ("status", "reason"):
                assert a[n] == b[n], n
            elif math.isnan(b[n]):
                assert math.isnan(a[n]), n
            else:
                f = fmt.get(n, "%.10g")
                assert f % a[n] == f % b[n], (n, a[n], b[n])
    assert set(got["status"]) <= {"ok", "not_steady"}
