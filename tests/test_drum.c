/*
 * test_drum.c -- non-circular drums (src/drum.c; docs/model.md s.14,
 * docs/method.md s.14): the exact kinematics first (chord length,
 * incompressibility, continuity of the normal velocity across the moving
 * layer bottom, the volume balance through vertical lines), then the
 * discrete solver's conservation properties and its approach to the
 * circular solver as the polygon's sides and the grid grow.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "drum_make.h"
#include "granseg.h"

/* the method make() builds: the default (1, the layer-fitted grid), or 0
 * (the drum-frame grid) for the conservation tests' second pass */
static int g_method = 1;

static gs_drum *make(int kind, int sides, double ratio, int cells, double lambda, double mean)
{
    /* the drum-frame method with its 64 segregation bins, as measured */
    return drum_make(kind, sides, ratio, cells, g_method, g_method == 0 ? 64 : 0, 0, lambda, mean);
}

/* The square of circumradius 1: L(t) = (1/sqrt 2) / max(|cos t|, |sin t|). */
static void test_chord(void)
{
    gs_drum *sq = make(GS_SHAPE_POLYGON, 4, 1, 16, 1, 0.5);
    gs_drum *el = make(GS_SHAPE_ELLIPSE, 0, 2, 16, 1, 0.5);
    double es = 0, ee = 0;
    for (int k = 0; k < 97; k++) {
        double t = 0.0713 * k;
        double Ls = sqrt(0.5) / fmax(fabs(cos(t)), fabs(sin(t)));
        es = fmax(es, fabs(gs_drum_half_chord(sq, t) - Ls));
        /* ellipse semi-axes 1, 1/2 (the inscribed 1024-gon: error ~ 1e-5) */
        double Le = 1 / sqrt(cos(t) * cos(t) + 4 * sin(t) * sin(t));
        ee = fmax(ee, fabs(gs_drum_half_chord(el, t) - Le) / Le);
    }
    CHECK(es < 1e-14, "square chord half-length L(t) exact: max error %.2e", es);
    CHECK(ee < 3e-5, "ellipse (B = 2) L(t) of the 1024-gon within 3e-5 of the ellipse's: %.2e", ee);
    double A = gs_drum_area_total(sq);
    CHECK(fabs(A - 2) < 1e-14, "square area 2 (circumradius 1): %.15f", A);
    gs_drum_free(sq);
    gs_drum_free(el);
}

/* Layer points: incompressible, and the relative normal velocity continuous
 * across the moving layer bottom z = -delta(x, t). */
static void test_kinematics(void)
{
    gs_drum *sq = make(GS_SHAPE_POLYGON, 4, 1, 16, 1, 0.5);
    double div = 0, jump = 0, scale = 0;
    const double h = 1e-5;
    for (int k = 0; k < 13; k++) {
        double t = 0.37 * k + 0.05;
        double L = gs_drum_half_chord(sq, t);
        for (int q = 1; q < 10; q++) {
            double x = L * (-0.8 + 0.16 * q);
            double del = gs_drum_layer_depth(sq, t, x);
            for (int m = 1; m < 4; m++) {
                double z = -del * m / 4.0, u1, w1, u2, w2, u3, w3, u4, w4;
                gs_drum_velocity(sq, t, x + h, z, &u1, &w1);
                gs_drum_velocity(sq, t, x - h, z, &u2, &w2);
                gs_drum_velocity(sq, t, x, z + h, &u3, &w3);
                gs_drum_velocity(sq, t, x, z - h, &u4, &w4);
                div = fmax(div, fabs((u1 - u2 + w3 - w4) / (2 * h)));
                scale = fmax(scale, fabs((u1 - u2) / (2 * h)));
            }
            /* F = z + delta(x, t); the flux through F = 0 relative to it is
             * dF/dt + u dF/dx + w dF/dz, from each side */
            double dt_ = (gs_drum_layer_depth(sq, t + h, x) - gs_drum_layer_depth(sq, t - h, x)) / (2 * h);
            double dx_ = (gs_drum_layer_depth(sq, t, x + h) - gs_drum_layer_depth(sq, t, x - h)) / (2 * h);
            double ul, wl, ub, wb;
            gs_drum_velocity(sq, t, x, -del + 1e-9, &ul, &wl);
            gs_drum_velocity(sq, t, x, -del - 1e-9, &ub, &wb);
            jump = fmax(jump, fabs((dt_ + ul * dx_ + wl) - (dt_ + ub * dx_ + wb)));
        }
    }
    CHECK(div < 1e-5 * scale, "layer velocity divergence-free: max |div| %.2e (|du/dx| up to %.2f)", div,
          scale);
    CHECK(jump < 1e-6, "normal velocity relative to the layer bottom continuous: max jump %.2e", jump);
    gs_drum_free(sq);
}

/* Area of the square (circumradius 1) at angle t right of x, below z = 0:
 * the polygon clipped by two half planes. */
static double area_right(double t, double x0)
{
    double px[16], pz[16];
    for (int k = 0; k < 4; k++) {
        double th = GS_PI / 4 + k * GS_PI / 2 - t; /* clockwise by t */
        px[k] = cos(th);
        pz[k] = sin(th);
    }
    int n = drum_clip(px, pz, 4, 0, 1, 0);
    n = drum_clip(px, pz, n, -1, 0, -x0);
    double A = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        A += px[i] * pz[j] - px[j] * pz[i];
    }
    return A / 2;
}

/* The volume balance: the flux through the vertical line x (wall to
 * surface) is the rate at which the area beyond it changes, zero for the
 * circle. */
static double line_flux(const gs_drum *d, double t, double x, double b)
{
    /* Gauss-Legendre on [-b, -delta] and [-delta, 0] (u is linear in each) */
    double del = gs_drum_layer_depth(d, t, x), q = 0;
    double lo[2] = {-b, -del}, hi[2] = {-del, 0};
    const double g = 0.5773502691896258;
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 2; k++) {
            double z = 0.5 * (lo[s] + hi[s]) + (k ? g : -g) * 0.5 * (hi[s] - lo[s]), u, w;
            gs_drum_velocity(d, t, x, z, &u, &w);
            q += 0.5 * (hi[s] - lo[s]) * u;
        }
    return q;
}

static void test_volume_balance(void)
{
    gs_drum *sq = make(GS_SHAPE_POLYGON, 4, 1, 16, 1, 0.5);
    gs_drum *ci = make(GS_SHAPE_CIRCLE, 0, 1, 16, 1, 0.5);
    double err = 0, mag = 0, cerr = 0;
    for (int k = 0; k < 11; k++) {
        double t = 0.3 + 0.41 * k;
        double L = gs_drum_half_chord(sq, t);
        for (int q = 1; q < 8; q++) {
            double x = L * (-0.9 + 0.225 * q);
            /* the depth of the square below the chord at x: bisection on
             * the area's derivative would do; here from the clipped area */
            double hh = 1e-6;
            double b = (area_right(t, x - hh) - area_right(t, x + hh)) / (2 * hh);
            double dA = (area_right(t + 1e-5, x) - area_right(t - 1e-5, x)) / 2e-5;
            if (gs_drum_layer_depth(sq, t, x) >= b) continue; /* the corner correction */
            double Q = line_flux(sq, t, x, b);
            err = fmax(err, fabs(Q - dA));
            mag = fmax(mag, fabs(dA));
        }
        for (int q = 1; q < 8; q++) {
            double x = -0.9 + 0.225 * q;
            cerr = fmax(cerr, fabs(line_flux(ci, t, x, sqrt(1 - x * x))));
        }
    }
    CHECK(err < 1e-6 && mag > 0.05,
          "square: flux through a vertical line = d(area beyond it)/dt: max error %.2e (rates up to %.3f)",
          err, mag);
    CHECK(cerr < 1e-4, "circle (1024-gon): no net flux through a vertical line: max %.2e", cerr);
    gs_drum_free(sq);
    gs_drum_free(ci);
}

/* Mass to round-off over 20 rotations, c in [0, 1], the point reflection. */
static void test_conservation(void)
{
    gs_drum *d = make(GS_SHAPE_POLYGON, 4, 1, 16, 1, 0.5);
    gs_status st = gs_drum_run_to(d, 20 * GS_TWO_PI);
    gs_diag g;
    gs_drum_diag(d, &g);
    CHECK(st == GS_OK && fabs(g.mass_rel_err) < 1e-14,
          "square, 20 rotations: mass error %.2e (< 1e-14), status %d", g.mass_rel_err, st);
    CHECK(g.c_min >= -1e-12 && g.c_max <= 1 + 1e-12 && g.c_max - g.c_min > 1e-3,
          "c in [0, 1]: [%.6f, %.6f], Id = %.2e (not uniform)", g.c_min, g.c_max, g.id);
    /* the material above the chord is the reflection of that below */
    size_t n = gs_drum_ncells(d);
    const double *xc = gs_drum_xc(d), *yc = gs_drum_yc(d), *c = gs_drum_conc(d), *a = gs_drum_area(d);
    double asym = 0;
    long pairs = 0;
    double T = gs_drum_time(d);
    for (size_t i = 0; i < n; i++) {
        /* the lab point of the drum point -(xc, yc) */
        double X = -xc[i], Y = -yc[i];
        double x = cos(T) * X + sin(T) * Y, z = -sin(T) * X + cos(T) * Y;
        long j = gs_drum_locate(d, x, z);
        if (j < 0 || fabs(a[j] - a[i]) > 1e-12 || fabs(xc[j] + xc[i]) > 1e-12) continue;
        asym = fmax(asym, fabs(c[j] - c[i]));
        pairs++;
    }
    CHECK(pairs > (long)n / 2 && asym < 1e-9, "point symmetry c(-X) = c(X): %ld pairs, max diff %.2e",
          pairs, asym);
    gs_drum_free(d);
    /* a rectangle and an ellipse too (mass, bounds) */
    int kinds[2] = {GS_SHAPE_RECTANGLE, GS_SHAPE_ELLIPSE};
    for (int k = 0; k < 2; k++) {
        d = make(kinds[k], 0, 1.5, 16, 2, 0.3);
        st = gs_drum_run_to(d, 3 * GS_TWO_PI);
        gs_drum_diag(d, &g);
        CHECK(st == GS_OK && fabs(g.mass_rel_err) < 1e-14 && g.c_min >= 0 && g.c_max <= 1,
              "%s 1.5, 3 rotations: mass %.2e, c in [%.4f, %.4f]", k ? "ellipse" : "rectangle",
              g.mass_rel_err, g.c_min, g.c_max);
        gs_drum_free(d);
    }
    /* at the default grid (31 000 cells) a plain sum of the cell masses is
     * off by about 1e-13 of the mass once the field has structure (what
     * gs_drum_diag reported before its sums were compensated); the scheme
     * itself conserves to the last bit or two */
    d = make(GS_SHAPE_POLYGON, 256, 1, 100, 1, 0.5);
    st = gs_drum_run_to(d, 0.25 * GS_TWO_PI);
    gs_drum_diag(d, &g);
    CHECK(st == GS_OK && fabs(g.mass_rel_err) < 1e-15,
          "256-gon, grid 100, a quarter rotation: mass error %.2e (< 1e-15)", g.mass_rel_err);
    gs_drum_free(d);
}

/* Without segregation a uniform field stays uniform (the fluxes are exactly
 * divergence-free cell by cell). */
static void test_uniform(void)
{
    gs_drum *d = make(GS_SHAPE_POLYGON, 6, 1, 20, 0, 0.3);
    gs_status st = gs_drum_run_to(d, 2 * GS_TWO_PI);
    gs_diag g;
    gs_drum_diag(d, &g);
    double dev = fmax(fabs(g.c_min - 0.3), fabs(g.c_max - 0.3));
    CHECK(st == GS_OK && dev < 1e-13, "hexagon, Lambda = 0, 2 rotations: uniform to %.2e", dev);
    gs_drum_free(d);
}

/* Bad input is refused with a message naming the value. */
static void test_refuse(void)
{
    gs_params p;
    gs_params_default(&p);
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    char msg[256] = "";
    gs_drum *d = (gs_drum *)&p;
    o.shape.sides = 2;
    gs_status st = gs_drum_new(&p, &o, &d, msg, sizeof msg);
    CHECK(st == GS_EINVAL && d == NULL && strstr(msg, "N = 2") && strstr(msg, "3 to 4096"),
          "a two-sided polygon refused: %s", msg);
    /* the drum-frame method needs the chord through the axis */
    o.method = 0;
    o.shape.sides = 5;
    st = gs_drum_new(&p, &o, &d, msg, sizeof msg);
    CHECK(st == GS_EINVAL && d == NULL && strstr(msg, "method"),
          "the pentagon with the drum-frame method refused: %s", msg);
    o.shape.sides = 4;
    p.fill = 0.3;
    st = gs_drum_new(&p, &o, &d, msg, sizeof msg);
    CHECK(st == GS_EINVAL && d == NULL && strstr(msg, "method"),
          "the square at fill 0.3 with the drum-frame method refused: %s", msg);
    o.method = 1;
    p.fill = 0.99;
    st = gs_drum_new(&p, &o, &d, msg, sizeof msg);
    CHECK(st == GS_EINVAL && d == NULL && strstr(msg, "fill"), "fill 0.99 refused: %s", msg);
    gs_drum_free(NULL);
}

/* A drum from its vertices (GS_SHAPE_VERTICES): the square given scaled,
 * shifted and clockwise is the square (cells, Id after a quarter rotation,
 * mass); bad polygons are refused naming what is wrong. */
static void test_vertices(void)
{
    double vx[8], vz[8];
    for (int k = 0; k < 4; k++) { /* clockwise, scale 2.5, centre (0.3, -0.2) */
        double th = GS_PI / 4 - GS_PI / 2 * k;
        vx[k] = 0.3 + 2.5 * cos(th);
        vz[k] = -0.2 + 2.5 * sin(th);
    }
    gs_params p;
    gs_params_default(&p);
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.cells = 16;
    o.shape.kind = GS_SHAPE_VERTICES;
    o.shape.nv = 4;
    o.shape.vx = vx;
    o.shape.vz = vz;
    p.eps = 0.2; /* a layer the coarse grid resolves: a pattern to compare */
    p.lambda = 2;
    char msg[256] = "";
    gs_drum *a = NULL, *b = NULL;
    gs_status st = gs_drum_new(&p, &o, &a, msg, sizeof msg);
    o.shape.kind = GS_SHAPE_POLYGON;
    o.shape.sides = 4;
    gs_status sb = gs_drum_new(&p, &o, &b, msg, sizeof msg);
    CHECK(st == GS_OK && sb == GS_OK, "a square from its vertices builds: %s", msg);
    if (st == GS_OK && sb == GS_OK) {
        size_t n = gs_drum_ncells(a);
        CHECK(n == gs_drum_ncells(b), "the same cells: %zu, %zu", n, gs_drum_ncells(b));
        gs_drum_run_to(a, GS_PI / 2);
        gs_drum_run_to(b, GS_PI / 2);
        gs_diag da, db;
        gs_drum_diag(a, &da);
        gs_drum_diag(b, &db);
        double m = 0;
        for (size_t i = 0; n == gs_drum_ncells(b) && i < n; i++)
            m = fmax(m, fabs(gs_drum_conc(a)[i] - gs_drum_conc(b)[i]));
        CHECK(m < 1e-9 && da.id > 0.01 && fabs(da.mass_rel_err) < 1e-12,
              "the same run: field within %.1e, Id %.12f against %.12f after a quarter "
              "rotation", m, da.id, db.id);
    }
    gs_drum_free(a);
    gs_drum_free(b);
    struct { int n; double x[6], z[6]; const char *want, *what; } bad[] = {
        {2, {1, -1}, {0, 0}, "vertex count", "two vertices"},
        {6, {2, 0.2, -1, -2, -0.2, 1}, {0, 0.2, 1, 0, -0.2, -1}, "turning the same way",
         "a dented hexagon (not convex)"},
        {4, {1, 1, -1, -1}, {0, 0, 0, 0}, "distinct", "a repeated vertex"},
    };
    for (size_t q = 0; q < sizeof bad / sizeof bad[0]; q++) {
        gs_shape sh = {GS_SHAPE_VERTICES, 0, 1, bad[q].n, bad[q].x, bad[q].z};
        msg[0] = 0;
        st = gs_shape_check(&sh, msg, sizeof msg);
        CHECK(st == GS_EINVAL && strstr(msg, bad[q].want), "%s refused: %s", bad[q].what, msg);
    }
}

/* The many-sided polygon against the circular solver at half a rotation:
 * the gap shrinks as the drum grid is refined (the layer's grid at its
 * default; docs/method.md s.14 gives the sizes, and test_drumlayer.c the
 * issue's 0.5% at finer grids). */
static void test_circle_limit(void)
{
    gs_params p;
    gs_params_default(&p);
    gs_sim *s = NULL;
    gs_sim_new(&p, &s);
    double T = 0.5 * GS_TWO_PI;
    gs_sim_run_to(s, T);
    gs_diag gc;
    gs_sim_diag(s, &gc);
    gs_sim_free(s);
    double gap[3];
    int grid[3] = {25, 50, 100};
    for (int k = 0; k < 3; k++) {
        gs_drum *d = make(GS_SHAPE_POLYGON, 256, 1, grid[k], 1, 0.5);
        gs_drum_run_to(d, T);
        gs_diag g;
        gs_drum_diag(d, &g);
        gap[k] = fabs(g.id - gc.id) / gc.id;
        printf("256-gon, grid %d: Id %.5f, circle %.5f, relative gap %.3f\n", grid[k], g.id, gc.id, gap[k]);
        gs_drum_free(d);
    }
    /* the gap is not the polygon's: the 1024-gon gives the 256-gon's Id at
     * grid 50 (measured 0.057044 against 0.057051, 1.2e-4 relative; bound
     * 8x that; docs/method.md s.14) */
    {
        gs_drum *d256 = make(GS_SHAPE_POLYGON, 256, 1, 50, 1, 0.5);
        gs_drum *d1k = make(GS_SHAPE_POLYGON, 1024, 1, 50, 1, 0.5);
        gs_drum_run_to(d256, T);
        gs_drum_run_to(d1k, T);
        gs_diag a, b;
        gs_drum_diag(d256, &a);
        gs_drum_diag(d1k, &b);
        double rel = fabs(a.id - b.id) / b.id;
        CHECK(rel < 1e-3, "grid 50: 256-gon Id %.6f, 1024-gon %.6f (relative %.1e)", a.id, b.id, rel);
        gs_drum_free(d256);
        gs_drum_free(d1k);
    }
    CHECK(gap[1] < gap[0] && gap[2] < gap[1],
          "256-gon Id approaches the circle's as the grid is refined: gaps %.3f, %.3f, %.3f", gap[0],
          gap[1], gap[2]);
    /* the default resolution's gap (drum cells 100, layer 32 x 16: measured
     * 1.6%, and 2.0% against the converged circle, docs/method.md s.14; the
     * drum-frame method's was 8.1%) */
    CHECK(gap[2] < 0.03, "256-gon at the default resolution within 3%% of the circle: %.3f", gap[2]);
}

/* Lobe count (gs_drum_lobes): synthetic fields with a known number of
 * lobes round the drum, a radial core (no lobes), and a real square run. */
static void synth(gs_drum *d, int m, double amp)
{
    size_t n = gs_drum_ncells(d);
    const double *xc = gs_drum_xc(d), *yc = gs_drum_yc(d);
    double *c = gs_drum_conc(d);
    for (size_t i = 0; i < n; i++) {
        double r = hypot(xc[i], yc[i]), th = atan2(yc[i], xc[i]);
        /* a core of radius 0.4 with m lobes of depth amp */
        double edge = 0.4 * (1 + amp * cos(m * th));
        c[i] = r < edge ? 0.9 : 0.2;
    }
}

static void test_lobes(void)
{
    gs_drum *sq = make(GS_SHAPE_POLYGON, 4, 1, 30, 1, 0.5);
    gs_lobes l;
    int ms[3] = {4, 6, 2};
    for (int k = 0; k < 3; k++) {
        synth(sq, ms[k], 0.5);
        gs_drum_lobes(sq, &l);
        CHECK(l.dominant_mode == ms[k], "synthetic %d-lobed core: dominant mode %d (share %.2f, RMS %.3f)",
              ms[k], l.dominant_mode, l.strength, l.rms);
    }
    /* a smooth radial field: what is left on the circles is the cells'
     * centroids off them (about a cell, 1/30) times the slope */
    size_t n = gs_drum_ncells(sq);
    for (size_t i = 0; i < n; i++)
        gs_drum_conc(sq)[i] = 0.5 + 0.4 * cos(GS_PI * hypot(gs_drum_xc(sq)[i], gs_drum_yc(sq)[i]));
    gs_drum_lobes(sq, &l);
    CHECK(l.dominant_mode == 0 && l.rms < 0.02, "radial field: no lobes (mode %d, RMS %.1e < 0.02)",
          l.dominant_mode, l.rms);
    gs_drum_free(sq);
    /* the square's own pattern: Lambda = 1, Pe = 5, eps = 0.2, grid 30, 12
     * rotations (measured: mode 4 holds 56% of the power, RMS 0.194; at the
     * phases 1/8, 1/4, 3/8 of a rotation later 71%, 56%, 71%, RMS 0.15-0.19) */
    gs_params p;
    gs_params_default(&p);
    p.eps = 0.2;
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.shape.kind = GS_SHAPE_POLYGON;
    o.shape.sides = 4;
    o.cells = 30;
    gs_drum *d = NULL;
    char msg[256];
    gs_drum_new(&p, &o, &d, msg, sizeof msg);
    gs_drum_run_to(d, 12 * GS_TWO_PI);
    gs_drum_lobes(d, &l);
    CHECK(l.dominant_mode == 4 && l.power[2] < l.power[4],
          "square, 12 rotations: %d lobes (share %.2f, mode 2 %.2f, RMS %.3f)", l.dominant_mode,
          l.strength, l.power[2], l.rms);
    gs_drum_free(d);
}

int main(void)
{
    test_chord();
    test_kinematics();
    test_volume_balance();
    test_uniform();
    test_conservation();
    /* the same for the drum-frame method (gs_drum_opts.method = 0) */
    g_method = 0;
    printf("method 0 (the drum-frame grid):\n");
    test_uniform();
    test_conservation();
    g_method = 1;
    test_refuse();
    test_vertices();
    test_lobes();
    test_circle_limit();
    return CHECK_DONE();
}
