/*
 * test_drum_symmetry.c -- the n-fold symmetry of a regular n-gon's
 * time-periodic state (issue 16; docs/method.md s.14).
 *
 * The drum at t + 2 pi/n covers the same lab region as at t, so in the
 * periodic state the lab picture repeats with period T = 2 pi/n: the
 * material at a lab point is the same at t and t + T.  In the drum's frame
 * (where the field lives) that is the field at t rotated by 2 pi/n.  The
 * test compares, for every cell at t, the field at t + T at the drum point
 * that then sits at the cell's lab position:
 *  - square: the Cartesian grid maps onto itself under a quarter turn, so
 *    the image is a cell (gs_drum_locate of the lab point);
 *  - hexagon and triangle: it does not, so the field at t + T is
 *    interpolated bilinearly between the four full cells round the image
 *    point (the triangle's chord leaves the axis: the cells holding no
 *    material, NaN, are left out).
 * Each has a wrong map beside it (no rotation; the rotation the other way)
 * to show the comparison can tell a symmetric field from the pattern it
 * would be compared with if the rule were wrong (for the square the turn
 * the other way is the same symmetry composed with the central one).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "granseg.h"

/* Lambda = 1, Pe = 5, eps = 0.2 (a layer of 0.2 R0: resolved by a coarse
 * grid), the step count per rotation a multiple of 16 n so that t + T is
 * the end of a segregation block as t is. */
static gs_drum *make(int sides, int cells)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = 1;
    p.pe = 5;
    p.eps = 0.2;
    p.mean = 0.5;
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.shape.kind = GS_SHAPE_POLYGON;
    o.shape.sides = sides;
    o.shape.ratio = 1;
    o.cells = cells;
    /* the layer's grid refined with the drum cells (the default method's
     * layer grid is its own; fixed, it would set a floor on the hexagon's
     * comparison, whose interpolation between drum cells sees the layer
     * cells' steps) */
    o.columns = cells;
    o.levels = cells / 2;
    char msg[256];
    for (int k = 0; k < 400; k++, o.cfl *= 0.999) {
        gs_drum *d = NULL;
        if (gs_drum_new(&p, &o, &d, msg, sizeof msg) != GS_OK) {
            printf("gs_drum_new: %s\n", msg);
            return NULL;
        }
        if (gs_drum_steps_per_rotation(d) % ((long)o.seg_every * sides) == 0) return d;
        gs_drum_free(d);
    }
    return NULL;
}

/* Lab point of drum point (X, Y) at time t (the drum turned clockwise). */
static void to_lab(double t, double X, double Y, double *x, double *z)
{
    *x = cos(t) * X + sin(t) * Y;
    *z = -sin(t) * X + cos(t) * Y;
}

/* Bilinear interpolation at drum point (X, Y) between the centres of the
 * four grid cells round it; NAN when one is cut by the wall or merged. */
static double interp(gs_drum *d, double X, double Y)
{
    double h = gs_drum_spacing(d), t = gs_drum_time(d);
    const double *c = gs_drum_conc(d), *a = gs_drum_area(d);
    double u = (X + 1) / h - 0.5, v = (Y + 1) / h - 0.5; /* grid over [-1, 1]^2 */
    double i0 = floor(u), j0 = floor(v), fu = u - i0, fv = v - j0, s = 0;
    for (int q = 0; q < 4; q++) {
        double Xc = -1 + (i0 + (q & 1) + 0.5) * h, Yc = -1 + (j0 + (q >> 1) + 0.5) * h, x, z;
        to_lab(t, Xc, Yc, &x, &z);
        long j = gs_drum_locate(d, x, z);
        if (j < 0 || fabs(a[j] - h * h) > 1e-12 * h * h) return NAN;
        s += ((q & 1) ? fu : 1 - fu) * ((q >> 1) ? fv : 1 - fv) * c[j];
    }
    return s;
}

/* For a grid that maps onto itself under the turn by th (the square's,
 * since the cut cells are merged alike in its four quarters), the cell
 * whose centroid is cell i's turned by th, or -1 (none within 1e-9).  By
 * centroids, not by the cell holding the turned centroid: a merged cell's
 * centroid can lie outside it (the square's corner cells). */
static long *rotated_cells(const gs_drum *d, double th)
{
    size_t n = gs_drum_ncells(d);
    const double *xc = gs_drum_xc(d), *yc = gs_drum_yc(d);
    long *img = malloc(n * sizeof *img);
    for (size_t i = 0; i < n; i++) {
        double X = cos(th) * xc[i] - sin(th) * yc[i], Y = sin(th) * xc[i] + cos(th) * yc[i];
        img[i] = -1;
        for (size_t k = 0; k < n; k++)
            if (fabs(xc[k] - X) < 1e-9 && fabs(yc[k] - Y) < 1e-9) {
                img[i] = (long)k;
                break;
            }
    }
    return img;
}

typedef struct {
    double sym, wrong, unrot, dev, drift;
} sym_result;

/* Run to `rot` rotations (t0), keep the field, step on by T = 2 pi/n and
 * compare (area-weighted mean absolute differences over the cells whose
 * image is defined); dev is the field's mean |c - mean|, drift the change
 * over the following full rotation (how periodic the state is). */
static sym_result measure(int sides, int cells, int rot, int use_interp)
{
    sym_result r = {NAN, NAN, NAN, NAN, NAN};
    gs_drum *d = make(sides, cells);
    if (!d) return r;
    gs_drum_run_to(d, rot * GS_TWO_PI);
    size_t n = gs_drum_ncells(d);
    double t0 = gs_drum_time(d), th = GS_TWO_PI / sides;
    double *c0 = malloc(n * sizeof *c0);
    memcpy(c0, gs_drum_conc(d), n * sizeof *c0);
    const double *xc = gs_drum_xc(d), *yc = gs_drum_yc(d), *a = gs_drum_area(d);
    long *img = use_interp ? NULL : rotated_cells(d, th);
    gs_drum_run_to(d, t0 + th);
    const double *c = gs_drum_conc(d);
    double s[3] = {0, 0, 0}, w[3] = {0, 0, 0}, dev = 0, A = 0;
    for (size_t i = 0; i < n; i++) {
        if (isnan(c0[i])) continue; /* no material (the triangle's empty part) */
        dev += a[i] * fabs(c0[i] - 0.5);
        A += a[i];
        /* 0: the symmetry's image (the drum point now at the cell's lab
         * position at t0), 1: the rotation the other way, 2: none */
        for (int m = 0; m < 3; m++) {
            double ang = m == 0 ? th : m == 1 ? -th : 0, X, Y, v;
            X = cos(ang) * xc[i] - sin(ang) * yc[i];
            Y = sin(ang) * xc[i] + cos(ang) * yc[i];
            if (use_interp || m == 1) {
                v = interp(d, X, Y);
            } else {
                long j = m == 0 ? img[i] : (long)i;
                v = j < 0 ? NAN : c[j];
            }
            if (isnan(v)) continue;
            s[m] += a[i] * fabs(v - c0[i]);
            w[m] += a[i];
        }
    }
    /* how periodic: the change over the next full rotation */
    memcpy(c0, c, n * sizeof *c0);
    gs_drum_run_to(d, t0 + th + GS_TWO_PI);
    c = gs_drum_conc(d); /* the field now (the array is refreshed by the call) */
    double dr = 0;
    for (size_t i = 0; i < n; i++)
        if (!isnan(c0[i]) && !isnan(c[i])) dr += a[i] * fabs(c[i] - c0[i]);
    r.sym = s[0] / w[0];
    r.wrong = s[1] / w[1];
    r.unrot = s[2] / w[2];
    r.dev = dev / A;
    r.drift = dr / A;
    free(c0);
    free(img);
    gs_drum_free(d);
    return r;
}

static void report(const char *name, int cells, sym_result r)
{
    printf("%s, grid %d: symmetry %.2e, rotated the other way %.2e, unrotated %.2e; "
           "mean |c - 0.5| %.3f; change over one more rotation %.1e\n",
           name, cells, r.sym, r.wrong, r.unrot, r.dev, r.drift);
}

/* A polygon whose grid does not map onto itself under the turn (the
 * field interpolated): periodic after 12 rotations at grids 20 and 30, and
 * symmetric to under 0.04, the error shrinking with the grid, while the
 * wrong maps are off by more than 0.06. */
static void interp_case(const char *name, int sides, const char *turn)
{
    sym_result r20 = measure(sides, 20, 12, 1), r30 = measure(sides, 30, 12, 1);
    report(name, 20, r20);
    report(name, 30, r30);
    CHECK(r20.drift < 1e-3 && r30.drift < 1e-3,
          "%s: periodic after 12 rotations (changes %.1e, %.1e < 1e-3)", name, r20.drift, r30.drift);
    CHECK(r30.sym < r20.sym && r30.sym < 0.04 && r30.wrong > 0.06 && r30.unrot > 0.06,
          "%s: c(t + %s) = c(t) rotated by %s to %.2e at grid 20, %.2e at grid 30 (< 0.04, "
          "shrinking); the other way %.2e, unrotated %.2e (> 0.06)",
          name, turn, turn, r20.sym, r30.sym, r30.wrong, r30.unrot);
}

/* The step itself commutes with the quarter turn on the square's grid:
 * a rough field advanced over a quarter rotation from t = 0, and the same
 * field turned by pi/2 advanced from t = pi/2, end a quarter turn apart to
 * round-off (segregation and diffusion on; the segregation step's binning
 * and grouping choices are made so that round-off cannot flip them,
 * docs/method.md s.14).  Returns the largest difference. */
static double equivariance(int cells)
{
    gs_drum *a = make(4, cells), *b = make(4, cells);
    if (!a || !b) {
        gs_drum_free(a);
        gs_drum_free(b);
        return NAN;
    }
    size_t n = gs_drum_ncells(a);
    long q = gs_drum_steps_per_rotation(a) / 4;
    const double *xc = gs_drum_xc(a), *yc = gs_drum_yc(a);
    /* inv[i]: the cell whose centroid is cell i's turned back by pi/2 */
    long *inv = rotated_cells(a, -GS_TWO_PI / 4);
    double *c0 = malloc(n * sizeof *c0), *c1 = malloc(n * sizeof *c1), worst = 0;
    for (size_t i = 0; i < n; i++) c0[i] = 0.5 + 0.4 * sin(3 * xc[i] + 1) * cos(2 * yc[i] - 0.3);
    for (size_t i = 0; i < n; i++) c1[i] = inv[i] < 0 ? NAN : c0[inv[i]];
    gs_drum_restore(a, c0, n, 0);
    gs_drum_restore(b, c1, n, q);
    gs_drum_run_to(a, GS_TWO_PI / 4);
    gs_drum_run_to(b, GS_TWO_PI / 2);
    const double *ca = gs_drum_conc(a), *cb = gs_drum_conc(b);
    for (size_t i = 0; i < n; i++) {
        double dv = inv[i] < 0 ? INFINITY : fabs(cb[i] - ca[inv[i]]);
        if (!(dv <= worst)) worst = dv;
    }
    free(inv);
    free(c0);
    free(c1);
    gs_drum_free(a);
    gs_drum_free(b);
    return worst;
}

int main(void)
{
    double eq = equivariance(30);
    CHECK(eq < 1e-12,
          "square, grid 30: a quarter rotation of the step map commutes with the quarter turn "
          "(largest difference %.1e < 1e-12; the cut cells merged alike in all four quarters)",
          eq);
    /* square, grid 30, 12 rotations (measured: symmetry 1.35e-4, the
     * size of the drift, 1.1e-4, against mean |c - 0.5| = 0.217; no
     * rotation 6.8e-2; before the cut cells were merged alike in the four
     * quarters, 5.9e-3) */
    sym_result sq = measure(4, 30, 12, 0);
    report("square", 30, sq);
    CHECK(sq.drift < 1e-3, "square: periodic after 12 rotations (change over one more %.1e < 1e-3)",
          sq.drift);
    CHECK(sq.sym < 5 * sq.drift && sq.unrot > 0.04,
          "square: c(t + pi/2) = c(t) rotated by pi/2 to %.2e (< 5 times the drift, %.1e) while "
          "unrotated %.2e (> 0.04)",
          sq.sym, 5 * sq.drift, sq.unrot);
    /* hexagon, grids 20 and 30 (measured 3.8e-2 and 2.6e-2, and 1.7e-2 at
     * grid 40, not run here: first order in the spacing; 8.3e-3 and
     * 4.1e-3 with the layer-fitted method) */
    interp_case("hexagon", 6, "pi/3");
    /* the triangle, half full: its chord rises and falls over the period
     * 2 pi/3 (model.md s.14, the general case); the hexagon's bounds
     * (measured 1.3e-2 and 6.9e-3, first order in the spacing, against
     * 0.12 unrotated, session 13) */
    interp_case("triangle", 3, "2 pi/3");
    return CHECK_DONE();
}
