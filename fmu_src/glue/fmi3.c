/* fmi3.c: the FMI 3.0 co-simulation front of every native model: the fmi3 functions, which
   states allow each (FMI 3.0, 4.2), and the translation to the shared glue (fmu.c). The FMU
   has no Event Mode, no clocks, no intermediate update and only scalar Float64, Boolean and
   Int32 (the choices) variables; every other function logs "not supported" and returns
   fmi3Error. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu.h"

#define ANY_STATE (FX_INSTANTIATED | FX_INITIALIZATION_MODE | FX_STEP_MODE | FX_TERMINATED \
                   | FX_ERROR_STATE)
#define MASK_GET (FX_INITIALIZATION_MODE | FX_STEP_MODE | FX_TERMINATED | FX_ERROR_STATE)
#define MASK_SET (FX_INSTANTIATED | FX_INITIALIZATION_MODE | FX_STEP_MODE)
#define MASK_GET_STATE (FX_INSTANTIATED | FX_INITIALIZATION_MODE | FX_STEP_MODE | FX_TERMINATED)

static void emit3(void (*host_logger)(void), void *env, const char *name, FxStatus status,
                  const char *category, const char *message)
{
    fmi3LogMessageCallback log = (fmi3LogMessageCallback)host_logger;
    (void)name;
    log(env, (fmi3Status)status, category, message);
}

#define BEGIN(fn, mask)                                                 \
    FxInstance *inst = (FxInstance *)instance;                          \
    if (fx_begin(inst, fn, mask) != FX_OK)                              \
        return fmi3Error

#define NOT_SUPPORTED(fn) return (fmi3Status)fx_not_supported((FxInstance *)instance, fn)

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                               size_t nCategories, const fmi3String categories[])
{
    BEGIN("fmi3SetDebugLogging", ANY_STATE);
    return (fmi3Status)fx_set_debug_logging(inst, "fmi3SetDebugLogging", loggingOn,
                                            nCategories, categories);
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    void (*logger)(void) = logMessage != NULL ? (void (*)(void))logMessage : NULL;
    const char *why = NULL;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;            /* errors are always logged; logCalls via fmi3SetDebugLogging */
    (void)earlyReturnAllowed;   /* the FMU never returns early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (eventModeUsed)
        why = "fmi3InstantiateCoSimulation: eventModeUsed = true, but this FMU has no Event "
              "Mode (hasEventMode = false)";
    else if (nRequiredIntermediateVariables > 0)
        why = "fmi3InstantiateCoSimulation: this FMU provides no intermediate update";
    if (why != NULL) {
        if (logger != NULL)
            emit3(logger, instanceEnvironment, instanceName, FX_ERROR, "logStatusError", why);
        return NULL;
    }
    return fx_instantiate(3, "fmi3InstantiateCoSimulation", instanceName, instantiationToken,
                          FX_INSTANTIATION_TOKEN, emit3, logger, instanceEnvironment, calloc,
                          free);
}

static fmi3Instance not_co_simulation(fmi3InstanceEnvironment env,
                                      fmi3LogMessageCallback logMessage, const char *fn)
{
    if (logMessage != NULL)
        logMessage(env, fmi3Error, "logStatusError", fn);
    return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn;
    return not_co_simulation(instanceEnvironment, logMessage,
                             "fmi3InstantiateModelExchange: this FMU supports co-simulation "
                             "only");
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    return not_co_simulation(instanceEnvironment, logMessage,
                             "fmi3InstantiateScheduledExecution: this FMU supports "
                             "co-simulation only");
}

void fmi3FreeInstance(fmi3Instance instance)
{
    FxInstance *inst = (FxInstance *)instance;
    if (inst == NULL || inst->magic != FX_INSTANCE_MAGIC)
        return;
    if (inst->log_calls)
        fx_begin(inst, "fmi3FreeInstance", ANY_STATE);
    fx_free_instance(inst);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    BEGIN("fmi3EnterInitializationMode", FX_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    if (fx_setup_experiment(inst, "fmi3EnterInitializationMode", startTime, stopTimeDefined,
                            stopTime) != FX_OK)
        return fmi3Error;
    return (fmi3Status)fx_enter_initialization_mode(inst, "fmi3EnterInitializationMode");
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    BEGIN("fmi3ExitInitializationMode", FX_INITIALIZATION_MODE);
    return (fmi3Status)fx_exit_initialization_mode(inst, "fmi3ExitInitializationMode");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    BEGIN("fmi3Terminate", FX_STEP_MODE);
    return (fmi3Status)fx_terminate(inst, "fmi3Terminate");
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    BEGIN("fmi3Reset", ANY_STATE);
    return (fmi3Status)fx_reset(inst, "fmi3Reset");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    BEGIN("fmi3DoStep", FX_STEP_MODE);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL
        || lastSuccessfulTime == NULL)
        return (fmi3Status)fx_fail(inst, "fmi3DoStep: NULL output argument");
    if (fx_do_step(inst, "fmi3DoStep", currentCommunicationPoint, communicationStepSize)
        != FX_OK)
        return fmi3Error;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = inst->s.time;
    return fmi3OK;
}

/* -- variables: all scalar, so nValues must equal nValueReferences ---------------------------- */
#define CHECK_ARRAYS(fn)                                                                 \
    if (nValueReferences > 0 && (valueReferences == NULL || values == NULL))             \
        return (fmi3Status)fx_fail(inst, "%s: NULL array with nValueReferences = %u", fn, \
                                   (unsigned)nValueReferences);                          \
    if (nValues != nValueReferences)                                                     \
        return (fmi3Status)fx_fail(inst, "%s: nValues = %u, but the %u variables are "    \
                                   "scalars", fn, (unsigned)nValues,                      \
                                   (unsigned)nValueReferences)

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    size_t i;
    BEGIN("fmi3GetFloat64", MASK_GET);
    CHECK_ARRAYS("fmi3GetFloat64");
    for (i = 0; i < nValueReferences; i++)
        if (fx_get_real(inst, "fmi3GetFloat64", valueReferences[i], &values[i]) != FX_OK)
            return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[],
                          size_t nValues)
{
    size_t i;
    BEGIN("fmi3SetFloat64", MASK_SET);
    CHECK_ARRAYS("fmi3SetFloat64");
    for (i = 0; i < nValueReferences; i++)
        if (fx_set_real(inst, "fmi3SetFloat64", valueReferences[i], values[i]) != FX_OK)
            return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    size_t i;
    int b;
    BEGIN("fmi3GetBoolean", MASK_GET);
    CHECK_ARRAYS("fmi3GetBoolean");
    for (i = 0; i < nValueReferences; i++) {
        if (fx_get_boolean(inst, "fmi3GetBoolean", valueReferences[i], &b) != FX_OK)
            return fmi3Error;
        values[i] = b ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[],
                          size_t nValues)
{
    size_t i;
    BEGIN("fmi3SetBoolean", MASK_SET);
    CHECK_ARRAYS("fmi3SetBoolean");
    for (i = 0; i < nValueReferences; i++)
        if (fx_set_boolean(inst, "fmi3SetBoolean", valueReferences[i], values[i] ? 1 : 0)
            != FX_OK)
            return fmi3Error;
    return fmi3OK;
}

/* The choices (FMI 2.0 Integer, FMI 3.0 Int32): the law, the disturbance, ... */
fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    size_t i;
    long long x;
    BEGIN("fmi3GetInt32", MASK_GET);
    CHECK_ARRAYS("fmi3GetInt32");
    for (i = 0; i < nValueReferences; i++) {
        if (fx_get_integer(inst, "fmi3GetInt32", valueReferences[i], &x) != FX_OK)
            return fmi3Error;
        values[i] = (fmi3Int32)x;
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    size_t i;
    BEGIN("fmi3SetInt32", MASK_SET);
    CHECK_ARRAYS("fmi3SetInt32");
    for (i = 0; i < nValueReferences; i++)
        if (fx_set_integer(inst, "fmi3SetInt32", valueReferences[i], values[i]) != FX_OK)
            return fmi3Error;
    return fmi3OK;
}

/* Types this FMU has no variable of: none is fine, any value reference is an error. */
#define NO_VARIABLES_OF(fn, type, mask)                                                 \
    BEGIN(fn, mask);                                                                    \
    CHECK_ARRAYS(fn);                                                                   \
    return nValueReferences == 0 ? fmi3OK                                               \
        : (fmi3Status)fx_wrong_type(inst, fn, valueReferences[0], type)

#define GETTER(name, ctype)                                                              \
    fmi3Status fmi3Get##name(fmi3Instance instance,                                      \
                             const fmi3ValueReference valueReferences[],                 \
                             size_t nValueReferences, ctype values[], size_t nValues)    \
    {                                                                                    \
        NO_VARIABLES_OF("fmi3Get" #name, #name, MASK_GET);                               \
    }
#define SETTER(name, ctype)                                                              \
    fmi3Status fmi3Set##name(fmi3Instance instance,                                      \
                             const fmi3ValueReference valueReferences[],                 \
                             size_t nValueReferences, const ctype values[],              \
                             size_t nValues)                                             \
    {                                                                                    \
        NO_VARIABLES_OF("fmi3Set" #name, #name, MASK_SET);                               \
    }

GETTER(Float32, fmi3Float32)
GETTER(Int8, fmi3Int8)
GETTER(UInt8, fmi3UInt8)
GETTER(Int16, fmi3Int16)
GETTER(UInt16, fmi3UInt16)
GETTER(Int64, fmi3Int64)
GETTER(UInt32, fmi3UInt32)
GETTER(String, fmi3String)
GETTER(UInt64, fmi3UInt64)
SETTER(Float32, fmi3Float32)
SETTER(Int8, fmi3Int8)
SETTER(UInt8, fmi3UInt8)
SETTER(Int16, fmi3Int16)
SETTER(UInt16, fmi3UInt16)
SETTER(Int64, fmi3Int64)
SETTER(UInt32, fmi3UInt32)
SETTER(String, fmi3String)
SETTER(UInt64, fmi3UInt64)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    (void)valueSizes;
    {
        NO_VARIABLES_OF("fmi3GetBinary", "Binary", MASK_GET);
    }
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    {
        NO_VARIABLES_OF("fmi3SetBinary", "Binary", MASK_SET);
    }
}

/* -- FMU states ------------------------------------------------------------------------------- */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    BEGIN("fmi3GetFMUState", MASK_GET_STATE);
    return (fmi3Status)fx_get_state(inst, "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    BEGIN("fmi3SetFMUState", ANY_STATE);
    return (fmi3Status)fx_set_state(inst, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    BEGIN("fmi3FreeFMUState", ANY_STATE);
    return (fmi3Status)fx_free_state(inst, "fmi3FreeFMUState", FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size)
{
    BEGIN("fmi3SerializedFMUStateSize", ANY_STATE);
    (void)FMUState;
    if (size == NULL)
        return (fmi3Status)fx_fail(inst, "fmi3SerializedFMUStateSize: size is NULL");
    *size = fx_serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    BEGIN("fmi3SerializeFMUState", ANY_STATE);
    return (fmi3Status)fx_serialize(inst, "fmi3SerializeFMUState", FMUState, serializedState,
                                    size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    BEGIN("fmi3DeserializeFMUState", ANY_STATE);
    return (fmi3Status)fx_deserialize(inst, "fmi3DeserializeFMUState", serializedState, size,
                                      FMUState);
}

/* -- not this FMU's features ------------------------------------------------------------------ */
fmi3Status fmi3EnterEventMode(fmi3Instance instance) { NOT_SUPPORTED("fmi3EnterEventMode"); }
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { NOT_SUPPORTED("fmi3EnterStepMode"); }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    NOT_SUPPORTED("fmi3EnterConfigurationMode");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    NOT_SUPPORTED("fmi3ExitConfigurationMode");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    NOT_SUPPORTED("fmi3EvaluateDiscreteStates");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    NOT_SUPPORTED("fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    (void)valueReferences; (void)nValueReferences; (void)values;
    NOT_SUPPORTED("fmi3GetClock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    (void)valueReferences; (void)nValueReferences; (void)values;
    NOT_SUPPORTED("fmi3SetClock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference; (void)nDependencies;
    NOT_SUPPORTED("fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    (void)dependent; (void)elementIndicesOfDependent; (void)independents;
    (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies;
    NOT_SUPPORTED("fmi3GetVariableDependencies");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance,
                                        const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns,
                                        const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    NOT_SUPPORTED("fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    NOT_SUPPORTED("fmi3GetAdjointDerivative");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers;
    NOT_SUPPORTED("fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    (void)qualifiers;
    NOT_SUPPORTED("fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    NOT_SUPPORTED("fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    NOT_SUPPORTED("fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences; (void)nValueReferences; (void)intervals;
    NOT_SUPPORTED("fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    NOT_SUPPORTED("fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    NOT_SUPPORTED("fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    NOT_SUPPORTED("fmi3SetShiftFraction");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance,
                                    fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate; (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged; (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined; (void)nextEventTime;
    NOT_SUPPORTED("fmi3UpdateDiscreteStates");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation;
    NOT_SUPPORTED("fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    NOT_SUPPORTED("fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates; (void)nContinuousStates;
    NOT_SUPPORTED("fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    (void)derivatives; (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators)
{
    (void)eventIndicators; (void)nEventIndicators;
    NOT_SUPPORTED("fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates; (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    (void)nominals; (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    NOT_SUPPORTED("fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    NOT_SUPPORTED("fmi3GetNumberOfContinuousStates");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues;
    NOT_SUPPORTED("fmi3GetOutputDerivatives");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference; (void)activationTime;
    NOT_SUPPORTED("fmi3ActivateModelPartition");
}
