/*
 * dem_synth.c -- a synthetic LIGGGHTS dump set with a known answer, for the
 * dem calibrate tests (tests/test_dem_frames.sh).  As in test_dem.c: grains
 * on a 1 mm lattice in the model frame (4 planes across the gap), each site
 * a small and a large grain; the lab frame is the model's turned by the
 * angle of repose ALPHA and shifted by H; velocities are eq. 2.1 with
 * delta0 = DELTA0 plus noise; between frames the grains move with the mean
 * flow and a random walk normal to it with diffusivity DTRUE, over the
 * actual time between the frames.
 *
 * The drum frame granseg's deck uses (axis +y, gravity -Z, turning right-
 * handed about +y) is then placed in the lab as --axis/--gravity/--center/
 * --sense describe, so that the same grains can be written in any frame:
 *   e_y = s a (s = +1 for cw, -1 for ccw), e_Z = -g, e_X = e_y x e_Z,
 *   lab = center + X e_X + Y e_y + Z e_Z.
 *
 * usage: dem_synth DIR [--steps S1,S2,...] [--files K] [--shuffle]
 *          [--axis AX,AY,AZ] [--gravity GX,GY,GZ] [--center CX,CY,CZ]
 *          [--sense cw|ccw] [--dt DT] [--start-step N] [--S S] [--no-json]
 * --S gives the small grains a percolation velocity -S gamma_dot (1 - c)
 * relative to the mixture (plus the diffusive -(D/c) dc/dz, always).
 * writes DIR/dump.drum (or DIR/dump.<step> for K > 1 files, frames dealt
 * round-robin, names without zero padding) and DIR/dem.json.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg.h"
#include "synth_grains.h"

#define PI GS_PI

static const double R = 0.05, DELTA0 = 0.008, ALPHA = 0.5, H = 0.4e-3;
static const double DTRUE = 2e-6, A = 1e-3, VNOISE = 0.02;

static double field(double x, double z) { return synth_field(x, z, R); }

static void vec(const char *s, double *v)
{
    if (sscanf(s, "%lf,%lf,%lf", &v[0], &v[1], &v[2]) != 3) {
        fprintf(stderr, "dem_synth: bad vector '%s'\n", s);
        exit(2);
    }
}

static void unit(double *v)
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++) v[k] /= n;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs("usage: dem_synth DIR [options] (see the comment at the top of dem_synth.c)\n", stderr);
        return 2;
    }
    const char *dir = argv[1];
    long steps[64] = {101000, 102000, 103000};
    int nst = 3, files = 1, shuffle = 0, json = 1;
    double ax[3] = {0, 1, 0}, g[3] = {0, 0, -1}, cen[3] = {0, 0, 0}, dt = 1e-5;
    double sgn = 1, strue = 0;
    long start = 100000;
    for (int i = 2; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : "";
        if (strcmp(argv[i], "--steps") == 0) {
            nst = 0;
            for (char *p = (char *)v, *e; *p && nst < 64; p = *e ? e + 1 : e) steps[nst++] = strtol(p, &e, 10);
            i++;
        } else if (strcmp(argv[i], "--files") == 0) files = atoi(v), i++;
        else if (strcmp(argv[i], "--shuffle") == 0) shuffle = 1;
        else if (strcmp(argv[i], "--no-json") == 0) json = 0;
        else if (strcmp(argv[i], "--axis") == 0) vec(v, ax), i++;
        else if (strcmp(argv[i], "--gravity") == 0) vec(v, g), i++;
        else if (strcmp(argv[i], "--center") == 0) vec(v, cen), i++;
        else if (strcmp(argv[i], "--sense") == 0) sgn = strcmp(v, "ccw") == 0 ? -1 : 1, i++;
        else if (strcmp(argv[i], "--dt") == 0) dt = atof(v), i++;
        else if (strcmp(argv[i], "--S") == 0) strue = atof(v), i++;
        else if (strcmp(argv[i], "--start-step") == 0) start = atol(v), i++;
        else {
            fprintf(stderr, "dem_synth: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    /* the drum frame in the lab */
    double ey[3], ez[3], ex[3];
    unit(ax);
    unit(g);
    double dot = ax[0] * g[0] + ax[1] * g[1] + ax[2] * g[2];
    for (int k = 0; k < 3; k++) ey[k] = sgn * ax[k], ez[k] = -(g[k] - dot * ax[k]);
    unit(ez); /* gravity's part across the axis */
    ex[0] = ey[1] * ez[2] - ey[2] * ez[1];
    ex[1] = ey[2] * ez[0] - ey[0] * ez[2];
    ex[2] = ey[0] * ez[1] - ey[1] * ez[0];

    /* sites, as test_dem.c with 4 planes */
    int cap = 40000, n = 0;
    double *sx = malloc(cap * sizeof *sx), *sz = malloc(cap * sizeof *sz);
    double *sy = malloc(cap * sizeof *sy), *sc = malloc(cap * sizeof *sc);
    for (double z = -A / 2; z > -R; z -= A)
        for (double x = -R + A / 2; x < R; x += A) {
            if (x * x + z * z > (R - A) * (R - A)) continue;
            for (int k = 0; k < 4 && n < cap; k++) {
                sx[n] = x;
                sz[n] = z;
                sy[n] = (k - 1.5) * A;
                sc[n] = field(x, z);
                n++;
            }
        }
    /* positions per frame (time order): displacement over each interval */
    size_t m = (size_t)2 * n;
    double *px = calloc(m * nst, sizeof *px), *pz = calloc(m * nst, sizeof *pz);
    double *vx = calloc(m * nst, sizeof *vx), *vz = calloc(m * nst, sizeof *vz);
    for (int f = 0; f < nst; f++)
        for (size_t i = 0; i < m; i++) {
            size_t q = (size_t)f * m + i;
            double x = sx[i / 2] + px[q], z = sz[i / 2] + pz[q]; /* set by frame f - 1 */
            double u, w;
            gs_flow_velocity(DELTA0 / R, x / R, z / R, &u, &w);
            u *= R; /* omega = 1 */
            w *= R;
            vx[q] = u + VNOISE * gauss();
            vz[q] = w + VNOISE * gauss();
            /* segregation: the small grains' normal velocity relative to the
             * mixture, -S gamma_dot (1 - c) - (D / c) dc/dz at the site, the
             * large grains' such that the volume-weighted mean is w */
            double cc = sc[i / 2], xs = sx[i / 2], zs = sz[i / 2], hh = 1e-5, u1, u2, wd;
            gs_flow_velocity(DELTA0 / R, x / R, (z + hh) / R, &u1, &wd);
            gs_flow_velocity(DELTA0 / R, x / R, (z - hh) / R, &u2, &wd);
            double gd = (u1 - u2) * R / (2 * hh), rr = sqrt(xs * xs + zs * zs);
            double dcdz = rr > 0 ? -0.4 * PI * sin(PI * rr / R) * zs / (R * rr) : 0;
            double wsr = -strue * gd * (1 - cc) - DTRUE / cc * dcdz;
            vz[q] += i % 2 == 0 ? wsr : -cc / (1 - cc) * wsr;
            if (f + 1 < nst) { /* the next frame's offset */
                double tau = (double)(steps[f + 1] - steps[f]) * dt;
                px[q + m] = px[q] + u * tau;
                pz[q + m] = pz[q] + w * tau + sqrt(2 * DTRUE * tau) * gauss();
            }
        }
    /* the frames' order in the files: time order, or shuffled (after the
     * grains' random walk, so that the data are the same either way) */
    int ord[64];
    for (int f = 0; f < nst; f++) ord[f] = f;
    if (shuffle)
        for (int f = nst - 1; f > 0; f--) {
            int j = (int)(urand() * (f + 1));
            int t = ord[f];
            ord[f] = ord[j];
            ord[j] = t;
        }
    FILE *fp = NULL;
    char path[4200];
    for (int o = 0; o < nst; o++) {
        int f = ord[o];
        if (files == 1 && !fp) snprintf(path, sizeof path, "%s/dump.drum", dir), fp = fopen(path, "w");
        if (files > 1) { /* round-robin: frame o goes to file o % files */
            snprintf(path, sizeof path, "%s/dump.%ld", dir, steps[ord[o % files]]);
            fp = fopen(path, o < files ? "w" : "a");
        }
        if (!fp) {
            perror(path);
            return 1;
        }
        fprintf(fp, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%zu\n", steps[f], m);
        fputs("ITEM: BOX BOUNDS ff ff ff\n-0.06 0.06\n-0.06 0.06\n-0.06 0.06\n", fp);
        fputs("ITEM: ATOMS id type x y z vx vy vz radius\n", fp);
        for (size_t i = 0; i < m; i++) {
            size_t q = (size_t)f * m + i;
            int t = 1 + (int)(i % 2);
            double x = sx[i / 2] + px[q], z = sz[i / 2] + pz[q], y = sy[i / 2];
            double ca = cos(ALPHA), sa = sin(ALPHA);
            double X = x * ca + (z + H) * sa, Z = -x * sa + (z + H) * ca;
            double VX = vx[q] * ca + vz[q] * sa, VZ = -vx[q] * sa + vz[q] * ca;
            double cc = sc[i / 2], r0 = 0.45 * A;
            double r = t == 1 ? r0 * cbrt(cc) : r0 * cbrt(1 - cc);
            double L[3], V[3];
            for (int k = 0; k < 3; k++) {
                L[k] = cen[k] + X * ex[k] + y * ey[k] + Z * ez[k];
                V[k] = VX * ex[k] + VZ * ez[k];
            }
            fprintf(fp, "%zu %d %.10g %.10g %.10g %.9g %.9g %.9g %.9g\n", i + 1, t, L[0], L[1], L[2],
                    V[0], V[1], V[2], r);
        }
        if (files > 1) fclose(fp), fp = NULL;
    }
    if (fp) fclose(fp);
    if (json) {
        snprintf(path, sizeof path, "%s/dem.json", dir);
        fp = fopen(path, "w");
        if (!fp) return 1;
        fprintf(fp, "{\"ds\": 0.001, \"dl\": 0.002, \"radius\": %g, \"omega\": 1, \"mean\": 0.5,\n"
                    " \"dt\": %.17g, \"settle_steps\": %ld, \"settle_time\": %.17g, \"rotations\": 1}\n",
                R, dt, start, start * dt);
        fclose(fp);
    }
    free(sx); free(sy); free(sz); free(sc); free(px); free(pz); free(vx); free(vz);
    return 0;
}
