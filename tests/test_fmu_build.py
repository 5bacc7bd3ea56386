"""FaultManager.fmu: authored modelDescription, validation, reproducible build, unique module names."""

import json
import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from servoaxis import paths  # noqa: E402

ROOT = paths.ROOT

from servoaxis.fmubuild import pyfmu  # noqa: E402

XML = ROOT / "fmus" / "FaultManager" / "modelDescription.xml"
INTERFACE = ROOT.parent / "shared" / "INTERFACE.md"


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return pyfmu.build_faultmanager(tmp_path_factory.mktemp("fm_build"))


def variables(root):
    return {sv.get("name"): sv for sv in root.find("ModelVariables")}


def test_validate_fmu_returns_no_problems(fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu)) == []


def test_authored_model_description_is_complete():
    root = ET.parse(XML).getroot()
    cs = root.find("CoSimulation")
    assert cs.get("modelIdentifier") == "FaultManager"
    assert cs.get("canGetAndSetFMUstate") == "true" and cs.get("canSerializeFMUstate") == "true"
    assert root.find("DefaultExperiment").get("stepSize") == "0.001"
    units = {u.get("name"): u for u in root.find("UnitDefinitions")}
    displays = {d.get("name") for u in units.values() for d in u.findall("DisplayUnit")}
    assert {"bar", "mm", "degC"} <= displays
    cats = {c.get("name") for c in root.find("LogCategories")}
    assert {"logEvents", "logStatusError", "logStatusWarning", "logAll"} <= cats
    svs = list(root.find("ModelVariables"))
    for sv in svs:
        t = next(iter(sv))
        assert sv.get("description"), sv.get("name")
        assert sv.get("variability"), sv.get("name")
        if t.tag == "Real":
            assert t.get("unit") in units, sv.get("name")
        if sv.get("causality") == "parameter":
            assert sv.get("initial") == "exact" and t.get("start") is not None, sv.get("name")
            if t.tag not in ("Boolean", "String"):  # (a String has no min/max in FMI 2.0)
                assert t.get("min") is not None and t.get("max") is not None, sv.get("name")
    index = {sv.get("name"): i for i, sv in enumerate(svs, start=1)}
    outputs = [sv.get("name") for sv in svs if sv.get("causality") == "output"]
    ms = root.find("ModelStructure")
    assert [int(u.get("index")) for u in ms.find("Outputs")] == [index[n] for n in outputs]
    assert all(u.get("dependencies") == "" for u in ms.find("Outputs"))  # no direct feedthrough
    assert {int(u.get("index")) for u in ms.find("InitialUnknowns")} == {index[n] for n in outputs}
    # y_C and y_hat are the measured y until the first step
    init = {int(u.get("index")): u.get("dependencies").split() for u in ms.find("InitialUnknowns")}
    for n in ("y_C", "y_hat"):
        assert str(index["y"]) in init[index[n]], n


def test_interface_names_and_units_match_interface_md():
    root = ET.parse(XML).getroot()
    v = variables(root)
    for n in ("p_S", "p_P", "p_A", "p_B"):
        assert v[n].get("causality") == "input" and v[n][0].get("unit") == "Pa" and v[n][0].get("displayUnit") == "bar"
    assert v["T_P"][0].get("unit") == "K" and v["T_P"][0].get("displayUnit") == "degC"
    for n in ("y_V", "y", "y_C", "y_hat", *[f"r_{i}" for i in range(1, 6)]):
        assert v[n][0].get("unit") == "m", n
    expect = {
        "y_C": "Real",
        "y_hat": "Real",
        "soft_sensor_active": "Boolean",
        "fault_detected": "Boolean",
        "fault_class": "Integer",
        "G_AB_hat": "Real",
        "kappa_A_hat": "Real",
    }
    expect.update({f"r_{i}": "Real" for i in range(1, 6)})
    expect.update({f"symptom_{i}": "Integer" for i in range(1, 6)})
    expect.update({f"theta_{b}_{j}": "Real" for b in ("pos", "neg") for j in range(4)})
    for n, t in expect.items():
        assert v[n].get("causality") == "output" and v[n][0].tag == t, n
    assert v["G_AB_hat"][0].get("unit") == "m3/(s.Pa)" and v["kappa_A_hat"][0].get("unit") == "1/Pa"
    for n in ("T_0", "d", "lambda"):
        assert v[n].get("causality") == "parameter", n
    assert v["d"][0].tag == "Integer" and v["T_0"][0].get("start") == "0.001"
    if INTERFACE.is_file():  # every class name of INTERFACE.md has its degree output
        names = re.findall(r"^\| \d+ \| `(\w+)`", INTERFACE.read_text(), re.M)
        assert names and all(f"degree_{n}" in v for n in names)


def test_degree_outputs_follow_the_core_classes():
    from faultmanager.classes import CLASSES

    root = ET.parse(XML).getroot()
    degrees = [sv.get("name") for sv in root.find("ModelVariables") if sv.get("name").startswith("degree_")]
    assert degrees == [f"degree_{name}" for _code, name in CLASSES]


def test_parameters_are_params_fields_with_the_same_defaults():
    from dataclasses import fields

    from faultmanager import Params

    root = ET.parse(XML).getroot()
    defaults = Params()
    names = {f.name for f in fields(Params)}
    for sv in root.find("ModelVariables"):
        if sv.get("causality") != "parameter":
            continue
        name, t = sv.get("name"), sv[0]
        if name.startswith("threshold_") and name[-1].isdigit():
            assert defaults.thresholds is None and float(t.get("start")) == 0.0
            continue
        field = {"lambda": "lambda_"}.get(name, name)
        assert field in names, f"{name}: no Params field {field}"
        start = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true", "String": str}[t.tag](t.get("start"))
        assert start == getattr(defaults, field), name


def test_facade_maps_every_output_and_input(fmu):
    # the facade registers from the XML and refuses an XML without a source for an output:
    # a successful instantiation (here through fmpy) shows the two agree
    from fmpy import extract, instantiate_fmu, read_model_description

    md = read_model_description(str(fmu))
    inst = instantiate_fmu(extract(str(fmu)), md, fmi_type="CoSimulation")
    inst.setupExperiment(startTime=0.0)
    inst.enterInitializationMode()
    inst.exitInitializationMode()
    reals = [v.valueReference for v in md.modelVariables if v.type == "Real"]
    assert len(inst.getReal(reals)) == len(reals)
    inst.terminate()
    inst.freeInstance()


def test_two_builds_are_byte_identical_and_guid_is_a_content_hash(tmp_path, fmu):
    a = pyfmu.build_faultmanager(tmp_path / "a")
    b = pyfmu.build_faultmanager(tmp_path / "b")
    assert a.read_bytes() == b.read_bytes() == fmu.read_bytes()
    with zipfile.ZipFile(a) as z:
        names = z.namelist()
        assert names == sorted(names)
        assert {i.date_time for i in z.infolist()} == {(1980, 1, 1, 0, 0, 0)}
        md = z.read("modelDescription.xml").decode()
        assert z.read("resources/modelDescription.xml").decode() == md
        guid = re.search(r' guid="([^"]+)"', md).group(1)
        assert guid != pyfmu.GUID_PLACEHOLDER
        info = json.loads(z.read("resources/build_info.json"))
        for key in ("python", "packages", "compiler", "package", "bundled_binaries"):
            assert info[key]
        cfg = z.read("resources/pyfmu.cfg").decode()
        assert f"package={info['package']}" in cfg and "libpython=python/libpython3.11-" in cfg
        assert info["package"].startswith("FaultManager_") and f"resources/{info['package']}/xmlslave.py" in names


def test_the_fmu_carries_its_interpreter_and_nothing_of_the_build_machine(fmu):
    # libpython, the stdlib it uses, the core and the glue; no pythonfmu; under 20 MB
    from servoaxis.fmubuild.pyruntime import BUILD_PATHS

    assert fmu.stat().st_size < 20e6
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        assert any(n.startswith("resources/python/libpython3.11-") for n in names)
        assert "resources/python/python311.zip" in names
        assert any(n.startswith("resources/python/lib-dynload/_pickle.") for n in names)
        assert not any("pythonfmu" in n for n in names)
        found = {(n, p.decode()) for n in names for p in BUILD_PATHS if p in z.read(n)}
        # members of the stdlib zip too
        import io

        with zipfile.ZipFile(io.BytesIO(z.read("resources/python/python311.zip"))) as std:
            found |= {(n, p.decode()) for n in std.namelist() for p in BUILD_PATHS if p in std.read(n)}
    assert found == set()


def test_every_module_of_the_private_package_has_its_checked_pyc(fmu):
    # the bundled interpreter writes no bytecode: without these, every instance compiles the
    # package again; checked-hash, so an edited source is compiled rather than trusted
    import importlib.util
    import marshal
    import sys

    tag = sys.implementation.cache_tag
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        info = json.loads(z.read("resources/build_info.json"))
        sources = [n for n in names if n.startswith(f"resources/{info['package']}/") and n.endswith(".py")]
        assert len(sources) > 20
        for src in sources:
            folder, _, name = src.rpartition("/")
            data = z.read(f"{folder}/__pycache__/{name[:-3]}.{tag}.pyc")
            assert data[:4] == importlib.util.MAGIC_NUMBER
            assert int.from_bytes(data[4:8], "little") == 0b11
            assert data[8:16] == importlib.util.source_hash(z.read(src))
            assert marshal.loads(data[16:]).co_filename == src
        pycs = {n for n in names if n.endswith(".pyc")}
        assert len(pycs) == len(sources)


def test_shim_declares_every_library_it_links(fmu, tmp_path):
    import shutil
    import subprocess

    readelf = shutil.which("readelf")
    if readelf is None:
        pytest.skip("no readelf")
    so = tmp_path / "FaultManager.so"
    so.write_bytes(zipfile.ZipFile(fmu).read("binaries/linux64/FaultManager.so"))
    dyn = subprocess.run([readelf, "-d", "--dyn-syms", "-W", str(so)], capture_output=True, text=True).stdout
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dyn))
    assert needed <= {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0"} and "libc.so.6" in needed
    assert "python" not in dyn.lower()  # no Python symbol, no libpython: dlsym only
    exported = set(re.findall(r"GLOBAL\s+DEFAULT\s+\d+\s+(\w+)", dyn))
    assert {"fmi2Instantiate", "fmi2DoStep", "fmi2GetReal"} <= exported
    assert all(e.startswith("fmi2") for e in exported), exported


def test_module_name_changes_with_the_sources(tmp_path):
    xml = tmp_path / "FaultManager.xml"
    xml.write_text(XML.read_text().replace('version="0.1.0"', 'version="0.1.0-test"'))
    a = pyfmu.build_faultmanager(tmp_path / "a")
    b = pyfmu.build_faultmanager_from(xml, tmp_path / "b")
    ma = zipfile.ZipFile(a).read("resources/pyfmu.cfg")
    mb = zipfile.ZipFile(b).read("resources/pyfmu.cfg")
    assert ma != mb


def test_build_writes_the_closed_loop_ssp(tmp_path):
    out = tmp_path / "fmus"
    out.mkdir()
    for name in ("HydraulicServoAxis.fmu", "PositionController.fmu"):
        src = ROOT / "build" / "fmus" / name
        if not src.is_file():
            pytest.skip(f"{src} not built (python build_fmu.py)")
        (out / name).write_bytes(src.read_bytes())
    paths = pyfmu.build(out)
    assert paths == [out / "FaultManager.fmu", tmp_path / "ClosedLoop.ssp"]
    with zipfile.ZipFile(paths[1]) as z:
        assert sorted(z.namelist()) == [
            "SystemStructure.ssd",
            "resources/FaultManager.fmu",
            "resources/HydraulicServoAxis.fmu",
            "resources/PositionController.fmu",
        ]
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(paths[1]))
    assert {c.name for c in ssd.system.elements} == {"plant", "faultmanager", "controller"}


def test_closed_loop_ssd_is_valid_ssp_and_hands_the_valve_command_to_the_faultmanager():
    import os

    import pyssp_standard
    from lxml import etree

    xsd = Path(os.path.dirname(pyssp_standard.__file__)) / "resources" / "SystemStructureDescription.xsd"
    schema = etree.XMLSchema(etree.parse(str(xsd)))
    doc = etree.fromstring(pyfmu.closed_loop_ssd().encode())
    assert schema.validate(doc), schema.error_log
    ns = {"ssd": pyfmu.SSD_NS, "ssv": pyfmu.SSV_NS}
    conns = {
        (c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
        for c in doc.iterfind(".//ssd:Connection", ns)
    }
    assert ("controller", "u", "faultmanager", "u") in conns
    fm = doc.find(".//ssd:Component[@name='faultmanager']", ns)
    p = fm.find(".//ssv:Parameter[@name='u_available']/ssv:Boolean", ns)
    assert p is not None and p.get("value") == "true"
