/*
 * test_column.c -- the segregation/diffusion step alone on one column
 * against the exact steady logistic profile (docs/model.md s.6), its order of
 * convergence, exact mass conservation, and bounds at Lambda Pe = 1000.
 */
#include <stdlib.h>

#include "check.h"
#include "granseg.h"
#include "gs_internal.h"

/* log(1 + e^x) without overflow */
static double softplus(double x) { return x > 0 ? x + log1p(exp(-x)) : log1p(exp(x)); }

/* Centre z0 of the exact steady logistic c = 1/(1 + e^{k (z - z0)}) on
 * (-1, 0) with mean cbar (docs/model.md s.6). */
static double logistic_z0(double k, double cbar)
{
    double a = k * (1 - cbar), b = k * cbar;
    return -(a + log(-expm1(-a)) - log(-expm1(-b))) / k;
}

/* Exact average over [a, b] from the antiderivative z - log(1 + e^{k(z - z0)})/k. */
static double logistic_cell(double a, double b, double k, double z0)
{
    return ((b - softplus(k * (b - z0)) / k) - (a - softplus(k * (a - z0)) / k)) / (b - a);
}

/* Exact intensity: int c (1 - c) = (c(-1) - c(0)) / k since c' = -k c (1 - c). */
static double logistic_intensity(double k, double cbar)
{
    double cl = gs_column_logistic(-1, k, cbar), ct = gs_column_logistic(0, k, cbar);
    return 1 - (cl - ct) / (k * cbar * (1 - cbar));
}

/* Steady state of the column with cells h (sum 1), Lambda = k, Pe = 1. */
static int steady(int n, const double *h, double k, double cbar, double *c)
{
    double *w = malloc((size_t)8 * (size_t)n * sizeof *w);
    for (int i = 0; i < n; i++) c[i] = cbar;
    gs_status st = w ? gs_segdiff_column(n, h, k, 1.0, 40.0, 2000, c, w) : GS_ENOMEM;
    free(w);
    return st == GS_OK;
}

/*
 * The flux is exact at rest: on 40 uniform cells the steady state is the
 * logistic at the cell centres for every k, logit c_{i+1} - logit c_i =
 * -k h, checked where both values lie in (1e-5, 1 - 1e-5): there the Newton
 * tolerance (updates below 1e-11) bounds the logit error by 1e-6, under
 * 1e-4 of k h for every k here.  (At k = 1000 no two neighbours of 40
 * cells lie in that range: k h = 25.)  The old central/upwind blend missed
 * by O(1) at k h > 2.
 */
static void exact_at_rest(void)
{
    double ks[] = {1, 10, 100, 300}, cbs[] = {0.5, 1.0 / 3};
    for (int q = 0; q < 8; q++) {
        int n = 40;
        double k = ks[q % 4], cb = cbs[q / 4], h[40], c[40], worst = 0;
        for (int i = 0; i < n; i++) h[i] = 1.0 / n;
        int ok = steady(n, h, k, cb, c), pairs = 0;
        for (int i = 0; i + 1 < n; i++) {
            if (c[i] < 1e-5 || c[i] > 1 - 1e-5 || c[i + 1] < 1e-5 || c[i + 1] > 1 - 1e-5) continue;
            double du = log(c[i + 1] / (1 - c[i + 1])) - log(c[i] / (1 - c[i]));
            double e = fabs(du + k / n) / (k / n);
            if (e > worst) worst = e;
            pairs++;
        }
        CHECK(ok && pairs > 0 && worst < 1e-4,
              "k=%g cbar=%.3f: steady logit steps = -k h to %.1e relative (%d pairs)", k, cb,
              worst, pairs);
    }
}

/*
 * The drum's remedy in one column: 40 uniform cells plus the focus that
 * gs_params_auto adds about the front (gs_focus_rule, gs_band_edges) keep
 * the steady profile within 1e-3 of the exact cell averages (mean absolute
 * difference) and the intensity within 1e-3 of the exact continuous one,
 * for k = Lambda Pe = 1 ... 1000.
 */
static void focused_column(void)
{
    double ks[] = {1, 3, 10, 30, 100, 300, 1000}, cbs[] = {0.5, 1.0 / 3};
    for (int q = 0; q < 14; q++) {
        double k = ks[q % 7], cb = cbs[q / 7], z0 = logistic_z0(k, cb), w = 1;
        double u0 = z0 + 1 < 0.01 ? 0.01 : z0 + 1 > 0.99 ? 0.99 : z0 + 1;
        int nf = gs_focus_rule(k, 40, u0, &w), n = 40 + nf;
        double *e = malloc((size_t)(n + 1) * sizeof *e), *h = malloc((size_t)n * sizeof *h);
        double *c = malloc((size_t)n * sizeof *c);
        gs_band_edges(40, nf, u0, w, e);
        for (int i = 0; i < n; i++) h[i] = e[i + 1] - e[i];
        int ok = steady(n, h, k, cb, c);
        double l1 = 0, var = 0;
        for (int i = 0; i < n; i++) {
            l1 += h[i] * fabs(c[i] - logistic_cell(e[i] - 1, e[i + 1] - 1, k, z0));
            var += h[i] * (c[i] - cb) * (c[i] - cb);
        }
        double I = var / (cb * (1 - cb)), Iex = logistic_intensity(k, cb);
        CHECK(ok && l1 < 1e-3 && fabs(I - Iex) < 1e-3,
              "k=%g cbar=%.3f, 40 + %d focus cells: profile %.1e from the exact averages, "
              "intensity %.6f vs exact %.6f", k, cb, nf, l1, I, Iex);
        free(e);
        free(h);
        free(c);
    }
}

/* gs_params_auto keeps the last probe grid's bands (accuracy.c): X* must not
 * depend on what was asked before, and another eps or fill is another probe. */
static double auto_x(gs_params p)
{
    return gs_params_auto(&p, NULL, 0) == GS_OK ? p.focus_x : -1;
}

static void auto_history(void)
{
    gs_params a, a2, b;
    gs_params_default(&a);
    a.lambda = 10;
    a.pe = 100;
    a.mean = 0.3;
    a2 = a;
    a2.mean = 0.6;
    b = a2;
    b.eps = 0.2;
    b.fill = 0.7;
    double xa = auto_x(a), xa2_kept = auto_x(a2), xb = auto_x(b), xa2 = auto_x(a2);
    double xb2 = auto_x(b), xa_again = auto_x(a);
    CHECK(xa > 0 && xa2 == xa2_kept && xb2 == xb && xa_again == xa && xa2 != xa && xb != xa2,
          "gs_params_auto: X* %.17g, %.17g (mean 0.6: %.17g after the same probe), %.17g "
          "(eps 0.2, fill 0.7), again %.17g, %.17g", xa, xa2, xa2_kept, xb, xb2, xa_again);
}

/* Exact average of the logistic over [a, b]. */
static double logistic_avg(double a, double b, double k, double cbar)
{
    int n = 400;
    double s = 0;
    for (int i = 0; i < n; i++) /* midpoint rule, fine enough: n = 400 */
        s += gs_column_logistic(a + (i + 0.5) * (b - a) / n, k, cbar);
    return s / n;
}

static double steady_error(int n, double k, double cbar, double *intensity)
{
    double *c = malloc((size_t)n * sizeof *c);
    for (int i = 0; i < n; i++) c[i] = cbar;
    /* Pe = 1, Lambda = k: diffusion time 1, run to t = 40 */
    gs_status st = gs_column_advance(n, k, 1.0, 40.0, 2000, c);
    double err = 0, var = 0;
    for (int i = 0; i < n; i++) {
        double a = -1 + (double)i / n, b = -1 + (double)(i + 1) / n;
        err += fabs(c[i] - logistic_avg(a, b, k, cbar)) / n;
        var += (c[i] - cbar) * (c[i] - cbar) / n;
    }
    *intensity = var / (cbar * (1 - cbar));
    free(c);
    return st == GS_OK ? err : INFINITY;
}

/*
 * The size law's sub-step (a fused loop with a tridiagonal solve eliminated
 * from both ends, segdiff.c) against the general law's loop (the Thomas
 * algorithm) with g = 1, the same equations: every column length from 2 to
 * 41 (odd and even, the middle row at the bottom for n = 2), non-uniform
 * heights, a rough start, stiff and mild cases, 20 sub-steps.
 */
static void fast_path_matches_general(void)
{
    double worst = 0, mass = 0;
    int ok = 1;
    unsigned long r = 12345;
    for (int q = 0; q < 2; q++) {
        double seg = q ? 5.0 : 0.2, dif = q ? 0.002 : 0.05;
        for (int n = 2; n <= 41; n++) {
            double h[41], c1[41], c2[41], gp[41], gm[41], work[8 * 41], tau, theta;
            double law[4] = {1, 0, 0, 0};
            for (int k = 0; k < n; k++) {
                r = r * 6364136223846793005UL + 1442695040888963407UL;
                h[k] = (0.3 + (double)(r >> 40) / (double)(1UL << 24)) / n;
                r = r * 6364136223846793005UL + 1442695040888963407UL;
                c1[k] = c2[k] = (double)(r >> 40) / (double)(1UL << 24);
            }
            int nsub = gs_column_plan(n, h, seg, dif, 0.05, 4, gp, gm, &tau, &theta);
            gs_colflux fs = {gp, gm, h, seg, dif, NULL}, fl = {gp, gm, h, seg, dif, law};
            double m0 = 0, m1 = 0;
            for (int k = 0; k < n; k++) m0 += h[k] * c1[k];
            for (int s = 0; s < 20 * nsub && ok; s++)
                ok = gs_column_substep(n, &fs, tau, theta, c1, work) == GS_OK &&
                     gs_column_substep(n, &fl, tau, theta, c2, work) == GS_OK;
            for (int k = 0; k < n; k++) {
                if (fabs(c1[k] - c2[k]) > worst) worst = fabs(c1[k] - c2[k]);
                m1 += h[k] * c1[k];
            }
            if (fabs(m1 - m0) / m0 > mass) mass = fabs(m1 - m0) / m0;
        }
    }
    CHECK(ok && worst < 1e-12 && mass < 1e-13,
          "size-law sub-step = general loop with g = 1, n = 2..41: max difference %.1e, "
          "mass %.1e",
          worst, mass);
}

/*
 * gs_segdiff_apply advances the columns of a drum four at a time, in the
 * lanes of vectors (segdiff.c group_substeps: four lanes with AVX2, two
 * without, forced here by gs_segdiff_lanes = 2); each column's arithmetic
 * is meant to be exactly what it is alone.  Against gs_column_substep
 * column by column, bitwise, on the automatic grids of the default, of a
 * strongly segregating case and of fills 0.7 and 0.3, from a rough field,
 * over 10 half steps, with either kernel.
 */
static void lanes_match_single(void)
{
    double lp[4][3] = {{1, 5, 0.5}, {10, 10, 0.5}, {1, 5, 0.7}, {2, 50, 0.3}};
    for (int q = 0; q < 8; q++) {
        gs_segdiff_lanes = q < 4 ? 0 : 2;
        gs_params p;
        gs_params_default(&p);
        p.lambda = lp[q % 4][0];
        p.pe = lp[q % 4][1];
        p.fill = lp[q % 4][2];
        int ok = gs_params_auto(&p, NULL, 0) == GS_OK;
        gs_grid g;
        gs_segdiff sd;
        ok = ok && gs_grid_build(&g, &p, 2 * GS_PI / p.steps_per_rotation) == GS_OK;
        ok = ok && gs_segdiff_build(&sd, &g, &p) == GS_OK;
        size_t n = ok ? (size_t)g.ncells : 1, nm = ok ? (size_t)sd.nmax : 1;
        double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
        double *work = malloc(GS_SEGDIFF_WORK(nm) * sizeof *work);
        double *cg = malloc(nm * sizeof *cg);
        unsigned long r = 99;
        for (size_t i = 0; i < n; i++) {
            r = r * 6364136223846793005UL + 1442695040888963407UL;
            a[i] = b[i] = (double)(r >> 40) / (double)(1UL << 24);
        }
        long diff = 0;
        for (int step = 0; ok && step < 10; step++) {
            ok = gs_segdiff_apply(&sd, a, 0.5 * g.dt, work) == GS_OK;
            for (int i = 0; ok && i < sd.ncol; i++) {
                const gs_column *col = &sd.cols[i];
                if (col->n < 2) continue;
                for (int k = 0; k < col->n; k++) {
                    double m = 0;
                    for (long t = col->first[k]; t < col->first[k + 1]; t++)
                        m += b[col->members[t]] * col->marea[t];
                    cg[k] = m / col->areas[k];
                }
                gs_colflux f = {col->gp, col->gm, col->h, sd.lambda * sd.eps,
                                sd.eps * sd.eps / sd.pe, NULL};
                for (int s = 0; ok && s < col->nsub; s++)
                    ok = gs_column_substep(col->n, &f, col->tau, col->theta, cg, work) == GS_OK;
                for (int k = 0; k < col->n; k++)
                    for (long t = col->first[k]; t < col->first[k + 1]; t++)
                        b[col->members[t]] = cg[k];
            }
            for (size_t i = 0; ok && i < n; i++) diff += a[i] != b[i];
        }
        CHECK(ok && diff == 0,
              "Lambda = %g, Pe = %g, fill %g, %s: columns advanced in vector lanes = one at "
              "a time, bitwise (%ld values differ over 10 half steps)",
              p.lambda, p.pe, p.fill, q < 4 ? "the processor's kernel" : "two lanes", diff);
        free(a);
        free(b);
        free(work);
        free(cg);
        if (ok) {
            gs_segdiff_free(&sd);
            gs_grid_free(&g);
        }
    }
    gs_segdiff_lanes = 0;
}

int main(void)
{
    fast_path_matches_general();
    lanes_match_single();
    exact_at_rest();
    focused_column();
    auto_history();
    /* logistic profile itself: mean cbar and the closed-form intensity */
    for (int t = 0; t < 2; t++) {
        double k = t ? 5 : 40, cb = t ? 0.5 : 1.0 / 3;
        double m = logistic_avg(-1, 0, k, cb);
        CHECK(fabs(m - cb) < 1e-5, "logistic k=%g has mean %.8f (want %.8f)", k, m, cb);
    }
    int ns[] = {10, 20, 40, 80};
    double ks[] = {2, 5};
    for (int q = 0; q < 2; q++) {
        double k = ks[q], e[4], I[4];
        for (int j = 0; j < 4; j++) e[j] = steady_error(ns[j], k, 0.5, &I[j]);
        double Iex = 1 - 4 / k * tanh(k / 4);
        for (int j = 1; j < 4; j++) {
            double order = log(e[j - 1] / e[j]) / log(2.0);
            CHECK(order > 1.8, "k=%g n=%d: L1 error %.3e, order %.2f (want > 1.8)", k,
                  ns[j], e[j], order);
        }
        CHECK(fabs(I[3] - Iex) < 2e-3 * Iex,
              "k=%g: intensity %.6f vs exact 1-(4/k)tanh(k/4) = %.6f", k, I[3], Iex);
        CHECK(fabs(I[3] - Iex) < fabs(I[0] - Iex),
              "k=%g: intensity error falls with n (%.2e -> %.2e)", k, fabs(I[0] - Iex),
              fabs(I[3] - Iex));
    }
    /* mean 1/3 */
    {
        double I, e = steady_error(80, 5, 1.0 / 3, &I);
        CHECK(e < 2e-3, "k=5 cbar=1/3: L1 error %.2e", e);
    }
    /* strong segregation: mass exact, bounds, monotone profile */
    double lp[][2] = {{1000, 1}, {100, 10}, {10, 100}};
    for (int q = 0; q < 3; q++) {
        int n = 40;
        double c[40], m0 = 0, m1 = 0;
        for (int i = 0; i < n; i++) { c[i] = 0.5 + 0.3 * sin(7.0 * i); m0 += c[i]; }
        int ok = 1;
        double lo = 1, hi = 0;
        for (int s = 0; s < 200 && ok; s++) {
            ok = gs_column_advance(n, lp[q][0], lp[q][1], 0.0157, 1, c) == GS_OK;
            for (int i = 0; i < n; i++) {
                if (c[i] < lo) lo = c[i];
                if (c[i] > hi) hi = c[i];
            }
        }
        int mono = 1;
        for (int i = 0; i < n; i++) m1 += c[i];
        for (int i = 1; i < n; i++) mono &= c[i] <= c[i - 1] + 1e-12;
        CHECK(ok && lo >= 0 && hi <= 1, "Lambda=%g Pe=%g (one sub-step): c in [%.3e, 1-%.3e]",
              lp[q][0], lp[q][1], lo, 1 - hi);
        CHECK(fabs(m1 - m0) < 1e-12 * m0, "Lambda=%g Pe=%g: mass change %.2e", lp[q][0],
              lp[q][1], (m1 - m0) / m0);
        CHECK(mono, "Lambda=%g Pe=%g: steady profile decreases upward", lp[q][0], lp[q][1]);
    }
    return CHECK_DONE();
}
