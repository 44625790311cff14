/*
 * A research instrument (docs/method.md s.13 "Equal-time layer cells"): the
 * half-full circle with every ring cut into cells of equal time dt from
 * its layer entry, dt = t_L / nL, so that the layer holds nL cells of every
 * band, each an interval of the layer phase.  The flow map is then a shift
 * by one cell, exact everywhere but where a ring closes (its period is not
 * a multiple of dt: those overlaps are integrated over X).  Segregation and
 * diffusion act across the band edges of each "phase column" (the cells of
 * one phase interval in every band), with each edge's exact horizontal
 * extent: seg X (cos phi0 - cos phi1) and dif X int sin^2 phi dphi /
 * (eps dX), in the exchange flux of src/segdiff.c (the library's column
 * sub-step).  Two couplings in time:
 *   split   S(dt/2) shift S(dt/2), each phase column with the coefficients
 *           of its interval, M theta-scheme sub-steps per half step;
 *   window  no splitting in the layer: M sub-steps per step, each cell with
 *           the coefficients of the phase window it occupies at the
 *           sub-step's midpoint (clipped at the layer's ends).
 * What it leaves out: in these coordinates the vertical diffusion is no
 * longer one-dimensional.  The flux through a band edge has a cross term
 * (dif / eps) int c_phi sin phi cos phi dphi, and the phase rays, nearly
 * horizontal at the layer's ends, carry a vertical flux of their own
 * between the cells of one band; both are dropped here, so the scheme
 * converges to another model (by how much was not measured).  A research
 * instrument, not the library's grid, not in the test run.
 *
 * usage: gs_phase_layer LAMBDA PE EPS BANDS FOCUS NL ROTATIONS split|window M [W]
 *   FOCUS extra bands about X* = 0.7254 of half width W (default 2/(L Pe)).
 * Prints Id and 1 - Id at ROTATIONS (linear in time between steps), the
 * cell count, the area against pi/2 and the mass error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"

static double bern(double x) { return fabs(x) < 1e-8 ? 1 - 0.5 * x : x / expm1(x); }

typedef struct {
    int nb, nL;
    double eps, seg, dif, dt, om;
    const double *Xe, *Xc, *A;
    const long *bs;
} layer;

/* face coefficients of phase window [f0, f1] (clipped to [0, pi]) into
 * gp, gm (nb - 1) and the theta for sub-step tau; the cell areas are those
 * of phase column j (every band's cell j has its band's full-cell area). */
static double coeffs(const layer *L, int j, double f0, double f1, double tau, double *gp,
                     double *gm)
{
    if (f0 < 0) f0 = 0;
    if (f1 > M_PI) f1 = M_PI;
    double dcos = f1 > f0 ? cos(f0) - cos(f1) : 0;
    double I = f1 > f0 ? 0.5 * (f1 - f0) - 0.25 * (sin(2 * f1) - sin(2 * f0)) : 0;
    for (int b = 0; b + 1 < L->nb; b++) {
        double X = L->Xe[b + 1], dX = L->Xc[b + 1] - L->Xc[b];
        double S = L->seg * X * dcos, G = L->dif * X * I / (L->eps * dX);
        gp[b] = G > 0 ? G * bern(S / G) : 0;
        gm[b] = gp[b] + S;
    }
    double rmax = 0;
    for (int b = 0; b < L->nb; b++) {
        double r = (b > 0 ? gm[b - 1] : 0) + (b + 1 < L->nb ? gm[b] : 0);
        r /= L->A[L->bs[b] + j];
        if (r > rmax) rmax = r;
    }
    double th = rmax > 0 ? 1 - 1 / (tau * rmax) : 0.5;
    return th < 0.5 ? 0.5 : th;
}

int main(int argc, char **argv)
{
    if (argc < 10) {
        fprintf(stderr, "usage: gs_phase_layer LAMBDA PE EPS BANDS FOCUS NL ROTATIONS "
                        "split|window M [W]\n");
        return 2;
    }
    double lam = atof(argv[1]), pe = atof(argv[2]), eps = atof(argv[3]);
    int n0 = atoi(argv[4]), nf = atoi(argv[5]), nL = atoi(argv[6]);
    double rot = atof(argv[7]);
    int window = strcmp(argv[8], "window") == 0, msub = atoi(argv[9]);
    double fw = argc > 10 ? atof(argv[10]) : 2.0 / (lam * pe);
    if (!(lam > 0 && pe > 0 && eps > 0 && eps < 0.5 && n0 >= 4 && nf >= 0 && nL >= 2 && rot > 0 &&
          msub >= 1 && fw > 0 && (window || strcmp(argv[8], "split") == 0))) {
        fprintf(stderr, "gs_phase_layer: bad arguments\n");
        return 2;
    }
    int nb = n0 + nf;
    double om = (1 - eps * eps) / eps, tl = M_PI / om, dt = tl / nL;
    double *Xe = malloc((size_t)(nb + 1) * sizeof *Xe), *Xc = malloc((size_t)nb * sizeof *Xc);
    gs_band_edges(n0, nf, 0.7254, fw, Xe);
    for (int b = 0; b < nb; b++) { /* area centroid in X (dA ~ X dX) */
        double a = Xe[b], c = Xe[b + 1];
        Xc[b] = (2.0 / 3.0) * (c * c * c - a * a * a) / (c * c - a * a);
    }
    /* rings: cells of length dt in s from the layer entry, the last cut at
     * the period T(X) (which varies across a band) */
    long *bs = malloc((size_t)(nb + 1) * sizeof *bs);
    bs[0] = 0;
    for (int b = 0; b < nb; b++) {
        double X = Xe[b + 1], T = tl + M_PI - 2 * atan(eps * sqrt(1 - X * X) / X);
        bs[b + 1] = bs[b] + (long)ceil(T / dt - 1e-12);
    }
    long N = bs[nb];
    double *A = calloc((size_t)N, sizeof *A);
    long cap = 4 * N, nt = 0;
    long *ti = malloc((size_t)cap * sizeof *ti), *tj = malloc((size_t)cap * sizeof *tj);
    double *tv = malloc((size_t)cap * sizeof *tv);
    enum { NS = 32, NG = 6 };
    static const double gx[NG] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                  0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
    static const double gw[NG] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                  0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
    for (int b = 0; b < nb; b++) {
        int m = (int)(bs[b + 1] - bs[b]);
        double *W = calloc((size_t)m * (size_t)m, sizeof *W); /* W[dst m + src] */
        for (int sub = 0; sub < NS; sub++) {
            double a = Xe[b] + (Xe[b + 1] - Xe[b]) * sub / NS;
            double e = Xe[b] + (Xe[b + 1] - Xe[b]) * (sub + 1) / NS;
            for (int q = 0; q < NG; q++) {
                double X = 0.5 * (a + e) + 0.5 * (e - a) * gx[q];
                double w = 0.5 * (e - a) * gw[q] * (1 - eps * eps) * X;
                double T = tl + M_PI - 2 * atan(eps * sqrt(1 - X * X) / X);
                for (int i = 0; i < m; i++) {
                    double p0 = i * dt, p1 = fmin((i + 1) * dt, T);
                    if (p1 <= p0) continue;
                    A[bs[b] + i] += w * (p1 - p0);
                    double pc[2][2];
                    int np = 0;
                    if (p0 + dt < T) { pc[np][0] = p0 + dt; pc[np][1] = fmin(p1 + dt, T); np++; }
                    if (p1 + dt > T) { pc[np][0] = fmax(p0 + dt, T) - T; pc[np][1] = p1 + dt - T; np++; }
                    for (int k = 0; k < np; k++)
                        for (int d = (int)floor(pc[k][0] / dt); d < m; d++) {
                            double e0 = fmax(pc[k][0], d * dt);
                            double e1 = fmin(fmin(pc[k][1], (d + 1) * dt), T);
                            if (e1 > e0) W[(size_t)d * m + i] += w * (e1 - e0);
                            if ((d + 1) * dt >= pc[k][1]) break;
                        }
                }
            }
        }
        for (int d = 0; d < m; d++)
            for (int i = 0; i < m; i++) {
                double v = W[(size_t)d * m + i];
                if (!(v > 0)) continue;
                if (nt == cap) {
                    cap *= 2;
                    ti = realloc(ti, (size_t)cap * sizeof *ti);
                    tj = realloc(tj, (size_t)cap * sizeof *tj);
                    tv = realloc(tv, (size_t)cap * sizeof *tv);
                }
                ti[nt] = bs[b] + d;
                tj[nt] = bs[b] + i;
                tv[nt++] = v;
            }
        free(W);
    }
    for (long t = 0; t < nt; t++) tv[t] /= A[ti[t]]; /* row-stochastic */
    layer L = {nb, nL, eps, lam * eps, eps * eps / pe, dt, om, Xe, Xc, A, bs};
    /* coefficients per phase column j and sub-step q: split, the 2 msub
     * sub-steps of the two half steps (the column's whole interval); window,
     * the msub sub-steps of the step (the window at each one's midpoint) */
    int nsub = window ? msub : 2 * msub;
    double tau = window ? dt / msub : 0.5 * dt / msub, dph = M_PI / nL;
    size_t nco = (size_t)nL * (size_t)nsub * (size_t)nb;
    double *gp = malloc(nco * sizeof *gp), *gm = malloc(nco * sizeof *gm);
    double *th = malloc((size_t)nL * (size_t)nsub * sizeof *th);
    for (int j = 0; j < nL; j++)
        for (int q = 0; q < nsub; q++) {
            size_t o = ((size_t)j * (size_t)nsub + (size_t)q);
            double f0 = j * dph, f1 = (j + 1) * dph;
            if (window) { /* the window at the sub-step's midpoint */
                double sh = om * (q + 0.5) * tau;
                f0 += sh;
                f1 += sh;
            }
            th[o] = coeffs(&L, j, f0, f1, tau, gp + o * (size_t)nb, gm + o * (size_t)nb);
        }
    double *c = malloc((size_t)N * sizeof *c), *c2 = malloc((size_t)N * sizeof *c2);
    double *col = malloc((size_t)nb * sizeof *col), *h = malloc((size_t)nb * sizeof *h);
    double *work = malloc(8 * (size_t)nb * sizeof *work);
    for (long i = 0; i < N; i++) c[i] = 0.5;
    gs_ksum ak = {0, 0}, mk = {0, 0};
    for (long i = 0; i < N; i++) {
        gs_ksum_add(&ak, A[i]);
        gs_ksum_add(&mk, A[i] * c[i]);
    }
    double atot = gs_ksum_value(&ak), mass0 = gs_ksum_value(&mk);
    double tend = rot * 2 * M_PI, idp = 0, idv = 0;
    long nst = (long)ceil(tend / dt - 1e-12);
    for (long st = 0; st < nst; st++) {
        /* one column pass: sub-steps q0 .. q1 of every phase column */
        for (int pass = 0; pass < (window ? 1 : 2); pass++) {
            int q0 = window ? 0 : pass * msub, q1 = window ? msub : (pass + 1) * msub;
            for (int j = 0; j < nL; j++) {
                for (int b = 0; b < nb; b++) {
                    col[b] = c[bs[b] + j];
                    h[b] = A[bs[b] + j];
                }
                for (int q = q0; q < q1; q++) {
                    size_t o = (size_t)j * (size_t)nsub + (size_t)q;
                    gs_colflux fl = {gp + o * (size_t)nb, gm + o * (size_t)nb, h, L.seg, L.dif, NULL};
                    if (gs_column_substep(nb, &fl, tau, th[o], col, work) != GS_OK) {
                        fprintf(stderr, "gs_phase_layer: column step failed\n");
                        return 1;
                    }
                }
                for (int b = 0; b < nb; b++) c[bs[b] + j] = col[b];
            }
            if (pass == 0) { /* the shift */
                memset(c2, 0, (size_t)N * sizeof *c2);
                for (long t = 0; t < nt; t++) c2[ti[t]] += tv[t] * c[tj[t]];
                memcpy(c, c2, (size_t)N * sizeof *c);
            }
        }
        gs_ksum vk = {0, 0};
        for (long i = 0; i < N; i++) gs_ksum_add(&vk, A[i] * (c[i] - 0.5) * (c[i] - 0.5));
        idp = idv;
        idv = gs_ksum_value(&vk) / (atot * 0.25);
    }
    /* Id at tend, linear between the last two steps */
    double f = (tend - (double)(nst - 1) * dt) / dt, id = idp + f * (idv - idp);
    mk = (gs_ksum){0, 0};
    for (long i = 0; i < N; i++) gs_ksum_add(&mk, A[i] * c[i]);
    printf("bands %d+%d  phase cells %d  %s  cells %ld  area/(pi/2)-1 %.1e  Id %.6f  1-Id %.6f  "
           "mass %.1e\n",
           n0, nf, nL, window ? "window" : "split", N, atot / (M_PI / 2) - 1, id, 1 - id,
           (gs_ksum_value(&mk) - mass0) / mass0);
    free(Xe); free(Xc); free(bs); free(A); free(ti); free(tj); free(tv);
    free(gp); free(gm); free(th); free(c); free(c2); free(col); free(h); free(work);
    return 0;
}
