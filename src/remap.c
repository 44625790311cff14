/*
 * remap.c -- conservative transfer of a concentration field from one
 * streamline grid to another (modulated flow switches eps, and every eps has
 * its own grid).
 *
 * Overlap areas K_ij = |cell i of `to` ∩ cell j of `from`| are sampled from
 * both sides: every cell of either grid is covered by lines of constant X (6
 * per band) carrying points at 4 positions per cell interval, each weighted
 * by its exact area element (1 - eps^2) X dX ds, and located in the other
 * grid; the two estimates are averaged.  A sampled K has the wrong
 * margins, so it is balanced (Sinkhorn scaling) until
 *     sum_j K_ij = A_i (to)   and   sum_i K_ij = A_j (from)
 * to 1e-14; then R_ij = K_ij / A_i is row-stochastic (a uniform field stays
 * uniform, c stays in its bounds) and moves masses exactly.  Both grids'
 * areas sum to pi/2 exactly (grid.c), so the balance exists.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"

typedef struct { long i, j; double w; } trip;

static int cmp_trip(const void *a, const void *b)
{
    const trip *x = a, *y = b;
    if (x->i != y->i) return x->i < y->i ? -1 : 1;
    return (x->j > y->j) - (x->j < y->j);
}

void gs_remap_free(gs_remap *r)
{
    if (!r) return;
    free(r->rowptr);
    free(r->colidx);
    free(r->val);
    memset(r, 0, sizeof *r);
}

/*
 * c_to = R c_from, then a mass fixer: where the sampled overlaps could not be
 * balanced exactly (a missed sliver of overlap leaves the margins
 * infeasible), the remaining mass difference dm (zero for a uniform field)
 * is spread over the target cells in proportion to A_i c_i (1 - c_i), which
 * leaves cells at 0 or 1 and uniform fields unchanged.
 */
void gs_remap_apply(const gs_remap *r, const double *c, double *out)
{
    double m_to = 0, w = 0;
    for (long i = 0; i < r->nrows; i++) {
        double s = 0;
        for (long k = r->rowptr[i]; k < r->rowptr[i + 1]; k++) s += r->val[k] * c[r->colidx[k]];
        out[i] = s;
        m_to += r->to_area[i] * s;
        w += r->to_area[i] * s * (1 - s);
    }
    double m_from = 0;
    for (long j = 0; j < r->ncols; j++) m_from += r->from_area[j] * c[j];
    double dm = m_from - m_to;
    if (dm == 0 || !(w > 0)) return;
    double a = dm / w;
    if (fabs(a) > 0.5) a = a > 0 ? 0.5 : -0.5; /* keeps c in [0, 1] */
    for (long i = 0; i < r->nrows; i++) out[i] += a * out[i] * (1 - out[i]);
}

static int push(trip **t, long *n, long *cap, long i, long j, double w)
{
    if (*n == *cap) {
        long c2 = *cap ? 2 * *cap : 4096;
        trip *q = realloc(*t, (size_t)c2 * sizeof *q);
        if (!q) return -1;
        *t = q;
        *cap = c2;
    }
    (*t)[*n].i = i;
    (*t)[*n].j = j;
    (*t)[(*n)++].w = w;
    return 0;
}

/* Sample grid g by lines of constant X and points along them, each carrying
 * its area element; locate every point in the other grid h.  dir = 0: g is
 * the target (triplet (cell of g, cell of h)); dir = 1: g is the source. */
static gs_status sample(const gs_grid *g, const gs_grid *h, int dir, trip **t, long *nt,
                        long *cap, unsigned char *hit_g, long only)
{
    const gs_flow *f = &g->flow;
    const int nxs = only < 0 ? 16 : 256, nss = 8;
    long maxring = g->ncol + 2;
    for (int b = 0; b < g->nb; b++)
        if (g->nbed[b] + g->ncol + 2 > maxring) maxring = g->nbed[b] + g->ncol + 2;
    double *bounds = malloc((size_t)(maxring + 1) * sizeof *bounds);
    long *cells = malloc((size_t)maxring * sizeof *cells);
    gs_status st = (!bounds || !cells) ? GS_ENOMEM : GS_OK;
    for (int b = 0; b < g->nb && st == GS_OK; b++) {
        if (only >= 0 && g->band[only] != b) continue;
        double X0 = g->Xe[b], dX = (g->Xe[b + 1] - X0) / nxs;
        for (int p = 0; p < nxs && st == GS_OK; p++) {
            double X = X0 + (p + 0.5) * dX, wx = 0.5 * (1 - f->eps * f->eps) * X * dX;
            int nq = gs_grid_ring(g, b, X, bounds, cells);
            for (int q = 0; q < nq && st == GS_OK; q++) {
                if (cells[q] < 0 || (only >= 0 && cells[q] != only)) continue;
                double len = (bounds[q + 1] - bounds[q]) / nss;
                for (int k = 0; k < nss; k++) {
                    double x, z;
                    gs_flow_point(f, X, bounds[q] + (k + 0.5) * len, &x, &z);
                    long j = gs_grid_locate(h, x, z);
                    if (j < 0) continue;
                    hit_g[cells[q]] = 1;
                    long ti = dir ? j : cells[q], tj = dir ? cells[q] : j;
                    if (push(t, nt, cap, ti, tj, wx * len)) { st = GS_ENOMEM; break; }
                }
            }
        }
    }
    free(bounds);
    free(cells);
    return st;
}

gs_status gs_remap_build(gs_remap *r, const gs_grid *from, const gs_grid *to)
{
    memset(r, 0, sizeof *r);
    unsigned char *hit = calloc((size_t)from->ncells, 1);
    unsigned char *rowhit = calloc((size_t)to->ncells, 1);
    trip *t = NULL;
    long nt = 0, cap = 0;
    /* sample both grids: every cell of either side then has the overlaps its
     * own points found, so no margin is left without support */
    gs_status st = (!hit || !rowhit) ? GS_ENOMEM : GS_OK;
    if (st == GS_OK) st = sample(to, from, 0, &t, &nt, &cap, rowhit, -1);
    if (st == GS_OK) st = sample(from, to, 1, &t, &nt, &cap, hit, -1);
    /* slivers between the sample lines: sample them alone, 256 lines */
    for (long i = 0; i < to->ncells && st == GS_OK; i++)
        if (!rowhit[i]) st = sample(to, from, 0, &t, &nt, &cap, rowhit, i);
    for (long j = 0; j < from->ncells && st == GS_OK; j++)
        if (!hit[j]) st = sample(from, to, 1, &t, &nt, &cap, hit, j);
    /* cells too thin for any sample: pair with the cell at their centroid */
    for (long j = 0; j < from->ncells && st == GS_OK; j++) {
        if (hit[j]) continue;
        long i = gs_grid_locate(to, from->xc[j], from->zc[j]);
        if (push(&t, &nt, &cap, i < 0 ? 0 : i, j, from->area[j])) st = GS_ENOMEM;
        if (i >= 0) rowhit[i] = 1;
    }
    for (long i = 0; i < to->ncells && st == GS_OK; i++) {
        if (rowhit[i]) continue;
        long j = gs_grid_locate(from, to->xc[i], to->zc[i]);
        if (push(&t, &nt, &cap, i, j < 0 ? 0 : j, to->area[i])) st = GS_ENOMEM;
    }
    free(rowhit);
    free(hit);
    if (st != GS_OK) { free(t); return st; }
    qsort(t, (size_t)nt, sizeof *t, cmp_trip);
    r->nrows = to->ncells;
    r->ncols = from->ncells;
    r->to_area = to->area;
    r->from_area = from->area;
    r->rowptr = calloc((size_t)to->ncells + 1, sizeof(long));
    r->colidx = malloc((size_t)nt * sizeof(long));
    r->val = malloc((size_t)nt * sizeof(double));
    double *cs = malloc((size_t)from->ncells * sizeof(double));
    if (!r->rowptr || !r->colidx || !r->val || !cs) {
        free(t); free(cs); gs_remap_free(r);
        return GS_ENOMEM;
    }
    long nnz = 0;
    for (long k = 0; k < nt; k++) {
        if (nnz > 0 && r->colidx[nnz - 1] == t[k].j && k > 0 && t[k - 1].i == t[k].i)
            r->val[nnz - 1] += t[k].w;
        else {
            r->colidx[nnz] = t[k].j;
            r->val[nnz++] = t[k].w;
        }
        r->rowptr[t[k].i + 1] = nnz;
    }
    for (long i = 1; i <= to->ncells; i++)
        if (r->rowptr[i] < r->rowptr[i - 1]) r->rowptr[i] = r->rowptr[i - 1];
    free(t);
    /* the triplets merged into nnz entries: give back the rest */
    long *ci = realloc(r->colidx, (size_t)(nnz ? nnz : 1) * sizeof(long));
    double *vv = realloc(r->val, (size_t)(nnz ? nnz : 1) * sizeof(double));
    if (ci) r->colidx = ci;
    if (vv) r->val = vv;
    /* Sinkhorn balancing of the margins */
    for (int it = 0; it < 300; it++) /* the fixer covers what does not converge */ {
        double err = 0;
        for (long i = 0; i < to->ncells; i++) {
            double s = 0;
            for (long k = r->rowptr[i]; k < r->rowptr[i + 1]; k++) s += r->val[k];
            double fct = to->area[i] / s;
            err = fmax(err, fabs(fct - 1));
            for (long k = r->rowptr[i]; k < r->rowptr[i + 1]; k++) r->val[k] *= fct;
        }
        if (err < 1e-14 && it > 0) break;
        memset(cs, 0, (size_t)from->ncells * sizeof(double));
        for (long k = 0; k < nnz; k++) cs[r->colidx[k]] += r->val[k];
        for (long k = 0; k < nnz; k++) r->val[k] *= from->area[r->colidx[k]] / cs[r->colidx[k]];
    }
    free(cs);
    for (long i = 0; i < to->ncells; i++) {
        double s = 0;
        for (long k = r->rowptr[i]; k < r->rowptr[i + 1]; k++) s += r->val[k];
        for (long k = r->rowptr[i]; k < r->rowptr[i + 1]; k++) r->val[k] /= s;
    }
    return GS_OK;
}
