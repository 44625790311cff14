/*
 * run.h -- `granseg run`: its options (run_opts.c), the time loop
 * (run_cmd.c), its output files (output.c: id.csv, fields.h5, run.json) and
 * the checkpoint that makes it resumable (checkpoint.c).  Layouts:
 * docs/formats.md.
 */
#ifndef GS_RUN_H
#define GS_RUN_H

#include "cli.h"

#define MAX_SNAP 256

/* Everything `granseg run` was asked to do. */
typedef struct {
    const char *cmd; /* "run" or "steady" (argv[1]), for messages and run.json */
    gs_params p;
    gs_physical ph;
    gs_derived d;
    int physical;
    double rotations, output_every, checkpoint_every;
    double snaps[MAX_SNAP];
    int nsnap, raster, quiet, figures;
    int force;    /* --force: run above the resource limits */
    int json;     /* --json: the result as one JSON object on stdout */
    int progress; /* PROGRESS_AUTO, _ON (--progress), _OFF (--no-progress) */
    const char *out;
    /* modulated flow */
    double eps_low, sched_period;
    int forcing, steps_given;
    /* resolution: the flags the user gave (RES_*), the account of the rest */
    unsigned res_given;
    int error_estimate;
    int refine;           /* --refine K: the chosen counts times K    [1] */
    char res_why[640];
    const char *schedule;
    gs_phase *phases;
    int nph;
    /* modulated rotation speed (physical inputs) */
    double om_amp, om_period, beta;
    int om_phases;
    const char *om_table;
    /* N species (--sizes, --fractions; nsp = 0: the bidisperse solver) */
    int nsp, nfrac;
    double sizes[GS_MAX_SPECIES], fracs[GS_MAX_SPECIES];
} run_opts;

/* Parse `granseg run` arguments (argv[2..]) into *o; -1 after a message.
 * On success o->phases is allocated (free with run_opts_free). */
int parse_run(int argc, char **argv, run_opts *o);
/* --sizes and --fractions (shared with granseg sweep): the lists into
 * sizes/fracs with their counts, then species_check: as many fractions as
 * sizes, each in (0, 1), summing to 1 within 1e-6 (made exact); -1 after a
 * message naming the value. */
int species_sizes(const char *v, double *sizes, int *nsp);
int species_fractions(const char *v, double *fracs, int *nfrac);
int species_check(int nsp, int nfrac, double *fracs);
void run_opts_free(run_opts *o);
/* A library message on stderr after prefix; one that starts "NAME = " names
 * a field, printed as the flag the user typed (omega_period ->
 * --omega-period).  msg is changed in place. */
void cli_lib_msg(const char *prefix, char *msg);
/* The help text of `granseg run` (and of `granseg --help`). */
void run_usage(FILE *fp);

int cmd_run(int argc, char **argv);
/* multi_cmd.c: `granseg run --sizes ...`, N species (o parsed from argv);
 * an exit code.  resume: `--resume DIR` with its checkpoint's attributes in
 * *ck (argv: the command line stored there), else NULL, NULL. */
typedef struct checkpoint checkpoint;
int run_multi(const run_opts *o, int argc, char **argv, const char *resume, checkpoint *ck);
/* `granseg steady` (steady_cmd.c): the steady state solved directly. */
int cmd_steady(int argc, char **argv);
void steady_usage(FILE *fp);

/* ---- output.c ---- */
typedef struct {
    int nsnap, cap;
    double *rotation;  /* nsnap */
    double *c;         /* nsnap x ncells */
    double *raster;    /* nsnap x rz x rx */
    int rx, rz;
} snapshots;

int snap_add(snapshots *sn, const gs_sim *s);
/* A snapshot of n values (the same n for all; no raster): the drum's field,
 * or the N species' c_1 .. c_N and dbar. */
int snap_add_row(snapshots *sn, double rotation, const double *c, size_t n);
void snap_free(snapshots *sn);

/* The id.csv rows of a run: rotation, t, Id, mass_rel_err, c_min, c_max
 * [, time_s][, Id_err] (layout: ID_TIME | ID_ERR, len = id_len(layout)). */
typedef struct {
    double *v;
    int n, cap, len;
    unsigned layout;
} rowbuf;

int row_add(rowbuf *rb, const gs_diag *d, double omega, double id_err);
int write_id_csv(const char *dir, const rowbuf *rb);
/* The text of run.json (cJSON_Print; the caller frees it); si: the steady
 * solver's account and rx its slowest mode (`granseg steady`; rx may be
 * NULL), both NULL for a run. */
char *run_json(const run_opts *o, const gs_sim *s, const gs_diag *d, const gs_idest *ie,
               const gs_steady_info *si, const gs_relax *rx, double tb, double ts, double to,
               int complete, const char *error);
int write_fields_h5(const char *dir, const gs_sim *s, const snapshots *sn,
                    const char *extra_json, size_t *nvert, size_t *ntopo);
/* fields.h5 of the other solvers (docs/formats.md): N species (snapshot
 * rows c_1 .. c_N, dbar; sizes and fractions as given, size_unit the
 * sizes' unit: "m" from physical lengths, else "1", ratios) and the
 * non-circular drum (snapshot rows c on its drum-frame cells). */
int write_fields_h5_species(const char *dir, const gs_msim *m, const double *sizes,
                            const char *size_unit, const double *fracs, const snapshots *sn,
                            const char *extra_json);
int write_fields_h5_drum(const char *dir, const gs_drum *d, const gs_params *p,
                         const char *shape_text, const snapshots *sn, const char *extra_json);
int write_run_json(const char *dir, const char *json);
/* fields.xmf: XDMF over fields.h5 (ParaView, VisIt): the cell polygons as a
 * mixed topology, c per cell, one grid per snapshot in a temporal
 * collection; nvert = the polygons' vertex count, ntopo the topology's. */
int write_fields_xmf(const char *dir, const gs_sim *s, const snapshots *sn, size_t nvert,
                     size_t ntopo);

/* ---- checkpoint.c ---- */
struct checkpoint {
    char *cmd;          /* the original argv joined by 0x1f */
    long nsteps, ncells;
    double mass0, *c;
    double *rows;       /* id.csv rows so far, nrows x rowlen */
    int nrows, rowlen;
    snapshots sn;
};

/* What a solver's checkpoint holds beside the rows and snapshots: its raw
 * state (circle: gs_sim_state; drum: its field; N species: all N fields),
 * step count, initial mass (N species: of species 1) and the length of a
 * snapshot row. */
typedef struct {
    const double *state;
    size_t nstate;
    long nsteps;
    double mass0;
    size_t snaplen;
} ckpt_state;
ckpt_state ckpt_state_sim(const gs_sim *s);
int ckpt_write(const char *dir, int argc, char **argv, const ckpt_state *cs, const double *rows,
               int nrows, int rowlen, const snapshots *sn);
/* The attributes: the command line, nsteps (>= 0) and mass0 (> 0); -1 after
 * a message.  The datasets are left to ckpt_read_data. */
int ckpt_read(const char *dir, checkpoint *ck);
/* The checkpoint's attributes against the rebuilt run (of `rotations`,
 * `total` steps, initial mass mass0; mass0 < 0: not checked): its step
 * within the run and, where given, the same initial mass to 1e-12; -1
 * after a message naming the directory. */
int ckpt_check_run(const checkpoint *ck, const char *dir, long total, double rotations,
                   double mass0);
/* What the rebuilt run needs of the datasets of its checkpoint. */
typedef struct {
    size_t state_max;     /* c: this many values, or 1 to this many (a modulated
                           * run's state is on the grid of its current phase,
                           * which gs_sim_restore checks exactly) */
    int state_exact;
    size_t ncells;        /* snap_c: snapshots x ncells */
    int rz, rx;           /* snap_raster: snapshots x rz x rx (rx = 0: none) */
    int rowlen, rows_min, rows_max; /* rows: rows_min to rows_max x rowlen */
    int snap_min, snap_max; /* snapshots taken by nsteps */
} ckpt_shape;
/* The datasets into *ck, each checked against *w before it is read; -1
 * after a message naming the dataset, its shape and the one expected. */
int ckpt_read_data(const char *dir, checkpoint *ck, const ckpt_shape *w);
void ckpt_free(checkpoint *ck);

#endif
