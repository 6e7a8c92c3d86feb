//! The FMU archive layout of FMI 2.0 and 3.0.

use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// A platform this FMU can ship, with its folder of `binaries/` in each
/// standard.
pub struct Platform {
    /// The folder in FMI 2.0 (the standard's names, and FMPy's
    /// `aarch64-linux` for 64-bit ARM Linux, which FMI 2.0 leaves to the tools).
    pub fmi2: &'static str,
    /// The folder in FMI 3.0 (its platform tuples).
    pub fmi3: &'static str,
    /// File name extension of its shared libraries.
    pub extension: &'static str,
    /// What it runs on, for the documentation.
    pub requires: &'static str,
}

/// The requirements are those of the builds in build_support/platforms.sh.
pub const PLATFORMS: [Platform; 3] = [
    Platform {
        fmi2: "linux64",
        fmi3: "x86_64-linux",
        extension: "so",
        requires: "x86_64 Linux with glibc 2.17 or later (RHEL/CentOS 7, Ubuntu 14.04, Debian 8 and later)",
    },
    Platform {
        fmi2: "win64",
        fmi3: "x86_64-windows",
        extension: "dll",
        requires: "x86_64 Windows 10 or later; needs only system DLLs",
    },
    Platform {
        fmi2: "aarch64-linux",
        fmi3: "aarch64-linux",
        extension: "so",
        requires: "64-bit ARM Linux with glibc 2.17 or later",
    },
];

/// Which standard an archive is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

impl Platform {
    pub fn folder(&self, version: Version) -> &'static str {
        match version {
            Version::Fmi2 => self.fmi2,
            Version::Fmi3 => self.fmi3,
        }
    }
}

/// `PLATFORM=PATH` of the command line, with PLATFORM a folder of `version`.
pub fn parse_binary(spec: &str, version: Version) -> Result<(&'static Platform, &str), String> {
    let known = || {
        PLATFORMS
            .iter()
            .map(|p| p.folder(version))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (folder, path) = spec.split_once('=').ok_or_else(|| {
        format!(
            "--binary {spec}: expected PLATFORM=PATH (platforms: {})",
            known()
        )
    })?;
    let platform = PLATFORMS
        .iter()
        .find(|p| p.folder(version) == folder)
        .ok_or_else(|| {
            format!(
                "--binary {spec}: unknown platform {folder} (known: {})",
                known()
            )
        })?;
    if path.is_empty() {
        return Err(format!("--binary {spec}: the path is empty"));
    }
    Ok((platform, path))
}

fn library_entry(platform: &Platform, version: Version) -> String {
    format!(
        "binaries/{}/JilesAtherton.{}",
        platform.folder(version),
        platform.extension
    )
}

/// One library per platform (each platform once); `files` are the other
/// entries (documentation, icons, terminals), by their path in the archive.
pub fn write(
    out: &Path,
    version: Version,
    xml: &str,
    libraries: &[(&Platform, Vec<u8>)],
    files: &[(String, Vec<u8>)],
) -> Result<(), String> {
    for (i, (p, _)) in libraries.iter().enumerate() {
        if libraries[..i].iter().any(|(q, _)| q.fmi2 == p.fmi2) {
            return Err(format!("platform {} is given twice", p.folder(version)));
        }
    }
    for (i, (name, _)) in files.iter().enumerate() {
        if files[..i].iter().any(|(other, _)| other == name) {
            return Err(format!("{name} is given twice"));
        }
    }
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
    }
    let file = std::fs::File::create(out).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let binaries = libraries
        .iter()
        .map(|(p, bytes)| (library_entry(p, version), bytes.as_slice()));
    let entries = std::iter::once(("modelDescription.xml".to_string(), xml.as_bytes()))
        .chain(binaries)
        .chain(
            files
                .iter()
                .map(|(name, bytes)| (name.clone(), bytes.as_slice())),
        );
    for (name, bytes) in entries {
        zip.start_file(name, opts).map_err(|e| err(&e))?;
        zip.write_all(bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}
