<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall" guid="{5b0e3c63-bb35-4b44-9f3a-bouncing0001}"
    generationTool="hand-written C" numberOfEventIndicators="1" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="bouncing"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="1" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="1" causality="local" variability="continuous">
      <Real derivative="1"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact">
      <Real start="0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed" initial="exact">
      <Real start="9.81" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable" initial="exact">
      <Real start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="t_bounce" valueReference="6" causality="output" variability="discrete" initial="exact">
      <Real start="0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="bounces" valueReference="0" causality="output" variability="discrete" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="resting" valueReference="0" causality="local" variability="discrete" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/><Unknown index="7"/><Unknown index="8"/></Outputs>
    <Derivatives><Unknown index="2"/><Unknown index="4"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
