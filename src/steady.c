/*
 * steady.c -- the steady state as the fixed point of the time-step map.
 *
 * Under a constant rotation one step is the map T(c) = S(dt/2) P S(dt/2) c
 * (sim.c): P the exact-area advection matrix, S the segregation/diffusion
 * sub-steps on every layer column (segdiff.c).  The steady state the time
 * stepping converges to is the fixed point c = T(c); we solve for it
 * directly, with the sub-steps as unknowns of their own, so the system stays
 * as sparse as the step itself:
 *
 *   unknowns  c (every cell), and for each active column (two or more finite
 *             volumes) the column values after every sub-step of the first
 *             half step (y_1 .. y_m) and of the second (z_1 .. z_m);
 *   y_0 = Avg(c),  a = c on cells outside the columns, Bcast(y_m) in them,
 *   b = P a,       z_0 = Avg(b);
 *   sub-step k:    h (y_k - y_{k-1}) = tau [theta R(y_k) + (1 - theta) R(y_{k-1})]
 *                  (the same coefficients, sub-step count and theta as the
 *                  time stepping, from gs_column_plan), divided by h;
 *   fixed point:   c = b outside the columns, c = Bcast(z_m) in them.
 *
 * Avg averages the member cells of a column's finite volume, Bcast writes
 * the volume's value back to its members.  The map conserves mass, so the
 * system is singular once per closed set of cells (a connected component of
 * the coupling by P and by the columns: the whole drum, and at fill > 1/2
 * each never-surfacing ring cycle): in each component one fixed-point
 * equation is replaced by its mass, sum area c = the initial guess's mass.
 *
 * A cell outside the columns whose row of P is a pure shift (one entry, 1:
 * most of the bed) equals its source's a at the fixed point; such copies
 * are left out of the Newton matrix and follow what they copy.
 *
 * Newton with the exact Jacobian, factorised by KLU (SuiteSparse; UMFPACK
 * only turns the triplets into columns, once); the ordering is computed
 * once, the factors kept between iterations with Broyden's updates on them
 * and refreshed only where a step fails.  Iterates are kept in [0, 1] and
 * the step is halved while it does not reduce the residual.  At the end the
 * fixed point is checked with the time stepping's own code: max |T(c) - c|
 * is returned.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <arpack/arpack.h>
#include <suitesparse/klu.h>
#include <suitesparse/umfpack.h>

#include "gs_internal.h"

typedef struct {
    int n, nsub;         /* finite volumes, sub-steps per half step */
    double tau, theta;
    double *gp, *gm;     /* n - 1 face coefficients */
    const gs_column *col;
    long base;           /* first unknown of the column's stages */
} scol;

typedef struct {
    const gs_grid *g;
    const gs_segdiff *sd;
    double t;            /* the half step the columns advance */
    double seg, dif;     /* drift speed (Lambda delta0, the continuation's) and diffusivity */
    long N, nvar;        /* cells, unknowns */
    int nc;              /* active columns */
    scol *cols;
    int *colof, *grpof;  /* cell -> active column, finite volume (-1: none) */
    long *rep;           /* cell -> representative of its component */
    unsigned char *isrep;/* 1 where the fixed-point row is the mass row */
    double *cmass, *carea; /* per representative: mass, area */
    unsigned char *hascol; /* per representative: the component has columns */
    long *reps;          /* representatives of the components with columns */
    int nrep;
    /* unknowns that are copies: a bed cell whose row of P is a pure shift
     * (one entry, 1) equals the unknown holding its source's a, so it is
     * left out of the Newton matrix (the bed's rings are most of the grid,
     * and most of their cells move by exactly one cell per step) */
    long *ali;           /* unknown -> the unknown it equals (itself if none) */
    long *red;           /* unknown -> its index in the Newton matrix, -1 for a copy */
    long *fullof;        /* index in the Newton matrix -> unknown */
    long nred;           /* unknowns in the Newton matrix */
    double *a, *b, *G;   /* work */
    double *y0, *R, *jl, *jd, *ju, *R0, *jl0, *jd0, *ju0;
    /* triplets */
    long nz, cap;
    int *Ti, *Tj;
    double *Tx;
} sys;

static long var_stage(const scol *c, int half, int k, int gi)
{
    return c->base + (long)((half * c->nsub + k - 1) * c->n + gi);
}

static long find(long *par, long i)
{
    while (par[i] != i) {
        par[i] = par[par[i]];
        i = par[i];
    }
    return i;
}

static void unite(long *par, long i, long j)
{
    i = find(par, i);
    j = find(par, j);
    if (i != j) {
        if (i < j) par[j] = i;
        else par[i] = j;
    }
}

static void sys_free(sys *S)
{
    if (S->cols)
        for (int i = 0; i < S->nc; i++) {
            free(S->cols[i].gp);
            free(S->cols[i].gm);
        }
    free(S->cols);
    free(S->colof);
    free(S->grpof);
    free(S->rep);
    free(S->isrep);
    free(S->cmass);
    free(S->hascol);
    free(S->reps);
    free(S->carea);
    free(S->ali);
    free(S->red);
    free(S->fullof);
    free(S->a);
    free(S->b);
    free(S->G);
    free(S->y0);
    free(S->Ti);
    free(S->Tj);
    free(S->Tx);
    memset(S, 0, sizeof *S);
}

static long var_a(const sys *S, long k);

/* S->ali, S->red, S->fullof: with alias, every cell outside the columns in
 * a component with columns whose row of P is one entry 1 (a pure shift from
 * cell e) is a copy of the unknown holding a_e, followed along the chain of
 * such shifts to its end; par: the cells' components. */
static gs_status find_copies(sys *S, const long *par, int alias)
{
    const gs_grid *g = S->g;
    long N = S->N, nv = S->nvar;
    S->ali = malloc((size_t)nv * sizeof(long));
    S->red = malloc((size_t)nv * sizeof(long));
    S->fullof = malloc((size_t)nv * sizeof(long));
    if (!S->ali || !S->red || !S->fullof) return GS_ENOMEM;
    for (long i = 0; i < nv; i++) S->ali[i] = i;
    long *src = S->red; /* scratch: the pure shift's source, -1 none, -2 resolved */
    for (long j = 0; j < N; j++) {
        src[j] = -1;
        if (!alias || S->colof[j] >= 0 || !S->hascol[par[j]]) continue;
        long e = -1;
        int nz = 0;
        for (long k = g->rowptr[j]; k < g->rowptr[j + 1]; k++)
            if (g->val[k] != 0) {
                nz++;
                e = g->val[k] == 1 ? g->colidx[k] : -1;
            }
        if (nz == 1 && e >= 0 && e != j) src[j] = e;
    }
    for (long j = 0; j < N; j++) {
        if (src[j] < 0) continue;
        /* the chain's end: a cell that is no copy, or one already resolved */
        long e = j, steps = 0;
        while (src[e] >= 0 && steps <= N) {
            e = src[e];
            steps++;
        }
        if (steps > N) {
            /* a closed ring of shifts (cannot be in a component with
             * columns): no cell on the path is a copy */
            for (long q = j, k = 0; k <= N && src[q] >= 0; k++) {
                long nx = src[q];
                src[q] = -1;
                q = nx;
            }
            continue;
        }
        long t = src[e] == -2 ? S->ali[e] : var_a(S, e);
        for (long q = j; src[q] >= 0;) {
            long nx = src[q];
            S->ali[q] = t;
            src[q] = -2;
            q = nx;
        }
    }
    S->nred = 0;
    for (long i = 0; i < nv; i++) {
        S->red[i] = S->ali[i] == i ? S->nred : -1;
        if (S->ali[i] == i) S->fullof[S->nred++] = i;
    }
    return GS_OK;
}

static gs_status sys_build(sys *S, const gs_grid *g, const gs_segdiff *sd,
                           double t, const double *c, int alias)
{
    memset(S, 0, sizeof *S);
    S->g = g;
    S->sd = sd;
    S->t = t;
    S->N = g->ncells;
    long N = S->N;
    S->cols = calloc((size_t)sd->ncol, sizeof *S->cols);
    S->colof = malloc((size_t)N * sizeof(int));
    S->grpof = malloc((size_t)N * sizeof(int));
    S->rep = malloc((size_t)N * sizeof(long));
    S->isrep = calloc((size_t)N, 1);
    S->cmass = calloc((size_t)N, sizeof(double));
    S->carea = calloc((size_t)N, sizeof(double));
    S->hascol = calloc((size_t)N, 1);
    S->a = malloc((size_t)N * sizeof(double));
    S->b = malloc((size_t)N * sizeof(double));
    int nm = sd->nmax + 1;
    S->y0 = malloc((size_t)(10 * nm) * sizeof(double));
    if (!S->cols || !S->colof || !S->grpof || !S->rep || !S->isrep ||
        !S->cmass || !S->carea || !S->hascol || !S->a || !S->b || !S->y0)
        return GS_ENOMEM;
    S->R = S->y0 + nm;
    S->jl = S->R + nm;
    S->jd = S->jl + nm;
    S->ju = S->jd + nm;
    S->R0 = S->ju + nm;
    S->jl0 = S->R0 + nm;
    S->jd0 = S->jl0 + nm;
    S->ju0 = S->jd0 + nm;
    for (long j = 0; j < N; j++) S->colof[j] = S->grpof[j] = -1;
    double seg = sd->lambda * sd->eps, dif = sd->eps * sd->eps / sd->pe;
    S->seg = seg;
    S->dif = dif;
    /* the plan as the time stepping's (segdiff.c): for another law than size
     * the face coefficients only bound the drain rate */
    double segb = sd->size_law ? seg : seg * gs_law_bound(sd->law);
    long base = N;
    for (int i = 0; i < sd->ncol; i++) {
        const gs_column *col = &sd->cols[i];
        if (col->n < 2) continue;
        scol *sc = &S->cols[S->nc];
        sc->col = col;
        sc->n = col->n;
        sc->gp = malloc((size_t)col->n * sizeof(double));
        sc->gm = malloc((size_t)col->n * sizeof(double));
        if (!sc->gp || !sc->gm) {
            S->nc++;
            return GS_ENOMEM;
        }
        sc->nsub = gs_column_plan(col->n, col->h, segb, dif, t, sd->max_substeps,
                                  sc->gp, sc->gm, &sc->tau, &sc->theta);
        sc->base = base;
        base += 2L * sc->nsub * sc->n;
        for (int gi = 0; gi < col->n; gi++)
            for (long q = col->first[gi]; q < col->first[gi + 1]; q++) {
                S->colof[col->members[q]] = S->nc;
                S->grpof[col->members[q]] = gi;
            }
        S->nc++;
    }
    S->nvar = base;
    if (S->nvar > 2000000000L) return GS_ENOMEM; /* UMFPACK's int indices */
    /* closed sets of cells: coupled by P and by the columns */
    long *par = S->rep;
    for (long j = 0; j < N; j++) par[j] = j;
    for (long j = 0; j < N; j++)
        for (long k = g->rowptr[j]; k < g->rowptr[j + 1]; k++)
            if (g->val[k] != 0) unite(par, j, g->colidx[k]);
    for (int i = 0; i < S->nc; i++) {
        const gs_column *col = S->cols[i].col;
        for (long q = 1; q < col->first[col->n]; q++)
            unite(par, col->members[0], col->members[q]);
    }
    for (long j = 0; j < N; j++) par[j] = find(par, j);
    for (long j = 0; j < N; j++)
        if (S->colof[j] >= 0) S->hascol[par[j]] = 1;
    gs_status st = find_copies(S, par, alias);
    if (st != GS_OK) return st;
    /* each component's representative, whose row becomes the mass row: its
     * first cell that is no copy (the root itself where nothing is one) */
    long *first = malloc((size_t)N * sizeof(long));
    if (!first) return GS_ENOMEM;
    for (long j = 0; j < N; j++) first[j] = -1;
    for (long j = 0; j < N; j++)
        if (first[par[j]] < 0 && S->ali[j] == j) first[par[j]] = j;
    for (long j = 0; j < N; j++) par[j] = first[par[j]];
    free(first);
    for (long j = 0; j < N; j++) S->hascol[j] = 0;
    for (long j = 0; j < N; j++) {
        S->cmass[par[j]] += g->area[j] * c[j];
        S->carea[par[j]] += g->area[j];
    }
    for (long j = 0; j < N; j++) {
        S->isrep[par[j]] = 1;
        if (S->colof[j] >= 0) S->hascol[par[j]] = 1;
    }
    for (long j = 0; j < N; j++) S->nrep += S->isrep[j] && S->hascol[j];
    S->reps = malloc((size_t)(S->nrep + 1) * sizeof(long));
    if (!S->reps) return GS_ENOMEM;
    S->nrep = 0;
    for (long j = 0; j < N; j++)
        if (S->isrep[j] && S->hascol[j]) S->reps[S->nrep++] = j;
    S->G = malloc((size_t)S->nvar * sizeof(double));
    if (!S->G) return GS_ENOMEM;
    return GS_OK;
}

/* entry (i, j) of the Jacobian, as a triplet of the Newton matrix: the
 * rows of the copies are left out (each is solved by its copy), their
 * columns go to the unknowns they copy */
static void push(sys *S, long i, long j, double v)
{
    if (S->red[i] < 0) return;
    if (S->nz < S->cap) {
        S->Ti[S->nz] = (int)S->red[i];
        S->Tj[S->nz] = (int)S->red[S->ali[j]];
        S->Tx[S->nz] = v;
    }
    S->nz++;
}

/* the unknown that holds a_k: c_k outside the columns, y_m in them */
static long var_a(const sys *S, long k)
{
    int i = S->colof[k];
    if (i < 0) return k;
    const scol *sc = &S->cols[i];
    return var_stage(sc, 0, sc->nsub, S->grpof[k]);
}

/* the column's flux: the size law's face coefficients, or the law */
static gs_colflux col_flux(const sys *S, const scol *sc)
{
    gs_colflux f = {sc->gp, sc->gm, sc->col->h, S->seg, S->dif,
                    S->sd->size_law ? NULL : S->sd->law};
    return f;
}

/* y0 = Avg(v) for column sc */
static void col_avg(const scol *sc, const double *v, double *y0)
{
    const gs_column *col = sc->col;
    for (int gi = 0; gi < sc->n; gi++) {
        double m = 0;
        for (long q = col->first[gi]; q < col->first[gi + 1]; q++)
            m += v[col->members[q]] * col->marea[q];
        y0[gi] = m / col->areas[gi];
    }
}

/*
 * Residual G(x) and, when jac, the Jacobian as triplets (the same order
 * every call, zeros included, so the pattern is fixed).
 */
static void evaluate(sys *S, const double *x, int jac)
{
    const gs_grid *g = S->g;
    long N = S->N;
    S->nz = 0;
    /* a, b */
    for (long k = 0; k < N; k++) S->a[k] = x[var_a(S, k)];
    gs_grid_apply(g, S->a, S->b);
    /* stage equations */
    for (int i = 0; i < S->nc; i++) {
        const scol *sc = &S->cols[i];
        const gs_column *col = sc->col;
        int n = sc->n;
        const double *h = col->h;
        for (int half = 0; half < 2; half++) {
            for (int k = 1; k <= sc->nsub; k++) {
                const double *yk = x + var_stage(sc, half, k, 0);
                const double *ym;
                if (k > 1) ym = x + var_stage(sc, half, k - 1, 0);
                else {
                    col_avg(sc, half ? S->b : x, S->y0);
                    ym = S->y0;
                }
                gs_colflux fl = col_flux(S, sc);
                gs_column_residual(n, yk, &fl, S->R, S->jl, S->jd, S->ju);
                gs_column_residual(n, ym, &fl, S->R0, S->jl0, S->jd0, S->ju0);
                double ti = sc->tau * sc->theta, te = sc->tau * (1 - sc->theta);
                long row0 = var_stage(sc, half, k, 0);
                for (int gi = 0; gi < n; gi++)
                    S->G[row0 + gi] = (yk[gi] - ym[gi]) -
                                      (ti * S->R[gi] + te * S->R0[gi]) / h[gi];
                if (!jac) continue;
                for (int gi = 0; gi < n; gi++) {
                    long row = row0 + gi;
                    /* d/dy_k */
                    if (gi > 0) push(S, row, row - 1, -ti * S->jl[gi] / h[gi]);
                    push(S, row, row, 1 - ti * S->jd[gi] / h[gi]);
                    if (gi + 1 < n) push(S, row, row + 1, -ti * S->ju[gi] / h[gi]);
                    /* d/dy_{k-1}: T0[gi][gj], gj = gi-1, gi, gi+1 */
                    for (int gj = gi - 1; gj <= gi + 1; gj++) {
                        if (gj < 0 || gj >= n) continue;
                        double t0 = gj == gi ? -1 - te * S->jd0[gi] / h[gi]
                                    : gj < gi ? -te * S->jl0[gi] / h[gi]
                                              : -te * S->ju0[gi] / h[gi];
                        if (k > 1) {
                            push(S, row, var_stage(sc, half, k - 1, gj), t0);
                            continue;
                        }
                        for (long q = col->first[gj]; q < col->first[gj + 1]; q++) {
                            long cell = col->members[q];
                            double w = t0 * col->marea[q] / col->areas[gj];
                            if (!half) {
                                push(S, row, cell, w);
                                continue;
                            }
                            for (long e = g->rowptr[cell]; e < g->rowptr[cell + 1]; e++)
                                push(S, row, var_a(S, g->colidx[e]), w * g->val[e]);
                        }
                    }
                }
            }
        }
    }
    /* fixed-point rows.  A component without columns (a never-surfacing
     * ring) is only moved by P, whose fixed point there is uniform: its
     * rows are c_j = its mean.  In a component with columns the row of
     * the representative r is its mass: sum_j a_j c_j = m with a_j =
     * area_j / area of the component; the Jacobian gets the sparse row
     * e_r in its place and the solve adds the rank-one correction
     * (Sherman-Morrison, see solve_bordered). */
    for (long j = 0; j < N; j++) {
        long r = S->rep[j];
        if (!S->hascol[r]) {
            S->G[j] = x[j] - S->cmass[r] / S->carea[r];
            if (jac) push(S, j, j, 1);
            continue;
        }
        if (S->isrep[j]) {
            S->G[j] = -S->cmass[j];
            if (jac) push(S, j, j, 1);
            continue;
        }
        int i = S->colof[j];
        if (i >= 0) {
            const scol *sc = &S->cols[i];
            long v = var_stage(sc, 1, sc->nsub, S->grpof[j]);
            S->G[j] = x[j] - x[v];
            if (jac) {
                push(S, j, j, 1);
                push(S, j, v, -1);
            }
        } else {
            S->G[j] = x[j] - S->b[j];
            if (jac) {
                push(S, j, j, 1);
                for (long e = g->rowptr[j]; e < g->rowptr[j + 1]; e++)
                    push(S, j, var_a(S, g->colidx[e]), -g->val[e]);
            }
        }
    }
    for (long j = 0; j < N; j++) {
        long r = S->rep[j];
        if (S->hascol[r]) S->G[r] += g->area[j] * x[j];
    }
    for (int q = 0; q < S->nrep; q++) S->G[S->reps[q]] /= S->carea[S->reps[q]];
}

/*
 * Solve J' dx = rhs, where J' is the factorised J'' (rows e_r for the
 * representatives r) with row r replaced by the mass weights a: J' = J'' +
 * sum_r e_r (a_r - e_r)^T.  Woodbury with k = nrep (normally 1):
 * dx = y - Z (I + V^T Z)^{-1} V^T y, y = J''^{-1} rhs, Z = J''^{-1} U.
 */
static double vdot_mass(const sys *S, int q, const double *v)
{
    long r = S->reps[q];
    double m = 0;
    for (long j = 0; j < S->N; j++)
        if (S->rep[j] == r) m += S->g->area[j] * v[S->red[S->ali[j]]];
    return m / S->carea[r] - v[S->red[r]];
}
/* Fill the stages of x from c by running the sub-steps forward (the map
 * itself), so Newton starts from a consistent point. */
static gs_status forward_stages(sys *S, double *x, double *work)
{
    const gs_grid *g = S->g;
    for (int half = 0; half < 2; half++) {
        if (half) {
            /* the copies from what they copy (cells or first-half stages) */
            for (long k = 0; k < S->N; k++) x[k] = x[S->ali[k]];
            for (long k = 0; k < S->N; k++) S->a[k] = x[var_a(S, k)];
            gs_grid_apply(g, S->a, S->b);
        }
        for (int i = 0; i < S->nc; i++) {
            const scol *sc = &S->cols[i];
            col_avg(sc, half ? S->b : x, S->y0);
            for (int k = 1; k <= sc->nsub; k++) {
                gs_colflux fl = col_flux(S, sc);
                gs_status st = gs_column_substep(sc->n, &fl, sc->tau, sc->theta, S->y0, work);
                if (st != GS_OK) return st;
                memcpy(x + var_stage(sc, half, k, 0), S->y0, (size_t)sc->n * sizeof(double));
            }
        }
    }
    return GS_OK;
}

/* Solve the k x k system A x = b in place (partial pivoting); 0 on success */
static int small_solve(int k, double *A, double *b)
{
    for (int c = 0; c < k; c++) {
        int p = c;
        for (int r = c + 1; r < k; r++)
            if (fabs(A[r * k + c]) > fabs(A[p * k + c])) p = r;
        if (!(fabs(A[p * k + c]) > 0)) return -1;
        if (p != c) {
            for (int j = 0; j < k; j++) {
                double t = A[c * k + j];
                A[c * k + j] = A[p * k + j];
                A[p * k + j] = t;
            }
            double t = b[c];
            b[c] = b[p];
            b[p] = t;
        }
        for (int r = c + 1; r < k; r++) {
            double m = A[r * k + c] / A[c * k + c];
            for (int j = c; j < k; j++) A[r * k + j] -= m * A[c * k + j];
            b[r] -= m * b[c];
        }
    }
    for (int c = k - 1; c >= 0; c--) {
        for (int j = c + 1; j < k; j++) b[c] -= A[c * k + j] * b[j];
        b[c] /= A[c * k + c];
    }
    return 0;
}

static double norm_inf(const double *v, long n)
{
    double m = 0;
    for (long i = 0; i < n; i++)
        if (!(fabs(v[i]) <= m)) m = fabs(v[i]);
    return m;
}

/* Broyden updates kept per factorisation at most */
#define BROYDEN_MAX 20

/* Newton's linear algebra: the Newton matrix's columns (pattern fixed after
 * the first call, Map[t] = slot of triplet t), its KLU ordering and factors,
 * the Woodbury work for the mass rows, and Broyden's updates of the inverse
 * since the last factorisation: H = (I + u_nb s_nb^T) ... (I + u_1 s_1^T) J^-1. */
typedef struct {
    int *Ap, *Ai, *Map;
    double *Ax, *Z, *Mw, *xn, *dx; /* Mw: M, a copy, and w (2k^2 + k) */
    double *r;            /* the solve's right-hand side and solution (nred) */
    double *bu, *bs;      /* Broyden's u_i and s_i, BROYDEN_MAX x nred each */
    double *dprev, *sprev;/* the last direction -H G and the step taken along it */
    int nb, hp;           /* updates kept; whether sprev follows from dprev */
    klu_symbolic *sym;
    klu_numeric *num;
    klu_common kc;
    int factors; /* factorisations done */
    int ok;      /* the factors may be used (possibly of an earlier point) */
    long nnz;    /* non-zeros of the Jacobian */
} lin;

static void lin_free(lin *L)
{
    if (L->num) klu_free_numeric(&L->num, &L->kc);
    if (L->sym) klu_free_symbolic(&L->sym, &L->kc);
    free(L->Ap);
    free(L->Ai);
    free(L->Map);
    free(L->Ax);
    free(L->Z);
    free(L->Mw);
    free(L->xn);
    free(L->dx);
    free(L->r);
    free(L->bu);
    free(L->bs);
    free(L->dprev);
    free(L->sprev);
}

/* Factorise the Jacobian of the last evaluate(S, x, 1): J'' (the mass rows
 * replaced by e_r), Z = J''^{-1} U and the Woodbury matrix I + V^T Z. */
static gs_status lin_factor(sys *S, lin *L)
{
    int n = (int)S->nred;
    if (!L->sym) {
        if (umfpack_di_triplet_to_col(n, n, (int)S->nz, S->Ti, S->Tj, S->Tx, L->Ap, L->Ai,
                                      L->Ax, L->Map) != UMFPACK_OK)
            return GS_ENOMEM;
        /* COLAMD: about 30% less fill than AMD on these matrices */
        L->kc.ordering = 1;
        if (!(L->sym = klu_analyze(n, L->Ap, L->Ai, &L->kc))) return GS_ENOMEM;
        L->nnz = L->Ap[n];
    } else {
        memset(L->Ax, 0, (size_t)L->Ap[n] * sizeof *L->Ax);
        for (long t = 0; t < S->nz; t++) L->Ax[L->Map[t]] += S->Tx[t];
    }
    /* the first factorisation chooses the pivots; later ones keep them
     * (klu_refactor) unless the pivots have become small (rcond) */
    int fresh = !L->num;
    if (L->num && (!klu_refactor(L->Ap, L->Ai, L->Ax, L->sym, L->num, &L->kc) ||
                   !klu_rcond(L->sym, L->num, &L->kc) || L->kc.rcond < 1e-12)) {
        klu_free_numeric(&L->num, &L->kc);
        fresh = 1;
    }
    if (fresh && !(L->num = klu_factor(L->Ap, L->Ai, L->Ax, L->sym, &L->kc))) return GS_ECONV;
    L->factors++;
    L->ok = 1;
    L->nb = L->hp = 0;
    int k = S->nrep;
    size_t nr = (size_t)S->nred;
    memset(L->Z, 0, (size_t)k * nr * sizeof *L->Z);
    for (int q = 0; q < k; q++) L->Z[(size_t)q * nr + (size_t)S->red[S->reps[q]]] = 1;
    if (k > 0 && !klu_solve(L->sym, L->num, n, k, L->Z, &L->kc)) return GS_ECONV;
    for (int q = 0; q < k; q++)
        for (int p2 = 0; p2 < k; p2++)
            L->Mw[q * k + p2] = (q == p2) + vdot_mass(S, q, L->Z + (size_t)p2 * nr);
    return GS_OK;
}

/* r = -J'^{-1} G with the current factors (Sherman-Morrison-Woodbury for
 * the mass rows: r = y - Z M^{-1} V^T y, y = J''^{-1} (-G)), for the
 * unknowns of the Newton matrix */
static gs_status lin_solve_red(sys *S, lin *L)
{
    int n = (int)S->nred, k = S->nrep;
    double *r = L->r;
    for (long i = 0; i < S->nred; i++) r[i] = -S->G[S->fullof[i]];
    if (!klu_solve(L->sym, L->num, n, 1, r, &L->kc)) return GS_ECONV;
    if (k > 0) {
        double *M = L->Mw + k * k, *w = M + k * k;
        memcpy(M, L->Mw, (size_t)(k * k) * sizeof *M);
        for (int q = 0; q < k; q++) w[q] = vdot_mass(S, q, r);
        if (small_solve(k, M, w) != 0) return GS_ECONV;
        for (int q = 0; q < k; q++) {
            const double *zq = L->Z + (size_t)q * (size_t)S->nred;
            for (long i = 0; i < S->nred; i++) r[i] -= zq[i] * w[q];
        }
    }
    return GS_OK;
}

/* L->dx for every unknown from L->r (a copy moves with what it copies) */
static void expand_step(const sys *S, lin *L)
{
    for (long i = 0; i < S->nvar; i++) L->dx[i] = L->r[S->red[S->ali[i]]];
}

/* dx = -J'^{-1} G for every unknown */
static gs_status lin_solve(sys *S, lin *L)
{
    gs_status st = lin_solve_red(S, L);
    if (st == GS_OK) expand_step(S, L);
    return st;
}

static double vdot(const double *a, const double *b, long n)
{
    double m = 0;
    for (long i = 0; i < n; i++) m += a[i] * b[i];
    return m;
}

/*
 * The direction L->dx = -H G from the factors' -J^-1 G (lin_solve_red) and
 * Broyden's updates since the factorisation ("good" Broyden, kept as
 * H_{i+1} = (I + u_i s_i^T) H_i), on the unknowns of the Newton matrix.
 * After a step s taken along the last direction d = -H G_old, the new
 * update comes from the secant condition H_{new} y = s, y = G - G_old:
 * H y = d - (-H G) needs no solve beyond this one, so each iteration costs
 * one solve.
 */
static gs_status broyden_direction(sys *S, lin *L)
{
    gs_status st = lin_solve_red(S, L);
    if (st != GS_OK) return st;
    long n = S->nred;
    double *d = L->r;
    for (int i = 0; i < L->nb; i++) {
        double a = vdot(L->bs + (size_t)i * (size_t)n, d, n);
        const double *u = L->bu + (size_t)i * (size_t)n;
        for (long j = 0; j < n; j++) d[j] += u[j] * a;
    }
    if (L->hp && L->nb < BROYDEN_MAX) {
        /* H y = dprev - d;  u = (s - H y) / (s^T H y) */
        double *u = L->bu + (size_t)L->nb * (size_t)n, *sv = L->bs + (size_t)L->nb * (size_t)n;
        for (long j = 0; j < n; j++) u[j] = L->dprev[j] - d[j];
        double den = vdot(L->sprev, u, n);
        if (den != 0 && isfinite(den)) {
            for (long j = 0; j < n; j++) u[j] = (L->sprev[j] - u[j]) / den;
            memcpy(sv, L->sprev, (size_t)n * sizeof *sv);
            double a = vdot(sv, d, n);
            for (long j = 0; j < n; j++) d[j] += u[j] * a;
            L->nb++;
        }
    }
    L->hp = 0;
    memcpy(L->dprev, d, (size_t)n * sizeof *d);
    expand_step(S, L);
    return GS_OK;
}

/* Set the columns' face coefficients for segregation lam (the sub-step
 * count, tau and theta stay those of the case: the continuation changes
 * only the physics, and its last stage is the case itself). */
static void sys_set_lambda(sys *S, double lam)
{
    const gs_segdiff *sd = S->sd;
    double seg = lam * sd->eps, dif = sd->eps * sd->eps / sd->pe, tau, theta;
    S->seg = seg;
    if (!sd->size_law) return; /* the law's flux takes S->seg itself */
    for (int i = 0; i < S->nc; i++) {
        scol *sc = &S->cols[i];
        (void)gs_column_plan(sc->n, sc->col->h, seg, dif, S->t, sd->max_substeps, sc->gp,
                             sc->gm, &tau, &theta);
    }
}

/*
 * Newton from x with the factors kept and Broyden's updates on them: the
 * factors are refreshed (at the current point) only when a step fails to
 * reduce the residual or BROYDEN_MAX updates have been made; a step that
 * fails to reduce it with fresh factors is halved up to four times.  At
 * most maxit factorisations and 8 maxit steps; GS_OK when the residual is
 * below tol, or below 100 tol where a step no longer halves it (its
 * round-off floor: 1.3e-13 to 1.7e-13 at Lambda = 1, Pe = 1000), GS_ECONV
 * otherwise.  Factors from a previous call (another continuation stage)
 * are used first, without their updates (the stage's equations differ).
 * Broyden in place of the plain chord steps (one factorisation reused)
 * took the default case from two factorisations to one (docs/method.md
 * s.12).
 */
static gs_status newton(sys *S, lin *L, double *x, double tol, int maxit, int *iters,
                        double *res)
{
    gs_status st;
    evaluate(S, x, 0);
    double gn = norm_inf(S->G, S->nvar);
    int fresh = 0, nf = 0;
    L->nb = L->hp = 0;
    for (int it = 0;; it++) {
        *res = gn;
        if (!(gn == gn)) return GS_ENUMERIC;
        if (gn <= tol) return GS_OK;
        if (gs_cancelled()) return GS_ECANCEL;
        if (it >= 8 * maxit) return GS_ECONV;
        if (!L->ok) {
            if (nf == maxit) return GS_ECONV;
            evaluate(S, x, 1);
            st = lin_factor(S, L);
            if (st != GS_OK) return st;
            fresh = 1;
            nf++;
        }
        st = broyden_direction(S, L);
        if (st != GS_OK) return st;
        ++*iters;
        double alpha = 1, gt;
        for (;;) {
            for (long i = 0; i < S->nvar; i++) {
                double v = x[i] + alpha * L->dx[i];
                L->xn[i] = v < 0 ? 0 : v > 1 ? 1 : v;
            }
            evaluate(S, L->xn, 0);
            gt = norm_inf(S->G, S->nvar);
            if (gt < gn || !fresh || alpha < 1.0 / 16) break;
            alpha *= 0.5;
        }
        /* within a hundred times tol, a step that no longer halves the
         * residual: its round-off floor */
        if (gn <= 100 * tol && !(gt <= 0.5 * gn)) {
            if (gt < gn) {
                memcpy(x, L->xn, (size_t)S->nvar * sizeof *x);
                gn = gt;
            }
            *res = gn;
            return GS_OK;
        }
        if (gt < gn) {
            for (long i = 0; i < S->nred; i++)
                L->sprev[i] = L->xn[S->fullof[i]] - x[S->fullof[i]];
            L->hp = 1;
            memcpy(x, L->xn, (size_t)S->nvar * sizeof *x);
            if (L->nb >= BROYDEN_MAX) L->ok = 0;
            fresh = 0;
            gn = gt;
            continue;
        }
        if (fresh) /* no descent even with fresh factors */
            return GS_ECONV;
        /* stale factors: refresh and retry from the same point */
        L->ok = 0;
    }
}

/* x: the cells v with their sub-steps run forward; fresh factors next */
static gs_status start_from(sys *S, lin *L, const double *v, double *x)
{
    double *work = malloc((size_t)(8 * S->sd->nmax + 8) * sizeof *work);
    if (!work) return GS_ENOMEM;
    memcpy(x, v, (size_t)S->N * sizeof *x);
    gs_status st = forward_stages(S, x, work);
    free(work);
    L->ok = 0;
    return st;
}

/* The system for the steady state near c and Newton's linear algebra:
 * x (the unknowns, from c with its sub-steps run forward), the triplets'
 * and the columns' storage for the fixed pattern, the Woodbury work.  On
 * failure the caller still frees with sys_free, lin_free, free(x). */
static gs_status solver_setup(sys *S, lin *L, const gs_grid *g, const gs_segdiff *sd,
                              const double *c, const double *guess, int alias, double **xo)
{
    memset(L, 0, sizeof *L);
    klu_defaults(&L->kc);
    *xo = NULL;
    gs_status st = sys_build(S, g, sd, 0.5 * g->dt, c, alias);
    if (st == GS_OK) {
        size_t nv = (size_t)S->nvar, nr = (size_t)S->nred;
        *xo = malloc(nv * sizeof **xo);
        L->xn = malloc(nv * sizeof *L->xn);
        L->dx = malloc(nv * sizeof *L->dx);
        L->r = malloc(nr * sizeof *L->r);
        L->Z = malloc((size_t)(S->nrep + 1) * nr * sizeof *L->Z);
        L->Mw = malloc((size_t)(2 * S->nrep + 1) * (size_t)(S->nrep + 1) * sizeof *L->Mw);
        L->bu = malloc(BROYDEN_MAX * nr * sizeof *L->bu);
        L->bs = malloc(BROYDEN_MAX * nr * sizeof *L->bs);
        L->dprev = malloc(nr * sizeof *L->dprev);
        L->sprev = malloc(nr * sizeof *L->sprev);
        if (!*xo || !L->xn || !L->dx || !L->r || !L->Z || !L->Mw || !L->bu || !L->bs ||
            !L->dprev || !L->sprev)
            st = GS_ENOMEM;
    }
    if (st == GS_OK) st = start_from(S, L, guess ? guess : c, *xo);
    /* the pattern: count, allocate (KLU and UMFPACK take int indices) */
    if (st == GS_OK) {
        evaluate(S, *xo, 1);
        if (S->nz > 2000000000L) return GS_ENOMEM;
        S->cap = S->nz;
        S->Ti = malloc((size_t)S->cap * sizeof(int));
        S->Tj = malloc((size_t)S->cap * sizeof(int));
        S->Tx = malloc((size_t)S->cap * sizeof(double));
        L->Ap = malloc((size_t)(S->nred + 1) * sizeof(int));
        L->Ai = malloc((size_t)S->cap * sizeof(int));
        L->Ax = malloc((size_t)S->cap * sizeof(double));
        L->Map = malloc((size_t)S->cap * sizeof(int));
        if (!S->Ti || !S->Tj || !S->Tx || !L->Ap || !L->Ai || !L->Ax || !L->Map) st = GS_ENOMEM;
    }
    return st;
}

/* the fixed point's residual tolerance (max norm of the Newton system) */
#define STEADY_TOL 1e-13

/*
 * Continuation in Lambda from x, the first stage at Lambda = start (the
 * case itself when start >= its Lambda): each stage from the last
 * solution, solved to tmid (the last one to tol), a factor q = 10 per
 * stage, squared after an easy stage (two factorisations or fewer) and
 * square-rooted after a failed one, which is retried from the last
 * solution.  kd (the first stage's Lambda Pe from a mixed guess), q and
 * tmid were chosen on Lambda Pe = 100 and 1000 (docs/method.md s.12): from
 * a mixed guess Newton converges up to Lambda Pe ~ 20 and fails beyond,
 * and q = 3 or 30 and tmid = 1e-9 or 1e-4 cost up to 1.7x the
 * factorisations.  From the third stage on, each starts from a secant
 * predictor: the logits of the last two stages' solutions extrapolated in
 * log Lambda, at half the secant's step (weights 0, 0.5 and 1 took 20, 17
 * and 17 factorisations at Lambda = 1, Pe = 1000, 13, 11 and 10 at
 * Lambda = 10, Pe = 100, 14, 13 and 14 at Lambda = 100, Pe = 10).
 */
static gs_status continuation(sys *S, lin *L, double *x, double *xs, double *xp, double start,
                              int max_factors, gs_steady_info *info, int *iters, double *res)
{
    const double tol = STEADY_TOL, tmid = 1e-6;
    const gs_segdiff *sd = S->sd;
    double q = 10;
    double lam = sd->lambda, cur = start < lam ? start : lam;
    sys_set_lambda(S, cur);
    gs_status st = newton(S, L, x, cur == lam ? tol : tmid, 12, iters, res);
    double prevl = 0;
    while (st == GS_OK && cur < lam) {
        double next = cur * q < lam ? cur * q : lam;
        memcpy(xs, x, (size_t)S->nvar * sizeof *x);
        if (prevl > 0) { /* the secant predictor */
            double w = 0.5 * log(next / cur) / log(cur / prevl);
            for (long i = 0; i < S->nvar; i++) {
                double a = x[i] < 1e-12 ? 1e-12 : x[i] > 1 - 1e-12 ? 1 - 1e-12 : x[i];
                double b = xp[i] < 1e-12 ? 1e-12 : xp[i] > 1 - 1e-12 ? 1 - 1e-12 : xp[i];
                double la = log(a / (1 - a)), lb = log(b / (1 - b));
                x[i] = 1 / (1 + exp(-(la + w * (la - lb))));
            }
        }
        sys_set_lambda(S, next);
        int f0 = L->factors;
        gs_status s2 = newton(S, L, x, next == lam ? tol : tmid, 10, iters, res);
        if (s2 == GS_OK) {
            memcpy(xp, xs, (size_t)S->nvar * sizeof *x);
            prevl = cur;
            cur = next;
            info->stages++;
            if (L->factors - f0 <= 2) q = q * q;
            continue;
        }
        if (s2 != GS_ECONV || q < 1.05 || L->factors >= max_factors) return s2;
        q = sqrt(q);
        memcpy(x, xs, (size_t)S->nvar * sizeof *x);
    }
    return st;
}

gs_status gs_steady_solve(const gs_grid *g, const gs_segdiff *sd, double *c,
                          const double *guess, int max_factors, gs_steady_info *info)
{
    double t0 = gs_wall_seconds();
    memset(info, 0, sizeof *info);
    sys S;
    lin L;
    double *x = NULL, *xs = NULL, *xp = NULL;
    gs_status st = solver_setup(&S, &L, g, sd, c, guess, 1, &x);
    if (st == GS_OK && (!(xp = malloc((size_t)S.nvar * sizeof *xp)) ||
                        !(xs = malloc((size_t)S.nvar * sizeof *xs))))
        st = GS_ENOMEM;
    info->unknowns = S.nred;
    int iters = 0;
    double res = INFINITY, lam = sd->lambda, kd = GS_STEADY_KD / sd->pe;
    if (st == GS_OK && guess) {
        /* from a guess near the solution (a coarser grid's steady state):
         * Newton on the case itself; failing that, continuation from the
         * guess at a tenth of Lambda (the coarse grid's wider fronts are
         * nearer a smaller Lambda's); failing that, from c as below */
        sys_set_lambda(&S, lam);
        st = newton(&S, &L, x, STEADY_TOL, 4, &iters, &res);
        if (st == GS_ECONV && 0.1 * lam > kd) {
            st = start_from(&S, &L, guess, x);
            if (st == GS_OK)
                st = continuation(&S, &L, x, xs, xp, 0.1 * lam, max_factors, info, &iters, &res);
        }
        if (st == GS_ECONV) {
            info->stages = 0;
            guess = NULL;
            st = start_from(&S, &L, c, x);
        }
    }
    /* Lambda Pe up to kd = 10: Newton on the case itself; beyond it (a
     * steep front, which Newton from a mixed guess overshoots),
     * continuation from Lambda Pe = kd */
    if (st == GS_OK && !guess)
        st = continuation(&S, &L, x, xs, xp, kd, max_factors, info, &iters, &res);
    info->iterations = iters;
    info->factorisations = L.factors;
    info->nnz = L.nnz;
    info->newton_residual = res;
    if (st == GS_OK) memcpy(c, x, (size_t)S.N * sizeof *c);
    lin_free(&L);
    free(x);
    free(xs);
    free(xp);
    sys_free(&S);
    info->seconds = gs_wall_seconds() - t0;
    return st;
}

/*
 * The slowest modes of the step map linearised at a steady state c: ARPACK
 * (implicitly restarted Arnoldi, dnaupd/dneupd, nev eigenvalues of largest
 * modulus with ncv vectors) on the shift-invert operator (I - J_T)^{-1}
 * restricted to perturbations of zero mass in every component, applied by
 * one solve with the Newton Jacobian at c (the c rows of the Newton system
 * are c - T(c) once the sub-steps are eliminated, so its Schur complement is
 * I - J_T).  Its largest eigenvalues theta are those of J_T nearest 1:
 * mu = 1 - 1/theta.  Returns, among the converged ones, the mu of largest
 * modulus below 1.  The slow modes come in families mu ~ e^{i k phi}
 * (perturbations carried round by the bed's rotation) with |1 - mu| ~ k phi;
 * the slowest, k = 1, is the largest theta.
 */
gs_status gs_steady_slowest(const gs_grid *g, const gs_segdiff *sd, const double *c, int nev,
                            double *mu_re, double *mu_im, double *tol_out)
{
    sys S;
    lin L;
    double *x = NULL, *V = NULL, *resid = NULL, *workd = NULL, *workl = NULL;
    double *dr = NULL, *di = NULL, *workev = NULL;
    int *select = NULL;
    /* no copies: the operator's right-hand sides are on every cell's row */
    gs_status st = solver_setup(&S, &L, g, sd, c, NULL, 0, &x);
    long N = S.N;
    int ncv = 3 * nev;
    if (ncv > N - 1) ncv = (int)(N - 1);
    if (nev > ncv - 2) nev = ncv - 2;
    if (st == GS_OK && (nev < 1 || N > 2000000000L)) st = GS_EINVAL;
    int lworkl = 3 * ncv * ncv + 6 * ncv;
    if (st == GS_OK) {
        V = malloc((size_t)ncv * (size_t)N * sizeof *V);
        resid = malloc((size_t)N * sizeof *resid);
        workd = malloc(3 * (size_t)N * sizeof *workd);
        workl = malloc((size_t)lworkl * sizeof *workl);
        dr = malloc((size_t)(nev + 1) * sizeof *dr);
        di = malloc((size_t)(nev + 1) * sizeof *di);
        workev = malloc(3 * (size_t)ncv * sizeof *workev);
        select = calloc((size_t)ncv, sizeof *select);
        if (!V || !resid || !workd || !workl || !dr || !di || !workev || !select) st = GS_ENOMEM;
    }
    if (st == GS_OK) {
        evaluate(&S, x, 1);
        /* only at a steady state does the spectrum mean anything */
        if (!(norm_inf(S.G, S.nvar) < 1e-8)) st = GS_EINVAL;
    }
    if (st == GS_OK) st = lin_factor(&S, &L);
    /* the projection onto zero mass per component with columns (0 on the
     * others), applied to the start vector and to every result */
    double *cm = S.cmass; /* reused for the sums per component */
#define PROJECT(v)                                                                  \
    do {                                                                            \
        for (long j_ = 0; j_ < N; j_++) cm[j_] = 0;                                 \
        for (long j_ = 0; j_ < N; j_++) cm[S.rep[j_]] += g->area[j_] * (v)[j_];     \
        for (long j_ = 0; j_ < N; j_++)                                             \
            (v)[j_] = S.hascol[S.rep[j_]] ? (v)[j_] - cm[S.rep[j_]] / S.carea[S.rep[j_]] \
                                          : 0;                                      \
    } while (0)
    const double tol = 1e-10;
    int iparam[11] = {0}, ipntr[14] = {0}, ido = 0, info = 1;
    iparam[0] = 1;   /* exact shifts */
    iparam[2] = 500; /* restarts at most */
    iparam[6] = 1;   /* mode 1: the operator is ours (shift-invert done by the solve) */
    if (st == GS_OK) {
        for (long j = 0; j < N; j++) resid[j] = sin(1.0 + 0.37 * (double)j);
        PROJECT(resid);
    }
    while (st == GS_OK) {
        if (gs_cancelled()) {
            st = GS_ECANCEL;
            break;
        }
        dnaupd_c(&ido, "I", (int)N, "LM", nev, tol, resid, ncv, V, (int)N, iparam, ipntr, workd,
                 workl, lworkl, &info);
        if (ido != 1 && ido != -1) break;
        double *u = workd + ipntr[0] - 1, *w = workd + ipntr[1] - 1;
        /* w = Op u: the Newton system with right-hand side u on the
         * fixed-point rows (0 on the mass rows and stage rows) */
        memset(S.G, 0, (size_t)S.nvar * sizeof *S.G);
        for (long j = 0; j < N; j++)
            if (S.hascol[S.rep[j]] && !S.isrep[j]) S.G[j] = -u[j];
        st = lin_solve(&S, &L);
        if (st != GS_OK) break;
        memcpy(w, L.dx, (size_t)N * sizeof *w);
        PROJECT(w);
    }
#undef PROJECT
    if (st == GS_OK && info < 0) st = GS_ECONV;
    if (st == GS_OK) {
        dneupd_c(0, "A", select, dr, di, V, (int)N, 0, 0, workev, "I", (int)N, "LM", nev, tol,
                 resid, ncv, V, (int)N, iparam, ipntr, workd, workl, lworkl, &info);
        if (info != 0) st = GS_ECONV;
    }
    if (st == GS_OK) {
        double best = -1;
        for (int i = 0; i < iparam[4] && i < nev; i++) { /* the converged Ritz values */
            double t2 = dr[i] * dr[i] + di[i] * di[i];
            if (!(t2 > 0)) continue;
            double mr = 1 - dr[i] / t2, mi = di[i] / t2, mod = hypot(mr, mi);
            if (mod < 1 && mod > best) {
                best = mod;
                *mu_re = mr;
                *mu_im = mi;
            }
        }
        if (best < 0) st = GS_ECONV;
        *tol_out = tol;
    }
    free(V);
    free(resid);
    free(workd);
    free(workl);
    free(dr);
    free(di);
    free(workev);
    free(select);
    lin_free(&L);
    free(x);
    sys_free(&S);
    return st;
}
