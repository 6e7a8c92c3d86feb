//! Output of a fit: the JSON parameter file and the PNG plot of data against fit.

use crate::data::Loop;
use crate::optimize::FitResult;
use ja_parameter_file::{FitErrors, FitRecord, LoopError, ParameterFile};
use ja_physics::{Anisotropy, Curve, MU0};
use std::path::Path;

/// The physical anisotropy of a fitted curve. Only `K_an*cos(2 psi)` is
/// determined (docs/anisotropic.md), so the angle is reported on an axis:
/// psi = 0 (easy axis along the field) for beta >= 0, psi = pi/2 (across it)
/// for beta < 0, with `K_an = |beta|*mu0*Ms*a`.
pub fn anisotropy_of(curve: Curve, ms: f64, a: f64) -> Option<Anisotropy> {
    match curve {
        Curve::Anisotropic { beta, t } => {
            let psi = if beta >= 0.0 {
                0.0
            } else {
                std::f64::consts::FRAC_PI_2
            };
            Some(Anisotropy {
                k_an: beta.abs() * MU0 * ms * a,
                psi,
                t,
            })
        }
        _ => None,
    }
}

/// The parameter file (what the FMU packager reads), with `errors`
/// (normalized RMS per loop and overall) and `fit` (how it was obtained).
pub fn parameter_file(result: &FitResult, loops: &[Loop], input: Option<&str>) -> ParameterFile {
    let p = &result.params;
    let anisotropy = anisotropy_of(result.curve, p.ms, p.a);
    let mut file = ParameterFile::new(result.params, Some(result.curve), anisotropy);
    file.errors = Some(FitErrors {
        definition: "RMS of M_fit - M_data over max|M_data|; overall: over all samples and \
                     the largest max|M_data|"
            .into(),
        loops: loops
            .iter()
            .zip(&result.nrms)
            .map(|(l, &nrms)| LoopError {
                id: l.id.clone(),
                points: l.m.len(),
                nrms,
            })
            .collect(),
        overall: result.nrms_overall,
    });
    file.fit = Some(FitRecord {
        input: input.map(str::to_string),
        ms_fixed: result.ms_fixed,
        evaluations: result.evaluations,
        seconds: result.seconds,
    });
    file
}

const FONT: &str = "sans-serif";

fn register_font() -> Result<(), String> {
    use plotters::style::FontStyle;
    plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "cannot load the embedded font".to_string())
}

/// Draws data (points) against fit (lines) for every loop, to a PNG file.
pub fn plot_png(
    path: &Path,
    loops: &[Loop],
    result: &FitResult,
    title: &str,
) -> Result<(), String> {
    use plotters::prelude::*;
    register_font()?;
    let err = |e: &dyn std::fmt::Display| format!("cannot draw {}: {e}", path.display());
    let hmax = loops.iter().fold(0.0f64, |s, l| s.max(l.h_scale())) * 1.05;
    let mmax = loops.iter().zip(&result.fitted).fold(0.0f64, |s, (l, f)| {
        s.max(l.m_scale())
            .max(f.iter().fold(0.0f64, |t, v| t.max(v.abs())))
    }) * 1.05;
    let root = BitMapBackend::new(path, (1000, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(-hmax..hmax, -mmax..mmax)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("H (A/m)")
        .y_desc("M (A/m)")
        .label_style((FONT, 15))
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, (l, f)) in loops.iter().zip(&result.fitted).enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(
                l.h.iter()
                    .zip(&l.m)
                    .map(|(&h, &m)| Circle::new((h, m), 2, color.filled())),
            )
            .map_err(|e| err(&e))?
            .label(format!(
                "loop {}: data (dots), fit (line), NRMS {:.2}%",
                l.id,
                100.0 * result.nrms.get(i).copied().unwrap_or(f64::NAN)
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        let mut pts: Vec<(f64, f64)> = l.h.iter().copied().zip(f.iter().copied()).collect();
        if let Some(&first) = pts.first() {
            pts.push(first);
        }
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
