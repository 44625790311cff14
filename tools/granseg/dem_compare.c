/*
 * dem_compare.c -- `granseg dem info|calibrate|compare DIR`: read the frames
 * of DIR/dump.drum, measure the model's parameters (dem_calib.c), and run
 * the model with them next to the DEM (docs/validation.md).
 *
 * Times: a frame at step n is at t = (n - settle_steps) dt seconds after the
 * drum started turning (negative while settling); the model starts mixed at
 * t = 0, the DEM from its state after settling (rained in at random).
 */
#include <cjson/cJSON.h>
#include <gsl/gsl_sort.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>

#include "cli.h"
#include "dem.h"
#include "plot.h"


/* The frames named by specs (files, globs, directories; dem_set_add), or by
 * default DIR/dump.drum, or DIR's dump* files when there is no dump.drum;
 * indexed in time order.  -1 with a message. */
static int open_set(dem_set *s, const char *dir, const char **specs, int nspecs)
{
    memset(s, 0, sizeof *s);
    int rc = 0;
    if (nspecs == 0) {
        char p[4200];
        snprintf(p, sizeof p, "%s/dump.drum", dir);
        FILE *fp = fopen(p, "r");
        if (fp) fclose(fp);
        rc = dem_set_add(s, fp ? p : dir);
    }
    for (int k = 0; !rc && k < nspecs; k++) rc = dem_set_add(s, specs[k]);
    if (!rc) rc = dem_set_index(s);
    if (rc) dem_set_free(s);
    return rc;
}

/* The name of a set for messages and calibration.json's "source". */
static void set_name(const dem_set *s, char *buf, size_t len)
{
    if (s->nfiles == 1) snprintf(buf, len, "%s", s->paths[0]);
    else snprintf(buf, len, "%s and %d more files", s->nfiles ? s->paths[0] : "", s->nfiles - 1);
}

/* Seconds of rotation of a frame at step `step`. */
static double frame_time(const dem_case *c, long step)
{
    return (double)(step - c->settle_steps) * c->dt;
}

/* Frames of the set with from <= t <= to (seconds of rotation), in time
 * order, copied into *out. */
static int load_frames(dem_set *set, const dem_case *c, const dem_geom *g, double from,
                       double to, dem_frame ***out, double **tout, int *nout)
{
    dem_frame **fr = NULL;
    double *t = NULL;
    int n = 0, rc = 0;
    if (set->n > 0) {
        fr = calloc((size_t)set->n, sizeof *fr);
        t = malloc((size_t)set->n * sizeof *t);
        if (!fr || !t) rc = -1;
    }
    for (int k = 0; !rc && k < set->n; k++) {
        double tt = frame_time(c, set->fr[k].step);
        if (tt < from - 1e-9 || tt > to + 1e-9) continue;
        fr[n] = calloc(1, sizeof(dem_frame));
        if (!fr[n] || dem_set_read(set, k, fr[n]) != 0) {
            if (fr[n]) dem_frame_free(fr[n]);
            free(fr[n]);
            rc = -1;
            break;
        }
        dem_frame_to_drum(g, fr[n]);
        t[n++] = tt;
    }
    *out = fr;
    *tout = t;
    *nout = n;
    return rc;
}

static void free_frames(dem_frame **fr, double *t, int n)
{
    for (int k = 0; k < n; k++) {
        dem_frame_free(fr[k]);
        free(fr[k]);
    }
    free(fr);
    free(t);
}

/* The default window: the last rotation, or the second half of a shorter run. */
static void default_window(const dem_case *c, double *from, double *to)
{
    double T = 2 * CLI_PI / c->omega, run = c->rotations * T;
    *to = run;
    *from = c->rotations >= 1.5 ? run - T : run / 2;
}

int dem_info(int argc, char **argv)
{
    if (argc >= 4 && cli_is_help(argv[3])) {
        fputs("usage: granseg dem info DIR|DUMP... [--json] [--quiet]\n"
              "The frames, grains and composition of LIGGGHTS/LAMMPS text dumps: DIR/dump.drum\n"
              "(or DIR's dump* files), or the files, globs ('dump.*') and directories given,\n"
              "their frames taken in time-step order (docs/validation.md).\n"
              "--json prints them as one JSON object; --quiet prints nothing.\n", stdout);
        return 0;
    }
    int json = 0, quiet = 0, nspec = 0;
    const char **spec = calloc((size_t)argc, sizeof *spec);
    if (!spec) return EXIT_RUNTIME;
    for (int i = 3; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0) json = 1;
        else if (strcmp(argv[i], "--quiet") == 0) quiet = 1;
        else if (strncmp(argv[i], "--", 2) == 0) {
            cli_msg("unknown option '%s' for dem info (see granseg dem info --help)", argv[i]);
            free(spec);
            return EXIT_USAGE;
        } else spec[nspec++] = argv[i];
    }
    if (nspec == 0) {
        cli_msg("usage: granseg dem info DIR|DUMP... (see granseg dem info --help)");
        free(spec);
        return EXIT_USAGE;
    }
    struct stat st;
    int onedir = nspec == 1 && stat(spec[0], &st) == 0 && S_ISDIR(st.st_mode);
    dem_set set;
    int rc = onedir ? open_set(&set, spec[0], NULL, 0) : open_set(&set, NULL, spec, nspec);
    free(spec);
    if (rc) return EXIT_USAGE;
    dem_frame f = {0};
    long nfr = set.n, first = -1, last = -1, nlast = 0;
    double mean = NAN, zmax = -1e30, zmin = 1e30, vmax = 0;
    if (nfr > 0) {
        first = set.fr[0].step;
        last = set.fr[nfr - 1].step;
        rc = dem_set_read(&set, (int)nfr - 1, &f);
    }
    if (rc == 0 && nfr > 0) {
        nlast = f.n;
        mean = dem_frame_mean(&f);
        for (long i = 0; i < f.n; i++) {
            if (f.z[i] > zmax) zmax = f.z[i];
            if (f.z[i] < zmin) zmin = f.z[i];
            double v = sqrt(f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i] + f.vz[i] * f.vz[i]);
            if (v > vmax) vmax = v;
        }
    }
    dem_frame_free(&f);
    int nfiles = set.nfiles, ooo = set.out_of_order;
    dem_set_free(&set);
    if (rc < 0) return EXIT_USAGE;
    if (quiet) {
        /* nothing on stdout */
    } else if (json) {
        cJSON *j = cJSON_CreateObject();
        const struct { const char *k; double v; } fl[] = {
            {"frames", (double)nfr}, {"first_step", (double)first}, {"last_step", (double)last},
            {"grains", (double)nlast}, {"mean", mean}, {"z_min", zmin}, {"z_max", zmax},
            {"v_max", vmax}, {"files", nfiles}, {"frames_out_of_order", ooo},
        };
        for (size_t q = 0; j && q < sizeof fl / sizeof fl[0]; q++) {
            if (nlast > 0 && isfinite(fl[q].v)) cli_json_add_number(j, fl[q].k, fl[q].v);
            else cJSON_AddNullToObject(j, fl[q].k);
        }
        if (cli_json_print(j) != 0) rc = -1;
        cJSON_Delete(j);
    } else {
        printf("frames %ld, steps %ld to %ld, grains in the last frame %ld, small-grain volume "
               "fraction %.4f, z from %.4g to %.4g m, fastest grain %.4g m/s\n", nfr, first, last,
               nlast, mean, zmin, zmax, vmax);
        if (nfiles > 1 || ooo > 0)
            printf("from %d files; %d frames were out of time-step order and are taken sorted\n",
                   nfiles, ooo);
    }
    return rc < 0 ? EXIT_RUNTIME : nfr > 0 ? 0 : EXIT_RUNTIME;
}

static cJSON *vec_json(const double *v)
{
    return cli_json_doubles(v, 3);
}

/* The drum frame as calibration.json's "frame" object. */
static cJSON *geom_json(const dem_geom *g, const char *from)
{
    cJSON *f = cJSON_CreateObject();
    cJSON_AddItemToObject(f, "axis", vec_json(g->axis));
    cJSON_AddItemToObject(f, "gravity", vec_json(g->gravity));
    cJSON_AddItemToObject(f, "center", vec_json(g->center));
    cJSON_AddStringToObject(f, "sense", g->sense < 0 ? "ccw" : "cw");
    cJSON_AddStringToObject(f, "from", from);
    return f;
}

/* ... and back; 0, or -1 when absent or malformed (the default frame is kept). */
static int geom_from_json(const cJSON *j, dem_geom *g)
{
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(j, "frame");
    if (!cJSON_IsObject(f)) return -1;
    const char *key[3] = {"axis", "gravity", "center"};
    double *dst[3] = {g->axis, g->gravity, g->center};
    for (int q = 0; q < 3; q++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(f, key[q]);
        if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != 3) return -1;
        for (int k = 0; k < 3; k++) {
            const cJSON *v = cJSON_GetArrayItem(a, k);
            if (!cJSON_IsNumber(v)) return -1;
            dst[q][k] = v->valuedouble;
        }
    }
    const cJSON *sn = cJSON_GetObjectItemCaseSensitive(f, "sense");
    g->sense = cJSON_IsString(sn) && strcmp(sn->valuestring, "ccw") == 0 ? -1 : 1;
    return 0;
}

static cJSON *calib_json(const dem_case *c, const dem_calib *k, const char *src,
                         const dem_geom *g, const char *gfrom)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "granseg_version", gs_version());
    cJSON_AddStringToObject(j, "command", "dem calibrate");
    cJSON_AddStringToObject(j, "source", src);
    struct { const char *k; double v; } f[] = {
        {"ds", c->ds}, {"dl", c->dl}, {"radius", c->radius}, {"omega", c->omega},
        {"mean", k->mean}, {"delta0", k->delta0}, {"delta0_err", k->delta0_err},
        {"D", k->D}, {"D_err", k->D_err},
        {"S_closure", 0.26 * c->ds * log(c->dl / c->ds)},
        {"alpha", k->alpha}, {"alpha_err", k->alpha_err},
        {"alpha_deg", k->alpha * 180 / CLI_PI}, {"surface_offset", k->h},
        {"gamma_dot", k->gamma_dot}, {"gamma_dot_err", k->gamma_dot_err},
        {"gamma_dot_eq21", c->omega * (c->radius * c->radius / (k->delta0 * k->delta0) - 1)},
        {"surface_speed", c->omega * (c->radius * c->radius / k->delta0 - k->delta0)},
        {"fit_rms", k->fit_rms}, {"fit_points", k->fit_points},
        {"D_lags", k->D_lags}, {"D_samples", (double)k->D_samples},
        {"window_from_s", k->t_from}, {"window_to_s", k->t_to}, {"frames", k->frames},
        {"msd_frames", k->msd_frames}, {"dt", c->dt}, {"start_step", (double)c->settle_steps},
    };
    for (size_t q = 0; q < sizeof f / sizeof f[0]; q++) cli_json_add_number(j, f[q].k, f[q].v);
    if (k->S > 0) {
        cli_json_add_number(j, "S", k->S);
        cli_json_add_number(j, "S_err", k->S_err);
    }
    if (isfinite(k->S_meas)) {
        cli_json_add_number(j, "S_measured", k->S_meas);
        cli_json_add_number(j, "S_measured_err", k->S_meas_err);
        cli_json_add_number(j, "S_measured_slabs", k->S_slabs);
    } else {
        cJSON_AddNullToObject(j, "S_measured");
    }
    cli_json_add_number(j, "bed_spin", k->spin);
    cli_json_add_number(j, "blocks", k->blocks);
    const struct { const char *k; double v; } be[] = {
        {"alpha_block_err", k->alpha_block_err}, {"delta0_block_err", k->delta0_block_err},
        {"D_block_err", k->D_block_err},
    };
    for (size_t q = 0; q < 3; q++)
        if (isfinite(be[q].v)) cli_json_add_number(j, be[q].k, be[q].v);
        else cJSON_AddNullToObject(j, be[q].k);
    cJSON_AddItemToObject(j, "frame", geom_json(g, gfrom));
    cJSON *ms = cJSON_CreateObject(), *mt = cJSON_CreateArray(), *mv = cJSON_CreateArray();
    for (int q = 0; q < k->D_lags; q++) {
        cJSON_AddItemToArray(mt, cli_json_num(k->msd_tau[q]));
        cJSON_AddItemToArray(mv, cli_json_num(k->msd[q]));
    }
    cJSON_AddItemToObject(ms, "tau", mt);
    cJSON_AddItemToObject(ms, "msd", mv);
    cJSON_AddItemToObject(j, "normal_msd", ms);
    cJSON *sv = cJSON_CreateObject(), *ax = cJSON_CreateArray(), *au = cJSON_CreateArray(),
          *an = cJSON_CreateArray();
    for (int b = 0; b < k->nbins; b++) {
        cJSON_AddItemToArray(ax, cli_json_num(k->bin_x[b]));
        cJSON_AddItemToArray(au, isfinite(k->bin_u[b]) ? cli_json_num(k->bin_u[b]) : cJSON_CreateNull());
        cJSON_AddItemToArray(an, cli_json_num(k->bin_n[b]));
    }
    cJSON_AddItemToObject(sv, "x", ax);
    cJSON_AddItemToObject(sv, "u", au);
    cJSON_AddItemToObject(sv, "samples", an);
    cJSON_AddItemToObject(j, "surface_velocity", sv);
    return j;
}

static int write_text(const char *dir, const char *name, const char *txt)
{
    atomic_file af;
    if (afile_open(&af, dir, name) != 0) return -1;
    fputs(txt, af.fp);
    fputc('\n', af.fp);
    return afile_commit(&af);
}

static const char *calib_usage =
    "usage: granseg dem calibrate DIR [--from ROT] [--to ROT] [--lags K] [--dump DUMP]...\n"
    "         [--msd-dump DUMP]... [--timestep S] [--start-step N] [--radius L] [--omega W]\n"
    "         [--ds L] [--dl L] [--axis A] [--gravity G] [--center C] [--sense cw|ccw]\n"
    "         [--deck FILE] [--surface top|phi:X] [--sensitivity] [--use-measured-s]\n"
    "         [--out FILE.json]\n"
    "         [--quiet] [--json] [--progress|--no-progress]\n"
    "Measures, from the frames with from <= rotation <= to (default the last rotation),\n"
    "the free-surface angle, u(x, 0) and delta0 (fit of eq. 2.3), the shear rate and D\n"
    "(normal mean square displacement over K frame lags [2]); writes DIR/calibration.json.\n"
    "A frame at step n is at t = (n - N) S seconds of rotation (S, N: dem.json's dt and\n"
    "settle_steps unless given).\n"
    "  --dump DUMP         a dump file (text or gzip), a glob ('run/dump.*') or a directory\n"
    "                      (its dump* files); repeatable; frames sorted by step, a step\n"
    "                      twice is an error [DIR/dump.drum, else DIR's dump* files]\n"
    "  --msd-dump DUMP     a second frame set (e.g. dense in time) for D alone; the\n"
    "                      surface and delta0 come from --dump\n"
    "  --timestep S        seconds per step [dem.json dt, else the deck's timestep]\n"
    "  --start-step N      the step at which the drum starts turning [dem.json settle_steps]\n"
    "  --radius L, --omega W, --ds L, --dl L\n"
    "                      the drum and grains [dem.json's] (--omega < 0: --sense ccw);\n"
    "                      without dem.json --radius,\n"
    "                      --omega and --timestep are needed, ds and dl are the dump's\n"
    "                      median diameters of types 1 and 2, the start step the first\n"
    "                      frame's and the window the frames' last rotation\n"
    "  --axis A            the drum axis: x, y, z, -x, -y, -z or AX,AY,AZ\n"
    "  --gravity GX,GY,GZ  gravity's direction (within 11.5 deg of square to the axis)\n"
    "  --center X,Y,Z      a point on the axis (m)\n"
    "  --sense cw|ccw      cw: the drum turns right-handed about +axis (clockwise seen\n"
    "                      looking along it); the frame not given comes from the deck's\n"
    "                      gravity and move/mesh rotate lines, else from the grains: the\n"
    "                      axis and sense from the bed's rotation, the centre from the\n"
    "                      wall's circle, gravity the lab axis square to the drum axis\n"
    "                      5-60 deg from the free surface's normal on the side the bed\n"
    "                      rises (refused when the axis is tilted: give --gravity)\n"
    "  --deck FILE         the LIGGGHTS input deck [DIR/in.drum, else DIR's first in.*]\n"
    "  --surface DEF       the free surface: top (mean of the three highest grain tops per\n"
    "                      column) [top] or phi:X (where the solid fraction reaches X);\n"
    "                      the other definitions are reported beside it\n"
    "  --sensitivity       also run the model to steady state for each definition (Id)\n"
    "  --use-measured-s    put the measured S (always reported) into calibration.json as S,\n"
    "                      which run --calibration and compare then use [the closure]\n"
    "  --quiet             print nothing on success\n"
    "  --json              print the result (calibration.json's object) on stdout\n"
    CLI_PROGRESS_HELP;

/* The options of `dem calibrate`. */
enum { MAXSPEC = 256 };
typedef struct {
    char name[32];
    double phi;
    int ok;
    double alpha, h, delta0, D, eps, lambda, pe, id;
} calib_alt;
typedef struct {
    const char *dir, *outf, *deck;
    const char *spec[MAXSPEC], *mspec[MAXSPEC]; /* --dump, --msd-dump */
    int nspec, nmspec;
    dem_case c;
    double from, to, T;
    int lags, quiet, json, progress, tgiven;
    char path[4200]; /* the dump set's name */
    int nojson;        /* DIR has no dem.json: the case from flags and the dump */
    unsigned cgiven;   /* --radius 1, --omega 2, --ds 4, --dl 8 */
    int window_given;  /* --from 1, --to 2 */
    dem_geom g;        /* the drum's frame in the lab */
    unsigned ggiven;   /* flags given: 1 axis, 2 gravity, 4 centre, 8 sense (16: --omega < 0) */
    char gfrom[4300];  /* where the frame came from */
    int sense_default; /* no flag or deck gave the sense: the bed's is taken */
    unsigned detect;   /* DEM_DETECT_*: what no flag or deck gave, found from the grains */
    char detected[1024]; /* what was found and how sure */
    double phi;        /* --surface: 0 top grains, else the solid fraction */
    int sensitivity;   /* --sensitivity: the model's steady Id per definition */
    int use_s;         /* --use-measured-s: S in calibration.json (run, compare use it) */
    calib_alt alt[3];  /* the surface definitions side by side */
    int nalt;
} calib_opts;

/* --axis x|y|z|-x|-y|-z|AX,AY,AZ, --gravity GX,GY,GZ, --center X,Y,Z,
 * --sense cw|ccw: 1 when argv[*i] is one of them (*rc -1 on a bad value). */
static int geom_flag(int argc, char **argv, int *i, dem_geom *g, unsigned *given, int *rc)
{
    const char *v;
    int n = 0;
    if ((v = cli_opt_value(argc, argv, i, "--axis"))) {
        *given |= 1;
        const char *nm = v + (v[0] == '-' || v[0] == '+');
        if (!cli_missing(v) && strlen(nm) == 1 && strchr("xyz", nm[0])) {
            for (int k = 0; k < 3; k++) g->axis[k] = 0;
            g->axis[nm[0] - 'x'] = v[0] == '-' ? -1 : 1;
        } else if (cli_list("--axis", v, g->axis, 3, &n) != 0 || n != 3) {
            if (!cli_missing(v) && n != 3)
                cli_msg("--axis '%s': accepted x, y, z, -x, -y, -z or a vector AX,AY,AZ", v);
            *rc = -1;
        }
    } else if ((v = cli_opt_value(argc, argv, i, "--gravity"))) {
        *given |= 2;
        if (cli_list("--gravity", v, g->gravity, 3, &n) != 0 || n != 3) {
            if (!cli_missing(v) && n != 3) cli_msg("--gravity '%s': accepted a vector GX,GY,GZ", v);
            *rc = -1;
        }
    } else if ((v = cli_opt_value(argc, argv, i, "--center"))) {
        *given |= 4;
        if (cli_list("--center", v, g->center, 3, &n) != 0 || n != 3) {
            if (!cli_missing(v) && n != 3) cli_msg("--center '%s': accepted a point X,Y,Z (m)", v);
            *rc = -1;
        }
    } else if ((v = cli_opt_value(argc, argv, i, "--sense"))) {
        *given |= 8;
        if (!cli_missing(v) && strcmp(v, "cw") == 0) g->sense = 1;
        else if (!cli_missing(v) && strcmp(v, "ccw") == 0) g->sense = -1;
        else {
            if (!cli_missing(v)) cli_msg("--sense '%s': accepted cw (right-handed about the axis) or ccw", v);
            *rc = -1;
        }
    } else {
        return 0;
    }
    return 1;
}

/* The LIGGGHTS input deck: --deck, else DIR/in.drum, else the first (by
 * name) of DIR's files named in.*; "" if none. */
static void deck_path(const calib_opts *o, char *buf, size_t len)
{
    struct stat st;
    buf[0] = 0;
    if (o->deck) {
        snprintf(buf, len, "%s", o->deck);
        return;
    }
    snprintf(buf, len, "%s/in.drum", o->dir);
    if (stat(buf, &st) == 0) return;
    buf[0] = 0;
    DIR *dd = opendir(o->dir);
    if (!dd) return;
    char best[1024] = "";
    for (struct dirent *e; (e = readdir(dd));)
        if (strncmp(e->d_name, "in.", 3) == 0 && strlen(e->d_name) < sizeof best &&
            (!best[0] || strcmp(e->d_name, best) < 0))
            snprintf(best, sizeof best, "%s", e->d_name);
    closedir(dd);
    if (best[0]) snprintf(buf, len, "%s/%s", o->dir, best);
}

/* The drum frame: flags, else the deck DIR/in.drum, else granseg's own
 * (axis +y, gravity -z, cw); -1 with a message. */
static int calib_geom(calib_opts *o)
{
    dem_geom deck = o->g;
    unsigned found = 0;
    char path[4200];
    deck_path(o, path, sizeof path);
    if (path[0] && dem_deck_geometry(path, &deck, &found) != 0 && o->deck) {
        cli_msg("cannot read the deck %s (--deck): %s", o->deck, strerror(errno));
        return -1;
    }
    unsigned gv = o->ggiven;
    if ((found & DEM_DECK_GRAVITY) && !(gv & 2)) memcpy(o->g.gravity, deck.gravity, sizeof deck.gravity);
    if ((found & DEM_DECK_AXIS) && !(gv & 1)) memcpy(o->g.axis, deck.axis, sizeof deck.axis);
    if ((found & DEM_DECK_AXIS) && !(gv & 4)) memcpy(o->g.center, deck.center, sizeof deck.center);
    o->sense_default = !(gv & 8) && !(found & DEM_DECK_AXIS);
    if ((found & DEM_DECK_AXIS) && !(gv & 8)) {
        /* the deck's sense is about its own axis: carried over to --axis */
        double dot = 0, na = 0, nd = 0;
        for (int k = 0; k < 3; k++) {
            dot += o->g.axis[k] * deck.axis[k];
            na += o->g.axis[k] * o->g.axis[k];
            nd += deck.axis[k] * deck.axis[k];
        }
        double cs = na > 0 && nd > 0 ? dot / sqrt(na * nd) : 0;
        if (fabs(cs) > 0.9) o->g.sense = cs > 0 ? deck.sense : -deck.sense;
        else o->sense_default = 1; /* another axis: the bed's sense */
    }
    /* what neither the flags nor the deck give is found from the grains */
    o->detect = (!(gv & 1) && !(found & DEM_DECK_AXIS) ? DEM_DETECT_AXIS : 0u) |
                (!(gv & 2) && !(found & DEM_DECK_GRAVITY) ? DEM_DETECT_GRAVITY : 0u) |
                (!(gv & 4) && !(found & DEM_DECK_AXIS) ? DEM_DETECT_CENTER : 0u);
    if (o->detect) {
        snprintf(o->gfrom, sizeof o->gfrom, "%s%s%s%sthe grains", gv ? "flags" : "",
                 gv ? " + " : "", found & (DEM_DECK_GRAVITY | DEM_DECK_AXIS) ? path : "",
                 found & (DEM_DECK_GRAVITY | DEM_DECK_AXIS) ? " + " : "");
        return 0; /* set up once the frames are read (calib_detect) */
    }
    int from_deck = ((found & DEM_DECK_GRAVITY) && !(gv & 2)) ||
                    ((found & DEM_DECK_AXIS) && (gv & 13) != 13);
    int from_def = (!(found & DEM_DECK_GRAVITY) && !(gv & 2)) ||
                   (!(found & DEM_DECK_AXIS) && (gv & 13) != 13);
    snprintf(o->gfrom, sizeof o->gfrom, "%s%s%s%s%s", gv ? "flags" : "",
             gv && from_deck ? " + " : "", from_deck ? path : "",
             (gv || from_deck) && from_def ? " + " : "", from_def ? "granseg's default" : "");
    if (dem_geom_setup(&o->g) != 0) {
        cli_msg("(the drum frame from %s)", o->gfrom);
        return -1;
    }
    return 0;
}

/* --timestep S and --start-step N: how dump steps map to seconds of rotation. */
static int time_flag(int argc, char **argv, int *i, dem_case *c, int *rc, int *given)
{
    const char *v;
    double r;
    if ((v = cli_opt_value(argc, argv, i, "--timestep"))) {
        *rc = cli_real("--timestep", v, &r);
        if (!*rc && !(r >= 1e-12 && r <= 1)) {
            cli_msg("--timestep = %g is out of range: accepted 1e-12 to 1 s", r);
            *rc = -1;
        }
        if (!*rc) c->dt = r;
        *given |= 1;
    } else if ((v = cli_opt_value(argc, argv, i, "--start-step"))) {
        *rc = cli_real("--start-step", v, &r);
        if (!*rc && !(r >= 0 && r <= 9e15 && r == floor(r))) {
            cli_msg("--start-step = %g is out of range: accepted an integer 0 to 9e15", r);
            *rc = -1;
        }
        if (!*rc) c->settle_steps = (long)r;
        *given |= 2;
    } else {
        return 0;
    }
    if (cli_missing(v)) *rc = -1;
    return 1;
}

static int add_spec(const char **list, int *n, const char *v, const char *flag)
{
    if (cli_missing(v)) return -1;
    if (*n >= MAXSPEC) {
        cli_msg("%s given more than %d times", flag, MAXSPEC);
        return -1;
    }
    list[(*n)++] = v;
    return 0;
}

/* --surface top|phi:X (0 < X < 0.74) into *phi (0: top). */
static int surface_flag(const char *v, double *phi)
{
    if (cli_missing(v)) return -1;
    if (strcmp(v, "top") == 0) {
        *phi = 0;
        return 0;
    }
    char *end;
    double x = strncmp(v, "phi:", 4) == 0 ? strtod(v + 4, &end) : NAN;
    if (!(x > 0 && x < 0.74) || *end) {
        cli_msg("--surface '%s': accepted top (the three highest grain tops) or phi:X, the "
                "solid fraction X, 0 < X < 0.74", v);
        return -1;
    }
    *phi = x;
    return 0;
}

/* --radius, --omega, --ds, --dl (with units): 1 when argv[*i] is one of them. */
static int case_flag(int argc, char **argv, int *i, dem_case *c, unsigned *given, int *rc,
                     unsigned *ggiven)
{
    static const struct { const char *flag; int kind; size_t off; double lo, hi; } f[] = {
        {"--radius", Q_LENGTH, offsetof(dem_case, radius), 1e-3, 10},
        {"--omega", Q_RATE, offsetof(dem_case, omega), 1e-3, 100},
        {"--ds", Q_LENGTH, offsetof(dem_case, ds), 1e-5, 0.1},
        {"--dl", Q_LENGTH, offsetof(dem_case, dl), 1e-5, 0.1},
    };
    for (unsigned q = 0; q < 4; q++) {
        const char *v = cli_opt_value(argc, argv, i, f[q].flag);
        if (!v) continue;
        double x;
        *rc = cli_quantity(f[q].flag, v, f[q].kind, &x);
        if (!*rc && q == 1 && x < 0) { /* a negative --omega: the drum turns ccw */
            x = -x;
            *ggiven |= 16;
        }
        if (!*rc && !(x >= f[q].lo && x <= f[q].hi)) {
            cli_msg("%s = %g is out of range: accepted %g to %g (SI units)", f[q].flag, x,
                    f[q].lo, f[q].hi);
            *rc = -1;
        }
        if (!*rc) *(double *)((char *)c + f[q].off) = x;
        *given |= 1u << q;
        return 1;
    }
    return 0;
}

static int calib_args(calib_opts *o, int argc, char **argv)
{
    if (argc < 4 || strncmp(argv[3], "--", 2) == 0) {
        cli_msg("dem calibrate needs a directory first (see granseg dem calibrate --help)");
        return EXIT_USAGE;
    }
    o->dir = argv[3];
    char jp[4200];
    struct stat st;
    snprintf(jp, sizeof jp, "%s/dem.json", o->dir);
    o->nojson = stat(jp, &st) != 0;
    if (o->nojson) dem_case_default(&o->c);
    else if (dem_case_load(o->dir, &o->c) != 0) return EXIT_USAGE;
    double from_r = NAN, to_r = NAN;
    o->lags = 2;
    dem_geom_default(&o->g);
    for (int i = 4; i < argc; i++) {
        const char *v;
        int rc = 0;
        if ((v = cli_opt_value(argc, argv, &i, "--from"))) rc = cli_real("--from", v, &from_r);
        else if ((v = cli_opt_value(argc, argv, &i, "--to"))) rc = cli_real("--to", v, &to_r);
        else if ((v = cli_opt_value(argc, argv, &i, "--lags"))) rc = cli_int("--lags", v, &o->lags);
        else if ((v = cli_opt_value(argc, argv, &i, "--dump"))) rc = add_spec(o->spec, &o->nspec, v, "--dump");
        else if ((v = cli_opt_value(argc, argv, &i, "--msd-dump"))) rc = add_spec(o->mspec, &o->nmspec, v, "--msd-dump");
        else if ((v = cli_opt_value(argc, argv, &i, "--out"))) o->outf = v;
        else if ((v = cli_opt_value(argc, argv, &i, "--deck"))) o->deck = v;
        else if (time_flag(argc, argv, &i, &o->c, &rc, &o->tgiven)) v = NULL;
        else if (geom_flag(argc, argv, &i, &o->g, &o->ggiven, &rc)) v = NULL;
        else if (case_flag(argc, argv, &i, &o->c, &o->cgiven, &rc, &o->ggiven)) v = NULL;
        else if ((v = cli_opt_value(argc, argv, &i, "--surface"))) rc = surface_flag(v, &o->phi);
        else if (strcmp(argv[i], "--sensitivity") == 0) o->sensitivity = 1;
        else if (strcmp(argv[i], "--use-measured-s") == 0) o->use_s = 1;
        else if (strcmp(argv[i], "--quiet") == 0) o->quiet = 1;
        else if (strcmp(argv[i], "--json") == 0) o->json = 1;
        else if (cli_progress_flag(argv[i], &o->progress)) continue;
        else {
            cli_msg("unknown option '%s' for dem calibrate", argv[i]);
            return EXIT_USAGE;
        }
        if (rc || cli_missing(v)) return EXIT_USAGE;
    }
    if (o->ggiven & 16) { /* --omega < 0 */
        if ((o->ggiven & 8) && o->g.sense > 0) {
            cli_msg("a negative --omega (the drum turning ccw) contradicts --sense cw");
            return EXIT_USAGE;
        }
        o->g.sense = -1;
        o->ggiven = (o->ggiven & ~16u) | 8;
    }
    if (o->nojson && !(o->tgiven & 1)) { /* the deck's `timestep` line, if any */
        dem_geom dk = o->g;
        unsigned found = 0;
        char dp[4200];
        deck_path(o, dp, sizeof dp);
        if (dp[0] && dem_deck_geometry(dp, &dk, &found) == 0 && (found & DEM_DECK_TIMESTEP)) {
            o->c.dt = dk.timestep;
            o->tgiven |= 1;
        }
    }
    if (o->nojson && ((o->cgiven & 3) != 3 || !(o->tgiven & 1))) {
        cli_msg("%s has no dem.json: give --radius, --omega and --timestep (or a `timestep` line "
                "in DIR/in.drum; --ds and --dl are measured from the dump unless given, "
                "--start-step is the first frame's)", o->dir);
        return EXIT_USAGE;
    }
    if ((o->cgiven & 12) == 12 && !(o->c.ds < o->c.dl)) {
        cli_msg("need --ds < --dl (ds = %g, dl = %g m)", o->c.ds, o->c.dl);
        return EXIT_USAGE;
    }
    o->T = 2 * CLI_PI / o->c.omega;
    if (o->nojson) {
        o->from = -HUGE_VAL; /* the window is set from the frames (calib_frames) */
        o->to = HUGE_VAL;
    } else {
        default_window(&o->c, &o->from, &o->to);
    }
    o->window_given = (isnan(from_r) ? 0 : 1) | (isnan(to_r) ? 0 : 2);
    if (!isnan(from_r)) o->from = from_r * o->T;
    if (!isnan(to_r)) o->to = to_r * o->T;
    if (o->lags < 1 || o->lags > 16 || !(o->to > o->from)) {
        cli_msg("need 1 <= --lags <= 16 and --to > --from (--lags %d, --from %g, --to %g "
                "rotations)", o->lags, o->from / o->T, o->to / o->T);
        return EXIT_USAGE;
    }
    return calib_geom(o) != 0 ? EXIT_USAGE : 0;
}

/* The median diameter of the grains of a type in a frame (NAN if none). */
static double type_diameter(const dem_frame *f, int type)
{
    double *d = malloc((size_t)(f->n > 0 ? f->n : 1) * sizeof *d);
    if (!d) return NAN;
    long n = 0;
    for (long i = 0; i < f->n; i++)
        if (f->type[i] == type) d[n++] = 2 * f->r[i];
    double med = NAN;
    if (n > 0) {
        gsl_sort(d, 1, (size_t)n);
        med = n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
    }
    free(d);
    return med;
}

/* Without dem.json: the start step (the first frame's), the window (the
 * last rotation of the frames, or their second half), and the sizes. */
static int calib_auto(calib_opts *o, const dem_set *set)
{
    if (!o->nojson || set->n == 0) return 0;
    dem_case *c = &o->c;
    if (!(o->tgiven & 2)) c->settle_steps = set->fr[0].step;
    double tl = frame_time(c, set->fr[set->n - 1].step), t0 = frame_time(c, set->fr[0].step);
    double span = tl - t0;
    if (!(o->window_given & 2)) o->to = tl;
    if (!(o->window_given & 1)) o->from = span >= 1.5 * o->T ? tl - o->T : t0 + span / 2;
    return 0;
}

static int calib_sizes(calib_opts *o, const dem_frame *f)
{
    if (!o->nojson) return 0;
    dem_case *c = &o->c;
    if (!(o->cgiven & 4)) c->ds = type_diameter(f, 1);
    if (!(o->cgiven & 8)) c->dl = type_diameter(f, 2);
    if (!(c->ds > 0 && c->dl > c->ds)) {
        cli_msg("the dump's median diameters, %g m (type 1) and %g m (type 2), are not a small "
                "and a large grain: give --ds and --dl", c->ds, c->dl);
        return -1;
    }
    return 0;
}

/* The frames of a set in the window; an exit code. */
static int calib_frames(calib_opts *o, const char **spec, int nspec, const char *what,
                        dem_frame ***fr, double **t, int *nf, char *name, size_t len)
{
    dem_set set;
    if (open_set(&set, o->dir, spec, nspec) != 0) return EXIT_USAGE;
    set_name(&set, name, len);
    if (spec == o->spec) calib_auto(o, &set);
    if (set.out_of_order > 0 && !o->quiet)
        cli_msg("note: %d frames of %s were out of time-step order; taken sorted by step",
                set.out_of_order, name);
    int rc = load_frames(&set, &o->c, &o->g, o->from, o->to, fr, t, nf);
    int total = set.n;
    dem_set_free(&set);
    if (rc != 0) {
        free_frames(*fr, *t, *nf);
        return EXIT_USAGE;
    }
    if (*nf < 2) {
        cli_msg("%s holds %d frames (%d in all) between %.4g and %.4g s of rotation (%.4g to %.4g "
                "rotations, with dt = %g s and the drum starting at step %ld); %s needs at "
                "least 2", name, *nf, total, o->from, o->to, o->from / o->T, o->to / o->T,
                o->c.dt, o->c.settle_steps, what);
        free_frames(*fr, *t, *nf);
        return EXIT_USAGE;
    }
    return 0;
}

/* Warn when the MSD's lags are long enough for the grains to leave the
 * layer: rms normal displacement sqrt(2 D tau) over a quarter of delta0, or
 * a surface-speed grain (half the surface speed, the layer's mean) travelling
 * over half the measured stretch (0.35 R0). */
static void lag_warning(const dem_case *c, const dem_calib *k)
{
    if (k->D_lags < 1 || !(k->D > 0)) return;
    double tau = k->msd_tau[k->D_lags - 1];
    double us = c->omega * (c->radius * c->radius / k->delta0 - k->delta0);
    double t_diff = pow(0.25 * k->delta0, 2) / (2 * k->D), t_adv = 0.35 * c->radius / (0.5 * us);
    if (tau > t_diff || tau > t_adv)
        cli_msg("warning: the longest MSD lag, %.3g s, exceeds the time a grain takes to cross "
                "the layer (diffusing a quarter of delta0: %.3g s; travelling 0.35 R0 at half "
                "the surface speed: %.3g s): D is biased low; use fewer --lags or denser frames "
                "(--msd-dump)", tau, t_diff, t_adv);
}

/* The surface (phi = 0: the three highest grain tops, else the solid
 * fraction phi), delta0, the shear rate and D; an exit code. */
static int calib_fit(const calib_opts *o, double phi, dem_frame **fr, int nf, const double *t,
                     dem_frame **frm, int nm, const double *tm, dem_calib *k)
{
    const dem_case *c = &o->c;
    const dem_geom *g = &o->g;
    dem_map m;
    int rc = phi > 0 ? dem_fit_surface_phi(fr, nf, c->radius, c->dl, phi, &m, &k->alpha_err)
                     : dem_fit_surface(fr, nf, c->radius, c->dl, &m, &k->alpha_err);
    k->alpha = m.alpha;
    k->h = m.h;
    if (!rc && !(m.alpha > 0 && m.alpha < 75 * CLI_PI / 180)) {
        cli_msg("the free surface found lies at %.3g deg, outside 0 to 75 deg: gravity (%g, %g, "
                "%g) or the axis (%g, %g, %g) (from %s) do not match the dump; give --gravity "
                "and --axis", m.alpha * 180 / CLI_PI, g->gravity[0], g->gravity[1],
                g->gravity[2], g->axis[0], g->axis[1], g->axis[2], o->gfrom);
        return EXIT_USAGE;
    }
    if (!rc) rc = dem_fit_delta0(fr, nf, &m, c->omega, c->dl, k);
    if (!rc && dem_fit_shear(fr, nf, &m, k->delta0, c->dl, k) != 0)
        cli_msg("warning: no shear rate (too few grains near x = 0)");
    if (!rc) rc = frm ? dem_fit_diffusion(frm, nm, tm, &m, k->delta0, o->lags, k)
                      : dem_fit_diffusion(fr, nf, t, &m, k->delta0, o->lags, k);
    if (!rc && k->D > 0 && isfinite(k->gamma_dot))
        dem_fit_percolation(fr, nf, &m, k->delta0, c->dl, k->D, k->gamma_dot, k);
    if (!rc && !(k->D > 0)) {
        cli_msg("D = %.4g m^2/s is not positive: the normal mean square displacement does not "
                "grow with the lag (%.4g m^2 at %.4g s, %.4g m^2 at %.4g s); no calibration "
                "written", k->D, k->msd[0], k->msd_tau[0], k->msd[k->D_lags - 1],
                k->msd_tau[k->D_lags - 1]);
        rc = -1;
    }
    return rc ? EXIT_RUNTIME : 0;
}

/* The model's Id at steady state (mean over the 9th rotation from mixed, 16
 * samples) for eps, Lambda, Pe and the mean; NAN if the model fails. */
static double steady_id(double eps, double lambda, double pe, double mean)
{
    gs_params p;
    gs_params_default(&p);
    p.eps = eps;
    p.lambda = lambda;
    p.pe = pe;
    p.mean = mean;
    p.threads = 1;
    char why[512];
    cli_auto_resolution(&p, 0, 0, 0, 1, why, sizeof why);
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return NAN;
    double sum = 0;
    int n = 0;
    for (int q = 0; q <= 16; q++) {
        if (gs_sim_run_to(s, (8 + q / 16.0) * 2 * CLI_PI) != GS_OK) break;
        gs_diag d;
        gs_sim_diag(s, &d);
        if (q > 0) sum += d.id, n++;
    }
    gs_sim_free(s);
    return n == 16 ? sum / n : NAN;
}

/* Every surface definition (the chosen one first, then the three highest
 * grain tops and phi = 0.3 if not chosen): alpha, delta0, D and the model's
 * Lambda and Pe (and steady Id with --sensitivity), into o->alt. */
static void calib_definitions(calib_opts *o, const dem_calib *k0, dem_frame **fr, int nf,
                              const double *t, dem_frame **frm, int nm, const double *tm)
{
    double phis[3] = {o->phi, 0, 0.3};
    o->nalt = 0;
    for (int q = 0; q < 3; q++) {
        int dup = 0;
        for (int r = 0; r < q; r++) dup |= phis[r] == phis[q];
        if (dup) continue;
        calib_alt *a = &o->alt[o->nalt++];
        memset(a, 0, sizeof *a);
        a->phi = phis[q];
        if (a->phi > 0) snprintf(a->name, sizeof a->name, "phi:%g", a->phi);
        else snprintf(a->name, sizeof a->name, "top");
        dem_calib kk, *k = &kk;
        memset(&kk, 0, sizeof kk);
        if (q == 0) k = (dem_calib *)k0;
        else if (calib_fit(o, a->phi, fr, nf, t, frm, nm, tm, &kk) != 0) {
            cli_msg("note: the surface definition %s failed (above); it is left out of the spread",
                    a->name);
            dem_calib_free(&kk);
            a->ok = 0;
            continue;
        }
        a->ok = 1;
        a->alpha = k->alpha;
        a->h = k->h;
        a->delta0 = k->delta0;
        a->D = k->D;
        gs_physical ph;
        gs_physical_default(&ph);
        ph.ds = o->c.ds; ph.dl = o->c.dl; ph.radius = o->c.radius; ph.omega = o->c.omega;
        ph.delta0 = k->delta0; ph.diffusivity = k->D; ph.mean = k0->mean;
        gs_derived dv;
        char msg[256];
        if (gs_physical_derive(&ph, &dv, msg, sizeof msg) == GS_OK) {
            a->eps = dv.eps;
            a->lambda = dv.lambda;
            a->pe = dv.pe;
            a->id = o->sensitivity ? steady_id(dv.eps, dv.lambda, dv.pe, k0->mean) : NAN;
        } else {
            a->eps = a->lambda = a->pe = a->id = NAN;
        }
        if (k != k0) dem_calib_free(&kk);
    }
}

/* max/min - 1 over the definitions that worked, NAN with fewer than two. */
static double spread(const calib_opts *o, size_t off)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    int n = 0;
    for (int q = 0; q < o->nalt; q++) {
        double v = *(const double *)((const char *)&o->alt[q] + off);
        if (!o->alt[q].ok || !isfinite(v)) continue;
        lo = fmin(lo, v);
        hi = fmax(hi, v);
        n++;
    }
    return n >= 2 && lo > 0 ? hi / lo - 1 : NAN;
}

/* Uncertainties from blocks in time: the window's frames (and the
 * --msd-dump set's) cut into 4 contiguous blocks (2 with fewer than 8
 * frames, none with fewer than 4), every fit repeated per block, the
 * standard error of the block means into k->*_block_err. */
static void calib_blocks(const calib_opts *o, dem_frame **fr, int nf, const double *t,
                         dem_frame **frm, int nm, const double *tm, dem_calib *k)
{
    int K = nf >= 8 ? 4 : nf >= 4 ? 2 : 0, nd = frm ? nm : nf;
    k->blocks = 0;
    k->alpha_block_err = k->delta0_block_err = k->D_block_err = NAN;
    if (K == 0 || nd < 2 * K) return;
    double va[4], vd[4], vD[4];
    int n = 0;
    for (int b = 0; b < K; b++) {
        int f0 = b * nf / K, f1 = (b + 1) * nf / K, m0 = b * nd / K, m1 = (b + 1) * nd / K;
        dem_calib kk;
        memset(&kk, 0, sizeof kk);
        int rc = frm ? calib_fit(o, o->phi, fr + f0, f1 - f0, t + f0, frm + m0, m1 - m0, tm + m0, &kk)
                     : calib_fit(o, o->phi, fr + f0, f1 - f0, t + f0, NULL, 0, NULL, &kk);
        if (rc == 0) {
            va[n] = kk.alpha;
            vd[n] = kk.delta0;
            vD[n] = kk.D;
            n++;
        }
        dem_calib_free(&kk);
    }
    if (n < 2) return;
    double *v[3] = {va, vd, vD}, *e[3] = {&k->alpha_block_err, &k->delta0_block_err, &k->D_block_err};
    for (int q = 0; q < 3; q++) {
        double m = 0, ss = 0;
        for (int b = 0; b < n; b++) m += v[q][b] / n;
        for (int b = 0; b < n; b++) ss += (v[q][b] - m) * (v[q][b] - m);
        *e[q] = sqrt(ss / (n - 1) / n);
    }
    k->blocks = n;
}

/* The frames of the window and every fit of dem_calib.c; an exit code. */
static int calib_measure(calib_opts *o, dem_calib *k)
{
    const dem_case *c = &o->c;
    dem_frame **fr, **frm = NULL;
    double *t, *tm = NULL;
    int nf, nm = 0;
    char mname[4200];
    cli_progress pg; /* the frames read, then the four fits */
    cli_progress_init(&pg, o->progress, "dem calibrate", "steps", 5, 0);
    dem_geom given = o->g;
    if (o->detect) { /* the frames in lab coordinates, then the frame found */
        dem_geom_default(&o->g);
        o->g.center[0] = o->g.center[1] = o->g.center[2] = 0;
        dem_geom_setup(&o->g);
    }
    int rc = calib_frames(o, o->spec, o->nspec, "delta0", &fr, &t, &nf, o->path, sizeof o->path);
    if (rc) return rc;
    if (o->nmspec > 0 && (rc = calib_frames(o, o->mspec, o->nmspec, "D", &frm, &tm, &nm, mname,
                                            sizeof mname)) != 0) {
        free_frames(fr, t, nf);
        return rc;
    }
    if (o->detect) {
        o->g = given;
        int bad = dem_detect_frame(fr, nf, c->radius, o->detect, &o->g, o->detected,
                                   sizeof o->detected) != 0;
        if (!bad && (o->ggiven & 8) && (o->detect & DEM_DETECT_AXIS))
            o->g.sense = given.sense; /* --sense: checked against the bed below */
        if (!bad) o->sense_default = !(o->ggiven & 8) && !(o->detect & DEM_DETECT_AXIS);
        if (!bad && dem_geom_setup(&o->g) != 0) {
            cli_msg("(the drum frame from %s: %s)", o->gfrom, o->detected);
            bad = 1;
        }
        if (bad) {
            free_frames(fr, t, nf);
            if (frm) free_frames(frm, tm, nm);
            return EXIT_USAGE;
        }
        for (int f = 0; f < nf; f++) dem_frame_to_drum(&o->g, fr[f]);
        for (int f = 0; f < nm; f++) dem_frame_to_drum(&o->g, frm[f]);
    }
    cli_progress_tick(&pg, 1, 0);
    if (calib_sizes(o, fr[0]) != 0) {
        free_frames(fr, t, nf);
        if (frm) free_frames(frm, tm, nm);
        return EXIT_USAGE;
    }
    const dem_geom *g = &o->g;
    double spin = 0;
    for (int f = 0; f < nf; f++) spin += dem_frame_spin(fr[f], c->radius) / nf;
    k->spin = spin;
    if (isnan(spin)) {
        cli_msg("no grains within the radius %g m of the drum centre (%g, %g, %g) in the drum "
                "frame (from %s): give --center and --axis", c->radius, g->center[0],
                g->center[1], g->center[2], o->gfrom);
        free_frames(fr, t, nf);
        if (frm) free_frames(frm, tm, nm);
        return EXIT_USAGE;
    }
    if (spin < 0 && o->sense_default) {
        /* nothing said which way the drum turns: the bed's way.  The other
         * sense is the drum frame turned by pi about Z: X, Y -> -X, -Y. */
        dem_frame **sets[2] = {fr, frm};
        int ns[2] = {nf, frm ? nm : 0};
        for (int q = 0; q < 2; q++)
            for (int f = 0; f < ns[q]; f++) {
                dem_frame *a = sets[q][f];
                for (long i = 0; i < a->n; i++) {
                    a->x[i] = -a->x[i];
                    a->y[i] = -a->y[i];
                    a->vx[i] = -a->vx[i];
                    a->vy[i] = -a->vy[i];
                }
            }
        o->g.sense = -o->g.sense;
        dem_geom_setup(&o->g);
        size_t l = strlen(o->gfrom);
        snprintf(o->gfrom + l, sizeof o->gfrom - l, "; the sense from the bed's rotation");
        spin = k->spin = -spin;
    }
    if (!(spin > 0)) {
        cli_msg("the bed turns the other way: its mean angular velocity about the axis (%g, %g, "
                "%g) is %.3g rad/s, with the drum turning %s (from %s); give --sense %s, or "
                "check --axis", g->axis[0], g->axis[1], g->axis[2], spin,
                g->sense < 0 ? "ccw" : "cw", o->gfrom, g->sense < 0 ? "cw" : "ccw");
        free_frames(fr, t, nf);
        if (frm) free_frames(frm, tm, nm);
        return EXIT_USAGE;
    }
    rc = calib_fit(o, o->phi, fr, nf, t, frm, nm, tm, k);
    if (!rc) lag_warning(c, k);
    if (!rc && o->use_s) {
        if (!(k->S_meas > 0)) {
            cli_msg("--use-measured-s: S was not measured or is not positive (%g m); no "
                    "calibration written", k->S_meas);
            rc = EXIT_RUNTIME;
        } else {
            k->S = k->S_meas;
            k->S_err = k->S_meas_err;
        }
    }
    k->mean = dem_frame_mean(fr[nf - 1]);
    cli_progress_tick(&pg, 3, 0);
    if (!rc) calib_definitions(o, k, fr, nf, t, frm, nm, tm);
    if (!rc) calib_blocks(o, fr, nf, t, frm, nm, tm, k);
    pg.done = 5;
    if (!rc) cli_progress_end(&pg);
    k->t_from = t[0];
    k->t_to = t[nf - 1];
    k->frames = nf;
    k->msd_frames = frm ? nm : nf;
    free_frames(fr, t, nf);
    if (frm) free_frames(frm, tm, nm);
    return rc;
}

/* calibration.json's object: the measurements, the surface definitions side
 * by side and their spread. */
static cJSON *calib_json_full(const calib_opts *o, const dem_calib *k)
{
    cJSON *j = calib_json(&o->c, k, o->path, &o->g, o->gfrom);
    if (o->detect)
        cJSON_AddStringToObject(cJSON_GetObjectItemCaseSensitive(j, "frame"), "detected",
                                o->detected);
    cJSON_AddStringToObject(j, "surface", o->nalt ? o->alt[0].name : "top");
    cJSON_AddStringToObject(j, "S_source", k->S > 0 ? "measured (S_measured, --use-measured-s)"
                                                    : "closure 0.26 ds ln(dl/ds); S_measured is "
                                                      "reported, not used (--use-measured-s)");
    cJSON *arr = cJSON_CreateArray();
    for (int q = 0; q < o->nalt; q++) {
        const calib_alt *a = &o->alt[q];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "surface", a->name);
        struct { const char *k; double v; } f[] = {
            {"alpha_deg", a->alpha * 180 / CLI_PI}, {"surface_offset", a->h}, {"delta0", a->delta0},
            {"D", a->D}, {"eps", a->eps}, {"Lambda", a->lambda}, {"Pe", a->pe},
            {"Id_model_steady", a->id},
        };
        for (size_t r = 0; r < sizeof f / sizeof f[0]; r++)
            if (a->ok && isfinite(f[r].v)) cli_json_add_number(e, f[r].k, f[r].v);
            else cJSON_AddNullToObject(e, f[r].k);
        cJSON_AddItemToArray(arr, e);
    }
    cJSON_AddItemToObject(j, "surface_definitions", arr);
    cJSON *sp = cJSON_CreateObject();
    struct { const char *k; size_t off; } f[] = {
        {"delta0", offsetof(calib_alt, delta0)}, {"D", offsetof(calib_alt, D)},
        {"Lambda", offsetof(calib_alt, lambda)}, {"Pe", offsetof(calib_alt, pe)},
        {"Id_model_steady", offsetof(calib_alt, id)},
    };
    for (size_t r = 0; r < sizeof f / sizeof f[0]; r++) {
        double v = spread(o, f[r].off);
        if (isfinite(v)) cli_json_add_number(sp, f[r].k, v);
        else cJSON_AddNullToObject(sp, f[r].k);
    }
    cJSON_AddItemToObject(j, "surface_spread", sp);
    return j;
}

/* calibration.json in DIR, or --out FILE (written beside it atomically). */
static int calib_write(const calib_opts *o, const dem_calib *k)
{
    cJSON *j = calib_json_full(o, k);
    char *txt = cJSON_Print(j);
    cJSON_Delete(j);
    int rc;
    if (o->outf) {
        const char *sl = strrchr(o->outf, '/');
        char odir[4200], name[4200];
        if (sl) snprintf(odir, sizeof odir, "%.*s", (int)(sl - o->outf), o->outf);
        else snprintf(odir, sizeof odir, ".");
        snprintf(name, sizeof name, "%s", sl ? sl + 1 : o->outf);
        rc = write_text(odir, name, txt);
    } else {
        rc = write_text(o->dir, "calibration.json", txt);
    }
    free(txt);
    return rc;
}

/* The measurements next to the closures, and the model's groups. */
static void calib_print(const calib_opts *o, const dem_calib *k)
{
    const dem_case *c = &o->c;
    double T = o->T, S0 = 0.26 * c->ds * log(c->dl / c->ds);
    gs_physical ph;
    gs_physical_default(&ph);
    ph.ds = c->ds; ph.dl = c->dl; ph.radius = c->radius; ph.omega = c->omega;
    ph.delta0 = k->delta0; ph.diffusivity = k->D; ph.mean = k->mean;
    gs_derived dv;
    char msg[256];
    int okd = gs_physical_derive(&ph, &dv, msg, sizeof msg) == GS_OK;
    printf("frames %d, %.4g to %.4g s of rotation (%.3g to %.3g rotations)\n", k->frames,
           k->t_from, k->t_to, k->t_from / T, k->t_to / T);
    const dem_geom *g = &o->g;
    printf("drum frame         axis (%g, %g, %g), gravity (%g, %g, %g), centre (%g, %g, %g) m, "
           "turning %s (from %s); the bed turns at %.3g rad/s (omega %.4g)\n", g->axis[0],
           g->axis[1], g->axis[2], g->gravity[0], g->gravity[1], g->gravity[2], g->center[0],
           g->center[1], g->center[2], g->sense < 0 ? "ccw" : "cw", o->gfrom, k->spin, c->omega);
    if (o->detect) printf("found from the grains: %s\n", o->detected);
    printf("free surface       alpha   = %.2f +- %.2g deg, offset %.3g mm from the centre\n",
           k->alpha * 180 / CLI_PI, k->alpha_err * 180 / CLI_PI, k->h * 1e3);
    printf("layer depth        delta0  = %.3f +- %.3f mm  (eq. 2.3 fit, %d bins, RMS "
           "residual %.3g mm/s)\n", k->delta0 * 1e3, k->delta0_err * 1e3, k->fit_points,
           k->fit_rms * 1e3);
    printf("surface speed      u(0,0)  = %.4g mm/s\n",
           c->omega * (c->radius * c->radius / k->delta0 - k->delta0) * 1e3);
    printf("shear rate         du/dz   = %.3g +- %.2g 1/s  (eq. 2.1 with delta0: %.3g 1/s)\n",
           k->gamma_dot, k->gamma_dot_err,
           c->omega * (c->radius * c->radius / (k->delta0 * k->delta0) - 1));
    printf("diffusion          D       = %.3g +- %.2g mm^2/s  (normal MSD, %d lags, %ld "
           "samples; closure 0.042 gamma_dot dbar^2 = %.3g mm^2/s)\n", k->D * 1e6,
           k->D_err * 1e6, k->D_lags, k->D_samples,
           okd ? 0.042 * dv.gamma_dot * dv.dbar * dv.dbar * 1e6 : NAN);
    for (int q = 0; q < k->D_lags; q++)
        printf("  MSD normal to the flow at tau = %.3g s: %.4g +- %.2g mm^2 (2 D tau with "
               "this D: %.4g)\n", k->msd_tau[q], k->msd[q] * 1e6, k->msd_err[q] * 1e6,
               2 * k->D * k->msd_tau[q] * 1e6);
    if (isfinite(k->S_meas))
        printf("percolation length S       = %.3g +- %.2g mm measured (w_s - w_bar + (D/c) dc/dz "
               "= -S gamma_dot (1 - c), %d slabs); closure 0.26 ds ln(dl/ds) = %.3g mm; the "
               "model uses the %s\n", k->S_meas * 1e3, k->S_meas_err * 1e3, k->S_slabs, S0 * 1e3,
               k->S > 0 ? "measured S (--use-measured-s)" : "closure (--use-measured-s for the measured)");
    else
        printf("percolation length S       = %.3g mm from the closure 0.26 ds ln(dl/ds) (S could "
               "not be measured: too few mixed slabs or no shear rate)\n", S0 * 1e3);
    printf("small-grain volume fraction = %.4f\n", k->mean);
    if (k->blocks >= 2)
        printf("from %d blocks in time (standard error of their means): alpha +- %.2g deg, "
               "delta0 +- %.3g mm, D +- %.2g mm^2/s\n", k->blocks, k->alpha_block_err * 180 / CLI_PI,
               k->delta0_block_err * 1e3, k->D_block_err * 1e6);
    printf("surface definitions (the first is the one used; --surface):\n"
           "  %-9s %8s %10s %11s %8s %8s %8s\n", "surface", "alpha", "delta0", "D", "Lambda",
           "Pe", "Id_steady");
    for (int q = 0; q < o->nalt; q++) {
        const calib_alt *a = &o->alt[q];
        if (!a->ok) {
            printf("  %-9s (failed)\n", a->name);
            continue;
        }
        printf("  %-9s %6.2f deg %7.3f mm %6.3g mm2/s %8.4g %8.4g %8.4g\n", a->name,
               a->alpha * 180 / CLI_PI, a->delta0 * 1e3, a->D * 1e6, a->lambda, a->pe, a->id);
    }
    printf("  spread (max/min - 1): delta0 %.1f%%, D %.1f%%, Lambda %.1f%%, Pe %.1f%%, steady Id "
           "%.1f%%%s\n", 100 * spread(o, offsetof(calib_alt, delta0)),
           100 * spread(o, offsetof(calib_alt, D)), 100 * spread(o, offsetof(calib_alt, lambda)),
           100 * spread(o, offsetof(calib_alt, pe)), 100 * spread(o, offsetof(calib_alt, id)),
           o->sensitivity ? "" : " (Id: with --sensitivity)");
    if (okd)
        printf("model: eps = %.4g, Lambda = %.4g, Pe = %.4g, Lambda Pe = %.4g\n", dv.eps,
               dv.lambda, dv.pe, dv.lambda_pe);
    if (o->outf) printf("granseg: wrote %s\n", o->outf);
    else printf("granseg: wrote %s/calibration.json\n", o->dir);
}

int dem_calibrate(int argc, char **argv)
{
    if (argc >= 4 && cli_is_help(argv[3])) {
        fputs(calib_usage, stdout);
        return 0;
    }
    calib_opts o;
    memset(&o, 0, sizeof o);
    int rc = calib_args(&o, argc, argv);
    if (rc) return rc;
    dem_calib k;
    memset(&k, 0, sizeof k);
    rc = calib_measure(&o, &k);
    if (!rc) {
        int wr = calib_write(&o, &k);
        if (o.quiet) {
            /* nothing on stdout */
        } else if (o.json) {
            cJSON *j = calib_json_full(&o, &k);
            if (cli_json_print(j) != 0) wr = -1;
            cJSON_Delete(j);
        } else {
            calib_print(&o, &k);
        }
        rc = wr ? EXIT_RUNTIME : 0;
    }
    dem_calib_free(&k);
    return rc;
}

/* ---- compare ---- */

/* Id per frame: time, DEM, model on the DEM grid, model, DEM noise floor,
 * and the same three on squares of side 2 dl. */
enum { C_T, C_DEM, C_CG, C_MODEL, C_NOISE, C_SQDEM, C_SQNOISE, C_SQMODEL, C_BLO, C_BHI, NCOL };
typedef struct {
    double *v[NCOL];
    int n, cap;
} idrows;

static int idrow_add(idrows *r, const double *row)
{
    if (r->n == r->cap) {
        int cap = r->cap ? 2 * r->cap : 256;
        for (int k = 0; k < NCOL; k++) {
            double *p = realloc(r->v[k], (size_t)cap * sizeof *p);
            if (!p) return -1;
            r->v[k] = p;
        }
        r->cap = cap;
    }
    for (int k = 0; k < NCOL; k++) r->v[k][r->n] = row[k];
    r->n++;
    return 0;
}

/*
 * Squares of side b over the half disk (those wholly inside it): a second,
 * coarser view of Id, where a perfectly mixed packing shows less noise.
 */
typedef struct {
    int nx, nz;
    double b, R; /* in units of R0: R = 1 */
    unsigned char *in;
} squares;

static int sq_init(squares *q, double b)
{
    q->b = b;
    q->R = 1;
    q->nx = (int)floor(2 / b);
    q->nz = (int)floor(1 / b);
    q->in = calloc((size_t)(q->nx * q->nz), 1);
    if (!q->in) return -1;
    for (int i = 0; i < q->nx; i++)
        for (int j = 0; j < q->nz; j++) {
            double x0 = -1 + i * b, x1 = x0 + b, z1 = -(j + 1) * b;
            q->in[i * q->nz + j] = x0 * x0 + z1 * z1 <= 1 && x1 * x1 + z1 * z1 <= 1;
        }
    return 0;
}

static int sq_index(const squares *q, double x, double z)
{
    int i = (int)floor((x + 1) / q->b), j = (int)floor(-z / q->b);
    if (i < 0 || i >= q->nx || j < 0 || j >= q->nz || !q->in[i * q->nz + j]) return -1;
    return i * q->nz + j;
}

static void sq_add(const squares *q, const dem_frame *f, const dem_map *m, double *vs, double *vl)
{
    for (long i = 0; i < f->n; i++) {
        double x, z;
        dem_to_model(m, f->x[i], f->z[i], &x, &z);
        int k = sq_index(q, x / m->radius, z / m->radius);
        if (k < 0) continue;
        double v = f->r[i] * f->r[i] * f->r[i];
        if (f->type[i] == 1) vs[k] += v;
        else if (f->type[i] == 2) vl[k] += v;
    }
}

static double sq_id(const squares *q, const double *vs, const double *vl, double cbar, double *c)
{
    double num = 0;
    int n = 0;
    for (int k = 0; k < q->nx * q->nz; k++) {
        double v = vs[k] + vl[k];
        if (c) c[k] = q->in[k] && v > 0 ? vs[k] / v : NAN;
        if (!q->in[k] || !(v > 0)) continue;
        num += (vs[k] / v - cbar) * (vs[k] / v - cbar);
        n++;
    }
    return n ? num / n / (cbar * (1 - cbar)) : NAN;
}

/* The model's mean over 4 x 4 points of each square. */
static double sq_model(const squares *q, const gs_sim *s, double cbar, double *c)
{
    double num = 0;
    int n = 0;
    for (int k = 0; k < q->nx * q->nz; k++) {
        if (c) c[k] = NAN;
        if (!q->in[k]) continue;
        int i = k / q->nz, j = k % q->nz, cnt = 0;
        double sum = 0;
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                long cell = gs_sim_locate(s, -1 + (i + (a + 0.5) / 4) * q->b, -(j + (b + 0.5) / 4) * q->b);
                if (cell >= 0) { sum += gs_sim_conc(s)[cell]; cnt++; }
            }
        if (!cnt) continue;
        if (c) c[k] = sum / cnt;
        num += (sum / cnt - cbar) * (sum / cnt - cbar);
        n++;
    }
    return n ? num / n / (cbar * (1 - cbar)) : NAN;
}

static int read_json_file(const char *path, cJSON **out)
{
    return cli_read_json(path, " (run granseg dem calibrate first)", out);
}

static double getn(const cJSON *j, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, k);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* The sampling-noise floor of a frame's Id: the same grains at the same
 * places with their (type, radius) pairs shuffled, i.e. a perfectly random
 * mixture seen through the same cells.  The same permutation (by index; the
 * dump is sorted by id) in every frame, so a relabelled grain keeps its
 * label as it moves and the time average keeps the real correlations. */
static void shuffle_labels(dem_frame *f, unsigned long long *st)
{
    for (long i = f->n - 1; i > 0; i--) {
        *st ^= *st << 13;
        *st ^= *st >> 7;
        *st ^= *st << 17;
        long j = (long)(*st % (unsigned long long)(i + 1));
        int t = f->type[i];
        double r = f->r[i];
        f->type[i] = f->type[j];
        f->r[i] = f->r[j];
        f->type[j] = t;
        f->r[j] = r;
    }
}

/* Project the model's field onto the coarse grid: area-weighted means. */
static void project(const gs_sim *fine, const long *map, size_t ncg, double *out, double *wa)
{
    size_t n = gs_sim_ncells(fine);
    const double *c = gs_sim_conc(fine), *a = gs_sim_area(fine);
    for (size_t k = 0; k < ncg; k++) out[k] = wa[k] = 0;
    for (size_t k = 0; k < n; k++)
        if (map[k] >= 0) {
            out[map[k]] += a[k] * c[k];
            wa[map[k]] += a[k];
        }
    for (size_t k = 0; k < ncg; k++) out[k] = wa[k] > 0 ? out[k] / wa[k] : NAN;
}

static double id_of(const gs_sim *g, const double *c, double cbar)
{
    size_t n = gs_sim_ncells(g);
    const double *a = gs_sim_area(g);
    double num = 0, den = 0;
    for (size_t k = 0; k < n; k++)
        if (isfinite(c[k])) {
            num += a[k] * (c[k] - cbar) * (c[k] - cbar);
            den += a[k];
        }
    return den > 0 ? num / den / (cbar * (1 - cbar)) : NAN;
}

static int draw_compare(const char *dir, const idrows *r, double T, const double *zs,
                        const double *cd, const double *cm, int nz, double eps)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/compare.png", dir);
    plot_page pg;
    if (page_open(&pg, path, 1100, 480) != 0) return -1;
    double *rot = malloc((size_t)r->n * sizeof *rot);
    if (!rot) { page_close(&pg); return -1; }
    for (int k = 0; k < r->n; k++) rot[k] = r->v[C_T][k] / T;
    plot_series se[8] = {
        {rot, r->v[C_DEM], r->n, {0.85, 0.2, 0.15}, 0, 0, "DEM, streamline cells"},
        {rot, r->v[C_NOISE], r->n, {0.85, 0.2, 0.15}, 2, 0, "its noise floor (random labels)"},
        {rot, r->v[C_CG], r->n, {0.1, 0.3, 0.8}, 0, 0, "model, same cells"},
        {rot, r->v[C_SQDEM], r->n, {0.95, 0.6, 0.1}, 0, 0, "DEM, 2 dl squares"},
        {rot, r->v[C_SQNOISE], r->n, {0.95, 0.6, 0.1}, 2, 0, "its noise floor"},
        {rot, r->v[C_SQMODEL], r->n, {0.2, 0.65, 0.3}, 0, 0, "model, 2 dl squares"},
        {rot, r->v[C_BLO], r->n, {0.4, 0.4, 0.4}, 2, 0, "model's band (own grid)"},
        {rot, r->v[C_BHI], r->n, {0.4, 0.4, 0.4}, 2, 0, NULL},
    };
    plot_chart ch;
    plot_chart_init(&ch);
    ch.title = "Id against rotations";
    ch.xlabel = "rotations";
    ch.ylabel = "Id";
    ch.s = se; ch.ns = 8; ch.legend = 1; ch.font = 11;
    plot_chart_draw(pg.cr, &ch, 0, 0, 560, 480);
    plot_series sp[2] = {
        {cd, zs, nz, {0.85, 0.2, 0.15}, 0, 0, "DEM"},
        {cm, zs, nz, {0.1, 0.3, 0.8}, 0, 0, "model"},
    };
    plot_mark mk = {-eps, 0, {0.3, 0.3, 0.3}};
    plot_chart_init(&ch);
    ch.title = "c along x = 0, steady window (dashed: z = -\u03b5)";
    ch.xlabel = "c (small particles)";
    ch.ylabel = "z/R\u2080";
    ch.xmin = 0; ch.xmax = 1; ch.ymin = -1; ch.ymax = 0;
    ch.s = sp; ch.ns = 2; ch.legend = 3; ch.font = 12;
    ch.marks = &mk; ch.nmarks = 1;
    plot_chart_draw(pg.cr, &ch, 560, 0, 540, 480);
    free(rot);
    return page_close(&pg);
}

static const char *compare_usage =
    "usage: granseg dem compare DIR [--calibration FILE] [--from ROT] [--dump DUMP]...\n"
    "         [--timestep S] [--start-step N] [--out ODIR] [--fit-s] [--no-figures] [--quiet]\n"
    "         [--json]\n"
    "Runs the model with the calibrated delta0 and D (and S, measured or from the\n"
    "closure) from a mixed start and writes ODIR [DIR/compare]/{id.csv,slice.csv,field.csv,\n"
    "compare.json,compare.png}: Id(t) of both, c along x = 0 and the RMS difference\n"
    "of the steady fields (time-averaged over the window, default the last rotation),\n"
    "with a band of model runs at the ends of delta0's and D's uncertainty and at the\n"
    "other surface definitions.  --dump as for dem calibrate; --timestep and\n"
    "--start-step default to the ones calibration.json records, else dem.json's.\n"
    "  --fit-s             also find the S (Lambda) whose model fits the DEM's\n"
    "                      time-averaged field best (about 17 more model runs)\n"
    "  --quiet             print nothing on success\n"
    "  --json              print the result (compare.json's object) on stdout\n";

/* Everything `dem compare` works with. */
enum { NZMAX = 200, NBAND = 8 };
typedef struct {
    const char *dir, *calf, *outd;
    const char *spec[MAXSPEC];
    int nspec, tgiven; /* tgiven: --timestep 1, --start-step 2 */
    int nojson;        /* DIR has no dem.json: the case from calibration.json */
    double from_r;     /* --from in rotations, NAN if not given */
    int figures, quiet, json;
    dem_case c;
    double from, to, T;
    char cpath[4200], odir[4200];
    /* the model, and the coarse grid the DEM grains are counted on */
    gs_derived dv;
    double cbar;
    dem_map m;
    dem_geom geom;                       /* the drum frame calibration.json records */
    gs_sim *band[NBAND];                 /* the prediction band's model runs */
    gs_params p0;                        /* the central model's parameters */
    int fit_s;                           /* --fit-s: the S whose model fits the steady field */
    double lambda_fit, S_fit, rms_fit;
    int fit_evals;
    double band_delta0[NBAND], band_D[NBAND];
    int nband;
    gs_sim *s, *g;
    size_t nf, ng;
    long *map;                           /* model cell -> coarse cell */
    double *vs, *vl, *cm, *wa, *cdem;    /* one frame */
    double *avs, *avl, *acm, *avsn, *avln; /* summed over the window */
    dem_frame sh;                        /* the frame with shuffled labels */
    squares sq;
    int nsq;
    double *qs, *ql, *qsn, *qln;
    /* the slice at x = 0: bins one large diameter deep, two wide */
    int NZ;
    double half;
    double zs[NZMAX], sl_s[NZMAX], sl_v[NZMAX], sl_m[NZMAX], cd[NZMAX], cmz[NZMAX];
    /* per frame, and the window */
    idrows rows;
    int nwin;
    double sumocc;
    long nocc;
    double tw, tmodel;
    /* results */
    double rms, id_dem_steady, id_mod_steady, slice_rms, id_noise_steady, wm[NCOL];
} cmp_state;

static int compare_args(cmp_state *w, int argc, char **argv)
{
    if (argc < 4 || strncmp(argv[3], "--", 2) == 0) {
        cli_msg("dem compare needs a directory first (see granseg dem compare --help)");
        return EXIT_USAGE;
    }
    w->dir = argv[3];
    w->figures = 1;
    char jp[4200];
    struct stat st;
    snprintf(jp, sizeof jp, "%s/dem.json", w->dir);
    w->nojson = stat(jp, &st) != 0; /* then the case comes from calibration.json */
    if (w->nojson) dem_case_default(&w->c);
    else if (dem_case_load(w->dir, &w->c) != 0) return EXIT_USAGE;
    w->from_r = NAN;
    for (int i = 4; i < argc; i++) {
        const char *v;
        int rc = 0;
        if ((v = cli_opt_value(argc, argv, &i, "--calibration"))) w->calf = v;
        else if ((v = cli_opt_value(argc, argv, &i, "--from"))) rc = cli_real("--from", v, &w->from_r);
        else if ((v = cli_opt_value(argc, argv, &i, "--dump"))) rc = add_spec(w->spec, &w->nspec, v, "--dump");
        else if ((v = cli_opt_value(argc, argv, &i, "--out"))) w->outd = v;
        else if (time_flag(argc, argv, &i, &w->c, &rc, &w->tgiven)) v = NULL;
        else if (strcmp(argv[i], "--no-figures") == 0) w->figures = 0;
        else if (strcmp(argv[i], "--fit-s") == 0) w->fit_s = 1;
        else if (strcmp(argv[i], "--quiet") == 0) w->quiet = 1;
        else if (strcmp(argv[i], "--json") == 0) w->json = 1;
        else {
            cli_msg("unknown option '%s' for dem compare", argv[i]);
            return EXIT_USAGE;
        }
        if (rc || cli_missing(v)) return EXIT_USAGE;
    }
    return 0;
}

/* The prediction band's members: delta0 and D at the ends of their
 * uncertainty (the larger of the fit's and the blocks' standard error; the
 * four corners), and each other surface definition's delta0 and D. */
static void band_members(cmp_state *w, const cJSON *cj, const gs_physical *ph)
{
    double ed = fmax(getn(cj, "delta0_err"), getn(cj, "delta0_block_err"));
    double eD = fmax(getn(cj, "D_err"), getn(cj, "D_block_err"));
    w->nband = 0;
    if (isfinite(ed) && isfinite(eD) && ed > 0 && eD >= 0)
        for (int a = -1; a <= 1; a += 2)
            for (int b = -1; b <= 1; b += 2)
                if (ph->delta0 + a * ed > 0 && ph->diffusivity + b * eD > 0) {
                    w->band_delta0[w->nband] = ph->delta0 + a * ed;
                    w->band_D[w->nband] = ph->diffusivity + b * eD;
                    w->nband++;
                }
    const cJSON *defs = cJSON_GetObjectItemCaseSensitive(cj, "surface_definitions");
    for (int q = 1; q < cJSON_GetArraySize(defs) && w->nband < NBAND; q++) {
        const cJSON *d = cJSON_GetArrayItem(defs, q);
        double d0 = getn(d, "delta0"), D = getn(d, "D");
        if (d0 > 0 && D > 0) {
            w->band_delta0[w->nband] = d0;
            w->band_D[w->nband] = D;
            w->nband++;
        }
    }
}

/* The calibration, the model parameters it gives, the model and the coarse
 * grid; an exit code. */
static int compare_model(cmp_state *w)
{
    if (w->calf) snprintf(w->cpath, sizeof w->cpath, "%s", w->calf);
    else snprintf(w->cpath, sizeof w->cpath, "%s/calibration.json", w->dir);
    cJSON *cj;
    if (read_json_file(w->cpath, &cj) != 0) return EXIT_USAGE;
    gs_physical ph;
    gs_physical_default(&ph);
    w->cbar = 0.5;
    int hasS = 0;
    cJSON_Delete(cj);
    if (dem_calibration_load(w->cpath, &ph, &w->cbar, &hasS) != 0) return EXIT_USAGE;
    read_json_file(w->cpath, &cj);
    if (w->nojson) { /* the case the calibration used */
        w->c.ds = ph.ds;
        w->c.dl = ph.dl;
        w->c.radius = ph.radius;
        w->c.omega = ph.omega;
    }
    w->T = 2 * CLI_PI / w->c.omega;
    default_window(&w->c, &w->from, &w->to);
    double wf = getn(cj, "window_from_s");
    if (w->nojson && isfinite(wf)) w->from = wf; /* the calibration's window */
    if (!isnan(w->from_r)) w->from = w->from_r * w->T;
    dem_map m = {getn(cj, "alpha"), getn(cj, "surface_offset"), w->c.radius};
    w->m = m;
    /* the times the calibration used, unless given here */
    double cdt = getn(cj, "dt"), cst = getn(cj, "start_step");
    if (!(w->tgiven & 1) && cdt > 0) w->c.dt = cdt;
    if (!(w->tgiven & 2) && cst >= 0 && cst == floor(cst)) w->c.settle_steps = (long)cst;
    dem_geom_default(&w->geom);
    geom_from_json(cj, &w->geom); /* absent: granseg's own frame */
    if (dem_geom_setup(&w->geom) != 0) {
        cJSON_Delete(cj);
        return EXIT_USAGE;
    }
    band_members(w, cj, &ph);
    cJSON_Delete(cj);
    if (!isfinite(m.alpha) || !isfinite(m.h)) {
        cli_msg("%s lacks alpha and surface_offset", w->cpath);
        return EXIT_USAGE;
    }
    ph.mean = w->cbar;
    char msg[256];
    if (gs_physical_derive(&ph, &w->dv, msg, sizeof msg) != GS_OK) {
        cli_msg("%s", msg);
        return EXIT_USAGE;
    }
    gs_params p;
    gs_params_default(&p);
    p.lambda = w->dv.lambda;
    p.pe = w->dv.pe;
    p.eps = w->dv.eps;
    p.mean = w->cbar;
    w->p0 = p;
    if (gs_sim_new(&p, &w->s) != GS_OK || dem_grid_new(w->dv.eps, w->c.radius, w->c.dl, &w->g) != GS_OK) {
        cli_msg("cannot set up the model (eps = %g, Lambda = %g, Pe = %g)", w->dv.eps,
                w->dv.lambda, w->dv.pe);
        return EXIT_RUNTIME;
    }
    for (int q = 0; q < w->nband; q++) {
        gs_physical bp = ph;
        bp.delta0 = w->band_delta0[q];
        bp.diffusivity = w->band_D[q];
        gs_derived bd;
        gs_params pb = p;
        if (gs_physical_derive(&bp, &bd, msg, sizeof msg) != GS_OK) continue;
        pb.lambda = bd.lambda;
        pb.pe = bd.pe;
        pb.eps = bd.eps;
        if (gs_sim_new(&pb, &w->band[q]) != GS_OK) w->band[q] = NULL;
    }
    return 0;
}

/* The arrays, the squares and the slice bins; an exit code. */
static int compare_alloc(cmp_state *w)
{
    size_t nf = w->nf = gs_sim_ncells(w->s), ng = w->ng = gs_sim_ncells(w->g);
    w->map = malloc(nf * sizeof *w->map);
    w->vs = calloc(ng, sizeof *w->vs);
    w->vl = calloc(ng, sizeof *w->vl);
    w->avs = calloc(ng, sizeof *w->avs);
    w->avl = calloc(ng, sizeof *w->avl);
    w->cm = malloc(ng * sizeof *w->cm);
    w->wa = malloc(ng * sizeof *w->wa);
    w->acm = calloc(ng, sizeof *w->acm);
    w->cdem = malloc(ng * sizeof *w->cdem);
    w->avsn = calloc(ng, sizeof *w->avsn);
    w->avln = calloc(ng, sizeof *w->avln);
    if (sq_init(&w->sq, 2 * w->c.dl / w->c.radius) != 0) return EXIT_RUNTIME;
    w->nsq = w->sq.nx * w->sq.nz;
    size_t nsq = (size_t)w->nsq;
    w->qs = calloc(nsq, sizeof *w->qs);
    w->ql = calloc(nsq, sizeof *w->ql);
    w->qsn = calloc(nsq, sizeof *w->qsn);
    w->qln = calloc(nsq, sizeof *w->qln);
    if (!w->qs || !w->ql || !w->qsn || !w->qln) return EXIT_RUNTIME;
    w->NZ = (int)lround(w->c.radius / w->c.dl);
    if (w->NZ < 8) w->NZ = 8;
    if (w->NZ > NZMAX) w->NZ = NZMAX;
    if (!w->map || !w->vs || !w->vl || !w->avs || !w->avl || !w->cm || !w->wa || !w->acm ||
        !w->cdem || !w->avsn || !w->avln)
        return EXIT_RUNTIME;
    for (size_t k = 0; k < nf; k++)
        w->map[k] = gs_sim_locate(w->g, gs_sim_xc(w->s)[k], gs_sim_zc(w->s)[k]);
    for (int q = 0; q < w->NZ; q++) w->zs[q] = -(q + 0.5) / w->NZ;
    w->half = w->c.dl / w->c.radius;
    return 0;
}

/* One frame at t: Id of the DEM (and of its shuffled labels, the noise
 * floor) and of the model run to t, on the coarse grid and on squares. */
static int compare_frame(cmp_state *w, const dem_frame *f, double t)
{
    size_t ng = w->ng;
    const dem_map *m = &w->m;
    memset(w->vs, 0, ng * sizeof *w->vs);
    memset(w->vl, 0, ng * sizeof *w->vl);
    long nin = dem_coarse_add(w->g, f, m, w->vs, w->vl);
    double occ;
    double idd = dem_cells_id(w->g, w->vs, w->vl, w->cbar, w->cdem, &occ);
    if (dem_frame_copy(&w->sh, f) != 0) return EXIT_RUNTIME;
    unsigned long long seed = 88172645463325252ULL; /* the same permutation every frame: labels follow grains */
    shuffle_labels(&w->sh, &seed);
    double *ns_ = w->cm, *nl_ = w->wa; /* scratch */
    memset(ns_, 0, ng * sizeof *ns_);
    memset(nl_, 0, ng * sizeof *nl_);
    dem_coarse_add(w->g, &w->sh, m, ns_, nl_);
    double idn = dem_cells_id(w->g, ns_, nl_, w->cbar, NULL, NULL);
    double t0 = cli_now();
    if (gs_sim_run_to(w->s, t * w->c.omega) != GS_OK) {
        cli_msg("the model run failed");
        return EXIT_RUNTIME;
    }
    project(w->s, w->map, ng, w->cm, w->wa);
    gs_diag dg;
    gs_sim_diag(w->s, &dg);
    for (int k = 0; k < w->nsq; k++) w->qs[k] = w->ql[k] = w->qsn[k] = w->qln[k] = 0;
    sq_add(&w->sq, f, m, w->qs, w->ql);
    sq_add(&w->sq, &w->sh, m, w->qsn, w->qln);
    double lo = dg.id, hi = dg.id; /* the band: the model's Id over its members */
    for (int q = 0; q < w->nband; q++) {
        if (!w->band[q]) continue;
        if (gs_sim_run_to(w->band[q], t * w->c.omega) != GS_OK) {
            cli_msg("a model run of the prediction band failed");
            return EXIT_RUNTIME;
        }
        gs_diag bd;
        gs_sim_diag(w->band[q], &bd);
        lo = fmin(lo, bd.id);
        hi = fmax(hi, bd.id);
    }
    w->tmodel += cli_now() - t0;
    double row[NCOL] = {t, idd, id_of(w->g, w->cm, w->cbar), dg.id, idn,
                        sq_id(&w->sq, w->qs, w->ql, w->cbar, NULL),
                        sq_id(&w->sq, w->qsn, w->qln, w->cbar, NULL),
                        sq_model(&w->sq, w->s, w->cbar, NULL), lo, hi};
    if (idrow_add(&w->rows, row) != 0) return EXIT_RUNTIME;
    w->sumocc += (double)nin / (f->n > 0 ? (double)f->n : 1);
    w->nocc++;
    return 0;
}

/* A frame of the window: summed volumes, model field and the x = 0 slice. */
static void compare_window_add(cmp_state *w, const dem_frame *f)
{
    int NZ = w->NZ;
    double half = w->half;
    w->nwin++;
    dem_coarse_add(w->g, &w->sh, &w->m, w->avsn, w->avln);
    for (size_t k = 0; k < w->ng; k++) {
        w->avs[k] += w->vs[k];
        w->avl[k] += w->vl[k];
        w->acm[k] += isfinite(w->cm[k]) ? w->cm[k] : 0;
    }
    for (long i = 0; i < f->n; i++) {
        double x, z;
        dem_to_model(&w->m, f->x[i], f->z[i], &x, &z);
        x /= w->c.radius;
        z /= w->c.radius;
        int q = (int)floor(-z * NZ);
        if (fabs(x) > half || q < 0 || q >= NZ) continue;
        double v = f->r[i] * f->r[i] * f->r[i];
        if (f->type[i] == 1) w->sl_s[q] += v;
        if (f->type[i] == 1 || f->type[i] == 2) w->sl_v[q] += v;
    }
    for (int q = 0; q < NZ; q++) { /* model: mean over 5 x 5 points of the bin */
        double sum = 0;
        int cnt = 0;
        for (int a = 0; a < 5; a++)
            for (int b = 0; b < 5; b++) {
                long k = gs_sim_locate(w->s, half * (2 * (a + 0.5) / 5 - 1), -(q + (b + 0.5) / 5) / NZ);
                if (k >= 0) { sum += gs_sim_conc(w->s)[k]; cnt++; }
            }
        w->sl_m[q] += cnt ? sum / cnt : NAN;
    }
}

/* Every frame of the dump set from t = 0, in time order; an exit code. */
static int compare_frames(cmp_state *w)
{
    dem_set set;
    if (open_set(&set, w->dir, w->spec, w->nspec) != 0) return EXIT_USAGE;
    dem_frame f = {0};
    int rc = 0;
    for (int k = 0; !rc && k < set.n; k++) {
        double t = frame_time(&w->c, set.fr[k].step);
        if (t < -1e-9) continue;
        if (dem_set_read(&set, k, &f) != 0) {
            rc = EXIT_USAGE;
            break;
        }
        dem_frame_to_drum(&w->geom, &f);
        rc = compare_frame(w, &f, t);
        if (!rc && t >= w->from - 1e-9) compare_window_add(w, &f);
    }
    dem_frame_free(&f);
    dem_set_free(&set);
    if (!rc && w->nwin == 0) {
        cli_msg("no frames in the window (from %.4g s of rotation)", w->from);
        rc = EXIT_USAGE;
    }
    return rc;
}

/* The steady fields (DEM from the summed volumes, the model time-averaged),
 * their RMS difference, and the window means of the rows. */
static void compare_steady(cmp_state *w)
{
    size_t ng = w->ng;
    int nwin = w->nwin;
    w->id_noise_steady = dem_cells_id(w->g, w->avsn, w->avln, w->cbar, NULL, NULL);
    w->id_dem_steady = dem_cells_id(w->g, w->avs, w->avl, w->cbar, w->cdem, NULL);
    for (size_t k = 0; k < ng; k++) w->cm[k] = w->acm[k] / nwin;
    w->id_mod_steady = id_of(w->g, w->cm, w->cbar);
    const double *a = gs_sim_area(w->g);
    double num = 0, den = 0;
    for (size_t k = 0; k < ng; k++)
        if (isfinite(w->cdem[k])) {
            num += a[k] * (w->cdem[k] - w->cm[k]) * (w->cdem[k] - w->cm[k]);
            den += a[k];
        }
    w->rms = den > 0 ? sqrt(num / den) : NAN;
    double sn = 0, sd = 0;
    for (int q = 0; q < w->NZ; q++) {
        w->cd[q] = w->sl_v[q] > 0 ? w->sl_s[q] / w->sl_v[q] : NAN;
        w->cmz[q] = w->sl_m[q] / nwin;
        if (isfinite(w->cd[q]) && isfinite(w->cmz[q])) {
            sn += (w->cd[q] - w->cmz[q]) * (w->cd[q] - w->cmz[q]);
            sd += 1;
        }
    }
    w->slice_rms = sd > 0 ? sqrt(sn / sd) : NAN;
    const idrows *rows = &w->rows;
    int nm = 0;
    for (int q = 0; q < NCOL; q++) w->wm[q] = 0;
    for (int k = 0; k < rows->n; k++)
        if (rows->v[C_T][k] >= w->from - 1e-9) {
            for (int q = 0; q < NCOL; q++) w->wm[q] += rows->v[q][k];
            nm++;
        }
    for (int q = 0; q < NCOL; q++) w->wm[q] = nm ? w->wm[q] / nm : NAN;
}

/* The area-weighted RMS of c_DEM - c_model over the window's time-averaged
 * fields, with the model at Lambda (the other parameters the central run's);
 * NAN if the model fails. */
static double lambda_rms(const cmp_state *w, double lambda, double *out, double *wa, double *acc)
{
    gs_params p = w->p0;
    p.lambda = lambda;
    gs_sim *s;
    if (gs_sim_new(&p, &s) != GS_OK) return NAN;
    if (gs_sim_ncells(s) != w->nf) {
        gs_sim_free(s);
        return NAN;
    }
    size_t ng = w->ng;
    for (size_t k = 0; k < ng; k++) acc[k] = 0;
    int n = 0;
    for (int r = 0; r < w->rows.n; r++) {
        double t = w->rows.v[C_T][r];
        if (t < w->from - 1e-9) continue;
        if (gs_sim_run_to(s, t * w->c.omega) != GS_OK) {
            gs_sim_free(s);
            return NAN;
        }
        project(s, w->map, ng, out, wa);
        for (size_t k = 0; k < ng; k++) acc[k] += isfinite(out[k]) ? out[k] : 0;
        n++;
    }
    gs_sim_free(s);
    const double *a = gs_sim_area(w->g);
    double num = 0, den = 0;
    for (size_t k = 0; n > 0 && k < ng; k++)
        if (isfinite(w->cdem[k])) {
            double d = w->cdem[k] - acc[k] / n;
            num += a[k] * d * d;
            den += a[k];
        }
    return den > 0 ? sqrt(num / den) : NAN;
}

/* --fit-s: the Lambda (so S = S_model Lambda / Lambda_model, Lambda being
 * proportional to S) whose model best fits the DEM's time-averaged field,
 * golden-section search on ln Lambda over a factor 10 either way, the
 * central run's Lambda among the points tried; an exit code. */
static int compare_fit_s(cmp_state *w)
{
    w->lambda_fit = w->S_fit = w->rms_fit = NAN;
    w->fit_evals = 0;
    if (!w->fit_s) return 0;
    size_t ng = w->ng;
    double *out = malloc(ng * sizeof *out), *wa = malloc(ng * sizeof *wa), *acc = malloc(ng * sizeof *acc);
    if (!out || !wa || !acc) {
        free(out); free(wa); free(acc);
        return EXIT_RUNTIME;
    }
    double l0 = w->dv.lambda, best = lambda_rms(w, l0, out, wa, acc), bl = l0;
    int ne = 1;
    const double gr = 0.5 * (sqrt(5.0) - 1);
    double a = log(l0) - log(10.0), b = log(l0) + log(10.0);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    double f1 = lambda_rms(w, exp(x1), out, wa, acc), f2 = lambda_rms(w, exp(x2), out, wa, acc);
    ne += 2;
    for (int it = 0; it < 14 && isfinite(f1) && isfinite(f2); it++) {
        if (f1 < best) best = f1, bl = exp(x1);
        if (f2 < best) best = f2, bl = exp(x2);
        if (f1 < f2) {
            b = x2; x2 = x1; f2 = f1;
            x1 = b - gr * (b - a);
            f1 = lambda_rms(w, exp(x1), out, wa, acc);
        } else {
            a = x1; x1 = x2; f1 = f2;
            x2 = a + gr * (b - a);
            f2 = lambda_rms(w, exp(x2), out, wa, acc);
        }
        ne++;
    }
    if (isfinite(f1) && f1 < best) best = f1, bl = exp(x1);
    if (isfinite(f2) && f2 < best) best = f2, bl = exp(x2);
    free(out); free(wa); free(acc);
    if (!isfinite(best)) {
        cli_msg("--fit-s: the model runs failed");
        return EXIT_RUNTIME;
    }
    w->lambda_fit = bl;
    w->S_fit = w->dv.S * bl / l0;
    w->rms_fit = best;
    w->fit_evals = ne;
    if (bl <= l0 / 9.5 || bl >= l0 * 9.5)
        cli_msg("warning: --fit-s: the best Lambda, %.4g, is at the end of the range searched "
                "(%.4g to %.4g): the DEM's field is not the model's steady state at any S "
                "nearby (too short a run?)", bl, l0 / 10, l0 * 10);
    return 0;
}

/* DIR/compare/{id.csv,slice.csv,field.csv}; an exit code. */
static int compare_csv(const cmp_state *w)
{
    const char *odir = w->odir;
    const idrows *rows = &w->rows;
    atomic_file af;
    if (afile_open(&af, odir, "id.csv") != 0) return EXIT_RUNTIME;
    fputs("time_s,rotation,Id_dem,Id_model_dem_grid,Id_model,Id_dem_noise,Id_sq_dem,"
          "Id_sq_noise,Id_sq_model,Id_model_band_lo,Id_model_band_hi\n", af.fp);
    for (int k = 0; k < rows->n; k++) {
        fprintf(af.fp, "%.6g,%.6g", rows->v[C_T][k], rows->v[C_T][k] / w->T);
        for (int q = 1; q < NCOL; q++) fprintf(af.fp, ",%.6g", rows->v[q][k]);
        fputc('\n', af.fp);
    }
    if (afile_commit(&af) != 0) return EXIT_RUNTIME;
    if (afile_open(&af, odir, "slice.csv") != 0) return EXIT_RUNTIME;
    fputs("z_over_R0,c_dem,c_model\n", af.fp);
    for (int q = 0; q < w->NZ; q++) fprintf(af.fp, "%.6g,%.6g,%.6g\n", w->zs[q], w->cd[q], w->cmz[q]);
    if (afile_commit(&af) != 0) return EXIT_RUNTIME;
    if (afile_open(&af, odir, "field.csv") != 0) return EXIT_RUNTIME;
    fputs("x_over_R0,z_over_R0,area,c_dem,c_model\n", af.fp);
    for (size_t k = 0; k < w->ng; k++)
        fprintf(af.fp, "%.6g,%.6g,%.6g,%.6g,%.6g\n", gs_sim_xc(w->g)[k], gs_sim_zc(w->g)[k],
                gs_sim_area(w->g)[k], w->cdem[k], w->cm[k]);
    return afile_commit(&af) != 0 ? EXIT_RUNTIME : 0;
}

/* DIR/compare/compare.json; an exit code. */
/* The result of the comparison as compare.json's object. */
static cJSON *compare_obj(const cmp_state *w)
{
    const gs_derived *dv = &w->dv;
    const idrows *rows = &w->rows;
    const double *wm = w->wm;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "granseg_version", gs_version());
    cJSON_AddStringToObject(j, "calibration", w->cpath);
    struct { const char *k; double v; } q[] = {
        {"eps", dv->eps}, {"Lambda", dv->lambda}, {"Pe", dv->pe}, {"LambdaPe", dv->lambda_pe},
        {"S", dv->S}, {"S_from_closure", dv->S_from_closure}, {"D", dv->D}, {"mean", w->cbar},
        {"window_from_s", w->from}, {"frames_in_window", w->nwin},
        {"Id_dem_steady", w->id_dem_steady}, {"Id_model_steady_dem_grid", w->id_mod_steady},
        {"Id_dem_noise_steady", w->id_noise_steady},
        {"Id_dem_window_mean", wm[C_DEM]}, {"Id_dem_noise_window_mean", wm[C_NOISE]},
        {"Id_model_dem_grid_window_mean", wm[C_CG]},
        {"square_side", w->sq.b * w->c.radius},
        {"Id_sq_dem_window_mean", wm[C_SQDEM]}, {"Id_sq_noise_window_mean", wm[C_SQNOISE]},
        {"Id_sq_model_window_mean", wm[C_SQMODEL]},
        {"Id_dem_first", rows->n ? rows->v[C_DEM][0] : NAN},
        {"Id_dem_last", rows->n ? rows->v[C_DEM][rows->n - 1] : NAN},
        {"Id_model_last", rows->n ? rows->v[C_MODEL][rows->n - 1] : NAN},
        {"Id_model_band_lo_last", rows->n ? rows->v[C_BLO][rows->n - 1] : NAN},
        {"Id_model_band_hi_last", rows->n ? rows->v[C_BHI][rows->n - 1] : NAN},
        {"band_members", w->nband},
        {"Lambda_fit", w->lambda_fit}, {"S_fit", w->S_fit}, {"rms_field_fit", w->rms_fit},
        {"fit_evaluations", w->fit_evals},
        {"rms_field", w->rms}, {"rms_slice", w->slice_rms},
        {"grid_cells", (double)w->ng}, {"grains_located", w->nocc ? w->sumocc / (double)w->nocc : NAN},
        {"model_seconds", w->tmodel}, {"wall_seconds", cli_now() - w->tw},
    };
    for (size_t k = 0; k < sizeof q / sizeof q[0]; k++)
        if (isfinite(q[k].v)) cli_json_add_number(j, q[k].k, q[k].v);
        else cJSON_AddNullToObject(j, q[k].k);
    return j;
}

static int compare_json(const cmp_state *w)
{
    cJSON *j = compare_obj(w);
    char *txt = cJSON_Print(j);
    cJSON_Delete(j);
    int rc = txt && write_text(w->odir, "compare.json", txt) == 0 ? 0 : EXIT_RUNTIME;
    free(txt);
    return rc;
}

/* The comparison on stdout. */
static void compare_print(const cmp_state *w)
{
    const gs_derived *dv = &w->dv;
    const idrows *rows = &w->rows;
    const double *wm = w->wm;
    printf("model: eps = %.4g, Lambda = %.4g, Pe = %.4g (Lambda Pe = %.4g), S = %.3g mm (%s), "
           "D = %.3g mm^2/s\n", dv->eps, dv->lambda, dv->pe, dv->lambda_pe, dv->S * 1e3,
           dv->S_from_closure ? "closure" : "measured", dv->D * 1e6);
    int e = rows->n - 1;
    printf("Id: DEM %.4f at t = 0 and %.4f at the end (noise floor %.4f); model %.4f at the end "
           "(%.4f on the DEM grid; band %.4f to %.4f over %d runs at the ends of delta0's and D's "
           "uncertainty and the other surface definitions)\n", rows->v[C_DEM][0],
           rows->v[C_DEM][e], rows->v[C_NOISE][e], rows->v[C_MODEL][e], rows->v[C_CG][e],
           rows->v[C_BLO][e], rows->v[C_BHI][e], w->nband);
    printf("on %.3g mm squares, window mean: Id DEM %.4f (noise floor %.4f), model %.4f\n",
           w->sq.b * w->c.radius * 1e3, wm[C_SQDEM], wm[C_SQNOISE], wm[C_SQMODEL]);
    printf("window (%d frames from %.3g rotations), per frame: Id DEM %.4f (noise floor of a "
           "random mixture %.4f), model on the DEM grid %.4f\n", w->nwin, w->from / w->T,
           wm[C_DEM], wm[C_NOISE], wm[C_CG]);
    printf("time-averaged fields on %zu cells: Id DEM %.4f (noise floor %.4f), model %.4f; RMS "
           "difference of c %.4f (field), %.4f (x = 0 slice)\n", w->ng, w->id_dem_steady,
           w->id_noise_steady, w->id_mod_steady, w->rms, w->slice_rms);
    if (w->fit_s)
        printf("--fit-s: Lambda = %.4g (S = %.3g mm, against %.3g mm used) fits the DEM's "
               "time-averaged field best, RMS difference of c %.4f (%.4f at the calibration's "
               "S; %d model runs)\n", w->lambda_fit, w->S_fit * 1e3, dv->S * 1e3, w->rms_fit,
               w->rms, w->fit_evals);
    printf("granseg: wrote %s/{id.csv,slice.csv,field.csv,compare.json%s}\n", w->odir,
           w->figures ? ",compare.png" : "");
}

static void compare_free(cmp_state *w)
{
    for (int k = 0; k < NCOL; k++) free(w->rows.v[k]);
    free(w->qs); free(w->ql); free(w->qsn); free(w->qln); free(w->sq.in);
    free(w->avsn); free(w->avln);
    free(w->map); free(w->vs); free(w->vl); free(w->avs); free(w->avl); free(w->cm); free(w->wa);
    free(w->acm); free(w->cdem);
    dem_frame_free(&w->sh);
    gs_sim_free(w->s);
    gs_sim_free(w->g);
    for (int q = 0; q < w->nband; q++) gs_sim_free(w->band[q]);
}

int dem_compare(int argc, char **argv)
{
    if (argc >= 4 && cli_is_help(argv[3])) {
        fputs(compare_usage, stdout);
        return 0;
    }
    static cmp_state w; /* large; one comparison per process */
    memset(&w, 0, sizeof w);
    int rc = compare_args(&w, argc, argv);
    if (!rc) rc = compare_model(&w);
    if (!rc) rc = compare_alloc(&w);
    w.tw = cli_now();
    if (!rc) rc = compare_frames(&w);
    if (!rc) {
        compare_steady(&w);
        rc = compare_fit_s(&w);
    }
    if (!rc) {
        if (w.outd) snprintf(w.odir, sizeof w.odir, "%s", w.outd);
        else snprintf(w.odir, sizeof w.odir, "%s/compare", w.dir);
        if (ensure_dir(w.odir) != 0) rc = EXIT_RUNTIME;
    }
    if (!rc) rc = compare_csv(&w);
    if (!rc) rc = compare_json(&w);
    if (!rc && w.figures &&
        draw_compare(w.odir, &w.rows, w.T, w.zs, w.cd, w.cmz, w.NZ, w.dv.eps) != 0)
        rc = EXIT_RUNTIME;
    if (rc || w.quiet) {
        /* nothing on stdout */
    } else if (w.json) {
        cJSON *j = compare_obj(&w);
        if (cli_json_print(j) != 0) rc = EXIT_RUNTIME;
        cJSON_Delete(j);
    } else {
        compare_print(&w);
    }
    compare_free(&w);
    return rc;
}
