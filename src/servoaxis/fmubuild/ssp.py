"""build/ClosedLoop.ssp: plant -> FaultManager -> PositionController -> plant, as an SSP 1.0 system."""
import sys
from pathlib import Path

from faultmanager.classes import SENSORS

from .pyfmu import write_zip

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
