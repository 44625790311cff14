/*
 * plotcmd.c -- picture commands of the granseg tool:
 *
 *   granseg plot DIR [--cmap seq|div] [--streamlines] [--closeup] [--width PX]
 *       redraw the figures of a run directory from fields.h5 and id.csv
 *   granseg plot-sweep FILE.csv OUT.png|svg|pdf
 *       steady Id against Lambda Pe (columns lambda,pe,Id_steady or LambdaPe,Id)
 *   granseg movie [--lambda L --pe P --eps E --rotations R] --out FILE.gif
 *       an animated GIF of a run from the mixed state
 *
 * Maps are drawn on the cells of the saved snapshots (/snapshots/c), located
 * with a simulation rebuilt from the file's parameters (building costs about
 * 15 ms); a file whose cells do not match is drawn from /raster/c instead.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "io_csv.h"
#include "io_h5.h"
#include "plotcmd.h"
#include "run.h" /* MAX_SNAP */

double field_sample(const void *ctx, double x, double z)
{
    const field_ref *f = ctx;
    long i = gs_sim_locate(f->s, x, z);
    return i < 0 ? NAN : f->c[i];
}

static long sim_locate(const void *ctx, double x, double z)
{
    return gs_sim_locate(ctx, x, z);
}

int cells_of_sim(const gs_sim *s, plot_cells *pc)
{
    memset(pc, 0, sizeof *pc);
    size_t n = gs_sim_ncells(s), one = GS_CELL_POLYGON_MAX(PLOT_NSEG), cap = 20 * n + one;
    pc->x = malloc(cap * sizeof(double));
    pc->z = malloc(cap * sizeof(double));
    pc->off = malloc((n + 1) * sizeof(size_t));
    int bad = !pc->x || !pc->z || !pc->off;
    size_t nv = 0;
    for (size_t i = 0; i < n && !bad; i++) {
        pc->off[i] = nv;
        if (nv + one > cap) {
            cap = 2 * cap + one;
            double *a = realloc(pc->x, cap * sizeof(double)), *b = a ? realloc(pc->z, cap * sizeof(double)) : NULL;
            if (a) pc->x = a;
            if (b) pc->z = b;
            if (!a || !b) { bad = 1; break; }
        }
        size_t k = 0;
        bad = gs_sim_cell_polygon(s, i, PLOT_NSEG, pc->x + nv, pc->z + nv, one, &k) != GS_OK;
        nv += k;
    }
    if (bad) {
        cells_free(pc);
        return -1;
    }
    pc->off[n] = nv;
    pc->n = n;
    pc->locate = sim_locate;
    pc->lctx = s;
    return 0;
}

void cells_free(plot_cells *pc)
{
    if (!pc) return;
    free(pc->x);
    free(pc->z);
    free(pc->off);
    memset(pc, 0, sizeof *pc);
}

void map_on_cells(plot_map *m, const plot_cells *pc, const double *c, int smooth)
{
    m->cells = pc;
    m->c = c;
    m->smooth = smooth;
}

int field_profile(const field_ref *f, int n, double *z, double *c)
{
    /* probe z_i = -(i + 0.5)/n; each run of probes in one cell becomes one
     * point, at the middle of the run, with the cell's value */
    int m = 0;
    long prev = -2;
    int first = 0;
    for (int i = 0; i <= n; i++) {
        long cell = i < n ? gs_sim_locate(f->s, 0, -(i + 0.5) / n) : -3;
        if (cell == prev) continue;
        if (i > 0 && prev >= 0) {
            z[m] = -0.5 * ((first + 0.5) + (i - 0.5)) / n;
            c[m++] = f->c[prev];
        }
        prev = cell;
        first = i;
    }
    return m;
}

/* Nearest pixel of a saved raster (the fallback when cells do not match). */
typedef struct {
    const double *r;
    int nx, nz;
    double zb; /* the raster's lowest z (/raster/z, docs/formats.md) */
} raster_ref;

static double raster_sample(const void *ctx, double x, double z)
{
    const raster_ref *r = ctx;
    int q = (int)floor((x + 1) / 2 * r->nx), k = (int)floor(z / r->zb * r->nz);
    if (q < 0 || q >= r->nx || k < 0 || k >= r->nz) return NAN;
    return r->r[(size_t)k * (size_t)r->nx + (size_t)q];
}

/* ---- id.csv --------------------------------------------------------------- */

/* Append (a, b, c) to the arrays *x, *y, *z of n values (capacity *cap). */
static int push3(double **x, double **y, double **z, int n, int *cap, double a, double b,
                 double c)
{
    if (n == *cap) {
        int nc = *cap ? 2 * *cap : 256;
        double *p = realloc(*x, (size_t)nc * sizeof(double));
        if (p) *x = p;
        double *q = p ? realloc(*y, (size_t)nc * sizeof(double)) : NULL;
        if (q) *y = q;
        double *r = q && z ? realloc(*z, (size_t)nc * sizeof(double)) : NULL;
        if (r) *z = r;
        if (!p || !q || (z && !r)) return -1;
        *cap = nc;
    }
    (*x)[n] = a;
    (*y)[n] = b;
    if (z) (*z)[n] = c;
    return 0;
}

int id_read(const char *path, id_series *s)
{
    memset(s, 0, sizeof *s);
    csv_file f;
    if (csv_open(&f, path) != 0) return -1;
    const char *hint = " (an id.csv has the columns rotation, t, Id)";
    int cr = csv_need_col(&f, "rotation", hint), ct = cr < 0 ? -1 : csv_need_col(&f, "t", hint);
    int ci = ct < 0 ? -1 : csv_need_col(&f, "Id", hint), cap = 0;
    int rc = ci < 0 ? -1 : 0;
    while (rc == 0 && (rc = csv_next(&f)) == 1) {
        double v[3];
        rc = csv_need_real(&f, cr, &v[0]) || csv_need_real(&f, ct, &v[1]) ||
             csv_need_real(&f, ci, &v[2]) ? -1 : 0;
        if (rc == 0 && push3(&s->rot, &s->t, &s->id, s->n++, &cap, v[0], v[1], v[2]) != 0) {
            cli_msg("%s: out of memory", path);
            rc = -1;
        }
    }
    csv_close(&f);
    if (rc == 0 && s->n == 0) {
        cli_msg("%s: no data rows", path);
        rc = -1;
    }
    if (rc) id_free(s);
    return rc;
}

void id_free(id_series *s)
{
    free(s->rot);
    free(s->t);
    free(s->id);
    memset(s, 0, sizeof *s);
}

/* ---- fields.h5 ------------------------------------------------------------ */

typedef struct {
    gs_params p;
    int nsnap;
    size_t ncells;
    double *rot, *c;    /* nsnap; nsnap x ncells */
    double *raster;     /* nsnap x rz x rx, or NULL */
    int rx, rz;
    double rzb;         /* its lowest z: -1, or below -1 above half full */
} fields;

static int fields_params(hid_t f, gs_params *p, const char *path)
{
    char msg[160];
    gs_params_default(p); /* older files have no fill: half full */
    if (params_from_h5(f, p, msg, sizeof msg) != 0 || gs_params_check(p, msg, sizeof msg) != GS_OK) {
        cli_msg("%s: %s", path, msg);
        return -1;
    }
    p->threads = 1;
    return 0;
}

static void fields_free(fields *F)
{
    free(F->rot);
    free(F->c);
    free(F->raster);
    memset(F, 0, sizeof *F);
}

static int fields_read(const char *path, fields *F)
{
    memset(F, 0, sizeof *F);
    hid_t f = h5_open_read(path);
    if (f < 0) {
        cli_msg("cannot read %s (not an HDF5 file written by granseg run?)", path);
        return -1;
    }
    int version = 1;
    if (H5Aexists(f, "format_version") > 0 &&
        (h5_attr_read(f, "format_version", H5T_NATIVE_INT, &version) != 0 || version < 1 ||
         version > FIELDS_FORMAT_VERSION)) {
        cli_msg("%s: format version %d: this granseg reads versions 1 to %d (a newer "
                "granseg wrote it?)", path, version, FIELDS_FORMAT_VERSION);
        H5Fclose(f);
        return -1;
    }
    char *solver = h5_attr_read_str(f, "solver"); /* absent: the circular solver */
    if (solver) {
        cli_msg("%s is of a %s run (solver = %s): granseg plot redraws circular runs only; "
                "the run drew its maps itself, and its fields are read by Python's granseg.load "
                "(docs/formats.md)", path, strcmp(solver, "drum") == 0 ? "non-circular drum's"
                : "N-species", solver);
        free(solver);
        H5Fclose(f);
        return -1;
    }
    if (fields_params(f, &F->p, path) != 0) {
        H5Fclose(f);
        return -1;
    }
    /* the shapes first, checked against each other and against what a run
     * writes, then the data (nothing is allocated from an unchecked shape) */
    hsize_t d1[1], d2[2], d3[3], dg[1];
    int bad = h5_dims(f, "/snapshots/rotation", 1, d1) != 0 || h5_dims(f, "/snapshots/c", 2, d2) != 0;
    if (bad) cli_msg("%s: missing /snapshots (docs/formats.md)", path);
    else if (d1[0] < 1 || d1[0] > MAX_SNAP + 1 || d2[0] != d1[0] || d2[1] < 1 ||
             (h5_dims(f, "/grid/area", 1, dg) == 0 && dg[0] != d2[1])) {
        cli_msg("%s: damaged: /snapshots/rotation has %llu values (a run saves 1 to %d), "
                "/snapshots/c is %llu x %llu (one row of ncells per snapshot, as /grid)", path,
                (unsigned long long)d1[0], MAX_SNAP + 1, (unsigned long long)d2[0],
                (unsigned long long)d2[1]);
        bad = 1;
    } else if (!h5_stored(f, "/snapshots/rotation") || !h5_stored(f, "/snapshots/c")) {
        cli_msg("%s: damaged: /snapshots/c is %llu x %llu, but the file does not hold that "
                "many values", path, (unsigned long long)d2[0], (unsigned long long)d2[1]);
        bad = 1;
    }
    if (!bad && !((F->rot = h5_read_doubles(f, "/snapshots/rotation", 1, d1)) &&
                  (F->c = h5_read_doubles(f, "/snapshots/c", 2, d2)))) {
        cli_msg("%s: /snapshots cannot be read", path);
        bad = 1;
    }
    if (!bad) {
        F->nsnap = (int)d1[0];
        F->ncells = (size_t)d2[1];
        /* the raster of `run --raster N` (N up to 4000): snapshots x N x 2N */
        if (h5_dims(f, "/raster/c", 3, d3) == 0 && d3[0] == d1[0] && d3[1] >= 1 &&
            d3[1] <= 4000 && d3[2] == 2 * d3[1])
            F->raster = h5_read_doubles(f, "/raster/c", 3, d3);
        if (F->raster) {
            F->rz = (int)d3[1];
            F->rx = (int)d3[2];
            /* the rows' depth from /raster/z (pixel centres zb (r + 1/2)/N);
             * files without it, or with a z out of the drum's range, are
             * taken as [-1, 0], the half-full raster */
            F->rzb = -1;
            hsize_t dz[1];
            double *z = NULL;
            if (h5_dims(f, "/raster/z", 1, dz) == 0 && dz[0] == d3[1] &&
                (z = h5_read_doubles(f, "/raster/z", 1, dz))) {
                double zb = z[dz[0] - 1] * (double)dz[0] / ((double)dz[0] - 0.5);
                if (zb >= -2 && zb <= -1 + 1e-12) F->rzb = fmin(zb, -1);
            }
            free(z);
        }
    }
    H5Fclose(f);
    if (bad) {
        fields_free(F);
        return -1;
    }
    return 0;
}

/*
 * Whether the grid of *p can have ncells cells.  Over the parameter range
 * (fill 0.05 to 0.95, every eps and resolution tried) a grid has at least
 * 0.107 cells x bed cells per rotation (steps_per_rotation x
 * bed_cells_per_step) and 0.41 cells x columns; half those is the bound.  A
 * file with fewer cells was not written with these parameters, and its grid,
 * whose cost grows as the square of the steps, is not built.
 */
static int grid_can_have(const gs_params *p, size_t ncells)
{
    double n = (double)ncells;
    return n >= 0.05 * p->cells * (double)p->steps_per_rotation * p->bed_cells_per_step &&
           n >= 0.2 * p->cells * (double)p->columns;
}

int plot_fields_check(const char *path, size_t *ncells, int *rebuild)
{
    fields F;
    if (fields_read(path, &F) != 0) return -1;
    *ncells = F.ncells;
    *rebuild = grid_can_have(&F.p, F.ncells);
    fields_free(&F);
    return 0;
}

/* ---- the figures of one run ----------------------------------------------- */

void plot_opts_default(plot_opts *o)
{
    o->cmap = CMAP_SEQ;
    o->streamlines = o->closeup = o->quiet = o->smooth = 0;
    o->width = 0;
}

typedef struct {
    const fields *F;
    const gs_sim *s;  /* geometry for the cells, NULL: use the raster */
    plot_cells pc;    /* the cells of s */
    int smooth;
    field_ref fr;
    raster_ref rr;
} snap_view;

/* Point the sampler at snapshot k. */
static void view_snap(snap_view *v, int k, plot_map *m)
{
    plot_map_init(m);
    m->lambda = v->F->p.lambda;
    m->pe = v->F->p.pe;
    m->eps = v->F->p.eps;
    m->fill = v->F->p.fill;
    m->rotation = round(v->F->rot[k] * 1e6) / 1e6;
    if (v->s) {
        v->fr.s = v->s;
        v->fr.c = v->F->c + (size_t)k * v->F->ncells;
        m->sample = field_sample;
        m->ctx = &v->fr;
        if (v->pc.n) map_on_cells(m, &v->pc, v->fr.c, v->smooth);
    } else {
        v->rr.r = v->F->raster + (size_t)k * (size_t)v->F->rx * (size_t)v->F->rz;
        v->rr.nx = v->F->rx;
        v->rr.nz = v->F->rz;
        v->rr.zb = v->F->rzb;
        m->sample = raster_sample;
        m->ctx = &v->rr;
    }
}

static void closeup_window(plot_map *m)
{
    m->x0 = -1.02;
    m->x1 = 1.02;
    m->z0 = -3 * m->eps;
    m->z1 = 0.02;
    m->streamlines = 1;
}

static int run_maps(const char *dir, snap_view *v, const plot_opts *o)
{
    char path[4200];
    plot_map m;
    view_snap(v, 0, &m);
    double w = PLOT_COL1, h = plot_map_height(&m, w);
    plot_page pdf;
    snprintf(path, sizeof path, "%s/maps.pdf", dir);
    if (page_open_pt(&pdf, path, w, h, 0) != 0) return -1;
    int rc = 0;
    for (int k = 0; k < v->F->nsnap && rc == 0; k++) {
        view_snap(v, k, &m);
        m.cmap = o->cmap;
        m.streamlines = o->streamlines;
        if (m.rotation < 0) snprintf(path, sizeof path, "%s/map-steady.png", dir);
        else snprintf(path, sizeof path, "%s/map-r%g.png", dir, m.rotation);
        rc = plot_map_file(path, &m, w, o->width);
        if (k) page_next(&pdf);
        plot_map_draw(pdf.cr, &m, 0, 0, w, h);
        if (rc == 0 && o->closeup) {
            closeup_window(&m);
            if (m.rotation < 0) snprintf(path, sizeof path, "%s/closeup-steady.png", dir);
            else snprintf(path, sizeof path, "%s/closeup-r%g.png", dir, m.rotation);
            rc = plot_map_file(path, &m, PLOT_COL2, o->width);
        }
    }
    if (page_close(&pdf) != 0) rc = -1;
    return rc;
}

/* Id against rotations, eps t and t / Pe, side by side. */
static int run_id_plot(const char *dir, const gs_params *p, const id_series *s, double png_px)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/id.png", dir);
    double *x = malloc(2 * (size_t)s->n * sizeof(double));
    if (!x) return -1;
    for (int i = 0; i < s->n; i++) {
        x[i] = p->eps * s->t[i];
        x[s->n + i] = s->t[i] / p->pe;
    }
    plot_page pg;
    double pw = PLOT_COL2 / 3, ph = 0.8 * pw;
    if (page_open_pt(&pg, path, PLOT_COL2, ph, png_px) != 0) { free(x); return -1; }
    char title[128];
    snprintf(title, sizeof title, "\u039b = %g, Pe = %g, \u03b5 = %g", p->lambda, p->pe, p->eps);
    const double *xs[3] = {s->rot, x, x + s->n};
    const char *xl[3] = {"t (rotations)", "\u03b5t", "t/Pe"};
    for (int k = 0; k < 3; k++) {
        plot_series se = {xs[k], s->id, s->n, {0.1, 0.2, 0.6}, 0, 0, NULL};
        plot_chart c;
        plot_chart_init(&c);
        c.title = k == 1 ? title : NULL;
        c.xlabel = xl[k];
        c.ylabel = "Id";
        c.s = &se;
        c.ns = 1;
        c.ymin = 0;
        c.ymax = s->id[s->n - 1] > 0.5 ? 1 : (s->id[s->n - 1] > 0.1 ? 0.5 : 0.1);
        plot_chart_draw(pg.cr, &c, pw * k, 0, pw, ph);
    }
    free(x);
    return page_close(&pg);
}

/* A colour for curve k of n, dark to light along the sequential map. */
static void ramp(int k, int n, double rgb[3])
{
    cmap_rgb(CMAP_SEQ, n > 1 ? 0.8 * k / (n - 1) : 0, rgb);
}

/* c along x = 0, from the free surface to the drum's lowest point, for
 * every snapshot, with the layer bottom z = -delta(0) (-eps half full). */
static int run_profile_plot(const char *dir, snap_view *v, double png_px)
{
    enum { NZ = 400 };
    int ns = v->F->nsnap;
    double dc, L, area, eps = v->F->p.eps, fill = v->F->p.fill;
    gs_fill_chord(fill, &dc, &L, &area);
    double zlo = dc - 1, delta = gs_flow_layer_depth(eps, fill, 0);
    double *buf = malloc((size_t)(ns + 1) * NZ * sizeof(double));
    plot_series *se = calloc((size_t)ns, sizeof *se);
    char (*lab)[48] = calloc((size_t)ns, sizeof *lab);
    int rc = -1;
    if (buf && se && lab) {
        for (int k = 0; k < ns; k++) {
            plot_map m;
            view_snap(v, k, &m);
            for (int i = 0; i < NZ; i++) {
                buf[i] = zlo * (i + 0.5) / NZ;
                buf[(size_t)(k + 1) * NZ + (size_t)i] = m.sample(m.ctx, 0, buf[i]);
            }
            if (m.rotation < 0) snprintf(lab[k], sizeof lab[k], "steady state");
            else snprintf(lab[k], sizeof lab[k], "t = %g rot.", m.rotation);
            se[k] = (plot_series){buf + (size_t)(k + 1) * NZ, buf, NZ, {0, 0, 0}, 0, 0, lab[k]};
            ramp(k, ns, se[k].rgb);
        }
        plot_mark mk = {-delta, 0, {0, 0, 0}};
        plot_chart c;
        plot_chart_init(&c);
        c.title = fill == 0.5 ? "radial slice x = 0 (dashed: layer bottom z = -\u03b5)"
                              : "slice x = 0 (dashed: layer bottom z = -\u03b4\u2080)";
        c.xlabel = "c (small particles)";
        c.ylabel = "z/R\u2080";
        c.xmin = 0; c.xmax = 1; c.ymin = zlo; c.ymax = 0;
        c.s = se; c.ns = ns; c.marks = &mk; c.nmarks = 1; c.legend = 3;
        char path[4200];
        snprintf(path, sizeof path, "%s/profile.png", dir);
        plot_page pg;
        double w = PLOT_COL1;
        if (page_open_pt(&pg, path, w, w, png_px) == 0) {
            plot_chart_draw(pg.cr, &c, 0, 0, w, w);
            rc = page_close(&pg);
        }
    }
    free(buf);
    free(se);
    free(lab);
    return rc;
}

int plot_run_dir(const char *dir, const plot_opts *o)
{
    char path[4200];
    fields F;
    id_series ids;
    snprintf(path, sizeof path, "%s/fields.h5", dir);
    if (fields_read(path, &F) != 0) return -1;
    snprintf(path, sizeof path, "%s/id.csv", dir);
    if (id_read(path, &ids) != 0) { fields_free(&F); return -1; }
    gs_sim *s = NULL;
    if (grid_can_have(&F.p, F.ncells) && gs_sim_new(&F.p, &s) == GS_OK && gs_sim_ncells(s) != F.ncells) {
        gs_sim_free(s);
        s = NULL;
    }
    int rc = 0;
    if (!s && !F.raster) {
        cli_msg("%s/fields.h5: cells do not match this granseg and no /raster", dir);
        rc = -1;
    }
    snap_view v = {&F, s, {0}, o->smooth, {0}, {0}};
    if (s && cells_of_sim(s, &v.pc) != 0) {
        cli_msg("%s/fields.h5: out of memory for the cell polygons", dir);
        rc = -1;
    }
    if (rc == 0) rc = run_maps(dir, &v, o);
    /* a steady state (`granseg steady`: its one row at rotation -1) has no
     * history to draw */
    if (rc == 0 && !(ids.n == 1 && ids.rot[0] < 0)) rc = run_id_plot(dir, &F.p, &ids, o->width);
    if (rc == 0) rc = run_profile_plot(dir, &v, o->width);
    cells_free(&v.pc);
    gs_sim_free(s);
    id_free(&ids);
    fields_free(&F);
    return rc;
}

/* ---- commands ------------------------------------------------------------- */

void plot_usage(FILE *fp)
{
    fputs("usage: granseg plot DIR [--cmap seq|div] [--streamlines] [--closeup] [--smooth]\n"
          "                    [--width PX] [--quiet]\n"
          "\n"
          "Redraws the figures of a run directory from DIR/fields.h5 and DIR/id.csv:\n"
          "map-r<R>.png per snapshot, maps.pdf (a page per snapshot), id.png and\n"
          "profile.png (docs/formats.md), a journal column (85 mm) wide with 7-9 pt\n"
          "text; the maps drawn from the exact cell polygons.\n"
          "  --cmap seq|div   sequential colour map, or diverging about the mean  [seq]\n"
          "  --streamlines    streamlines of the mean flow on the maps\n"
          "  --closeup        also closeup-r<R>.png: the flowing layer enlarged\n"
          "  --smooth         shade smoothly between the cells instead of each cell flat\n"
          "  --width PX       PNG width in pixels, 200 to 8000, for screens  [300 dpi]\n"
          "  --quiet          print nothing on success\n", fp);
}

void plot_sweep_usage(FILE *fp)
{
    fputs("usage: granseg plot-sweep FILE.csv OUT.png|svg|pdf\n"
          "\n"
          "Steady Id against Lambda Pe on log-log axes, with a (Lambda Pe)^2 line, from\n"
          "a sweep's summary.csv (columns lambda,pe,Id_steady) or any CSV with the\n"
          "columns LambdaPe,Id.  Rows without Id (failed cases) are left out.\n", fp);
}

void movie_usage(FILE *fp)
{
    fputs("usage: granseg movie [--lambda L] [--pe P] [--eps E] [--mean C] [--fill F]\n"
          "                     [--rotations R]\n"
          "                     [--frames-per-rotation N] [--cmap seq|div] [--quiet]\n"
          "                     [--shape SHAPE [--grid N]] --out FILE.gif\n"
          "\n"
          "An animated GIF of a run from the mixed state, a frame every 1/N rotation.\n"
          "Defaults: Lambda 1.5, Pe 30, eps 0.1, mean 0.5, 1.5 rotations, N = 40.\n"
          "Defaults: fill 0.5.  --shape square|rectangle:A|polygon:N|ellipse:B|file:PATH:\n"
          "a non-circular drum (granseg run --shape), at --grid cells across the\n"
          "circumradius [100];\n"
          "each frame is the run's map, the drum's outline at the frame's angle (the\n"
          "diverging colour map unless --cmap is given).\n", fp);
}


static int plot_flag(int argc, char **argv, int *i, plot_opts *o)
{
    const char *v;
    if ((v = cli_opt_value(argc, argv, i, "--cmap"))) {
        if (cli_missing(v)) return -1;
        int m = cmap_parse(v);
        if (m < 0) { cli_msg("--cmap: '%s' is not a colour map (seq, div)", v); return -1; }
        o->cmap = (plot_cmap)m;
    } else if ((v = cli_opt_value(argc, argv, i, "--width"))) {
        if (cli_real("--width", v, &o->width) != 0) return -1;
        if (!(o->width >= 200 && o->width <= 8000)) {
            cli_msg("--width = %g is out of range: accepted 200 to 8000 pixels", o->width);
            return -1;
        }
    } else if (strcmp(argv[*i], "--streamlines") == 0) o->streamlines = 1;
    else if (strcmp(argv[*i], "--closeup") == 0) o->closeup = 1;
    else if (strcmp(argv[*i], "--smooth") == 0) o->smooth = 1;
    else if (strcmp(argv[*i], "--quiet") == 0) o->quiet = 1;
    else {
        cli_msg("unknown option '%s' (see granseg %s --help)", argv[*i], argv[1]);
        return -1;
    }
    return 0;
}

int cmd_plot(int argc, char **argv)
{
    plot_opts o;
    plot_opts_default(&o);
    const char *dir = NULL;
    for (int i = 2; i < argc; i++) {
        if (strncmp(argv[i], "--", 2) != 0 && !dir) dir = argv[i];
        else if (plot_flag(argc, argv, &i, &o) != 0) return EXIT_USAGE;
    }
    if (!dir) {
        cli_msg("plot needs a run directory (granseg plot DIR)");
        return EXIT_USAGE;
    }
    double t0 = cli_now();
    if (plot_run_dir(dir, &o) != 0) return EXIT_RUNTIME;
    if (!o.quiet)
        printf("granseg: drew %s/{map-r*.png,maps.pdf,id.png,profile.png} in %.2f s\n",
               dir, cli_now() - t0);
    return 0;
}

static int by_x(const void *a, const void *b)
{
    const double *x = a, *y = b;
    return (x[0] > y[0]) - (x[0] < y[0]);
}

int sweep_plot(const double *lp, const double *id, const double *pe, int n,
               const char *path, const char *title, double png_px)
{
    enum { MAXG = 8 };
    /* one series per Pe (up to MAXG distinct values, else one for all),
     * points joined in order of Lambda Pe, a colour and a legend entry each */
    double pev[MAXG];
    int ng = 0;
    for (int i = 0; pe && i < n && ng <= MAXG; i++) {
        int k = 0;
        while (k < ng && pev[k] != pe[i]) k++;
        if (k == ng) {
            if (ng == MAXG) { ng = MAXG + 1; break; }
            pev[ng++] = pe[i];
        }
    }
    if (ng > MAXG || ng == 0) ng = 1, pe = NULL;
    qsort(pev, (size_t)(pe ? ng : 0), sizeof *pev, by_x);
    double *xy = malloc(2 * (size_t)(n > 0 ? n : 1) * sizeof(double));
    if (!xy) return -1;
    plot_series se[MAXG + 1];
    char lab[MAXG][32];
    static const double pal[MAXG][3] = {{0.00, 0.45, 0.70}, {0.90, 0.60, 0.00}, {0.00, 0.62, 0.45},
                                        {0.80, 0.40, 0.00}, {0.35, 0.70, 0.90}, {0.80, 0.47, 0.65},
                                        {0.20, 0.20, 0.20}, {0.94, 0.89, 0.26}};
    int m = 0;
    for (int gi = 0; gi < ng; gi++) {
        double *p = xy + 2 * (size_t)m;
        int cnt = 0;
        for (int i = 0; i < n; i++)
            if (!pe || pe[i] == pev[gi]) {
                p[2 * cnt] = lp[i];
                p[2 * cnt + 1] = id[i];
                cnt++;
            }
        qsort(p, (size_t)cnt, 2 * sizeof *p, by_x);
        /* x and y as separate arrays for the series: split in place */
        double *tmp = malloc(2 * (size_t)(cnt > 0 ? cnt : 1) * sizeof *tmp);
        if (!tmp) { free(xy); return -1; }
        for (int i = 0; i < cnt; i++) {
            tmp[i] = p[2 * i];
            tmp[cnt + i] = p[2 * i + 1];
        }
        memcpy(p, tmp, 2 * (size_t)cnt * sizeof *p);
        free(tmp);
        if (pe) snprintf(lab[gi], sizeof lab[gi], "Pe = %g", pev[gi]);
        se[gi] = (plot_series){p, p + cnt, cnt, {pal[gi][0], pal[gi][1], pal[gi][2]}, 0, pe ? 2 : 1,
                               pe ? lab[gi] : "steady Id"};
        m += cnt;
    }
    /* the slope-2 line through the point of smallest Lambda Pe */
    int k0 = 0;
    for (int i = 1; i < n; i++) if (lp[i] < lp[k0]) k0 = i;
    double lx[2] = {1e-2, 1e3}, ly[2];
    for (int j = 0; j < 2; j++) ly[j] = id[k0] * (lx[j] / lp[k0]) * (lx[j] / lp[k0]);
    se[ng] = (plot_series){lx, ly, 2, {0.5, 0.5, 0.5}, 1, 0, "\u221d (\u039bPe)\u00b2"};
    plot_chart c;
    plot_chart_init(&c);
    c.title = title;
    c.xlabel = "\u039bPe";
    c.ylabel = "Id";
    c.logx = c.logy = 1;
    c.s = se;
    c.ns = ng + 1;
    c.legend = 3; /* bottom right: below the curves' plateau, right of their rise */
    double xl = INFINITY, xh = -INFINITY, yl = INFINITY;
    for (int i = 0; i < n; i++) {
        xl = lp[i] < xl ? lp[i] : xl;
        xh = lp[i] > xh ? lp[i] : xh;
        if (id[i] > 0) yl = id[i] < yl ? id[i] : yl;
    }
    c.xmin = 0.5 * xl;
    c.xmax = 2 * xh;
    c.ymin = 0.5 * yl;
    c.ymax = 2;
    plot_page pg;
    double w = PLOT_COL1, h = 0.85 * w;
    int rc = page_open_pt(&pg, path, w, h, png_px);
    if (rc == 0) {
        plot_chart_draw(pg.cr, &c, 0, 0, w, h);
        rc = page_close(&pg);
    }
    free(xy);
    return rc;
}

/* summary.csv: lambda,pe,...,Id_steady (the sweep) or LambdaPe,Id; rows with
 * no Id (failed cases) or Lambda Pe <= 0 are left out. */
static int sweep_read(const char *path, double **lp, double **id, double **pe_out, int *n)
{
    *n = 0; *lp = NULL; *id = NULL; *pe_out = NULL;
    csv_file f;
    if (csv_open(&f, path) != 0) return -1;
    int cl = csv_col(&f, "lambda"), cp = csv_col(&f, "pe"), cs = csv_col(&f, "Id_steady");
    int cx = csv_col(&f, "LambdaPe"), ci = csv_col(&f, "Id");
    int pairs = cx >= 0 && (ci >= 0 || cs >= 0), full = cl >= 0 && cp >= 0 && cs >= 0;
    int cap = 0, rc = 0;
    if (!pairs && !full) {
        cli_msg("%s: needs columns lambda,pe,Id_steady or LambdaPe,Id", path);
        rc = -1;
    }
    int cy = pairs ? (ci >= 0 ? ci : cs) : cs;
    while (rc == 0 && (rc = csv_next(&f)) == 1) {
        double x = 0, y = 0, lam = 0, pe = 0;
        int got = pairs ? csv_real(&f, cx, &x) : csv_real(&f, cl, &lam);
        /* pe, when the file has it: a series per Pe */
        int gp = cp >= 0 ? csv_real(&f, cp, &pe) : 1, gy = csv_real(&f, cy, &y);
        if (pairs && gp == 0) gp = 1, pe = NAN; /* LambdaPe given: pe is optional */
        if (got < 0 || gp < 0 || gy < 0) { rc = -1; break; }
        if (!pairs) x = lam * pe;
        if (!got || !gp || !gy || !(x > 0) || !(y >= 0)) { rc = 0; continue; }
        rc = push3(lp, id, cp >= 0 ? pe_out : NULL, (*n)++, &cap, x, y, pe);
        if (rc) cli_msg("%s: out of memory", path);
    }
    csv_close(&f);
    if (rc == 0 && *n == 0) { cli_msg("%s: no data rows", path); rc = -1; }
    return rc;
}

int cmd_plot_sweep(int argc, char **argv)
{
    if (argc != 4) {
        cli_msg("usage: granseg plot-sweep FILE.csv OUT.png|svg|pdf");
        return EXIT_USAGE;
    }
    double *lp, *id, *pe;
    int n;
    if (sweep_read(argv[2], &lp, &id, &pe, &n) != 0) {
        free(lp);
        free(id);
        free(pe);
        return EXIT_USAGE;
    }
    int rc = sweep_plot(lp, id, pe, n, argv[3], "steady intensity of segregation", 0);
    free(lp);
    free(id);
    free(pe);
    return rc ? EXIT_RUNTIME : 0;
}

/* One frame: the map with title and colour bar on a white page, laid out
 * a journal column wide and scaled to the w x h pixels of the frame. */
static int movie_frame(plot_gif *g, cairo_surface_t *img, const gs_sim *s,
                       const plot_cells *pc, plot_cmap cm, int w, int h)
{
    cairo_t *cr = cairo_create(img);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_scale(cr, w / PLOT_COL1, w / PLOT_COL1);
    const gs_params *p = gs_sim_params(s);
    field_ref fr = {s, gs_sim_conc(s)};
    plot_map m;
    plot_map_init(&m);
    m.sample = field_sample;
    m.ctx = &fr;
    m.lambda = p->lambda;
    m.pe = p->pe;
    m.eps = p->eps;
    m.fill = p->fill;
    m.cmap = cm;
    m.rotation = round(gs_sim_time(s) / TWO_PI * 1000) / 1000;
    map_on_cells(&m, pc, fr.c, 0);
    plot_map_draw(cr, &m, 0, 0, PLOT_COL1, h * PLOT_COL1 / w);
    cairo_destroy(cr);
    return gif_frame(g, img);
}

int movie_write(const gs_params *p, double rotations, int frames_per_rot,
                plot_cmap cm, const char *path)
{
    gs_sim *s;
    gs_status st = gs_sim_new(p, &s);
    if (st != GS_OK) { cli_msg("cannot set up the solver: %s", gs_strerror(st)); return -1; }
    plot_map m;
    plot_map_init(&m);
    m.fill = p->fill; /* the map's height follows the fill */
    int w = 560, h = (int)ceil(plot_map_height(&m, PLOT_COL1) * w / PLOT_COL1);
    cairo_surface_t *img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    plot_cells pc;
    int have = cells_of_sim(s, &pc) == 0;
    if (!have) cli_msg("%s: out of memory for the cell polygons", path);
    plot_gif *g = have ? gif_open(path, w, h, 8, cm) : NULL;
    int rc = g ? 0 : -1;
    long nf = lround(rotations * frames_per_rot);
    for (long k = 0; k <= nf && rc == 0; k++) {
        st = gs_sim_run_to(s, TWO_PI * (double)k / frames_per_rot);
        if (st != GS_OK) { cli_msg("solver: %s", gs_strerror(st)); rc = -1; break; }
        rc = movie_frame(g, img, s, &pc, cm, w, h);
    }
    if (g && gif_close(g, rc == 0) != 0) rc = -1;
    cells_free(&pc);
    cairo_surface_destroy(img);
    gs_sim_free(s);
    return rc;
}

int cmd_movie(int argc, char **argv, movie_drum_fn drum_movie)
{
    gs_params p;
    gs_params_default(&p);
    p.lambda = 1.5; p.pe = 30; p.eps = 0.1;
    double rot = 1.5, fpr = 40;
    const char *out = NULL, *v, *shape = NULL;
    int grid = -1, cmap_given = 0; /* -1: --grid not given */
    plot_opts o;
    plot_opts_default(&o);
    for (int i = 2; i < argc; i++) {
        int rc = 0;
        if (strncmp(argv[i], "--cmap", 6) == 0) cmap_given = 1;
        if ((v = cli_opt_value(argc, argv, &i, "--shape"))) {
            shape = v;
            if (cli_missing(v)) return EXIT_USAGE;
            continue;
        }
        if ((v = cli_opt_value(argc, argv, &i, "--grid"))) {
            if (cli_int("--grid", v, &grid)) return EXIT_USAGE;
            if (grid < 0) grid = 0; /* given: out of range, in drum_movie */
            continue;
        }
        if ((v = cli_opt_value(argc, argv, &i, "--lambda"))) rc = cli_real("--lambda", v, &p.lambda);
        else if ((v = cli_opt_value(argc, argv, &i, "--pe"))) rc = cli_real("--pe", v, &p.pe);
        else if ((v = cli_opt_value(argc, argv, &i, "--eps"))) rc = cli_real("--eps", v, &p.eps);
        else if ((v = cli_opt_value(argc, argv, &i, "--mean"))) rc = cli_real("--mean", v, &p.mean);
        else if ((v = cli_opt_value(argc, argv, &i, "--fill"))) rc = cli_real("--fill", v, &p.fill);
        else if ((v = cli_opt_value(argc, argv, &i, "--rotations"))) rc = cli_real("--rotations", v, &rot);
        else if ((v = cli_opt_value(argc, argv, &i, "--frames-per-rotation"))) rc = cli_real("--frames-per-rotation", v, &fpr);
        else if ((v = cli_opt_value(argc, argv, &i, "--out"))) { out = v; rc = cli_missing(v); }
        else rc = plot_flag(argc, argv, &i, &o);
        if (rc) return EXIT_USAGE;
    }
    char msg[256];
    if (gs_params_check(&p, msg, sizeof msg) != GS_OK) { cli_msg("--%s", msg); return EXIT_USAGE; }
    if (!(rot > 0 && rot <= 100)) { cli_msg("--rotations = %g is out of range: accepted 0 < rotations <= 100", rot); return EXIT_USAGE; }
    if (!(fpr >= 1 && fpr <= 400 && fpr == floor(fpr))) { cli_msg("--frames-per-rotation = %g is out of range: accepted whole numbers 1 to 400", fpr); return EXIT_USAGE; }
    size_t n = out ? strlen(out) : 0;
    if (n < 5 || strcmp(out + n - 4, ".gif") != 0) { cli_msg("movie needs --out FILE.gif"); return EXIT_USAGE; }
    int drum = shape && strcmp(shape, "circle") != 0;
    if (grid >= 0 && !drum) { cli_msg("--grid needs a non-circular --shape (the circle's resolution is automatic)"); return EXIT_USAGE; }
    double t0 = cli_now();
    if (drum) {
        /* the run's map's colours unless --cmap asks for others */
        int rc = drum_movie(&p, shape, grid, rot, (int)fpr, cmap_given ? o.cmap : CMAP_DIV, out);
        if (rc) return rc;
    } else if (movie_write(&p, rot, (int)fpr, o.cmap, out) != 0)
        return EXIT_RUNTIME;
    if (!o.quiet) printf("granseg: wrote %s (%ld frames) in %.2f s\n", out, lround(rot * fpr) + 1, cli_now() - t0);
    return 0;
}
