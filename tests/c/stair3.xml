<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Stair" instantiationToken="{0d1c9a1e-73b2-4f0a-8e1e-stair0000001}"
    generationTool="hand-written C">
  <ModelExchange modelIdentifier="stair" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="stair" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.5"/>
  <ModelVariables>
    <Float64 name="time" valueReference="999" causality="independent" variability="continuous"/>
    <Float64 name="y" valueReference="0" causality="output" variability="discrete"/>
    <Float64 name="x" valueReference="1" causality="local" variability="continuous" initial="exact" start="0"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Int32 name="counter" valueReference="1000" causality="output" variability="discrete" initial="exact" start="1"/>
    <Int32 name="stop_at" valueReference="1001" causality="parameter" variability="fixed" initial="exact" start="1000"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0"/>
    <Output valueReference="1000"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="0"/>
    <InitialUnknown valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
