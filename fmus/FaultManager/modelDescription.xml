<?xml version="1.0" encoding="UTF-8"?>
<!-- The authored interface of FaultManager.fmu: the single source of its variables.
     servoaxis/fmubuild/pyfmu.py replaces the guid with a hash of the FMU's content and
     writes the variables into the facade's _interface.py. y_C and y_hat (indices 8, 9) take
     the input y (index 7) at initialisation: InitialUnknowns list it. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FaultManager"
  guid="{00000000-0000-0000-0000-000000000000}"
  description="Fault management of a hydraulic servo axis: parity-equation fault detection, fuzzy diagnosis, recursive DSFI parameter estimation and a soft sensor that replaces a failed piston position sensor (Muenchhof, displacement sensor fault tolerance for hydraulic servo axis)"
  author="servoaxis project"
  version="0.1.0"
  license="BSD-2-Clause"
  generationTool="servoaxis (servoaxis/fmubuild/pyfmu.py), a C shim on CPython's stable ABI, CPython 3.11 bundled"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="FaultManager"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="false"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-05"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
      <DisplayUnit name="degC" factor="1.0" offset="-273.15"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="m3/(s.Pa)">
      <BaseUnit kg="-1" m="4" s="1"/>
    </Unit>
    <Unit name="1/Pa">
      <BaseUnit kg="-1" m="1" s="2"/>
    </Unit>
    <Unit name="m3/(s.Pa0.5)">
    </Unit>
    <Unit name="m2/(s.Pa0.5)">
    </Unit>
    <Unit name="m/(s.Pa0.5)">
    </Unit>
    <Unit name="1/(s.Pa0.5)">
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="fault detected, fault diagnosed, switch to the soft sensor, parameters applied"/>
    <Category name="logStatusWarning" description="warnings (e.g. a parameter adjusted)"/>
    <Category name="logStatusError" description="errors: refused calls, invalid values, exceptions inside the Python code (always reported)"/>
    <Category name="logAll" description="every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="p_S" valueReference="0" description="supply pressure at the pump outlet (measured)" causality="input" variability="continuous">
      <Real unit="Pa" displayUnit="bar" start="0.0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="p_P" valueReference="1" description="pressure at the valve port P (measured)" causality="input" variability="continuous">
      <Real unit="Pa" displayUnit="bar" start="0.0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="p_A" valueReference="2" description="pressure in cylinder chamber A (measured)" causality="input" variability="continuous">
      <Real unit="Pa" displayUnit="bar" start="0.0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="p_B" valueReference="3" description="pressure in cylinder chamber B (measured)" causality="input" variability="continuous">
      <Real unit="Pa" displayUnit="bar" start="0.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="T_P" valueReference="4" description="fluid temperature (measured)" causality="input" variability="continuous">
      <Real unit="K" displayUnit="degC" start="313.15"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="y_V" valueReference="5" description="valve spool displacement (measured), &gt; 0 opens P to A" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="y" valueReference="6" description="piston position (measured), 0 = retracted" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" start="0.0"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="y_C" valueReference="7" description="consolidated piston position: y while the position sensor is healthy, the soft sensor once a position-sensor fault is diagnosed (after a step of y the reading less the step while offset_compensated)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="y_hat" valueReference="8" description="soft sensor's estimate of the piston position (computed all the time; after a switch on a step of y, while offset_compensated, the reading less the step)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="soft_sensor_active" valueReference="0" description="true once y_C comes from the soft sensor (permanent)" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="fault_detected" valueReference="1" description="true while (or, with latch, once) any symptom is present" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="fault_class" valueReference="0" description="diagnosed fault class, code of INTERFACE.md (0 = fault free, 99 = unknown pattern)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="r_1" valueReference="9" description="residual of parity equation 1 (measured minus model position)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="r_2" valueReference="10" description="residual of parity equation 2 (measured minus model position)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="r_3" valueReference="11" description="residual of parity equation 3 (measured minus model position)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="r_4" valueReference="12" description="residual of parity equation 4 (measured minus model position)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="r_5" valueReference="13" description="residual of parity equation 5 (measured minus model position)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="symptom_1" valueReference="1" description="symptom of residual r_1: -1 decreased, 0 normal, +1 increased" causality="output" variability="discrete">
      <Integer min="-1" max="1"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="symptom_2" valueReference="2" description="symptom of residual r_2: -1 decreased, 0 normal, +1 increased" causality="output" variability="discrete">
      <Integer min="-1" max="1"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="symptom_3" valueReference="3" description="symptom of residual r_3: -1 decreased, 0 normal, +1 increased" causality="output" variability="discrete">
      <Integer min="-1" max="1"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="symptom_4" valueReference="4" description="symptom of residual r_4: -1 decreased, 0 normal, +1 increased" causality="output" variability="discrete">
      <Integer min="-1" max="1"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="symptom_5" valueReference="5" description="symptom of residual r_5: -1 decreased, 0 normal, +1 increased" causality="output" variability="discrete">
      <Integer min="-1" max="1"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="degree_fault_free" valueReference="14" description="fuzzy degree of fault class 0 (fault free)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="degree_supply_line_congestion" valueReference="15" description="fuzzy degree of fault class 1 (supply line congestion)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="degree_return_line_congestion" valueReference="16" description="fuzzy degree of fault class 2 (return line congestion)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="degree_internal_leakage" valueReference="17" description="fuzzy degree of fault class 3 (internal leakage)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="degree_p_A_offset_pos" valueReference="18" description="fuzzy degree of fault class 4 (p A offset pos)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="degree_p_A_offset_neg" valueReference="19" description="fuzzy degree of fault class 5 (p A offset neg)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="degree_p_B_offset_pos" valueReference="20" description="fuzzy degree of fault class 6 (p B offset pos)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="degree_p_B_offset_neg" valueReference="21" description="fuzzy degree of fault class 7 (p B offset neg)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="degree_p_P_offset_pos" valueReference="22" description="fuzzy degree of fault class 8 (p P offset pos)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="degree_p_P_offset_neg" valueReference="23" description="fuzzy degree of fault class 9 (p P offset neg)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="degree_p_S_offset_pos" valueReference="24" description="fuzzy degree of fault class 10 (p S offset pos)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="degree_p_S_offset_neg" valueReference="25" description="fuzzy degree of fault class 11 (p S offset neg)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="degree_y_offset_pos" valueReference="26" description="fuzzy degree of fault class 12 (y offset pos)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="degree_y_offset_neg" valueReference="27" description="fuzzy degree of fault class 13 (y offset neg)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="degree_p_S_invalid" valueReference="28" description="fuzzy degree of fault class 14 (p S invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="degree_p_P_invalid" valueReference="29" description="fuzzy degree of fault class 15 (p P invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="degree_p_A_invalid" valueReference="30" description="fuzzy degree of fault class 16 (p A invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="degree_p_B_invalid" valueReference="31" description="fuzzy degree of fault class 17 (p B invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="degree_T_P_invalid" valueReference="32" description="fuzzy degree of fault class 18 (T P invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="degree_y_V_invalid" valueReference="33" description="fuzzy degree of fault class 19 (y V invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="degree_y_invalid" valueReference="34" description="fuzzy degree of fault class 20 (y invalid)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="degree_y_V_offset_pos" valueReference="80" description="fuzzy degree of fault class 21 (y_V offset +, from the spool residual)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="degree_y_V_offset_neg" valueReference="81" description="fuzzy degree of fault class 22 (y_V offset -, from the spool residual)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="degree_unknown" valueReference="35" description="fuzzy degree of fault class 99 (unknown)" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="theta_pos_0" valueReference="36" description="estimated valve flow coefficient a_0 (of y_V^0), branch y_V &gt; 0 (P-&gt;A, eq. 10)" causality="output" variability="discrete">
      <Real unit="m3/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="theta_pos_1" valueReference="37" description="estimated valve flow coefficient a_1 (of y_V^1), branch y_V &gt; 0 (P-&gt;A, eq. 10)" causality="output" variability="discrete">
      <Real unit="m2/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="theta_pos_2" valueReference="38" description="estimated valve flow coefficient a_2 (of y_V^2), branch y_V &gt; 0 (P-&gt;A, eq. 10)" causality="output" variability="discrete">
      <Real unit="m/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="theta_pos_3" valueReference="39" description="estimated valve flow coefficient a_3 (of y_V^3), branch y_V &gt; 0 (P-&gt;A, eq. 10)" causality="output" variability="discrete">
      <Real unit="1/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="theta_neg_0" valueReference="40" description="estimated valve flow coefficient a_0 (of y_V^0), branch y_V &lt; 0 (A-&gt;T, eq. 11)" causality="output" variability="discrete">
      <Real unit="m3/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="theta_neg_1" valueReference="41" description="estimated valve flow coefficient a_1 (of y_V^1), branch y_V &lt; 0 (A-&gt;T, eq. 11)" causality="output" variability="discrete">
      <Real unit="m2/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="theta_neg_2" valueReference="42" description="estimated valve flow coefficient a_2 (of y_V^2), branch y_V &lt; 0 (A-&gt;T, eq. 11)" causality="output" variability="discrete">
      <Real unit="m/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="theta_neg_3" valueReference="43" description="estimated valve flow coefficient a_3 (of y_V^3), branch y_V &lt; 0 (A-&gt;T, eq. 11)" causality="output" variability="discrete">
      <Real unit="1/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="G_AB_hat" valueReference="44" description="estimated laminar leakage coefficient between chambers A and B" causality="output" variability="discrete">
      <Real unit="m3/(s.Pa)"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="kappa_A_hat" valueReference="45" description="estimated inverse bulk modulus of the oil in chamber A" causality="output" variability="discrete">
      <Real unit="1/Pa"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="T_0" valueReference="46" description="sample time; the communication step size must equal it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" displayUnit="ms" min="1e-05" max="1.0" start="0.001"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="d" valueReference="6" description="delay of the estimator's data and of the soft sensor's start (samples)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="10000" start="20"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="lambda" valueReference="47" description="forgetting factor of the recursive DSFI estimators" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.9" max="1.0" start="0.9995"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="n_min" valueReference="7" description="data pairs per spool branch before the first estimate" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="10000000" start="200"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="f_svf" valueReference="48" description="corner frequency of the state-variable filters" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0.1" max="1000.0" start="40.0"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="y_V_min" valueReference="49" description="spool near null: below this displacement the estimators take their data without forgetting (axis at rest) and the diagnosis sees no valve direction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="0.001" start="2e-05"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="theta_refresh" valueReference="8" description="samples between back substitutions of the estimates for the soft sensor (and the estimate outputs); at a detection they are refreshed at once" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="100000" start="50"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="A_A" valueReference="50" description="piston area, chamber A" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="1e-06" max="1.0" start="0.001963495408493621"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="A_B" valueReference="51" description="annulus area, chamber B" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="1e-06" max="1.0" start="0.001159247689174634"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="V_0A" valueReference="52" description="dead volume of chamber A incl. hoses (at y = 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="1e-08" max="1.0" start="0.0001"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="V_0B" valueReference="53" description="dead volume of chamber B incl. hoses (at y = stroke)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="1e-08" max="1.0" start="0.00012"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="stroke" valueReference="54" description="cylinder stroke" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.001" max="10.0" start="0.3"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="p_S_nom" valueReference="55" description="supply pressure set point (scaling only)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="100000.0" max="100000000.0" start="8000000.0"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="y_V_max" valueReference="56" description="spool travel at full valve command (scaling, plausibility)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.01" start="0.001"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="p_T" valueReference="57" description="tank pressure assumed by the models" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="-100000.0" max="10000000.0" start="0.0"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="p_sensor_range" valueReference="58" description="full-scale reading of the pressure sensors" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="100000.0" max="100000000.0" start="16000000.0"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="W" valueReference="9" description="window of the bounded output-error residuals (samples)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="1000000" start="50"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="threshold_1" valueReference="59" description="threshold of residual r_1; 0 = from the commissioning data packaged with the FMU" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="threshold_2" valueReference="60" description="threshold of residual r_2; 0 = from the commissioning data packaged with the FMU" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="threshold_3" valueReference="61" description="threshold of residual r_3; 0 = from the commissioning data packaged with the FMU" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="threshold_4" valueReference="62" description="threshold of residual r_4; 0 = from the commissioning data packaged with the FMU" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="threshold_5" valueReference="63" description="threshold of residual r_5; 0 = from the commissioning data packaged with the FMU" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="threshold_margin" valueReference="64" description="margin on the largest fault-free residual (commissioning)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1.0" max="100.0" start="1.5"/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="fuzzy_level" valueReference="65" description="least fuzzy degree for a diagnosis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.5"/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="fuzzy_width" valueReference="66" description="width of the membership transitions, relative to the threshold" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10.0" start="0.15"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="latch" valueReference="2" description="fault_detected and fault_class stay once set (single-fault assumption)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="direction_settle" valueReference="10" description="samples a spool direction must last before its symptoms are memorised; 0 = W" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="p_min" valueReference="67" description="lowest plausible pressure reading" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="-10000000.0" max="0.0" start="-500000.0"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="p_max_factor" valueReference="68" description="highest plausible pressure reading, relative to p_sensor_range" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1.0" max="10.0" start="1.1"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="T_P_min" valueReference="69" description="lowest plausible fluid temperature" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" displayUnit="degC" min="173.15" max="373.15" start="233.15"/>
    </ScalarVariable>
    <!-- 87 -->
    <ScalarVariable name="T_P_max" valueReference="70" description="highest plausible fluid temperature" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" displayUnit="degC" min="273.15" max="573.15" start="423.15"/>
    </ScalarVariable>
    <!-- 88 -->
    <ScalarVariable name="y_margin" valueReference="71" description="distance by which y may leave [0, stroke] and still be plausible" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.02"/>
    </ScalarVariable>
    <!-- 89 -->
    <ScalarVariable name="y_V_factor" valueReference="72" description="largest plausible |y_V|, relative to y_V_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1.0" max="10.0" start="1.5"/>
    </ScalarVariable>
    <!-- 90 -->
    <ScalarVariable name="spread_threshold" valueReference="73" description="bound of the residual spread max(r)-min(r) for the position-sensor rules; 0 = from the commissioning data packaged with the FMU" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 91 -->
    <ScalarVariable name="spread_slope" valueReference="74" description="slope of the spread bound per metre of model travel in the window (used when spread_threshold &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="10.0" start="0.0"/>
    </ScalarVariable>
    <!-- 92 -->
    <ScalarVariable name="W_long" valueReference="75" description="second, longer residual window (samples); its thresholds come from the packaged commissioning data (commissioned with the same W_long), else unused; 0 = off" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1000000" start="400"/>
    </ScalarVariable>
    <!-- 93 -->
    <ScalarVariable name="tau_T" valueReference="76" description="time constant of the T_P low-pass that selects the temperature-dependent parity parameters (the fluid warms over minutes; sensor noise must not re-select them every sample); 0 = unfiltered" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- 94 -->
    <ScalarVariable name="fuzzy_level_alone" valueReference="77" description="least fuzzy degree for a diagnosis when every other class lies at least diagnosis_margin below it (a fault near the detection limit; taken after the longer tie-break dwell)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.3"/>
    </ScalarVariable>
    <!-- 95 -->
    <ScalarVariable name="u" valueReference="78" description="valve command u(k-1) that acted over the sample just ended (the controller's output of the previous step); used only with u_available = true (spool residual)" causality="input" variability="continuous">
      <Real unit="1" start="0.0"/>
    </ScalarVariable>
    <!-- 96 -->
    <ScalarVariable name="r_V" valueReference="79" description="spool residual: mean over W samples of y_V minus the valve-drive model driven by u (0 without u_available)" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 97 -->
    <ScalarVariable name="symptom_V" valueReference="76" description="symptom of the spool residual r_V: -1 decreased, 0 normal, +1 increased" causality="output" variability="discrete">
      <Integer min="-1" max="1"/>
    </ScalarVariable>
    <!-- 98 -->
    <ScalarVariable name="u_available" valueReference="3" description="the host connects input u (the valve command of the previous step): enables the spool residual r_V and the classes y_V_offset_pos/neg" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 99 -->
    <ScalarVariable name="f_V" valueReference="82" description="natural frequency of the valve drive (second-order lag from u to y_V)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="1.0" max="1000.0" start="80.0"/>
    </ScalarVariable>
    <!-- 100 -->
    <ScalarVariable name="zeta_V" valueReference="83" description="damping of the valve drive" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.05" max="5.0" start="0.7"/>
    </ScalarVariable>
    <!-- 101 -->
    <ScalarVariable name="y_V_threshold" valueReference="84" description="threshold floor of the spool residual r_V" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0.0" max="0.001" start="3e-06"/>
    </ScalarVariable>
    <!-- 102 -->
    <ScalarVariable name="y_V_threshold_slope" valueReference="85" description="slope of the spool residual's threshold per metre of model spool travel in the window" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.02"/>
    </ScalarVariable>
    <!-- 103 -->
    <ScalarVariable name="degree_model_not_valid" valueReference="86" description="fuzzy degree of class 98 (model_not_valid): 1 while the commissioned model does not vouch for the operating point" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 104 -->
    <ScalarVariable name="degree_y_suspect_pos" valueReference="87" description="fuzzy degree of class 23 (y_suspect_pos): the five residuals deflect together (+) without a step; ambiguous, y_C stays y" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 105 -->
    <ScalarVariable name="degree_y_suspect_neg" valueReference="88" description="fuzzy degree of class 24 (y_suspect_neg): the five residuals deflect together (-) without a step; ambiguous, y_C stays y" causality="output" variability="discrete">
      <Real unit="1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- 106 -->
    <ScalarVariable name="model_valid" valueReference="4" description="true while operation is inside the commissioned envelope and the model has fitted this axis (else fault_class 98, no diagnosis from residuals)" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 107 -->
    <ScalarVariable name="commissioning_file" valueReference="0" description="path of a commissioning file (servoaxis commission); empty: the data packed inside the FMU. A file of another format version, or one whose geometry contradicts the geometry parameters, is refused at initialisation (fmi2Error naming the field)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- 108 -->
    <ScalarVariable name="second_fault_class" valueReference="77" description="after the switch to the soft sensor: the diagnosed second fault (class codes of fault_class; 0 none, 99 a symptom whose pattern is not yet unambiguous); fault_class keeps the first diagnosis" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <!-- 109 -->
    <ScalarVariable name="soft_sensor_healthy" valueReference="5" description="after the switch: false when the soft sensor cannot vouch for y_C (no healthy model left: y_V faulty without the valve command u; a second fault that stays unknown; a held end-stop contact y_hat contradicts): stop the machine safely; true before the switch" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 110 -->
    <ScalarVariable name="y_hat_sigma" valueReference="89" description="1-sigma uncertainty of y_hat: before the switch that of eq. (13)'s start value, after it an envelope of the drift since the switch or the last end-stop contact (calibrated on training runs by servoaxis drift-envelope; docs/results/degraded.md gives how often 3 sigma covered the error) and the spread of the healthy models" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 111 -->
    <ScalarVariable name="offset_compensated" valueReference="6" description="after the switch: true while y_C is the reading of y less its diagnosed offset y_offset_hat (a switch on a step of y; given up for good when the reading is lost, stuck, steps again or departs from the models), false while y_C comes from the models or before the switch" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <!-- 112 -->
    <ScalarVariable name="y_offset_hat" valueReference="90" description="the offset of y re-referenced after the switch: the mean of y less the soft sensor's models over the 20 samples after it (the step, against eq. (13)'s start value); 0 while offset_compensated is false" causality="output" variability="discrete">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="97" dependencies=""/>
      <Unknown index="103" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="105" dependencies=""/>
      <Unknown index="106" dependencies=""/>
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
      <Unknown index="110" dependencies=""/>
      <Unknown index="111" dependencies=""/>
      <Unknown index="112" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8" dependencies="7 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="9" dependencies="7 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="10" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="11" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="12" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="13" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="14" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="15" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="16" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="17" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="18" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="19" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="20" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="21" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="22" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="23" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="24" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="25" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="26" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="27" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="28" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="29" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="30" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="31" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="32" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="33" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="34" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="35" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="36" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="37" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="38" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="39" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="40" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="41" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="42" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="43" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="44" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="45" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="46" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="47" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="48" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="49" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="50" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="51" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="52" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="53" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="54" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="55" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="56" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="96" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="97" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="103" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="104" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="105" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="106" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="108" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="109" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="110" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="111" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
      <Unknown index="112" dependencies="57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 98 99 100 101 102"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
