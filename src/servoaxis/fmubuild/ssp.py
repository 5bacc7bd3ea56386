"""build/ClosedLoop.ssp: plant -> FaultManager -> PositionController -> plant, as an SSP 1.0 system.

Written so that the importers at hand simulate it as it is meant, the spool residual on:

* no system-level connectors: ecospy (0.7.2) does not resolve connections to the system
  ("No element named: "); and no connector for an input that nothing drives (fmpy's
  simulate_ssp writes 0.0 into every input connector each step): the set point y_ref stays
  the controller's own variable (start value 0.15 m, settable like any variable: ecospy's
  set_real("controller::y_ref", ...), fmpy's parameter_set ``controller.y_ref``), F_load the
  plant's (0 N);
* the FaultManager inside the SSP is FaultManager.fmu built from its authored modelDescription
  with the one start value ``u_available = true``: ecospy and fmpy's simulate_ssp both ignore
  ParameterBindings, so the binding below (kept for SSP 1.0 masters that apply it) could not
  switch the spool residual on. The controller's u feeds the FaultManager's input u.
"""

import re
import sys
import tempfile
from pathlib import Path

from faultmanager.classes import SENSORS

from ..paths import model_description
from .pyfmu import build_faultmanager_from, write_zip

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

#: (element name, FMU, [(connector, kind, type)])
CLOSED_LOOP = [
    (
        "plant",
        "HydraulicServoAxis.fmu",
        [("u", "input", "Real")] + [(n, "output", "Real") for n in (*SENSORS, "y_true")],
    ),
    (
        "faultmanager",
        "FaultManager.fmu",
        [(n, "input", "Real") for n in (*SENSORS, "u")]
        + [("u_available", "parameter", "Boolean")]
        + [
            ("y_C", "output", "Real"),
            ("y_hat", "output", "Real"),
            ("soft_sensor_active", "output", "Boolean"),
            ("fault_detected", "output", "Boolean"),
            ("fault_class", "output", "Integer"),
            ("r_V", "output", "Real"),
            ("symptom_V", "output", "Integer"),
        ],
    ),
    ("controller", "PositionController.fmu", [("y_C", "input", "Real"), ("u", "output", "Real")]),
]
#: parameter values bound to an element: {element: [(name, type, value)]}. The FaultManager gets the
#: valve command (its spool residual); its FMU in the SSP has this as its start value too (ecospy
#: and fmpy's simulate_ssp do not apply bindings)
PARAMETERS = {"faultmanager": [("u_available", "Boolean", "true")]}
CONNECTIONS = [(("plant", n), ("faultmanager", n)) for n in SENSORS] + [
    (("faultmanager", "y_C"), ("controller", "y_C")),
    (("controller", "u"), ("plant", "u")),
    (("controller", "u"), ("faultmanager", "u")),
]


def closed_loop_ssd(stop_time=20.0):
    """SystemStructure.ssd (SSP 1.0) of plant, FaultManager and controller."""

    def connectors(items, indent):
        pad = " " * indent
        lines = [f"{pad}<ssd:Connectors>"]
        for name, kind, typ in items:
            lines.append(f'{pad}  <ssd:Connector name="{name}" kind="{kind}"><ssc:{typ}/></ssd:Connector>')
        lines.append(f"{pad}</ssd:Connectors>")
        return lines

    L = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" xmlns:ssv="{SSV_NS}" version="1.0" '
        f'name="ClosedLoop" generationTool="servoaxis servoaxis/fmubuild/pyfmu.py">',
        '  <ssd:System name="ClosedLoop" description="Position-controlled hydraulic servo axis with fault-tolerant '
        'position sensing: plant -> FaultManager (y_C) -> PositionController -> plant">',
    ]
    L.append("    <ssd:Elements>")
    for name, fmu, items in CLOSED_LOOP:
        L.append(f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/{fmu}">')
        L += connectors(items, 8)
        if name in PARAMETERS:
            L += [
                "        <ssd:ParameterBindings>",
                "          <ssd:ParameterBinding>",
                "            <ssd:ParameterValues>",
                f'              <ssv:ParameterSet version="1.0" name="{name}">',
                "                <ssv:Parameters>",
            ]
            for pname, ptype, value in PARAMETERS[name]:
                L.append(
                    f'                  <ssv:Parameter name="{pname}"><ssv:{ptype} value="{value}"/></ssv:Parameter>'
                )
            L += [
                "                </ssv:Parameters>",
                "              </ssv:ParameterSet>",
                "            </ssd:ParameterValues>",
                "          </ssd:ParameterBinding>",
                "        </ssd:ParameterBindings>",
            ]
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


def faultmanager_xml_u_available(xml_text):
    """The authored modelDescription of FaultManager with ``u_available`` starting true."""
    pat = re.compile(r'(<ScalarVariable name="u_available"[^>]*>\s*<Boolean start=")false(")')
    new, n = pat.subn(r"\1true\2", xml_text)
    if n != 1:
        raise ValueError('no u_available with start="false" in the FaultManager\'s modelDescription')
    return new


def build_faultmanager_u_available(out_dir):
    """FaultManager.fmu whose parameter u_available starts true (the SSP's)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    xml = out_dir / "FaultManager.xml"
    xml.write_text(
        faultmanager_xml_u_available(model_description("FaultManager").read_text(encoding="utf-8")), encoding="utf-8"
    )
    return build_faultmanager_from(xml, out_dir)


def build_ssp(out):
    """ClosedLoop.ssp from the plant and controller in ``out`` and a FaultManager.fmu with
    u_available true (built here); None (with a message) if one is missing."""
    out = Path(out)
    missing = [fmu for n, fmu, _c in CLOSED_LOOP if n != "faultmanager" and not (out / fmu).is_file()]
    if missing:
        print(f"ClosedLoop.ssp not written: {', '.join(missing)} missing in {out}", file=sys.stderr)
        return None
    entries = {"SystemStructure.ssd": closed_loop_ssd().encode()}
    with tempfile.TemporaryDirectory(prefix="ssp_fm_") as tmp:
        fm = build_faultmanager_u_available(tmp)
        entries["resources/FaultManager.fmu"] = fm.read_bytes()
    for n, fmu, _c in CLOSED_LOOP:
        if n != "faultmanager":
            entries[f"resources/{fmu}"] = (out / fmu).read_bytes()
    path = ssp_path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_zip(path, entries)
    return path
