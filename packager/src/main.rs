//! Builds the JilesAtherton FMU archive.
//!
//! ```text
//! jiles-atherton-packager xml --out PATH [--params FILE.json]
//!     writes the model description, with the start values of FILE.json (if
//!     given) and the GUID that matches its content
//! jiles-atherton-packager fmu --xml PATH --lib PATH --template PATH --out FILE.fmu
//!     writes the archive: modelDescription.xml, binaries/linux64/JilesAtherton.so
//!     and documentation/index.html generated from the XML and the template
//! ```

mod archive;
mod docs;
mod params;

#[path = "../../build_support/interface.rs"]
#[allow(dead_code)] // the build script uses the rest
mod interface;

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;

const DEFAULT_XML: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../modelDescription/modelDescription.xml"
);

fn main() -> ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("jiles-atherton-packager: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `--name value` pairs after the subcommand.
fn options(args: &[String], known: &[&str]) -> Result<HashMap<String, String>, String> {
    let mut map = HashMap::new();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let name = flag
            .strip_prefix("--")
            .filter(|n| known.contains(n))
            .ok_or_else(|| format!("unknown option {flag} (known: --{})", known.join(", --")))?;
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        map.insert(name.to_string(), value.clone());
    }
    Ok(map)
}

fn required(opts: &HashMap<String, String>, name: &str) -> Result<PathBuf, String> {
    opts.get(name)
        .map(PathBuf::from)
        .ok_or_else(|| format!("--{name} is required"))
}

fn read(path: &PathBuf) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

fn run(args: Vec<String>) -> Result<(), String> {
    let (command, rest) = args
        .split_first()
        .ok_or("usage: jiles-atherton-packager xml|fmu [options]")?;
    match command.as_str() {
        "xml" => {
            let opts = options(rest, &["out", "params", "source"])?;
            let source = opts
                .get("source")
                .map(PathBuf::from)
                .unwrap_or_else(|| DEFAULT_XML.into());
            let mut xml = read(&source)?;
            if let Some(p) = opts.get("params") {
                let starts =
                    params::load(&read(&PathBuf::from(p))?).map_err(|e| format!("{p}: {e}"))?;
                xml = params::rewrite_starts(&xml, &starts)?;
            }
            let xml = params::with_matching_guid(&xml)?;
            let out = required(&opts, "out")?;
            std::fs::write(&out, xml).map_err(|e| format!("cannot write {}: {e}", out.display()))
        }
        "fmu" => {
            let opts = options(rest, &["xml", "lib", "template", "out"])?;
            let xml = read(&required(&opts, "xml")?)?;
            let template = read(&required(&opts, "template")?)?;
            let lib_path = required(&opts, "lib")?;
            let lib = std::fs::read(&lib_path)
                .map_err(|e| format!("cannot read {}: {e}", lib_path.display()))?;
            let html = docs::render(&xml, &template)?;
            archive::write(&required(&opts, "out")?, &xml, &lib, &html)
        }
        other => Err(format!("unknown command {other} (xml or fmu)")),
    }
}
