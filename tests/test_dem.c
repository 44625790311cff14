/*
 * test_dem.c -- the DEM reader and calibration on synthetic grains with a
 * known answer.  Grains sit on a lattice in the model frame (spacing 1 mm,
 * 8 planes across the gap), turned into the lab frame by a known angle of
 * repose and offset; each lattice site holds a small and a large grain
 * whose volumes split as a known field c(x, z), so the volume-weighted
 * concentration of any cell is the mean of c over its sites.  Velocities
 * are eq. 2.1 with a known delta0 plus Gaussian noise; frames 1 and 2 add
 * the mean-flow displacement and a random walk normal to the flow with a
 * known D.  The frames are written as a LIGGGHTS text dump (with the
 * columns in another order) and read back.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "dem.h"
#include "synth_grains.h"

#define PI GS_PI

static const double R = 0.05, OMEGA = 1, DELTA0 = 0.008, ALPHA = 0.5, H = 0.4e-3;
static const double DTRUE = 2e-6, TAU = 0.01, A = 1e-3, VNOISE = 0.02;

static double field(double x, double z) { return synth_field(x, z, R); }

typedef struct { double x, z, y, c; } site;

static void to_lab(double x, double z, double *X, double *Z)
{
    *X = x * cos(ALPHA) + (z + H) * sin(ALPHA);
    *Z = -x * sin(ALPHA) + (z + H) * cos(ALPHA);
}

/* Write frames 0..2 to path; the sites are returned for the reference Id. */
static int write_dump(const char *path, site **out, int *nout)
{
    int cap = 100000, n = 0;
    site *s = malloc((size_t)cap * sizeof *s);
    for (double z = -A / 2; z > -R; z -= A)
        for (double x = -R + A / 2; x < R; x += A) {
            if (x * x + z * z > (R - A) * (R - A)) continue;
            for (int k = 0; k < 8; k++) {
                s[n].x = x;
                s[n].z = z;
                s[n].y = (k - 3.5) * A;
                s[n].c = field(x, z);
                n++;
            }
        }
    FILE *fp = fopen(path, "w");
    if (!fp) return -1;
    double *zw = calloc((size_t)n, sizeof *zw), *xw = calloc((size_t)n, sizeof *xw);
    double *zw2 = calloc((size_t)n, sizeof *zw2), *xw2 = calloc((size_t)n, sizeof *xw2);
    for (int f = 0; f < 3; f++) {
        fprintf(fp, "ITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n%d\n", 1000 + f * 1000, 2 * n);
        fputs("ITEM: BOX BOUNDS ff ff ff\n-0.06 0.06\n-0.01 0.01\n-0.06 0.06\n", fp);
        fputs("ITEM: ATOMS id type x y z vx vy vz radius \n", fp);
        for (int i = 0; i < n; i++)
            for (int t = 1; t <= 2; t++) {
                int id = 2 * i + t;
                double *px = t == 1 ? xw : xw2, *pz = t == 1 ? zw : zw2;
                double x = s[i].x + px[i], z = s[i].z + pz[i];
                double u, w;
                gs_flow_velocity(DELTA0 / R, x / R, z / R, &u, &w);
                u *= OMEGA * R;
                w *= OMEGA * R;
                double X, Z;
                to_lab(x, z, &X, &Z);
                double un = u + VNOISE * gauss(), wn = w + VNOISE * gauss();
                double VX = un * cos(ALPHA) + wn * sin(ALPHA), VZ = -un * sin(ALPHA) + wn * cos(ALPHA);
                double cc = s[i].c, r0 = 0.45 * A;
                double r = t == 1 ? r0 * cbrt(cc) : r0 * cbrt(1 - cc);
                fprintf(fp, "%d %d %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", id, t, X, s[i].y, Z, VX,
                        0.0, VZ, r);
                /* next frame: mean flow over TAU plus the random walk in z */
                px[i] += u * TAU;
                pz[i] += w * TAU + sqrt(2 * DTRUE * TAU) * gauss();
            }
    }
    fclose(fp);
    free(zw); free(xw); free(zw2); free(xw2);
    *out = s;
    *nout = n;
    return 0;
}

int main(void)
{
    char path[] = "/tmp/granseg-test-dem-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) return 1;
    close(fd);
    site *s = NULL;
    int ns = 0;
    CHECK(write_dump(path, &s, &ns) == 0, "synthetic dump written (%d sites, %d grains)", ns, 2 * ns);

    dem_dump d;
    dem_frame f[3] = {{0}}, *fp[3] = {&f[0], &f[1], &f[2]};
    CHECK(dem_dump_open(&d, path) == 0, "dump opens");
    int nread = 0;
    while (nread < 3 && dem_dump_next(&d, &f[nread]) == 1) nread++;
    dem_frame extra = {0};
    CHECK(nread == 3 && dem_dump_next(&d, &extra) == 0, "three frames, then end of file");
    dem_dump_close(&d);
    CHECK(f[0].n == 2 * ns && f[1].step == 2000 && f[0].id[1] == 2 && f[0].type[1] == 2,
          "frame contents: %ld grains, step %ld", f[0].n, f[1].step);

    /* the free surface */
    dem_map m;
    double aerr;
    CHECK(dem_fit_surface(fp, 1, R, 2e-3, &m, &aerr) == 0, "surface fit runs");
    CHECK(fabs(m.alpha - ALPHA) < 0.2 * PI / 180,
          "angle of repose %.3f deg (true %.3f, +- %.3f)", m.alpha * 180 / PI, ALPHA * 180 / PI,
          aerr * 180 / PI);
    CHECK(fabs(m.h - H) < 0.3e-3, "surface offset %.3f mm (true %.3f; grain tops lie within "
          "a radius of z = 0)", m.h * 1e3, H * 1e3);

    /* delta0 from eq. 2.3 */
    dem_calib k;
    memset(&k, 0, sizeof k);
    CHECK(dem_fit_delta0(fp, 1, &m, OMEGA, 2e-3, &k) == 0, "eq. 2.3 fit runs");
    CHECK(fabs(k.delta0 / DELTA0 - 1) < 0.03,
          "delta0 = %.4f +- %.4f mm (true %.4f, tolerance 3%%)", k.delta0 * 1e3, k.delta0_err * 1e3,
          DELTA0 * 1e3);
    CHECK(k.delta0_err > 0 && k.delta0_err < 0.02 * DELTA0, "its standard error %.2g mm is small "
          "and positive", k.delta0_err * 1e3);
    dem_map mt = {ALPHA, H, R};
    dem_calib kt;
    memset(&kt, 0, sizeof kt);
    dem_fit_delta0(fp, 1, &mt, OMEGA, 2e-3, &kt);
    CHECK(fabs(kt.delta0 / DELTA0 - 1) < 0.005, "with the true frame delta0 = %.4f mm (0.5%%)",
          kt.delta0 * 1e3);
    double gexp = OMEGA * (R * R / (DELTA0 * DELTA0) - 1);
    CHECK(dem_fit_shear(fp, 1, &mt, DELTA0, 2e-3, &kt) == 0 && fabs(kt.gamma_dot / gexp - 1) < 0.02,
          "shear rate %.3f +- %.2f 1/s (eq. 2.1: %.3f)", kt.gamma_dot, kt.gamma_dot_err, gexp);

    /* D from the normal mean square displacement */
    double t[3] = {0, TAU, 2 * TAU};
    CHECK(dem_fit_diffusion(fp, 3, t, &mt, DELTA0, 1, &kt) == 0, "D fit runs (1 lag)");
    CHECK(fabs(kt.D / DTRUE - 1) < 0.08 && fabs(kt.D - DTRUE) < 4 * kt.D_err,
          "D = %.4g +- %.2g mm^2/s (true %.4g; 8%% and 4 sigma), %ld samples", kt.D * 1e6,
          kt.D_err * 1e6, DTRUE * 1e6, kt.D_samples);
    dem_fit_diffusion(fp, 3, t, &m, k.delta0, 2, &k);
    CHECK(fabs(k.D / DTRUE - 1) < 0.15, "D = %.4g +- %.2g mm^2/s from 2 lags with the fitted "
          "frame (15%%)", k.D * 1e6, k.D_err * 1e6);

    /* coarse-graining: Id of the known field */
    gs_sim *g;
    CHECK(dem_grid_new(DELTA0 / R, R, 2e-3, &g) == GS_OK, "coarse grid");
    size_t nc = gs_sim_ncells(g);
    double *vs = calloc(nc, sizeof *vs), *vl = calloc(nc, sizeof *vl), *cc = malloc(nc * sizeof *cc);
    double *sum = calloc(nc, sizeof *sum), *cnt = calloc(nc, sizeof *cnt);
    long found = dem_coarse_add(g, &f[0], &mt, vs, vl);
    CHECK(found >= 2 * ns - 8 * 4, "%ld of %d grains located in the grid", found, 2 * ns);
    double mean = dem_frame_mean(&f[0]), occ;
    double id = dem_cells_id(g, vs, vl, mean, cc, &occ);
    for (int i = 0; i < ns; i++) {
        long c = gs_sim_locate(g, s[i].x / R, s[i].z / R);
        if (c >= 0) { sum[c] += s[i].c; cnt[c] += 1; }
    }
    for (size_t c = 0; c < nc; c++) sum[c] = cnt[c] > 0 ? sum[c] / cnt[c] : NAN;
    /* the exact cell means of the field, from a fine raster (0.1 mm) */
    double *fs = calloc(nc, sizeof *fs), *fn = calloc(nc, sizeof *fn), smean = 0;
    for (double x = -R + 5e-5; x < R; x += 1e-4)
        for (double z = -5e-5; z > -R; z -= 1e-4) {
            long c = gs_sim_locate(g, x / R, z / R);
            if (c >= 0) { fs[c] += field(x, z); fn[c] += 1; }
        }
    for (int i = 0; i < ns; i++) smean += s[i].c / ns;
    const double *a = gs_sim_area(g);
    double num = 0, den = 0, numa = 0, dena = 0;
    for (size_t c = 0; c < nc; c++) {
        if (isfinite(sum[c])) { num += a[c] * pow(sum[c] - mean, 2); den += a[c]; }
        if (fn[c] > 0) { numa += a[c] * pow(fs[c] / fn[c] - mean, 2); dena += a[c]; }
    }
    double idref = num / den / (mean * (1 - mean)), idfield = numa / dena / (mean * (1 - mean));
    CHECK(fabs(id - idref) < 1e-9, "Id of the grains %.6f = Id of the site means %.6f", id, idref);
    CHECK(fabs(id - idfield) < 0.02 * idfield, "Id %.4f within 2%% of the Id of the field's exact "
          "cell means %.4f (cells occupied: %.1f%% of the area)", id, idfield, 100 * occ);
    CHECK(fabs(mean - smean) < 1e-9, "small-grain volume fraction %.6f = mean of c over the sites",
          mean);
    free(fs);
    free(fn);

    /* a truncated dump is refused */
    FILE *tr = fopen(path, "r+");
    if (tr) {
        fseek(tr, 0, SEEK_END);
        long len = ftell(tr);
        fclose(tr);
        if (truncate(path, len - 100) != 0) len = 0;
    }
    dem_dump_open(&d, path);
    int rc;
    while ((rc = dem_dump_next(&d, &extra)) == 1) {}
    dem_dump_close(&d);
    CHECK(rc == -1, "a truncated last frame is an error (message above)");

    unlink(path);
    for (int q = 0; q < 3; q++) dem_frame_free(&f[q]);
    dem_frame_free(&extra);
    dem_calib_free(&k);
    dem_calib_free(&kt);
    free(vs); free(vl); free(cc); free(sum); free(cnt); free(s);
    gs_sim_free(g);
    return CHECK_DONE();
}
