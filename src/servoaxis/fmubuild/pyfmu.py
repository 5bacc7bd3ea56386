"""Package Python-backed FMUs; ``build(out)`` makes FaultManager.fmu (and the SSP, :mod:`.ssp`).

The FMU (FMI 2.0 Co-Simulation, linux64) is self-contained:

* ``modelDescription.xml`` - the authored ``fmus/<Model>/modelDescription.xml`` with the GUID
  set to a hash of the FMU's content;
* ``binaries/linux64/<Model>.so`` - the shim ``fmus/pyruntime/pyfmu_*.c``, compiled here with
  the system compiler (-Wall -Wextra -Werror, -z defs: every library it needs is declared): the
  whole FMI 2.0 CS API, calling the facade through CPython's stable ABI;
* ``resources/<Model>_<hash>_pkg/`` - the private package: the generic facade
  ``xmlslave.py``, the model's facade, the core, and ``_interface.py`` (the variables of the
  modelDescription, generated here from the XML), each with its checked-hash pyc for the
  carried interpreter (:func:`.pyruntime.package_pycs`);
* ``resources/python/`` - the interpreter it carries (:mod:`.pyruntime`): a stripped
  libpython, the standard library it imports (a zip) and those of lib-dynload;
* ``resources/pyfmu.cfg`` (package, facade class, interpreter files, all relative) and
  ``build_info.json`` (versions used; no paths), a copy of the modelDescription.

Module names carry a hash of the sources, so any number of Python-backed FMUs (or versions of
one) coexist in one process. Builds are reproducible: sorted entries, fixed timestamps and
permissions, no dates in any file.
"""

import hashlib
import io
import json
import os
import platform
import re
import shutil
import subprocess
import tempfile
import uuid
import xml.etree.ElementTree as ET
import zipfile
from importlib import metadata
from pathlib import Path

from ..paths import CORE_DIR, PYRUNTIME, model_description, model_dir
from . import pyruntime

SHIM_SOURCES = [PYRUNTIME / n for n in ("pyfmu.h", "pyfmu_start.c", "pyfmu_fast.c", "pyfmu_api.c")]
XMLSLAVE = PYRUNTIME / "xmlslave.py"
ZIP_DATE = (1980, 1, 1, 0, 0, 0)
GUID_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"
PLATFORM = "linux64"
#: the libraries the shim links (readelf -d: NEEDED), declared so that -z defs holds
SHIM_LIBS = ("-ldl", "-lpthread", "-lm")

#: packages whose versions build_info.json records
RECORDED = ("fmpy",)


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


def compiler():
    return os.environ.get("CC", "cc")


def compile_shim(model_identifier, workdir):
    """Compile the shim for model_identifier; returns the library's bytes."""
    import fmpy

    workdir = Path(workdir)
    for src in SHIM_SOURCES:
        shutil.copyfile(src, workdir / src.name)
    out = workdir / f"{model_identifier}.so"
    cmd = [
        compiler(),
        "-std=gnu11",
        "-O2",
        "-fPIC",
        "-shared",
        "-fvisibility=hidden",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-Wno-format-truncation",  # paths longer than PATH_MAX are cut, then reported as not found
        f"-DMODEL_IDENTIFIER={model_identifier}",
        "-I.",
        f"-I{Path(fmpy.__file__).parent / 'c-code'}",
        f"-I{pyruntime.include_dir()}",
        "pyfmu_start.c",
        "pyfmu_fast.c",
        "pyfmu_api.c",
        "-o",
        out.name,
        "-Wl,-z,defs",
        "-Wl,--as-needed",
        *SHIM_LIBS,
        "-s",
    ]
    r = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"compiling the FMU shim failed:\n{' '.join(cmd)}\n{r.stderr}")
    return pyruntime.scrub(out.read_bytes())


def _compiler_version():
    try:
        return subprocess.run([compiler(), "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "unknown"


def interface_module(xml_text):
    """``_interface.py``: the variables of a modelDescription (the facade's registry)."""
    root = ET.fromstring(xml_text.encode())
    conv = {"Real": float, "Integer": int, "Boolean": lambda s: 1 if s in ("true", "1") else 0, "String": str}
    rows = []
    for sv in root.find("ModelVariables"):
        t = next(iter(sv))
        c = conv[t.tag]
        numeric = t.tag not in ("Boolean", "String")
        start, lo, hi = (
            (c(t.get(k)) if t.get(k) is not None and (numeric or k == "start") else None)
            for k in ("start", "min", "max")
        )
        rows.append(
            (
                sv.get("name"),
                int(sv.get("valueReference")),
                t.tag,
                sv.get("causality", "local"),
                sv.get("variability", "continuous"),
                sv.get("initial"),
                start,
                lo,
                hi,
            )
        )
    de = root.find("DefaultExperiment")
    step = float(de.get("stepSize")) if de is not None and de.get("stepSize") else None
    lines = [
        '"""The variables of this FMU\'s modelDescription.xml (generated by servoaxis/fmubuild/pyfmu.py)."""',
        f"MODEL_NAME = {root.get('modelName')!r}",
        f"STEP_SIZE = {step!r}",
        "#: (name, value reference, type, causality, variability, initial, start, min, max)",
        "VARIABLES = [",
    ]
    lines += [f"    {r!r}," for r in rows]
    lines.append("]")
    return "\n".join(lines) + "\n"


def build_python_fmu(
    model_identifier, xml_path, facade_module, facade_class, packages, out_dir, extra_facade_files=(), facade_dir=None
):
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
        raise ValueError(f'{xml_path} must carry guid="{GUID_PLACEHOLDER}" (set by the build)')
    if f'modelIdentifier="{model_identifier}"' not in xml:
        raise ValueError(f"{xml_path} is not the modelDescription of {model_identifier}")

    facade = {"xmlslave.py": XMLSLAVE.read_bytes(), "_interface.py": interface_module(xml).encode()}
    for name in [f"{facade_module}.py", *extra_facade_files]:
        facade[name] = (Path(facade_dir or model_dir(model_identifier)) / name).read_bytes()
    pkg_files = {}
    for name, src in sorted(packages.items()):
        pkg_files.update(_tree(src, name))

    src_hash = _sha256(
        xml.encode(),
        *[p.read_bytes() for p in SHIM_SOURCES],
        *[k.encode() + b"\0" + v for k, v in sorted({**facade, **pkg_files}.items())],
    )
    package = f"{model_identifier}_{src_hash[:12]}_pkg"
    res = "resources"
    entries = {
        f"{res}/{package}/__init__.py": f'"""Private package of {model_identifier}.fmu: facade and core."""\n'.encode()
    }
    for k, v in {**facade, **pkg_files}.items():
        entries[f"{res}/{package}/{k}"] = v
    entries.update(pyruntime.package_pycs({k: v for k, v in entries.items() if k.startswith(f"{res}/{package}/")}))
    # copies of the modelDescription: the facade reads the GUID from resources/ (placeholder for the trace)
    entries[f"{res}/modelDescription.xml"] = xml.encode()

    with tempfile.TemporaryDirectory(prefix="pyfmu_") as tmp:
        tmp = Path(tmp)
        shim = compile_shim(model_identifier, tmp)
        resdir = tmp / "resources"
        for k, v in entries.items():
            p = tmp / k
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(v)
        modules = pyruntime.traced_modules(resdir, package, f"{facade_module}.{facade_class}")
    runtime, cfg = pyruntime.bundle(modules)
    for k, v in runtime.items():
        entries[f"{res}/{k}"] = v

    entries[f"binaries/{PLATFORM}/{model_identifier}.so"] = shim
    entries[f"{res}/pyfmu.cfg"] = (
        f"# {model_identifier}.fmu: its Python package and the interpreter it carries (paths relative to resources/)\n"
        f"package={package}\nfacade={facade_module}.{facade_class}\n" + "".join(f"{k}={v}\n" for k, v in cfg.items())
    ).encode()
    info = {
        "model_identifier": model_identifier,
        "package": package,
        "source_hash": src_hash,
        "python": {
            "version": platform.python_version(),
            "implementation": platform.python_implementation(),
            "bundled": cfg,
        },
        "bundled_binaries": sorted(k[len("python/") :] for k in runtime if k.endswith(".so")),
        "packages": {p: _version(p) for p in RECORDED},
        "compiler": _compiler_version(),
        "platform": {"system": platform.system(), "machine": platform.machine(), "libc": "-".join(platform.libc_ver())},
    }
    entries[f"{res}/build_info.json"] = (json.dumps(info, indent=2, sort_keys=True) + "\n").encode()

    # the GUID: a hash of everything else (the modelDescription with the placeholder included)
    entries["modelDescription.xml"] = xml.encode()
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


def build_faultmanager_from(xml, out, core=CORE_DIR):
    """FaultManager.fmu in ``out`` from the modelDescription file ``xml`` (the authored one or a
    variant of it) with the core package ``core`` and the facade of fmus/FaultManager."""
    return build_python_fmu("FaultManager", xml, "faultmanager_slave", "FaultManagerSlave", {"faultmanager": core}, out)


def build_faultmanager(out, commissioning=None):
    """FaultManager.fmu in ``out``; with ``commissioning`` (a file of ``servoaxis commission``) that
    axis's data packed inside instead of the project's, and the geometry parameters' start values
    (and T_0) those of the file. The GUID is a hash of the content, so it changes with the data."""
    if commissioning is None:
        return build_faultmanager_from(model_description("FaultManager"), out)
    with tempfile.TemporaryDirectory(prefix="fm_axis_") as tmp:
        core, xml = _with_commissioning(Path(tmp), Path(commissioning))
        return build_faultmanager_from(xml, out, core)


def _with_commissioning(tmp, path):
    """(a copy of the core with ``path`` as its data/commissioning.json, the modelDescription with the
    file's geometry and T_0 as start values) in ``tmp``; the file is checked as the core checks it."""
    from faultmanager.commissioning import GEOMETRY, CommissioningError, check_file, params_from_file

    data = json.loads(path.read_text())
    check_file(data, params_from_file(path), path)
    core = tmp / "faultmanager"
    shutil.copytree(CORE_DIR, core, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copyfile(path, core / "data" / "commissioning.json")
    xml = model_description("FaultManager").read_text(encoding="utf-8")
    for name in (*GEOMETRY, "T_0"):
        value = data["geometry"][name] if name in GEOMETRY else data["T_0"]
        xml, n = re.subn(
            r'(<ScalarVariable name="' + name + r'"[^>]*>\s*<Real[^>]*?start=")[^"]*(")',
            lambda m, v=value: m.group(1) + repr(float(v)) + m.group(2),
            xml,
        )
        if n != 1:
            raise CommissioningError(f"the FaultManager's modelDescription has no parameter {name}")
    out = tmp / "modelDescription.xml"
    out.write_text(xml, encoding="utf-8")
    return core, out


def build(out, commissioning=None):
    """Build FaultManager.fmu into ``out`` and the closed-loop SSP (see :func:`.ssp.ssp_path`); returns the paths."""
    from . import ssp

    out = Path(out)
    paths = [build_faultmanager(out, commissioning)]
    path = ssp.build_ssp(out)
    if path is not None:
        paths.append(path)
    return paths


def __getattr__(name):  # the SSP's names, as before the split (pyfmu.build_ssp, pyfmu.SSD_NS, ...)
    from . import ssp

    try:
        return getattr(ssp, name)
    except AttributeError:
        raise AttributeError(name) from None
