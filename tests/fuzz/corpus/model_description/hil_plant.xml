<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="hil_plant"
  guid="{790661e18b1d4bda46a1764193bf0a3b}"
  description="The actuator of eq. (1) with the actuator output of eq. (3) (hil_bench plant emulator; defaults: scenario example2_spsd)"
  generationTool="hil_bench" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="hil_plant" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="u_Nm" valueReference="0" causality="input" variability="continuous" description="actuator command u"><Real start="0" unit="N.m"/></ScalarVariable>
    <ScalarVariable name="delta" valueReference="1" causality="input" variability="continuous" description="loss of effectiveness Δ (1: healthy)"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="x_rad" valueReference="2" causality="output" variability="continuous" description="position x"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="v_rad_s" valueReference="3" causality="output" variability="continuous" description="velocity dx/dt"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="tau_Nm" valueReference="4" causality="output" variability="continuous" description="actuator output τ = T·sat(Δ·u/T) (u_Nm when actuator is false)"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="saturated" valueReference="5" causality="output" variability="discrete" description="|Δ·u| ≥ T"><Boolean/></ScalarVariable>
    <ScalarVariable name="x0_rad" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="initial position"><Real start="0" unit="rad"/></ScalarVariable>
    <ScalarVariable name="v0_rad_s" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="initial velocity"><Real start="0" unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="max_substep_s" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="longest RK4 step within a communication step"><Real start="0.00025000000000000001" unit="s" min="1.0000000000000001e-09" max="1"/></ScalarVariable>
    <ScalarVariable name="actuator" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="true: τ = T·sat(Δ·u/T) inside the FMU; false: τ = u_Nm"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="inertia_kg_m2" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="m"><Real start="0.049500000000000002" unit="kg·m²" min="9.9999999999999995e-08" max="1000"/></ScalarVariable>
    <ScalarVariable name="viscous_Nm_s_rad" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="f_v"><Real start="0.092999999999999999" unit="N·m·s/rad" min="0" max="10000"/></ScalarVariable>
    <ScalarVariable name="coulomb_Nm" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="f_c"><Real start="0.01" unit="N·m" min="0" max="10000"/></ScalarVariable>
    <ScalarVariable name="beta_s_rad" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="β of tanh(β ẋ)"><Real start="1" unit="s/rad" min="0" max="1000000"/></ScalarVariable>
    <ScalarVariable name="alpha_Nm" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="α: restoring force magnitude"><Real start="1.6186499999999999" unit="N·m" min="0" max="10000"/></ScalarVariable>
    <ScalarVariable name="restoring" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="g(x): none, linear (x), sin (sin x), saturating (tanh(x / x_scale)) (0 none, 1 linear, 2 sin, 3 saturating)"><Integer start="2"/></ScalarVariable>
    <ScalarVariable name="restoring_scale_rad" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="x_scale of the saturating g"><Real start="1" unit="rad" min="0"/></ScalarVariable>
    <ScalarVariable name="torque_limit_Nm" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="T: actuator limit"><Real start="12" unit="N·m" min="0" max="100000"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
