//! The FMI 3.0 model description, derived from the FMI 2.0 one: the single
//! source of the interface stays `modelDescription/modelDescription.xml`, and
//! the FMI 3.0 document is its translation, so that value references, start
//! values, ranges, units and the token cannot disagree between the two (or
//! with the binary, which build.rs generates from the same source).
//!
//! The packager writes it into the FMI 3.0 archive.
//! The translation follows FMI 3.0 sections 2.4 and 4.4: the GUID becomes the
//! instantiationToken; `ScalarVariable`s become typed elements (`Real` is
//! `Float64`, `Integer` `Int32`); type definitions become `Float64Type` and
//! `EnumerationType`; `ModelStructure` lists by value reference instead of
//! index; the co-simulation capabilities are renamed, and those FMI 3.0 adds
//! are stated for what this FMU does (Event Mode, so that a host can evaluate
//! the direct feedthrough at a communication point; no intermediate update).

use std::fmt::Write as _;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn attrs(out: &mut String, pairs: &[(&str, &str)]) {
    for (k, v) in pairs {
        let _ = write!(out, " {k}=\"{}\"", escape(v));
    }
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(name))
}

fn elements<'a, 'i>(
    node: roxmltree::Node<'a, 'i>,
    name: &'a str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> + 'a {
    node.children().filter(move |n| n.has_tag_name(name))
}

/// FMI 3.0's name of an FMI 2.0 co-simulation capability, or `None` for those
/// FMI 3.0 dropped.
fn capability(name: &str) -> Option<&str> {
    Some(match name {
        "canGetAndSetFMUstate" => "canGetAndSetFMUState",
        "canSerializeFMUstate" => "canSerializeFMUState",
        "providesDirectionalDerivative" => "providesDirectionalDerivatives",
        "canInterpolateInputs" | "canRunAsynchronuously" | "canNotUseMemoryManagementFunctions" => {
            return None
        }
        other => other,
    })
}

/// FMI 3.0's element of an FMI 2.0 variable type.
fn variable_type(fmi2: &str) -> Result<&'static str, String> {
    Ok(match fmi2 {
        "Real" => "Float64",
        "Integer" => "Int32",
        "Boolean" => "Boolean",
        "String" => "String",
        "Enumeration" => "Enumeration",
        other => return Err(format!("no FMI 3.0 type for {other}")),
    })
}

/// The FMI 3.0 model description of the FMI 2.0 document `xml`.
pub fn translate(xml: &str) -> Result<String, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("not valid XML: {e}"))?;
    let root = doc.root_element();
    if root.attribute("fmiVersion") != Some("2.0") {
        return Err("the source must be an FMI 2.0 model description".into());
    }
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str("<!-- Generated from the FMI 2.0 model description. Do not edit. -->\n");
    out.push_str("<fmiModelDescription");
    attrs(&mut out, &[("fmiVersion", "3.0")]);
    for a in root.attributes() {
        match a.name() {
            "fmiVersion" | "numberOfEventIndicators" => {}
            "guid" => attrs(&mut out, &[("instantiationToken", a.value())]),
            name => attrs(&mut out, &[(name, a.value())]),
        }
    }
    out.push_str(">\n");

    let cs = child(root, "CoSimulation").ok_or("no CoSimulation element")?;
    out.push_str("  <CoSimulation");
    for a in cs.attributes() {
        if let Some(name) = capability(a.name()) {
            attrs(&mut out, &[(name, a.value())]);
        }
        if a.name() == "providesDirectionalDerivative" {
            // The core computes the adjoint from the same partial derivatives.
            attrs(&mut out, &[("providesAdjointDerivatives", a.value())]);
        }
    }
    attrs(
        &mut out,
        &[
            ("providesPerElementDependencies", "true"),
            ("hasEventMode", "true"),
            ("providesIntermediateUpdate", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
        ],
    );
    out.push_str("/>\n");

    if let Some(units) = child(root, "UnitDefinitions") {
        out.push_str("  <UnitDefinitions>\n");
        for u in elements(units, "Unit") {
            out.push_str("    <Unit");
            attrs(&mut out, &[("name", u.attribute("name").unwrap_or(""))]);
            match child(u, "BaseUnit") {
                Some(b) => {
                    out.push_str(">\n      <BaseUnit");
                    let pairs: Vec<(&str, &str)> =
                        b.attributes().map(|a| (a.name(), a.value())).collect();
                    attrs(&mut out, &pairs);
                    out.push_str("/>\n    </Unit>\n");
                }
                None => out.push_str("/>\n"),
            }
        }
        out.push_str("  </UnitDefinitions>\n");
    }

    if let Some(types) = child(root, "TypeDefinitions") {
        out.push_str("  <TypeDefinitions>\n");
        for t in elements(types, "SimpleType") {
            let name = t.attribute("name").ok_or("SimpleType without name")?;
            let description = t.attribute("description");
            if let Some(real) = child(t, "Real") {
                out.push_str("    <Float64Type");
                attrs(&mut out, &[("name", name)]);
                if let Some(d) = description {
                    attrs(&mut out, &[("description", d)]);
                }
                let pairs: Vec<(&str, &str)> =
                    real.attributes().map(|a| (a.name(), a.value())).collect();
                attrs(&mut out, &pairs);
                out.push_str("/>\n");
            } else if let Some(en) = child(t, "Enumeration") {
                out.push_str("    <EnumerationType");
                attrs(&mut out, &[("name", name)]);
                if let Some(d) = description {
                    attrs(&mut out, &[("description", d)]);
                }
                out.push_str(">\n");
                for item in elements(en, "Item") {
                    out.push_str("      <Item");
                    let pairs: Vec<(&str, &str)> =
                        item.attributes().map(|a| (a.name(), a.value())).collect();
                    attrs(&mut out, &pairs);
                    out.push_str("/>\n");
                }
                out.push_str("    </EnumerationType>\n");
            } else {
                return Err(format!(
                    "SimpleType {name}: only Real and Enumeration are translated"
                ));
            }
        }
        out.push_str("  </TypeDefinitions>\n");
    }

    if let Some(cats) = child(root, "LogCategories") {
        out.push_str("  <LogCategories>\n");
        for c in elements(cats, "Category") {
            out.push_str("    <Category");
            let pairs: Vec<(&str, &str)> = c.attributes().map(|a| (a.name(), a.value())).collect();
            attrs(&mut out, &pairs);
            out.push_str("/>\n");
        }
        out.push_str("  </LogCategories>\n");
    }

    if let Some(de) = child(root, "DefaultExperiment") {
        out.push_str("  <DefaultExperiment");
        let pairs: Vec<(&str, &str)> = de.attributes().map(|a| (a.name(), a.value())).collect();
        attrs(&mut out, &pairs);
        out.push_str("/>\n");
    }

    let vars = child(root, "ModelVariables").ok_or("no ModelVariables element")?;
    let mut vr_of_index = Vec::new();
    out.push_str("  <ModelVariables>\n");
    for sv in elements(vars, "ScalarVariable") {
        let name = sv.attribute("name").ok_or("ScalarVariable without name")?;
        let vr = sv
            .attribute("valueReference")
            .ok_or_else(|| format!("{name}: no valueReference"))?;
        vr_of_index.push(vr.to_string());
        let ty = sv
            .children()
            .find(|n| n.is_element())
            .ok_or_else(|| format!("{name}: no type element"))?;
        let _ = write!(out, "    <{}", variable_type(ty.tag_name().name())?);
        for key in [
            "name",
            "valueReference",
            "description",
            "causality",
            "variability",
            "initial",
        ] {
            if let Some(v) = sv.attribute(key) {
                attrs(&mut out, &[(key, v)]);
            }
        }
        let pairs: Vec<(&str, &str)> = ty.attributes().map(|a| (a.name(), a.value())).collect();
        attrs(&mut out, &pairs);
        out.push_str("/>\n");
    }
    // The independent variable FMI 3.0 requires (see `crate::INDEPENDENT`).
    let (time, time_vr) = crate::INDEPENDENT;
    out.push_str("    <Float64");
    attrs(
        &mut out,
        &[
            ("name", time),
            ("valueReference", &time_vr.to_string()),
            ("description", "Simulation time"),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("unit", "s"),
        ],
    );
    out.push_str("/>\n");
    out.push_str("  </ModelVariables>\n");

    out.push_str("  <ModelStructure>\n");
    if let Some(structure) = child(root, "ModelStructure") {
        for (list, element) in [("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")] {
            let Some(unknowns) = child(structure, list) else {
                continue;
            };
            for u in elements(unknowns, "Unknown") {
                let to_vr = |index: &str| -> Result<String, String> {
                    index
                        .parse::<usize>()
                        .ok()
                        .and_then(|i| i.checked_sub(1))
                        .and_then(|i| vr_of_index.get(i).cloned())
                        .ok_or_else(|| format!("ModelStructure index {index} is no variable"))
                };
                let index = u.attribute("index").ok_or("Unknown without index")?;
                let _ = write!(out, "    <{element}");
                attrs(&mut out, &[("valueReference", &to_vr(index)?)]);
                if let Some(deps) = u.attribute("dependencies") {
                    let vrs = deps
                        .split_whitespace()
                        .map(to_vr)
                        .collect::<Result<Vec<_>, _>>()?;
                    attrs(&mut out, &[("dependencies", &vrs.join(" "))]);
                }
                if let Some(kinds) = u.attribute("dependenciesKind") {
                    attrs(&mut out, &[("dependenciesKind", kinds)]);
                }
                out.push_str("/>\n");
            }
        }
    }
    out.push_str("  </ModelStructure>\n");
    out.push_str("</fmiModelDescription>\n");
    Ok(out)
}
