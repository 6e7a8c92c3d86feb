//! Output of a fit: the JSON parameter file and the PNG plot of data against fit.

use crate::data::Loop;
use crate::material::{CurveSpec, Drive, Material};
use crate::optimize::FitResult;
use crate::staged::LoopErrors;
use ja_parameter_file::{DriveName, FitErrors, FitRecord, LoopError, ParameterFile};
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

/// The parameter file of a material (no record of a fit): the five
/// parameters at the reference temperature with the curve, what drove the
/// fit, the dynamic field if it has one, and the temperature law if it has
/// coefficients.
pub fn material_file(m: &Material, drive: Drive) -> ParameterFile {
    let (curve, anisotropy) = match m.curve {
        CurveSpec::Ising => (Curve::Ising, None),
        CurveSpec::Langevin => (Curve::Langevin, None),
        CurveSpec::Anisotropic(x) => (
            x.curve(m.params.ms, m.params.a)
                .unwrap_or(Curve::Anisotropic { beta: 0.0, t: x.t }),
            Some(x),
        ),
    };
    let mut file = ParameterFile::new(m.params, Some(curve), anisotropy);
    file.drive = Some(match drive {
        Drive::Field => DriveName::Field,
        Drive::Flux => DriveName::Flux,
    });
    if m.is_dynamic() {
        file.set_dynamic(&m.dynamic);
    }
    if !m.law.coefficients.is_zero() {
        file.set_temperature_law(&m.law);
    }
    file
}

/// The parameter file of a staged fit: the material, its errors on the
/// loops and how it was obtained.
#[allow(clippy::too_many_arguments)]
pub fn staged_file(
    m: &Material,
    drive: Drive,
    loops: &[Loop],
    errors: &LoopErrors,
    input: Option<&str>,
    evaluations: usize,
    seconds: f64,
    ms_fixed: bool,
) -> ParameterFile {
    let mut file = material_file(m, drive);
    file.errors = Some(FitErrors {
        definition: errors.definition.into(),
        loops: loops
            .iter()
            .zip(&errors.per_loop)
            .map(|(l, &nrms)| LoopError {
                id: l.id.clone(),
                points: l.h.len(),
                nrms,
            })
            .collect(),
        overall: errors.overall,
    });
    file.fit = Some(FitRecord {
        input: input.map(str::to_string),
        ms_fixed,
        evaluations,
        seconds,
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
    let fits: Vec<(Vec<f64>, Vec<f64>)> = loops
        .iter()
        .zip(&result.fitted)
        .map(|(l, m)| (l.h.clone(), m.clone()))
        .collect();
    plot_fits(path, loops, &fits, &result.nrms, "NRMS", title)
}

/// Draws the measured loops (points, in H and M) against fitted curves
/// (lines through `(H, M)` per loop), with each loop's error named `what`.
pub fn plot_fits(
    path: &Path,
    loops: &[Loop],
    fits: &[(Vec<f64>, Vec<f64>)],
    errors: &[f64],
    what: &str,
    title: &str,
) -> Result<(), String> {
    use plotters::prelude::*;
    register_font()?;
    let err = |e: &dyn std::fmt::Display| format!("cannot draw {}: {e}", path.display());
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |t, x| t.max(x.abs()));
    let hmax = loops
        .iter()
        .zip(fits)
        .fold(0.0f64, |s, (l, f)| s.max(l.h_scale()).max(peak(&f.0)))
        * 1.05;
    let mmax = loops
        .iter()
        .zip(fits)
        .fold(0.0f64, |s, (l, f)| s.max(l.m_scale()).max(peak(&f.1)))
        * 1.05;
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
    for (i, (l, (fh, fm))) in loops.iter().zip(fits).enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(
                l.h.iter()
                    .zip(&l.m)
                    .map(|(&h, &m)| Circle::new((h, m), 2, color.filled())),
            )
            .map_err(|e| err(&e))?
            .label(format!(
                "loop {}: data (dots), fit (line), {what} {:.2}%",
                l.id,
                100.0 * errors.get(i).copied().unwrap_or(f64::NAN)
            ))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        let mut pts: Vec<(f64, f64)> = fh.iter().copied().zip(fm.iter().copied()).collect();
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
