"""Simulation, Grid, params(): the library's API in Python."""
import ctypes
import dataclasses
import math
import re
import weakref

import numpy as np

from ._lib import lib, Params, Diag, Stats, IdEst, Physical, SteadyInfo, Relax, Derived as _DerivedC
from ._lib import MDiag, MAX_SPECIES, Shape, DrumOpts, Lobes as _Lobes

TWO_PI = 2 * math.pi

# ---- errors -----------------------------------------------------------------


class Error(Exception):
    """An error reported by libgranseg; .status is the gs_status code and the
    message is the library's (gs_params_check's, or gs_strerror's)."""
    status = None

    def __init__(self, message, status=None):
        super().__init__(message)
        if status is not None:
            self.status = status


class ParameterError(Error, ValueError):
    """GS_EINVAL: a parameter or argument is out of range."""
    status = 1


class OutOfMemory(Error, MemoryError):
    """GS_ENOMEM."""
    status = 2


class FileError(Error, OSError):
    """GS_EIO, or a file of a run that cannot be read."""
    status = 3


class NumericError(Error, ArithmeticError):
    """GS_ENUMERIC: NaN/Inf or a concentration outside [0, 1]."""
    status = 4


class ConvergenceError(Error, ArithmeticError):
    """GS_ECONV: the column solve did not converge."""
    status = 5


_BY_STATUS = {1: ParameterError, 2: OutOfMemory, 3: FileError, 4: NumericError,
              5: ConvergenceError}


def _check(st, what=None):
    if st == 0:
        return
    text = lib.gs_strerror(st).decode()
    cls = _BY_STATUS.get(st, Error)
    raise cls("%s: %s" % (what, text) if what else text, st)


# ---- parameters ---------------------------------------------------------------

PHYSICS = ("lambda_", "pe", "eps", "mean", "fill")
RESOLUTION = ("cells", "columns", "steps_per_rotation", "bed_cells_per_step",
              "quad_nodes", "max_substeps", "threads", "advection", "focus_cells",
              "focus_x", "focus_width")
_INTS = {"cells", "columns", "steps_per_rotation", "bed_cells_per_step", "quad_nodes",
         "max_substeps", "threads", "advection", "focus_cells"}
# what gs_params_auto chooses (cli_auto_resolution: the flags given win)
_AUTO = ("cells", "columns", "steps_per_rotation", "max_substeps")


def _real(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError("%s = %r is not a number" % (name, v))
    return float(v)


def _int(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        if isinstance(v, (float, np.floating)) and float(v).is_integer():
            v = int(v)
        else:
            raise TypeError("%s = %r is not an integer" % (name, v))
    v = int(v)
    if not -2**31 <= v < 2**31:  # ctypes would wrap it silently
        raise ParameterError("%s = %d is out of range: not a C int" % (name, v))
    return v


def _max_rotations(v):
    """max_rotations of steady() and steady_error(): 0 .. 1e6 (gs_sim_steady)."""
    v = _real("max_rotations", v)
    if not 0 <= v <= 1e6:
        raise ParameterError("max_rotations = %r is out of range: accepted 0 .. 1e6 (the "
                             "rotations time-stepped when Newton fails; 0: none)" % (v,), 1)
    return v


def _steps_guard(t, dt):
    """Refuse a t beyond 2^53 steps of dt (the library's step count would
    overflow and the call do nothing)."""
    if t / dt > 2**53:
        raise ParameterError("t = %r is out of range: more than 2^53 steps" % t, 1)


def make_params(lambda_=1.0, pe=5.0, eps=0.1, mean=0.5, fill=0.5, auto=True, law=None,
                refine=1, **res):
    """A checked gs_params.  The resolution not given in **res is chosen from
    the case as `granseg run` does (gs_params_auto) when auto is true, as
    `granseg steady` does (gs_params_auto_steady: cheaper where Lambda Pe >
    20 and Pe > 10 or eps > 0.1, for a field that will only be solved for
    its steady state) when auto is "steady", else the library's defaults.
    refine: the chosen counts times 1 .. 16 (gs_params_refine, as
    `--refine K`), for a convergence check; the counts given stay.
    law: 1 to 4 coefficients of g(c) (the segregation
    flux -Lambda eps c (1 - c) g(c); None: the size law g = 1), or a named
    law "size", "density", ("size-density", A, B) (docs/model.md s.12).  Raises
    ParameterError with the library's message."""
    for k in res:
        if k not in RESOLUTION:
            raise TypeError("unknown parameter %r (accepted: %s)"
                            % (k, ", ".join(PHYSICS + RESOLUTION)))
    p = Params()
    lib.gs_params_default(ctypes.byref(p))
    for k, v in zip(PHYSICS, (lambda_, pe, eps, mean, fill)):
        setattr(p, k, _real(k.rstrip("_"), v))
    for k, v in res.items():
        setattr(p, k, _int(k, v) if k in _INTS else _real(k, v))
    if isinstance(law, str) or (isinstance(law, (tuple, list)) and law and
                                isinstance(law[0], str)):
        kind, coef = _law_kind(law)
        arr = (ctypes.c_double * 4)()
        if lib.gs_law_named(kind, (ctypes.c_double * 2)(*coef), arr) != 0:
            raise ParameterError("law = %r: A + B and B must lie in -1000 .. 1000" % (law,), 1)
        law = list(arr)
    if law is not None:
        g = [_real("law", v) for v in law]
        if not 1 <= len(g) <= 4:
            raise ParameterError("law: give 1 to 4 coefficients of g(c), not %d" % len(g), 1)
        for k in range(4):
            p.law[k] = g[k] if k < len(g) else 0.0
    msg = ctypes.create_string_buffer(512)
    if lib.gs_params_check(ctypes.byref(p), msg, 512) != 0:
        raise ParameterError(msg.value.decode(), 1)
    if auto not in (True, False, "steady"):
        raise ParameterError("auto = %r: accepted True, False or \"steady\"" % (auto,), 1)
    if (isinstance(refine, bool) or not isinstance(refine, (int, np.integer))
            or not 1 <= refine <= 16):  # GS_REFINE_MAX
        raise ParameterError("refine = %r: accepted an integer 1 .. 16" % (refine,), 1)
    refine = int(refine)
    if refine > 1 and not auto:
        raise ParameterError("refine = %d multiplies the chosen counts: it needs auto=True "
                             "or \"steady\"" % refine, 1)
    if auto:
        a = Params.from_buffer_copy(p)
        choose = lib.gs_params_auto_steady if auto == "steady" else lib.gs_params_auto
        if choose(ctypes.byref(a), msg, 512) != 0:
            raise ParameterError(msg.value.decode(), 1)
        if refine > 1 and lib.gs_params_refine(ctypes.byref(a), refine, ctypes.byref(a)) != 0:
            raise ParameterError("refine = %d: a count would overflow" % refine, 1)
        for k in _AUTO:
            if k not in res:
                setattr(p, k, getattr(a, k))
        # the focus: what the case chooses, each of its three values given
        # explicitly staying as given
        if "focus_cells" not in res:
            p.focus_cells = a.focus_cells
        if p.focus_cells > 0:
            k = p.lambda_ * p.pe
            if "focus_x" not in res:
                p.focus_x = a.focus_x
            if "focus_width" not in res:
                p.focus_width = a.focus_width if a.focus_cells > 0 else (2 / k if k > 2 else 1)
        if lib.gs_params_check(ctypes.byref(p), msg, 512) != 0:
            raise ParameterError(msg.value.decode(), 1)
    return p


def params_dict(p):
    """A gs_params as a dict with the CLI's names (lambda, not lambda_)."""
    d = {}
    for k, _ in Params._fields_:
        v = getattr(p, k)
        if k == "law":  # run.json's names: law0 .. law3
            for j in range(4):
                d["law%d" % j] = v[j]
        else:
            d["lambda" if k == "lambda_" else k] = v
    return d


# ---- diagnostics ----------------------------------------------------------------


@dataclasses.dataclass
class Diagnostics:
    t: float
    id: float
    mass_rel_err: float
    c_min: float
    c_max: float

    @property
    def rotation(self):
        return self.t / TWO_PI


@dataclasses.dataclass
class IdError:
    """gs_idest: the error bar of Id from the companion runs (id_space_half:
    the companion at half the spatial resolution and the run's steps)."""
    id: float
    id_half: float
    id_quarter: float
    err: float
    order: float
    extrapolated: float
    id_space_half: float = float("nan")


# ---- the simulation ---------------------------------------------------------------


class Simulation:
    """One run of the model (gs_sim).

        sim = granseg.Simulation(lambda_=1, pe=5)   # resolution as granseg run
        sim.run_to(8 * 2 * math.pi)                 # 8 rotations
        sim.id, sim.c, sim.grid.plot(ax, sim.c)

    Resolution keywords (cells, columns, steps_per_rotation, ...) override the
    automatic choice; auto=False starts from the library's defaults instead,
    and auto="steady" chooses it as `granseg steady` does, for a simulation
    that is only solved for its steady state (steady()); refine=K multiplies
    the chosen counts by K (`--refine K`), to check the Id's convergence.
    The handle is freed when the object is garbage collected (or by close()).
    """

    def __init__(self, lambda_=1.0, pe=5.0, eps=0.1, mean=0.5, fill=0.5, auto=True, **res):
        self._p = make_params(lambda_, pe, eps, mean, fill, auto, **res)
        h = ctypes.c_void_p()
        _check(lib.gs_sim_new(ctypes.byref(self._p), ctypes.byref(h)), "gs_sim_new")
        self._h = h
        self._fin = weakref.finalize(self, lib.gs_sim_free, h)
        self._n = lib.gs_sim_ncells(h)
        self._grid = None
        self._steady = False  # the field is gs_sim_steady's (steady_error, relaxation)

    def close(self):
        """Free the library's handle now (the object is unusable afterwards)."""
        self._fin()
        self._h = None

    def _handle(self):
        if self._h is None:
            raise Error("the simulation was closed")
        return self._h

    # state
    @property
    def ncells(self):
        return self._n

    @property
    def params(self):
        """The parameters in use, as a dict (CLI names)."""
        return params_dict(lib.gs_sim_params(self._handle()).contents)

    @property
    def t(self):
        return lib.gs_sim_time(self._handle())

    @property
    def rotation(self):
        return self.t / TWO_PI

    @property
    def steps(self):
        return lib.gs_sim_steps(self._handle())

    @property
    def c(self):
        """The small-particle concentration per cell (a copy, float64)."""
        ptr = lib.gs_sim_conc(self._handle())
        if not ptr:
            raise OutOfMemory("gs_sim_conc: out of memory", 2)
        return np.ctypeslib.as_array(ptr, shape=(self._n,)).copy()

    @c.setter
    def c(self, value):
        self.set_c(value)

    def set_c(self, c):
        """Replace the field (ncells values in [0, 1]); resets t and the mass.
        A field of another mean makes it the mixture's mean (params["mean"];
        Id is measured against it, gs_sim_set_conc)."""
        a = np.ascontiguousarray(c, dtype=np.float64)
        if a.shape != (self._n,):
            raise ParameterError("c has shape %s: accepted (%d,) (one value per cell)"
                                 % (a.shape, self._n), 1)
        bad = ~((a >= 0) & (a <= 1))
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError("c[%d] = %r is out of range: accepted 0 .. 1" % (i, a[i]), 1)
        _check(lib.gs_sim_set_conc(self._handle(), a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))),
               "gs_sim_set_conc")
        self._steady = False

    # stepping
    def step(self, n=1):
        n = _int("n", n)
        for _ in range(n):
            _check(lib.gs_sim_step(self._handle()), "gs_sim_step")
            self._steady = False

    def run_to(self, t):
        """Step to the time step nearest t (dimensionless, one rotation 2 pi)."""
        t = _real("t", t)
        if not (math.isfinite(t) and t >= 0):
            raise ParameterError("t = %r is out of range: accepted a finite t >= 0" % t, 1)
        _steps_guard(t, self.stats().dt)
        t0 = self.t
        _check(lib.gs_sim_run_to(self._handle(), t), "gs_sim_run_to")
        if self.t != t0:
            self._steady = False

    def run_rotations(self, r):
        self.run_to(_real("rotations", r) * TWO_PI)

    # diagnostics
    def diag(self):
        d = Diag()
        lib.gs_sim_diag(self._handle(), ctypes.byref(d))
        return Diagnostics(d.t, d.id, d.mass_rel_err, d.c_min, d.c_max)

    @property
    def id(self):
        """Intensity of segregation (eq. 5.1)."""
        return self.diag().id

    @property
    def mass_rel_err(self):
        return self.diag().mass_rel_err

    def stats(self):
        s = Stats()
        lib.gs_sim_stats(self._handle(), ctypes.byref(s))
        return s

    def id_error(self):
        """The error bar of the current Id from companion runs at 1/2 and 1/4
        of the resolution and at 1/2 of the spatial resolution with the same
        steps (gs_errest, as granseg run's Id_err)."""
        e = ctypes.c_void_p()
        _check(lib.gs_errest_new(self._handle(), ctypes.byref(e)), "gs_errest_new")
        try:
            out = IdEst()
            _check(lib.gs_errest_run_to(e, self.t), "gs_errest_run_to")
            _check(lib.gs_errest_eval(e, self.id, ctypes.byref(out)), "gs_errest_eval")
        finally:
            lib.gs_errest_free(e)
        return IdError(out.id, out.id_half, out.id_quarter, out.err, out.order, out.extrapolated,
                       out.id_space_half)

    def steady(self, max_rotations=200):
        """Replace the field by the steady state, solved directly (gs_sim_steady:
        the fixed point of the time stepping, by Newton with a sparse LU; the
        current field is the initial guess and its mass is kept).  Returns a
        dict with the solver's account: factorisations, iterations, stages,
        unknowns, residual (max |T(c) - c| for one time step), seconds,
        fallback (True when Newton needed time stepping first).  A simulation
        made for this alone takes auto="steady": the resolution `granseg
        steady` uses, which where Lambda Pe > 20 and Pe > 10 is many times
        cheaper to solve than the time stepping's (docs/method.md s.11)."""
        mr = _max_rotations(max_rotations)
        if self._p.advection != 1:
            raise ParameterError("steady(): advection = %d: the steady solver takes "
                                 "advection 1 only" % self._p.advection, 1)
        info = SteadyInfo()
        _check(lib.gs_sim_steady(self._handle(), mr, ctypes.byref(info)), "gs_sim_steady")
        self._steady = True
        return {f: getattr(info, f) if f != "fallback" else bool(info.fallback)
                for f, _ in SteadyInfo._fields_}

    def steady_error(self, max_rotations=200):
        """The error bar of the steady Id (after steady()): the steady states at
        1/2 and 1/4 of the resolution and at 1/2 of the spatial resolution
        (gs_sim_steady_error)."""
        mr = _max_rotations(max_rotations)
        if not self._steady:
            raise Error("steady_error(): the field is not a steady state: call steady() first")
        out = IdEst()
        _check(lib.gs_sim_steady_error(self._handle(), mr, ctypes.byref(out)),
               "gs_sim_steady_error")
        return IdError(out.id, out.id_half, out.id_quarter, out.err, out.order, out.extrapolated,
                       out.id_space_half)

    def relaxation(self):
        """How fast time stepping approaches the steady state (after steady()):
        the slowest mode of the linearised step map (gs_sim_relaxation) as a dict
        with efold_rotations, per_rotation, mu (complex, per time step), and the
        range efold_lo..efold_hi over the state perturbed by 1e-12 with
        ill_conditioned (the range spans more than 1e-4 of the value: the figure
        says little)."""
        if not self._steady:
            raise Error("relaxation(): the field is not a steady state: call steady() first")
        r = Relax()
        _check(lib.gs_sim_relaxation(self._handle(), ctypes.byref(r)), "gs_sim_relaxation")
        return {"efold_rotations": r.efold_rotations, "per_rotation": r.per_rotation,
                "mu": complex(r.mu_re, r.mu_im), "tolerance": r.ritz_residual,
                "efold_lo": r.efold_lo, "efold_hi": r.efold_hi,
                "ill_conditioned": bool(r.ill_conditioned)}

    def locate(self, x, z):
        """Index of the cell holding (x, z), or -1 outside the filled region."""
        return lib.gs_sim_locate(self._handle(), _real("x", x), _real("z", z))

    @property
    def grid(self):
        if self._grid is None:
            self._grid = Grid._from_sim(self)
        return self._grid

    def __repr__(self):
        p = self._p if self._h is None else lib.gs_sim_params(self._h).contents
        return ("Simulation(lambda_=%g, pe=%g, eps=%g, mean=%g, fill=%g; %d cells, t=%g%s)"
                % (p.lambda_, p.pe, p.eps, p.mean, p.fill, self._n,
                   self.t if self._h is not None else float("nan"),
                   "" if self._h is not None else ", closed"))


def run(lambda_=1.0, pe=5.0, eps=0.1, rotations=8, fill=0.5, mean=0.5, auto=True, shape=None,
        **res):
    """Run a case from the mixed state for `rotations` and return the
    Simulation; with shape (other than None or "circle", as `granseg run
    --shape`) a DrumSimulation, res then its resolution (grid, columns, ...)."""
    if shape is not None and shape != "circle":
        if auto is not True:
            raise ParameterError("auto = %r: a drum's resolution is its own (grid, columns, "
                                 "levels), not chosen from the case" % (auto,), 1)
        s = DrumSimulation(shape, lambda_, pe, eps, mean, fill, **res)
    else:
        s = Simulation(lambda_, pe, eps, mean, fill, auto, **res)
    s.run_rotations(rotations)
    return s


# ---- non-circular drums ---------------------------------------------------------

_SHAPE_KIND = {"polygon": 1, "rectangle": 2, "ellipse": 3}
DRUM_RESOLUTION = ("grid", "columns", "levels", "cfl", "seg_every", "method")


def _vertices(path):
    """A drum's vertices from a CSV file with columns x and z (the CLI's
    file:PATH; blank and '#' lines skipped): two lists."""
    import csv
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            rows = [r for r in csv.reader(line for line in f
                                          if line.strip() and not line.lstrip().startswith("#"))]
    except OSError as e:
        raise FileError("cannot read %s: %s" % (path, e.strerror), 3) from None
    head = [h.strip().lower() for h in rows[0]] if rows else []
    if "x" not in head or "z" not in head:
        raise ParameterError("%s: no columns x and z (a drum's vertices)" % path, 1)
    ix, iz = head.index("x"), head.index("z")
    try:
        return ([float(r[ix]) for r in rows[1:]], [float(r[iz]) for r in rows[1:]])
    except (ValueError, IndexError):
        raise ParameterError("%s: a vertex that is not two numbers x, z" % path, 1) from None


def _shape(text):
    """`granseg run --shape`'s text (square, polygon:N, rectangle:A, ellipse:B,
    file:PATH) as a gs_shape, checked by the library (a file's vertex arrays
    kept on it)."""
    if not isinstance(text, str):
        raise TypeError("shape = %r is not a string (square, polygon:N, rectangle:A, "
                        "ellipse:B, file:PATH)" % (text,))
    if text == "circle":
        raise ParameterError("shape 'circle' is the streamline solver's: use Simulation (or "
                             "run(), as `granseg run --shape circle`); a drum takes square, "
                             "rectangle:A, polygon:N, ellipse:B, file:PATH", 1)
    s = Shape(0, 0, 1.0)
    kind, _, arg = text.partition(":")
    try:
        if kind == "file" and arg:
            x, z = _vertices(arg)
            s._keep = ((ctypes.c_double * max(len(x), 1))(*x),
                       (ctypes.c_double * max(len(z), 1))(*z))
            s.kind, s.nv = 4, len(x)
            s.vx = ctypes.cast(s._keep[0], ctypes.POINTER(ctypes.c_double))
            s.vz = ctypes.cast(s._keep[1], ctypes.POINTER(ctypes.c_double))
        elif text == "square":
            s.kind, s.sides = 1, 4
        elif kind == "polygon" and arg:
            s.kind, s.sides = 1, int(arg)
        elif kind in ("rectangle", "ellipse") and arg:
            s.kind, s.ratio = _SHAPE_KIND[kind], float(arg)
        else:
            raise ValueError
    except ValueError:
        raise ParameterError("shape %r is not known: accepted square, rectangle:A, "
                             "polygon:N, ellipse:B, file:PATH (and circle in run() and "
                             "sweep())" % text, 1) from None
    msg = ctypes.create_string_buffer(256)
    if lib.gs_shape_check(ctypes.byref(s), msg, 256) != 0:
        raise ParameterError("shape %s: %s" % (text, msg.value.decode()), 1)
    return s


class DrumSimulation:
    """A non-circular drum at any fill (gs_drum, docs/model.md s.14, method.md
    s.14): shape as `granseg run --shape` ("square", "polygon:3",
    "rectangle:1.5", "ellipse:2", "file:PATH"), lengths by the circumradius.  Resolution:
    grid (drum-frame cells across the circumradius, `--grid`) [100],
    columns, levels (the flowing layer's grid) [32, 16], cfl, seg_every,
    method (1: the layer on its own lab-fitted grid, the default; 0: all on
    the drum-frame grid) as gs_drum_opts.  The cells are in the drum's frame
    at t = 0 (x, y, area); c per cell (with method 1 the mean of the layer's
    and the bed's parts over each cell; NaN where a cell holds no material,
    above the chord of a drum that is not centrally symmetric and half
    full; method 0 takes only those); Id, mass_rel_err, c_min, c_max as
    Simulation's (method 1 at the default resolution: 2% low after half a
    rotation at eps = 0.1; in the square's periodic state 0.6% high at
    Lambda Pe = 5, 3% at 20, 1-1.5% at fills 0.3 and 0.7; the triangle's
    0.2% low; docs/method.md s.14); lobes() the lobe
    analysis of run.json's `lobes`.

        sim = granseg.DrumSimulation("square", lambda_=1, pe=5, grid=40)
        sim.run_rotations(2); sim.id, sim.c, sim.lobes().dominant_mode
    """

    def __init__(self, shape, lambda_=1.0, pe=5.0, eps=0.1, mean=0.5, fill=0.5, **res):
        for k in res:
            if k not in DRUM_RESOLUTION:
                raise TypeError("unknown parameter %r for a drum (accepted: %s)"
                                % (k, ", ".join(PHYSICS + DRUM_RESOLUTION)))
        self.shape = shape
        self._p = make_params(lambda_, pe, eps, mean, fill, auto=False)
        o = DrumOpts()
        lib.gs_drum_opts_default(ctypes.byref(o))
        sh = _shape(shape)  # holds a file's vertices until gs_drum_new has copied them
        o.shape = sh
        for k, v in res.items():
            setattr(o, "cells" if k == "grid" else k, _real(k, v) if k == "cfl" else _int(k, v))
        self._o, self._sh = o, sh  # o.shape points into sh's vertex arrays
        msg = ctypes.create_string_buffer(256)
        h = ctypes.c_void_p()
        st = lib.gs_drum_new(ctypes.byref(self._p), ctypes.byref(o), ctypes.byref(h), msg, 256)
        if st != 0:
            text = msg.value.decode() or lib.gs_strerror(st).decode()
            raise _BY_STATUS.get(st, Error)("gs_drum_new: %s" % text, st)
        self._h = h
        self._fin = weakref.finalize(self, lib.gs_drum_free, h)
        self.ncells = lib.gs_drum_ncells(h)
        self.steps_per_rotation = lib.gs_drum_steps_per_rotation(h)

    def _arr(self, f):
        return np.ctypeslib.as_array(f(self._h), shape=(self.ncells,)).copy()

    def run_to(self, t):
        t = _real("t", t)
        if not (math.isfinite(t) and t >= 0):
            raise ParameterError("t = %r is out of range: accepted a finite t >= 0" % t, 1)
        _steps_guard(t, TWO_PI / self.steps_per_rotation)
        _check(lib.gs_drum_run_to(self._h, t), "gs_drum_run_to")

    def run_rotations(self, r):
        self.run_to(_real("rotations", r) * TWO_PI)

    @property
    def t(self):
        return lib.gs_drum_time(self._h)

    @property
    def steps(self):
        return lib.gs_drum_steps(self._h)

    @property
    def c(self):
        """The concentration per cell (a copy)."""
        return self._arr(lib.gs_drum_conc)

    @property
    def area(self):
        return self._arr(lib.gs_drum_area)

    @property
    def x(self):
        """Cell centroids X in the drum frame at t = 0 (units of R0)."""
        return self._arr(lib.gs_drum_xc)

    @property
    def y(self):
        return self._arr(lib.gs_drum_yc)

    @property
    def drum_area(self):
        return lib.gs_drum_area_total(self._h)

    @property
    def mass0(self):
        return lib.gs_drum_mass0(self._h)

    def locate(self, x, z):
        """The cell holding lab point (x, z) now, or -1 outside."""
        return lib.gs_drum_locate(self._h, _real("x", x), _real("z", z))

    def chord(self, t=None):
        """The free surface at time t (default: now) as (h, xl, xr): the
        chord z = h from x = -xl to xr in the lab frame, origin on the axis
        (gs_drum_chord; h = 0, xl = xr for a centrally symmetric drum half
        full)."""
        t = self.t if t is None else _real("t", t)
        h, xl, xr = ctypes.c_double(), ctypes.c_double(), ctypes.c_double()
        lib.gs_drum_chord(self._h, t, ctypes.byref(h), ctypes.byref(xl), ctypes.byref(xr))
        return h.value, xl.value, xr.value

    def diag(self):
        d = Diag()
        lib.gs_drum_diag(self._h, ctypes.byref(d))
        return Diagnostics(d.t, d.id, d.mass_rel_err, d.c_min, d.c_max)

    @property
    def id(self):
        return self.diag().id

    def lobes(self):
        """The lobe analysis of the field now (gs_drum_lobes, docs/method.md
        s.14; what run.json's `lobes` holds): mode k = k lobes round the whole
        drum (only even k for a centrally symmetric drum half full: the
        material and its point image)."""
        lb = _Lobes()
        lib.gs_drum_lobes(self._h, ctypes.byref(lb))
        return Lobes(lb.dominant_mode, lb.peak_mode, lb.strength, lb.rms,
                     np.array(lb.power[:], dtype=float))


class Lobes:
    """The lobe analysis (gs_lobes): dominant_mode (0 when no mode stands out:
    the strongest must hold at least 42% of the power and the RMS exceed
    0.15), peak_mode (the strongest k >= 1 either way), strength (its share
    of the power: run.json's mode_strength), rms (RMS fluctuation of c on the
    circles) and shares (length 17, shares[k] = share of the power in mode k,
    k = 1..16; shares[0] = 0)."""

    def __init__(self, dominant_mode, peak_mode, strength, rms, shares):
        self.dominant_mode, self.peak_mode = dominant_mode, peak_mode
        self.strength, self.rms, self.shares = strength, rms, shares

    def __repr__(self):
        return ("Lobes(dominant_mode=%d, peak_mode=%d, strength=%.3f, rms=%.3f)"
                % (self.dominant_mode, self.peak_mode, self.strength, self.rms))


# ---- the grid -------------------------------------------------------------------


class Grid:
    """The streamline grid: centroids x, z (units of R0), area (R0^2), layer,
    band per cell, and the cells' polygons.

    polygons(nseg) -> (vertices, offsets): cell i is vertices[offsets[i]:
    offsets[i + 1]], an (n, 2) array of (x, z), counter-clockwise."""

    def __init__(self, x, z, area, layer, band, vertices=None, offsets=None, sim=None):
        self.x, self.z, self.area = np.asarray(x), np.asarray(z), np.asarray(area)
        self.layer, self.band = np.asarray(layer), np.asarray(band)
        self._poly = {}
        if vertices is not None:
            self._poly[None] = (np.asarray(vertices), np.asarray(offsets))
        self._sim = sim

    @classmethod
    def _from_sim(cls, sim):
        h, n = sim._handle(), sim.ncells

        def arr(f, ct):
            return np.ctypeslib.as_array(f(h), shape=(n,)).copy()
        return cls(arr(lib.gs_sim_xc, ctypes.c_double), arr(lib.gs_sim_zc, ctypes.c_double),
                   arr(lib.gs_sim_area, ctypes.c_double), arr(lib.gs_sim_layer, ctypes.c_ubyte),
                   arr(lib.gs_sim_band, ctypes.c_int), sim=sim)

    @property
    def ncells(self):
        return len(self.area)

    def polygons(self, nseg=8):
        """(vertices, offsets) of every cell; nseg chords per curved edge
        (gs_sim_cell_polygon).  A grid loaded from fields.h5 has the file's
        polygons (nseg=None or any nseg returns them)."""
        if None in self._poly and self._sim is None:
            return self._poly[None]
        if nseg is None:
            nseg = 8
        nseg = _int("nseg", nseg)
        if not 1 <= nseg <= 64:
            raise ParameterError("nseg = %d is out of range: accepted 1 .. 64 chords per curved "
                                 "edge" % nseg, 1)
        if nseg in self._poly:
            return self._poly[nseg]
        if self._sim is None:
            raise Error("this grid has no polygons (a fields.h5 without /grid/polygon)")
        h = self._sim._handle()
        cap = 80 * nseg + 4
        bx, bz = (ctypes.c_double * cap)(), (ctypes.c_double * cap)()
        nv = ctypes.c_size_t()
        chunks, off = [], [0]
        for i in range(self.ncells):
            _check(lib.gs_sim_cell_polygon(h, i, nseg, bx, bz, cap, ctypes.byref(nv)),
                   "gs_sim_cell_polygon(nseg = %d)" % nseg)
            k = nv.value
            chunks.append(np.column_stack((np.frombuffer(bx, count=k), np.frombuffer(bz, count=k))))
            off.append(off[-1] + k)
        out = (np.concatenate(chunks), np.asarray(off, dtype=np.int64))
        self._poly[nseg] = out
        return out

    def polygon(self, i, nseg=8):
        v, off = self.polygons(nseg)
        return v[off[i]:off[i + 1]]

    def polygon_areas(self, nseg=8):
        """Shoelace areas of the polygons."""
        v, off = self.polygons(nseg)
        x, z = v[:, 0], v[:, 1]
        out = np.empty(self.ncells)
        for i in range(self.ncells):
            a, b = off[i], off[i + 1]
            xi, zi = x[a:b], z[a:b]
            out[i] = 0.5 * np.sum(xi * np.roll(zi, -1) - np.roll(xi, -1) * zi)
        return out

    def plot(self, ax, c, nseg=8, cmap="viridis", vmin=0.0, vmax=1.0, colorbar=True, **kw):
        """Draw the field c (one value per cell) on the exact cells into the
        matplotlib Axes ax; returns the PolyCollection."""
        from matplotlib.collections import PolyCollection
        c = np.asarray(c, dtype=float)
        if c.shape != (self.ncells,):
            raise ParameterError("c has shape %s: accepted (%d,)" % (c.shape, self.ncells), 1)
        v, off = self.polygons(nseg)
        polys = [v[off[i]:off[i + 1]] for i in range(self.ncells)]
        kw.setdefault("edgecolors", "face")
        kw.setdefault("linewidths", 0.2)
        pc = PolyCollection(polys, array=c, cmap=cmap, **kw)
        pc.set_clim(vmin, vmax)
        ax.add_collection(pc)
        pad = 0.01 * (v[:, 0].max() - v[:, 0].min())
        ax.set_xlim(v[:, 0].min() - pad, v[:, 0].max() + pad)
        ax.set_ylim(v[:, 1].min() - pad, max(v[:, 1].max(), 0.0) + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x / R0")
        ax.set_ylabel("z / R0")
        if colorbar:
            ax.figure.colorbar(pc, ax=ax, label="small-particle concentration c")
        return pc


class MultiSimulation:
    """N species of sizes `sizes` (any unit) and volume fractions `fractions`
    (summing to 1), each pair percolating by the paper's law (gs_msim,
    docs/model.md s.13); Lambda is built on S of the smallest and largest.

        sim = granseg.MultiSimulation([1, 1.5, 2], [1/3, 1/3, 1/3], lambda_=1, pe=5)
        sim.run_rotations(4); sim.id, sim.id_species, sim.c(0), sim.mean_diameter()
        sim.step(n) advances n time steps (steps_per_rotation per rotation).
    """

    def __init__(self, sizes, fractions, lambda_=1.0, pe=5.0, eps=0.1, fill=0.5, auto=True,
                 **res):
        d = [_real("sizes", v) for v in sizes]
        f = [_real("fractions", v) for v in fractions]
        n = len(d)
        if not 2 <= n <= MAX_SPECIES or len(f) != n:
            raise ParameterError("sizes, fractions: give 2 to %d of each, as many fractions as "
                                 "sizes (%d, %d given)" % (MAX_SPECIES, n, len(f)), 1)
        if any(not 0 < x < 1 for x in f) or abs(sum(f) - 1) > 1e-12:
            raise ParameterError("fractions = %r: accepted each in (0, 1), summing to 1" % (f,), 1)
        if res.get("law") not in (None, "size", [1.0], (1.0,)):
            raise ParameterError("law = %r: N species take the size law only (every pair "
                                 "percolating by the paper's law)" % (res["law"],), 1)
        res.pop("law", None)
        self._p = make_params(lambda_, pe, eps, 0.5, fill, auto, **res)
        self._d = (ctypes.c_double * n)(*d)
        kap = (ctypes.c_double * (n * n))()
        if lib.gs_kappa_sizes(n, self._d, kap) != 0:
            raise ParameterError("sizes = %r: accepted diameters > 0" % (d,), 1)
        h = ctypes.c_void_p()
        _check(lib.gs_msim_new(ctypes.byref(self._p), n, kap, (ctypes.c_double * n)(*f),
                               ctypes.byref(h)), "gs_msim_new")
        self._h = h
        self._fin = weakref.finalize(self, lib.gs_msim_free, h)
        self.nspecies = n
        self.ncells = lib.gs_msim_ncells(h)
        self.kappa = np.array(kap[:]).reshape(n, n)

    def step(self, n=1):
        n = _int("n", n)
        for _ in range(n):
            _check(lib.gs_msim_step(self._h), "gs_msim_step")

    @property
    def steps_per_rotation(self):
        return self._p.steps_per_rotation

    def run_to(self, t):
        t = _real("t", t)
        if not (math.isfinite(t) and t >= 0):
            raise ParameterError("t = %r is out of range: accepted a finite t >= 0" % t, 1)
        _steps_guard(t, TWO_PI / self.steps_per_rotation)
        _check(lib.gs_msim_run_to(self._h, t), "gs_msim_run_to")

    def run_rotations(self, r):
        self.run_to(_real("rotations", r) * TWO_PI)

    @property
    def t(self):
        return lib.gs_msim_time(self._h)

    def c(self, i):
        """Species i's concentration per cell (a copy)."""
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < self.nspecies:
            raise ParameterError("species %r: accepted 0 .. %d" % (i, self.nspecies - 1), 1)
        return np.ctypeslib.as_array(lib.gs_msim_conc(self._h, i), shape=(self.ncells,)).copy()

    @property
    def area(self):
        return np.ctypeslib.as_array(lib.gs_msim_area(self._h), shape=(self.ncells,)).copy()

    def mean_diameter(self):
        """sum_i c_i d_i per cell, in the units of sizes."""
        out = np.empty(self.ncells)
        lib.gs_msim_mean_diameter(self._h, self._d, out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        return out

    def _diag(self):
        d = MDiag()
        lib.gs_msim_diag(self._h, ctypes.byref(d))
        return d

    @property
    def id(self):
        """sum_i Var(c_i) / sum_i cbar_i (1 - cbar_i) (docs/model.md s.13)."""
        return self._diag().id

    @property
    def id_species(self):
        return list(self._diag().id_species[:self.nspecies])

    @property
    def mass_rel_err(self):
        return list(self._diag().mass_rel_err[:self.nspecies])

    @property
    def sum_err(self):
        return self._diag().sum_err


# ---- physical parameters ----------------------------------------------------------

_LEN = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6}
_RATE = {"rad/s": 1.0, "rpm": TWO_PI / 60, "rev/s": TWO_PI}
_DIFF = {"m2/s": 1.0, "cm2/s": 1e-4, "mm2/s": 1e-6, "m^2/s": 1.0, "cm^2/s": 1e-4,
         "mm^2/s": 1e-6}


def _quantity(name, v, units):
    """A number in SI, or a string "21.98mm" / "0.4 rad/s" with one of units."""
    if isinstance(v, str):
        m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([^\s]*)\s*", v)
        if not m:
            raise ParameterError("%s = %r is not a number with a unit (accepted units: %s)"
                                 % (name, v, ", ".join(units)), 1)
        try:
            x = float(m.group(1))
        except ValueError:
            raise ParameterError("%s = %r is not a number" % (name, v), 1) from None
        u = m.group(2)
        if u == "":
            return x
        if u not in units:
            raise ParameterError("%s = %r: unknown unit %r (accepted: %s)"
                                 % (name, v, u, ", ".join(units)), 1)
        return x * units[u]
    return _real(name, v)


@dataclasses.dataclass
class Derived:
    """The model's parameters from physical inputs (gs_physical_derive), SI."""
    S: float
    S_from_closure: bool
    gamma_dot: float
    dbar: float
    D: float
    D_from_closure: bool
    eps: float
    lambda_: float
    pe: float
    lambda_pe: float
    froude: float
    layer_time: float
    surface_speed: float
    rotation_period: float
    warnings: list
    inputs: dict
    law: list = None     # g(c) for Simulation(law=...)
    c_star: float = None  # the no-segregation composition, None if g keeps its sign

    # the usual symbols
    @property
    def Lambda(self):
        return self.lambda_

    @property
    def Pe(self):
        return self.pe

    @property
    def Fr(self):
        return self.froude

    def simulation(self, **res):
        """A Simulation of this case (fill and mean from the inputs)."""
        if self.law is not None and "law" not in res:
            res["law"] = list(self.law)
        return Simulation(self.lambda_, self.pe, self.eps, self.inputs["mean"],
                          self.inputs["fill"], **res)


_LAWS = {"poly": 0, "size": 1, "density": 2, "size-density": 3}


def _law_kind(law):
    """law for params(): "size", "density" or ("size-density", A, B)."""
    if law is None or law == "size":
        return 1, (0.0, 0.0)
    if law == "density":
        return 2, (0.0, 0.0)
    if isinstance(law, (tuple, list)) and len(law) == 3 and law[0] == "size-density":
        return 3, (_real("A", law[1]), _real("B", law[2]))
    raise ParameterError("law = %r: accepted \"size\", \"density\" or (\"size-density\", A, B)"
                         % (law,), 1)


def params(ds, dl, omega, radius, delta0, diffusivity=None, diffusion_constant=None,
           percolation_length=None, mean=None, gravity=None, fill=None, law=None,
           rho_s=None, rho_l=None, density_constant=None):
    """Physical inputs -> dimensionless parameters (S, gamma_dot, D, eps,
    Lambda, Pe, Fr, the law's g(c) and the warnings).  Lengths in m or
    strings with a unit ("1mm"), omega in rad/s or "4 rpm", diffusivity in
    m^2/s or "0.1 mm2/s"; law "size" (default), "density" (rho_s, rho_l in
    kg/m^3 and density_constant C_D or percolation_length S_D; dl may be
    None: = ds) or ("size-density", A, B) (docs/model.md s.12).  Raises
    ParameterError with the library's message."""
    ph = Physical()
    lib.gs_physical_default(ctypes.byref(ph))
    ph.law, coef = _law_kind(law)
    ph.law_coef[0], ph.law_coef[1] = coef
    ph.ds = _quantity("ds", ds, _LEN)
    ph.dl = ph.ds if dl is None and ph.law == 2 else _quantity("dl", dl, _LEN)
    for k, v in (("rho_s", rho_s), ("rho_l", rho_l), ("density_constant", density_constant)):
        if v is not None:
            setattr(ph, k, _real(k, v))
    ph.radius = _quantity("radius", radius, _LEN)
    ph.delta0 = _quantity("delta0", delta0, _LEN)
    ph.omega = _quantity("omega", omega, _RATE)
    if diffusivity is not None:
        ph.diffusivity = _quantity("diffusivity", diffusivity, _DIFF)
    if diffusion_constant is not None:
        ph.diffusion_constant = _real("diffusion_constant", diffusion_constant)
    if percolation_length is not None:
        ph.percolation_length = _quantity("percolation_length", percolation_length, _LEN)
    if mean is not None:
        ph.mean = _real("mean", mean)
    if gravity is not None:
        ph.gravity = _real("gravity", gravity)
    if fill is not None:
        ph.fill = _real("fill", fill)
    out = _DerivedC()
    msg = ctypes.create_string_buffer(512)
    if lib.gs_physical_derive(ctypes.byref(ph), ctypes.byref(out), msg, 512) != 0:
        raise ParameterError(msg.value.decode(), 1)
    warn = [lib.gs_warning_text(1 << b).decode() for b in range(32)
            if out.warnings & (1 << b) and lib.gs_warning_text(1 << b)]
    inputs = {k: getattr(ph, k) for k, _ in Physical._fields_}
    inputs["law_coef"] = list(ph.law_coef)
    inputs["law"] = [k for k, v in _LAWS.items() if v == ph.law][0]
    d = Derived(out.S, bool(out.S_from_closure), out.gamma_dot, out.dbar, out.D,
                bool(out.D_from_closure), out.eps, out.lambda_, out.pe, out.lambda_pe,
                out.froude, out.layer_time, out.surface_speed, out.rotation_period, warn,
                inputs, list(out.law), None if out.c_star != out.c_star else out.c_star)
    return d
