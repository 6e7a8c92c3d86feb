//! Builds the JilesAtherton FMU archive.
//!
//! ```text
//! jiles-atherton-packager xml --out PATH [--params FILE.json]
//!     writes the model description, with the start values of FILE.json (if
//!     given) and the GUID that matches its content
//! jiles-atherton-packager xml ... --fmi3-out PATH
//!     also writes the FMI 3.0 translation of the model description
//! jiles-atherton-packager fmu --xml PATH [--fmi-version 2|3] --binary PLATFORM=PATH...
//!         --template PATH --licenses DIR --reference-results DIR --icon DIR
//!         [--figures DIR] --out FILE.fmu
//!     writes the archive: modelDescription.xml (translated for FMI 3.0),
//!     binaries/PLATFORM/JilesAtherton.so (.dll on Windows) for each binary
//!     (PLATFORM in the standard's names: linux64 or x86_64-linux, ...),
//!     documentation/index.html generated from the XML and the template,
//!     documentation/licenses/ (build_support/licenses.py writes it),
//!     documentation/reference-results/ (one folder per run), the figures,
//!     and the icon: model.png for FMI 2.0; terminalsAndIcons/ (icon.png,
//!     icon.svg and the terminals) for FMI 3.0
//! ```

mod archive;
mod docs;
mod params;
mod terminals;

use clap::{Parser, Subcommand};
use ja_interface::fmi3_xml;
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
        /// Also write its FMI 3.0 translation here.
        #[arg(long)]
        fmi3_out: Option<PathBuf>,
    },
    /// Writes the FMU archive.
    Fmu {
        /// The FMI 2.0 model description (the single source of the interface;
        /// translated for an FMI 3.0 archive).
        #[arg(long)]
        xml: PathBuf,
        /// The standard of the archive: 2 or 3.
        #[arg(long, default_value = "2", value_parser = ["2", "3"])]
        fmi_version: String,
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
        /// The licences folder written by build_support/licenses.py
        /// (components.tsv and the texts), for documentation/licenses/.
        #[arg(long)]
        licenses: PathBuf,
        /// The reference results: one folder per run, each with a ReadMe.txt
        /// whose first line says what the run checks.
        #[arg(long)]
        reference_results: PathBuf,
        /// The folder with icon.png and icon.svg (build_support/icon.py).
        #[arg(long)]
        icon: PathBuf,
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

/// Files by name, with their content.
type Files = Vec<(String, Vec<u8>)>;

/// The files of a folder (not of its subfolders), sorted by name.
fn files(dir: &Path) -> Result<Files, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut out = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        if let (true, Some(name)) = (path.is_file(), path.file_name().and_then(|n| n.to_str())) {
            out.push((name.to_string(), read_bytes(&path)?));
        }
    }
    out.sort();
    Ok(out)
}

/// The runs of the reference results: each subfolder of `dir`, with the
/// first line of its ReadMe.txt, and its files.
fn reference_runs(dir: &Path) -> Result<Vec<(docs::Run, Files)>, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut out = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()).map(String::from) else {
            continue;
        };
        if !path.is_dir() {
            continue;
        }
        let content = files(&path)?;
        let readme = content
            .iter()
            .find(|(n, _)| n == "ReadMe.txt")
            .ok_or_else(|| format!("{}: no ReadMe.txt", path.display()))?;
        let what = String::from_utf8_lossy(&readme.1)
            .lines()
            .next()
            .unwrap_or("")
            .to_string();
        let run = docs::Run {
            name,
            what,
            files: content.iter().map(|(n, _)| n.clone()).collect(),
        };
        out.push((run, content));
    }
    if out.is_empty() {
        return Err(format!("{}: no runs", dir.display()));
    }
    out.sort_by(|a, b| a.0.name.cmp(&b.0.name));
    Ok(out)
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
            fmi3_out,
        } => {
            let mut xml = read(&source)?;
            if let Some(p) = params {
                let starts =
                    params::load(&read(&p)?, &xml).map_err(|e| format!("{}: {e}", p.display()))?;
                xml = params::rewrite_starts(&xml, &starts)?;
            }
            let xml = params::with_matching_guid(&xml)?;
            let write = |path: &Path, text: &str| {
                std::fs::write(path, text)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))
            };
            if let Some(path) = fmi3_out {
                write(&path, &fmi3_xml::translate(&xml)?)?;
            }
            write(&out, &xml)
        }
        Command::Fmu {
            xml,
            fmi_version,
            binaries,
            template,
            figures: figure_dir,
            licenses,
            reference_results,
            icon,
            out,
        } => {
            let source = read(&xml)?;
            let version = match fmi_version.as_str() {
                "3" => archive::Version::Fmi3,
                _ => archive::Version::Fmi2,
            };
            let xml = match version {
                archive::Version::Fmi2 => source.clone(),
                archive::Version::Fmi3 => fmi3_xml::translate(&source)?,
            };
            let template = read(&template)?;
            let mut libraries = Vec::with_capacity(binaries.len());
            for spec in &binaries {
                let (platform, path) = archive::parse_binary(spec, version)?;
                libraries.push((platform, read_bytes(Path::new(path))?));
            }
            let figures = match figure_dir {
                Some(dir) => figures(&dir)?,
                None => Vec::new(),
            };
            let licence_files = files(&licenses)?;
            let tsv = licence_files
                .iter()
                .find(|(n, _)| n == "components.tsv")
                .ok_or_else(|| format!("{}: no components.tsv", licenses.display()))?;
            let licence_list = docs::parse_licences(&String::from_utf8_lossy(&tsv.1))?;
            for (p, _) in &libraries {
                if !licence_list.iter().any(|l| l.platform == p.fmi2) {
                    return Err(format!(
                        "{}: no licences of platform {}",
                        licenses.display(),
                        p.fmi2
                    ));
                }
            }
            let runs = reference_runs(&reference_results)?;
            let icons = files(&icon)?;
            let icon_file = |name: &str| {
                icons
                    .iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, b)| b.clone())
                    .ok_or_else(|| format!("{}: no {name}", icon.display()))
            };
            let names: Vec<&str> = figures.iter().map(|(n, _)| n.as_str()).collect();
            let platforms: Vec<&archive::Platform> = libraries.iter().map(|(p, _)| *p).collect();
            let run_list: Vec<docs::Run> = runs
                .iter()
                .map(|(r, _)| docs::Run {
                    name: r.name.clone(),
                    what: r.what.clone(),
                    files: r.files.clone(),
                })
                .collect();
            let terminal_list: &[terminals::Terminal] = match version {
                archive::Version::Fmi2 => &[],
                archive::Version::Fmi3 => &terminals::TERMINALS,
            };
            let contents = docs::Contents {
                figures: &names,
                platforms: &platforms,
                licences: &licence_list,
                runs: &run_list,
                terminals: terminal_list,
            };
            let html = docs::render(&source, version, &template, &contents)?;
            let mut entries = vec![("documentation/index.html".to_string(), html.into_bytes())];
            for (name, bytes) in figures {
                entries.push((format!("documentation/figures/{name}"), bytes));
            }
            for (name, bytes) in licence_files {
                entries.push((format!("documentation/licenses/{name}"), bytes));
            }
            for (run, content) in runs {
                for (name, bytes) in content {
                    entries.push((
                        format!("documentation/reference-results/{}/{name}", run.name),
                        bytes,
                    ));
                }
            }
            match version {
                archive::Version::Fmi2 => {
                    entries.push(("model.png".into(), icon_file("icon.png")?))
                }
                archive::Version::Fmi3 => {
                    entries.push((
                        "terminalsAndIcons/terminalsAndIcons.xml".into(),
                        terminals::document(&source)?.into_bytes(),
                    ));
                    entries.push(("terminalsAndIcons/icon.png".into(), icon_file("icon.png")?));
                    entries.push(("terminalsAndIcons/icon.svg".into(), icon_file("icon.svg")?));
                }
            }
            archive::write(&out, version, &xml, &libraries, &entries)
        }
    }
}
