/*
 * A minimal C importer of the StewartBumper binary, portable to every platform the FMUs ship
 * (POSIX dlopen or Windows LoadLibrary): it drives the paper's vertical impact (Table 3, the
 * double half-sine of eq. 21-22 with kappa = pi/4) through fmi2DoStep or fmi3DoStep and prints
 * the peak |load acceleration| it read back, so that tests/test_platforms.py can compare the
 * binaries of the different platforms with each other.
 *
 *   impact_host fmi2|fmi3 LIBRARY TOKEN RESOURCE_LOCATION VR_INPUT VR_OUTPUT
 *
 * VR_INPUT is the value reference of the bumper's base.a.z, set to the impact before each step,
 * or "-" for a source with no input (the ShockPulse FMU, whose own output is the impact);
 * VR_OUTPUT the output whose peak |value| after each step is printed.
 *
 * The FMI types are declared here (the few this host needs, as fmi2FunctionTypes.h and
 * fmi3FunctionTypes.h define them), so the host needs no header beside the C library's.
 * Exit status 0 and one line "peak <value>" on success; 1 and a message on stderr otherwise
 * (a call returning Warning is accepted: the linear model warns when the stroke leaves its
 * validity range, as the vertical impact makes it; anything above Warning is a failure).
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library_t;
static library_t open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(library_t lib, const char *name) { return (void *)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *library_t;
static library_t open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library_t lib, const char *name) { return dlsym(lib, name); }
#endif

/* The impact: Table 3 vertical (z), accelerations in g, times in s. */
static const double G_N = 9.80665;
static const double KAPPA = 0.78539816339744830962; /* pi / 4 */
static const double P1 = 2015.0, P2 = -1119.0, T0 = 1e-3, T1 = 5e-3, T2 = 13e-3;
/* The run: the FMUs' default communication step; long enough to contain the peak. */
static const double STEP = 1e-5;
static const int STEPS = 5000;

static double base_acceleration(double t) {
    const double pi = 3.14159265358979323846;
    if (t >= T0 && t < T1) return KAPPA * P1 * G_N * sin(pi * (t - T0) / (T1 - T0));
    if (t >= T1 && t < T2) return KAPPA * P2 * G_N * sin(pi * (t - T1) / (T2 - T1));
    return 0.0;
}

/* fmi2OK = fmi3OK = 0, fmi2Warning = fmi3Warning = 1 */
#define FMI_FAILED(status) ((status) > 1)

static int fail(const char *what) {
    fprintf(stderr, "impact_host: %s\n", what);
    return 1;
}

/* ---- FMI 2 -------------------------------------------------------------------------------- */

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Boolean;
typedef int fmi2Status; /* fmi2OK = 0 */
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

static void fmi2_logger(fmi2ComponentEnvironment env, const char *instance, fmi2Status status,
                        const char *category, const char *message, ...) {
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", instance, status, category, message);
}

static int run_fmi2(library_t lib, const char *token, const char *resources,
                    const fmi2ValueReference *in, fmi2ValueReference out, double *peak) {
    fmi2Component (*instantiate)(const char *, int, const char *, const char *,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean) =
        symbol(lib, "fmi2Instantiate");
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, double, double, fmi2Boolean, double) =
        symbol(lib, "fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = symbol(lib, "fmi2EnterInitializationMode");
    fmi2Status (*exit_init)(fmi2Component) = symbol(lib, "fmi2ExitInitializationMode");
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const double *) =
        symbol(lib, "fmi2SetReal");
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, double *) =
        symbol(lib, "fmi2GetReal");
    fmi2Status (*do_step)(fmi2Component, double, double, fmi2Boolean) = symbol(lib, "fmi2DoStep");
    fmi2Status (*terminate)(fmi2Component) = symbol(lib, "fmi2Terminate");
    void (*free_instance)(fmi2Component) = symbol(lib, "fmi2FreeInstance");
    if (!instantiate || !setup || !enter || !exit_init || !set_real || !get_real || !do_step ||
        !terminate || !free_instance)
        return fail("an fmi2 function is missing");

    fmi2CallbackFunctions callbacks = {fmi2_logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("impact", 1 /* fmi2CoSimulation */, token, resources, &callbacks, 0, 0);
    if (!c) return fail("fmi2Instantiate returned NULL");
    if (FMI_FAILED(setup(c, 0, 0.0, 0.0, 0, 0.0)) || FMI_FAILED(enter(c)) || FMI_FAILED(exit_init(c))) return fail("fmi2 initialization failed");
    *peak = 0.0;
    for (int k = 0; k < STEPS; k++) {
        double t = k * STEP, a = base_acceleration(t), y = 0.0;
        if ((in && FMI_FAILED(set_real(c, in, 1, &a))) || FMI_FAILED(do_step(c, t, STEP, 1)) ||
            FMI_FAILED(get_real(c, &out, 1, &y)))
            return fail("fmi2 step failed");
        if (fabs(y) > *peak) *peak = fabs(y);
    }
    if (FMI_FAILED(terminate(c))) return fail("fmi2Terminate failed");
    free_instance(c);
    return 0;
}

/* ---- FMI 3 -------------------------------------------------------------------------------- */

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef unsigned int fmi3ValueReference;
typedef int fmi3Status; /* fmi3OK = 0 */

static void fmi3_logger(fmi3InstanceEnvironment env, fmi3Status status, const char *category,
                        const char *message) {
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", status, category, message);
}

static int run_fmi3(library_t lib, const char *token, const char *resources,
                    const fmi3ValueReference *in, fmi3ValueReference out, double *peak) {
    fmi3Instance (*instantiate)(const char *, const char *, const char *, bool, bool, bool, bool,
                                const fmi3ValueReference *, size_t, fmi3InstanceEnvironment,
                                void (*)(fmi3InstanceEnvironment, fmi3Status, const char *, const char *),
                                void *) = symbol(lib, "fmi3InstantiateCoSimulation");
    fmi3Status (*enter)(fmi3Instance, bool, double, double, bool, double) =
        symbol(lib, "fmi3EnterInitializationMode");
    fmi3Status (*exit_init)(fmi3Instance) = symbol(lib, "fmi3ExitInitializationMode");
    fmi3Status (*set_float)(fmi3Instance, const fmi3ValueReference *, size_t, const double *, size_t) =
        symbol(lib, "fmi3SetFloat64");
    fmi3Status (*get_float)(fmi3Instance, const fmi3ValueReference *, size_t, double *, size_t) =
        symbol(lib, "fmi3GetFloat64");
    fmi3Status (*do_step)(fmi3Instance, double, double, bool, bool *, bool *, bool *, double *) =
        symbol(lib, "fmi3DoStep");
    fmi3Status (*terminate)(fmi3Instance) = symbol(lib, "fmi3Terminate");
    void (*free_instance)(fmi3Instance) = symbol(lib, "fmi3FreeInstance");
    if (!instantiate || !enter || !exit_init || !set_float || !get_float || !do_step || !terminate ||
        !free_instance)
        return fail("an fmi3 function is missing");

    fmi3Instance c = instantiate("impact", token, resources, false, false, false, false, NULL, 0, NULL,
                                 fmi3_logger, NULL);
    if (!c) return fail("fmi3InstantiateCoSimulation returned NULL");
    if (FMI_FAILED(enter(c, false, 0.0, 0.0, false, 0.0)) || FMI_FAILED(exit_init(c))) return fail("fmi3 initialization failed");
    *peak = 0.0;
    for (int k = 0; k < STEPS; k++) {
        double t = k * STEP, a = base_acceleration(t), y = 0.0, last = 0.0;
        bool event = false, stop = false, early = false;
        if ((in && FMI_FAILED(set_float(c, in, 1, &a, 1))) ||
            FMI_FAILED(do_step(c, t, STEP, true, &event, &stop, &early, &last)) ||
            FMI_FAILED(get_float(c, &out, 1, &y, 1)))
            return fail("fmi3 step failed");
        if (fabs(y) > *peak) *peak = fabs(y);
    }
    if (FMI_FAILED(terminate(c))) return fail("fmi3Terminate failed");
    free_instance(c);
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 7)
        return fail("usage: impact_host fmi2|fmi3 LIBRARY TOKEN RESOURCE_LOCATION VR_INPUT VR_OUTPUT");
    library_t lib = open_library(argv[2]);
    if (!lib) return fail("cannot load the library");
    unsigned int input = (unsigned int)strtoul(argv[5], NULL, 10);
    const unsigned int *in = strcmp(argv[5], "-") == 0 ? NULL : &input;
    unsigned int out = (unsigned int)strtoul(argv[6], NULL, 10);
    double peak = 0.0;
    int status;
    if (strcmp(argv[1], "fmi2") == 0)
        status = run_fmi2(lib, argv[3], argv[4], in, out, &peak);
    else if (strcmp(argv[1], "fmi3") == 0)
        status = run_fmi3(lib, argv[3], argv[4], in, out, &peak);
    else
        return fail("the first argument must be fmi2 or fmi3");
    if (status == 0) printf("peak %.17g\n", peak);
    return status;
}
