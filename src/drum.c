/*
 * drum.c -- non-circular convex drums (issue 16; docs/model.md s.14,
 * docs/method.md s.14): the shape, the chord and the kinematics for both
 * methods, and the drum-frame method (method 0).
 *
 * Any drum, any fill: the chord z = h(t), -xl(t) < x < xr(t), cuts off the
 * filled area; the lens is the root of kk del^2 - 2 h del = (x + xl)(xr -
 * x), kk from the circle of radius R0 at the same fill, and psi_rel =
 * gam ((z-h)^2/2 + del (z-h)) + (h^2 + P - z^2)/2 in the layer (lens,
 * psi_layer); above the chord the drum is empty.  The layer-fitted method
 * (drumlayer.c) takes every case; the drum-frame method below only the
 * mirror one:
 *
 * Model of the mirror case (dimensionless, lengths by the circumradius R0,
 * time by 1/omega): the drum D (a convex, centrally symmetric polygon with
 * its centroid on the rotation axis), half full, turns clockwise; the free
 * surface is the chord z = 0 through the axis, -L(t) < x < L(t); the layer
 * is -delta < z < 0 with
 *     delta(x, t) = eps sqrt(L(t)^2 - x^2),   gam = (1 - eps^2) / eps^2,
 * u = gam (z + delta), w = -gam z d(delta)/dx, and the bed turns rigidly,
 * (u, w) = (z, -x).  With psi the stream function (u = psi_z, w = -psi_x),
 * the flow relative to the drum has
 *     psi_rel = gam (z^2/2 + delta z) + (L^2 - x^2 - z^2) / 2   in the layer,
 *     psi_rel = 0                                                in the bed,
 * continuous across z = -delta (that is the volume balance), zero on the
 * wall except where the lens would leave the drum near a corner (b < delta,
 * b the drum's depth below the chord): there psi_rel + psi_w z / b with
 * psi_w = psi_rel(x, -b), which vanishes on the wall.  Above the chord the
 * drum holds the point reflection of the material below (psi_rel(-x, -z)),
 * so the whole drum is one closed flow and nothing crosses the chord.
 *
 *   dc/dt + u.grad c - Lambda eps d/dz [c (1 - c)] = (eps^2 / Pe) d2c/dz2
 *
 * Discretisation, in the drum's frame (the bed does not move at all):
 *  - a Cartesian grid of spacing hs clipped to the drum (exact polygon
 *    areas); cut cells below half a cell merged into a neighbour;
 *  - advection by finite volumes whose face fluxes are differences of
 *    psi_rel at the face's ends (exactly divergence-free, so a uniform field
 *    stays uniform and mass is conserved to round-off; zero on the wall),
 *    upwind with a superbee limited correction along the grid line (MUSCL),
 *    Heun's method (SSP Runge-Kutta 2) in time with psi at t and t + dt;
 *  - every seg_every steps the segregation/diffusion of the layer on lab
 *    columns: the layer's cells binned by centroid into columns in x / L and
 *    levels in z / delta, the column advanced by gs_segdiff_column (the
 *    circle's scheme), and the change given back to the member cells in a
 *    form that keeps each in [0, 1] and the group's mass exact.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"
#include "drum_internal.h"

#define SMOOTHV 1024 /* vertices of the polygon standing in for an ellipse or circle */



/* ---- the shape ------------------------------------------------------------ */

static void poly_regular(gs_drum *d, int nsides, double a, double b)
{
    /* vertices at angles pi/N + 2 pi k/N of the ellipse (a cos, b sin): the
     * regular N-gon for a = b = 1 (the square's sides horizontal at t = 0) */
    d->nv = nsides;
    for (int k = 0; k < nsides; k++) {
        double th = M_PI / nsides + 2 * M_PI * k / nsides;
        d->vx[k] = a * cos(th);
        d->vy[k] = b * sin(th);
    }
}

/* The mean of s's vertices and their largest distance from it. */
static void vertex_centre(const gs_shape *s, double *mx, double *mz, double *r)
{
    int n = s->nv;
    *mx = *mz = *r = 0;
    for (int k = 0; k < n; k++) {
        *mx += s->vx[k] / n;
        *mz += s->vz[k] / n;
    }
    for (int k = 0; k < n; k++) *r = fmax(*r, hypot(s->vx[k] - *mx, s->vz[k] - *mz));
}

/* The area centroid of s's polygon (the vertex mean if the area is 0). */
static void area_centre(const gs_shape *s, double *cx, double *cz)
{
    double A = 0, X = 0, Z = 0, mx, mz, r;
    vertex_centre(s, &mx, &mz, &r);
    for (int k = 0; k < s->nv; k++) {
        int k1 = (k + 1) % s->nv;
        double ax = s->vx[k] - mx, az = s->vz[k] - mz, bx = s->vx[k1] - mx, bz = s->vz[k1] - mz;
        double cr = ax * bz - bx * az;
        A += cr;
        X += (ax + bx) * cr;
        Z += (az + bz) * cr;
    }
    *cx = A != 0 ? mx + X / (3 * A) : mx;
    *cz = A != 0 ? mz + Z / (3 * A) : mz;
}

/* 1 if s's vertices are centrally symmetric about their mean (to 1e-9 of
 * the polygon's size): vertex k + n/2 the image of vertex k. */
static int vertices_symmetric(const gs_shape *s)
{
    int n = s->nv;
    double mx, mz, r;
    vertex_centre(s, &mx, &mz, &r);
    if (n % 2) return 0;
    for (int k = 0; k < n / 2; k++)
        if (hypot(s->vx[k] + s->vx[k + n / 2] - 2 * mx, s->vz[k] + s->vz[k + n / 2] - 2 * mz) >
            1e-9 * r)
            return 0;
    return 1;
}

/* The given vertices, centred on their centroid (the vertex mean for a
 * centrally symmetric polygon, where the two agree), scaled to
 * circumradius 1 about it, counterclockwise (as poly_regular's). */
static void poly_vertices(gs_drum *d, const gs_shape *s)
{
    int n = s->nv;
    double mx, mz, r = 0, A = 0;
    if (vertices_symmetric(s)) vertex_centre(s, &mx, &mz, &r);
    else {
        area_centre(s, &mx, &mz);
        for (int k = 0; k < n; k++) r = fmax(r, hypot(s->vx[k] - mx, s->vz[k] - mz));
    }
    for (int k = 0; k < n; k++) {
        int k1 = (k + 1) % n;
        A += s->vx[k] * s->vz[k1] - s->vx[k1] * s->vz[k];
    }
    d->nv = n;
    for (int k = 0; k < n; k++) {
        int q = A > 0 ? k : n - 1 - k;
        d->vx[k] = (s->vx[q] - mx) / r;
        d->vy[k] = (s->vz[q] - mz) / r;
    }
}

static void poly_finish(gs_drum *d)
{
    double A = 0, rc = 0;
    for (int k = 0; k < d->nv; k++) {
        int k1 = (k + 1) % d->nv;
        double ex = d->vx[k1] - d->vx[k], ey = d->vy[k1] - d->vy[k];
        double le = hypot(ex, ey);
        d->nx[k] = ey / le;
        d->ny[k] = -ex / le;
        d->hd[k] = d->nx[k] * d->vx[k] + d->ny[k] * d->vy[k];
        A += d->vx[k] * d->vy[k1] - d->vx[k1] * d->vy[k];
        rc = fmax(rc, hypot(d->vx[k], d->vy[k]));
    }
    d->area_drum = A / 2;
    d->rc = rc;
    d->rin = INFINITY;
    for (int k = 0; k < d->nv; k++) d->rin = fmin(d->rin, d->hd[k]);
}

/* A polygon of vertices: 3 .. MAXV of them, finite, convex (every turn the
 * same way, no two vertices together). */
static gs_status vertices_check(const gs_shape *s, char *msg, size_t len)
{
    int n = s->nv;
    if (n < 3 || n > MAXV)
        return gs_range_msg(msg, len, "vertex count", n, "3 to 4096 (a convex polygon)");
    if (!s->vx || !s->vz) return gs_range_msg(msg, len, "vertex arrays", 0, "non-NULL");
    for (int k = 0; k < n; k++)
        if (!isfinite(s->vx[k]) || !isfinite(s->vz[k]))
            return gs_range_msg(msg, len, "vertex", k + 1, "finite coordinates");
    double mx, mz, r;
    vertex_centre(s, &mx, &mz, &r);
    if (!(r > 0)) return gs_range_msg(msg, len, "polygon size", r, "> 0");
    int sign = 0;
    for (int k = 0; k < n; k++) {
        int k1 = (k + 1) % n, k2 = (k + 2) % n;
        double ax = s->vx[k1] - s->vx[k], az = s->vz[k1] - s->vz[k];
        double bx = s->vx[k2] - s->vx[k1], bz = s->vz[k2] - s->vz[k1];
        if (hypot(ax, az) <= 1e-9 * r)
            return gs_range_msg(msg, len, "vertex", k1 + 1,
                                "distinct from the one before it (a convex polygon)");
        double cr = ax * bz - az * bx;
        int sg = cr > 1e-12 * r * r ? 1 : cr < -1e-12 * r * r ? -1 : 0;
        if (sg == 0 || (sign && sg != sign))
            return gs_range_msg(msg, len, "vertex", k1 + 1,
                                "a corner turning the same way as the others (a convex "
                                "polygon, no three vertices in a line)");
        sign = sg;
    }
    /* every corner turning the same way is not enough: a star polygon
     * ({5/2}) does too, winding about its centre more than once.  A convex
     * polygon's exterior angles sum to 2 pi. */
    double turn = 0;
    for (int k = 0; k < n; k++) {
        int k1 = (k + 1) % n, k2 = (k + 2) % n;
        double ax = s->vx[k1] - s->vx[k], az = s->vz[k1] - s->vz[k];
        double bx = s->vx[k2] - s->vx[k1], bz = s->vz[k2] - s->vz[k1];
        turn += atan2(ax * bz - az * bx, ax * bx + az * bz);
    }
    if (!(fabs(fabs(turn) - 2 * M_PI) < 1e-6))
        return gs_range_msg(msg, len, "vertex winding (turns about the centre)",
                            fabs(turn) / (2 * M_PI),
                            "1 (a convex polygon: a star's edges cross)");
    return GS_OK;
}

gs_status gs_shape_check(const gs_shape *s, char *msg, size_t len)
{
    if (!s) return GS_EINVAL;
    switch (s->kind) {
    case GS_SHAPE_CIRCLE: return GS_OK;
    case GS_SHAPE_POLYGON:
        if (s->sides < 3 || s->sides > 4096)
            return gs_range_msg(msg, len, "polygon sides N", s->sides, "3 to 4096");
        return GS_OK;
    case GS_SHAPE_RECTANGLE:
        if (!(s->ratio >= 1 && s->ratio <= 10))
            return gs_range_msg(msg, len, "rectangle aspect ratio A", s->ratio, "1 to 10");
        return GS_OK;
    case GS_SHAPE_ELLIPSE:
        if (!(s->ratio >= 1 && s->ratio <= 10))
            return gs_range_msg(msg, len, "ellipse axis ratio B", s->ratio, "1 to 10");
        return GS_OK;
    case GS_SHAPE_VERTICES: return vertices_check(s, msg, len);
    default: return gs_range_msg(msg, len, "shape kind", s->kind, "0 to 4");
    }
}

/* ---- geometry at time t (lab x along the chord, z up) --------------------- */

/* Chord direction e and normal n in the drum frame at time t. */
static void frame(double t, double *ex, double *ey, double *nx, double *ny)
{
    *ex = cos(t);
    *ey = sin(t);
    *nx = -*ey;
    *ny = *ex;
}

/* Distance from drum-frame point (qx, qy) inside the drum to the wall
 * along (ux, uy) (from the axis: qx = qy = 0). */
static double ray_from(const gs_drum *d, double qx, double qy, double ux, double uy)
{
    double s = INFINITY;
    for (int k = 0; k < d->nv; k++) {
        double dn = d->nx[k] * ux + d->ny[k] * uy;
        if (dn > 1e-300) s = fmin(s, (d->hd[k] - d->nx[k] * qx - d->ny[k] * qy) / dn);
    }
    return s;
}

/* The drum's area below the line n.X = h (drum frame, n a unit vector):
 * the polygon clipped to the half plane, by the shoelace sum taken as the
 * clipped vertices come. */
static double area_below(const gs_drum *d, double nx, double ny, double h)
{
    double A = 0, fx = 0, fy = 0, lx = 0, ly = 0;
    int have = 0;
    for (int k = 0; k < d->nv; k++) {
        int j = k + 1 == d->nv ? 0 : k + 1;
        double si = nx * d->vx[k] + ny * d->vy[k] - h, sj = nx * d->vx[j] + ny * d->vy[j] - h;
        double px[2], py[2];
        int np = 0;
        if (si <= 0) px[np] = d->vx[k], py[np++] = d->vy[k];
        if ((si < 0 && sj > 0) || (si > 0 && sj < 0)) {
            double f = si / (si - sj);
            px[np] = d->vx[k] + f * (d->vx[j] - d->vx[k]);
            py[np++] = d->vy[k] + f * (d->vy[j] - d->vy[k]);
        }
        for (int q = 0; q < np; q++) {
            if (!have) fx = px[q], fy = py[q], have = 1;
            else A += lx * py[q] - px[q] * ly;
            lx = px[q];
            ly = py[q];
        }
    }
    if (have) A += lx * fy - fx * ly;
    return 0.5 * A;
}

/* The chord's ends at height h: xl, xr. */
static void chord_ends(const gs_drum *d, gframe *f)
{
    double qx = f->h * f->nx, qy = f->h * f->ny;
    f->xr = ray_from(d, qx, qy, f->ex, f->ey);
    f->xl = ray_from(d, qx, qy, -f->ex, -f->ey);
    f->L = 0.5 * (f->xl + f->xr);
}

/* The chord of a drum that is not a mirror one: the height h at which the
 * area below is d->below, by Newton's method (the area's derivative in h is
 * the chord's length) kept inside a bracket that each step narrows, from
 * the same start at every call (so the same t gives the same h, bit for
 * bit: a resumed run goes on as the original). */
static void chord_general(const gs_drum *d, gframe *f)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < d->nv; k++) {
        double z = f->nx * d->vx[k] + f->ny * d->vy[k];
        lo = fmin(lo, z);
        hi = fmax(hi, z);
    }
    double h = 0.5 * (lo + hi), tol = 1e-15 * d->area_drum;
    for (int it = 0; it < 100; it++) {
        double e = area_below(d, f->nx, f->ny, h) - d->below;
        if (e > 0) hi = h;
        else lo = h;
        if (fabs(e) <= tol || hi - lo <= 1e-15) break;
        f->h = h;
        chord_ends(d, f);
        double hn = h - e / (f->xl + f->xr);
        h = hn > lo && hn < hi ? hn : 0.5 * (lo + hi);
    }
    f->h = h;
    chord_ends(d, f);
}

double gs_drum_half_chord(const gs_drum *d, double t)
{
    gframe f;
    gs__drum_frame(d, t, &f);
    return f.L;
}

void gs_drum_chord(const gs_drum *d, double t, double *h, double *xl, double *xr)
{
    gframe f;
    gs__drum_frame(d, t, &f);
    *h = f.h;
    *xl = f.xl;
    *xr = f.xr;
}

/* Lab z of the wall below the axis line at lab x (its depth below the
 * chord is h minus that); the frame's direction e and normal n. */
static double depth_below(const gs_drum *d, double x, double ex, double ey, double nx, double ny)
{
    double zmin = -INFINITY;
    for (int k = 0; k < d->nv; k++) {
        double dn = d->nx[k] * nx + d->ny[k] * ny, de = d->nx[k] * ex + d->ny[k] * ey;
        if (dn < -1e-300) zmin = fmax(zmin, (d->hd[k] - x * de) / dn);
    }
    return -zmin;
}

/* The lens depth at lab x, 0 beyond the chord's ends: the root of
 * kk del^2 - 2 h del = P, P = (x + xl)(xr - x) (docs/model.md s.14),
 * eps sqrt(L^2 - x^2) for a mirror drum; P into *Pout. */
static double lens(const gs_drum *d, const gframe *f, double x, double *Pout)
{
    double P = f->xl * f->xr + x * (f->xr - f->xl) - x * x;
    *Pout = P;
    if (!(P > 0)) return 0;
    if (d->mirror) return d->p.eps * sqrt(P);
    double h = f->h, s = sqrt(h * h + d->kk * P);
    return h > 0 ? (h + s) / d->kk : P / (s - h);
}

/* psi_rel in the layer at depth zeta = z - h below the chord (lab x, z),
 * lens depth del, P as lens's: gam (zeta^2/2 + del zeta) + (h^2 + P -
 * z^2)/2, zero on the layer's bottom (the volume balance). */
static double psi_layer(const gs_drum *d, const gframe *f, double P, double del, double zeta)
{
    double z = f->h + zeta;
    return d->gam * (0.5 * zeta * zeta + del * zeta) + 0.5 * (f->h * f->h + P - z * z);
}

/* The wall's depth below the chord at lab x where it may be under the lens
 * depth del; INFINITY where the inscribed circle shows it is not. */
static double wall_depth(const gs_drum *d, const gframe *f, double x, double del)
{
    double r2 = d->rin * d->rin - x * x;
    if (r2 > 0 && f->h + sqrt(r2) >= del) return INFINITY;
    return f->h + depth_below(d, x, f->ex, f->ey, f->nx, f->ny);
}

static void gframe_at(const gs_drum *d, double t, gframe *f)
{
    frame(t, &f->ex, &f->ey, &f->nx, &f->ny);
    if (d->mirror) {
        f->L = ray_from(d, 0, 0, f->ex, f->ey);
        f->h = 0;
        f->xl = f->xr = f->L;
        return;
    }
    chord_general(d, f);
}

void gs__drum_col(const gs_drum *d, const gframe *f, double x, gcol *c)
{
    c->del = lens(d, f, x, &c->P);
    c->b = wall_depth(d, f, x, c->del);
}

double gs__drum_col_depth(const gcol *c) { return c->b > 0 && c->b < c->del ? c->b : c->del; }

/* psi_rel at lab z of column c, below the chord, with the corner
 * correction: where the wall is less deep than the lens (b < delta),
 * psi_rel + psi_w zeta / b with psi_w its value at the wall, so that the
 * wall is a streamline. */
double gs__drum_col_psi(const gs_drum *d, const gframe *f, const gcol *c, double z)
{
    double zeta = z - f->h, del = c->del, b = c->b;
    if (!(zeta > -del)) return 0; /* the bed, or beyond the chord's ends */
    double v = psi_layer(d, f, c->P, del, zeta);
    if (b < del && b > 0) v += psi_layer(d, f, c->P, del, -b) * zeta / b;
    return v;
}

/* psi_rel at lab (x, z) below the chord */
static double psi_lower(const gs_drum *d, const gframe *f, double x, double z)
{
    gcol c;
    gs__drum_col(d, f, x, &c);
    return gs__drum_col_psi(d, f, &c, z);
}

void gs__drum_frame(const gs_drum *d, double t, gframe *f) { gframe_at(d, t, f); }

int gs__drum_edge(const gs_drum *d, double X, double Y)
{
    int best = 0;
    double e = INFINITY;
    for (int k = 0; k < d->nv; k++) {
        double v = fabs(d->nx[k] * X + d->ny[k] * Y - d->hd[k]);
        if (v < e) e = v, best = k;
    }
    return best;
}

/* One column of the layer advanced by the circle's scheme (gs_segdiff_column)
 * from c0 (a copy of c) to c.  The scheme conserves mass except where a
 * Newton iterate is clipped to [0, 1]: any such remainder goes to the cell
 * with the most room.  Both methods' segregation steps. */
gs_status gs__drum_column(int n, const double *h, double seg, double dif, double t, int cap,
                          double *c, const double *c0, double *work)
{
    gs_status st = gs_segdiff_column(n, h, seg, dif, t, cap, c, work);
    if (st != GS_OK) return st;
    double m0 = 0, m1 = 0, room = 0;
    int qb = -1;
    for (int q = 0; q < n; q++) {
        m0 += h[q] * c0[q];
        m1 += h[q] * c[q];
        double r = h[q] * fmin(c[q], 1 - c[q]);
        if (r > room) room = r, qb = q;
    }
    if (qb >= 0 && fabs(m0 - m1) < room) c[qb] += (m0 - m1) / h[qb];
    return GS_OK;
}

/* psi_rel anywhere in the drum: lab (x, z); above the chord the mirror
 * (a mirror drum) or the empty drum at rest with it (0). */
static double psi_rel_lab(const gs_drum *d, const gframe *f, double x, double z)
{
    if (z <= f->h) return psi_lower(d, f, x, z);
    return d->mirror ? psi_lower(d, f, -x, -z) : 0;
}

double gs_drum_psi(const gs_drum *d, double t, double x, double z)
{
    gframe f;
    gframe_at(d, t, &f);
    return psi_rel_lab(d, &f, x, z) + 0.5 * (x * x + z * z);
}

void gs_drum_velocity(const gs_drum *d, double t, double x, double z, double *u, double *w)
{
    gframe f;
    gframe_at(d, t, &f);
    gcol c;
    gs__drum_col(d, &f, x, &c);
    double P = c.P, zeta = z - f.h, del = c.del, b = c.b;
    if (zeta > 0 || zeta < -del || b < del) {
        /* bed, mirror, empty or corner: derivatives of psi by central
         * differences; the bed's rigid rotation exactly */
        double hh = 1e-6;
        *u = (gs_drum_psi(d, t, x, z + hh) - gs_drum_psi(d, t, x, z - hh)) / (2 * hh);
        *w = -(gs_drum_psi(d, t, x + hh, z) - gs_drum_psi(d, t, x - hh, z)) / (2 * hh);
        if (zeta < -del && b >= del) {
            *u = z;
            *w = -x;
        }
        return;
    }
    /* d(del)/dx from kk del^2 - 2 h del = P; the surface rises at
     * dh/dt = (xl - xr)/2 (a mirror drum: 0) */
    double ddx = d->mirror ? -d->p.eps * x / sqrt(P)
                           : ((f.xr - f.xl) - 2 * x) / (2 * (d->kk * del - f.h));
    *u = d->gam * (zeta + del);
    *w = 0.5 * (f.xl - f.xr) - d->gam * zeta * ddx;
}

double gs_drum_layer_depth(const gs_drum *d, double t, double x)
{
    gframe f;
    gframe_at(d, t, &f);
    double P;
    return lens(d, &f, x, &P);
}

/* ---- grid ----------------------------------------------------------------- */

/* Clip polygon (px, py, np) to the drum (Sutherland-Hodgman); returns the
 * new vertex count (into qx, qy). */
static int clip_poly(const gs_drum *d, const double *px, const double *py, int np, double *qx,
                     double *qy)
{
    double ax[64], ay[64], bx[64], by[64];
    int na = np;
    memcpy(ax, px, (size_t)np * sizeof *ax);
    memcpy(ay, py, (size_t)np * sizeof *ay);
    for (int k = 0; k < d->nv && na > 0; k++) {
        int nb = 0;
        for (int i = 0; i < na; i++) {
            int j = (i + 1) % na;
            double si = d->nx[k] * ax[i] + d->ny[k] * ay[i] - d->hd[k];
            double sj = d->nx[k] * ax[j] + d->ny[k] * ay[j] - d->hd[k];
            if (si <= 0 && nb < 63) {
                bx[nb] = ax[i];
                by[nb++] = ay[i];
            }
            if ((si < 0 && sj > 0) || (si > 0 && sj < 0)) {
                double s = si / (si - sj);
                if (nb < 63) {
                    bx[nb] = ax[i] + s * (ax[j] - ax[i]);
                    by[nb++] = ay[i] + s * (ay[j] - ay[i]);
                }
            }
        }
        na = nb;
        memcpy(ax, bx, (size_t)nb * sizeof *ax);
        memcpy(ay, by, (size_t)nb * sizeof *ay);
    }
    memcpy(qx, ax, (size_t)na * sizeof *ax);
    memcpy(qy, ay, (size_t)na * sizeof *ay);
    return na;
}

static void poly_moments(const double *x, const double *y, int n, double *a, double *cx,
                         double *cy)
{
    double A = 0, X = 0, Y = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double cr = x[i] * y[j] - x[j] * y[i];
        A += cr;
        X += (x[i] + x[j]) * cr;
        Y += (y[i] + y[j]) * cr;
    }
    *a = A / 2;
    *cx = A != 0 ? X / (3 * A) : 0;
    *cy = A != 0 ? Y / (3 * A) : 0;
}

double gs__drum_square_below(const gs_drum *d, const gframe *f, long sq)
{
    int i = (int)(sq % d->n), j = (int)(sq / d->n);
    double h = d->hs, x0 = d->x0;
    double px[4] = {x0 + i * h, x0 + (i + 1) * h, x0 + (i + 1) * h, x0 + i * h};
    double py[4] = {x0 + j * h, x0 + j * h, x0 + (j + 1) * h, x0 + (j + 1) * h};
    double qx[64], qy[64], rx[66], ry[66], a, cx, cy;
    int nq = clip_poly(d, px, py, 4, qx, qy), nr = 0;
    for (int v = 0; v < nq; v++) { /* the half plane n.X <= h */
        int w = v + 1 == nq ? 0 : v + 1;
        double sv = f->nx * qx[v] + f->ny * qy[v] - f->h, sw = f->nx * qx[w] + f->ny * qy[w] - f->h;
        if (sv <= 0) rx[nr] = qx[v], ry[nr++] = qy[v];
        if ((sv < 0 && sw > 0) || (sv > 0 && sw < 0)) {
            double t = sv / (sv - sw);
            rx[nr] = qx[v] + t * (qx[w] - qx[v]);
            ry[nr++] = qy[v] + t * (qy[w] - qy[v]);
        }
    }
    if (nr < 3) return 0;
    poly_moments(rx, ry, nr, &a, &cx, &cy);
    return a > 0 ? a : 0;
}

/* Clip the segment a + s (b - a), s in [0, 1], to the drum: [s0, s1];
 * returns 0 when nothing is inside. */
static int clip_seg(const gs_drum *d, double ax, double ay, double bx, double by, double *s0,
                    double *s1)
{
    double lo = 0, hi = 1;
    for (int k = 0; k < d->nv; k++) {
        double fa = d->nx[k] * ax + d->ny[k] * ay - d->hd[k];
        double fb = d->nx[k] * bx + d->ny[k] * by - d->hd[k];
        if (fa > 0 && fb > 0) return 0;
        if (fa > 0) lo = fmax(lo, fa / (fa - fb));
        else if (fb > 0) hi = fmin(hi, fa / (fa - fb));
    }
    *s0 = lo;
    *s1 = hi;
    return hi > lo;
}

/* (i, j) -> (n-1-j, i), k times: the grid's quarter turn */
static void quarter_turn(int n, int k, int *i, int *j)
{
    for (int q = 0; q < k; q++) {
        int t = *i;
        *i = n - 1 - *j;
        *j = t;
    }
}

static long find(long *own, long i)
{
    while (own[i] != i) i = own[i];
    return i;
}

static gs_status build_grid(gs_drum *d)
{
    int n = d->n;
    size_t nc = (size_t)n * (size_t)n;
    d->garea = calloc(nc, sizeof *d->garea);
    d->own = malloc(nc * sizeof *d->own);
    double *cx = calloc(nc, sizeof *cx), *cy = calloc(nc, sizeof *cy);
    size_t nf = (size_t)(n + 1) * (size_t)n;
    d->vfa = calloc(nf, sizeof(double));
    d->vfb = calloc(nf, sizeof(double));
    d->hfa = calloc(nf, sizeof(double));
    d->hfb = calloc(nf, sizeof(double));
    d->vfw = calloc(nf, 1);
    d->hfw = calloc(nf, 1);
    /* (n + 1)^2 vertices and a slot that stays 0 (wall ends) */
    d->psi = calloc((size_t)(n + 1) * (size_t)(n + 1) + 1, sizeof(double));
    d->psi2 = calloc((size_t)(n + 1) * (size_t)(n + 1) + 1, sizeof(double));
    d->psi2_step = -1;
    d->rowlo = malloc((size_t)n * sizeof(long));
    d->rowhi = malloc((size_t)n * sizeof(long));
    d->slo = malloc((size_t)n * sizeof(long));
    d->shi = malloc((size_t)n * sizeof(long));
    d->ablock = -1;
    if (!d->garea || !d->own || !cx || !cy || !d->vfa || !d->vfb || !d->hfa || !d->hfb ||
        !d->vfw || !d->hfw || !d->psi || !d->psi2 || !d->rowlo || !d->rowhi || !d->slo ||
        !d->shi) {
        free(cx);
        free(cy);
        return GS_ENOMEM;
    }
    double h = d->hs, x0 = d->x0, full = h * h;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double px[4] = {x0 + i * h, x0 + (i + 1) * h, x0 + (i + 1) * h, x0 + i * h};
            double py[4] = {x0 + j * h, x0 + j * h, x0 + (j + 1) * h, x0 + (j + 1) * h};
            double qx[64], qy[64], a = 0, gx = 0, gy = 0;
            int nq = clip_poly(d, px, py, 4, qx, qy);
            if (nq >= 3) poly_moments(qx, qy, nq, &a, &gx, &gy);
            size_t id = (size_t)j * (size_t)n + (size_t)i;
            d->garea[id] = a > 1e-14 * full ? a : 0;
            cx[id] = gx;
            cy[id] = gy;
            d->own[id] = d->garea[id] > 0 ? (long)id : -1;
        }
    /* faces: vertical face (i, j) at x_i between cells i-1 and i of row j */
    for (int j = 0; j < n; j++)
        for (int i = 0; i <= n; i++) {
            size_t id = (size_t)j * (size_t)(n + 1) + (size_t)i;
            double xf = x0 + i * h, ya = x0 + j * h, yb = ya + h, s0, s1;
            if (clip_seg(d, xf, ya, xf, yb, &s0, &s1)) {
                d->vfa[id] = ya + s0 * h;
                d->vfb[id] = ya + s1 * h;
                d->vfw[id] = (unsigned char)((s0 > 0) | ((s1 < 1) << 1));
            } else d->vfa[id] = d->vfb[id] = 0;
            /* horizontal face (i, j) at y_j between rows j-1 and j, column i
             * (stored transposed: index i * (n + 1) + j) */
        }
    for (int i = 0; i < n; i++)
        for (int j = 0; j <= n; j++) {
            size_t id = (size_t)i * (size_t)(n + 1) + (size_t)j;
            double yf = x0 + j * h, xa = x0 + i * h, xb = xa + h, s0, s1;
            if (clip_seg(d, xa, yf, xb, yf, &s0, &s1)) {
                d->hfa[id] = xa + s0 * h;
                d->hfb[id] = xa + s1 * h;
                d->hfw[id] = (unsigned char)((s0 > 0) | ((s1 < 1) << 1));
            } else d->hfa[id] = d->hfb[id] = 0;
        }
    /* merge cut cells below half a cell into the open neighbour of largest area */
    /* (areas of merged groups: accumulate after the owner links are set) */
    double *gsum = calloc(nc, sizeof *gsum);
    if (!gsum) {
        free(cx);
        free(cy);
        return GS_ENOMEM;
    }
    for (size_t id = 0; id < nc; id++) gsum[id] = d->garea[id];
    /* decided in the lower half of the grid and mirrored (the point
     * reflection (i, j) -> (n-1-i, n-1-j)), so that the grid, and with it
     * the field, keeps the drum's central symmetry; where the clipped grid
     * is also unchanged by a quarter turn (i, j) -> (n-1-j, i) (the square,
     * regular 4k-gons, any drum with that symmetry), decided in the lower
     * left quarter and turned into the other three, so that the grid keeps
     * that symmetry too */
    int quarter = n % 2 == 0;
    for (int j = 0; j < n && quarter; j++)
        for (int i = 0; i < n; i++)
            if (fabs(d->garea[(size_t)i * (size_t)n + (size_t)(n - 1 - j)] -
                     d->garea[(size_t)j * (size_t)n + (size_t)i]) > 1e-12 * full) {
                quarter = 0;
                break;
            }
    int ni = quarter ? n / 2 : n;
    for (int pass = 0; pass < 8; pass++) {
        int changed = 0;
        for (int j = 0; j < n / 2; j++)
            for (int i = 0; i < ni; i++) {
                long id = (long)j * n + i;
                if (d->own[id] != id || gsum[id] >= 0.5 * full || gsum[id] <= 0) continue;
                long best = -1;
                double ba = 0;
                const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
                for (int q = 0; q < 4; q++) {
                    int ii = i + di[q], jj = j + dj[q];
                    if (ii < 0 || jj < 0 || ii >= ni || jj >= n / 2) continue;
                    long nb = (long)jj * n + ii;
                    if (d->own[nb] < 0) continue;
                    long r = find(d->own, nb);
                    if (r == id) continue;
                    /* only through a face that is open */
                    double fl;
                    if (q < 2) {
                        size_t f = (size_t)j * (size_t)(n + 1) + (size_t)(q == 0 ? i + 1 : i);
                        fl = d->vfb[f] - d->vfa[f];
                    } else {
                        size_t f = (size_t)i * (size_t)(n + 1) + (size_t)(q == 2 ? j + 1 : j);
                        fl = d->hfb[f] - d->hfa[f];
                    }
                    if (fl <= 0) continue;
                    if (gsum[r] > ba) {
                        ba = gsum[r];
                        best = r;
                    }
                }
                if (best >= 0) {
                    d->own[id] = best;
                    gsum[best] += gsum[id];
                    gsum[id] = 0;
                    changed = 1;
                }
            }
        if (!changed) break;
    }
    free(gsum);
    if (quarter) { /* the three other quarters from the lower left one */
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                if (i < n / 2 && j < n / 2) continue;
                int mi = i, mj = j, k = 0;
                for (; mi >= n / 2 || mj >= n / 2; k++) quarter_turn(n, 3, &mi, &mj); /* back */
                long m = (long)mj * n + mi;
                long id = (long)j * n + i;
                if (d->own[m] < 0) continue;
                long r = find(d->own, m);
                int ri = (int)(r % n), rj = (int)(r / n);
                quarter_turn(n, k, &ri, &rj); /* the root turned on as far */
                d->own[id] = (long)rj * n + ri;
            }
    } else {
        for (int j = n / 2; j < n; j++)
            for (int i = 0; i < n; i++) {
                long id = (long)j * n + i, mid = (long)(n - 1 - j) * n + (n - 1 - i);
                if (d->own[mid] < 0) continue;
                long r = find(d->own, mid);
                d->own[id] = (long)nc - 1 - r;
            }
    }
    /* FV cells: the roots, numbered in grid order */
    long *num = malloc(nc * sizeof *num);
    if (!num) {
        free(cx);
        free(cy);
        return GS_ENOMEM;
    }
    /* a group of squares all outside the drum (for a drum without central
     * symmetry the upper half's groups are the lower half's point images,
     * and an image may fall outside) is no cell: its squares are outside */
    double *tot = calloc(nc, sizeof *tot);
    if (!tot) {
        free(num);
        free(cx);
        free(cy);
        return GS_ENOMEM;
    }
    for (size_t id = 0; id < nc; id++)
        if (d->own[id] >= 0) tot[find(d->own, (long)id)] += d->garea[id];
    for (size_t id = 0; id < nc; id++)
        if (d->own[id] >= 0) d->own[id] = find(d->own, (long)id);
    for (size_t id = 0; id < nc; id++)
        if (d->own[id] >= 0 && !(tot[d->own[id]] > 0)) d->own[id] = -1;
    free(tot);
    long nfv = 0;
    for (size_t id = 0; id < nc; id++) num[id] = d->own[id] == (long)id ? nfv++ : -1;
    d->nfv = nfv;
    d->area = calloc((size_t)nfv, sizeof(double));
    d->xc = calloc((size_t)nfv, sizeof(double));
    d->yc = calloc((size_t)nfv, sizeof(double));
    d->c = calloc((size_t)nfv, sizeof(double));
    d->dm = calloc((size_t)nfv, sizeof(double));
    d->c1 = calloc((size_t)nfv, sizeof(double));
    d->touch = malloc((size_t)nfv * sizeof(long));
    d->readl = malloc((size_t)nfv * sizeof(long));
    d->mark = calloc((size_t)nfv, 1);
    d->cgroup = malloc((size_t)nfv * sizeof(long));
    if (!d->area || !d->xc || !d->yc || !d->c || !d->dm || !d->cgroup || !d->c1 || !d->touch ||
        !d->readl || !d->mark) {
        free(num);
        free(cx);
        free(cy);
        return GS_ENOMEM;
    }
    for (size_t id = 0; id < nc; id++) /* roots first: own is overwritten next */
        if (d->own[id] >= 0) d->own[id] = find(d->own, (long)id);
    for (size_t id = 0; id < nc; id++) {
        if (d->own[id] < 0) continue;
        long r = num[d->own[id]];
        d->area[r] += d->garea[id];
        d->xc[r] += d->garea[id] * cx[id];
        d->yc[r] += d->garea[id] * cy[id];
    }
    for (size_t id = 0; id < nc; id++)
        if (d->own[id] >= 0) d->own[id] = num[d->own[id]];
    for (long r = 0; r < nfv; r++) {
        d->xc[r] /= d->area[r];
        d->yc[r] /= d->area[r];
    }
    free(num);
    free(cx);
    free(cy);
    return GS_OK;
}

/* ---- construction ----------------------------------------------------------- */

void gs_drum_opts_default(gs_drum_opts *o)
{
    o->shape.kind = GS_SHAPE_POLYGON;
    o->shape.sides = 4;
    o->shape.ratio = 1;
    o->cells = 100;
    o->columns = 32;
    o->levels = 16;
    o->cfl = 0.4;
    o->seg_every = 16;
    o->method = 1;
}

gs_status gs_drum_opts_check(const gs_drum_opts *o, char *msg, size_t len)
{
    gs_status st = gs_shape_check(&o->shape, msg, len);
    if (st != GS_OK) return st;
    if (o->cells < 8 || o->cells > 4000)
        return gs_range_msg(msg, len, "drum cells", o->cells, "8 to 4000 across the circumradius");
    if (o->columns < 4 || o->columns > 10000)
        return gs_range_msg(msg, len, "drum columns", o->columns, "4 to 10000");
    if (o->levels < 2 || o->levels > 1000)
        return gs_range_msg(msg, len, "drum levels", o->levels, "2 to 1000");
    if (!(o->cfl > 0 && o->cfl <= 0.5))
        return gs_range_msg(msg, len, "drum cfl", o->cfl, "0 < cfl <= 0.5");
    if (o->seg_every < 1 || o->seg_every > 1000)
        return gs_range_msg(msg, len, "drum seg_every", o->seg_every, "1 to 1000");
    if (o->method != 0 && o->method != 1)
        return gs_range_msg(msg, len, "drum method", o->method,
                            "0 (drum-frame grid) or 1 (layer-fitted grid)");
    return GS_OK;
}

void gs_drum_free(gs_drum *d)
{
    if (!d) return;
    gs__dl_free(d);
    free(d->own);
    free(d->garea);
    free(d->vfa);
    free(d->vfb);
    free(d->hfa);
    free(d->hfb);
    free(d->vfw);
    free(d->hfw);
    free(d->area);
    free(d->xc);
    free(d->yc);
    free(d->c);
    free(d->dm);
    free(d->c1);
    free(d->touch);
    free(d->readl);
    free(d->mark);
    free(d->rowlo);
    free(d->rowhi);
    free(d->slo);
    free(d->shi);
    free(d->psi);
    free(d->psi2);
    free(d->faces);
    free(d->garea_s);
    free(d->gmass);
    free(d->gnew);
    free(d->gold);
    free(d->cold);
    free(d->work);
    free(d->hcol);
    free(d->ccol);
    free(d->gidx);
    free(d->cgroup);
    free(d);
}

/* The mass, sum of area x c over the cells (compensated: gs_ksum). */
static double drum_mass(const gs_drum *d)
{
    gs_ksum m = {0, 0};
    for (long r = 0; r < d->nfv; r++) gs_ksum_add(&m, d->area[r] * d->c[r]);
    return gs_ksum_value(&m);
}

gs_status gs_drum_new(const gs_params *p, const gs_drum_opts *o, gs_drum **out, char *msg,
                      size_t len)
{
    if (!out || !p || !o) return GS_EINVAL;
    *out = NULL;
    gs_status st = gs_params_check(p, msg, len);
    if (st != GS_OK) return st;
    if (!gs_params_size_law(p))
        return gs_range_msg(msg, len, "law (non-circular drum)", p->law[0],
                            "the size law g = 1 only");
    if ((st = gs_drum_opts_check(o, msg, len)) != GS_OK) return st;
    gs_drum *d = calloc(1, sizeof *d);
    if (!d) return GS_ENOMEM;
    d->p = *p;
    d->o = *o;
    d->gam = (1 - p->eps * p->eps) / (p->eps * p->eps);
    switch (o->shape.kind) {
    case GS_SHAPE_CIRCLE: poly_regular(d, SMOOTHV, 1, 1); break;
    case GS_SHAPE_POLYGON: poly_regular(d, o->shape.sides, 1, 1); break;
    case GS_SHAPE_RECTANGLE: {
        /* half-diagonal 1, half sides a = A b */
        double A = o->shape.ratio, b = 1 / sqrt(1 + A * A), a = A * b;
        d->nv = 4;
        double sx[4] = {a, -a, -a, a}, sy[4] = {b, b, -b, -b};
        for (int k = 0; k < 4; k++) {
            d->vx[k] = sx[k];
            d->vy[k] = sy[k];
        }
        break;
    }
    case GS_SHAPE_ELLIPSE: poly_regular(d, SMOOTHV, 1, 1 / o->shape.ratio); break;
    case GS_SHAPE_VERTICES: poly_vertices(d, &o->shape); break;
    }
    d->o.shape.vx = d->o.shape.vz = NULL; /* the caller's: copied above */
    poly_finish(d);
    /* a mirror drum: centrally symmetric (vertex k + nv/2 the image of
     * vertex k) and half full */
    d->mirror = p->fill == 0.5 && d->nv % 2 == 0;
    for (int k = 0; k < d->nv / 2 && d->mirror; k++)
        if (hypot(d->vx[k] + d->vx[k + d->nv / 2], d->vy[k] + d->vy[k + d->nv / 2]) > 1e-9)
            d->mirror = 0;
    /* the layer's shear from the reference circle of radius R0 at this
     * fill (docs/model.md s.14): its chord at distance dref from the centre,
     * half-length lref, delta0 = eps lref, kk = (lref^2 - 2 dref delta0) /
     * delta0^2 (the circle's, s.10; 1/eps^2 half full) */
    {
        double dref, aref;
        gs_fill_chord(p->fill, &dref, &d->lref, &aref);
        double d0 = p->eps * d->lref;
        d->kk = p->fill == 0.5 ? 1 / (p->eps * p->eps)
                               : (d->lref * d->lref - 2 * dref * d0) / (d0 * d0);
        if (p->fill != 0.5) d->gam = d->kk - 1;
        d->below = p->fill * d->area_drum;
    }
    if (!d->mirror && o->method != 1) {
        gs_drum_free(d);
        return gs_range_msg(msg, len,
                            "drum method (this drum and fill; 0 is the drum-frame grid, "
                            "--drum-method cartesian)",
                            o->method,
                            "1, the layer-fitted grid (the drum-frame method needs a centrally "
                            "symmetric drum half full)");
    }
    d->lmax = d->rc;
    d->n = 2 * o->cells;
    d->hs = d->rc / o->cells;
    d->x0 = -d->rc;
    /* the time step (below) follows the layer's speed, about 1/eps: refuse
     * an eps so small that a rotation would take more than 1e9 steps (the
     * step count overflowed at eps = 1e-300) */
    double vmax = (1 - p->eps * p->eps) / p->eps * d->lmax + d->rc;
    double mneed = 2 * M_PI * vmax / (o->cfl * d->hs);
    if (!(mneed <= 1e9)) {
        char range[160];
        double emin = 2 * M_PI * d->lmax / (o->cfl * d->hs * 1e9);
        snprintf(range, sizeof range,
                 "eps >= %.2g at this grid and Courant number (a rotation would take %.3g "
                 "steps; at most 1e9)", emin, mneed);
        gs_drum_free(d);
        return gs_range_msg(msg, len, "eps (non-circular drum)", p->eps, range);
    }
    st = build_grid(d);
    /* segregation groups: 2 halves x columns x levels */
    size_t ng = 2 * (size_t)o->columns * (size_t)o->levels;
    if (st == GS_OK) {
        d->garea_s = calloc(ng, sizeof(double));
        d->gmass = calloc(ng, sizeof(double));
        d->gnew = calloc(ng, sizeof(double));
        d->gold = calloc(ng, sizeof(double));
        d->cold = calloc((size_t)o->levels, sizeof(double));
        d->hcol = calloc((size_t)o->levels, sizeof(double));
        d->ccol = calloc((size_t)o->levels, sizeof(double));
        d->gidx = calloc((size_t)o->levels, sizeof(int));
        d->work = calloc(8 * (size_t)o->levels + 8, sizeof(double));
        if (!d->garea_s || !d->gmass || !d->gnew || !d->gold || !d->cold || !d->hcol || !d->ccol ||
            !d->gidx || !d->work)
            st = GS_ENOMEM;
    }
    if (st != GS_OK) {
        gs_drum_free(d);
        return st;
    }
    /* time step: Courant number cfl at the largest relative speed (vmax) */
    double dt = o->cfl * d->hs / vmax;
    for (long r = 0; r < d->nfv; r++) d->c[r] = p->mean;
    if (o->method == 1) {
        /* the layer-fitted grid: the Courant number over the largest rate
         * at which a layer cell empties */
        if ((st = gs__dl_new(d)) != GS_OK) {
            gs_drum_free(d);
            return st;
        }
        double rate = gs__dl_max_rate(d);
        if (!(rate > 0) || !(2 * M_PI * rate / o->cfl <= 1e9)) {
            gs_drum_free(d);
            return gs_range_msg(msg, len, "eps (non-circular drum, layer grid)", p->eps,
                                "a time step of at least 2 pi / 1e9");
        }
        dt = o->cfl / rate;
    }
    long M = (long)ceil(2 * M_PI / dt);
    M = ((M + o->seg_every - 1) / o->seg_every) * o->seg_every;
    d->M = M;
    d->dt = 2 * M_PI / (double)M;
    d->mass0 = d->ly ? gs__dl_mass(d) : drum_mass(d);
    *out = d;
    return GS_OK;
}

/* ---- advection ---------------------------------------------------------- */

/* The face value from the upwind cell cu, the one beyond it cuu and the
 * downwind cd: superbee, the least diffusive TVD limiter (measured against
 * van Leer and MC on the 256-gon, docs/method.md s.14), cu + phi(r) dd / 2
 * with dd = cd - cu, r = (cu - cuu)/dd and phi = max(min(2r, 1), min(r,
 * 2)); written as phi(r) dd = max(min(2 du, dd), min(du, 2 dd)) for dd > 0
 * (min and max swapped for dd < 0), which needs no division and no
 * branch.  Upwind where the slopes differ in sign (an extremum) or where
 * the stencil is not a full one (second = 0). */
double gs__drum_limited(double cu, double cuu, double cd, int second)
{
    if (!second) return cu;
    double dd = cd - cu, du = cu - cuu;
    if (dd * du <= 0) return cu;
    double p2 = 2 * du, q2 = 2 * dd, pd;
    if (dd > 0) {
        double a1 = p2 < dd ? p2 : dd, a2 = du < q2 ? du : q2;
        pd = a1 > a2 ? a1 : a2;
    } else {
        double a1 = p2 > dd ? p2 : dd, a2 = du > q2 ? du : q2;
        pd = a1 < a2 ? a1 : a2;
    }
    return cu + 0.5 * pd;
}

/* The band of cells per row at the time of f, |z| < W: row j's cells
 * lo[j] .. hi[j]. */
static void band(const gs_drum *d, const gframe *f, double W, long *rlo, long *rhi)
{
    int n = d->n;
    double h = d->hs, x0 = d->x0;
    for (int j = 0; j < n; j++) {
        /* cells whose square meets |nx x + ny y| < W */
        double ylo = x0 + j * h, yhi = ylo + h;
        double lo = -INFINITY, hi = INFINITY;
        if (fabs(f->nx) > 1e-12) {
            /* nx x + ny y in (-W, W) for some y in [ylo, yhi] */
            double a1 = (-W - f->ny * ylo) / f->nx, a2 = (W - f->ny * ylo) / f->nx;
            double b1 = (-W - f->ny * yhi) / f->nx, b2 = (W - f->ny * yhi) / f->nx;
            lo = fmin(fmin(a1, a2), fmin(b1, b2));
            hi = fmax(fmax(a1, a2), fmax(b1, b2));
        } else {
            double zl = f->ny * ylo, zh = f->ny * yhi;
            if (fmin(zl, zh) >= W || fmax(zl, zh) <= -W) lo = INFINITY, hi = -INFINITY;
        }
        /* clamped to the grid before the conversion (lo, hi may be +-inf) */
        lo = fmax(fmin(lo, x0 + (n + 2) * h), x0 - 2 * h);
        hi = fmax(fmin(hi, x0 + (n + 2) * h), x0 - 2 * h);
        long ilo = (long)floor((lo - x0) / h) - 1, ihi = (long)floor((hi - x0) / h) + 1;
        if (ilo < 0) ilo = 0;
        if (ihi > n - 1) ihi = n - 1;
        rlo[j] = ilo;
        rhi[j] = ihi;
    }
}

/* lab coordinates of drum point (X, Y) */
static void to_lab(const gframe *f, double X, double Y, double *x, double *z)
{
    *x = f->ex * X + f->ey * Y;
    *z = f->nx * X + f->ny * Y;
}

static double psi_at(const gs_drum *d, const gframe *f, double X, double Y)
{
    double x, z;
    to_lab(f, X, Y, &x, &z);
    return psi_rel_lab(d, f, x, z);
}

/* psi at the vertices of the advection band's cells, at the time of f,
 * into psi ((n + 1)^2 vertices) */
static void vertex_psi(const gs_drum *d, const gframe *f, double *psi)
{
    int n = d->n;
    double h = d->hs, x0 = d->x0;
    for (int j = 0; j <= n; j++) {
        long lo = n, hi = -1;
        for (int jj = j - 1; jj <= j; jj++)
            if (jj >= 0 && jj < n && d->rowlo[jj] <= d->rowhi[jj]) {
                if (d->rowlo[jj] < lo) lo = d->rowlo[jj];
                if (d->rowhi[jj] + 1 > hi) hi = d->rowhi[jj] + 1;
            }
        for (long i = lo; i <= hi; i++)
            psi[(size_t)j * (size_t)(n + 1) + (size_t)i] =
                psi_at(d, f, x0 + (double)i * h, x0 + j * h);
    }
}

/* The far upwind cell of a face from FV cell u (grid cell gu) to dn when
 * the limited face value may be used (the stencil one full line: the cell
 * beyond gu at guu is another open cell, and u and dn are full cells), or
 * -1 (upwind): the rule of the superbee face value. */
static long far_upwind(const gs_drum *d, long u, long dn, long gu, long guu, int far_ok)
{
    const long *own = d->own;
    const double *A = d->area;
    double full = 0.99 * d->hs * d->hs;
    int ok = far_ok && own[guu] >= 0 && own[guu] != u && A[u] > full && A[dn] > full &&
             own[gu] == u;
    return ok ? own[guu] : -1;
}

/* The band's open faces, in the order rhs adds them up: for every cell of
 * every row of the band, the face to its right, then the face above. */
static int band_faces(gs_drum *d)
{
    int n = d->n;
    const long *own = d->own;
    size_t zero = (size_t)(n + 1) * (size_t)(n + 1);
    d->nface = 0;
    for (int j = 0; j < n; j++)
        for (long i = d->rowlo[j]; i <= d->rowhi[j]; i++) {
            long gc = (long)j * n + i, a = own[gc];
            if (a < 0) continue;
            for (int up = 0; up < 2; up++) {
                long gb = up ? gc + n : gc + 1, b;
                if (up ? j + 1 >= n : i + 1 >= n) continue;
                if ((b = own[gb]) < 0 || b == a) continue;
                if (d->nface == d->face_cap) {
                    long cap = d->face_cap ? 2 * d->face_cap : 4096;
                    void *q = realloc(d->faces, (size_t)cap * sizeof *d->faces);
                    if (!q) return -1;
                    d->faces = q;
                    d->face_cap = cap;
                }
                struct dface *f = &d->faces[d->nface++];
                f->a = a;
                f->b = b;
                if (!up) { /* F = psi(upper end) - psi(lower end), from (i, j) to (i + 1, j) */
                    size_t fi = (size_t)j * (size_t)(n + 1) + (size_t)(i + 1);
                    f->vm = (d->vfw[fi] & 1) ? zero : fi;
                    f->vp = (d->vfw[fi] & 2) ? zero : fi + (size_t)(n + 1);
                    f->far_a = far_upwind(d, a, b, gc, gc - 1, i >= 1);
                    f->far_b = far_upwind(d, b, a, gb, gb + 1, i + 2 < n);
                } else { /* F = psi(left end) - psi(right end), upward */
                    size_t fi = (size_t)i * (size_t)(n + 1) + (size_t)(j + 1);
                    size_t v = (size_t)(j + 1) * (size_t)(n + 1) + (size_t)i;
                    f->vp = (d->hfw[fi] & 1) ? zero : v;
                    f->vm = (d->hfw[fi] & 2) ? zero : v + 1;
                    f->far_a = far_upwind(d, a, b, gc, gc - n, j >= 1);
                    f->far_b = far_upwind(d, b, a, gb, gb + n, j + 2 < n);
                }
            }
        }
    return 0;
}

/* dm = the rate of change of mass of every touched cell for field c, with
 * psi at the vertices as set by vertex_psi: over the band's faces
 * (band_faces), the flux F times the limited upwind value. */
static void rhs(gs_drum *d, const double *c, const double *psi)
{
    double *dm = d->dm;
    for (long q = 0; q < d->ntouch; q++) dm[d->touch[q]] = 0;
    for (long q = 0; q < d->nface; q++) {
        const struct dface *f = &d->faces[q];
        double F = psi[f->vp] - psi[f->vm]; /* from a to b */
        if (F == 0) continue;
        long u = F > 0 ? f->a : f->b, dn = F > 0 ? f->b : f->a;
        long far = F > 0 ? f->far_a : f->far_b;
        double m = F * gs__drum_limited(c[u], far >= 0 ? c[far] : 0, c[dn], far >= 0);
        dm[f->a] -= m;
        dm[f->b] += m;
    }
}

/* For the advection band: the cells a step can change (the band's and
 * their right and upper neighbours), those its stencils read (two more
 * each way), once each, and the band's faces (band_faces). */
static gs_status touched(gs_drum *d)
{
    int n = d->n;
    if (band_faces(d) != 0) return GS_ENOMEM;
    d->ntouch = 0;
    d->nread = 0;
    for (int j = 0; j < n; j++) {
        if (d->rowlo[j] > d->rowhi[j]) continue;
        for (int jj = j - 2; jj <= j + 3; jj++) {
            if (jj < 0 || jj >= n) continue;
            int ch = jj == j || jj == j + 1;
            long lo = d->rowlo[j] - 2, hi = d->rowhi[j] + 3;
            for (long i = lo < 0 ? 0 : lo; i <= hi && i < n; i++) {
                long a = d->own[(long)jj * n + i];
                if (a < 0) continue;
                int inrow = i >= d->rowlo[j] && i <= d->rowhi[j] + (jj == j);
                if (ch && inrow && d->mark[a] != 2) {
                    if (d->mark[a] == 0) d->readl[d->nread++] = a;
                    d->mark[a] = 2;
                    d->touch[d->ntouch++] = a;
                } else if (d->mark[a] == 0) {
                    d->mark[a] = 1;
                    d->readl[d->nread++] = a;
                }
            }
        }
    }
    for (long q = 0; q < d->nread; q++) d->mark[d->readl[q]] = 0;
    return GS_OK;
}

/* One advection step by Heun's method (SSP Runge-Kutta 2), the relative
 * flow at t and t + dt; each stage is a bounded upwind-limited update.
 * The cells it updates: the band |z| < W round the chord (the layer, its
 * mirror image and two cells), made once per block of K = seg_every steps
 * at the block's middle and widened by the most a drum point moves across
 * the chord in half a block, K dt/2 times the grid's corner radius rc
 * sqrt 2, and a cell: every step's own band lies inside it.  The cells it
 * adds are bed cells, where psi_rel is zero: no flux crosses their faces
 * and their values stay exactly what they are, so the step is the same,
 * bit for bit, as with the band made every step, and the lists of touched
 * cells are made once per block instead of once per step. */
static gs_status advect(gs_drum *d)
{
    gframe f;
    double dt = d->dt;
    long K = d->o.seg_every, b0 = d->nsteps - d->nsteps % K;
    if (d->ablock != b0) { /* a new block: its band, lists and faces */
        gframe_at(d, ((double)b0 + 0.5 * (double)K) * dt, &f);
        double W = d->p.eps * d->lmax * 1.0001 + 2 * d->hs +
                   (0.5 * (double)K + 1) * dt * d->rc * sqrt(2.0) + d->hs;
        band(d, &f, W, d->rowlo, d->rowhi);
        d->ablock = -1;
        d->psi2_step = -1; /* made on the last block's vertices */
        gs_status st = touched(d);
        if (st != GS_OK) return st;
        d->ablock = b0;
    }
    double *c = d->c, *c1 = d->c1;
    const double *A = d->area;
    for (long q = 0; q < d->nread; q++) c1[d->readl[q]] = c[d->readl[q]];
    /* psi at the step's start: the last step's end (psi2) within a block,
     * else made now; psi at its end into the other buffer */
    double *p0 = d->psi2, *p1 = d->psi;
    if (d->psi2_step != d->nsteps) {
        gframe_at(d, (double)d->nsteps * dt, &f);
        vertex_psi(d, &f, p0);
    }
    rhs(d, c, p0);
    for (long q = 0; q < d->ntouch; q++) {
        long a = d->touch[q];
        c1[a] = c[a] + dt * d->dm[a] / A[a];
    }
    gframe_at(d, (double)(d->nsteps + 1) * dt, &f);
    vertex_psi(d, &f, p1);
    rhs(d, c1, p1);
    for (long q = 0; q < d->ntouch; q++) {
        long a = d->touch[q];
        c[a] = 0.5 * (c[a] + c1[a] + dt * d->dm[a] / A[a]);
    }
    d->psi = p0;
    d->psi2 = p1; /* the end of this step, the start of the next */
    d->psi2_step = d->nsteps + 1;
    return GS_OK;
}

/* ---- segregation and diffusion on lab columns -------------------------------- */

static gs_status segregate(gs_drum *d, double tseg)
{
    gframe f;
    gframe_at(d, d->t, &f);
    int ncol = d->o.columns, nlev = d->o.levels;
    size_t ng = 2 * (size_t)ncol * (size_t)nlev;
    memset(d->garea_s, 0, ng * sizeof(double));
    memset(d->gmass, 0, ng * sizeof(double));
    int n = d->n;
    double W = d->p.eps * d->lmax * 1.0001 + 2 * d->hs, L = f.L, eps = d->p.eps;
    band(d, &f, W, d->slo, d->shi);
    /* bin the layer's cells (each FV cell once: at its owner's own grid cell
     * or, for a merged cell, at every member: guarded by cgroup = -2) */
    for (int j = 0; j < n; j++)
        for (long i = d->slo[j]; i <= d->shi[j]; i++) {
            long a = d->own[(long)j * n + i];
            if (a >= 0) d->cgroup[a] = -2;
        }
    for (int j = 0; j < n; j++)
        for (long i = d->slo[j]; i <= d->shi[j]; i++) {
            long a = d->own[(long)j * n + i];
            if (a < 0 || d->cgroup[a] != -2) continue;
            d->cgroup[a] = -1;
            double x, z;
            to_lab(&f, d->xc[a], d->yc[a], &x, &z);
            int half = 0;
            /* a centroid on the chord (z = 0 but for round-off, as the
             * square's diagonal cells are at t = pi/4) stays below it, so
             * that round-off does not decide its half differently at t and
             * a quarter turn later */
            if (z > 1e-12) {
                x = -x;
                z = -z;
                half = 1;
            }
            if (fabs(x) >= L) continue;
            double del = eps * sqrt(L * L - x * x);
            double zeta = z / del;
            if (!(zeta >= -1)) continue;
            /* a centroid on a bin edge (x = 0 but for round-off, as the
             * square's diagonal cells are at t = 3 pi/4) goes to the bin
             * above it whatever the round-off */
            int jc = (int)floor((x / L + 1) * 0.5 * ncol + 1e-9);
            int k = (int)floor((zeta + 1) * nlev + 1e-9);
            if (jc < 0) jc = 0;
            if (jc >= ncol) jc = ncol - 1;
            if (k < 0) k = 0;
            if (k >= nlev) k = nlev - 1;
            long g = ((long)half * ncol + jc) * nlev + k;
            d->cgroup[a] = g;
            d->garea_s[g] += d->area[a];
            d->gmass[g] += d->area[a] * d->c[a];
        }
    double wcol = 2 * L / ncol, seg = d->p.lambda * eps, dif = eps * eps / d->p.pe;
    for (int hc = 0; hc < 2 * ncol; hc++) {
        /* the column's levels, bottom to top, gathered into groups of at
         * least half the mean level height (binning by centroid leaves some
         * levels nearly empty, which would make the column stiff) */
        double htot = 0;
        int nonempty = 0;
        for (int k = 0; k < nlev; k++) {
            double a = d->garea_s[(long)hc * nlev + k];
            htot += a / wcol;
            nonempty += a > 0;
        }
        if (nonempty == 0) continue;
        double hmin = 0.5 * htot / nonempty;
        int m = 0;
        double ha = 0, ma = 0;
        for (int k = 0; k < nlev; k++) {
            long g = (long)hc * nlev + k;
            d->gidx[k] = -1;
            if (d->garea_s[g] <= 0) continue;
            ha += d->garea_s[g] / wcol;
            ma += d->gmass[g] / wcol;
            d->gidx[k] = m;
            /* equal cells meet the threshold exactly: a tie, decided the
             * same way whatever the order the sums were added in */
            if (ha >= hmin * (1 - 1e-12)) {
                d->hcol[m] = ha;
                d->ccol[m] = ma / ha;
                m++;
                ha = ma = 0;
            }
        }
        if (ha > 0) { /* the top remainder joins the group below, if any */
            if (m > 0) {
                double hh = d->hcol[m - 1] + ha;
                d->ccol[m - 1] = (d->ccol[m - 1] * d->hcol[m - 1] + ma) / hh;
                d->hcol[m - 1] = hh;
                for (int k = 0; k < nlev; k++)
                    if (d->gidx[k] == m) d->gidx[k] = m - 1;
            } else {
                d->hcol[0] = ha;
                d->ccol[0] = ma / ha;
                m = 1;
            }
        }
        for (int q = 0; q < m; q++) d->cold[q] = d->ccol[q];
        if (m >= 2) {
            gs_status st = gs__drum_column(m, d->hcol, seg, dif, tseg, d->p.max_substeps,
                                           d->ccol, d->cold, d->work);
            if (st != GS_OK) return st;
        }
        for (int k = 0; k < nlev; k++) {
            long g = (long)hc * nlev + k;
            int q = d->gidx[k];
            d->gold[g] = q >= 0 ? d->cold[q] : 0;
            d->gnew[g] = q >= 0 ? d->ccol[q] : 0;
        }
    }
    /* the change back to the members, each kept in [0, 1], the mass exact */
    for (int j = 0; j < n; j++)
        for (long i = d->slo[j]; i <= d->shi[j]; i++) {
            long a = d->own[(long)j * n + i];
            if (a < 0 || d->cgroup[a] < 0) continue;
            long g = d->cgroup[a];
            d->cgroup[a] = -1;
            double co = d->gold[g], cn = d->gnew[g];
            if (cn >= co) {
                if (co < 1) d->c[a] += (1 - d->c[a]) * (cn - co) / (1 - co);
            } else if (co > 0)
                d->c[a] *= cn / co;
        }
    return GS_OK;
}

/* ---- stepping and diagnostics ----------------------------------------------- */

gs_status gs_drum_step(gs_drum *d)
{
    if (!d) return GS_EINVAL;
    if (d->ly) return gs__dl_step(d);
    int K = d->o.seg_every;
    gs_status st = GS_OK;
    if (d->nsteps % K == 0) st = segregate(d, 0.5 * K * d->dt);
    if (st != GS_OK) return st;
    if ((st = advect(d)) != GS_OK) return st;
    d->nsteps++;
    d->t = (double)d->nsteps * d->dt;
    if (d->nsteps % K == 0) st = segregate(d, 0.5 * K * d->dt);
    /* only the touched cells change in an advection step; segregation
     * keeps each cell in [0, 1] by construction */
    for (long q = 0; q < d->ntouch && st == GS_OK; q++) {
        double v = d->c[d->touch[q]];
        if (!(v >= -1e-9 && v <= 1 + 1e-9)) st = GS_ENUMERIC;
    }
    return st;
}

gs_status gs_drum_run_to(gs_drum *d, double t)
{
    /* a negative, non-finite or beyond-2^53-steps t: refused (the step
     * count would overflow) */
    if (!d || !(t >= 0) || !(t / d->dt <= 9007199254740992.0)) return GS_EINVAL;
    long target = (long)floor(t / d->dt + 0.5);
    while (d->nsteps < target) {
        if (gs_cancelled()) return GS_ECANCEL; /* gs_set_cancel, polled per step */
        gs_status st = gs_drum_step(d);
        if (st != GS_OK) return st;
    }
    return GS_OK;
}

void gs_drum_diag(const gs_drum *d, gs_diag *out)
{
    if (d->ly) {
        /* a field written into gs_drum_conc's array is the state from now
         * on: taken in first, as a step would (the handle's own bookkeeping,
         * not a change the caller sees) */
        gs__dl_absorb((gs_drum *)d);
        gs__dl_diag(d, out);
        return;
    }
    double cb = d->p.mean, lo = INFINITY, hi = -INFINITY;
    gs_ksum a = {0, 0}, v = {0, 0};
    for (long i = 0; i < d->nfv; i++) {
        double ci = d->c[i], ai = d->area[i];
        gs_ksum_add(&a, ai);
        gs_ksum_add(&v, ai * (ci - cb) * (ci - cb));
        if (ci < lo) lo = ci;
        if (ci > hi) hi = ci;
    }
    out->t = d->t;
    out->id = gs_ksum_value(&v) / (gs_ksum_value(&a) * cb * (1 - cb));
    out->mass_rel_err = (drum_mass(d) - d->mass0) / d->mass0;
    out->c_min = lo;
    out->c_max = hi;
}

double gs_drum_time(const gs_drum *d) { return d->t; }
long gs_drum_steps(const gs_drum *d) { return d->nsteps; }
long gs_drum_steps_per_rotation(const gs_drum *d) { return d->M; }
size_t gs_drum_ncells(const gs_drum *d) { return (size_t)d->nfv; }
double *gs_drum_conc(gs_drum *d)
{
    if (d->ly) gs__dl_sync(d); /* the layer's and the bed's parts of each cell */
    return d->c;
}
const double *gs_drum_area(const gs_drum *d) { return d->area; }
const double *gs_drum_xc(const gs_drum *d) { return d->xc; }
const double *gs_drum_yc(const gs_drum *d) { return d->yc; }
double gs_drum_area_total(const gs_drum *d) { return d->area_drum; }
double gs_drum_mass0(const gs_drum *d) { return d->mass0; }
double gs_drum_spacing(const gs_drum *d) { return d->hs; }

/* Method 0: only c and the step count are state (every other array is
 * rebuilt per step; the initial mass is that of the construction, c =
 * mean).  Method 1: the layer's masses and the bed's areas and masses
 * (gs_drum_state), or a cells' field to start from (gs__dl_import). */
const double *gs_drum_state(gs_drum *d, size_t *n)
{
    if (!d || !n) return NULL;
    if (!d->ly) {
        *n = (size_t)d->nfv;
        return d->c;
    }
    gs__dl_absorb(d); /* a field written into gs_drum_conc's array first */
    *n = gs__dl_state_size(d);
    return gs__dl_state(d);
}

gs_status gs_drum_restore(gs_drum *d, const double *c, size_t n, long nsteps)
{
    if (!d || !c || nsteps < 0) return GS_EINVAL;
    int raw = d->ly && n == gs__dl_state_size(d);
    if (!raw) {
        if (n != (size_t)d->nfv) return GS_EINVAL;
        for (size_t q = 0; q < n; q++)
            if (!(c[q] >= -1e-9 && c[q] <= 1 + 1e-9) && !(isnan(c[q]) && d->ly && !d->mirror))
                return GS_EINVAL;
    }
    long n0 = d->nsteps;
    double t0 = d->t;
    d->nsteps = nsteps;
    d->t = (double)nsteps * d->dt;
    d->ablock = -1;
    d->psi2_step = -1;
    if (raw) {
        gs_status st = gs__dl_set_state(d, c);
        if (st != GS_OK) {
            d->nsteps = n0; /* the layer's node cache is rebuilt at the next step */
            d->t = t0;
        }
        return st;
    }
    memcpy(d->c, c, n * sizeof(double));
    return d->ly ? gs__dl_import(d) : GS_OK;
}

long gs_drum_locate(const gs_drum *d, double x, double z)
{
    /* drum-frame point of lab (x, z) at the current time */
    gframe f;
    frame(d->t, &f.ex, &f.ey, &f.nx, &f.ny);
    double X = f.ex * x + f.nx * z, Y = f.ey * x + f.ny * z;
    long i = (long)floor((X - d->x0) / d->hs), j = (long)floor((Y - d->x0) / d->hs);
    if (i < 0 || j < 0 || i >= d->n || j >= d->n) return -1;
    for (int k = 0; k < d->nv; k++)
        if (d->nx[k] * X + d->ny[k] * Y > d->hd[k]) return -1;
    return d->own[j * d->n + i];
}

int gs_drum_outline(const gs_drum *d, double *x, double *z, int max)
{
    gframe f;
    frame(d->t, &f.ex, &f.ey, &f.nx, &f.ny);
    int m = d->nv < max ? d->nv : max;
    for (int k = 0; k < m; k++) to_lab(&f, d->vx[k], d->vy[k], &x[k], &z[k]);
    return m;
}

/* ---- lobes ------------------------------------------------------------------- */

/* The cell holding drum-frame point (X, Y), -1 outside. */
static long cell_at(const gs_drum *d, double X, double Y)
{
    long i = (long)floor((X - d->x0) / d->hs), j = (long)floor((Y - d->x0) / d->hs);
    if (i < 0 || j < 0 || i >= d->n || j >= d->n) return -1;
    return d->own[j * d->n + i];
}

/* On circles of radius s r_in (r_in the inscribed circle's, s = 0.35 ..
 * 0.75), 256 points each over the full turn, c less the curve's mean; the
 * power of mode m = 1 .. 16 summed over the curves (a periodic sample, so
 * no window).  Thresholds as the circle's (src/lobes.c). */
void gs_drum_lobes(const gs_drum *d, gs_lobes *out)
{
    enum { NP = 256, KM = 16 };
    if (d->ly) gs__dl_sync((gs_drum *)d); /* a cache of the state, not the state */
    double power[KM + 1], rms2 = 0;
    int nrms = 0;
    memset(power, 0, sizeof power);
    for (int q = 0; q < 9; q++) {
        double sc = 0.35 + 0.05 * q, v[NP], mean = 0;
        int nm = 0;
        for (int k = 0; k < NP; k++) {
            double th = 2 * M_PI * k / NP, ux = cos(th), uy = sin(th), r = sc * d->rin;
            long i = cell_at(d, r * ux, r * uy);
            v[k] = i >= 0 ? d->c[i] : d->p.mean;
            if (!isnan(v[k])) mean += v[k], nm++;
        }
        /* a drum not full (above the chord, empty: NaN) is read where it
         * holds material, the rest of the curve at that part's mean */
        mean = nm ? mean / nm : d->p.mean;
        for (int k = 0; k < NP; k++)
            if (isnan(v[k])) v[k] = mean;
        for (int k = 0; k < NP; k++) {
            v[k] -= mean;
            rms2 += v[k] * v[k];
            nrms++;
        }
        for (int m = 1; m <= KM; m++) {
            double re = 0, im = 0;
            for (int k = 0; k < NP; k++) {
                re += v[k] * cos(2 * M_PI * m * k / NP);
                im += v[k] * sin(2 * M_PI * m * k / NP);
            }
            power[m] += re * re + im * im;
        }
    }
    gs_lobes_finish(power, KM, rms2, nrms, out);
}
