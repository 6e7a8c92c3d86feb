//! `ja-fit`: fits Jiles-Atherton parameters to measured M-H (or B-H) loops.
//! See docs/ja-fit.md.

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use ja_fit::{report, FitOptions, LoadOptions, LoopSplit, Progress, Response};
use ja_physics::Curve;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum CurveArg {
    Ising,
    Langevin,
    /// The anisotropic energy average (K_an, psi).
    Anisotropic,
    /// Anisotropic mixed with Langevin (K_an, psi, t).
    Mixed,
}

/// Fit Jiles-Atherton parameters (Ms, a, alpha, k, c) to measured hysteresis loops.
#[derive(Debug, Parser)]
#[command(name = "ja-fit", version)]
struct Cli {
    /// CSV file with one row per sample.
    #[arg(long)]
    input: PathBuf,
    /// Column of the applied field H, A/m.
    #[arg(long, default_value = "H_A_per_m")]
    h_column: String,
    /// Column of the magnetization M, A/m (the default response).
    #[arg(long, conflicts_with = "b_column")]
    m_column: Option<String>,
    /// Column of the flux density B, T (M = B/mu0 - H).
    #[arg(long)]
    b_column: Option<String>,
    /// Column that numbers the loops [default: `loop` if present, else sample order].
    #[arg(long, conflicts_with = "loops_by_order")]
    loop_column: Option<String>,
    /// Split loops by sample order (from one positive tip of H to the next).
    #[arg(long)]
    loops_by_order: bool,
    /// Column that must increase strictly within a loop (time or sample index)
    /// [default: `time`, `t` or `index` if present].
    #[arg(long)]
    order_column: Option<String>,
    /// Fit only these loops (values of the loop column, comma separated).
    #[arg(long, value_delimiter = ',')]
    select: Option<Vec<String>>,
    /// Anhysteretic curve.
    #[arg(long, value_enum, default_value = "ising")]
    curve: CurveArg,
    /// Fix Ms at this value (A/m) instead of fitting it.
    #[arg(long, value_name = "VALUE")]
    fix_ms: Option<f64>,
    /// Number of starting points of the least-squares fit [default: 4; 10
    /// for anisotropic and mixed].
    #[arg(long)]
    restarts: Option<usize>,
    /// Write the parameters and errors as JSON here [default: standard output].
    #[arg(long)]
    output: Option<PathBuf>,
    /// Draw data against fit to this PNG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Build an FMU with the fitted parameters as start values (runs ./package.sh).
    #[arg(long, value_name = "OUT.fmu")]
    fmu: Option<PathBuf>,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ja-fit: {e}");
            ExitCode::FAILURE
        }
    }
}

/// A progress bar that appears only once a fit has taken more than a second
/// (and only on a terminal: indicatif draws nothing otherwise).
struct LazyBar {
    bar: Option<ProgressBar>,
}

impl LazyBar {
    fn update(&mut self, p: &Progress) {
        if self.bar.is_none() && p.elapsed > Duration::from_secs(1) {
            let bar = ProgressBar::new_spinner();
            bar.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed}] {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            bar.enable_steady_tick(Duration::from_millis(120));
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            let stage = if p.run == 0 {
                "screening starting points".to_string()
            } else {
                format!("least squares from start {} of {}", p.run, p.runs)
            };
            bar.set_message(format!(
                "{stage}; {} simulations; best RMS of loop errors {:.3}%",
                p.evaluations,
                100.0 * p.best
            ));
        }
    }
    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

fn run(cli: Cli) -> Result<(), String> {
    if let Some(ms) = cli.fix_ms {
        if !(ms.is_finite() && ms > 0.0) {
            return Err(format!("--fix-ms {ms}: Ms must be finite and > 0"));
        }
    }
    if let Some(out) = &cli.fmu {
        if !Path::new("package.sh").exists() {
            return Err(format!(
                "--fmu {}: the FMU packager ./package.sh is not in the current directory; write the parameters with --output and run `package.sh --params FILE --output OUT.fmu` where it is",
                out.display()
            ));
        }
    }
    let response = match (&cli.b_column, &cli.m_column) {
        (Some(b), _) => Response::B(b.clone()),
        (None, Some(m)) => Response::M(m.clone()),
        (None, None) => Response::M("M_A_per_m".into()),
    };
    let split = match (&cli.loop_column, cli.loops_by_order) {
        (Some(c), _) => LoopSplit::Column(c.clone()),
        (None, true) => LoopSplit::Order,
        (None, false) => LoopSplit::Auto,
    };
    let opts = LoadOptions {
        h_column: cli.h_column.clone(),
        response,
        split,
        order_column: cli.order_column.clone(),
    };
    let mut loops = ja_fit::load_csv(&cli.input, &opts).map_err(|e| e.to_string())?;
    if let Some(sel) = &cli.select {
        let known: Vec<String> = loops.iter().map(|l| l.id.clone()).collect();
        if let Some(bad) = sel.iter().find(|s| !known.contains(s)) {
            return Err(format!(
                "--select: no loop '{bad}'; the loops are {}",
                known.join(", ")
            ));
        }
        loops.retain(|l| sel.contains(&l.id));
    }
    let curve = match cli.curve {
        CurveArg::Ising => Curve::Ising,
        CurveArg::Langevin => Curve::Langevin,
        CurveArg::Anisotropic => ja_fit::anisotropic_family(false),
        CurveArg::Mixed => ja_fit::anisotropic_family(true),
    };
    let mut fo = FitOptions::new(curve);
    fo.fixed_ms = cli.fix_ms;
    if let Some(n) = cli.restarts {
        fo.restarts = n.max(1);
    }

    let mut bar = LazyBar { bar: None };
    let result = ja_fit::fit(&loops, &fo, &mut |p| bar.update(p));
    bar.finish();
    let result = result.map_err(|e| e.to_string())?;

    for (l, e) in loops.iter().zip(&result.nrms) {
        eprintln!(
            "loop {}: {} points, NRMS {:.3}%",
            l.id,
            l.m.len(),
            100.0 * e
        );
    }
    if let (Some(x), ja_physics::Curve::Anisotropic { beta, .. }) = (
        report::anisotropy_of(result.curve, result.params.ms, result.params.a),
        result.curve,
    ) {
        eprintln!(
            "anisotropy: K_an {:.4e} J/m^3, psi {:.4} rad, t {:.4} (beta {beta:.4})",
            x.k_an, x.psi, x.t
        );
    }
    eprintln!(
        "overall NRMS {:.3}% ({} simulations, {:.2} s)",
        100.0 * result.nrms_overall,
        result.evaluations,
        result.seconds
    );

    let input = cli.input.display().to_string();
    let file = report::parameter_file(&result, &loops, Some(&input));
    let text = file.to_json()?;
    let params_file = match (&cli.output, &cli.fmu) {
        (Some(p), _) => Some(p.clone()),
        (None, Some(fmu)) => Some(fmu.with_extension("params.json")),
        (None, None) => None,
    };
    match &params_file {
        Some(p) => std::fs::write(p, text + "\n")
            .map_err(|e| format!("cannot write {}: {e}", p.display()))?,
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            match writeln!(out, "{text}").and_then(|()| out.flush()) {
                Ok(()) => {}
                // A closed pipe (`ja-fit ... | head`) is not an error of the fit.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                Err(e) => return Err(format!("cannot write to standard output: {e}")),
            }
        }
    }
    if let Some(png) = &cli.plot {
        let title = format!(
            "{} ({}): data vs Jiles-Atherton fit",
            cli.input
                .file_name()
                .map_or(input.clone(), |n| n.to_string_lossy().into_owned()),
            result.curve.name()
        );
        report::plot_png(png, &loops, &result, &title)?;
    }
    if let (Some(fmu), Some(params)) = (&cli.fmu, &params_file) {
        let status = std::process::Command::new("./package.sh")
            .arg("--params")
            .arg(params)
            .arg("--output")
            .arg(fmu)
            .status()
            .map_err(|e| format!("cannot run ./package.sh: {e}"))?;
        if !status.success() {
            return Err(format!("./package.sh failed ({status})"));
        }
    }
    Ok(())
}
