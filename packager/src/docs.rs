//! `documentation/index.html`: a hand-written template with the variable table
//! and the GUID filled in from the model description, so the documentation
//! lists exactly the packaged interface and start values.

use crate::archive::{Platform, Version};
use ja_interface as interface;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `xml` is the FMI 2.0 source of the interface whatever the archive's
/// `version`; `figures`: file names under `documentation/figures/`, shown in
/// order; `platforms`: those of `binaries/` in the archive.
pub fn render(
    xml: &str,
    version: Version,
    template: &str,
    figures: &[&str],
    platforms: &[&Platform],
) -> Result<String, String> {
    let iface = interface::parse(xml)?;
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("model description: {e}"))?;
    let mut rows = String::new();
    for v in &iface.variables {
        let sv = doc.descendants().find(|n| {
            n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(v.name.as_str())
        });
        let description = match sv.and_then(|n| n.attribute("description")) {
            Some(d) => d,
            None if !v.in_fmi2 => "Simulation time (declared in FMI 3.0 only)",
            None => "",
        };
        let ty = v
            .declared_type
            .clone()
            .unwrap_or_else(|| v.base_type.clone());
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            v.value_reference,
            escape(&ty),
            escape(&v.causality),
            escape(&v.variability),
            escape(v.start.as_deref().unwrap_or("(calculated)")),
            escape(description)
        ));
    }
    let figures: String = figures
        .iter()
        .map(|name| {
            let name = escape(name);
            format!("<figure><img src=\"figures/{name}\" alt=\"{name}\" style=\"max-width:100%\"></figure>\n")
        })
        .collect();
    let platforms: String = platforms
        .iter()
        .map(|p| {
            format!(
                "<tr><td><code>binaries/{}</code></td><td>{}</td></tr>\n",
                p.folder(version),
                escape(p.requires)
            )
        })
        .collect();
    let (fmi_version, token) = match version {
        Version::Fmi2 => ("2.0", "GUID"),
        Version::Fmi3 => ("3.0", "instantiationToken"),
    };
    let out = template
        .replace("{{VARIABLES}}", &rows)
        .replace("{{FIGURES}}", &figures)
        .replace("{{PLATFORMS}}", &platforms)
        .replace("{{FMI_VERSION}}", fmi_version)
        .replace("{{TOKEN}}", token)
        .replace("{{GUID}}", &escape(&iface.guid))
        .replace("{{MODEL_IDENTIFIER}}", &escape(&iface.model_identifier));
    if out.contains("{{") {
        return Err("the documentation template has an unknown {{placeholder}}".into());
    }
    Ok(out)
}
