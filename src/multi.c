/*
 * multi.c -- N species (docs/model.md s.13): concentrations c_1 .. c_N,
 * sum 1 in every cell, each species percolating relative to the others
 * with pairwise strengths kappa_ij = -kappa_ji (kappa_ij > 0: i sinks
 * through j), one shared diffusion:
 *
 *     dc_i/dt + u.grad c_i = -dF_i/dz,
 *     F_i = -Lambda eps c_i sum_j kappa_ij c_j - (eps^2/Pe) dc_i/dz,
 *
 * so sum_i F_i = 0 and sum_i c_i = 1 is kept.  For N = 2, kappa_12 = 1,
 * c = c_1: F_1 = -Lambda eps c (1 - c) - (eps^2/Pe) dc/dz, the paper's.
 *
 * Column scheme: the exchange-form, exponentially fitted face flux of
 * segdiff.c applied to every pair (i, j), lower cell a, upper cell b:
 *
 *     F_ij = gp_ij c_i,a c_j,b - gm_ij c_i,b c_j,a = -F_ji,
 *     gp_ij = dif B(P_ij)/d, gm_ij = gp_ij + seg kappa_ij, P_ij = seg kappa_ij d/dif,
 *     F_i = sum_{j != i} F_ij,
 *
 * which is the bidisperse flux for N = 2, reduces to the central diffusive
 * flux dif (c_i,a - c_i,b)/d when kappa = 0 and sum_j c_j = 1, and carries
 * species i out of a cell only in proportion to its own concentration
 * there (c_i stays >= 0).  Time: the theta-scheme of segdiff.c with the
 * sub-steps and theta of the bidisperse plan for drift seg max|kappa|, the
 * coupled nonlinear system solved by Newton with its exact block
 * tridiagonal Jacobian in the first N - 1 species, c_N = 1 - their sum
 * ((N-1) x (N-1) blocks, block Thomas with partially pivoted LU of the
 * pivots; N = 2 is the scalar Thomas algorithm of segdiff.c).  The full
 * system keeps sum_i c_i (sum_i F_i = 0 for any c), so the reduced one has
 * the same solution, with the sum 1 by construction; the telescoping
 * fluxes keep each species' column mass in every Newton iterate.
 *
 *   | D0 U0          |  D_k, L_k, U_k: N x N blocks of dR_k/dc_k, dc_{k-1},
 *   | L1 D1 U1       |  dc_{k+1}; unknowns ordered cell-major, species
 *   |    L2 D2 U2    |  inside a cell
 *   |       ...      |
 *
 * Advection: the plan's row-stochastic matrix (grid.c) applied to the
 * first N - 1 species, the last 1 - their sum (what its own product gives,
 * to round-off, since the matrix maps 1 to 1).  Id: sum_i Var(c_i) / sum_i cbar_i (1 - cbar_i) (docs/model.md
 * s.13), eq. 5.1 for N = 2.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"

#define NS_MAX GS_MAX_SPECIES

struct gs_msim {
    gs_params p;
    int ns;
    double kappa[NS_MAX * NS_MAX], kmax, frac[NS_MAX];
    gs_grid g;
    gs_segdiff sd;   /* the columns (geometry only) */
    int *nsub;       /* per column: sub-steps of the half step */
    double *tau, *theta;
    double **gp, **gm; /* per column: (n - 1) x pairs face coefficients */
    double *c;       /* ns x ncells, species-major */
    double *tmp, *prev, *work;
    double t, dt, mass0[NS_MAX];
    long nsteps;
};

static double bern(double x)
{
    if (fabs(x) < 1e-8) return 1 - 0.5 * x;
    return x / expm1(x);
}

/* Pair index of i < j among ns species. */
static int pair_index(int ns, int i, int j) { return i * ns - i * (i + 1) / 2 + (j - i - 1); }

/* Face coefficients for every face and pair of a column of n cells. */
static void pair_coeffs(int n, int ns, const double *h, const double *kappa, double seg,
                        double dif, double *gp, double *gm)
{
    int np = ns * (ns - 1) / 2;
    for (int k = 0; k + 1 < n; k++) {
        double d = 0.5 * (h[k] + h[k + 1]);
        for (int i = 0; i < ns; i++)
            for (int j = i + 1; j < ns; j++) {
                double a = seg * kappa[i * ns + j];
                int q = k * np + pair_index(ns, i, j);
                if (dif > 0) {
                    gp[q] = dif * bern(a * d / dif) / d;
                } else {
                    gp[q] = a < 0 ? -a : 0; /* upwind */
                }
                gm[q] = gp[q] + a;
            }
    }
}

/* R (n x ns, R_k = F_{k-1} - F_k) and, when L is not NULL, the reduced
 * blocks dR_k/dc of the first m = ns - 1 species (n x m^2 each; c_ns = 1 -
 * the others, so column ns - 1 of the full Jacobian enters as -1 on every
 * unknown: Jr[i][q] = J[i][q] - J[i][ns-1]). */
#define GS_INLINE static inline __attribute__((always_inline))

GS_INLINE void mresidual(int n, int ns, const double *c, const double *gp, const double *gm,
                      double *R, double *L, double *D, double *U)
{
    int np = ns * (ns - 1) / 2, m = ns - 1, bs = m * m;
    double Ga[NS_MAX * NS_MAX], Gb[NS_MAX * NS_MAX]; /* dF_i/dc_a, dF_i/dc_b, full */
    memset(R, 0, (size_t)(n * ns) * sizeof *R);
    if (L) {
        memset(L, 0, (size_t)(n * bs) * sizeof *L);
        memset(D, 0, (size_t)(n * bs) * sizeof *D);
        memset(U, 0, (size_t)(n * bs) * sizeof *U);
    }
    for (int k = 0; k + 1 < n; k++) {
        const double *ca = c + k * ns, *cb = ca + ns;
        double *Ra = R + k * ns, *Rb = Ra + ns;
        if (L) {
            memset(Ga, 0, (size_t)(ns * ns) * sizeof *Ga);
            memset(Gb, 0, (size_t)(ns * ns) * sizeof *Gb);
        }
        const double *gpk = gp + k * np, *gmk = gm + k * np;
        for (int i = 0, q = 0; i < ns; i++)
            for (int j = i + 1; j < ns; j++, q++) {
                double F = gpk[q] * ca[i] * cb[j] - gmk[q] * cb[i] * ca[j];
                Ra[i] -= F;
                Rb[i] += F;
                Ra[j] += F;
                Rb[j] -= F;
                if (!L) continue;
                /* F_i += F, F_j -= F; dF/dc: a-side (c_i: gp cb_j, c_j: -gm cb_i),
                 * b-side (c_j: gp ca_i, c_i: -gm ca_j) */
                double fai = gpk[q] * cb[j], faj = -gmk[q] * cb[i];
                double fbj = gpk[q] * ca[i], fbi = -gmk[q] * ca[j];
                Ga[i * ns + i] += fai; Ga[i * ns + j] += faj;
                Gb[i * ns + i] += fbi; Gb[i * ns + j] += fbj;
                Ga[j * ns + i] -= fai; Ga[j * ns + j] -= faj;
                Gb[j * ns + i] -= fbi; Gb[j * ns + j] -= fbj;
            }
        if (!L) continue;
        /* R_k = ... - F_k, R_{k+1} = F_k + ...: the blocks of face k */
        double *Dk = D + k * bs, *Uk = U + k * bs, *Lk1 = L + (k + 1) * bs, *Dk1 = D + (k + 1) * bs;
        for (int i = 0; i < m; i++)
            for (int q = 0; q < m; q++) {
                double a = Ga[i * ns + q] - Ga[i * ns + m], b = Gb[i * ns + q] - Gb[i * ns + m];
                Dk[i * m + q] -= a;
                Uk[i * m + q] -= b;
                Lk1[i * m + q] += a;
                Dk1[i * m + q] += b;
            }
    }
}

/* In place LU with partial pivoting of the m x m matrix A; piv gets rows. */
static int lu(int m, double *A, int *piv)
{
    for (int k = 0; k < m; k++) {
        int p = k;
        for (int i = k + 1; i < m; i++)
            if (fabs(A[i * m + k]) > fabs(A[p * m + k])) p = i;
        piv[k] = p;
        if (A[p * m + k] == 0) return -1;
        if (p != k)
            for (int j = 0; j < m; j++) {
                double t = A[k * m + j];
                A[k * m + j] = A[p * m + j];
                A[p * m + j] = t;
            }
        for (int i = k + 1; i < m; i++) {
            double f = A[i * m + k] /= A[k * m + k];
            for (int j = k + 1; j < m; j++) A[i * m + j] -= f * A[k * m + j];
        }
    }
    return 0;
}

/* Solve LU x = b in place (b of m entries). */
static void lu_solve(int m, const double *A, const int *piv, double *b)
{
    for (int k = 0; k < m; k++) {
        if (piv[k] != k) {
            double t = b[k];
            b[k] = b[piv[k]];
            b[piv[k]] = t;
        }
        for (int i = k + 1; i < m; i++) b[i] -= A[i * m + k] * b[k];
    }
    for (int k = m - 1; k >= 0; k--) {
        for (int j = k + 1; j < m; j++) b[k] -= A[k * m + j] * b[j];
        b[k] /= A[k * m + k];
    }
}

/* The inverse of the m x m matrix A into Ai (closed forms for m = 1, 2;
 * else partially pivoted LU in A, solved column by column); -1 singular. */
GS_INLINE int inverse(int m, double *A, double *Ai, int *piv, double *col)
{
    if (m == 1) {
        if (A[0] == 0) return -1;
        Ai[0] = 1 / A[0];
        return 0;
    }
    if (m == 2) {
        double det = A[0] * A[3] - A[1] * A[2];
        if (det == 0) return -1;
        Ai[0] = A[3] / det;
        Ai[1] = -A[1] / det;
        Ai[2] = -A[2] / det;
        Ai[3] = A[0] / det;
        return 0;
    }
    if (lu(m, A, piv) != 0) return -1;
    for (int j = 0; j < m; j++) {
        for (int i = 0; i < m; i++) col[i] = i == j;
        lu_solve(m, A, piv, col);
        for (int i = 0; i < m; i++) Ai[i * m + j] = col[i];
    }
    return 0;
}

/* Block Thomas: L_k x_{k-1} + D_k x_k + U_k x_{k+1} = r_k (m x m blocks);
 * r becomes x.  D and U are overwritten; piv: m ints; tmp: m^2 + m doubles. */
GS_INLINE int block_thomas(int n, int m, double *L, double *D, double *U, double *r, int *piv,
                        double *tmp)
{
    int bs = m * m;
    double *Ai = tmp, *col = tmp + bs, v[NS_MAX];
    for (int k = 0; k < n; k++) {
        double *Dk = D + k * bs, *rk = r + k * m;
        if (k > 0) { /* D_k -= L_k U'_{k-1}, r_k -= L_k x'_{k-1} */
            const double *Lk = L + k * bs, *Up = U + (k - 1) * bs, *rp = r + (k - 1) * m;
            for (int i = 0; i < m; i++) {
                double sr = 0;
                for (int q = 0; q < m; q++) {
                    double l = Lk[i * m + q];
                    sr += l * rp[q];
                    for (int j = 0; j < m; j++) Dk[i * m + j] -= l * Up[q * m + j];
                }
                rk[i] -= sr;
            }
        }
        if (inverse(m, Dk, Ai, piv, col) != 0) return -1;
        for (int i = 0; i < m; i++) { /* x'_k = D_k^-1 r_k */
            double sr = 0;
            for (int q = 0; q < m; q++) sr += Ai[i * m + q] * rk[q];
            v[i] = sr;
        }
        memcpy(rk, v, (size_t)m * sizeof *v);
        if (k + 1 < n) { /* U'_k = D_k^-1 U_k */
            double *Uk = U + k * bs;
            for (int j = 0; j < m; j++) {
                for (int i = 0; i < m; i++) {
                    double sr = 0;
                    for (int q = 0; q < m; q++) sr += Ai[i * m + q] * Uk[q * m + j];
                    v[i] = sr;
                }
                for (int i = 0; i < m; i++) Uk[i * m + j] = v[i];
            }
        }
    }
    for (int k = n - 2; k >= 0; k--) {
        const double *Uk = U + k * bs;
        for (int i = 0; i < m; i++) {
            double sr = 0;
            for (int q = 0; q < m; q++) sr += Uk[i * m + q] * r[(k + 1) * m + q];
            r[k * m + i] -= sr;
        }
    }
    return 0;
}

/* Work for one column of n cells (doubles). */
static size_t mwork_doubles(int n, int ns)
{
    size_t m = (size_t)(ns - 1);
    return (size_t)n * ((size_t)ns * 3 + m + 3 * m * m) + m * m + m;
}

/* One theta-scheme sub-step of the coupled column (c: n x ns, cell-major,
 * rows summing to 1).  Newton on the first ns - 1 species of each cell,
 * c_ns = 1 - their sum: the full system keeps the sum, so this is the same
 * solution with (ns-1)^2 blocks, and the sum is 1 to round-off. */
GS_INLINE gs_status msubstep_k(int n, int ns, const double *h, const double *gp,
                               const double *gm, double tau, double theta, double *c,
                               double *work, int *piv)
{
    int mm = ns - 1;
    size_t nf = (size_t)n * (size_t)ns, nr = (size_t)n * (size_t)mm, bs = (size_t)(mm * mm);
    double *c0 = work, *R0 = c0 + nf, *R = R0 + nf, *dx = R + nf;
    double *L = dx + nr, *D = L + (size_t)n * bs, *U = D + (size_t)n * bs, *tb = U + (size_t)n * bs;
    memcpy(c0, c, nf * sizeof *c);
    mresidual(n, ns, c0, gp, gm, R0, NULL, NULL, NULL);
    double prev = INFINITY;
    int it;
    for (it = 0; it < 50; it++) {
        mresidual(n, ns, c, gp, gm, R, L, D, U);
        for (int k = 0; k < n; k++)
            for (int i = 0; i < mm; i++) {
                size_t q = (size_t)(k * ns + i);
                dx[k * mm + i] = -(h[k] * (c[q] - c0[q]) - tau * (theta * R[q] + (1 - theta) * R0[q]));
            }
        for (size_t q = 0; q < (size_t)n * bs; q++) {
            L[q] *= -tau * theta;
            U[q] *= -tau * theta;
            D[q] *= -tau * theta;
        }
        for (int k = 0; k < n; k++)
            for (int i = 0; i < mm; i++) D[(size_t)k * bs + (size_t)(i * mm + i)] += h[k];
        if (block_thomas(n, mm, L, D, U, dx, piv, tb) != 0) return GS_ENUMERIC;
        double dmax = 0;
        for (int k = 0; k < n; k++) {
            double *ck = c + k * ns, rest = 1;
            for (int i = 0; i < mm; i++) {
                double v = ck[i] + dx[k * mm + i];
                if (v < -1e-10 || v > 1 + 1e-10) v = v < 0 ? 0 : 1; /* as segdiff.c */
                double dv = fabs(v - ck[i]);
                if (!(dv <= dmax)) dmax = dv; /* a NaN too, for the check after */
                ck[i] = v;
                rest -= v;
            }
            ck[mm] = rest;
        }
        if (!(dmax == dmax)) return GS_ENUMERIC;
        if (gs_newton_done(it, dmax, prev)) break;
        prev = dmax;
    }
    return it == 50 ? GS_ECONV : GS_OK;
}

/* msubstep_k with the species count a constant for the common N (the
 * small block loops then unrolled): the same arithmetic. */
static gs_status msubstep(int n, int ns, const double *h, const double *gp, const double *gm,
                          double tau, double theta, double *c, double *work, int *piv)
{
    switch (ns) {
    case 2: return msubstep_k(n, 2, h, gp, gm, tau, theta, c, work, piv);
    case 3: return msubstep_k(n, 3, h, gp, gm, tau, theta, c, work, piv);
    case 4: return msubstep_k(n, 4, h, gp, gm, tau, theta, c, work, piv);
    default: return msubstep_k(n, ns, h, gp, gm, tau, theta, c, work, piv);
    }
}

static double kappa_max(int ns, const double *kappa)
{
    double k = 0;
    for (int i = 0; i < ns * ns; i++) k = fmax(k, fabs(kappa[i]));
    return k;
}

static gs_status check_kappa(int ns, const double *kappa)
{
    if (ns < 2 || ns > NS_MAX || !kappa) return GS_EINVAL;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < ns; j++) {
            double a = kappa[i * ns + j], b = kappa[j * ns + i];
            if (!(fabs(a) <= 1e3) || a != -b) return GS_EINVAL;
        }
    return GS_OK;
}

gs_status gs_column_advance_multi(int n, int ns, const double *kappa, double lambda, double pe,
                                  double t, int max_substeps, double *c)
{
    if (n < 1 || check_kappa(ns, kappa) != GS_OK || !(lambda >= 0 && lambda <= 1e6) ||
        !(pe >= 1e-6 && pe <= 1e6) || !(t >= 0 && t < HUGE_VAL) || max_substeps < 1 || !c)
        return GS_EINVAL; /* the ranges of gs_params, a finite t */
    if (n < 2 || t == 0) return GS_OK;
    int np = ns * (ns - 1) / 2;
    double *h = malloc((size_t)n * sizeof *h);
    double *gp = malloc((size_t)(n * np) * sizeof *gp), *gm = malloc((size_t)(n * np) * sizeof *gm);
    double *pg = malloc(2 * (size_t)n * sizeof *pg);
    double *work = malloc(mwork_doubles(n, ns) * sizeof *work);
    double *cc = malloc((size_t)(n * ns) * sizeof *cc);
    int *piv = malloc((size_t)(n * ns) * sizeof *piv);
    gs_status st = GS_ENOMEM;
    if (h && gp && gm && pg && work && cc && piv) {
        for (int k = 0; k < n; k++) h[k] = 1.0 / n;
        double tau, theta, dif = 1.0 / pe;
        int nsub = gs_column_plan(n, h, lambda * kappa_max(ns, kappa), dif, t, max_substeps, pg,
                                  pg + n, &tau, &theta);
        pair_coeffs(n, ns, h, kappa, lambda, dif, gp, gm);
        for (int k = 0; k < n; k++) /* species-major in, cell-major inside */
            for (int i = 0; i < ns; i++) cc[k * ns + i] = c[i * n + k];
        st = GS_OK;
        for (int s = 0; s < nsub && st == GS_OK; s++)
            st = msubstep(n, ns, h, gp, gm, tau, theta, cc, work, piv);
        for (int k = 0; k < n; k++)
            for (int i = 0; i < ns; i++) c[i * n + k] = cc[k * ns + i];
    }
    free(h);
    free(gp);
    free(gm);
    free(pg);
    free(work);
    free(cc);
    free(piv);
    return st;
}

gs_status gs_kappa_sizes(int ns, const double *d, double *kappa)
{
    if (ns < 2 || ns > NS_MAX || !d || !kappa) return GS_EINVAL;
    double lo = INFINITY, hi = 0;
    for (int i = 0; i < ns; i++) {
        if (!(d[i] > 0 && d[i] < 1e30)) return GS_EINVAL;
        lo = fmin(lo, d[i]);
        hi = fmax(hi, d[i]);
    }
    /* S_ij = 0.26 min(d_i, d_j) ln(d_j/d_i), normalised by the smallest
     * and largest pair's (1 when all sizes are equal: then kappa = 0) */
    double sref = hi > lo ? lo * log(hi / lo) : 1;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < ns; j++)
            kappa[i * ns + j] = fmin(d[i], d[j]) * (log(d[j]) - log(d[i])) / sref;
    /* exact antisymmetry (log(a) - log(b) is, but keep it explicit) */
    for (int i = 0; i < ns; i++)
        for (int j = i + 1; j < ns; j++) kappa[j * ns + i] = -kappa[i * ns + j];
    return GS_OK;
}

void gs_msim_free(gs_msim *m)
{
    if (!m) return;
    if (m->gp)
        for (int i = 0; i < m->sd.ncol; i++) {
            free(m->gp[i]);
            free(m->gm[i]);
        }
    free(m->gp);
    free(m->gm);
    free(m->nsub);
    free(m->tau);
    free(m->theta);
    gs_segdiff_free(&m->sd);
    gs_grid_free(&m->g);
    free(m->c);
    free(m->tmp);
    free(m->prev);
    free(m->work);
    free(m);
}

static double species_mass(const gs_msim *m, int i)
{
    const double *c = m->c + (size_t)i * (size_t)m->g.ncells;
    double s = 0;
    for (long k = 0; k < m->g.ncells; k++) s += m->g.area[k] * c[k];
    return s;
}

/* The per-column plans and pair coefficients for the half step. */
static gs_status build_columns(gs_msim *m)
{
    int nc = m->sd.ncol, np = m->ns * (m->ns - 1) / 2;
    double seg = m->p.lambda * m->sd.eps, dif = m->sd.eps * m->sd.eps / m->p.pe;
    m->nsub = calloc((size_t)nc, sizeof *m->nsub);
    m->tau = calloc((size_t)nc, sizeof *m->tau);
    m->theta = calloc((size_t)nc, sizeof *m->theta);
    m->gp = calloc((size_t)nc, sizeof *m->gp);
    m->gm = calloc((size_t)nc, sizeof *m->gm);
    double *pg = malloc(2 * (size_t)(m->sd.nmax + 1) * sizeof *pg);
    if (!m->nsub || !m->tau || !m->theta || !m->gp || !m->gm || !pg) {
        free(pg);
        return GS_ENOMEM;
    }
    for (int i = 0; i < nc; i++) {
        const gs_column *col = &m->sd.cols[i];
        if (col->n < 2) continue;
        m->gp[i] = malloc((size_t)(col->n * np) * sizeof(double));
        m->gm[i] = malloc((size_t)(col->n * np) * sizeof(double));
        if (!m->gp[i] || !m->gm[i]) {
            free(pg);
            return GS_ENOMEM;
        }
        m->nsub[i] = gs_column_plan(col->n, col->h, seg * m->kmax, dif, 0.5 * m->g.dt,
                                    m->p.max_substeps, pg, pg + col->n, &m->tau[i], &m->theta[i]);
        pair_coeffs(col->n, m->ns, col->h, m->kappa, seg, dif, m->gp[i], m->gm[i]);
    }
    free(pg);
    return GS_OK;
}

gs_status gs_msim_new(const gs_params *p, int ns, const double *kappa, const double *frac,
                      gs_msim **out)
{
    if (!out) return GS_EINVAL;
    *out = NULL;
    if (!p || gs_params_check(p, NULL, 0) != GS_OK || !gs_params_size_law(p) ||
        check_kappa(ns, kappa) != GS_OK || !frac)
        return GS_EINVAL;
    double sum = 0;
    for (int i = 0; i < ns; i++) {
        if (!(frac[i] > 0 && frac[i] < 1)) return GS_EINVAL;
        sum += frac[i];
    }
    if (!(fabs(sum - 1) <= 1e-12)) return GS_EINVAL;
    gs_msim *m = calloc(1, sizeof *m);
    if (!m) return GS_ENOMEM;
    m->p = *p;
    m->ns = ns;
    memcpy(m->kappa, kappa, (size_t)(ns * ns) * sizeof *kappa);
    memcpy(m->frac, frac, (size_t)ns * sizeof *frac);
    m->kmax = kappa_max(ns, kappa);
    m->dt = 2 * M_PI / p->steps_per_rotation;
    gs_status st = gs_grid_build(&m->g, p, m->dt);
    if (st == GS_OK) st = gs_segdiff_build(&m->sd, &m->g, p);
    if (st == GS_OK) st = build_columns(m);
    if (st == GS_OK) {
        size_t n = (size_t)m->g.ncells, k = (size_t)ns;
        m->c = malloc(k * n * sizeof(double));
        m->tmp = malloc(n * sizeof(double));
        m->prev = malloc(k * n * sizeof(double));
        /* column values, the Newton work, pivots (as doubles' room) */
        size_t nm = (size_t)m->sd.nmax + 1;
        m->work = malloc((nm * k + mwork_doubles((int)nm, ns) + nm * k) * sizeof(double));
        if (!m->c || !m->tmp || !m->prev || !m->work) st = GS_ENOMEM;
    }
    if (st != GS_OK) {
        gs_msim_free(m);
        return st;
    }
    for (int i = 0; i < ns; i++) {
        for (long q = 0; q < m->g.ncells; q++) m->c[(size_t)i * (size_t)m->g.ncells + (size_t)q] = frac[i];
        m->mass0[i] = species_mass(m, i);
    }
    *out = m;
    return GS_OK;
}

/* Segregation and diffusion over the half step on every column. */
static gs_status msegdiff(gs_msim *m)
{
    int ns = m->ns;
    size_t nc = (size_t)m->g.ncells, nm = (size_t)m->sd.nmax + 1;
    double *cg = m->work, *w = cg + nm * (size_t)ns;
    int *piv = (int *)(w + mwork_doubles((int)nm, ns));
    for (int i = 0; i < m->sd.ncol; i++) {
        const gs_column *col = &m->sd.cols[i];
        if (col->n < 2) continue;
        for (int gi = 0; gi < col->n; gi++)
            for (int s = 0; s < ns; s++) {
                const double *c = m->c + (size_t)s * nc;
                double a = 0;
                for (long q = col->first[gi]; q < col->first[gi + 1]; q++)
                    a += c[col->members[q]] * col->marea[q];
                cg[gi * ns + s] = a / col->areas[gi];
            }
        gs_status st = GS_OK;
        for (int k = 0; k < m->nsub[i] && st == GS_OK; k++)
            st = msubstep(col->n, ns, col->h, m->gp[i], m->gm[i], m->tau[i], m->theta[i], cg, w,
                          piv);
        if (st != GS_OK) return st;
        for (int gi = 0; gi < col->n; gi++)
            for (int s = 0; s < ns; s++)
                for (long q = col->first[gi]; q < col->first[gi + 1]; q++)
                    m->c[(size_t)s * nc + (size_t)col->members[q]] = cg[gi * ns + s];
    }
    return GS_OK;
}

gs_status gs_msim_step(gs_msim *m)
{
    if (!m) return GS_EINVAL;
    size_t nc = (size_t)m->g.ncells, all = nc * (size_t)m->ns;
    memcpy(m->prev, m->c, all * sizeof(double));
    gs_status st = msegdiff(m);
    /* the advection matrix per species; the last one is 1 - the others
     * (the matrix is row-stochastic: the same, to round-off, for one product less) */
    for (int s = 0; s + 1 < m->ns && st == GS_OK; s++) {
        double *c = m->c + (size_t)s * nc;
        gs_grid_apply(&m->g, c, m->tmp);
        memcpy(c, m->tmp, nc * sizeof(double));
    }
    if (st == GS_OK) {
        double *last = m->c + (size_t)(m->ns - 1) * nc;
        for (size_t q = 0; q < nc; q++) {
            double r = 1;
            for (int s = 0; s + 1 < m->ns; s++) r -= m->c[(size_t)s * nc + q];
            last[q] = r;
        }
    }
    if (st == GS_OK) st = msegdiff(m);
    for (size_t q = 0; q < all && st == GS_OK; q++)
        if (!(m->c[q] >= -1e-9 && m->c[q] <= 1 + 1e-9)) st = GS_ENUMERIC;
    if (st != GS_OK) {
        memcpy(m->c, m->prev, all * sizeof(double));
        return st;
    }
    m->nsteps++;
    m->t = (double)m->nsteps * m->dt;
    return GS_OK;
}

gs_status gs_msim_run_to(gs_msim *m, double t)
{
    if (!m || !(t >= 0) || !(t / m->dt <= 9007199254740992.0)) return GS_EINVAL; /* < 2^53 steps */
    long target = (long)floor(t / m->dt + 0.5);
    while (m->nsteps < target) {
        if (gs_cancelled()) return GS_ECANCEL; /* gs_set_cancel, polled per step */
        gs_status st = gs_msim_step(m);
        if (st != GS_OK) return st;
    }
    return GS_OK;
}

int gs_msim_nspecies(const gs_msim *m) { return m->ns; }
size_t gs_msim_ncells(const gs_msim *m) { return (size_t)m->g.ncells; }
const double *gs_msim_area(const gs_msim *m) { return m->g.area; }
const double *gs_msim_xc(const gs_msim *m) { return m->g.xc; }
const double *gs_msim_zc(const gs_msim *m) { return m->g.zc; }
const gs_params *gs_msim_params(const gs_msim *m) { return &m->p; }
const double *gs_msim_kappa(const gs_msim *m) { return m->kappa; }
double gs_msim_time(const gs_msim *m) { return m->t; }
long gs_msim_locate(const gs_msim *m, double x, double z) { return gs_grid_locate(&m->g, x, z); }
const unsigned char *gs_msim_layer(const gs_msim *m) { return m->g.layer; }
const int *gs_msim_band(const gs_msim *m) { return m->g.band; }
long gs_msim_steps(const gs_msim *m) { return m->nsteps; }
double gs_msim_mass0(const gs_msim *m, int species)
{
    return m && species >= 0 && species < m->ns ? m->mass0[species] : NAN;
}

gs_status gs_msim_cell_polygon(const gs_msim *m, size_t cell, int nseg, double *x, double *z,
                               size_t nmax, size_t *nv)
{
    if (nv) *nv = 0;
    if (!m) return GS_EINVAL;
    return gs_grid_polygon_out(&m->g, cell, nseg, x, z, nmax, nv);
}

const double *gs_msim_state(const gs_msim *m, size_t *n)
{
    if (n) *n = m ? (size_t)m->ns * (size_t)m->g.ncells : 0;
    return m ? m->c : NULL;
}

/* The initial masses stay those of the construction (the mixed start is
 * rebuilt identically from the same inputs), so only c and the step count
 * are restored. */
gs_status gs_msim_restore(gs_msim *m, const double *c, size_t n, long nsteps)
{
    size_t nc = m ? (size_t)m->g.ncells : 0;
    if (!m || !c || nsteps < 0 || n != (size_t)m->ns * nc) return GS_EINVAL;
    for (size_t q = 0; q < nc; q++) {
        double sum = 0;
        for (int s = 0; s < m->ns; s++) {
            double v = c[(size_t)s * nc + q];
            if (!(v >= -1e-9 && v <= 1 + 1e-9)) return GS_EINVAL;
            sum += v;
        }
        if (!(fabs(sum - 1) <= 1e-9)) return GS_EINVAL;
    }
    memcpy(m->c, c, n * sizeof(double));
    m->nsteps = nsteps;
    m->t = (double)nsteps * m->dt;
    return GS_OK;
}

const double *gs_msim_conc(const gs_msim *m, int species)
{
    if (!m || species < 0 || species >= m->ns) return NULL;
    return m->c + (size_t)species * (size_t)m->g.ncells;
}

void gs_msim_diag(const gs_msim *m, gs_mdiag *d)
{
    memset(d, 0, sizeof *d);
    d->t = m->t;
    d->nspecies = m->ns;
    size_t nc = (size_t)m->g.ncells;
    double a = 0, num = 0, den = 0;
    for (size_t q = 0; q < nc; q++) a += m->g.area[q];
    d->c_min = INFINITY;
    for (int s = 0; s < m->ns; s++) {
        const double *c = m->c + (size_t)s * nc;
        double cb = m->frac[s], v = 0, mass = 0;
        for (size_t q = 0; q < nc; q++) {
            v += m->g.area[q] * (c[q] - cb) * (c[q] - cb);
            mass += m->g.area[q] * c[q];
            if (c[q] < d->c_min) d->c_min = c[q];
        }
        d->id_species[s] = v / (a * cb * (1 - cb));
        d->mass_rel_err[s] = (mass - m->mass0[s]) / m->mass0[s];
        num += v / a;
        den += cb * (1 - cb);
    }
    d->id = num / den;
    for (size_t q = 0; q < nc; q++) {
        double s = 0;
        for (int i = 0; i < m->ns; i++) s += m->c[(size_t)i * nc + q];
        if (fabs(s - 1) > d->sum_err) d->sum_err = fabs(s - 1);
    }
}

gs_status gs_msim_mean_diameter(const gs_msim *m, const double *d, double *out)
{
    if (!m || !d || !out) return GS_EINVAL;
    size_t nc = (size_t)m->g.ncells;
    for (size_t q = 0; q < nc; q++) {
        double s = 0;
        for (int i = 0; i < m->ns; i++) s += m->c[(size_t)i * nc + q] * d[i];
        out[q] = s;
    }
    return GS_OK;
}
