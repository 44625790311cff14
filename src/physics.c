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
 * Other laws (docs/model.md s.12), S replaced in Lambda and g(c) set:
 *   density (Xiao et al. 2016): S_D = C_D d |ln(rho_s/rho_l)|, g = +-1
 *   size-density (Duan et al. 2021): ds, g = A + B (1 - c)
 */
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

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
    ph->law = GS_LAW_SIZE;
    ph->rho_s = ph->rho_l = 0;
    ph->density_constant = 0;
    ph->law_coef[0] = ph->law_coef[1] = 0;
}

gs_status gs_law_named(int kind, const double *coef, double law[4])
{
    if (!law) return GS_EINVAL;
    double g[4] = {1, 0, 0, 0};
    switch (kind) {
    case GS_LAW_SIZE:
    case GS_LAW_DENSITY:
        break;
    case GS_LAW_SIZE_DENSITY: /* (1 - c_l)(A + B c_l) c_l = c (1 - c)(A + B (1 - c)) */
        if (!coef || !(fabs(coef[0] + coef[1]) <= 1e3) || !(fabs(coef[1]) <= 1e3))
            return GS_EINVAL;
        g[0] = coef[0] + coef[1];
        g[1] = -coef[1];
        break;
    case GS_LAW_POLY:
        if (!coef) return GS_EINVAL;
        for (int k = 0; k < 4; k++) {
            if (!(fabs(coef[k]) <= 1e3)) return GS_EINVAL;
            g[k] = coef[k];
        }
        break;
    default:
        return GS_EINVAL;
    }
    memcpy(law, g, sizeof g);
    return GS_OK;
}

static double law_at(const double *a, double c) { return a[0] + c * (a[1] + c * (a[2] + c * a[3])); }

int gs_law_no_segregation(const double law[4], double *cstar, int max)
{
    /* g on 3000 intervals of [0, 1], each strict sign change refined by
     * bisection; a zero exactly at a node counts when g has opposite signs
     * at the nodes either side (a double root, where g keeps its sign, is
     * no change of direction) */
    enum { NG = 3000 };
    int n = 0;
    for (int i = 0; i < NG; i++) {
        double a = (double)i / NG, b = (double)(i + 1) / NG;
        double ga = law_at(law, a), gb = law_at(law, b), r = -1;
        if ((ga < 0 && gb > 0) || (ga > 0 && gb < 0)) {
            for (int it = 0; it < 60 && b - a > 1e-15; it++) {
                double m = 0.5 * (a + b), gm = law_at(law, m);
                if (gm == 0) { a = b = m; break; }
                if ((gm < 0) == (ga < 0)) { a = m; ga = gm; }
                else b = m;
            }
            r = 0.5 * (a + b);
        } else if (gb == 0 && i + 1 < NG) {
            double gn = law_at(law, (double)(i + 2) / NG);
            if ((ga < 0 && gn > 0) || (ga > 0 && gn < 0)) r = b;
        }
        if (r > 0 && r < 1) {
            if (cstar && n < max) cstar[n] = r;
            n++;
        }
    }
    return n;
}

#define bad gs_range_msg

/* The inputs of the segregation law (docs/model.md s.12). */
static gs_status law_inputs(const gs_physical *ph, char *msg, size_t len)
{
    if (!(ph->law >= GS_LAW_POLY && ph->law <= GS_LAW_SIZE_DENSITY))
        return bad(msg, len, "law", ph->law, "0 (poly), 1 (size), 2 (density), 3 (size-density)");
    int need_rho = ph->law == GS_LAW_DENSITY, has_rho = ph->rho_s != 0 || ph->rho_l != 0;
    if (need_rho || has_rho) {
        if (!(ph->rho_s > 0 && ph->rho_s < 1e5))
            return bad(msg, len, "rho_s", ph->rho_s, "0 < rho_s < 1e5 kg/m^3");
        if (!(ph->rho_l > 0 && ph->rho_l < 1e5))
            return bad(msg, len, "rho_l", ph->rho_l, "0 < rho_l < 1e5 kg/m^3");
    }
    if (ph->law == GS_LAW_DENSITY) {
        if (!(fabs(ph->dl - ph->ds) <= 1e-9 * ph->ds))
            return bad(msg, len, "dl", ph->dl,
                       "dl = ds (the density law is for equal sizes; size-density for both)");
        if (!(ph->percolation_length > 0) &&
            !(ph->density_constant > 0 && ph->density_constant < 10))
            return bad(msg, len, "density_constant", ph->density_constant,
                       "0 < C_D < 10, required by the density law unless S_D is given as "
                       "percolation_length (granseg has no default: docs/model.md s.12)");
    } else if (ph->density_constant != 0)
        return bad(msg, len, "density_constant", ph->density_constant,
                   "0 (C_D is used only by the density law)");
    if (ph->law == GS_LAW_SIZE_DENSITY) {
        double g[4];
        if (!(fabs(ph->law_coef[0] + ph->law_coef[1]) <= 1e3))
            return bad(msg, len, "law_coef[0] + law_coef[1]", ph->law_coef[0] + ph->law_coef[1],
                       "|A + B| <= 1e3");
        if (gs_law_named(GS_LAW_SIZE_DENSITY, ph->law_coef, g) != GS_OK)
            return bad(msg, len, "law_coef[1]", ph->law_coef[1], "|B| <= 1e3");
        if (ph->percolation_length > 0)
            return bad(msg, len, "percolation_length", ph->percolation_length,
                       "0 (the size-density law's length is ds; A and B carry S)");
    }
    return GS_OK;
}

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
        return bad(msg, len, "diffusivity", ph->diffusivity,
                   "0 (from the closure) or 0 < D < 1 m^2/s");
    if (!(ph->percolation_length >= 0 && ph->percolation_length < 1))
        return bad(msg, len, "percolation_length", ph->percolation_length,
                   "0 (from the closure) or 0 < S < 1 m");
    if (!(ph->diffusion_constant > 0 && ph->diffusion_constant < 10))
        return bad(msg, len, "diffusion_constant", ph->diffusion_constant, "0 < C < 10");
    if (!(ph->mean > 0 && ph->mean < 1)) return bad(msg, len, "mean", ph->mean, "0 < mean < 1");
    if (!(ph->gravity > 0)) return bad(msg, len, "gravity", ph->gravity, "g > 0");
    if (!(ph->fill >= 0.05 && ph->fill <= 0.95))
        return bad(msg, len, "fill", ph->fill, "0.05 <= fill <= 0.95");
    gs_status st = law_inputs(ph, msg, len);
    if (st != GS_OK) return st;
    double R = ph->radius, w = ph->omega, d0 = ph->delta0;
    o->warnings = 0;
    double ratio = ph->dl / ph->ds;
    int sizelaw = ph->law == GS_LAW_SIZE || ph->law == GS_LAW_POLY;
    if (sizelaw && ph->ds >= ph->dl) o->warnings |= GS_WARN_SIZE_ORDER; /* S = 0 */
    if (sizelaw && (ratio < 1.5 - 1e-12 || ratio > 3 + 1e-12)) o->warnings |= GS_WARN_SIZE_RATIO;
    if (sizelaw && ph->rho_s != ph->rho_l) o->warnings |= GS_WARN_DENSITY_IGNORED;
    /* the length in Lambda and g(c) (docs/model.md s.12); S <= 0 when ds >=
     * dl under the size law: no segregation in this model's sense */
    o->S_from_closure = !(ph->percolation_length > 0);
    double g1[4] = {1, 0, 0, 0};
    memcpy(o->law, g1, sizeof g1);
    if (sizelaw)
        o->S = !o->S_from_closure ? ph->percolation_length
                                  : ratio > 1 ? 0.26 * ph->ds * log(ratio) : 0;
    else if (ph->law == GS_LAW_DENSITY) { /* S_D, the sign in g: species s sinks when heavier */
        o->S = !o->S_from_closure ? ph->percolation_length
                                  : ph->density_constant * ph->ds * fabs(log(ph->rho_s / ph->rho_l));
        if (ph->rho_s < ph->rho_l) o->law[0] = -1;
    } else { /* size-density: Lambda from ds, g = A + B (1 - c) */
        o->S = ph->ds;
        o->S_from_closure = 0;
        gs_law_named(GS_LAW_SIZE_DENSITY, ph->law_coef, o->law);
    }
    o->c_star = NAN;
    double cs;
    if (gs_law_no_segregation(o->law, &cs, 1) > 0) o->c_star = cs;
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
    case GS_WARN_DENSITY_IGNORED:
        return "rho_s != rho_l: the size law ignores the densities (--law density or "
               "size-density takes them into account)";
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
    int spread = 0; /* a slope needs two speeds at least */
    for (int i = 1; i < n; i++) spread |= omega[i] != omega[0];
    if (!spread) return GS_EINVAL;
    double c0, c1, cov00, cov01, cov11, sumsq;
    if (gsl_fit_linear(x, 1, y, 1, (size_t)n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq))
        return GS_EINVAL;
    *beta = c1;
    *delta_ref = exp(c0);
    /* gsl's cov is scaled by the residual variance sumsq/(n - 2) */
    if (beta_err) *beta_err = n > 2 ? sqrt(cov11) : 0;
    return GS_OK;
}

/* ---- eq. 2.3 fitted to a measured surface velocity ---- */

typedef struct {
    const double *x, *u;
    size_t n;
    double omega, radius;
} fit_data;

/* residuals of u(x, 0) = omega R0 (1/e - e) sqrt(1 - x^2/R0^2), e = delta0/R0
 * (the scaled unknown keeps the problem well conditioned) */
static int f23(const gsl_vector *p, void *data, gsl_vector *f)
{
    const fit_data *d = data;
    double e = gsl_vector_get(p, 0);
    for (size_t i = 0; i < d->n; i++) {
        double q = 1 - d->x[i] * d->x[i] / (d->radius * d->radius);
        double model = d->omega * d->radius * (1 / e - e) * sqrt(q > 0 ? q : 0);
        gsl_vector_set(f, i, model - d->u[i]);
    }
    return GSL_SUCCESS;
}

static int df23(const gsl_vector *p, void *data, gsl_matrix *J)
{
    const fit_data *d = data;
    double e = gsl_vector_get(p, 0);
    for (size_t i = 0; i < d->n; i++) {
        double q = 1 - d->x[i] * d->x[i] / (d->radius * d->radius);
        gsl_matrix_set(J, i, 0, d->omega * d->radius * (-1 / (e * e) - 1) * sqrt(q > 0 ? q : 0));
    }
    return GSL_SUCCESS;
}

/* Least squares of eq. 2.3 (GSL's trust-region nonlinear least squares,
 * started off the linear estimate of A = R0^2/delta0 - delta0). */
gs_status gs_fit_surface_velocity(const double *x, const double *u, size_t n, double omega,
                                  double radius, double *delta0, double *delta0_err,
                                  double *rms, char *msg, size_t len)
{
    if (!x || !u || !delta0) return GS_EINVAL;
    if (n < 3) {
        if (msg) snprintf(msg, len, "too few surface points to fit eq. 2.3 (%zu; at least 3)", n);
        return GS_EINVAL;
    }
    if (!(omega > 0) || !(radius > 0)) {
        if (msg) snprintf(msg, len, "eq. 2.3 needs omega > 0 and R0 > 0 (got %g, %g)", omega,
                          radius);
        return GS_EINVAL;
    }
    double R = radius, sg = 0, sug = 0;
    for (size_t i = 0; i < n; i++)
        if (!(fabs(x[i]) < R)) {
            if (msg)
                snprintf(msg, len, "surface point x = %g is outside the drum: accepted |x| < R0 "
                         "= %g", x[i], R);
            return GS_EINVAL;
        }
    for (size_t i = 0; i < n; i++) {
        double g = sqrt(1 - x[i] * x[i] / (R * R));
        sg += g * g;
        sug += u[i] * g;
    }
    double A = sug / (omega * sg);
    if (!(A > 0)) {
        if (msg)
            snprintf(msg, len, "the surface flows uphill (mean u < 0): is the frame or the "
                               "rotation reversed?");
        return GS_EINVAL;
    }
    double d0 = (-A + sqrt(A * A + 4 * R * R)) / 2;
    fit_data fd = {x, u, n, omega, R};
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = f23;
    fdf.df = df23;
    fdf.n = n;
    fdf.p = 1;
    fdf.params = &fd;
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *ws =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, n, 1);
    gsl_vector *p0 = gsl_vector_alloc(1);
    gsl_matrix *cov = gsl_matrix_alloc(1, 1);
    if (!ws || !p0 || !cov) {
        if (ws) gsl_multifit_nlinear_free(ws);
        if (p0) gsl_vector_free(p0);
        if (cov) gsl_matrix_free(cov);
        return GS_ENOMEM;
    }
    /* start off the linear estimate: started on the minimum itself the
     * trust region rejects every step and never meets the step test */
    gsl_vector_set(p0, 0, 0.8 * d0 / R);
    gsl_multifit_nlinear_init(p0, &fdf, ws);
    int info;
    int st = gsl_multifit_nlinear_driver(200, 1e-9, 1e-9, 0.0, NULL, NULL, &info, ws);
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(ws), 0.0, cov);
    gsl_vector *res = gsl_multifit_nlinear_residual(ws);
    double chi2;
    gsl_blas_ddot(res, res, &chi2);
    double d = R * gsl_vector_get(gsl_multifit_nlinear_position(ws), 0);
    *delta0 = d;
    if (delta0_err)
        *delta0_err = R * sqrt(gsl_matrix_get(cov, 0, 0) * chi2 / (double)(n > 1 ? n - 1 : 1));
    if (rms) *rms = sqrt(chi2 / (double)n);
    gsl_matrix_free(cov);
    gsl_vector_free(p0);
    gsl_multifit_nlinear_free(ws);
    /* the start is often the minimum already: the trust region then reports
     * no progress, which is convergence here */
    if ((st != GSL_SUCCESS && st != GSL_ENOPROG) || !(d > 0 && d < R)) {
        if (msg) snprintf(msg, len, "the fit of eq. 2.3 failed (%s, delta0 = %g m)",
                          gsl_strerror(st), d);
        return GS_ECONV;
    }
    return GS_OK;
}
