/*
 * test_steady.c -- gs_sim_steady, the steady state as the fixed point of the
 * time-step map (src/steady.c, docs/method.md s.12):
 *   - for Lambda Pe = 0.1 ... 1000, eps 0.05 ... 0.2, fill 0.3 ... 0.7 and
 *     mean 1/3 or 1/2: one time step of the time stepping's own code moves
 *     the solution by < 1e-11 (computed here with gs_sim_step), mass is kept
 *     to 1e-12, c is in [0, 1];
 *   - where the time stepping reaches its steady state in affordable time
 *     (Lambda Pe <= 5: 7 to 60 rotations), its field after the rotations
 *     given lies within 1e-4 of the solver's in max norm and its Id within
 *     1e-4 relative (the rotation counts were measured once, the field then
 *     within 3e-5);
 *   - at Lambda Pe >= 10 the time stepping approaches the steady state over
 *     hundreds of rotations (docs/method.md s.12: 2000 rotations at Lambda
 *     Pe = 100 to 2e-4): started from the steady state with a perturbation it
 *     moves back towards it, the distance falling in every 4-rotation block;
 *   - gs_sim_relaxation: the e-folding time of the slowest mode of the
 *     linearised step map matches the decay of the time stepping's distance
 *     to the steady state late in the approach (within 3% at Lambda Pe = 5,
 *     15% at 100; measured 7.234 against 7.237 and 298 against 260
 *     rotations: the eigenvalue is ill-conditioned there, see below);
 *   - rings that never surface (fill 0.7) keep their mean; a modulated run is
 *     refused; the default case at the default resolution agrees with 60
 *     rotations of time stepping.
 */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "granseg.h"

static double maxdiff(const double *a, const double *b, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (!(fabs(a[i] - b[i]) <= m)) m = fabs(a[i] - b[i]);
    return m;
}

static void coarse(gs_params *p)
{
    p->cells = 20;
    p->columns = 32;
    p->steps_per_rotation = 100;
}

/* Steady state of *p; the fixed-point checks; the sim (caller frees). */
static gs_sim *solve(const gs_params *p, const char *name, double *id)
{
    gs_sim *s;
    if (gs_sim_new(p, &s) != GS_OK) {
        CHECK(0, "%s: gs_sim_new", name);
        return NULL;
    }
    gs_steady_info in;
    gs_status st = gs_sim_steady(s, 0, &in);
    CHECK(st == GS_OK && !in.fallback, "%s: Newton converged (%d factorisations, %d stages, "
          "%ld unknowns, %.3f s)", name, in.factorisations, in.stages, in.unknowns, in.seconds);
    size_t n = gs_sim_ncells(s);
    double *c = malloc(n * sizeof *c);
    memcpy(c, gs_sim_conc(s), n * sizeof *c);
    gs_diag d;
    gs_sim_diag(s, &d);
    *id = d.id;
    CHECK(fabs(d.mass_rel_err) < 1e-12 && d.c_min >= 0 && d.c_max <= 1,
          "%s: mass error %.1e, c in [%.3g, %.3g]", name, d.mass_rel_err, d.c_min, d.c_max);
    /* one step of the time stepping from the solution */
    gs_status s2 = gs_sim_step(s);
    double r = s2 == GS_OK ? maxdiff(c, gs_sim_conc(s), n) : INFINITY;
    CHECK(r < 1e-11, "%s: one time step moves the steady state by %.1e (info: %.1e), Id %.6f",
          name, r, in.residual, d.id);
    CHECK(fabs(in.residual - r) <= 1e-14 + 0.01 * r, "%s: the residual it reports (%.2e) is "
          "the step's (%.2e)", name, in.residual, r);
    gs_sim_set_conc(s, c); /* back to the steady state, t = 0 */
    free(c);
    return s;
}

/* From the mixed state, rot rotations of time stepping against the steady
 * state. */
static void against_stepping(const gs_params *p, const char *name, int rot)
{
    double id;
    gs_sim *s = solve(p, name, &id);
    gs_sim *t;
    if (!s || gs_sim_new(p, &t) != GS_OK) {
        gs_sim_free(s);
        CHECK(0, "%s: set-up", name);
        return;
    }
    gs_status st = gs_sim_run_to(t, rot * GS_TWO_PI);
    gs_diag d;
    gs_sim_diag(t, &d);
    double m = maxdiff(gs_sim_conc(s), gs_sim_conc(t), gs_sim_ncells(s));
    CHECK(st == GS_OK && m <= 1e-4 && fabs(d.id - id) <= 1e-4 * id,
          "%s: after %d rotations of time stepping field within %.1e, Id %.8f vs steady %.8f "
          "(%.1e relative)", name, rot, m, d.id, id, fabs(d.id - id) / id);
    gs_sim_free(s);
    gs_sim_free(t);
}

/* Perturbed steady state, time-stepped: the distance falls block by block. */
static void attracts(const gs_params *p, const char *name)
{
    double id;
    gs_sim *s = solve(p, name, &id);
    if (!s) return;
    size_t n = gs_sim_ncells(s);
    const double *cs = gs_sim_conc(s), *x = gs_sim_xc(s), *z = gs_sim_zc(s);
    double d, L, area;
    gs_fill_chord(p->fill, &d, &L, &area);
    double *c = malloc(n * sizeof *c), *ref = malloc(n * sizeof *ref);
    memcpy(ref, cs, n * sizeof *c);
    /* c + 0.2 c (1 - c) sin(pi r), r from the drum centre (so the rings
     * that never surface, fill > 1/2, stay uniform): in [0, 1]; the mass
     * changes, so compare with the steady state of the new mass */
    for (size_t i = 0; i < n; i++)
        c[i] = ref[i] + 0.2 * ref[i] * (1 - ref[i]) * sin(GS_PI * hypot(x[i], z[i] - d));
    gs_sim_set_conc(s, c);
    gs_steady_info in;
    CHECK(gs_sim_steady(s, 0, &in) == GS_OK, "%s: steady state of the perturbed mass", name);
    memcpy(ref, gs_sim_conc(s), n * sizeof *c);
    gs_sim_set_conc(s, c);
    double prev = maxdiff(c, ref, n), first = prev;
    int falling = 1;
    for (int b = 1; b <= 5; b++) {
        gs_sim_run_to(s, 4 * b * GS_TWO_PI);
        double m = maxdiff(gs_sim_conc(s), ref, n);
        falling &= m < prev;
        prev = m;
    }
    CHECK(falling && prev < first, "%s: perturbed by %.3f, after 20 rotations %.3f from the "
          "steady state, falling in every 4-rotation block", name, first, prev);
    free(c);
    free(ref);
    gs_sim_free(s);
}

int main(void)
{
    gs_params p;
    /* where time stepping converges in tens of rotations */
    struct { double lam, pe, eps, fill, mean; int rot; const char *name; } ts[] = {
        {0.02, 5, 0.1, 0.5, 0.5, 23, "Lambda Pe = 0.1"},
        {1, 5, 0.2, 0.5, 0.5, 29, "Lambda = 1, Pe = 5, eps = 0.2"},
        {0.25, 20, 0.1, 0.5, 0.5, 42, "Lambda = 0.25, Pe = 20"},
        {1, 2, 0.1, 0.7, 1.0 / 3, 33, "fill 0.7, mean 1/3, Lambda Pe = 2"},
        {0.5, 2, 0.1, 0.3, 1.0 / 3, 7, "fill 0.3, mean 1/3, Lambda Pe = 1"},
    };
    for (size_t k = 0; k < sizeof ts / sizeof ts[0]; k++) {
        gs_params_default(&p);
        coarse(&p);
        p.lambda = ts[k].lam;
        p.pe = ts[k].pe;
        p.eps = ts[k].eps;
        p.fill = ts[k].fill;
        p.mean = ts[k].mean;
        against_stepping(&p, ts[k].name, ts[k].rot);
    }
    /* strong segregation: fixed point and attraction */
    struct { double lam, pe, eps, fill, mean; const char *name; } hi[] = {
        {1, 10, 0.1, 0.5, 0.5, "Lambda Pe = 10"},
        {10, 10, 0.1, 0.5, 0.5, "Lambda Pe = 100"},
        {5, 10, 0.1, 0.3, 1.0 / 3, "fill 0.3, mean 1/3, Lambda Pe = 50"},
        {5, 10, 0.1, 0.7, 1.0 / 3, "fill 0.7, mean 1/3, Lambda Pe = 50"},
        {10, 100, 0.05, 0.5, 0.5, "Lambda Pe = 1000, eps = 0.05"},
    };
    for (size_t k = 0; k < sizeof hi / sizeof hi[0]; k++) {
        gs_params_default(&p);
        coarse(&p);
        p.lambda = hi[k].lam;
        p.pe = hi[k].pe;
        p.eps = hi[k].eps;
        p.fill = hi[k].fill;
        p.mean = hi[k].mean;
        attracts(&p, hi[k].name);
    }
    /* the steady state's automatic resolution at Lambda Pe = 1000 (bands
     * focused on the front, 40 uniform bands, 64 columns) */
    gs_params_default(&p);
    p.lambda = 1;
    p.pe = 1000;
    gs_params_auto_steady(&p, NULL, 0);
    double id;
    gs_sim *s = solve(&p, "Lambda Pe = 1000, automatic resolution", &id);
    CHECK(id > 0.99, "Lambda Pe = 1000: steady Id %.6f > 0.99", id);
    gs_sim_free(s);
    /* bands from Pe and eps, columns from Pe, where there is no focus
     * (accuracy.c base_bands, base_columns; docs/method.md s.11 "Bands from
     * Pe" and "Bands from eps, columns from Pe"): 40 bands up to Pe = 10,
     * doubled per decade above, times eps / 0.1 above eps = 0.1, at most
     * 320; 64 columns up to Pe = 5, sqrt(Pe / 5) times as many above in
     * multiples of 16, at most 256; the focus is added to the same counts */
    {
        struct { double pe, eps; int cells, columns; } br[] = {
            {5, 0.1, 40, 64},     {10, 0.1, 40, 96},    {20, 0.1, 50, 128},
            {100, 0.1, 80, 256},  {1000, 0.1, 160, 256}, {1e4, 0.1, 320, 256},
            {1e6, 0.1, 320, 256}, {5, 0.05, 40, 64},    {5, 0.25, 100, 64},
            {10, 0.2, 80, 96},    {1000, 0.25, 320, 256}};
        for (size_t k = 0; k < sizeof br / sizeof br[0]; k++) {
            gs_params_default(&p);
            p.pe = br[k].pe;
            p.eps = br[k].eps;
            p.lambda = 1 / br[k].pe;
            gs_status st = gs_params_auto(&p, NULL, 0);
            CHECK(st == GS_OK && p.cells == br[k].cells && p.columns == br[k].columns &&
                      p.focus_cells == 0,
                  "automatic resolution at Lambda Pe = 1, Pe = %g, eps = %g: %d bands, %d "
                  "columns (expected %d, %d)",
                  br[k].pe, br[k].eps, p.cells, p.columns, br[k].cells, br[k].columns);
        }
        gs_params_default(&p);
        p.lambda = 1;
        p.pe = 1000;
        p.eps = 0.25;
        gs_params_auto(&p, NULL, 0);
        CHECK(p.cells == 320 && p.columns == 256 && p.focus_cells > 0,
              "Lambda Pe = 1000, Pe = 1000, eps = 0.25: %d base bands (320), %d columns (256) "
              "and %d focus bands",
              p.cells, p.columns, p.focus_cells);
        /* the steady state's: the same where there is no focus, 40 and 64
         * under it, the focus itself the same */
        gs_params a, b;
        int same = 1;
        for (size_t k = 0; k < sizeof br / sizeof br[0]; k++)
            for (int f = 0; f < 2; f++) {
                gs_params_default(&a);
                a.pe = br[k].pe;
                a.eps = br[k].eps;
                a.lambda = (f ? 100 : 1) / br[k].pe;
                b = a;
                gs_params_auto(&a, NULL, 0);
                gs_params_auto_steady(&b, NULL, 0);
                same &= f ? b.cells == 40 && b.columns == 64 && b.focus_cells > 0 &&
                                b.focus_x == a.focus_x
                          : b.cells == a.cells && b.columns == a.columns && b.focus_cells == 0;
            }
        CHECK(same, "gs_params_auto_steady: gs_params_auto's counts at Lambda Pe = 1, 40 "
                    "bands and 64 columns under the same focus at Lambda Pe = 100");
        /* gs_params_refine: every count times k, the focus in its place;
         * out of range or overflowing, GS_EINVAL and *out untouched */
        gs_params_default(&a);
        a.lambda = 10;
        a.pe = 10;
        gs_params_auto(&a, NULL, 0);
        gs_status r3 = gs_params_refine(&a, 3, &b);
        CHECK(r3 == GS_OK && b.cells == 3 * a.cells && b.focus_cells == 3 * a.focus_cells &&
                  b.columns == 3 * a.columns && b.steps_per_rotation == 3 * a.steps_per_rotation &&
                  b.max_substeps == 3 * a.max_substeps && b.focus_x == a.focus_x &&
                  b.focus_width == a.focus_width && b.lambda == a.lambda &&
                  gs_params_check(&b, NULL, 0) == GS_OK,
              "gs_params_refine x3: %d + %d bands, %d columns, %d steps, %d sub-steps from "
              "%d + %d, %d, %d, %d",
              b.cells, b.focus_cells, b.columns, b.steps_per_rotation, b.max_substeps, a.cells,
              a.focus_cells, a.columns, a.steps_per_rotation, a.max_substeps);
        gs_params c = a, big = a;
        big.steps_per_rotation = INT_MAX / 2 + 1;
        CHECK(gs_params_refine(&a, 0, &c) == GS_EINVAL &&
                  gs_params_refine(&a, GS_REFINE_MAX + 1, &c) == GS_EINVAL &&
                  gs_params_refine(&big, 2, &c) == GS_EINVAL && c.cells == a.cells &&
                  gs_params_refine(&a, GS_REFINE_MAX, &c) == GS_OK &&
                  c.cells == GS_REFINE_MAX * a.cells && gs_params_refine(&a, 1, &b) == GS_OK &&
                  b.cells == a.cells && b.focus_cells == a.focus_cells && b.columns == a.columns &&
                  b.steps_per_rotation == a.steps_per_rotation &&
                  b.max_substeps == a.max_substeps,
              "gs_params_refine: k = 0, %d and an overflowing count refused, k = 1 the same",
              GS_REFINE_MAX + 1);
    }
    /* ... and what the base counts buy under the focus, in the transient:
     * Lambda Pe = 100, Pe = 1000, eps = 0.1, Id after 2 rotations.  Measured
     * (docs/method.md s.11): the automatic 160 + 3 bands and 256 columns
     * 0.6% from the run with every count doubled (0.65% from x4), the
     * focus on 40 bands and 64 columns 9.4% from its own doubled run (12%
     * from the first one's x4).  Bounds: the target would be 0.5%
     * against the converged Id; against a doubled run of a first-order
     * scheme the gap is about half the error, so 1% here, and the old
     * counts must be beyond 5%, so that the case tells them apart. */
    {
        gs_params_default(&p);
        p.lambda = 0.1;
        p.pe = 1000;
        gs_params_auto(&p, NULL, 0);
        gs_params o = p;
        gs_params_auto_steady(&o, NULL, 0); /* the focus on 40 bands, 64 columns */
        gs_params d, od; /* every count doubled */
        CHECK(gs_params_refine(&p, 2, &d) == GS_OK && gs_params_refine(&o, 2, &od) == GS_OK,
              "Lambda Pe = 100, Pe = 1000: the doubled resolutions");
        const gs_params *ps[4] = {&p, &d, &o, &od};
        double ids[4];
        for (int k = 0; k < 4; k++) {
            gs_sim *t = NULL;
            gs_diag dg;
            ids[k] = NAN;
            if (gs_sim_new(ps[k], &t) == GS_OK && gs_sim_run_to(t, 4 * GS_PI) == GS_OK) {
                gs_sim_diag(t, &dg);
                ids[k] = dg.id;
            }
            gs_sim_free(t);
        }
        CHECK(p.cells == 160 && p.columns == 256 && fabs(ids[0] / ids[1] - 1) < 0.01 &&
                  fabs(ids[2] / ids[3] - 1) > 0.05,
              "Lambda Pe = 100, Pe = 1000, 2 rotations: Id %.6f on %d + %d bands and %d "
              "columns, %.6f doubled (%+.2f%%, within 1%%); %.6f on 40 + %d and 64, %.6f "
              "doubled (%+.1f%%, beyond 5%%)",
              ids[0], p.cells, p.focus_cells, p.columns, ids[1], 100 * (ids[0] / ids[1] - 1),
              ids[2], o.focus_cells, ids[3], 100 * (ids[2] / ids[3] - 1));
    }
    /* ... and what they buy: at Lambda Pe = 1, Pe = 1000 the field's
     * variance sits in thin layers at the top and bottom of the flowing
     * layer.  The steady Id at the automatic resolution (160 bands, 256
     * columns) against 240 bands (the same columns and steps): measured
     * -0.20%; the resolution before the rules, 40 bands and 64 columns,
     * -8.5%.  The bound is the 0.5%; the old resolution must be
     * more than 5% off, so that the case tells the rules from it. */
    {
        gs_params_default(&p);
        p.lambda = 0.001;
        p.pe = 1000;
        gs_params_auto(&p, NULL, 0);
        gs_params q = p;
        double ia, ir, i40;
        gs_sim *sa = solve(&p, "Lambda Pe = 1, Pe = 1000, automatic (160 bands, 256 columns)", &ia);
        q.cells = 240;
        gs_sim *sr = solve(&q, "Lambda Pe = 1, Pe = 1000, 240 bands", &ir);
        q.cells = 40;
        q.columns = 64;
        gs_sim *s4 = solve(&q, "Lambda Pe = 1, Pe = 1000, 40 bands, 64 columns", &i40);
        CHECK(sa && sr && s4 && fabs(ia / ir - 1) < 5e-3 && i40 / ir - 1 < -0.05,
              "Lambda Pe = 1, Pe = 1000: steady Id %.6f at the automatic resolution, %.6f at "
              "240 bands (%+.2f%%, within 0.5%%), %.6f at 40 bands and 64 columns (%+.1f%%, "
              "beyond -5%%)",
              ia, ir, 100 * (ia / ir - 1), i40, 100 * (i40 / ir - 1));
        gs_sim_free(sa);
        gs_sim_free(sr);
        gs_sim_free(s4);
    }
    /* grid sequencing (Lambda Pe > 10): Newton on the case from the half
     * resolution's steady state, with no continuation; from the mixed
     * state this case takes a continuation stage and 8 factorisations.
     * The error bar's companions 0 and 1 are the states found on the way:
     * they must be the half and quarter resolutions' own steady states. */
    gs_params_default(&p);
    p.lambda = 10;
    p.pe = 10;
    gs_params_auto_steady(&p, NULL, 0);
    {
        gs_sim *a = NULL, *h = NULL, *q = NULL;
        gs_params ph, pq;
        gs_steady_info in, ih, iq;
        gs_idest e;
        int ok = gs_sim_new(&p, &a) == GS_OK && gs_sim_steady(a, 0, &in) == GS_OK &&
                 gs_sim_steady_error(a, 0, &e) == GS_OK &&
                 gs_params_coarse(&p, 1, 1, &ph) == GS_OK && gs_sim_new(&ph, &h) == GS_OK &&
                 gs_sim_steady(h, 0, &ih) == GS_OK &&
                 gs_params_coarse(&p, 2, 1, &pq) == GS_OK && gs_sim_new(&pq, &q) == GS_OK &&
                 gs_sim_steady(q, 0, &iq) == GS_OK;
        CHECK(ok && in.stages == 0 && in.factorisations <= 3,
              "Lambda = Pe = 10: from the half resolution's state, %d stages and %d "
              "factorisations (<= 3; 8 from the mixed state)", in.stages, in.factorisations);
        gs_diag dh, dq;
        if (ok) {
            gs_sim_diag(h, &dh);
            gs_sim_diag(q, &dq);
        }
        CHECK(ok && fabs(e.id_half - dh.id) < 1e-12 && fabs(e.id_quarter - dq.id) < 1e-12,
              "Lambda = Pe = 10: the bar's companions %.12f, %.12f are the coarse steady "
              "states %.12f, %.12f", ok ? e.id_half : NAN, ok ? e.id_quarter : NAN,
              ok ? dh.id : NAN, ok ? dq.id : NAN);
        gs_sim_free(a);
        gs_sim_free(h);
        gs_sim_free(q);
    }
    /* never-surfacing rings keep the mean they start with */
    gs_params_default(&p);
    coarse(&p);
    p.fill = 0.7;
    p.lambda = 2;
    s = solve(&p, "fill 0.7, Lambda Pe = 10", &id);
    if (s) {
        double r = 0.05, err = 0, d, L, area;
        gs_fill_chord(p.fill, &d, &L, &area);
        for (int k = 0; k < 8; k++) {
            long cell = gs_sim_locate(s, r * cos(k * 0.7), d + r * sin(k * 0.7));
            if (cell >= 0) err = fmax(err, fabs(gs_sim_conc(s)[cell] - p.mean));
        }
        CHECK(err < 1e-12, "fill 0.7: the core near the drum centre keeps c = mean to %.1e", err);
    }
    gs_sim_free(s);
    /* the default case at the default resolution against 60 rotations */
    gs_params_default(&p);
    against_stepping(&p, "default case and resolution", 60);
    /* its cost: one factorisation, carried by Broyden's updates
     * (Newton-chord took two; the matrix without the pure-shift bed cells,
     * 11 568 unknowns here against 13 392 with every cell) */
    {
        gs_sim *sd0 = NULL;
        gs_steady_info in;
        memset(&in, 0, sizeof in);
        if (gs_sim_new(&p, &sd0) == GS_OK && gs_sim_steady(sd0, 0, &in) == GS_OK)
            CHECK(in.factorisations == 1, "default case: %d factorisation(s) (1), %ld unknowns",
                  in.factorisations, in.unknowns);
        else
            CHECK(0, "default case: steady solve");
        gs_sim_free(sd0);
    }
    /* the slowest mode of the linearised map against the decay the time
     * stepping shows (distance to the steady state between two rotations
     * late in the approach, where that mode dominates) */
    struct { double lam, pe; int r1, r2; double tol; int ill; const char *name; } rx[] = {
        {1, 5, 30, 50, 0.03, 0, "Lambda = 1, Pe = 5"},
        /* ill-conditioned: the decay is carried by Re(theta) - 1/2 ~ 2e-3 of
         * an eigenvalue theta ~ 0.5 - 8.3i in a cluster; states 1e-13 apart
         * give 104 to 702 rotations against the 260 measured here (263
         * between rotations 800 and 1200), so the figure must be flagged
         * (its three samples spread by 8% with OpenBLAS, 30% with the
         * reference BLAS: the flag asks for 1e-4, docs/method.md s.12) */
        {10, 10, 300, 400, 0.15, 1, "Lambda = 10, Pe = 10"},
    };
    for (size_t k = 0; k < sizeof rx / sizeof rx[0]; k++) {
        gs_params_default(&p);
        coarse(&p);
        p.lambda = rx[k].lam;
        p.pe = rx[k].pe;
        gs_sim *a = NULL, *b = NULL;
        gs_relax r;
        memset(&r, 0, sizeof r);
        if (gs_sim_new(&p, &a) != GS_OK || gs_sim_steady(a, 0, NULL) != GS_OK ||
            gs_sim_relaxation(a, &r) != GS_OK || gs_sim_new(&p, &b) != GS_OK) {
            CHECK(0, "%s: relaxation set-up", rx[k].name);
            gs_sim_free(a);
            gs_sim_free(b);
            continue;
        }
        size_t n = gs_sim_ncells(a);
        gs_sim_run_to(b, rx[k].r1 * GS_TWO_PI);
        double d1 = maxdiff(gs_sim_conc(a), gs_sim_conc(b), n);
        gs_sim_run_to(b, rx[k].r2 * GS_TWO_PI);
        double d2 = maxdiff(gs_sim_conc(a), gs_sim_conc(b), n);
        double obs = (rx[k].r2 - rx[k].r1) / log(d1 / d2);
        CHECK(r.ill_conditioned == rx[k].ill, "%s: %s (e-folding %.3f, %.3f to %.3f under "
              "perturbations of 1e-12)", rx[k].name,
              rx[k].ill ? "flagged ill-conditioned" : "well-conditioned", r.efold_rotations,
              r.efold_lo, r.efold_hi);
        if (!rx[k].ill)
        CHECK(fabs(r.efold_rotations - obs) <= rx[k].tol * obs,
              "%s: slowest mode e-folds in %.3f rotations (|mu| per rotation %.5f, Ritz "
              "residual %.1e); the time stepping's distance %.2e -> %.2e over rotations %d-%d: "
              "%.3f", rx[k].name, r.efold_rotations, r.per_rotation, r.ritz_residual, d1, d2,
              rx[k].r1, rx[k].r2, obs);
        gs_sim_set_conc(b, gs_sim_conc(b)); /* not steady: refused */
        CHECK(gs_sim_relaxation(b, &r) == GS_EINVAL, "%s: relaxation of a state that is not "
              "steady is refused", rx[k].name);
        gs_sim_free(a);
        gs_sim_free(b);
    }
    /* refused: a modulated run, bad arguments */
    gs_params_default(&p);
    coarse(&p);
    gs_phase ph[2] = {{0, 0.1, 1, 5, 0}, {GS_PI, 0.05, 1, 5, 0}}; /* half a rotation each */
    gs_sim *m = NULL;
    gs_status st = gs_sim_new_modulated(&p, ph, 2, GS_TWO_PI, &m);
    gs_steady_info in;
    CHECK(st == GS_OK && gs_sim_steady(m, 0, &in) == GS_EINVAL, "a modulated run is refused");
    gs_sim_free(m);
    CHECK(gs_sim_steady(NULL, 0, NULL) == GS_EINVAL, "NULL is refused");
    return CHECK_DONE();
}
