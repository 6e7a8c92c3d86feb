//! The FMU archive layout of the FMI 2.0 standard.

use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;

/// `figures` go to `documentation/figures/NAME`.
pub fn write(
    out: &Path,
    xml: &str,
    library: &[u8],
    html: &str,
    figures: &[(String, Vec<u8>)],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
    }
    let file = std::fs::File::create(out).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(&str, &[u8]); 3] = [
        ("modelDescription.xml", xml.as_bytes()),
        ("binaries/linux64/JilesAtherton.so", library),
        ("documentation/index.html", html.as_bytes()),
    ];
    let figures = figures
        .iter()
        .map(|(name, bytes)| (format!("documentation/figures/{name}"), bytes.as_slice()));
    let entries = entries
        .into_iter()
        .map(|(name, bytes)| (name.to_string(), bytes))
        .chain(figures);
    for (name, bytes) in entries {
        zip.start_file(name, opts).map_err(|e| err(&e))?;
        zip.write_all(bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}
