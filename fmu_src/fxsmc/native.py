"""The native controller FMUs: FixedTimeSMC in C99 (fmu_src/native/), as FMI 2.0 and FMI 3.0
co-simulation units that need no Python in the host.

Everything a host reads about the interface is generated here from the one parameter table
(fxsmc.parameters.TABLE) and fxsmc.interface, exactly as the pythonfmu face declares it:
both modelDescription.xml files and the C header `fxsmc_variables.h` (value references,
start values, valid ranges and their texts, GUID / instantiation token). The C sources hold
only the law, the observer and the FMI glue; `build_native` compiles them with gcc and packs
the FMUs, sources included (sources/buildDescription.xml for FMI 3.0).
"""
import hashlib
import os
import shutil
import subprocess
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from . import __version__, parameters, platforms
from .fmi import UNITS
from .interface import (CONTROLLER_INPUTS, CONTROLLER_OUTPUTS, CONTROLLER_ROWS,
                        CONTROLLER_TUNABLE)

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ROOT / "fmu_src" / "native"
MODEL_NAME = MODEL_IDENTIFIER = "FixedTimeSMC"
HEADER = "fxsmc_variables.h"
COMMON_SOURCES = ("model.h", "model.c", "fmu.h", "fmu.c")
FRONT = {2: "fmi2.c", 3: "fmi3.c"}
FMU_NAME = {2: "FixedTimeSMC-native", 3: "FixedTimeSMC-fmi3"}
# The binaries/ folder of this machine's platform (all platforms: fxsmc.platforms).
PLATFORM = {2: platforms.NATIVE.fmi2, 3: platforms.NATIVE.fmi3}
DESCRIPTION = ("Fixed-time sliding-mode controller with a fixed-time disturbance observer "
               "(Chen & Krasnov 2025, corrected), sampled at every communication point; "
               "native C99")
LOG_CATEGORIES = (("logStatusError", "error messages (always sent)"),
                  ("logCalls", "every FMI call (only when enabled by setDebugLogging)"))
# The C code maps the position of the controller's name in this tuple to its law.
C_LAW_ORDER = ("proposed", "proposed-as-printed", "proposed-discontinuous", "li", "liu")
# The compiler flags (-ffp-contract=off: every + and * rounds as in CPython;
# -fvisibility=hidden: the FMI 2 and FMI 3 binaries never bind each other's internals)
# are fxsmc.platforms', the same on every platform.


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


def variables():
    """The controller's variables in value-reference order: the table's controller and
    observer rows, then the inputs and outputs of fxsmc.interface (as the pythonfmu face)."""
    out = []
    for p in CONTROLLER_ROWS:
        desc = f"{p.description} [{p.valid_items if p.kind == 'enum' else p.valid}]"
        if p.symbol:
            desc = f"{p.symbol}: {desc}"
        kind = {"enum": "Enumeration", "bool": "Boolean", "real": "Real"}[p.kind]
        start = p.item_value(p.default) if p.kind == "enum" else p.default
        out.append(Variable(p.name, len(out), kind, "parameter",
                            "tunable" if p.name in CONTROLLER_TUNABLE else "fixed",
                            start, p.unit, desc, p))
    for causality, specs in (("input", CONTROLLER_INPUTS), ("output", CONTROLLER_OUTPUTS)):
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


def _token(model_variables, fmi_version):
    """Reproducible GUID / instantiation token: a hash of the variables and the version
    (as fxsmc.fmi.Face.to_xml does), with the FMI version so the two FMUs differ."""
    digest = hashlib.sha256(tostring(model_variables) + MODEL_NAME.encode()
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


def model_description_fmi2():
    """modelDescription.xml of the FMI 2.0 FMU, and its GUID."""
    vs = variables()
    root = Element("fmiModelDescription", fmiVersion="2.0", modelName=MODEL_NAME, guid="",
                   description=DESCRIPTION, author="fxsmc", version=__version__,
                   generationTool=f"fxsmc.native {__version__}",
                   variableNamingConvention="structured", numberOfEventIndicators="0")
    cs = SubElement(root, "CoSimulation", modelIdentifier=MODEL_IDENTIFIER,
                    needsExecutionTool="false", canHandleVariableCommunicationStepSize="true",
                    canInterpolateInputs="false", maxOutputDerivativeOrder="0",
                    canRunAsynchronuously="false", canBeInstantiatedOnlyOncePerProcess="false",
                    canNotUseMemoryManagementFunctions="false", canGetAndSetFMUstate="true",
                    canSerializeFMUstate="true", providesDirectionalDerivative="false")
    files = SubElement(cs, "SourceFiles")
    for name in _c_sources(2):
        SubElement(files, "File", name=name)
    _common_children(root, vs, 2)
    mv = SubElement(root, "ModelVariables")
    for v in vs:
        attrs = dict(name=v.name, valueReference=str(v.vr), description=v.description,
                     causality=v.causality, variability=v.variability)
        if v.causality == "output":
            attrs["initial"] = "exact"
        sv = SubElement(mv, "ScalarVariable", attrs)
        if v.type == "Real":
            ra = {"start": _real(v.start)}
            if v.unit:
                ra["unit"] = v.unit
            SubElement(sv, "Real", ra)
        elif v.type == "Boolean":
            SubElement(sv, "Boolean", start="true" if v.start else "false")
        else:                   # a choice: an Integer 1..N (fxsmc.fmi.ChoiceVariable)
            SubElement(sv, "Integer", min="1", max=str(len(v.row.choices)), start=str(v.start))
    # No output depends directly on an input: outputs change only in doStep. They are
    # `exact` (zero until the first step), so FMI 2.0 asks for no InitialUnknowns.
    outputs = SubElement(SubElement(root, "ModelStructure"), "Outputs")
    for i, v in enumerate(vs):
        if v.causality == "output":
            SubElement(outputs, "Unknown", index=str(i + 1), dependencies="")
    guid = _token(mv, 2)
    root.set("guid", guid)
    return _xml(root), guid


def model_description_fmi3():
    """modelDescription.xml of the FMI 3.0 FMU, and its instantiation token."""
    vs = variables()
    vs_all = [time_variable(len(vs))] + vs
    root = Element("fmiModelDescription", fmiVersion="3.0", modelName=MODEL_NAME,
                   instantiationToken="", description=DESCRIPTION, author="fxsmc",
                   version=__version__, generationTool=f"fxsmc.native {__version__}",
                   variableNamingConvention="structured")
    SubElement(root, "CoSimulation", modelIdentifier=MODEL_IDENTIFIER,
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
                attrs["initial"] = "exact"
            if v.start is not None:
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
    # As in FMI 2.0: no direct feedthrough; outputs `exact`, so no InitialUnknown.
    ms = SubElement(root, "ModelStructure")
    for v in vs:
        if v.causality == "output":
            SubElement(ms, "Output", valueReference=str(v.vr), dependencies="")
    token = _token(mv, 3)
    root.set("instantiationToken", token)
    return _xml(root), token


def build_description_fmi3():
    root = Element("fmiBuildDescription", fmiVersion="3.0")
    bc = SubElement(root, "BuildConfiguration", modelIdentifier=MODEL_IDENTIFIER,
                    description="gcc/clang: the compiler options keep the floating-point "
                                "operations equal to the Python library's")
    sfs = SubElement(bc, "SourceFileSet", language="C99",
                     compilerOptions="-ffp-contract=off -fvisibility=hidden")
    for name in _c_sources(3):
        SubElement(sfs, "SourceFile", name=name)
    SubElement(bc, "Library", name="m", description="the C math library (sin, pow)")
    return _xml(root)


def _xml(root):
    indent(root, "  ")
    return tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _c_sources(fmi_version):
    return [n for n in COMMON_SOURCES if n.endswith(".c")] + [FRONT[fmi_version]]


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


def variable_header(guid, token):
    """fxsmc_variables.h: the variable table the C code reads (from the same rows as the XML)."""
    if tuple(parameters.CONTROLLERS) != C_LAW_ORDER:
        raise RuntimeError("fxsmc.parameters.CONTROLLERS changed: update FxLawKind in "
                           "fmu_src/native/model.h and C_LAW_ORDER")
    vs = variables()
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
    names = ", ".join(_c_string(c) for c in parameters.CONTROLLERS)
    table = " \\\n".join(r + "," for r in rows)
    return f"""\
/* {HEADER}: generated by fxsmc.native from fxsmc.parameters.TABLE and fxsmc.interface
   (fxsmc {__version__}). Do not edit: rebuild with fxsmc.native.build_native. */
#ifndef FXSMC_VARIABLES_H
#define FXSMC_VARIABLES_H

#define FX_MODEL_NAME {_c_string(MODEL_NAME)}
#define FX_VERSION {_c_string(__version__)}
#define FX_GUID {_c_string(guid)}                       /* FMI 2.0 */
#define FX_INSTANTIATION_TOKEN {_c_string(token)}       /* FMI 3.0 */

#define FX_N_VARIABLES {len(vs_all)}
enum FxValueReference {{
{enum}
}};

#define FX_N_CONTROLLERS {len(parameters.CONTROLLERS)}
#define FX_CONTROLLER_NAMES {{{names}}}

/* name, type, causality, variability, start (Enumeration: its value), valid range
   {{has_low, low, low_open, has_high, high, high_open, nonzero}}, its text */
#define FX_VARIABLE_TABLE {{ \\
{table} \\
}}

#endif
"""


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


def compile_binary(src_dir, fmi_version, out_path, platform=platforms.NATIVE):
    """Compile the FMU's shared library for `platform` from the sources in src_dir (with the
    generated header); relative file names and no debug info keep the binary reproducible."""
    platforms.compile_shared(platform, src_dir, _c_sources(fmi_version), out_path,
                             include_dirs=[_fmi_headers()])


def sources(fmi_version):
    """{name in sources/: bytes} of one FMU (the generated header included)."""
    md2, guid = model_description_fmi2()
    md3, token = model_description_fmi3()
    files = {name: (SOURCES / name).read_bytes()
             for name in COMMON_SOURCES + (FRONT[fmi_version],)}
    files[HEADER] = variable_header(guid, token).encode()
    if fmi_version == 3:
        files["buildDescription.xml"] = build_description_fmi3()
    return files, (md2 if fmi_version == 2 else md3)


def build_native(out, log=print, targets=None):
    """Compile and pack build/out/FixedTimeSMC-native.fmu (FMI 2.0 CS) and
    FixedTimeSMC-fmi3.fmu (FMI 3.0 CS) into `out`, with a binary for each platform (a list
    of fxsmc.platforms.Platform; default: every one whose compiler is found, a line logged
    for each one skipped) that has a folder in that FMI version; returns {name: path}."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if targets is None:
        targets = platforms.available(log=log)
    built = {}
    for fmi_version in (2, 3):
        name = FMU_NAME[fmi_version]
        these = [p for p in targets if p.folder(fmi_version)]
        if not these:
            raise RuntimeError(f"{name}: none of the platforms "
                               f"{', '.join(p.name for p in targets)} exists in FMI "
                               f"{fmi_version}.0")
        log(f"build: {name}.fmu (FMI {fmi_version}.0, native: "
            f"{', '.join(p.folder(fmi_version) for p in these)})")
        src, md = sources(fmi_version)
        with tempfile.TemporaryDirectory(prefix="fxsmc-native-") as tmp:
            tmp = Path(tmp)
            for n, data in src.items():
                (tmp / n).write_bytes(data)
            files = {"modelDescription.xml": md}
            for p in these:
                lib = Path(p.name) / f"{MODEL_IDENTIFIER}{p.ext}"
                (tmp / p.name).mkdir()
                compile_binary(tmp, fmi_version, lib, p)
                files[p.binary(fmi_version, MODEL_IDENTIFIER)] = (tmp / lib).read_bytes()
            files.update({f"sources/{n}": data for n, data in src.items()})
            path = out / f"{name}.fmu"
            tmp_fmu = tmp / path.name
            _zip(tmp_fmu, files)
            shutil.move(str(tmp_fmu), path)      # never leave a half-written FMU behind
        built[name] = path
    return built


HOST = ROOT / "tests" / "host" / "host.c"


def build_host(out, platform=platforms.NATIVE):
    """tests/host/host.c (the C host with no Python) compiled for `platform` against the FMI
    headers and the generated variable header into the file `out` (+ .exe on Windows);
    returns its path."""
    md2, guid = model_description_fmi2()
    md3, token = model_description_fmi3()
    with tempfile.TemporaryDirectory(prefix="fxsmc-host-") as tmp:
        (Path(tmp) / HEADER).write_text(variable_header(guid, token))
        return platforms.compile_executable(platform, HOST, out,
                                            include_dirs=[_fmi_headers(), tmp])


def needs_build(out):
    """True when a native FMU is missing or older than the C sources or this generator."""
    out = Path(out)
    inputs = list(SOURCES.iterdir()) + [Path(__file__), Path(platforms.__file__),
                                        ROOT / "fmu_src" / "fxsmc" / "parameters.py",
                                        ROOT / "fmu_src" / "fxsmc" / "interface.py"]
    newest = max(os.path.getmtime(p) for p in inputs)
    return any(not (out / f"{n}.fmu").exists() or os.path.getmtime(out / f"{n}.fmu") < newest
               for n in FMU_NAME.values())
