/*
 * flow.c -- mean flow of the half-full tumbler (eq. 2.1, dimensionless) and
 * its exact flow map in streamline coordinates (X, s).
 *
 *   layer (z > -delta(x)):  u = (1 - e^2)/e^2 (z + delta),
 *                           w = (1 - e^2)/e  x z / sqrt(1 - x^2)
 *   bed:                    u = z, w = -x           delta(x) = e sqrt(1 - x^2)
 *
 * On the streamline X the layer motion is x = -X cos(w_l s), with
 * z + delta(x) = e X sin(w_l s) and w_l = (1 - e^2)/e, so every streamline
 * crosses the layer in tl = pi / w_l; in the bed it turns clockwise at unit
 * angular speed from the exit point (X, -delta(X)) to the entry (-X, -delta).
 */
#include <math.h>

#include "gs_internal.h"

void gs_flow_init(gs_flow *f, double eps)
{
    f->eps = eps;
    f->omega_l = (1.0 - eps * eps) / eps;
    f->tl = M_PI / f->omega_l;
}

double gs_flow_layer_time(double eps) { return M_PI * eps / (1.0 - eps * eps); }

static double exit_angle(const gs_flow *f, double X)
{
    double q = 1.0 - X * X;
    return -atan2(f->eps * sqrt(q > 0 ? q : 0), X);
}

double gs_flow_tbed(const gs_flow *f, double X)
{
    return M_PI + 2.0 * exit_angle(f, X);
}

double gs_flow_period(const gs_flow *f, double X)
{
    return f->tl + gs_flow_tbed(f, X);
}

double gs_flow_X_of_tbed(const gs_flow *f, double tau)
{
    if (tau <= 0) return 0;
    if (tau >= M_PI) return 1;
    double g = tan(0.5 * (M_PI - tau));
    return f->eps / sqrt(g * g + f->eps * f->eps);
}

static double radius_of(const gs_flow *f, double X)
{
    return sqrt(f->eps * f->eps + (1.0 - f->eps * f->eps) * X * X);
}

static double depth(double eps, double x)
{
    double q = 1.0 - x * x;
    return eps * sqrt(q > 0 ? q : 0);
}

void gs_flow_point(const gs_flow *f, double X, double s, double *x, double *z)
{
    if (s < f->tl) {
        double ph = f->omega_l * s;
        *x = -X * cos(ph);
        *z = -depth(f->eps, *x) + f->eps * X * sin(ph);
    } else {
        double th = exit_angle(f, X) - (s - f->tl), r = radius_of(f, X);
        *x = r * cos(th);
        *z = r * sin(th);
    }
}

int gs_flow_in_layer(const gs_flow *f, double x, double z)
{
    return z > -depth(f->eps, x);
}

void gs_flow_coords(const gs_flow *f, double x, double z, double *X, double *s)
{
    double e = f->eps;
    if (gs_flow_in_layer(f, x, z)) {
        double h = (z + depth(e, x)) / e;
        double XX = sqrt(x * x + h * h);
        *X = XX > 1 ? 1 : XX;
        if (XX <= 0) { *s = 0.5 * f->tl; return; }
        double q = -x / XX;
        q = q > 1 ? 1 : (q < -1 ? -1 : q);
        *s = acos(q) / f->omega_l;
    } else {
        double r2 = x * x + z * z;
        double q = (r2 - e * e) / (1.0 - e * e);
        double XX = sqrt(q > 0 ? q : 0);
        *X = XX > 1 ? 1 : XX;
        double th = atan2(z, x);
        if (th > 0.5 * M_PI) th -= 2.0 * M_PI;
        double sb = exit_angle(f, *X) - th, tb = gs_flow_tbed(f, *X);
        sb = sb < 0 ? 0 : (sb > tb ? tb : sb);
        *s = f->tl + sb;
    }
}

void gs_flow_velocity(double eps, double x, double z, double *u, double *w)
{
    double d = depth(eps, x);
    if (z > -d) {
        double q = 1.0 - x * x;
        *u = (1.0 - eps * eps) / (eps * eps) * (z + d);
        *w = q > 0 ? (1.0 - eps * eps) / eps * x * z / sqrt(q) : 0.0;
    } else {
        *u = z;
        *w = -x;
    }
}

void gs_flow_advance(double eps, double x, double z, double t, double *xo,
                     double *zo)
{
    gs_flow f;
    gs_flow_init(&f, eps);
    double X, s;
    gs_flow_coords(&f, x, z, &X, &s);
    double T = gs_flow_period(&f, X);
    s = fmod(s + t, T);
    if (s < 0) s += T;
    gs_flow_point(&f, X, s, xo, zo);
}

/* Velocity of one region's formula, continued smoothly past its boundary. */
static void vel_region(double eps, int layer, double x, double z, double *u,
                       double *w)
{
    if (layer) {
        double q = 1.0 - x * x;
        q = q > 1e-300 ? q : 1e-300;
        *u = (1.0 - eps * eps) / (eps * eps) * (z + eps * sqrt(q));
        *w = (1.0 - eps * eps) / eps * x * z / sqrt(q);
    } else {
        *u = z;
        *w = -x;
    }
}

static void rk4_step(double eps, int layer, double h, double *x, double *z)
{
    double k1u, k1w, k2u, k2w, k3u, k3w, k4u, k4w;
    vel_region(eps, layer, *x, *z, &k1u, &k1w);
    vel_region(eps, layer, *x + 0.5 * h * k1u, *z + 0.5 * h * k1w, &k2u, &k2w);
    vel_region(eps, layer, *x + 0.5 * h * k2u, *z + 0.5 * h * k2w, &k3u, &k3w);
    vel_region(eps, layer, *x + h * k3u, *z + h * k3w, &k4u, &k4w);
    *x += h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    *z += h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
}

/*
 * Classical RK4 with nsteps equal steps; where a step carries the point
 * across z = -delta(x) the step is cut at the crossing (found by bisection
 * on the step fraction) and finished with the other region's velocity.
 */
void gs_flow_rk4(double eps, double x, double z, double t, int nsteps,
                 double *xo, double *zo)
{
    double h = t / nsteps;
    int layer = z > -depth(eps, x);
    for (int n = 0; n < nsteps; n++) {
        double rem = h;
        for (int split = 0; split < 4 && rem > 0; split++) {
            double x1 = x, z1 = z;
            rk4_step(eps, layer, rem, &x1, &z1);
            int l1 = z1 > -depth(eps, x1);
            if (l1 == layer) { x = x1; z = z1; rem = 0; break; }
            double lo = 0, hi = rem;
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (lo + hi), xm = x, zm = z;
                rk4_step(eps, layer, mid, &xm, &zm);
                if ((zm > -depth(eps, xm)) == layer) lo = mid; else hi = mid;
            }
            rk4_step(eps, layer, hi, &x, &z);
            rem -= hi;
            layer = !layer;
        }
    }
    *xo = x;
    *zo = z;
}
