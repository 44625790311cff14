/*
 * dem_dump.c -- LIGGGHTS/LAMMPS text dumps (`dump custom ... id type radius
 * x y z vx vy vz`, any column order) and their coarse-graining onto
 * granseg's streamline grid.
 *
 * A frame is
 *   ITEM: TIMESTEP / step / ITEM: NUMBER OF ATOMS / n / ITEM: BOX BOUNDS ...
 *   (3 lines) / ITEM: ATOMS <column names> / n lines.
 * Grains of type 1 are small, type 2 large.  The concentration of a cell is
 * the volume fraction of small grains among the grains whose centres lie in
 * it, c = V_s / (V_s + V_l); Id is eq. 5.1 over the occupied cells with the
 * cell areas as weights, exactly as the model computes it on its own cells.
 */
#include <dirent.h>
#include <errno.h>
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>

#include "cli.h"
#include "dem.h"


int dem_dump_open(dem_dump *d, const char *path)
{
    memset(d, 0, sizeof *d);
    snprintf(d->path, sizeof d->path, "%s", path);
    d->fp = gzopen(path, "rb"); /* gzip or plain text alike */
    if (d->fp) gzbuffer(d->fp, 1 << 18);
    if (!d->fp) {
        cli_msg("cannot read the dump %s: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

void dem_dump_close(dem_dump *d)
{
    if (d->fp) gzclose(d->fp);
    d->fp = NULL;
}

void dem_frame_free(dem_frame *f)
{
    free(f->id);
    free(f->type);
    free(f->r);
    free(f->x);
    free(f->y);
    free(f->z);
    free(f->vx);
    free(f->vy);
    free(f->vz);
    memset(f, 0, sizeof *f);
}

static int frame_alloc(dem_frame *f, long n)
{
    size_t m = (size_t)(n > 0 ? n : 1);
    long *id = realloc(f->id, m * sizeof *id);
    if (id) f->id = id;
    int *ty = realloc(f->type, m * sizeof *ty);
    if (ty) f->type = ty;
    int bad = !id || !ty;
    double **a[7] = {&f->r, &f->x, &f->y, &f->z, &f->vx, &f->vy, &f->vz};
    for (int k = 0; k < 7; k++) {
        double *p = realloc(*a[k], m * sizeof *p);
        if (p) *a[k] = p;
        else bad = 1;
    }
    return bad ? -1 : 0;
}

int dem_frame_copy(dem_frame *dst, const dem_frame *src)
{
    if (frame_alloc(dst, src->n) != 0) return -1;
    size_t m = (size_t)src->n;
    dst->step = src->step;
    dst->n = src->n;
    memcpy(dst->id, src->id, m * sizeof *dst->id);
    memcpy(dst->type, src->type, m * sizeof *dst->type);
    const double *s[7] = {src->r, src->x, src->y, src->z, src->vx, src->vy, src->vz};
    double *t[7] = {dst->r, dst->x, dst->y, dst->z, dst->vx, dst->vy, dst->vz};
    for (int k = 0; k < 7; k++) memcpy(t[k], s[k], m * sizeof(double));
    return 0;
}

static int get_line(dem_dump *d, char *buf, int len)
{
    if (!gzgets(d->fp, buf, len)) return 0;
    d->line++;
    return 1;
}

static int bad_dump(dem_dump *d, const char *what)
{
    cli_msg("%s:%ld: %s", d->path, d->line, what);
    return -1;
}

/* Columns we need, in the order of dem_frame. */
static const char *wanted[9] = {"id", "type", "radius", "x", "y", "z", "vx", "vy", "vz"};

/* The header of a frame up to and including its ATOMS line: the step, the
 * count and the columns (col[k] the index of wanted[k], nc the number of
 * columns).  1 read, 0 end of file, -1 error (message printed). */
static int read_header(dem_dump *d, long *step, long *nout, int *col, int *nc_out)
{
    char buf[4096];
    if (!get_line(d, buf, sizeof buf)) return 0;
    if (strncmp(buf, "ITEM: TIMESTEP", 14) != 0) return bad_dump(d, "expected 'ITEM: TIMESTEP'");
    double st;
    char *end;
    if (!get_line(d, buf, sizeof buf) || (st = strtod(buf, &end), end == buf) ||
        !(st == floor(st) && st >= 0 && st <= 9e15))
        return bad_dump(d, "expected the time step (an integer 0 to 9e15)");
    *step = (long)st;
    long n;
    if (!get_line(d, buf, sizeof buf) || strncmp(buf, "ITEM: NUMBER OF ATOMS", 21) != 0 ||
        !get_line(d, buf, sizeof buf) || sscanf(buf, "%ld", &n) != 1 || n < 0 || n > 100000000)
        return bad_dump(d, "expected 'ITEM: NUMBER OF ATOMS' and a count");
    if (!get_line(d, buf, sizeof buf) || strncmp(buf, "ITEM: BOX BOUNDS", 16) != 0)
        return bad_dump(d, "expected 'ITEM: BOX BOUNDS'");
    for (int k = 0; k < 3; k++)
        if (!get_line(d, buf, sizeof buf)) return bad_dump(d, "truncated box bounds");
    if (!get_line(d, buf, sizeof buf) || strncmp(buf, "ITEM: ATOMS", 11) != 0)
        return bad_dump(d, "expected 'ITEM: ATOMS'");
    int nc = 0, dcol = -1;
    for (int k = 0; k < 9; k++) col[k] = -1;
    for (char *sv = NULL, *tok = strtok_r(buf + 11, " \t\r\n", &sv); tok;
         tok = strtok_r(NULL, " \t\r\n", &sv), nc++) {
        for (int k = 0; k < 9; k++)
            if (strcmp(tok, wanted[k]) == 0) col[k] = nc;
        if (strcmp(tok, "diameter") == 0) dcol = nc;
    }
    d->diameter = col[2] < 0 && dcol >= 0; /* radius, else diameter / 2 */
    if (d->diameter) col[2] = dcol;
    if (nc > 64) return bad_dump(d, "more than 64 columns in the ATOMS line");
    for (int k = 0; k < 9; k++)
        if (col[k] < 0) {
            char m[160];
            snprintf(m, sizeof m, "the ATOMS line lacks column '%s' (need id type radius|diameter "
                     "x y z vx vy vz)", wanted[k]);
            return bad_dump(d, m);
        }
    *nout = n;
    *nc_out = nc;
    return 1;
}

int dem_dump_skip(dem_dump *d, long *step, long *n)
{
    int col[9], nc;
    int rc = read_header(d, step, n, col, &nc);
    if (rc != 1) return rc;
    char buf[4096];
    for (long i = 0; i < *n; i++) {
        size_t len;
        int first = 1;
        do { /* a whole line, however long */
            if (!gzgets(d->fp, buf, sizeof buf))
                return bad_dump(d, "truncated frame (fewer atoms than announced)");
            if (first && strncmp(buf, "ITEM:", 5) == 0) {
                d->line++;
                char m[160];
                snprintf(m, sizeof m, "the frame of step %ld has %ld atom lines, not the %ld it "
                         "announces", *step, i, *n);
                return bad_dump(d, m);
            }
            first = 0;
            len = strlen(buf);
        } while (len > 0 && buf[len - 1] != '\n' && !gzeof(d->fp));
        d->line++;
    }
    return 1;
}

int dem_dump_next(dem_dump *d, dem_frame *f)
{
    char buf[4096];
    int col[9], nc;
    long n;
    int hr = read_header(d, &f->step, &n, col, &nc);
    if (hr != 1) return hr;
    if (frame_alloc(f, n) != 0) return bad_dump(d, "out of memory");
    f->n = n;
    double *dst[9] = {NULL, NULL, f->r, f->x, f->y, f->z, f->vx, f->vy, f->vz};
    for (long i = 0; i < n; i++) {
        if (!get_line(d, buf, sizeof buf)) return bad_dump(d, "truncated frame (fewer atoms than announced)");
        double v[64];
        char *p = buf, *end;
        int k;
        for (k = 0; k < nc; k++) {
            v[k] = strtod(p, &end);
            if (end == p) break;
            p = end;
        }
        if (k < nc) return bad_dump(d, "a non-numeric or missing value in an atom line");
        for (int q = 0; q < 9; q++)
            if (!isfinite(v[col[q]])) {
                char m[128];
                snprintf(m, sizeof m, "column '%s' is %g (every value must be a finite number)",
                         wanted[q], v[col[q]]);
                return bad_dump(d, m);
            }
        double gid = v[col[0]], gty = v[col[1]];
        /* ids index arrays of the largest id (dem_calib.c), types are 1 and 2 */
        if (!(gid == floor(gid) && gid >= 0 && gid <= DEM_MAX_ID) ||
            !(gty == floor(gty) && gty >= 0 && gty <= 1000000) || !(v[col[2]] > 0)) {
            char m[256];
            snprintf(m, sizeof m, "id %.17g, type %.17g, radius %.17g: need an integer id 0 to %d, "
                     "an integer type 0 to 1000000, a radius > 0", gid, gty, v[col[2]], DEM_MAX_ID);
            return bad_dump(d, m);
        }
        f->id[i] = (long)gid;
        f->type[i] = (int)gty;
        for (int q = 2; q < 9; q++) dst[q][i] = v[col[q]];
        if (d->diameter) f->r[i] *= 0.5;
    }
    return 1;
}

void dem_to_model(const dem_map *m, double X, double Z, double *x, double *z)
{
    double c = cos(m->alpha), s = sin(m->alpha);
    *x = X * c - Z * s;
    *z = X * s + Z * c - m->h;
}

void dem_vel_to_model(const dem_map *m, double VX, double VZ, double *u, double *w)
{
    double c = cos(m->alpha), s = sin(m->alpha);
    *u = VX * c - VZ * s;
    *w = VX * s + VZ * c;
}

long dem_coarse_add(const gs_sim *s, const dem_frame *f, const dem_map *m, double *vs, double *vl)
{
    long found = 0;
    for (long i = 0; i < f->n; i++) {
        if (f->type[i] != 1 && f->type[i] != 2) continue;
        double x, z;
        dem_to_model(m, f->x[i], f->z[i], &x, &z);
        long k = gs_sim_locate(s, x / m->radius, z / m->radius);
        if (k < 0) continue;
        double v = 4.0 / 3.0 * CLI_PI * f->r[i] * f->r[i] * f->r[i];
        if (f->type[i] == 1) vs[k] += v;
        else vl[k] += v;
        found++;
    }
    return found;
}

double dem_cells_id(const gs_sim *s, const double *vs, const double *vl, double cbar, double *c,
                    double *occ)
{
    size_t n = gs_sim_ncells(s);
    const double *a = gs_sim_area(s);
    double num = 0, den = 0, all = 0;
    for (size_t k = 0; k < n; k++) {
        all += a[k];
        double v = vs[k] + vl[k];
        double ck = v > 0 ? vs[k] / v : NAN;
        if (c) c[k] = ck;
        if (!(v > 0)) continue;
        num += a[k] * (ck - cbar) * (ck - cbar);
        den += a[k];
    }
    if (occ) *occ = all > 0 ? den / all : 0;
    return den > 0 ? num / den / (cbar * (1 - cbar)) : NAN;
}

double dem_frame_mean(const dem_frame *f)
{
    double vs = 0, vt = 0;
    for (long i = 0; i < f->n; i++) {
        double v = f->r[i] * f->r[i] * f->r[i];
        if (f->type[i] == 1) vs += v;
        if (f->type[i] == 1 || f->type[i] == 2) vt += v;
    }
    return vt > 0 ? vs / vt : NAN;
}

/*
 * A grid for particle data: the model's streamline grid with about one large
 * diameter per cell across the layer (at least the solver's minimum of 4),
 * 16 columns and 64 steps per rotation (bed cells about 2 pi R0 / 64 long).
 */
gs_status dem_grid_new(double eps, double radius, double dl, gs_sim **out)
{
    gs_params p;
    gs_params_default(&p);
    p.eps = eps;
    int cells = (int)lround(eps * radius / dl);
    p.cells = cells < 4 ? 4 : cells > 40 ? 40 : cells;
    p.columns = 16;
    p.steps_per_rotation = 64;
    p.threads = 1;
    return gs_sim_new(&p, out);
}

/* ---- frame sets: several files, globs, directories, in time order ---- */

static int set_add_path(dem_set *s, const char *path)
{
    if (s->nfiles >= DEM_MAX_FILES) {
        cli_msg("more than %d dump files (at %s)", DEM_MAX_FILES, path);
        return -1;
    }
    char **p = realloc(s->paths, (size_t)(s->nfiles + 1) * sizeof *p);
    if (!p) return -1;
    s->paths = p;
    if (!(p[s->nfiles] = strdup(path))) return -1;
    s->nfiles++;
    return 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int dem_set_add(dem_set *s, const char *spec)
{
    struct stat st;
    if (strpbrk(spec, "*?[")) {
        glob_t g;
        int rc = glob(spec, 0, NULL, &g);
        if (rc != 0 || g.gl_pathc == 0) {
            cli_msg("no dump files match '%s'", spec);
            if (rc == 0) globfree(&g);
            return -1;
        }
        for (size_t k = 0; k < g.gl_pathc; k++)
            if (set_add_path(s, g.gl_pathv[k]) != 0) { globfree(&g); return -1; }
        globfree(&g);
        return 0;
    }
    if (stat(spec, &st) != 0) {
        cli_msg("cannot read the dump %s: %s", spec, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode)) return set_add_path(s, spec);
    /* a directory: its regular files named dump* */
    DIR *dd = opendir(spec);
    if (!dd) {
        cli_msg("cannot read the directory %s: %s", spec, strerror(errno));
        return -1;
    }
    char **names = NULL;
    int nn = 0, rc = 0;
    for (struct dirent *e; (e = readdir(dd));) {
        if (strncmp(e->d_name, "dump", 4) != 0) continue;
        char full[4200];
        snprintf(full, sizeof full, "%s/%s", spec, e->d_name);
        if (stat(full, &st) != 0 || !S_ISREG(st.st_mode)) continue;
        char **q = realloc(names, (size_t)(nn + 1) * sizeof *q);
        if (!q || !(q[nn] = strdup(full))) { free(q ? q : names); names = NULL; nn = 0; rc = -1; break; }
        names = q;
        nn++;
    }
    closedir(dd);
    if (rc == 0 && nn == 0) {
        cli_msg("the directory %s holds no dump files (files named dump*)", spec);
        rc = -1;
    }
    if (nn > 1) qsort(names, (size_t)nn, sizeof *names, cmp_str);
    for (int k = 0; k < nn; k++) {
        if (rc == 0) rc = set_add_path(s, names[k]);
        free(names[k]);
    }
    free(names);
    return rc;
}

static int cmp_ref(const void *a, const void *b)
{
    const dem_frame_ref *x = a, *y = b;
    if (x->step != y->step) return x->step < y->step ? -1 : 1;
    if (x->file != y->file) return x->file < y->file ? -1 : 1;
    return x->offset < y->offset ? -1 : x->offset > y->offset;
}

int dem_set_index(dem_set *s)
{
    int cap = 0;
    s->out_of_order = 0;
    for (int fi = 0; fi < s->nfiles; fi++) {
        dem_dump d;
        if (dem_dump_open(&d, s->paths[fi]) != 0) return -1;
        long prev = -1;
        int rc, here = 0;
        for (;;) {
            long off = (long)gztell(d.fp), line = d.line, step, n;
            rc = dem_dump_skip(&d, &step, &n);
            if (rc != 1) break;
            if (s->n == cap) {
                cap = cap ? 2 * cap : 256;
                dem_frame_ref *r = realloc(s->fr, (size_t)cap * sizeof *r);
                if (!r) { rc = -1; break; }
                s->fr = r;
            }
            s->fr[s->n++] = (dem_frame_ref){fi, off, line, step, n};
            if (step < prev) s->out_of_order++;
            prev = step;
            here++;
        }
        int eof = gzeof(d.fp);
        dem_dump_close(&d);
        if (rc < 0) {
            if (!(eof && here > 0)) return -1;
            /* a dump still being written ends in a partial frame: use the others */
            cli_msg("warning: %s ends in an incomplete frame; using its %d complete ones",
                    s->paths[fi], here);
        }
    }
    if (s->n > 1) qsort(s->fr, (size_t)s->n, sizeof *s->fr, cmp_ref);
    for (int k = 1; k < s->n; k++)
        if (s->fr[k].step == s->fr[k - 1].step) {
            const dem_frame_ref *a = &s->fr[k - 1], *b = &s->fr[k];
            cli_msg("time step %ld appears twice (%s:%ld and %s:%ld): remove one of the "
                    "duplicate frames or files", b->step, s->paths[a->file], a->line + 1,
                    s->paths[b->file], b->line + 1);
            return -1;
        }
    return 0;
}

int dem_set_read(dem_set *s, int k, dem_frame *f)
{
    if (k < 0 || k >= s->n) return -1;
    const dem_frame_ref *r = &s->fr[k];
    if (!s->cur.fp || s->curfile != r->file) {
        dem_dump_close(&s->cur);
        if (dem_dump_open(&s->cur, s->paths[r->file]) != 0) return -1;
        s->curfile = r->file;
    }
    if (gzseek(s->cur.fp, r->offset, SEEK_SET) != r->offset) {
        cli_msg("cannot seek in %s", s->paths[r->file]);
        return -1;
    }
    s->cur.line = r->line;
    return dem_dump_next(&s->cur, f) == 1 ? 0 : -1;
}

void dem_set_free(dem_set *s)
{
    for (int k = 0; k < s->nfiles; k++) free(s->paths[k]);
    free(s->paths);
    free(s->fr);
    dem_dump_close(&s->cur);
    memset(s, 0, sizeof *s);
}

/* ---- the drum's frame in the lab ---- */

void dem_geom_default(dem_geom *g)
{
    memset(g, 0, sizeof *g);
    g->axis[1] = 1;
    g->gravity[2] = -1;
    g->sense = 1;
}

static double norm3(const double *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

int dem_geom_setup(dem_geom *g)
{
    double na = norm3(g->axis), ng = norm3(g->gravity);
    if (!(na > 0 && isfinite(na)) || !(ng > 0 && isfinite(ng))) {
        cli_msg("the drum axis (%g, %g, %g) and gravity (%g, %g, %g) must be finite non-zero "
                "vectors", g->axis[0], g->axis[1], g->axis[2], g->gravity[0], g->gravity[1],
                g->gravity[2]);
        return -1;
    }
    double a[3], gh[3], dot = 0;
    for (int k = 0; k < 3; k++) {
        a[k] = g->axis[k] / na;
        gh[k] = g->gravity[k] / ng;
        dot += a[k] * gh[k];
    }
    double ang = acos(fmax(-1, fmin(1, dot))) * 180 / CLI_PI;
    if (fabs(dot) > DEM_MAX_AXIAL_G) {
        cli_msg("gravity (%g, %g, %g) is at %.3g deg to the drum axis (%g, %g, %g): accepted "
                "%.4g to %.4g deg (gravity across the axis, as in the model's drum)",
                g->gravity[0], g->gravity[1], g->gravity[2], ang, g->axis[0], g->axis[1],
                g->axis[2], acos(DEM_MAX_AXIAL_G) * 180 / CLI_PI,
                180 - acos(DEM_MAX_AXIAL_G) * 180 / CLI_PI);
        return -1;
    }
    if (!isfinite(g->center[0]) || !isfinite(g->center[1]) || !isfinite(g->center[2])) {
        cli_msg("the drum centre must be finite");
        return -1;
    }
    /* e_y along the rotation vector, e_Z against gravity's part across it */
    double s = g->sense < 0 ? -1 : 1, zz = 0;
    for (int k = 0; k < 3; k++) g->ey[k] = s * a[k];
    for (int k = 0; k < 3; k++) {
        g->ez[k] = -(gh[k] - dot * a[k]);
        zz += g->ez[k] * g->ez[k];
    }
    for (int k = 0; k < 3; k++) g->ez[k] /= sqrt(zz);
    g->ex[0] = g->ey[1] * g->ez[2] - g->ey[2] * g->ez[1];
    g->ex[1] = g->ey[2] * g->ez[0] - g->ey[0] * g->ez[2];
    g->ex[2] = g->ey[0] * g->ez[1] - g->ey[1] * g->ez[0];
    g->identity = 1;
    const double id[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const double *e[3] = {g->ex, g->ey, g->ez};
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            if (e[r][k] != id[r][k] || g->center[k] != 0) g->identity = 0;
    return 0;
}

void dem_frame_to_drum(const dem_geom *g, dem_frame *f)
{
    if (g->identity) return;
    const double *ex = g->ex, *ey = g->ey, *ez = g->ez, *c = g->center;
    for (long i = 0; i < f->n; i++) {
        double p[3] = {f->x[i] - c[0], f->y[i] - c[1], f->z[i] - c[2]};
        double v[3] = {f->vx[i], f->vy[i], f->vz[i]};
        f->x[i] = p[0] * ex[0] + p[1] * ex[1] + p[2] * ex[2];
        f->y[i] = p[0] * ey[0] + p[1] * ey[1] + p[2] * ey[2];
        f->z[i] = p[0] * ez[0] + p[1] * ez[1] + p[2] * ez[2];
        f->vx[i] = v[0] * ex[0] + v[1] * ex[1] + v[2] * ex[2];
        f->vy[i] = v[0] * ey[0] + v[1] * ey[1] + v[2] * ey[2];
        f->vz[i] = v[0] * ez[0] + v[1] * ez[1] + v[2] * ez[2];
    }
}

double dem_frame_spin(const dem_frame *f, double radius)
{
    double l = 0, i2 = 0;
    for (long k = 0; k < f->n; k++) {
        double X = f->x[k], Z = f->z[k], r2 = X * X + Z * Z;
        if (r2 > radius * radius) continue;
        l += Z * f->vx[k] - X * f->vz[k];
        i2 += r2;
    }
    return i2 > 0 ? l / i2 : NAN;
}

/* The numbers after `key` in a token list: n of them into v; 0 or -1. */
static int deck_nums(char **tok, int nt, const char *key, int n, double *v)
{
    for (int k = 0; k + n < nt; k++)
        if (strcmp(tok[k], key) == 0) {
            for (int q = 0; q < n; q++) {
                char *end;
                v[q] = strtod(tok[k + 1 + q], &end);
                if (*end || !isfinite(v[q])) return -1;
            }
            return 0;
        }
    return -1;
}

int dem_deck_geometry(const char *path, dem_geom *g, unsigned *found)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return -1;
    char buf[4096];
    *found = 0;
    while (fgets(buf, sizeof buf, fp)) {
        char *hash = strchr(buf, '#');
        if (hash) *hash = 0;
        char *tok[64], *sv = NULL;
        int nt = 0;
        for (char *t = strtok_r(buf, " \t\r\n", &sv); t && nt < 64; t = strtok_r(NULL, " \t\r\n", &sv))
            tok[nt++] = t;
        double ts;
        char *end;
        if (!(*found & DEM_DECK_TIMESTEP) && nt == 2 && strcmp(tok[0], "timestep") == 0 &&
            (ts = strtod(tok[1], &end), !*end) && ts > 0 && isfinite(ts)) {
            g->timestep = ts;
            *found |= DEM_DECK_TIMESTEP;
        }
        if (nt < 4 || strcmp(tok[0], "fix") != 0) continue;
        double v[3], mag;
        /* fix ID group gravity MAG vector GX GY GZ */
        if (!(*found & DEM_DECK_GRAVITY) && strcmp(tok[3], "gravity") == 0 &&
            deck_nums(tok, nt, "gravity", 1, &mag) == 0 && deck_nums(tok, nt, "vector", 3, v) == 0) {
            for (int k = 0; k < 3; k++) g->gravity[k] = (mag < 0 ? -1 : 1) * v[k];
            *found |= DEM_DECK_GRAVITY;
        }
        /* fix ID group move/mesh mesh M rotate origin OX OY OZ axis AX AY AZ period P */
        double o[3], a[3], per;
        if (!(*found & DEM_DECK_AXIS) && strcmp(tok[3], "move/mesh") == 0 &&
            deck_nums(tok, nt, "origin", 3, o) == 0 && deck_nums(tok, nt, "axis", 3, a) == 0 &&
            deck_nums(tok, nt, "period", 1, &per) == 0 && per != 0) {
            for (int k = 0; k < 3; k++) g->center[k] = o[k], g->axis[k] = a[k];
            g->sense = per > 0 ? 1 : -1; /* positive period: right-handed about the axis */
            *found |= DEM_DECK_AXIS;
        }
    }
    fclose(fp);
    return 0;
}
