//! The FMU archive layout of the FMI 2.0 standard.

use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// A platform folder of `binaries/` that this FMU can ship.
pub struct Platform {
    pub folder: &'static str,
    /// File name extension of its shared libraries.
    pub extension: &'static str,
    /// What it runs on, for the documentation.
    pub requires: &'static str,
}

/// The standard's names, and FMPy's `aarch64-linux` for 64-bit ARM Linux,
/// which FMI 2.0 leaves to the tools. The requirements are those of the
/// builds in build_support/platforms.sh.
pub const PLATFORMS: [Platform; 3] = [
    Platform {
        folder: "linux64",
        extension: "so",
        requires: "x86_64 Linux with glibc 2.17 or later (RHEL/CentOS 7, Ubuntu 14.04, Debian 8 and later)",
    },
    Platform {
        folder: "win64",
        extension: "dll",
        requires: "x86_64 Windows 10 or later; needs only system DLLs",
    },
    Platform {
        folder: "aarch64-linux",
        extension: "so",
        requires: "64-bit ARM Linux with glibc 2.17 or later",
    },
];

/// `PLATFORM=PATH` of the command line, with PLATFORM one of [`PLATFORMS`].
pub fn parse_binary(spec: &str) -> Result<(&'static str, &str), String> {
    let known = || {
        PLATFORMS
            .iter()
            .map(|p| p.folder)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (platform, path) = spec.split_once('=').ok_or_else(|| {
        format!(
            "--binary {spec}: expected PLATFORM=PATH (platforms: {})",
            known()
        )
    })?;
    let platform = PLATFORMS
        .iter()
        .map(|p| p.folder)
        .find(|p| *p == platform)
        .ok_or_else(|| {
            format!(
                "--binary {spec}: unknown platform {platform} (known: {})",
                known()
            )
        })?;
    if path.is_empty() {
        return Err(format!("--binary {spec}: the path is empty"));
    }
    Ok((platform, path))
}

fn library_entry(platform: &str) -> String {
    let ext = PLATFORMS
        .iter()
        .find(|p| p.folder == platform)
        .map_or("so", |p| p.extension);
    format!("binaries/{platform}/JilesAtherton.{ext}")
}

/// One library per platform (each platform once); `figures` go to
/// `documentation/figures/NAME`.
pub fn write(
    out: &Path,
    xml: &str,
    libraries: &[(&str, Vec<u8>)],
    html: &str,
    figures: &[(String, Vec<u8>)],
) -> Result<(), String> {
    for (i, (p, _)) in libraries.iter().enumerate() {
        if libraries[..i].iter().any(|(q, _)| q == p) {
            return Err(format!("platform {p} is given twice"));
        }
    }
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
    }
    let file = std::fs::File::create(out).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(&str, &[u8]); 2] = [
        ("modelDescription.xml", xml.as_bytes()),
        ("documentation/index.html", html.as_bytes()),
    ];
    let binaries = libraries
        .iter()
        .map(|(p, bytes)| (library_entry(p), bytes.as_slice()));
    let figures = figures
        .iter()
        .map(|(name, bytes)| (format!("documentation/figures/{name}"), bytes.as_slice()));
    let entries = entries
        .into_iter()
        .map(|(name, bytes)| (name.to_string(), bytes))
        .chain(binaries)
        .chain(figures);
    for (name, bytes) in entries {
        zip.start_file(name, opts).map_err(|e| err(&e))?;
        zip.write_all(bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}
