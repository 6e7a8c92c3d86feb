//! Builds the JilesAtherton FMU archive.
//!
//! ```text
//! jiles-atherton-packager xml --out PATH [--params FILE.json]
//!     writes the model description, with the start values of FILE.json (if
//!     given) and the GUID that matches its content
//! jiles-atherton-packager fmu --xml PATH --binary PLATFORM=PATH... --template PATH --out FILE.fmu
//!     writes the archive: modelDescription.xml, binaries/PLATFORM/JilesAtherton.so
//!     (.dll for win64) for each binary, and documentation/index.html generated
//!     from the XML and the template
//! ```

mod archive;
mod docs;
mod params;

#[path = "../../build_support/interface.rs"]
#[allow(dead_code)] // the build script uses the rest
mod interface;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const DEFAULT_XML: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../modelDescription/modelDescription.xml"
);

#[derive(Parser)]
#[command(about = "Builds the JilesAtherton FMU archive")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Writes the model description with the GUID that matches its content.
    Xml {
        /// Where to write it.
        #[arg(long)]
        out: PathBuf,
        /// Fitted parameters (JSON: Ms, a, alpha, k, c[, anhysteretic]) that
        /// become the start values.
        #[arg(long)]
        params: Option<PathBuf>,
        /// The model description to start from.
        #[arg(long, default_value = DEFAULT_XML)]
        source: PathBuf,
    },
    /// Writes the FMU archive.
    Fmu {
        #[arg(long)]
        xml: PathBuf,
        /// A built library and its platform folder, e.g. `linux64=target/...so`;
        /// once per platform.
        #[arg(long = "binary", value_name = "PLATFORM=PATH", required = true)]
        binaries: Vec<String>,
        /// The documentation template.
        #[arg(long)]
        template: PathBuf,
        /// A folder of PNG figures for documentation/figures/.
        #[arg(long)]
        figures: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("jiles-atherton-packager: {e}");
            ExitCode::FAILURE
        }
    }
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The PNG files of a folder, sorted by name.
fn figures(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut out = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        let is_png = path.extension().is_some_and(|e| e == "png");
        if let (true, Some(name)) = (is_png, path.file_name().and_then(|n| n.to_str())) {
            out.push((name.to_string(), read_bytes(&path)?));
        }
    }
    out.sort();
    Ok(out)
}

fn run(command: Command) -> Result<(), String> {
    match command {
        Command::Xml {
            out,
            params,
            source,
        } => {
            let mut xml = read(&source)?;
            if let Some(p) = params {
                let starts =
                    params::load(&read(&p)?, &xml).map_err(|e| format!("{}: {e}", p.display()))?;
                xml = params::rewrite_starts(&xml, &starts)?;
            }
            let xml = params::with_matching_guid(&xml)?;
            std::fs::write(&out, xml).map_err(|e| format!("cannot write {}: {e}", out.display()))
        }
        Command::Fmu {
            xml,
            binaries,
            template,
            figures: figure_dir,
            out,
        } => {
            let xml = read(&xml)?;
            let template = read(&template)?;
            let mut libraries = Vec::with_capacity(binaries.len());
            for spec in &binaries {
                let (platform, path) = archive::parse_binary(spec)?;
                libraries.push((platform, read_bytes(Path::new(path))?));
            }
            let figures = match figure_dir {
                Some(dir) => figures(&dir)?,
                None => Vec::new(),
            };
            let names: Vec<&str> = figures.iter().map(|(n, _)| n.as_str()).collect();
            let folders: Vec<&str> = libraries.iter().map(|(p, _)| *p).collect();
            let html = docs::render(&xml, &template, &names, &folders)?;
            archive::write(&out, &xml, &libraries, &html, &figures)
        }
    }
}
