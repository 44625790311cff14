"""Run by pvpython (tests/test_paraview.sh): open DIR/fields.xmf with
ParaView's XDMF reader and check it against DIR/run.json and the
expectations given: number of cells, of time steps (their values), the
range of c at the last step (= run.json's final c_min, c_max) and the
areas of the polygons ParaView read (sum = pi fill)."""
import json
import math
import sys

from paraview import servermanager as sm
from paraview.simple import XDMFReader

d, rotations = sys.argv[1], [float(v) for v in sys.argv[2].split(",")]
info = json.load(open(d + "/run.json"))
ncells, final = info["grid"]["ncells"], info["final"]
fails = 0


def check(ok, what):
    global fails
    print("%s: %s" % ("ok  " if ok else "FAIL", what))
    fails += not ok


r = XDMFReader(FileNames=[d + "/fields.xmf"])
ts = list(r.TimestepValues)
check(ts == rotations, "time steps %s = the snapshots %s" % (ts, rotations))
r.UpdatePipeline(ts[-1])
g = sm.Fetch(r)
check(g.GetNumberOfCells() == ncells, "%d cells = run.json's %d" % (g.GetNumberOfCells(), ncells))
lo, hi = g.GetCellData().GetArray("c").GetRange()
check(abs(lo - final["c_min"]) < 1e-12 and abs(hi - final["c_max"]) < 1e-12,
      "c at rotation %g in [%.12g, %.12g] = run.json's [%.12g, %.12g]"
      % (ts[-1], lo, hi, final["c_min"], final["c_max"]))
# the polygons as ParaView holds them: shoelace areas of its cells' points
# (VTK's own polygon area, vtkCellSizeFilter, is off for these thin concave
# cells: it takes the normal from the first vertices)
tot, neg = 0.0, 0
for i in range(g.GetNumberOfCells()):
    c = g.GetCell(i)
    p = [g.GetPoint(c.GetPointId(k)) for k in range(c.GetNumberOfPoints())]
    a = 0.5 * sum(p[k - 1][0] * p[k][1] - p[k][0] * p[k - 1][1] for k in range(len(p)))
    tot += a
    neg += a <= 0
want = math.pi * info["parameters"]["fill"]
check(neg == 0 and abs(tot - want) < 1e-5 * want,
      "the polygons ParaView read are counter-clockwise and their areas sum to %.9f, "
      "pi fill = %.9f (chords: 1e-5)" % (tot, want))
sys.exit(1 if fails else 0)
