/*
 * sweep.h -- `granseg sweep`: the case list, one case's run to steady state,
 * the journal that makes a sweep resumable, and the MPI distribution.
 * Internal to the command-line tool; the layouts are in docs/formats.md and
 * the behaviour in docs/sweeps.md.
 */
#ifndef GS_SWEEP_H
#define GS_SWEEP_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

#include "cli.h"
#include "granseg.h"

/* One case: the model parameters (with the sweep's resolution) and, when the
 * case came from physical inputs, those inputs. */
typedef struct {
    gs_params p;
    int physical;
    gs_physical ph;
    gs_shape shape;        /* GS_SHAPE_CIRCLE: the circular solver */
    const char *shape_text; /* as given ("circle" by default); kept in the
                             * sw_opts's texts, which the cases share */
} sw_case;

typedef struct {
    /* cases */
    sw_case *cases;
    size_t ncases;
    uint64_t hash;         /* of the case list and the result-changing settings */
    gs_params base;        /* defaults and resolution shared by every case */
    /* steady state and run length */
    double tol;            /* relative change of Id per rotation       [2e-4] */
    int window;            /* consecutive calm rotations                 [2] */
    int min_rot, max_rot;  /* rotations at least / at most          [4, 60] */
    double output_every;   /* id.csv interval of --case-output, rotations */
    /* execution */
    int threads;           /* cases in parallel (0 = all cores)          */
    int progress;          /* 1 force, 0 auto (terminal), -1 never       */
    int quiet, json;       /* the final line: none (--quiet), JSON (--json) */
    int case_output;       /* write DIR/cases/NNNNNN/id.csv              */
    int share_plans;       /* one gs_plan per eps and resolution         */
    int fresh;             /* discard an existing journal                */
    int retry_failed;      /* run failed cases of the journal again      */
    unsigned res_given;    /* RES_* counts given; the rest from each case */
    int error_estimate;    /* Id_err from companion runs                 [1] */
    int refine;            /* --refine K: each case's chosen counts x K  [1] */
    int steady;            /* --steady: Id_steady solved directly (no t_steady) */
    int force;             /* --force: above the case-count and build-time limits */
    int law;               /* --law's kind (GS_LAW_*); its g(c) is in base.law */
    int shaped;            /* a case has a non-circular shape: summary.csv's
                            * shape column, the drum solver for those cases */
    int drum_grid;         /* --grid: drum cells across the circumradius [100] */
    const char *shape;     /* --shape: every case's, unless the file has a column */
    /* N species of every case (--sizes, --fractions; nsp = 0: bidisperse) */
    int nsp, nfrac, mean_given;
    double sizes[GS_MAX_SPECIES], fracs[GS_MAX_SPECIES];
    double kappa[GS_MAX_SPECIES * GS_MAX_SPECIES];
    const char *out;
    char **texts;          /* the cases' shape texts, each once (sw_free) */
    int ntexts;
} sw_opts;

/* The outcome of one case. */
typedef struct {
    double id, id_err, t_steady, rotations, mass_err, cmin, cmax, wall;
    char status[16];       /* ok, not_steady, failed */
    char reason[160];
} sw_result;

/* ---- sweep_cases.c: options and the case list ---- */
/* Parse `granseg sweep` arguments (argv[2..]); -1 after a message. */
int sw_parse(int argc, char **argv, sw_opts *o);
/* The help text of `granseg sweep`. */
void sweep_usage(FILE *fp);
void sw_free(sw_opts *o);

/* ---- sweep.c: running cases ---- */
typedef struct sw_plans sw_plans;
sw_plans *sw_plans_new(void);
void sw_plans_free(sw_plans *pc);
/* Run case k to steady state (or the cap).  Returns 0 when finished (ok,
 * not_steady or failed: see r->status), 1 when abandoned because of sw_stop. */
int sw_run_case(const sw_opts *o, size_t k, sw_plans *pc, sw_result *r);
/* Summary row of case k (ends with '\n'); returns its length. */
size_t sw_format_row(const sw_opts *o, size_t k, const sw_result *r, char *buf,
                     size_t len);
#define SW_ROW_MAX 1024

/* ---- sweep_journal.c: DIR/cases.done and DIR/summary.csv ---- */
typedef struct {
    int fd;
    char **rows;           /* ncases; NULL = not finished */
    size_t ndone, nfailed;
} sw_journal;

/* Open (or create) DIR/cases.done, load the finished rows.  After a message:
 * -1 when it belongs to another case list (and --fresh is not given), -2 on
 * an I/O error. */
int sw_journal_open(sw_journal *j, const sw_opts *o);
/* Append one finished row (single write + fsync) and keep it. */
int sw_journal_add(sw_journal *j, const sw_opts *o, size_t k, const char *row);
/* Index of a row's case when it is a well-formed row of this case list. */
long sw_row_index(const sw_opts *o, const char *row);
void sw_journal_close(sw_journal *j, const sw_opts *o);
/* Rewrite DIR/summary.csv from the rows (temp file + rename). */
int sw_write_summary(const sw_journal *j, const sw_opts *o);
extern const char sw_summary_header[];

/* ---- sweep_driver.c: shared by the local and the MPI driver ---- */
/* Set by SIGTERM / SIGINT: stop handing out cases, abandon those in flight. */
extern volatile sig_atomic_t sw_stop;
void sw_install_signals(void);
int sw_default_threads(const sw_opts *o);
/* Sort case indices longest (estimated) first. */
void sw_order(const sw_opts *o, size_t *todo, size_t n);
/* Write summary.csv and tell how the sweep ended; the exit status (0, 1 a
 * case failed or I/O, 3 interrupted). */
int sw_finish(sw_journal *j, const sw_opts *o, int interrupted);
/* The final line on stdout (text, JSON or nothing): ncases, done now and
 * before (from the journal), ranks (1: no MPI), wall seconds. */
void sw_report(const sw_opts *o, size_t now, size_t before, int ranks, double seconds);
/* The progress line on stderr (cli_progress, counting cases). */
typedef struct {
    size_t done;
    cli_progress line;
} sw_progress;
void sw_progress_init(sw_progress *pg, const sw_opts *o, size_t total, size_t done0);
void sw_progress_tick(sw_progress *pg, int force);
void sw_progress_end(sw_progress *pg);

/* ---- sweep_mpi.c ---- */
/* 1 when started by mpirun (and the MPI path is built). */
int sw_mpi_launched(void);
/* The whole sweep under MPI; returns the exit code. */
int sw_mpi_main(int argc, char **argv);

/* ---- sweep_cmd.c ---- */
int cmd_sweep(int argc, char **argv);

#endif
