<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="JilesAtherton"
  guid="{f996d1c5-d6c3-5873-843a-498171b8811b}"
  description="Jiles-Atherton hysteresis actuator (H -> M) and its inverse compensator (u_d -> v)"
  generationTool="jiles-atherton build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="JilesAtherton"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <UnitDefinitions>
    <Unit name="A/m">
      <BaseUnit A="1" m="-1"/>
    </Unit>
    <Unit name="1"/>
    <Unit name="J/m3">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="T">
      <BaseUnit kg="1" s="-2" A="-1"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
    </Unit>
    <Unit name="1/K">
      <BaseUnit K="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="S/m">
      <BaseUnit kg="-1" m="-3" s="3" A="2"/>
    </Unit>
    <!-- the excess coefficient's dimensions have half-integer exponents, which a BaseUnit cannot carry -->
    <Unit name="A/m/(T/s)^0.5"/>
    <Unit name="F/m">
      <BaseUnit kg="-1" m="-3" s="4" A="2"/>
    </Unit>
    <Unit name="W/m3">
      <BaseUnit kg="1" m="-1" s="-3"/>
    </Unit>
    <!-- of tau, and of the independent variable time, which only the FMI 3.0
         translation declares (build_support/interface.rs, INDEPENDENT) -->
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="MagneticFieldStrength">
      <Real quantity="MagneticFieldStrength" unit="A/m"/>
    </SimpleType>
    <SimpleType name="Magnetization">
      <Real quantity="Magnetization" unit="A/m"/>
    </SimpleType>
    <SimpleType name="Dimensionless">
      <Real unit="1"/>
    </SimpleType>
    <SimpleType name="MagneticFluxDensity">
      <Real quantity="MagneticFluxDensity" unit="T"/>
    </SimpleType>
    <SimpleType name="ThermodynamicTemperature">
      <Real quantity="ThermodynamicTemperature" unit="K"/>
    </SimpleType>
    <SimpleType name="TemperatureCoefficient">
      <Real unit="1/K"/>
    </SimpleType>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
    <SimpleType name="PowerDensity">
      <Real quantity="PowerDensity" unit="W/m3"/>
    </SimpleType>
    <SimpleType name="Drive" description="What drives the actuator">
      <Enumeration>
        <Item name="field" value="1" description="the field: the input H (or the compensator's v in series); outputs M and B_of_H"/>
        <Item name="flux" value="2" description="the flux density: the input B; outputs H_of_B and M"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="EddyGeometry" description="The cross-section of the eddy currents">
      <Enumeration>
        <Item name="lamination" value="1" description="laminations of thickness d: the eddy field is sigma*d^2/12*dB/dt"/>
        <Item name="rod" value="2" description="a round rod of radius d: the eddy field is sigma*d^2/8*dB/dt"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Anhysteretic" description="Anhysteretic magnetization curve">
      <Enumeration>
        <Item name="Ising" value="1" description="Man = Ms*tanh(He/a)"/>
        <Item name="Langevin" value="2" description="Man = Ms*(coth(He/a) - a/He)"/>
        <Item name="Anisotropic" value="3" description="Man = t*Man_aniso + (1 - t)*Man_Langevin: the Ramesh-Jiles-Bi energy average with anisotropy K_an at the easy-axis angle psi, mixed with the Langevin curve"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors: wrong call sequence, invalid arguments or values"/>
    <Category name="logStatusWarning" description="Warnings: unreachable desired magnetization, clamped tolerance"/>
    <Category name="logCalls" description="Every call of an FMI function"/>
    <Category name="logEvents" description="Model events: compensator saturation, pole rule of the susceptibility"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="u_d" valueReference="1" causality="input" variability="continuous"
      description="Desired magnetization, input of the compensator">
      <Real declaredType="Magnetization" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="H" valueReference="2" causality="input" variability="continuous"
      description="Applied field, input of the actuator (ignored when series = true)">
      <Real declaredType="MagneticFieldStrength" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="calculated"
      description="Field command of the compensator">
      <Real declaredType="MagneticFieldStrength"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="M" valueReference="4" causality="output" variability="continuous" initial="calculated"
      description="Magnetization of the actuator">
      <Real declaredType="Magnetization"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="Ms" valueReference="5" causality="parameter" variability="tunable" initial="exact"
      description="Saturation magnetization, Ms &gt; 0">
      <Real declaredType="Magnetization" start="765000"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="a" valueReference="6" causality="parameter" variability="tunable" initial="exact"
      description="Anhysteretic shape parameter, a &gt; 0">
      <Real declaredType="MagneticFieldStrength" start="150000"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="alpha" valueReference="7" causality="parameter" variability="tunable" initial="exact"
      description="Interdomain coupling; alpha*Ms/a &lt; 1 (Ising), alpha*Ms/(3a) &lt; 1 (Langevin), alpha*Ms*(t*s + (1 - t)/3)/a &lt; 1 (Anisotropic, s the curve's slope at zero field)">
      <Real declaredType="Dimensionless" start="0.032"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="k" valueReference="8" causality="parameter" variability="tunable" initial="exact"
      description="Pinning energy, k &gt; 0">
      <Real declaredType="MagneticFieldStrength" start="5000"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="c" valueReference="9" causality="parameter" variability="tunable" initial="exact"
      description="Reversibility, 0 &lt;= c &lt; 1">
      <Real declaredType="Dimensionless" start="0.18"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="v_max" valueReference="10" causality="parameter" variability="tunable" initial="exact"
      description="Field limit of the compensator, v_max &gt; 0">
      <Real declaredType="MagneticFieldStrength" start="1000000" min="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="anhysteretic" valueReference="11" causality="parameter" variability="fixed" initial="exact"
      description="Anhysteretic curve of both the actuator and the compensator">
      <Enumeration declaredType="Anhysteretic" start="1"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="series" valueReference="12" causality="parameter" variability="fixed" initial="exact"
      description="true: the actuator is driven by the compensator's v inside the FMU (input H ignored)">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="tolerance" valueReference="13" causality="parameter" variability="tunable" initial="exact"
      description="Relative tolerance (of Ms) of the path integrator, 1e-14 to 1e-3; an importer's tolerance can make it tighter, never looser">
      <Real declaredType="Dimensionless" start="1e-08" min="1e-14" max="0.001"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="K_an" valueReference="14" causality="parameter" variability="tunable" initial="exact"
      description="Anisotropy energy density of the Anisotropic curve, K_an &gt;= 0 (0: the Langevin curve)">
      <Real unit="J/m3" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="psi" valueReference="15" causality="parameter" variability="tunable" initial="exact"
      description="Angle between the easy axis and the field, 0 &lt;= psi &lt;= pi/2 (the curve depends on K_an*cos(2 psi))">
      <Real unit="rad" start="0" min="0" max="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="t" valueReference="16" causality="parameter" variability="tunable" initial="exact"
      description="Fraction of the anisotropic phase of the Anisotropic curve, 0 &lt;= t &lt;= 1 (the rest is Langevin)">
      <Real declaredType="Dimensionless" start="1" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="B" valueReference="17" causality="input" variability="continuous"
      description="Flux density, input of the actuator when drive = flux">
      <Real declaredType="MagneticFluxDensity" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="T" valueReference="18" causality="input" variability="continuous"
      description="Temperature of the material: the parameters with a temperature coefficient take their values at T">
      <Real declaredType="ThermodynamicTemperature" start="293.15" min="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="H_of_B" valueReference="19" causality="output" variability="continuous" initial="calculated"
      description="Applied field of the actuator: the field the flux density B demands (drive = flux), else the field that drives it">
      <Real declaredType="MagneticFieldStrength"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="B_of_H" valueReference="20" causality="output" variability="continuous" initial="calculated"
      description="Flux density of the actuator, mu0*(H_hyst + M) (drive = flux: the input B)">
      <Real declaredType="MagneticFluxDensity"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="p_hyst" valueReference="21" causality="output" variability="continuous" initial="calculated"
      description="Loss power density of the actuator, static part H_hyst*dB/dt">
      <Real declaredType="PowerDensity"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="p_eddy" valueReference="22" causality="output" variability="continuous" initial="calculated"
      description="Loss power density of the actuator, eddy-current part">
      <Real declaredType="PowerDensity"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="p_exc" valueReference="23" causality="output" variability="continuous" initial="calculated"
      description="Loss power density of the actuator, excess part">
      <Real declaredType="PowerDensity"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="w_cycle" valueReference="24" causality="output" variability="continuous" initial="calculated"
      description="Energy density the actuator took in over its last complete cycle (between the last two maxima of its flux density)">
      <Real unit="J/m3"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="drive" valueReference="25" causality="parameter" variability="fixed" initial="exact"
      description="What drives the actuator: the field H (field) or the flux density B (flux)">
      <Enumeration declaredType="Drive" start="1"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="sigma" valueReference="26" causality="parameter" variability="tunable" initial="exact"
      description="Electrical conductivity of the eddy-current field, sigma &gt;= 0 (0: no eddy currents)">
      <Real unit="S/m" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="d" valueReference="27" causality="parameter" variability="tunable" initial="exact"
      description="Lamination thickness (or rod radius, see geometry) of the eddy-current field, d &gt; 0">
      <Real unit="m" start="0.001" min="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="geometry" valueReference="28" causality="parameter" variability="tunable" initial="exact"
      description="Cross-section of the eddy currents: laminations of thickness d or a rod of radius d">
      <Enumeration declaredType="EddyGeometry" start="1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="k_exc" valueReference="29" causality="parameter" variability="tunable" initial="exact"
      description="Excess-loss coefficient: the excess field is k_exc*|dB/dt|^(1/2)*sign(dB/dt), k_exc &gt;= 0">
      <Real unit="A/m/(T/s)^0.5" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="T_ref" valueReference="30" causality="parameter" variability="tunable" initial="exact"
      description="Reference temperature of the parameters: at T = T_ref every parameter has its value, elsewhere p*(1 + p_T*(T - T_ref))">
      <Real declaredType="ThermodynamicTemperature" start="293.15" min="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="Ms_T" valueReference="31" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of Ms: Ms(T) = Ms*(1 + Ms_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="a_T" valueReference="32" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of a: a(T) = a*(1 + a_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="alpha_T" valueReference="33" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of alpha: alpha(T) = alpha*(1 + alpha_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="k_T" valueReference="34" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of k: k(T) = k*(1 + k_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="c_T" valueReference="35" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of c: c(T) = c*(1 + c_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="sigma_T" valueReference="36" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of sigma: sigma(T) = sigma*(1 + sigma_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="k_exc_T" valueReference="37" causality="parameter" variability="tunable" initial="exact"
      description="Temperature coefficient of k_exc: k_exc(T) = k_exc*(1 + k_exc_T*(T - T_ref))">
      <Real declaredType="TemperatureCoefficient" start="0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="epsilon" valueReference="38" causality="parameter" variability="tunable" initial="exact"
      description="Permittivity of the dynamic field's second-order term (the dimensional resonance): k_2 = epsilon*d^2/12 (or /8 for a rod), epsilon &gt;= 0, and 0 where tau = 0">
      <Real unit="F/m" start="0" min="0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="tau" valueReference="39" causality="parameter" variability="tunable" initial="exact"
      description="Relaxation time of the linear dynamic field, tau &gt;= 0: H_lin = (k_e s + k_2 s^2)/(1 + tau s) B">
      <Real declaredType="Time" start="0" min="0"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- v = N^-1(u_d) (with the dynamic field of the rate of the last step) -->
      <Unknown index="3" dependencies="1" dependenciesKind="dependent"/>
      <!-- the actuator: M = N(H), N(v) in series, or driven by B: the union -->
      <Unknown index="4" dependencies="1 2 17" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="19" dependencies="1 2 17" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="20" dependencies="1 2 17" dependenciesKind="dependent dependent dependent"/>
      <!-- the loss power and energy are those of the last step: no input acts at an instant -->
      <Unknown index="21" dependencies="" dependenciesKind=""/>
      <Unknown index="22" dependencies="" dependenciesKind=""/>
      <Unknown index="23" dependencies="" dependenciesKind=""/>
      <Unknown index="24" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <!-- in initialization mode the parameters are knowns too; the dynamic field has no rate there -->
      <Unknown index="3" dependencies="1 5 6 7 8 9 10 11 13 14 15 16 18 30 31 32 33 34 35"/>
      <Unknown index="4" dependencies="1 2 5 6 7 8 9 10 11 12 13 14 15 16 17 18 25 30 31 32 33 34 35"/>
      <Unknown index="19" dependencies="1 2 5 6 7 8 9 10 11 12 13 14 15 16 17 18 25 30 31 32 33 34 35"/>
      <Unknown index="20" dependencies="1 2 5 6 7 8 9 10 11 12 13 14 15 16 17 18 25 30 31 32 33 34 35"/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
