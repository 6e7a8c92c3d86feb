//! The reading of a model description, its GUID and its FMI 3.0 translation,
//! on a small model description written out by hand with what each should
//! give.

use ja_interface::{fmi3_xml, parse, Dependencies, EnumItem, Variable, INDEPENDENT};

const SMALL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Small" guid="{00000000-0000-5000-8000-000000000000}">
  <CoSimulation modelIdentifier="Small" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canInterpolateInputs="false"
      providesDirectionalDerivative="true" maxOutputDerivativeOrder="0"/>
  <TypeDefinitions>
    <SimpleType name="Shape">
      <Enumeration>
        <Item name="Round" value="1"/>
        <Item name="Square" value="2"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="u" valueReference="5" causality="input" variability="continuous">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="shape" valueReference="7" causality="parameter" variability="fixed">
      <Enumeration declaredType="Shape" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="9" causality="output" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1" dependenciesKind="dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

fn variable(name: &str, vr: u32, base: &str, causality: &str, variability: &str) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        base_type: base.into(),
        causality: causality.into(),
        variability: variability.into(),
        start: None,
        declared_type: None,
        in_fmi2: true,
    }
}

#[test]
fn the_interface_is_read_with_the_independent_variable_added() {
    let iface = parse(SMALL).expect("parses");
    assert_eq!(iface.guid, "{00000000-0000-5000-8000-000000000000}");
    assert_eq!(iface.model_identifier, "Small");
    assert_eq!(iface.log_categories, ["logAll"]);
    assert_eq!(
        iface.capabilities,
        [
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canInterpolateInputs", "false"),
            ("providesDirectionalDerivative", "true"),
            ("maxOutputDerivativeOrder", "0"),
        ]
        .map(|(k, v)| (k.to_string(), v.to_string()))
    );
    assert_eq!(
        iface.enum_items,
        [("Round", 1), ("Square", 2)].map(|(name, value)| EnumItem {
            type_name: "Shape".into(),
            name: name.into(),
            value
        })
    );
    let time = Variable {
        in_fmi2: false,
        ..variable(
            INDEPENDENT.0,
            INDEPENDENT.1,
            "Real",
            "independent",
            "continuous",
        )
    };
    assert_eq!(
        iface.variables,
        [
            Variable {
                start: Some("0.5".into()),
                ..variable("u", 5, "Real", "input", "continuous")
            },
            Variable {
                start: Some("2".into()),
                declared_type: Some("Shape".into()),
                ..variable("shape", 7, "Enumeration", "parameter", "fixed")
            },
            // Variability defaults to continuous.
            variable("y", 9, "Real", "output", "continuous"),
            time,
        ]
    );
    // Indices become value references; kinds default to dependent.
    assert_eq!(
        iface.output_dependencies,
        [Dependencies {
            unknown: 9,
            on: vec![5],
            kinds: vec!["dependent".into()]
        }]
    );
    assert_eq!(
        iface.initial_dependencies,
        [Dependencies {
            unknown: 9,
            on: vec![5, 7],
            kinds: vec!["dependent".into(), "dependent".into()]
        }]
    );
}

#[test]
fn a_document_that_declares_the_independent_variable_is_refused() {
    for declared in [
        r#"name="time" valueReference="11""#,
        r#"name="z" valueReference="0""#,
    ] {
        let xml = SMALL.replace(r#"name="y" valueReference="9""#, declared);
        let e = parse(&xml).expect_err("refused");
        assert!(
            e.contains("the FMI 2.0 document must not declare it"),
            "{e}"
        );
    }
}

#[test]
fn broken_documents_are_refused_with_what_is_wrong() {
    let refused = |xml: &str, message: &str| {
        let e = parse(xml).expect_err("refused");
        assert!(e.contains(message), "{e}");
    };
    refused("<fmiModelDescription", "not valid XML");
    refused(
        &SMALL.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#),
        "fmiVersion must be \"2.0\"",
    );
    refused(
        &SMALL.replace(r#"valueReference="7""#, r#"valueReference="x""#),
        "shape: valueReference",
    );
    refused(
        &SMALL.replace(r#"index="3""#, r#"index="4""#),
        "ModelStructure index 4 is no variable",
    );
    refused(
        &SMALL.replace(
            r#"dependencies="1 2""#,
            r#"dependencies="1 2" dependenciesKind="fixed""#,
        ),
        "Unknown index 3: 2 dependencies but 1 kinds",
    );
}

#[test]
fn the_guid_follows_the_content_and_ignores_layout_comments_and_itself() {
    let guid = ja_interface::expected_guid(SMALL).expect("hashes");
    // A name-based UUID of version 5 and the RFC 4122 variant, in braces.
    let bytes = guid.as_bytes();
    assert_eq!(guid.len(), 38, "{guid}");
    assert_eq!((bytes[0], bytes[37]), (b'{', b'}'));
    assert_eq!(bytes[15], b'5', "{guid}");
    assert!(matches!(bytes[20], b'8' | b'9' | b'a' | b'b'), "{guid}");
    let same = |xml: &str| assert_eq!(ja_interface::expected_guid(xml).as_ref(), Ok(&guid));
    same(&SMALL.replace("{00000000-0000-5000-8000-000000000000}", "{another}"));
    same(&SMALL.replace("<!-- index 1 -->", "<!-- the input -->"));
    same(
        &SMALL
            .replace("\n      <Real/>\n", "<Real/>")
            .replace("  ", " "),
    );
    same(&SMALL.replace(
        r#"modelName="Small""#,
        r#"generationDateAndTime="2024-01-01T00:00:00Z" modelName="Small""#,
    ));
    let other = |xml: &str| assert_ne!(ja_interface::expected_guid(xml).as_ref(), Ok(&guid));
    other(&SMALL.replace(r#"start="0.5""#, r#"start="0.25""#));
    other(&SMALL.replace(r#"dependencies="1 2""#, r#"dependencies="1""#));
    other(&SMALL.replace(
        r#"canGetAndSetFMUstate="true""#,
        r#"canGetAndSetFMUstate="false""#,
    ));
}

#[test]
fn the_fmi3_translation_is_the_same_interface_in_fmi3_terms() {
    let expected = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the FMI 2.0 model description. Do not edit. -->
<fmiModelDescription fmiVersion="3.0" modelName="Small" instantiationToken="{00000000-0000-5000-8000-000000000000}">
  <CoSimulation modelIdentifier="Small" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" maxOutputDerivativeOrder="0" providesPerElementDependencies="true" hasEventMode="true" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>
  <TypeDefinitions>
    <EnumerationType name="Shape">
      <Item name="Round" value="1"/>
      <Item name="Square" value="2"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll"/>
  </LogCategories>
  <ModelVariables>
    <Float64 name="u" valueReference="5" causality="input" variability="continuous" start="0.5"/>
    <Enumeration name="shape" valueReference="7" causality="parameter" variability="fixed" declaredType="Shape" start="2"/>
    <Float64 name="y" valueReference="9" causality="output" initial="calculated"/>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="9" dependencies="5" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="9" dependencies="5 7"/>
  </ModelStructure>
</fmiModelDescription>
"#;
    assert_eq!(fmi3_xml::translate(SMALL).as_deref(), Ok(expected));
}
