/* fuzz.c: the FMI 2.0 and 3.0 API of a native FMU (FixedTimeSMC, Manipulator, Reference,
   TwoLinkArm or ComputedTorque: one glue, the model whose sources it is compiled with) under abuse.

   Compiled together with the FMU's sources/ (model.c, fmu.c, fmi2.c, fmi3.c and the generated
   fxsmc_variables.h) under -fsanitize=address,undefined -fno-sanitize-recover=all, so that
   any memory error, leak or undefined behaviour aborts the run (tests/test_fuzz.py).

       fuzz SEED CALLS [-v|-vv]

   makes at least CALLS random FMI calls (-v: each call and its status, -vv: and the
   messages) and prints how many succeeded, failed and stepped; on a broken invariant it
   prints the number of the call and exits 1. The calls follow from the seed (the same
   seed, the same calls), on up to three instances per FMI version; after each it checks:
   - the status is fmi?OK or fmi?Error (this FMU has no other outcome);
   - a call the current state does not allow (FMI 2.0 table 4.2.4 / FMI 3.0 4.2) is an error,
     and every error of a live instance is logged with status error and a message;
   - after an error only what the error state allows succeeds (reset, free, FMU states,
     getting values, setDebugLogging);
   - calls that the standard says must work do work (getting a variable in a state that
     allows it, setting an input, getting/freeing FMU states, deserializing untouched bytes);
   - after a successful doStep the outputs are finite and the time moved by h.
   The driver keeps its own model of each instance's state and time from the standard and
   compares; the FMU's internals are used only to read the mode of a serialized state.

   Hostile but legal (fuzzed): a host allocator that returns NULL (FMI 2.0); NaN, +-inf,
   huge, tiny and negative reals for every variable, steps and times; calls in states that
   do not allow them; unknown and wrong-type value references; NULL instance (a host that
   ignores a failed instantiate); NULL arrays with n = 0 and with n > 0; NULL strings;
   strings of any length and any bytes; bad GUIDs and tokens, NULL callbacks; repeated
   terminate/reset/free of states; FMU states got into new or existing snapshots, set into
   another instance of the same FMU, freed, freed twice through the NULL the FMU leaves,
   serialized into short buffers, byte-corrupted, truncated, extended, and corrupted with a
   recomputed checksum (a corruption the checksum misses); freeing an instance that still
   has FMU states (the FMU must free them: "frees all memory allocated by the functions of
   the FMU interface").
   Contract violations (not fuzzed: no library can defend against them): freed or foreign
   pointers as instance or state, arrays shorter than their count, non-terminated strings,
   calls from several threads at once, using a state after its instance was freed. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"
#include "fmu.h"

/* -- reproducible randomness (xorshift64*) ------------------------------------------------- */
static uint64_t rng_state;
static uint64_t next64(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ull;
}
static unsigned below(unsigned n) { return (unsigned)(next64() % n); }
static int chance(unsigned percent) { return below(100) < percent; }

static double any_real(void)
{
    static const double special[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-3, -1e-3, 1e300, -1e300,
                                     1e308, -1e308, 5e-324, -5e-324, 2.2250738585072014e-308,
                                     1.7976931348623157e308, 1e-300, 1e16, 3.0, 0.999999};
    uint64_t bits;
    double x;
    switch (below(6)) {
    case 0: return NAN;
    case 1: return chance(50) ? INFINITY : -INFINITY;
    case 2: return special[below(sizeof special / sizeof special[0])];
    case 3: bits = next64(); memcpy(&x, &bits, sizeof x); return x;      /* any double */
    default: return ((double)(next64() >> 11) / 9007199254740992.0 - 0.5) * 10.0;
    }
}

/* mostly a sane value near v, sometimes anything */
static double near(double v)
{
    if (chance(90))
        return v * (1.0 + ((double)(next64() >> 11) / 9007199254740992.0 - 0.5) * 0.2);
    return any_real();
}

/* -- what the driver knows of the FMU: its variables, from the generated table ------------- */
/* The functions that access a variable of this type: 0 Real/Float64, 1 Boolean, 2 String
   (the FMU has none now: every String call must fail), 3 Integer/Int32/Int64
   (Enumerations). */
static int kind_of(FxType type)
{
    return type == FX_REAL ? 0 : type == FX_BOOLEAN ? 1 : 3;
}

static unsigned vrs_of(int kind, int fmi, unsigned *out)
{
    unsigned vr, n = 0;
    for (vr = 0; vr < FX_N_VARIABLES; vr++) {
        int k = kind_of(fx_variables[vr].type);
        if (fmi == 2 && fx_variables[vr].causality == FX_INDEPENDENT)
            continue;                   /* time: FMI 3.0's independent variable only */
        if (k == kind)
            out[n++] = vr;
    }
    return n;
}

static unsigned any_vr(int kind, int fmi)
{
    unsigned vrs[FX_N_VARIABLES], n = vrs_of(kind, fmi, vrs);
    if (n == 0 || chance(8))
        return chance(50) ? below(FX_N_VARIABLES + 3) : (unsigned)next64();  /* unknown/wrong */
    return vrs[below(n)];
}

/* -- failures ---------------------------------------------------------------------------- */
static unsigned long call_no;   /* FMI calls made so far; a failure names the last one */
static int verbose;

static void die(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "fuzz: call %lu: ", call_no);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(1);
}

/* -- the host's callbacks: logging and counted memory ------------------------------------- */
static unsigned long errors_logged, messages_logged;
static long live_blocks;                /* FMI 2.0 allocations not yet freed */

static void check_message(int status, const char *category, const char *message)
{
    if (message == NULL || category == NULL)
        die("logger called with a NULL message or category");
    if (strlen(message) >= 8192)
        die("message of %u bytes", (unsigned)strlen(message));
    messages_logged++;
    /* an error names what failed: the FMI function, or a quantity and its value */
    if (status == 3 && strncmp(message, "fmi", 3) != 0 && strstr(message, " = ") == NULL)
        die("error message names neither the function nor a quantity: %s", message);
    if (status == 3 && message[0] != '\0')
        errors_logged++;
    if (verbose > 1)
        fprintf(stderr, "  [%d %s] %s\n", status, category, message);
}

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...)
{
    (void)env;
    if (name == NULL)
        die("fmi2 logger: NULL instance name");
    check_message((int)status, category, message);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message)
{
    (void)env;
    check_message((int)status, category, message);
}

/* fail_in = k > 0: the k-th allocation from now fails (a host out of memory) */
static int fail_in;

static void *counted_alloc(size_t n, size_t size)
{
    void *p;
    if (fail_in > 0 && --fail_in == 0)
        return NULL;
    p = calloc(n ? n : 1, size ? size : 1);
    if (p != NULL)
        live_blocks++;
    return p;
}

static void counted_free(void *p)
{
    if (p != NULL)
        live_blocks--;
    free(p);
}

static const fmi2CallbackFunctions callbacks2 = {logger2, counted_alloc, counted_free, NULL,
                                                 NULL};
static const fmi2CallbackFunctions callbacks2_no_logger = {NULL, counted_alloc, counted_free,
                                                           NULL, NULL};
static const fmi2CallbackFunctions callbacks2_no_memory = {logger2, NULL, NULL, NULL, NULL};

/* -- the driver's model of each instance -------------------------------------------------- */
#define SLOTS 3
#define SNAPS 4
#define BUFS 3
#define ERR FX_ERROR_STATE

typedef struct {
    void *ptr;
    int mode;
    double time;
} Snap;

typedef struct {
    void *c;                    /* fmi2Component or fmi3Instance, NULL when free */
    int fmi;
    int mode;                   /* FX_INSTANTIATED .. FX_ERROR_STATE, as the standard says */
    int logs;                   /* instantiated with a logger */
    double time;
    Snap snaps[SNAPS];
} Slot;

typedef struct {
    unsigned char *bytes;
    size_t size;
    int mode;
    double time;
} Buf;

static Slot slots[2][SLOTS];    /* [0]: FMI 2.0, [1]: FMI 3.0 */
static Buf bufs[2][BUFS];

#define ANY (FX_INSTANTIATED | FX_INITIALIZATION_MODE | FX_STEP_MODE | FX_TERMINATED | ERR)
#define GET (FX_INITIALIZATION_MODE | FX_STEP_MODE | FX_TERMINATED | ERR)
#define SET (FX_INSTANTIATED | FX_INITIALIZATION_MODE | FX_STEP_MODE)
#define GET_STATE (FX_INSTANTIATED | FX_INITIALIZATION_MODE | FX_STEP_MODE | FX_TERMINATED)

static unsigned long n_ok, n_error, n_steps;

/* The common checks of one call on slot s (NULL: on no instance) that the standard allows in
   the states `allowed`; must_succeed: the arguments are ones the call must accept. Returns
   1 when the call succeeded. */
static int check(Slot *s, const char *fn, int status, int allowed, int must_succeed,
                 unsigned long errors_before)
{
    if (status != 0 && status != 3)
        die("%s returned status %d (only OK or Error expected)", fn, status);
    call_no++;
    if (verbose)
        fprintf(stderr, "%lu %s%d %s -> %s\n", call_no, s ? "slot" : "no instance ",
                s ? (int)(s - slots[s->fmi - 2]) : 0, fn, status ? "error" : "ok");
    if (status == 0)
        n_ok++;
    else
        n_error++;
    if (s == NULL)
        return status == 0;
    if (!(s->mode & allowed) && status == 0)
        die("%s succeeded in a state that does not allow it (mode %d)", fn, s->mode);
    if ((s->mode & allowed) && must_succeed && status != 0)
        die("%s failed although its state and arguments allow it (mode %d)", fn, s->mode);
    if (status != 0) {
        if (s->logs && errors_logged == errors_before)
            die("%s returned error without logging a message", fn);
        s->mode = ERR;
        return 0;
    }
    return 1;
}

static void forget_snaps(Slot *s)
{
    memset(s->snaps, 0, sizeof s->snaps);
}

/* -- the calls --------------------------------------------------------------------------- */
static char names[4][300];

static const char *any_string(void)
{
    static char buf[4][400];
    static const char *known[] = {"proposed", "proposed-as-printed", "proposed-discontinuous",
                                  "li", "liu", "", "pid", "%s%n%s", "proposed ", "LI"};
    static int k;
    char *b = buf[k = (k + 1) % 4];
    unsigned n, i;
    switch (below(4)) {
    case 0: case 1: return known[below(sizeof known / sizeof known[0])];
    case 2:
        n = below(300);
        for (i = 0; i < n; i++) b[i] = (char)(1 + below(255));
        b[n] = '\0';
        return b;
    default:
        n = below(80);
        for (i = 0; i < n; i++) b[i] = (char)('a' + below(26));
        b[n] = '\0';
        return b;
    }
}

static const char *any_name(void)
{
    static int k;
    char *b = names[k = (k + 1) % 4];
    switch (below(10)) {
    case 0: return NULL;
    case 1: return "";
    case 2: return " \t";
    case 3: {
        unsigned n = 1 + below(290), i;
        for (i = 0; i < n; i++) b[i] = (char)(1 + below(255));
        b[n] = '\0';
        return b;
    }
    default: return "c";
    }
}

static void instantiate(int fmi, Slot *s)
{
    unsigned long e0 = errors_logged;
    const char *name = any_name();
    int good_token = chance(85), good_callbacks = chance(90);
    int must = name != NULL && strspn(name, " \t\n\r") != strlen(name) && good_token
               && good_callbacks;   /* a name with a non-blank character */
    void *c;
    int logs = good_callbacks;
    (void)e0;
    if (fmi == 2) {
        const fmi2CallbackFunctions *cb = good_callbacks ? &callbacks2
            : (chance(50) ? &callbacks2_no_logger : (chance(50) ? &callbacks2_no_memory : NULL));
        int type = chance(95) ? fmi2CoSimulation : fmi2ModelExchange;
        if (chance(3)) {
            fail_in = 1 + (int)below(2);    /* the instance or its name */
            must = 0;
        }
        /* NULL memory callbacks: this FMU then uses calloc/free (a documented choice), so
           the call may succeed or fail, and LeakSanitizer watches that memory */
        if (cb == &callbacks2_no_memory)
            must = 0;
        c = fmi2Instantiate(name, (fmi2Type)type, good_token ? FX_GUID
                            : (chance(50) ? NULL : "{00000000-0000-0000-0000-000000000000}"),
                            chance(50) ? NULL : "file:///tmp", cb, fmi2False,
                            chance(50) ? fmi2True : fmi2False);
        must = must && type == fmi2CoSimulation;
        fail_in = 0;
        if (cb == NULL && c != NULL)
            die("fmi2Instantiate accepted NULL callbacks");
    } else {
        int event_mode = chance(5);
        c = fmi3InstantiateCoSimulation(name, good_token ? FX_INSTANTIATION_TOKEN
                                        : (chance(50) ? NULL : FX_GUID),
                                        chance(50) ? NULL : "/tmp/", fmi3False,
                                        chance(50), event_mode, chance(50), NULL, 0, NULL,
                                        good_callbacks ? logger3 : NULL, NULL);
        must = must && !event_mode;
    }
    call_no++;
    if (verbose)
        fprintf(stderr, "%lu fmi%dInstantiate -> %s\n", call_no, fmi, c ? "instance" : "NULL");
    if (must && c == NULL)
        die("fmi%d instantiate failed with valid arguments", fmi);
    if (!good_token && c != NULL)
        die("fmi%d instantiate accepted a wrong token", fmi);
    if (name != NULL && strspn(name, " \t\n\r") == strlen(name) && c != NULL)
        die("fmi%d instantiate accepted a blank name", fmi);
    if (c != NULL) {
        s->c = c;
        s->fmi = fmi;
        s->mode = FX_INSTANTIATED;
        s->time = 0.0;
        s->logs = logs;
        forget_snaps(s);
    }
}

static void free_instance(Slot *s)
{
    if (s->fmi == 2)
        fmi2FreeInstance(s->c);
    else
        fmi3FreeInstance(s->c);
    call_no++;
    if (verbose)
        fprintf(stderr, "%lu fmi%dFreeInstance\n", call_no, s->fmi);
    s->c = NULL;                        /* its FMU states go with it */
    forget_snaps(s);
}

/* setting and getting variables of one type; kind as in vrs_of */
static void set_get(Slot *s, int kind, int get)
{
    fmi2ValueReference vr[8];
    double reals[8];
    fmi2Boolean b2[8];
    fmi3Boolean b3[8];
    const char *strs[8];
    fmi2Integer i2[8];
    fmi3Int32 i32[8];
    fmi3Int64 i64[8];
    size_t n = below(4), nvalues = n, i;
    int null_vr = chance(3), null_values = chance(3), st = 0, must = 1, allowed;
    unsigned long e0 = errors_logged;
    const char *fn = "?";
    if (s->fmi == 3 && chance(3))
        nvalues = below(6);            /* the FMU's variables are scalars: must match */
    for (i = 0; i < n; i++) {
        vr[i] = any_vr(kind, s->fmi);
        if (vr[i] >= FX_N_VARIABLES || (s->fmi == 2 && fx_variables[vr[i]].causality
                                        == FX_INDEPENDENT))
            must = 0;
        else {
            int k = kind_of(fx_variables[vr[i]].type);
            if (k != kind)
                must = 0;
            if (!get && !(k == 0 && fx_variables[vr[i]].causality == FX_INPUT))
                must = 0;               /* only inputs are settable in every SET state */
        }
        reals[i] = fx_variables[vr[i] % FX_N_VARIABLES].type == FX_REAL
                   ? near(fx_variables[vr[i] % FX_N_VARIABLES].start) : any_real();
        if (chance(20))
            reals[i] = any_real();
        b2[i] = chance(90) ? (fmi2Boolean)chance(50) : (fmi2Boolean)next64();
        b3[i] = chance(50);
        strs[i] = chance(3) ? NULL : any_string();
        i2[i] = chance(80) ? (fmi2Integer)below(8) - 1 : (fmi2Integer)next64();
        i32[i] = i2[i];
        i64[i] = chance(80) ? (fmi3Int64)i2[i] : (fmi3Int64)next64();
    }
    if ((null_vr || null_values) && n > 0)
        must = 0;
    if (nvalues != n)
        must = 0;
    if (kind == 2 && !get)
        must = 0;                       /* a string may be too long */
    if (kind == 3)
        must = 0;                       /* no guarantee for other types */
    allowed = get ? GET : SET;
#define ARR(a) ((null_values) ? NULL : (a))
#define VRS (null_vr ? NULL : vr)
    if (s->fmi == 2) {
        fmi2Component c = s->c;
        switch (kind * 2 + get) {
        case 0: fn = "fmi2SetReal"; st = fmi2SetReal(c, VRS, n, ARR(reals)); break;
        case 1: fn = "fmi2GetReal"; st = fmi2GetReal(c, VRS, n, ARR(reals)); break;
        case 2: fn = "fmi2SetBoolean"; st = fmi2SetBoolean(c, VRS, n, ARR(b2)); break;
        case 3: fn = "fmi2GetBoolean"; st = fmi2GetBoolean(c, VRS, n, ARR(b2)); break;
        case 4: fn = "fmi2SetString"; st = fmi2SetString(c, VRS, n, ARR(strs)); break;
        case 5: fn = "fmi2GetString"; st = fmi2GetString(c, VRS, n, ARR(strs)); break;
        case 6: fn = "fmi2SetInteger"; st = fmi2SetInteger(c, VRS, n, ARR(i2)); break;
        default: fn = "fmi2GetInteger"; st = fmi2GetInteger(c, VRS, n, ARR(i2)); break;
        }
    } else {
        fmi3Instance c = s->c;
        switch (kind * 2 + get) {
        case 0: fn = "fmi3SetFloat64"; st = fmi3SetFloat64(c, VRS, n, ARR(reals), nvalues); break;
        case 1: fn = "fmi3GetFloat64"; st = fmi3GetFloat64(c, VRS, n, ARR(reals), nvalues); break;
        case 2: fn = "fmi3SetBoolean"; st = fmi3SetBoolean(c, VRS, n, ARR(b3), nvalues); break;
        case 3: fn = "fmi3GetBoolean"; st = fmi3GetBoolean(c, VRS, n, ARR(b3), nvalues); break;
        case 4: fn = "fmi3SetString"; st = fmi3SetString(c, VRS, n, ARR(strs), nvalues); break;
        case 5: fn = "fmi3GetString"; st = fmi3GetString(c, VRS, n, ARR(strs), nvalues); break;
        case 6:
            if (chance(50)) {
                fn = "fmi3SetInt32";
                st = fmi3SetInt32(c, VRS, n, ARR(i32), nvalues);
            }
            else { fn = "fmi3SetInt64"; st = fmi3SetInt64(c, VRS, n, ARR(i64), nvalues); }
            break;
        default:
            if (chance(50)) {
                fn = "fmi3GetInt32";
                st = fmi3GetInt32(c, VRS, n, ARR(i32), nvalues);
            }
            else { fn = "fmi3GetInt64"; st = fmi3GetInt64(c, VRS, n, ARR(i64), nvalues); }
            break;
        }
    }
#undef ARR
#undef VRS
    if (check(s, fn, st, allowed, must, e0) && get && kind == 2 && !null_values)
        for (i = 0; i < n; i++)
            if (strs[i] == NULL || strlen(strs[i]) > 1000)
                die("%s gave a NULL or unterminated string", fn);
}

static int step_ok_time(const Slot *s, double t)
{
    return isfinite(t) && fabs(t - s->time) <= 1e-9 * (fabs(t) > 1.0 ? fabs(t) : 1.0);
}

static void do_step(Slot *s, int sane)
{
    double t = sane || chance(85) ? s->time : (chance(50) ? s->time + near(1e-3) : any_real());
    double h = sane ? 1e-3 : chance(85) ? near(1e-3) : any_real();
    unsigned long e0 = errors_logged;
    int st, ok;
    fmi3Boolean event = 7, terminate = 7, early = 7;
    fmi3Float64 last = NAN;
    int null_out = s->fmi == 3 && chance(2);
    if (s->fmi == 2)
        st = fmi2DoStep(s->c, t, h, chance(50));
    else
        st = fmi3DoStep(s->c, t, h, chance(50), null_out ? NULL : &event, &terminate, &early,
                        &last);
    if (st == 0 && (!(h > 0.0) || !isfinite(h) || !step_ok_time(s, t)))
        die("fmi%dDoStep(%.17g, %.17g) succeeded at FMU time %.17g", s->fmi, t, h, s->time);
    ok = check(s, s->fmi == 2 ? "fmi2DoStep" : "fmi3DoStep", st, FX_STEP_MODE, 0, e0);
    if (!ok)
        return;
    n_steps++;
    s->time = t + h;
    if (s->fmi == 3 && (event != fmi3False || terminate != fmi3False || early != fmi3False
                        || last != s->time))
        die("fmi3DoStep: outputs event %d terminate %d early %d last %.17g (expected %.17g)",
            event, terminate, early, last, s->time);
    {   /* the outputs of a successful step are finite */
        unsigned vr;
        for (vr = 0; vr < FX_N_VARIABLES; vr++) {
            fmi2ValueReference r = vr;
            double x = NAN;
            if (fx_variables[vr].causality != FX_OUTPUT || fx_variables[vr].type != FX_REAL)
                continue;
            st = s->fmi == 2 ? fmi2GetReal(s->c, &r, 1, &x) : fmi3GetFloat64(s->c, &r, 1, &x, 1);
            if (st != 0 || !isfinite(x))
                die("after a successful doStep, output %s = %g (status %d)",
                    fx_variables[vr].name, x, st);
        }
    }
}

static void lifecycle(Slot *s)
{
    unsigned long e0 = errors_logged;
    int st;
    switch (below(6)) {
    case 0:
        if (s->fmi == 2) {
            double start = chance(90) ? (chance(50) ? 0.0 : near(1.0)) : any_real();
            double stop = chance(50) ? start + 10.0 : any_real();
            int stop_defined = chance(50);
            st = fmi2SetupExperiment(s->c, chance(50), any_real(), start, stop_defined, stop);
            if (check(s, "fmi2SetupExperiment", st, FX_INSTANTIATED,
                      isfinite(start) && (!stop_defined || stop >= start), e0))
                s->time = start;
        } else {
            double start = chance(90) ? (chance(50) ? 0.0 : near(1.0)) : any_real();
            double stop = chance(50) ? start + 10.0 : any_real();
            int stop_defined = chance(50);
            st = fmi3EnterInitializationMode(s->c, chance(50), any_real(), start,
                                             stop_defined, stop);
            if (check(s, "fmi3EnterInitializationMode", st, FX_INSTANTIATED,
                      isfinite(start) && (!stop_defined || stop >= start), e0)) {
                s->time = start;
                s->mode = FX_INITIALIZATION_MODE;
            }
        }
        break;
    case 1:
        if (s->fmi == 2) {
            st = fmi2EnterInitializationMode(s->c);
            if (check(s, "fmi2EnterInitializationMode", st, FX_INSTANTIATED, 1, e0))
                s->mode = FX_INITIALIZATION_MODE;
        } else {
            st = fmi3EnterInitializationMode(s->c, fmi3False, 0.0, s->time, fmi3False, 0.0);
            if (check(s, "fmi3EnterInitializationMode", st, FX_INSTANTIATED, 1, e0))
                s->mode = FX_INITIALIZATION_MODE;
        }
        break;
    case 2:
        st = s->fmi == 2 ? fmi2ExitInitializationMode(s->c) : fmi3ExitInitializationMode(s->c);
        if (check(s, "ExitInitializationMode", st, FX_INITIALIZATION_MODE, 0, e0))
            s->mode = FX_STEP_MODE;
        break;
    case 3:
        st = s->fmi == 2 ? fmi2Terminate(s->c) : fmi3Terminate(s->c);
        if (check(s, "Terminate", st, FX_STEP_MODE, 1, e0))
            s->mode = FX_TERMINATED;
        break;
    case 4:
        st = s->fmi == 2 ? fmi2Reset(s->c) : fmi3Reset(s->c);
        if (check(s, "Reset", st, ANY, 1, e0)) {
            s->mode = FX_INSTANTIATED;
            s->time = 0.0;
        }
        break;
    default: {
        static const char *cats[] = {"logCalls", "logStatusError", "logEvents", ""};
        const char *list[3];
        size_t n = below(3), i;
        int known = 1;
        for (i = 0; i < n; i++) {
            list[i] = chance(90) ? cats[below(4)] : NULL;
            if (list[i] == NULL || (strcmp(list[i], "logCalls") != 0
                                    && strcmp(list[i], "logStatusError") != 0))
                known = 0;
        }
        if (chance(3) && n > 0) {
            st = s->fmi == 2 ? fmi2SetDebugLogging(s->c, fmi2True, n, NULL)
                             : fmi3SetDebugLogging(s->c, fmi3True, n, NULL);
            known = 0;
        } else {
            int on = chance(10);        /* logCalls on: slow, so rarely */
            st = s->fmi == 2 ? fmi2SetDebugLogging(s->c, on, n, list)
                             : fmi3SetDebugLogging(s->c, on, n, list);
        }
        check(s, "SetDebugLogging", st, ANY, known, e0);
        break;
    }
    }
}

/* -- FMU states ---------------------------------------------------------------------------- */
static uint32_t fnv1a(const unsigned char *p, size_t n)
{
    uint32_t h = 2166136261u;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 16777619u;
    }
    return h;
}

static void states(Slot *s, Slot *other)
{
    unsigned long e0 = errors_logged;
    int oom = s->fmi == 2 && chance(3);     /* the host's allocator fails */
    Snap *snap = &s->snaps[below(SNAPS)];
    Buf *buf = &bufs[s->fmi - 2][below(BUFS)];
    int st;
    switch (below(7)) {
    case 0: {                           /* get, into a new or the existing snapshot */
        void *p = snap->ptr;
        if (chance(3)) {
            st = s->fmi == 2 ? fmi2GetFMUstate(s->c, NULL) : fmi3GetFMUState(s->c, NULL);
            check(s, "GetFMUState(NULL)", st, GET_STATE, 0, e0);
            break;
        }
        fail_in = oom;
        st = s->fmi == 2 ? fmi2GetFMUstate(s->c, &p) : fmi3GetFMUState(s->c, &p);
        fail_in = 0;
        if (check(s, "GetFMUState", st, GET_STATE, !(oom && p == NULL), e0)) {
            if (p == NULL)
                die("GetFMUState gave NULL");
            snap->ptr = p;
            snap->mode = s->mode;
            snap->time = s->time;
        } else if (p != snap->ptr) {
            die("a failed GetFMUState changed the pointer");
        }
        break;
    }
    case 1: {                           /* set: this instance's, or another instance's */
        Slot *from = other != NULL && other->c != NULL && chance(30) ? other : s;
        Snap *sn = &from->snaps[below(SNAPS)];
        st = s->fmi == 2 ? fmi2SetFMUstate(s->c, sn->ptr) : fmi3SetFMUState(s->c, sn->ptr);
        if (check(s, "SetFMUState", st, ANY, sn->ptr != NULL, e0)) {
            s->mode = sn->mode;
            s->time = sn->time;
        }
        break;
    }
    case 2: {                           /* free (a NULL pointer: "ignored") */
        void *p = snap->ptr;
        st = s->fmi == 2 ? fmi2FreeFMUstate(s->c, &p) : fmi3FreeFMUState(s->c, &p);
        if (check(s, "FreeFMUState", st, ANY, 1, e0)) {
            if (p != NULL)
                die("FreeFMUState left the pointer non-NULL");
            memset(snap, 0, sizeof *snap);
        }
        break;
    }
    case 3: {                           /* size and serialize */
        size_t size = 0, cap;
        st = s->fmi == 2 ? fmi2SerializedFMUstateSize(s->c, snap->ptr, &size)
                         : fmi3SerializedFMUStateSize(s->c, snap->ptr, &size);
        if (!check(s, "SerializedFMUStateSize", st, ANY, snap->ptr != NULL, e0) || size == 0)
            break;
        if (size > 1u << 20)
            die("serialized size %u", (unsigned)size);
        cap = chance(90) ? size : below((unsigned)size + 8);
        free(buf->bytes);
        buf->bytes = malloc(cap ? cap : 1);
        buf->size = 0;
        e0 = errors_logged;
        st = s->fmi == 2 ? fmi2SerializeFMUstate(s->c, snap->ptr, (fmi2Byte *)buf->bytes, cap)
                         : fmi3SerializeFMUState(s->c, snap->ptr, buf->bytes, cap);
        if (check(s, "SerializeFMUState", st, ANY, snap->ptr != NULL && cap >= size, e0)) {
            buf->size = size;           /* the state's bytes; the rest is slack */
            buf->mode = snap->mode;
            buf->time = snap->time;
        }
        break;
    }
    case 4: case 5: {                   /* deserialize, maybe corrupted */
        unsigned char *bytes;
        size_t size = buf->size, i;
        int corrupt = chance(40), resum = 0, mode = buf->mode;
        void *p = chance(50) ? snap->ptr : NULL;
        void *before = p;
        double time = buf->time;
        if (buf->bytes == NULL || buf->size == 0)
            break;
        if (corrupt && chance(15))
            size = below((unsigned)size + 64);      /* truncated or extended */
        bytes = calloc(size ? size : 1, 1);
        memcpy(bytes, buf->bytes, size < buf->size ? size : buf->size);
        if (corrupt) {
            unsigned flips = 1 + below(4);
            for (i = 0; i < flips && size > 0; i++)
                bytes[below((unsigned)size)] ^= (unsigned char)(1 + below(255));
            /* a corruption the checksum misses: the FMU must still only accept a state it
               can run (28-byte header, FNV-1a of the payload at 24, see fmu.c) */
            if (chance(50) && size == buf->size && size > 28) {
                uint32_t h = fnv1a(bytes + 28, size - 28);
                memcpy(bytes + 24, &h, 4);
                resum = 1;
            }
        }
        fail_in = oom;
        st = s->fmi == 2 ? fmi2DeSerializeFMUstate(s->c, (fmi2Byte *)bytes, size, &p)
                         : fmi3DeserializeFMUState(s->c, bytes, size, &p);
        fail_in = 0;
        if (resum && st == 0) {         /* the mode is what the bytes say */
            FxState fs;
            memcpy(&fs, bytes + 28, sizeof fs);
            mode = fs.mode;
            time = fs.time;
        }
        free(bytes);
        if (check(s, "DeserializeFMUState", st, ANY, !corrupt && !(oom && before == NULL), e0)) {
            if (p == NULL || (before != NULL && p != before))
                die("DeserializeFMUState: state %p into %p", p, before);
            snap->ptr = p;
            snap->mode = mode;
            snap->time = time;
        }
        break;
    }
    default: {                          /* NULL and foreign-size arguments */
        size_t size;
        st = s->fmi == 2 ? fmi2SerializedFMUstateSize(s->c, snap->ptr, NULL)
                         : fmi3SerializedFMUStateSize(s->c, snap->ptr, NULL);
        check(s, "SerializedFMUStateSize(NULL)", st, ANY, 0, e0);
        e0 = errors_logged;
        st = s->fmi == 2 ? fmi2DeSerializeFMUstate(s->c, NULL, 0, NULL)
                         : fmi3DeserializeFMUState(s->c, NULL, 0, NULL);
        check(s, "DeserializeFMUState(NULL)", st, ANY, 0, e0);
        (void)size;
        break;
    }
    }
}

/* FMI 2.0 functions of other interface types and FMI 3.0 functions this FMU does not
   support: errors, never crashes */
static void unsupported(Slot *s)
{
    unsigned long e0 = errors_logged;
    double x[4] = {0};
    fmi2ValueReference vr[2] = {0, 1};
    int st;
    if (s->fmi == 2) {
        fmi2Status status;
        fmi2Real r;
        switch (below(6)) {
        case 0: st = fmi2CancelStep(s->c); check(s, "fmi2CancelStep", st, ANY, 0, e0); break;
        case 1:
            st = fmi2GetStatus(s->c, (fmi2StatusKind)below(5), chance(90) ? &status : NULL);
            check(s, "fmi2GetStatus", st, FX_STEP_MODE | FX_TERMINATED, 0, e0);
            break;
        case 2:
            st = fmi2GetRealStatus(s->c, (fmi2StatusKind)below(5), chance(90) ? &r : NULL);
            check(s, "fmi2GetRealStatus", st, FX_STEP_MODE | FX_TERMINATED, 0, e0);
            break;
        case 3:
            st = fmi2SetTime(s->c, any_real());
            check(s, "fmi2SetTime", st, 0, 0, e0);
            break;
        case 4:
            st = fmi2GetDirectionalDerivative(s->c, vr, 2, vr, 2, x, x + 2);
            check(s, "fmi2GetDirectionalDerivative", st, ANY, 0, e0);
            break;
        default:
            st = fmi2GetDerivatives(s->c, x, 2);
            check(s, "fmi2GetDerivatives", st, 0, 0, e0);
            break;
        }
    } else {
        switch (below(4)) {
        case 0: st = fmi3EnterEventMode(s->c); check(s, "fmi3EnterEventMode", st, 0, 0, e0); break;
        case 1: st = fmi3EnterStepMode(s->c); check(s, "fmi3EnterStepMode", st, 0, 0, e0); break;
        case 2:
            st = fmi3EnterConfigurationMode(s->c);
            check(s, "fmi3EnterConfigurationMode", st, 0, 0, e0);
            break;
        default:
            st = fmi3GetDirectionalDerivative(s->c, vr, 2, vr, 2, x, 2, x + 2, 2);
            check(s, "fmi3GetDirectionalDerivative", st, ANY, 0, e0);
            break;
        }
    }
}

/* A host that ignores a failed instantiate and calls on with NULL: an error, no crash. */
static void null_instance(void)
{
    fmi2ValueReference vr = 1;
    double x = 0.0;
    int st;
    void *p = NULL;
    switch (below(5)) {
    case 0: st = chance(50) ? fmi2DoStep(NULL, 0.0, 1e-3, 0)
                            : fmi3DoStep(NULL, 0.0, 1e-3, 0, NULL, NULL, NULL, NULL); break;
    case 1: st = chance(50) ? fmi2GetReal(NULL, &vr, 1, &x) : fmi3GetFloat64(NULL, &vr, 1, &x, 1);
        break;
    case 2: st = chance(50) ? fmi2Reset(NULL) : fmi3Reset(NULL); break;
    case 3: st = chance(50) ? fmi2GetFMUstate(NULL, &p) : fmi3GetFMUState(NULL, &p); break;
    default:
        if (chance(50)) fmi2FreeInstance(NULL); else fmi3FreeInstance(NULL);
        call_no++;
        return;
    }
    if (st != 3)
        die("a call on a NULL instance returned %d", st);
    check(NULL, "call on NULL", st, 0, 0, errors_logged);
}

/* Reset, initialize and step with valid values: a legal host's run, so that the FMU gets
   deep into stepping between the abuse. */
static void to_step_mode(Slot *s)
{
    unsigned long e0 = errors_logged;
    int st = s->fmi == 2 ? fmi2Reset(s->c) : fmi3Reset(s->c);
    if (check(s, "Reset", st, ANY, 1, e0)) {
        s->mode = FX_INSTANTIATED;
        s->time = 0.0;
    }
    e0 = errors_logged;
    st = s->fmi == 2 ? fmi2EnterInitializationMode(s->c)
                     : fmi3EnterInitializationMode(s->c, 0, 0.0, 0.0, 0, 0.0);
    if (check(s, "EnterInitializationMode", st, FX_INSTANTIATED, 1, e0))
        s->mode = FX_INITIALIZATION_MODE;
    e0 = errors_logged;
    st = s->fmi == 2 ? fmi2ExitInitializationMode(s->c) : fmi3ExitInitializationMode(s->c);
    if (check(s, "ExitInitializationMode", st, FX_INITIALIZATION_MODE, 1, e0))
        s->mode = FX_STEP_MODE;
}

static void steady_run(Slot *s)
{
    int k, n = 1 + (int)below(20);
    if (s->mode != FX_STEP_MODE)
        to_step_mode(s);
    for (k = 0; k < n && s->mode == FX_STEP_MODE; k++) {
        unsigned vrs[FX_N_VARIABLES], m = vrs_of(0, s->fmi, vrs), i;
        for (i = 0; i < m; i++) {
            fmi2ValueReference r = vrs[i];
            double x;
            unsigned long e0 = errors_logged;
            int st;
            if (fx_variables[r].causality != FX_INPUT)
                continue;
            x = near(0.5);
            st = s->fmi == 2 ? fmi2SetReal(s->c, &r, 1, &x) : fmi3SetFloat64(s->c, &r, 1, &x, 1);
            check(s, "SetReal(input)", st, SET, 1, e0);
        }
        do_step(s, 1);
    }
}

int main(int argc, char **argv)
{
    unsigned long calls;
    unsigned long long seed;
    int f, k;
    if (argc < 3) {
        fprintf(stderr, "usage: fuzz SEED CALLS [-v|-vv]\n");
        return 2;
    }
    seed = strtoull(argv[1], NULL, 10);
    calls = strtoul(argv[2], NULL, 10);
    verbose = argc > 3 ? (int)strlen(argv[3]) - 1 : 0;
    rng_state = seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
    if (rng_state == 0)
        rng_state = 1;
    while (call_no < calls) {           /* call_no counts every FMI call made */
        int fmi = chance(50) ? 2 : 3;
        Slot *s = &slots[fmi - 2][below(SLOTS)];
        Slot *other = &slots[fmi - 2][below(SLOTS)];
        unsigned action = below(100);
        if (other == s || other->c == NULL)
            other = NULL;
        if (s->c == NULL) {
            instantiate(fmi, s);
            continue;
        }
        if (s->mode == ERR && chance(50)) {     /* most hosts reset after an error */
            to_step_mode(s);
            continue;
        }
        if (action < 30) set_get(s, below(100) < 70 ? 0 : (int)below(4), chance(50));
        else if (action < 50) do_step(s, 0);
        else if (action < 68) lifecycle(s);
        else if (action < 84) states(s, other);
        else if (action < 88) unsupported(s);
        else if (action < 89) null_instance();
        else if (action < 96) steady_run(s);
        else if (action < 99) to_step_mode(s);
        else free_instance(s);
    }
    /* the end: free some states, then every instance (with what states remain) */
    for (f = 0; f < 2; f++)
        for (k = 0; k < SLOTS; k++) {
            Slot *s = &slots[f][k];
            if (s->c == NULL)
                continue;
            if (chance(50)) {
                int j;
                for (j = 0; j < SNAPS; j++) {
                    void *p = s->snaps[j].ptr;
                    if (p != NULL && (f == 0 ? fmi2FreeFMUstate(s->c, &p)
                                             : fmi3FreeFMUState(s->c, &p)) != 0)
                        die("freeing a state at the end failed");
                }
            }
            free_instance(s);
        }
    for (f = 0; f < 2; f++)
        for (k = 0; k < BUFS; k++)
            free(bufs[f][k].bytes);
    if (live_blocks != 0)
        die("%ld blocks the FMU allocated with the host's allocator were never freed",
            live_blocks);
    printf("fuzz: seed %llu, %lu calls: %lu ok, %lu error, %lu successful steps, %lu messages "
           "logged, 0 failed\n", seed, call_no, n_ok, n_error, n_steps, messages_logged);
    return 0;
}
