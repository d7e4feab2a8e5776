/* master.c: the co-simulation master of master.h, portable as fmu_src/host/host.c is
   (dlopen on POSIX, LoadLibrary on Windows). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE                 /* MAP_ANONYMOUS (glibc) */

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"
#include "master.h"
#include "pool.h"
#include "shortest.h"

#define FXM_API_VERSION 5
#define FXM_DIVERGED_SIZE 1e12      /* fxsmc.engines.trace.DIVERGED */
#define FXM_TEXT 1024

/* -- the platform shim ------------------------------------------------------------------------ */
#ifdef _WIN32
static void *open_library(const char *path, char *why, size_t size)
{
    HMODULE lib = LoadLibraryA(path);
    if (lib == NULL)
        snprintf(why, size, "error %lu", (unsigned long)GetLastError());
    return (void *)lib;
}

static void (*find_sym(void *lib, const char *name))(void)
{
    FARPROC p = GetProcAddress((HMODULE)lib, name);
    void (*f)(void) = NULL;
    if (p != NULL)
        memcpy(&f, &p, sizeof f);
    return f;
}

static void close_library(void *lib) { FreeLibrary((HMODULE)lib); }
#else
static void *open_library(const char *path, char *why, size_t size)
{
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL)
        snprintf(why, size, "%s", dlerror());
    return lib;
}

static void (*find_sym(void *lib, const char *name))(void)
{
    void *p = dlsym(lib, name);
    void (*f)(void) = NULL;
    if (p != NULL)
        memcpy(&f, &p, sizeof f);       /* POSIX: object and function pointers agree */
    return f;
}

static void close_library(void *lib) { dlclose(lib); }
#endif

/* -- the units -------------------------------------------------------------------------------- */
typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *getReal;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2DoStepTYPE *doStep;
} Api2;

typedef struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3TerminateTYPE *terminate;
    fmi3ResetTYPE *reset;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3SetInt32TYPE *setInt32;
    fmi3SetBooleanTYPE *setBoolean;
    fmi3DoStepTYPE *doStep;
} Api3;

typedef struct {
    char name[256];
    int version;                /* 2 or 3; 0 before fxm_unit */
    void *lib;
    Api2 a2;
    Api3 a3;
    fmi2CallbackFunctions cb;   /* kept while the instance lives */
    fmi2Component c2;
    fmi3Instance c3;
    int used;                   /* ran once: reset before the next run */
    char last[FXM_TEXT];        /* the last message it logged */
    char last_error[FXM_TEXT];  /* the last one with status error or fatal */
    /* outputs: read after each step (and the feedthrough ones again) */
    int n_out;
    unsigned *out_vr;
    double *out;
    /* inputs and their sources */
    int n_in;
    unsigned *in_vr;
    double *in;
    int *in_unit, *in_index;
    /* the feedthrough inputs, set again once every unit stepped */
    int n_feed;
    unsigned *feed_vr;
    double *feed;
    int *feed_unit, *feed_index;
    int after;                  /* traced after its step at t_k */
} Unit;

struct FxmMaster {
    int n_units;
    Unit *units;
    int *order;
    int jacobi;
    int n_cols;
    int *col_unit, *col_index;
    int n_watch;
    int *watch;
    volatile int *where;        /* fxm_run_batch's child: the unit and call it is in */
    FxmProgress progress;
    double *scratch;            /* fxm_run_batch's trace rows and work column */
    size_t scratch_size;        /* (doubles) */
#ifndef _WIN32
    FxmPool *pool;              /* fxm_run_batch's child processes */
#endif
    char message[2 * FXM_TEXT];
};

enum { IN_INIT = 0, IN_STEP = 1, IN_EXCHANGE = 2 };

static void at(FxmMaster *m, const Unit *u, int call)
{
    if (m->where != NULL) {
        m->where[0] = (int)(u - m->units);
        m->where[1] = call;
    }
}

static const char *const STATUS[] = {"ok", "warning", "discard", "error", "fatal", "pending"};

static const char *status_name(int status)
{
    return status >= 0 && status <= 5 ? STATUS[status] : "an unknown status";
}

static int fail(FxmMaster *m, int code, const char *format, ...)
{
    va_list ap;
    va_start(ap, format);
    vsnprintf(m->message, sizeof m->message, format, ap);
    va_end(ap);
    return code;
}

/* An FMU call that returned `status` (error when above warning). */
static int unit_fail(FxmMaster *m, const Unit *u, const char *what, int status)
{
    const char *logged = u->last_error[0] ? u->last_error : u->last;
    return fail(m, FXM_FMU, "%s: %s returned %s%s%s", u->name, what, status_name(status),
                logged[0] ? ": " : "", logged);
}

static void note(Unit *u, int status, const char *text)
{
    char *nl;
    snprintf(u->last, sizeof u->last, "%s", text);
    while ((nl = strchr(u->last, '\n')) != NULL)
        *nl = ' ';
    if (status >= 3)
        memcpy(u->last_error, u->last, sizeof u->last);
}

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...)
{
    char text[FXM_TEXT];
    va_list ap;
    (void)name;
    (void)category;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message ? message : "", ap);
    va_end(ap);
    note((Unit *)env, (int)status, text);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message)
{
    (void)category;
    note((Unit *)env, (int)status, message ? message : "");
}

static void *calloc_cb(size_t n, size_t size) { return calloc(n, size); }
static void free_cb(void *p) { free(p); }

FxmMaster *fxm_new(int n_units)
{
    FxmMaster *m;
    if (n_units < 1)
        return NULL;
    m = calloc(1, sizeof *m);
    if (m == NULL)
        return NULL;
    m->n_units = n_units;
    m->units = calloc((size_t)n_units, sizeof *m->units);
    m->order = calloc((size_t)n_units, sizeof *m->order);
    if (m->units == NULL || m->order == NULL) {
        fxm_free(m);
        return NULL;
    }
    return m;
}

/* The children of fxm_run_batch leave: they hold a copy of the plan, which is changing. */
static void drop_pool(FxmMaster *m)
{
#ifndef _WIN32
    fxm_pool_free(m->pool);
    m->pool = NULL;
#else
    (void)m;
#endif
}

static void unit_release(Unit *u)
{
    if (u->version == 2 && u->c2 != NULL) {
        if (u->used)
            u->a2.terminate(u->c2);
        u->a2.freeInstance(u->c2);
    } else if (u->version == 3 && u->c3 != NULL) {
        if (u->used)
            u->a3.terminate(u->c3);
        u->a3.freeInstance(u->c3);
    }
    if (u->lib != NULL)
        close_library(u->lib);
    free(u->out_vr);
    free(u->out);
    free(u->in_vr);
    free(u->in);
    free(u->in_unit);
    free(u->in_index);
    free(u->feed_vr);
    free(u->feed);
    free(u->feed_unit);
    free(u->feed_index);
    memset(u, 0, sizeof *u);
}

void fxm_free(FxmMaster *m)
{
    int i;
    if (m == NULL)
        return;
    drop_pool(m);
    if (m->units != NULL)
        for (i = 0; i < m->n_units; i++)
            unit_release(&m->units[i]);
    free(m->units);
    free(m->order);
    free(m->col_unit);
    free(m->col_index);
    free(m->watch);
    free(m->scratch);
    free(m);
}

const char *fxm_message(const FxmMaster *m) { return m ? m->message : "no master"; }

int fxm_version(void) { return FXM_API_VERSION; }

#define SYM(u, api, field, prefix, name) \
    if (ok && (u->api.field = (prefix##name##TYPE *)find_sym(u->lib, #prefix #name)) == NULL) \
        ok = 0, missing = #prefix #name

int fxm_unit(FxmMaster *m, int i, const char *library, int fmi_version, const char *name,
             const char *token, const char *resources)
{
    Unit *u;
    char why[FXM_TEXT];
    const char *missing = "";
    int ok = 1;
    if (m == NULL || i < 0 || i >= m->n_units || library == NULL || name == NULL)
        return m ? fail(m, FXM_USAGE, "fxm_unit: unit %d out of range", i) : FXM_USAGE;
    drop_pool(m);
    u = &m->units[i];
    unit_release(u);
    snprintf(u->name, sizeof u->name, "%s", name);
    if (fmi_version != 2 && fmi_version != 3)
        return fail(m, FXM_USAGE, "%s: FMI version %d (this master runs 2 and 3)", name,
                    fmi_version);
    why[0] = '\0';
    u->lib = open_library(library, why, sizeof why);
    if (u->lib == NULL)
        return fail(m, FXM_FMU, "%s: cannot load %s: %s", name, library, why);
    u->version = fmi_version;
    if (fmi_version == 2) {
        SYM(u, a2, instantiate, fmi2, Instantiate);
        SYM(u, a2, freeInstance, fmi2, FreeInstance);
        SYM(u, a2, setupExperiment, fmi2, SetupExperiment);
        SYM(u, a2, enterInitializationMode, fmi2, EnterInitializationMode);
        SYM(u, a2, exitInitializationMode, fmi2, ExitInitializationMode);
        SYM(u, a2, terminate, fmi2, Terminate);
        SYM(u, a2, reset, fmi2, Reset);
        SYM(u, a2, getReal, fmi2, GetReal);
        SYM(u, a2, setReal, fmi2, SetReal);
        SYM(u, a2, setInteger, fmi2, SetInteger);
        SYM(u, a2, setBoolean, fmi2, SetBoolean);
        SYM(u, a2, doStep, fmi2, DoStep);
    } else {
        SYM(u, a3, instantiate, fmi3, InstantiateCoSimulation);
        SYM(u, a3, freeInstance, fmi3, FreeInstance);
        SYM(u, a3, enterInitializationMode, fmi3, EnterInitializationMode);
        SYM(u, a3, exitInitializationMode, fmi3, ExitInitializationMode);
        SYM(u, a3, terminate, fmi3, Terminate);
        SYM(u, a3, reset, fmi3, Reset);
        SYM(u, a3, getFloat64, fmi3, GetFloat64);
        SYM(u, a3, setFloat64, fmi3, SetFloat64);
        SYM(u, a3, setInt32, fmi3, SetInt32);
        SYM(u, a3, setBoolean, fmi3, SetBoolean);
        SYM(u, a3, doStep, fmi3, DoStep);
    }
    if (!ok) {
        close_library(u->lib);
        u->lib = NULL;
        u->version = 0;
        return fail(m, FXM_FMU, "%s: %s has no function %s", name, library, missing);
    }
    /* Calls are not logged (loggingOn false: errors are logged all the same). */
    if (fmi_version == 2) {
        u->cb.logger = logger2;
        u->cb.allocateMemory = calloc_cb;
        u->cb.freeMemory = free_cb;
        u->cb.stepFinished = NULL;
        u->cb.componentEnvironment = u;
        u->c2 = u->a2.instantiate(name, fmi2CoSimulation, token ? token : "", resources,
                                  &u->cb, fmi2False, fmi2False);
        if (u->c2 == NULL)
            return unit_fail(m, u, "instantiate", 3);
    } else {
        u->c3 = u->a3.instantiate(name, token ? token : "", resources, fmi3False, fmi3False,
                                  fmi3False, fmi3False, NULL, 0, u, logger3, NULL);
        if (u->c3 == NULL)
            return unit_fail(m, u, "instantiate", 3);
    }
    return FXM_OK;
}

static int copy_ints(int **to, const int *from, int n)
{
    free(*to);
    *to = NULL;
    if (n == 0)
        return 0;
    *to = malloc((size_t)n * sizeof **to);
    if (*to == NULL)
        return -1;
    memcpy(*to, from, (size_t)n * sizeof **to);
    return 0;
}

static int copy_vrs(unsigned **to, const unsigned *from, int n)
{
    free(*to);
    *to = NULL;
    if (n == 0)
        return 0;
    *to = malloc((size_t)n * sizeof **to);
    if (*to == NULL)
        return -1;
    memcpy(*to, from, (size_t)n * sizeof **to);
    return 0;
}

static int zeros(double **to, int n)
{
    free(*to);
    *to = calloc((size_t)(n > 0 ? n : 1), sizeof **to);
    return *to == NULL ? -1 : 0;
}

static Unit *unit_of(FxmMaster *m, int i)
{
    return m != NULL && i >= 0 && i < m->n_units && m->units[i].version ? &m->units[i] : NULL;
}

int fxm_outputs(FxmMaster *m, int i, int n, const unsigned *vr)
{
    Unit *u = unit_of(m, i);
    if (u == NULL || n < 0)
        return m ? fail(m, FXM_USAGE, "fxm_outputs: no unit %d", i) : FXM_USAGE;
    drop_pool(m);
    u->n_out = n;
    if (copy_vrs(&u->out_vr, vr, n) || zeros(&u->out, n))
        return fail(m, FXM_USAGE, "out of memory");
    return FXM_OK;
}

int fxm_inputs(FxmMaster *m, int i, int n, const unsigned *vr, const int *src_unit,
               const int *src_index, const int *feedthrough)
{
    Unit *u = unit_of(m, i);
    int j, k = 0;
    if (u == NULL || n < 0)
        return m ? fail(m, FXM_USAGE, "fxm_inputs: no unit %d", i) : FXM_USAGE;
    drop_pool(m);
    for (j = 0; j < n; j++) {
        const Unit *s = unit_of(m, src_unit[j]);
        if (s == NULL || src_index[j] < 0 || src_index[j] >= s->n_out)
            return fail(m, FXM_USAGE, "%s: input %d: no output %d of unit %d", u->name, j,
                        src_index[j], src_unit[j]);
    }
    u->n_in = n;
    if (copy_vrs(&u->in_vr, vr, n) || zeros(&u->in, n) || copy_ints(&u->in_unit, src_unit, n)
        || copy_ints(&u->in_index, src_index, n))
        return fail(m, FXM_USAGE, "out of memory");
    u->n_feed = 0;
    for (j = 0; j < n; j++)
        u->n_feed += feedthrough[j] != 0;
    free(u->feed_vr);
    free(u->feed_unit);
    free(u->feed_index);
    u->feed_vr = malloc((size_t)(u->n_feed + 1) * sizeof *u->feed_vr);
    u->feed_unit = malloc((size_t)(u->n_feed + 1) * sizeof *u->feed_unit);
    u->feed_index = malloc((size_t)(u->n_feed + 1) * sizeof *u->feed_index);
    if (zeros(&u->feed, u->n_feed) || !u->feed_vr || !u->feed_unit || !u->feed_index)
        return fail(m, FXM_USAGE, "out of memory");
    for (j = 0; j < n; j++)
        if (feedthrough[j]) {
            u->feed_vr[k] = vr[j];
            u->feed_unit[k] = src_unit[j];
            u->feed_index[k] = src_index[j];
            k++;
        }
    return FXM_OK;
}

int fxm_order(FxmMaster *m, const int *order, int jacobi, const int *after)
{
    int i, j;
    if (m == NULL)
        return FXM_USAGE;
    drop_pool(m);
    for (i = 0; i < m->n_units; i++) {
        if (unit_of(m, order[i]) == NULL)
            return fail(m, FXM_USAGE, "fxm_order: no unit %d", order[i]);
        for (j = 0; j < i; j++)
            if (order[j] == order[i])
                return fail(m, FXM_USAGE, "fxm_order: unit %d twice", order[i]);
    }
    memcpy(m->order, order, (size_t)m->n_units * sizeof *order);
    m->jacobi = jacobi != 0;
    for (i = 0; i < m->n_units; i++)
        m->units[i].after = after[i] != 0;
    return FXM_OK;
}

int fxm_trace(FxmMaster *m, int n_cols, const int *unit, const int *index, int n_watch,
              const int *watch)
{
    int j;
    if (m == NULL || n_cols < 0 || n_watch < 0)
        return FXM_USAGE;
    drop_pool(m);
    for (j = 0; j < n_cols; j++) {
        const Unit *u = unit_of(m, unit[j]);
        if (u == NULL || index[j] < 0 || index[j] >= u->n_out)
            return fail(m, FXM_USAGE, "fxm_trace: column %d: no output %d of unit %d", j,
                        index[j], unit[j]);
    }
    for (j = 0; j < n_watch; j++)
        if (watch[j] < 0 || watch[j] >= n_cols)
            return fail(m, FXM_USAGE, "fxm_trace: watched column %d out of range", watch[j]);
    m->n_cols = n_cols;
    m->n_watch = n_watch;
    if (copy_ints(&m->col_unit, unit, n_cols) || copy_ints(&m->col_index, index, n_cols)
        || copy_ints(&m->watch, watch, n_watch))
        return fail(m, FXM_USAGE, "out of memory");
    return FXM_OK;
}

/* -- one run ---------------------------------------------------------------------------------- */
static int get_outputs(FxmMaster *m, Unit *u)
{
    int s;
    at(m, u, IN_EXCHANGE);
    if (u->version == 2)
        s = (int)u->a2.getReal(u->c2, u->out_vr, (size_t)u->n_out, u->out);
    else
        s = (int)u->a3.getFloat64(u->c3, u->out_vr, (size_t)u->n_out, u->out,
                                  (size_t)u->n_out);
    return s > 1 ? unit_fail(m, u, "getReal", s) : FXM_OK;
}

static int set_reals(FxmMaster *m, Unit *u, int n, const unsigned *vr, const double *v)
{
    int s;
    if (u->version == 2)
        s = (int)u->a2.setReal(u->c2, vr, (size_t)n, v);
    else
        s = (int)u->a3.setFloat64(u->c3, vr, (size_t)n, v, (size_t)n);
    return s > 1 ? unit_fail(m, u, "setReal", s) : FXM_OK;
}

/* Unit u's inputs from the latest outputs of their sources. */
static int set_inputs(FxmMaster *m, Unit *u)
{
    int j;
    for (j = 0; j < u->n_in; j++)
        u->in[j] = m->units[u->in_unit[j]].out[u->in_index[j]];
    return set_reals(m, u, u->n_in, u->in_vr, u->in);
}

static int do_step(FxmMaster *m, Unit *u, double t, double h)
{
    int s;
    at(m, u, IN_STEP);
    if (u->version == 2) {
        s = (int)u->a2.doStep(u->c2, t, h, fmi2True);
    } else {
        fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
        fmi3Float64 last = t;
        s = (int)u->a3.doStep(u->c3, t, h, fmi3True, &event, &terminate, &early, &last);
    }
    return s > 1 ? unit_fail(m, u, "doStep", s) : FXM_OK;
}

/* Reset (after a run), set up, enter initialization mode, apply the start values, exit. */
static int initialize(FxmMaster *m, Unit *u, int ui, int n_starts, const int *s_unit,
                      const int *s_type, const unsigned *s_vr, const double *s_value)
{
    int j, s;
    at(m, u, IN_INIT);
    u->last[0] = u->last_error[0] = '\0';
    if (u->used) {
        s = u->version == 2 ? (int)u->a2.reset(u->c2) : (int)u->a3.reset(u->c3);
        if (s > 1)
            return unit_fail(m, u, "reset", s);
    }
    u->used = 1;
    if (u->version == 2) {
        s = (int)u->a2.setupExperiment(u->c2, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        if (s > 1)
            return unit_fail(m, u, "setupExperiment", s);
        s = (int)u->a2.enterInitializationMode(u->c2);
    } else {
        s = (int)u->a3.enterInitializationMode(u->c3, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    }
    if (s > 1)
        return unit_fail(m, u, "enterInitializationMode", s);
    for (j = 0; j < n_starts; j++) {
        const unsigned *vr = &s_vr[j];
        if (s_unit[j] != ui)
            continue;
        if (s_type[j] == FXM_REAL) {
            if ((s = set_reals(m, u, 1, vr, &s_value[j])) != FXM_OK)
                return s;
            continue;
        }
        if (s_type[j] == FXM_INTEGER) {
            if (u->version == 2) {
                fmi2Integer x = (fmi2Integer)s_value[j];
                s = (int)u->a2.setInteger(u->c2, vr, 1, &x);
            } else {
                fmi3Int32 x = (fmi3Int32)s_value[j];
                s = (int)u->a3.setInt32(u->c3, vr, 1, &x, 1);
            }
            if (s > 1)
                return unit_fail(m, u, "setInteger", s);
        } else if (s_type[j] == FXM_BOOLEAN) {
            if (u->version == 2) {
                fmi2Boolean x = s_value[j] != 0.0 ? fmi2True : fmi2False;
                s = (int)u->a2.setBoolean(u->c2, vr, 1, &x);
            } else {
                fmi3Boolean x = s_value[j] != 0.0;
                s = (int)u->a3.setBoolean(u->c3, vr, 1, &x, 1);
            }
            if (s > 1)
                return unit_fail(m, u, "setBoolean", s);
        } else {
            return fail(m, FXM_USAGE, "%s: start value %d of unknown type %d", u->name, j,
                        s_type[j]);
        }
    }
    s = u->version == 2 ? (int)u->a2.exitInitializationMode(u->c2)
                        : (int)u->a3.exitInitializationMode(u->c3);
    return s > 1 ? unit_fail(m, u, "exitInitializationMode", s) : FXM_OK;
}

/* The columns of row `row` whose units are (after != 0) or are not traced after their
   step. */
static void record(const FxmMaster *m, double *row, int after)
{
    int j;
    for (j = 0; j < m->n_cols; j++) {
        const Unit *u = &m->units[m->col_unit[j]];
        if (u->after == after)
            row[1 + j] = u->out[m->col_index[j]];
    }
}

/* fxsmc.engines.fmpy_master._loop, call for call. */
void fxm_progress(FxmMaster *m, FxmProgress progress)
{
    if (m != NULL)
        m->progress = progress;
}

int fxm_run(FxmMaster *m, int n_starts, const int *s_unit, const int *s_type,
            const unsigned *s_vr, const double *s_value, double h, long n_steps,
            double *rows, long *bad_row, int *bad_col)
{
    int i, j, s;
    long k, tenth;
    size_t width;
    if (m == NULL)
        return FXM_USAGE;
    width = (size_t)m->n_cols + 1;
    if (!(h > 0.0) || n_steps < 1 || rows == NULL)
        return fail(m, FXM_USAGE, "fxm_run: step %g, %ld steps", h, n_steps);
    for (j = 0; j < n_starts; j++)
        if (unit_of(m, s_unit[j]) == NULL)
            return fail(m, FXM_USAGE, "fxm_run: start value %d: no unit %d", j, s_unit[j]);
    for (i = 0; i < m->n_units; i++)
        if (unit_of(m, i) == NULL)
            return fail(m, FXM_USAGE, "fxm_run: unit %d not loaded", i);
    for (i = 0; i < m->n_units; i++)
        if ((s = initialize(m, &m->units[i], i, n_starts, s_unit, s_type, s_vr, s_value)))
            return s;
    for (i = 0; i < m->n_units; i++)          /* the outputs after initialization */
        if ((s = get_outputs(m, &m->units[i])))
            return s;
    tenth = n_steps >= 10 ? n_steps / 10 : 1;
    for (k = 0; k <= n_steps; k++) {
        double t = (double)k * h;
        double *row = rows + (size_t)k * width;
        if (m->progress != NULL && k > 0 && k % tenth == 0)
            m->progress(k, n_steps);
        record(m, row, 0);                    /* the samples at t_k */
        if (m->jacobi)
            for (i = 0; i < m->n_units; i++)
                if (m->units[i].n_in && (s = set_inputs(m, &m->units[i])))
                    return s;
        for (j = 0; j < m->n_units; j++) {
            Unit *u = &m->units[m->order[j]];
            if (k == n_steps && !u->after)
                continue;                     /* the last row needs only the after-step ones */
            if (!m->jacobi && u->n_in && (s = set_inputs(m, u)))
                return s;
            if ((s = do_step(m, u, t, h)) || (s = get_outputs(m, u)))
                return s;
        }
        if (k < n_steps)
            for (i = 0; i < m->n_units; i++) {
                Unit *u = &m->units[i];
                int f;
                if (!u->n_feed)
                    continue;
                for (f = 0; f < u->n_feed; f++)
                    u->feed[f] = m->units[u->feed_unit[f]].out[u->feed_index[f]];
                if ((s = set_reals(m, u, u->n_feed, u->feed_vr, u->feed))
                    || (s = get_outputs(m, u)))
                    return s;
            }
        record(m, row, 1);
        row[0] = t;
        for (j = 0; j < m->n_watch; j++) {
            double x = row[1 + m->watch[j]];
            if (!(fabs(x) < FXM_DIVERGED_SIZE)) {
                *bad_row = k;
                *bad_col = m->watch[j];
                return fail(m, FXM_DIVERGED, "diverged at row %ld", k);
            }
        }
    }
    return FXM_OK;
}

/* -- metrics in C ----------------------------------------------------------------------------- */
/* numpy's pairwise summation of float64 (numpy/_core/src/umath/loops_utils.h.src,
   PW_BLOCKSIZE 128), so that a sum here is np.sum's bit for bit; x[i * stride]. */
static double pairwise_sum(const double *x, long n, long stride)
{
    if (n < 8) {
        long i;
        double res = 0.;
        for (i = 0; i < n; i++)
            res += x[i * stride];
        return res;
    }
    if (n <= 128) {
        double r[8], res;
        long i, j;
        for (j = 0; j < 8; j++)
            r[j] = x[j * stride];
        for (i = 8; i < n - (n % 8); i += 8)
            for (j = 0; j < 8; j++)
                r[j] += x[(i + j) * stride];
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; i++)
            res += x[i * stride];
        return res;
    } else {
        long n2 = n / 2;
        n2 -= n2 % 8;
        return pairwise_sum(x, n2, stride) + pairwise_sum(x + n2 * stride, n - n2, stride);
    }
}

double fxm_sum(const double *x, long n)
{
    return 0.0 + pairwise_sum(x, n, 1);
}

/* master.h's FXM_CSV_WIDTH (25, which fxsmc.results.traces sizes its buffers by) holds the
   longest value and its separator: a compile-time check */
typedef char fxm_csv_width_holds_a_value[FXM_CSV_WIDTH >= FXM_SHORTEST_MAX + 1 ? 1 : -1];

long fxm_csv(const double *data, long n_rows, int n_cols, char *buf, size_t size)
{
    size_t used = 0;
    long i;
    int j;
    for (i = 0; i < n_rows; i++)
        for (j = 0; j < n_cols; j++) {
            const double x = data[(size_t)i * (size_t)n_cols + (size_t)j];
            if (size - used < FXM_CSV_WIDTH)
                return -1;
            used += (size_t)fxm_shortest(x, buf + used);     /* repr(x)'s bytes */
            buf[used++] = j + 1 < n_cols ? ',' : '\n';
        }
    return (long)used;
}

/* fxsmc.results.metrics.settling_time: the first time after which |x| <= band for the rest
   of the trace (t[0] if always), NaN (None) if the trace ends outside. */
static double settling(const double *rows, long n, size_t width, int col, double band)
{
    long i;
    for (i = n - 1; i >= 0; i--)
        if (fabs(rows[(size_t)i * width + (size_t)col]) > band)
            return i == n - 1 ? NAN : rows[(size_t)(i + 1) * width];
    return rows[0];
}

int fxm_metrics(const double *rows, long n_rows, int n_cols, int n_inst, const int *cols,
                const double *sigma, int n_bands, const double *bands, double *work,
                double *out)
{
    int j, b;
    long i;
    const size_t width = (size_t)n_cols + 1;
    if (rows == NULL || n_rows < 2 || work == NULL || out == NULL || n_cols < 1)
        return FXM_USAGE;
    for (j = 0; j < n_inst; j++) {
        const int e1 = 1 + cols[3 * j], u = 1 + cols[3 * j + 1], S = 1 + cols[3 * j + 2];
        double *o = out + (size_t)j * (size_t)(5 + n_bands), peak = 0.0;
        int nan = 0;
        if (cols[3 * j] < 0 || cols[3 * j] >= n_cols || cols[3 * j + 1] < 0
            || cols[3 * j + 1] >= n_cols || cols[3 * j + 2] < 0 || cols[3 * j + 2] >= n_cols)
            return FXM_USAGE;
        /* IAE, ISE: np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)) of |e1| and e1**2 */
        for (i = 0; i + 1 < n_rows; i++) {
            const double *r0 = rows + (size_t)i * width, *r1 = r0 + width;
            work[i] = 0.5 * (fabs(r1[e1]) + fabs(r0[e1])) * (r1[0] - r0[0]);
        }
        o[0] = fxm_sum(work, n_rows - 1);
        for (i = 0; i + 1 < n_rows; i++) {
            const double *r0 = rows + (size_t)i * width, *r1 = r0 + width;
            work[i] = 0.5 * (r1[e1] * r1[e1] + r0[e1] * r0[e1]) * (r1[0] - r0[0]);
        }
        o[1] = fxm_sum(work, n_rows - 1);
        /* float(np.max(np.abs(u))), NaN if any is */
        for (i = 0; i < n_rows; i++) {
            double a = fabs(rows[(size_t)i * width + (size_t)u]);
            nan = nan || isnan(a);
            if (a > peak || i == 0)
                peak = a;
        }
        o[2] = nan ? NAN : peak;
        /* np.sum(np.abs(np.diff(u))) */
        for (i = 0; i + 1 < n_rows; i++)
            work[i] = fabs(rows[(size_t)(i + 1) * width + (size_t)u]
                           - rows[(size_t)i * width + (size_t)u]);
        o[3] = fxm_sum(work, n_rows - 1);
        for (b = 0; b < n_bands; b++)
            o[4 + b] = settling(rows, n_rows, width, e1, bands[b]);
        o[4 + n_bands] = settling(rows, n_rows, width, S, sigma[j]);
    }
    return FXM_OK;
}

/* fxsmc.results.metrics.d_error_rms: sqrt(mean((d / m_ - d_hat)**2)) of two columns. */
double fxm_rms_error(const double *rows, long n_rows, int n_cols, int d, int d_hat,
                     double scale, double *work)
{
    long i;
    const size_t width = (size_t)n_cols + 1;
    for (i = 0; i < n_rows; i++) {
        const double *r = rows + (size_t)i * width;
        double e = r[1 + d] / scale - r[1 + d_hat];
        work[i] = e * e;
    }
    return sqrt(fxm_sum(work, n_rows) / (double)n_rows);
}

/* -- a batch of runs, each fault kept in its run ------------------------------------------ */
typedef struct {        /* inputs and results; in the pool's shared memory when isolated */
    long n_runs;
    const int *run_starts;
    const int *s_unit, *s_type;
    const unsigned *s_vr;
    const double *s_value;
    double h;
    long n_steps;
    int n_inst;
    const int *cols;
    const double *sigma;
    int n_bands;
    const double *bands;
    int rms_d, rms_d_hat;
    const double *rms_scale;
    size_t stride;                  /* doubles of `out` per run */
    double *out;
    int *status;
    char *messages;
    size_t message_size;
} Batch;

/* A run's trace rows and work column, kept from run to run (a child grows its own). */
static int scratch(FxmMaster *m, const Batch *b, double **rows, double **work)
{
    const size_t n_rows = (size_t)b->n_steps + 1, n = n_rows * ((size_t)m->n_cols + 2);
    if (n > m->scratch_size) {
        double *p = realloc(m->scratch, n * sizeof *p);
        if (p == NULL)
            return fail(m, FXM_USAGE, "out of memory for %lu trace rows", (unsigned long)n_rows);
        m->scratch = p;
        m->scratch_size = n;
    }
    *rows = m->scratch;
    *work = m->scratch + n_rows * ((size_t)m->n_cols + 1);
    return FXM_OK;
}

/* Run i of the batch into its out, status and message. */
static int batch_run(FxmMaster *m, const Batch *b, long i)
{
    const int a = b->run_starts[i], z = b->run_starts[i + 1];
    double *o = b->out + (size_t)i * b->stride, *rows = NULL, *work = NULL;
    long bad_row = -1;
    int bad_col = -1, s = scratch(m, b, &rows, &work);
    if (s == FXM_OK)
        s = fxm_run(m, z - a, b->s_unit + a, b->s_type + a, b->s_vr + a, b->s_value + a, b->h,
                    b->n_steps, rows, &bad_row, &bad_col);
    if (s == FXM_OK) {
        s = fxm_metrics(rows, b->n_steps + 1, m->n_cols, b->n_inst, b->cols,
                        b->sigma + (size_t)i * (size_t)b->n_inst, b->n_bands, b->bands, work, o);
        if (s == FXM_OK && b->rms_d >= 0)
            o[b->stride - 4] = fxm_rms_error(rows, b->n_steps + 1, m->n_cols, b->rms_d,
                                             b->rms_d_hat, b->rms_scale[i], work);
        if (s != FXM_OK)
            snprintf(m->message, sizeof m->message, "fxm_metrics: a column out of range");
    } else if (s == FXM_DIVERGED) {
        o[b->stride - 3] = (double)bad_row;
        o[b->stride - 2] = (double)bad_col;
        o[b->stride - 1] = rows[(size_t)bad_row * ((size_t)m->n_cols + 1) + 1
                                + (size_t)bad_col];
    }
    if (s != FXM_OK)
        snprintf(b->messages + (size_t)i * b->message_size, b->message_size, "%s", m->message);
    b->status[i] = s;
    return s;
}

#ifndef _WIN32
/* The pool's job: run i of the batch at the start of its shared memory. A run that failed
   in an FMU may have broken the child's instances: the child leaves after it. */
static int pool_job(void *ctx, long i, volatile int *where)
{
    FxmMaster *m = ctx;
    m->where = where;
    return batch_run(m, (const Batch *)fxm_pool_memory(m->pool), i) == FXM_FMU;
}

/* " in <unit>'s <call>" of a child's last position (at). */
static void where_text(void *ctx, const int *where, char *text, size_t size)
{
    static const char *const CALLS[] = {"initialization", "doStep", "a get or set"};
    const FxmMaster *m = ctx;
    int u = where[0], call = where[1];
    if (u >= 0 && u < m->n_units && call >= 0 && call <= IN_EXCHANGE)
        snprintf(text, size, " in %s's %s", m->units[u].name, CALLS[call]);
    else
        text[0] = '\0';
}

/* n bytes at offset *off of base (NULL: only counted), a copy of `from` unless NULL. */
static void *put(unsigned char *base, size_t *off, const void *from, size_t n)
{
    void *to = base != NULL ? base + *off : NULL;
    if (to != NULL && from != NULL)
        memcpy(to, from, n);
    *off += (n + 15) / 16 * 16;
    return to;
}

/* The batch copied to base (NULL: only its size), the Batch first, its arrays after it:
   the memory the children of the pool see. Returns its size. */
static size_t share(const Batch *b, unsigned char *base)
{
    size_t off = 0;
    const size_t n_runs = (size_t)b->n_runs, n_starts = (size_t)b->run_starts[n_runs],
                 n_inst = (size_t)b->n_inst;
    Batch *c = put(base, &off, b, sizeof *b);
#define SHARE(field, count, copy)                                                          \
    {                                                                                      \
        void *at = put(base, &off, (copy) ? (const void *)b->field : NULL,                 \
                       (size_t)(count) * sizeof *b->field);                                \
        if (c != NULL)                                                                     \
            c->field = at;                                                                 \
    }
    SHARE(run_starts, n_runs + 1, 1)
    SHARE(s_unit, n_starts, 1)
    SHARE(s_type, n_starts, 1)
    SHARE(s_vr, n_starts, 1)
    SHARE(s_value, n_starts, 1)
    SHARE(cols, 3 * n_inst, 1)
    SHARE(sigma, n_runs * n_inst, 1)
    SHARE(bands, b->n_bands, 1)
    SHARE(rms_scale, n_runs, 1)
    SHARE(out, n_runs * b->stride, 0)
    SHARE(status, n_runs, 0)
    SHARE(messages, n_runs * b->message_size, 0)
#undef SHARE
    return off;
}

/* The batch in the master's pool of p child processes (made, or made again with more
   memory, as needed); its results copied back into the caller's arrays. */
static int isolated(FxmMaster *m, const Batch *b, int p, double limit)
{
    const size_t size = share(b, NULL);
    Batch *s;
    char why[FXM_TEXT];
    if (!fxm_pool_fits(m->pool, p, size)) {
        const size_t least = 1 << 20;       /* bytes: most campaigns' batches, one pool */
        drop_pool(m);
        m->pool = fxm_pool_new(p, size < least ? least : size, pool_job, where_text, m);
        if (m->pool == NULL)
            return fail(m, FXM_USAGE, "mmap of %lu bytes failed", (unsigned long)size);
    }
    s = fxm_pool_memory(m->pool);
    share(b, (unsigned char *)s);
    memset(s->out, 0, (size_t)b->n_runs * b->stride * sizeof *s->out);
    memset(s->messages, 0, (size_t)b->n_runs * b->message_size);
    if (fxm_pool_run(m->pool, b->n_runs, limit, s->status, s->messages, s->message_size, why,
                     sizeof why) != 0)
        return fail(m, FXM_USAGE, "%s", why);
    memcpy(b->out, s->out, (size_t)b->n_runs * b->stride * sizeof *b->out);
    memcpy(b->status, s->status, (size_t)b->n_runs * sizeof *b->status);
    memcpy(b->messages, s->messages, (size_t)b->n_runs * b->message_size);
    return FXM_OK;
}
#endif

int fxm_run_batch(FxmMaster *m, int n_runs, const int *run_starts, const int *s_unit,
                  const int *s_type, const unsigned *s_vr, const double *s_value, double h,
                  long n_steps, int n_inst, const int *cols, const double *sigma, int n_bands,
                  const double *bands, int rms_d, int rms_d_hat, const double *rms_scale,
                  double limit, int isolate, double *out, int *status, char *messages,
                  size_t message_size)
{
    Batch b;
    long i;
    if (m == NULL || n_runs < 0 || n_steps < 1 || message_size < 2)
        return m ? fail(m, FXM_USAGE, "fxm_run_batch: %d runs, %ld steps", n_runs, n_steps)
                 : FXM_USAGE;
    b.n_runs = n_runs;
    b.run_starts = run_starts;
    b.s_unit = s_unit;
    b.s_type = s_type;
    b.s_vr = s_vr;
    b.s_value = s_value;
    b.h = h;
    b.n_steps = n_steps;
    b.n_inst = n_inst;
    b.cols = cols;
    b.sigma = sigma;
    b.n_bands = n_bands;
    b.bands = bands;
    b.rms_d = rms_d;
    b.rms_d_hat = rms_d_hat;
    b.rms_scale = rms_scale;
    b.stride = (size_t)n_inst * (size_t)(5 + n_bands) + 4;
    b.out = out;
    b.status = status;
    b.messages = messages;
    b.message_size = message_size;
#ifndef _WIN32
    if (isolate > 0 && n_runs > 0)
        return isolated(m, &b, isolate < FXM_MAX_PROCESSES ? isolate : FXM_MAX_PROCESSES,
                        limit);
#else
    (void)limit;
    (void)isolate;
#endif
    for (i = 0; i < n_runs; i++)            /* in this process: a crash is the process's */
        if (batch_run(m, &b, i) == FXM_FMU) {
            long k;
            for (k = i + 1; k < n_runs; k++) {
                status[k] = FXM_USAGE;
                snprintf(messages + (size_t)k * message_size, message_size,
                         "not run: an earlier run of its batch failed in an FMU");
            }
            break;
        }
    return FXM_OK;
}
