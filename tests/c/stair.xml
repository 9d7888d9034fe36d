<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stair" guid="{0d1c9a1e-73b2-4f0a-8e1e-stair0000001}"
    generationTool="hand-written C" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="stair"/>
  <CoSimulation modelIdentifier="stair" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.5"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="discrete">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="local" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="2" causality="local" variability="continuous">
      <Real derivative="2"/>
    </ScalarVariable>
    <ScalarVariable name="counter" valueReference="0" causality="output" variability="discrete" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="stop_at" valueReference="1" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1000"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="4"/></Outputs>
    <Derivatives><Unknown index="3"/></Derivatives>
    <InitialUnknowns><Unknown index="1"/><Unknown index="3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
