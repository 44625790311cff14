/*
 * main.c -- the granseg command-line tool.  It parses arguments into a
 * gs_params, calls the library, and writes the output files.
 *
 *   granseg run --lambda 1 --pe 5 --eps 0.1 --rotations 8 --out DIR ...
 *   granseg plot DIR | plot-sweep FILE.csv OUT.png | movie | figures OUTDIR
 *   granseg --help | --version
 *
 * Exit codes: 0 success, 1 runtime failure, 2 bad usage or input.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "plotcmd.h"

#define TWO_PI (2 * 3.14159265358979323846)
#define MAX_SNAP 256

static const char *usage_text =
    "usage: granseg run [options] --out DIR\n"
    "       granseg params --ds L --dl L --omega W --radius L --delta0 L [--json]\n"
    "       granseg plot DIR [--cmap seq|div] [--streamlines] [--closeup] [--width PX]\n"
    "       granseg plot-sweep FILE.csv OUT.png|svg|pdf\n"
    "       granseg movie [--lambda L --pe P --eps E --rotations R] --out FILE.gif\n"
    "       granseg figures OUTDIR [--quick]    (the paper's figures, docs/gallery.md)\n"
    "       granseg --help | --version\n"
    "\n"
    "Size segregation of a 1:1 (or any) bidisperse mixture in a half-full\n"
    "rotating drum (Schlick et al., J. Fluid Mech. 2015).  Starts mixed\n"
    "(c = mean everywhere) and writes id.csv, fields.h5 and run.json to DIR,\n"
    "and the figures: a concentration map per snapshot (map-r<R>.png and\n"
    "maps.pdf), id.png and profile.png (docs/formats.md).  `plot DIR` redraws\n"
    "them from the files; `figures` redraws the paper's figures (docs/gallery.md).\n"
    "\n"
    "model (dimensionless):\n"
    "  --lambda L          segregation / advection, L >= 0          [1]\n"
    "  --pe P              Peclet number, advection / diffusion > 0 [5]\n"
    "  --eps E             flowing-layer depth delta0/R0, (0, 0.5]  [0.1]\n"
    "  --mean C            mean small-particle concentration (0, 1) [0.5]\n"
    "physical (instead of --lambda/--pe/--eps; see granseg params --help):\n"
    "  --ds L --dl L       small and large grain diameters (e.g. 1mm, 3mm)\n"
    "  --radius L          drum radius R0 (e.g. 140mm)\n"
    "  --omega W           rotation rate (rad/s, rpm, rev/s)\n"
    "  --delta0 L          maximum flowing-layer depth (measured; an input)\n"
    "  --diffusivity D     D (mm2/s, m2/s), or --diffusion-constant C  [0.042]\n"
    "run:\n"
    "  --rotations R       length of the run in rotations           [8]\n"
    "  --output-every R    id.csv interval in rotations             [0.05]\n"
    "  --snapshots LIST    rotations at which fields are saved\n"
    "                      (comma separated)          [0.25,0.5,1,4,8]\n"
    "  --out DIR           output directory (created if missing)\n"
    "  --raster N          also save each snapshot on a 2N x N raster  [200]\n"
    "  --quiet             print nothing on success\n"
    "  --no-figures        do not draw the maps and plots\n"
    "resolution (defaults from the convergence study, docs/method.md):\n"
    "  --cells N           cells across the flowing layer           [40]\n"
    "  --columns N         flowing-layer columns along x            [64]\n"
    "  --steps-per-rotation M  time steps per rotation              [200]\n"
    "  --bed-cells-per-step K  bed cells moved per step             [1]\n"
    "  --max-substeps K    column sub-steps per half step, cap      [256]\n"
    "  --quad-nodes K      Gauss nodes per piece of the remap       [6]\n"
    "  --threads K         threads for building the matrix (0 = all) [0]\n"
    "\n"
    "Exit status: 0 success, 1 runtime failure, 2 bad usage or input.\n";

typedef struct {
    gs_params p;
    gs_physical ph;
    gs_derived d;
    int physical;
    double rotations, output_every;
    double snaps[MAX_SNAP];
    int nsnap, raster, quiet, figures;
    const char *out;
} run_opts;

static int parse_run(int argc, char **argv, run_opts *o)
{
    gs_params_default(&o->p);
    o->rotations = 8;
    o->output_every = 0.05;
    double def[] = {0.25, 0.5, 1, 4, 8};
    o->nsnap = 5;
    memcpy(o->snaps, def, sizeof def);
    o->raster = 200;
    o->quiet = 0;
    o->figures = 1;
    o->out = NULL;
    int snaps_given = 0;
    unsigned seen = 0, model = 0;
    gs_physical_default(&o->ph);
    for (int i = 2; i < argc; i++) {
        const char *v;
        int rc = phys_flag(argc, argv, &i, &o->ph, &seen);
        if (rc < 0) return -1;
        if (rc > 0) continue;
        if (strcmp(argv[i], "--lambda") == 0 || strncmp(argv[i], "--lambda=", 9) == 0 ||
            strcmp(argv[i], "--pe") == 0 || strncmp(argv[i], "--pe=", 5) == 0 ||
            strcmp(argv[i], "--eps") == 0 || strncmp(argv[i], "--eps=", 6) == 0)
            model = 1;
        if ((v = cli_opt_value(argc, argv, &i, "--lambda"))) rc = cli_real("--lambda", v, &o->p.lambda);
        else if ((v = cli_opt_value(argc, argv, &i, "--pe"))) rc = cli_real("--pe", v, &o->p.pe);
        else if ((v = cli_opt_value(argc, argv, &i, "--eps"))) rc = cli_real("--eps", v, &o->p.eps);
        else if ((v = cli_opt_value(argc, argv, &i, "--mean"))) rc = cli_real("--mean", v, &o->p.mean);
        else if ((v = cli_opt_value(argc, argv, &i, "--rotations"))) rc = cli_real("--rotations", v, &o->rotations);
        else if ((v = cli_opt_value(argc, argv, &i, "--output-every"))) rc = cli_real("--output-every", v, &o->output_every);
        else if ((v = cli_opt_value(argc, argv, &i, "--snapshots"))) {
            rc = cli_list("--snapshots", v, o->snaps, MAX_SNAP, &o->nsnap);
            snaps_given = 1;
        }
        else if ((v = cli_opt_value(argc, argv, &i, "--out"))) o->out = v;
        else if ((v = cli_opt_value(argc, argv, &i, "--raster"))) rc = cli_int("--raster", v, &o->raster);
        else if ((v = cli_opt_value(argc, argv, &i, "--cells"))) rc = cli_int("--cells", v, &o->p.cells);
        else if ((v = cli_opt_value(argc, argv, &i, "--columns"))) rc = cli_int("--columns", v, &o->p.columns);
        else if ((v = cli_opt_value(argc, argv, &i, "--steps-per-rotation"))) rc = cli_int("--steps-per-rotation", v, &o->p.steps_per_rotation);
        else if ((v = cli_opt_value(argc, argv, &i, "--bed-cells-per-step"))) rc = cli_int("--bed-cells-per-step", v, &o->p.bed_cells_per_step);
        else if ((v = cli_opt_value(argc, argv, &i, "--max-substeps"))) rc = cli_int("--max-substeps", v, &o->p.max_substeps);
        else if ((v = cli_opt_value(argc, argv, &i, "--quad-nodes"))) rc = cli_int("--quad-nodes", v, &o->p.quad_nodes);
        else if ((v = cli_opt_value(argc, argv, &i, "--threads"))) rc = cli_int("--threads", v, &o->p.threads);
        else if (strcmp(argv[i], "--quiet") == 0) o->quiet = 1;
        else if (strcmp(argv[i], "--no-figures") == 0) o->figures = 0;
        else {
            cli_msg("unknown option '%s' (see granseg --help)", argv[i]);
            return -1;
        }
        if (rc) return -1;
    }
    o->physical = seen != 0;
    if (o->physical && model) {
        cli_msg("give either --lambda/--pe/--eps or the physical parameters "
                "(--ds, --dl, --radius, --omega, --delta0, ...), not both");
        return -1;
    }
    if (o->physical) {
        o->ph.mean = o->p.mean;
        if (phys_finish(&o->ph, seen, &o->d) != 0) return -1;
        o->p.lambda = o->d.lambda;
        o->p.pe = o->d.pe;
        o->p.eps = o->d.eps;
    }
    char msg[256];
    if (gs_params_check(&o->p, msg, sizeof msg) != GS_OK) {
        /* name the flag as the user typed it */
        for (char *c = msg; *c && *c != ' '; c++) if (*c == '_') *c = '-';
        cli_msg("--%s", msg);
        return -1;
    }
    if (!(o->rotations > 0 && o->rotations <= 1e5)) {
        cli_msg("--rotations = %g is out of range: accepted 0 < rotations <= 1e5", o->rotations);
        return -1;
    }
    if (!(o->output_every > 0 && o->output_every <= o->rotations)) {
        cli_msg("--output-every = %g is out of range: accepted 0 < output-every <= rotations (%g)",
                o->output_every, o->rotations);
        return -1;
    }
    if (o->raster < 0 || o->raster > 4000) {
        cli_msg("--raster = %d is out of range: accepted 0 to 4000 (0 = none)", o->raster);
        return -1;
    }
    int k = 0;
    for (int j = 0; j < o->nsnap; j++) {
        double r = o->snaps[j];
        if (!(r >= 0 && r <= o->rotations)) {
            if (!snaps_given) continue; /* defaults beyond the run are dropped */
            cli_msg("--snapshots: %g is out of range: accepted 0 to rotations (%g)", r, o->rotations);
            return -1;
        }
        o->snaps[k++] = r;
    }
    o->nsnap = k;
    if (!o->out) {
        cli_msg("run needs --out DIR");
        return -1;
    }
    return 0;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One id.csv row; with physical inputs a last column time_s = t / omega. */
static void csv_row(FILE *fp, const gs_diag *d, double omega)
{
    fprintf(fp, "%.10g,%.10g,%.10g,%.6e,%.10g,%.10g", d->t / TWO_PI, d->t, d->id,
            d->mass_rel_err, d->c_min, d->c_max);
    if (omega > 0) fprintf(fp, ",%.10g", d->t / omega);
    fputc('\n', fp);
}

static char *run_json(const run_opts *o, const gs_sim *s, const gs_diag *d,
                      double tb, double ts, double to, int complete,
                      const char *error)
{
    const gs_params *p = gs_sim_params(s);
    gs_stats st;
    gs_sim_stats(s, &st);
    cJSON *j = cJSON_CreateObject(), *q = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "granseg_version", gs_version());
    cJSON_AddStringToObject(j, "command", "run");
    cJSON_AddBoolToObject(j, "complete", complete);
    if (error) cJSON_AddStringToObject(j, "error", error);
    cJSON_AddNumberToObject(q, "lambda", p->lambda);
    cJSON_AddNumberToObject(q, "pe", p->pe);
    cJSON_AddNumberToObject(q, "eps", p->eps);
    cJSON_AddNumberToObject(q, "mean", p->mean);
    cJSON_AddNumberToObject(q, "LambdaPe", p->lambda * p->pe);
    cJSON_AddNumberToObject(q, "rotations", o->rotations);
    cJSON_AddNumberToObject(q, "output_every", o->output_every);
    cJSON_AddNumberToObject(q, "cells", p->cells);
    cJSON_AddNumberToObject(q, "columns", p->columns);
    cJSON_AddNumberToObject(q, "steps_per_rotation", p->steps_per_rotation);
    cJSON_AddNumberToObject(q, "bed_cells_per_step", p->bed_cells_per_step);
    cJSON_AddNumberToObject(q, "max_substeps", p->max_substeps);
    cJSON_AddNumberToObject(q, "quad_nodes", p->quad_nodes);
    cJSON_AddItemToObject(j, "parameters", q);
    if (o->physical) cJSON_AddItemToObject(j, "physical", phys_json(&o->ph, &o->d));
    cJSON *g = cJSON_CreateObject();
    cJSON_AddNumberToObject(g, "ncells", (double)st.ncells);
    cJSON_AddNumberToObject(g, "nlayer", (double)st.nlayer);
    cJSON_AddNumberToObject(g, "matrix_nnz", (double)st.nnz);
    cJSON_AddNumberToObject(g, "area_rel_err", st.area_rel_err);
    cJSON_AddNumberToObject(g, "dt", st.dt);
    cJSON_AddItemToObject(j, "grid", g);
    cJSON *t = cJSON_CreateObject();
    cJSON_AddNumberToObject(t, "build", tb);
    cJSON_AddNumberToObject(t, "solve", ts);
    cJSON_AddNumberToObject(t, "output", to);
    cJSON_AddItemToObject(j, "timings_s", t);
    cJSON *f = cJSON_CreateObject();
    cJSON_AddNumberToObject(f, "rotation", d->t / TWO_PI);
    cJSON_AddNumberToObject(f, "t", d->t);
    if (o->physical) cJSON_AddNumberToObject(f, "time_s", d->t / o->ph.omega);
    cJSON_AddNumberToObject(f, "Id", d->id);
    cJSON_AddNumberToObject(f, "mass_rel_err", d->mass_rel_err);
    cJSON_AddNumberToObject(f, "c_min", d->c_min);
    cJSON_AddNumberToObject(f, "c_max", d->c_max);
    cJSON_AddItemToObject(j, "final", f);
    char *txt = cJSON_Print(j);
    cJSON_Delete(j);
    return txt;
}

static int cmd_run(int argc, char **argv)
{
    run_opts o;
    if (parse_run(argc, argv, &o) != 0) return EXIT_USAGE;
    if (ensure_dir(o.out) != 0) return EXIT_USAGE;
    char stale[4200];
    snprintf(stale, sizeof stale, "%s/run.json", o.out);
    unlink(stale); /* a run.json marks a finished run: remove the old one */

    double t0 = cli_now();
    gs_sim *s;
    gs_status st = gs_sim_new(&o.p, &s);
    if (st != GS_OK) {
        cli_msg("cannot set up the solver: %s", gs_strerror(st));
        return EXIT_RUNTIME;
    }
    double tb = cli_now() - t0;
    gs_stats gst;
    gs_sim_stats(s, &gst);
    long total = lround(o.rotations * TWO_PI / gst.dt);
    long every = lround(o.output_every * TWO_PI / gst.dt);
    if (every < 1) every = 1;
    long snap_steps[MAX_SNAP];
    qsort(o.snaps, (size_t)o.nsnap, sizeof(double), cmp_d);
    for (int j = 0; j < o.nsnap; j++) snap_steps[j] = lround(o.snaps[j] * TWO_PI / gst.dt);

    snapshots sn = {0};
    sn.rx = 2 * o.raster;
    sn.rz = o.raster;
    atomic_file csv;
    if (afile_open(&csv, o.out, "id.csv") != 0) {
        gs_sim_free(s);
        return EXIT_USAGE;
    }
    FILE *fp = csv.fp;
    fputs(o.physical ? "rotation,t,Id,mass_rel_err,c_min,c_max,time_s\n"
                     : "rotation,t,Id,mass_rel_err,c_min,c_max\n", fp);
    gs_diag d;
    gs_sim_diag(s, &d);
    csv_row(fp, &d, o.physical ? o.ph.omega : 0);
    int js = 0, rc = 0;
    const char *err = NULL;
    double t1 = cli_now();
    for (long n = 0;; n++) {
        while (js < o.nsnap && snap_steps[js] == n) {
            if (snap_add(&sn, s) != 0) { err = "out of memory"; break; }
            js++;
        }
        if (err || n == total) break;
        st = gs_sim_step(s);
        if (st != GS_OK) { err = gs_strerror(st); break; }
        if ((n + 1) % every == 0 || n + 1 == total) {
            gs_sim_diag(s, &d);
            csv_row(fp, &d, o.physical ? o.ph.omega : 0);
        }
    }
    double ts = cli_now() - t1;
    gs_sim_diag(s, &d);
    if (err) {
        cli_msg("run stopped at rotation %.4g: %s", d.t / TWO_PI, err);
        rc = EXIT_RUNTIME;
    }
    if (sn.nsnap == 0 || (snap_steps[sn.nsnap - 1] != gs_sim_steps(s)))
        if (snap_add(&sn, s) != 0) rc = EXIT_RUNTIME;
    double t2 = cli_now();
    char *pre = run_json(&o, s, &d, tb, ts, 0, !err, err);
    if (write_fields_h5(o.out, s, &sn, pre) != 0) rc = EXIT_RUNTIME;
    free(pre);
    if (afile_commit(&csv) != 0) rc = EXIT_RUNTIME;
    double to = cli_now() - t2;
    char *js_txt = run_json(&o, s, &d, tb, ts, to, !err && rc == 0, err);
    if (write_run_json(o.out, js_txt) != 0) rc = EXIT_RUNTIME;
    free(js_txt);
    double tf = cli_now();
    if (rc == 0 && o.figures) {
        plot_opts po;
        plot_opts_default(&po);
        if (plot_run_dir(o.out, &po) != 0) rc = EXIT_RUNTIME;
    }
    tf = cli_now() - tf;
    if (rc == 0 && !o.quiet)
        printf("granseg: %d-cell run of %.4g rotations in %.3f s (build %.3f s): "
               "Id = %.6f, mass error %.1e, c in [%.6f, %.6f]\n"
               "granseg: wrote %s/{id.csv,fields.h5,run.json}\n",
               (int)gst.ncells, d.t / TWO_PI, tb + ts, tb, d.id, d.mass_rel_err,
               d.c_min, d.c_max, o.out);
    if (rc == 0 && !o.quiet && o.figures)
        printf("granseg: drew %s/{map-r*.png,maps.pdf,id.png,profile.png} in %.2f s\n",
               o.out, tf);
    snap_free(&sn);
    gs_sim_free(s);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage_text, stderr);
        return EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("granseg %s\n", gs_version());
        return 0;
    }
    if (strcmp(argv[1], "run") == 0) return cmd_run(argc, argv);
    if (strcmp(argv[1], "params") == 0) return cmd_params(argc, argv);
    if (strcmp(argv[1], "plot") == 0) return cmd_plot(argc, argv);
    if (strcmp(argv[1], "plot-sweep") == 0) return cmd_plot_sweep(argc, argv);
    if (strcmp(argv[1], "movie") == 0) return cmd_movie(argc, argv);
    if (strcmp(argv[1], "figures") == 0) return cmd_figures(argc, argv);
    cli_msg("unknown command '%s' (see granseg --help)", argv[1]);
    return EXIT_USAGE;
}
