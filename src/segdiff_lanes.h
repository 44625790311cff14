/*
 * segdiff_lanes.h -- the size law's sub-steps of a group of columns, one
 * column in each lane of a vector of LW doubles (GCC vector extensions),
 * included by segdiff.c once per vector width: LW (lanes), LSUF (the
 * suffix of the names it defines), LTARGET (the instruction set the
 * functions are compiled for, or nothing).  The group's arrays hold
 * GS_GW lanes per row (lane fastest); a kernel of LW < GS_GW lanes runs on
 * lanes lo .. lo + LW - 1 of them.
 *
 * Each column's arithmetic is exactly substep_size's (segdiff.c), so the
 * results are bitwise those of one column at a time:
 * - column l's row k is vector row k + off[l], off[l] = mid - m_l, so that
 *   every column's middle row m_l = (n_l - 1)/2 of the twisted
 *   factorisation falls on the group's middle row mid;
 * - the rows a column does not have are identities coupled to nothing
 *   (faces with gp = gm = 0, height 1, value 0): eliminating from or
 *   through them adds and subtracts exact zeros;
 * - a column whose Newton iteration has stopped is frozen (its updates
 *   masked) while the others go on.
 * The vector operations are the scalar ones lane by lane (no contraction
 * into fused multiply-adds: segdiff.c is compiled without FMA).
 */

#define LCAT2(a, b) a##b
#define LCAT(a, b) LCAT2(a, b)
#define LN(name) LCAT(name, LSUF)
#define VD LN(vd)
#define VM LN(vm)
#define LINL static inline __attribute__((always_inline)) LTARGET
/* row k of a group array (GS_GW doubles per row) as LW lanes */
#define ROW(p, k) (*(VD *)((p) + (size_t)(k) * GS_GW))

typedef double VD __attribute__((vector_size(LW * sizeof(double))));
typedef long long VM __attribute__((vector_size(LW * sizeof(double))));

LINL VD LN(vsel)(VM m, VD a, VD b) { return (VD)(((VM)a & m) | ((VM)b & ~m)); }

/* face_flux (segdiff.c), lane by lane */
LINL void LN(vface)(VD ca, VD cb, VD gp, VD gm, VD *F, VD *Fa, VD *Fb)
{
    *F = gp * ca * (1 - cb) - gm * cb * (1 - ca);
    *Fa = gp * (1 - cb) + gm * cb;
    *Fb = -gp * ca - gm * (1 - ca);
}

typedef struct {
    int rows, mid, e;
    const double *gp, *gm, *h;
    double *c, *b0, *d, *up, *lo, *r, *ci;
    VD a, a0, tau, dmax, xd, xu;
    VM act; /* lanes still iterating */
} LN(vlane);

/* lane_init */
LINL void LN(vinit)(LN(vlane) *L)
{
    const int n = L->rows;
    for (int k = 0; k < n; k++) {
        ROW(L->b0, k) = ROW(L->h, k) * ROW(L->c, k);
        ROW(L->d, k) = ROW(L->h, k);
        ROW(L->r, k) = (VD){0};
    }
    for (int k = 0; k + 1 < n; k++) {
        VD F, Fa, Fb;
        LN(vface)(ROW(L->c, k), ROW(L->c, k + 1), ROW(L->gp, k), ROW(L->gm, k), &F, &Fa, &Fb);
        ROW(L->b0, k) -= L->a0 * F;
        ROW(L->b0, k + 1) += L->a0 * F;
        ROW(L->r, k) -= L->tau * F;
        ROW(L->r, k + 1) += L->tau * F;
        ROW(L->d, k) += L->a * Fa;
        ROW(L->d, k + 1) -= L->a * Fb;
    }
    for (int k = 0; k < n; k++) {
        VD v = ROW(L->c, k) + PREDICT * ROW(L->r, k) / ROW(L->d, k);
        v = LN(vsel)(v < 0, (VD){0}, v);
        ROW(L->c, k) = LN(vsel)(v > 1, (VD){0} + 1, v);
    }
}

/* lane_update */
LINL void LN(vupdate)(LN(vlane) *L, int k, VD x)
{
    VD c = ROW(L->c, k), v = c + x;
    VM out = (v < -1e-10) | (v > 1 + 1e-10);
    v = LN(vsel)(out, LN(vsel)(v < 0, (VD){0}, (VD){0} + 1), v);
    VD dv = v - c;
    dv = LN(vsel)(dv < 0, -dv, dv);
    L->dmax = LN(vsel)(dv > L->dmax, dv, L->dmax);
    ROW(L->c, k) = LN(vsel)(L->act, v, c);
}

/* lane_assemble, lane_eliminate, lane_middle and lane_back */
LINL void LN(viterate)(LN(vlane) *L)
{
    const int n = L->rows, m = L->mid;
    const VD a = L->a;
    double *c = L->c, *d = L->d, *r = L->r, *up = L->up, *lo = L->lo, *ci = L->ci;
    for (int k = 0; k < n; k++) {
        ROW(d, k) = ROW(L->h, k);
        ROW(r, k) = ROW(L->b0, k) - ROW(L->h, k) * ROW(c, k);
    }
    for (int k = 0; k + 1 < n; k++) {
        VD F, Fa, Fb;
        LN(vface)(ROW(c, k), ROW(c, k + 1), ROW(L->gp, k), ROW(L->gm, k), &F, &Fa, &Fb);
        F *= a;
        Fa *= a;
        Fb *= a;
        ROW(r, k) -= F;
        ROW(r, k + 1) += F;
        ROW(d, k) += Fa;
        ROW(d, k + 1) -= Fb;
        ROW(up, k) = Fb;
        ROW(lo, k + 1) = -Fa;
    }
    ROW(ci, 0) = 1 / ROW(d, 0);
    ROW(ci, n - 1) = 1 / ROW(d, n - 1);
    for (int j = 1; j < L->e; j++) {
        int k = j, q = n - 1 - j;
        if (k < m) {
            VD t = ROW(lo, k) * ROW(ci, k - 1);
            ROW(d, k) -= t * ROW(up, k - 1);
            ROW(r, k) -= t * ROW(r, k - 1);
            ROW(ci, k) = 1 / ROW(d, k);
        }
        if (q > m) {
            VD t = ROW(up, q) * ROW(ci, q + 1);
            ROW(d, q) -= t * ROW(lo, q + 1);
            ROW(r, q) -= t * ROW(r, q + 1);
            ROW(ci, q) = 1 / ROW(d, q);
        }
    }
    if (m > 0) {
        VD t = ROW(lo, m) * ROW(ci, m - 1);
        ROW(d, m) -= t * ROW(up, m - 1);
        ROW(r, m) -= t * ROW(r, m - 1);
    }
    if (m + 1 < n) {
        VD t = ROW(up, m) * ROW(ci, m + 1);
        ROW(d, m) -= t * ROW(lo, m + 1);
        ROW(r, m) -= t * ROW(r, m + 1);
    }
    L->xd = L->xu = ROW(r, m) / ROW(d, m);
    L->dmax = (VD){0};
    LN(vupdate)(L, m, L->xd);
    for (int j = 1; j <= L->e; j++) {
        int k = m - j, q = m + j;
        if (k >= 0) {
            L->xd = (ROW(r, k) - ROW(up, k) * L->xd) * ROW(ci, k);
            LN(vupdate)(L, k, L->xd);
        }
        if (q < n) {
            L->xu = (ROW(r, q) - ROW(lo, q) * L->xu) * ROW(ci, q);
            LN(vupdate)(L, q, L->xu);
        }
    }
}

/* The sub-steps of lanes lo .. lo + LW - 1 of group G on its values c
 * (G->rows x GS_GW doubles); work: 6 such arrays.  Each lane stops as
 * lane_done stops a column. */
static LTARGET gs_status LN(group_lanes)(const gs_colgroup *G, double *c, double *work, int lo)
{
    LN(vlane) L;
    size_t rs = (size_t)G->rows * GS_GW;
    L.rows = G->rows;
    L.mid = G->mid;
    L.e = G->mid > G->rows - 1 - G->mid ? G->mid : G->rows - 1 - G->mid;
    L.gp = G->gp + lo;
    L.gm = G->gm + lo;
    L.h = G->h + lo;
    L.c = c + lo;
    L.b0 = work + lo;
    L.d = work + rs + lo;
    L.up = work + 2 * rs + lo;
    L.lo = work + 3 * rs + lo;
    L.r = work + 4 * rs + lo;
    L.ci = work + 5 * rs + lo;
    L.a = L.a0 = L.tau = L.dmax = L.xd = L.xu = (VD){0};
    L.act = (VM){0};
    for (int l = 0; l < LW; l++) {
        L.a[l] = G->a[lo + l];
        L.a0[l] = G->a0[lo + l];
        L.tau[l] = G->tau[lo + l];
    }
    for (int s = 0; s < G->nsub; s++) {
        int it[LW] = {0}, live = 0;
        double prev[LW];
        for (int l = 0; l < LW; l++) {
            prev[l] = INFINITY;
            L.act[l] = G->col[lo + l] >= 0 ? -1 : 0;
            live += G->col[lo + l] >= 0;
        }
        LN(vinit)(&L);
        while (live > 0) {
            LN(viterate)(&L);
            for (int l = 0; l < LW; l++) {
                if (!L.act[l]) continue;
                double dm = L.dmax[l];
                if (!(dm == dm)) return GS_ENUMERIC;
                if (gs_newton_done(it[l], dm, prev[l])) {
                    L.act[l] = 0;
                    live--;
                    continue;
                }
                prev[l] = dm;
                if (++it[l] == 50) return GS_ECONV;
            }
        }
    }
    return GS_OK;
}

#undef ROW
#undef LINL
#undef VM
#undef VD
#undef LN
#undef LCAT
#undef LCAT2
