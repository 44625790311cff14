/* test_api_contracts.c -- what include/granseg.h promises, checked where an
 * audit of the library (session 16) found it broken: a refused state leaves
 * the handle as it was, shared plans of another advection order, the drum's
 * state after a field written into gs_drum_conc's array, star polygons,
 * non-finite times and column inputs, the steady solver's t, the field's
 * own mean, the fits' degenerate inputs.  Each check failed before. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "granseg.h"

static void small(gs_params *p)
{
    gs_params_default(p);
    p->cells = 10;
    p->columns = 16;
    p->steps_per_rotation = 40;
    p->threads = 1;
}

/* A square drum at the default parameters, `cells` across the circumradius. */
static gs_drum *square(int cells)
{
    gs_params p;
    gs_params_default(&p);
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    o.shape.kind = GS_SHAPE_POLYGON;
    o.shape.sides = 4;
    o.cells = cells;
    gs_drum *d = NULL;
    return gs_drum_new(&p, &o, &d, NULL, 0) == GS_OK ? d : NULL;
}

int main(void)
{
    /* 1. a refused gs_sim_set_conc / gs_sim_restore leaves a modulated run
     *    on its own grid (was: switched to the base grid first) */
    {
        gs_params p;
        small(&p);
        gs_phase ph[2] = {{0, 0.1, 1, 5, 1}, {GS_PI, 0.05, 1, 5, 1}};
        gs_sim *s = NULL;
        CHECK(gs_sim_new_modulated(&p, ph, 2, 2 * GS_PI, &s) == GS_OK, "modulated run built");
        gs_sim_run_to(s, 1.25 * GS_PI); /* in the second phase, on its grid */
        size_t n0, n1;
        gs_sim_state(s, &n0);
        gs_diag d0, d1;
        gs_sim_diag(s, &d0);
        size_t nb = gs_sim_ncells(s) > n0 ? gs_sim_ncells(s) : n0;
        double *bad = malloc((nb + 1000) * sizeof *bad);
        for (size_t i = 0; i < nb + 1000; i++) bad[i] = 2; /* out of [0, 1] */
        gs_status a = gs_sim_set_conc(s, bad);
        gs_status b = gs_sim_restore(s, bad, n0, 10, 1.0);
        gs_sim_state(s, &n1);
        gs_sim_diag(s, &d1);
        CHECK(a == GS_EINVAL && b == GS_EINVAL && n1 == n0 && d1.mass_rel_err == d0.mass_rel_err &&
                  gs_sim_step(s) == GS_OK,
              "modulated: bad set_conc and restore refused, the state unchanged (%zu cells, mass "
              "error %.1e)", n1, d1.mass_rel_err);
        free(bad);
        gs_sim_free(s);
    }
    /* 2. a plan of order 1 does not serve order 2 */
    {
        gs_params p;
        small(&p);
        gs_plan *pl = NULL;
        CHECK(gs_plan_new(&p, &pl) == GS_OK, "plan built");
        gs_params q = p;
        q.advection = 2;
        CHECK(gs_plan_matches(pl, &p) && !gs_plan_matches(pl, &q),
              "a plan of advection 1 matches its parameters, not advection 2");
        gs_plan_free(pl);
    }
    /* 3. gs_drum_state after a field written into gs_drum_conc's array
     *    (layer-fitted method): it is the state, as for a step */
    {
        gs_drum *d = square(16), *e = square(16);
        CHECK(d && e, "square drums built");
        size_t n = gs_drum_ncells(d);
        double *c = gs_drum_conc(d);
        const double *x = gs_drum_xc(d);
        for (size_t i = 0; i < n; i++) c[i] = x[i] < 0 ? 0.9 : 0.1;
        size_t ns; /* the state first: no diagnostic has taken the field in */
        const double *st = gs_drum_state(d, &ns);
        CHECK(st && gs_drum_restore(e, st, ns, 0) == GS_OK, "the state restores");
        gs_diag g0, g1;
        gs_drum_diag(d, &g0);
        gs_drum_diag(e, &g1);
        CHECK(fabs(g1.id - g0.id) < 1e-12 && g0.id > 0.3,
              "drum: the restored state has the written field's Id (%.6f, written %.6f)", g1.id,
              g0.id);
        gs_drum_free(d);
        gs_drum_free(e);
    }
    /* 4. star polygons are not convex (every corner turns the same way) */
    {
        double vx[10], vz[10];
        int stars[2][2] = {{5, 2}, {10, 3}};
        for (int k = 0; k < 2; k++) {
            int nv = stars[k][0], q = stars[k][1];
            for (int i = 0; i < nv; i++) {
                vx[i] = cos(2 * GS_PI * q * i / nv);
                vz[i] = sin(2 * GS_PI * q * i / nv);
            }
            gs_shape sh = {GS_SHAPE_VERTICES, 0, 1, nv, vx, vz};
            char msg[200] = "";
            CHECK(gs_shape_check(&sh, msg, sizeof msg) == GS_EINVAL && strstr(msg, "winding"),
                  "star {%d/%d} refused: %s", nv, q, msg);
        }
        for (int i = 0; i < 6; i++) {
            vx[i] = cos(GS_PI * i / 3);
            vz[i] = sin(GS_PI * i / 3);
        }
        gs_shape hex = {GS_SHAPE_VERTICES, 0, 1, 6, vx, vz};
        CHECK(gs_shape_check(&hex, NULL, 0) == GS_OK, "the hexagon's vertices pass");
    }
    /* 5. the column refuses non-finite or out-of-range inputs, and reports a
     *    NaN instead of returning GS_OK with one */
    {
        double c[20];
        double bad[4][3] = {{1, 5, INFINITY}, {INFINITY, 5, 1}, {1e300, 5, 1}, {1, 1e-20, 1}};
        int all = 1;
        for (int k = 0; k < 4; k++) {
            for (int i = 0; i < 20; i++) c[i] = 0.5;
            all &= gs_column_advance(20, bad[k][0], bad[k][1], bad[k][2], 4, c) == GS_EINVAL;
        }
        double kap[4] = {0, 1, -1, 0}, cm[40];
        for (int i = 0; i < 40; i++) cm[i] = 0.5;
        all &= gs_column_advance_multi(20, 2, kap, 1, 5, INFINITY, 4, cm) == GS_EINVAL;
        CHECK(all, "column: t = inf, lambda = inf or 1e300, pe = 1e-20 refused (single and multi)");
        for (int i = 0; i < 20; i++) c[i] = 0.5;
        CHECK(gs_column_advance(20, 1, 5, 1, 4, c) == GS_OK && fabs(c[0] - 0.5) > 1e-3,
              "column: a finite case still runs (c bottom %.4f)", c[0]);
    }
    /* 6. non-finite or huge t in the run_to functions: refused at once */
    {
        gs_params p;
        small(&p);
        gs_sim *s = NULL;
        gs_sim_new(&p, &s);
        int sim = gs_sim_run_to(s, INFINITY) == GS_EINVAL && gs_sim_run_to(s, 1e300) == GS_EINVAL &&
                  gs_sim_run_to(s, NAN) == GS_EINVAL;
        gs_errest *e = NULL;
        int est = gs_errest_new(s, &e) == GS_OK && gs_errest_run_to(e, INFINITY) == GS_EINVAL &&
                  gs_errest_run_to(e, 1e300) == GS_EINVAL;
        gs_errest_free(e);
        gs_msim *m = NULL;
        double kap[4] = {0, 1, -1, 0}, fr[2] = {0.5, 0.5};
        int ms = gs_msim_new(&p, 2, kap, fr, &m) == GS_OK && gs_msim_run_to(m, INFINITY) == GS_EINVAL &&
                 gs_msim_run_to(m, 1e300) == GS_EINVAL;
        gs_msim_free(m);
        gs_drum *d = square(10);
        int dr = d && gs_drum_run_to(d, NAN) == GS_EINVAL &&
                 gs_drum_run_to(d, INFINITY) == GS_EINVAL && gs_drum_run_to(d, -1) == GS_EINVAL;
        gs_drum_free(d);
        CHECK(sim && est && ms && dr && gs_sim_steps(s) == 0,
              "run_to: inf, nan, 1e300 refused (sim %d, errest %d, msim %d, drum %d)", sim, est, ms,
              dr);
        gs_sim_free(s);
    }
    /* 7. gs_sim_steady keeps t and the step count, also after its time-stepped
     *    fallback (a case whose first Newton fails) */
    {
        gs_params p;
        small(&p);
        p.cells = 16;
        p.columns = 32;
        p.steps_per_rotation = 80;
        p.lambda = 30; /* a law that changes sign: Newton from the field fails */
        p.pe = 100;
        p.law[0] = 1;
        p.law[1] = -1.2;
        p.mean = 0.6;
        gs_sim *s = NULL;
        gs_sim_new(&p, &s);
        gs_sim_step(s);
        double t = gs_sim_time(s);
        long k = gs_sim_steps(s);
        gs_steady_info in;
        gs_status st = gs_sim_steady(s, 30, &in);
        CHECK(st == GS_OK && in.fallback && gs_sim_time(s) == t && gs_sim_steps(s) == k,
              "steady with its fallback (%g rotations): t %g and %ld steps as before", in.fallback_rotations,
              gs_sim_time(s), gs_sim_steps(s));
        gs_sim_free(s);
    }
    /* 8. Id against the field's own mean after gs_sim_set_conc */
    {
        gs_params p;
        small(&p);
        gs_sim *s = NULL;
        gs_sim_new(&p, &s);
        size_t n = gs_sim_ncells(s);
        double *c = malloc(n * sizeof *c);
        for (size_t i = 0; i < n; i++) c[i] = 0.3;
        gs_sim_set_conc(s, c);
        gs_diag d;
        gs_sim_diag(s, &d);
        CHECK(fabs(d.id) < 1e-12 && fabs(gs_sim_params(s)->mean - 0.3) < 1e-12,
              "a uniform field of 0.3: Id %.1e, the mean now %.15g", d.id, gs_sim_params(s)->mean);
        gs_sim_free(s);
        gs_sim_new(&p, &s);
        for (size_t i = 0; i < n; i++) c[i] = 0.5;
        gs_sim_set_conc(s, c);
        CHECK(gs_sim_params(s)->mean == 0.5, "a field of the parameters' mean keeps it");
        free(c);
        gs_sim_free(s);
    }
    /* 9. the relaxation is order 1's, as the steady solver */
    {
        gs_params p;
        small(&p);
        p.advection = 2;
        p.lambda = 0; /* the mixed start is then steady: only the order refuses it */
        gs_sim *s = NULL;
        gs_sim_new(&p, &s);
        gs_relax r;
        CHECK(gs_sim_relaxation(s, &r) == GS_EINVAL, "relaxation of advection order 2 refused");
        gs_sim_free(s);
    }
    /* 10. the fits' degenerate inputs */
    {
        double w[3] = {0.4, 0.4, 0.4}, d0[3] = {0.01, 0.012, 0.011}, b, dr, be;
        CHECK(gs_fit_power_law(w, d0, 3, 0.4, &b, &dr, &be) == GS_EINVAL,
              "power law of one speed refused (was beta = nan)");
        double x[4] = {-0.2, 0, 0.1, 0.3}, u[4] = {0.3, 0.3, 0.3, 0.3}, dl, de, rms;
        char msg[200] = "";
        CHECK(gs_fit_surface_velocity(x, u, 4, 1, 0.25, &dl, &de, &rms, msg, sizeof msg) ==
                      GS_EINVAL &&
                  strstr(msg, "outside the drum"),
              "surface point beyond R0 refused: %s", msg);
        gs_physical ph;
        gs_physical_default(&ph);
        ph.ds = 1e-3;
        ph.dl = 2e-3;
        ph.radius = 0.1;
        ph.omega = 1;
        ph.delta0 = 0.01;
        ph.diffusivity = -1;
        gs_derived out;
        CHECK(gs_physical_derive(&ph, &out, msg, sizeof msg) == GS_EINVAL &&
                  strstr(msg, "0 (from the closure)"),
              "a negative diffusivity refused, the message says 0 is the closure: %s", msg);
    }
    return CHECK_DONE();
}
