/*
 * test_drumlayer.c -- the drum solver's layer-fitted method
 * (gs_drum_opts.method = 1, src/drumlayer.c; docs/method.md s.14): a
 * uniform field stays uniform (three shapes), the cells' field in [0, 1]
 * and read without changing the run, the state handed out and taken back,
 * and the approach to the circular solver's Id as the 256-gon's grids are
 * refined (mass, bounds and symmetry: test_drum.c, on the default method).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "drum_make.h"
#include "granseg.h"

static gs_drum *make(int kind, int sides, double ratio, int cells, int cols, int levels,
                     double lambda, double mean)
{
    return drum_make(kind, sides, ratio, cells, 1, cols, levels, lambda, mean);
}

/* Without segregation a uniform field stays uniform: the face volumes add
 * up to each cell's change of area (the sweeps) and the stream function
 * telescopes, in the layer and across its bottom. */
static void test_uniform(void)
{
    int kinds[3] = {GS_SHAPE_POLYGON, GS_SHAPE_POLYGON, GS_SHAPE_ELLIPSE};
    int sides[3] = {6, 4, 0};
    for (int k = 0; k < 3; k++) {
        gs_drum *d = make(kinds[k], sides[k], 1.5, 20, 16, 6, 0, 0.3);
        gs_status st = gs_drum_run_to(d, 2 * GS_TWO_PI);
        gs_diag g;
        gs_drum_diag(d, &g);
        double dev = fmax(fabs(g.c_min - 0.3), fabs(g.c_max - 0.3));
        CHECK(st == GS_OK && dev < 1e-13, "%s, Lambda = 0, 2 rotations: uniform to %.2e",
              k == 0 ? "hexagon" : k == 1 ? "square" : "ellipse 1.5", dev);
        gs_drum_free(d);
    }
}

/* The cells' field (gs_drum_conc, the bed's and the layer's parts of each
 * drum cell) in [0, 1], and reading it leaves the run as it was.  (Mass,
 * bounds of the pieces and the point symmetry: test_drum.c, which runs on
 * the default method.) */
static void test_cells_field(void)
{
    gs_drum *d = make(GS_SHAPE_POLYGON, 4, 1, 16, 16, 6, 1, 0.5);
    gs_drum *e = make(GS_SHAPE_POLYGON, 4, 1, 16, 16, 6, 1, 0.5);
    gs_drum_run_to(d, 20 * GS_TWO_PI);
    gs_drum_run_to(e, 20 * GS_TWO_PI);
    size_t n = gs_drum_ncells(d);
    const double *c = gs_drum_conc(d);
    double lo = 1, hi = 0;
    for (size_t i = 0; i < n; i++) {
        lo = fmin(lo, c[i]);
        hi = fmax(hi, c[i]);
    }
    CHECK(lo >= 0 && hi <= 1 && hi - lo > 1e-2,
          "the cells' field (bed and layer parts) in [0, 1]: [%.6f, %.6f]", lo, hi);
    gs_drum_run_to(d, 21 * GS_TWO_PI);
    gs_drum_run_to(e, 21 * GS_TWO_PI);
    gs_diag ga, gb;
    gs_drum_diag(d, &ga);
    gs_drum_diag(e, &gb);
    CHECK(ga.id == gb.id, "reading the field does not change the run: Id %.12f and %.12f", ga.id,
          gb.id);
    gs_drum_free(e);
    gs_drum_free(d);
}

/* A field given through gs_drum_restore is the state: a uniform one stays
 * uniform; an asymmetric one is read from the material below the chord. */
static void test_restore(void)
{
    gs_drum *d = make(GS_SHAPE_POLYGON, 4, 1, 16, 16, 6, 0, 0.5);
    size_t n = gs_drum_ncells(d);
    double *c = malloc(n * sizeof *c);
    for (size_t i = 0; i < n; i++) c[i] = 0.25;
    gs_status st = gs_drum_restore(d, c, n, 0);
    gs_drum_run_to(d, GS_TWO_PI);
    gs_diag g;
    gs_drum_diag(d, &g);
    CHECK(st == GS_OK && fabs(g.c_min - 0.25) < 1e-13 && fabs(g.c_max - 0.25) < 1e-13,
          "restored c = 0.25 stays uniform over a rotation: [%.15f, %.15f]", g.c_min, g.c_max);
    free(c);
    gs_drum_free(d);
    /* the raw state restored into a new handle: the run goes on bit for bit */
    gs_drum *a = make(GS_SHAPE_POLYGON, 4, 1, 16, 16, 6, 1, 0.5);
    gs_drum *b = make(GS_SHAPE_POLYGON, 4, 1, 16, 16, 6, 1, 0.5);
    /* stopped just after a segregation step (a multiple of its 16 steps),
     * where the concentrations are not the masses over the areas to the
     * last bit */
    long k = 16 * (long)(1.3 * (double)gs_drum_steps_per_rotation(a) / 16);
    while (gs_drum_steps(a) < k) gs_drum_step(a);
    size_t ns = 0;
    const double *v = gs_drum_state(a, &ns);
    st = gs_drum_restore(b, v, ns, gs_drum_steps(a));
    gs_drum_run_to(a, 4 * GS_TWO_PI);
    gs_drum_run_to(b, 4 * GS_TWO_PI);
    gs_diag ga, gb;
    gs_drum_diag(a, &ga);
    gs_drum_diag(b, &gb);
    size_t na = 0, nb = 0;
    const double *va = gs_drum_state(a, &na), *vb = gs_drum_state(b, &nb);
    CHECK(st == GS_OK && ns > n && na == nb && memcmp(va, vb, na * sizeof *va) == 0 &&
              ga.id == gb.id,
          "state of %zu values restored at step %ld: the same state bit for bit 2.7 rotations "
          "later (Id %.15f and %.15f)", ns, k, ga.id, gb.id);
    double *bad = malloc(ns * sizeof *bad);
    memcpy(bad, gs_drum_state(a, &ns), ns * sizeof *bad);
    bad[ns - 3] = -1; /* a bed area below zero */
    CHECK(gs_drum_restore(b, bad, ns, 0) == GS_EINVAL, "a state with a negative bed area is refused");
    free(bad);
    gs_drum_free(a);
    gs_drum_free(b);
}

/* The 256-gon approaches the circular solver's Id after half a rotation
 * (Lambda = 1, Pe = 5, eps = 0.1) as the bed's grid and the layer's grid
 * are refined together. */
static void test_circle_limit(void)
{
    gs_params p;
    gs_params_default(&p);
    p.max_substeps = 256;
    gs_sim *s = NULL;
    gs_sim_new(&p, &s);
    double T = 0.5 * GS_TWO_PI;
    gs_sim_run_to(s, T);
    gs_diag gc;
    gs_sim_diag(s, &gc);
    gs_sim_free(s);
    int grid[3] = {25, 50, 100}, cols[3] = {16, 32, 64}, lev[3] = {4, 8, 16};
    double gap[3];
    for (int k = 0; k < 3; k++) {
        gs_drum *d = make(GS_SHAPE_POLYGON, 256, 1, grid[k], cols[k], lev[k], 1, 0.5);
        gs_drum_run_to(d, T);
        gs_diag g;
        gs_drum_diag(d, &g);
        gap[k] = (gc.id - g.id) / gc.id;
        printf("256-gon, grid %d, layer %d x %d: Id %.6f, circle %.6f, gap %.4f\n", grid[k],
               cols[k], lev[k], g.id, gc.id, gap[k]);
        gs_drum_free(d);
    }
    CHECK(gap[0] > gap[1] && gap[1] > gap[2] && gap[2] > 0,
          "the gap to the circle falls as the grids are refined: %.4f, %.4f, %.4f", gap[0], gap[1],
          gap[2]);
    /* measured 1.3% (docs/method.md s.14); the drum-frame method's gap at
     * grid 100 is 8% */
    CHECK(gap[2] < 0.03, "grid 100, layer 64 x 16: within 3%% of the circle (%.4f)", gap[2]);
    /* against the converged circle (its Id at 160 bands, 256 columns, 800
     * steps, within 1e-4 of 80 / 128 / 400: docs/method.md s.14), the
     * issue's 0.5% at 256 sides: bed grid 400, layer 64 x 32 */
    p.cells = 160;
    p.columns = 256;
    p.steps_per_rotation = 800;
    gs_sim_new(&p, &s);
    gs_sim_run_to(s, T);
    gs_sim_diag(s, &gc);
    gs_sim_free(s);
    gs_drum *d = make(GS_SHAPE_POLYGON, 256, 1, 400, 64, 32, 1, 0.5);
    gs_drum_run_to(d, T);
    gs_diag g;
    gs_drum_diag(d, &g);
    gs_drum_free(d);
    double rel = (gc.id - g.id) / gc.id;
    CHECK(fabs(rel) < 0.005, "256-gon, grid 400, layer 64 x 32: Id %.6f, converged circle %.6f "
          "(relative %.4f, within 0.5%%)", g.id, gc.id, rel);
}

int main(void)
{
    test_uniform();
    test_cells_field();
    test_restore();
    test_circle_limit();
    return CHECK_DONE();
}
