/* json.c -- reading a JSON file for the tool (run.json, dem.json,
 * calibration.json) with cJSON. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"

int cli_read_json(const char *path, const char *hint, cJSON **out)
{
    *out = NULL;
    FILE *fp = fopen(path, "r");
    if (!fp) {
        cli_msg("cannot read %s%s", path, hint);
        return -1;
    }
    char *buf = malloc(1 << 20);
    size_t n = buf ? fread(buf, 1, (1 << 20) - 1, fp) : 0;
    fclose(fp);
    if (!buf) return -1;
    buf[n] = 0;
    *out = cJSON_Parse(buf);
    free(buf);
    if (!*out) cli_msg("%s is not valid JSON", path);
    return *out ? 0 : -1;
}
