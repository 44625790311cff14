/*
 * cartesian.c -- the paper's mapping method as a baseline: a Cartesian grid
 * of square cells (h = eps / n across the layer), 4 x 4 tracers per cell
 * advanced by the exact flow over one step, Phi_ij = fraction of cell j's
 * tracers landing in cell i.  Measures (a) how far a uniform field drifts
 * (the point-count matrix does not conserve areas) and (b) the decay of Id
 * of a radially segregated field, c = [r < 0.6], which the exact flow keeps
 * unchanged and granseg's streamline grid keeps to round-off.
 *   usage: gs_cartesian [n_across_layer] [steps_per_rotation]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gs_internal.h"

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 20, M = argc > 2 ? atoi(argv[2]) : 200;
    double eps = 0.1, h = eps / n, dt = 2 * M_PI / M;
    int nx = (int)ceil(2 / h), nz = (int)ceil(1 / h);
    long *id = malloc((size_t)nx * nz * sizeof *id), nc = 0;
    for (int r = 0; r < nz; r++)
        for (int q = 0; q < nx; q++) {
            double x = -1 + (q + 0.5) * h, z = -(r + 0.5) * h;
            id[(long)r * nx + q] = x * x + z * z < 1 ? nc++ : -1;
        }
    /* triplets (dst, src, w) */
    long cap = nc * 20, nnz = 0;
    long *di = malloc(cap * sizeof *di), *sj = malloc(cap * sizeof *sj);
    double *w = malloc(cap * sizeof *w);
    for (int r = 0; r < nz; r++)
        for (int q = 0; q < nx; q++) {
            long j = id[(long)r * nx + q];
            if (j < 0) continue;
            for (int a = 0; a < 4; a++)
                for (int b = 0; b < 4; b++) {
                    double x = -1 + (q + (a + 0.5) / 4) * h, z = -(r + (b + 0.5) / 4) * h, xo, zo;
                    if (x * x + z * z >= 1) { x *= 0.999; z *= 0.999; }
                    gs_flow_advance(eps, x, z, dt, &xo, &zo);
                    int qq = (int)floor((xo + 1) / h), rr = (int)floor(-zo / h);
                    qq = qq < 0 ? 0 : qq >= nx ? nx - 1 : qq;
                    rr = rr < 0 ? 0 : rr >= nz ? nz - 1 : rr;
                    long i = id[(long)rr * nx + qq];
                    for (int s = 1; i < 0 && s < 4; s++) { /* outside: nearest inner cell */
                        int r2 = rr - s < 0 ? 0 : rr - s;
                        int q2 = qq + (qq < nx / 2 ? s : -s);
                        i = id[(long)r2 * nx + q2];
                    }
                    if (i < 0) continue;
                    if (nnz == cap) {
                        cap *= 2;
                        di = realloc(di, cap * sizeof *di);
                        sj = realloc(sj, cap * sizeof *sj);
                        w = realloc(w, cap * sizeof *w);
                    }
                    di[nnz] = i; sj[nnz] = j; w[nnz++] = 1.0 / 16;
                }
        }
    double *c = malloc(nc * sizeof *c), *t = malloc(nc * sizeof *t), *u = malloc(nc * sizeof *u);
    double *rad = malloc(nc * sizeof *rad);
    for (int r = 0; r < nz; r++)
        for (int q = 0; q < nx; q++) {
            long j = id[(long)r * nx + q];
            if (j >= 0) rad[j] = hypot(-1 + (q + 0.5) * h, -(r + 0.5) * h);
        }
    for (long i = 0; i < nc; i++) { c[i] = rad[i] < 0.6 ? 1 : 0; u[i] = 0.5; }
    double id0 = 0;
    for (long i = 0; i < nc; i++) id0 += (c[i] - 0.5) * (c[i] - 0.5) / (0.25 * nc);
    printf("Cartesian baseline: %d cells across the layer (h = %.4g R0), %ld cells, %d steps/rotation\n",
           n, h, nc, M);
    for (int s = 1; s <= M; s++) {
        /* mass moves: m_i = sum_j Phi_ij m_j, equal cell areas */
        memset(t, 0, nc * sizeof *t);
        for (long k = 0; k < nnz; k++) t[di[k]] += w[k] * c[sj[k]];
        memcpy(c, t, nc * sizeof *c);
        memset(t, 0, nc * sizeof *t);
        for (long k = 0; k < nnz; k++) t[di[k]] += w[k] * u[sj[k]];
        memcpy(u, t, nc * sizeof *u);
    }
    double id1 = 0, umax = 0;
    for (long i = 0; i < nc; i++) {
        id1 += (c[i] - 0.5) * (c[i] - 0.5) / (0.25 * nc);
        umax = fmax(umax, fabs(u[i] - 0.5) / 0.5);
    }
    printf("uniform field c = 0.5 after one rotation: max relative deviation %.3f\n", umax);
    printf("Id of c = [r < 0.6]: %.4f at t = 0, %.4f after one rotation (exact: unchanged)\n", id0, id1);
    return 0;
}
