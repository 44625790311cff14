#!/usr/bin/env python3
"""rotate_dump.py IN OUT CX,CY,CZ -- a LIGGGHTS text dump moved into another
lab frame for tests/test_dem_liggghts.sh: the drum frame of granseg's deck
(axis +y, gravity -z, cw) becomes axis z, gravity -y, turning ccw about +z,
centred at C: lab = C + X e_x + Y e_y + Z e_z with e_x = (1, 0, 0),
e_y = (0, 0, -1) (= -axis: ccw), e_z = (0, 1, 0) (= -gravity)."""
import sys

src, dst, cen = sys.argv[1], sys.argv[2], [float(v) for v in sys.argv[3].split(",")]
with open(src) as f, open(dst, "w") as out:
    ix = iv = None
    for line in f:
        if line.startswith("ITEM:"):
            if line.startswith("ITEM: ATOMS"):
                cols = line.split()[2:]
                ix = [cols.index(k) for k in ("x", "y", "z")]
                iv = [cols.index(k) for k in ("vx", "vy", "vz")]
            else:
                ix = None
            out.write(line)
            continue
        if ix is None or not line.strip():
            out.write(line)
            continue
        v = line.split()
        X, Y, Z = (float(v[k]) for k in ix)
        VX, VY, VZ = (float(v[k]) for k in iv)
        for k, q in zip(ix, (cen[0] + X, cen[1] + Z, cen[2] - Y)):
            v[k] = repr(q)
        for k, q in zip(iv, (VX, VZ, -VY)):
            v[k] = repr(q)
        out.write(" ".join(v) + "\n")
