<?xml version="1.0" encoding="UTF-8"?>
<!-- The CSTR of Bloor et al. (plants/cstr) as an FMI 2.0 Model Exchange FMU; cstr.c implements it.
     Value references 0-4 are the states, 5-9 their derivatives, 10-12 the inputs, 13-23 the
     parameters. Time is in minutes, like the native plant's. -->
<fmiModelDescription fmiVersion="2.0" modelName="cstr" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
    description="Bloor et al.'s CSTR: A -> B -> C with cooling jacket" generationTool="gainsched_add_fmu"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="cstr" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1/min"/>
    <Unit name="J/(kg K)"/>
    <Unit name="J/(min K)"/>
    <Unit name="J/mol"/>
    <Unit name="K"/>
    <Unit name="K/min"/>
    <Unit name="kg/m3"/>
    <Unit name="m3"/>
    <Unit name="m3/min"/>
    <Unit name="min"/>
    <Unit name="mol/(m3 min)"/>
    <Unit name="mol/m3"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="100"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="Ca" valueReference="0" description="concentration of A" causality="local" variability="continuous" initial="exact">
      <Real unit="mol/m3" start="0.8" min="0"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="Cb" valueReference="1" description="concentration of B (the product)" causality="local" variability="continuous" initial="exact">
      <Real unit="mol/m3" start="0.0" min="0"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="Cc" valueReference="2" description="concentration of C (the by-product)" causality="local" variability="continuous" initial="exact">
      <Real unit="mol/m3" start="0.0" min="0"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="T" valueReference="3" description="reactor temperature" causality="local" variability="continuous" initial="exact">
      <Real unit="K" start="327.0"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="V" valueReference="4" description="reactor volume" causality="local" variability="continuous" initial="exact">
      <Real unit="m3" start="102.0" min="0"/>
    </ScalarVariable>
    <!-- 6 --><ScalarVariable name="der(Ca)" valueReference="5" causality="local" variability="continuous" initial="calculated">
      <Real unit="mol/(m3 min)" derivative="1"/>
    </ScalarVariable>
    <!-- 7 --><ScalarVariable name="der(Cb)" valueReference="6" causality="local" variability="continuous" initial="calculated">
      <Real unit="mol/(m3 min)" derivative="2"/>
    </ScalarVariable>
    <!-- 8 --><ScalarVariable name="der(Cc)" valueReference="7" causality="local" variability="continuous" initial="calculated">
      <Real unit="mol/(m3 min)" derivative="3"/>
    </ScalarVariable>
    <!-- 9 --><ScalarVariable name="der(T)" valueReference="8" causality="local" variability="continuous" initial="calculated">
      <Real unit="K/min" derivative="4"/>
    </ScalarVariable>
    <!-- 10 --><ScalarVariable name="der(V)" valueReference="9" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/min" derivative="5"/>
    </ScalarVariable>
    <!-- 11 --><ScalarVariable name="Tc" valueReference="10" description="cooling jacket temperature" causality="input" variability="continuous">
      <Real unit="K" start="302" min="290" max="450"/>
    </ScalarVariable>
    <!-- 12 --><ScalarVariable name="Fin" valueReference="11" description="feed flow rate" causality="input" variability="continuous">
      <Real unit="m3/min" start="100" min="99" max="105"/>
    </ScalarVariable>
    <!-- 13 --><ScalarVariable name="Caf" valueReference="12" description="concentration of A in the feed" causality="input" variability="continuous">
      <Real unit="mol/m3" start="1"/>
    </ScalarVariable>
    <!-- 14 --><ScalarVariable name="Tf" valueReference="13" description="feed temperature" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" start="350"/>
    </ScalarVariable>
    <!-- 15 --><ScalarVariable name="Fout" valueReference="14" description="outlet flow rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/min" start="100"/>
    </ScalarVariable>
    <!-- 16 --><ScalarVariable name="rho" valueReference="15" description="density of the reacting mixture" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="1000"/>
    </ScalarVariable>
    <!-- 17 --><ScalarVariable name="Cp" valueReference="16" description="heat capacity of the mixture" causality="parameter" variability="fixed" initial="exact">
      <Real unit="J/(kg K)" start="0.239"/>
    </ScalarVariable>
    <!-- 18 --><ScalarVariable name="UA" valueReference="17" description="jacket heat transfer coefficient x area" causality="parameter" variability="fixed" initial="exact">
      <Real unit="J/(min K)" start="5e4"/>
    </ScalarVariable>
    <!-- 19 --><ScalarVariable name="mdelH_AB" valueReference="18" description="heat released by A -> B (minus dH)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="J/mol" start="5e3"/>
    </ScalarVariable>
    <!-- 20 --><ScalarVariable name="EoverR_AB" valueReference="19" description="activation energy over R of A -> B" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" start="8750"/>
    </ScalarVariable>
    <!-- 21 --><ScalarVariable name="k0_AB" valueReference="20" description="pre-exponential factor of A -> B" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/min" start="7.2e10"/>
    </ScalarVariable>
    <!-- 22 --><ScalarVariable name="mdelH_BC" valueReference="21" description="heat released by B -> C (minus dH)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="J/mol" start="4e3"/>
    </ScalarVariable>
    <!-- 23 --><ScalarVariable name="EoverR_BC" valueReference="22" description="activation energy over R of B -> C" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" start="10750"/>
    </ScalarVariable>
    <!-- 24 --><ScalarVariable name="k0_BC" valueReference="23" description="pre-exponential factor of B -> C" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/min" start="8.2e10"/>
    </ScalarVariable>
    <!-- 25 --><ScalarVariable name="time" valueReference="24" causality="independent" variability="continuous">
      <Real unit="min"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Derivatives>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
