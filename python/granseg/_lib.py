"""ctypes binding of libgranseg (include/granseg.h): the structures and the
functions the package uses, and where the shared library is found.

The library is looked up, in order:
  1. the path in the environment variable GRANSEG_LIB (a file);
  2. libgranseg.so* next to this package (a copy placed there by hand);
  3. installed by `cmake --install` (PREFIX/LIBDIR/python3.X/dist-packages/
     granseg): PREFIX/LIBDIR/libgranseg.so.0 beside it;
  4. build/libgranseg.so of the source tree this package sits in
     (python/granseg -> ../../build), the layout of a fresh checkout;
  5. the system's library path (ctypes.util.find_library("granseg")).
"""
import ctypes
import ctypes.util
import glob
import os

c_double, c_int, c_size_t, c_long = ctypes.c_double, ctypes.c_int, ctypes.c_size_t, ctypes.c_long
P = ctypes.POINTER


class Params(ctypes.Structure):
    _fields_ = [("lambda_", c_double), ("pe", c_double), ("eps", c_double),
                ("mean", c_double), ("fill", c_double),
                ("cells", c_int), ("columns", c_int), ("steps_per_rotation", c_int),
                ("bed_cells_per_step", c_int), ("quad_nodes", c_int),
                ("max_substeps", c_int), ("threads", c_int), ("advection", c_int),
                ("focus_cells", c_int),
                ("focus_x", c_double), ("focus_width", c_double), ("law", c_double * 4)]


class Diag(ctypes.Structure):
    _fields_ = [("t", c_double), ("id", c_double), ("mass_rel_err", c_double),
                ("c_min", c_double), ("c_max", c_double)]


class Stats(ctypes.Structure):
    _fields_ = [("ncells", c_size_t), ("nlayer", c_size_t), ("nnz", c_size_t),
                ("build_seconds", c_double), ("area_rel_err", c_double), ("dt", c_double)]


class IdEst(ctypes.Structure):
    _fields_ = [("id", c_double), ("id_half", c_double), ("id_quarter", c_double),
                ("err", c_double), ("order", c_double), ("extrapolated", c_double),
                ("id_space_half", c_double)]


class SteadyInfo(ctypes.Structure):
    _fields_ = [("iterations", c_int), ("factorisations", c_int), ("stages", c_int),
                ("unknowns", c_long), ("nnz", c_long), ("newton_residual", c_double),
                ("residual", c_double), ("seconds", c_double), ("fallback", c_int),
                ("fallback_rotations", c_double)]


class Relax(ctypes.Structure):
    _fields_ = [("mu_re", c_double), ("mu_im", c_double), ("per_rotation", c_double),
                ("efold_rotations", c_double), ("ritz_residual", c_double),
                ("efold_lo", c_double), ("efold_hi", c_double), ("ill_conditioned", c_int)]


MAX_SPECIES = 16


class MDiag(ctypes.Structure):
    _fields_ = [("t", c_double), ("nspecies", c_int), ("id", c_double),
                ("id_species", c_double * MAX_SPECIES), ("mass_rel_err", c_double * MAX_SPECIES),
                ("sum_err", c_double), ("c_min", c_double)]


class Physical(ctypes.Structure):
    _fields_ = [("ds", c_double), ("dl", c_double), ("radius", c_double),
                ("omega", c_double), ("delta0", c_double), ("diffusivity", c_double),
                ("diffusion_constant", c_double), ("percolation_length", c_double),
                ("mean", c_double), ("gravity", c_double), ("fill", c_double),
                ("law", c_int), ("rho_s", c_double), ("rho_l", c_double),
                ("density_constant", c_double), ("law_coef", c_double * 2)]


class Derived(ctypes.Structure):
    _fields_ = [("S", c_double), ("S_from_closure", c_int), ("gamma_dot", c_double),
                ("dbar", c_double), ("D", c_double), ("D_from_closure", c_int),
                ("eps", c_double), ("lambda_", c_double), ("pe", c_double),
                ("lambda_pe", c_double), ("froude", c_double), ("layer_time", c_double),
                ("surface_speed", c_double), ("rotation_period", c_double),
                ("warnings", ctypes.c_uint), ("law", c_double * 4), ("c_star", c_double)]


class Shape(ctypes.Structure):
    _fields_ = [("kind", c_int), ("sides", c_int), ("ratio", c_double), ("nv", c_int),
                ("vx", P(c_double)), ("vz", P(c_double))]


class Lobes(ctypes.Structure):
    _fields_ = [("dominant_mode", c_int), ("peak_mode", c_int), ("strength", c_double),
                ("rms", c_double), ("power", c_double * 17)]


class DrumOpts(ctypes.Structure):
    _fields_ = [("shape", Shape), ("cells", c_int), ("columns", c_int), ("levels", c_int),
                ("cfl", c_double), ("seg_every", c_int), ("method", c_int)]


# the signatures: (name, restype, argtypes)
_SIGS = [
    ("gs_strerror", ctypes.c_char_p, [c_int]),
    ("gs_version", ctypes.c_char_p, []),
    ("gs_params_default", None, [P(Params)]),
    ("gs_params_check", c_int, [P(Params), ctypes.c_char_p, c_size_t]),
    ("gs_params_auto", c_int, [P(Params), ctypes.c_char_p, c_size_t]),
    ("gs_params_auto_steady", c_int, [P(Params), ctypes.c_char_p, c_size_t]),
    ("gs_params_refine", c_int, [P(Params), c_int, P(Params)]),
    ("gs_sim_new", c_int, [P(Params), P(ctypes.c_void_p)]),
    ("gs_sim_free", None, [ctypes.c_void_p]),
    ("gs_sim_step", c_int, [ctypes.c_void_p]),
    ("gs_sim_run_to", c_int, [ctypes.c_void_p, c_double]),
    ("gs_sim_time", c_double, [ctypes.c_void_p]),
    ("gs_sim_steps", c_long, [ctypes.c_void_p]),
    ("gs_sim_params", P(Params), [ctypes.c_void_p]),
    ("gs_sim_ncells", c_size_t, [ctypes.c_void_p]),
    ("gs_sim_conc", P(c_double), [ctypes.c_void_p]),
    ("gs_sim_area", P(c_double), [ctypes.c_void_p]),
    ("gs_sim_xc", P(c_double), [ctypes.c_void_p]),
    ("gs_sim_zc", P(c_double), [ctypes.c_void_p]),
    ("gs_sim_layer", P(ctypes.c_ubyte), [ctypes.c_void_p]),
    ("gs_sim_band", P(c_int), [ctypes.c_void_p]),
    ("gs_sim_set_conc", c_int, [ctypes.c_void_p, P(c_double)]),
    ("gs_sim_mass0", c_double, [ctypes.c_void_p]),
    ("gs_sim_diag", None, [ctypes.c_void_p, P(Diag)]),
    ("gs_sim_stats", None, [ctypes.c_void_p, P(Stats)]),
    ("gs_sim_locate", c_long, [ctypes.c_void_p, c_double, c_double]),
    ("gs_sim_cell_polygon", c_int, [ctypes.c_void_p, c_size_t, c_int, P(c_double),
                                    P(c_double), c_size_t, P(c_size_t)]),
    ("gs_sim_steady", c_int, [ctypes.c_void_p, c_double, P(SteadyInfo)]),
    ("gs_sim_steady_error", c_int, [ctypes.c_void_p, c_double, P(IdEst)]),
    ("gs_sim_relaxation", c_int, [ctypes.c_void_p, P(Relax)]),
    ("gs_errest_new", c_int, [ctypes.c_void_p, P(ctypes.c_void_p)]),
    ("gs_errest_run_to", c_int, [ctypes.c_void_p, c_double]),
    ("gs_errest_eval", c_int, [ctypes.c_void_p, c_double, P(IdEst)]),
    ("gs_errest_free", None, [ctypes.c_void_p]),
    ("gs_physical_default", None, [P(Physical)]),
    ("gs_kappa_sizes", c_int, [c_int, P(c_double), P(c_double)]),
    ("gs_msim_new", c_int, [P(Params), c_int, P(c_double), P(c_double), P(ctypes.c_void_p)]),
    ("gs_msim_free", None, [ctypes.c_void_p]),
    ("gs_msim_run_to", c_int, [ctypes.c_void_p, c_double]),
    ("gs_msim_step", c_int, [ctypes.c_void_p]),
    ("gs_msim_ncells", c_size_t, [ctypes.c_void_p]),
    ("gs_msim_time", c_double, [ctypes.c_void_p]),
    ("gs_msim_conc", P(c_double), [ctypes.c_void_p, c_int]),
    ("gs_msim_area", P(c_double), [ctypes.c_void_p]),
    ("gs_msim_diag", None, [ctypes.c_void_p, P(MDiag)]),
    ("gs_msim_mean_diameter", c_int, [ctypes.c_void_p, P(c_double), P(c_double)]),
    ("gs_shape_check", c_int, [P(Shape), ctypes.c_char_p, c_size_t]),
    ("gs_drum_opts_default", None, [P(DrumOpts)]),
    ("gs_drum_opts_check", c_int, [P(DrumOpts), ctypes.c_char_p, c_size_t]),
    ("gs_drum_new", c_int, [P(Params), P(DrumOpts), P(ctypes.c_void_p), ctypes.c_char_p,
                            c_size_t]),
    ("gs_drum_free", None, [ctypes.c_void_p]),
    ("gs_drum_run_to", c_int, [ctypes.c_void_p, c_double]),
    ("gs_drum_diag", None, [ctypes.c_void_p, P(Diag)]),
    ("gs_drum_time", c_double, [ctypes.c_void_p]),
    ("gs_drum_steps", c_long, [ctypes.c_void_p]),
    ("gs_drum_steps_per_rotation", c_long, [ctypes.c_void_p]),
    ("gs_drum_ncells", c_size_t, [ctypes.c_void_p]),
    ("gs_drum_conc", P(c_double), [ctypes.c_void_p]),
    ("gs_drum_area", P(c_double), [ctypes.c_void_p]),
    ("gs_drum_xc", P(c_double), [ctypes.c_void_p]),
    ("gs_drum_yc", P(c_double), [ctypes.c_void_p]),
    ("gs_drum_area_total", c_double, [ctypes.c_void_p]),
    ("gs_drum_mass0", c_double, [ctypes.c_void_p]),
    ("gs_drum_locate", c_long, [ctypes.c_void_p, c_double, c_double]),
    ("gs_drum_chord", None, [ctypes.c_void_p, c_double, P(c_double), P(c_double), P(c_double)]),
    ("gs_drum_lobes", None, [ctypes.c_void_p, P(Lobes)]),
    ("gs_law_named", c_int, [c_int, P(c_double), P(c_double)]),
    ("gs_law_no_segregation", c_int, [P(c_double), P(c_double), c_int]),
    ("gs_physical_derive", c_int, [P(Physical), P(Derived), ctypes.c_char_p, c_size_t]),
    ("gs_warning_text", ctypes.c_char_p, [ctypes.c_uint]),
]


def _candidates():
    env = os.environ.get("GRANSEG_LIB")
    if env:
        return [env]
    here = os.path.dirname(os.path.abspath(__file__))
    out = sorted(glob.glob(os.path.join(here, "libgranseg.so*")))
    parts = here.split(os.sep)
    if len(parts) > 3 and parts[-3].startswith("python3") and parts[-2] in (
            "dist-packages", "site-packages"):
        out.append(os.path.join(here, "..", "..", "..", "libgranseg.so.0"))
    out += [os.path.join(here, "..", "..", "build", "libgranseg.so")]
    found = ctypes.util.find_library("granseg")
    if found:
        out.append(found)
    return out


def _load():
    tried = []
    for path in _candidates():
        if os.path.sep in path and not os.path.exists(path):
            tried.append(path + " (no such file)")
            continue
        try:
            lib = ctypes.CDLL(path)
        except OSError as e:
            tried.append("%s (%s)" % (path, e))
            continue
        for name, res, args in _SIGS:
            fn = getattr(lib, name)
            fn.restype = res
            fn.argtypes = args
        lib.path = path
        return lib
    raise ImportError("granseg: libgranseg not found; build it (cmake --build build) or "
                      "set GRANSEG_LIB to its path.  Tried: " + "; ".join(tried))


lib = _load()
