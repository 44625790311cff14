/*
 * bench.c -- speed of the solver (make bench): matrix build time, time per
 * step and end-to-end time of Lambda = 1, Pe = 5, eps = 0.1, 8 rotations at
 * the default resolution and two finer ones; and the numerical diffusion of
 * pure advection (decay of Id of a half-and-half field, which the exact flow
 * conserves); the automatic resolution with and without the error bar at
 * Lambda Pe = 5 and 100; the steady solver (gs_sim_steady) over Lambda Pe
 * and fill, and its cost against resolution.  Single thread for the stepping (make bench sets
 * OMP_NUM_THREADS=1 for the build too).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"

static void speed(int cells, int cols, int steps)
{
    gs_params p;
    gs_params_default(&p);
    p.cells = cells;
    p.columns = cols;
    p.steps_per_rotation = steps;
    double t0 = gs_wall_seconds();
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return;
    double t1 = gs_wall_seconds();
    gs_sim_run_to(s, 8 * 2 * M_PI);
    double t2 = gs_wall_seconds();
    gs_diag d;
    gs_stats st;
    gs_sim_diag(s, &d);
    gs_sim_stats(s, &st);
    printf("| %d | %d | %d | %zu | %zu | %.3f | %.3f | %.3f | %.6f |\n", cells, cols, steps,
           st.ncells, st.nnz, t1 - t0, 1e3 * (t2 - t1) / (8.0 * steps), t2 - t0, d.id);
    gs_sim_free(s);
}

/* The automatic resolution of a case, 8 rotations, with and without the
 * error bar (the companions of gs_errest), as `granseg run` does it. */
static void speed_auto(double lambda, double pe, int bar)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = lambda;
    p.pe = pe;
    double t0 = gs_wall_seconds();
    if (gs_params_auto(&p, NULL, 0) != GS_OK) return;
    gs_sim *s;
    gs_errest *e = NULL;
    if (gs_sim_new(&p, &s) != GS_OK) return;
    if (bar && gs_errest_new(s, &e) != GS_OK) return;
    double t = 8 * 2 * M_PI;
    gs_idest ie = {0};
    ie.err = NAN;
    /* id.csv's cadence: an Id (and its bar) every 0.05 rotation */
    for (int k = 1; k <= 160; k++) {
        gs_sim_run_to(s, k * t / 160);
        if (e) {
            gs_diag d;
            gs_sim_diag(s, &d);
            gs_errest_run_to(e, gs_sim_time(s));
            gs_errest_eval(e, d.id, &ie);
        }
    }
    gs_diag d;
    gs_stats st;
    gs_sim_diag(s, &d);
    gs_sim_stats(s, &st);
    printf("| %g | %g | %d+%d | %d | %zu | %s | %.3f | %.6f | %.1e |\n", lambda, pe, p.cells,
           p.focus_cells, p.max_substeps, st.ncells, bar ? "yes" : "no",
           gs_wall_seconds() - t0, d.id, ie.err);
    gs_errest_free(e);
    gs_sim_free(s);
}

static double id_of(const gs_grid *g, const double *c)
{
    double a = 0, v = 0;
    for (long i = 0; i < g->ncells; i++) {
        a += g->area[i];
        v += g->area[i] * (c[i] - 0.5) * (c[i] - 0.5);
    }
    return v / (a * 0.25);
}

static void advect(int cells, int cols, int steps, int m)
{
    gs_params p;
    gs_params_default(&p);
    p.cells = cells;
    p.columns = cols;
    p.steps_per_rotation = steps;
    p.bed_cells_per_step = m;
    gs_grid g;
    if (gs_grid_build(&g, &p, 2 * M_PI / steps) != GS_OK) return;
    size_t n = (size_t)g.ncells;
    double *c = malloc(n * sizeof *c), *t = malloc(n * sizeof *t);
    for (size_t i = 0; i < n; i++) c[i] = g.xc[i] < 0 ? 1.0 : 0.0;
    double id0 = id_of(&g, c), id1 = 0, id4 = 0;
    for (int s = 1; s <= 4 * steps; s++) {
        gs_grid_apply(&g, c, t);
        memcpy(c, t, n * sizeof *c);
        if (s == steps) id1 = id_of(&g, c);
    }
    id4 = id_of(&g, c);
    printf("| %d | %d | %d | %d | %.4f | %.4f | %.4f |\n", cells, cols, steps, m, id0, id1, id4);
    free(c);
    free(t);
    gs_grid_free(&g);
}

/* gs_sim_steady at the steady state's automatic resolution (or cells x scale when scale >
 * 0), solve time only (the least of three solves); with the Id of 8
 * rotations of time stepping beside. */
static void steady(double lambda, double pe, double fill, double scale)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = lambda;
    p.pe = pe;
    p.fill = fill;
    if (scale > 0) {
        p.cells = (int)lround(20 * scale);
        p.columns = (int)lround(32 * scale);
        p.steps_per_rotation = (int)lround(100 * scale);
    } else if (gs_params_auto_steady(&p, NULL, 0) != GS_OK) { /* as granseg steady */
        return;
    }
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return;
    gs_steady_info in;
    gs_status st = gs_sim_steady(s, 0, &in);
    gs_diag d;
    gs_sim_diag(s, &d);
    /* the time: the least of three solves, each on a handle of its own (the
     * first solve in the process, the table's first row, ran 1.5x slower
     * than the same solve in a fresh granseg steady) */
    for (int rep = 0; rep < 2 && st == GS_OK; rep++) {
        gs_sim *t;
        gs_steady_info ti;
        if (gs_sim_new(&p, &t) != GS_OK) break;
        if (gs_sim_steady(t, 0, &ti) == GS_OK && ti.seconds < in.seconds) in.seconds = ti.seconds;
        gs_sim_free(t);
    }
    printf("| %g | %g | %g | %d+%d | %zu | %ld | %ld | %d | %d | %.1f | %.6f | %.0e | %s |\n",
           lambda, pe, fill, p.cells, p.focus_cells, gs_sim_ncells(s), in.unknowns, in.nnz,
           in.factorisations, in.stages, 1e3 * in.seconds, d.id, in.residual,
           st == GS_OK ? "ok" : gs_strerror(st));
    gs_sim_free(s);
}

int main(void)
{
    printf("### Steady states (gs_sim_steady), automatic resolution, one thread\n\n");
    printf("| Lambda | Pe | fill | bands | grid cells | unknowns | Jacobian nnz | LU "
           "factorisations | continuation stages | solve ms | Id | one-step residual | "
           "status |\n");
    printf("|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    steady(1, 5, 0.5, 0);
    steady(0.02, 5, 0.5, 0);
    steady(1, 5, 0.3, 0);
    steady(1, 5, 0.7, 0);
    steady(1, 10, 0.5, 0);
    steady(10, 10, 0.5, 0);
    steady(2, 50, 0.5, 0);
    steady(10, 100, 0.5, 0);
    steady(1, 1000, 0.5, 0);
    steady(10, 100, 0.7, 0);
    printf("\n### Steady-state cost against resolution: Lambda = 1, Pe = 5 (bands, columns, "
           "steps = 20, 32, 100 times the factor)\n\n");
    printf("| Lambda | Pe | fill | bands | grid cells | unknowns | Jacobian nnz | LU "
           "factorisations | continuation stages | solve ms | Id | one-step residual | "
           "status |\n");
    printf("|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (int k = 0; k < 3; k++) steady(1, 5, 0.5, 1 << k);
    printf("\n");
    printf("### Automatic resolution, 8 rotations, one thread (as granseg run)\n\n");
    printf("| Lambda | Pe | bands | sub-steps | grid cells | error bar | end-to-end s | Id | bar |\n");
    printf("|---:|---:|---|---:|---:|---|---:|---:|---:|\n");
    speed_auto(1, 5, 0);
    speed_auto(1, 5, 1);
    speed_auto(10, 10, 0);
    speed_auto(10, 10, 1);
    printf("\n");
    printf("### Speed: Lambda = 1, Pe = 5, eps = 0.1, 8 rotations, one thread stepping\n\n");
    printf("| cells | columns | steps/rot | grid cells | nnz | build s | ms/step | end-to-end s | Id |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    speed(40, 64, 200);
    speed(60, 96, 300);
    speed(80, 128, 400);
    printf("\n### Numerical diffusion of pure advection: Id of c = [x < 0] (exact: "
           "stays at its initial value)\n\n");
    printf("| cells | columns | steps/rot | bed cells/step | Id(0) | Id(1 rot) | Id(4 rot) |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|\n");
    advect(20, 32, 100, 1);
    advect(40, 64, 200, 1);
    advect(40, 64, 200, 4);
    advect(80, 128, 400, 1);
    return 0;
}
