"""Where an FMU is unzipped: once per content, shared by every process of the user.

A campaign starts its workers afresh, and each used to extract every FMU into a private
temporary folder (FaultManager.fmu: 9 MB, its interpreter included; ~80 ms of each worker's
start, which the runs of a short campaign cannot amortize). :func:`unzipped` instead keeps one
extraction per FMU content, named by its SHA-256, under a folder of this user's
(``$SERVOAXIS_FMU_CACHE``, default ``<tmp>/servoaxis-fmus-<uid>``):

* an entry appears whole or not at all (extracted beside it, then renamed into place), so
  workers that start together may race for it and each gets a complete copy;
* an entry is used only while every member of the FMU is there with its size (a tmp cleaner
  or a user may have removed parts of it); otherwise it is extracted again;
* the folder must be the user's own and writable by nobody else: binaries are loaded from
  it. Otherwise (or if it cannot be created) extraction falls back to a private folder
  removed at exit, as before;
* entries not used for ``MAX_AGE_S`` are removed when a new one is made (a running process
  touches its entries each time it asks for them), and so are staging folders older than
  ``STAGING_AGE_S`` (a process killed while extracting).
"""

import atexit
import hashlib
import os
import pickle
import shutil
import stat
import tempfile
import time
import zipfile
from pathlib import Path

#: an entry unused this long is removed when another one is made
MAX_AGE_S = 7 * 24 * 3600.0


#: (process id, folder) of the private extractions made (the fallback of :func:`unzipped`)
_PRIVATE = []


def remove_private():
    """Remove the private extractions this process made; a forked child keeps its parent's (at
    exit, and by a forked campaign worker, which runs no exit handlers: campaigns.runs.worker_exit)."""
    pid = os.getpid()
    for owner, folder in list(_PRIVATE):
        if owner == pid:
            shutil.rmtree(folder, ignore_errors=True)
            _PRIVATE.remove((owner, folder))


atexit.register(remove_private)


def cache_root():
    """The folder of the shared extractions (not created here)."""
    env = os.environ.get("SERVOAXIS_FMU_CACHE")
    return Path(env) if env else Path(tempfile.gettempdir()) / f"servoaxis-fmus-{os.getuid()}"


def _private(root):
    """``root`` made if needed, or None if it is not safe to load binaries from: not a real
    folder of this user's, or writable by group or others."""
    try:
        root.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.lstat(root)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid() or st.st_mode & 0o022:
        return None
    return root


def digest(path):
    """SHA-256 (hex) of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def complete(folder, members):
    """Whether ``folder`` holds every file of ``members`` ({name: size}) with its size."""
    try:
        return all(os.stat(folder / name).st_size == size for name, size in members.items())
    except OSError:
        return False


def _members(path):
    with zipfile.ZipFile(path) as z:
        return {i.filename: i.file_size for i in z.infolist() if not i.is_dir()}


def _extract(path, folder):
    with zipfile.ZipFile(path) as z:
        z.extractall(folder)


#: a staging folder this old was left by a process killed while extracting
STAGING_AGE_S = 3600.0


def _prune(root, keep, now):
    for entry in root.iterdir():
        if entry.name == keep:
            continue
        try:
            if now - entry.stat().st_mtime > (STAGING_AGE_S if entry.name.startswith(".") else MAX_AGE_S):
                shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            pass


def unzipped(path, root=None):
    """The folder holding FMU ``path`` unzipped: the shared entry of its content, made if
    needed (see the module's docstring), or a private folder if the cache cannot be used."""
    path = Path(path)
    root = _private(Path(root) if root else cache_root())
    if root is None:
        folder = Path(tempfile.mkdtemp(prefix=path.stem + "_"))
        _PRIVATE.append((os.getpid(), folder))
        _extract(path, folder)
        return folder
    name = f"{path.stem}-{digest(path)[:24]}"
    folder = root / name
    members = _members(path)
    if complete(folder, members):
        os.utime(folder)
        return folder
    staging = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=root))
    try:
        _extract(path, staging)
        if folder.exists():  # incomplete (or another process's, just renamed): replace it
            if complete(folder, members):
                return folder
            shutil.rmtree(folder, ignore_errors=True)
        try:
            os.rename(staging, folder)
        except OSError:  # another process put its copy there first
            if not complete(folder, members):
                raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    _prune(root, name, time.time())
    return folder


def model_description(folder):
    """fmpy's ModelDescription of the FMU unzipped in ``folder`` (by :func:`unzipped`), parsed once
    per content and fmpy version for all processes: a pickle beside the extraction.

    The XML parse costs ~17 ms for FaultManager.fmu (its 48 kB modelDescription), a sixth of a
    forked campaign worker's start; unpickling ~0.5 ms. The XML parsed is the extracted one, the
    content the folder's name hashes (not the FMU file, which may have been rebuilt since). The pickle is
    trusted as the extraction's binaries are: the folder is this user's own (:func:`_private`).
    Written whole or not at all; a cache that cannot be read or written is parsed around."""
    import fmpy
    from fmpy import read_model_description
    from fmpy.model_description import ModelDescription

    folder = Path(folder)
    cached = folder / f".modelDescription-fmpy{fmpy.__version__}.pickle"
    try:
        with open(cached, "rb") as f:
            md = pickle.load(f)
        if isinstance(md, ModelDescription):
            return md
    except Exception:  # noqa: BLE001 - absent, damaged or of another fmpy: parsed again below
        pass
    md = read_model_description(str(folder / "modelDescription.xml"))
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{cached.name}.", dir=folder)
    except OSError:  # a read-only cache: parse next time again
        return md
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump(md, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, cached)
    except Exception:  # noqa: BLE001 - only an optimisation: never a simulation's failure
        try:
            os.unlink(tmp)
        except OSError:
            pass
    return md
