/*
 * sim.c -- the simulation handle: operator splitting in time.
 *
 * One step of length dt = 2 pi / M is the Strang splitting
 *     c <- S(dt/2) A(dt) S(dt/2) c,
 * S the segregation/diffusion step on every layer column (segdiff.c), A the
 * exact-area advection matrix (grid.c).  Nothing is allocated in the loop.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gs_internal.h"

struct gs_plan {
    gs_grid g;
    gs_params key; /* the fields the grid depends on */
    double build_s;
};

struct gs_sim {
    gs_params p;
    const gs_grid *g; /* from plan (shared, read-only) */
    gs_plan *own;     /* the plan this handle built itself, or NULL */
    gs_segdiff sd;
    double *c, *tmp, *prev, *work;
    double t, mass0, build_s;
    long nsteps;
    long fault_step; /* testing: the step that produces a NaN, 0 = none */
};

double gs_wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double total_mass(const gs_sim *s)
{
    double m = 0;
    for (long i = 0; i < s->g->ncells; i++) m += s->g->area[i] * s->c[i];
    return m;
}

gs_status gs_plan_new(const gs_params *p, gs_plan **out)
{
    if (!out) return GS_EINVAL;
    *out = NULL;
    if (gs_params_check(p, NULL, 0) != GS_OK) return GS_EINVAL;
    gs_plan *pl = calloc(1, sizeof *pl);
    if (!pl) return GS_ENOMEM;
    double t0 = gs_wall_seconds();
    gs_status st = gs_grid_build(&pl->g, p, 2 * M_PI / p->steps_per_rotation);
    if (st != GS_OK) {
        free(pl);
        return st;
    }
    pl->key = *p;
    pl->build_s = gs_wall_seconds() - t0;
    *out = pl;
    return GS_OK;
}

void gs_plan_free(gs_plan *pl)
{
    if (!pl) return;
    gs_grid_free(&pl->g);
    free(pl);
}

int gs_plan_matches(const gs_plan *pl, const gs_params *p)
{
    const gs_params *k = &pl->key;
    return k->eps == p->eps && k->cells == p->cells && k->columns == p->columns &&
           k->steps_per_rotation == p->steps_per_rotation &&
           k->bed_cells_per_step == p->bed_cells_per_step && k->quad_nodes == p->quad_nodes;
}

gs_status gs_sim_new_with_plan(const gs_params *p, const gs_plan *plan, gs_sim **out)
{
    if (!out) return GS_EINVAL;
    *out = NULL;
    if (gs_params_check(p, NULL, 0) != GS_OK) return GS_EINVAL;
    if (plan && !gs_plan_matches(plan, p)) return GS_EINVAL;
    gs_sim *s = calloc(1, sizeof *s);
    if (!s) return GS_ENOMEM;
    s->p = *p;
    double t0 = gs_wall_seconds();
    gs_status st = GS_OK;
    if (!plan) {
        st = gs_plan_new(p, &s->own);
        plan = s->own;
    }
    if (st == GS_OK) {
        s->g = &plan->g;
        st = gs_segdiff_build(&s->sd, s->g, p);
    }
    if (st == GS_OK) {
        size_t n = (size_t)s->g->ncells;
        s->c = malloc(n * sizeof(double));
        s->tmp = malloc(n * sizeof(double));
        s->prev = malloc(n * sizeof(double));
        s->work = malloc((size_t)(9 * s->sd.nmax + 9) * sizeof(double));
        if (!s->c || !s->tmp || !s->prev || !s->work) st = GS_ENOMEM;
    }
    if (st != GS_OK) {
        gs_sim_free(s);
        return st;
    }
    for (long i = 0; i < s->g->ncells; i++) s->c[i] = p->mean;
    s->mass0 = total_mass(s);
    s->build_s = gs_wall_seconds() - t0;
    *out = s;
    return GS_OK;
}

gs_status gs_sim_new(const gs_params *p, gs_sim **out)
{
    return gs_sim_new_with_plan(p, NULL, out);
}

void gs_sim_free(gs_sim *s)
{
    if (!s) return;
    gs_plan_free(s->own);
    gs_segdiff_free(&s->sd);
    free(s->c);
    free(s->tmp);
    free(s->prev);
    free(s->work);
    free(s);
}

/* Tolerance on c leaving [0, 1] before the step is rejected. */
#define GS_BOUND_TOL 1e-9

static gs_status check_field(const gs_sim *s)
{
    for (long i = 0; i < s->g->ncells; i++) {
        double v = s->c[i];
        if (!(v >= -GS_BOUND_TOL && v <= 1 + GS_BOUND_TOL)) return GS_ENUMERIC;
    }
    return GS_OK;
}

gs_status gs_sim_step(gs_sim *s)
{
    if (!s) return GS_EINVAL;
    size_t n = (size_t)s->g->ncells;
    double half = 0.5 * s->g->dt;
    memcpy(s->prev, s->c, n * sizeof(double));
    gs_status st = gs_segdiff_apply(&s->sd, s->c, half, s->work);
    if (st == GS_OK) {
        gs_grid_apply(s->g, s->c, s->tmp);
        double *sw = s->c;
        s->c = s->tmp;
        s->tmp = sw;
        st = gs_segdiff_apply(&s->sd, s->c, half, s->work);
    }
    if (s->fault_step == s->nsteps + 1) s->c[n / 2] = NAN;
    if (st == GS_OK) st = check_field(s);
    if (st != GS_OK) {
        memcpy(s->c, s->prev, n * sizeof(double));
        return st;
    }
    s->nsteps++;
    s->t = s->nsteps * s->g->dt;
    return GS_OK;
}

gs_status gs_sim_run_to(gs_sim *s, double t)
{
    if (!s || !(t >= 0)) return GS_EINVAL;
    long target = lround(t / s->g->dt);
    while (s->nsteps < target) {
        gs_status st = gs_sim_step(s);
        if (st != GS_OK) return st;
    }
    return GS_OK;
}

void gs_sim_inject_fault(gs_sim *s, long step)
{
    if (s) s->fault_step = step;
}

double gs_sim_time(const gs_sim *s) { return s->t; }
long gs_sim_steps(const gs_sim *s) { return s->nsteps; }
const gs_params *gs_sim_params(const gs_sim *s) { return &s->p; }
size_t gs_sim_ncells(const gs_sim *s) { return (size_t)s->g->ncells; }
const double *gs_sim_conc(const gs_sim *s) { return s->c; }
const double *gs_sim_area(const gs_sim *s) { return s->g->area; }
const double *gs_sim_xc(const gs_sim *s) { return s->g->xc; }
const double *gs_sim_zc(const gs_sim *s) { return s->g->zc; }
const unsigned char *gs_sim_layer(const gs_sim *s) { return s->g->layer; }
const int *gs_sim_band(const gs_sim *s) { return s->g->band; }

gs_status gs_sim_restore(gs_sim *s, const double *c, long nsteps, double mass0)
{
    if (!s || !c || nsteps < 0 || !(mass0 >= 0)) return GS_EINVAL;
    for (long i = 0; i < s->g->ncells; i++)
        if (!(c[i] >= -1e-9 && c[i] <= 1 + 1e-9)) return GS_EINVAL;
    memcpy(s->c, c, (size_t)s->g->ncells * sizeof(double));
    s->nsteps = nsteps;
    s->t = nsteps * s->g->dt;
    s->mass0 = mass0;
    return GS_OK;
}

double gs_sim_mass0(const gs_sim *s) { return s->mass0; }

gs_status gs_sim_set_conc(gs_sim *s, const double *c)
{
    if (!s || !c) return GS_EINVAL;
    for (long i = 0; i < s->g->ncells; i++)
        if (!(c[i] >= 0 && c[i] <= 1)) return GS_EINVAL;
    memcpy(s->c, c, (size_t)s->g->ncells * sizeof(double));
    s->t = 0;
    s->nsteps = 0;
    s->mass0 = total_mass(s);
    return GS_OK;
}

void gs_sim_diag(const gs_sim *s, gs_diag *d)
{
    double cb = s->p.mean, a = 0, v = 0, m = 0, lo = INFINITY, hi = -INFINITY;
    for (long i = 0; i < s->g->ncells; i++) {
        double ci = s->c[i], ai = s->g->area[i];
        a += ai;
        m += ai * ci;
        v += ai * (ci - cb) * (ci - cb);
        if (ci < lo) lo = ci;
        if (ci > hi) hi = ci;
    }
    d->t = s->t;
    d->id = v / (a * cb * (1 - cb));
    d->mass_rel_err = s->mass0 > 0 ? (m - s->mass0) / s->mass0 : 0;
    d->c_min = lo;
    d->c_max = hi;
}

void gs_sim_stats(const gs_sim *s, gs_stats *st)
{
    double a = 0;
    size_t nl = 0;
    for (long i = 0; i < s->g->ncells; i++) {
        a += s->g->area[i];
        nl += s->g->layer[i];
    }
    st->ncells = (size_t)s->g->ncells;
    st->nlayer = nl;
    st->nnz = (size_t)s->g->nnz;
    st->build_seconds = s->build_s;
    st->area_rel_err = (a - 0.5 * M_PI) / (0.5 * M_PI);
    st->dt = s->g->dt;
}

long gs_sim_locate(const gs_sim *s, double x, double z)
{
    return gs_grid_locate(s->g, x, z);
}

void gs_sim_raster(const gs_sim *s, int nx, int nz, double *out)
{
    for (int r = 0; r < nz; r++) {
        double z = -(r + 0.5) / nz;
        for (int q = 0; q < nx; q++) {
            double x = -1 + 2 * (q + 0.5) / nx;
            long i = gs_grid_locate(s->g, x, z);
            out[(size_t)r * (size_t)nx + (size_t)q] = i < 0 ? NAN : s->c[i];
        }
    }
}
