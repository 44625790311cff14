/*
 * test_polygon.c -- gs_sim_cell_polygon: the exact cell shapes.
 *   - the polygons' areas (shoelace) sum to the filled area pi fill and each
 *     matches gs_sim_area, for fills 0.5, 0.3, 0.7 (rings) and a focused
 *     grid; the error falls as nseg^-2 (chords of curved edges);
 *   - they tile the domain: random points lie in the polygon of the cell
 *     gs_sim_locate names (up to the chords' sagitta);
 *   - bad arguments are refused (GS_EINVAL) and a short buffer reports the
 *     count needed.
 *
 * Tolerance (measured, and explained by the sampling).  A curved edge cut
 * into chords of parameter step h loses about h^2 / 12 of the area between
 * it and its chord; for most cells that is far below 1e-4, but a cell whose
 * only curved edge is its whole extent -- the wedges where a column edge
 * meets the layer bottom, the bed cells cut by the layer at the wall -- is
 * similar to the sagitta region itself and misses a fixed share of its area:
 * 1 / (4 nseg^2) for the wedges, about 0.5 / nseg^2 at the wall, measured as
 * converging at nseg^-2.  The cut bed cells at the wall also carry the
 * grid's own quadrature error there (about 1e-4 of their area, from the
 * nseg^-2 extrapolation), so each cell must match gs_sim_area to
 * 0.6 / nseg^2 + 2e-4 (relative) -- or, for the few slivers under 1% of
 * the mean cell area (wedges of a non-monotone bed time above half full,
 * 2 / nseg^2 measured), to 1e-4 of the mean cell area (absolute) -- and
 * the worst error must fall by about 4
 * from nseg 8 to 16.  Errors of neighbours cancel in the sum (a chord that
 * is convex on one side is concave on the other), so the total is held to
 * 1e-5 of pi fill at nseg = 8 (measured 5e-7 .. 3e-6, printed).
 */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "granseg.h"

static double shoelace(const double *x, const double *z, size_t n)
{
    double a = 0;
    for (size_t i = 0; i < n; i++) {
        size_t k = (i + 1) % n;
        a += x[i] * z[k] - x[k] * z[i];
    }
    return 0.5 * a;
}

static int inside(const double *x, const double *z, size_t n, double px, double pz)
{
    int in = 0;
    for (size_t i = 0, j = n - 1; i < n; j = i++)
        if ((z[i] > pz) != (z[j] > pz) &&
            px < (x[j] - x[i]) * (pz - z[i]) / (z[j] - z[i]) + x[i])
            in = !in;
    return in;
}

/* distance from (px, pz) to the polygon's boundary */
static double edge_dist(const double *x, const double *z, size_t n, double px, double pz)
{
    double best = 1e300;
    for (size_t i = 0; i < n; i++) {
        size_t k = (i + 1) % n;
        double ex = x[k] - x[i], ez = z[k] - z[i], l2 = ex * ex + ez * ez;
        double t = l2 > 0 ? ((px - x[i]) * ex + (pz - z[i]) * ez) / l2 : 0;
        if (t < 0) t = 0;
        if (t > 1) t = 1;
        double d = hypot(px - x[i] - t * ex, pz - z[i] - t * ez);
        if (d < best) best = d;
    }
    return best;
}

/* areas at nseg: the largest relative cell error and the total's */
static void area_errors(const gs_sim *s, int nseg, double *cell_err, double *tot,
                        size_t *maxv)
{
    size_t n = gs_sim_ncells(s), cap = GS_CELL_POLYGON_MAX(nseg), nv;
    const double *area = gs_sim_area(s);
    double mean = 0;
    for (size_t i = 0; i < n; i++) mean += area[i] / (double)n;
    double *x = malloc(cap * sizeof *x), *z = malloc(cap * sizeof *z);
    *cell_err = 0;
    *tot = 0;
    *maxv = 0;
    for (size_t i = 0; i < n; i++) {
        if (gs_sim_cell_polygon(s, i, nseg, x, z, cap, &nv) != GS_OK) {
            *cell_err = 1e300;
            break;
        }
        double a = shoelace(x, z, nv), e = fabs(a - area[i]) / area[i];
        if (area[i] < 0.01 * mean && fabs(a - area[i]) < 1e-4 * mean) e = 0; /* sliver */
        if (a < 0) e = 1e300; /* must be counter-clockwise */
        if (e > *cell_err) *cell_err = e;
        if (nv > *maxv) *maxv = nv;
        *tot += a;
    }
    free(x);
    free(z);
}

static void tiling(const gs_sim *s, double fill, const char *name)
{
    size_t cap = GS_CELL_POLYGON_MAX(8), nv;
    double x[GS_CELL_POLYGON_MAX(8)], z[GS_CELL_POLYGON_MAX(8)];
    double d, L, A;
    gs_fill_chord(fill, &d, &L, &A);
    srand(7);
    int tried = 0, miss = 0, far = 0;
    double worst = 0;
    while (tried < 20000) {
        double px = 2.0 * rand() / RAND_MAX - 1, pz = d - 1 + (1.0 - d) * rand() / RAND_MAX;
        long c = gs_sim_locate(s, px, pz);
        if (c < 0) continue;
        tried++;
        gs_sim_cell_polygon(s, (size_t)c, 8, x, z, cap, &nv);
        if (inside(x, z, nv, px, pz)) continue;
        miss++;
        double e = edge_dist(x, z, nv, px, pz);
        if (e > worst) worst = e;
        if (e > 1e-4) far++;
    }
    CHECK(far == 0, "%s: %d random points, %d outside the polygon of their cell, "
          "all within %.1e of its edge (chord sagitta; limit 1e-4)", name, tried, miss, worst);
}

static void case_check(const char *name, double fill, int focus)
{
    gs_params p;
    gs_params_default(&p);
    p.fill = fill;
    if (focus) {
        p.focus_cells = 20;
        p.focus_x = 0.6;
        p.focus_width = 0.05;
    }
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) {
        CHECK(0, "%s: gs_sim_new", name);
        return;
    }
    double d, L, A;
    gs_fill_chord(fill, &d, &L, &A);
    double e8, t8, e16, t16;
    size_t v8, v16;
    area_errors(s, 8, &e8, &t8, &v8);
    area_errors(s, 16, &e16, &t16, &v16);
    double lim8 = 0.6 / 64 + 2e-4;
    CHECK(e8 < lim8 && fabs(t8 - A) / A < 1e-5,
          "%s: %zu cells, nseg 8: worst cell area error %.2e (limit %.1e), total %.15f "
          "vs pi fill %.15f (rel %.1e, limit 1e-5), up to %zu vertices",
          name, gs_sim_ncells(s), e8, lim8, t8, A, fabs(t8 - A) / A, v8);
    CHECK(e16 < 0.35 * e8, "%s: nseg 16: worst cell error %.2e, %.2f of nseg 8's (nseg^-2: 0.25)",
          name, e16, e16 / e8);
    tiling(s, fill, name);
    gs_sim_free(s);
}

int main(void)
{
    case_check("fill 0.5", 0.5, 0);
    case_check("fill 0.5 focused", 0.5, 1);
    case_check("fill 0.3", 0.3, 0);
    case_check("fill 0.7", 0.7, 0);

    gs_params p;
    gs_params_default(&p);
    p.cells = 10;
    p.columns = 16;
    gs_sim *s;
    gs_sim_new(&p, &s);
    double x[8], z[8];
    size_t nv = 99, n = gs_sim_ncells(s);
    CHECK(gs_sim_cell_polygon(s, n, 4, x, z, 8, &nv) == GS_EINVAL && nv == 0,
          "cell %zu of %zu refused", n, n);
    CHECK(gs_sim_cell_polygon(s, 0, 0, x, z, 8, &nv) == GS_EINVAL &&
          gs_sim_cell_polygon(s, 0, 65, x, z, 8, &nv) == GS_EINVAL, "nseg 0 and 65 refused");
    CHECK(gs_sim_cell_polygon(s, n - 1, 8, x, z, 2, &nv) == GS_EINVAL && nv > 2,
          "a 2-vertex buffer refused, %zu vertices needed", nv);
    CHECK(gs_sim_cell_polygon(NULL, 0, 8, x, z, 8, &nv) == GS_EINVAL, "NULL sim refused");
    gs_sim_free(s);
    return CHECK_DONE();
}
