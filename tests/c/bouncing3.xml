<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall" instantiationToken="{5b0e3c63-bb35-4b44-9f3a-bouncing0001}"
    generationTool="hand-written C" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="bouncing"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-10" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="999" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="0" causality="output" variability="continuous" initial="exact" start="1" unit="m"/>
    <Float64 name="der(h)" valueReference="1" causality="local" variability="continuous" derivative="0"/>
    <Float64 name="v" valueReference="2" causality="output" variability="continuous" initial="exact" start="0" unit="m/s"/>
    <Float64 name="der(v)" valueReference="3" causality="local" variability="continuous" derivative="2"/>
    <Float64 name="g" valueReference="4" causality="parameter" variability="fixed" initial="exact" start="9.81" unit="m/s2"/>
    <Float64 name="e" valueReference="5" causality="parameter" variability="tunable" initial="exact" start="0.7"/>
    <Float64 name="t_bounce" valueReference="6" causality="output" variability="discrete" initial="exact" start="0" unit="s"/>
    <Int32 name="bounces" valueReference="1000" causality="output" variability="discrete" initial="exact" start="0"/>
    <Boolean name="resting" valueReference="2000" causality="local" variability="discrete" initial="exact" start="false"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0"/>
    <Output valueReference="2"/>
    <Output valueReference="6"/>
    <Output valueReference="1000"/>
    <ContinuousStateDerivative valueReference="1"/>
    <ContinuousStateDerivative valueReference="3"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="3"/>
    <EventIndicator valueReference="0"/>
  </ModelStructure>
</fmiModelDescription>
