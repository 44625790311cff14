/*
 * output.c -- output files of `granseg run`: id.csv, fields.h5 and run.json,
 * each written under a temporary name in the output directory and renamed
 * into place once complete (io_file.c, io_h5.c), so a file that exists is
 * never half written.  Layouts: docs/formats.md.
 */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_h5.h"
#include "io_params.h"
#include "params.h"
#include "run.h"

int snap_add(snapshots *sn, const gs_sim *s)
{
    size_t n = gs_sim_ncells(s), r = (size_t)sn->rx * (size_t)sn->rz;
    if (sn->nsnap == sn->cap) {
        int cap = sn->cap ? 2 * sn->cap : 8;
        double *a = realloc(sn->rotation, (size_t)cap * sizeof(double));
        if (!a) return -1;
        sn->rotation = a;
        a = realloc(sn->c, (size_t)cap * n * sizeof(double));
        if (!a) return -1;
        sn->c = a;
        a = realloc(sn->raster, (size_t)cap * (r ? r : 1) * sizeof(double));
        if (!a) return -1;
        sn->raster = a;
        sn->cap = cap;
    }
    int k = sn->nsnap++;
    sn->rotation[k] = gs_sim_time(s) / TWO_PI;
    memcpy(sn->c + (size_t)k * n, gs_sim_conc(s), n * sizeof(double));
    if (r) gs_sim_raster(s, sn->rx, sn->rz, sn->raster + (size_t)k * r);
    return 0;
}

void snap_free(snapshots *sn)
{
    free(sn->rotation);
    free(sn->c);
    free(sn->raster);
    memset(sn, 0, sizeof *sn);
}

int write_fields_h5(const char *dir, const gs_sim *s, const snapshots *sn,
                    const char *extra_json)
{
    hid_t f = h5mem_create();
    if (f < 0) {
        cli_msg("cannot create an HDF5 file in memory");
        return -1;
    }
    const gs_params *p = gs_sim_params(s);
    hsize_t n = gs_sim_ncells(s);
    int bad = 0;
    bad |= h5_attr_write_str(f, "granseg_version", gs_version());
    bad |= params_to_h5(f, p);
    if (extra_json) bad |= h5_attr_write_str(f, "run_json", extra_json);
    hid_t g = H5Gcreate2(f, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= g < 0;
    if (g >= 0) {
        bad |= h5_write(g, "x", H5T_NATIVE_DOUBLE, 1, &n, gs_sim_xc(s));
        bad |= h5_write(g, "z", H5T_NATIVE_DOUBLE, 1, &n, gs_sim_zc(s));
        bad |= h5_write(g, "area", H5T_NATIVE_DOUBLE, 1, &n, gs_sim_area(s));
        bad |= h5_write(g, "layer", H5T_NATIVE_UCHAR, 1, &n, gs_sim_layer(s));
        bad |= h5_write(g, "band", H5T_NATIVE_INT, 1, &n, gs_sim_band(s));
        H5Gclose(g);
    }
    hid_t sg = H5Gcreate2(f, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= sg < 0;
    if (sg >= 0) {
        hsize_t k = (hsize_t)sn->nsnap, d2[2] = {k, n};
        bad |= h5_write(sg, "rotation", H5T_NATIVE_DOUBLE, 1, &k, sn->rotation);
        bad |= h5_write(sg, "c", H5T_NATIVE_DOUBLE, 2, d2, sn->c);
        H5Gclose(sg);
    }
    if (sn->rx > 0 && sn->rz > 0) {
        hid_t rg = H5Gcreate2(f, "raster", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        bad |= rg < 0;
        if (rg >= 0) {
            hsize_t d3[3] = {(hsize_t)sn->nsnap, (hsize_t)sn->rz, (hsize_t)sn->rx};
            hsize_t nx = (hsize_t)sn->rx, nz = (hsize_t)sn->rz;
            double *xs = malloc(nx * sizeof(double)), *zs = malloc(nz * sizeof(double));
            if (!xs || !zs) bad = 1;
            else {
                for (hsize_t q = 0; q < nx; q++) xs[q] = -1 + 2 * ((double)q + 0.5) / (double)nx;
                for (hsize_t r = 0; r < nz; r++) zs[r] = -((double)r + 0.5) / (double)nz;
                bad |= h5_write(rg, "x", H5T_NATIVE_DOUBLE, 1, &nx, xs);
                bad |= h5_write(rg, "z", H5T_NATIVE_DOUBLE, 1, &nz, zs);
                bad |= h5_write(rg, "c", H5T_NATIVE_DOUBLE, 3, d3, sn->raster);
            }
            free(xs);
            free(zs);
            H5Gclose(rg);
        }
    }
    return h5mem_commit(f, dir, "fields.h5", bad);
}

int write_run_json(const char *dir, const char *json)
{
    atomic_file af;
    if (afile_open(&af, dir, "run.json") != 0) return -1;
    fputs(json, af.fp);
    fputc('\n', af.fp);
    return afile_commit(&af);
}

int row_add(rowbuf *rb, const gs_diag *d, double omega, double id_err)
{
    if (rb->n == rb->cap) {
        int cap = rb->cap ? 2 * rb->cap : 256;
        double *v = realloc(rb->v, (size_t)cap * (size_t)rb->len * sizeof(double));
        if (!v) return -1;
        rb->v = v;
        rb->cap = cap;
    }
    id_row(d, omega, id_err, rb->layout, rb->v + (size_t)rb->n++ * (size_t)rb->len);
    return 0;
}

int write_id_csv(const char *dir, const rowbuf *rb)
{
    atomic_file af;
    if (afile_open(&af, dir, "id.csv") != 0) return -1;
    id_csv_header(af.fp, rb->layout);
    for (int k = 0; k < rb->n; k++)
        id_csv_row(af.fp, rb->v + (size_t)k * (size_t)rb->len, rb->layout);
    return afile_commit(&af);
}

/* The error estimate of the final Id (docs/method.md s.11). */
static cJSON *idest_json(const gs_idest *ie)
{
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "Id_err", ie->err);
    cJSON_AddStringToObject(e, "method", "grid convergence index 3 |Id - Id_half| (order 1, "
                                         "safety factor 3) from companion runs at 1/2 and 1/4 "
                                         "of the resolution (docs/method.md s.11)");
    cJSON_AddNumberToObject(e, "Id_half", ie->id_half);
    cJSON_AddNumberToObject(e, "Id_quarter", ie->id_quarter);
    if (ie->order == ie->order) cJSON_AddNumberToObject(e, "observed_order", ie->order);
    cJSON_AddNumberToObject(e, "Id_extrapolated", ie->extrapolated);
    return e;
}

char *run_json(const run_opts *o, const gs_sim *s, const gs_diag *d, const gs_idest *ie,
               const gs_steady_info *si, const gs_relax *rx, double tb, double ts, double to,
               int complete, const char *error)
{
    const gs_params *p = gs_sim_params(s);
    gs_stats st;
    gs_sim_stats(s, &st);
    cJSON *j = cJSON_CreateObject(), *q = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "granseg_version", gs_version());
    cJSON_AddStringToObject(j, "command", si ? "steady" : "run");
    cJSON_AddBoolToObject(j, "complete", complete);
    cJSON_AddNumberToObject(j, "steps_done", (double)gs_sim_steps(s));
    if (error) cJSON_AddStringToObject(j, "error", error);
    params_to_json(p, q);
    cJSON_AddNumberToObject(q, "LambdaPe", p->lambda * p->pe);
    if (!si) {
        cJSON_AddNumberToObject(q, "rotations", o->rotations);
        cJSON_AddNumberToObject(q, "output_every", o->output_every);
        cJSON_AddNumberToObject(q, "checkpoint_every", o->checkpoint_every);
    }
    cJSON_AddItemToObject(j, "parameters", q);
    if (si) {
        cJSON *y = cJSON_CreateObject();
        cJSON_AddStringToObject(y, "method", si->fallback ? "time stepping, then Newton"
                                                          : "Newton");
        cJSON_AddNumberToObject(y, "factorisations", si->factorisations);
        cJSON_AddNumberToObject(y, "iterations", si->iterations);
        cJSON_AddNumberToObject(y, "continuation_stages", si->stages);
        cJSON_AddNumberToObject(y, "unknowns", (double)si->unknowns);
        cJSON_AddNumberToObject(y, "jacobian_nnz", (double)si->nnz);
        cJSON_AddNumberToObject(y, "newton_residual", si->newton_residual);
        cJSON_AddNumberToObject(y, "step_residual", si->residual);
        cJSON_AddNumberToObject(y, "fallback_rotations", si->fallback_rotations);
        cJSON_AddNumberToObject(y, "seconds", si->seconds);
        if (rx) {
            cJSON *x = cJSON_CreateObject();
            cJSON_AddNumberToObject(x, "efold_rotations", rx->efold_rotations);
            cJSON_AddNumberToObject(x, "per_rotation", rx->per_rotation);
            cJSON_AddNumberToObject(x, "mu_re", rx->mu_re);
            cJSON_AddNumberToObject(x, "mu_im", rx->mu_im);
            cJSON_AddNumberToObject(x, "ritz_residual", rx->ritz_residual);
            cJSON_AddItemToObject(y, "slowest_mode", x);
        }
        cJSON_AddItemToObject(j, "steady", y);
    }
    cJSON *res = cJSON_CreateObject();
    cJSON_AddBoolToObject(res, "automatic", o->res_given != RES_ALL);
    cJSON_AddStringToObject(res, "why", o->res_why);
    cJSON_AddItemToObject(j, "resolution", res);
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
    if (o->nph) {
        cJSON *m = cJSON_CreateArray();
        for (int k = 0; k < o->nph; k++) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddNumberToObject(e, "rotation", o->phases[k].t / TWO_PI);
            cJSON_AddNumberToObject(e, "eps", o->phases[k].eps);
            cJSON_AddNumberToObject(e, "lambda", o->phases[k].lambda);
            cJSON_AddNumberToObject(e, "pe", o->phases[k].pe);
            cJSON_AddNumberToObject(e, "rate", o->phases[k].rate);
            if (o->physical) cJSON_AddNumberToObject(e, "omega", o->phases[k].rate * o->ph.omega);
            cJSON_AddItemToArray(m, e);
        }
        cJSON *mod = cJSON_CreateObject();
        cJSON_AddItemToObject(mod, "phases", m);
        cJSON_AddNumberToObject(mod, "period_rotations", o->sched_period / TWO_PI);
        if (o->forcing) cJSON_AddNumberToObject(mod, "forcing_frequency", o->forcing);
        if (o->om_amp != 0 || o->om_table) {
            cJSON_AddNumberToObject(mod, "omega_amplitude", o->om_amp);
            cJSON_AddNumberToObject(mod, "period_s", o->sched_period / o->ph.omega);
            cJSON_AddNumberToObject(mod, "delta0_exponent", o->beta);
        }
        cJSON_AddItemToObject(j, "modulation", mod);
    }
    gs_lobes lb;
    gs_sim_lobes(s, &lb);
    cJSON *l = cJSON_CreateObject();
    cJSON_AddNumberToObject(l, "dominant_mode", lb.dominant_mode);
    cJSON_AddNumberToObject(l, "mode_strength", lb.strength);
    cJSON_AddNumberToObject(l, "peak_mode", lb.peak_mode);
    cJSON_AddNumberToObject(l, "rms", lb.rms);
    cJSON_AddItemToObject(j, "lobes", l);
    cJSON *f = cJSON_CreateObject();
    if (si) {
        cJSON_AddBoolToObject(f, "steady", 1);
    } else {
        cJSON_AddNumberToObject(f, "rotation", d->t / TWO_PI);
        cJSON_AddNumberToObject(f, "t", d->t);
        if (o->physical) cJSON_AddNumberToObject(f, "time_s", d->t / o->ph.omega);
    }
    cJSON_AddNumberToObject(f, "Id", d->id);
    if (ie) {
        cJSON_AddNumberToObject(f, "Id_err", ie->err);
        cJSON_AddItemToObject(f, "error_estimate", idest_json(ie));
    }
    cJSON_AddNumberToObject(f, "mass_rel_err", d->mass_rel_err);
    cJSON_AddNumberToObject(f, "c_min", d->c_min);
    cJSON_AddNumberToObject(f, "c_max", d->c_max);
    cJSON_AddItemToObject(j, "final", f);
    char *txt = cJSON_Print(j);
    cJSON_Delete(j);
    return txt;
}
