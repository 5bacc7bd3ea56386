"""Package Python-backed FMUs on pythonfmu's runtime; ``build(out)`` makes FaultManager.fmu and the SSP.

The FMU (FMI 2.0 Co-Simulation) holds

* ``modelDescription.xml`` - the authored ``fmus/<Model>/modelDescription.xml``
  with the GUID set to a hash of the FMU's content;
* ``binaries/linux64/<Model>.so`` - the shim ``fmus/pyruntime/pyfmu_shim.c``,
  compiled here with the system compiler: it loads libpython globally,
  starts the build environment's interpreter and forwards to
* ``binaries/linux64/<Model>_pythonfmu.so`` - pythonfmu's runtime, unchanged;
* ``resources/`` - ``slavemodule.txt`` and the entry module
  ``<Model>_<hash>.py`` (pythonfmu's contract), the private package
  ``<Model>_<hash>_pkg`` (facade, core, pythonfmu's Python part), a copy of
  the modelDescription (the facade reads it), ``python.cfg`` (the Python
  environment to run in) and ``build_info.json`` (versions used).

Module names carry a hash of the sources, so any number of Python-backed
FMUs (or versions of one) coexist in one process. Builds are reproducible:
sorted entries, fixed timestamps and permissions, no dates in any file.
"""
import hashlib
import io
import json
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import uuid
import zipfile
from importlib import metadata
from pathlib import Path

from faultmanager.classes import SENSORS

from ..paths import CORE_DIR, PYRUNTIME, model_description, model_dir

SHIM_SOURCE = PYRUNTIME / "pyfmu_shim.c"
XMLSLAVE = PYRUNTIME / "xmlslave.py"
ZIP_DATE = (1980, 1, 1, 0, 0, 0)
GUID_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"
PLATFORM = "linux64"

#: packages whose versions build_info.json records
RECORDED = ("pythonfmu", "numpy", "scipy", "fmpy")


def _pythonfmu_dir():
    import pythonfmu

    return Path(pythonfmu.__file__).resolve().parent


def runtime_library():
    """pythonfmu's compiled runtime for this platform."""
    lib = _pythonfmu_dir() / "resources" / "binaries" / PLATFORM / "libpythonfmu-export.so"
    if not lib.is_file():
        raise FileNotFoundError(f"pythonfmu has no {PLATFORM} runtime at {lib}")
    return lib


def _tree(src, arc_prefix):
    """{arcname: bytes} of the files under src (no caches)."""
    src = Path(src)
    out = {}
    for p in sorted(src.rglob("*")):
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo"):
            out[f"{arc_prefix}/{p.relative_to(src).as_posix()}"] = p.read_bytes()
    return out


def _sha256(*chunks):
    h = hashlib.sha256()
    for c in chunks:
        h.update(len(c).to_bytes(8, "little"))
        h.update(c)
    return h.hexdigest()


def python_environment():
    """What the FMU needs to start this interpreter in a host that is not Python."""
    libdir = sysconfig.get_config_var("LIBDIR")
    soname = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    libpython = Path(libdir) / soname
    if not libpython.is_file() or not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        raise RuntimeError(f"this Python ({sys.executable}) has no shared libpython ({libpython}); "
                           f"build the FMUs with a Python configured with --enable-shared")
    return {
        # not resolved: a venv's bin/python finds the venv (pyvenv.cfg) from its own path
        "executable": os.path.abspath(sys.executable),
        "libpython": str(libpython),
        "version": platform.python_version(),
        "prefix": sys.prefix,
        "base_prefix": sys.base_prefix,
    }


def compiler():
    return os.environ.get("CC", "cc")


def compile_shim(model_identifier, workdir):
    """Compile the shim for model_identifier; returns the library's bytes."""
    import fmpy

    workdir = Path(workdir)
    src = workdir / "pyfmu_shim.c"
    shutil.copyfile(SHIM_SOURCE, src)
    out = workdir / f"{model_identifier}.so"
    cmd = [compiler(), "-std=gnu11", "-O2", "-fPIC", "-shared", "-fvisibility=hidden", "-Wall", "-Wextra",
           "-Wno-unused-parameter", f"-DMODEL_IDENTIFIER={model_identifier}",
           f"-I{Path(fmpy.__file__).parent / 'c-code'}", f"-I{sysconfig.get_paths()['include']}",
           "pyfmu_shim.c", "-o", out.name, "-ldl", "-lpthread", "-lm", "-s"]
    r = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"compiling the FMU shim failed:\n{' '.join(cmd)}\n{r.stderr}")
    return out.read_bytes()


def _compiler_version():
    try:
        return subprocess.run([compiler(), "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "unknown"


def entry_module(model_identifier, module, facade_module, facade_class):
    """The module pythonfmu imports; it names the class deriving from Fmi2Slave.

    pythonfmu 0.7.0's runtime, on every fmi2Instantiate, executes this file
    once more (globals: this module's namespace, locals: a fresh dict), takes
    the deepest Fmi2Slave subclass among those locals, and then drops one
    reference to this namespace that it never took (Py_DECREF of the borrowed
    PyModule_GetDict): after a few hundred instantiations the namespace would
    be freed under the running FMU (a segfault, reproduced). So the second
    branch below takes that reference back each time, and only rebinds the
    existing class (a new class per instantiation would be leaked, together
    with its MRO list).
    """
    return f'''"""Entry point of {model_identifier}.fmu for pythonfmu's runtime (generated by servoaxis/fmubuild/pyfmu.py)."""
if globals() is locals():  # the import (once per process)
    import ctypes as _ctypes

    from {module}_pkg.{facade_module} import {facade_class} as {model_identifier}

    def _keep_namespace():
        _ctypes.pythonapi.Py_IncRef(_ctypes.py_object(globals()))
else:  # the runtime's class lookup, once per fmi2Instantiate
    _keep_namespace()
    {model_identifier} = {model_identifier}
'''


def build_python_fmu(model_identifier, xml_path, facade_module, facade_class, packages, out_dir,
                     extra_facade_files=(), facade_dir=None):
    """Build <out_dir>/<model_identifier>.fmu; returns its path.

    facade_module/facade_class: the slave (e.g. "faultmanager_slave", "FaultManagerSlave"),
    found in facade_dir (default: the model's own folder fmus/<Model>; the generic
    xmlslave.py always comes from fmus/pyruntime); packages: {import name: source dir}
    shipped in the private package.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    xml = Path(xml_path).read_text(encoding="utf-8")
    if GUID_PLACEHOLDER not in xml:
        raise ValueError(f"{xml_path} must carry guid=\"{GUID_PLACEHOLDER}\" (set by the build)")
    if f'modelIdentifier="{model_identifier}"' not in xml:
        raise ValueError(f"{xml_path} is not the modelDescription of {model_identifier}")

    runtime = runtime_library().read_bytes()
    facade = {"xmlslave.py": XMLSLAVE.read_bytes()}
    for name in [f"{facade_module}.py", *extra_facade_files]:
        facade[name] = (Path(facade_dir or model_dir(model_identifier)) / name).read_bytes()
    pkg_files = {}
    for name, src in sorted(packages.items()):
        pkg_files.update(_tree(src, name))
    pkg_files.update(_tree(_pythonfmu_dir(), "pythonfmu"))
    pkg_files = {k: v for k, v in pkg_files.items()
                 if not k.startswith("pythonfmu/") or (k.count("/") == 1 and k.endswith(".py"))}

    src_hash = _sha256(xml.encode(), SHIM_SOURCE.read_bytes(), runtime,
                       *[k.encode() + b"\0" + v for k, v in sorted({**facade, **pkg_files}.items())])
    module = f"{model_identifier}_{src_hash[:12]}"
    env = python_environment()

    with tempfile.TemporaryDirectory(prefix="pyfmu_") as tmp:
        shim = compile_shim(model_identifier, tmp)

    res = "resources"
    entries = {
        f"binaries/{PLATFORM}/{model_identifier}.so": shim,
        f"binaries/{PLATFORM}/{model_identifier}_pythonfmu.so": runtime,
        f"{res}/slavemodule.txt": module.encode(),
        f"{res}/{module}.py": entry_module(model_identifier, module, facade_module, facade_class).encode(),
        f"{res}/{module}_pkg/__init__.py":
            f'"""Private package of {model_identifier}.fmu: facade, core and pythonfmu."""\n'.encode(),
        f"{res}/python.cfg": (
            "# The Python environment this FMU runs in when its host is not a Python process.\n"
            "# Edit, or override with the environment variables "
            f"{model_identifier.upper()}_PYTHON (executable) and {model_identifier.upper()}_LIBPYTHON.\n"
            f"executable={env['executable']}\nlibpython={env['libpython']}\nversion={env['version']}\n"
        ).encode(),
    }
    for k, v in facade.items():
        entries[f"{res}/{module}_pkg/{k}"] = v
    for k, v in pkg_files.items():
        entries[f"{res}/{module}_pkg/{k}"] = v
    info = {
        "model_identifier": model_identifier,
        "module": module,
        "source_hash": src_hash,
        "python": env,
        "packages": {p: _version(p) for p in RECORDED},
        "pythonfmu_runtime_sha256": hashlib.sha256(runtime).hexdigest(),
        "compiler": _compiler_version(),
        "platform": {"system": platform.system(), "machine": platform.machine(),
                     "libc": "-".join(platform.libc_ver())},
    }
    entries[f"{res}/build_info.json"] = (json.dumps(info, indent=2, sort_keys=True) + "\n").encode()

    # the GUID: a hash of everything else (the modelDescription with the placeholder included)
    entries["modelDescription.xml"] = xml.encode()
    entries[f"{res}/modelDescription.xml"] = xml.encode()
    digest = hashlib.sha256()
    for k in sorted(entries):
        digest.update(k.encode() + b"\0" + hashlib.sha256(entries[k]).digest())
    guid = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=4)) + "}"
    final_xml = xml.replace(GUID_PLACEHOLDER, guid).encode()
    entries["modelDescription.xml"] = final_xml
    entries[f"{res}/modelDescription.xml"] = final_xml

    path = out_dir / f"{model_identifier}.fmu"
    write_zip(path, entries)
    return path


def write_zip(path, entries):
    """A zip with sorted entries, fixed dates and permissions (byte-identical for identical entries)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name in sorted(entries):
            zi = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            zi.compress_type = zipfile.ZIP_DEFLATED
            zi.create_system = 3
            zi.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            z.writestr(zi, entries[name], compresslevel=9)
    tmp = Path(str(path) + ".tmp")
    tmp.write_bytes(buf.getvalue())
    os.replace(tmp, path)


def _version(dist):
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def build_faultmanager(out):
    return build_python_fmu(
        "FaultManager", model_description("FaultManager"),
        "faultmanager_slave", "FaultManagerSlave",
        {"faultmanager": CORE_DIR}, out)


# --------------------------------------------------------------------------- SSP

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

#: (element name, FMU, [(connector, kind, type)])
CLOSED_LOOP = [
    ("plant", "HydraulicServoAxis.fmu",
     [("u", "input", "Real"), ("F_load", "input", "Real")]
     + [(n, "output", "Real") for n in (*SENSORS, "y_true")]),
    ("faultmanager", "FaultManager.fmu",
     [(n, "input", "Real") for n in (*SENSORS, "u")]
     + [("u_available", "parameter", "Boolean")]
     + [("y_C", "output", "Real"), ("y_hat", "output", "Real"), ("soft_sensor_active", "output", "Boolean"),
        ("fault_detected", "output", "Boolean"), ("fault_class", "output", "Integer")]),
    ("controller", "PositionController.fmu",
     [("y_ref", "input", "Real"), ("y_C", "input", "Real"), ("u", "output", "Real")]),
]
#: system connectors (kind, type) and the connections ((element or "", connector), (element or "", connector))
SYSTEM_CONNECTORS = [("y_ref", "input", "Real"), ("F_load", "input", "Real"), ("y_C", "output", "Real"),
                     ("y_true", "output", "Real"), ("soft_sensor_active", "output", "Boolean"),
                     ("fault_class", "output", "Integer")]
#: parameter values bound to an element: {element: [(name, type, value)]}. The FaultManager gets the
#: valve command (its spool residual); the SSP 1.0 master applies this binding (fmpy's simulate_ssp
#: does not: there the FaultManager runs as without u)
PARAMETERS = {"faultmanager": [("u_available", "Boolean", "true")]}
CONNECTIONS = (
    [(("plant", n), ("faultmanager", n)) for n in SENSORS]
    + [(("faultmanager", "y_C"), ("controller", "y_C")), (("controller", "u"), ("plant", "u")),
       (("controller", "u"), ("faultmanager", "u")),
       (("", "y_ref"), ("controller", "y_ref")), (("", "F_load"), ("plant", "F_load")),
       (("faultmanager", "y_C"), ("", "y_C")), (("plant", "y_true"), ("", "y_true")),
       (("faultmanager", "soft_sensor_active"), ("", "soft_sensor_active")),
       (("faultmanager", "fault_class"), ("", "fault_class"))]
)


def closed_loop_ssd(stop_time=20.0):
    """SystemStructure.ssd (SSP 1.0) of plant, FaultManager and controller."""
    def connectors(items, indent):
        pad = " " * indent
        lines = [f"{pad}<ssd:Connectors>"]
        for name, kind, typ in items:
            lines.append(f'{pad}  <ssd:Connector name="{name}" kind="{kind}"><ssc:{typ}/></ssd:Connector>')
        lines.append(f"{pad}</ssd:Connectors>")
        return lines

    L = ['<?xml version="1.0" encoding="UTF-8"?>',
         f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" xmlns:ssv="{SSV_NS}" version="1.0" '
         f'name="ClosedLoop" generationTool="servoaxis servoaxis/fmubuild/pyfmu.py">',
         '  <ssd:System name="ClosedLoop" description="Position-controlled hydraulic servo axis with fault-tolerant '
         'position sensing: plant -> FaultManager (y_C) -> PositionController -> plant">']
    L += connectors(SYSTEM_CONNECTORS, 4)
    L.append("    <ssd:Elements>")
    for name, fmu, items in CLOSED_LOOP:
        L.append(f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/{fmu}">')
        L += connectors(items, 8)
        if name in PARAMETERS:
            L += ["        <ssd:ParameterBindings>", "          <ssd:ParameterBinding>",
                  "            <ssd:ParameterValues>",
                  f'              <ssv:ParameterSet version="1.0" name="{name}">', "                <ssv:Parameters>"]
            for pname, ptype, value in PARAMETERS[name]:
                L.append(f'                  <ssv:Parameter name="{pname}"><ssv:{ptype} value="{value}"/></ssv:Parameter>')
            L += ["                </ssv:Parameters>", "              </ssv:ParameterSet>", "            </ssd:ParameterValues>",
                  "          </ssd:ParameterBinding>", "        </ssd:ParameterBindings>"]
        L.append("      </ssd:Component>")
    L.append("    </ssd:Elements>")
    L.append("    <ssd:Connections>")
    for (se, sc), (ee, ec) in CONNECTIONS:
        a = (f'startElement="{se}" ' if se else "") + f'startConnector="{sc}" '
        b = (f'endElement="{ee}" ' if ee else "") + f'endConnector="{ec}"'
        L.append(f"      <ssd:Connection {a}{b}/>")
    L.append("    </ssd:Connections>")
    L.append("  </ssd:System>")
    L.append(f'  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop_time!r}"/>')
    L.append("</ssd:SystemStructureDescription>")
    return "\n".join(L) + "\n"


def ssp_path(out):
    """build/fmus -> build/ClosedLoop.ssp; any other folder: <folder>/ClosedLoop.ssp."""
    out = Path(out)
    return (out.parent if out.name == "fmus" else out) / "ClosedLoop.ssp"


def build_ssp(out):
    """ClosedLoop.ssp from the three FMUs in ``out``; None (with a message) if one is missing."""
    out = Path(out)
    missing = [fmu for _n, fmu, _c in CLOSED_LOOP if not (out / fmu).is_file()]
    if missing:
        print(f"ClosedLoop.ssp not written: {', '.join(missing)} missing in {out}", file=sys.stderr)
        return None
    entries = {"SystemStructure.ssd": closed_loop_ssd().encode()}
    for _n, fmu, _c in CLOSED_LOOP:
        entries[f"resources/{fmu}"] = (out / fmu).read_bytes()
    path = ssp_path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_zip(path, entries)
    return path


def build(out):
    """Build FaultManager.fmu into ``out`` and the closed-loop SSP (see :func:`ssp_path`); returns the paths."""
    out = Path(out)
    paths = [build_faultmanager(out)]
    ssp = build_ssp(out)
    if ssp is not None:
        paths.append(ssp)
    return paths
