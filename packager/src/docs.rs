//! `documentation/index.html`: a hand-written template with the variable table
//! and the GUID filled in from the model description, so the documentation
//! lists exactly the packaged interface and start values.

use crate::archive::PLATFORMS;
use crate::interface;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `figures`: file names under `documentation/figures/`, shown in order;
/// `platforms`: the folders of `binaries/` in the archive.
pub fn render(
    xml: &str,
    template: &str,
    figures: &[&str],
    platforms: &[&str],
) -> Result<String, String> {
    let iface = interface::parse(xml)?;
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("model description: {e}"))?;
    let mut rows = String::new();
    for v in &iface.variables {
        let sv = doc.descendants().find(|n| {
            n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(v.name.as_str())
        });
        let description = sv.and_then(|n| n.attribute("description")).unwrap_or("");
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
    let platforms: String = PLATFORMS
        .iter()
        .filter(|p| platforms.contains(&p.folder))
        .map(|p| {
            format!(
                "<tr><td><code>binaries/{}</code></td><td>{}</td></tr>\n",
                p.folder,
                escape(p.requires)
            )
        })
        .collect();
    let out = template
        .replace("{{VARIABLES}}", &rows)
        .replace("{{FIGURES}}", &figures)
        .replace("{{PLATFORMS}}", &platforms)
        .replace("{{GUID}}", &escape(&iface.guid))
        .replace("{{MODEL_IDENTIFIER}}", &escape(&iface.model_identifier));
    if out.contains("{{") {
        return Err("the documentation template has an unknown {{placeholder}}".into());
    }
    Ok(out)
}
