/*
 * steady_cmd.c -- `granseg steady`: the steady state of a case solved
 * directly (gs_sim_steady), with the error bar of its Id from the steady
 * states at half and a quarter of the resolution (gs_sim_steady_error).
 * Options are those of `granseg run` that describe the case and its
 * resolution; the outputs are a run's, with one snapshot marked as the
 * steady state (rotation -1: docs/formats.md).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "plotcmd.h"
#include "run.h"

static const char *steady_help =
    "usage: granseg steady [case and resolution options of run] --out DIR\n"
    "                      [--max-rotations R] [--no-error-estimate] [--no-relaxation]\n"
    "                      [--no-figures] [--quiet] [--json]\n"
    "\n"
    "The steady state under constant rotation, solved directly: the fixed point\n"
    "of the time-step map, by Newton with a sparse LU (docs/method.md s.12) --\n"
    "the state long time stepping at the same resolution tends to.  Takes the\n"
    "options of `granseg run` that give the case (--lambda --pe --eps --mean\n"
    "--fill, or the physical --ds --dl --omega --radius --delta0 ...,\n"
    "--calibration) and the resolution (--cells --focus-cells --columns\n"
    "--steps-per-rotation --max-substeps; chosen from the case when not given,\n"
    "as for run but with 40 bands and 64 columns under the focus where Lambda\n"
    "Pe > 20: the steady state lacks the transient's thin layers; --refine K\n"
    "multiplies what is chosen by K),\n"
    "--raster, --quiet, --json, --no-figures, --no-error-estimate.  Not the\n"
    "options of time (--rotations --snapshots --output-every --checkpoint-every\n"
    "--resume) or of modulation (the steady state needs a constant rotation).\n"
    "  --max-rotations R   where Newton fails: time-step 5 rotations and retry,\n"
    "                      then after as many again as stepped (5, 10, 20, 40\n"
    "                      ...), up to R rotations in all (0: no fallback)   [200]\n"
    "  --no-relaxation     skip the e-folding time of the approach (slowest_mode:\n"
    "                      three eigenvalue solves, most of the command's time)\n"
    "\n"
    "Writes DIR/{fields.h5,fields.xmf,id.csv,run.json} as `granseg run` does, with one\n"
    "snapshot and one id.csv row at rotation -1 (the steady state), run.json\n"
    "\"steady\" (method, factorisations, residuals, and slowest_mode: the e-folding\n"
    "time in rotations with which time stepping approaches this state; absent with\n"
    "--no-relaxation) and \"final\" (Id, Id_err);\n"
    "figures map-steady.png, maps.pdf, profile.png.  Prints\n"
    "Id = 0.2984 +- 0.0048 (discretisation).\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure (also: Newton and the time\n"
    "stepping fallback both failed; the outputs are then marked incomplete),\n"
    "2 bad usage or input, 3 interrupted by SIGINT/SIGTERM (during the build or\n"
    "the solve: nothing is written; run the same command again).\n";

void steady_usage(FILE *fp) { fputs(steady_help, fp); }

/* The options of time that a steady state has none of. */
static const char *time_opts[] = {"--rotations", "--snapshots", "--output-every",
                                  "--checkpoint-every", "--resume"};

/* argv without --max-rotations (into *maxrot) and --no-relaxation (*norelax);
 * -1 after a message. */
static int steady_args(int argc, char **argv, char **av, int *ac, double *maxrot, int *norelax)
{
    *ac = 0;
    for (int i = 0; i < argc; i++) {
        for (size_t k = 0; i >= 2 && k < sizeof time_opts / sizeof *time_opts; k++) {
            size_t n = strlen(time_opts[k]);
            if (strncmp(argv[i], time_opts[k], n) == 0 && (argv[i][n] == 0 || argv[i][n] == '=')) {
                cli_msg("%s is an option of run: a steady state has no time (see granseg steady "
                        "--help)", time_opts[k]);
                return -1;
            }
        }
        const char *v;
        if (i >= 2 && (v = cli_opt_value(argc, argv, &i, "--max-rotations"))) {
            if (cli_missing(v) || cli_real("--max-rotations", v, maxrot) != 0) return -1;
            if (!(*maxrot >= 0 && *maxrot <= 1e5)) {
                cli_msg("--max-rotations = %g is out of range: accepted 0 (no fallback) to 1e5",
                        *maxrot);
                return -1;
            }
            continue;
        }
        if (i >= 2 && strcmp(argv[i], "--no-relaxation") == 0) {
            *norelax = 1;
            continue;
        }
        av[(*ac)++] = argv[i];
    }
    return 0;
}

/* A signal during a long phase: nothing is written; EXIT_INTERRUPTED. */
static int steady_interrupted(const char *what, double t0, const char *out)
{
    cli_msg("interrupted by signal %d while %s (%.1f s in); nothing was written to %s "
            "(run the same command again)", (int)cli_stop_signal, what, cli_now() - t0, out);
    return EXIT_INTERRUPTED;
}

int cmd_steady(int argc, char **argv)
{
    char **av = malloc((size_t)(argc + 1) * sizeof *av);
    if (!av) return EXIT_RUNTIME;
    int ac = 0, rc = 0;
    double maxrot = 200;
    run_opts o;
    memset(&o, 0, sizeof o);
    cli_catch_signals(); /* a signal cancels the build and the solve: nothing written */
    int norelax = 0;
    if (steady_args(argc, argv, av, &ac, &maxrot, &norelax) != 0 || parse_run(ac, av, &o) != 0) {
        free(av);
        run_opts_free(&o);
        return EXIT_USAGE;
    }
    free(av);
    if (o.nsp) {
        cli_msg("steady: N species (--sizes) are not solved by the steady solver (bidisperse "
                "only); time-step them with granseg run --sizes");
        run_opts_free(&o);
        return EXIT_USAGE;
    }
    if (o.nph) {
        cli_msg("steady: the steady state needs a constant rotation (no --eps-low, "
                "--forcing-frequency, --schedule, --omega-amplitude or --omega-table)");
        run_opts_free(&o);
        return EXIT_USAGE;
    }
    if (o.p.advection != 1) {
        cli_msg("steady: --advection = %d is not solved directly: accepted 1 (time-step "
                "with run for order 2)", o.p.advection);
        run_opts_free(&o);
        return EXIT_USAGE;
    }
    if (ensure_dir(o.out) != 0 || dir_lock(o.out) != 0) {
        run_opts_free(&o);
        return EXIT_USAGE;
    }
    char stale[4200];
    snprintf(stale, sizeof stale, "%s/run.json", o.out);
    unlink(stale); /* a run.json marks finished output: remove the old one */
    gs_sim *s = NULL;
    double t0 = cli_now();
    gs_status st = gs_sim_new(&o.p, &s);
    if (st == GS_ECANCEL) {
        int irc = steady_interrupted("building the grid", t0, o.out);
        run_opts_free(&o);
        return irc;
    }
    if (st != GS_OK) {
        cli_msg("cannot set up the solver: %s", gs_strerror(st));
        run_opts_free(&o);
        return EXIT_RUNTIME;
    }
    double tb = cli_now() - t0;
    gs_steady_info si;
    st = gs_sim_steady(s, maxrot, &si);
    const char *err = NULL;
    if (st == GS_ECANCEL) {
        gs_sim_free(s);
        int irc = steady_interrupted("solving for the steady state", t0, o.out);
        run_opts_free(&o);
        return irc;
    }
    if (st != GS_OK) {
        err = "Newton did not converge, nor after the time stepping fallback";
        /* GS_ECONV is Newton's own failure here (its generic text names
         * the column solve) */
        cli_msg("steady: %s (%s%s%.4g rotations time-stepped, residual of one step %.2e)", err,
                st == GS_ECONV ? "" : gs_strerror(st), st == GS_ECONV ? "" : "; ",
                si.fallback_rotations, si.residual);
        rc = EXIT_RUNTIME;
    } else if (si.fallback && !o.quiet) {
        cli_msg("steady: Newton did not converge from the mixed state; it did after %.4g "
                "rotations of time stepping", si.fallback_rotations);
    }
    gs_idest ie;
    memset(&ie, 0, sizeof ie);
    ie.err = NAN;
    double te0 = cli_now();
    if (rc == 0 && o.error_estimate && (st = gs_sim_steady_error(s, maxrot, &ie)) == GS_ECANCEL) {
        gs_sim_free(s);
        int irc = steady_interrupted("solving the error estimate's steady states", t0, o.out);
        run_opts_free(&o);
        return irc;
    }
    if (rc == 0 && st != GS_OK) {
        cli_msg("steady: the error estimate failed (%s)", gs_strerror(st));
        err = "the error estimate failed";
        rc = EXIT_RUNTIME;
    }
    gs_relax rx;
    int have_rx = rc == 0 && !norelax && gs_sim_relaxation(s, &rx) == GS_OK;
    if (cli_stop_signal) { /* during the relaxation rate (or just after) */
        gs_sim_free(s);
        int irc = steady_interrupted("computing the relaxation rate", t0, o.out);
        run_opts_free(&o);
        return irc;
    }
    double ts = si.seconds + (cli_now() - te0);
    gs_diag d;
    gs_sim_diag(s, &d);
    /* outputs: one snapshot and one id.csv row at rotation -1 */
    snapshots sn;
    memset(&sn, 0, sizeof sn);
    sn.rx = 2 * o.raster;
    sn.rz = o.raster;
    rowbuf rb;
    memset(&rb, 0, sizeof rb);
    rb.layout = (o.physical ? ID_TIME : 0u) | (o.error_estimate ? ID_ERR : 0u);
    rb.len = id_len(rb.layout);
    gs_diag dr = d;
    dr.t = -GS_TWO_PI;
    int wrote = snap_add(&sn, s) == 0 && row_add(&rb, &dr, o.physical ? o.ph.omega : 1,
                                                  ie.err) == 0;
    if (wrote) {
        sn.rotation[0] = -1;
        rb.v[1] = -1; /* t too */
        if (o.physical) rb.v[ID_COLS] = -1;
    }
    double t2 = cli_now();
    const gs_idest *iep = o.error_estimate && rc == 0 ? &ie : NULL;
    char *pre = run_json(&o, s, &d, iep, &si, have_rx ? &rx : NULL, tb, ts, 0, rc == 0, err);
    size_t nvert = 0, ntopo = 0;
    wrote = wrote && pre && write_fields_h5(o.out, s, &sn, pre, &nvert, &ntopo) == 0;
    free(pre);
    wrote = wrote && write_fields_xmf(o.out, s, &sn, nvert, ntopo) == 0;
    wrote = wrote && write_id_csv(o.out, &rb) == 0;
    double to = cli_now() - t2;
    /* the figures before run.json: a failure while drawing leaves the
     * output marked incomplete */
    double tf = cli_now();
    int drawn = 1;
    if (rc == 0 && wrote && o.figures) {
        plot_opts po;
        plot_opts_default(&po);
        drawn = plot_run_dir(o.out, &po) == 0;
        if (!drawn) err = "cannot draw the figures";
    }
    tf = cli_now() - tf;
    char *js = run_json(&o, s, &d, iep, &si, have_rx ? &rx : NULL, tb, ts, to,
                        rc == 0 && wrote && drawn, err);
    wrote = wrote && js && write_run_json(o.out, js) == 0;
    free(js);
    if ((!wrote || !drawn) && rc == 0) rc = EXIT_RUNTIME;
    if (rc == 0 && !o.quiet) {
        char idt[64];
        cli_fmt_id(idt, sizeof idt, d.id, ie.err);
        if (o.json) {
            cJSON *j = cJSON_CreateObject();
            if (j) {
                cli_json_add_number(j, "Id", d.id);
                if (ie.err == ie.err) cli_json_add_number(j, "Id_err", ie.err);
                else cJSON_AddNullToObject(j, "Id_err");
                cli_json_add_number(j, "mass_rel_err", d.mass_rel_err);
                cli_json_add_number(j, "c_min", d.c_min);
                cli_json_add_number(j, "c_max", d.c_max);
                cli_json_add_number(j, "cells", (double)gs_sim_ncells(s));
                cli_json_add_number(j, "factorisations", si.factorisations);
                cli_json_add_number(j, "step_residual", si.residual);
                cJSON_AddBoolToObject(j, "fallback", si.fallback);
                if (have_rx) {
                    cli_json_add_number(j, "efold_rotations", rx.efold_rotations);
                    cJSON_AddBoolToObject(j, "efold_ill_conditioned", rx.ill_conditioned);
                } else {
                    cJSON_AddNullToObject(j, "efold_rotations");
                }
                cli_json_add_number(j, "seconds", tb + ts);
                cJSON_AddStringToObject(j, "out", o.out);
            }
            cli_json_print(j);
            cJSON_Delete(j);
        } else {
            printf("granseg: steady state of %zu cells in %.3f s (build %.3f s, Newton %.3f s, "
                   "%d factorisations): Id = %s%s, one time step moves it by %.1e, mass "
                   "error %.1e\n"
                   "granseg: wrote %s/{id.csv,fields.h5,fields.xmf,run.json}\n",
                   gs_sim_ncells(s), tb + ts, tb, si.seconds, si.factorisations, idt,
                   o.error_estimate ? " (discretisation)" : "", si.residual, d.mass_rel_err,
                   o.out);
            if (have_rx && !rx.ill_conditioned)
                printf("granseg: time stepping approaches it with an e-folding time of %.3g "
                       "rotations (the slowest mode of the linearised step map)\n",
                       rx.efold_rotations);
            else if (have_rx)
                printf("granseg: the slowest mode of the linearised step map is "
                       "ill-conditioned here: its e-folding time is %.3g rotations, but %.3g "
                       "to %.3g for the state perturbed by 1e-12 (docs/method.md s.12)\n",
                       rx.efold_rotations, rx.efold_lo, rx.efold_hi);
            if (o.figures)
                printf("granseg: drew %s/{map-steady.png,maps.pdf,profile.png} in %.2f s\n",
                       o.out, tf);
        }
    }
    free(rb.v);
    snap_free(&sn);
    gs_sim_free(s);
    run_opts_free(&o);
    return rc;
}
