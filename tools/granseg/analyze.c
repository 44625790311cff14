/* analyze.c -- `granseg analyze DIR [--json] [--quiet]`: the lobe analysis of a run. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <string.h>

#include "params.h"

/* granseg analyze DIR [--json] [--quiet]: the lobe analysis recorded in run.json. */
void analyze_usage(FILE *fp)
{
    fputs("usage: granseg analyze DIR [--json] [--quiet]\n"
          "\n"
          "The lobe analysis of a finished run, from DIR/run.json: the dominant angular\n"
          "mode of the concentration about the mean (0: a radial core), the mode that\n"
          "holds most of the fluctuation power and its share, and the RMS fluctuation\n"
          "(docs/method.md s.8; a non-circular drum's run: the modes on circles in\n"
          "the drum's frame, mode k = k lobes round the drum, s.14).  --json prints\n"
          "them as one JSON object; --quiet prints\n"
          "nothing (the exit status says whether DIR holds the analysis).\n", fp);
}

int cmd_analyze(int argc, char **argv)
{
    int json = 0, quiet = 0, ndir = 0;
    const char *dir = NULL;
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0) json = 1;
        else if (strcmp(argv[i], "--quiet") == 0) quiet = 1;
        else if (strncmp(argv[i], "--", 2) == 0) {
            cli_msg("unknown option '%s' for analyze (see granseg analyze --help)", argv[i]);
            return EXIT_USAGE;
        } else dir = argv[i], ndir++;
    }
    if (ndir != 1) {
        cli_msg("usage: granseg analyze DIR [--json] [--quiet]");
        return EXIT_USAGE;
    }
    char path[4200];
    snprintf(path, sizeof path, "%s/run.json", dir);
    cJSON *j;
    if (cli_read_json(path, " (not a granseg run directory?)", &j) != 0) return EXIT_USAGE;
    cJSON *l = j ? cJSON_GetObjectItemCaseSensitive(j, "lobes") : NULL;
    cJSON *dm = l ? cJSON_GetObjectItemCaseSensitive(l, "dominant_mode") : NULL;
    cJSON *ms = l ? cJSON_GetObjectItemCaseSensitive(l, "mode_strength") : NULL;
    cJSON *pm = l ? cJSON_GetObjectItemCaseSensitive(l, "peak_mode") : NULL;
    cJSON *rm = l ? cJSON_GetObjectItemCaseSensitive(l, "rms") : NULL;
    if (!cJSON_IsNumber(dm) || !cJSON_IsNumber(ms) || !cJSON_IsNumber(pm) || !cJSON_IsNumber(rm)) {
        cli_msg("analyze: %s holds no lobe analysis", path);
        cJSON_Delete(j);
        return EXIT_USAGE;
    }
    if (quiet) {
        /* the analysis is there: nothing to print */
    } else if (json) { /* the numbers as run.json holds them (docs/formats.md) */
        cJSON *o = cJSON_CreateObject();
        if (o) {
            cli_json_add_number(o, "dominant_mode", dm->valuedouble);
            cli_json_add_number(o, "mode_strength", ms->valuedouble);
            cli_json_add_number(o, "peak_mode", pm->valuedouble);
            cli_json_add_number(o, "rms", rm->valuedouble);
        }
        int bad = cli_json_print(o) != 0;
        cJSON_Delete(o);
        if (bad) {
            cJSON_Delete(j);
            return EXIT_RUNTIME;
        }
    } else
        printf("dominant mode %d (%s), strongest mode %d holds %.0f%% of the fluctuation power, "
               "RMS fluctuation %.3f\n", dm->valueint,
               dm->valueint ? "lobes" : "no mode stands out: radial core", pm->valueint,
               100 * ms->valuedouble, rm->valuedouble);
    cJSON_Delete(j);
    return 0;
}
