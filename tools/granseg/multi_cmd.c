/*
 * multi_cmd.c -- `granseg run --sizes D1,..,DN --fractions F1,..,FN`: N
 * species with the polydisperse percolation law (library gs_msim,
 * docs/model.md s.13).  Writes id.csv (the generalised Id, each species'
 * Id, the largest species mass drift, max |sum c_i - 1| and min c_i per
 * output row), cells.csv (the final field: centroid, area, c_1..c_N and the
 * mean diameter sum c_i d_i), run.json and, unless --no-figures, maps of
 * the final mean diameter (scaled to the size range) and of each species
 * (map-dbar.png, map-c1.png, ...), fields.h5 (snapshots of every species
 * and of the mean diameter, output.c) and, with --checkpoint-every or on a
 * signal, checkpoint.h5 for `granseg run --resume` (checkpoint.c).  No
 * error bars.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "params.h"
#include "plot.h"
#include "run.h"

/* An id.csv row as numbers (kept for checkpoints, printed at the end):
 * rotation, t, Id, Id_1 .. Id_N, mass_rel_err_max, sum_err, c_min. */
#define MROW_LEN(ns) ((ns) + 6)

/* The largest species' relative mass drift. */
static double mass_err_max(const gs_mdiag *d)
{
    double mrel = 0;
    for (int i = 0; i < d->nspecies; i++) mrel = fmax(mrel, fabs(d->mass_rel_err[i]));
    return mrel;
}

static void multi_row(double *r, const gs_mdiag *d)
{
    double mrel = mass_err_max(d);
    int ns = d->nspecies;
    r[0] = d->t / TWO_PI;
    r[1] = d->t;
    r[2] = d->id;
    for (int i = 0; i < ns; i++) r[3 + i] = d->id_species[i];
    r[3 + ns] = mrel;
    r[4 + ns] = d->sum_err;
    r[5 + ns] = d->c_min;
}

static int write_id(const char *dir, const double *rows, int nrows, int ns)
{
    atomic_file af;
    if (afile_open(&af, dir, "id.csv") != 0) return -1;
    FILE *f = af.fp;
    fprintf(f, "rotation,t,Id");
    for (int i = 0; i < ns; i++) fprintf(f, ",Id_%d", i + 1);
    fprintf(f, ",mass_rel_err_max,sum_err,c_min\n");
    for (int k = 0; k < nrows; k++) {
        const double *r = rows + (size_t)k * (size_t)MROW_LEN(ns);
        fprintf(f, "%.10g,%.10g,%.10g", r[0], r[1], r[2]);
        for (int i = 0; i < ns; i++) fprintf(f, ",%.10g", r[3 + i]);
        fprintf(f, ",%.6e,%.6e,%.10g\n", r[3 + ns], r[4 + ns], r[5 + ns]);
    }
    return afile_commit(&af);
}

static int write_cells(const char *dir, const gs_msim *m, const double *sizes)
{
    atomic_file af;
    if (afile_open(&af, dir, "cells.csv") != 0) return -1;
    FILE *f = af.fp;
    int ns = gs_msim_nspecies(m);
    size_t n = gs_msim_ncells(m);
    double *dbar = malloc(n * sizeof *dbar);
    if (!dbar) {
        afile_abort(&af);
        return -1;
    }
    gs_msim_mean_diameter(m, sizes, dbar);
    const double *x = gs_msim_xc(m), *z = gs_msim_zc(m), *a = gs_msim_area(m);
    fprintf(f, "cell,x,z,area");
    for (int i = 0; i < ns; i++) fprintf(f, ",c_%d", i + 1);
    fprintf(f, ",dbar\n");
    for (size_t q = 0; q < n; q++) {
        fprintf(f, "%zu,%.10g,%.10g,%.10g", q, x[q], z[q], a[q]);
        for (int i = 0; i < ns; i++) fprintf(f, ",%.10g", gs_msim_conc(m, i)[q]);
        fprintf(f, ",%.10g\n", dbar[q]);
    }
    free(dbar);
    return afile_commit(&af);
}

/* A per-cell field sampled at (x, z) for the maps: NaN outside the drum. */
typedef struct {
    const gs_msim *m;
    const double *v;
    double lo, hi; /* scaled to [0, 1] */
} cell_field;

static double cell_sample(const void *ctx, double x, double z)
{
    const cell_field *f = ctx;
    long q = gs_msim_locate(f->m, x, z);
    return q < 0 ? NAN : (f->v[q] - f->lo) / (f->hi - f->lo);
}

static int draw_map(const run_opts *o, const gs_msim *m, const char *name, const double *v,
                    double lo, double hi, const char *label, const char *bar)
{
    cell_field f = {m, v, lo, hi};
    plot_map pm;
    plot_map_init(&pm);
    pm.sample = cell_sample;
    pm.ctx = &f;
    pm.lambda = o->p.lambda;
    pm.pe = o->p.pe;
    pm.eps = o->p.eps;
    pm.fill = o->p.fill;
    pm.rotation = gs_msim_time(m) / TWO_PI;
    pm.label = label;
    pm.bar_label = bar;
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", o->out, name);
    return plot_map_file(path, &pm, PLOT_COL1, 640);
}

/* map-dbar.png: (dbar - d_min)/(d_max - d_min); map-c<i>.png: c_i. */
static int draw_maps(const run_opts *o, const gs_msim *m)
{
    size_t n = gs_msim_ncells(m);
    double *dbar = malloc(n * sizeof *dbar), lo = o->sizes[0], hi = o->sizes[0];
    if (!dbar) return -1;
    for (int i = 0; i < o->nsp; i++) {
        lo = fmin(lo, o->sizes[i]);
        hi = fmax(hi, o->sizes[i]);
    }
    gs_msim_mean_diameter(m, o->sizes, dbar);
    char label[160], name[32];
    snprintf(label, sizeof label, "mean diameter (dbar - %.3g)/(%.3g - %.3g), %d species, "
             "%.3g rotations", lo, hi, lo, o->nsp, gs_msim_time(m) / TWO_PI);
    int rc = hi > lo ? draw_map(o, m, "map-dbar.png", dbar, lo, hi, label, "scaled mean diameter") : 0;
    for (int i = 0; i < o->nsp && rc == 0; i++) {
        snprintf(name, sizeof name, "map-c%d.png", i + 1);
        snprintf(label, sizeof label, "c_%d (size %.3g, fraction %.3g), %.3g rotations", i + 1,
                 o->sizes[i], o->fracs[i], gs_msim_time(m) / TWO_PI);
        char bar[32];
        snprintf(bar, sizeof bar, "c of species %d", i + 1);
        rc = draw_map(o, m, name, gs_msim_conc(m, i), 0, 1, label, bar);
    }
    free(dbar);
    return rc;
}

static char *multi_json(const run_opts *o, const gs_msim *m, const gs_mdiag *d, double secs,
                        const char *err)
{
    int ns = o->nsp;
    const gs_params *p = gs_msim_params(m);
    cJSON *j = cJSON_CreateObject(), *sp = cJSON_CreateObject(), *pa = cJSON_CreateObject(),
          *fi = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "granseg_version", gs_version());
    cJSON_AddStringToObject(j, "command", "run --sizes");
    cJSON_AddBoolToObject(j, "complete", err == NULL);
    if (err) cJSON_AddStringToObject(j, "error", err);
    cJSON_AddItemToObject(sp, "sizes", cli_json_doubles(o->sizes, ns));
    cJSON_AddStringToObject(sp, "sizes_unit", o->physical ? "m" : "1");
    cJSON_AddItemToObject(sp, "fractions", cli_json_doubles(o->fracs, ns));
    cJSON_AddItemToObject(sp, "kappa", cli_json_doubles(gs_msim_kappa(m), ns * ns));
    cJSON_AddItemToObject(j, "species", sp);
    cli_json_add_number(pa, "lambda", p->lambda);
    cli_json_add_number(pa, "pe", p->pe);
    cli_json_add_number(pa, "eps", p->eps);
    cli_json_add_number(pa, "fill", p->fill);
    cli_json_add_number(pa, "cells", p->cells);
    cli_json_add_number(pa, "columns", p->columns);
    cli_json_add_number(pa, "focus_cells", p->focus_cells);
    cli_json_add_number(pa, "steps_per_rotation", p->steps_per_rotation);
    cli_json_add_number(pa, "max_substeps", p->max_substeps);
    cJSON_AddItemToObject(j, "parameters", pa);
    if (o->physical) cJSON_AddItemToObject(j, "physical", phys_json(&o->ph, &o->d));
    cli_json_add_number(fi, "rotations", d->t / TWO_PI);
    cli_json_add_number(fi, "Id", d->id);
    cJSON_AddItemToObject(fi, "Id_species", cli_json_doubles(d->id_species, ns));
    cJSON_AddItemToObject(fi, "mass_rel_err", cli_json_doubles(d->mass_rel_err, ns));
    cli_json_add_number(fi, "sum_err", d->sum_err);
    cli_json_add_number(fi, "c_min", d->c_min);
    cli_json_add_number(fi, "cells", (double)gs_msim_ncells(m));
    cli_json_add_number(fi, "seconds", secs);
    cJSON_AddItemToObject(j, "final", fi);
    char *t = cJSON_Print(j);
    cJSON_Delete(j);
    return t;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One N-species run in progress. */
typedef struct {
    const run_opts *o;
    int argc;
    char **argv;          /* the command line, stored in checkpoints */
    gs_msim *m;
    double *rows, *snapbuf;
    int nrows, caprows, js;
    long start, snap_step[MAX_SNAP];
    snapshots sn;
} multi_state;

static int add_row(multi_state *s)
{
    int len = MROW_LEN(s->o->nsp);
    if (s->nrows == s->caprows) {
        int cap = s->caprows ? 2 * s->caprows : 256;
        double *v = realloc(s->rows, (size_t)cap * (size_t)len * sizeof(double));
        if (!v) return -1;
        s->rows = v;
        s->caprows = cap;
    }
    gs_mdiag d;
    gs_msim_diag(s->m, &d);
    multi_row(s->rows + (size_t)s->nrows++ * (size_t)len, &d);
    return 0;
}

/* A snapshot row: c_1 .. c_N (the state, species-major), then dbar. */
static int add_snap(multi_state *s)
{
    size_t n = gs_msim_ncells(s->m), nall;
    const double *c = gs_msim_state(s->m, &nall);
    memcpy(s->snapbuf, c, nall * sizeof(double));
    gs_msim_mean_diameter(s->m, s->o->sizes, s->snapbuf + nall);
    return snap_add_row(&s->sn, gs_msim_time(s->m) / TWO_PI, s->snapbuf, nall + n);
}

static int multi_ckpt(const multi_state *s)
{
    ckpt_state cs;
    cs.state = gs_msim_state(s->m, &cs.nstate);
    cs.nsteps = gs_msim_steps(s->m);
    cs.mass0 = gs_msim_mass0(s->m, 0);
    cs.snaplen = cs.nstate + gs_msim_ncells(s->m);
    return ckpt_write(s->o->out, s->argc, s->argv, &cs, s->rows, s->nrows, MROW_LEN(s->o->nsp),
                      &s->sn);
}

/* The checkpoint's datasets checked against this run, then the state; -1
 * after a message. */
static int multi_resume(multi_state *s, const char *dir, checkpoint *ck, long total, long every)
{
    if (ckpt_check_run(ck, dir, total, s->o->rotations, gs_msim_mass0(s->m, 0)) != 0) return -1;
    ckpt_shape w;
    memset(&w, 0, sizeof w);
    gs_msim_state(s->m, &w.state_max);
    w.state_exact = 1;
    w.ncells = w.state_max + gs_msim_ncells(s->m);
    w.rowlen = MROW_LEN(s->o->nsp);
    w.rows_min = (int)(ck->nsteps / every);
    w.rows_max = w.rows_min + 2;
    for (int j = 0; j < s->o->nsnap; j++) {
        w.snap_min += s->snap_step[j] < ck->nsteps;
        w.snap_max += s->snap_step[j] <= ck->nsteps;
    }
    if (ckpt_read_data(dir, ck, &w) != 0) return -1;
    if (gs_msim_restore(s->m, ck->c, (size_t)ck->ncells, ck->nsteps) != GS_OK) {
        cli_msg("--resume: the fields in the checkpoint in %s do not fit its run (values outside "
                "[0, 1], or a cell whose species do not sum to 1)", dir);
        return -1;
    }
    s->rows = ck->rows;
    s->nrows = s->caprows = ck->nrows;
    ck->rows = NULL;
    s->sn = ck->sn;
    memset(&ck->sn, 0, sizeof ck->sn);
    s->js = s->sn.nsnap;
    s->start = ck->nsteps;
    return 0;
}

int run_multi(const run_opts *o, int argc, char **argv, const char *resume, checkpoint *ck)
{
    double kappa[GS_MAX_SPECIES * GS_MAX_SPECIES];
    if (gs_kappa_sizes(o->nsp, o->sizes, kappa) != GS_OK) {
        cli_msg("--sizes: the pairwise strengths could not be formed");
        return EXIT_USAGE;
    }
    double t0 = cli_now();
    static multi_state S; /* one run per process */
    multi_state *s = &S;
    memset(s, 0, sizeof *s);
    s->o = o;
    s->argc = argc;
    s->argv = argv;
    gs_status st = gs_msim_new(&o->p, o->nsp, kappa, o->fracs, &s->m);
    if (st != GS_OK) {
        cli_msg("%s", gs_strerror(st));
        return st == GS_EINVAL ? EXIT_USAGE : EXIT_RUNTIME;
    }
    gs_msim *m = s->m;
    long M = o->p.steps_per_rotation, total = (long)floor(o->rotations * (double)M + 0.5);
    long every = (long)floor(o->output_every * (double)M + 0.5);
    long ck_every = (long)floor(o->checkpoint_every * (double)M + 0.5);
    if (every < 1) every = 1;
    if (o->checkpoint_every > 0 && ck_every < 1) ck_every = 1;
    double snaps[MAX_SNAP];
    memcpy(snaps, o->snaps, sizeof snaps);
    qsort(snaps, (size_t)o->nsnap, sizeof(double), cmp_d);
    for (int j = 0; j < o->nsnap; j++) s->snap_step[j] = (long)floor(snaps[j] * (double)M + 0.5);
    size_t nall;
    gs_msim_state(m, &nall);
    s->snapbuf = malloc((nall + gs_msim_ncells(m)) * sizeof(double));
    int rc = s->snapbuf ? 0 : EXIT_RUNTIME;
    if (!rc && resume) rc = multi_resume(s, resume, ck, total, every) != 0 ? EXIT_USAGE : 0;
    else if (!rc && add_row(s) != 0) rc = EXIT_RUNTIME;
    const char *err = rc ? "set-up failed" : NULL;
    int interrupted = 0;
    for (long n = s->start; !rc; n++) {
        while (s->js < o->nsnap && s->snap_step[s->js] == n) {
            if (add_snap(s) != 0) err = "out of memory";
            s->js++;
        }
        if (err || n == total) break;
        if (cli_stop_signal) {
            interrupted = 1;
            st = GS_ECANCEL;
            err = gs_strerror(st);
            break;
        }
        st = gs_msim_step(m);
        if (st != GS_OK) {
            err = gs_strerror(st);
            break;
        }
        if (((n + 1) % every == 0 || n + 1 == total) && add_row(s) != 0) {
            err = "out of memory";
            break;
        }
        if (ck_every > 0 && (n + 1) % ck_every == 0 && n + 1 < total && multi_ckpt(s) != 0) {
            err = "cannot write the checkpoint";
            break;
        }
    }
    if (rc) {
        free(s->snapbuf);
        free(s->rows);
        snap_free(&s->sn);
        gs_msim_free(m);
        return rc;
    }
    gs_mdiag d;
    gs_msim_diag(m, &d);
    double secs = cli_now() - t0;
    int saved = err && multi_ckpt(s) == 0; /* the last valid state, to resume */
    if ((s->sn.nsnap == 0 || s->sn.rotation[s->sn.nsnap - 1] != gs_msim_time(m) / TWO_PI) &&
        add_snap(s) != 0)
        rc = EXIT_RUNTIME;
    if (write_id(o->out, s->rows, s->nrows, o->nsp) != 0) rc = EXIT_RUNTIME;
    if (write_cells(o->out, m, o->sizes) != 0) rc = EXIT_RUNTIME;
    /* why the run is incomplete (NULL: it is not), for fields.h5's copy of
     * run.json and then run.json itself */
    const char *unwritten = "cannot write the outputs", *why = err ? err : rc ? unwritten : NULL;
    char *js = multi_json(o, m, &d, secs, why);
    if (!js || write_fields_h5_species(o->out, m, o->sizes, o->physical ? "m" : "1", o->fracs,
                                        &s->sn, js) != 0)
        rc = EXIT_RUNTIME;
    free(js);
    if (!why && rc) why = unwritten;
    if (o->figures && !why && draw_maps(o, m) != 0) {
        rc = EXIT_RUNTIME;
        why = "cannot draw the figures";
    }
    /* run.json last, complete only when everything before it was written
     * (docs/formats.md), as the circle's run_write */
    js = multi_json(o, m, &d, secs, why);
    if (!js || write_run_json(o->out, js) != 0) rc = EXIT_RUNTIME;
    free(js);
    if (!err && !rc) {
        char ckp[4200];
        snprintf(ckp, sizeof ckp, "%s/checkpoint.h5", o->out);
        unlink(ckp); /* finished: nothing to resume */
    }
    if (err) {
        if (interrupted && saved)
            cli_msg("interrupted by signal %d at rotation %.4g; state saved, continue with: "
                    "granseg run --resume %s", (int)cli_stop_signal, d.t / TWO_PI, o->out);
        else cli_msg("the run stopped at %.4g rotations: %s%s", d.t / TWO_PI, err,
                     saved ? " (last valid state in checkpoint.h5)" : "");
        rc = interrupted ? EXIT_INTERRUPTED : EXIT_RUNTIME;
    } else if (rc) {
    } else if (o->json) { /* --json: the result as one object on stdout */
        cJSON *j = cJSON_CreateObject();
        cli_json_add_number(j, "rotations", d.t / TWO_PI);
        cli_json_add_number(j, "species", o->nsp);
        cli_json_add_number(j, "Id", d.id);
        cJSON_AddNullToObject(j, "Id_err"); /* no error bar for N species yet */
        cJSON_AddItemToObject(j, "Id_species", cli_json_doubles(d.id_species, o->nsp));
        cli_json_add_number(j, "mass_rel_err", mass_err_max(&d)); /* the largest species' */
        cli_json_add_number(j, "sum_err", d.sum_err);
        cli_json_add_number(j, "c_min", d.c_min);
        cli_json_add_number(j, "cells", (double)gs_msim_ncells(m));
        cli_json_add_number(j, "seconds", secs);
        cJSON_AddStringToObject(j, "out", o->out);
        if (cli_json_print(j) != 0) rc = EXIT_RUNTIME;
        cJSON_Delete(j);
    } else if (!o->quiet) {
        printf("granseg: %zu-cell run of %d species, %.4g rotations in %.3f s: Id = %.6f (per "
               "species", gs_msim_ncells(m), o->nsp, d.t / TWO_PI, secs, d.id);
        for (int i = 0; i < o->nsp; i++) printf(" %.4f", d.id_species[i]);
        printf("), max |sum c - 1| %.1e, min c %.1e\n"
               "granseg: wrote %s/{id.csv,cells.csv,fields.h5,run.json%s}\n", d.sum_err, d.c_min,
               o->out, o->figures ? ",map-dbar.png,map-c*.png" : "");
    }
    free(s->snapbuf);
    free(s->rows);
    snap_free(&s->sn);
    gs_msim_free(m);
    return rc;
}
