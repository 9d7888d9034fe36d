<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="LagME" instantiationToken="{3f6a2b8e-91c4-4d57-a0e2-lagme0000001}"
    generationTool="hand-written C">
  <ModelExchange modelIdentifier="lag_me" needsCompletedIntegratorStep="false"/>
  <ModelVariables>
    <Float64 name="time" valueReference="999" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" causality="input" variability="continuous" start="0"/>
    <Float64 name="y" valueReference="1" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="der(y)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Float64 name="tau" valueReference="4" causality="parameter" variability="fixed" initial="exact" start="0.5"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
