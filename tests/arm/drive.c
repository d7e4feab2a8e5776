/* drive.c: the two-link arm's native FMUs (TwoLinkArm, ComputedTorque: their FMI 3.0
   binaries, which every platform ships, or with FX_DRIVE_FMI2 defined (drive2.c) their
   FMI 2.0 ones, linux64 and win64) driven with no Python, for tests/test_platforms.py:
   built for each platform and run natively, under wine or under qemu-aarch64.

       drive <TwoLinkArm binary> <ComputedTorque binary>

   The arm (both disturbances example1, joint 2's scaled by -2, noise, both actuator limits)
   under the computed torque of acceleration commands v1 = 40 sin 3t, v2 = -30 cos 2t, in
   a Gauss-Seidel order: the torque steps on the arm's measurements at t, the arm on its
   torques, then the arm's applied torques are set into the torque unit and its v_applied
   read (the declared feedthrough). 900 steps of 3 ms; one line per step on stdout: the
   arm's 8 outputs and the torque's 4, each as the 16 hex digits of its bits (exact, and
   the same with every C library's printf). Value references and tokens come
   from the generated arm_drive.h (tests/test_platforms.py). Exit code 1 on any failed call. */
#define _POSIX_C_SOURCE 200809L

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef FX_DRIVE_FMI2
#include "fmi2FunctionTypes.h"
typedef fmi2ValueReference Vr;
#define TOKEN(prefix) prefix##_GUID
#else
#include "fmi3FunctionTypes.h"
typedef fmi3ValueReference Vr;
#define TOKEN(prefix) prefix##_INSTANTIATION_TOKEN
#endif
#include "arm_drive.h"

typedef struct {
#ifdef FX_DRIVE_FMI2
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetRealTYPE *set;
    fmi2SetIntegerTYPE *set_int;
    fmi2GetRealTYPE *get;
    fmi2DoStepTYPE *step;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2Component c;
#else
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3SetFloat64TYPE *set;
    fmi3SetInt32TYPE *set_int;
    fmi3GetFloat64TYPE *get;
    fmi3DoStepTYPE *step;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3Instance c;
#endif
} Fmu;

static void (*sym(void *lib, const char *name))(void)
{
    void (*f)(void) = NULL;
#ifdef _WIN32
    FARPROC p = GetProcAddress((HMODULE)lib, name);
    memcpy(&f, &p, sizeof f);
#else
    void *p = dlsym(lib, name);
    memcpy(&f, &p, sizeof f);
#endif
    if (f == NULL) {
        fprintf(stderr, "drive: no %s\n", name);
        exit(1);
    }
    return f;
}

static void check(int s, const char *what)
{
    if (s != 0) {       /* fmi2OK = fmi3OK = 0 */
        fprintf(stderr, "drive: %s returned %d\n", what, s);
        exit(1);
    }
}

#ifdef FX_DRIVE_FMI2
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    (void)category;
    fprintf(stderr, "drive: %s (%d): %s\n", name, (int)status, message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
#endif

static Fmu load(const char *path, const char *token)
{
    Fmu u;
#ifdef _WIN32
    void *lib = (void *)LoadLibraryA(path);
#else
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (lib == NULL) {
        fprintf(stderr, "drive: cannot load %s\n", path);
        exit(1);
    }
#ifdef FX_DRIVE_FMI2
    u.instantiate = (fmi2InstantiateTYPE *)sym(lib, "fmi2Instantiate");
    u.setup = (fmi2SetupExperimentTYPE *)sym(lib, "fmi2SetupExperiment");
    u.enter = (fmi2EnterInitializationModeTYPE *)sym(lib, "fmi2EnterInitializationMode");
    u.exit_init = (fmi2ExitInitializationModeTYPE *)sym(lib, "fmi2ExitInitializationMode");
    u.set = (fmi2SetRealTYPE *)sym(lib, "fmi2SetReal");
    u.set_int = (fmi2SetIntegerTYPE *)sym(lib, "fmi2SetInteger");
    u.get = (fmi2GetRealTYPE *)sym(lib, "fmi2GetReal");
    u.step = (fmi2DoStepTYPE *)sym(lib, "fmi2DoStep");
    u.free_instance = (fmi2FreeInstanceTYPE *)sym(lib, "fmi2FreeInstance");
    u.c = u.instantiate("drive", fmi2CoSimulation, token, NULL, &callbacks, fmi2False,
                        fmi2False);
#else
    u.instantiate = (fmi3InstantiateCoSimulationTYPE *)sym(lib, "fmi3InstantiateCoSimulation");
    u.enter = (fmi3EnterInitializationModeTYPE *)sym(lib, "fmi3EnterInitializationMode");
    u.exit_init = (fmi3ExitInitializationModeTYPE *)sym(lib, "fmi3ExitInitializationMode");
    u.set = (fmi3SetFloat64TYPE *)sym(lib, "fmi3SetFloat64");
    u.set_int = (fmi3SetInt32TYPE *)sym(lib, "fmi3SetInt32");
    u.get = (fmi3GetFloat64TYPE *)sym(lib, "fmi3GetFloat64");
    u.step = (fmi3DoStepTYPE *)sym(lib, "fmi3DoStep");
    u.free_instance = (fmi3FreeInstanceTYPE *)sym(lib, "fmi3FreeInstance");
    u.c = u.instantiate("drive", token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL,
                        0, NULL, NULL, NULL);
#endif
    if (u.c == NULL) {
        fprintf(stderr, "drive: cannot instantiate %s\n", path);
        exit(1);
    }
#ifdef FX_DRIVE_FMI2
    check(u.setup(u.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setupExperiment");
    check(u.enter(u.c), "enterInitializationMode");
#else
    check(u.enter(u.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "enterInitializationMode");
#endif
    return u;
}

static void set_reals(Fmu *u, const Vr *vr, size_t n, const double *x)
{
#ifdef FX_DRIVE_FMI2
    check(u->set(u->c, vr, n, x), "setReal");
#else
    check(u->set(u->c, vr, n, x, n), "setFloat64");
#endif
}

static void get_reals(Fmu *u, const Vr *vr, size_t n, double *x)
{
#ifdef FX_DRIVE_FMI2
    check(u->get(u->c, vr, n, x), "getReal");
#else
    check(u->get(u->c, vr, n, x, n), "getFloat64");
#endif
}

static void set_choice(Fmu *u, Vr vr, int value)
{
#ifdef FX_DRIVE_FMI2
    fmi2Integer x = value;
    check(u->set_int(u->c, &vr, 1, &x), "setInteger");
#else
    fmi3Int32 x = value;
    check(u->set_int(u->c, &vr, 1, &x, 1), "setInt32");
#endif
}

static void set1(Fmu *u, Vr vr, double x)
{
    set_reals(u, &vr, 1, &x);
}

static void print_bits(double x, char end)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    printf("%08x%08x%c", (unsigned)(b >> 32), (unsigned)(b & 0xffffffffu), end);
}

static void step(Fmu *u, double t, double h)
{
#ifdef FX_DRIVE_FMI2
    check(u->step(u->c, t, h, fmi2True), "doStep");
#else
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    check(u->step(u->c, t, h, fmi3True, &event, &terminate, &early, &last), "doStep");
#endif
}

int main(int argc, char **argv)
{
    static const Vr arm_out[8] = {ARM_VR_q1, ARM_VR_q2, ARM_VR_qd1, ARM_VR_qd2,
                                                  ARM_VR_d1, ARM_VR_d2, ARM_VR_tau1_applied,
                                                  ARM_VR_tau2_applied};
    static const Vr arm_in[2] = {ARM_VR_tau1, ARM_VR_tau2};
    static const Vr torque_in[6] = {TORQUE_VR_v1, TORQUE_VR_v2, TORQUE_VR_q1,
                                                    TORQUE_VR_q2, TORQUE_VR_qd1,
                                                    TORQUE_VR_qd2};
    static const Vr torque_out[4] = {TORQUE_VR_tau1, TORQUE_VR_tau2,
                                                     TORQUE_VR_v1_applied,
                                                     TORQUE_VR_v2_applied};
    static const Vr torque_applied[2] = {TORQUE_VR_tau1_applied,
                                                         TORQUE_VR_tau2_applied};
    const double h = 3e-3;
    double arm[8], torque[4], in[6];
    Fmu a, q;
    long k;
    int i;
    if (argc != 3) {
        fprintf(stderr, "usage: drive <TwoLinkArm binary> <ComputedTorque binary>\n");
        return 2;
    }
    a = load(argv[1], TOKEN(ARM));
    q = load(argv[2], TOKEN(TORQUE));
    set_choice(&a, ARM_VR_disturbance2, 4);           /* example1 */
    set1(&a, ARM_VR_d_scale2, -2.0);
    set1(&a, ARM_VR_arm_noise_q, 1e-3);
    set1(&a, ARM_VR_arm_noise_qd, 1e-2);
    set1(&a, ARM_VR_arm_noise_seed, 7.0);
    set1(&a, ARM_VR_tau1_max, 35.0);
    set1(&a, ARM_VR_tau2_max, 6.0);
    set1(&a, ARM_VR_q1_0, -0.5);
    set1(&a, ARM_VR_q2_0, 0.8);
    set1(&q, TORQUE_VR_m2_nominal, 2.0);
    check(a.exit_init(a.c), "exitInitializationMode");
    check(q.exit_init(q.c), "exitInitializationMode");
    get_reals(&a, arm_out, 8, arm);
    for (k = 0; k < 900; k++) {
        double t = (double)k * h;
        in[0] = 40.0 * sin(3.0 * t);
        in[1] = -30.0 * cos(2.0 * t);
        for (i = 0; i < 4; i++)
            in[2 + i] = arm[i];
        set_reals(&q, torque_in, 6, in);
        step(&q, t, h);
        get_reals(&q, torque_out, 4, torque);
        set_reals(&a, arm_in, 2, torque);
        step(&a, t, h);
        get_reals(&a, arm_out, 8, arm);
        set_reals(&q, torque_applied, 2, arm + 6);
        get_reals(&q, torque_out, 4, torque);
        for (i = 0; i < 8; i++)
            print_bits(arm[i], ',');
        for (i = 0; i < 4; i++)
            print_bits(torque[i], i < 3 ? ',' : '\n');
    }
    a.free_instance(a.c);
    q.free_instance(q.c);
    return 0;
}
