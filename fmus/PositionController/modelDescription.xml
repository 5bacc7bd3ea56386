<?xml version="1.0" encoding="UTF-8"?>
<!-- Authored modelDescription of the position controller; the single source of
     its interface.  The gains (start values of K_p, K_ff_ext, K_ff_ret,
     u_overlap, e_overlap) and the margins in the description are written by
     servoaxis/design/controller_design.py (servoaxis controller-design, option write);
     tests/test_controller.py checks that they equal what the design computes.
     The build replaces the guid by a hash of the sources. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="PositionController"
  guid="{00000000-0000-0000-0000-000000000000}"
  description="P controller with velocity feed-forward, designed with python-control on the plant linearised at mid-stroke (sampled at T_0 = 1 ms, ZOH): K_p = 127 1/m, K_ff_ext = 2.149 s/m, K_ff_ret = 2.374 s/m, overlap compensation 0.0298; worst-case gain margin 10.0 dB, phase margin 73.1 deg, closed-loop bandwidth 8.4 Hz; with one extra sample of delay 9.5 dB, 68.5 deg"
  author="servoaxis project"
  version="0.1.0"
  license="BSD-2-Clause"
  generationTool="hand-written (servoaxis)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="PositionController"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="fmi2Functions.c"/>
      <File name="variables.c"/>
      <File name="solver.c"/>
      <File name="fmustate.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000"/>
    </Unit>
    <Unit name="1/m">
      <BaseUnit m="-1"/>
      <DisplayUnit name="1/mm" factor="0.001"/>
    </Unit>
    <Unit name="s/m">
      <BaseUnit m="-1" s="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="events"/>
    <Category name="logStatusError" description="errors"/>
    <Category name="logStatusWarning" description="warnings"/>
    <Category name="logAll" description="every call"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="y_ref" valueReference="1" causality="input" variability="continuous" description="reference piston position">
      <Real unit="m" displayUnit="mm" start="0.15"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="y_C" valueReference="2" causality="input" variability="continuous" description="consolidated (measured) piston position">
      <Real unit="m" displayUnit="mm" start="0.15"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="u" valueReference="3" causality="output" variability="discrete" initial="calculated" description="valve command, saturated to -1 ... 1 (u &gt; 0 extends); computed at each fmi2DoStep from the inputs set before it and held until the next">
      <Real unit="1" min="-1" max="1"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="e" valueReference="4" causality="output" variability="discrete" initial="calculated" description="control error y_ref - y_C at the last sample">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="v_ref" valueReference="5" causality="output" variability="discrete" initial="calculated" description="reference velocity at the last sample (backward difference of the sampled y_ref), used for the feed-forward">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="K_p" valueReference="10" causality="parameter" variability="tunable" initial="exact" description="proportional gain from position error to valve command">
      <Real unit="1/m" displayUnit="1/mm" min="0" max="1000000" start="127.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="K_ff_ext" valueReference="11" causality="parameter" variability="tunable" initial="exact" description="velocity feed-forward gain for extension (inverse velocity gain of the axis, v_ref &gt;= 0)">
      <Real unit="s/m" min="0" max="1000000" start="2.149"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="K_ff_ret" valueReference="12" causality="parameter" variability="tunable" initial="exact" description="velocity feed-forward gain for retraction (v_ref &lt; 0)">
      <Real unit="s/m" min="0" max="1000000" start="2.374"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="u_overlap" valueReference="13" causality="parameter" variability="tunable" initial="exact" description="valve overlap compensation added as u_overlap tanh(e / e_overlap)">
      <Real unit="1" min="0" max="1" start="0.0298"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="e_overlap" valueReference="14" causality="parameter" variability="tunable" initial="exact" description="error over which the overlap compensation fades in">
      <Real unit="m" displayUnit="mm" min="1e-9" max="1" start="0.0002"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2"/>
      <Unknown index="4" dependencies="1 2"/>
      <Unknown index="5" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
