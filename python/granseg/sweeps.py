"""sweep(cases, processes=N): `granseg sweep` in Python (tools/granseg/sweep.c,
the same steady-state rule and columns as summary.csv)."""
import math
import multiprocessing
import time

import numpy as np

from .core import (DrumSimulation, Error, MultiSimulation, ParameterError, Simulation, TWO_PI,
                   _shape, make_params, params as physical_params)

SUMMARY_COLUMNS = ("index", "lambda", "pe", "eps", "mean", "LambdaPe", "Id_steady",
                   "t_steady", "rot_steady", "rotations", "mass_rel_err", "c_min", "c_max",
                   "wall_s", "status", "reason", "ds", "dl", "radius", "omega", "delta0",
                   "diffusivity", "t_steady_s", "Id_err")
_DTYPE = [(n, "U256" if n in ("status", "reason") else "f8") for n in SUMMARY_COLUMNS]
_PHYS = ("ds", "dl", "radius", "omega", "delta0")


def _case(c):
    """A case (dict, or a (lambda, pe[, eps[, mean]]) tuple) -> model inputs."""
    if not isinstance(c, dict):
        c = dict(zip(("lambda", "pe", "eps", "mean"), c))
    c = dict(c)
    if "lambda_" in c:
        c["lambda"] = c.pop("lambda_")
    shape = c.get("shape")
    if all(k in c for k in _PHYS):
        kw = {k: c[k] for k in _PHYS + ("diffusivity", "diffusion_constant", "mean") if k in c}
        d = physical_params(**kw)
        return dict(lambda_=d.lambda_, pe=d.pe, eps=d.eps, mean=d.inputs["mean"], shape=shape,
                    physical={k: d.inputs[k] for k in _PHYS + ("diffusivity",)})
    if "LambdaPe" in c and "lambda" not in c:
        c["lambda"] = c["LambdaPe"] / c["pe"]
    if "lambda" not in c or "pe" not in c:
        raise ParameterError("a case needs lambda (or LambdaPe) and pe, or ds, dl, radius, "
                             "omega, delta0: got %r" % (c,), 1)
    return dict(lambda_=c["lambda"], pe=c["pe"], eps=c.get("eps", 0.1),
                mean=c.get("mean", 0.5), shape=shape, physical=None)


def _named_law(law):
    """True for the named laws whose Lambda comes from their own inputs."""
    return law == "density" or (isinstance(law, (tuple, list)) and len(law) > 0 and
                                law[0] == "size-density")


def _diag(s):
    """(t, id, mass_rel_err, c_min, c_max) of either solver, as granseg sweep
    reads them: for N species the signed largest species drift, no c_max."""
    if isinstance(s, MultiSimulation):
        d = s._diag()
        m = 0.0
        for v in d.mass_rel_err[:d.nspecies]:
            if abs(v) > abs(m):
                m = v
        return d.t, d.id, m, d.c_min, math.nan
    d = s.diag()
    return d.t, d.id, d.mass_rel_err, d.c_min, d.c_max


def _run_case(job):
    k, case, o = job
    t0 = time.monotonic()
    r = dict.fromkeys(SUMMARY_COLUMNS, math.nan)
    r.update(index=k, lambda_=None, status="failed", reason="")
    r.pop("lambda_")
    r.update({"lambda": case["lambda_"], "pe": case["pe"], "eps": case["eps"],
              "mean": case["mean"], "LambdaPe": case["lambda_"] * case["pe"]})
    try:
        res = dict(o["res"])
        res.setdefault("threads", 1)  # one case per process, as granseg sweep
        drum = case["shape"] != "circle"
        if drum:
            # tools/granseg/sweep.c drum_case: whole rotations, Id sampled every
            # output_every rotations (per samples a rotation), no Id_err
            s = DrumSimulation(case["shape"], case["lambda_"], case["pe"], case["eps"],
                               case["mean"], grid=o["grid"])
            per = max(1, int(round(1 / o["output_every"])))
        elif o["sizes"] is not None:
            s = MultiSimulation(o["sizes"], o["fractions"], case["lambda_"], case["pe"],
                                case["eps"], **res)
            m = s.steps_per_rotation
        else:
            s = Simulation(case["lambda_"], case["pe"], case["eps"], case["mean"],
                           law=o["law"], **res)
            m = s.params["steps_per_rotation"]
        trace = [_diag(s)]
        prev, calm, steady, rot = trace[0][1], 0, False, 0
        while rot < o["max_rotations"] and not steady:
            rot += 1
            if drum:
                for j in range(1, per + 1):
                    s.run_to(((rot - 1) + j / per) * TWO_PI)
                    trace.append(_diag(s))
            else:
                for _ in range(m):
                    s.step()
                    trace.append(_diag(s))
            i = trace[-1][1]
            calm = calm + 1 if abs(i - prev) <= o["tol"] * abs(i) + 1e-12 else 0
            prev = i
            steady = calm >= o["window"] and rot >= o["min_rotations"]
        r["rotations"] = rot
        r["status"] = "ok" if steady else "not_steady"
        if not steady:
            r["reason"] = "Id not steady after %d rotations" % o["max_rotations"]
        last = trace[-1]
        r["Id_steady"], r["mass_rel_err"] = last[1], last[2]
        r["c_min"] = min(1.0, min(d[3] for d in trace))
        if o["sizes"] is None:
            r["c_max"] = max(0.0, max(d[4] for d in trace))
        target, ts = 0.95 * last[1], 0.0
        for a, b in zip(trace, trace[1:]):
            if target <= 0:
                break
            if b[1] < target:
                continue
            f = (target - a[1]) / (b[1] - a[1]) if b[1] > a[1] else 1.0
            ts = a[0] + max(0.0, min(1.0, f)) * (b[0] - a[0])
            break
        r["t_steady"], r["rot_steady"] = ts, ts / TWO_PI
        if o["error_estimate"] and o["sizes"] is None and not drum:
            r["Id_err"] = s.id_error().err
        ph = case["physical"]
        if ph:
            for n in _PHYS:
                r[n] = ph[n]
            r["diffusivity"] = ph["diffusivity"] if ph["diffusivity"] > 0 else math.nan
            r["t_steady_s"] = ts / ph["omega"]
        if isinstance(s, Simulation):
            s.close()
        del s  # a MultiSimulation's handle goes with its last reference
    except Error as e:
        r["status"], r["reason"] = "failed", str(e).replace(",", ";")
        for n in ("Id_steady", "t_steady", "rot_steady", "mass_rel_err", "c_min", "c_max"):
            r[n] = math.nan
    r["wall_s"] = time.monotonic() - t0
    r["shape"] = case["shape"]
    return tuple(r[n] for n in o["columns"])


def sweep(cases, processes=1, tol=2e-4, window=2, min_rotations=4, max_rotations=60,
          error_estimate=True, law=None, sizes=None, fractions=None, shape=None, grid=100,
          output_every=0.05, **res):
    """Run every case from the mixed state until Id is steady, as `granseg
    sweep` does, in `processes` worker processes.  cases: dicts with lambda
    (or LambdaPe), pe, eps [0.1], mean [0.5] -- or physical ds, dl, radius,
    omega, delta0 (SI) -- or (lambda, pe[, eps[, mean]]) tuples.  law: the
    segregation law of every case, as Simulation's (`--law`); "density" and
    ("size-density", A, B) need lambda, pe cases.  sizes, fractions: every
    case an N-species mixture (`--sizes --fractions`, MultiSimulation), with
    lambda, pe[, eps] cases, no mean, the size law; Id_steady is then the
    N-species Id, mass_rel_err the largest species drift, c_max and Id_err
    nan.  shape: the drum of every case (`--shape`: "circle", "square",
    "polygon:N", "rectangle:A", "ellipse:B", "file:PATH"), a case dict's "shape" its own
    (None or absent: the sweep's shape, else the circle), as `granseg sweep`'s
    case-file column; non-circular cases run DrumSimulation at grid cells
    across the circumradius (`--grid`) in whole rotations with the same
    steady-state rule, Id sampled every output_every rotations for t_steady
    (`--output-every`), Id_err nan; they take the size law only, no sizes.
    **res: the resolution keywords of Simulation; each case runs on one
    thread (threads=1; with processes > 1 nothing else is accepted, as
    OpenMP does not survive the workers' fork).
    Returns a numpy structured array with the columns of summary.csv
    (SUMMARY_COLUMNS), and, when any case is not a circle, a last column
    shape (as the CLI's summary.csv)."""
    if not (0 < tol < 1):
        raise ParameterError("tol = %r is out of range: accepted 0 < tol < 1" % (tol,), 1)
    ints = (int, np.integer)
    if not (isinstance(window, ints) and 1 <= window <= 1000):
        raise ParameterError("window = %r is out of range: accepted 1 to 1000" % (window,), 1)
    if not (isinstance(max_rotations, ints) and 1 <= max_rotations <= 100000):
        raise ParameterError("max_rotations = %r is out of range: accepted 1 to 100000"
                             % (max_rotations,), 1)
    if not (isinstance(min_rotations, ints) and 1 <= min_rotations <= max_rotations):
        raise ParameterError("min_rotations = %r is out of range: accepted 1 to max_rotations "
                             "= %d" % (min_rotations, max_rotations), 1)
    if (sizes is None) != (fractions is None):
        raise ParameterError("sizes and fractions: give both or neither", 1)
    if sizes is not None:
        if law is not None:
            raise ParameterError("law = %r: N-species cases take the size law only" % (law,), 1)
        # checks sizes, fractions now; one thread, so that no OpenMP team
        # exists in this process when the pool forks (libgomp hangs there)
        MultiSimulation(sizes, fractions, 1.0, 5.0, cells=4, columns=8,
                        steps_per_rotation=8, threads=1)
        sizes, fractions = list(sizes), list(fractions)
    elif law is not None:
        make_params(law=law)  # checks the law now, not in every worker
    if not (isinstance(grid, ints) and 8 <= grid <= 1000):
        raise ParameterError("grid = %r is out of range: accepted 8 to 1000 cells across the "
                             "circumradius" % (grid,), 1)
    if not (isinstance(output_every, (int, float)) and 0 < output_every <= max_rotations):
        raise ParameterError("output_every = %r is out of range: accepted 0 < output_every <= "
                             "max_rotations" % (output_every,), 1)
    o = dict(tol=tol, window=window, min_rotations=min_rotations,
             max_rotations=max_rotations, error_estimate=error_estimate, res=res,
             law=law, sizes=sizes, fractions=fractions, grid=grid, output_every=output_every)
    jobs = []
    shaped = False
    for k, c in enumerate(cases):
        cc = _case(c)
        own = cc["shape"] not in (None, "")  # an empty field: the sweep's shape
        cc["shape"] = cc["shape"] if own else ("circle" if shape is None else shape)
        if cc["shape"] != "circle":
            where = "case %d: " % k if own else ""
            try:
                _shape(cc["shape"])  # checked now, not in a worker
            except (ParameterError, TypeError) as e:
                raise ParameterError(where + str(e), 1) from None
            if sizes is not None or law not in (None, "size"):
                raise ParameterError("%sshape %s: drum cases take the size law and time "
                                     "stepping only (no sizes, no law)" % (where, cc["shape"]), 1)
            shaped = True
        if cc["physical"] and (sizes is not None or _named_law(law)):
            raise ParameterError("case %d: %s needs the cases as lambda, pe[, eps] (a physical "
                                 "case is refused)" % (k, "sizes" if sizes is not None
                                                       else "law = %r" % (law,)), 1)
        has_mean = "mean" in c if isinstance(c, dict) else len(c) > 3
        if sizes is not None and has_mean:
            raise ParameterError("case %d: N-species cases take fractions instead of mean" % k, 1)
        jobs.append((k, cc, o))
    o["columns"] = SUMMARY_COLUMNS + (("shape",) if shaped else ())
    if processes is None or processes <= 0:
        processes = multiprocessing.cpu_count()
    if processes == 1 or len(jobs) <= 1:
        rows = [_run_case(j) for j in jobs]
    else:
        # each worker is forked and builds its grids on one thread: OpenMP
        # after fork deadlocks in libgomp when this process has run a team
        # (any Simulation built here with threads other than 1)
        if o["res"].get("threads", 1) != 1:
            raise ParameterError("threads = %r with processes = %d: the cases run one per "
                                 "process on one thread each (OpenMP does not survive "
                                 "fork); give threads=1, or processes=1"
                                 % (o["res"]["threads"], processes), 1)
        with multiprocessing.get_context("fork").Pool(processes) as pool:
            rows = pool.map(_run_case, jobs, chunksize=1)
    return np.array(rows, dtype=_DTYPE + ([("shape", "U256")] if shaped else []))
