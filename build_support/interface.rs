//! The FMU's interface as read from `modelDescription.xml`, its fingerprint,
//! and ([`fmi3_xml`]) its translation into the FMI 3.0 model description.
//!
//! Used by the FMU crate's `build.rs` (a build-dependency), which generates the
//! Rust constants from it, and by the packager, which rewrites start values and
//! must then compute the new GUID the same way, and writes the FMI 3.0
//! document.

pub mod fmi3_xml;

use std::fmt::Write as _;

/// One `ScalarVariable`, with what the code needs of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    /// `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    pub base_type: String,
    pub causality: String,
    pub variability: String,
    /// The `start` attribute as written, if any.
    pub start: Option<String>,
    pub declared_type: Option<String>,
    /// Declared in the FMI 2.0 document (all but [`INDEPENDENT`]).
    pub in_fmi2: bool,
}

/// The independent variable (name, value reference). FMI 3.0 requires one;
/// FMI 2.0 leaves it out, and FMIL (the XML reader of libcosim and others)
/// rejects one declared the way FMI 2.0 prescribes, without a start value.
/// So it is not in the FMI 2.0 document: the FMI 3.0 translation declares it,
/// and the binary knows it from here.
pub const INDEPENDENT: (&str, u32) = ("time", 0);

/// An `Item` of an enumeration type.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumItem {
    pub type_name: String,
    pub name: String,
    pub value: i32,
}

/// What `build.rs` generates code from.
#[derive(Debug, Clone)]
pub struct Interface {
    pub guid: String,
    pub model_identifier: String,
    pub variables: Vec<Variable>,
    pub enum_items: Vec<EnumItem>,
    pub log_categories: Vec<String>,
    /// The attributes of `CoSimulation` (capability flags), as written.
    pub capabilities: Vec<(String, String)>,
    /// `ModelStructure/Outputs`: each output's value reference with those of
    /// the variables it depends on and the kinds of dependency.
    pub output_dependencies: Vec<Dependencies>,
    /// `ModelStructure/InitialUnknowns`, likewise.
    pub initial_dependencies: Vec<Dependencies>,
}

/// The dependencies of one unknown, by value reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Dependencies {
    pub unknown: u32,
    pub on: Vec<u32>,
    /// `dependent`, `constant`, `fixed`, `tunable`, `discrete`, one per entry of `on`.
    pub kinds: Vec<String>,
}

const BASE_TYPES: [&str; 5] = ["Real", "Integer", "Boolean", "String", "Enumeration"];

/// Reads the parts of the model description the code depends on.
pub fn parse(xml: &str) -> Result<Interface, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("not valid XML: {e}"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "fmiModelDescription" {
        return Err("the root element is not fmiModelDescription".into());
    }
    if root.attribute("fmiVersion") != Some("2.0") {
        return Err("fmiVersion must be \"2.0\"".into());
    }
    let guid = root
        .attribute("guid")
        .ok_or("fmiModelDescription has no guid")?
        .to_string();
    let cs = child(root, "CoSimulation").ok_or("no CoSimulation element")?;
    let model_identifier = cs
        .attribute("modelIdentifier")
        .ok_or("CoSimulation has no modelIdentifier")?
        .to_string();
    let capabilities = cs
        .attributes()
        .filter(|a| a.name() != "modelIdentifier")
        .map(|a| (a.name().to_string(), a.value().to_string()))
        .collect();

    let mut variables = Vec::new();
    let vars = child(root, "ModelVariables").ok_or("no ModelVariables element")?;
    for sv in vars.children().filter(|n| n.has_tag_name("ScalarVariable")) {
        let name = sv.attribute("name").ok_or("ScalarVariable without name")?;
        let vr: u32 = sv
            .attribute("valueReference")
            .ok_or_else(|| format!("{name}: no valueReference"))?
            .parse()
            .map_err(|e| format!("{name}: valueReference: {e}"))?;
        let ty = sv
            .children()
            .find(|n| n.is_element() && BASE_TYPES.contains(&n.tag_name().name()))
            .ok_or_else(|| format!("{name}: no type element"))?;
        variables.push(Variable {
            name: name.to_string(),
            value_reference: vr,
            base_type: ty.tag_name().name().to_string(),
            causality: sv.attribute("causality").unwrap_or("local").to_string(),
            variability: sv
                .attribute("variability")
                .unwrap_or("continuous")
                .to_string(),
            start: ty.attribute("start").map(str::to_string),
            declared_type: ty.attribute("declaredType").map(str::to_string),
            in_fmi2: true,
        });
    }

    let mut enum_items = Vec::new();
    if let Some(types) = child(root, "TypeDefinitions") {
        for st in types.children().filter(|n| n.has_tag_name("SimpleType")) {
            let type_name = st.attribute("name").ok_or("SimpleType without name")?;
            if let Some(en) = child(st, "Enumeration") {
                for item in en.children().filter(|n| n.has_tag_name("Item")) {
                    let name = item.attribute("name").ok_or("Item without name")?;
                    let value = item
                        .attribute("value")
                        .ok_or_else(|| format!("{type_name}.{name}: no value"))?
                        .parse()
                        .map_err(|e| format!("{type_name}.{name}: value: {e}"))?;
                    enum_items.push(EnumItem {
                        type_name: type_name.to_string(),
                        name: name.to_string(),
                        value,
                    });
                }
            }
        }
    }

    let log_categories = child(root, "LogCategories")
        .map(|lc| {
            lc.children()
                .filter(|n| n.has_tag_name("Category"))
                .filter_map(|n| n.attribute("name").map(str::to_string))
                .collect()
        })
        .unwrap_or_default();

    let structure = |list: &str| -> Result<Vec<Dependencies>, String> {
        match child(root, "ModelStructure").and_then(|m| child(m, list)) {
            Some(unknowns) => unknowns
                .children()
                .filter(|n| n.has_tag_name("Unknown"))
                .map(|u| dependencies(u, &variables))
                .collect(),
            None => Ok(Vec::new()),
        }
    };
    let output_dependencies = structure("Outputs")?;
    let initial_dependencies = structure("InitialUnknowns")?;

    let (time, time_vr) = INDEPENDENT;
    if let Some(v) = variables
        .iter()
        .find(|v| v.causality == "independent" || v.value_reference == time_vr || v.name == time)
    {
        return Err(format!(
            "{}: the independent variable {time} (value reference {time_vr}) is added by the \
             translation to FMI 3.0; the FMI 2.0 document must not declare it or use its name \
             or value reference",
            v.name
        ));
    }
    variables.push(Variable {
        name: time.to_string(),
        value_reference: time_vr,
        base_type: "Real".to_string(),
        causality: "independent".to_string(),
        variability: "continuous".to_string(),
        start: None,
        declared_type: None,
        in_fmi2: false,
    });

    Ok(Interface {
        guid,
        model_identifier,
        variables,
        enum_items,
        log_categories,
        capabilities,
        output_dependencies,
        initial_dependencies,
    })
}

/// The value reference of the variable with 1-based `index` in document order.
fn vr_of_index(index: &str, variables: &[Variable]) -> Result<u32, String> {
    let i: usize = index
        .parse()
        .map_err(|e| format!("ModelStructure index {index}: {e}"))?;
    i.checked_sub(1)
        .and_then(|i| variables.get(i))
        .map(|v| v.value_reference)
        .ok_or_else(|| format!("ModelStructure index {index} is no variable"))
}

fn dependencies(unknown: roxmltree::Node, variables: &[Variable]) -> Result<Dependencies, String> {
    let index = unknown.attribute("index").ok_or("Unknown without index")?;
    let on = unknown
        .attribute("dependencies")
        .unwrap_or("")
        .split_whitespace()
        .map(|i| vr_of_index(i, variables))
        .collect::<Result<Vec<_>, _>>()?;
    let kinds: Vec<String> = match unknown.attribute("dependenciesKind") {
        Some(k) => k.split_whitespace().map(str::to_string).collect(),
        None => vec!["dependent".to_string(); on.len()],
    };
    if kinds.len() != on.len() {
        return Err(format!(
            "Unknown index {index}: {} dependencies but {} kinds",
            on.len(),
            kinds.len()
        ));
    }
    Ok(Dependencies {
        unknown: vr_of_index(index, variables)?,
        on,
        kinds,
    })
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(name))
}

/// The GUID the model description must carry: a name-based (version 5 style)
/// UUID of a canonical form of the whole document without its `guid` and
/// `generationDateAndTime` attributes. Canonical (elements, sorted attributes,
/// trimmed text; no comments or layout) so that reformatting the file does not
/// change it, while any change of a variable, a start value or a capability does.
pub fn expected_guid(xml: &str) -> Result<String, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("not valid XML: {e}"))?;
    let mut canon = String::new();
    canonicalize(doc.root_element(), true, &mut canon);
    let digest = sha1_smol::Sha1::from(canon.as_bytes()).digest().bytes();
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x50;
    b[8] = (b[8] & 0x3f) | 0x80;
    let hex: String = b.iter().fold(String::new(), |mut s, x| {
        let _ = write!(s, "{x:02x}");
        s
    });
    Ok(format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    ))
}

fn canonicalize(node: roxmltree::Node, is_root: bool, out: &mut String) {
    out.push('<');
    out.push_str(node.tag_name().name());
    let mut attrs: Vec<(&str, &str)> = node
        .attributes()
        .filter(|a| !(is_root && matches!(a.name(), "guid" | "generationDateAndTime")))
        .map(|a| (a.name(), a.value()))
        .collect();
    attrs.sort();
    for (k, v) in attrs {
        // Debug formatting escapes quotes, so the form is unambiguous.
        let _ = write!(out, " {k}={v:?}");
    }
    out.push('>');
    for c in node.children() {
        if c.is_element() {
            canonicalize(c, false, out);
        } else if c.is_text() {
            let t = c.text().unwrap_or("").trim();
            if !t.is_empty() {
                let _ = write!(out, "{t:?}");
            }
        }
    }
    out.push_str("</");
    out.push_str(node.tag_name().name());
    out.push('>');
}
