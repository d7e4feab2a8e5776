"""The native FMUs: models in C99 run by one shared FMI 2.0 / 3.0 glue (fmu_src/native/:
state machine, logging, variable access, doStep, FMU states), as FMI 2.0 and FMI 3.0
co-simulation units that need no Python in the host.

A model is one description (`Model`: name, table rows, inputs, outputs, tunable names, its
own C sources, description); everything a host reads about its interface is generated here
from it, from the one parameter table (fxsmc.parameters.TABLE) and fxsmc.interface, exactly
as its pythonfmu face declares it: both modelDescription.xml files and its C variable header
(value references, start values, valid ranges and their texts, GUID / instantiation token).
Each model's C holds only its law or physics and checks (`model.c`, with its Python face:
the controller in fmu_src/controller/, the plant and reference in plant/native/); the glue
holds FMI and nothing about any model. `build_native` compiles each model with the glue for
every platform (fxsmc.platforms) and packs the FMUs, sources included
(sources/buildDescription.xml for FMI 3.0).
"""
import hashlib
import os
import shutil
import tempfile
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from . import __version__, parameters, platforms
from .fmi import UNITS
from . import interface

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ROOT / "fmu_src" / "native"          # the shared FMI glue
GLUE_SOURCES = ("variables.h", "variables.c", "fmu.h", "fmu.c")
FRONT = {2: "fmi2.c", 3: "fmi3.c"}
PLANT_SOURCES = ROOT / "plant" / "native"
# The binaries/ folder of this machine's platform (all platforms: fxsmc.platforms).
PLATFORM = {2: platforms.NATIVE.fmi2, 3: platforms.NATIVE.fmi3}
LOG_CATEGORIES = (("logStatusError", "error messages (always sent)"),
                  ("logCalls", "every FMI call (only when enabled by setDebugLogging)"))
# The C code maps the position of the controller's name in this tuple to its law.
C_LAW_ORDER = ("proposed", "proposed-as-printed", "proposed-discontinuous", "li", "liu")
# The compiler flags (-ffp-contract=off: every + and * rounds as in CPython;
# -fvisibility=hidden: the FMI 2 and FMI 3 binaries never bind each other's internals)
# are fxsmc.platforms', the same on every platform.


def _controller_header_extra():
    if tuple(parameters.CONTROLLERS) != C_LAW_ORDER:
        raise RuntimeError("fxsmc.parameters.CONTROLLERS changed: update FxLawKind in "
                           "fmu_src/controller/model.h and C_LAW_ORDER")
    names = ", ".join(_c_string(c) for c in parameters.CONTROLLERS)
    return (f"#define FX_N_CONTROLLERS {len(parameters.CONTROLLERS)}\n"
            f"#define FX_CONTROLLER_NAMES {{{names}}}\n\n")


@dataclass(frozen=True)
class Model:
    """One native model: what its FMUs declare and which C files hold it."""
    name: str                   # modelName = modelIdentifier (the binary's name)
    fmu_names: dict             # {2: FMU file stem, 3: ...}
    description: str
    rows: tuple                 # its parameters: rows of fxsmc.parameters.TABLE
    inputs: tuple               # (name, start, unit, description), as fxsmc.interface
    outputs: tuple
    tunable: frozenset          # names of the rows that may change between steps
    sources: dict               # {name in sources/: path}: model.h, model.c and its physics
    header: str                 # the generated variable header model.h includes
    # Outputs "exact" (start value until the first step) or "calculated" when
    # initialization ends (InitialUnknowns, depending on every parameter and the inputs
    # of initial_input_dependencies), as the pythonfmu face declares them.
    outputs_initial: str = "exact"
    initial_input_dependencies: dict = field(default_factory=dict)
    header_extra: object = None  # () -> C text for the header (the controller's law names)

    def c_sources(self, fmi_version):
        return ([n for n in self.sources if n.endswith(".c")]
                + [n for n in GLUE_SOURCES if n.endswith(".c")] + [FRONT[fmi_version]])


CONTROLLER = Model(
    "FixedTimeSMC", {2: "FixedTimeSMC-native", 3: "FixedTimeSMC-fmi3"},
    "Fixed-time sliding-mode controller with a fixed-time disturbance observer "
    "(Chen & Krasnov 2025, corrected), sampled at every communication point; native C99",
    tuple(interface.CONTROLLER_ROWS), tuple(interface.CONTROLLER_INPUTS),
    tuple(interface.CONTROLLER_OUTPUTS), frozenset(interface.CONTROLLER_TUNABLE),
    {n: ROOT / "fmu_src" / "controller" / n for n in ("model.h", "model.c")},
    "fxsmc_variables.h", header_extra=_controller_header_extra)
MANIPULATOR = Model(
    "Manipulator", {2: "Manipulator-native", 3: "Manipulator-fmi3"},
    "Single-link manipulator m q'' + b q' + n sin(q) = u + d of Chen & Krasnov (2025), "
    "section 4; RK4 with u held, split at the disturbance's jumps; native C99",
    tuple(interface.PLANT_ROWS), tuple(interface.PLANT_INPUTS),
    tuple(interface.PLANT_OUTPUTS), frozenset(),
    {"model.h": PLANT_SOURCES / "Manipulator" / "model.h",
     "model.c": PLANT_SOURCES / "Manipulator" / "model.c",
     **{n: PLANT_SOURCES / n for n in ("manipulator.h", "manipulator.c", "pyrandom.h",
                                       "pyrandom.c")}},
    "manipulator_variables.h", "calculated", {"d": ("d_ext",)})
REFERENCE = Model(
    "Reference", {2: "Reference-native", 3: "Reference-fmi3"},
    "Reference trajectory q_r = offset + A sin(w t + phase), or constant; native C99",
    tuple(interface.REFERENCE_ROWS), (), tuple(interface.REFERENCE_OUTPUTS), frozenset(),
    {"model.h": PLANT_SOURCES / "Reference" / "model.h",
     "model.c": PLANT_SOURCES / "Reference" / "model.c",
     **{n: PLANT_SOURCES / n for n in ("reference.h", "reference.c")}},
    "reference_variables.h", "calculated")
MODELS = (CONTROLLER, MANIPULATOR, REFERENCE)

# The controller's, as before there were several models.
MODEL_NAME = MODEL_IDENTIFIER = CONTROLLER.name
HEADER = CONTROLLER.header
FMU_NAME = CONTROLLER.fmu_names
DESCRIPTION = CONTROLLER.description


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    type: str               # Real | Boolean | Enumeration (a choice: FMI 2.0 Integer in
                            # [1, N], FMI 3.0 Enumeration; set as Integer / Int64)
    causality: str          # parameter | input | output | independent
    variability: str        # fixed | tunable | continuous
    start: object
    unit: str
    description: str
    row: parameters.Parameter = None     # the table row, for parameters


def variables(model=CONTROLLER):
    """A model's variables in value-reference order: its table rows, then its inputs and
    outputs of fxsmc.interface (as the pythonfmu face declares them)."""
    out = []
    for p in model.rows:
        desc = f"{p.description} [{p.valid_items if p.kind == 'enum' else p.valid}]"
        if p.symbol:
            desc = f"{p.symbol}: {desc}"
        kind = {"enum": "Enumeration", "bool": "Boolean", "real": "Real"}[p.kind]
        start = p.item_value(p.default) if p.kind == "enum" else p.default
        out.append(Variable(p.name, len(out), kind, "parameter",
                            "tunable" if p.name in model.tunable else "fixed",
                            start, p.unit, desc, p))
    for causality, specs in (("input", model.inputs), ("output", model.outputs)):
        for name, start, unit, desc in specs:
            out.append(Variable(name, len(out), "Real", causality, "continuous", float(start),
                                unit, desc))
    return out


def time_variable(n):
    """FMI 3.0's independent variable, after all others so the value references agree."""
    return Variable("time", n, "Real", "independent", "continuous", None, "s",
                    "simulation time")


def _real(x):
    return repr(float(x))


def _token(model, model_variables, fmi_version):
    """Reproducible GUID / instantiation token: a hash of the variables and the version
    (as fxsmc.fmi.Face.to_xml does), with the FMI version so the two FMUs differ."""
    digest = hashlib.sha256(tostring(model_variables) + model.name.encode()
                            + __version__.encode() + f"native-fmi{fmi_version}".encode())
    return "{%s}" % uuid.UUID(bytes=digest.digest()[:16], version=5)


def _units(used, parent):
    units = SubElement(parent, "UnitDefinitions")
    for name in sorted(used):
        SubElement(SubElement(units, "Unit", name=name), "BaseUnit",
                   {k: str(e) for k, e in UNITS[name].items()})


def _type_definitions(root, vs, fmi_version):
    """FMI 3.0: one EnumerationType per table row with choices, items 1..N as the row maps
    them. FMI 2.0 declares a choice as an Integer in [1, N] instead (see fxsmc.fmi), so it
    has no type definitions."""
    rows = [v.row for v in vs if v.type == "Enumeration"]
    if not rows or fmi_version == 2:
        return
    types = SubElement(root, "TypeDefinitions")
    for p in rows:
        enum = SubElement(types, "EnumerationType", name=p.type_name,
                          description=p.description)
        for value, item, _, help in p.items:
            SubElement(enum, "Item", name=item, value=str(value), description=help)


def _common_children(root, vs, fmi_version):
    """UnitDefinitions, TypeDefinitions, LogCategories and DefaultExperiment."""
    used = {v.unit for v in vs if v.unit}
    _units(used, root)
    _type_definitions(root, vs, fmi_version)
    cats = SubElement(root, "LogCategories")
    for name, desc in LOG_CATEGORIES:
        SubElement(cats, "Category", name=name, description=desc)
    SubElement(root, "DefaultExperiment", startTime="0.0", stopTime="10.0", stepSize="0.001")


def _initial_unknowns(model, vs):
    """[(output, [variables it depends on at initialization])] of calculated outputs: every
    parameter, and the inputs it reads when initialization ends (as fxsmc.fmi.Face)."""
    if model.outputs_initial != "calculated":
        return []
    params = [v for v in vs if v.causality == "parameter"]
    by_name = {v.name: v for v in vs}
    return [(v, sorted(params + [by_name[n] for n in
                                 model.initial_input_dependencies.get(v.name, ())],
                       key=lambda x: x.vr))
            for v in vs if v.causality == "output"]


def model_description_fmi2(model=CONTROLLER):
    """modelDescription.xml of a model's FMI 2.0 FMU, and its GUID."""
    vs = variables(model)
    root = Element("fmiModelDescription", fmiVersion="2.0", modelName=model.name, guid="",
                   description=model.description, author="fxsmc", version=__version__,
                   generationTool=f"fxsmc.native {__version__}",
                   variableNamingConvention="structured", numberOfEventIndicators="0")
    cs = SubElement(root, "CoSimulation", modelIdentifier=model.name,
                    needsExecutionTool="false", canHandleVariableCommunicationStepSize="true",
                    canInterpolateInputs="false", maxOutputDerivativeOrder="0",
                    canRunAsynchronuously="false", canBeInstantiatedOnlyOncePerProcess="false",
                    canNotUseMemoryManagementFunctions="false", canGetAndSetFMUstate="true",
                    canSerializeFMUstate="true", providesDirectionalDerivative="false")
    files = SubElement(cs, "SourceFiles")
    for name in model.c_sources(2):
        SubElement(files, "File", name=name)
    _common_children(root, vs, 2)
    mv = SubElement(root, "ModelVariables")
    for v in vs:
        attrs = dict(name=v.name, valueReference=str(v.vr), description=v.description,
                     causality=v.causality, variability=v.variability)
        if v.causality == "output":
            attrs["initial"] = model.outputs_initial
        sv = SubElement(mv, "ScalarVariable", attrs)
        if v.type == "Real":
            ra = {} if attrs.get("initial") == "calculated" else {"start": _real(v.start)}
            if v.unit:
                ra["unit"] = v.unit
            SubElement(sv, "Real", ra)
        elif v.type == "Boolean":
            SubElement(sv, "Boolean", start="true" if v.start else "false")
        else:                   # a choice: an Integer 1..N (fxsmc.fmi.ChoiceVariable)
            SubElement(sv, "Integer", min="1", max=str(len(v.row.choices)), start=str(v.start))
    # No output depends directly on an input: outputs change only in doStep (and when
    # initialization ends, for calculated ones: InitialUnknowns).
    ms = SubElement(root, "ModelStructure")
    outputs = SubElement(ms, "Outputs")
    for v in vs:
        if v.causality == "output":
            SubElement(outputs, "Unknown", index=str(v.vr + 1), dependencies="")
    initial = _initial_unknowns(model, vs)
    if initial:
        node = SubElement(ms, "InitialUnknowns")
        for v, deps in initial:
            SubElement(node, "Unknown", index=str(v.vr + 1),
                       dependencies=" ".join(str(d.vr + 1) for d in deps))
    guid = _token(model, mv, 2)
    root.set("guid", guid)
    return _xml(root), guid


def model_description_fmi3(model=CONTROLLER):
    """modelDescription.xml of a model's FMI 3.0 FMU, and its instantiation token."""
    vs = variables(model)
    vs_all = [time_variable(len(vs))] + vs
    root = Element("fmiModelDescription", fmiVersion="3.0", modelName=model.name,
                   instantiationToken="", description=model.description, author="fxsmc",
                   version=__version__, generationTool=f"fxsmc.native {__version__}",
                   variableNamingConvention="structured")
    SubElement(root, "CoSimulation", modelIdentifier=model.name,
               needsExecutionTool="false", canBeInstantiatedOnlyOncePerProcess="false",
               canGetAndSetFMUState="true", canSerializeFMUState="true",
               providesDirectionalDerivatives="false", providesAdjointDerivatives="false",
               providesPerElementDependencies="false",
               canHandleVariableCommunicationStepSize="true", hasEventMode="false",
               providesIntermediateUpdate="false", canReturnEarlyAfterIntermediateUpdate="false")
    _common_children(root, vs_all, 3)
    mv = SubElement(root, "ModelVariables")
    for v in vs_all:
        attrs = dict(name=v.name, valueReference=str(v.vr), description=v.description,
                     causality=v.causality, variability=v.variability)
        if v.type == "Real":
            if v.causality == "output":
                attrs["initial"] = model.outputs_initial
            if v.start is not None and attrs.get("initial") != "calculated":
                attrs["start"] = _real(v.start)
            if v.unit:
                attrs["unit"] = v.unit
            SubElement(mv, "Float64", attrs)
        elif v.type == "Boolean":
            attrs["start"] = "true" if v.start else "false"
            SubElement(mv, "Boolean", attrs)
        else:
            attrs["declaredType"] = v.row.type_name
            attrs["start"] = str(v.start)
            SubElement(mv, "Enumeration", attrs)
    # As in FMI 2.0: no direct feedthrough; calculated outputs are InitialUnknowns.
    ms = SubElement(root, "ModelStructure")
    for v in vs:
        if v.causality == "output":
            SubElement(ms, "Output", valueReference=str(v.vr), dependencies="")
    for v, deps in _initial_unknowns(model, vs):
        SubElement(ms, "InitialUnknown", valueReference=str(v.vr),
                   dependencies=" ".join(str(d.vr) for d in deps))
    token = _token(model, mv, 3)
    root.set("instantiationToken", token)
    return _xml(root), token


def build_description_fmi3(model=CONTROLLER):
    root = Element("fmiBuildDescription", fmiVersion="3.0")
    bc = SubElement(root, "BuildConfiguration", modelIdentifier=model.name,
                    description="gcc/clang: the compiler options keep the floating-point "
                                "operations equal to the Python library's")
    sfs = SubElement(bc, "SourceFileSet", language="C99",
                     compilerOptions="-ffp-contract=off -fvisibility=hidden")
    for name in model.c_sources(3):
        SubElement(sfs, "SourceFile", name=name)
    SubElement(bc, "Library", name="m", description="the C math library (sin, pow)")
    return _xml(root)


def _xml(root):
    indent(root, "  ")
    return tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


# -- the C header ---------------------------------------------------------------------------
def _c_string(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_range(r):
    if r is None:
        return "{0, 0.0, 0, 0, 0.0, 0, 0}"
    return "{%d, %s, %d, %d, %s, %d, %d}" % (
        r.low is not None, _real(r.low if r.low is not None else 0.0), r.low_open,
        r.high is not None, _real(r.high if r.high is not None else 0.0), r.high_open,
        r.nonzero)


def variable_header(guid, token, model=CONTROLLER):
    """A model's variable header (fxsmc_variables.h for the controller): the variable table
    the C code reads (from the same rows as the XML)."""
    vs = variables(model)
    vs_all = vs + [time_variable(len(vs))]
    enum = ",\n".join(f"    VR_{v.name} = {v.vr}" for v in vs_all)
    rows = []
    for v in vs_all:
        p = v.row
        ctype = {"Real": "FX_REAL", "Boolean": "FX_BOOLEAN",
                 "Enumeration": "FX_ENUMERATION"}[v.type]
        start = (_real(v.start) if v.type in ("Real", "Enumeration") and v.start is not None
                 else "1.0" if v.type == "Boolean" and v.start else "0.0")
        rng = (parameters.Range(1.0, float(len(p.choices)), False, False)
               if v.type == "Enumeration" else p.range if p is not None else None)
        valid = p.valid_items if v.type == "Enumeration" else p.valid if p else None
        rows.append("    {%s, %s, FX_%s, FX_%s, %s, %s, %s}" % (
            _c_string(v.name), ctype, v.causality.upper(), v.variability.upper(), start,
            _c_range(rng), _c_string(valid) if valid is not None else "NULL"))
    table = " \\\n".join(r + "," for r in rows)
    extra = model.header_extra() if model.header_extra else ""
    guard = model.header.upper().replace(".", "_")
    guard = guard if guard.startswith("FXSMC_") else "FXSMC_" + guard
    return f"""\
/* {model.header}: generated by fxsmc.native from fxsmc.parameters.TABLE and fxsmc.interface
   (fxsmc {__version__}). Do not edit: rebuild with fxsmc.native.build_native. */
#ifndef {guard}
#define {guard}

#define FX_MODEL_NAME {_c_string(model.name)}
#define FX_VERSION {_c_string(__version__)}
#define FX_GUID {_c_string(guid)}                       /* FMI 2.0 */
#define FX_INSTANTIATION_TOKEN {_c_string(token)}       /* FMI 3.0 */

#define FX_N_VARIABLES {len(vs_all)}
enum FxValueReference {{
{enum}
}};

{extra}/* name, type, causality, variability, start (Enumeration: its value), valid range
   {{has_low, low, low_open, has_high, high, high_open, nonzero}}, its text */
#define FX_VARIABLE_TABLE {{ \\
{table} \\
}}

#endif
"""


def generated_header(model=CONTROLLER):
    """(file name, text) of a model's variable header, with the GUID and token of its XML."""
    _, guid = model_description_fmi2(model)
    _, token = model_description_fmi3(model)
    return model.header, variable_header(guid, token, model)


# -- build ----------------------------------------------------------------------------------
def _fmi_headers():
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


def _zip(path, files):
    """A reproducible zip: sorted names, fixed dates and modes."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(files):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o644 << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, files[name])


def compile_binary(src_dir, fmi_version, out_path, platform=platforms.NATIVE,
                   model=CONTROLLER):
    """Compile the FMU's shared library for `platform` from the sources in src_dir (with the
    generated header); relative file names and no debug info keep the binary reproducible."""
    platforms.compile_shared(platform, src_dir, model.c_sources(fmi_version), out_path,
                             include_dirs=[_fmi_headers()])


def sources(fmi_version, model=CONTROLLER):
    """({name in sources/: bytes} of one FMU (the generated header included), its XML)."""
    md2, guid = model_description_fmi2(model)
    md3, token = model_description_fmi3(model)
    files = {name: path.read_bytes() for name, path in model.sources.items()}
    files.update({name: (SOURCES / name).read_bytes()
                  for name in GLUE_SOURCES + (FRONT[fmi_version],)})
    files[model.header] = variable_header(guid, token, model).encode()
    if fmi_version == 3:
        files["buildDescription.xml"] = build_description_fmi3(model)
    return files, (md2 if fmi_version == 2 else md3)


def build_native(out, log=print, targets=None, models=MODELS):
    """Compile and pack, for each model, <name>-native.fmu (FMI 2.0 CS) and <name>-fmi3.fmu
    (FMI 3.0 CS) into `out` (FixedTimeSMC-native.fmu, Manipulator-native.fmu, ...), with a
    binary for each platform (a list of fxsmc.platforms.Platform; default: every one whose
    compiler is found, a line logged for each one skipped) that has a folder in that FMI
    version; returns {name: path}."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if targets is None:
        targets = platforms.available(log=log)
    built = {}
    for model in models:
        for fmi_version in (2, 3):
            name = model.fmu_names[fmi_version]
            these = [p for p in targets if p.folder(fmi_version)]
            if not these:
                raise RuntimeError(f"{name}: none of the platforms "
                                   f"{', '.join(p.name for p in targets)} exists in FMI "
                                   f"{fmi_version}.0")
            log(f"build: {name}.fmu (FMI {fmi_version}.0, native: "
                f"{', '.join(p.folder(fmi_version) for p in these)})")
            src, md = sources(fmi_version, model)
            with tempfile.TemporaryDirectory(prefix="fxsmc-native-") as tmp:
                tmp = Path(tmp)
                for n, data in src.items():
                    (tmp / n).write_bytes(data)
                files = {"modelDescription.xml": md}
                for p in these:
                    lib = Path(p.name) / f"{model.name}{p.ext}"
                    (tmp / p.name).mkdir()
                    compile_binary(tmp, fmi_version, lib, p, model)
                    files[p.binary(fmi_version, model.name)] = (tmp / lib).read_bytes()
                files.update({f"sources/{n}": data for n, data in src.items()})
                path = out / f"{name}.fmu"
                tmp_fmu = tmp / path.name
                _zip(tmp_fmu, files)
                shutil.move(str(tmp_fmu), path)      # never leave a half-written FMU behind
            built[name] = path
    return built


HOST = ROOT / "tests" / "host" / "host.c"


def host_header():
    """host_variables.h: the plant's and the reference's value references, GUIDs and tokens
    for a host that loads them beside the controller (prefixed: PLANT_VR_q, REFERENCE_GUID)."""
    lines = ["/* host_variables.h: generated by fxsmc.native (the plant's and the reference's "
             "variables,\n   prefixed, for a host that loads them beside the controller). */",
             "#ifndef FXSMC_HOST_VARIABLES_H", "#define FXSMC_HOST_VARIABLES_H", ""]
    for prefix, model in (("PLANT", MANIPULATOR), ("REFERENCE", REFERENCE)):
        _, guid = model_description_fmi2(model)
        _, token = model_description_fmi3(model)
        lines += [f"#define {prefix}_GUID {_c_string(guid)}",
                  f"#define {prefix}_INSTANTIATION_TOKEN {_c_string(token)}"]
        lines += [f"#define {prefix}_VR_{v.name} {v.vr}" for v in variables(model)]
        lines.append("")
    return "\n".join(lines + ["#endif", ""])


def build_host(out, platform=platforms.NATIVE):
    """tests/host/host.c (the C host with no Python) compiled for `platform` against the FMI
    headers and the generated variable headers into the file `out` (+ .exe on Windows);
    returns its path."""
    with tempfile.TemporaryDirectory(prefix="fxsmc-host-") as tmp:
        name, text = generated_header(CONTROLLER)
        (Path(tmp) / name).write_text(text)
        (Path(tmp) / "host_variables.h").write_text(host_header())
        return platforms.compile_executable(platform, HOST, out,
                                            include_dirs=[_fmi_headers(), tmp])


def source_files():
    """Every file the native FMUs are built from (the glue, each model's C, the generators)."""
    files = list(SOURCES.iterdir()) + [p for m in MODELS for p in m.sources.values()]
    return files + [Path(__file__), Path(platforms.__file__),
                    ROOT / "fmu_src" / "fxsmc" / "parameters.py",
                    ROOT / "fmu_src" / "fxsmc" / "interface.py"]


def needs_build(out):
    """True when a native FMU is missing or older than the C sources or this generator."""
    out = Path(out)
    newest = max(os.path.getmtime(p) for p in source_files())
    return any(not (out / f"{n}.fmu").exists() or os.path.getmtime(out / f"{n}.fmu") < newest
               for m in MODELS for n in m.fmu_names.values())
