/* json.c -- reading a JSON file for the tool (run.json, dem.json,
 * calibration.json) with cJSON, and printing a result as JSON. */
#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "io_params.h"

/* The one reader of JSON files: at most 1 MiB, one document (an object)
 * and nothing after it but white space. */
int cli_read_json(const char *path, const char *hint, cJSON **out)
{
/* the messages, unless quiet (hint NULL) */
#define SAY(...)                                                                               \
    do {                                                                                       \
        if (hint) cli_msg(__VA_ARGS__);                                                        \
    } while (0)
    *out = NULL;
    struct stat sb;
    FILE *fp = fopen(path, "r");
    if (!fp) {
        SAY("cannot read %s%s", path, hint);
        return -1;
    }
    if (fstat(fileno(fp), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        fclose(fp);
        SAY("cannot read %s: it is a directory%s", path, hint);
        return -1;
    }
    enum { CAP = 1 << 20 };
    char *buf = malloc(CAP + 1);
    size_t n = buf ? fread(buf, 1, CAP + 1, fp) : 0;
    fclose(fp);
    if (!buf) {
        SAY("out of memory");
        return -1;
    }
    if (n > CAP) {
        free(buf);
        SAY("%s is over 1 MiB: not a JSON file granseg reads (at most 1 MiB)", path);
        return -1;
    }
    buf[n] = 0;
    if (memchr(buf, 0, n)) {
        free(buf);
        SAY("%s is not valid JSON (it holds a NUL byte)", path);
        return -1;
    }
    const char *end = NULL;
    *out = cJSON_ParseWithOpts(buf, &end, 0);
    size_t at = end ? (size_t)(end - buf) : 0;
    int line = 1;
    for (size_t i = 0; i < at && i < n; i++) line += buf[i] == '\n';
    if (!*out) {
        SAY("%s is not valid JSON (at line %d)", path, line);
    } else {
        while (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r') {
            line += *end == '\n';
            end++;
        }
        if (*end) {
            size_t show = strcspn(end, "\r\n");
            SAY("%s: text after the JSON document at line %d ('%.*s'): one object only",
                    path, line, (int)(show < 20 ? show : 20), end);
        } else if (!cJSON_IsObject(*out)) {
            SAY("%s: the document is %s, expected an object", path, cli_json_type(*out));
        } else {
            free(buf);
            return 0;
        }
        cJSON_Delete(*out);
        *out = NULL;
    }
    free(buf);
    return -1;
#undef SAY
}

const char *cli_json_type(const cJSON *v)
{
    if (!v) return "missing";
    if (cJSON_IsNumber(v)) return "a number";
    if (cJSON_IsString(v)) return "a string";
    if (cJSON_IsBool(v)) return "a boolean";
    if (cJSON_IsNull(v)) return "null";
    if (cJSON_IsArray(v)) return "an array";
    if (cJSON_IsObject(v)) return "an object";
    return "invalid";
}

int cli_json_number(const cJSON *obj, const char *path, const char *key, double *v)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!m) return 1;
    if (!cJSON_IsNumber(m) && !cJSON_IsRaw(m)) { /* raw: cli_json_num's */
        if (cJSON_IsString(m))
            cli_msg("%s: \"%s\" is a string (\"%.40s\"), expected a number", path, key,
                    m->valuestring);
        else
            cli_msg("%s: \"%s\" is %s, expected a number", path, key, cli_json_type(m));
        return -1;
    }
    *v = m->valuedouble;
    return 0;
}

int cli_json_int(const cJSON *obj, const char *path, const char *key, int *v)
{
    double d;
    int rc = cli_json_number(obj, path, key, &d);
    if (rc != 0) return rc;
    if (!(d == floor(d) && fabs(d) <= 2147483647.0)) {
        cli_msg("%s: \"%s\" = %.17g is not an integer (expected a whole number of at most "
                "2147483647)", path, key, d);
        return -1;
    }
    *v = (int)d;
    return 0;
}

/* ---- gs_params as members of a JSON object (the table in io_params.c) ---- */

static int put_member(void *ctx, const char *name, double v)
{
    return cli_json_add_number(ctx, name, v) ? 0 : -1;
}

static int get_member(void *ctx, const char *name, double *v)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(ctx, name);
    if (!m) return 1;
    if (!cJSON_IsNumber(m) && !cJSON_IsRaw(m)) return -1; /* raw: cli_json_num's */
    *v = m->valuedouble;
    return 0;
}

int params_to_json(const gs_params *p, cJSON *obj)
{
    return params_write(p, put_member, obj);
}

int params_from_json(const cJSON *obj, gs_params *p, char *msg, size_t len)
{
    return params_read(p, get_member, (void *)obj, msg, len);
}

/* cJSON prints a number with 15 digits when a loose test (a relative
 * difference up to DBL_EPSILON) passes, so a value can come back one unit
 * in the last place off; granseg's numbers are written with the fewest of
 * 15, 16, 17 digits that give the same double back (strtod), as raw text
 * that keeps the value in valuedouble for readers of the tree itself. */
cJSON *cli_json_num(double v)
{
    if (!isfinite(v)) return cJSON_CreateNull();
    char buf[40];
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, sizeof buf, "%.*g", p, v);
        if (strtod(buf, NULL) == v) break;
    }
    cJSON *it = cJSON_CreateRaw(buf);
    if (it) {
        it->valuedouble = v;
        it->valueint = v >= INT_MAX ? INT_MAX : v <= INT_MIN ? INT_MIN : (int)v;
    }
    return it;
}

cJSON *cli_json_add_number(cJSON *obj, const char *name, double v)
{
    cJSON *it = cli_json_num(v);
    if (it && !cJSON_AddItemToObject(obj, name, it)) {
        cJSON_Delete(it);
        return NULL;
    }
    return it;
}

cJSON *cli_json_doubles(const double *v, int n)
{
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < n; i++) {
        cJSON *it = cli_json_num(v[i]);
        if (!it || !cJSON_AddItemToArray(a, it)) {
            cJSON_Delete(it);
            cJSON_Delete(a);
            return NULL;
        }
    }
    return a;
}

int cli_json_print(const struct cJSON *j)
{
    char *t = j ? cJSON_PrintUnformatted(j) : NULL;
    if (!t) {
        cli_msg("out of memory");
        return -1;
    }
    puts(t);
    free(t);
    return 0;
}
