/*
 * test_errbar.c -- the error bar on Id is honest: over eight cases spanning
 * Lambda Pe = 0.5 ... 500, eps = 0.05 ... 0.25, fill 0.3 ... 0.7 and mean
 * 1/3 and 1/2, at the automatic resolution (gs_params_auto), the error bar
 * from the companion runs (gs_errest) must hold the true error, taken as
 * |Id - Id_x4| with Id_x4 from every count (bands, focus bands, columns,
 * steps, sub-step cap) times four, and must be at most ten times it.
 * Both bounds are the acceptance criteria, not fitted to these runs.
 *   usage: test_errbar [rotations]   (default 1.5; GS_ERRBAR_ROT overrides)
 */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "granseg.h"

typedef struct { double lambda, pe, eps, fill, mean; } kase;

static double run_id(const gs_params *p, double t, gs_idest *ie)
{
    gs_sim *s;
    gs_errest *e = NULL;
    if (gs_sim_new(p, &s) != GS_OK) return NAN;
    if (ie && gs_errest_new(s, &e) != GS_OK) { gs_sim_free(s); return NAN; }
    gs_status st = gs_sim_run_to(s, t);
    gs_diag d;
    gs_sim_diag(s, &d);
    if (ie && st == GS_OK) st = gs_errest_run_to(e, gs_sim_time(s));
    if (ie && st == GS_OK) st = gs_errest_eval(e, d.id, ie);
    gs_errest_free(e);
    gs_sim_free(s);
    return st == GS_OK ? d.id : NAN;
}

/* The companions answer at any time not before the last one asked (a
 * signal can stop the run between output times), the same time twice, and
 * refuse earlier times. */
static void any_time(void)
{
    gs_params p;
    gs_params_default(&p);
    gs_params_auto(&p, NULL, 0);
    gs_sim *s;
    gs_errest *e;
    if (gs_sim_new(&p, &s) != GS_OK || gs_errest_new(s, &e) != GS_OK) {
        CHECK(0, "errest set up");
        return;
    }
    double dt = 2 * GS_PI / p.steps_per_rotation, ts[] = {10 * dt, 10 * dt, 13 * dt, 13.5 * dt};
    int ok = 1;
    gs_idest ie;
    for (int k = 0; k < 4; k++) {
        gs_sim_run_to(s, ts[k]);
        gs_diag d;
        gs_sim_diag(s, &d);
        ok &= gs_errest_run_to(e, ts[k]) == GS_OK && gs_errest_eval(e, d.id, &ie) == GS_OK &&
              ie.err >= 0 && ie.id_quarter > 0;
    }
    CHECK(ok, "companions at 10, 10, 13, 13.5 steps (off their own steps): Id_err %.2e", ie.err);
    CHECK(gs_errest_run_to(e, 2 * dt) == GS_EINVAL, "an earlier time is refused");
    gs_errest_free(e);
    gs_sim_free(s);
}

/* The bar's rule on given values (gs_id_error, gs_id_error_split). */
static void rule(void)
{
    double e, q, o;
    /* monotone, order 1: 3 |id2 - id1| */
    gs_id_error(0.5, 0.49, 0.47, &e, &o);
    CHECK(fabs(e - 0.03) < 1e-15 && fabs(o - 1) < 1e-12, "joint bar 3 |Id_1/2 - Id| = %.3g, order %.3g", e, o);
    /* differences of opposite signs: 3 max(|d12|, |d24| / 2) */
    gs_id_error(0.5, 0.49, 0.51, &e, NULL);
    CHECK(fabs(e - 0.03) < 1e-15, "sign change: 3 max(|d12|, |d24|/2) = %.3g", e);
    /* space and time errors of one sign: the joint bar unchanged */
    gs_id_error(0.5, 0.49, 0.47, &e, NULL);
    gs_id_error_split(0.5, 0.49, 0.47, 0.495, &q, NULL);
    CHECK(q == e, "Es = -0.005, Et = -0.005: bar %.3g = the joint one", q);
    /* opposite signs, nearly cancelling: at least 3 min(|Es|, |Et|) */
    gs_id_error_split(0.5, 0.4999, 0.4997, 0.505, &q, NULL);
    CHECK(fabs(q - 3 * 0.005) < 1e-12, "Es = +0.005, Et = -0.0051: bar %.4g = 3 min(|Es|, |Et|)", q);
    /* opposite signs where the joint bar is larger already */
    gs_id_error_split(0.5, 0.48, 0.46, 0.501, &q, NULL);
    CHECK(fabs(q - 0.06) < 1e-12, "Es = +0.001, Et = -0.021: bar %.3g = the joint one", q);
}

int main(int argc, char **argv)
{
    rule();
    any_time();
    double rot = argc > 1 ? atof(argv[1]) : 1.5;
    if (getenv("GS_ERRBAR_ROT")) rot = atof(getenv("GS_ERRBAR_ROT"));
    const kase ks[] = {
        {0.1, 5, 0.1, 0.5, 0.5},   {1, 5, 0.05, 0.5, 0.5}, {1, 5, 0.25, 0.5, 0.5},
        {2, 10, 0.1, 0.3, 0.5},    {4, 10, 0.1, 0.7, 0.5}, {10, 10, 0.1, 0.5, 0.5},
        {5, 20, 0.15, 0.4, 1.0 / 3}, {25, 20, 0.1, 0.5, 0.5},
    };
    int nk = (int)(sizeof ks / sizeof ks[0]);
    printf("rotations %g\n", rot);
    for (int k = 0; k < nk; k++) {
        gs_params p;
        gs_params_default(&p);
        p.lambda = ks[k].lambda;
        p.pe = ks[k].pe;
        p.eps = ks[k].eps;
        p.fill = ks[k].fill;
        p.mean = ks[k].mean;
        CHECK(gs_params_auto(&p, NULL, 0) == GS_OK, "case %d: automatic resolution", k);
        gs_idest ie;
        double id = run_id(&p, rot * 2 * GS_PI, &ie);
        gs_params f;
        CHECK(gs_params_refine(&p, 4, &f) == GS_OK, "case %d: x4 resolution", k);
        double id4 = run_id(&f, rot * 2 * GS_PI, NULL);
        double tru = fabs(id - id4);
        printf("case %d: Lambda Pe = %g, eps %g, fill %g, mean %.3g: Id %.6f, x4 %.6f, "
               "half %.6f, quarter %.6f, space half %.6f, true error %.2e, bar %.2e (observed order %.2f), "
               "ratio %.2f\n",
               k, p.lambda * p.pe, p.eps, p.fill, p.mean, id, id4, ie.id_half, ie.id_quarter, ie.id_space_half, tru,
               ie.err, ie.order, ie.err / tru);
        fflush(stdout);
        CHECK(id == id && id4 == id4, "case %d: both runs finish", k);
        CHECK(tru <= ie.err, "case %d: true error %.2e inside the bar %.2e", k, tru, ie.err);
        CHECK(ie.err <= 10 * tru, "case %d: bar %.2e at most 10x the true error %.2e", k,
              ie.err, tru);
    }
    return CHECK_DONE();
}
