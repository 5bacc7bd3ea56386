"""FaultManager.fmu and commissioning files: the String parameter commissioning_file, refusal of a file of
another version or geometry (fmi2Error naming the field), and servoaxis build --commissioning."""

import json
import re
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from faultmanager.commissioning import GEOMETRY
from servoaxis import paths
from servoaxis.cli import main as cli
from servoaxis.fmubuild import pyfmu
from test_fmu_runtime import INPUTS, _callbacks

PACKED = paths.CORE_DATA / "commissioning.json"


@pytest.fixture(scope="module")
def fm(tmp_path_factory):
    path = pyfmu.build_faultmanager(tmp_path_factory.mktemp("fm_comm"))
    return path, read_model_description(str(path)), extract(str(path))


@pytest.fixture(scope="module")
def other_axis(tmp_path_factory):
    """The packed file as another axis's: a 63 mm bore (A_A), commissioned the same way otherwise."""
    data = json.loads(PACKED.read_text())
    data["geometry"]["A_A"] = 3.117e-3
    path = tmp_path_factory.mktemp("axis") / "axis63.json"
    path.write_text(json.dumps(data))
    return path, data


def _run(fm, strings=None, reals=None, steps=200):
    path, md, unz = fm
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    cb = _callbacks(lambda env, name, status, cat, msg: messages.append(msg.decode(errors="replace")))
    f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier="FaultManager", instanceName="c")
    f.instantiate(callbacks=cb)
    try:
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        for k, v in (strings or {}).items():
            f.setString([vr[k]], [v])
        for k, v in (reals or {}).items():
            f.setReal([vr[k]], [v])
        try:
            f.exitInitializationMode()
        except FMICallException:
            return None, messages
        for k in range(steps):
            f.setReal([vr[n] for n in INPUTS], [80e5, 79.5e5, 40e5, 30e5, 313.15, 0.0, 0.15])
            f.doStep(k * 1e-3, 1e-3)
        return f.getReal([vr["y_C"]])[0], messages
    finally:
        f.freeInstance()


def test_commissioning_file_parameter_is_a_string_that_defaults_to_the_packed_data(fm):
    _, md, _ = fm
    v = next(v for v in md.modelVariables if v.name == "commissioning_file")
    assert v.type == "String" and v.causality == "parameter" and v.start == ""
    y_C, messages = _run(fm)
    assert y_C == pytest.approx(0.15)
    y_C, messages = _run(fm, strings={"commissioning_file": str(PACKED)})
    assert y_C == pytest.approx(0.15)


def test_a_file_whose_geometry_contradicts_the_parameters_is_refused_naming_the_field(fm, other_axis):
    path, data = other_axis
    y_C, messages = _run(fm, strings={"commissioning_file": str(path)})
    assert y_C is None and any("geometry field A_A" in m for m in messages), messages
    # with the geometry parameter set to the file's value it is taken
    y_C, messages = _run(fm, strings={"commissioning_file": str(path)}, reals={"A_A": data["geometry"]["A_A"]})
    assert y_C == pytest.approx(0.15)


def test_a_file_of_another_version_is_refused(fm, other_axis, tmp_path):
    old = dict(json.loads(PACKED.read_text()), version=1)
    p = tmp_path / "old.json"
    p.write_text(json.dumps(old))
    y_C, messages = _run(fm, strings={"commissioning_file": str(p)})
    assert y_C is None and any("version 1" in m for m in messages), messages


def test_build_with_commissioning_packs_the_file_and_its_geometry(fm, other_axis, tmp_path):
    path, data = other_axis
    assert cli(["build", "--commissioning", str(path), "--out", str(tmp_path)]) is None
    built = tmp_path / "FaultManager.fmu"
    with zipfile.ZipFile(built) as z:
        md = z.read("modelDescription.xml").decode()
        packed = [n for n in z.namelist() if n.endswith("faultmanager/data/commissioning.json")]
        assert json.loads(z.read(packed[0]))["geometry"]["A_A"] == data["geometry"]["A_A"]
    for k in GEOMETRY:
        start = re.search(r'name="' + k + r'"[^>]*>\s*<Real[^>]*?start="([^"]+)"', md).group(1)
        assert float(start) == data["geometry"][k], k
    assert read_model_description(str(built)).guid != fm[1].guid  # the GUID changes with the data
    y_C, messages = _run((built, read_model_description(str(built)), extract(str(built))))
    assert y_C == pytest.approx(0.15)


def test_build_refuses_a_file_of_another_version(tmp_path):
    old = dict(json.loads(PACKED.read_text()), version=1)
    p = tmp_path / "old.json"
    p.write_text(json.dumps(old))
    with pytest.raises(SystemExit, match="version 1"):
        cli(["build", "--commissioning", str(p), "--out", str(tmp_path / "x")])
