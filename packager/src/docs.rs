//! `documentation/index.html`: a hand-written template with the tables filled
//! in from what the archive carries, so the documentation lists exactly the
//! packaged interface (every variable of the model description with its unit,
//! range, start value and meaning), platforms, licences, reference results,
//! terminals and figures.

use crate::archive::{Platform, Version};
use ja_interface as interface;
use roxmltree::Node;

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A component of `documentation/licenses/components.tsv`.
pub struct Licence {
    pub platform: String,
    pub name: String,
    pub version: String,
    pub licence: String,
    pub file: String,
}

/// The rows of components.tsv (header first).
pub fn parse_licences(tsv: &str) -> Result<Vec<Licence>, String> {
    let mut out = Vec::new();
    for (i, line) in tsv.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let [platform, _kind, name, version, licence, file] = f[..] else {
            return Err(format!("components.tsv line {}: expected 6 fields", i + 1));
        };
        out.push(Licence {
            platform: platform.into(),
            name: name.into(),
            version: version.into(),
            licence: licence.into(),
            file: file.into(),
        });
    }
    Ok(out)
}

/// A run of the reference results: its folder and what it is (the first line
/// of its ReadMe.txt), and its files.
pub struct Run {
    pub name: String,
    pub what: String,
    pub files: Vec<String>,
}

/// What the documentation shows besides the model description.
pub struct Contents<'a> {
    /// File names under `documentation/figures/`, shown in order.
    pub figures: &'a [&'a str],
    /// Those of `binaries/` in the archive.
    pub platforms: &'a [&'a Platform],
    pub licences: &'a [Licence],
    pub runs: &'a [Run],
    /// The FMI 3.0 terminals (empty for FMI 2.0).
    pub terminals: &'a [crate::terminals::Terminal],
}

/// The unit, min and max of a variable: its own attributes, else those of
/// its declared type.
fn unit_and_range(doc: &roxmltree::Document, var: Node) -> (String, String, String) {
    let element = var.children().find(|n| n.is_element());
    let declared = element
        .and_then(|e| e.attribute("declaredType"))
        .and_then(|t| {
            doc.descendants()
                .find(|n| n.has_tag_name("SimpleType") && n.attribute("name") == Some(t))
        })
        .and_then(|t| t.children().find(|n| n.is_element()));
    let get = |a: &str| {
        element
            .and_then(|e| e.attribute(a))
            .or_else(|| declared.and_then(|d| d.attribute(a)))
            .unwrap_or("")
            .to_string()
    };
    (get("unit"), get("min"), get("max"))
}

fn variables(xml: &str) -> Result<String, String> {
    let iface = interface::parse(xml)?;
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("model description: {e}"))?;
    let mut rows = String::new();
    for v in &iface.variables {
        let sv = doc.descendants().find(|n| {
            n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(v.name.as_str())
        });
        let description = match sv.and_then(|n| n.attribute("description")) {
            Some(d) => d.to_string(),
            None if !v.in_fmi2 => "Simulation time (declared in FMI 3.0 only)".to_string(),
            None => String::new(),
        };
        let (unit, min, max) = match sv {
            Some(n) => unit_and_range(&doc, n),
            None if !v.in_fmi2 => ("s".into(), String::new(), String::new()),
            None => Default::default(),
        };
        let range = match (min.as_str(), max.as_str()) {
            ("", "") => String::new(),
            (lo, "") => format!("&ge; {}", escape(lo)),
            ("", hi) => format!("&le; {}", escape(hi)),
            (lo, hi) => format!("{} &ndash; {}", escape(lo), escape(hi)),
        };
        let items: Vec<String> = iface
            .enum_items
            .iter()
            .filter(|i| Some(&i.type_name) == v.declared_type.as_ref())
            .map(|i| format!("{} = {}", i.value, escape(&i.name)))
            .collect();
        let ty = v
            .declared_type
            .clone()
            .unwrap_or_else(|| v.base_type.clone());
        let ty = if items.is_empty() {
            escape(&ty)
        } else {
            format!("{} ({})", escape(&ty), items.join(", "))
        };
        rows.push_str(&format!(
            "<tr id=\"var-{}\"><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            escape(&v.name),
            v.value_reference,
            ty,
            escape(&v.causality),
            escape(&v.variability),
            escape(&unit),
            range,
            escape(v.start.as_deref().unwrap_or("(calculated)")),
            escape(&description)
        ));
    }
    Ok(rows)
}

fn licences(list: &[Licence], platforms: &[&Platform], version: Version) -> String {
    let mut out = String::from(
        "<table>\n<tr><th>component</th><th>version</th><th>licence</th><th>in the libraries of</th></tr>\n",
    );
    let mut seen: Vec<(&str, &str)> = Vec::new();
    for l in list {
        if seen.contains(&(l.name.as_str(), l.version.as_str())) {
            continue;
        }
        seen.push((&l.name, &l.version));
        let on: Vec<&str> = platforms
            .iter()
            .filter(|p| {
                list.iter()
                    .any(|m| m.name == l.name && m.version == l.version && m.platform == p.fmi2)
            })
            .map(|p| p.folder(version))
            .collect();
        out.push_str(&format!(
            "<tr><td><a href=\"licenses/{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&l.file),
            escape(&l.name),
            escape(&l.version),
            escape(&l.licence),
            on.join(", ")
        ));
    }
    out.push_str("</table>\n");
    out
}

fn runs(runs: &[Run]) -> String {
    let mut out =
        String::from("<table>\n<tr><th>run</th><th>what it checks</th><th>files</th></tr>\n");
    for r in runs {
        let files: Vec<String> = r
            .files
            .iter()
            .map(|f| {
                format!(
                    "<a href=\"reference-results/{}/{}\"><code>{}</code></a>",
                    escape(&r.name),
                    escape(f),
                    escape(f)
                )
            })
            .collect();
        out.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>\n",
            escape(&r.name),
            escape(&r.what),
            files.join("<br>")
        ));
    }
    out.push_str("</table>\n");
    out
}

fn terminals(list: &[crate::terminals::Terminal]) -> String {
    if list.is_empty() {
        return "<p>FMI 2.0 has no terminals; the FMI 3.0 archive declares them in \
                <code>terminalsAndIcons/terminalsAndIcons.xml</code>: the compensator \
                (<code>u_d</code>, <code>v</code>) and the actuator (<code>H</code>, \
                <code>M</code>).</p>\n"
            .into();
    }
    let mut out = String::from(
        "<p>Declared in <code>terminalsAndIcons/terminalsAndIcons.xml</code> (matching rule \
         <code>bus</code>: members are connected by name), so that system tools show the ports \
         in these groups:</p>\n<table>\n<tr><th>terminal</th><th>members</th><th>what it is</th></tr>\n",
    );
    for t in list {
        let members: Vec<String> = t
            .members
            .iter()
            .map(|m| format!("<a href=\"#var-{m}\"><code>{m}</code></a>"))
            .collect();
        out.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>\n",
            escape(t.name),
            members.join(", "),
            escape(t.description)
        ));
    }
    out.push_str("</table>\n");
    out
}

/// `xml` is the FMI 2.0 source of the interface whatever the archive's
/// `version`.
pub fn render(
    xml: &str,
    version: Version,
    template: &str,
    contents: &Contents,
) -> Result<String, String> {
    let iface = interface::parse(xml)?;
    let figures: String = contents
        .figures
        .iter()
        .map(|name| {
            let name = escape(name);
            format!("<figure><img src=\"figures/{name}\" alt=\"{name}\" style=\"max-width:100%\"></figure>\n")
        })
        .collect();
    let platforms: String = contents
        .platforms
        .iter()
        .map(|p| {
            format!(
                "<tr><td><code>binaries/{}</code></td><td>{}</td></tr>\n",
                p.folder(version),
                escape(p.requires)
            )
        })
        .collect();
    let (fmi_version, token, other, icon) = match version {
        Version::Fmi2 => ("2.0", "GUID", "3.0", "../model.png"),
        Version::Fmi3 => (
            "3.0",
            "instantiationToken",
            "2.0",
            "../terminalsAndIcons/icon.svg",
        ),
    };
    let out = template
        .replace("{{VARIABLES}}", &variables(xml)?)
        .replace("{{FIGURES}}", &figures)
        .replace("{{PLATFORMS}}", &platforms)
        .replace(
            "{{LICENSES}}",
            &licences(contents.licences, contents.platforms, version),
        )
        .replace("{{REFERENCE_RESULTS}}", &runs(contents.runs))
        .replace("{{TERMINALS}}", &terminals(contents.terminals))
        .replace("{{ICON}}", icon)
        .replace("{{FMI_VERSION}}", fmi_version)
        .replace("{{OTHER_FMI_VERSION}}", other)
        .replace("{{TOKEN}}", token)
        .replace("{{GUID}}", &escape(&iface.guid))
        .replace("{{MODEL_IDENTIFIER}}", &escape(&iface.model_identifier));
    if out.contains("{{") {
        return Err("the documentation template has an unknown {{placeholder}}".into());
    }
    Ok(out)
}
