/*
 * io_file.c -- output files of every command written under a temporary name
 * in their directory and renamed into place once complete, so that a file
 * that exists is never half written; the output directory itself; and the
 * rows of id.csv, written alike by `run` and `sweep --case-output`.
 */
#include <errno.h>
#include <fcntl.h>
#include <sys/file.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

int afile_open(atomic_file *af, const char *dir, const char *name)
{
    snprintf(af->path, sizeof af->path, "%s/%s", dir, name);
    snprintf(af->tmp, sizeof af->tmp, "%s/.%s.tmp.%ld", dir, name, (long)getpid());
    af->fp = fopen(af->tmp, "w");
    if (!af->fp) {
        cli_msg("cannot write %s: %s", af->tmp, strerror(errno));
        return -1;
    }
    return 0;
}

int afile_commit(atomic_file *af)
{
    FILE *fp = af->fp;
    af->fp = NULL;
    int bad = fflush(fp) != 0 || ferror(fp) || fsync(fileno(fp)) != 0;
    if (fclose(fp) != 0) bad = 1;
    if (bad || rename(af->tmp, af->path) != 0) {
        cli_msg("cannot write %s: %s", af->path, strerror(errno));
        unlink(af->tmp);
        return -1;
    }
    return 0;
}

void afile_abort(atomic_file *af)
{
    if (af->fp) fclose(af->fp);
    af->fp = NULL;
    unlink(af->tmp);
}

int ensure_dir(const char *dir)
{
    char buf[4096];
    if (strlen(dir) == 0 || strlen(dir) >= sizeof buf) {
        cli_msg("--out: '%s' is not a usable directory name", dir);
        return -1;
    }
    strcpy(buf, dir);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
            cli_msg("--out: cannot create directory %s: %s", buf, strerror(errno));
            return -1;
        }
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
        cli_msg("--out: cannot create directory %s: %s", buf, strerror(errno));
        return -1;
    }
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode)) {
        cli_msg("--out: %s is not a directory", buf);
        return -1;
    }
    if (access(buf, W_OK | X_OK) != 0) {
        cli_msg("--out: directory %s cannot be written: %s", buf, strerror(errno));
        return -1;
    }
    return 0;
}

/* ---- id.csv rows ---- */

int id_len(unsigned layout)
{
    return ID_COLS + !!(layout & ID_TIME) + !!(layout & ID_ERR);
}

void id_row(const gs_diag *d, double omega, double id_err, unsigned layout, double *r)
{
    r[0] = d->t / TWO_PI;
    r[1] = d->t;
    r[2] = d->id;
    r[3] = d->mass_rel_err;
    r[4] = d->c_min;
    r[5] = d->c_max;
    int k = ID_COLS;
    if (layout & ID_TIME) r[k++] = d->t / omega;
    if (layout & ID_ERR) r[k] = id_err;
}

void id_csv_header(FILE *fp, unsigned layout)
{
    fprintf(fp, "rotation,t,Id,mass_rel_err,c_min,c_max%s%s\n",
            layout & ID_TIME ? ",time_s" : "", layout & ID_ERR ? ",Id_err" : "");
}

void id_csv_row(FILE *fp, const double *r, unsigned layout)
{
    fprintf(fp, "%.10g,%.10g,%.10g,%.6e,%.10g,%.10g", r[0], r[1], r[2], r[3], r[4], r[5]);
    int k = ID_COLS;
    if (layout & ID_TIME) fprintf(fp, ",%.10g", r[k++]);
    if (layout & ID_ERR) fprintf(fp, ",%.3e", r[k]);
    fputc('\n', fp);
}

int dir_lock(const char *dir)
{
    /* flock on the directory itself: no lock file left behind, released
     * when the process ends however it ends */
    int fd = open(dir, O_RDONLY | O_DIRECTORY);
    if (fd < 0) {
        cli_msg("--out: cannot open %s: %s", dir, strerror(errno));
        return -1;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        cli_msg("--out: another granseg run or steady is writing to %s (use another --out)",
                dir);
        close(fd);
        return -1;
    }
    return 0; /* fd kept open: the lock lasts as long as the process */
}
