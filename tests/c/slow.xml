<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" fmiVersion="2.0"
    modelName="Slow" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" generationTool="hand-written C"
    numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="slow" canHandleVariableCommunicationStepSize="true"
      canHandleMultipleSetPerTimeInstant="true"/>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <VendorAnnotations><Tool name="tests"><note text="ignored by importers"/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="tau" valueReference="3" causality="parameter" variability="fixed" initial="exact"
        description="time constant">
      <Real start="0.5" unit="s"/>
      <Annotations><Tool name="tests"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="step_cost" valueReference="4" causality="parameter" variability="fixed" initial="exact"
        description="wall time of one fmi2DoStep">
      <Real start="0" unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
