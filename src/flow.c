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
    gs_flow_init_fill(f, eps, 0.5);
}

/* Centre height d and chord half-length L of fill fraction fill:
 * fill = (theta - sin theta) / (2 pi), d = cos(theta/2), L = sin(theta/2).
 * fill = 0.5 gives d = 0, L = 1 exactly. */
void gs_fill_chord(double fill, double *d, double *L, double *area)
{
    if (fill == 0.5) {
        *d = 0;
        *L = 1;
        *area = 0.5 * M_PI;
        return;
    }
    /* the bisection costs ~100 sines; callers (the plot code, per pixel)
     * ask for the same fill again and again: remember the last one */
    static _Thread_local double last_fill = -1, last_d, last_L;
    if (fill != last_fill) {
        double lo = 0, hi = 2 * M_PI;
        for (int it = 0; it < 200 && hi - lo > 1e-16; it++) {
            double m = 0.5 * (lo + hi);
            if ((m - sin(m)) / (2 * M_PI) < fill) lo = m; else hi = m;
        }
        double th = 0.5 * (lo + hi);
        last_d = cos(0.5 * th);
        last_L = sin(0.5 * th);
        last_fill = fill;
    }
    *d = last_d;
    *L = last_L;
    *area = M_PI * fill; /* (theta - sin theta) / 2 */
}

void gs_flow_init_fill(gs_flow *f, double eps, double fill)
{
    f->eps = eps;
    f->fill = fill;
    f->half = fill == 0.5;
    gs_fill_chord(fill, &f->d, &f->L, &f->area);
    f->d0 = eps * f->L;
    if (f->half) {
        f->k = 1.0 / (eps * eps);
        f->gam = (1.0 - eps * eps) / (eps * eps);
        f->omega_l = (1.0 - eps * eps) / eps;
    } else {
        f->k = (f->L * f->L - 2 * f->d * f->d0) / (f->d0 * f->d0);
        f->gam = f->k - 1;
        f->omega_l = f->gam / sqrt(f->k);
    }
    f->sk = 1.0 / f->omega_l;
    f->tl = M_PI / f->omega_l;
    f->rmin = f->d < -f->d0 ? -f->d - f->d0 : 0;
    /* above half full the layer keeps a depth delta(L) = -2d/k at the chord
     * ends; the streamlines psi in (psiL, 0) leave it through the end
     * segment x = L: labels X in (L, L + W] (docs/method.md s.9) */
    f->psiL = 0;
    f->W = 0;
    if (!f->half && f->d < 0) {
        double dL = -2 * f->d / f->k;
        f->psiL = -0.5 * f->gam * dL * dL;
        f->W = 0.05 * f->L;
    }
    /* X* where the bed time T_bed(X) has its minimum (d < -d0 only):
     * dT/dX has the sign of X^2/q + delta + d, increasing in X */
    f->xstar = 0;
    if (!f->half && f->d < -f->d0) {
        double lo = 0, hi = f->L;
        for (int it = 0; it < 200; it++) {
            double m = 0.5 * (lo + hi);
            if (m * m / (gs_flow_pdepth(f, m) + f->d) + gs_flow_depth(f, m) + f->d < 0)
                lo = m;
            else
                hi = m;
        }
        f->xstar = 0.5 * (lo + hi);
    }
}

/* p(x) = q(x) - d = k delta(x), q = sqrt(d^2 + k (L^2 - x^2)), computed
 * without cancellation for either sign of d. */
/* p from a = L^2 - x^2 given without cancellation. */
static double pdepth_a(const gs_flow *f, double a)
{
    if (a < 0) a = 0;
    double q = sqrt(f->d * f->d + f->k * a);
    return f->d > 0 ? f->k * a / (q + f->d) : q - f->d;
}

double gs_flow_pdepth(const gs_flow *f, double x)
{
    double a = f->L * f->L - x * x;
    if (a < 0) a = 0;
    double q = sqrt(f->d * f->d + f->k * a);
    return f->d > 0 ? f->k * a / (q + f->d) : q - f->d;
}

/* Layer depth delta(x) = p(x)/k; at fill 0.5 the old eps sqrt(1 - x^2). */
double gs_flow_depth(const gs_flow *f, double x)
{
    if (f->half) {
        double q = 1.0 - x * x;
        return f->eps * sqrt(q > 0 ? q : 0);
    }
    return gs_flow_pdepth(f, x) / f->k;
}

/* Height above the layer bottom of streamline X at x (|x| <= X):
 * eta^2 = delta(x)^2 - delta(X)^2 = (X^2 - x^2)(delta(x) + delta(X))/(q(x) + q(X)). */
static double eta_of(const gs_flow *f, double X, double x)
{
    double a = X * X - x * x;
    if (a <= 0) return 0;
    double px = gs_flow_pdepth(f, x), pX = gs_flow_pdepth(f, X);
    return sqrt(a * (px + pX) / (f->k * (px + pX + 2 * f->d)));
}

/* ds/dphi / sk on streamline X at phase phi (x = -X cos phi):
 * g = sqrt((q(x) + q(X)) / (q(x) + q(X) - 2 d)); g = 1 when d = 0. */
/* psi of an end streamline X > L. */
static double psi_end(const gs_flow *f, double X)
{
    double t = 1 - (X - f->L) / f->W;
    return f->psiL * (t > 0 ? t : 0);
}

/* Height above the layer bottom at x of the end streamline X > L. */
static double eta_end(const gs_flow *f, double X, double x)
{
    double dl = gs_flow_depth(f, x), e2 = dl * dl + 2 * psi_end(f, X) / f->gam;
    return sqrt(e2 > 0 ? e2 : 0);
}

/* The same at x = -L cos(phi) without cancellation near the chord ends:
 * eta^2 = (delta^2 - delta_L^2) + delta_L^2 (X - L)/W, with
 * delta - delta_L = (L^2 - x^2)/(q(x) + q(L)), L^2 - x^2 = L^2 sin^2 phi. */
static double eta_end_phi(const gs_flow *f, double X, double phi)
{
    double a = f->L * sin(phi);
    a *= a;
    double px = pdepth_a(f, a), pL = -2 * f->d, dL = pL / f->k;
    double t = (X - f->L) / f->W;
    double e2 = a * (px / f->k + dL) / (px + pL + 2 * f->d) + dL * dL * (t < 1 ? t : 1);
    return sqrt(e2 > 0 ? e2 : 0);
}

/* Exit point of streamline X from the layer: (X, -delta(X)) on the layer
 * bottom, or for X > L the point (L, d + sqrt(d^2 + 2 psi)) of the end
 * segment where the bed circle of the same psi crosses x = L. */
static void exit_point(const gs_flow *f, double X, double *xe, double *ze)
{
    if (X <= f->L) {
        *xe = X;
        *ze = -gs_flow_depth(f, X);
        return;
    }
    double q = f->d * f->d + 2 * psi_end(f, X);
    *xe = f->L;
    *ze = f->d + sqrt(q > 0 ? q : 0);
}

static double gfun(const gs_flow *f, double X, double pX, double phi)
{
    if (X > f->L) { /* end streamline: x = -L cos(phi), dx = L sin(phi) dphi */
        double e = eta_end_phi(f, X, phi);
        return e > 0 ? f->L * sin(phi) / (f->sk * f->gam * e) : 0;
    }
    double sp = X * sin(phi);
    double px = pdepth_a(f, (f->L * f->L - X * X) + sp * sp);
    double den = px + pX;
    if (den <= 0) return 0; /* only at the end point of X = L, d > 0 */
    return sqrt((den + 2 * f->d) / den);
}

/* Gauss-Kronrod 7-15 (QUADPACK nodes), adaptive. */
static const double xgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
static const double wgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
static const double wg[4] = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

static double gk_rule(const gs_flow *f, double X, double pX, double a, double b,
                      double *err)
{
    double c = 0.5 * (a + b), h = 0.5 * (b - a);
    double fc = gfun(f, X, pX, c), rk = wgk[7] * fc, rg = wg[3] * fc;
    for (int j = 0; j < 7; j++) {
        double v = gfun(f, X, pX, c - h * xgk[j]) + gfun(f, X, pX, c + h * xgk[j]);
        rk += wgk[j] * v;
        if (j % 2 == 1) rg += wg[j / 2] * v;
    }
    *err = fabs(rk - rg) * h;
    return rk * h;
}

/* Bisect until the Kronrod-Gauss difference is below the absolute tol
 * (halved with each bisection, so the total error stays below tol). */
static double gk_adapt(const gs_flow *f, double X, double pX, double a, double b,
                       double whole, double err, double tol, int depth, int *budget)
{
    if (err <= tol || depth >= 40 || *budget <= 0) return whole;
    --*budget;
    double c = 0.5 * (a + b), e1, e2;
    double r1 = gk_rule(f, X, pX, a, c, &e1), r2 = gk_rule(f, X, pX, c, b, &e2);
    return gk_adapt(f, X, pX, a, c, r1, e1, 0.5 * tol, depth + 1, budget) +
           gk_adapt(f, X, pX, c, b, r2, e2, 0.5 * tol, depth + 1, budget);
}

static double gk_int(const gs_flow *f, double X, double pX, double a, double b)
{
    double err, r = gk_rule(f, X, pX, a, b, &err);
    int budget = 500; /* bisections: bounds the cost where round-off wins */
    return gk_adapt(f, X, pX, a, b, r, err, 1e-14 * (b - a) + 1e-14 * fabs(r), 0, &budget);
}

/* Time from phase pa to pb in the layer on streamline X. */
double gs_flow_layer_dt(const gs_flow *f, double X, double pa, double pb)
{
    if (pb <= pa) return 0;
    if (f->half || f->d == 0) return f->sk * (pb - pa);
    return f->sk * gk_int(f, X, gs_flow_pdepth(f, X), pa, pb);
}

/* Layer crossing time of streamline X: sk * 2 * int_0^{pi/2} g (g is
 * symmetric about pi/2); pi eps/(1 - eps^2) at fill 0.5. */
double gs_flow_tl(const gs_flow *f, double X)
{
    if (f->half) return f->tl;
    return 2 * gs_flow_layer_dt(f, X, 0, 0.5 * M_PI);
}

double gs_flow_layer_time_fill(double eps, double fill, double X)
{
    gs_flow f;
    gs_flow_init_fill(&f, eps, fill);
    return gs_flow_tl(&f, X * f.L);
}

double gs_flow_layer_depth(double eps, double fill, double x)
{
    gs_flow f;
    gs_flow_init_fill(&f, eps, fill);
    return gs_flow_depth(&f, x);
}

/* delta(X) from a streamline's psi = -gam delta(X)^2 / 2 back to X:
 * X^2 = L^2 - k delta^2 - 2 d delta. */
static double X_of_dX(const gs_flow *f, double dX)
{
    double X2 = f->L * f->L - f->k * dX * dX - 2 * f->d * dX;
    return X2 > 0 ? sqrt(X2) : 0;
}

/* Radius of the bed circle of streamline X: r^2 = 1 - gam delta(X)^2. */
double gs_flow_radius(const gs_flow *f, double X)
{
    if (f->half)
        return sqrt(f->eps * f->eps + (1.0 - f->eps * f->eps) * X * X);
    double xe, ze;
    exit_point(f, X, &xe, &ze);
    return hypot(xe, ze - f->d);
}

/* Streamline X of the bed circle of radius r >= rmin (-1 for a ring). */
double gs_flow_X_of_r(const gs_flow *f, double r)
{
    if (f->half) {
        double X2 = (r * r - f->eps * f->eps) / (1 - f->eps * f->eps);
        return sqrt(X2 > 0 ? X2 : 0);
    }
    if (r < f->rmin) return -1;
    double psi = 0.5 * (r * r - 1);
    if (psi > f->psiL) return f->L + f->W * (1 - psi / f->psiL);
    double q = (1 - r * r) / f->gam;
    double X = X_of_dX(f, sqrt(q > 0 ? q : 0));
    return X > f->L ? f->L : X;
}

/* dpsi/dX = gam delta(X) X / q(X), the area element per unit s. */
double gs_flow_dpsi(const gs_flow *f, double X)
{
    if (f->half) return (1 - f->eps * f->eps) * X;
    if (X > f->L) return -f->psiL / f->W;
    double p = gs_flow_pdepth(f, X);
    return f->gam * (p / f->k) * X / (p + f->d);
}

/* Layer point at phase phi of streamline X. */
void gs_flow_layer_point(const gs_flow *f, double X, double phi, double *x, double *z)
{
    if (X > f->L) {
        *x = -f->L * cos(phi);
        *z = -gs_flow_depth(f, *x) + eta_end(f, X, *x);
        return;
    }
    *x = -X * cos(phi);
    *z = -gs_flow_depth(f, *x) + eta_of(f, X, *x);
}

/* Bed point a time sb after leaving the layer on streamline X. */
void gs_flow_bed_point(const gs_flow *f, double X, double sb, double *x, double *z)
{
    double xe, ze, r = gs_flow_radius(f, X);
    exit_point(f, X, &xe, &ze);
    double th = atan2(ze - f->d, xe) - sb;
    *x = r * cos(th);
    *z = f->d + r * sin(th);
}

double gs_flow_layer_time(double eps) { return M_PI * eps / (1.0 - eps * eps); }

static double exit_angle(const gs_flow *f, double X)
{
    double q = 1.0 - X * X;
    return -atan2(f->eps * sqrt(q > 0 ? q : 0), X);
}

double gs_flow_tbed(const gs_flow *f, double X)
{
    if (!f->half) {
        double xe, ze;
        exit_point(f, X, &xe, &ze);
        return M_PI + 2.0 * atan2(ze - f->d, xe);
    }
    return M_PI + 2.0 * exit_angle(f, X);
}

double gs_flow_period(const gs_flow *f, double X)
{
    return gs_flow_tl(f, X) + gs_flow_tbed(f, X);
}

/* X in [a, b] with T_bed(X) = tau, T_bed monotone there (bisection). */
double gs_flow_X_of_tbed_in(const gs_flow *f, double tau, double a, double b)
{
    double ta = gs_flow_tbed(f, a), tb = gs_flow_tbed(f, b);
    if ((ta - tau) * (tb - tau) > 0) return -1;
    int up = tb > ta;
    for (int it = 0; it < 100 && b - a > 1e-17; it++) {
        double m = 0.5 * (a + b);
        if ((gs_flow_tbed(f, m) < tau) == up) a = m; else b = m;
    }
    return 0.5 * (a + b);
}

double gs_flow_X_of_tbed(const gs_flow *f, double tau)
{
    if (!f->half) return gs_flow_X_of_tbed_in(f, tau, f->xstar, f->L);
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

/* Phase phi in [0, pi] at layer time s of streamline X (safeguarded Newton). */
double gs_flow_phase(const gs_flow *f, double X, double s)
{
    double tl = gs_flow_tl(f, X);
    if (f->half || f->d == 0) return s * f->omega_l;
    double p0 = 0, p1 = M_PI;
    if (s <= 0) return p0;
    if (s >= tl) return p1;
    double lo = p0, hi = p1, ph = p0 + (p1 - p0) * s / tl, pX = gs_flow_pdepth(f, X);
    for (int it = 0; it < 100; it++) {
        double F = gs_flow_layer_dt(f, X, p0, ph) - s;
        if (F < 0) lo = ph; else hi = ph;
        double nph = ph - F / (f->sk * gfun(f, X, pX, ph));
        if (!(nph > lo && nph < hi)) nph = 0.5 * (lo + hi);
        if (fabs(nph - ph) < 1e-15 || hi - lo < 1e-15) { ph = nph; break; }
        ph = nph;
    }
    return ph;
}

void gs_flow_point(const gs_flow *f, double X, double s, double *x, double *z)
{
    if (!f->half) {
        double tl = gs_flow_tl(f, X);
        if (s < tl) gs_flow_layer_point(f, X, gs_flow_phase(f, X, s), x, z);
        else gs_flow_bed_point(f, X, s - tl, x, z);
        return;
    }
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
    if (!f->half) return fabs(x) < f->L && z > -gs_flow_depth(f, x);
    return z > -depth(f->eps, x);
}

/* Ring coordinates of a point inside r < rmin: radius and the time s in
 * [0, 2 pi) of clockwise rotation from the top of the circle. */
void gs_flow_ring_coords(const gs_flow *f, double x, double z, double *r, double *s)
{
    *r = hypot(x, z - f->d);
    double sv = 0.5 * M_PI - atan2(z - f->d, x);
    if (sv < 0) sv += 2 * M_PI;
    if (sv >= 2 * M_PI) sv -= 2 * M_PI;
    *s = sv;
}

/* Bed point (x, z): its label X (clamped to [0, Xmax]; a ring point is the
 * caller's to catch first) and the time since it left the layer, measured
 * clockwise about the drum centre from its streamline's exit point. */
static double bed_coords(const gs_flow *f, double x, double z, double Xmax, double *X)
{
    double XX = gs_flow_X_of_r(f, hypot(x, z - f->d));
    if (XX < 0) XX = 0;
    if (XX > Xmax) XX = Xmax;
    *X = XX;
    double xe, ze;
    exit_point(f, XX, &xe, &ze);
    double sb = atan2(ze - f->d, xe) - atan2(z - f->d, x);
    while (sb < 0) sb += 2 * M_PI;
    while (sb >= 2 * M_PI) sb -= 2 * M_PI;
    double tb = gs_flow_tbed(f, XX);
    if (sb > tb) sb = (sb - tb < 2 * M_PI - sb) ? tb : 0;
    return sb;
}

/* Streamline X of (x, z) and, in the bed, the time sb since it left the
 * layer (s is then tl(X) + sb); no quadrature: 1 in the layer, 0 in the bed. */
int gs_flow_label(const gs_flow *f, double x, double z, double *X, double *sb)
{
    double Xmax = f->psiL < 0 ? f->L + f->W : f->L * (1 - 1e-13);
    if (gs_flow_in_layer(f, x, z)) {
        double dl = gs_flow_depth(f, x), dX2 = (-z) * (2 * dl + z);
        double psi = -0.5 * f->gam * dX2;
        if (psi > f->psiL) {
            *X = f->L + f->W * (1 - psi / f->psiL);
            return 1;
        }
        double XX = X_of_dX(f, sqrt(dX2 > 0 ? dX2 : 0));
        if (XX < fabs(x)) XX = fabs(x);
        *X = XX > Xmax ? Xmax : XX;
        return 1;
    }
    *sb = bed_coords(f, x, z, Xmax, X);
    return 0;
}

static void coords_general(const gs_flow *f, double x, double z, double *X, double *s)
{
    double Xmax = f->psiL < 0 ? f->L + f->W : f->L * (1 - 1e-13);
    if (gs_flow_in_layer(f, x, z)) {
        double dl = gs_flow_depth(f, x);
        double dX2 = (-z) * (2 * dl + z); /* delta^2 - eta^2, eta = z + delta */
        double psi = -0.5 * f->gam * dX2;
        if (psi > f->psiL) { /* an end streamline */
            *X = f->L + f->W * (1 - psi / f->psiL);
            double q = -x / f->L;
            q = q > 1 ? 1 : (q < -1 ? -1 : q);
            *s = gs_flow_layer_dt(f, *X, 0, acos(q));
            return;
        }
        double XX = X_of_dX(f, sqrt(dX2 > 0 ? dX2 : 0));
        if (XX < fabs(x)) XX = fabs(x);
        if (XX > Xmax) XX = Xmax;
        *X = XX;
        if (XX <= 0) { *s = 0.5 * gs_flow_tl(f, 0); return; }
        double q = -x / XX;
        q = q > 1 ? 1 : (q < -1 ? -1 : q);
        *s = gs_flow_layer_dt(f, XX, 0, acos(q));
        return;
    }
    double sb = bed_coords(f, x, z, Xmax, X);
    *s = gs_flow_tl(f, *X) + sb;
}

void gs_flow_coords(const gs_flow *f, double x, double z, double *X, double *s)
{
    if (!f->half) { coords_general(f, x, z, X, s); return; }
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

void gs_flow_velocity_f(const gs_flow *f, double x, double z, double *u, double *w)
{
    if (f->half) { gs_flow_velocity(f->eps, x, z, u, w); return; }
    if (gs_flow_in_layer(f, x, z)) {
        double p = gs_flow_pdepth(f, x);
        *u = f->gam * (z + p / f->k);
        *w = f->gam * z * x / (p + f->d); /* -gam z delta'(x), delta' = -x/q */
    } else {
        *u = z - f->d;
        *w = -x;
    }
}

void gs_flow_velocity_fill(double eps, double fill, double x, double z, double *u,
                           double *w)
{
    gs_flow f;
    gs_flow_init_fill(&f, eps, fill);
    gs_flow_velocity_f(&f, x, z, u, w);
}

void gs_flow_advance_f(const gs_flow *f, double x, double z, double t, double *xo,
                       double *zo)
{
    if (!f->half && hypot(x, z - f->d) < f->rmin) { /* rigid ring */
        double r, s;
        gs_flow_ring_coords(f, x, z, &r, &s);
        double th = 0.5 * M_PI - (s + t);
        *xo = r * cos(th);
        *zo = f->d + r * sin(th);
        return;
    }
    double X, s;
    gs_flow_coords(f, x, z, &X, &s);
    double T = gs_flow_period(f, X);
    s = fmod(s + t, T);
    if (s < 0) s += T;
    gs_flow_point(f, X, s, xo, zo);
}

void gs_flow_advance_fill(double eps, double fill, double x, double z, double t,
                          double *xo, double *zo)
{
    gs_flow f;
    gs_flow_init_fill(&f, eps, fill);
    gs_flow_advance_f(&f, x, z, t, xo, zo);
}

/* RK4 with the step split at the layer bottom, for any fill (see below). */
static void rk4_step_f(const gs_flow *f, int layer, double h, double *x, double *z);

static int in_layer_ext(const gs_flow *f, double x, double z)
{
    return fabs(x) < f->L && z > -gs_flow_depth(f, x);
}

static void vel_region_f(const gs_flow *f, int layer, double x, double z, double *u,
                         double *w)
{
    if (layer) {
        double p = gs_flow_pdepth(f, x);
        *u = f->gam * (z + p / f->k);
        *w = f->gam * z * x / (p + f->d);
    } else {
        *u = z - f->d;
        *w = -x;
    }
}

static void rk4_step_f(const gs_flow *f, int layer, double h, double *x, double *z)
{
    double k1u, k1w, k2u, k2w, k3u, k3w, k4u, k4w;
    vel_region_f(f, layer, *x, *z, &k1u, &k1w);
    vel_region_f(f, layer, *x + 0.5 * h * k1u, *z + 0.5 * h * k1w, &k2u, &k2w);
    vel_region_f(f, layer, *x + 0.5 * h * k2u, *z + 0.5 * h * k2w, &k3u, &k3w);
    vel_region_f(f, layer, *x + h * k3u, *z + h * k3w, &k4u, &k4w);
    *x += h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    *z += h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
}

void gs_flow_rk4_f(const gs_flow *f, double x, double z, double t, int nsteps,
                   double *xo, double *zo)
{
    double h = t / nsteps;
    int layer = in_layer_ext(f, x, z);
    for (int n = 0; n < nsteps; n++) {
        double rem = h;
        for (int split = 0; split < 4 && rem > 0; split++) {
            double x1 = x, z1 = z;
            rk4_step_f(f, layer, rem, &x1, &z1);
            if (in_layer_ext(f, x1, z1) == layer) { x = x1; z = z1; rem = 0; break; }
            double lo = 0, hi = rem;
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (lo + hi), xm = x, zm = z;
                rk4_step_f(f, layer, mid, &xm, &zm);
                if (in_layer_ext(f, xm, zm) == layer) lo = mid; else hi = mid;
            }
            rk4_step_f(f, layer, hi, &x, &z);
            rem -= hi;
            layer = !layer;
        }
    }
    *xo = x;
    *zo = z;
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
