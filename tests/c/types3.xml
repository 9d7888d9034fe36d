<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Types3" instantiationToken="{6c0f1e2a-3b4d-4e5f-8a9b-types3000001}"
    generationTool="hand-written C">
  <CoSimulation modelIdentifier="types3" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="Off" value="0"/><Item name="Scale" value="1"/><Item name="Double" value="2"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="999" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" causality="input" variability="continuous" start="0"/>
    <Float64 name="y" valueReference="1" causality="output" variability="continuous"/>
    <Int32 name="n" valueReference="1000" causality="input" variability="discrete" start="0"/>
    <Int32 name="count" valueReference="1001" causality="output" variability="discrete"/>
    <Boolean name="enable" valueReference="2000" causality="input" variability="discrete" start="true"/>
    <Boolean name="positive" valueReference="2001" causality="output" variability="discrete"/>
    <String name="label" valueReference="3000" causality="parameter" variability="fixed"><Start value="a"/></String>
    <String name="tag" valueReference="3001" causality="output" variability="discrete"/>
    <Float32 name="u32" valueReference="10" causality="input" variability="continuous" start="0"/>
    <Float32 name="y32" valueReference="11" causality="output" variability="continuous"/>
    <Int8 name="i8" valueReference="20" causality="input" variability="discrete" start="0"/>
    <Int8 name="i8_out" valueReference="21" causality="output" variability="discrete"/>
    <UInt8 name="u8" valueReference="22" causality="input" variability="discrete" start="0"/>
    <UInt8 name="u8_out" valueReference="23" causality="output" variability="discrete"/>
    <Int16 name="i16" valueReference="24" causality="input" variability="discrete" start="0"/>
    <Int16 name="i16_out" valueReference="25" causality="output" variability="discrete"/>
    <UInt16 name="u16" valueReference="26" causality="input" variability="discrete" start="0"/>
    <UInt16 name="u16_out" valueReference="27" causality="output" variability="discrete"/>
    <UInt32 name="u32i" valueReference="28" causality="input" variability="discrete" start="0"/>
    <UInt32 name="u32i_out" valueReference="29" causality="output" variability="discrete"/>
    <Int64 name="i64" valueReference="30" causality="input" variability="discrete" start="0"/>
    <Int64 name="i64_out" valueReference="31" causality="output" variability="discrete"/>
    <UInt64 name="u64" valueReference="32" causality="input" variability="discrete" start="0"/>
    <UInt64 name="u64_out" valueReference="33" causality="output" variability="discrete"/>
    <Enumeration name="mode" valueReference="34" declaredType="Mode" causality="input" variability="discrete" start="1"/>
    <Enumeration name="mode_out" valueReference="35" declaredType="Mode" causality="output" variability="discrete"/>
    <Float64 name="gains" valueReference="40" causality="parameter" variability="tunable" start="1 2 3"><Dimension start="3"/></Float64>
    <Float64 name="scaled" valueReference="41" causality="output" variability="continuous"><Dimension start="3"/></Float64>
    <Int32 name="steps" valueReference="42" causality="output" variability="discrete"><Dimension start="2"/></Int32>
    <Binary name="blob" valueReference="50" causality="input" variability="discrete"><Start value="01ab"/></Binary>
    <Binary name="blob_out" valueReference="51" causality="output" variability="discrete"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="1001"/>
    <Output valueReference="2001"/>
    <Output valueReference="3001"/>
    <Output valueReference="11"/>
    <Output valueReference="21"/>
    <Output valueReference="23"/>
    <Output valueReference="25"/>
    <Output valueReference="27"/>
    <Output valueReference="29"/>
    <Output valueReference="31"/>
    <Output valueReference="33"/>
    <Output valueReference="35"/>
    <Output valueReference="41"/>
    <Output valueReference="42"/>
    <Output valueReference="51"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="1001"/>
    <InitialUnknown valueReference="2001"/>
    <InitialUnknown valueReference="3001"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="35"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="51"/>
  </ModelStructure>
</fmiModelDescription>
