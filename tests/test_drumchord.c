/*
 * test_drumchord.c -- drums whose chord leaves the axis (src/drum.c,
 * src/drumlayer.c; docs/model.md s.14 "The general case"): odd polygons
 * (the triangle, half full) and fills other than 1/2.  The chord's height
 * h(t) from the filled area, its rise rate (xl - xr)/2, the kinematics of
 * the layer under a moving surface, the solver's transport over a period
 * against the exact period map (the square too), then the solver: a
 * uniform field kept,
 * mass, the cells' field (NaN where empty), a resumed run bit for bit, and
 * the 256-gon against the circular solver at fills 0.3 and 0.7.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "drum_make.h"
#include "granseg.h"

static gs_drum *make_fill(int kind, int sides, double ratio, double fill, int cells, int cols,
                          int levels, double lambda)
{
    return drum_make_fill(kind, sides, ratio, cells, 1, cols, levels, lambda, 0.5, fill);
}

/* A drum for the tables of cases below: shape and fill, and its name. */
typedef struct {
    int kind, sides;
    double ratio, fill;
    const char *what;
} drum_case;

/* The drum's polygon in the lab at time t (turned clockwise by t), from its
 * outline at t = 0. */
static int outline_at(const gs_drum *d, double t, double *x, double *z)
{
    double x0[GS_DRUM_MAXV], z0[GS_DRUM_MAXV];
    int n = gs_drum_outline(d, x0, z0, GS_DRUM_MAXV);
    for (int k = 0; k < n; k++) {
        x[k] = cos(t) * x0[k] + sin(t) * z0[k];
        z[k] = -sin(t) * x0[k] + cos(t) * z0[k];
    }
    return n;
}

static double area(const double *x, const double *z, int n)
{
    double A = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        A += x[i] * z[j] - x[j] * z[i];
    }
    return 0.5 * A;
}

/* The material's area right of lab x at t: the drum below the chord. */
static double area_right(const gs_drum *d, double t, double x0)
{
    static double x[GS_DRUM_MAXV + 8], z[GS_DRUM_MAXV + 8];
    double h, xl, xr;
    gs_drum_chord(d, t, &h, &xl, &xr);
    int n = outline_at(d, t, x, z);
    n = drum_clip(x, z, n, 0, 1, h);
    n = drum_clip(x, z, n, -1, 0, -x0);
    return area(x, z, n);
}

/* The chord cuts off the filled area at every angle, ends on the wall, and
 * rises at (xl - xr)/2 (what keeps the area constant). */
static void test_chord(void)
{
    drum_case cs[] = {
        {GS_SHAPE_POLYGON, 3, 1, 0.5, "triangle, half full"},
        {GS_SHAPE_POLYGON, 4, 1, 0.3, "square, fill 0.3"},
        {GS_SHAPE_POLYGON, 5, 1, 0.7, "pentagon, fill 0.7"},
        {GS_SHAPE_ELLIPSE, 0, 1.5, 0.3, "ellipse 1.5, fill 0.3"},
    };
    for (size_t q = 0; q < sizeof cs / sizeof cs[0]; q++) {
        gs_drum *d = make_fill(cs[q].kind, cs[q].sides, cs[q].ratio, cs[q].fill, 16, 0, 0, 1);
        double ea = 0, ew = 0, er = 0, hmin = INFINITY, hmax = -INFINITY, rmax = 0;
        static double x[GS_DRUM_MAXV + 8], z[GS_DRUM_MAXV + 8];
        double A = gs_drum_area_total(d);
        for (int k = 0; k < 53; k++) {
            double t = 0.1187 * k, h, xl, xr;
            gs_drum_chord(d, t, &h, &xl, &xr);
            hmin = fmin(hmin, h);
            hmax = fmax(hmax, h);
            int n = outline_at(d, t, x, z);
            n = drum_clip(x, z, n, 0, 1, h);
            ea = fmax(ea, fabs(area(x, z, n) - cs[q].fill * A) / A);
            /* the ends on the wall: the clipped polygon's extreme x on z = h */
            double lo = INFINITY, hi = -INFINITY;
            for (int v = 0; v < n; v++)
                if (fabs(z[v] - h) < 1e-12) lo = fmin(lo, x[v]), hi = fmax(hi, x[v]);
            ew = fmax(ew, fmax(fabs(lo + xl), fabs(hi - xr)));
            double hp, hm, a1, a2;
            gs_drum_chord(d, t + 1e-6, &hp, &a1, &a2);
            gs_drum_chord(d, t - 1e-6, &hm, &a1, &a2);
            er = fmax(er, fabs((hp - hm) / 2e-6 - 0.5 * (xl - xr)));
            rmax = fmax(rmax, fabs(0.5 * (xl - xr)));
        }
        CHECK(ea < 1e-13 && ew < 1e-12 && er < 1e-6 && hmax - hmin > 1e-3,
              "%s: area below the chord = fill |D| to %.1e, ends on the wall to %.1e, dh/dt = "
              "(xl - xr)/2 to %.1e (rates up to %.3f); h in [%.4f, %.4f]",
              cs[q].what, ea, ew, er, rmax, hmin, hmax);
        gs_drum_free(d);
    }
}

/* Under the moving surface: the layer divergence-free, no flow through the
 * surface relative to its motion (w = dh/dt at z = h), the normal velocity
 * relative to the moving bottom z = h - delta continuous, and the flux
 * through a vertical line equal to the rate at which the material's area
 * beyond it grows. */
static void test_kinematics(void)
{
    struct { int sides; double fill; const char *what; } cs[] = {
        {3, 0.5, "triangle, half full"}, {4, 0.3, "square, fill 0.3"}, {4, 0.7, "square, fill 0.7"}};
    for (size_t q = 0; q < sizeof cs / sizeof cs[0]; q++) {
        gs_drum *d = make_fill(GS_SHAPE_POLYGON, cs[q].sides, 1, cs[q].fill, 16, 0, 0, 1);
        double div = 0, scale = 0, surf = 0, jump = 0, ferr = 0, fmag = 0;
        const double e = 1e-5;
        for (int k = 0; k < 13; k++) {
            double t = 0.37 * k + 0.05, h, xl, xr;
            gs_drum_chord(d, t, &h, &xl, &xr);
            double hdot = 0.5 * (xl - xr);
            for (int m = 1; m < 10; m++) {
                double x = -xl + (xl + xr) * (0.05 + 0.1 * m);
                double del = gs_drum_layer_depth(d, t, x), u, w, u1, w1, u2, w2, u3, w3, u4, w4;
                for (int s = 1; s < 4; s++) {
                    double zz = h - del * s / 4.0;
                    gs_drum_velocity(d, t, x + e, zz, &u1, &w1);
                    gs_drum_velocity(d, t, x - e, zz, &u2, &w2);
                    gs_drum_velocity(d, t, x, zz + e, &u3, &w3);
                    gs_drum_velocity(d, t, x, zz - e, &u4, &w4);
                    div = fmax(div, fabs((u1 - u2 + w3 - w4) / (2 * e)));
                    scale = fmax(scale, fabs((u1 - u2) / (2 * e)));
                }
                gs_drum_velocity(d, t, x, h - 1e-12, &u, &w);
                surf = fmax(surf, fabs(w - hdot));
                /* F = z - h(t) + delta(x, t) */
                double hp, hm, a1, a2;
                gs_drum_chord(d, t + e, &hp, &a1, &a2);
                gs_drum_chord(d, t - e, &hm, &a1, &a2);
                double Ft = -(hp - hm) / (2 * e) +
                            (gs_drum_layer_depth(d, t + e, x) - gs_drum_layer_depth(d, t - e, x)) / (2 * e);
                double Fx = (gs_drum_layer_depth(d, t, x + e) - gs_drum_layer_depth(d, t, x - e)) / (2 * e);
                double ul, wl, ub, wb;
                gs_drum_velocity(d, t, x, h - del + 1e-9, &ul, &wl);
                gs_drum_velocity(d, t, x, h - del - 1e-9, &ub, &wb);
                jump = fmax(jump, fabs((Ft + ul * Fx + wl) - (Ft + ub * Fx + wb)));
                /* the flux through the line x, wall to surface, by Gauss-Legendre
                 * on the bed and the layer (u linear in each); the wall's depth
                 * from the area's derivative in x */
                double b = (area_right(d, t, x - 1e-6) - area_right(d, t, x + 1e-6)) / 2e-6;
                if (del >= b) continue; /* the corner correction */
                double lo[2] = {h - b, h - del}, hi[2] = {h - del, h}, Q = 0;
                const double g = 0.5773502691896258;
                for (int s = 0; s < 2; s++)
                    for (int r = 0; r < 2; r++) {
                        double zz = 0.5 * (lo[s] + hi[s]) + (r ? g : -g) * 0.5 * (hi[s] - lo[s]);
                        gs_drum_velocity(d, t, x, zz, &u, &w);
                        Q += 0.5 * (hi[s] - lo[s]) * u;
                    }
                double dA = (area_right(d, t + 1e-5, x) - area_right(d, t - 1e-5, x)) / 2e-5;
                ferr = fmax(ferr, fabs(Q - dA));
                fmag = fmax(fmag, fabs(dA));
            }
        }
        CHECK(div < 1e-5 * scale && surf < 1e-9 && jump < 1e-6,
              "%s: divergence %.1e (|du/dx| up to %.2f), surface w - dh/dt %.1e, jump of the "
              "normal velocity across the layer bottom %.1e", cs[q].what, div, scale, surf, jump);
        CHECK(ferr < 1e-5 && fmag > 0.05,
              "%s: flux through a vertical line = d(area beyond it)/dt to %.1e (rates up to %.3f)",
              cs[q].what, ferr, fmag);
        gs_drum_free(d);
    }
}

/* Without segregation a uniform field stays uniform (the sweeps of the
 * chord's ends follow the wall round its corners); mass to round-off. */
static void test_uniform(void)
{
    drum_case cs[] = {
        {GS_SHAPE_POLYGON, 3, 1, 0.5, "triangle, half full"},
        {GS_SHAPE_POLYGON, 4, 1, 0.3, "square, fill 0.3"},
        {GS_SHAPE_POLYGON, 4, 1, 0.7, "square, fill 0.7"},
        {GS_SHAPE_ELLIPSE, 0, 1.5, 0.3, "ellipse 1.5, fill 0.3"},
    };
    for (size_t q = 0; q < sizeof cs / sizeof cs[0]; q++) {
        gs_drum *d = make_fill(cs[q].kind, cs[q].sides, cs[q].ratio, cs[q].fill, 20, 16, 6, 0);
        gs_status st = gs_drum_run_to(d, 2 * GS_TWO_PI);
        gs_diag g;
        gs_drum_diag(d, &g);
        double dev = fmax(fabs(g.c_min - 0.5), fabs(g.c_max - 0.5));
        CHECK(st == GS_OK && dev < 1e-12 && fabs(g.mass_rel_err) < 1e-14,
              "%s, Lambda = 0, 2 rotations: uniform to %.2e, mass %.1e", cs[q].what, dev,
              g.mass_rel_err);
        gs_drum_free(d);
    }
    /* a kite from its vertices (no central symmetry) */
    double vx[4] = {1, 0, -1, 0}, vz[4] = {0, 2, 0, -1};
    gs_params p;
    gs_params_default(&p);
    p.lambda = 0;
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.cells = 20;
    o.shape = (gs_shape){GS_SHAPE_VERTICES, 0, 1, 4, vx, vz};
    gs_drum *d = NULL;
    char msg[256] = "";
    gs_status st = gs_drum_new(&p, &o, &d, msg, sizeof msg);
    CHECK(st == GS_OK, "a kite (not centrally symmetric) builds: %s", msg);
    if (d) {
        st = gs_drum_run_to(d, GS_TWO_PI);
        gs_diag g;
        gs_drum_diag(d, &g);
        double dev = fmax(fabs(g.c_min - 0.5), fabs(g.c_max - 0.5));
        CHECK(st == GS_OK && dev < 1e-12, "kite, Lambda = 0, a rotation: uniform to %.2e", dev);
    }
    gs_drum_free(d);
}

/* With segregation: mass to round-off over 20 rotations, c in [0, 1]; the
 * cells' field NaN exactly where a cell holds no material (above the
 * chord), in [0, 1] elsewhere; a resumed state goes on bit for bit. */
static void test_run(void)
{
    gs_drum *d = make_fill(GS_SHAPE_POLYGON, 3, 1, 0.5, 16, 0, 0, 1);
    gs_status st = gs_drum_run_to(d, 20 * GS_TWO_PI);
    gs_diag g;
    gs_drum_diag(d, &g);
    CHECK(st == GS_OK && fabs(g.mass_rel_err) < 1e-13 && g.c_min >= 0 && g.c_max <= 1 &&
              g.c_max - g.c_min > 0.1,
          "triangle, 20 rotations: mass error %.1e, c in [%.4f, %.4f], Id %.4f", g.mass_rel_err,
          g.c_min, g.c_max, g.id);
    size_t n = gs_drum_ncells(d);
    const double *c = gs_drum_conc(d), *xc = gs_drum_xc(d), *yc = gs_drum_yc(d);
    double h, xl, xr, T = gs_drum_time(d);
    gs_drum_chord(d, T, &h, &xl, &xr);
    double hs = gs_drum_spacing(d);
    long wrong = 0, nan = 0, full = 0;
    for (size_t i = 0; i < n; i++) {
        double z = -sin(T) * xc[i] + cos(T) * yc[i]; /* lab height of the centroid */
        if (isnan(c[i])) {
            nan++;
            if (z < h - hs) wrong++; /* a cell well below the chord must hold material */
        } else {
            full++;
            if (!(c[i] >= 0 && c[i] <= 1) || z > h + hs) wrong++;
        }
    }
    CHECK(wrong == 0 && nan > (long)n / 4 && full > (long)n / 4,
          "cells' field: %ld cells NaN (empty), %ld with material, %ld misplaced", nan, full, wrong);
    /* resume: the raw state into a new handle, then both 0.7 rotations on */
    size_t ns;
    const double *sv = gs_drum_state(d, &ns);
    double *copy = malloc(ns * sizeof *copy);
    memcpy(copy, sv, ns * sizeof *copy);
    long steps = gs_drum_steps(d);
    gs_drum *e = make_fill(GS_SHAPE_POLYGON, 3, 1, 0.5, 16, 0, 0, 1);
    st = gs_drum_restore(e, copy, ns, steps);
    gs_drum_run_to(d, 20.7 * GS_TWO_PI);
    gs_drum_run_to(e, 20.7 * GS_TWO_PI);
    gs_diag ga, gb;
    gs_drum_diag(d, &ga);
    gs_drum_diag(e, &gb);
    CHECK(st == GS_OK && ga.id == gb.id && ga.mass_rel_err == gb.mass_rel_err,
          "a restored triangle goes on bit for bit: Id %.15f and %.15f", ga.id, gb.id);
    free(copy);
    gs_drum_free(e);
    gs_drum_free(d);
}

/* Mean |c_drum - c_circle| over lab points of the material (a 60 x 30
 * raster, points within 0.03 of the chord or the wall left out); the
 * circle's lab frame has its origin on the chord's middle (the centre at
 * (0, d)), the drum's on the axis, the chord at z = h. */
static double field_gap(gs_drum *d, const gs_sim *s, double dref)
{
    double h, xl, xr, sum = 0;
    gs_drum_chord(d, gs_drum_time(d), &h, &xl, &xr);
    const double *cd = gs_drum_conc(d), *cs = gs_sim_conc(s);
    int m = 0;
    for (int j = 0; j < 30; j++)
        for (int i = 0; i < 60; i++) {
            double x = -1 + (i + 0.5) / 30, zc = -(j + 0.5) / 30; /* below the chord */
            if (zc > -0.03 || x * x + (zc - dref) * (zc - dref) > 0.97 * 0.97) continue;
            long a = gs_sim_locate(s, x, zc), b = gs_drum_locate(d, x, zc + h);
            if (a < 0 || b < 0 || isnan(cd[b])) continue;
            sum += fabs(cd[b] - cs[a]);
            m++;
        }
    return m > 100 ? sum / m : NAN;
}

/* The 256-gon against the circular solver at the same fill, half a
 * rotation, Lambda = 1, Pe = 5, eps = 0.1: Id and field.  The circle's
 * reference at 80 cells, 128 columns, 400 steps (within 0.1% of
 * 160/256/800 at both fills).  Drum cells 200, layer 64 x 32: Id measured
 * 0.18% (fill 0.3) and 0.37% (0.7) from the circle before this bound was
 * set; 0.5% is the bound for the half-full 256-gon (docs/method.md
 * s.14).  The field's gap to the circle's shrinks from the default
 * resolution to that one. */
static void test_circle_limit(void)
{
    double fills[2] = {0.3, 0.7};
    for (int q = 0; q < 2; q++) {
        gs_params p;
        gs_params_default(&p);
        p.lambda = 1;
        p.pe = 5;
        p.eps = 0.1;
        p.mean = 0.5;
        p.fill = fills[q];
        p.cells = 80;
        p.columns = 128;
        p.steps_per_rotation = 400;
        p.max_substeps = 256;
        gs_sim *s = NULL;
        gs_status st = gs_sim_new(&p, &s);
        gs_diag gc = {0}, gd = {0};
        if (st == GS_OK) st = gs_sim_run_to(s, GS_PI);
        if (st == GS_OK) gs_sim_diag(s, &gc);
        double dref, lref, aref;
        gs_fill_chord(fills[q], &dref, &lref, &aref);
        gs_drum *d = make_fill(GS_SHAPE_POLYGON, 256, 1, fills[q], 200, 64, 32, 1);
        gs_drum *d0 = make_fill(GS_SHAPE_POLYGON, 256, 1, fills[q], 0, 0, 0, 1);
        gs_status sd = d && d0 ? gs_drum_run_to(d, GS_PI) : GS_EINVAL;
        if (sd == GS_OK) sd = gs_drum_run_to(d0, GS_PI);
        if (sd == GS_OK) gs_drum_diag(d, &gd);
        double gap = fabs(gd.id - gc.id) / gc.id;
        CHECK(st == GS_OK && sd == GS_OK && gap < 5e-3,
              "256-gon at fill %.1f (200 cells, layer 64 x 32): Id %.6f, circle %.6f, gap %.2f%%",
              fills[q], gd.id, gc.id, 100 * gap);
        double f1 = st == GS_OK && sd == GS_OK ? field_gap(d, s, dref) : NAN;
        double f0 = st == GS_OK && sd == GS_OK ? field_gap(d0, s, dref) : NAN;
        CHECK(f1 < 0.7 * f0 && f1 < 0.02,
              "256-gon at fill %.1f: the field's mean |difference| from the circle's %.2e at the "
              "default resolution, %.2e at 200 cells, layer 64 x 32", fills[q], f0, f1);
        gs_drum_free(d);
        gs_drum_free(d0);
        gs_sim_free(s);
    }
}

/* The drum-frame velocity of material at drum point (X, Y) at t: the lab
 * velocity less the drum's rotation, turned into the drum's frame. */
static void drum_velocity_rel(const gs_drum *d, double t, double X, double Y, double *vX, double *vY)
{
    double x = cos(t) * X + sin(t) * Y, z = -sin(t) * X + cos(t) * Y, u, w;
    gs_drum_velocity(d, t, x, z, &u, &w);
    double ur = u - z, wr = w + x; /* less the rigid rotation (z, -x) */
    *vX = cos(t) * ur - sin(t) * wr;
    *vY = sin(t) * ur + cos(t) * wr;
}

static double smooth_field(double X, double Y)
{
    return 0.5 + 0.3 * sin(2.1 * X + 0.4) * cos(1.7 * Y - 0.2);
}

/* The solver's transport over one period T = 2 pi/N of the regular N-gon
 * against the exact period map: a smooth field, no segregation and
 * negligible diffusion (Pe = 1e6); every drum cell well below the chord at
 * T is traced back to t = 0 with the exact velocity (RK4, step 1e-4 T: the
 * map), and its value compared with the field there.  Returns the mean
 * |difference| over those cells. */
static double period_map_error(int sides, int cells, int *ntraced)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = 0;
    p.pe = 1e6;
    p.eps = 0.2;
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.shape.kind = GS_SHAPE_POLYGON;
    o.shape.sides = sides;
    o.cells = cells;
    o.columns = cells;
    o.levels = cells / 2;
    gs_drum *d = NULL;
    char msg[256];
    if (gs_drum_new(&p, &o, &d, msg, sizeof msg) != GS_OK) {
        printf("gs_drum_new: %s\n", msg);
        return NAN;
    }
    size_t n = gs_drum_ncells(d);
    const double *xc = gs_drum_xc(d), *yc = gs_drum_yc(d);
    double *c0 = malloc(n * sizeof *c0), T = GS_TWO_PI / sides;
    for (size_t i = 0; i < n; i++) c0[i] = smooth_field(xc[i], yc[i]);
    gs_drum_restore(d, c0, n, 0);
    gs_drum_run_to(d, T);
    T = gs_drum_time(d); /* the step count's multiple of dt nearest to it */
    const double *c = gs_drum_conc(d);
    double h, xl, xr, hs = gs_drum_spacing(d), err = 0;
    gs_drum_chord(d, T, &h, &xl, &xr);
    int m = 0;
    for (size_t i = 0; i < n; i += 3) {
        double z = -sin(T) * xc[i] + cos(T) * yc[i];
        if (z > h - 2 * hs || isnan(c[i])) continue;
        double X = xc[i], Y = yc[i], dt = -T / 10000;
        for (int k = 0; k < 10000; k++) {
            double t = T + k * dt, a1, b1, a2, b2, a3, b3, a4, b4;
            drum_velocity_rel(d, t, X, Y, &a1, &b1);
            drum_velocity_rel(d, t + dt / 2, X + dt / 2 * a1, Y + dt / 2 * b1, &a2, &b2);
            drum_velocity_rel(d, t + dt / 2, X + dt / 2 * a2, Y + dt / 2 * b2, &a3, &b3);
            drum_velocity_rel(d, t + dt, X + dt * a3, Y + dt * b3, &a4, &b4);
            X += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
            Y += dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
        }
        err += fabs(c[i] - smooth_field(X, Y));
        m++;
    }
    *ntraced = m;
    free(c0);
    gs_drum_free(d);
    return m ? err / m : NAN;
}

static void test_period_map(void)
{
    const char *names[2] = {"square", "triangle"};
    int sides[2] = {4, 3};
    for (int q = 0; q < 2; q++) {
        int m1, m2;
        double e1 = period_map_error(sides[q], 20, &m1), e2 = period_map_error(sides[q], 40, &m2);
        CHECK(e2 < 0.7 * e1 && e2 < 0.01,
              "%s, a period: the field against the exact period map, mean |error| %.2e at drum "
              "cells 20 (%d cells traced), %.2e at 40 (%d)", names[q], e1, m1, e2, m2);
    }
}

int main(void)
{
    test_chord();
    test_kinematics();
    test_period_map();
    test_uniform();
    test_run();
    test_circle_limit();
    return CHECK_DONE();
}
