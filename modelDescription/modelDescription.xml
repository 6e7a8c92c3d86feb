<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="JilesAtherton"
  guid="{4948d3af-0696-590a-a236-2fcc0882e42e}"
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
    <!-- the unit of the independent variable time, which only the FMI 3.0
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
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <!-- v = N^-1(u_d) -->
      <Unknown index="3" dependencies="1" dependenciesKind="dependent"/>
      <!-- M = N(H), or N(N^-1(u_d)) in series mode: the union of both -->
      <Unknown index="4" dependencies="1 2" dependenciesKind="dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <!-- in initialization mode the parameters are knowns too -->
      <Unknown index="3" dependencies="1 5 6 7 8 9 10 11 13 14 15 16"/>
      <Unknown index="4" dependencies="1 2 5 6 7 8 9 10 11 12 13 14 15 16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
