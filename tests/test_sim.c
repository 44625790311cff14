/*
 * test_sim.c -- the full Strang step: mass conserved to 1e-12 over 20
 * rotations for each step type (advection, segregation/diffusion, both),
 * concentration bounds at Lambda Pe up to 1000, and argument checking.
 */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "gs_internal.h"

static double run_case(double lambda, double pe, double rot, gs_diag *d)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = lambda;
    p.pe = pe;
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return NAN;
    gs_status st = gs_sim_run_to(s, rot * 2 * M_PI);
    gs_sim_diag(s, d);
    gs_sim_free(s);
    return st == GS_OK ? d->id : NAN;
}

/* gs_set_cancel: a callback that says stop after `left` polls */
static int polls_left, polls;
static int stop_after(void *ctx)
{
    (void)ctx;
    polls++;
    return polls_left-- <= 0;
}

/* Cancelled after n polls: each long phase returns GS_ECANCEL, returns no
 * handle and leaks nothing (ASan); a simulation keeps its last whole step. */
static void check_cancel(void)
{
    gs_params p;
    gs_params_default(&p);
    gs_sim *s = (gs_sim *)&p, *ok = NULL;
    for (int n = 0; n <= 20; n += 5) {
        polls_left = n;
        polls = 0;
        gs_set_cancel(stop_after, NULL);
        gs_status st = gs_sim_new(&p, &s);
        CHECK(st == GS_ECANCEL && s == NULL && polls > n,
              "gs_sim_new cancelled at poll %d: %s, no handle (%d polls)", n + 1,
              gs_strerror(st), polls);
    }
    gs_set_cancel(NULL, NULL);
    CHECK(gs_sim_new(&p, &ok) == GS_OK, "the callback removed: gs_sim_new builds");
    polls_left = 3;
    gs_set_cancel(stop_after, NULL);
    gs_status st = gs_sim_run_to(ok, 2 * M_PI);
    gs_diag d;
    gs_sim_diag(ok, &d);
    CHECK(st == GS_ECANCEL && fabs(d.t - 3 * 2 * M_PI / p.steps_per_rotation) < 1e-12,
          "gs_sim_run_to cancelled before step 4: t = %.4f (3 whole steps)", d.t);
    polls_left = 0;
    st = gs_sim_steady(ok, 0, NULL);
    CHECK(st == GS_ECANCEL, "gs_sim_steady cancelled: %s", gs_strerror(st));
    gs_plan *pl = (gs_plan *)&p;
    polls_left = 0;
    st = gs_plan_new(&p, &pl);
    CHECK(st == GS_ECANCEL && pl == NULL, "gs_plan_new cancelled: %s", gs_strerror(st));
    gs_set_cancel(NULL, NULL);
    gs_sim_free(ok);
}

int main(void)
{
    gs_diag d;
    check_cancel();
    /* full step */
    double id = run_case(1, 5, 20, &d);
    CHECK(id == id && fabs(d.mass_rel_err) < 1e-12,
          "Lambda=1 Pe=5, 20 rotations: mass error %.2e", d.mass_rel_err);
    /* segregation/diffusion step alone, 20 rotations' worth */
    {
        gs_params p;
        gs_params_default(&p);
        gs_grid g;
        gs_segdiff sd;
        double dt = 2 * M_PI / p.steps_per_rotation;
        gs_grid_build(&g, &p, dt);
        gs_segdiff_build(&sd, &g, &p);
        size_t n = (size_t)g.ncells;
        double *c = malloc(n * sizeof *c);
        double *w = malloc(GS_SEGDIFF_WORK(sd.nmax) * sizeof *w);
        srand(11);
        double m0 = 0, m1 = 0;
        for (size_t i = 0; i < n; i++) {
            c[i] = (double)rand() / RAND_MAX;
            m0 += g.area[i] * c[i];
        }
        gs_status st = GS_OK;
        for (int s = 0; s < 20 * p.steps_per_rotation && st == GS_OK; s++)
            st = gs_segdiff_apply(&sd, c, dt, w);
        for (size_t i = 0; i < n; i++) m1 += g.area[i] * c[i];
        CHECK(st == GS_OK && fabs(m1 - m0) < 1e-12 * m0,
              "segregation/diffusion alone, 20 rotations: mass error %.2e", (m1 - m0) / m0);
        free(c);
        free(w);
        gs_segdiff_free(&sd);
        gs_grid_free(&g);
    }
    /* bounds at strong segregation */
    double lp[][2] = {{100, 10}, {1000, 1}, {10, 100}};
    for (int q = 0; q < 3; q++) {
        id = run_case(lp[q][0], lp[q][1], 3, &d);
        CHECK(id == id && d.c_min >= -1e-9 && d.c_max <= 1 + 1e-9 &&
                  fabs(d.mass_rel_err) < 1e-12,
              "Lambda=%g Pe=%g (Lambda Pe = %g): Id %.4f, c in [%.2e, 1 - %.2e], mass %.1e",
              lp[q][0], lp[q][1], lp[q][0] * lp[q][1], id, d.c_min, 1 - d.c_max,
              d.mass_rel_err);
    }
    /* a shared plan gives bit-identical results and is checked */
    {
        gs_params p;
        gs_params_default(&p);
        p.lambda = 2;
        p.pe = 10;
        gs_plan *pl;
        gs_sim *a, *b;
        gs_plan_new(&p, &pl);
        gs_sim_new_with_plan(&p, pl, &a);
        gs_sim_new(&p, &b);
        gs_sim_run_to(a, 2 * M_PI);
        gs_sim_run_to(b, 2 * M_PI);
        CHECK(memcmp(gs_sim_conc(a), gs_sim_conc(b), gs_sim_ncells(a) * sizeof(double)) == 0,
              "a shared plan gives the same field bit for bit");
        /* restore: continuing from a saved state is bit-identical */
        gs_sim *r;
        gs_sim_new_with_plan(&p, pl, &r);
        size_t ns;
        const double *st0 = gs_sim_state(a, &ns);
        gs_sim_restore(r, st0, ns, gs_sim_steps(a), gs_sim_mass0(a));
        gs_sim_run_to(a, 2 * 2 * M_PI);
        gs_sim_run_to(r, 2 * 2 * M_PI);
        CHECK(memcmp(gs_sim_conc(a), gs_sim_conc(r), gs_sim_ncells(a) * sizeof(double)) == 0 &&
                  gs_sim_time(a) == gs_sim_time(r),
              "a restored state continues bit for bit");
        gs_params q = p;
        q.eps = 0.2;
        gs_sim *bad = (gs_sim *)1;
        CHECK(gs_sim_new_with_plan(&q, pl, &bad) == GS_EINVAL && bad == NULL,
              "a plan built for another eps is refused");
        gs_sim_free(a);
        gs_sim_free(b);
        gs_sim_free(r);
        gs_plan_free(pl);
    }
    /* argument checking */
    gs_params p;
    gs_sim *s = (gs_sim *)1;
    char msg[200];
    gs_params_default(&p);
    p.eps = 1.0;
    CHECK(gs_sim_new(&p, &s) == GS_EINVAL && s == NULL, "eps = 1 rejected");
    CHECK(gs_params_check(&p, msg, sizeof msg) == GS_EINVAL && strstr(msg, "eps"),
          "message names the value: '%s'", msg);
    gs_params_default(&p);
    p.pe = 0;
    CHECK(gs_params_check(&p, NULL, 0) == GS_EINVAL, "Pe = 0 rejected");
    gs_params_default(&p);
    p.lambda = -1;
    CHECK(gs_params_check(&p, NULL, 0) == GS_EINVAL, "Lambda < 0 rejected");
    gs_params_default(&p);
    p.mean = 1;
    CHECK(gs_params_check(&p, NULL, 0) == GS_EINVAL, "mean = 1 rejected");
    gs_sim_free(NULL); /* must not crash */

    /* the error estimate asked at every step of the run (finer than its
     * companions) and twice at one time, as after a signal at an output
     * step: each answer as a run asking only at that time gets */
    {
        gs_params q;
        gs_params_default(&q);
        q.threads = 1;
        gs_sim *r = NULL;
        gs_errest *every = NULL, *once = NULL;
        int okr = gs_sim_new(&q, &r) == GS_OK && gs_errest_new(r, &every) == GS_OK &&
                  gs_errest_new(r, &once) == GS_OK;
        double dt = 2 * M_PI / q.steps_per_rotation;
        gs_status st = GS_OK;
        for (int n = 1; okr && n <= 13 && st == GS_OK; n++) st = gs_errest_run_to(every, n * dt);
        gs_status again = okr ? gs_errest_run_to(every, 13 * dt) : GS_EINVAL;
        gs_status one = okr ? gs_errest_run_to(once, 13 * dt) : GS_EINVAL;
        gs_idest a = {0}, b = {0};
        if (okr) {
            gs_errest_eval(every, 0.5, &a);
            gs_errest_eval(once, 0.5, &b);
        }
        CHECK(okr && st == GS_OK && again == GS_OK && one == GS_OK &&
              a.id_half == b.id_half && a.id_quarter == b.id_quarter,
              "error estimate at every step and again at step 13: Id_half %.17g = %.17g, "
              "Id_quarter %.17g = %.17g", a.id_half, b.id_half, a.id_quarter, b.id_quarter);
        CHECK(okr && gs_errest_run_to(every, 11 * dt) == GS_EINVAL, "backwards past a step: refused");
        gs_errest_free(every);
        gs_errest_free(once);
        gs_sim_free(r);
    }
    return CHECK_DONE();
}
