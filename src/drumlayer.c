/*
 * drumlayer.c -- the drum solver's layer-fitted method (gs_drum_opts.method
 * = 1; docs/method.md s.14).
 *
 * The flowing layer lives on its own grid, fitted to it in the lab frame,
 * and the bed on the drum-frame cells of drum.c, where it does not move:
 *  - the layer grid: nx columns uniform in xi = x / L(t) and nz levels
 *    uniform in eta = z / D(x, t), D the layer's depth (the lens, or the
 *    drum's depth below the chord at a corner).  Its nodes move with L(t)
 *    (and, seen from the drum, turn with the chord), its cells are the
 *    quadrilaterals of the nodes (straight sides), its top is the chord and
 *    its bottom the polygon of the bottom nodes.  Only the layer below the
 *    chord is stored: for a mirror drum (centrally symmetric, half full)
 *    its point image above the chord is the same material; any other drum
 *    is empty above its chord z = h(t), -xl < x < xr, and the columns are
 *    uniform over [-xl, xr].
 *  - advection on the layer grid by arbitrary Lagrangian-Eulerian finite
 *    volumes, in the drum frame: the volume through a face over a step is
 *    the time integral of psi_rel between its ends (Simpson's rule at the
 *    nodes' positions) less the area the face sweeps (the quadrilateral of
 *    its ends at the step's start and end).  The cells' sweeps add up to
 *    their change of area exactly, and the stream function telescopes, so
 *    a uniform field stays uniform.  psi_rel is zero on the layer's bottom
 *    (the volume balance) and, at the top, chained from face to face so that
 *    no volume crosses the chord.  MUSCL (superbee along the grid lines),
 *    Heun's method in time.
 *  - the exchange with the bed is the region each bottom face sweeps, cut by
 *    the drum-frame cells (two signed triangles per face, clipped to each
 *    grid square): where the bottom moves into the bed, the bed's material
 *    enters the layer; where it retreats, the layer's leaves into the bed.
 *    Each drum cell keeps the area and mass of its part outside the layer,
 *    and for a mirror drum the same exchange is made at its point image
 *    (the mirror cell).  The chord's ends slide along the wall: off the
 *    axis their faces' sweeps follow it round the vertices they pass
 *    (wall_path), so that the area under the chord is kept.
 *  - segregation and diffusion on the layer grid's columns, which are
 *    vertical in the lab: gs_segdiff_column with the cells' mean heights.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drum_internal.h"

struct xch {
    long sq;   /* grid square (its FV cell own[sq], its image own[nc - 1 - sq]) */
    int col;   /* the layer column whose bottom face swept it */
    double s;  /* signed area: > 0 layer -> bed, < 0 bed -> layer */
    double u;  /* where along the face (-1/2 .. 1/2, towards node i + 1) */
    double b;  /* the bed's concentration there (start of the step) */
    double v[2]; /* the layer's value given there, at Heun's two stages */
};

struct gs_dlayer {
    int nx, nz;
    size_t nn, ncell;
    double *xi;                       /* nx + 1 column edges in [-1, 1] */
    double *X0, *Y0, *Xm, *Ym, *X1, *Y1; /* node positions, drum frame */
    double *p0, *pm, *p1, *Psi;       /* psi_rel at the nodes, and its integral */
    double *V0, *V1;                  /* cell areas at the step's start and end */
    double *m, *c, *c1, *dm, *dm1;    /* mass, concentration, stage values */
    double *Fv, *Fh;                  /* volumes through the faces over a step */
    /* per FV cell: the bed's area and mass, summed with compensation (the
     * area is the cell's less the lens, updated by many small sweeps: plain
     * sums would leave the ratio of two round-off errors in a cell the lens
     * nearly covers, or, kept as a concentration, let the mass drift) */
    gs_ksum *bA, *bM;
    struct xch *x;
    long nxch, xcap;
    double *h, *cc, *c0, *work;       /* one column's scratch */
    double *csync;                    /* the composite field last handed out */
    double *state;                    /* gs_drum_state's buffer (NULL until asked) */
    long cache;                       /* the step whose start X0.. hold (-1: none) */
    int handed;                       /* d->c handed out (may have been written) */
    long synced;                      /* the step d->c is the field of (-1: none) */
};

#define NODE(ly, i, k) ((size_t)(i) * (size_t)((ly)->nz + 1) + (size_t)(k))
/* vertical faces (the left edge of column i), level faces (the lower edge of level k) */
#define FV(ly, i, k) ((size_t)(i) * (size_t)(ly)->nz + (size_t)(k))
#define FH(ly, i, k) ((size_t)(i) * (size_t)((ly)->nz + 1) + (size_t)(k))
#define CELL(ly, i, k) ((size_t)(i) * (size_t)(ly)->nz + (size_t)(k))

/* The bed's concentration in FV cell r (in [0, 1]; the mean where the lens
 * covers the cell but for round-off). */
static double bed_conc(const gs_drum *d, long r)
{
    double a = gs_ksum_value(&d->ly->bA[r]), m = gs_ksum_value(&d->ly->bM[r]);
    if (!(a > 0)) return d->p.mean;
    double v = m / a;
    return v < 0 ? 0 : v > 1 ? 1 : v;
}

/* ---- geometry ------------------------------------------------------------ */

static void nodes_at(const gs_drum *d, const struct gs_dlayer *ly, double t, double *X, double *Y,
                     double *ps)
{
    gframe f;
    gs__drum_frame(d, t, &f);
    int nx = ly->nx, nz = ly->nz;
    for (int i = 0; i <= nx; i++) {
        int end = i == 0 || i == nx;
        double x = i == 0 ? -f.xl : i == nx ? f.xr : 0.5 * (f.xr - f.xl) + f.L * ly->xi[i];
        gcol col;
        gs__drum_col(d, &f, x, &col);
        double D = end ? 0 : gs__drum_col_depth(&col);
        for (int k = 0; k <= nz; k++) {
            double z = f.h + ((double)k / nz - 1) * D;
            size_t q = NODE(ly, i, k);
            X[q] = x * f.ex + z * f.nx;
            Y[q] = x * f.ey + z * f.ny;
            /* zero on the bottom (the volume balance) and at the ends; the
             * top is chained in the step */
            ps[q] = (end || k == 0 || k == nz) ? 0 : gs__drum_col_psi(d, &f, &col, z);
        }
    }
}

static double area4(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                    double dy)
{
    return 0.5 * ((ax * by - bx * ay) + (bx * cy - cx * by) + (cx * dy - dx * cy) +
                  (dx * ay - ax * dy));
}

static void cell_areas(const struct gs_dlayer *ly, const double *X, const double *Y, double *V)
{
    for (int i = 0; i < ly->nx; i++)
        for (int k = 0; k < ly->nz; k++) {
            size_t a = NODE(ly, i, k), b = NODE(ly, i + 1, k), c = NODE(ly, i + 1, k + 1),
                   e = NODE(ly, i, k + 1);
            V[CELL(ly, i, k)] = area4(X[a], Y[a], X[b], Y[b], X[c], Y[c], X[e], Y[e]);
        }
}

/* X0, Y0, p0 and V0 hold the nodes, psi_rel and the cells' areas of the
 * current step whenever ly->cache is the step count (a step leaves them so
 * for the next one); made here otherwise. */
static void at_step(const gs_drum *d, struct gs_dlayer *ly)
{
    if (ly->cache == d->nsteps) return;
    nodes_at(d, ly, d->t, ly->X0, ly->Y0, ly->p0);
    cell_areas(ly, ly->X0, ly->Y0, ly->V0);
    ly->cache = d->nsteps;
}

/* The area the face from node a to node b sweeps to its right over the
 * step (positions 0 -> 1): the quadrilateral a0, a1, b1, b0. */
static double sweep(const struct gs_dlayer *ly, size_t a, size_t b)
{
    return area4(ly->X0[a], ly->Y0[a], ly->X1[a], ly->Y1[a], ly->X1[b], ly->Y1[b], ly->X0[b],
                 ly->Y0[b]);
}

/* Clip the convex polygon (ax, ay, n) to lo <= coordinate <= hi (the x
 * coordinate for axis 0, y for 1) into (bx, by); returns the new count. */
static int clip_slab(const double *ax, const double *ay, int n, int axis, double lo, double hi,
                     double *bx, double *by)
{
    double tx[16], ty[16];
    int m = 0;
    const double *u = axis ? ay : ax;
    for (int pass = 0; pass < 2; pass++) {
        const double *sx = pass ? tx : ax, *sy = pass ? ty : ay;
        double *dx = pass ? bx : tx, *dy = pass ? by : ty;
        int ns = pass ? m : n, nd = 0;
        if (pass) u = axis ? ty : tx;
        for (int i = 0; i < ns; i++) {
            int j = i + 1 == ns ? 0 : i + 1;
            /* inside: u >= lo on the first pass, u <= hi on the second */
            double si = pass ? u[i] - hi : lo - u[i], sj = pass ? u[j] - hi : lo - u[j];
            if (si <= 0 && nd < 15) {
                dx[nd] = sx[i];
                dy[nd++] = sy[i];
            }
            if (((si < 0 && sj > 0) || (si > 0 && sj < 0)) && nd < 15) {
                double f = si / (si - sj);
                dx[nd] = sx[i] + f * (sx[j] - sx[i]);
                dy[nd++] = sy[i] + f * (sy[j] - sy[i]);
            }
        }
        if (pass) return nd;
        m = nd;
    }
    return 0;
}

static double poly_area(const double *x, const double *y, int n)
{
    double A = 0;
    for (int i = 0; i < n; i++) {
        int j = i + 1 == n ? 0 : i + 1;
        A += x[i] * y[j] - x[j] * y[i];
    }
    return 0.5 * A;
}

/* For the convex polygon (px, py, n <= 8; either orientation), call
 * add(sq, signed overlap) for every grid square it meets: row by row, the
 * polygon cut to the row's slab, then to each square of the row it spans. */
typedef void (*overlap_fn)(void *ctx, long sq, double a, double cx, double cy);

static void overlaps(const gs_drum *d, const double *px, const double *py, int n, overlap_fn add,
                     void *ctx)
{
    double qx[8], qy[8], sa = poly_area(px, py, n);
    if (sa == 0) return;
    double sg = sa > 0 ? 1 : -1, yl = INFINITY, yr = -INFINITY;
    for (int i = 0; i < n; i++) {
        int q = sa > 0 ? i : n - 1 - i;
        qx[i] = px[q];
        qy[i] = py[q];
        yl = fmin(yl, py[i]);
        yr = fmax(yr, py[i]);
    }
    double h = d->hs, x0 = d->x0;
    long j0 = (long)floor((yl - x0) / h), j1 = (long)floor((yr - x0) / h);
    if (j0 < 0) j0 = 0;
    if (j1 > d->n - 1) j1 = d->n - 1;
    for (long j = j0; j <= j1; j++) {
        double rx[16], ry[16], cx[16], cy[16];
        int nr = clip_slab(qx, qy, n, 1, x0 + (double)j * h, x0 + (double)(j + 1) * h, rx, ry);
        if (nr < 3) continue;
        double xl = INFINITY, xr = -INFINITY;
        for (int v = 0; v < nr; v++) {
            xl = fmin(xl, rx[v]);
            xr = fmax(xr, rx[v]);
        }
        long i0 = (long)floor((xl - x0) / h), i1 = (long)floor((xr - x0) / h);
        if (i0 < 0) i0 = 0;
        if (i1 > d->n - 1) i1 = d->n - 1;
        for (long i = i0; i <= i1; i++) {
            long sq = j * d->n + i;
            if (d->own[sq] < 0) continue;
            int nq = clip_slab(rx, ry, nr, 0, x0 + (double)i * h, x0 + (double)(i + 1) * h, cx, cy);
            if (nq < 3) continue;
            double a = 0, mx = 0, my = 0;
            for (int v = 0; v < nq; v++) {
                int w = v + 1 == nq ? 0 : v + 1;
                double cr = cx[v] * cy[w] - cx[w] * cy[v];
                a += cr;
                mx += (cx[v] + cx[w]) * cr;
                my += (cy[v] + cy[w]) * cr;
            }
            if (a > 0) add(ctx, sq, sg * 0.5 * a, mx / (3 * a), my / (3 * a));
        }
    }
}

/* ---- construction ---------------------------------------------------------- */

static void add_area(void *ctx, long sq, double a, double cx, double cy)
{
    (void)cx;
    (void)cy;
    gs_drum *d = ctx;
    long nc = (long)d->n * d->n;
    gs_ksum_add(&d->ly->bA[d->own[sq]], -a);
    if (d->mirror) gs_ksum_add(&d->ly->bA[d->own[nc - 1 - sq]], -a);
}

struct massctx {
    gs_drum *d;
    double *acc, *area; /* mass, and (not a mirror drum) material area */
    double c;
};

static void add_mass(void *ctx, long sq, double a, double cx, double cy)
{
    (void)cx;
    (void)cy;
    struct massctx *m = ctx;
    long nc = (long)m->d->n * m->d->n;
    m->acc[m->d->own[sq]] += a * m->c;
    if (m->d->mirror) m->acc[m->d->own[nc - 1 - sq]] += a * m->c;
    else m->area[m->d->own[sq]] += a;
}

static void cell_poly(const struct gs_dlayer *ly, int i, int k, const double *X, const double *Y,
                      double *px, double *py)
{
    size_t q[4] = {NODE(ly, i, k), NODE(ly, i + 1, k), NODE(ly, i + 1, k + 1), NODE(ly, i, k + 1)};
    for (int v = 0; v < 4; v++) {
        px[v] = X[q[v]];
        py[v] = Y[q[v]];
    }
}

/* The bed's area in every drum cell: the cell less the lens (the layer's
 * cells at the nodes X0, Y0, and their image), or for a drum that is not a
 * mirror one the cell's part below the chord less the lens; the layer
 * cells' areas V0. */
static void bed_areas(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    cell_areas(ly, ly->X0, ly->Y0, ly->V0);
    if (d->mirror)
        for (long r = 0; r < d->nfv; r++) ly->bA[r] = (gs_ksum){d->area[r], 0};
    else {
        gframe f;
        gs__drum_frame(d, d->t, &f);
        for (long r = 0; r < d->nfv; r++) ly->bA[r] = (gs_ksum){0, 0};
        for (long sq = 0; sq < (long)d->n * d->n; sq++)
            if (d->own[sq] >= 0) gs_ksum_add(&ly->bA[d->own[sq]], gs__drum_square_below(d, &f, sq));
    }
    for (int i = 0; i < ly->nx; i++)
        for (int k = 0; k < ly->nz; k++) {
            double px[4], py[4];
            cell_poly(ly, i, k, ly->X0, ly->Y0, px, py);
            overlaps(d, px, py, 4, add_area, d);
        }
}

void gs__dl_free(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    if (!ly) return;
    double *arr[] = {ly->xi, ly->X0, ly->Y0, ly->Xm, ly->Ym, ly->X1, ly->Y1, ly->p0, ly->pm,
                     ly->p1, ly->Psi, ly->V0, ly->V1, ly->m, ly->c, ly->c1, ly->dm, ly->dm1,
                     ly->Fv, ly->Fh, ly->h, ly->cc, ly->c0, ly->work, ly->csync};
    for (size_t q = 0; q < sizeof arr / sizeof *arr; q++) free(arr[q]);
    free(ly->x);
    free(ly->state);
    free(ly->bA);
    free(ly->bM);
    free(ly);
    d->ly = NULL;
}

gs_status gs__dl_new(gs_drum *d)
{
    struct gs_dlayer *ly = calloc(1, sizeof *ly);
    if (!ly) return GS_ENOMEM;
    d->ly = ly;
    int nx = d->o.columns, nz = d->o.levels;
    ly->nx = nx;
    ly->nz = nz;
    ly->nn = (size_t)(nx + 1) * (size_t)(nz + 1);
    ly->ncell = (size_t)nx * (size_t)nz;
    size_t nn = ly->nn, ncell = ly->ncell, nfv = (size_t)d->nfv;
    ly->xi = malloc((size_t)(nx + 1) * sizeof(double));
    double **nodes[] = {&ly->X0, &ly->Y0, &ly->Xm, &ly->Ym, &ly->X1, &ly->Y1,
                        &ly->p0, &ly->pm, &ly->p1, &ly->Psi};
    for (size_t q = 0; q < sizeof nodes / sizeof *nodes; q++) *nodes[q] = calloc(nn, sizeof(double));
    double **cells[] = {&ly->V0, &ly->V1, &ly->m, &ly->c, &ly->c1, &ly->dm, &ly->dm1};
    for (size_t q = 0; q < sizeof cells / sizeof *cells; q++) *cells[q] = calloc(ncell, sizeof(double));
    ly->Fv = calloc((size_t)(nx + 1) * (size_t)nz, sizeof(double));
    ly->Fh = calloc((size_t)nx * (size_t)(nz + 1), sizeof(double));
    ly->bA = calloc(nfv, sizeof(gs_ksum));
    ly->bM = calloc(nfv, sizeof(gs_ksum));
    ly->csync = calloc(nfv, sizeof(double));
    ly->h = calloc((size_t)nz, sizeof(double));
    ly->cc = calloc((size_t)nz, sizeof(double));
    ly->c0 = calloc((size_t)nz, sizeof(double));
    ly->work = calloc(8 * (size_t)nz + 8, sizeof(double));
    int ok = ly->xi && ly->Fv && ly->Fh && ly->bA && ly->bM && ly->csync && ly->h && ly->cc &&
             ly->c0 && ly->work;
    for (size_t q = 0; q < sizeof nodes / sizeof *nodes; q++) ok = ok && *nodes[q];
    for (size_t q = 0; q < sizeof cells / sizeof *cells; q++) ok = ok && *cells[q];
    if (!ok) {
        gs__dl_free(d);
        return GS_ENOMEM;
    }
    for (int i = 0; i <= nx; i++) ly->xi[i] = -1 + 2.0 * i / nx;
    ly->xi[0] = -1;
    ly->xi[nx] = 1;
    /* the grid at t = 0; the bed's areas: each cell less the lens */
    nodes_at(d, ly, d->t, ly->X0, ly->Y0, ly->p0);
    ly->cache = d->nsteps;
    /* d->c (the mean everywhere) is the field now, exactly */
    memcpy(ly->csync, d->c, nfv * sizeof(double));
    ly->synced = d->nsteps;
    bed_areas(d);
    for (size_t r = 0; r < nfv; r++) ly->bM[r] = (gs_ksum){gs_ksum_value(&ly->bA[r]) * d->c[r], 0};
    for (size_t q = 0; q < ncell; q++) {
        ly->c[q] = d->p.mean;
        ly->m[q] = ly->V0[q] * d->p.mean;
    }
    return GS_OK;
}

/* ---- the composite field on the drum cells ----------------------------------- */

/* Where the caller has written the field handed out (gs_drum_conc), that
 * field becomes the state (gs__dl_import); then nothing is handed out until
 * the next gs_drum_conc.  Called before a step, a diagnostic and a sync. */
void gs__dl_absorb(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    if (!ly->handed) return;
    ly->handed = 0;
    if (memcmp(ly->csync, d->c, (size_t)d->nfv * sizeof(double)) == 0) return;
    gs__dl_import(d);
    memcpy(ly->csync, d->c, (size_t)d->nfv * sizeof(double));
    ly->synced = d->nsteps; /* what was written is the field now */
}

/* d->c: the field of the drum cells, each the mass of its bed part and of
 * the layer cells over it (and their image) over its area.  Made once per
 * step, when asked for. */
void gs__dl_sync(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    gs__dl_absorb(d);
    ly->handed = 1;
    if (ly->synced == d->nsteps) return;
    size_t nfv = (size_t)d->nfv;
    /* drum.c's scratch, unused by this method: mass, and the material's
     * area (a cell of a mirror drum is full: its area) */
    double *acc = d->dm, *mat = d->c1;
    for (size_t r = 0; r < nfv; r++) {
        acc[r] = gs_ksum_value(&ly->bM[r]);
        mat[r] = d->mirror ? d->area[r] : gs_ksum_value(&ly->bA[r]);
    }
    at_step(d, ly);
    const double *X = ly->X0, *Y = ly->Y0;
    struct massctx mc = {d, acc, mat, 0};
    for (int i = 0; i < ly->nx; i++)
        for (int k = 0; k < ly->nz; k++) {
            double px[4], py[4];
            cell_poly(ly, i, k, X, Y, px, py);
            mc.c = ly->c[CELL(ly, i, k)];
            overlaps(d, px, py, 4, add_mass, &mc);
        }
    for (size_t r = 0; r < nfv; r++) {
        /* a mirror drum's cell is full; another's holds its bed part and the
         * lens over it, none in the empty drum (NaN) */
        double v = mat[r] > 1e-9 * d->area[r] ? acc[r] / mat[r] : NAN;
        d->c[r] = v < 0 ? 0 : v > 1 ? 1 : v;
        ly->csync[r] = d->c[r];
    }
    ly->synced = d->nsteps;
}

/* The end columns, where the layer thins to nothing, are each one finite
 * volume (their levels hold one value): their cells would otherwise set
 * the time step (the bed enters the first one through a bottom far longer
 * than the cells are deep). */
static int merged(const struct gs_dlayer *ly, int i) { return i == 0 || i == ly->nx - 1; }

static void merge_ends(const struct gs_dlayer *ly, double *c, double *m, const double *V)
{
    for (int e = 0; e < 2; e++) {
        int i = e ? ly->nx - 1 : 0;
        double M = 0, A = 0;
        for (int k = 0; k < ly->nz; k++) {
            M += m[CELL(ly, i, k)];
            A += V[CELL(ly, i, k)];
        }
        double v = A > 0 ? M / A : 0;
        for (int k = 0; k < ly->nz; k++) {
            c[CELL(ly, i, k)] = v;
            m[CELL(ly, i, k)] = v * V[CELL(ly, i, k)];
        }
    }
}

struct impctx {
    const gs_drum *d;
    double sum, cov;
};

static void add_import(void *ctx, long sq, double a, double cx, double cy)
{
    (void)cx;
    (void)cy;
    struct impctx *m = ctx;
    double c = m->d->c[m->d->own[sq]];
    if (isnan(c)) return; /* a cell holding no material */
    m->sum += a * c;
    m->cov += a;
}

/* The field d->c (written by the caller, or restored) taken as the state:
 * the bed part of each drum cell takes its value, each layer cell the mean
 * of the drum cells it covers.  Only the material below the chord is read:
 * a cell whose centroid is above it takes its image's value, so that the
 * state is the point-symmetric one the method keeps. */
gs_status gs__dl_import(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    at_step(d, ly);
    bed_areas(d);
    gframe f;
    gs__drum_frame(d, d->t, &f);
    long nc = (long)d->n * d->n;
    for (long sq = 0; sq < nc; sq++) {
        long r = d->own[sq];
        if (r < 0) continue;
        long rm = d->own[nc - 1 - sq];
        double z = f.nx * d->xc[r] + f.ny * d->yc[r];
        double c = d->mirror && z > 0 ? d->c[rm] : d->c[r];
        ly->bM[r] = (gs_ksum){gs_ksum_value(&ly->bA[r]) * (isnan(c) ? d->p.mean : c), 0};
    }
    for (int i = 0; i < ly->nx; i++)
        for (int k = 0; k < ly->nz; k++) {
            double px[4], py[4];
            struct impctx m = {d, 0, 0};
            cell_poly(ly, i, k, ly->X0, ly->Y0, px, py);
            overlaps(d, px, py, 4, add_import, &m);
            size_t q = CELL(ly, i, k);
            double v = m.cov > 0 ? m.sum / m.cov : d->p.mean;
            ly->c[q] = v < 0 ? 0 : v > 1 ? 1 : v;
            ly->m[q] = ly->c[q] * ly->V0[q];
        }
    merge_ends(ly, ly->c, ly->m, ly->V0);
    ly->handed = 0;
    ly->synced = -1;
    return GS_OK;
}

/* ---- a step ------------------------------------------------------------------- */

/* The face value from the upwind cell u, the one beyond it and the
 * downwind one: drum.c's superbee (gs__drum_limited). */
static double face_value(const double *c, size_t u, size_t far, size_t dn)
{
    return gs__drum_limited(c[u], c[far], c[dn], 1);
}

/* the mass change of every layer cell for field c (the bed at the step's
 * start), into dm */
/* The layer's value leaving through the bottom of column i at u along its
 * face (-1/2 .. 1/2): the bottom cell's, with a slope along the bottom
 * limited as MC between its neighbours' (none in the merged end columns
 * and beside them), so that the bed is not given a staircase of the
 * columns' values; within the neighbours' range. */
static double bottom_value(const struct gs_dlayer *ly, const double *c, int i, double u)
{
    double ci = c[CELL(ly, i, 0)];
    if (i <= 1 || i >= ly->nx - 2) return ci;
    double dl = ci - c[CELL(ly, i - 1, 0)], dr = c[CELL(ly, i + 1, 0)] - ci;
    if (dl * dr <= 0) return ci;
    double m = fmin(fmin(2 * fabs(dl), 2 * fabs(dr)), 0.5 * fabs(dl + dr));
    return ci + (dl > 0 ? m : -m) * u;
}

static void layer_rhs(struct gs_dlayer *ly, const double *c, double *dm, int stage)
{
    int nx = ly->nx, nz = ly->nz;
    memset(dm, 0, ly->ncell * sizeof *dm);
    /* faces between columns i - 1 and i, level k: positive to the right */
    for (int i = 1; i < nx; i++)
        for (int k = 0; k < nz; k++) {
            double F = ly->Fv[FV(ly, i, k)];
            if (F == 0) continue;
            size_t l = CELL(ly, i - 1, k), r = CELL(ly, i, k);
            double val = F > 0 ? (i >= 2 ? face_value(c, l, CELL(ly, i - 2, k), r) : c[l])
                               : (i + 1 < nx ? face_value(c, r, CELL(ly, i + 1, k), l) : c[r]);
            double mf = F * val;
            dm[l] -= mf;
            dm[r] += mf;
        }
    /* faces between levels k - 1 and k of column i: positive upward */
    for (int i = 0; i < nx; i++)
        for (int k = 1; k < nz; k++) {
            double F = ly->Fh[FH(ly, i, k)];
            if (F == 0) continue;
            size_t lo = CELL(ly, i, k - 1), up = CELL(ly, i, k);
            double val = F > 0 ? (k >= 2 ? face_value(c, lo, CELL(ly, i, k - 2), up) : c[lo])
                               : (k + 1 < nz ? face_value(c, up, CELL(ly, i, k + 1), lo) : c[up]);
            double mf = F * val;
            dm[lo] -= mf;
            dm[up] += mf;
        }
    /* the bottom: the swept regions */
    for (long q = 0; q < ly->nxch; q++) {
        struct xch *e = &ly->x[q];
        size_t b = CELL(ly, e->col, 0);
        e->v[stage] = e->s > 0 ? bottom_value(ly, c, e->col, e->u) : 0;
        dm[b] -= e->s > 0 ? e->s * e->v[stage] : e->s * e->b;
    }
}

struct xctx {
    gs_drum *d;
    int col;
    long first;             /* this face's entries start here */
    double mx, my, tx, ty;  /* the face's middle, and its direction over its length^2 */
    int fail;
};

static void add_xch(void *ctx, long sq, double a, double cx, double cy)
{
    struct xctx *x = ctx;
    struct gs_dlayer *ly = x->d->ly;
    /* the piece's position along the face, from its centroid */
    double u = (cx - x->mx) * x->tx + (cy - x->my) * x->ty;
    for (long q = x->first; q < ly->nxch; q++)
        if (ly->x[q].sq == sq) {
            ly->x[q].s += a;
            ly->x[q].u += a * u; /* the first moment, divided out below */
            return;
        }
    if (ly->nxch == ly->xcap) {
        long cap = ly->xcap ? 2 * ly->xcap : 1024;
        void *p = realloc(ly->x, (size_t)cap * sizeof *ly->x);
        if (!p) {
            x->fail = 1;
            return;
        }
        ly->x = p;
        ly->xcap = cap;
    }
    struct xch *e = &ly->x[ly->nxch++];
    e->sq = sq;
    e->col = x->col;
    e->s = a;
    e->u = a * u;
    e->b = 0;
}

/* The path along the wall of a chord end moving from node position P0 to
 * P1 over a step, when it passes wall vertices (a drum that is not a
 * mirror one): the polygon P0, the vertices passed, P1 into (px, py), with
 * the order reversed if rev; its vertex count (0 when none is passed).
 * Swept regions of the faces at the ends follow this path, not the
 * straight P0 P1, so that the region under the chord keeps its area
 * (docs/method.md s.14). */
enum { PATHMAX = 64 }; /* vertices passed in a step: a few, even for a 4096-gon */
static int wall_path(const gs_drum *d, double x0, double y0, double x1, double y1, int rev,
                     double *px, double *py)
{
    int n = d->nv, k0 = gs__drum_edge(d, x0, y0), k1 = gs__drum_edge(d, x1, y1), m = 1;
    if (d->mirror || k0 == k1) return 0;
    double tx[PATHMAX + 2], ty[PATHMAX + 2];
    tx[0] = x0;
    ty[0] = y0;
    int fwd = (k1 - k0 + n) % n, bwd = (k0 - k1 + n) % n;
    if (fwd <= bwd)
        for (int k = 1; k <= fwd && m <= PATHMAX; k++) { /* vertices k0 + 1 .. k1 */
            int v = (k0 + k) % n;
            tx[m] = d->vx[v];
            ty[m++] = d->vy[v];
        }
    else
        for (int k = 0; k < bwd && m <= PATHMAX; k++) { /* vertices k0 .. k1 + 1 */
            int v = (k0 - k + n) % n;
            tx[m] = d->vx[v];
            ty[m++] = d->vy[v];
        }
    tx[m] = x1;
    ty[m++] = y1;
    for (int q = 0; q < m; q++) {
        px[q] = rev ? tx[m - 1 - q] : tx[q];
        py[q] = rev ? ty[m - 1 - q] : ty[q];
    }
    return m;
}

/* The volumes through the faces over [t0, t1] (Fv, Fh) and the bottom
 * faces' sweeps cut by the drum cells (x), X0.. holding the nodes at t0.
 * The nodes at t1 are those a restored run computes at its start (the same
 * t1, bit for bit). */
static gs_status fluxes(gs_drum *d, double t0, double t1)
{
    struct gs_dlayer *ly = d->ly;
    int nx = ly->nx, nz = ly->nz;
    double dt = t1 - t0;
    nodes_at(d, ly, t0 + 0.5 * dt, ly->Xm, ly->Ym, ly->pm);
    nodes_at(d, ly, t1, ly->X1, ly->Y1, ly->p1);
    for (size_t q = 0; q < ly->nn; q++)
        ly->Psi[q] = dt / 6 * (ly->p0[q] + 4 * ly->pm[q] + ly->p1[q]);
    /* the top, chained from the right end so that nothing crosses the chord:
     * the face from node (i + 1, nz) to (i, nz) carries Psi(i) - Psi(i + 1)
     * less its sweep, zero */
    ly->Psi[NODE(ly, nx, nz)] = 0;
    for (int i = nx - 1; i >= 1; i--)
        ly->Psi[NODE(ly, i, nz)] =
            ly->Psi[NODE(ly, i + 1, nz)] + sweep(ly, NODE(ly, i + 1, nz), NODE(ly, i, nz));
    {
        /* the right end's path along the wall (the left end's face closes
         * the chain and is not needed) */
        double px[PATHMAX + 2], py[PATHMAX + 2];
        size_t e = NODE(ly, nx, nz);
        int m = wall_path(d, ly->X0[e], ly->Y0[e], ly->X1[e], ly->Y1[e], 0, px, py);
        if (m)
            for (int i = nx - 1; i >= 1; i--) ly->Psi[NODE(ly, i, nz)] += poly_area(px, py, m);
    }
    cell_areas(ly, ly->X1, ly->Y1, ly->V1);
    for (int i = 1; i < nx; i++)
        for (int k = 0; k < nz; k++) {
            size_t a = NODE(ly, i, k), b = NODE(ly, i, k + 1);
            ly->Fv[FV(ly, i, k)] = ly->Psi[b] - ly->Psi[a] - sweep(ly, a, b);
        }
    for (int i = 0; i < nx; i++)
        for (int k = 1; k < nz; k++) {
            size_t a = NODE(ly, i + 1, k), b = NODE(ly, i, k);
            ly->Fh[FH(ly, i, k)] = ly->Psi[b] - ly->Psi[a] - sweep(ly, a, b);
        }
    /* the bottom faces' sweeps, cut by the drum cells */
    ly->nxch = 0;
    struct xctx xc = {d, 0, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < nx; i++) {
        size_t a = NODE(ly, i + 1, 0), b = NODE(ly, i, 0);
        xc.col = i;
        xc.first = ly->nxch;
        /* the face at mid-step: from node i (b) to node i + 1 (a) */
        double ax = 0.5 * (ly->X0[a] + ly->X1[a]), ay = 0.5 * (ly->Y0[a] + ly->Y1[a]);
        double bx = 0.5 * (ly->X0[b] + ly->X1[b]), by = 0.5 * (ly->Y0[b] + ly->Y1[b]);
        double l2 = (ax - bx) * (ax - bx) + (ay - by) * (ay - by);
        xc.mx = 0.5 * (ax + bx);
        xc.my = 0.5 * (ay + by);
        xc.tx = l2 > 0 ? (ax - bx) / l2 : 0;
        xc.ty = l2 > 0 ? (ay - by) / l2 : 0;
        double tx[3] = {ly->X0[a], ly->X1[a], ly->X1[b]}, ty[3] = {ly->Y0[a], ly->Y1[a], ly->Y1[b]};
        overlaps(d, tx, ty, 3, add_xch, &xc);
        double ux[3] = {ly->X0[a], ly->X1[b], ly->X0[b]}, uy[3] = {ly->Y0[a], ly->Y1[b], ly->Y0[b]};
        overlaps(d, ux, uy, 3, add_xch, &xc);
        /* an end's path along the wall: a's forward (the right end), b's
         * reversed (the left end), cut in triangles from its first point */
        double px[PATHMAX + 2], py[PATHMAX + 2];
        for (int e = 0; e < 2; e++) {
            int m = 0;
            if (e == 0 && i == nx - 1)
                m = wall_path(d, ly->X0[a], ly->Y0[a], ly->X1[a], ly->Y1[a], 0, px, py);
            if (e == 1 && i == 0)
                m = wall_path(d, ly->X0[b], ly->Y0[b], ly->X1[b], ly->Y1[b], 1, px, py);
            for (int q = 1; q + 1 < m; q++) {
                double fx[3] = {px[0], px[q], px[q + 1]}, fy[3] = {py[0], py[q], py[q + 1]};
                overlaps(d, fx, fy, 3, add_xch, &xc);
            }
        }
        if (xc.fail) return GS_ENOMEM;
        for (long q = xc.first; q < ly->nxch; q++) {
            struct xch *e = &ly->x[q];
            double u = e->s != 0 ? e->u / e->s : 0;
            e->u = u < -0.5 ? -0.5 : u > 0.5 ? 0.5 : u;
        }
    }
    return GS_OK;
}

static gs_status advect(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    double dt = d->dt, t0 = (double)d->nsteps * dt;
    at_step(d, ly);
    /* the end of the step from its count, as drum.c's t */
    gs_status st = fluxes(d, t0, (double)(d->nsteps + 1) * dt);
    if (st != GS_OK) return st;
    for (long q = 0; q < ly->nxch; q++) {
        struct xch *e = &ly->x[q];
        long r = d->own[e->sq];
        e->b = bed_conc(d, r);
    }
    /* Heun's method: the first stage's values c1, then the mean of the two
     * stages' changes */
    layer_rhs(ly, ly->c, ly->dm, 0);
    for (size_t q = 0; q < ly->ncell; q++) {
        ly->dm1[q] = ly->m[q] + ly->dm[q];
        ly->c1[q] = ly->dm1[q] / ly->V1[q];
    }
    merge_ends(ly, ly->c1, ly->dm1, ly->V1);
    layer_rhs(ly, ly->c1, ly->dm1, 1);
    /* the bed: what the layer took and gave (at the mean of the two
     * stages' values), at the cell and at its image */
    long nc = (long)d->n * d->n;
    for (long q = 0; q < ly->nxch; q++) {
        const struct xch *e = &ly->x[q];
        double mass = e->s * (e->s > 0 ? 0.5 * (e->v[0] + e->v[1]) : e->b);
        long rr[2] = {d->own[e->sq], d->own[nc - 1 - e->sq]};
        for (int u = 0; u < (d->mirror ? 2 : 1); u++) {
            gs_ksum_add(&ly->bA[rr[u]], e->s);
            gs_ksum_add(&ly->bM[rr[u]], mass);
        }
    }
    for (size_t q = 0; q < ly->ncell; q++) {
        ly->m[q] += 0.5 * (ly->dm[q] + ly->dm1[q]);
        ly->c[q] = ly->m[q] / ly->V1[q];
    }
    merge_ends(ly, ly->c, ly->m, ly->V1);
    /* swap the node buffers: the step's end is the next one's start */
    double *tX = ly->X0, *tY = ly->Y0, *tp = ly->p0;
    ly->X0 = ly->X1;
    ly->Y0 = ly->Y1;
    ly->p0 = ly->p1;
    ly->X1 = tX;
    ly->Y1 = tY;
    ly->p1 = tp;
    ly->cache = d->nsteps + 1;
    memcpy(ly->V0, ly->V1, ly->ncell * sizeof(double)); /* the current areas */
    return GS_OK;
}

/* ---- segregation and diffusion on the layer's columns ----------------------- */

static gs_status segregate(gs_drum *d, double tseg)
{
    struct gs_dlayer *ly = d->ly;
    int nx = ly->nx, nz = ly->nz;
    at_step(d, ly);
    gframe f;
    gs__drum_frame(d, d->t, &f);
    /* the layer's scale eps lref (the reference circle's, 1 half full) */
    double e0 = d->p.eps * d->lref, seg = d->p.lambda * e0, dif = e0 * e0 / d->p.pe;
    for (int i = 0; i < nx; i++) {
        if (merged(ly, i)) continue;
        double w = f.L * (ly->xi[i + 1] - ly->xi[i]);
        for (int k = 0; k < nz; k++) {
            size_t q = CELL(ly, i, k);
            ly->h[k] = ly->V0[q] / w;
            ly->cc[k] = ly->c0[k] = ly->c[q];
        }
        gs_status st = gs__drum_column(nz, ly->h, seg, dif, tseg, d->p.max_substeps, ly->cc,
                                       ly->c0, ly->work);
        if (st != GS_OK) return st;
        for (int k = 0; k < nz; k++) {
            size_t q = CELL(ly, i, k);
            ly->c[q] = ly->cc[k];
            ly->m[q] = ly->cc[k] * ly->V0[q];
        }
    }
    return GS_OK;
}

gs_status gs__dl_step(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    gs__dl_absorb(d);
    int K = d->o.seg_every;
    gs_status st = GS_OK;
    if (d->nsteps % K == 0) st = segregate(d, 0.5 * K * d->dt);
    if (st == GS_OK) st = advect(d);
    if (st != GS_OK) return st;
    d->nsteps++;
    d->t = (double)d->nsteps * d->dt;
    if (d->nsteps % K == 0) st = segregate(d, 0.5 * K * d->dt);
    for (size_t q = 0; q < ly->ncell && st == GS_OK; q++) {
        double v = ly->c[q];
        if (!(v >= -1e-9 && v <= 1 + 1e-9)) st = GS_ENUMERIC;
    }
    return st;
}

static double layer_mass(const gs_drum *d)
{
    const struct gs_dlayer *ly = d->ly;
    gs_ksum m = {0, 0};
    for (long r = 0; r < d->nfv; r++) gs_ksum_add(&m, gs_ksum_value(&ly->bM[r]));
    for (size_t q = 0; q < ly->ncell; q++) gs_ksum_add(&m, (d->mirror ? 2 : 1) * ly->m[q]);
    return gs_ksum_value(&m);
}

double gs__dl_mass(const gs_drum *d) { return layer_mass(d); }

void gs__dl_diag(const gs_drum *d, gs_diag *out)
{
    const struct gs_dlayer *ly = d->ly;
    double cb = d->p.mean, lo = INFINITY, hi = -INFINITY;
    gs_ksum a = {0, 0}, v = {0, 0};
    for (long r = 0; r < d->nfv; r++) {
        /* the bed's part of a cell the lens covers but for round-off (1e-14
         * of it, whose value is the ratio of two round-off errors) holds no
         * mass that counts: leave it out (measured against a full square,
         * not the cell: a sliver of a drum's corner may be a cell) */
        double ar = gs_ksum_value(&ly->bA[r]);
        if (!(ar > 1e-10 * d->area[r] && ar > 1e-10 * d->hs * d->hs)) continue;
        double cr = bed_conc(d, r);
        gs_ksum_add(&a, ar);
        gs_ksum_add(&v, ar * (cr - cb) * (cr - cb));
        if (cr < lo) lo = cr;
        if (cr > hi) hi = cr;
    }
    for (size_t q = 0; q < ly->ncell; q++) {
        double cq = ly->c[q], aq = (d->mirror ? 2 : 1) * ly->V0[q];
        gs_ksum_add(&a, aq);
        gs_ksum_add(&v, aq * (cq - cb) * (cq - cb));
        if (cq < lo) lo = cq;
        if (cq > hi) hi = cq;
    }
    out->t = d->t;
    out->id = gs_ksum_value(&v) / (gs_ksum_value(&a) * cb * (1 - cb));
    out->mass_rel_err = (layer_mass(d) - d->mass0) / d->mass0;
    out->c_min = lo;
    out->c_max = hi;
}

/* The largest rate at which a layer cell's volume leaves it, over a period
 * sampled at 256 times: the time step is the Courant number over it. */
double gs__dl_max_rate(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    int nx = ly->nx, nz = ly->nz;
    double h = 1e-6, rmax = 0;
    for (int s = 0; s < 256; s++) {
        double t = 2 * M_PI * s / 256;
        nodes_at(d, ly, t, ly->X0, ly->Y0, ly->p0);
        if (fluxes(d, t, t + h) != GS_OK) return INFINITY;
        cell_areas(ly, ly->X0, ly->Y0, ly->V0);
        memset(ly->dm, 0, ly->ncell * sizeof(double));
        for (int i = 1; i < nx; i++)
            for (int k = 0; k < nz; k++) {
                double F = ly->Fv[FV(ly, i, k)];
                ly->dm[F > 0 ? CELL(ly, i - 1, k) : CELL(ly, i, k)] += fabs(F);
            }
        for (int i = 0; i < nx; i++)
            for (int k = 1; k < nz && !merged(ly, i); k++) {
                double F = ly->Fh[FH(ly, i, k)];
                ly->dm[F > 0 ? CELL(ly, i, k - 1) : CELL(ly, i, k)] += fabs(F);
            }
        for (long q = 0; q < ly->nxch; q++)
            if (ly->x[q].s > 0) ly->dm[CELL(ly, ly->x[q].col, 0)] += ly->x[q].s;
        for (int e = 0; e < 2; e++) { /* a merged column: one cell */
            int i = e ? nx - 1 : 0;
            double out = 0, A = 0;
            for (int k = 0; k < nz; k++) {
                out += ly->dm[CELL(ly, i, k)];
                A += ly->V0[CELL(ly, i, k)];
            }
            for (int k = 0; k < nz; k++) {
                ly->dm[CELL(ly, i, k)] = out;
                ly->V0[CELL(ly, i, k)] = A;
            }
        }
        for (size_t q = 0; q < ly->ncell; q++)
            if (ly->V0[q] > 0) {
                rmax = fmax(rmax, ly->dm[q] / (h * ly->V0[q]));
            }
    }
    ly->nxch = 0;
    ly->cache = -1;
    return rmax;
}

/* ---- the raw state (checkpoints) ---------------------------------------------- */

/* The layer cells' masses and concentrations (both: a step reads both, and
 * the second is not the first over the area to the last bit), then per drum
 * cell the bed's area and mass as their compensated pairs: what a step
 * reads, so that a run restored from it goes on bit for bit. */
size_t gs__dl_state_size(const gs_drum *d) { return 2 * d->ly->ncell + 4 * (size_t)d->nfv; }

const double *gs__dl_state(gs_drum *d)
{
    struct gs_dlayer *ly = d->ly;
    if (!ly->state && !(ly->state = malloc(gs__dl_state_size(d) * sizeof(double)))) return NULL;
    double *v = ly->state;
    memcpy(v, ly->m, ly->ncell * sizeof(double));
    memcpy(v + ly->ncell, ly->c, ly->ncell * sizeof(double));
    v += 2 * ly->ncell;
    for (long r = 0; r < d->nfv; r++, v += 4) {
        v[0] = ly->bA[r].s;
        v[1] = ly->bA[r].c;
        v[2] = ly->bM[r].s;
        v[3] = ly->bM[r].c;
    }
    return ly->state;
}

/* The inverse, after d->nsteps and d->t are set; GS_EINVAL (nothing
 * changed) unless every value is finite, every layer cell's concentration
 * and every bed part's within [0, 1] (to 1e-9) and every bed area within
 * its cell's. */
gs_status gs__dl_set_state(gs_drum *d, const double *v)
{
    struct gs_dlayer *ly = d->ly;
    ly->cache = -1; /* the step count was just set: its nodes anew */
    at_step(d, ly);
    for (size_t q = 0; q < ly->ncell; q++) {
        double c = v[q] / ly->V0[q], cq = v[ly->ncell + q];
        if (!isfinite(v[q]) || !(c >= -1e-9 && c <= 1 + 1e-9) || !(fabs(cq - c) <= 1e-9)) {
            ly->cache = -1;
            return GS_EINVAL;
        }
    }
    const double *b = v + 2 * ly->ncell;
    for (long r = 0; r < d->nfv; r++) {
        const double *e = b + 4 * r;
        double a = e[0] + e[1], m = e[2] + e[3], tol = 1e-9 * d->area[r];
        if (!isfinite(a) || !isfinite(m) || a > d->area[r] + tol || a < -tol || m < -tol ||
            m > a + tol) {
            ly->cache = -1;
            return GS_EINVAL;
        }
    }
    memcpy(ly->m, v, ly->ncell * sizeof(double));
    memcpy(ly->c, v + ly->ncell, ly->ncell * sizeof(double));
    for (long r = 0; r < d->nfv; r++) {
        const double *e = b + 4 * r;
        ly->bA[r] = (gs_ksum){e[0], e[1]};
        ly->bM[r] = (gs_ksum){e[2], e[3]};
    }
    ly->handed = 0;
    ly->synced = -1;
    return GS_OK;
}
