<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Tank" guid="{e1d4c3a2-7b9f-4c1e-8a5d-tank00000001}"
    description="A water tank filled by a saturating pump, emptied through an outlet"
    generationTool="hand-written C" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="tank" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="tank" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"/><Unit name="m2"/><Unit name="m3/s"/><Unit name="m/s"/><Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous" description="pump command, saturated to [0, 1]"><Real start="0" unit="1"/></ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="water level"><Real start="0.5" unit="m"/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous"><Real derivative="2" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="area" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="tank cross section"><Real start="0.2" unit="m2"/></ScalarVariable>
    <ScalarVariable name="pump" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="pump flow at full command"><Real start="0.2" unit="m3/s"/></ScalarVariable>
    <ScalarVariable name="outlet" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="outlet area"><Real start="0.01" unit="m2"/></ScalarVariable>
    <ScalarVariable name="q_out" valueReference="6" causality="output" variability="continuous" description="outflow"><Real unit="m3/s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/><Unknown index="7"/></Outputs>
    <Derivatives><Unknown index="3"/></Derivatives>
    <InitialUnknowns><Unknown index="3"/><Unknown index="7"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
