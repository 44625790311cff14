/*
 * checkpoint.c -- the full state of a `granseg run` in DIR/checkpoint.h5,
 * written atomically (temporary file, then rename): the command line it was
 * started with, the step count, the initial mass, the field, the id.csv rows
 * and the snapshots so far; of the circular, the drum's and the N-species
 * solver alike (ckpt_state: what each one's state is).  It is read in two steps: the attributes (the
 * command line gives the grid), then, once the run is rebuilt, the datasets,
 * each checked against the shape the run needs before anything is allocated
 * from it.  `granseg run --resume DIR` re-parses the stored
 * command line, restores the state and continues; the solver is
 * deterministic, so the resumed run writes the same id.csv and fields.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "io_h5.h"
#include "run.h"

#define CKPT_FORMAT 1

/* ---- the input files a run reads by path ------------------------------------
 * --resume parses the stored command line again, so it reads these files
 * again: the checkpoint keeps a hash of each (attribute "inputs": per file
 * option 0x1f path 0x1f hash 0x1e), and a resume whose file is gone or
 * changed is refused instead of continuing another run. */
static const char *const input_opts[] = {"--schedule", "--omega-table", "--calibration",
                                         "--shape"};

/* FNV-1a of a file's bytes: 0, or -1 when it cannot be read (errno). */
static int file_hash(const char *path, unsigned long long *h)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return -1;
    unsigned long long x = 1469598103934665603ULL;
    unsigned char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, fp)) > 0)
        for (size_t k = 0; k < n; k++) {
            x ^= buf[k];
            x *= 1099511628211ULL;
        }
    int bad = ferror(fp);
    fclose(fp);
    if (bad) return -1;
    *h = x;
    return 0;
}

/* The next input file named in argv from *i on (--opt PATH, --opt=PATH,
 * --shape file:PATH): 1 with *opt and *path set, 0 when none is left. */
static int next_input(int argc, char **argv, int *i, const char **opt, const char **path)
{
    for (; *i < argc; (*i)++)
        for (size_t k = 0; k < sizeof input_opts / sizeof *input_opts; k++) {
            const char *o = input_opts[k], *a = argv[*i], *v = NULL;
            size_t n = strlen(o);
            if (strcmp(a, o) == 0 && *i + 1 < argc) v = argv[*i + 1];
            else if (strncmp(a, o, n) == 0 && a[n] == '=') v = a + n + 1;
            if (!v) continue;
            if (k == 3) { /* --shape: only a drum from a file */
                if (strncmp(v, "file:", 5) != 0) continue;
                v += 5;
            }
            *opt = o;
            *path = v;
            (*i)++;
            return 1;
        }
    return 0;
}

/* The "inputs" text of argv (the hashes of the files as they are now), or
 * NULL out of memory.  The first text made for an argv is kept, so that
 * every checkpoint of a run records the files it started with. */
static const char *inputs_text(int argc, char **argv)
{
    static char *kept;
    static char **kept_argv;
    if (kept && kept_argv == argv) return kept;
    size_t len = 1;
    for (int i = 0; i < argc; i++) len += strlen(argv[i]) + 24;
    char *t = calloc(len, 1);
    if (!t) return NULL;
    const char *opt, *path;
    int i = 0;
    while (next_input(argc, argv, &i, &opt, &path)) {
        unsigned long long h = 0;
        if (file_hash(path, &h) != 0) continue; /* the run has already said so */
        size_t a = strlen(t);
        snprintf(t + a, len - a, "%s\x1f%s\x1f%016llx\x1e", opt, path, h);
    }
    free(kept);
    kept = t;
    kept_argv = argv;
    return kept;
}

/* Each input file of a checkpoint's text as it was: 0, or -1 after a message. */
static int inputs_check(const char *text, const char *dir)
{
    const char *p = text;
    while (*p) {
        const char *e = strchr(p, '\x1e');
        if (!e) break;
        char rec[4200];
        size_t n = (size_t)(e - p) < sizeof rec - 1 ? (size_t)(e - p) : sizeof rec - 1;
        memcpy(rec, p, n);
        rec[n] = 0;
        p = e + 1;
        char *a = strchr(rec, '\x1f'), *b = a ? strchr(a + 1, '\x1f') : NULL;
        if (!b) continue;
        *a = *b = 0;
        unsigned long long h = 0, want = strtoull(b + 1, NULL, 16);
        if (file_hash(a + 1, &h) != 0) {
            cli_msg("--resume: the run in %s read %s %s, which cannot be read now (%s); a relative "
                    "path is taken from the directory granseg runs in: resume from the one the "
                    "run started in", dir, rec, a + 1, strerror(errno));
            return -1;
        }
        if (h != want) {
            cli_msg("--resume: %s %s has changed since the run in %s started: restore it, or "
                    "start the run again (without --resume)", rec, a + 1, dir);
            return -1;
        }
    }
    return 0;
}

int ckpt_check_run(const checkpoint *ck, const char *dir, long total, double rotations,
                   double mass0)
{
    if (ck->nsteps > total) {
        cli_msg("--resume: the checkpoint in %s is at step %ld, past the end of its run (step %ld, "
                "%.4g rotations): damaged, or not this run's", dir, ck->nsteps, total, rotations);
        return -1;
    }
    if (mass0 >= 0 && !(fabs(ck->mass0 - mass0) <= 1e-12 * mass0)) {
        cli_msg("--resume: the checkpoint in %s has initial mass %.17g, its run %.17g: not this "
                "run's", dir, ck->mass0, mass0);
        return -1;
    }
    return 0;
}

ckpt_state ckpt_state_sim(const gs_sim *s)
{
    ckpt_state cs;
    cs.state = gs_sim_state(s, &cs.nstate);
    cs.nsteps = gs_sim_steps(s);
    cs.mass0 = gs_sim_mass0(s);
    cs.snaplen = gs_sim_ncells(s);
    return cs;
}

int ckpt_write(const char *dir, int argc, char **argv, const ckpt_state *cs, const double *rows,
               int nrows, int rowlen, const snapshots *sn)
{
    hid_t f = h5mem_create();
    if (f < 0) {
        cli_msg("cannot create an HDF5 file in memory");
        return -1;
    }
    size_t len = 1;
    for (int i = 0; i < argc; i++) len += strlen(argv[i]) + 1;
    char *cmd = calloc(len, 1);
    int bad = !cmd;
    for (int i = 0; cmd && i < argc; i++) {
        strcat(cmd, argv[i]);
        if (i + 1 < argc) strcat(cmd, "\x1f");
    }
    if (cmd) bad |= h5_attr_write_str(f, "argv", cmd) != 0;
    free(cmd);
    const char *in = inputs_text(argc, argv);
    bad |= !in || h5_attr_write_str(f, "inputs", in) != 0;
    int fmt = CKPT_FORMAT;
    long nst = cs->nsteps;
    double m0 = cs->mass0;
    bad |= 0 != h5_attr_write(f, "format", H5T_NATIVE_INT, &fmt);
    bad |= 0 != h5_attr_write(f, "nsteps", H5T_NATIVE_LONG, &nst);
    bad |= 0 != h5_attr_write(f, "mass0", H5T_NATIVE_DOUBLE, &m0);
    hsize_t n = cs->nstate, nb = cs->snaplen;
    bad |= 0 != h5_write(f, "c", H5T_NATIVE_DOUBLE, 1, &n, cs->state);
    hsize_t rd[2] = {(hsize_t)nrows, (hsize_t)rowlen};
    bad |= 0 != h5_write(f, "rows", H5T_NATIVE_DOUBLE, 2, rd, rows);
    hsize_t k = (hsize_t)sn->nsnap, sd[2] = {k, nb}, r3[3] = {k, (hsize_t)sn->rz, (hsize_t)sn->rx};
    bad |= 0 != h5_write(f, "snap_rotation", H5T_NATIVE_DOUBLE, 1, &k, sn->rotation);
    bad |= 0 != h5_write(f, "snap_c", H5T_NATIVE_DOUBLE, 2, sd, sn->c);
    if (sn->rx > 0) bad |= 0 != h5_write(f, "snap_raster", H5T_NATIVE_DOUBLE, 3, r3, sn->raster);
    return h5mem_commit(f, dir, "checkpoint.h5", bad);
}

/* 1 when DIR/run.json says the run is complete (read quietly: any failure
 * is 0). */
static int run_complete(const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/run.json", dir);
    cJSON *j;
    if (cli_read_json(path, NULL, &j) != 0) return 0;
    int done = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(j, "complete"));
    cJSON_Delete(j);
    return done;
}

static void ckpt_path(const char *dir, char *path, size_t len)
{
    snprintf(path, len, "%s/checkpoint.h5", dir);
}

int ckpt_read(const char *dir, checkpoint *ck)
{
    memset(ck, 0, sizeof *ck);
    char path[4096];
    ckpt_path(dir, path, sizeof path);
    if (access(path, R_OK) != 0) {
        if (run_complete(dir))
            cli_msg("--resume: the run in %s is complete (run.json): nothing to resume", dir);
        else
            cli_msg("--resume: no checkpoint in %s (was the run started with --checkpoint-every?)",
                    dir);
        return -1;
    }
    hid_t f = h5_open_read(path);
    if (f < 0) {
        cli_msg("--resume: %s is not a readable checkpoint", path);
        return -1;
    }
    int fmt = 0;
    int bad = h5_attr_read(f, "format", H5T_NATIVE_INT, &fmt) != 0 || fmt != CKPT_FORMAT;
    bad |= h5_attr_read(f, "nsteps", H5T_NATIVE_LONG, &ck->nsteps) != 0;
    bad |= h5_attr_read(f, "mass0", H5T_NATIVE_DOUBLE, &ck->mass0) != 0;
    bad |= !(ck->cmd = h5_attr_read_str(f, "argv"));
    char *in = bad ? NULL : h5_attr_read_str(f, "inputs"); /* absent before session 16 */
    H5Fclose(f);
    if (bad) {
        cli_msg("--resume: checkpoint %s is incomplete or of another version", path);
        free(in);
        ckpt_free(ck);
        return -1;
    }
    int changed = in && inputs_check(in, dir) != 0;
    free(in);
    if (changed) {
        ckpt_free(ck);
        return -1;
    }
    if (ck->nsteps < 0 || !(ck->mass0 > 0 && ck->mass0 < HUGE_VAL)) {
        cli_msg("--resume: checkpoint %s is damaged: nsteps = %ld, mass0 = %.17g (need nsteps >= 0, "
                "0 < mass0 < inf)", path, ck->nsteps, ck->mass0);
        ckpt_free(ck);
        return -1;
    }
    return 0;
}

/* Dataset name of rank `rank` when each dimension i is from lo[i] to hi[i]:
 * the shape is checked before the data are read (and allocated).  A new
 * array with its dimensions in dims, or NULL after a message naming the
 * dataset, its shape and the one this run needs. */
static double *read_checked(hid_t f, const char *path, const char *name, int rank,
                            const hsize_t *lo, const hsize_t *hi, hsize_t *dims)
{
    char got[96] = "missing", exp[128] = "";
    int found = h5_dims(f, name, rank, dims) == 0, ok = found;
    if (found) snprintf(got, sizeof got, "of shape ");
    for (int i = 0; i < rank; i++) {
        ok = ok && dims[i] >= lo[i] && dims[i] <= hi[i];
        size_t a = strlen(got), b = strlen(exp);
        const char *x = i ? " x " : "";
        if (found) snprintf(got + a, sizeof got - a, "%s%llu", x, (unsigned long long)dims[i]);
        if (lo[i] == hi[i]) snprintf(exp + b, sizeof exp - b, "%s%llu", x, (unsigned long long)lo[i]);
        else snprintf(exp + b, sizeof exp - b, "%s(%llu to %llu)", x, (unsigned long long)lo[i],
                      (unsigned long long)hi[i]);
    }
    double *v = ok ? h5_read_doubles(f, name, rank, dims) : NULL;
    if (!ok)
        cli_msg("--resume: checkpoint %s is damaged: dataset '%s' is %s (of rank %d), this run "
                "needs %s", path, name, got, rank, exp);
    else if (!v)
        cli_msg("--resume: checkpoint %s is damaged: dataset '%s' cannot be read", path, name);
    return v;
}

int ckpt_read_data(const char *dir, checkpoint *ck, const ckpt_shape *w)
{
    char path[4096];
    ckpt_path(dir, path, sizeof path);
    hid_t f = h5_open_read(path);
    if (f < 0) {
        cli_msg("--resume: %s is not a readable checkpoint", path);
        return -1;
    }
    hsize_t lo[3], hi[3], d1[1], d2[2], d3[3], k = 0;
    int bad = 0;
    lo[0] = w->state_exact ? w->state_max : 1;
    hi[0] = w->state_max;
    if (!(ck->c = read_checked(f, path, "c", 1, lo, hi, d1))) bad = 1;
    else ck->ncells = (long)d1[0];
    lo[0] = (hsize_t)(w->rows_min > 1 ? w->rows_min : 1), hi[0] = (hsize_t)w->rows_max, lo[1] = hi[1] = (hsize_t)w->rowlen;
    if (!bad && !(ck->rows = read_checked(f, path, "rows", 2, lo, hi, d2))) bad = 1;
    else if (!bad) { ck->nrows = (int)d2[0]; ck->rowlen = (int)d2[1]; }
    lo[0] = (hsize_t)w->snap_min, hi[0] = (hsize_t)w->snap_max;
    if (!bad && !(ck->sn.rotation = read_checked(f, path, "snap_rotation", 1, lo, hi, d1))) bad = 1;
    else if (!bad) k = d1[0];
    lo[0] = hi[0] = k, lo[1] = hi[1] = w->ncells;
    if (!bad && !(ck->sn.c = read_checked(f, path, "snap_c", 2, lo, hi, d2))) bad = 1;
    if (!bad && w->rx > 0) {
        lo[0] = hi[0] = k, lo[1] = hi[1] = (hsize_t)w->rz, lo[2] = hi[2] = (hsize_t)w->rx;
        if (!(ck->sn.raster = read_checked(f, path, "snap_raster", 3, lo, hi, d3))) bad = 1;
    }
    H5Fclose(f);
    ck->sn.nsnap = ck->sn.cap = (int)k;
    ck->sn.rz = w->rx > 0 ? w->rz : 0;
    ck->sn.rx = w->rx > 0 ? w->rx : 0;
    for (hsize_t q = 0; !bad && q < k; q++)
        if (!(ck->sn.rotation[q] >= 0 && ck->sn.rotation[q] < HUGE_VAL)) {
            cli_msg("--resume: checkpoint %s is damaged: snapshot %llu is at rotation %g", path,
                    (unsigned long long)q, ck->sn.rotation[q]);
            bad = 1;
        }
    return bad ? -1 : 0;
}

void ckpt_free(checkpoint *ck)
{
    free(ck->cmd);
    free(ck->c);
    free(ck->rows);
    snap_free(&ck->sn);
    memset(ck, 0, sizeof *ck);
}
