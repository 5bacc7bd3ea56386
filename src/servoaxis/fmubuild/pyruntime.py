"""The interpreter a Python-backed FMU carries: libpython, the standard library it uses, lib-dynload.

:func:`bundle` returns ``{path inside resources/: bytes}`` for the build's own CPython (3.11,
shared):

* ``python/libpython3.11-<hash>.so`` - the build's ``libpython3.11.so.1.0``, stripped, its soname
  made unique (``libpython3.11-<hash>.so``: a host that links or loads another libpython of
  the same version never gets ours confused with its own);
* ``python/python311.zip`` - the modules of the standard library the facade and the core
  import (found by tracing them, :func:`traced_modules`), compiled for this interpreter,
  stored uncompressed (zipimport needs zlib for deflated members, and zlib is itself an
  extension module);
* ``python/lib-dynload/*.so`` - the extension modules among them, stripped, each with a
  DT_NEEDED on the unique libpython and RUNPATH ``$ORIGIN/..``, so that they bind to it
  without help from the host's global symbol scope.

No path of the build machine is left in any of it (:func:`scrub`): compiled modules carry
``<stdlib>/...`` as file names, binaries have their build paths overwritten.
"""

import functools
import hashlib
import importlib.util
import io
import json
import marshal
import os
import posixpath
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path

#: modules always included beyond the traced set: what error paths, warnings and a fresh
#: interpreter's start may import (all small, pure Python)
ALWAYS = (
    "encodings",
    "codecs",
    "io",
    "abc",
    "site",
    "os",
    "stat",
    "posixpath",
    "genericpath",
    "_collections_abc",
    "_sitebuiltins",
    "warnings",
    "linecache",
    "tokenize",
    "token",
    "traceback",
    "weakref",
    "_weakrefset",
    "copyreg",
    "types",
    "functools",
    "collections",
    "keyword",
    "operator",
    "reprlib",
    "heapq",
    "contextlib",
    "enum",
    "re",
    "struct",
    "_compat_pickle",
    "pickle",
    "copy",
)
#: never shipped: build paths inside (sysconfig data) or not wanted at run time
EXCLUDE_PREFIXES = (
    "_sysconfigdata",
    "sysconfig",
    "test",
    "idlelib",
    "tkinter",
    "ensurepip",
    "lib2to3",
    "pydoc_data",
    "distutils",
    "venv",
    "turtledemo",
)
#: substrings of build paths that must not appear in the FMU
BUILD_PATHS = (b"/work", b"/root", b".venv", b"pyenv")


def libpython_path():
    libdir = sysconfig.get_config_var("LIBDIR")
    soname = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    lib = Path(libdir) / soname
    if not lib.is_file() or not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        raise RuntimeError(
            f"this Python ({sys.executable}) has no shared libpython ({lib}); "
            f"build the FMUs with a Python configured with --enable-shared"
        )
    return lib


def stdlib_dir():
    return Path(sysconfig.get_paths()["stdlib"])


def dynload_dir():
    return Path(sysconfig.get_config_var("DESTSHARED") or stdlib_dir() / "lib-dynload")


def _patchelf():
    exe = shutil.which("patchelf") or str(Path(sys.executable).parent / "patchelf")
    if not Path(exe).is_file():
        raise RuntimeError("patchelf not found (pip install patchelf)")
    return exe


def _strip():
    exe = shutil.which("strip")
    if not exe:
        raise RuntimeError("strip (binutils) not found")
    return exe


_TRACE = r"""
import importlib, json, sys
resources, package, facade, steps = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
sys.path.insert(0, resources)
modname, _, clsname = facade.rpartition(".")
cls = getattr(importlib.import_module(package + "." + modname), clsname)
o = cls(resources, "trace")
o.setup_experiment(0.0); o.enter_initialization_mode(); o.refresh(); o.exit_initialization_mode()
ctl = o._ctl
for k in range(steps):
    ctl[0], ctl[1] = k * 1e-3, 1e-3
    o.step()
ctl[1] = 0.5
o.step()                                   # an error path (step size != T_0)
o.set("Real", b"\xff\xff\x00\x00", b"\0" * 8)   # another (no such variable)
s = o.get_state(); o.set_state(s); o.reset()
while o.pop_log() is not None:
    pass
out = {}
for name, m in list(sys.modules.items()):
    f = getattr(m, "__file__", None)
    out[name] = f
print(json.dumps(out))
"""


def traced_modules(resources, package, facade, steps=3000):
    """{module name: file or None} that the facade and core import in a fresh isolated interpreter
    (the build's own, ``-I -S`` as the FMU starts it), exercising initialisation, steps, an error,
    state get/set and reset."""
    r = subprocess.run(
        [sys.executable, "-I", "-S", "-c", _TRACE, str(resources), package, facade, str(steps)],
        capture_output=True,
        text=True,
        env={"PATH": os.environ.get("PATH", "")},
    )
    if r.returncode != 0:
        raise RuntimeError(f"tracing the imports of {package}.{facade} failed:\n{r.stderr}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _stdlib_files(modules):
    """(pure-Python module files, extension module files) of the standard library among ``modules``."""
    std = stdlib_dir().resolve()
    dyn = dynload_dir().resolve()
    py_files, ext_files = {}, {}
    names = set(modules)
    for name in ALWAYS:
        names.add(name)
    for name in sorted(names):
        if name.split(".")[0].startswith(EXCLUDE_PREFIXES) and name != "site":
            continue
        if name == "__main__" or name.split(".")[0] in sys.builtin_module_names:
            continue
        f = modules.get(name)
        if f is None:
            try:
                spec = importlib.util.find_spec(name)
            except (ImportError, ValueError):
                spec = None
            f = spec.origin if spec is not None and spec.origin not in (None, "built-in", "frozen") else None
        if not f:
            continue
        p = Path(f).resolve()
        if p.is_relative_to(dyn):
            ext_files[p.name] = p
        elif p.is_relative_to(std) and p.suffix == ".py":
            py_files[p.relative_to(std).as_posix()] = p
    # whole packages that the interpreter may need beyond their traced members (codec lookup)
    for p in sorted((std / "encodings").glob("*.py")):
        py_files[p.relative_to(std).as_posix()] = p
    return py_files, ext_files


def _pyc(source_path, arcname):
    """Timestamp-less pyc (zipimport checks a source only if the zip has one): the code object
    compiled with the file name ``<stdlib>/<arcname>``."""
    code = compile(source_path.read_bytes(), f"<stdlib>/{arcname}", "exec", dont_inherit=True, optimize=0)
    return _pyc_bytes(code, 0, bytes(8))  # timestamp-based, mtime and source size 0


def _pyc_bytes(code, flags, check):
    """A pyc (PEP 552): magic, ``flags`` (0 timestamp-based, 0b11 checked hash), the 8 bytes of
    ``check`` (mtime and source size, or the source's hash), the marshalled ``code``."""
    return importlib.util.MAGIC_NUMBER + flags.to_bytes(4, "little") + check + marshal.dumps(code)


def package_pycs(sources):
    """{arcname of its pyc: bytes} for the modules of ``sources`` ({arcname: source bytes}):
    checked-hash pycs for the interpreter the FMU carries (this one), in ``__pycache__/``.

    The bundled interpreter writes no bytecode (the FMU's folder may be read-only), so without
    these every instance compiled the whole package again (~45 ms of a cold instantiation).
    Checked-hash: the import system compares the source's hash, so an edited source is compiled
    rather than trusted. Compiled with the arcname as file name (no build path in the FMU); the
    import system puts the extracted path in its place. A host of another Python version
    ignores them (its cache tag differs)."""
    tag = sys.implementation.cache_tag
    out = {}
    for arc, src in sorted(sources.items()):
        if not arc.endswith(".py"):
            continue
        folder, name = posixpath.split(arc)
        code = compile(src, arc, "exec", dont_inherit=True, optimize=0)
        out[posixpath.join(folder, "__pycache__", f"{name[:-3]}.{tag}.pyc")] = _pyc_bytes(
            code, 0b11, importlib.util.source_hash(src)
        )
    return out


def stdlib_zip(py_files):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        for arc in sorted(py_files):
            zi = zipfile.ZipInfo(arc[:-3] + ".pyc", date_time=(1980, 1, 1, 0, 0, 0))
            zi.compress_type = zipfile.ZIP_STORED
            z.writestr(zi, _pyc(py_files[arc], arc))
    return buf.getvalue()


def scrub(data, paths=BUILD_PATHS):
    """Overwrite every occurrence of a build-path fragment in a binary with as many 'x'
    (``/root/.pyenv/versions/3.11.7`` -> ``/xxxx/.xxxxx/versions/3.11.7``): strings such as the
    configure line or the compiled-in prefix, unused by an interpreter whose paths are all set
    at start-up. Only those bytes change: the linker merges string tails ("3.11.7" may be the end
    of the prefix), so nothing around them may move."""
    data = bytearray(data)
    for pat in paths:
        repl = bytes(c if c in b"/." else ord("x") for c in pat)
        data = data.replace(pat, repl)
    return bytes(data)


def _run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}: {r.stderr}")


@functools.lru_cache(maxsize=8)
def _bundle_cached(key, module_files_json):
    modules = json.loads(module_files_json)
    py_files, ext_files = _stdlib_files(modules)
    lib = libpython_path()
    ver = f"{sys.version_info.major}.{sys.version_info.minor}"
    digest = hashlib.sha256(lib.read_bytes()).hexdigest()[:12]
    soname = f"libpython{ver}-{digest}.so"
    out = {}
    with tempfile.TemporaryDirectory(prefix="pyruntime_") as tmp:
        tmp = Path(tmp)
        dst = tmp / soname
        shutil.copyfile(lib, dst)
        _run([_strip(), "--strip-unneeded", "-R", ".comment", str(dst)])
        _run([_patchelf(), "--set-soname", soname, "--remove-rpath", str(dst)])
        out[f"python/{soname}"] = scrub(dst.read_bytes())
        for name, src in sorted(ext_files.items()):
            d = tmp / name
            shutil.copyfile(src, d)
            _run([_strip(), "--strip-unneeded", "-R", ".comment", str(d)])
            _run([_patchelf(), "--remove-rpath", str(d)])
            _run([_patchelf(), "--add-needed", soname, "--set-rpath", "$ORIGIN/..", str(d)])
            out[f"python/lib-dynload/{name}"] = scrub(d.read_bytes())
    out[f"python/python{ver.replace('.', '')}.zip"] = stdlib_zip(py_files)
    return tuple(sorted(out.items())), soname, ver


def bundle(modules):
    """The interpreter's files for ``modules`` (as :func:`traced_modules` returns them):
    ({arcname under resources/: bytes}, config lines for pyfmu.cfg)."""
    key = (sys.version, str(libpython_path()), libpython_path().stat().st_mtime_ns)
    items, soname, ver = _bundle_cached(key, json.dumps(modules, sort_keys=True))
    files = dict(items)
    cfg = {
        "python": ver,
        "libpython": f"python/{soname}",
        "stdlib": f"python/python{ver.replace('.', '')}.zip",
        "dynload": "python/lib-dynload",
    }
    return files, cfg


def include_dir():
    """Python.h of the bundled version (the shim's start-up needs its PyConfig layout)."""
    return sysconfig.get_paths()["include"]
