/*
 * output.c -- output files of `granseg run`: id.csv, fields.h5 and run.json,
 * each written under a temporary name in the output directory and renamed
 * into place once complete (io_file.c, io_h5.c), so a file that exists is
 * never half written.  Layouts: docs/formats.md.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_h5.h"
#include "io_params.h"
#include "params.h"
#include "run.h"

/* Room for one more snapshot of n cells (and of the raster, r pixels, when
 * r > 0): 0, or -1 out of memory. */
static int snap_grow(snapshots *sn, size_t n, size_t r)
{
    if (sn->nsnap < sn->cap) return 0;
    int cap = sn->cap ? 2 * sn->cap : 8;
    double *a = realloc(sn->rotation, (size_t)cap * sizeof(double));
    if (!a) return -1;
    sn->rotation = a;
    a = realloc(sn->c, (size_t)cap * n * sizeof(double));
    if (!a) return -1;
    sn->c = a;
    if (r) {
        a = realloc(sn->raster, (size_t)cap * r * sizeof(double));
        if (!a) return -1;
        sn->raster = a;
    }
    sn->cap = cap;
    return 0;
}

int snap_add(snapshots *sn, const gs_sim *s)
{
    size_t n = gs_sim_ncells(s), r = (size_t)sn->rx * (size_t)sn->rz;
    if (snap_grow(sn, n, r) != 0) return -1;
    int k = sn->nsnap++;
    sn->rotation[k] = gs_sim_time(s) / TWO_PI;
    memcpy(sn->c + (size_t)k * n, gs_sim_conc(s), n * sizeof(double));
    if (r) gs_sim_raster(s, sn->rx, sn->rz, sn->raster + (size_t)k * r);
    return 0;
}

int snap_add_row(snapshots *sn, double rotation, const double *c, size_t n)
{
    if (snap_grow(sn, n, 0) != 0) return -1;
    int k = sn->nsnap++;
    sn->rotation[k] = rotation;
    memcpy(sn->c + (size_t)k * n, c, n * sizeof(double));
    return 0;
}

void snap_free(snapshots *sn)
{
    free(sn->rotation);
    free(sn->c);
    free(sn->raster);
    memset(sn, 0, sizeof *sn);
}

/* The cells' polygons (gs_sim_cell_polygon, FIELDS_POLYGON_NSEG): vertex
 * coordinates x, z (nvert), offsets (ncells + 1: cell i is vertices
 * off[i] .. off[i+1]) and the XDMF mixed topology (per cell: 3 = polygon,
 * its vertex count, its vertex indices).  0, or -1 out of memory. */
typedef struct {
    double *x, *z;
    long long *off;
    int *topo;
    size_t nvert, ntopo;
} polys;

static void polys_free(polys *pg)
{
    free(pg->x);
    free(pg->z);
    free(pg->off);
    free(pg->topo);
}

/* A cell's polygon of the handle h (gs_sim_cell_polygon, gs_msim_cell_polygon). */
typedef gs_status (*cell_polygon_fn)(const void *h, size_t cell, int nseg, double *x, double *z,
                                     size_t nmax, size_t *nv);

static gs_status sim_polygon(const void *h, size_t cell, int nseg, double *x, double *z,
                             size_t nmax, size_t *nv)
{
    return gs_sim_cell_polygon(h, cell, nseg, x, z, nmax, nv);
}

static gs_status msim_polygon(const void *h, size_t cell, int nseg, double *x, double *z,
                              size_t nmax, size_t *nv)
{
    return gs_msim_cell_polygon(h, cell, nseg, x, z, nmax, nv);
}

/* The polygons of cells a .. b - 1 into pg (offsets from 0 at cell a). */
static int polys_part(const void *s, size_t a, size_t b, cell_polygon_fn cell_polygon, polys *pg)
{
    memset(pg, 0, sizeof *pg);
    size_t n = b - a, cap = 32 * n + 64, one = GS_CELL_POLYGON_MAX(FIELDS_POLYGON_NSEG);
    pg->x = malloc(cap * sizeof(double));
    pg->z = malloc(cap * sizeof(double));
    pg->off = malloc((n + 1) * sizeof(long long));
    if (!pg->x || !pg->z || !pg->off) return -1;
    pg->off[0] = 0;
    for (size_t i = 0; i < n; i++) {
        if (pg->nvert + one > cap) {
            cap = 2 * cap + one;
            double *x = realloc(pg->x, cap * sizeof(double)), *z;
            if (!x) return -1;
            pg->x = x;
            if (!(z = realloc(pg->z, cap * sizeof(double)))) return -1;
            pg->z = z;
        }
        size_t nv = 0;
        if (cell_polygon(s, a + i, FIELDS_POLYGON_NSEG, pg->x + pg->nvert,
                                pg->z + pg->nvert, one, &nv) != GS_OK)
            return -1;
        pg->nvert += nv;
        pg->off[i + 1] = (long long)pg->nvert;
    }
    return 0;
}

/* All cells' polygons: in NPART parts, shared by the OpenMP team (the polygons are
 * trigonometry, about 20 ms for the default grid), joined in order. */
#define NPART 2
static int polys_build(const void *s, size_t n, cell_polygon_fn cell_polygon, polys *pg)
{
    memset(pg, 0, sizeof *pg);
    polys part[NPART];
    int bad = 0;
#pragma omp parallel for reduction(| : bad)
    for (int k = 0; k < NPART; k++)
        bad |= polys_part(s, n * (size_t)k / NPART, n * (size_t)(k + 1) / NPART, cell_polygon,
                          &part[k]) != 0;
    size_t nv = 0;
    for (int k = 0; k < NPART; k++) nv += part[k].nvert;
    if (!bad) {
        pg->x = malloc((nv + 1) * sizeof(double));
        pg->z = malloc((nv + 1) * sizeof(double));
        pg->off = malloc((n + 1) * sizeof(long long));
        bad = !pg->x || !pg->z || !pg->off;
    }
    if (!bad) {
        pg->off[0] = 0;
        for (int k = 0; k < NPART; k++) {
            size_t a = n * (size_t)k / NPART, b = n * (size_t)(k + 1) / NPART;
            memcpy(pg->x + pg->nvert, part[k].x, part[k].nvert * sizeof(double));
            memcpy(pg->z + pg->nvert, part[k].z, part[k].nvert * sizeof(double));
            for (size_t i = a; i < b; i++)
                pg->off[i + 1] = (long long)pg->nvert + part[k].off[i - a + 1];
            pg->nvert += part[k].nvert;
        }
    }
    for (int k = 0; k < NPART; k++) polys_free(&part[k]);
    if (bad) return -1;
    if (pg->nvert > 0x7fffffff) return -1; /* int indices in the topology */
    pg->ntopo = 2 * n + pg->nvert;
    pg->topo = malloc(pg->ntopo * sizeof(int));
    if (!pg->topo) return -1;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        pg->topo[k++] = 3; /* XDMF polygon */
        pg->topo[k++] = (int)(pg->off[i + 1] - pg->off[i]);
        for (long long v = pg->off[i]; v < pg->off[i + 1]; v++) pg->topo[k++] = (int)v;
    }
    return 0;
}

/* A dataset with its units and description attributes. */
static int put(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
               const void *data, const char *units, const char *description)
{
    if (h5_write(loc, name, type, rank, dims, data) != 0) return 1;
    return h5_describe(loc, name, units, description) != 0;
}

/* A new in-memory fields.h5 with its root attributes: the version, the
 * format, what it holds, the solver (NULL: the circular one, which has no
 * attribute), the parameters and run.json; -1 after a message. */
static hid_t fields_begin(const gs_params *p, const char *description, const char *solver,
                          const char *extra_json, int *bad)
{
    hid_t f = h5mem_create();
    if (f < 0) {
        cli_msg("cannot create an HDF5 file in memory");
        return -1;
    }
    int version = FIELDS_FORMAT_VERSION;
    *bad |= h5_attr_write_str(f, "granseg_version", gs_version());
    *bad |= h5_attr_write(f, "format_version", H5T_NATIVE_INT, &version);
    *bad |= h5_attr_write_str(f, "description", description);
    if (solver) *bad |= h5_attr_write_str(f, "solver", solver);
    *bad |= params_to_h5(f, p);
    if (!solver || strcmp(solver, "species") == 0) {
        /* the streamline grid's frame: origin at the middle of the surface
         * chord, the drum centre at (0, centre_z) (docs/method.md s.9) */
        double d, L, a;
        gs_fill_chord(p->fill, &d, &L, &a);
        *bad |= h5_attr_write(f, "centre_z", H5T_NATIVE_DOUBLE, &d);
        *bad |= h5_attr_write(f, "surface_half_length", H5T_NATIVE_DOUBLE, &L);
    }
    if (extra_json) *bad |= h5_attr_write_str(f, "run_json", extra_json);
    return f;
}

/* /grid of the streamline grid (the circular and the N-species runs). */
static int grid_streamline(hid_t f, hsize_t n, const double *x, const double *z,
                           const double *area, const unsigned char *layer, const int *band,
                           const polys *pg)
{
    int bad = 0, nseg = FIELDS_POLYGON_NSEG;
    hid_t g = H5Gcreate2(f, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) return 1;
    bad |= put(g, "x", H5T_NATIVE_DOUBLE, 1, &n, x, "R0",
               "cell centroid x (downhill along the free surface)");
    bad |= put(g, "z", H5T_NATIVE_DOUBLE, 1, &n, z, "R0",
               "cell centroid z (up; the free surface is z = 0, the drum centre at "
               "z = centre_z)");
    bad |= put(g, "area", H5T_NATIVE_DOUBLE, 1, &n, area, "R0^2",
               "cell area (the areas sum to pi fill)");
    bad |= put(g, "layer", H5T_NATIVE_UCHAR, 1, &n, layer, "1",
               "1 for cells in the flowing layer, 0 in the bed");
    bad |= put(g, "band", H5T_NATIVE_INT, 1, &n, band, "1",
               "streamline band of the cell, 0 innermost (docs/method.md)");
    hid_t pgp = H5Gcreate2(g, "polygon", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= pgp < 0;
    if (pgp >= 0) {
        hsize_t nv = pg->nvert, no = n + 1, nt = pg->ntopo;
        bad |= h5_attr_write(pgp, "nseg", H5T_NATIVE_INT, &nseg);
        bad |= h5_describe(g, "polygon", NULL,
                           "the exact cell shapes: cell i is the polygon of vertices "
                           "offsets[i] .. offsets[i+1]-1 of (x, z), counter-clockwise, "
                           "curved edges cut into nseg chords (gs_sim_cell_polygon)") != 0;
        bad |= put(pgp, "x", H5T_NATIVE_DOUBLE, 1, &nv, pg->x, "R0", "polygon vertex x");
        bad |= put(pgp, "z", H5T_NATIVE_DOUBLE, 1, &nv, pg->z, "R0", "polygon vertex z");
        bad |= put(pgp, "offsets", H5T_NATIVE_LLONG, 1, &no, pg->off, "1",
                   "first vertex of each cell, and the vertex count last (ncells + 1)");
        bad |= put(pgp, "topology", H5T_NATIVE_INT, 1, &nt, pg->topo, "1",
                   "XDMF mixed topology: per cell 3 (polygon), its vertex count, "
                   "its vertex indices");
        H5Gclose(pgp);
    }
    H5Gclose(g);
    return bad;
}

/* /snapshots/rotation and /snapshots/t. */
static int snap_times(hid_t sg, const snapshots *sn)
{
    hsize_t k = (hsize_t)sn->nsnap;
    double *t = malloc((k ? k : 1) * sizeof(double));
    int bad = !t;
    /* the steady state (rotation -1) keeps its marker: t = -1 too */
    for (hsize_t i = 0; t && i < k; i++)
        t[i] = sn->rotation[i] < 0 ? -1 : sn->rotation[i] * TWO_PI;
    bad |= put(sg, "rotation", H5T_NATIVE_DOUBLE, 1, &k, sn->rotation, "rotations",
               "time of each snapshot in drum rotations (t / 2 pi)");
    if (t) bad |= put(sg, "t", H5T_NATIVE_DOUBLE, 1, &k, t, "1/omega",
                      "dimensionless time of each snapshot (time x omega)");
    free(t);
    return bad;
}

int write_fields_h5(const char *dir, const gs_sim *s, const snapshots *sn,
                    const char *extra_json, size_t *nvert, size_t *ntopo)
{
    polys pg;
    hsize_t n = gs_sim_ncells(s);
    if (polys_build(s, (size_t)n, sim_polygon, &pg) != 0) {
        polys_free(&pg);
        cli_msg("cannot build the cell polygons for %s/fields.h5: out of memory", dir);
        return -1;
    }
    int bad = 0;
    hid_t f = fields_begin(gs_sim_params(s),
                           "granseg run: small-particle concentration c on the cells of the "
                           "streamline grid (docs/formats.md); lengths in units of the drum "
                           "radius R0, x downhill along the free surface, z up, origin at "
                           "the middle of the free surface (the drum centre at (0, "
                           "centre_z); half full, the centre)", NULL, extra_json, &bad);
    if (f < 0) {
        polys_free(&pg);
        return -1;
    }
    bad |= grid_streamline(f, n, gs_sim_xc(s), gs_sim_zc(s), gs_sim_area(s), gs_sim_layer(s),
                           gs_sim_band(s), &pg);
    hid_t sg = H5Gcreate2(f, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= sg < 0;
    if (sg >= 0) {
        hsize_t k = (hsize_t)sn->nsnap, d2[2] = {k, n};
        bad |= snap_times(sg, sn);
        bad |= put(sg, "c", H5T_NATIVE_DOUBLE, 2, d2, sn->c, "1",
                   "small-particle concentration per cell (volume fraction), one row "
                   "per snapshot");
        H5Gclose(sg);
    }
    if (sn->rx > 0 && sn->rz > 0) {
        hid_t rg = H5Gcreate2(f, "raster", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        bad |= rg < 0;
        if (rg >= 0) {
            hsize_t d3[3] = {(hsize_t)sn->nsnap, (hsize_t)sn->rz, (hsize_t)sn->rx};
            hsize_t nx = (hsize_t)sn->rx, nz = (hsize_t)sn->rz;
            double *xs = malloc(nx * sizeof(double)), *zs = malloc(nz * sizeof(double));
            if (!xs || !zs) bad = 1;
            else {
                for (hsize_t q = 0; q < nx; q++) xs[q] = -1 + 2 * ((double)q + 0.5) / (double)nx;
                double zb = gs_sim_raster_bottom(s);
                for (hsize_t r = 0; r < nz; r++) zs[r] = zb * ((double)r + 0.5) / (double)nz;
                bad |= put(rg, "x", H5T_NATIVE_DOUBLE, 1, &nx, xs, "R0", "pixel centre x");
                bad |= put(rg, "z", H5T_NATIVE_DOUBLE, 1, &nz, zs, "R0",
                           "pixel centre z (row 0 at the free surface)");
                bad |= put(rg, "c", H5T_NATIVE_DOUBLE, 3, d3, sn->raster, "1",
                           "the concentration sampled at the pixel centres (NaN outside the "
                           "drum), [snapshot][z][x]");
            }
            free(xs);
            free(zs);
            H5Gclose(rg);
        }
    }
    *nvert = pg.nvert;
    *ntopo = pg.ntopo;
    polys_free(&pg);
    return h5mem_commit(f, dir, "fields.h5", bad);
}

int write_fields_h5_species(const char *dir, const gs_msim *m, const double *sizes,
                            const char *size_unit, const double *fracs, const snapshots *sn,
                            const char *extra_json)
{
    polys pg;
    hsize_t n = gs_msim_ncells(m);
    int ns = gs_msim_nspecies(m), bad = 0;
    if (polys_build(m, (size_t)n, msim_polygon, &pg) != 0) {
        polys_free(&pg);
        cli_msg("cannot build the cell polygons for %s/fields.h5: out of memory", dir);
        return -1;
    }
    hid_t f = fields_begin(gs_msim_params(m),
                           "granseg run --sizes: the concentrations c_1 .. c_N of N species "
                           "and their mean diameter on the cells of the streamline grid "
                           "(docs/formats.md); lengths in units of the drum radius R0, x "
                           "downhill along the free surface, z up, origin at the middle of "
                           "the free surface (the drum centre at (0, centre_z))",
                           "species", extra_json, &bad);
    if (f < 0) {
        polys_free(&pg);
        return -1;
    }
    bad |= h5_attr_write(f, "nspecies", H5T_NATIVE_INT, &ns);
    bad |= grid_streamline(f, n, gs_msim_xc(m), gs_msim_zc(m), gs_msim_area(m), gs_msim_layer(m),
                           gs_msim_band(m), &pg);
    polys_free(&pg);
    hid_t spg = H5Gcreate2(f, "species", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= spg < 0;
    if (spg >= 0) {
        hsize_t k1 = (hsize_t)ns, k2[2] = {k1, k1};
        bad |= put(spg, "sizes", H5T_NATIVE_DOUBLE, 1, &k1, sizes, size_unit,
                   "diameter of each species (in m from lengths with the physical inputs, "
                   "else the ratios given)");
        bad |= put(spg, "fractions", H5T_NATIVE_DOUBLE, 1, &k1, fracs, "1",
                   "mean volume fraction of each species (the mixed start)");
        bad |= put(spg, "kappa", H5T_NATIVE_DOUBLE, 2, k2, gs_msim_kappa(m), "1",
                   "pairwise percolation strengths kappa_ij (docs/model.md s.13)");
        H5Gclose(spg);
    }
    hid_t sg = H5Gcreate2(f, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= sg < 0;
    if (sg >= 0) {
        /* a snapshot row is c_1 .. c_N then dbar, n values each */
        hsize_t k = (hsize_t)sn->nsnap, d2[2] = {k, n}, row = (hsize_t)(ns + 1) * n;
        double *buf = malloc((k ? k : 1) * n * sizeof(double));
        bad |= !buf || snap_times(sg, sn);
        for (int i = 0; buf && i <= ns; i++) {
            for (hsize_t q = 0; q < k; q++)
                memcpy(buf + q * n, sn->c + q * row + (hsize_t)i * n, n * sizeof(double));
            char name[16], desc[96];
            snprintf(name, sizeof name, i < ns ? "c_%d" : "dbar", i + 1);
            if (i < ns)
                snprintf(desc, sizeof desc, "concentration of species %d per cell (volume "
                         "fraction), one row per snapshot", i + 1);
            else
                snprintf(desc, sizeof desc, "mean diameter sum_i c_i d_i per cell, one row "
                         "per snapshot");
            bad |= put(sg, name, H5T_NATIVE_DOUBLE, 2, d2, buf, i < ns ? "1" : size_unit, desc);
        }
        free(buf);
        H5Gclose(sg);
    }
    return h5mem_commit(f, dir, "fields.h5", bad);
}

int write_fields_h5_drum(const char *dir, const gs_drum *d, const gs_params *p,
                         const char *shape_text, const snapshots *sn, const char *extra_json)
{
    int bad = 0;
    hsize_t n = gs_drum_ncells(d);
    hid_t f = fields_begin(p,
                           "granseg run --shape: small-particle concentration c on the cells "
                           "of the drum-frame grid (docs/formats.md); lengths in units of the "
                           "circumradius R0, X, Y in the frame of the drum at t = 0 (origin "
                           "on the axis); at angle t the lab point is x = X cos t + Y sin t, "
                           "z = -X sin t + Y cos t (clockwise turn), the free surface z = 0",
                           "drum", extra_json, &bad);
    if (f < 0) return -1;
    double h = gs_drum_spacing(d), area = gs_drum_area_total(d);
    bad |= h5_attr_write_str(f, "shape", shape_text);
    hid_t g = H5Gcreate2(f, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= g < 0;
    if (g >= 0) {
        bad |= h5_attr_write(g, "spacing", H5T_NATIVE_DOUBLE, &h);
        bad |= h5_attr_write(g, "drum_area", H5T_NATIVE_DOUBLE, &area);
        bad |= put(g, "x", H5T_NATIVE_DOUBLE, 1, &n, gs_drum_xc(d), "R0",
                   "cell centroid X in the drum frame at t = 0 (the cells are squares of "
                   "side /grid@spacing clipped to the wall)");
        bad |= put(g, "z", H5T_NATIVE_DOUBLE, 1, &n, gs_drum_yc(d), "R0",
                   "cell centroid Y in the drum frame at t = 0");
        bad |= put(g, "area", H5T_NATIVE_DOUBLE, 1, &n, gs_drum_area(d), "R0^2",
                   "cell area (the areas sum to the drum's area: the half above the chord "
                   "holds the point reflection of the material below it)");
        /* the wall in the drum frame: the lab outline turned back by t */
        double vx[GS_DRUM_MAXV], vz[GS_DRUM_MAXV], t = gs_drum_time(d), ct = cos(t), st = sin(t);
        int nv = gs_drum_outline(d, vx, vz, GS_DRUM_MAXV);
        for (int q = 0; q < nv; q++) {
            double X = vx[q] * ct - vz[q] * st, Y = vx[q] * st + vz[q] * ct;
            vx[q] = X;
            vz[q] = Y;
        }
        hsize_t hv = (hsize_t)nv;
        bad |= put(g, "wall_x", H5T_NATIVE_DOUBLE, 1, &hv, vx, "R0",
                   "wall vertex X (drum frame at t = 0, counter-clockwise)");
        bad |= put(g, "wall_z", H5T_NATIVE_DOUBLE, 1, &hv, vz, "R0", "wall vertex Y");
        H5Gclose(g);
    }
    hid_t sg = H5Gcreate2(f, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= sg < 0;
    if (sg >= 0) {
        hsize_t k = (hsize_t)sn->nsnap, d2[2] = {k, n};
        double *ang = malloc((k ? k : 1) * sizeof(double));
        bad |= !ang || snap_times(sg, sn);
        for (hsize_t q = 0; ang && q < k; q++) ang[q] = fmod(sn->rotation[q] * TWO_PI, TWO_PI);
        if (ang) bad |= put(sg, "angle", H5T_NATIVE_DOUBLE, 1, &k, ang, "rad",
                            "the drum's clockwise angle from t = 0 (t mod 2 pi): rotate "
                            "/grid by it for the lab picture");
        free(ang);
        bad |= put(sg, "c", H5T_NATIVE_DOUBLE, 2, d2, sn->c, "1",
                   "small-particle concentration per cell (volume fraction), one row "
                   "per snapshot");
        H5Gclose(sg);
    }
    return h5mem_commit(f, dir, "fields.h5", bad);
}

/* ---- fields.xmf ---- */

static void xmf_item(FILE *fp, const char *ind, const char *dims, const char *type,
                     int prec, const char *path)
{
    fprintf(fp, "%s<DataItem Dimensions=\"%s\" NumberType=\"%s\" Precision=\"%d\" "
                "Format=\"HDF\">fields.h5:%s</DataItem>\n", ind, dims, type, prec, path);
}

int write_fields_xmf(const char *dir, const gs_sim *s, const snapshots *sn, size_t nvert,
                     size_t ntopo)
{
    atomic_file af;
    if (afile_open(&af, dir, "fields.xmf") != 0) return -1;
    FILE *fp = af.fp;
    size_t n = gs_sim_ncells(s);
    char dn[32], dv[32], dt[32], dc[64];
    snprintf(dn, sizeof dn, "%zu", n);
    snprintf(dv, sizeof dv, "%zu", nvert);
    snprintf(dt, sizeof dt, "%zu", ntopo);
    snprintf(dc, sizeof dc, "%d %zu", sn->nsnap, n);
    fprintf(fp, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                "<!-- granseg %s: the cells of fields.h5 as polygons (x, z in units of R0),\n"
                "     c per cell, one grid per snapshot, time in rotations (docs/formats.md) -->\n"
                "<Xdmf Version=\"2.0\">\n <Domain>\n"
                "  <Grid Name=\"granseg\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
            gs_version());
    for (int k = 0; k < sn->nsnap; k++) {
        fprintf(fp, "   <Grid Name=\"rotation %.10g\" GridType=\"Uniform\">\n"
                    "    <Time Value=\"%.10g\"/>\n"
                    "    <Topology TopologyType=\"Mixed\" NumberOfElements=\"%zu\">\n",
                sn->rotation[k], sn->rotation[k], n);
        xmf_item(fp, "     ", dt, "Int", 4, "/grid/polygon/topology");
        fprintf(fp, "    </Topology>\n    <Geometry GeometryType=\"X_Y\">\n");
        xmf_item(fp, "     ", dv, "Float", 8, "/grid/polygon/x");
        xmf_item(fp, "     ", dv, "Float", 8, "/grid/polygon/z");
        fprintf(fp, "    </Geometry>\n"
                    "    <Attribute Name=\"c\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
                    "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"1 %zu\" Type=\"HyperSlab\">\n"
                    "      <DataItem Dimensions=\"3 2\" Format=\"XML\">%d 0 1 1 1 %zu</DataItem>\n",
                n, k, n);
        xmf_item(fp, "      ", dc, "Float", 8, "/snapshots/c");
        fprintf(fp, "     </DataItem>\n    </Attribute>\n"
                    "    <Attribute Name=\"area\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
        xmf_item(fp, "     ", dn, "Float", 8, "/grid/area");
        fprintf(fp, "    </Attribute>\n"
                    "    <Attribute Name=\"layer\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
        xmf_item(fp, "     ", dn, "UChar", 1, "/grid/layer");
        fprintf(fp, "    </Attribute>\n"
                    "    <Attribute Name=\"band\" AttributeType=\"Scalar\" Center=\"Cell\">\n");
        xmf_item(fp, "     ", dn, "Int", 4, "/grid/band");
        fprintf(fp, "    </Attribute>\n   </Grid>\n");
    }
    fprintf(fp, "  </Grid>\n </Domain>\n</Xdmf>\n");
    return afile_commit(&af);
}

int write_run_json(const char *dir, const char *json)
{
    atomic_file af;
    if (afile_open(&af, dir, "run.json") != 0) return -1;
    fputs(json, af.fp);
    fputc('\n', af.fp);
    return afile_commit(&af);
}

int row_add(rowbuf *rb, const gs_diag *d, double omega, double id_err)
{
    if (rb->n == rb->cap) {
        int cap = rb->cap ? 2 * rb->cap : 256;
        double *v = realloc(rb->v, (size_t)cap * (size_t)rb->len * sizeof(double));
        if (!v) return -1;
        rb->v = v;
        rb->cap = cap;
    }
    id_row(d, omega, id_err, rb->layout, rb->v + (size_t)rb->n++ * (size_t)rb->len);
    return 0;
}

int write_id_csv(const char *dir, const rowbuf *rb)
{
    atomic_file af;
    if (afile_open(&af, dir, "id.csv") != 0) return -1;
    id_csv_header(af.fp, rb->layout);
    for (int k = 0; k < rb->n; k++)
        id_csv_row(af.fp, rb->v + (size_t)k * (size_t)rb->len, rb->layout);
    return afile_commit(&af);
}

/* The error estimate of the final Id (docs/method.md s.11). */
static cJSON *idest_json(const gs_idest *ie)
{
    cJSON *e = cJSON_CreateObject();
    cli_json_add_number(e, "Id_err", ie->err);
    cJSON_AddStringToObject(e, "method", "grid convergence index 3 |Id - Id_half| (order 1, "
                                         "safety factor 3) from companion runs at 1/2 and 1/4 "
                                         "of the resolution, at least 3 min(|Es|, |Et|) where "
                                         "the space error Es (from a companion at half the "
                                         "spatial resolution) and the time error Et have "
                                         "opposite signs (docs/method.md s.11)");
    cli_json_add_number(e, "Id_half", ie->id_half);
    cli_json_add_number(e, "Id_quarter", ie->id_quarter);
    cli_json_add_number(e, "Id_space_half", ie->id_space_half);
    if (ie->order == ie->order) cli_json_add_number(e, "observed_order", ie->order);
    cli_json_add_number(e, "Id_extrapolated", ie->extrapolated);
    return e;
}

char *run_json(const run_opts *o, const gs_sim *s, const gs_diag *d, const gs_idest *ie,
               const gs_steady_info *si, const gs_relax *rx, double tb, double ts, double to,
               int complete, const char *error)
{
    const gs_params *p = gs_sim_params(s);
    gs_stats st;
    gs_sim_stats(s, &st);
    cJSON *j = cJSON_CreateObject(), *q = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "granseg_version", gs_version());
    cJSON_AddStringToObject(j, "command", si ? "steady" : "run");
    cJSON_AddBoolToObject(j, "complete", complete);
    cli_json_add_number(j, "steps_done", (double)gs_sim_steps(s));
    if (error) cJSON_AddStringToObject(j, "error", error);
    params_to_json(p, q);
    cli_json_add_number(q, "LambdaPe", p->lambda * p->pe);
    if (!si) {
        cli_json_add_number(q, "rotations", o->rotations);
        cli_json_add_number(q, "output_every", o->output_every);
        cli_json_add_number(q, "checkpoint_every", o->checkpoint_every);
    }
    cJSON_AddItemToObject(j, "parameters", q);
    if (si) {
        cJSON *y = cJSON_CreateObject();
        cJSON_AddStringToObject(y, "method", si->fallback ? "time stepping, then Newton"
                                                          : "Newton");
        cli_json_add_number(y, "factorisations", si->factorisations);
        cli_json_add_number(y, "iterations", si->iterations);
        cli_json_add_number(y, "continuation_stages", si->stages);
        cli_json_add_number(y, "unknowns", (double)si->unknowns);
        cli_json_add_number(y, "jacobian_nnz", (double)si->nnz);
        cli_json_add_number(y, "newton_residual", si->newton_residual);
        cli_json_add_number(y, "step_residual", si->residual);
        cli_json_add_number(y, "fallback_rotations", si->fallback_rotations);
        cli_json_add_number(y, "seconds", si->seconds);
        if (rx) {
            cJSON *x = cJSON_CreateObject();
            cli_json_add_number(x, "efold_rotations", rx->efold_rotations);
            cli_json_add_number(x, "efold_lo", rx->efold_lo);
            cli_json_add_number(x, "efold_hi", rx->efold_hi);
            cJSON_AddBoolToObject(x, "ill_conditioned", rx->ill_conditioned);
            cli_json_add_number(x, "per_rotation", rx->per_rotation);
            cli_json_add_number(x, "mu_re", rx->mu_re);
            cli_json_add_number(x, "mu_im", rx->mu_im);
            cli_json_add_number(x, "ritz_residual", rx->ritz_residual);
            cJSON_AddItemToObject(y, "slowest_mode", x);
        }
        cJSON_AddItemToObject(j, "steady", y);
    }
    cJSON *res = cJSON_CreateObject();
    cJSON_AddBoolToObject(res, "automatic", o->res_given != RES_ALL);
    cJSON_AddStringToObject(res, "why", o->res_why);
    cli_json_add_number(res, "refine", o->refine);
    cJSON_AddItemToObject(j, "resolution", res);
    if (o->physical) cJSON_AddItemToObject(j, "physical", phys_json(&o->ph, &o->d));
    cJSON *g = cJSON_CreateObject();
    cli_json_add_number(g, "ncells", (double)st.ncells);
    cli_json_add_number(g, "nlayer", (double)st.nlayer);
    cli_json_add_number(g, "matrix_nnz", (double)st.nnz);
    cli_json_add_number(g, "area_rel_err", st.area_rel_err);
    cli_json_add_number(g, "dt", st.dt);
    cJSON_AddItemToObject(j, "grid", g);
    cJSON *t = cJSON_CreateObject();
    cli_json_add_number(t, "build", tb);
    cli_json_add_number(t, "solve", ts);
    cli_json_add_number(t, "output", to);
    cJSON_AddItemToObject(j, "timings_s", t);
    if (o->nph) {
        cJSON *m = cJSON_CreateArray();
        for (int k = 0; k < o->nph; k++) {
            cJSON *e = cJSON_CreateObject();
            cli_json_add_number(e, "rotation", o->phases[k].t / TWO_PI);
            cli_json_add_number(e, "eps", o->phases[k].eps);
            cli_json_add_number(e, "lambda", o->phases[k].lambda);
            cli_json_add_number(e, "pe", o->phases[k].pe);
            cli_json_add_number(e, "rate", o->phases[k].rate);
            if (o->physical) cli_json_add_number(e, "omega", o->phases[k].rate * o->ph.omega);
            cJSON_AddItemToArray(m, e);
        }
        cJSON *mod = cJSON_CreateObject();
        cJSON_AddItemToObject(mod, "phases", m);
        cli_json_add_number(mod, "period_rotations", o->sched_period / TWO_PI);
        if (o->forcing) cli_json_add_number(mod, "forcing_frequency", o->forcing);
        if (o->om_amp != 0 || o->om_table) {
            cli_json_add_number(mod, "omega_amplitude", o->om_amp);
            cli_json_add_number(mod, "period_s", o->sched_period / o->ph.omega);
            cli_json_add_number(mod, "delta0_exponent", o->beta);
        }
        cJSON_AddItemToObject(j, "modulation", mod);
    }
    gs_lobes lb;
    gs_sim_lobes(s, &lb);
    cJSON *l = cJSON_CreateObject();
    cli_json_add_number(l, "dominant_mode", lb.dominant_mode);
    cli_json_add_number(l, "mode_strength", lb.strength);
    cli_json_add_number(l, "peak_mode", lb.peak_mode);
    cli_json_add_number(l, "rms", lb.rms);
    cJSON_AddItemToObject(j, "lobes", l);
    cJSON *f = cJSON_CreateObject();
    if (si) {
        cJSON_AddBoolToObject(f, "steady", 1);
    } else {
        cli_json_add_number(f, "rotation", d->t / TWO_PI);
        cli_json_add_number(f, "t", d->t);
        if (o->physical) cli_json_add_number(f, "time_s", d->t / o->ph.omega);
    }
    cli_json_add_number(f, "Id", d->id);
    if (ie) {
        cli_json_add_number(f, "Id_err", ie->err);
        cJSON_AddItemToObject(f, "error_estimate", idest_json(ie));
    }
    cli_json_add_number(f, "mass_rel_err", d->mass_rel_err);
    cli_json_add_number(f, "c_min", d->c_min);
    cli_json_add_number(f, "c_max", d->c_max);
    cJSON_AddItemToObject(j, "final", f);
    char *txt = cJSON_Print(j);
    cJSON_Delete(j);
    return txt;
}
