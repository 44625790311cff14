"""load(DIR): what `granseg run --out DIR` wrote (run.json, id.csv and, with
h5py, fields.h5), read into the package's objects."""
import json
import math
import os

import numpy as np

from .core import Error, FileError, Grid, Simulation, TWO_PI

try:
    import h5py
except ImportError:  # Debian: apt-get install python3-h5py
    h5py = None

_TEXT = {"status", "reason", "shape"}


def read_csv(path):
    """A CSV file of the tool (id.csv, summary.csv) as a numpy structured
    array: the reader's rules of docs/formats.md (BOM, CRLF, blank and '#'
    lines skipped); empty numeric fields are NaN, status and reason are text."""
    try:
        with open(path, encoding="utf-8-sig") as f:
            lines = [ln.rstrip("\r\n") for ln in f]
    except OSError as e:
        raise FileError("%s: %s" % (path, e.strerror)) from None
    lines = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise FileError("%s: no header line" % path)
    names = [h.strip() for h in lines[0].split(",")]
    rows = []
    for k, ln in enumerate(lines[1:], start=2):
        f = ln.split(",")
        if len(f) != len(names):
            raise FileError("%s: line %d has %d fields, the header %d" % (path, k, len(f), len(names)))
        row = []
        for n, v in zip(names, f):
            if n in _TEXT:
                row.append(v)
            elif v.strip() == "":
                row.append(math.nan)
            else:
                try:
                    row.append(float(v))
                except ValueError:
                    raise FileError("%s: line %d: %s = %r is not a number" % (path, k, n, v)) from None
        rows.append(tuple(row))
    dt = [(n, "U256" if n in _TEXT else "f8") for n in names]
    return np.array(rows, dtype=dt)


class Run:
    """A run directory.  Attributes: dir, info (run.json as a dict), params
    (its "parameters"), id (id.csv, structured array: id["rotation"],
    id["Id"], ...), and with fields.h5 read: rotation (snapshot times),
    snapshots (nsnap, ncells), c (the last snapshot), attrs; grid (from the
    file, or rebuilt from the parameters by the library -- the same cells).
    solver: "circle", "species" (`run --sizes`: species, a list of N arrays
    (nsnap, ncells), dbar, sizes, fractions; snapshots is None) or "drum"
    (`run --shape`: drum, a dict of the drum-frame cells x, y, area,
    spacing, wall, shape; angle per snapshot; lab_cells(k); no grid)."""

    def __init__(self, path):
        self.dir = path
        rj = os.path.join(path, "run.json")
        try:
            with open(rj, encoding="utf-8") as f:
                self.info = json.load(f)
        except OSError as e:
            raise FileError("%s: %s (not a granseg run directory?)" % (rj, e.strerror)) from None
        except ValueError as e:
            raise FileError("%s: not JSON: %s" % (rj, e)) from None
        self.complete = bool(self.info.get("complete"))
        self.params = dict(self.info.get("parameters", {}))
        idp = os.path.join(path, "id.csv")
        self.id = read_csv(idp) if os.path.exists(idp) else None
        self.rotation = self.snapshots = self.attrs = None
        self.solver = "circle"
        self.species = self.dbar = self.drum = self.angle = None
        self.fields_note = None
        self._grid = None
        h5 = os.path.join(path, "fields.h5")
        if not os.path.exists(h5):
            self.fields_note = "no fields.h5"
        elif h5py is None:
            self.fields_note = ("fields.h5 not read: h5py is not installed "
                                "(Debian: apt-get install python3-h5py)")
        else:
            self._read_h5(h5)

    def _read_h5(self, h5):
        with h5py.File(h5, "r") as f:
            self.attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
            self.solver = self.attrs.get("solver", "circle")
            if self.solver == "drum":
                return self._read_drum(f)
            if self.solver not in ("circle", "species"):
                raise FileError("%s: solver %r: this granseg reads circle, species and drum"
                                % (h5, self.solver))
            g = f["grid"]
            verts = offs = None
            if "polygon" in g:
                verts = np.column_stack((g["polygon/x"][:], g["polygon/z"][:]))
                offs = g["polygon/offsets"][:]
            self._grid = Grid(g["x"][:], g["z"][:], g["area"][:], g["layer"][:], g["band"][:],
                              verts, offs)
            self.rotation = f["snapshots/rotation"][:]
            if self.solver == "species":
                n = int(self.attrs["nspecies"])
                self.species = [f["snapshots/c_%d" % (i + 1)][:] for i in range(n)]
                self.dbar = f["snapshots/dbar"][:]
                self.sizes = f["species/sizes"][:]
                self.fractions = f["species/fractions"][:]
                self.snapshots = None
            else:
                self.snapshots = f["snapshots/c"][:]

    def _read_drum(self, f):
        """A non-circular drum's file: cells in the drum frame at t = 0."""
        g = f["grid"]
        self.drum = {"x": g["x"][:], "y": g["z"][:], "area": g["area"][:],
                     "spacing": float(g.attrs["spacing"]),
                     "wall": np.column_stack((g["wall_x"][:], g["wall_z"][:])),
                     "shape": self.attrs.get("shape")}
        self.rotation = f["snapshots/rotation"][:]
        self.angle = f["snapshots/angle"][:]
        self.snapshots = f["snapshots/c"][:]

    def lab_cells(self, k=-1):
        """A drum run's cell centroids (x, z) in the lab frame at snapshot k."""
        if self.solver != "drum":
            raise Error("%s: lab_cells is for a non-circular drum's run" % self.dir)
        t = self.angle[k]
        X, Y = self.drum["x"], self.drum["y"]
        return X * math.cos(t) + Y * math.sin(t), -X * math.sin(t) + Y * math.cos(t)

    @property
    def c(self):
        """The last snapshot's field (None without fields.h5)."""
        return None if self.snapshots is None else self.snapshots[-1]

    @property
    def final(self):
        return self.info.get("final", {})

    def simulation(self):
        """A fresh Simulation with exactly this run's parameters and resolution."""
        p = self.params
        try:
            res = {k: p[k] for k in ("cells", "columns", "steps_per_rotation",
                                     "bed_cells_per_step", "quad_nodes", "max_substeps",
                                     "focus_cells", "focus_x", "focus_width")}
            res["advection"] = p.get("advection", 1)  # older run.json: order 1
            law = [p.get("law%d" % j, 1.0 if j == 0 else 0.0) for j in range(4)]
            return Simulation(p["lambda"], p["pe"], p["eps"], p["mean"], p.get("fill", 0.5),
                              auto=False, law=law, **res)
        except KeyError as e:
            raise FileError("%s/run.json: no parameter %s" % (self.dir, e)) from None

    @property
    def grid(self):
        """The cells: from fields.h5 (its polygons when the file has them),
        else rebuilt from the parameters (polygons from the library)."""
        if self.solver == "drum":
            raise Error("%s: a non-circular drum's run has no streamline grid: see .drum"
                        % self.dir)
        if self.solver == "species" and self._grid is not None:
            return self._grid  # the file's cells (run.json has no full resolution)
        if self._grid is not None and (None in self._grid._poly or self._grid._sim):
            return self._grid
        sim = self.simulation()
        g = sim.grid
        if self._grid is not None and g.ncells != self._grid.ncells:
            raise Error("%s: fields.h5 has %d cells, the parameters give %d"
                        % (self.dir, self._grid.ncells, g.ncells))
        self._grid = g
        return g

    def __repr__(self):
        f = self.final
        return "Run(%r, Id=%s at rotation %s%s)" % (self.dir, f.get("Id"), f.get("rotation"),
                                                   "" if self.complete else ", incomplete")


def load(path):
    """Read a `granseg run --out DIR` directory."""
    return Run(path)
