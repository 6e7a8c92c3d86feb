//! Parameter files of a fitted actuator, and the start values they rewrite.
//!
//! A parameter file is a JSON object with the numbers `Ms`, `a`, `alpha`, `k`,
//! `c` and optionally `anhysteretic` ("Ising" or "Langevin"); besides those,
//! only the `errors` and `fit` records that `ja-fit` writes next to them (not
//! read here). Any other key is refused, so that a misspelt parameter is not
//! silently left at its default. The values are checked by the model's own
//! validation.

use crate::interface;
use ja_physics::{Curve, Model, RawParams};
use serde_json::Value;

/// Start values to write, as (variable name, attribute text).
pub type Starts = Vec<(&'static str, String)>;

pub fn load(json: &str) -> Result<Starts, String> {
    let value: Value = serde_json::from_str(json).map_err(|e| format!("not valid JSON: {e}"))?;
    let obj = value.as_object().ok_or("must be a JSON object")?;
    for key in obj.keys() {
        let known = [
            "Ms",
            "a",
            "alpha",
            "k",
            "c",
            "anhysteretic",
            "errors",
            "fit",
        ];
        if !known.contains(&key.as_str()) {
            return Err(format!(
                "unknown key \"{key}\" (allowed: Ms, a, alpha, k, c, anhysteretic, and \
                 ja-fit's errors and fit)"
            ));
        }
    }
    let number = |k: &str| {
        obj.get(k)
            .ok_or_else(|| format!("\"{k}\" is missing"))?
            .as_f64()
            .ok_or_else(|| format!("\"{k}\" must be a number"))
    };
    let raw = RawParams {
        ms: number("Ms")?,
        a: number("a")?,
        alpha: number("alpha")?,
        k: number("k")?,
        c: number("c")?,
    };
    let curve = match obj.get("anhysteretic") {
        None => None,
        Some(Value::String(s)) if s == "Ising" => Some(Curve::Ising),
        Some(Value::String(s)) if s == "Langevin" => Some(Curve::Langevin),
        Some(other) => {
            return Err(format!(
                "\"anhysteretic\" must be \"Ising\" or \"Langevin\", not {other}"
            ))
        }
    };
    Model::new(raw, curve.unwrap_or(Curve::Ising)).map_err(|e| e.to_string())?;
    // `{:?}` of an f64 is its shortest round-trip form.
    let mut starts: Starts = vec![
        ("Ms", format!("{:?}", raw.ms)),
        ("a", format!("{:?}", raw.a)),
        ("alpha", format!("{:?}", raw.alpha)),
        ("k", format!("{:?}", raw.k)),
        ("c", format!("{:?}", raw.c)),
    ];
    if let Some(c) = curve {
        let item = match c {
            Curve::Ising => "1",
            Curve::Langevin => "2",
            // Not produced by the parse above: the FMU does not offer it.
            Curve::Anisotropic { .. } => {
                return Err("the anisotropic curve is not offered by this FMU".into())
            }
        };
        starts.push(("anhysteretic", item.to_string()));
    }
    Ok(starts)
}

/// Replaces the `start` attribute values of the named variables in place,
/// leaving every other byte of the document as it was.
pub fn rewrite_starts(xml: &str, starts: &Starts) -> Result<String, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("model description: {e}"))?;
    let mut edits = Vec::new();
    for (name, value) in starts {
        let sv = doc
            .descendants()
            .find(|n| n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(name))
            .ok_or_else(|| format!("the model description has no variable {name}"))?;
        let attr = sv
            .children()
            .filter(|n| n.is_element())
            .flat_map(|n| n.attributes())
            .find(|a| a.name() == "start")
            .ok_or_else(|| format!("variable {name} has no start attribute"))?;
        edits.push((attr.range_value(), value.clone()));
    }
    Ok(splice(xml, edits))
}

fn splice(xml: &str, mut edits: Vec<(std::ops::Range<usize>, String)>) -> String {
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    let mut out = xml.to_string();
    for (range, value) in edits {
        out.replace_range(range, &value);
    }
    out
}

/// The document with its guid set to the fingerprint of its content.
pub fn with_matching_guid(xml: &str) -> Result<String, String> {
    let guid = interface::expected_guid(xml)?;
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("model description: {e}"))?;
    let attr = doc
        .root_element()
        .attributes()
        .find(|a| a.name() == "guid")
        .ok_or("the model description has no guid attribute")?;
    let range = attr.range_value();
    Ok(splice(xml, vec![(range, guid)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = include_str!("../../modelDescription/modelDescription.xml");

    #[test]
    fn fitted_values_are_written_and_the_guid_follows() {
        let starts = load(r#"{"Ms": 8e5, "a": 1.2e5, "alpha": 0.05, "k": 4000, "c": 0.2, "anhysteretic": "Langevin"}"#)
            .expect("valid");
        let xml =
            with_matching_guid(&rewrite_starts(XML, &starts).expect("rewrites")).expect("guid");
        let iface = interface::parse(&xml).expect("parses");
        let start = |n: &str| {
            iface
                .variables
                .iter()
                .find(|v| v.name == n)
                .and_then(|v| v.start.clone())
        };
        assert_eq!(start("Ms").as_deref(), Some("800000.0"));
        assert_eq!(start("anhysteretic").as_deref(), Some("2"));
        assert_eq!(iface.guid, interface::expected_guid(&xml).expect("hash"));
        assert_ne!(iface.guid, interface::parse(XML).expect("parses").guid);
    }

    #[test]
    fn invalid_files_are_refused() {
        assert!(load("[]").is_err());
        assert!(load(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1}"#)
            .unwrap_err()
            .contains("\"c\" is missing"));
        assert!(load(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 1.5}"#)
            .unwrap_err()
            .contains("0 <= c < 1"));
        assert!(
            load(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "kk": 2}"#)
                .unwrap_err()
                .contains("unknown key")
        );
        assert!(load(r#"{"Ms": "1", "a": 1, "alpha": 0, "k": 1, "c": 0}"#).is_err());
    }
}
