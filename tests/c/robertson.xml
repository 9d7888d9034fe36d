<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Robertson" guid="{9a4f7d2c-5e61-4c8b-b1d3-robertson001}"
    generationTool="hand-written C" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="robertson" completedIntegratorStepNotNeeded="true"/>
  <DefaultExperiment startTime="0" stopTime="40" tolerance="1e-8" stepSize="1"/>
  <ModelVariables>
    <ScalarVariable name="y1" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="y2" valueReference="1" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y3" valueReference="2" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="der(y1)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(y2)" valueReference="4" causality="local" variability="continuous">
      <Real derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="der(y3)" valueReference="5" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/><Unknown index="3"/></Outputs>
    <Derivatives><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/></Derivatives>
    <InitialUnknowns><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
