<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="pendulum" guid="{hil-test-pendulum}">
  <ModelExchange modelIdentifier="pendulum"/>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="tau_Nm" valueReference="0" causality="input" variability="contin"/>
  <ModelVariables>
    <ScalarVarie>
    <ScalarVariable name="x_rad" valueReference="1" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="v_rad_s" valueReference="2" causal"><Real/></ScalarVariable>
    <ScalarVariable name="v_rad_s" valueReference="2" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="m_kg_m2" valueReference="3" causality="parameter" variability="fixed" initial="exact"><Real start="0.0495"/></ScalarVariable>
    <ScalarVariable name="b_Nm_s_rad" valueReference="4" causality="parameter" variabiliŒy="fixed" initial="exact"><Real start="0.093"/></ScalarVariable>
    <ScalarVariable name="mgl_Nm" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="1.61865"/></ScalarVariable>
    <ScalarVariable name="x0_rad" valueReference="6" causality="parameter" variability="fixed" initialrVariable>
    <ScalarVariable name="x0_rad" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="fail_at_s" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="-1"/></ScalarVariable>
    <ScalarVariable name="nan_at_s" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="-1"/></ScalarVariable>
    <ScalarVariable name="warn_at_s" valueReference="9" causality="parameter" variability="fixed" initial="exact"><Real start="-1"/></ScalarVariable>
    <ScalarVariable name="max_step_s" valueReference="10" causality="parameter" variability="fixed" initial<"exact"><Real start="0.0001"/></ScalarVariable>
  </M0" causality="parameter" variability="fixed" initialÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ="exact"><Real start="0.0001"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/><Usaturateddex="3"/></Output=s></ModelStructure>
</fmiModelDescription>
