<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Types" guid="{e2b1d6f0-4c3a-4e9d-a7f5-types0000001}"
    generationTool="hand-written C" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="types" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="Off" value="1"/>
        <Item name="Scale" value="2"/>
        <Item name="Double" value="3"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Real start="2"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="0" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="count" valueReference="1" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="offset" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Integer start="10"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="3" causality="input" variability="discrete"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
    <ScalarVariable name="mode_out" valueReference="4" causality="output" variability="discrete"><Enumeration declaredType="Mode"/></ScalarVariable>
    <ScalarVariable name="enable" valueReference="0" causality="input" variability="discrete"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="positive" valueReference="1" causality="output" variability="discrete"><Boolean/></ScalarVariable>
    <ScalarVariable name="invert" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="input" variability="discrete"><String start="a"/></ScalarVariable>
    <ScalarVariable name="tag" valueReference="1" causality="output" variability="discrete"><String/></ScalarVariable>
    <ScalarVariable name="prefix" valueReference="2" causality="parameter" variability="fixed" initial="exact"><String start="p"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/><Unknown index="5"/><Unknown index="8"/><Unknown index="10"/><Unknown index="13"/>
    </Outputs>
    <InitialUnknowns><Unknown index="2"/><Unknown index="5"/><Unknown index="8"/><Unknown index="10"/><Unknown index="13"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
