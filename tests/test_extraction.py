"""The shared FMU extraction (servoaxis.sim.extraction): one complete copy per content."""

import multiprocessing
import os
import time
import zipfile

import pytest

from servoaxis.sim import extraction


def _fmu(path, payload=b"x" * 1000):
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription/>")
        z.writestr("binaries/linux64/M.so", payload)
        z.writestr("resources/data.bin", payload[::-1])
    return path


def test_one_folder_per_content_shared_by_calls_and_paths(tmp_path):
    a = _fmu(tmp_path / "M.fmu")
    (tmp_path / "copy").mkdir()
    b = _fmu(tmp_path / "copy" / "M.fmu")
    c = _fmu(tmp_path / "other.fmu", payload=b"y" * 1000)
    root = tmp_path / "cache"
    fa = extraction.unzipped(a, root)
    assert extraction.unzipped(a, root) == fa == extraction.unzipped(b, root)
    assert (fa / "binaries/linux64/M.so").read_bytes() == b"x" * 1000
    fc = extraction.unzipped(c, root)
    assert fc != fa and (fc / "binaries/linux64/M.so").read_bytes() == b"y" * 1000
    # no staging folder is left behind
    assert sorted(p.name for p in root.iterdir()) == sorted([fa.name, fc.name])


def test_an_incomplete_entry_is_extracted_again(tmp_path):
    fmu = _fmu(tmp_path / "M.fmu")
    root = tmp_path / "cache"
    folder = extraction.unzipped(fmu, root)
    (folder / "resources/data.bin").unlink()
    (folder / "binaries/linux64/M.so").write_bytes(b"short")
    again = extraction.unzipped(fmu, root)
    assert again == folder
    assert (again / "resources/data.bin").read_bytes() == (b"x" * 1000)[::-1]
    assert (again / "binaries/linux64/M.so").stat().st_size == 1000


def test_a_folder_others_may_write_is_not_used(tmp_path):
    fmu = _fmu(tmp_path / "M.fmu")
    root = tmp_path / "shared"
    root.mkdir()
    os.chmod(root, 0o777)
    folder = extraction.unzipped(fmu, root)
    assert root not in folder.parents  # a private folder instead
    assert (folder / "binaries/linux64/M.so").stat().st_size == 1000
    assert list(root.iterdir()) == []


def test_unused_entries_and_dead_staging_folders_are_pruned(tmp_path):
    root = tmp_path / "cache"
    old = extraction.unzipped(_fmu(tmp_path / "old.fmu", b"o" * 10), root)
    dead = root / ".M-dead"
    dead.mkdir()
    long_ago = time.time() - extraction.MAX_AGE_S - 10
    os.utime(old, (long_ago, long_ago))
    os.utime(dead, (long_ago, long_ago))
    used = extraction.unzipped(_fmu(tmp_path / "used.fmu", b"u" * 10), root)
    os.utime(used, (long_ago, long_ago))
    extraction.unzipped(tmp_path / "used.fmu", root)  # touched: in use
    new = extraction.unzipped(_fmu(tmp_path / "new.fmu", b"n" * 10), root)
    assert sorted(p.name for p in root.iterdir()) == sorted([used.name, new.name])


def _worker(args):
    fmu, root = args
    return str(extraction.unzipped(fmu, root))


@pytest.mark.parametrize("n", [4])
def test_processes_racing_for_one_entry_all_get_the_complete_copy(tmp_path, n):
    fmu = _fmu(tmp_path / "M.fmu", payload=os.urandom(2_000_000))
    root = tmp_path / "cache"
    with multiprocessing.get_context("spawn").Pool(n) as pool:
        folders = pool.map(_worker, [(fmu, root)] * (2 * n))
    assert len(set(folders)) == 1
    with zipfile.ZipFile(fmu) as z:
        members = {i.filename: i.file_size for i in z.infolist()}
    assert extraction.complete(root / os.path.basename(folders[0]), members)
    assert [p.name for p in root.iterdir()] == [os.path.basename(folders[0])]


def test_the_model_description_is_parsed_once_per_content(tmp_path, monkeypatch):
    """extraction.model_description: the pickle beside the extraction gives the parsed description
    (every variable, its reference and causality) without parsing again; a damaged pickle is
    parsed again and rewritten."""
    import fmpy

    from servoaxis import paths

    fmu = paths.ROOT / "build" / "fmus" / "PositionController.fmu"
    if not fmu.exists():
        pytest.skip("build/fmus not built")
    folder = extraction.unzipped(fmu, tmp_path / "cache")
    parsed = fmpy.read_model_description(str(fmu))

    def key(md):
        return md.guid, [(v.name, v.valueReference, v.causality, v.variability, v.start) for v in md.modelVariables]

    assert key(extraction.model_description(folder)) == key(parsed)
    (cached,) = folder.glob(".modelDescription-fmpy*.pickle")

    def no_parse(*args, **kwargs):
        raise AssertionError("parsed again")

    with monkeypatch.context() as mp:
        mp.setattr(fmpy, "read_model_description", no_parse)
        assert key(extraction.model_description(folder)) == key(parsed)  # from the pickle
    cached.write_bytes(b"not a pickle")
    assert key(extraction.model_description(folder)) == key(parsed)
    assert cached.read_bytes() != b"not a pickle"  # rewritten
    assert not [p for p in folder.iterdir() if p.name.startswith(".modelDescription") and p != cached]


def test_private_extractions_are_removed_by_their_own_process(tmp_path):
    """The fallback folders (a cache others may write): removed by remove_private in the process
    that made them, kept by a forked child's call (the parent's)."""
    import multiprocessing

    fmu = _fmu(tmp_path / "M.fmu")
    root = tmp_path / "shared"
    root.mkdir()
    os.chmod(root, 0o777)
    folder = extraction.unzipped(fmu, root)
    ctx = multiprocessing.get_context("fork")
    proc = ctx.Process(target=extraction.remove_private)
    proc.start()
    proc.join(30.0)
    assert folder.exists()  # the child's call left the parent's folder
    extraction.remove_private()
    assert not folder.exists()
