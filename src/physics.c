/*
 * physics.c -- from physical control parameters to Lambda, Pe, eps
 * (paper s.3 and s.4; docs/parameters.md):
 *
 *   S = 0.26 ds ln(dl/ds)                 (Schlick et al. 2014, eq. 3.3)
 *   gamma_dot = omega (R0^2/delta0^2 - 1)  (uniform shear of eq. 2.1)
 *   D = C gamma_dot dbar^2, dbar = c ds + (1 - c) dl   (Fan et al.)
 *   eps = delta0/R0, Lambda = S (1 - eps^2)/(R0 eps^3), Pe = omega delta0^2/D
 * Any fill (L the surface half-chord, centre at height d):
 *   gamma_dot = omega ((L^2 - 2 d delta0)/delta0^2 - 1), eps = delta0/L,
 *   Lambda = S gamma_dot / (omega delta0), Pe = omega delta0^2/D
 *   Fr = omega^2 R0 / g
 */
#include <gsl/gsl_fit.h>
#include <math.h>
#include <stdio.h>

#include "gs_internal.h"

void gs_physical_default(gs_physical *ph)
{
    ph->ds = ph->dl = ph->radius = ph->omega = ph->delta0 = 0;
    ph->diffusivity = 0;
    ph->percolation_length = 0;
    ph->diffusion_constant = 0.042;
    ph->mean = 0.5;
    ph->gravity = 9.81;
    ph->fill = 0.5;
}

#define bad gs_range_msg

gs_status gs_physical_derive(const gs_physical *ph, gs_derived *o, char *msg,
                             size_t len)
{
    if (!ph || !o) return GS_EINVAL;
    if (!(ph->ds > 0 && ph->ds < 1)) return bad(msg, len, "ds", ph->ds, "0 < ds < 1 m");
    if (!(ph->dl > 0 && ph->dl < 1)) return bad(msg, len, "dl", ph->dl, "0 < dl < 1 m");
    if (!(ph->radius > 0 && ph->radius < 100))
        return bad(msg, len, "radius", ph->radius, "0 < R0 < 100 m");
    if (!(ph->omega > 0 && ph->omega < 1e3))
        return bad(msg, len, "omega", ph->omega, "0 < omega < 1000 rad/s");
    if (!(ph->delta0 > 0 && ph->delta0 < 0.5 * ph->radius))
        return bad(msg, len, "delta0", ph->delta0, "0 < delta0 < R0/2");
    if (!(ph->diffusivity >= 0 && ph->diffusivity < 1))
        return bad(msg, len, "diffusivity", ph->diffusivity, "0 < D < 1 m^2/s");
    if (!(ph->percolation_length >= 0 && ph->percolation_length < 1))
        return bad(msg, len, "percolation_length", ph->percolation_length, "0 < S < 1 m");
    if (!(ph->diffusion_constant > 0 && ph->diffusion_constant < 10))
        return bad(msg, len, "diffusion_constant", ph->diffusion_constant, "0 < C < 10");
    if (!(ph->mean > 0 && ph->mean < 1)) return bad(msg, len, "mean", ph->mean, "0 < mean < 1");
    if (!(ph->gravity > 0)) return bad(msg, len, "gravity", ph->gravity, "g > 0");
    if (!(ph->fill >= 0.05 && ph->fill <= 0.95))
        return bad(msg, len, "fill", ph->fill, "0.05 <= fill <= 0.95");
    double R = ph->radius, w = ph->omega, d0 = ph->delta0;
    o->warnings = 0;
    if (ph->ds >= ph->dl) o->warnings |= GS_WARN_SIZE_ORDER;
    double ratio = ph->dl / ph->ds;
    if (ratio < 1.5 - 1e-12 || ratio > 3 + 1e-12) o->warnings |= GS_WARN_SIZE_RATIO;
    /* S <= 0 when ds >= dl: no segregation in this model's sense */
    o->S_from_closure = !(ph->percolation_length > 0);
    o->S = !o->S_from_closure ? ph->percolation_length
                              : ratio > 1 ? 0.26 * ph->ds * log(ratio) : 0;
    /* any fill: chord half-length L and centre height dc (units of R0 times
     * R), shear from the volume balance at x = 0 (docs/parameters.md) */
    double dc, L, area;
    gs_fill_chord(ph->fill, &dc, &L, &area);
    dc *= R;
    L *= R;
    o->gamma_dot = ph->fill == 0.5 ? w * (R * R / (d0 * d0) - 1)
                                   : w * ((L * L - 2 * dc * d0) / (d0 * d0) - 1);
    o->dbar = ph->mean * ph->ds + (1 - ph->mean) * ph->dl;
    o->D_from_closure = !(ph->diffusivity > 0);
    o->D = o->D_from_closure ? ph->diffusion_constant * o->gamma_dot * o->dbar * o->dbar
                             : ph->diffusivity;
    o->eps = d0 / L;
    o->lambda = ph->fill == 0.5 ? o->S * (1 - o->eps * o->eps) / (R * o->eps * o->eps * o->eps)
                                : o->S * o->gamma_dot / (w * d0);
    o->pe = w * d0 * d0 / o->D;
    o->lambda_pe = o->lambda * o->pe;
    o->froude = w * w * R / ph->gravity;
    if (o->froude < 1e-4) o->warnings |= GS_WARN_FR_LOW;
    if (o->froude > 1e-2) o->warnings |= GS_WARN_FR_HIGH;
    if (o->eps < 0.02 || o->eps > 0.25) o->warnings |= GS_WARN_EPS;
    o->layer_time = ph->fill == 0.5 ? gs_flow_layer_time(o->eps) / w
                                    : gs_flow_layer_time_fill(o->eps, ph->fill, 0) / w;
    o->surface_speed = ph->fill == 0.5 ? w * (R * R / d0 - d0) : o->gamma_dot * d0;
    o->rotation_period = 2 * M_PI / w;
    if (msg && len) msg[0] = 0;
    return GS_OK;
}

const char *gs_warning_text(unsigned bit)
{
    switch (bit) {
    case GS_WARN_FR_LOW:
        return "Froude number below 1e-4: the drum slumps (discrete avalanches), "
               "not the continuous flow the model assumes";
    case GS_WARN_FR_HIGH:
        return "Froude number above 1e-2: cataracting or centrifuging, the flat "
               "continuous flowing layer of the model does not hold";
    case GS_WARN_EPS:
        return "eps = delta0/R0 outside 0.02..0.25: the thin-layer kinematics are "
               "untested there (the paper covers 0.05..0.2)";
    case GS_WARN_SIZE_ORDER:
        return "ds >= dl: the 'small' species is not smaller; S = 0 (no percolation)";
    case GS_WARN_SIZE_RATIO:
        return "dl/ds outside 1.5..3: S = 0.26 ds ln(dl/ds) is applied in the paper "
               "only to size ratios 1.5 to 3 (mm-sized glass spheres)";
    }
    return NULL;
}

/*
 * delta0 = delta_ref (omega / omega_ref)^beta by least squares on the logs
 * (GSL's gsl_fit_linear): ln delta0 = ln delta_ref + beta ln(omega/omega_ref).
 * beta_err is the standard error of the slope (0 for two points).
 */
gs_status gs_fit_power_law(const double *omega, const double *delta0, int n, double omega_ref,
                           double *beta, double *delta_ref, double *beta_err)
{
    if (!omega || !delta0 || n < 2 || n > 1000 || !(omega_ref > 0)) return GS_EINVAL;
    double x[1000], y[1000];
    for (int i = 0; i < n; i++) {
        if (!(omega[i] > 0 && delta0[i] > 0)) return GS_EINVAL;
        x[i] = log(omega[i] / omega_ref);
        y[i] = log(delta0[i]);
    }
    double c0, c1, cov00, cov01, cov11, sumsq;
    if (gsl_fit_linear(x, 1, y, 1, (size_t)n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq))
        return GS_EINVAL;
    *beta = c1;
    *delta_ref = exp(c0);
    /* gsl's cov is scaled by the residual variance sumsq/(n - 2) */
    if (beta_err) *beta_err = n > 2 ? sqrt(cov11) : 0;
    return GS_OK;
}
