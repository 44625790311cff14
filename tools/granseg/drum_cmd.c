/*
 * drum_cmd.c -- `granseg run --shape square|rectangle:A|polygon:N|ellipse:B`:
 * the non-circular drum (src/drum.c, docs/model.md s.14).  Thin: parses the
 * options, checks them all before anything is written, steps the library's
 * solver, writes id.csv, fields.h5 (the snapshots on the drum-frame cells,
 * output.c), run.json and a map of the end state with the drum's outline at
 * its angle.  `--shape circle` never comes here (run_cmd.c).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cairo.h>
#include <cjson/cJSON.h>

#include "drum.h"
#include "io_csv.h"
#include "params.h"
#include "plot.h"
#include "run.h"

/* The vertex files read so far (file:PATH shapes point into them; freed at
 * exit): a sweep's cases share one file's vertices. */
enum { NVFILES = 64 };
static struct {
    char *path;
    double *x, *z;
    int n;
} vfiles[NVFILES];
static int nvfiles;

static void vfiles_free(void)
{
    for (int i = 0; i < nvfiles; i++) {
        free(vfiles[i].path);
        free(vfiles[i].x);
        free(vfiles[i].z);
    }
    nvfiles = 0;
}

/* The vertices of a file:PATH drum (csv columns x, z, a row per vertex in
 * order round the polygon, docs/formats.md) into s; -1 after a message
 * from the CSV reader, or with msg set. */
static int shape_file(const char *label, const char *path, gs_shape *s, char *msg, size_t len)
{
    int i;
    for (i = 0; i < nvfiles && strcmp(vfiles[i].path, path) != 0; i++) continue;
    if (i == nvfiles) {
        if (nvfiles == NVFILES) {
            snprintf(msg, len, "%s file:%s: more than %d vertex files in one command", label,
                     path, NVFILES);
            return -1;
        }
        /* a regular file of at most 1 MiB (4096 vertices take about 200 KB):
         * not a device or a pipe, which could be read without end */
        struct stat sb;
        if (stat(path, &sb) == 0 && (!S_ISREG(sb.st_mode) || sb.st_size > (1 << 20))) {
            snprintf(msg, len, "%s file:%s: %s", label, path,
                     S_ISREG(sb.st_mode) ? "over 1 MiB: not a file of vertices granseg reads"
                                         : "not a regular file");
            return -1;
        }
        csv_file f;
        if (csv_open(&f, path) != 0) return -1;
        int cx = csv_need_col(&f, "x", " (a drum's vertices: columns x, z)");
        int cz = cx < 0 ? -1 : csv_need_col(&f, "z", " (a drum's vertices: columns x, z)");
        double *x = malloc(GS_DRUM_MAXV * sizeof *x), *z = malloc(GS_DRUM_MAXV * sizeof *z);
        int n = 0, r = cz < 0 || !x || !z ? -1 : 0;
        while (r == 0 && (r = csv_next(&f)) == 1) {
            if (n == GS_DRUM_MAXV) {
                snprintf(msg, len, "%s file:%s: more than %d vertices", label, path,
                         GS_DRUM_MAXV);
                r = -2;
                break;
            }
            r = csv_need_real(&f, cx, &x[n]) || csv_need_real(&f, cz, &z[n]) ? -1 : 0;
            n++;
        }
        csv_close(&f);
        if (r != 0 || !(vfiles[nvfiles].path = strdup(path))) {
            free(x);
            free(z);
            return -1;
        }
        if (nvfiles == 0) atexit(vfiles_free);
        vfiles[nvfiles].x = x;
        vfiles[nvfiles].z = z;
        vfiles[nvfiles].n = n;
        i = nvfiles++;
    }
    s->kind = GS_SHAPE_VERTICES;
    s->nv = vfiles[i].n;
    s->vx = vfiles[i].x;
    s->vz = vfiles[i].z;
    return 0;
}

int drum_shape_text(const char *label, const char *v, gs_shape *s, char *msg, size_t len)
{
    char *end;
    memset(s, 0, sizeof *s);
    s->ratio = 1;
    if (len) msg[0] = 0;
    if (strncmp(v, "file:", 5) == 0) {
        if (!v[5]) {
            snprintf(msg, len, "%s %s: file:PATH takes the path of a CSV file of vertices "
                     "(columns x, z)", label, v);
            return -1;
        }
        if (shape_file(label, v + 5, s, msg, len) != 0) return -1;
    } else if (strcmp(v, "square") == 0) {
        s->kind = GS_SHAPE_POLYGON;
        s->sides = 4;
    } else if (strncmp(v, "polygon:", 8) == 0) {
        long n = strtol(v + 8, &end, 10);
        if (end == v + 8 || *end || n < 3 || n > 4096) {
            snprintf(msg, len, "%s %s: polygon:N takes a side count N, an integer 3 to 4096",
                     label, v);
            return -1;
        }
        s->kind = GS_SHAPE_POLYGON;
        s->sides = (int)n;
    } else if (strncmp(v, "rectangle:", 10) == 0 || strncmp(v, "ellipse:", 8) == 0) {
        int rect = v[0] == 'r';
        const char *a = v + (rect ? 10 : 8);
        double r = strtod(a, &end);
        if (end == a || *end || !isfinite(r)) {
            snprintf(msg, len, "%s %s: %s takes a number %s in 1 to 10", label, v,
                     rect ? "rectangle:A" : "ellipse:B",
                     rect ? "A (long/short side)" : "B (major/minor axis)");
            return -1;
        }
        s->kind = rect ? GS_SHAPE_RECTANGLE : GS_SHAPE_ELLIPSE;
        s->ratio = r;
    } else {
        snprintf(msg, len, "%s '%s' is not known: accepted circle, square, rectangle:A, "
                 "polygon:N, ellipse:B, file:PATH", label, v);
        return -1;
    }
    char lib[200];
    if (gs_shape_check(s, lib, sizeof lib) != GS_OK) {
        snprintf(msg, len, "%s %s: %s", label, v, lib);
        return -1;
    }
    return 0;
}

int drum_parse_shape(const char *v, gs_shape *s)
{
    char msg[320];
    if (drum_shape_text("--shape", v, s, msg, sizeof msg) == 0) return 0;
    if (msg[0]) cli_msg("%s", msg); /* else the CSV reader's message */
    return -1;
}

typedef struct {
    const char *shape_text, *out;
    gs_params p;
    gs_drum_opts o;
    double rotations, every, checkpoint_every;
    double snaps[MAX_SNAP]; /* sorted, within the run */
    int nsnap;
    int quiet, figures, json;
    int progress; /* PROGRESS_AUTO, _ON (--progress), _OFF (--no-progress) */
    /* the physical parameters, when given instead of --lambda/--pe/--eps;
     * R0 (--radius) is the drum's length unit, or --apothem A of a regular
     * polygon gives R0 = A / cos(pi/N) */
    int physical, apothem_given;
    double apothem;
    gs_physical ph;
    gs_derived dv;
} drum_run;

static int cmp_rot(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Lambda, Pe, eps from the physical parameters as for the circle
 * (gs_physical_derive), with the drum's length unit R0 in place of the
 * radius: --radius R0 itself, or --apothem A of a regular polygon. */
static int drum_physical(drum_run *r, unsigned seen, int model)
{
    int apo = r->apothem_given;
    r->physical = seen != 0 || apo;
    if (!r->physical) return 0;
    if (model) {
        cli_msg("give either --lambda/--pe/--eps or the physical parameters "
                "(--ds, --dl, --radius or --apothem, --omega, --delta0, ...), not both");
        return -1;
    }
    if (apo) {
        if (r->o.shape.kind != GS_SHAPE_POLYGON) {
            cli_msg("--apothem is for a regular polygon (square, polygon:N); with --shape %s give "
                    "--radius, the drum's length unit R0 (docs/model.md s.14)",
                    r->shape_text ? r->shape_text : "?");
            return -1;
        }
        if (seen & PH_RADIUS) {
            cli_msg("give --radius (the circumradius R0) or --apothem, not both");
            return -1;
        }
        if (!(r->apothem > 0)) {
            cli_msg("--apothem = %g is out of range: accepted > 0 (a length, e.g. 100mm)",
                    r->apothem);
            return -1;
        }
        r->ph.radius = r->apothem / cos(GS_PI / r->o.shape.sides);
        seen |= PH_RADIUS;
    }
    r->ph.mean = r->p.mean;
    r->ph.fill = r->p.fill;
    if (phys_finish(&r->ph, seen, &r->dv) != 0) return -1; /* the size law: no --law here */
    r->p.lambda = r->dv.lambda;
    r->p.pe = r->dv.pe;
    r->p.eps = r->dv.eps;
    return 0;
}

static int parse(int argc, char **argv, drum_run *r)
{
    gs_params_default(&r->p);
    gs_drum_opts_default(&r->o);
    r->rotations = 8;
    r->every = 0.05;
    r->figures = 1;
    r->progress = PROGRESS_AUTO;
    double def[] = {0.25, 0.5, 1, 4, 8}; /* the circle's default snapshots */
    memcpy(r->snaps, def, sizeof def);
    r->nsnap = 5;
    int snaps_given = 0, model = 0, cols_given = 0;
    unsigned seen = 0;
    gs_physical_default(&r->ph);
    for (int i = 2; i < argc; i++) {
        const char *v;
        int rc = phys_flag(argc, argv, &i, &r->ph, &seen);
        if (rc < 0) return -1;
        if (rc > 0) continue;
        if ((v = cli_opt_value(argc, argv, &i, "--apothem"))) {
            rc = cli_quantity("--apothem", v, Q_LENGTH, &r->apothem);
            r->apothem_given = 1;
        }
        else if ((v = cli_opt_value(argc, argv, &i, "--shape"))) {
            r->shape_text = v;
            rc = cli_missing(v) ? -1 : drum_parse_shape(v, &r->o.shape);
        } else if ((v = cli_opt_value(argc, argv, &i, "--lambda")))
            rc = cli_real("--lambda", v, &r->p.lambda), model = 1;
        else if ((v = cli_opt_value(argc, argv, &i, "--pe"))) rc = cli_real("--pe", v, &r->p.pe), model = 1;
        else if ((v = cli_opt_value(argc, argv, &i, "--eps"))) rc = cli_real("--eps", v, &r->p.eps), model = 1;
        else if ((v = cli_opt_value(argc, argv, &i, "--mean"))) rc = cli_fraction("--mean", v, &r->p.mean);
        else if ((v = cli_opt_value(argc, argv, &i, "--fill"))) rc = cli_real("--fill", v, &r->p.fill);
        else if ((v = cli_opt_value(argc, argv, &i, "--rotations"))) rc = cli_real("--rotations", v, &r->rotations);
        else if ((v = cli_opt_value(argc, argv, &i, "--output-every"))) rc = cli_real("--output-every", v, &r->every);
        else if ((v = cli_opt_value(argc, argv, &i, "--grid"))) rc = cli_int("--grid", v, &r->o.cells);
        else if ((v = cli_opt_value(argc, argv, &i, "--columns")))
            rc = cli_int("--columns", v, &r->o.columns), cols_given = 1;
        else if ((v = cli_opt_value(argc, argv, &i, "--levels"))) rc = cli_int("--levels", v, &r->o.levels);
        else if ((v = cli_opt_value(argc, argv, &i, "--drum-method"))) {
            if (strcmp(v, "layer") == 0) r->o.method = 1;
            else if (strcmp(v, "cartesian") == 0) r->o.method = 0;
            else {
                cli_msg("--drum-method = %s is not known: accepted layer (the default) or cartesian",
                        v);
                rc = -1;
            }
        }
        else if ((v = cli_opt_value(argc, argv, &i, "--checkpoint-every")))
            rc = cli_real("--checkpoint-every", v, &r->checkpoint_every);
        else if ((v = cli_opt_value(argc, argv, &i, "--snapshots"))) {
            rc = cli_list("--snapshots", v, r->snaps, MAX_SNAP, &r->nsnap);
            snaps_given = 1;
        }
        else if ((v = cli_opt_value(argc, argv, &i, "--out"))) rc = cli_missing(v) ? -1 : (r->out = v, 0);
        else if (strcmp(argv[i], "--quiet") == 0) r->quiet = 1;
        else if (strcmp(argv[i], "--json") == 0) r->json = 1;
        else if (strcmp(argv[i], "--no-figures") == 0) r->figures = 0;
        else if (cli_progress_flag(argv[i], &r->progress)) rc = 0;
        else {
            cli_msg("%s is not available with --shape %s (accepted: --lambda --pe --eps or the "
                    "physical parameters (--ds --dl --radius or --apothem --omega --delta0 ...), "
                    "--mean --fill --rotations --output-every --snapshots --checkpoint-every "
                    "--grid --columns --levels --drum-method --out --quiet --json --no-figures "
                    "--progress --no-progress)",
                    argv[i], r->shape_text ? r->shape_text : "(non-circular)");
            return -1;
        }
        if (rc != 0) return -1;
    }
    if (drum_physical(r, seen, model) != 0) return -1;
    /* the drum-frame method's segregation bins, as it was measured */
    if (r->o.method == 0 && !cols_given) r->o.columns = 64;
    if (!r->out) {
        cli_msg("--out DIR is required");
        return -1;
    }
    if (!(r->rotations > 0 && r->rotations <= 1e4)) {
        cli_msg("--rotations = %g is out of range: accepted 0 < rotations <= 1e4 (non-circular drum)",
                r->rotations);
        return -1;
    }
    if (!(r->every > 0 && r->every <= r->rotations)) {
        cli_msg("--output-every = %g is out of range: accepted 0 < output-every <= rotations (%g)",
                r->every, r->rotations);
        return -1;
    }
    if (!(r->checkpoint_every >= 0 && r->checkpoint_every <= r->rotations)) {
        cli_msg("--checkpoint-every = %g is out of range: accepted 0 (none) to rotations (%g)",
                r->checkpoint_every, r->rotations);
        return -1;
    }
    int k = 0;
    for (int j = 0; j < r->nsnap; j++) {
        if (!(r->snaps[j] >= 0 && r->snaps[j] <= r->rotations)) {
            if (!snaps_given) continue; /* defaults beyond the run are dropped */
            cli_msg("--snapshots: %g is out of range: accepted 0 to rotations (%g)", r->snaps[j],
                    r->rotations);
            return -1;
        }
        r->snaps[k++] = r->snaps[j];
    }
    r->nsnap = k;
    qsort(r->snaps, (size_t)r->nsnap, sizeof(double), cmp_rot);
    if (r->o.cells < 8 || r->o.cells > 1000) {
        cli_msg("--grid = %d is out of range: accepted 8 to 1000 cells across the circumradius", r->o.cells);
        return -1;
    }
    /* everything the library checks, before any file is written */
    char msg[256];
    gs_drum *d = NULL;
    gs_params q = r->p;
    if (gs_params_check(&q, msg, sizeof msg) != GS_OK) {
        cli_lib_msg("", msg); /* "fill = ..." as the flag, "--fill = ..." */
        return -1;
    }
    if (gs_drum_opts_check(&r->o, msg, sizeof msg) != GS_OK) {
        /* the options that come from flags, named as the flags */
        if (strncmp(msg, "drum columns = ", 15) == 0 || strncmp(msg, "drum levels = ", 14) == 0)
            cli_msg("--%s", msg + 5);
        else cli_msg("%s", msg);
        return -1;
    }
    (void)d;
    return 0;
}

/* The map into a new W x H image: the lab window of the drum, material
 * below the chord coloured by c, the outline and chord at the drum's angle
 * now, a title line.  The one place drum figures are drawn: the run's map
 * (draw_map) and the frames of `granseg movie --shape` (drum_movie_write).
 * NULL when out of memory. */
enum { MAP_W = 640, MAP_H = 400 };
static cairo_surface_t *render_map(gs_drum *d, const char *shape_text, const gs_params *p,
                                   plot_cmap cm)
{
    const int W = MAP_W, H = MAP_H;
    double vx[GS_DRUM_MAXV], vz[GS_DRUM_MAXV];
    int nv = gs_drum_outline(d, vx, vz, GS_DRUM_MAXV);
    double R = 0;
    for (int k = 0; k < nv; k++) R = fmax(R, hypot(vx[k], vz[k]));
    cairo_surface_t *sf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
    if (cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(sf);
        return NULL;
    }
    cairo_t *cr = cairo_create(sf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    double sc = fmin((W - 40) / (2 * R), (H - 60) / (2 * R)), cx = W / 2.0, cy = 40 + R * sc;
    unsigned char *px = cairo_image_surface_get_data(sf);
    int stride = cairo_image_surface_get_stride(sf);
    const double *c = gs_drum_conc(d);
    double h, xl, xr;
    gs_drum_chord(d, gs_drum_time(d), &h, &xl, &xr);
    cairo_surface_flush(sf);
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double x = (i + 0.5 - cx) / sc, z = (cy - j - 0.5) / sc;
            if (z > h) continue;
            long a = gs_drum_locate(d, x, z);
            if (a < 0 || isnan(c[a])) continue; /* outside, or a cell holding no material */
            double rgb[3];
            cmap_rgb(cm, c[a], rgb);
            uint32_t *q = (uint32_t *)(px + (size_t)j * (size_t)stride) + i;
            *q = ((uint32_t)(255 * rgb[0]) << 16) | ((uint32_t)(255 * rgb[1]) << 8) | (uint32_t)(255 * rgb[2]);
        }
    cairo_surface_mark_dirty(sf);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1.5);
    for (int k = 0; k <= nv; k++) {
        double x = cx + vx[k % nv] * sc, y = cy - vz[k % nv] * sc;
        if (k == 0) cairo_move_to(cr, x, y);
        else cairo_line_to(cr, x, y);
    }
    cairo_stroke(cr);
    cairo_set_line_width(cr, 0.8);
    cairo_move_to(cr, cx - xl * sc, cy - h * sc);
    cairo_line_to(cr, cx + xr * sc, cy - h * sc);
    cairo_stroke(cr);
    char title[256];
    snprintf(title, sizeof title, "%s  Lambda = %g  Pe = %g  eps = %g  rotation %.4g", shape_text,
             p->lambda, p->pe, p->eps, gs_drum_time(d) / GS_TWO_PI);
    plot_text(cr, W / 2.0, 18, 14, 0.5, 0.5, 0, title);
    cairo_destroy(cr);
    return sf;
}

/* The run's map of the state now, written atomically as dir/name. */
static int draw_map(const char *dir, const char *name, gs_drum *d, const drum_run *r)
{
    cairo_surface_t *sf = render_map(d, r->shape_text, &r->p, CMAP_DIV);
    char tmp[4300], path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    snprintf(tmp, sizeof tmp, "%s/.%s.%ld.tmp", dir, name, (long)getpid());
    cairo_status_t cs = sf ? cairo_surface_write_to_png(sf, tmp) : CAIRO_STATUS_NO_MEMORY;
    cairo_surface_destroy(sf);
    if (cs != CAIRO_STATUS_SUCCESS || rename(tmp, path) != 0) {
        remove(tmp);
        cli_msg("could not write %s", path);
        return -1;
    }
    return 0;
}

/* What a drum's Id is good to, from the layer's depth in cells where it is
 * deepest, eps * grid (lengths in R0, the longest half-chord): measured on
 * the 256-gon against the circular solver at eps = 0.1 (docs/method.md
 * s.14), 95% low at 2.5 cells, 35% at 5, 7.7% to 11.5% at 10 to 40. */
static void drum_accuracy_cartesian(double eps, int grid, char *buf, size_t n)
{
    double lc = eps * grid;
    double need = ceil(10 / eps); /* compared before the conversion: eps may be tiny */
    char fix[64] = "";
    if (need <= 1000) snprintf(fix, sizeof fix, "; --grid %d makes it 10", (int)need);
    if (lc >= 10)
        snprintf(buf, n, "good to about 10%%: docs/method.md s.14");
    else if (lc >= 5)
        snprintf(buf, n, "the layer is only %.3g cells deep: up to 35%% low%s; docs/method.md s.14",
                 lc, fix);
    else
        snprintf(buf, n, "the layer is %.3g cells deep, under 5: not resolved, up to 95%% low%s; "
                 "docs/method.md s.14", lc, fix);
}

/* What a drum's Id is good to.  The layer-fitted method (the default):
 * measured at its default resolution (drum cells 100, layer 32 x 16) on the
 * 256-gon against the converged circle after half a rotation, 2.0% low at
 * eps = 0.1 (4.3% at 0.05, 0.9% at 0.2), and on the square after 8
 * rotations against runs with the grids refined, 0.6% high at Lambda Pe = 5
 * and about 3% high at Lambda Pe = 20, 1.0% and 1.5% high at fills 0.3 and 0.7
 * (Lambda Pe = 5), and the triangle's (half full) 0.2% low (docs/method.md
 * s.14); finer grids are closer, coarser ones not measured. */
static void drum_accuracy(const gs_drum_opts *o, double eps, char *buf, size_t n)
{
    if (o->method == 0) {
        drum_accuracy_cartesian(eps, o->cells, buf, n);
        return;
    }
    if (o->cells >= 100 && o->columns >= 32 && o->levels >= 16)
        snprintf(buf, n, "%s: 2%% low after half a rotation at eps = 0.1 (4%% at 0.05); in the "
                 "square's periodic state 0.6%% high at Lambda Pe = 5, 3%% at 20, 1-1.5%% at "
                 "fills 0.3 and 0.7; the triangle's 0.2%% low; docs/method.md s.14",
                 o->cells == 100 && o->columns == 32 && o->levels == 16
                     ? "the default resolution"
                     : "finer than the default resolution, whose error is");
    else
        snprintf(buf, n, "coarser than the default resolution (--grid 100 --columns 32 --levels "
                 "16): its error is not measured; docs/method.md s.14");
}

int drum_movie(const gs_params *p, const char *shape_text, int grid, double rotations,
               int frames_per_rot, plot_cmap cm, const char *path)
{
    gs_drum_opts o;
    gs_drum_opts_default(&o);
    if (drum_parse_shape(shape_text, &o.shape) != 0) return EXIT_USAGE;
    if (grid >= 0) o.cells = grid;
    if (o.cells < 8 || o.cells > 1000) {
        cli_msg("--grid = %d is out of range: accepted 8 to 1000 cells across the circumradius", o.cells);
        return EXIT_USAGE;
    }
    gs_drum *d = NULL;
    char msg[256];
    if (gs_drum_new(p, &o, &d, msg, sizeof msg) != GS_OK) {
        cli_msg("%s", msg);
        return EXIT_USAGE;
    }
    plot_gif *g = gif_open(path, MAP_W, MAP_H, 8, cm);
    int rc = g ? 0 : -1;
    long nf = lround(rotations * frames_per_rot);
    for (long k = 0; k <= nf && rc == 0; k++) {
        gs_status st = gs_drum_run_to(d, GS_TWO_PI * (double)k / frames_per_rot);
        if (st != GS_OK) {
            cli_msg("solver: %s", gs_strerror(st));
            rc = -1;
            break;
        }
        cairo_surface_t *sf = render_map(d, shape_text, p, cm);
        if (!sf) {
            cli_msg("%s: out of memory for a frame", path);
            rc = -1;
            break;
        }
        rc = gif_frame(g, sf);
        cairo_surface_destroy(sf);
    }
    if (g && gif_close(g, rc == 0) != 0) rc = -1;
    gs_drum_free(d);
    return rc ? EXIT_RUNTIME : 0;
}

static char *run_json_text(const drum_run *r, gs_drum *d, const gs_diag *g, double secs)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "command", "run");
    cJSON_AddStringToObject(j, "version", gs_version());
    cJSON *sh = cJSON_AddObjectToObject(j, "shape");
    const char *kinds[] = {"circle", "polygon", "rectangle", "ellipse", "vertices"};
    cJSON_AddStringToObject(sh, "text", r->shape_text);
    cJSON_AddStringToObject(sh, "kind", kinds[r->o.shape.kind]);
    if (r->o.shape.kind == GS_SHAPE_POLYGON) cli_json_add_number(sh, "sides", r->o.shape.sides);
    if (r->o.shape.kind == GS_SHAPE_RECTANGLE || r->o.shape.kind == GS_SHAPE_ELLIPSE)
        cli_json_add_number(sh, "ratio", r->o.shape.ratio);
    if (r->o.shape.kind == GS_SHAPE_VERTICES) { /* as the file gave them */
        cJSON_AddItemToObject(sh, "x", cli_json_doubles(r->o.shape.vx, r->o.shape.nv));
        cJSON_AddItemToObject(sh, "z", cli_json_doubles(r->o.shape.vz, r->o.shape.nv));
    }
    cJSON_AddStringToObject(sh, "length_unit", "circumradius R0 (a polygon's apothem is R0 cos(pi/N); rectangle: half-diagonal; ellipse: semi-major axis; file: the farthest vertex from the vertices' mean)");
    cli_json_add_number(sh, "area", gs_drum_area_total(d));
    cli_json_add_number(j, "lambda", r->p.lambda);
    cli_json_add_number(j, "pe", r->p.pe);
    cli_json_add_number(j, "eps", r->p.eps);
    if (r->physical) {
        cJSON *ph = phys_json(&r->ph, &r->dv);
        cJSON_AddStringToObject(ph, "radius_is", "the drum's length unit R0 (shape.length_unit)");
        if (r->apothem_given) {
            cli_json_add_number(ph, "apothem", r->apothem);
            cJSON_AddStringToObject(ph, "radius_from", "the apothem: R0 = apothem / cos(pi/N)");
        }
        cJSON_AddItemToObject(j, "physical", ph);
    }
    cli_json_add_number(j, "mean", r->p.mean);
    cli_json_add_number(j, "fill", r->p.fill);
    cli_json_add_number(j, "rotations", r->rotations);
    cJSON *res = cJSON_AddObjectToObject(j, "resolution");
    cJSON_AddStringToObject(res, "method",
                            r->o.method ? "layer-fitted grid in the lab frame, bed at rest on the "
                                          "drum-frame cells (docs/method.md s.14)"
                                        : "drum-frame Cartesian finite volumes (docs/method.md s.14)");
    cJSON_AddStringToObject(res, "drum_method", r->o.method ? "layer" : "cartesian");
    char acc[256];
    drum_accuracy(&r->o, r->p.eps, acc, sizeof acc);
    cJSON_AddStringToObject(res, "accuracy", acc);
    if (r->o.method == 0) cli_json_add_number(res, "layer_cells", r->p.eps * r->o.cells);
    cli_json_add_number(res, "grid", r->o.cells);
    cli_json_add_number(res, "columns", r->o.columns);
    cli_json_add_number(res, "levels", r->o.levels);
    cli_json_add_number(res, "cfl", r->o.cfl);
    cli_json_add_number(res, "seg_every", r->o.seg_every);
    cli_json_add_number(res, "steps_per_rotation", (double)gs_drum_steps_per_rotation(d));
    cli_json_add_number(res, "cells", (double)gs_drum_ncells(d));
    cJSON *out = cJSON_AddObjectToObject(j, "result");
    cli_json_add_number(out, "t", g->t);
    cli_json_add_number(out, "Id", g->id);
    cli_json_add_number(out, "mass_rel_err", g->mass_rel_err);
    cli_json_add_number(out, "c_min", g->c_min);
    cli_json_add_number(out, "c_max", g->c_max);
    cli_json_add_number(out, "solve_seconds", secs);
    gs_lobes lb;
    gs_drum_lobes(d, &lb);
    cJSON *l = cJSON_AddObjectToObject(j, "lobes");
    cli_json_add_number(l, "dominant_mode", lb.dominant_mode);
    cli_json_add_number(l, "mode_strength", lb.strength);
    cli_json_add_number(l, "peak_mode", lb.peak_mode);
    cli_json_add_number(l, "rms", lb.rms);
    cJSON_AddStringToObject(l, "method", "azimuthal modes on drum-frame circles, mode k = k lobes round "
                                         "the whole drum (docs/method.md s.14)");
    cJSON_AddBoolToObject(j, "complete", 1);
    char *txt = cJSON_Print(j);
    cJSON_Delete(j);
    return txt;
}

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The rotation of id.csv row k >= 1 (every `every` rotations, then the end
 * if it falls between); 0 when there is no row k. */
static int row_rotation(const drum_run *r, long k, double *rot)
{
    long nrow = (long)floor(r->rotations / r->every + 1e-9);
    if (k <= nrow) *rot = (double)k * r->every;
    else if (k == nrow + 1 && fabs(r->rotations - (double)nrow * r->every) >= 1e-9) *rot = r->rotations;
    else return 0;
    return 1;
}

/* One drum run in progress: the solver, id.csv rows and snapshots so far. */
typedef struct {
    drum_run r;
    int argc;
    char **argv;        /* the command line, stored in checkpoints */
    gs_drum *d;
    rowbuf rb;
    snapshots sn;
    long krow, nck;     /* next id.csv row, next checkpoint */
    int js;             /* next snapshot */
} drum_state;

static int drum_ckpt(const drum_state *s)
{
    ckpt_state cs = {NULL, 0, gs_drum_steps(s->d), gs_drum_mass0(s->d), gs_drum_ncells(s->d)};
    if (!(cs.state = gs_drum_state(s->d, &cs.nstate))) {
        cli_msg("out of memory for a checkpoint");
        return -1;
    }
    return ckpt_write(s->r.out, s->argc, s->argv, &cs, s->rb.v, s->rb.n, s->rb.len, &s->sn);
}

/* The checkpoint's datasets, each checked against this run before it is
 * read, then the state; -1 after a message. */
static int drum_resume(drum_state *s, const char *dir, checkpoint *ck)
{
    long M = gs_drum_steps_per_rotation(s->d), total = (long)floor(s->r.rotations * (double)M + 0.5);
    if (ckpt_check_run(ck, dir, total, s->r.rotations, gs_drum_mass0(s->d)) != 0) return -1;
    /* an event at rotation r is reached at step floor(r M + 1/2): within
     * half a step of now it may or may not be in the checkpoint */
    double now = (double)ck->nsteps / (double)M, tol = 0.5 / (double)M + 1e-9, rot;
    ckpt_shape w;
    memset(&w, 0, sizeof w);
    w.ncells = gs_drum_ncells(s->d);
    if (!gs_drum_state(s->d, &w.state_max)) {
        cli_msg("out of memory for a checkpoint");
        return -1;
    }
    w.state_exact = 1;
    w.rowlen = s->rb.len;
    /* rows: the first, then one per output time reached */
    w.rows_min = 1;
    for (long k = 1; row_rotation(&s->r, k, &rot) && rot <= now + tol; k++) w.rows_min++;
    w.rows_max = w.rows_min + 1;
    if (w.rows_min > 1) w.rows_min--; /* a stop just before a row's step */
    for (int j = 0; j < s->r.nsnap; j++) {
        w.snap_min += s->r.snaps[j] < now - tol;
        w.snap_max += s->r.snaps[j] <= now + tol;
    }
    if (ckpt_read_data(dir, ck, &w) != 0) return -1;
    if (gs_drum_restore(s->d, ck->c, (size_t)ck->ncells, ck->nsteps) != GS_OK) {
        cli_msg("--resume: the state in the checkpoint in %s does not fit its run (values outside "
                "[0, 1], or bed areas outside their cells)", dir);
        return -1;
    }
    s->rb.v = ck->rows;
    s->rb.n = s->rb.cap = ck->nrows;
    ck->rows = NULL;
    s->sn = ck->sn;
    memset(&ck->sn, 0, sizeof ck->sn);
    s->krow = s->rb.n;
    s->js = s->sn.nsnap;
    return 0;
}

/* Step through the events (id.csv rows, snapshots, checkpoints) to the end;
 * a library status (GS_ECANCEL: a signal), *werr when a write failed. */
static gs_status drum_events(drum_state *s, int *werr, cli_progress *pg)
{
    const drum_run *r = &s->r;
    double ck = r->checkpoint_every;
    if (ck > 0) s->nck = (long)floor(gs_drum_time(s->d) / GS_TWO_PI / ck + 1e-9) + 1;
    for (;;) {
        double tr = INFINITY, ts = INFINITY, tc = INFINITY, rot;
        if (row_rotation(r, s->krow, &rot)) tr = rot;
        if (s->js < r->nsnap) ts = r->snaps[s->js];
        if (ck > 0 && (double)s->nck * ck < r->rotations - 1e-9) tc = (double)s->nck * ck;
        double t = fmin(tr, fmin(ts, tc));
        if (t == INFINITY) return GS_OK;
        gs_status st = gs_drum_run_to(s->d, t * GS_TWO_PI);
        if (st != GS_OK) return st;
        cli_progress_tick(pg, gs_drum_time(s->d) / GS_TWO_PI, 0);
        gs_diag g;
        while (s->js < r->nsnap && r->snaps[s->js] <= t) {
            if (snap_add_row(&s->sn, gs_drum_time(s->d) / GS_TWO_PI, gs_drum_conc(s->d),
                             gs_drum_ncells(s->d)) != 0) {
                *werr = 1;
                return GS_ENOMEM;
            }
            s->js++;
        }
        if (tr == t) {
            gs_drum_diag(s->d, &g);
            if (row_add(&s->rb, &g, 0, 0) != 0) {
                *werr = 1;
                return GS_ENOMEM;
            }
            s->krow++;
        }
        if (tc == t) {
            if (drum_ckpt(s) != 0) {
                *werr = 1;
                return GS_EIO;
            }
            s->nck++;
        }
    }
}

/* drum_events with the progress line (ticked at every event, so at least
 * every --output-every), ended however the run stops */
static gs_status drum_loop(drum_state *s, int *werr)
{
    cli_progress pg;
    cli_progress_init(&pg, s->r.progress, "run", "rotations", s->r.rotations,
                      gs_drum_time(s->d) / GS_TWO_PI);
    gs_status st = drum_events(s, werr, &pg);
    cli_progress_end(&pg);
    return st;
}

/* `granseg run --shape ...`, or its --resume from dir with the checkpoint's
 * attributes in *ck (argv: the stored command line). */
int cmd_run_drum(int argc, char **argv, const char *resume, checkpoint *ck)
{
    static drum_state S; /* one run per process */
    drum_state *s = &S;
    memset(s, 0, sizeof *s);
    drum_run *rr = &s->r;
    s->argc = argc;
    s->argv = argv;
    for (int i = 2; i < argc && !resume; i++)
        if (cli_is_help(argv[i])) { /* `granseg run --shape S --help`: the run's help */
            run_usage(stdout);
            return 0;
        }
    if (parse(argc, argv, rr) != 0) return EXIT_USAGE;
    if (resume) rr->out = resume;
    char msg[256];
    if (gs_drum_new(&rr->p, &rr->o, &s->d, msg, sizeof msg) != GS_OK) {
        cli_msg("%s", msg);
        return EXIT_USAGE;
    }
    int rc = 0;
    if (ensure_dir(rr->out) != 0 || dir_lock(rr->out) != 0) rc = EXIT_USAGE;
    char stale[4200];
    snprintf(stale, sizeof stale, "%s/run.json", rr->out);
    if (!rc) unlink(stale);
    s->rb.layout = 0;
    s->rb.len = id_len(0);
    s->krow = 1;
    if (!rc && resume && drum_resume(s, resume, ck) != 0) rc = EXIT_USAGE;
    gs_diag g;
    if (!rc && !resume) {
        gs_drum_diag(s->d, &g);
        if (row_add(&s->rb, &g, 0, 0) != 0) rc = EXIT_RUNTIME;
    }
    if (rc) {
        gs_drum_free(s->d);
        free(s->rb.v);
        snap_free(&s->sn);
        return rc;
    }
    double t0 = wall();
    int werr = 0;
    gs_status st = drum_loop(s, &werr);
    double secs = wall() - t0;
    gs_drum *d = s->d;
    drum_run *r = rr;
    if (st != GS_OK) {
        double at = gs_drum_time(d) / GS_TWO_PI;
        if (st == GS_ECANCEL && drum_ckpt(s) == 0)
            cli_msg("interrupted by signal %d at rotation %.4g; state saved, continue with: "
                    "granseg run --resume %s", (int)cli_stop_signal, at, r->out);
        else cli_msg("the run stopped at rotation %.4g: %s", at,
                     werr ? "cannot write the checkpoint or out of memory" : gs_strerror(st));
        gs_drum_free(d);
        free(s->rb.v);
        snap_free(&s->sn);
        return st == GS_ECANCEL ? EXIT_INTERRUPTED : EXIT_RUNTIME;
    }
    gs_drum_diag(d, &g);
    if ((s->sn.nsnap == 0 || s->sn.rotation[s->sn.nsnap - 1] != gs_drum_time(d) / GS_TWO_PI) &&
        snap_add_row(&s->sn, gs_drum_time(d) / GS_TWO_PI, gs_drum_conc(d), gs_drum_ncells(d)) != 0)
        rc = EXIT_RUNTIME;
    char *js = rc == 0 ? run_json_text(r, d, &g, secs) : NULL;
    if (rc == 0 && write_id_csv(r->out, &s->rb) != 0) rc = EXIT_RUNTIME;
    if (rc == 0 && write_fields_h5_drum(r->out, d, &r->p, r->shape_text, &s->sn, js) != 0)
        rc = EXIT_RUNTIME;
    char name[64];
    snprintf(name, sizeof name, "map-r%g.png", r->rotations);
    if (rc == 0 && r->figures) rc = draw_map(r->out, name, d, r) == 0 ? 0 : EXIT_RUNTIME;
    if (rc == 0 && (!js || write_run_json(r->out, js) != 0)) rc = EXIT_RUNTIME;
    if (rc == 0) {
        char ckp[4200];
        snprintf(ckp, sizeof ckp, "%s/checkpoint.h5", r->out);
        unlink(ckp); /* finished: nothing to resume */
    }
    if (rc == 0 && r->json) {
        /* the members of the circle's `run --json` (docs/formats.md), no
         * error bar for a drum, and its shape */
        cJSON *j = cJSON_CreateObject();
        if (j) {
            cli_json_add_number(j, "rotations", gs_drum_time(d) / TWO_PI);
            cli_json_add_number(j, "Id", g.id);
            cJSON_AddNullToObject(j, "Id_err");
            cli_json_add_number(j, "mass_rel_err", g.mass_rel_err);
            cli_json_add_number(j, "c_min", g.c_min);
            cli_json_add_number(j, "c_max", g.c_max);
            cli_json_add_number(j, "cells", (double)gs_drum_ncells(d));
            cli_json_add_number(j, "seconds", secs);
            cJSON_AddStringToObject(j, "out", r->out);
            cJSON_AddStringToObject(j, "shape", r->shape_text);
        }
        if (cli_json_print(j) != 0) rc = EXIT_RUNTIME;
        cJSON_Delete(j);
    } else if (rc == 0 && !r->quiet) { /* on stdout, as the circle's */
        char acc[256];
        drum_accuracy(&r->o, r->p.eps, acc, sizeof acc);
        printf("granseg: %s drum, %zu cells, %ld steps/rotation: %g rotations in %.3g s: Id = %.4f "
               "(%s), mass error %.1e, c in [%.6f, %.6f]\n",
               r->shape_text, gs_drum_ncells(d), gs_drum_steps_per_rotation(d), r->rotations, secs,
               g.id, acc, g.mass_rel_err, g.c_min, g.c_max);
        printf("granseg: wrote %s/{id.csv,fields.h5,run.json%s%s}\n", r->out,
               r->figures ? "," : "", r->figures ? name : "");
    }
    free(js);
    free(s->rb.v);
    snap_free(&s->sn);
    gs_drum_free(d);
    return rc;
}
