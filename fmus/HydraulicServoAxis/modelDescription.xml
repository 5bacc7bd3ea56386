<?xml version="1.0" encoding="UTF-8"?>
<!-- Authored modelDescription of the plant; the single source of its interface.
     The build (servoaxis/fmubuild/native.py) replaces the guid by a hash of the
     sources and generates fmu_variables.h (value references, the parameter
     struct and table, start/min/max of every variable) from this file, so the
     C code and this file cannot diverge. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="HydraulicServoAxis"
  guid="{00000000-0000-0000-0000-000000000000}"
  description="Hydraulic servo axis: pressure-controlled axial piston pump with supply and return lines, direct-acting proportional 4/3 valve, differential cylinder (50/32 mm, 300 mm stroke) with load; seven sensors with seeded noise and injectable sensor and process faults. Co-Simulation: RK4 with adaptive equal sub-steps (at least 5 per 1 ms)."
  author="servoaxis project"
  version="0.1.0"
  license="BSD-2-Clause"
  generationTool="hand-written (servoaxis)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="HydraulicServoAxis"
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
  </ModelExchange>

  <CoSimulation
    modelIdentifier="HydraulicServoAxis"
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
    <Unit name="1/K">
      <BaseUnit K="-1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
      <DisplayUnit name="rpm" factor="60"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="J/K">
      <BaseUnit kg="1" m="2" s="-2" K="-1"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
      <DisplayUnit name="degC" factor="1" offset="-273.15"/>
    </Unit>
    <Unit name="K/s">
      <BaseUnit K="1" s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-05"/>
    </Unit>
    <Unit name="Pa/s">
      <BaseUnit kg="1" m="-1" s="-3"/>
    </Unit>
    <Unit name="W/K">
      <BaseUnit kg="1" m="2" s="-3" K="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m2/s">
      <BaseUnit m="2" s="-1"/>
      <DisplayUnit name="cSt" factor="1000000"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="m3/(s.Pa)">
      <BaseUnit kg="-1" m="4" s="1"/>
      <DisplayUnit name="l/(min.bar)" factor="6000000000"/>
    </Unit>
    <Unit name="m3/(s.Pa0.5)">
    </Unit>
    <Unit name="m3/s">
      <BaseUnit m="3" s="-1"/>
      <DisplayUnit name="l/min" factor="60000"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="time events and state changes"/>
    <Category name="logStatusError" description="errors"/>
    <Category name="logStatusWarning" description="warnings"/>
    <Category name="logAll" description="every call"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="valve command, -1 ... 1 (saturated); u &gt; 0 opens P-&gt;A and B-&gt;T and extends the piston (y grows)">
      <Real unit="1" min="-1" max="1" start="0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="F_load" valueReference="2" causality="input" variability="continuous" description="external force on the piston rod, positive against extension">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="p_S" valueReference="10" causality="output" variability="discrete" initial="calculated" description="measured supply pressure at the pump outlet (sensor 1, sampled, noise and faults)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="p_P" valueReference="11" causality="output" variability="discrete" initial="calculated" description="measured pressure at the valve port P, upstream of the supply-line fitting (sensor 2)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="p_A" valueReference="12" causality="output" variability="discrete" initial="calculated" description="measured pressure in chamber A (piston side, sensor 3)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="p_B" valueReference="13" causality="output" variability="discrete" initial="calculated" description="measured pressure in chamber B (rod side, sensor 4)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="T_P" valueReference="14" causality="output" variability="discrete" initial="calculated" description="measured fluid temperature (sensor 5)">
      <Real unit="K" displayUnit="degC"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="y_V" valueReference="15" causality="output" variability="discrete" initial="calculated" description="measured valve spool position (sensor 6)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="y" valueReference="16" causality="output" variability="discrete" initial="calculated" description="measured piston position, 0 = retracted (sensor 7)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="y_true" valueReference="20" causality="output" variability="continuous" initial="calculated" description="true piston position (state)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="v_true" valueReference="21" causality="output" variability="continuous" initial="calculated" description="true piston velocity (state)">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="p_A_true" valueReference="22" causality="output" variability="continuous" initial="calculated" description="true pressure in chamber A (state)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="p_B_true" valueReference="23" causality="output" variability="continuous" initial="calculated" description="true pressure in chamber B (state)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="p_S_true" valueReference="24" causality="output" variability="continuous" initial="calculated" description="true pressure at the pump outlet (state)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="p_P_true" valueReference="25" causality="output" variability="continuous" initial="calculated" description="true pressure at the p_P measuring point (after the supply line, before the fitting that congests)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="y_V_true" valueReference="26" causality="output" variability="continuous" initial="calculated" description="true valve spool position (state)">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="T_P_true" valueReference="27" causality="output" variability="continuous" initial="calculated" description="true fluid temperature (state)">
      <Real unit="K" displayUnit="degC"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="Q_A_true" valueReference="28" causality="output" variability="continuous" initial="calculated" description="true volume flow from the valve into chamber A (P-&gt;A minus A-&gt;T, incl. clearance leakage)">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="Q_B_true" valueReference="29" causality="output" variability="continuous" initial="calculated" description="true volume flow from the valve into chamber B (P-&gt;B minus B-&gt;T, incl. clearance leakage)">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="Q_leak_true" valueReference="30" causality="output" variability="continuous" initial="calculated" description="true internal leakage flow from chamber A to chamber B">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="b_VA_true" valueReference="31" causality="output" variability="continuous" initial="calculated" description="true valve flow coefficient of the paper eq. (1) for chamber A: turbulent coefficient of the P-&gt;A edge for y_V &gt;= 0, minus that of the A-&gt;T edge for y_V &lt; 0">
      <Real unit="m3/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="b_VB_true" valueReference="32" causality="output" variability="continuous" initial="calculated" description="true valve flow coefficient for chamber B: P-&gt;B edge for y_V &lt; 0, minus the B-&gt;T edge for y_V &gt;= 0">
      <Real unit="m3/(s.Pa0.5)"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="E_A_true" valueReference="33" causality="output" variability="continuous" initial="calculated" description="effective bulk modulus of the fluid in chamber A (pressure, temperature, entrained air)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="E_B_true" valueReference="34" causality="output" variability="continuous" initial="calculated" description="effective bulk modulus of the fluid in chamber B">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="p_V_true" valueReference="35" causality="output" variability="continuous" initial="calculated" description="pressure inside the valve port P, downstream of the supply-line fitting (algebraic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="p_T_true" valueReference="36" causality="output" variability="continuous" initial="calculated" description="pressure inside the valve port T (algebraic)">
      <Real unit="Pa" displayUnit="bar"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="Q_pump_true" valueReference="37" causality="output" variability="continuous" initial="calculated" description="net pump delivery (displacement flow with ripple minus internal leakage)">
      <Real unit="m3/s" displayUnit="l/min"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="F_friction_true" valueReference="38" causality="output" variability="continuous" initial="calculated" description="friction force of the piston (Stribeck plus viscous), opposing the velocity">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="G_AB_true" valueReference="39" causality="output" variability="continuous" initial="calculated" description="true laminar leakage coefficient A-&gt;B at the current temperature (incl. an injected leakage fault)">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="nu_true" valueReference="40" causality="output" variability="continuous" initial="calculated" description="kinematic viscosity of the fluid at the current temperature">
      <Real unit="m2/s" displayUnit="cSt"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="process_fault_active" valueReference="41" causality="output" variability="discrete" initial="calculated" description="true once the process fault has set in">
      <Boolean/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="sensor_fault_active" valueReference="42" causality="output" variability="discrete" initial="calculated" description="true once the sensor fault has set in">
      <Boolean/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="alpha_pump" valueReference="50" causality="local" variability="continuous" initial="calculated" description="relative swash-plate displacement of the pump, 0 ... 1 (state)">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="v_V" valueReference="51" causality="local" variability="continuous" initial="calculated" description="valve spool velocity (state)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="der(p_S_true)" valueReference="60" causality="local" variability="continuous" description="time derivative of p_S_true">
      <Real unit="Pa/s" derivative="14"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="der(alpha_pump)" valueReference="61" causality="local" variability="continuous" description="time derivative of alpha_pump">
      <Real unit="1/s" derivative="33"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="der(p_A_true)" valueReference="62" causality="local" variability="continuous" description="time derivative of p_A_true">
      <Real unit="Pa/s" derivative="12"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="der(p_B_true)" valueReference="63" causality="local" variability="continuous" description="time derivative of p_B_true">
      <Real unit="Pa/s" derivative="13"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="der(y_true)" valueReference="64" causality="local" variability="continuous" description="time derivative of y_true">
      <Real unit="m/s" displayUnit="mm/s" derivative="10"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="der(v_true)" valueReference="65" causality="local" variability="continuous" description="time derivative of v_true">
      <Real unit="m/s2" derivative="11"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="der(y_V_true)" valueReference="66" causality="local" variability="continuous" description="time derivative of y_V_true">
      <Real unit="m/s" derivative="16"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="der(v_V)" valueReference="67" causality="local" variability="continuous" description="time derivative of v_V">
      <Real unit="m/s2" derivative="34"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="der(T_P_true)" valueReference="68" causality="local" variability="continuous" description="time derivative of T_P_true">
      <Real unit="K/s" derivative="17"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="fault_sensor" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="sensor with an injected fault: 0 none, 1 p_S, 2 p_P, 3 p_A, 4 p_B, 5 T_P, 6 y_V, 7 y">
      <Integer min="0" max="7" start="0"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="fault_kind" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="sensor fault: 1 offset, 2 gain, 3 drift (per second), 4 stuck at last value, 5 total loss (NaN), 6 added noise">
      <Integer min="1" max="6" start="1"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="fault_magnitude" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="offset in the sensor unit (Pa, K, m), gain factor, drift rate per second, or noise standard deviation">
      <Real min="-10000000000" max="10000000000" start="0"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="fault_time" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="onset of the sensor fault (samples at t &gt;= fault_time are faulty)">
      <Real unit="s" min="0" max="10000000000" start="10"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="process_fault" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="process fault: 0 none, 1 supply line congestion, 2 return line congestion, 3 internal leakage">
      <Integer min="0" max="3" start="0"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="process_fault_magnitude" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="severity 0 ... 1: fraction of the fitting flow area lost (1, 2) or added leakage as fraction of G_AB_fault (3)">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="process_fault_time" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="onset of the process fault">
      <Real unit="s" min="0" max="10000000000" start="10"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="noise_seed" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="seed of all sensor noise; same seed, bit-identical results">
      <Integer min="0" max="2147483647" start="1"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="T_P_start" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="fluid temperature at start">
      <Real unit="K" displayUnit="degC" min="273.15" max="373.15" start="313.15"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="stroke" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="cylinder stroke; y runs from 0 (retracted) to stroke">
      <Real unit="m" displayUnit="mm" min="0.01" max="2" start="0.3"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="p_sensor_range" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="full-scale reading of the pressure sensors (noise is relative to it)">
      <Real unit="Pa" displayUnit="bar" min="1000000" max="100000000" start="16000000"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="y_start" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="initial piston position">
      <Real unit="m" displayUnit="mm" min="0" max="2" start="0.15"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="p_S_set" valueReference="120" causality="parameter" variability="fixed" initial="exact" description="set pressure of the pump pressure regulator (at zero displacement)">
      <Real unit="Pa" displayUnit="bar" min="500000" max="35000000" start="8000000"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="dp_reg" valueReference="121" causality="parameter" variability="fixed" initial="exact" description="regulator droop: pressure drop below p_S_set at full displacement">
      <Real unit="Pa" displayUnit="bar" min="10000" max="5000000" start="300000"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="tau_pump" valueReference="122" causality="parameter" variability="fixed" initial="exact" description="time constant of the swash-plate displacement regulation (first order)">
      <Real unit="s" min="0.0001" max="1" start="0.002"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="V_g" valueReference="123" causality="parameter" variability="fixed" initial="exact" description="geometric displacement of the pump per revolution">
      <Real unit="m3" min="1e-06" max="0.001" start="4.5e-05"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="n_pump" valueReference="124" causality="parameter" variability="fixed" initial="exact" description="pump shaft speed">
      <Real unit="1/s" displayUnit="rpm" min="1" max="100" start="24.166666666666668"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="z_pistons" valueReference="125" causality="parameter" variability="fixed" initial="exact" description="number of pump pistons (ripple frequency z n, doubled for odd z)">
      <Integer min="1" max="99" start="9"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="ripple" valueReference="126" causality="parameter" variability="fixed" initial="exact" description="relative amplitude of the pump flow ripple">
      <Real unit="1" min="0" max="0.2" start="0.015"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="G_pump_leak" valueReference="127" causality="parameter" variability="fixed" initial="exact" description="laminar internal leakage of the pump at 40 degC (to case drain)">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" max="1e-09" start="2e-12"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="V_S" valueReference="128" causality="parameter" variability="fixed" initial="exact" description="fluid volume between pump and valve (pump outlet, hose, filter)">
      <Real unit="m3" min="1e-05" max="0.1" start="0.001"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="Q_line_ref" valueReference="129" causality="parameter" variability="fixed" initial="exact" description="reference flow at which the line pressure drops below are given">
      <Real unit="m3/s" displayUnit="l/min" min="1e-06" max="0.1" start="0.0005"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="dp_supply_lam" valueReference="130" causality="parameter" variability="fixed" initial="exact" description="laminar pressure drop of the supply line (pump -&gt; p_P) at Q_line_ref and 40 degC, scales with viscosity">
      <Real unit="Pa" displayUnit="bar" min="100" max="5000000" start="40000"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="dp_supply_turb" valueReference="131" causality="parameter" variability="fixed" initial="exact" description="turbulent pressure drop of the supply line at Q_line_ref">
      <Real unit="Pa" displayUnit="bar" min="0" max="5000000" start="100000"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="dp_supply_fitting" valueReference="132" causality="parameter" variability="fixed" initial="exact" description="turbulent pressure drop at Q_line_ref of the fitting between the p_P sensor and the valve port P (the restriction that a supply line congestion narrows)">
      <Real unit="Pa" displayUnit="bar" min="100" max="5000000" start="100000"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="dp_return_lam" valueReference="133" causality="parameter" variability="fixed" initial="exact" description="laminar pressure drop of the return line (valve T -&gt; tank) at Q_line_ref and 40 degC">
      <Real unit="Pa" displayUnit="bar" min="100" max="5000000" start="40000"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="dp_return_turb" valueReference="134" causality="parameter" variability="fixed" initial="exact" description="turbulent pressure drop of the return line at Q_line_ref">
      <Real unit="Pa" displayUnit="bar" min="0" max="5000000" start="100000"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="dp_return_fitting" valueReference="135" causality="parameter" variability="fixed" initial="exact" description="turbulent pressure drop at Q_line_ref of the return fitting (the restriction that a return line congestion narrows)">
      <Real unit="Pa" displayUnit="bar" min="100" max="5000000" start="100000"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="p_relief" valueReference="136" causality="parameter" variability="fixed" initial="exact" description="cracking pressure of the pressure relief valve at the pump outlet">
      <Real unit="Pa" displayUnit="bar" min="1e5" max="1e8" start="10000000.0"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="G_relief" valueReference="137" causality="parameter" variability="fixed" initial="exact" description="flow gain of the relief valve above its cracking pressure">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0.0" max="1e-6" start="1e-09"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="Q_V_nom" valueReference="140" causality="parameter" variability="fixed" initial="exact" description="nominal valve flow per edge at full opening and dp_V_nom">
      <Real unit="m3/s" displayUnit="l/min" min="1e-06" max="0.1" start="0.0005333333333333334"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="dp_V_nom" valueReference="141" causality="parameter" variability="fixed" initial="exact" description="pressure drop per edge of the nominal valve flow">
      <Real unit="Pa" displayUnit="bar" min="10000" max="10000000" start="1000000"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="y_V_max" valueReference="142" causality="parameter" variability="fixed" initial="exact" description="spool travel at u = 1 (full opening)">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.01" start="0.001"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="f_V" valueReference="143" causality="parameter" variability="fixed" initial="exact" description="natural frequency of the spool dynamics (second order)">
      <Real unit="Hz" min="5" max="500" start="80"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="zeta_V" valueReference="144" causality="parameter" variability="fixed" initial="exact" description="damping ratio of the spool dynamics">
      <Real unit="1" min="0.05" max="5" start="0.7"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="x_overlap" valueReference="145" causality="parameter" variability="fixed" initial="exact" description="spool overlap per edge (negative: underlap)">
      <Real unit="m" displayUnit="mm" min="-0.0001" max="0.0002" start="1.5e-05"/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="c_lin" valueReference="146" causality="parameter" variability="fixed" initial="exact" description="linear share of the progressive area law A/A_max = s (c_lin + (1 - c_lin) sqrt(s))">
      <Real unit="1" min="0" max="1" start="0.35"/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="dp_lam" valueReference="147" causality="parameter" variability="fixed" initial="exact" description="pressure drop of the laminar-turbulent transition of the valve edges">
      <Real unit="Pa" displayUnit="bar" min="100" max="1000000" start="100000"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="G_V_leak" valueReference="148" causality="parameter" variability="fixed" initial="exact" description="laminar clearance leakage per valve edge at 40 degC (leakage at null)">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" max="1e-09" start="2.666666666666667e-13"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="k_VB" valueReference="149" causality="parameter" variability="fixed" initial="exact" description="flow area of the P-&gt;B and B-&gt;T edges relative to P-&gt;A and A-&gt;T">
      <Real unit="1" min="0.1" max="10" start="1"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="d_piston" valueReference="160" causality="parameter" variability="fixed" initial="exact" description="piston (bore) diameter">
      <Real unit="m" displayUnit="mm" min="0.005" max="1" start="0.05"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="d_rod" valueReference="161" causality="parameter" variability="fixed" initial="exact" description="rod diameter">
      <Real unit="m" displayUnit="mm" min="0.002" max="0.9" start="0.032"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="V_0A" valueReference="162" causality="parameter" variability="fixed" initial="exact" description="dead volume of chamber A incl. hose (at y = 0)">
      <Real unit="m3" min="1e-07" max="0.1" start="0.0001"/>
    </ScalarVariable>
    <!-- 87 -->
    <ScalarVariable name="V_0B" valueReference="163" causality="parameter" variability="fixed" initial="exact" description="dead volume of chamber B incl. hose (at y = stroke)">
      <Real unit="m3" min="1e-07" max="0.1" start="0.00012"/>
    </ScalarVariable>
    <!-- 88 -->
    <ScalarVariable name="G_AB_nom" valueReference="164" causality="parameter" variability="fixed" initial="exact" description="laminar internal leakage coefficient A-&gt;B of the healthy cylinder at 40 degC">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" max="1e-09" start="1e-13"/>
    </ScalarVariable>
    <!-- 89 -->
    <ScalarVariable name="G_AB_fault" valueReference="165" causality="parameter" variability="fixed" initial="exact" description="leakage coefficient added by an internal leakage fault of magnitude 1 at 40 degC">
      <Real unit="m3/(s.Pa)" displayUnit="l/(min.bar)" min="0" max="1e-09" start="5e-12"/>
    </ScalarVariable>
    <!-- 90 -->
    <ScalarVariable name="m_load" valueReference="166" causality="parameter" variability="fixed" initial="exact" description="moved mass (piston, rod, load)">
      <Real unit="kg" min="0.1" max="100000" start="50"/>
    </ScalarVariable>
    <!-- 91 -->
    <ScalarVariable name="F_C" valueReference="167" causality="parameter" variability="fixed" initial="exact" description="Coulomb friction force">
      <Real unit="N" min="0" max="100000" start="100"/>
    </ScalarVariable>
    <!-- 92 -->
    <ScalarVariable name="F_S" valueReference="168" causality="parameter" variability="fixed" initial="exact" description="static (breakaway) friction force">
      <Real unit="N" min="0" max="100000" start="150"/>
    </ScalarVariable>
    <!-- 93 -->
    <ScalarVariable name="v_Stribeck" valueReference="169" causality="parameter" variability="fixed" initial="exact" description="Stribeck velocity">
      <Real unit="m/s" displayUnit="mm/s" min="1e-05" max="1" start="0.013"/>
    </ScalarVariable>
    <!-- 94 -->
    <ScalarVariable name="b_visc" valueReference="170" causality="parameter" variability="fixed" initial="exact" description="viscous friction coefficient">
      <Real unit="N.s/m" min="0" max="1000000" start="1000"/>
    </ScalarVariable>
    <!-- 95 -->
    <ScalarVariable name="v_smooth" valueReference="171" causality="parameter" variability="fixed" initial="exact" description="velocity over which the friction sign is smoothed (tanh)">
      <Real unit="m/s" displayUnit="mm/s" min="1e-06" max="0.1" start="0.001"/>
    </ScalarVariable>
    <!-- 96 -->
    <ScalarVariable name="k_stop" valueReference="172" causality="parameter" variability="fixed" initial="exact" description="stiffness of the end stops">
      <Real unit="N/m" min="100000" max="100000000000" start="500000000"/>
    </ScalarVariable>
    <!-- 97 -->
    <ScalarVariable name="d_stop" valueReference="173" causality="parameter" variability="fixed" initial="exact" description="damping of the end stops">
      <Real unit="N.s/m" min="0" max="100000000" start="160000"/>
    </ScalarVariable>
    <!-- 98 -->
    <ScalarVariable name="air_fraction" valueReference="181" causality="parameter" variability="fixed" initial="exact" description="entrained (undissolved) air volume fraction at atmospheric pressure">
      <Real unit="1" min="0" max="0.2" start="0.005"/>
    </ScalarVariable>
    <!-- 99 -->
    <ScalarVariable name="p_atm" valueReference="182" causality="parameter" variability="fixed" initial="exact" description="atmospheric pressure (absolute); all other pressures are gauge">
      <Real unit="Pa" displayUnit="bar" min="50000" max="150000" start="101325"/>
    </ScalarVariable>
    <!-- 100 -->
    <ScalarVariable name="E_liq_40" valueReference="183" causality="parameter" variability="fixed" initial="exact" description="bulk modulus of the air-free oil at 40 degC and 0 bar">
      <Real unit="Pa" displayUnit="bar" min="100000000" max="5000000000" start="1366000000"/>
    </ScalarVariable>
    <!-- 101 -->
    <ScalarVariable name="E_liq_tc" valueReference="184" causality="parameter" variability="fixed" initial="exact" description="temperature coefficient of the oil bulk modulus, E ~ exp(-E_liq_tc (T - 40 degC))">
      <Real unit="1/K" min="0" max="0.1" start="0.0056"/>
    </ScalarVariable>
    <!-- 102 -->
    <ScalarVariable name="E_liq_dp" valueReference="185" causality="parameter" variability="fixed" initial="exact" description="pressure coefficient of the oil bulk modulus (Tait K0prime)">
      <Real unit="1" min="0" max="20" start="10.9"/>
    </ScalarVariable>
    <!-- 103 -->
    <ScalarVariable name="walther_A" valueReference="186" causality="parameter" variability="fixed" initial="exact" description="Walther constant A: log10 log10(nu[cSt] + 0.7) = A - B log10(T[K])">
      <Real unit="1" min="1" max="20" start="9.32"/>
    </ScalarVariable>
    <!-- 104 -->
    <ScalarVariable name="walther_B" valueReference="187" causality="parameter" variability="fixed" initial="exact" description="Walther constant B">
      <Real unit="1" min="0.5" max="10" start="3.65"/>
    </ScalarVariable>
    <!-- 105 -->
    <ScalarVariable name="C_th" valueReference="188" causality="parameter" variability="fixed" initial="exact" description="heat capacity of the fluid and tank">
      <Real unit="J/K" min="1" max="1000000000" start="66000"/>
    </ScalarVariable>
    <!-- 106 -->
    <ScalarVariable name="G_th" valueReference="189" causality="parameter" variability="fixed" initial="exact" description="heat conductance of the cooler to T_cool">
      <Real unit="W/K" min="0" max="1000000" start="100"/>
    </ScalarVariable>
    <!-- 107 -->
    <ScalarVariable name="T_cool" valueReference="190" causality="parameter" variability="fixed" initial="exact" description="cooler temperature">
      <Real unit="K" displayUnit="degC" min="253.15" max="373.15" start="313.15"/>
    </ScalarVariable>
    <!-- 108 -->
    <ScalarVariable name="sigma_p_rel" valueReference="200" causality="parameter" variability="fixed" initial="exact" description="pressure sensor noise standard deviation relative to p_sensor_range">
      <Real unit="1" min="0" max="0.1" start="0.00075"/>
    </ScalarVariable>
    <!-- 109 -->
    <ScalarVariable name="sigma_y" valueReference="201" causality="parameter" variability="fixed" initial="exact" description="piston position sensor noise standard deviation">
      <Real unit="m" displayUnit="mm" min="0" max="0.01" start="3e-06"/>
    </ScalarVariable>
    <!-- 110 -->
    <ScalarVariable name="sigma_y_V" valueReference="202" causality="parameter" variability="fixed" initial="exact" description="spool position sensor noise standard deviation">
      <Real unit="m" displayUnit="mm" min="0" max="0.001" start="1e-06"/>
    </ScalarVariable>
    <!-- 111 -->
    <ScalarVariable name="sigma_T" valueReference="203" causality="parameter" variability="fixed" initial="exact" description="temperature sensor noise standard deviation">
      <Real unit="K" min="0" max="10" start="0.05"/>
    </ScalarVariable>
    <!-- 112 -->
    <ScalarVariable name="T_sample" valueReference="204" causality="parameter" variability="fixed" initial="exact" description="sensor sample period in Model Exchange (time events); in Co-Simulation the sensors are sampled at every communication point">
      <Real unit="s" min="1e-06" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- 113 -->
    <ScalarVariable name="n_substeps_min" valueReference="205" causality="parameter" variability="fixed" initial="exact" description="Co-Simulation: minimum number of RK4 sub-steps per communication step (more are taken automatically when the equations are stiff)">
      <Integer min="1" max="1000" start="5"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
    </Outputs>
    <Derivatives>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
