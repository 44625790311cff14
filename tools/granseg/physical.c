/*
 * physical.c -- physical control parameters on the command line: numbers
 * with unit suffixes, `granseg params`, and the JSON block shared with
 * `granseg run`.
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params.h"

int phys_flag(int argc, char **argv, int *i, gs_physical *ph, unsigned *seen)
{
    static const struct { const char *flag; int kind; size_t off; unsigned bit; } tab[] = {
        {"--ds", Q_LENGTH, offsetof(gs_physical, ds), PH_DS},
        {"--dl", Q_LENGTH, offsetof(gs_physical, dl), PH_DL},
        {"--radius", Q_LENGTH, offsetof(gs_physical, radius), PH_RADIUS},
        {"--omega", Q_RATE, offsetof(gs_physical, omega), PH_OMEGA},
        {"--delta0", Q_LENGTH, offsetof(gs_physical, delta0), PH_DELTA0},
        {"--diffusivity", Q_DIFF, offsetof(gs_physical, diffusivity), PH_DIFFUSIVITY},
        {"--diffusion-constant", Q_PLAIN, offsetof(gs_physical, diffusion_constant), PH_DCONST},
        {"--gravity", Q_PLAIN, offsetof(gs_physical, gravity), PH_GRAVITY},
        {"--percolation-length", Q_LENGTH, offsetof(gs_physical, percolation_length), PH_PERCOLATION},
        {"--rho-s", Q_PLAIN, offsetof(gs_physical, rho_s), PH_RHO_S},
        {"--rho-l", Q_PLAIN, offsetof(gs_physical, rho_l), PH_RHO_L},
        {"--density-constant", Q_PLAIN, offsetof(gs_physical, density_constant), PH_DENSCONST},
    };
    const char *dv = cli_opt_value(argc, argv, i, "--densities");
    if (dv) { /* --densities RHO_S,RHO_L: the pair of --rho-s and --rho-l */
        double r[2];
        int n = 0;
        if (cli_list("--densities", dv, r, 2, &n) != 0) return -1;
        if (n != 2) {
            cli_msg("--densities '%s': give two densities RHO_S,RHO_L in kg/m^3 (the values "
                    "of --rho-s and --rho-l), e.g. 2500,7800", dv);
            return -1;
        }
        if (*seen & (PH_RHO_S | PH_RHO_L)) {
            cli_msg("--densities and --rho-s/--rho-l give the same thing: use one");
            return -1;
        }
        ph->rho_s = r[0];
        ph->rho_l = r[1];
        *seen |= PH_RHO_S | PH_RHO_L | PH_DENSITIES;
        return 1;
    }
    for (size_t k = 0; k < sizeof tab / sizeof tab[0]; k++) {
        const char *v = cli_opt_value(argc, argv, i, tab[k].flag);
        if (v && (*seen & PH_DENSITIES) && (tab[k].bit & (PH_RHO_S | PH_RHO_L))) {
            cli_msg("--densities and --rho-s/--rho-l give the same thing: use one");
            return -1;
        }
        if (!v) continue;
        double *dst = (double *)((char *)ph + tab[k].off);
        int rc = tab[k].kind == Q_PLAIN ? cli_real(tab[k].flag, v, dst)
                                         : cli_quantity(tab[k].flag, v, tab[k].kind, dst);
        if (rc) return -1;
        *seen |= tab[k].bit;
        return 1;
    }
    return 0;
}

int cli_law(const char *v, gs_physical *ph, double *law)
{
    if (cli_missing(v)) return -1;
    double a[4] = {0, 0, 0, 0};
    int n = 0, kind;
    const char *list = NULL;
    if (strcmp(v, "size") == 0) kind = GS_LAW_SIZE;
    else if (strcmp(v, "density") == 0) kind = GS_LAW_DENSITY;
    else if (strncmp(v, "size-density:", 13) == 0) kind = GS_LAW_SIZE_DENSITY, list = v + 13;
    else if (strncmp(v, "poly:", 5) == 0) kind = GS_LAW_POLY, list = v + 5;
    else kind = GS_LAW_POLY, list = v; /* G0,G1,... as before */
    if (strcmp(v, "size-density") == 0) {
        cli_msg("--law size-density needs its coefficients: size-density:A,B (the large grains "
                "rise at gamma_dot ds (1 - c_l)(A + B c_l); granseg has no defaults, "
                "docs/model.md s.12)");
        return -1;
    }
    if (list) {
        if (cli_list("--law", list, a, 4, &n) != 0) return -1;
        if (kind == GS_LAW_SIZE_DENSITY && n != 2) {
            cli_msg("--law '%s': size-density takes two coefficients A,B", v);
            return -1;
        }
        if (n < 1) {
            cli_msg("--law '%s': give size, density, size-density:A,B, or 1 to 4 coefficients "
                    "G0,G1,G2,G3 of g(c)", v);
            return -1;
        }
    }
    if (kind == GS_LAW_SIZE_DENSITY && gs_law_named(kind, a, law) != GS_OK) {
        cli_msg("--law '%s': A + B = %g and B = %g must lie in -1000 .. 1000", v, a[0] + a[1], a[1]);
        return -1;
    }
    if (kind == GS_LAW_POLY) memcpy(law, a, sizeof a); /* checked with the parameters */
    else if (kind != GS_LAW_SIZE_DENSITY) gs_law_named(kind, NULL, law);
    ph->law = kind;
    ph->law_coef[0] = kind == GS_LAW_SIZE_DENSITY ? a[0] : 0;
    ph->law_coef[1] = kind == GS_LAW_SIZE_DENSITY ? a[1] : 0;
    return 0;
}

const char *cli_law_name(int kind)
{
    switch (kind) {
    case GS_LAW_SIZE: return "size";
    case GS_LAW_DENSITY: return "density";
    case GS_LAW_SIZE_DENSITY: return "size-density";
    }
    return "poly";
}

/* The flags a law needs beyond the five; -1 after a message. */
static int law_flags(gs_physical *ph, unsigned seen)
{
    if (ph->law == GS_LAW_DENSITY) {
        if (!(seen & PH_RHO_S) || !(seen & PH_RHO_L)) {
            cli_msg("missing %s (--law density needs --rho-s and --rho-l, kg/m^3)",
                    !(seen & PH_RHO_S) ? "--rho-s" : "--rho-l");
            return -1;
        }
        if (!(seen & (PH_DENSCONST | PH_PERCOLATION))) {
            cli_msg("missing --density-constant (--law density takes S_D = C_D d ln(rho_h/rho_l) "
                    "with C_D from your mixture, or a measured --percolation-length S_D; "
                    "granseg has no default: docs/model.md s.12)");
            return -1;
        }
    } else if (seen & PH_DENSCONST) {
        cli_msg("--density-constant is used only by --law density");
        return -1;
    }
    if (ph->law == GS_LAW_SIZE_DENSITY && (seen & PH_PERCOLATION)) {
        cli_msg("--percolation-length is not used by --law size-density (its length is ds; "
                "A and B carry the rest)");
        return -1;
    }
    if ((seen & PH_RHO_S) != ((seen & PH_RHO_L) ? PH_RHO_S : 0)) {
        cli_msg("give both --rho-s and --rho-l, or neither");
        return -1;
    }
    return 0;
}

int phys_finish(gs_physical *ph, unsigned seen, gs_derived *d)
{
    const char *need[] = {"--ds", "--dl", "--radius", "--omega", "--delta0"};
    const unsigned bit[] = {PH_DS, PH_DL, PH_RADIUS, PH_OMEGA, PH_DELTA0};
    if (ph->law == GS_LAW_DENSITY && (seen & PH_DS) && !(seen & PH_DL)) { /* dl = ds */
        ph->dl = ph->ds;
        seen |= PH_DL;
    }
    for (int k = 0; k < 5; k++)
        if (!(seen & bit[k])) {
            cli_msg("missing %s (the physical parameters need --ds, --dl, --radius, --omega "
                    "and --delta0)", need[k]);
            return -1;
        }
    if (law_flags(ph, seen) != 0) return -1;
    if ((seen & PH_DIFFUSIVITY) && (seen & PH_DCONST)) {
        cli_msg("give --diffusivity or --diffusion-constant, not both");
        return -1;
    }
    /* a given D of 0 would silently mean "use the closure": refused */
    if ((seen & PH_DIFFUSIVITY) && !(ph->diffusivity > 0)) {
        cli_msg("--diffusivity = %g is out of range: accepted > 0 (leave it out to use the "
                "closure D = C gamma_dot dbar^2, C = --diffusion-constant, default %g)",
                ph->diffusivity, ph->diffusion_constant);
        return -1;
    }
    char msg[256];
    if (gs_physical_derive(ph, d, msg, sizeof msg) != GS_OK) {
        cli_msg("%s", msg);
        return -1;
    }
    for (unsigned b = 1; b <= GS_WARN_LAST; b <<= 1)
        if (d->warnings & b) cli_msg("warning: %s", gs_warning_text(b));
    return 0;
}

static const char *regime(double fr)
{
    return fr < 1e-4 ? "slumping" : fr > 1e-2 ? "cataracting" : "continuous (rolling)";
}

cJSON *phys_json(const gs_physical *ph, const gs_derived *d)
{
    cJSON *j = cJSON_CreateObject(), *in = cJSON_CreateObject();
    cli_json_add_number(in, "ds", ph->ds);
    cli_json_add_number(in, "dl", ph->dl);
    cli_json_add_number(in, "radius", ph->radius);
    cli_json_add_number(in, "omega", ph->omega);
    cli_json_add_number(in, "delta0", ph->delta0);
    if (ph->diffusivity > 0) cli_json_add_number(in, "diffusivity", ph->diffusivity);
    else cli_json_add_number(in, "diffusion_constant", ph->diffusion_constant);
    if (ph->percolation_length > 0)
        cli_json_add_number(in, "percolation_length", ph->percolation_length);
    cli_json_add_number(in, "mean", ph->mean);
    cli_json_add_number(in, "gravity", ph->gravity);
    cli_json_add_number(in, "fill", ph->fill);
    cJSON_AddStringToObject(in, "law", cli_law_name(ph->law));
    if (ph->rho_s > 0) {
        cli_json_add_number(in, "rho_s", ph->rho_s);
        cli_json_add_number(in, "rho_l", ph->rho_l);
    }
    if (ph->law == GS_LAW_DENSITY && ph->density_constant > 0)
        cli_json_add_number(in, "density_constant", ph->density_constant);
    if (ph->law == GS_LAW_SIZE_DENSITY) {
        cli_json_add_number(in, "A", ph->law_coef[0]);
        cli_json_add_number(in, "B", ph->law_coef[1]);
    }
    cJSON_AddItemToObject(j, "inputs_SI", in);
    cJSON *g = cli_json_doubles(d->law, 4);
    cJSON_AddItemToObject(j, "law", g);
    if (d->c_star == d->c_star) cli_json_add_number(j, "c_star", d->c_star);
    else cJSON_AddNullToObject(j, "c_star");
    cli_json_add_number(j, "S", d->S);
    cJSON_AddBoolToObject(j, "S_from_closure", d->S_from_closure);
    cli_json_add_number(j, "delta0", ph->delta0);
    cli_json_add_number(j, "gamma_dot", d->gamma_dot);
    cli_json_add_number(j, "dbar", d->dbar);
    cli_json_add_number(j, "D", d->D);
    cJSON_AddBoolToObject(j, "D_from_closure", d->D_from_closure);
    cli_json_add_number(j, "eps", d->eps);
    cli_json_add_number(j, "Lambda", d->lambda);
    cli_json_add_number(j, "Pe", d->pe);
    cli_json_add_number(j, "LambdaPe", d->lambda_pe);
    cli_json_add_number(j, "Fr", d->froude);
    cJSON_AddStringToObject(j, "regime", regime(d->froude));
    cli_json_add_number(j, "layer_time", d->layer_time);
    cli_json_add_number(j, "surface_speed", d->surface_speed);
    cli_json_add_number(j, "rotation_period", d->rotation_period);
    cJSON *w = cJSON_CreateArray();
    for (unsigned b = 1; b <= GS_WARN_LAST; b <<= 1)
        if (d->warnings & b) cJSON_AddItemToArray(w, cJSON_CreateString(gs_warning_text(b)));
    cJSON_AddItemToObject(j, "warnings", w);
    return j;
}

static const char *params_help =
    "usage: granseg params --ds L --dl L --omega W --radius L --delta0 L\n"
    "                      [--diffusivity D | --diffusion-constant C] [--mean C] [--fill F]\n"
    "                      [--percolation-length L] [--gravity G] [--json] [--quiet]\n"
    "                      [--law size|density|size-density:A,B] [--rho-s RHO --rho-l RHO | --densities RS,RL]\n"
    "                      [--density-constant C_D]\n"
    "       --law density: equal sizes (--dl may be left out), species s of density\n"
    "       --rho-s, S_D = C_D d |ln(rho_s/rho_l)| (C_D required, or a measured\n"
    "       --percolation-length); --law size-density:A,B: the large grains rise at\n"
    "       gamma_dot ds (1 - c_l)(A + B c_l) (A, B required); densities in kg/m^3\n"
    "       granseg params --fit-delta0 W:D,W:D,... [--omega W0] [--json] [--quiet]\n"
    "                      (delta0 = delta0(W0) (omega/W0)^beta, least squares)\n"
    "lengths: m, cm, mm, um; rates: rad/s, rpm, rev/s; D: m2/s, cm2/s, mm2/s;\n"
    "a plain number is SI.  --json prints the result as one JSON object; --quiet\n"
    "prints nothing (the exit status says whether the inputs are valid).\n";

void params_usage(FILE *fp)
{
    fputs(params_help, fp);
}

/* granseg params --fit-delta0 W:D,W:D,... [--omega W0]: delta0 = delta_ref
 * (omega/W0)^beta by least squares (GSL), e.g. from DEM or video fits;
 * json 1: as JSON, -1: nothing (--quiet). */
static int fit_delta0(const char *list, double w0, int json)
{
    double w[64], d[64];
    int n = 0;
    char buf[4096];
    if (strlen(list) >= sizeof buf) {
        cli_msg("--fit-delta0: list too long");
        return EXIT_USAGE;
    }
    strcpy(buf, list);
    for (char *sv = NULL, *tok = strtok_r(buf, ",", &sv); tok; tok = strtok_r(NULL, ",", &sv)) {
        char *colon = strchr(tok, ':');
        if (!colon || n == 64) {
            cli_msg("--fit-delta0: '%s' is not OMEGA:DELTA0 (e.g. 0.5:8.47mm), at most 64", tok);
            return EXIT_USAGE;
        }
        *colon = 0;
        if (cli_quantity("--fit-delta0 omega", tok, Q_RATE, &w[n]) ||
            cli_quantity("--fit-delta0 delta0", colon + 1, Q_LENGTH, &d[n]))
            return EXIT_USAGE;
        n++;
    }
    if (!(w0 > 0)) w0 = w[0];
    double beta, dref, berr;
    if (n < 2 || gs_fit_power_law(w, d, n, w0, &beta, &dref, &berr) != GS_OK) {
        cli_msg("--fit-delta0: need at least two points with omega > 0 and delta0 > 0, at two "
                "speeds at least");
        return EXIT_USAGE;
    }
    if (json < 0) return 0;
    if (json) { /* every number round-trips (docs/formats.md) */
        cJSON *j = cJSON_CreateObject();
        if (j) {
            cli_json_add_number(j, "beta", beta);
            cli_json_add_number(j, "beta_err", berr);
            cli_json_add_number(j, "delta0_ref", dref);
            cli_json_add_number(j, "omega_ref", w0);
            cli_json_add_number(j, "n", n);
        }
        int bad = cli_json_print(j) != 0;
        cJSON_Delete(j);
        return bad ? EXIT_RUNTIME : 0;
    } else
        printf("delta0 = %.4g mm (omega / %.4g rad/s)^%.4f, beta +- %.4f (%d points, least squares "
               "on the logarithms)\n", dref * 1e3, w0, beta, berr, n);
    return 0;
}

int cmd_params(int argc, char **argv)
{
    gs_physical ph;
    gs_physical_default(&ph);
    unsigned seen = 0;
    int json = 0, quiet = 0;
    const char *fit = NULL;
    for (int i = 2; i < argc; i++) {
        const char *fv = cli_opt_value(argc, argv, &i, "--fit-delta0");
        if (fv) {
            if (cli_missing(fv)) return EXIT_USAGE;
            fit = fv;
            continue;
        }
        int rc = phys_flag(argc, argv, &i, &ph, &seen);
        if (rc < 0) return EXIT_USAGE;
        if (rc > 0) continue;
        const char *v;
        double g[4];
        if ((v = cli_opt_value(argc, argv, &i, "--law"))) {
            if (cli_law(v, &ph, g)) return EXIT_USAGE;
        } else if ((v = cli_opt_value(argc, argv, &i, "--mean"))) {
            if (cli_real("--mean", v, &ph.mean)) return EXIT_USAGE;
        } else if ((v = cli_opt_value(argc, argv, &i, "--fill"))) {
            if (cli_real("--fill", v, &ph.fill)) return EXIT_USAGE;
        } else if (strcmp(argv[i], "--json") == 0) json = 1;
        else if (strcmp(argv[i], "--quiet") == 0) quiet = 1;
        else {
            cli_msg("unknown option '%s' for params (see granseg params --help)", argv[i]);
            return EXIT_USAGE;
        }
    }
    if (fit) return fit_delta0(fit, (seen & PH_OMEGA) ? ph.omega : 0, quiet ? -1 : json);
    gs_derived d;
    if (phys_finish(&ph, seen, &d) != 0) return EXIT_USAGE;
    if (quiet) return 0;
    if (json) {
        cJSON *j = phys_json(&ph, &d);
        char *t = cJSON_Print(j);
        puts(t);
        free(t);
        cJSON_Delete(j);
        return 0;
    }
    printf("inputs:  ds = %.4g mm, dl = %.4g mm, R0 = %.4g mm, omega = %.4g rad/s, "
           "delta0 = %.4g mm, mean = %.4g, fill = %.4g\n", ph.ds * 1e3, ph.dl * 1e3,
           ph.radius * 1e3, ph.omega, ph.delta0 * 1e3, ph.mean, ph.fill);
    /* the formulas of the half-full drum, or of any fill (L the surface
     * half-chord, d the centre's height; docs/parameters.md) */
    int half = ph.fill == 0.5;
    double dc, L, area;
    gs_fill_chord(ph.fill, &dc, &L, &area);
    if (!half)
        printf("surface chord          L         = %.4g mm   (half-length; the centre %.4g mm "
               "%s it)\n", L * ph.radius * 1e3, fabs(dc) * ph.radius * 1e3,
               dc > 0 ? "above" : "below");
    if (ph.law == GS_LAW_DENSITY)
        printf("density segregation    S_D       = %.4g mm   (%s), rho_s/rho_l = %.4g\n",
               d.S * 1e3, d.S_from_closure ? "C_D d |ln(rho_s/rho_l)|" : "given", ph.rho_s / ph.rho_l);
    else if (ph.law == GS_LAW_SIZE_DENSITY)
    {
        printf("length in Lambda       ds        = %.4g mm   (size-density: A = %g, B = %g)\n",
               d.S * 1e3, ph.law_coef[0], ph.law_coef[1]);
        /* the ratios the fits of A and B are given against (docs/model.md s.12) */
        printf("size, density ratios   dl/ds     = %.4g", ph.dl / ph.ds);
        if (ph.rho_s > 0) printf(", rho_l/rho_s = %.4g\n", ph.rho_l / ph.rho_s);
        else printf(" (no --rho-s/--rho-l given)\n");
    }
    else
        printf("percolation length     S         = %.4g mm   (%s)\n", d.S * 1e3,
               d.S_from_closure ? "0.26 ds ln(dl/ds)" : "given");
    if (ph.law != GS_LAW_POLY && ph.law != GS_LAW_SIZE) {
        printf("segregation law        g(c)      = %.6g %+.6g c   (--law %s)\n", d.law[0], d.law[1],
               cli_law_name(ph.law));
        if (d.c_star == d.c_star)
            printf("no segregation at      c*        = %.6g   (g changes sign)\n", d.c_star);
    }
    printf("shear rate             gamma_dot = %.4g 1/s  (%s)\n", d.gamma_dot,
           half ? "omega (R0^2/delta0^2 - 1)" : "omega ((L^2 - 2 d delta0)/delta0^2 - 1)");
    printf("mean diameter          dbar      = %.4g mm   (c ds + (1 - c) dl)\n", d.dbar * 1e3);
    if (d.D_from_closure)
        printf("diffusion coefficient  D         = %.4g mm^2/s (C gamma_dot dbar^2, C = %g)\n",
               d.D * 1e6, ph.diffusion_constant);
    else
        printf("diffusion coefficient  D         = %.4g mm^2/s (given)\n", d.D * 1e6);
    printf("layer depth            eps       = %.4g      (delta0 / %s)\n", d.eps, half ? "R0" : "L");
    const char *sl = ph.law == GS_LAW_DENSITY ? "S_D" : ph.law == GS_LAW_SIZE_DENSITY ? "ds" : "S";
    printf("segregation/advection  Lambda    = %.4g      (%s %s)\n", d.lambda, sl,
           half ? "(1 - eps^2) / (R0 eps^3)" : "gamma_dot / (omega delta0)");
    printf("Peclet number          Pe        = %.4g      (omega delta0^2 / D)\n", d.pe);
    printf("segregation/diffusion  Lambda Pe = %.4g\n", d.lambda_pe);
    printf("Froude number          Fr        = %.4g      (omega^2 R0 / g): %s\n", d.froude,
           regime(d.froude));
    printf("layer crossing time              = %.4g s    (%s)\n", d.layer_time,
           half ? "pi eps / ((1 - eps^2) omega)" : "the streamline touching the layer bottom at x = 0");
    printf("surface speed at x = 0           = %.4g mm/s (%s)\n", d.surface_speed * 1e3,
           half ? "omega (R0^2/delta0 - delta0)" : "gamma_dot delta0");
    printf("rotation period                  = %.4g s\n", d.rotation_period);
    return 0;
}
