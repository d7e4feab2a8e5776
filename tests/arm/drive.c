/* drive.c: the two-link arm's native FMUs (TwoLinkArm, ComputedTorque: their FMI 3.0
   binaries, which every platform ships) driven with no Python, for tests/test_platforms.py:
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

#include "fmi3FunctionTypes.h"
#include "arm_drive.h"

typedef struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3SetFloat64TYPE *set;
    fmi3SetInt64TYPE *set_int;
    fmi3GetFloat64TYPE *get;
    fmi3DoStepTYPE *step;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3Instance c;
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

static void check(fmi3Status s, const char *what)
{
    if (s != fmi3OK) {
        fprintf(stderr, "drive: %s returned %d\n", what, (int)s);
        exit(1);
    }
}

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
    u.instantiate = (fmi3InstantiateCoSimulationTYPE *)sym(lib, "fmi3InstantiateCoSimulation");
    u.enter = (fmi3EnterInitializationModeTYPE *)sym(lib, "fmi3EnterInitializationMode");
    u.exit_init = (fmi3ExitInitializationModeTYPE *)sym(lib, "fmi3ExitInitializationMode");
    u.set = (fmi3SetFloat64TYPE *)sym(lib, "fmi3SetFloat64");
    u.set_int = (fmi3SetInt64TYPE *)sym(lib, "fmi3SetInt64");
    u.get = (fmi3GetFloat64TYPE *)sym(lib, "fmi3GetFloat64");
    u.step = (fmi3DoStepTYPE *)sym(lib, "fmi3DoStep");
    u.free_instance = (fmi3FreeInstanceTYPE *)sym(lib, "fmi3FreeInstance");
    u.c = u.instantiate("drive", token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL,
                        0, NULL, NULL, NULL);
    if (u.c == NULL) {
        fprintf(stderr, "drive: cannot instantiate %s\n", path);
        exit(1);
    }
    check(u.enter(u.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "enterInitializationMode");
    return u;
}

static void set1(Fmu *u, fmi3ValueReference vr, double x)
{
    check(u->set(u->c, &vr, 1, &x, 1), "setFloat64");
}

static void print_bits(double x, char end)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    printf("%08x%08x%c", (unsigned)(b >> 32), (unsigned)(b & 0xffffffffu), end);
}

static void step(Fmu *u, double t, double h)
{
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    check(u->step(u->c, t, h, fmi3True, &event, &terminate, &early, &last), "doStep");
}

int main(int argc, char **argv)
{
    static const fmi3ValueReference arm_out[8] = {ARM_VR_q1, ARM_VR_q2, ARM_VR_qd1, ARM_VR_qd2,
                                                  ARM_VR_d1, ARM_VR_d2, ARM_VR_tau1_applied,
                                                  ARM_VR_tau2_applied};
    static const fmi3ValueReference arm_in[2] = {ARM_VR_tau1, ARM_VR_tau2};
    static const fmi3ValueReference torque_in[6] = {TORQUE_VR_v1, TORQUE_VR_v2, TORQUE_VR_q1,
                                                    TORQUE_VR_q2, TORQUE_VR_qd1,
                                                    TORQUE_VR_qd2};
    static const fmi3ValueReference torque_out[4] = {TORQUE_VR_tau1, TORQUE_VR_tau2,
                                                     TORQUE_VR_v1_applied,
                                                     TORQUE_VR_v2_applied};
    static const fmi3ValueReference torque_applied[2] = {TORQUE_VR_tau1_applied,
                                                         TORQUE_VR_tau2_applied};
    const fmi3ValueReference disturbance2 = ARM_VR_disturbance2;
    const fmi3Int64 example1 = 4;
    const double h = 3e-3;
    double arm[8], torque[4], in[6];
    Fmu a, q;
    long k;
    int i;
    if (argc != 3) {
        fprintf(stderr, "usage: drive <TwoLinkArm binary> <ComputedTorque binary>\n");
        return 2;
    }
    a = load(argv[1], ARM_INSTANTIATION_TOKEN);
    q = load(argv[2], TORQUE_INSTANTIATION_TOKEN);
    check(a.set_int(a.c, &disturbance2, 1, &example1, 1), "setInt64");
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
    check(a.get(a.c, arm_out, 8, arm, 8), "getFloat64");
    for (k = 0; k < 900; k++) {
        double t = (double)k * h;
        in[0] = 40.0 * sin(3.0 * t);
        in[1] = -30.0 * cos(2.0 * t);
        for (i = 0; i < 4; i++)
            in[2 + i] = arm[i];
        check(q.set(q.c, torque_in, 6, in, 6), "setFloat64");
        step(&q, t, h);
        check(q.get(q.c, torque_out, 4, torque, 4), "getFloat64");
        check(a.set(a.c, arm_in, 2, torque, 2), "setFloat64");
        step(&a, t, h);
        check(a.get(a.c, arm_out, 8, arm, 8), "getFloat64");
        check(q.set(q.c, torque_applied, 2, arm + 6, 2), "setFloat64");
        check(q.get(q.c, torque_out, 4, torque, 4), "getFloat64");
        for (i = 0; i < 8; i++)
            print_bits(arm[i], ',');
        for (i = 0; i < 4; i++)
            print_bits(torque[i], i < 3 ? ',' : '\n');
    }
    a.free_instance(a.c);
    q.free_instance(q.c);
    return 0;
}
