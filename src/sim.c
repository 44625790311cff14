/*
 * sim.c -- the simulation handle: operator splitting in time.
 *
 * One step of length dt = 2 pi / M is the Strang splitting
 *     c <- S(dt/2) A(dt) S(dt/2) c,
 * S the segregation/diffusion step on every layer column (segdiff.c), A the
 * exact-area advection matrix (grid.c).  Nothing is allocated in the loop.
 *
 * Modulated flow (paper s.6): a schedule of phases, each with its eps,
 * Lambda, Pe.  Every distinct eps has its own grid and matrix (a plan); when
 * a step starts in a phase whose grid differs from the field's, the field is
 * moved by a conservative remap (remap.c).  The public per-cell accessors
 * always refer to the grid of phase 0 (the base grid); the field is remapped
 * there on demand.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gs_internal.h"

struct gs_plan {
    gs_grid g;
    gs_params key; /* the fields the grid depends on */
    double dt;     /* the map's time step */
    double build_s;
};

struct gs_sim {
    gs_params p;
    const gs_grid *g; /* from plan (shared, read-only) */
    gs_plan *own;     /* the plan this handle built itself, or NULL */
    gs_segdiff sd;
    double *c, *tmp, *prev, *work;
    double t, mass0, build_s;
    double dt;         /* time step 2 pi / M (a phase's plan may use rate * dt) */
    long nsteps;
    long fault_step; /* testing: the step that produces a NaN, 0 = none */
    /* modulated flow (nph > 0) */
    int nph, npl, cur;   /* phases, plans, plan the field lives on */
    gs_phase *ph;
    double period;
    gs_plan **pl;
    int *ph_plan;
    gs_segdiff *sds;
    gs_remap *rm;        /* npl x npl, built for the transitions that occur */
    double *basebuf;     /* field remapped to the base grid */
    /* gs_sim_raster's pixel -> cell map, kept for the grid and size it was
     * made for (snapshots of one run sample the same pixels each time) */
    long *rmap;
    const gs_grid *rmap_g;
    int rmap_nx, rmap_nz;
    /* gs_sim_steady's coarser steady states (the error bar's companions
     * 0 and 1, which depend on the parameters only), and whether the field
     * is still the steady state it found */
    double cid[2];
    unsigned char cid_ok[2], steady;
};

double gs_wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const gs_grid *base_grid(const gs_sim *s)
{
    return s->nph ? &s->pl[0]->g : s->g;
}

static double total_mass(const gs_sim *s)
{
    gs_ksum m = {0, 0};
    for (long i = 0; i < s->g->ncells; i++) gs_ksum_add(&m, s->g->area[i] * s->c[i]);
    return gs_ksum_value(&m);
}

/* A plan whose map advances time dt (a phase turning at rate times the
 * reference speed uses rate * 2 pi / M). */
static gs_status plan_new_dt(const gs_params *p, double dt, gs_plan **out)
{
    *out = NULL;
    if (gs_params_check(p, NULL, 0) != GS_OK || !(dt > 0)) return GS_EINVAL;
    gs_plan *pl = calloc(1, sizeof *pl);
    if (!pl) return GS_ENOMEM;
    double t0 = gs_wall_seconds();
    gs_status st = gs_grid_build(&pl->g, p, dt);
    if (st != GS_OK) {
        free(pl);
        return st;
    }
    pl->key = *p;
    pl->dt = dt;
    pl->build_s = gs_wall_seconds() - t0;
    *out = pl;
    return GS_OK;
}

gs_status gs_plan_new(const gs_params *p, gs_plan **out)
{
    if (!out || !p) return GS_EINVAL;
    return plan_new_dt(p, 2 * M_PI / p->steps_per_rotation, out);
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
    return k->eps == p->eps && k->fill == p->fill && k->cells == p->cells && k->columns == p->columns &&
           k->steps_per_rotation == p->steps_per_rotation &&
           pl->dt == 2 * M_PI / p->steps_per_rotation &&
           k->bed_cells_per_step == p->bed_cells_per_step && k->quad_nodes == p->quad_nodes &&
           k->focus_cells == p->focus_cells && k->advection == p->advection &&
           (p->focus_cells == 0 ||
            (k->focus_x == p->focus_x && k->focus_width == p->focus_width));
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
        s->work = malloc(GS_SEGDIFF_WORK(s->sd.nmax) * sizeof(double));
        if (!s->c || !s->tmp || !s->prev || !s->work) st = GS_ENOMEM;
    }
    if (st != GS_OK) {
        gs_sim_free(s);
        return st;
    }
    for (long i = 0; i < s->g->ncells; i++) s->c[i] = p->mean;
    s->mass0 = total_mass(s);
    s->dt = 2 * M_PI / p->steps_per_rotation;
    s->build_s = gs_wall_seconds() - t0;
    *out = s;
    return GS_OK;
}

gs_status gs_sim_new(const gs_params *p, gs_sim **out)
{
    return gs_sim_new_with_plan(p, NULL, out);
}

/* Plan index for eps and map step dt, building a new plan when none matches. */
static gs_status plan_for(gs_sim *s, const gs_params *q, double dt, int *idx)
{
    for (int a = 0; a < s->npl; a++)
        if (s->pl[a]->key.eps == q->eps && s->pl[a]->dt == dt) { *idx = a; return GS_OK; }
    gs_status st = plan_new_dt(q, dt, &s->pl[s->npl]);
    if (st == GS_OK) *idx = s->npl++;
    return st;
}

gs_status gs_sim_new_modulated(const gs_params *p, const gs_phase *ph, int nph,
                               double period, gs_sim **out)
{
    if (!out) return GS_EINVAL;
    *out = NULL;
    gs_status vst = gs_schedule_check(p, ph, nph, period, NULL, 0);
    if (vst != GS_OK) return vst;
    double dt = 2 * M_PI / p->steps_per_rotation;
    gs_sim *s = calloc(1, sizeof *s);
    if (!s) return GS_ENOMEM;
    double t0 = gs_wall_seconds();
    s->p = *p;
    s->p.eps = ph[0].eps;
    s->p.lambda = ph[0].lambda;
    s->p.pe = ph[0].pe;
    s->nph = nph;
    s->period = period;
    s->ph = malloc((size_t)nph * sizeof *s->ph);
    s->ph_plan = malloc((size_t)nph * sizeof(int));
    s->pl = calloc((size_t)nph, sizeof *s->pl);
    s->sds = calloc((size_t)nph, sizeof *s->sds);
    gs_status st = (!s->ph || !s->ph_plan || !s->pl || !s->sds) ? GS_ENOMEM : GS_OK;
    if (st == GS_OK) memcpy(s->ph, ph, (size_t)nph * sizeof *ph);
    long maxc = 0;
    int nmax = 0;
    for (int k = 0; k < nph && st == GS_OK; k++) {
        gs_params q = s->p;
        q.eps = ph[k].eps;
        q.lambda = ph[k].lambda;
        q.pe = ph[k].pe;
        double rate = ph[k].rate > 0 ? ph[k].rate : 1;
        st = plan_for(s, &q, rate * dt, &s->ph_plan[k]);
        if (st == GS_OK) st = gs_segdiff_build(&s->sds[k], &s->pl[s->ph_plan[k]]->g, &q);
        if (st == GS_OK && s->sds[k].nmax > nmax) nmax = s->sds[k].nmax;
    }
    if (st == GS_OK) s->rm = calloc((size_t)(s->npl * s->npl), sizeof *s->rm);
    if (!s->rm) st = GS_ENOMEM;
    for (int k = 0; k < nph && st == GS_OK; k++) {
        int a = s->ph_plan[k], b = s->ph_plan[(k + 1) % nph];
        if (period == 0 && k + 1 == nph) b = a;
        /* transitions of the schedule; remaps to the base grid (for the
         * accessors) are built on first use */
        if (a != b && !s->rm[a * s->npl + b].rowptr)
            st = gs_remap_build(&s->rm[a * s->npl + b], &s->pl[a]->g, &s->pl[b]->g);
    }
    for (int a = 0; a < s->npl && st == GS_OK; a++)
        if (s->pl[a]->g.ncells > maxc) maxc = s->pl[a]->g.ncells;
    if (st == GS_OK) {
        s->c = malloc((size_t)maxc * sizeof(double));
        s->tmp = malloc((size_t)maxc * sizeof(double));
        s->prev = malloc((size_t)maxc * sizeof(double));
        s->basebuf = malloc((size_t)maxc * sizeof(double));
        s->work = malloc(GS_SEGDIFF_WORK(nmax) * sizeof(double));
        if (!s->c || !s->tmp || !s->prev || !s->basebuf || !s->work) st = GS_ENOMEM;
    }
    if (st != GS_OK) {
        gs_sim_free(s);
        return st;
    }
    s->cur = 0;
    s->g = &s->pl[0]->g;
    s->dt = dt;
    for (long i = 0; i < s->g->ncells; i++) s->c[i] = p->mean;
    s->mass0 = total_mass(s);
    s->build_s = gs_wall_seconds() - t0;
    *out = s;
    return GS_OK;
}

void gs_sim_free(gs_sim *s)
{
    if (!s) return;
    gs_plan_free(s->own);
    gs_segdiff_free(&s->sd);
    if (s->nph) {
        for (int k = 0; k < s->nph; k++) gs_segdiff_free(&s->sds[k]);
        for (int a = 0; a < s->npl * s->npl; a++) gs_remap_free(&s->rm[a]);
        for (int a = 0; a < s->npl; a++) gs_plan_free(s->pl[a]);
    }
    free(s->sds);
    free(s->rm);
    free(s->pl);
    free(s->ph);
    free(s->ph_plan);
    free(s->basebuf);
    free(s->rmap);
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

/* Phase of the schedule in force during step n. */
static int phase_of_step(const gs_sim *s, long n)
{
    double t = ((double)n + 0.5) * s->dt;
    if (s->period > 0) t = fmod(t, s->period);
    int k = 0;
    while (k + 1 < s->nph && s->ph[k + 1].t <= t) k++;
    return k;
}

/* Move the field onto plan b's grid. */
static void switch_grid(gs_sim *s, int b)
{
    gs_remap_apply(&s->rm[s->cur * s->npl + b], s->c, s->tmp);
    double *sw = s->c;
    s->c = s->tmp;
    s->tmp = sw;
    s->cur = b;
    s->g = &s->pl[b]->g;
}

/* One step of the map, S(dt/2) A S(dt/2): a into b (a is left after its
 * first half step); work as s->work. */
static gs_status map_step(const gs_grid *g, const gs_segdiff *sd, double *a, double *b,
                          double *work)
{
    double half = 0.5 * g->dt;
    gs_status st = gs_segdiff_apply(sd, a, half, work);
    if (st != GS_OK) return st;
    gs_grid_apply(g, a, b);
    return gs_segdiff_apply(sd, b, half, work);
}

gs_status gs_sim_step(gs_sim *s)
{
    if (!s) return GS_EINVAL;
    const gs_segdiff *sd = &s->sd;
    int from = s->cur;
    if (s->nph) {
        int k = phase_of_step(s, s->nsteps);
        if (s->ph_plan[k] != s->cur) {
            memcpy(s->prev, s->c, (size_t)s->g->ncells * sizeof(double));
            switch_grid(s, s->ph_plan[k]);
        }
        sd = &s->sds[k];
    }
    size_t n = (size_t)s->g->ncells;
    if (from == s->cur) memcpy(s->prev, s->c, n * sizeof(double));
    gs_status st = map_step(s->g, sd, s->c, s->tmp, s->work);
    s->steady = 0;
    if (st == GS_OK) {
        double *sw = s->c;
        s->c = s->tmp;
        s->tmp = sw;
    }
    if (s->fault_step == s->nsteps + 1) s->c[n / 2] = NAN;
    if (st == GS_OK) st = check_field(s);
    if (st != GS_OK) {
        /* back to the state before the step, on its own grid */
        s->cur = from;
        if (s->nph) s->g = &s->pl[from]->g;
        memcpy(s->c, s->prev, (size_t)s->g->ncells * sizeof(double));
        return st;
    }
    s->nsteps++;
    s->t = (double)s->nsteps * s->dt;
    return GS_OK;
}

gs_status gs_sim_run_to(gs_sim *s, double t)
{
    /* a t beyond 2^53 steps would overflow the step count (lround) */
    if (!s || !(t >= 0) || !(t / s->dt <= 9007199254740992.0)) return GS_EINVAL;
    long target = lround(t / s->dt);
    while (s->nsteps < target) {
        if (gs_cancelled()) return GS_ECANCEL;
        gs_status st = gs_sim_step(s);
        if (st != GS_OK) return st;
    }
    return GS_OK;
}

/* max |T(c) - c| for one step T of the time stepping (no state changed) */
static gs_status step_residual(gs_sim *s, double *res)
{
    size_t n = (size_t)s->g->ncells;
    memcpy(s->prev, s->c, n * sizeof(double));
    gs_status st = map_step(s->g, &s->sd, s->prev, s->tmp, s->work);
    double m = 0;
    for (size_t i = 0; st == GS_OK && i < n; i++) {
        double d = fabs(s->tmp[i] - s->c[i]);
        if (!(d <= m)) m = d;
    }
    *res = m;
    return st;
}

/* companions: 0 and 1 every count halved once and twice, 2 the spatial
 * counts halved with the run's steps */
#define NCOMP 3
/* Companion l's parameters: l = 0, 1 every count halved once and twice
 * (steps too when `steps`), l = 2 the spatial counts halved once with the
 * run's steps. */
static gs_status companion_params(const gs_params *p, int l, int steps, gs_params *q)
{
    return gs_params_coarse(p, l < 2 ? l + 1 : 1, steps && l < 2, q);
}

/* The field of `from` sampled on the grid of `to`: each cell of `to` takes
 * the value of the cell of `from` at its centroid (a starting point for
 * Newton, which imposes the mass itself: the conservative remap costs 5 to
 * 10 times the steady solve it would save). */
static void sample_field(const gs_sim *from, const gs_sim *to, double *out)
{
    const gs_grid *f = from->g, *t = to->g;
    for (long i = 0; i < t->ncells; i++) {
        long j = gs_grid_locate(f, t->xc[i], t->zc[i]);
        out[i] = j >= 0 ? from->c[j] : to->c[i];
    }
}

static gs_status steady_from(gs_sim *s, double max_rotations, const double *guess,
                             gs_steady_info *info);

/* The sampled coarse state v, time-stepped on s's grid for one passage
 * through the layer (t_L = pi eps / (1 - eps^2), model.md s.2): the
 * layer then holds what the fine layer makes of the bed it is fed, where
 * the sampled one held the coarse layer's front.  From the sampled state
 * alone Newton on the case failed at 5 of 12 cases with Lambda Pe from 30
 * to 1000 (75 factorisations in all); after one passage it converged at
 * all 12 (16), after 2, 3 or 4 passages too (19, 18, 19;
 * docs/method.md s.12). */
static gs_status relax_guess(gs_sim *s, double *v)
{
    size_t n = (size_t)s->g->ncells;
    double tl = GS_PI * s->p.eps / (1 - s->p.eps * s->p.eps);
    int k = (int)ceil(tl / s->dt);
    gs_status st = GS_OK;
    for (int i = 0; i < k && st == GS_OK; i++) {
        memcpy(s->prev, v, n * sizeof *v);
        st = map_step(s->g, &s->sd, s->prev, v, s->work);
    }
    return st;
}

/*
 * gs_sim_steady, grid-sequenced: above Lambda Pe = GS_STEADY_KD, with
 * depth > 0, the case is first solved at half the resolution (companion 0,
 * itself from its own half, down to depth levels; a coarse level gets no
 * time-stepping fallback: where its Newton fails the level above starts as
 * it would have without it), and Newton on the case starts from that
 * steady state sampled onto the grid and relaxed for one layer passage:
 * near the fixed point already, it needs no continuation in Lambda
 * (docs/method.md s.12).  The coarse states' Id are the error bar's
 * companions 0 and 1 (gs_sim_steady_error takes them from s->cid).
 */
static gs_status steady_seq(gs_sim *s, double max_rotations, gs_steady_info *info, int depth)
{
    double *guess = NULL;
    gs_params q;
    gs_sim *h = NULL;
    if (depth > 0 && s->p.lambda * s->p.pe > GS_STEADY_KD &&
        companion_params(&s->p, 0, 1, &q) == GS_OK && q.cells < s->p.cells &&
        gs_sim_new(&q, &h) == GS_OK) {
        gs_status st = steady_seq(h, 0, NULL, depth - 1);
        if (st == GS_ECANCEL || st == GS_ENOMEM) {
            gs_sim_free(h);
            return st;
        }
        if (st == GS_OK) {
            gs_diag d;
            gs_sim_diag(h, &d);
            s->cid[0] = d.id;
            s->cid_ok[0] = 1;
            s->cid[1] = h->cid[0];
            s->cid_ok[1] = h->cid_ok[0];
            guess = malloc((size_t)s->g->ncells * sizeof *guess);
            if (guess) {
                sample_field(h, s, guess);
                if (relax_guess(s, guess) != GS_OK) {
                    free(guess);
                    guess = NULL;
                }
            }
        }
        gs_sim_free(h);
    }
    gs_status st = steady_from(s, max_rotations, guess, info);
    free(guess);
    return st;
}

gs_status gs_sim_steady(gs_sim *s, double max_rotations, gs_steady_info *info)
{
    gs_steady_info tmp;
    if (!info) info = &tmp;
    memset(info, 0, sizeof *info);
    if (!s || s->nph || !(max_rotations >= 0) || max_rotations > 1e6) return GS_EINVAL;
    if (s->g->order != 1) return GS_EINVAL; /* the Newton system is order 1's */
    double t0 = gs_wall_seconds();
    gs_status st = steady_seq(s, max_rotations, info, 2);
    info->seconds = gs_wall_seconds() - t0;
    return st;
}

/* gs_sim_steady's solve from guess (NULL: from the field), with its
 * fallback to time stepping and its check. */
static gs_status steady_from(gs_sim *s, double max_rotations, const double *guess,
                             gs_steady_info *info)
{
    gs_steady_info tmp;
    if (!info) info = &tmp;
    memset(info, 0, sizeof *info);
    size_t n = (size_t)s->g->ncells;
    double *c = malloc(n * sizeof *c);
    if (!c) return GS_ENOMEM;
    gs_steady_info r;
    gs_status st;
    double done = 0, t0 = s->t;
    long n0 = s->nsteps;
    for (;;) {
        memcpy(c, s->c, n * sizeof *c);
        st = gs_steady_solve(s->g, &s->sd, c, guess, 100, &r);
        guess = NULL; /* a retry after time stepping starts from the field */
        if (st == GS_OK || st == GS_ENOMEM || st == GS_ECANCEL || done >= max_rotations) break;
        /* fall back: time-step 5 rotations (then as many again as done so
         * far, or what is left) and retry: a retry costs as much as the
         * attempt that failed (at Lambda Pe = 1e4, 50 factorisations, 19 s),
         * so they are spaced at 5, 10, 20, 40 ... rotations */
        info->fallback = 1;
        double want = done > 5 ? done : 5;
        double chunk = max_rotations - done < want ? max_rotations - done : want;
        st = gs_sim_run_to(s, s->t + GS_TWO_PI * chunk);
        if (st != GS_OK) break;
        done += chunk;
    }
    if (st == GS_OK) { /* the steady state: t and the step count as they were */
        memcpy(s->c, c, n * sizeof *c);
        s->t = t0;
        s->nsteps = n0;
    }
    free(c);
    int fb = info->fallback;
    *info = r;
    info->fallback = fb;
    info->fallback_rotations = done;
    gs_status rs = step_residual(s, &info->residual);
    if (st == GS_OK) st = rs;
    s->steady = st == GS_OK;
    return st;
}

gs_status gs_sim_steady_error(const gs_sim *s, double max_rotations, gs_idest *out)
{
    if (!s || !out || s->nph) return GS_EINVAL;
    gs_diag d;
    gs_sim_diag(s, &d);
    double id[NCOMP];
    for (int l = 0; l < NCOMP; l++) { /* as gs_errest's companions */
        if (l < 2 && s->cid_ok[l]) { /* found by gs_sim_steady on its way */
            id[l] = s->cid[l];
            continue;
        }
        gs_params q;
        gs_sim *c = NULL;
        double *guess = NULL;
        gs_status st = companion_params(&s->p, l, 1, &q);
        if (st == GS_OK) st = gs_sim_new(&q, &c);
        /* from s's steady state, where s holds it */
        if (st == GS_OK && s->steady &&
            (guess = malloc(gs_sim_ncells(c) * sizeof *guess)))
            sample_field(s, c, guess);
        if (st == GS_OK)
            st = guess ? steady_from(c, max_rotations, guess, NULL)
                       : gs_sim_steady(c, max_rotations, NULL);
        free(guess);
        if (st == GS_OK) {
            gs_diag e;
            gs_sim_diag(c, &e);
            id[l] = e.id;
        }
        gs_sim_free(c);
        if (st != GS_OK) return st;
    }
    out->id = d.id;
    out->id_half = id[0];
    out->id_quarter = id[1];
    out->id_space_half = id[2];
    out->extrapolated = 2 * d.id - id[0]; /* Richardson with order 1 */
    return gs_id_error_split(d.id, id[0], id[1], id[2], &out->err, &out->order);
}

gs_status gs_sim_relaxation(const gs_sim *s, gs_relax *out)
{
    if (!s || !out || s->nph) return GS_EINVAL;
    if (s->g->order != 1) return GS_EINVAL; /* the linearised map is order 1's, as the steady state */
    memset(out, 0, sizeof *out);
    size_t n = (size_t)s->g->ncells;
    double *c = malloc(n * sizeof *c);
    if (!c) return GS_ENOMEM;
    int m = s->p.steps_per_rotation;
    gs_status st = GS_OK;
    /* the state itself (k = 0), then its sensitivity: the same from the
     * state perturbed by 1e-12 (a fixed pattern, inside (0, 1)) */
    for (int k = 0; k <= 2 && st == GS_OK; k++) {
        for (size_t i = 0; i < n; i++) {
            double v = s->c[i], d = 1e-12 * sin(0.61 * (double)i + 1.7 * k);
            c[i] = k > 0 && v > 1e-9 && v < 1 - 1e-9 ? v + d : v;
        }
        double mr, mi, tl;
        st = gs_steady_slowest(s->g, &s->sd, c, 20, &mr, &mi, &tl);
        if (st != GS_OK) break;
        double md = hypot(mr, mi), ef = md < 1 ? -1 / (m * log(md)) : INFINITY;
        if (k == 0) {
            out->mu_re = mr;
            out->mu_im = mi;
            out->ritz_residual = tl;
            out->per_rotation = pow(md, m);
            out->efold_rotations = out->efold_lo = out->efold_hi = ef;
        }
        if (ef < out->efold_lo) out->efold_lo = ef;
        if (ef > out->efold_hi) out->efold_hi = ef;
    }
    free(c);
    if (st != GS_OK) return st;
    /* a well-conditioned figure moves by about the perturbation (2e-13 to
     * 1e-12 of itself at Lambda = 1, Pe = 5), an ill-conditioned one by
     * percent (Lambda = Pe = 10): flagged when it moves in the digits that
     * are printed (three; 1e-4 leaves a factor 10) */
    out->ill_conditioned = out->efold_hi - out->efold_lo > 1e-4 * out->efold_rotations;
    return GS_OK;
}

void gs_sim_inject_fault(gs_sim *s, long step)
{
    if (s) s->fault_step = step;
}

double gs_sim_time(const gs_sim *s) { return s->t; }
long gs_sim_steps(const gs_sim *s) { return s->nsteps; }
const gs_params *gs_sim_params(const gs_sim *s) { return &s->p; }
size_t gs_sim_ncells(const gs_sim *s) { return (size_t)base_grid(s)->ncells; }
const double *gs_sim_area(const gs_sim *s) { return base_grid(s)->area; }
const double *gs_sim_xc(const gs_sim *s) { return base_grid(s)->xc; }
const double *gs_sim_zc(const gs_sim *s) { return base_grid(s)->zc; }
const unsigned char *gs_sim_layer(const gs_sim *s) { return base_grid(s)->layer; }
const int *gs_sim_band(const gs_sim *s) { return base_grid(s)->band; }

const double *gs_sim_conc(const gs_sim *s)
{
    if (!s->nph || s->cur == 0) return s->c;
    /* the remap to the base grid and the buffer are caches owned by the
     * handle, not part of its state: built here on first use */
    gs_remap *r = (gs_remap *)&s->rm[s->cur * s->npl];
    if (!r->rowptr && gs_remap_build(r, &s->pl[s->cur]->g, &s->pl[0]->g) != GS_OK) return NULL;
    gs_remap_apply(r, s->c, s->basebuf);
    return s->basebuf;
}

const double *gs_sim_state(const gs_sim *s, size_t *n)
{
    *n = (size_t)s->g->ncells;
    return s->c;
}

gs_status gs_sim_restore(gs_sim *s, const double *c, size_t n, long nsteps, double mass0)
{
    if (!s || !c || nsteps < 0 || !(mass0 >= 0)) return GS_EINVAL;
    /* everything checked before the handle changes (a refused state leaves
     * it as it was, on its own grid) */
    int b = s->nph ? s->ph_plan[nsteps > 0 ? phase_of_step(s, nsteps - 1) : 0] : s->cur;
    const gs_grid *g = s->nph ? &s->pl[b]->g : s->g;
    if (n != (size_t)g->ncells) return GS_EINVAL;
    for (long i = 0; i < g->ncells; i++)
        if (!(c[i] >= -1e-9 && c[i] <= 1 + 1e-9)) return GS_EINVAL;
    s->cur = b;
    s->g = g;
    memcpy(s->c, c, (size_t)s->g->ncells * sizeof(double));
    s->steady = 0;
    s->nsteps = nsteps;
    s->t = (double)nsteps * s->dt;
    s->mass0 = mass0;
    return GS_OK;
}

double gs_sim_mass0(const gs_sim *s) { return s->mass0; }

gs_status gs_sim_set_conc(gs_sim *s, const double *c)
{
    if (!s || !c) return GS_EINVAL;
    /* the new field is given on the base grid; checked before the handle
     * moves to it */
    const gs_grid *g = s->nph ? &s->pl[0]->g : s->g;
    for (long i = 0; i < g->ncells; i++)
        if (!(c[i] >= 0 && c[i] <= 1)) return GS_EINVAL;
    if (s->nph) {
        s->cur = 0;
        s->g = g;
    }
    memcpy(s->c, c, (size_t)s->g->ncells * sizeof(double));
    s->steady = 0;
    s->t = 0;
    s->nsteps = 0;
    s->mass0 = total_mass(s);
    /* the field's mean is the mixture's from now on (Id is measured
     * against it, the error bars' companions start from it); a field of
     * the parameters' mean keeps it bit for bit */
    double a = 0;
    for (long i = 0; i < s->g->ncells; i++) a += s->g->area[i];
    double m = s->mass0 / a;
    if (m > 0 && m < 1 && fabs(m - s->p.mean) > 1e-12) s->p.mean = m;
    return GS_OK;
}

void gs_sim_diag(const gs_sim *s, gs_diag *d)
{
    double cb = s->p.mean, a = 0, v = 0, lo = INFINITY, hi = -INFINITY;
    for (long i = 0; i < s->g->ncells; i++) {
        double ci = s->c[i], ai = s->g->area[i];
        a += ai;
        v += ai * (ci - cb) * (ci - cb);
        if (ci < lo) lo = ci;
        if (ci > hi) hi = ci;
    }
    d->t = s->t;
    d->id = v / (a * cb * (1 - cb));
    d->mass_rel_err = s->mass0 > 0 ? (total_mass(s) - s->mass0) / s->mass0 : 0;
    d->c_min = lo;
    d->c_max = hi;
}

void gs_sim_stats(const gs_sim *s, gs_stats *st)
{
    size_t nl = 0;
    for (long i = 0; i < s->g->ncells; i++) nl += s->g->layer[i];
    st->ncells = (size_t)s->g->ncells;
    st->nlayer = nl;
    st->nnz = (size_t)s->g->nnz;
    st->build_seconds = s->build_s;
    st->area_rel_err = s->g->area_quad_err;
    st->dt = s->dt;
}

long gs_sim_locate(const gs_sim *s, double x, double z)
{
    return gs_grid_locate(base_grid(s), x, z);
}

/* The lowest z of the raster on grid g: -1 up to half full, the drum's
 * lowest point d - 1 above (the centre at z = d < 0). */
static double raster_bottom(const gs_grid *g)
{
    return g->flow.d < 0 ? g->flow.d - 1 : -1;
}

double gs_sim_raster_bottom(const gs_sim *s)
{
    return raster_bottom(s->g);
}

/* The cell of each pixel of an nx-by-nz raster on grid g (-1 outside). */
static void raster_map(const gs_grid *g, int nx, int nz, long *map)
{
    double zlo = raster_bottom(g);
    for (int r = 0; r < nz; r++) {
        double z = zlo * (r + 0.5) / nz;
        for (int q = 0; q < nx; q++)
            map[(size_t)r * (size_t)nx + (size_t)q] = gs_grid_locate(g, -1 + 2 * (q + 0.5) / nx, z);
    }
}

void gs_sim_raster(const gs_sim *s, int nx, int nz, double *out)
{
    /* the map is a cache inside s: the call changes nothing a caller sees
     * (and, like every call on s, is for one thread at a time) */
    gs_sim *m = (gs_sim *)s;
    size_t np = (size_t)nx * (size_t)nz;
    if (s->rmap_g != s->g || s->rmap_nx != nx || s->rmap_nz != nz) {
        free(m->rmap);
        m->rmap_g = NULL;
        if ((m->rmap = malloc((np ? np : 1) * sizeof *m->rmap))) {
            raster_map(s->g, nx, nz, m->rmap);
            m->rmap_g = s->g;
            m->rmap_nx = nx;
            m->rmap_nz = nz;
        }
    }
    if (!s->rmap) { /* out of memory: pixel by pixel */
        double zlo = raster_bottom(s->g);
        for (int r = 0; r < nz; r++)
            for (int q = 0; q < nx; q++) {
                long i = gs_grid_locate(s->g, -1 + 2 * (q + 0.5) / nx, zlo * (r + 0.5) / nz);
                out[(size_t)r * (size_t)nx + (size_t)q] = i < 0 ? NAN : s->c[i];
            }
        return;
    }
    for (size_t j = 0; j < np; j++) out[j] = s->rmap[j] < 0 ? NAN : s->c[s->rmap[j]];
}

/*
 * Companion runs for the error of Id (accuracy.c): the same case at the
 * resolutions halved once and twice, from the same mixed start.  Their Id
 * at a time between two of their steps is interpolated linearly, so the
 * run's output times need not fall on the companions' steps.
 */
struct gs_errest {
    gs_sim *c[NCOMP];
    double id[NCOMP];          /* Id of each companion at the last time asked */
    double tp[NCOMP], idp[NCOMP]; /* time and Id of each one step back */
    double idc[NCOMP];         /* Id of each companion at its own time c->t */
};

gs_status gs_errest_new(const gs_sim *s, gs_errest **out)
{
    if (!s || !out) return GS_EINVAL;
    *out = NULL;
    gs_errest *e = calloc(1, sizeof *e);
    if (!e) return GS_ENOMEM;
    gs_status st = GS_OK;
    for (int l = 0; l < NCOMP && st == GS_OK; l++) {
        gs_params q;
        st = companion_params(&s->p, l, 1, &q);
        if (st == GS_OK)
            st = s->nph ? gs_sim_new_modulated(&q, s->ph, s->nph, s->period, &e->c[l])
                        : gs_sim_new(&q, &e->c[l]);
        if (st != GS_OK && s->nph) { /* a switch time off the coarse steps */
            st = companion_params(&s->p, l, 0, &q);
            if (st == GS_OK) st = gs_sim_new_modulated(&q, s->ph, s->nph, s->period, &e->c[l]);
        }
    }
    if (st != GS_OK) {
        gs_errest_free(e);
        return st;
    }
    for (int l = 0; l < NCOMP; l++) { /* all start mixed: Id = 0 at t = 0 */
        gs_diag d;
        gs_sim_diag(e->c[l], &d);
        e->tp[l] = e->c[l]->t;
        e->idp[l] = e->idc[l] = d.id;
    }
    *out = e;
    return GS_OK;
}

void gs_errest_free(gs_errest *e)
{
    if (!e) return;
    for (int l = 0; l < NCOMP; l++) gs_sim_free(e->c[l]);
    free(e);
}

/* Id of companion l at time t (not before its previous step): steps on
 * until its time reaches t, then interpolates between its last two steps. */
static gs_status companion_id(gs_errest *e, int l, double t, double *id)
{
    gs_sim *c = e->c[l];
    double tol = 1e-9 * c->dt;
    if (t < e->tp[l] - tol) return GS_EINVAL; /* before the step kept */
    int stepped = 0;
    gs_diag d;
    while (c->t < t - tol) {
        if (c->t + c->dt >= t - tol) { /* the last step: keep where it starts */
            if (stepped) gs_sim_diag(c, &d);
            e->tp[l] = c->t;
            e->idp[l] = stepped ? d.id : e->idc[l];
        }
        gs_status st = gs_sim_step(c);
        if (st != GS_OK) return st;
        stepped = 1;
    }
    if (stepped) { /* Id only where it is used, not after every step */
        gs_sim_diag(c, &d);
        e->idc[l] = d.id;
    }
    if (fabs(c->t - t) <= tol || c->t <= e->tp[l])
        *id = e->idc[l];
    else
        *id = e->idp[l] + (e->idc[l] - e->idp[l]) * (t - e->tp[l]) / (c->t - e->tp[l]);
    return GS_OK;
}

gs_status gs_errest_run_to(gs_errest *e, double t)
{
    if (!e || !(t >= 0)) return GS_EINVAL;
    for (int l = 0; l < NCOMP; l++) /* finite, within 2^53 of each companion's steps */
        if (!(t / e->c[l]->dt <= 9007199254740992.0)) return GS_EINVAL;
    for (int l = 0; l < NCOMP; l++) {
        gs_status st = companion_id(e, l, t, &e->id[l]);
        if (st != GS_OK) return st;
    }
    return GS_OK;
}

gs_status gs_errest_eval(const gs_errest *e, double id, gs_idest *out)
{
    if (!e || !out) return GS_EINVAL;
    out->id = id;
    out->id_half = e->id[0];
    out->id_quarter = e->id[1];
    out->id_space_half = e->id[2];
    gs_status st = gs_id_error_split(id, e->id[0], e->id[1], e->id[2], &out->err, &out->order);
    out->extrapolated = 2 * id - e->id[0]; /* Richardson with order 1 */
    return st;
}

/* A cell's polygon into caller arrays (gs_sim_cell_polygon's contract), for
 * any streamline grid: gs_sim's and gs_msim's. */
gs_status gs_grid_polygon_out(const gs_grid *g, size_t cell, int nseg, double *x, double *z,
                              size_t nmax, size_t *nv)
{
    if (nv) *nv = 0;
    if (!g || !nv || nseg < 1 || nseg > 64) return GS_EINVAL;
    if (cell >= (size_t)g->ncells) return GS_EINVAL;
    size_t cap = GS_CELL_POLYGON_MAX(nseg);
    double *buf = malloc(2 * cap * sizeof *buf);
    if (!buf) return GS_ENOMEM;
    int n = gs_grid_cell_polygon(g, (long)cell, nseg, buf, buf + cap);
    *nv = (size_t)n;
    gs_status st = GS_OK;
    if ((size_t)n > nmax || (n > 0 && (!x || !z))) {
        st = GS_EINVAL;
    } else {
        memcpy(x, buf, (size_t)n * sizeof *x);
        memcpy(z, buf + cap, (size_t)n * sizeof *z);
    }
    free(buf);
    return st;
}

gs_status gs_sim_cell_polygon(const gs_sim *s, size_t cell, int nseg, double *x,
                              double *z, size_t nmax, size_t *nv)
{
    if (nv) *nv = 0;
    if (!s) return GS_EINVAL;
    return gs_grid_polygon_out(base_grid(s), cell, nseg, x, z, nmax, nv);
}
