/*
 * test_flow.c -- kinematics: the layer-crossing time pi eps/(1 - eps^2) from
 * RK4 integration of the velocity field (eq. 2.1), the exact streamline map
 * against RK4 with the step split at the velocity jump, coordinate round
 * trips, and zero net volume flux through vertical lines.
 */
#include <stdlib.h>

#include "check.h"
#include "gs_internal.h"

/* Layer crossing time of the streamline entering at x = -X, by RK4 with
 * the layer velocity and bisection on the exit event z = -delta(x), x > 0. */
static double crossing_time_rk4(double eps, double X)
{
    double x = -X, z = -eps * sqrt(1 - X * X), h = 1e-4 * eps, t = 0;
    for (;;) {
        double x1, z1;
        gs_flow_rk4(eps, x, z, h, 1, &x1, &z1);
        /* gs_flow_rk4 switches field at the jump; detect leaving the layer */
        if (x1 > 0 && z1 <= -eps * sqrt(fmax(0, 1 - x1 * x1))) break;
        x = x1;
        z = z1;
        t += h;
        if (t > 10) return NAN;
    }
    double lo = 0, hi = h;
    for (int it = 0; it < 60; it++) {
        double m = 0.5 * (lo + hi), xm, zm;
        gs_flow_rk4(eps, x, z, m, 1, &xm, &zm);
        if (zm > -eps * sqrt(fmax(0, 1 - xm * xm))) lo = m; else hi = m;
    }
    return t + 0.5 * (lo + hi);
}

int main(void)
{
    double epss[] = {0.05, 0.1, 0.2};
    double Xs[] = {0.2, 0.5, 0.9};
    for (int a = 0; a < 3; a++) {
        double tl = gs_flow_layer_time(epss[a]);
        for (int b = 0; b < 3; b++) {
            double t = crossing_time_rk4(epss[a], Xs[b]);
            CHECK(fabs(t - tl) < 1e-7 * tl,
                  "eps=%g X=%g: RK4 crossing time %.10f, pi eps/(1-eps^2) = %.10f",
                  epss[a], Xs[b], t, tl);
        }
    }
    /* exact map vs RK4 (split at the jump) for points in bed and layer */
    srand(7);
    double worst = 0;
    for (int i = 0; i < 40; i++) {
        double eps = epss[i % 3], r = sqrt((double)rand() / RAND_MAX) * 0.98;
        double th = -M_PI * (double)rand() / RAND_MAX;
        double x = r * cos(th), z = r * sin(th), t = 0.5 + 3.0 * rand() / RAND_MAX;
        double xe, ze, xr, zr;
        gs_flow_advance(eps, x, z, t, &xe, &ze);
        gs_flow_rk4(eps, x, z, t, 40000, &xr, &zr);
        double d = hypot(xe - xr, ze - zr);
        if (d > worst) worst = d;
    }
    CHECK(worst < 1e-6, "exact map vs RK4 with split steps, 40 points: max distance %.2e", worst);
    /* round trip (x, z) -> (X, s) -> (x, z) */
    gs_flow f;
    gs_flow_init(&f, 0.1);
    double rt = 0;
    for (int i = 0; i < 1000; i++) {
        double X = (i + 0.5) / 1000, s = fmod(0.37 * i, gs_flow_period(&f, X));
        double x, z, X2, s2, x2, z2;
        gs_flow_point(&f, X, s, &x, &z);
        gs_flow_coords(&f, x, z, &X2, &s2);
        gs_flow_point(&f, X2, s2, &x2, &z2);
        double d = hypot(x - x2, z - z2);
        if (d > rt) rt = d;
    }
    CHECK(rt < 1e-12, "coordinate round trip: max distance %.2e", rt);
    /* zero net flux through vertical lines: integral of u over z in [-sqrt(1-x^2), 0] */
    double worstq = 0;
    for (int i = 1; i < 20; i++) {
        double x = -1 + i / 10.0, zb = -sqrt(1 - x * x), q = 0;
        int n = 200000;
        for (int k = 0; k < n; k++) {
            double z = zb + (k + 0.5) * (-zb) / n, u, w;
            gs_flow_velocity(0.1, x, z, &u, &w);
            q += u * (-zb) / n;
        }
        if (fabs(q) > worstq) worstq = fabs(q);
    }
    CHECK(worstq < 1e-4, "net volume flux through vertical lines: max |q| = %.2e", worstq);
    /* exit/entry: period T(X) returns every point */
    double ret = 0;
    for (int i = 0; i < 50; i++) {
        double X = (i + 0.5) / 50, x, z, xo, zo;
        gs_flow_point(&f, X, 0.1, &x, &z);
        gs_flow_advance(0.1, x, z, gs_flow_period(&f, X), &xo, &zo);
        if (hypot(x - xo, z - zo) > ret) ret = hypot(x - xo, z - zo);
    }
    CHECK(ret < 1e-12, "every point returns after its streamline period: %.2e", ret);
    return CHECK_DONE();
}
