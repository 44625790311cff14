/*
 * test_fill.c -- any fill fraction (docs/method.md s.9).
 *   - fill = 0.5 set explicitly is bit-identical to the default, and fills
 *     0.5 -+ 1e-6 (the general formulas) agree with it to 1e-5 in Id;
 *   - for fills 0.3, 0.4, 0.6, 0.7: zero net volume flux through vertical
 *     lines, the layer-crossing time by RK4 of the velocity field equals the
 *     quadrature, the exact map returns every point after its period, mass
 *     is conserved to 1e-12 over 3 rotations, Id reported;
 *   - below half full the small grains gather in a core near the centroid of
 *     the filled region; above half full the circles that never reach the
 *     surface keep c = mean exactly.
 */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "gs_internal.h"

/* Net flux through x = const: integral of u over the filled column. */
static double net_flux(const gs_flow *f, double x)
{
    double zb = f->d - sqrt(1 - x * x), zt = fabs(x) < f->L ? 0 : f->d + sqrt(1 - x * x);
    double dl = fabs(x) < f->L ? gs_flow_depth(f, x) : 0, q = 0;
    /* split at the layer bottom, midpoint rule on each side */
    double cut = fabs(x) < f->L ? -dl : zt, seg[3] = {zb, cut, zt};
    int n = 200000;
    for (int k = 0; k < 2; k++) {
        double a = seg[k], b = seg[k + 1], h = (b - a) / n;
        for (int i = 0; i < n; i++) {
            double u, w;
            gs_flow_velocity_f(f, x, a + (i + 0.5) * h, &u, &w);
            q += u * h;
        }
    }
    return q;
}

/* Layer crossing time by RK4 from the entry point (-X, -delta(X)). */
static double crossing_rk4(const gs_flow *f, double X)
{
    double x = -X, z = -gs_flow_depth(f, X) + 1e-15, h = 2e-5, t = 0;
    for (;;) {
        double x1, z1;
        gs_flow_rk4_f(f, x, z, h, 1, &x1, &z1);
        if (x1 > 0 && !gs_flow_in_layer(f, x1, z1)) break;
        x = x1;
        z = z1;
        t += h;
        if (t > 10) return NAN;
    }
    double lo = 0, hi = h;
    for (int it = 0; it < 60; it++) {
        double m = 0.5 * (lo + hi), xm, zm;
        gs_flow_rk4_f(f, x, z, m, 1, &xm, &zm);
        if (gs_flow_in_layer(f, xm, zm)) lo = m; else hi = m;
    }
    return t + 0.5 * (lo + hi);
}

static gs_sim *run(double fill, double rot, int cells, int cols, int steps)
{
    gs_params p;
    gs_params_default(&p);
    p.fill = fill;
    if (cells) { p.cells = cells; p.columns = cols; p.steps_per_rotation = steps; }
    gs_sim *s = NULL;
    if (gs_sim_new(&p, &s) != GS_OK) return NULL;
    if (gs_sim_run_to(s, rot * 2 * M_PI) != GS_OK) { gs_sim_free(s); return NULL; }
    return s;
}

int main(void)
{
    /* fill 0.5 explicitly vs the default, one rotation: memcmp */
    {
        gs_params p;
        gs_params_default(&p);
        gs_sim *a = NULL, *b = NULL;
        gs_sim_new(&p, &a);
        p.fill = 0.5;
        gs_sim_new(&p, &b);
        gs_sim_run_to(a, 2 * M_PI);
        gs_sim_run_to(b, 2 * M_PI);
        int same = gs_sim_ncells(a) == gs_sim_ncells(b) &&
                   memcmp(gs_sim_conc(a), gs_sim_conc(b), gs_sim_ncells(a) * sizeof(double)) == 0;
        CHECK(same, "fill = 0.5 is bit-identical to the default after 1 rotation (%zu cells)",
              gs_sim_ncells(a));
        gs_diag da;
        gs_sim_diag(a, &da);
        /* the general formulas just off half full */
        for (int sg = -1; sg <= 1; sg += 2) {
            gs_sim *c = run(0.5 + sg * 1e-6, 1, 0, 0, 0);
            gs_diag dc;
            gs_sim_diag(c, &dc);
            CHECK(fabs(dc.id - da.id) < 1e-5 * da.id,
                  "fill = 0.5 %+g (general formulas): Id %.8f vs half full %.8f", sg * 1e-6,
                  dc.id, da.id);
            gs_sim_free(c);
        }
        gs_sim_free(a);
        gs_sim_free(b);
    }
    double fills[4] = {0.3, 0.4, 0.6, 0.7};
    for (int a = 0; a < 4; a++) {
        double fl = fills[a];
        gs_flow f;
        gs_flow_init_fill(&f, 0.1, fl);
        double wq = 0;
        for (int i = 1; i < 20; i++) {
            double x = -0.999 + 1.998 * i / 20, q = net_flux(&f, x);
            if (fabs(q) > wq) wq = fabs(q);
        }
        CHECK(wq < 1e-6, "fill %.1f (d = %+.4f, L = %.4f): net flux through vertical lines max |q| = %.1e",
              fl, f.d, f.L, wq);
        double wt = 0;
        for (int k = 0; k < 3; k++) {
            double X = (0.2 + 0.35 * k) * f.L, t = crossing_rk4(&f, X), te = gs_flow_tl(&f, X);
            if (fabs(t - te) / te > wt) wt = fabs(t - te) / te;
        }
        CHECK(wt < 1e-7, "fill %.1f: RK4 crossing time = quadrature (X/L = 0.2, 0.55, 0.9): max rel err %.1e",
              fl, wt);
        double wr = 0, wm = 0;
        srand(11 + a);
        for (int i = 0; i < 20; i++) {
            double X = (0.05 + 0.9 * rand() / (double)RAND_MAX) * f.L, x, z, xo, zo, xr, zr;
            double s = 0.1 * gs_flow_tl(&f, X);
            gs_flow_point(&f, X, s, &x, &z);
            gs_flow_advance_f(&f, x, z, gs_flow_period(&f, X), &xo, &zo);
            if (hypot(x - xo, z - zo) > wr) wr = hypot(x - xo, z - zo);
            double t = 0.5 + 2.0 * rand() / RAND_MAX;
            gs_flow_advance_f(&f, x, z, t, &xo, &zo);
            gs_flow_rk4_f(&f, x, z, t, 40000, &xr, &zr);
            if (hypot(xo - xr, zo - zr) > wm) wm = hypot(xo - xr, zo - zr);
        }
        CHECK(wr < 1e-9, "fill %.1f: every point returns after its period: %.1e", fl, wr);
        CHECK(wm < 1e-5, "fill %.1f: exact map vs RK4 (20 points): max distance %.1e", fl, wm);

        gs_sim *s = run(fl, 3, 0, 0, 0);
        CHECK(s != NULL, "fill %.1f: simulation runs", fl);
        if (!s) continue;
        gs_diag d;
        gs_sim_diag(s, &d);
        gs_stats st;
        gs_sim_stats(s, &st);
        CHECK(fabs(d.mass_rel_err) < 1e-12,
              "fill %.1f: mass error after 3 rotations %.1e (Id = %.4f, %zu cells, area err %.1e)", fl,
              d.mass_rel_err, d.id, st.ncells, st.area_rel_err);
        const double *c = gs_sim_conc(s), *A = gs_sim_area(s), *xc = gs_sim_xc(s), *zc = gs_sim_zc(s);
        size_t n = gs_sim_ncells(s);
        /* centroid of the filled region, and c there vs near the wall */
        double az = 0, at = 0;
        for (size_t i = 0; i < n; i++) { az += A[i] * zc[i]; at += A[i]; }
        az /= at;

        /* the raster reaches the drum's lowest point (d - 1 above half
         * full): its pixels inside the drum cover the material's area, and
         * the pixel on the axis just above the drum's lowest point is the
         * cell at its centre */
        {
            enum { NX = 400, NZ = 200 };
            static double r[NX * NZ];
            double zb = gs_sim_raster_bottom(s), zb_want = f.d < 0 ? f.d - 1 : -1;
            gs_sim_raster(s, NX, NZ, r);
            long in = 0;
            for (int k = 0; k < NX * NZ; k++) in += !isnan(r[k]);
            double ar = in * (2.0 / NX) * (-zb / NZ);
            int kb = (int)floor((f.d - 1 + 0.01) / zb * NZ);
            double zr = zb * (kb + 0.5) / NZ, xr = -1 + 2 * (NX / 2 + 0.5) / NX;
            long ib = gs_sim_locate(s, xr, zr);
            double vb = r[(size_t)kb * NX + NX / 2];
            CHECK(fabs(zb - zb_want) < 1e-15 && fabs(ar - at) < 0.01 * at && ib >= 0 &&
                      vb == c[ib],
                  "fill %.1f: raster down to z = %.4f covers %.4f of the area %.4f; the pixel "
                  "at (%.4f, %.4f) = cell %ld",
                  fl, zb, ar, at, xr, zr, ib);
        }
        if (fl < 0.5) {
            long ic = gs_sim_locate(s, 0, az), iw = gs_sim_locate(s, 0, f.d - 0.97);
            CHECK(ic >= 0 && iw >= 0 && c[ic] > 0.75 && c[iw] < 0.25,
                  "fill %.1f: small grains in a core: c(centroid z = %.3f) = %.3f, c near the wall = %.3f",
                  fl, az, ic >= 0 ? c[ic] : NAN, iw >= 0 ? c[iw] : NAN);
        } else {
            double worst = 0;
            long nr = 0;
            for (size_t i = 0; i < n; i++)
                if (hypot(xc[i], zc[i] - f.d) < f.rmin * 0.999) {
                    nr++;
                    if (fabs(c[i] - 0.5) > worst) worst = fabs(c[i] - 0.5);
                }
            CHECK(nr > 0 && worst < 1e-12,
                  "fill %.1f: %ld cells of the never-surfacing core (r < %.3f) keep c = mean: max |c - 0.5| = %.1e",
                  fl, nr, f.rmin, worst);
        }
        gs_sim_free(s);
    }
    return CHECK_DONE();
}
