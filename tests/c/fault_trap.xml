<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FaultTrap" guid="{5c1d7e2a-0b3f-4a69-9d18-faulttrap001}"
    generationTool="hand-written C" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="fault_trap" completedIntegratorStepNotNeeded="true"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="local" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="xi" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Real start="2"/></ScalarVariable>
    <ScalarVariable name="d1" valueReference="3" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="d2" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="d3" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="degradation" valueReference="6" causality="output" variability="continuous"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="7" dependencies=""/></Outputs>
    <Derivatives><Unknown index="2" dependencies=""/></Derivatives>
    <InitialUnknowns><Unknown index="2" dependencies=""/><Unknown index="7" dependencies=""/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
