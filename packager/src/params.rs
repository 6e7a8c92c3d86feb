//! Parameter files of a fitted actuator (`ja_parameter_file::ParameterFile`,
//! the type ja-fit writes), and the start values they rewrite. The values are checked by
//! the model's own validation; the curve, the drive and the eddy currents'
//! geometry become the enumeration items of the same names in the model
//! description. The dynamic field's and the temperature law's keys become
//! the start values of the FMU's variables of the same names; a file that
//! gives one the model description does not have is refused by name.

use ja_interface as interface;
use ja_parameter_file::{CurveName, DriveName, GeometryName, ParameterFile};
use ja_physics::Curve;

/// Start values to write, as (variable name, attribute text).
pub type Starts = Vec<(&'static str, String)>;

/// The variable that selects the curve.
const CURVE_VARIABLE: &str = "anhysteretic";

/// The start values of a parameter file for the model description `xml`.
pub fn load(json: &str, xml: &str) -> Result<Starts, String> {
    let file = ParameterFile::from_json(json)?;
    file.model(Curve::Ising)?;
    // `{:?}` of an f64 is its shortest round-trip form.
    let mut starts: Starts = vec![
        ("Ms", format!("{:?}", file.ms)),
        ("a", format!("{:?}", file.a)),
        ("alpha", format!("{:?}", file.alpha)),
        ("k", format!("{:?}", file.k)),
        ("c", format!("{:?}", file.c)),
    ];
    if let Some(curve) = file.anhysteretic {
        // One item for both: the mixed curve is the anisotropic one with t < 1.
        let item = match curve {
            CurveName::Ising => "Ising",
            CurveName::Langevin => "Langevin",
            CurveName::Anisotropic | CurveName::Mixed => "Anisotropic",
        };
        starts.push((
            CURVE_VARIABLE,
            item_value(xml, CURVE_VARIABLE, item)?.to_string(),
        ));
    }
    if let Some(x) = file.anisotropy()? {
        starts.push(("K_an", format!("{:?}", x.k_an)));
        starts.push(("psi", format!("{:?}", x.psi)));
        starts.push(("t", format!("{:?}", x.t)));
    }
    file.dynamic()?;
    file.temperature_law()?;
    if let Some(drive) = file.drive {
        let item = match drive {
            DriveName::Field => "field",
            DriveName::Flux => "flux",
        };
        starts.push(("drive", item_value(xml, "drive", item)?.to_string()));
    }
    if let Some(g) = file.geometry {
        let item = match g {
            GeometryName::Lamination => "lamination",
            GeometryName::Rod => "rod",
        };
        starts.push(("geometry", item_value(xml, "geometry", item)?.to_string()));
    }
    let reals: [(&'static str, Option<f64>); 13] = [
        ("sigma", file.sigma),
        ("d", file.d),
        ("k_exc", file.k_exc),
        ("epsilon", file.epsilon),
        ("tau", file.tau),
        ("T_ref", file.t_ref),
        ("Ms_T", file.ms_t),
        ("a_T", file.a_t),
        ("alpha_T", file.alpha_t),
        ("k_T", file.k_t),
        ("c_T", file.c_t),
        ("sigma_T", file.sigma_t),
        ("k_exc_T", file.k_exc_t),
    ];
    let names = variable_names(xml)?;
    for (name, value) in reals {
        if let Some(v) = value {
            if !names.iter().any(|n| n == name) {
                return Err(format!(
                    "the parameter file gives {name}, which this FMU does not have (its model description has no variable {name}): package with an FMU that has it, or remove the key"
                ));
            }
            starts.push((name, format!("{v:?}")));
        }
    }
    Ok(starts)
}

/// The names of the model description's variables.
fn variable_names(xml: &str) -> Result<Vec<String>, String> {
    Ok(interface::parse(xml)?
        .variables
        .into_iter()
        .map(|v| v.name)
        .collect())
}

/// The value of the item called `name` of the enumeration of `variable`.
fn item_value(xml: &str, variable: &str, name: &str) -> Result<i32, String> {
    let iface = interface::parse(xml)?;
    let var = iface
        .variables
        .iter()
        .find(|v| v.name == variable)
        .ok_or_else(|| format!("the model description has no variable {variable}"))?;
    let ty = var
        .declared_type
        .as_deref()
        .ok_or_else(|| format!("{variable} has no declared enumeration type"))?;
    let items: Vec<_> = iface
        .enum_items
        .iter()
        .filter(|i| i.type_name == ty)
        .collect();
    items
        .iter()
        .find(|i| i.name == name)
        .map(|i| i.value)
        .ok_or_else(|| {
            let known: Vec<&str> = items.iter().map(|i| i.name.as_str()).collect();
            format!(
                "curve {name} is not an item of {ty} (items: {})",
                known.join(", ")
            )
        })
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
        let starts = load(
            r#"{"Ms": 8e5, "a": 1.2e5, "alpha": 0.05, "k": 4000, "c": 0.2, "anhysteretic": "Langevin"}"#,
            XML,
        )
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

    /// A file as ja-fit writes it (docs/ja-fit.md), with its records.
    #[test]
    fn a_file_of_ja_fit_is_read() {
        let json = r#"{
          "Ms": 257735, "a": 60.357, "alpha": 0.000178751, "k": 24.1512, "c": 0.831158,
          "anhysteretic": "Ising",
          "errors": { "definition": "...", "loops": [{"loop": "1", "points": 129, "nrms": 0.0186}],
                      "overall": 0.0129 },
          "fit": { "input": "mnzn_ferrite.csv", "ms_fixed": false, "evaluations": 422, "seconds": 0.19 }
        }"#;
        let starts = load(json, XML).expect("valid");
        assert_eq!(starts[0], ("Ms", "257735.0".to_string()));
        assert_eq!(starts[5], ("anhysteretic", "1".to_string()));
    }

    /// A flux-driven, dynamic, temperature-dependent fit (docs/ja-fit.md).
    const DYNAMIC: &str = r#"{
      "Ms": 380000, "a": 20, "alpha": 4e-5, "k": 15, "c": 0.4, "anhysteretic": "Ising",
      "drive": "flux", "sigma": 0.012, "d": 0.001, "geometry": "rod", "k_exc": 0.02,
      "T_ref": 330.65, "Ms_T": -0.004, "k_T": 0.002, "sigma_T": 0.01
    }"#;

    #[test]
    fn the_dynamic_and_temperature_keys_become_start_values() {
        let starts = load(DYNAMIC, XML).expect("valid");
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
        for (name, want) in [
            ("drive", "2"),
            ("geometry", "2"),
            ("sigma", "0.012"),
            ("d", "0.001"),
            ("k_exc", "0.02"),
            ("T_ref", "330.65"),
            ("Ms_T", "-0.004"),
            ("k_T", "0.002"),
            ("sigma_T", "0.01"),
            // Not in the file: the model description's own.
            ("a_T", "0"),
        ] {
            assert_eq!(start(name).as_deref(), Some(want), "{name}");
        }
    }

    #[test]
    fn a_key_the_fmu_has_no_variable_for_is_refused_by_name() {
        // The model description without a variable named sigma (renamed, so
        // that the model structure's indices still name variables).
        let renamed = r#"<ScalarVariable name="sigma_renamed""#;
        let without = XML.replacen(r#"<ScalarVariable name="sigma""#, renamed, 1);
        assert!(without.contains(renamed), "has sigma");
        let e = load(DYNAMIC, &without).unwrap_err();
        assert!(
            e.contains("gives sigma, which this FMU does not have"),
            "{e}"
        );
        // And the dynamic field's values are checked.
        let e = load(&DYNAMIC.replace("\"k_exc\": 0.02", "\"k_exc\": -1"), XML).unwrap_err();
        assert!(e.contains("invalid parameter k_exc = -1"), "{e}");
        let e = load(&DYNAMIC.replace("\"T_ref\": 330.65", "\"T_ref\": 0"), XML).unwrap_err();
        assert!(e.contains("invalid parameter T_ref = 0"), "{e}");
    }

    #[test]
    fn invalid_files_are_refused() {
        let err = |json: &str| load(json, XML).unwrap_err();
        assert!(err("[]").contains("not a parameter file"));
        assert!(err(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1}"#).contains("missing field `c`"));
        assert!(err(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 1.5}"#).contains("0 <= c < 1"));
        assert!(
            err(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "kk": 2}"#)
                .contains("unknown field `kk`")
        );
        assert!(err(r#"{"Ms": "1", "a": 1, "alpha": 0, "k": 1, "c": 0}"#).contains("invalid type"));
        assert!(err(
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "anhysteretic": "Brillouin"}"#
        )
        .contains("unknown variant `Brillouin`"));
    }
}
