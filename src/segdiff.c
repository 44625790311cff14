/*
 * segdiff.c -- the segregation/diffusion step along each vertical column of
 * the flowing layer (eq. 3.7):
 *
 *     dc/dt = -dF/dz,   F = -Lambda eps c (1 - c) - (eps^2 / Pe) dc/dz,
 *     F = 0 at z = 0 and at z = -delta(x)            (no-flux, eq. 3.6)
 *
 * Finite volumes on the column's cells (heights h_k = cell area / column
 * width, bottom to top).  The face flux between lower cell a and upper cell
 * b is an exponentially fitted (Scharfetter-Gummel type) flux written in the
 * exchange form of the two species, small grains c going down at speed
 * seg (1 - c), large grains 1 - c going up at speed seg c:
 *
 *     F = (dif / d) [ B(P) c_a (1 - c_b) - B(-P) c_b (1 - c_a) ],
 *     B(x) = x / (e^x - 1),   P = seg d / dif  (cell Peclet number),
 *
 * with d the distance of the centres, seg = Lambda delta0, dif =
 * delta0^2/Pe.  Properties (docs/method.md s.4, tests/test_column.c):
 *   - consistent with F = -seg c (1 - c) - dif dc/dz to second order for
 *     smooth c (B(+-P) = 1 -+ P/2 + O(P^2));
 *   - exact at rest: F = 0 exactly when logit c_b - logit c_a = -P, so the
 *     discrete steady state is the exact logistic profile at the cell
 *     centres for every P, however coarse the cells;
 *   - monotone for every P: dF/dc_a >= 0 >= dF/dc_b, so the Jacobian is an
 *     M-matrix and c stays in [0, 1] (F carries no small grains out of an
 *     empty cell, none into a full one);
 *   - pure diffusion (seg = 0) reduces to the central flux dif (c_a - c_b)/d;
 *     for P >> 1 it tends to the upwind flux -seg c_b (1 - c_a).
 * It replaces a central/upwind blend that was monotone only by adding
 * numerical diffusion seg d / 2 at P > 2, the first-order error that
 * dominated at high Lambda Pe.
 *
 * Time: theta-scheme h (c - c0) = tau [theta R(c) + (1 - theta) R(c0)] with
 * sub-steps tau; theta = 1/2 (Crank-Nicolson) when tau * rmax <= 2, which
 * keeps the explicit half positive, otherwise the smallest theta that does
 * (theta -> 1 is backward Euler).  The nonlinear system is solved by Newton
 * with the exact tridiagonal Jacobian until the update is below 1e-11, or it
 * falls quadratically and the error it leaves (estimated from the last two
 * updates) is below 1e-13, starting from a predicted first iterate
 * (PREDICT below; every Newton update returns the column to its mass
 * exactly, whatever the iterate it starts from: the fluxes telescope, so
 * the Jacobian's column sums are the heights h);
 * iterates are kept in [0, 1], where the monotone scheme has its only root
 * (only excursions beyond 1e-10 are clipped, so round-off overshoots do
 * not bias the column mass).
 * Every sub-step conserves sum h_k c_k to the Newton residual (round-off).
 *
 *          | d0 u0          |   Jacobian of the column: tridiagonal,
 *          | l1 d1 u1       |   l_k = dG_k/dc_{k-1}, u_k = dG_k/dc_{k+1}
 *          |    l2 d2 u2    |   solved by the Thomas algorithm (the
 *          |       ...      |   size law: from both ends, substep_size)
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"

/* The Newton iteration of a sub-step starts from c0 plus PREDICT times a
 * Jacobi-scaled explicit step, tau R_k(c0) / (h_k - tau theta dR_k/dc_k):
 * the same root (the monotone scheme has one in [0, 1]) from nearer, so
 * fewer iterations.  Measured (docs/method.md s.12): 2.54 -> 2.02 Newton
 * iterations per sub-step at the default case, 2.40 -> 2.22 at Lambda = 1,
 * Pe = 1000, 2.37 -> 2.38 at Lambda = Pe = 10, from 0 (c0) and 0.7; the
 * weight 1 (the explicit step) gave 2.07, 2.12 and 2.49. */
#define PREDICT 0.7

/* Face flux and its derivatives with respect to c_a (lower) and c_b;
 * gp = dif B(P) / d and gm = dif B(-P) / d for the face. */
static void face_flux(double ca, double cb, double gp, double gm, double *F,
                      double *Fa, double *Fb)
{
    *F = gp * ca * (1 - cb) - gm * cb * (1 - ca);
    *Fa = gp * (1 - cb) + gm * cb;
    *Fb = -gp * ca - gm * (1 - ca);
}

/* The Bernoulli function x / (e^x - 1), accurate for all x. */
static double bernoulli(double x)
{
    if (fabs(x) < 1e-8) return 1 - 0.5 * x;
    return x / expm1(x);
}

/* B'(x), accurate for all x: B' = B ((1 - B)/x - 1) */
static double bernoulli_d(double x)
{
    if (fabs(x) < 1e-4) return -0.5 + x / 6;
    double b = x / expm1(x);
    return b * ((1 - b) / x - 1);
}

static double law_g(const double *a, double c) { return a[0] + c * (a[1] + c * (a[2] + c * a[3])); }
static double law_dg(const double *a, double c) { return a[1] + c * (2 * a[2] + c * 3 * a[3]); }

double gs_law_bound(const double *law)
{
    return fabs(law[0]) + fabs(law[1]) + fabs(law[2]) + fabs(law[3]);
}

/* The face flux of a general law at the face between cells a and b (d
 * apart): the exchange form with the drift seg g(cf) taken at the face's
 * mean cf = (ca + cb)/2, so the Peclet number P = seg g(cf) d / dif varies
 * with the state (and changes sign with g); exact at rest for constant g,
 * second order in d otherwise. */
static void face_flux_law(double ca, double cb, double d, const gs_colflux *f, double *F,
                          double *Fa, double *Fb)
{
    double cf = 0.5 * (ca + cb), a = f->seg * law_g(f->law, cf), a1 = f->seg * law_dg(f->law, cf);
    double gp, dgp; /* dif B(P)/d and its derivative in cf */
    if (f->dif > 0) {
        double P = a * d / f->dif;
        gp = f->dif * bernoulli(P) / d;
        dgp = bernoulli_d(P) * a1;
    } else { /* no diffusion: upwind */
        gp = a < 0 ? -a : 0;
        dgp = a < 0 ? -a1 : 0;
    }
    double gm = gp + a, dgm = dgp + a1;
    double pa = ca * (1 - cb), pb = cb * (1 - ca);
    *F = gp * pa - gm * pb;
    double df = 0.5 * (dgp * pa - dgm * pb); /* through cf, from either side */
    *Fa = gp * (1 - cb) + gm * cb + df;
    *Fb = -gp * ca - gm * (1 - ca) + df;
}

/* R_k = F_{k-1} - F_k and its tridiagonal Jacobian (optional). */
static void residual(int n, const double *c, const gs_colflux *f, double *R, double *jl,
                     double *jd, double *ju)
{
    for (int k = 0; k < n; k++) {
        R[k] = 0;
        if (jd) { jl[k] = jd[k] = ju[k] = 0; }
    }
    for (int k = 0; k + 1 < n; k++) {
        double F, Fa, Fb;
        if (!f->law)
            face_flux(c[k], c[k + 1], f->gp[k], f->gm[k], &F, &Fa, &Fb);
        else
            face_flux_law(c[k], c[k + 1], 0.5 * (f->h[k] + f->h[k + 1]), f, &F, &Fa, &Fb);
        R[k] -= F;
        R[k + 1] += F;
        if (jd) {
            jd[k] -= Fa;
            ju[k] -= Fb;
            jl[k + 1] += Fa;
            jd[k + 1] += Fb;
        }
    }
}

static void thomas(int n, double *l, double *dg, double *u, double *r)
{
    for (int k = 1; k < n; k++) {
        double m = l[k] / dg[k - 1];
        dg[k] -= m * u[k - 1];
        r[k] -= m * r[k - 1];
    }
    r[n - 1] /= dg[n - 1];
    for (int k = n - 2; k >= 0; k--) r[k] = (r[k] - u[k] * r[k + 1]) / dg[k];
}

int gs_column_plan(int n, const double *h, double seg, double dif, double t,
                   int max_substeps, double *gp, double *gm, double *tau,
                   double *theta)
{
    double rmax = 0;
    for (int k = 0; k + 1 < n; k++) {
        double d = 0.5 * (h[k] + h[k + 1]);
        if (dif > 0) {
            double b = bernoulli(seg * d / dif);
            gp[k] = dif * b / d;
            gm[k] = gp[k] + seg; /* dif B(-P)/d = dif B(P)/d + seg */
        } else { /* no diffusion: the upwind flux */
            gp[k] = 0;
            gm[k] = seg;
        }
    }
    /* the largest rate at which a cell can drain: dF/dc is at most gm on
     * each of its faces */
    for (int k = 0; k < n; k++) {
        double r = 0;
        if (k > 0) r += gm[k - 1];
        if (k + 1 < n) r += gm[k];
        r /= h[k];
        if (r > rmax) rmax = r;
    }
    int nsub = (int)ceil(0.5 * t * rmax - 1e-12);
    if (nsub < 1) nsub = 1;
    if (nsub > max_substeps) nsub = max_substeps;
    *tau = t / nsub;
    *theta = 1 - 1 / (*tau * rmax);
    if (*theta < 0.5) *theta = 0.5;
    return nsub;
}

void gs_column_residual(int n, const double *c, const gs_colflux *f, double *R, double *jl,
                        double *jd, double *ju)
{
    residual(n, c, f, R, jl, jd, ju);
}

/*
 * The size law's sub-step, as the general loop below computes it (the same
 * equations, iterates and stop; the arithmetic in another order, so results
 * agree to round-off), arranged for speed:
 * - R(c0) enters the right side once per sub-step, b0 = h c0 + tau (1 -
 *   theta) R(c0), instead of once per iteration;
 * - each iteration assembles the Newton matrix M = h - tau theta dR/dc
 *   and the right side b0 - h c + tau theta R(c) in one pass over the faces
 *   (no serial dependence: the compiler vectorises it);
 * - the tridiagonal solve is a twisted factorisation, eliminated from both
 *   ends towards the middle row and substituted back outwards: two
 *   independent chains of divisions, which the processor overlaps, where
 *   the Thomas algorithm is one chain of twice the length (its latency,
 *   not arithmetic, bounds the column step), with one division per row;
 * - the back substitution applies the update and its clipping on the way.
 * Work: 6n doubles.
 */
typedef struct {
    int n, m, e;               /* cells, middle row, max(m, n - 1 - m) */
    const double *gp, *gm, *h; /* face coefficients, heights */
    double a, a0;              /* tau theta, tau (1 - theta) */
    double *c, *b0, *d, *up, *lo, *r, *ci;
    double dmax, prev, xd, xu;
    int it;
} lane;

static void lane_init(lane *L, int n, const double *gp, const double *gm, const double *h,
                      double tau, double theta, double *c, double *work)
{
    L->n = n;
    L->m = (n - 1) / 2;
    L->e = L->m > n - 1 - L->m ? L->m : n - 1 - L->m;
    L->gp = gp;
    L->gm = gm;
    L->h = h;
    L->a = tau * theta;
    L->a0 = tau * (1 - theta);
    L->c = c;
    L->b0 = work;
    L->d = work + n;
    L->up = work + 2 * n;
    L->lo = work + 3 * n;
    L->r = work + 4 * n;
    L->ci = work + 5 * n;
    L->prev = INFINITY;
    L->it = 0;
    /* b0 = h c0 + tau (1 - theta) R(c0): the part of the right side fixed
     * over the iterations */
    for (int k = 0; k < n; k++) { L->b0[k] = h[k] * c[k]; L->d[k] = h[k]; L->r[k] = 0; }
    for (int k = 0; k + 1 < n; k++) {
        double F, Fa, Fb;
        face_flux(c[k], c[k + 1], gp[k], gm[k], &F, &Fa, &Fb);
        L->b0[k] -= L->a0 * F;
        L->b0[k + 1] += L->a0 * F;
        L->r[k] -= tau * F;
        L->r[k + 1] += tau * F;
        L->d[k] += L->a * Fa;
        L->d[k + 1] -= L->a * Fb;
    }
    /* the first iterate: c0 + PREDICT tau R(c0) / (h - tau theta dR_k/dc_k) */
    for (int k = 0; k < n; k++) {
        double v = c[k] + PREDICT * L->r[k] / L->d[k];
        c[k] = v < 0 ? 0 : v > 1 ? 1 : v;
    }
}

/* M's diagonal d, super-diagonal up, sub-diagonal lo and the right side r
 * at the iterate c; face k (cells k, k+1) adds -F to R_k, +F to R_{k+1} */
static inline void lane_assemble(lane *L)
{
    const int n = L->n;
    const double a = L->a, *gp = L->gp, *gm = L->gm, *h = L->h, *c = L->c;
    double *d = L->d, *r = L->r, *up = L->up, *lo = L->lo;
    for (int k = 0; k < n; k++) {
        d[k] = h[k];
        r[k] = L->b0[k] - h[k] * c[k];
    }
    for (int k = 0; k + 1 < n; k++) {
        double F, Fa, Fb;
        face_flux(c[k], c[k + 1], gp[k], gm[k], &F, &Fa, &Fb);
        F *= a;
        Fa *= a;
        Fb *= a;
        r[k] -= F;
        r[k + 1] += F;
        d[k] += Fa;
        d[k + 1] -= Fb;
        up[k] = Fb;
        lo[k + 1] = -Fa;
    }
    L->ci[0] = 1 / d[0];
    L->ci[n - 1] = 1 / d[n - 1];
}

/* Elimination step j = 1 .. e - 1 towards the middle row: row j from below,
 * row n - 1 - j from above; ci holds the inverted pivots. */
static inline void lane_eliminate(lane *L, int j)
{
    int k = j, q = L->n - 1 - j;
    if (k < L->m) {
        double t = L->lo[k] * L->ci[k - 1];
        L->d[k] -= t * L->up[k - 1];
        L->r[k] -= t * L->r[k - 1];
        L->ci[k] = 1 / L->d[k];
    }
    if (q > L->m) {
        double t = L->up[q] * L->ci[q + 1];
        L->d[q] -= t * L->lo[q + 1];
        L->r[q] -= t * L->r[q + 1];
        L->ci[q] = 1 / L->d[q];
    }
}

/* the update of cell k by x: the root lies in [0, 1]; outside it c(1 - c)
 * has spurious roots, so iterates are kept inside */
static inline void lane_update(lane *L, int k, double x)
{
    double v = L->c[k] + x;
    if (v < -1e-10 || v > 1 + 1e-10) v = v < 0 ? 0 : 1;
    double dv = fabs(v - L->c[k]);
    if (!(dv <= L->dmax)) L->dmax = dv; /* a NaN too: lane_done's check sees it */
    L->c[k] = v;
}

/* The middle row, eliminated from both sides, solved and updated. */
static inline void lane_middle(lane *L)
{
    const int m = L->m;
    double *d = L->d, *r = L->r;
    if (m > 0) {
        double t = L->lo[m] * L->ci[m - 1];
        d[m] -= t * L->up[m - 1];
        r[m] -= t * r[m - 1];
    }
    if (m + 1 < L->n) {
        double t = L->up[m] * L->ci[m + 1];
        d[m] -= t * L->lo[m + 1];
        r[m] -= t * r[m + 1];
    }
    L->xd = L->xu = r[m] / d[m];
    L->dmax = 0;
    lane_update(L, m, L->xd);
}

/* Back substitution step j = 1 .. e outwards from the middle row. */
static inline void lane_back(lane *L, int j)
{
    int k = L->m - j, q = L->m + j;
    if (k >= 0) {
        L->xd = (L->r[k] - L->up[k] * L->xd) * L->ci[k];
        lane_update(L, k, L->xd);
    }
    if (q < L->n) {
        L->xu = (L->r[q] - L->lo[q] * L->xu) * L->ci[q];
        lane_update(L, q, L->xu);
    }
}

/* After an iteration: 1 converged, 0 go on, -1 NaN, -2 no convergence. */
static inline int lane_done(lane *L)
{
    if (!(L->dmax == L->dmax)) return -1;
    if (gs_newton_done(L->it, L->dmax, L->prev)) return 1;
    L->prev = L->dmax;
    return ++L->it == 50 ? -2 : 0;
}

/* One Newton iteration of lane A. */
static void lane_iterate(lane *A)
{
    lane_assemble(A);
    for (int j = 1; j < A->e; j++) lane_eliminate(A, j);
    lane_middle(A);
    for (int j = 1; j <= A->e; j++) lane_back(A, j);
}

static gs_status lane_status(int r)
{
    return r == -1 ? GS_ENUMERIC : r == -2 ? GS_ECONV : GS_OK;
}

/*
 * The size law's sub-step, as the general loop below computes it (the same
 * equations, iterates and stop; the arithmetic in another order, so results
 * agree to round-off), arranged for speed:
 * - R(c0) enters the right side once per sub-step, b0 = h c0 + tau (1 -
 *   theta) R(c0), instead of once per iteration;
 * - each iteration assembles the Newton matrix M = h - tau theta dR/dc
 *   and the right side b0 - h c + tau theta R(c) in one pass over the faces
 *   (no serial dependence: the compiler vectorises it);
 * - the tridiagonal solve is a twisted factorisation, eliminated from both
 *   ends towards the middle row and substituted back outwards: two
 *   independent chains of divisions, which the processor overlaps, where
 *   the Thomas algorithm is one chain of twice the length (its latency,
 *   not arithmetic, bounds the column step), with one division per row;
 * - the back substitution applies the update and its clipping on the way;
 * - gs_segdiff_apply advances GS_GW columns at once in the lanes of
 *   vectors (group_substeps below), each column's arithmetic unchanged, so
 *   the results are bitwise those of one column at a time.
 * Work: 6n doubles.
 */
static gs_status substep_size(int n, const double *gp, const double *gm, const double *h,
                              double tau, double theta, double *c, double *work)
{
    lane A;
    lane_init(&A, n, gp, gm, h, tau, theta, c, work);
    int r;
    do {
        lane_iterate(&A);
    } while (!(r = lane_done(&A)));
    return lane_status(r);
}

gs_status gs_column_substep(int n, const gs_colflux *f, double tau, double theta, double *c,
                            double *work)
{
    if (!f->law) return substep_size(n, f->gp, f->gm, f->h, tau, theta, c, work);
    const double *h = f->h;
    double *c0 = work, *R0 = c0 + n, *R = R0 + n;
    double *jl = R + n, *jd = jl + n, *ju = jd + n;
    memcpy(c0, c, (size_t)n * sizeof *c);
    /* R0 = R(c0), computed once; the first iterate is substep_size's */
    residual(n, c0, f, R0, jl, jd, ju);
    for (int k = 0; k < n; k++) {
        double v = c0[k] + PREDICT * tau * R0[k] / (h[k] - tau * theta * jd[k]);
        c[k] = v < 0 ? 0 : v > 1 ? 1 : v;
    }
    int it;
    double prev = INFINITY;
    for (it = 0; it < 50; it++) {
        residual(n, c, f, R, jl, jd, ju);
        double dmax = 0;
        for (int k = 0; k < n; k++) {
            R[k] = -(h[k] * (c[k] - c0[k]) -
                     tau * (theta * R[k] + (1 - theta) * R0[k]));
            jl[k] *= -tau * theta;
            ju[k] *= -tau * theta;
            jd[k] = h[k] - tau * theta * jd[k];
        }
        thomas(n, jl, jd, ju, R);
        for (int k = 0; k < n; k++) {
            double v = c[k] + R[k];
            /* the root lies in [0, 1]; outside it c(1 - c) has spurious
             * roots, so iterates are kept inside */
            if (v < -1e-10 || v > 1 + 1e-10) v = v < 0 ? 0 : 1;
            double dv = fabs(v - c[k]);
            if (!(dv <= dmax)) dmax = dv; /* a NaN too: the check below sees it */
            c[k] = v;
        }
        if (!(dmax == dmax)) return GS_ENUMERIC;
        if (gs_newton_done(it, dmax, prev)) break;
        prev = dmax;
    }
    return it == 50 ? GS_ECONV : GS_OK;
}

gs_status gs_segdiff_column(int n, const double *h, double seg, double dif,
                            double t, int max_substeps, double *c,
                            double *work)
{
    if (n < 2 || t <= 0) return GS_OK;
    double *gp = work, *gm = gp + n;
    double tau, theta;
    int nsub = gs_column_plan(n, h, seg, dif, t, max_substeps, gp, gm, &tau,
                              &theta);
    gs_colflux f = {gp, gm, h, seg, dif, NULL};
    for (int s = 0; s < nsub; s++) {
        gs_status st = gs_column_substep(n, &f, tau, theta, c, gm + n);
        if (st != GS_OK) return st;
    }
    return GS_OK;
}

gs_status gs_column_advance(int n, double lambda, double pe, double t,
                            int max_substeps, double *c)
{
    /* the ranges of gs_params (lambda, pe) and a finite t */
    if (n < 1 || !(lambda >= 0 && lambda <= 1e6) || !(pe >= 1e-6 && pe <= 1e6) ||
        !(t >= 0 && t < HUGE_VAL) || max_substeps < 1 || !c)
        return GS_EINVAL;
    double *h = malloc((size_t)n * sizeof *h);
    double *work = malloc((size_t)8 * (size_t)n * sizeof *work);
    if (!h || !work) { free(h); free(work); return GS_ENOMEM; }
    for (int k = 0; k < n; k++) h[k] = 1.0 / n;
    gs_status st = gs_segdiff_column(n, h, lambda, 1.0 / pe, t, max_substeps, c,
                                     work);
    free(h);
    free(work);
    return st;
}

double gs_column_logistic(double zp, double k, double cbar)
{
    if (k <= 0) return cbar;
    /* z0 from docs/model.md s.6, written to avoid overflow for large k */
    double a = k * (1 - cbar), b = k * cbar;
    double z0 = -(a + log(-expm1(-a)) - log(-expm1(-b))) / k;
    double e = k * (zp - z0);
    return e > 0 ? exp(-e) / (1 + exp(-e)) : 1 / (1 + exp(e));
}

void gs_segdiff_free(gs_segdiff *sd)
{
    if (!sd) return;
    if (sd->cols)
        for (int i = 0; i < sd->ncol; i++) {
            free(sd->cols[i].first);
            free(sd->cols[i].members);
            free(sd->cols[i].h);
            free(sd->cols[i].areas);
            free(sd->cols[i].marea);
            free(sd->cols[i].gp);
            free(sd->cols[i].gm);
        }
    free(sd->cols);
    if (sd->groups)
        for (int q = 0; q < sd->ngroup; q++) free(sd->groups[q].gp);
    free(sd->groups);
    memset(sd, 0, sizeof *sd);
}

static gs_status group_build(gs_segdiff *sd);

/*
 * Columns from the grid: the layer cells of column i, bottom to top.  Cells
 * at the bottom whose height is below half a nominal band height eps/nb (the
 * wedges where bands meet the layer bottom) are merged with the cells above
 * into one finite volume, so the column is not made stiff by slivers.
 */
gs_status gs_segdiff_build(gs_segdiff *sd, const gs_grid *g,
                           const gs_params *p)
{
    memset(sd, 0, sizeof *sd);
    sd->lambda = p->lambda;
    sd->pe = p->pe;
    sd->eps = p->eps * g->flow.L; /* delta0 in units of R0 (eps when half full) */
    sd->max_substeps = p->max_substeps;
    sd->ncol = g->ncol;
    memcpy(sd->law, p->law, sizeof sd->law);
    sd->size_law = gs_params_size_law(p);
    /* the plan's face coefficients: the size law's flux, or (another law)
     * a bound of the drain rate for the sub-steps and theta */
    double segb = sd->lambda * sd->eps * (sd->size_law ? 1 : gs_law_bound(sd->law));
    sd->cols = calloc((size_t)g->ncol, sizeof *sd->cols);
    if (!sd->cols) return GS_ENOMEM;
    for (int i = 0; i < g->ncol; i++) {
        gs_column *col = &sd->cols[i];
        double w = g->xe[i + 1] - g->xe[i];
        col->first = malloc((size_t)(g->nb + 1) * sizeof(long));
        col->members = malloc((size_t)g->nb * sizeof(long));
        col->h = malloc((size_t)g->nb * sizeof(double));
        col->areas = malloc((size_t)g->nb * sizeof(double));
        col->marea = malloc((size_t)g->nb * sizeof(double));
        if (!col->first || !col->members || !col->h || !col->areas ||
            !col->marea) {
            gs_segdiff_free(sd);
            return GS_ENOMEM;
        }
        int nm = 0, ng = 0;
        double acc = 0;
        col->first[0] = 0;
        for (int b = 0; b < g->nb; b++) {
            long cell = g->col_cell[b][i];
            if (cell < 0) continue;
            col->marea[nm] = g->area[cell];
            col->members[nm++] = cell;
            acc += g->area[cell];
            /* half the band's nominal height (at x = 0 when half full) */
            double hmin = 0.5 * sd->eps * (g->Xe[b + 1] - g->Xe[b]) /
                          g->Xe[g->nreg];
            if (acc / w >= hmin) {
                col->areas[ng] = acc;
                col->h[ng] = acc / w;
                col->first[++ng] = nm;
                acc = 0;
            }
        }
        if (acc > 0) { /* a thin remainder on top joins the last group */
            if (ng > 0) {
                col->areas[ng - 1] += acc;
                col->h[ng - 1] += acc / w;
                col->first[ng] = nm;
            } else {
                col->areas[0] = acc;
                col->h[0] = acc / w;
                col->first[++ng] = nm;
            }
        }
        col->n = ng;
        if (ng > sd->nmax) sd->nmax = ng;
        /* the plan for the half step, computed once (it depends only on
         * the column, Lambda, Pe and t) */
        col->t_plan = 0.5 * g->dt;
        col->gp = malloc((size_t)(ng + 1) * sizeof(double));
        col->gm = malloc((size_t)(ng + 1) * sizeof(double));
        if (!col->gp || !col->gm) {
            gs_segdiff_free(sd);
            return GS_ENOMEM;
        }
        if (ng >= 2)
            col->nsub = gs_column_plan(ng, col->h, segb,
                                       sd->eps * sd->eps / sd->pe, col->t_plan,
                                       sd->max_substeps, col->gp, col->gm, &col->tau,
                                       &col->theta);
    }
    if (sd->size_law) {
        gs_status st = group_build(sd);
        if (st != GS_OK) {
            gs_segdiff_free(sd);
            return st;
        }
    }
    return GS_OK;
}

/* The column's finite-volume values of field c into cg[0], cg[stride],
 * ... (stride GS_GW: one lane of a group's rows), and back. */
static void column_gather(const gs_column *col, const double *c, double *cg, size_t stride)
{
    for (int gi = 0; gi < col->n; gi++) {
        double m = 0;
        for (long q = col->first[gi]; q < col->first[gi + 1]; q++)
            m += c[col->members[q]] * col->marea[q];
        cg[(size_t)gi * stride] = m / col->areas[gi];
    }
}

static void column_scatter(const gs_column *col, const double *cg, size_t stride, double *c)
{
    for (int gi = 0; gi < col->n; gi++)
        for (long q = col->first[gi]; q < col->first[gi + 1]; q++)
            c[col->members[q]] = cg[(size_t)gi * stride];
}

/*
 * The size law's sub-steps of GS_GW columns at once (a group, formed once
 * by group_build), in the lanes of vectors: segdiff_lanes.h, compiled here
 * for four lanes with AVX2 (one instruction per vector operation) and for
 * two lanes with the baseline instruction set (SSE2 on x86-64, NEON on
 * ARM), which runs a group as its two halves.  The processor's choice is
 * made at run time; either way each column's arithmetic is substep_size's,
 * so the results are the same bits.  (On x86-64 GCC notes that a vector
 * return changes the ABI without AVX: none of these functions is called
 * across that line.)
 */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif
#if GS_GW != 4
#error "segdiff.c's lane kernels are written for groups of four columns"
#endif
#define LW 2
#define LSUF _w2
#define LTARGET
#include "segdiff_lanes.h"
#undef LW
#undef LSUF
#undef LTARGET
#if defined(__x86_64__) && !defined(GS_NO_AVX2)
#define GS_LANES_AVX2 1
#define LW 4
#define LSUF _w4
#define LTARGET __attribute__((target("avx2")))
#include "segdiff_lanes.h"
#undef LW
#undef LSUF
#undef LTARGET
#endif

int gs_segdiff_lanes = 0;

static gs_status group_substeps(const gs_colgroup *G, double *c, double *work)
{
#ifdef GS_LANES_AVX2
    if (gs_segdiff_lanes != 2 && __builtin_cpu_supports("avx2"))
        return group_lanes_w4(G, c, work, 0);
#endif
    gs_status st = GS_OK;
    for (int lo = 0; lo < GS_GW && st == GS_OK; lo += 2)
        if (G->col[lo] >= 0 || G->col[lo + 1] >= 0) st = group_lanes_w2(G, c, work, lo);
    return st;
}

/* The groups: the columns with n >= 2 in order of sub-step count and
 * middle row, GS_GW at a time (a group holds columns of one sub-step
 * count only), with their face coefficients, heights and steps in lanes. */
typedef struct {
    int nsub, mid, col;
} group_key;

static int group_cmp(const void *pa, const void *pb)
{
    const group_key *a = pa, *b = pb;
    if (a->nsub != b->nsub) return a->nsub < b->nsub ? -1 : 1;
    if (a->mid != b->mid) return a->mid < b->mid ? -1 : 1;
    return a->col < b->col ? -1 : a->col > b->col;
}

static gs_status group_build(gs_segdiff *sd)
{
    group_key *key = malloc((size_t)(sd->ncol + 1) * sizeof *key);
    sd->groups = calloc((size_t)sd->ncol + 1, sizeof *sd->groups);
    if (!key || !sd->groups) {
        free(key);
        return GS_ENOMEM;
    }
    int nk = 0;
    for (int i = 0; i < sd->ncol; i++)
        if (sd->cols[i].n >= 2)
            key[nk++] = (group_key){sd->cols[i].nsub, (sd->cols[i].n - 1) / 2, i};
    qsort(key, (size_t)nk, sizeof *key, group_cmp);
    gs_status st = GS_OK;
    for (int k = 0; k < nk && st == GS_OK;) {
        gs_colgroup *G = &sd->groups[sd->ngroup++];
        int nl = 0;
        while (nl < GS_GW && k + nl < nk && key[k + nl].nsub == key[k].nsub) nl++;
        G->nsub = key[k].nsub;
        G->mid = key[k + nl - 1].mid; /* the largest */
        G->rows = 0;
        for (int l = 0; l < GS_GW; l++) {
            G->col[l] = l < nl ? key[k + l].col : -1;
            G->off[l] = l < nl ? G->mid - key[k + l].mid : 0;
            if (l < nl && G->off[l] + sd->cols[G->col[l]].n > G->rows)
                G->rows = G->off[l] + sd->cols[G->col[l]].n;
        }
        void *block = NULL;
        size_t nv = (size_t)G->rows * GS_GW;
        if (posix_memalign(&block, 64, 3 * nv * sizeof(double)) != 0) {
            st = GS_ENOMEM;
            break;
        }
        G->gp = block;
        G->gm = G->gp + nv;
        G->h = G->gm + nv;
        for (size_t q = 0; q < nv; q++) {
            G->gp[q] = G->gm[q] = 0;
            G->h[q] = 1;
        }
        for (int l = 0; l < nl; l++) {
            const gs_column *col = &sd->cols[G->col[l]];
            for (int i = 0; i < col->n; i++) {
                size_t q = (size_t)(i + G->off[l]) * GS_GW + (size_t)l;
                G->h[q] = col->h[i];
                if (i + 1 < col->n) {
                    G->gp[q] = col->gp[i];
                    G->gm[q] = col->gm[i];
                }
            }
            G->tau[l] = col->tau;
            G->a[l] = col->tau * col->theta;
            G->a0[l] = col->tau * (1 - col->theta);
        }
        k += nl;
    }
    free(key);
    return st;
}

/* Column l of group G starts at its lane's row off[l] of the group's
 * rows (GS_GW doubles each). */
static size_t group_lane(const gs_colgroup *G, int l)
{
    return (size_t)G->off[l] * GS_GW + (size_t)l;
}

gs_status gs_segdiff_apply(const gs_segdiff *sd, double *c, double t,
                           double *work)
{
    double seg = sd->lambda * sd->eps, dif = sd->eps * sd->eps / sd->pe;
    size_t nm = (size_t)sd->nmax;
    double *cg = work, *w8 = work + nm;
    if (sd->size_law && sd->ngroup > 0 && t == sd->cols[sd->groups[0].col[0]].t_plan) {
        /* the size law at the plan's t (every time step): GS_GW columns at
         * a time (group_substeps), in vectors after the work of the
         * general loop below */
        const size_t al = GS_GW * sizeof(double);
        uintptr_t at = (uintptr_t)(work + 14 * nm + 14);
        double *cv = (double *)((at + al - 1) / al * al);
        for (int q = 0; q < sd->ngroup; q++) {
            const gs_colgroup *G = &sd->groups[q];
            memset(cv, 0, (size_t)G->rows * GS_GW * sizeof *cv);
            for (int l = 0; l < GS_GW; l++)
                if (G->col[l] >= 0)
                    column_gather(&sd->cols[G->col[l]], c, cv + group_lane(G, l), GS_GW);
            gs_status st = group_substeps(G, cv, cv + (size_t)G->rows * GS_GW);
            if (st != GS_OK) return st;
            for (int l = 0; l < GS_GW; l++)
                if (G->col[l] >= 0)
                    column_scatter(&sd->cols[G->col[l]], cv + group_lane(G, l), GS_GW, c);
        }
    }
    for (int i = 0; i < sd->ncol; i++) {
        const gs_column *col = &sd->cols[i];
        if (col->n < 2 || (sd->size_law && t == col->t_plan)) continue;
        column_gather(col, c, cg, 1);
        gs_status st = GS_OK;
        if (!sd->size_law) { /* another law: its build plan, or one for t */
            gs_colflux f = {col->gp, col->gm, col->h, seg, dif, sd->law};
            if (t == col->t_plan)
                for (int s = 0; s < col->nsub && st == GS_OK; s++)
                    st = gs_column_substep(col->n, &f, col->tau, col->theta, cg, w8);
            else {
                double tau, theta, *gp = w8, *gm = w8 + sd->nmax;
                int nsub = gs_column_plan(col->n, col->h, seg * gs_law_bound(sd->law), dif, t,
                                          sd->max_substeps, gp, gm, &tau, &theta);
                for (int s = 0; s < nsub && st == GS_OK; s++)
                    st = gs_column_substep(col->n, &f, tau, theta, cg, gm + sd->nmax);
            }
        } else { /* the size law at another t */
            st = gs_segdiff_column(col->n, col->h, seg, dif, t, sd->max_substeps, cg, w8);
        }
        if (st != GS_OK) return st;
        column_scatter(col, cg, 1, c);
    }
    return GS_OK;
}
