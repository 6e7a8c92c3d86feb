//! `terminalsAndIcons/terminalsAndIcons.xml` of the FMI 3.0 archive (FMI 3.0
//! section 2.4.9): the ports a system tool wires, grouped as the two
//! operators of the FMU. Each member must be a variable of the model
//! description, so a renamed or removed variable fails the packaging instead
//! of shipping a terminal that points nowhere.
//!
//! The document has no `GraphicalRepresentation`: it only places terminal
//! graphics on the icon, which this FMU has none of (the icon itself is
//! `terminalsAndIcons/icon.png` and `icon.svg`), and fmu-manipulation-toolbox
//! reads the terminals only from the document's first element.

use ja_interface as interface;

/// A terminal: its name, its kind, what it is, and its members (the
/// variables, by name; each a signal, named in the terminal as in the model).
pub struct Terminal {
    pub name: &'static str,
    pub kind: &'static str,
    pub description: &'static str,
    pub members: &'static [&'static str],
}

/// The terminals of the FMU, one per operator. The flux-driven operator
/// (B -> H_of_B) will be a terminal of its own here, next to the actuator's
/// H -> M, once its variables are in the model description.
pub const TERMINALS: [Terminal; 2] = [
    Terminal {
        name: "compensator",
        kind: "org.jilesatherton.compensator",
        description: "Inverse compensator N^-1: desired magnetization u_d (A/m) in, field command v (A/m) out",
        members: &["u_d", "v"],
    },
    Terminal {
        name: "actuator",
        kind: "org.jilesatherton.actuator",
        description: "Hysteretic actuator N: applied field H (A/m) in, magnetization M (A/m) out",
        members: &["H", "M"],
    },
];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The document for the FMI 2.0 source of the interface `xml`.
pub fn document(xml: &str) -> Result<String, String> {
    let iface = interface::parse(xml)?;
    let mut out = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <!-- Generated from the model description by the packager. Do not edit. -->\n\
         <fmiTerminalsAndIcons fmiVersion=\"3.0\">\n  <Terminals>\n",
    );
    for t in &TERMINALS {
        out.push_str(&format!(
            "    <Terminal name=\"{}\" matchingRule=\"bus\" terminalKind=\"{}\" description=\"{}\">\n",
            escape(t.name),
            escape(t.kind),
            escape(t.description)
        ));
        for m in t.members {
            if !iface.variables.iter().any(|v| v.name == *m) {
                return Err(format!(
                    "terminal {}: the model description has no variable {m}",
                    t.name
                ));
            }
            out.push_str(&format!(
                "      <TerminalMemberVariable variableName=\"{m}\" memberName=\"{m}\" variableKind=\"signal\"/>\n"
            ));
        }
        out.push_str("    </Terminal>\n");
    }
    out.push_str("  </Terminals>\n</fmiTerminalsAndIcons>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = include_str!("../../modelDescription/modelDescription.xml");

    #[test]
    fn the_terminals_name_the_operators_ports() {
        let doc = document(XML).expect("terminals");
        for m in ["u_d", "v", "H", "M"] {
            assert!(doc.contains(&format!("variableName=\"{m}\"")), "{m}");
        }
        assert_eq!(doc.matches("<Terminal ").count(), 2);
    }

    #[test]
    fn a_member_that_is_no_variable_is_refused() {
        let xml = XML.replace("name=\"M\"", "name=\"M_renamed\"");
        let err = document(&xml).expect_err("refused");
        assert!(err.contains("no variable M"), "{err}");
    }
}
