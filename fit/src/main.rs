//! `ja-fit`: fits Jiles-Atherton parameters to measured M-H (or B-H) loops.
//! See docs/ja-fit.md.

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use ja_fit::{report, FitOptions, LoadOptions, LoopSplit, Progress, Response};
use ja_physics::Curve;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
enum DriveArg {
    /// The measured H drives the model; the fit is on M.
    Field,
    /// The measured B drives the model; the fit is on H.
    Flux,
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
enum TermArg {
    /// The classical eddy-current field k_e dB/dt (sigma).
    Eddy,
    /// The relaxation: (k_e s + k_2 s^2)/(1 + tau s) on B (epsilon, tau; --drive flux).
    Relaxation,
    /// The excess field k_exc |dB/dt|^(1/2) sign(dB/dt).
    Excess,
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
enum GeometryArg {
    Lamination,
    Rod,
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
enum UnitArg {
    Kelvin,
    Celsius,
}

/// An optional column: a name, or `off`.
fn optional_column(arg: &Option<String>) -> ja_fit::data::Optional {
    match arg.as_deref() {
        None => ja_fit::data::Optional::Auto,
        Some("off") => ja_fit::data::Optional::Off,
        Some(n) => ja_fit::data::Optional::Named(n.to_string()),
    }
}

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
    /// What drives the model: the field H (the fit is on M) or the flux
    /// density B (the fit is on H; needs --b-column or M).
    #[arg(long, value_enum, default_value = "field")]
    drive: DriveArg,
    /// Column of the samples' times, s, or `off` [default: `time_s` if present].
    #[arg(long, value_name = "NAME")]
    time_column: Option<String>,
    /// Column of each loop's frequency, Hz: the loop is one period of a
    /// periodic steady state, its samples equally spaced; or `off`
    /// [default: `freq_Hz` if present].
    #[arg(long, value_name = "NAME")]
    frequency_column: Option<String>,
    /// Column of each loop's temperature, or `off` [default: `T_K` (kelvin)
    /// or `temp_C` (celsius) if present].
    #[arg(long, value_name = "NAME")]
    temperature_column: Option<String>,
    /// Unit of --temperature-column.
    #[arg(long, value_enum, default_value = "kelvin")]
    temperature_unit: UnitArg,
    /// Dynamic terms to fit, added in this order (needs times or frequencies).
    #[arg(long, value_enum, value_delimiter = ',')]
    dynamic: Vec<TermArg>,
    /// Fit the temperature coefficients of Ms, a, alpha, k and c (needs loops
    /// at two temperatures or more).
    #[arg(long)]
    fit_temperature: bool,
    /// Fit the temperature coefficients of sigma and k_exc too.
    #[arg(long)]
    fit_dynamic_temperature: bool,
    /// Weight of each loop's energy error in the objective (--drive flux).
    #[arg(long, value_name = "W", default_value_t = 0.0)]
    energy_weight: f64,
    /// Lamination thickness (or rod radius), m, the dynamic field's sigma and
    /// epsilon are written for.
    #[arg(long, value_name = "D", default_value_t = ja_fit::material::DEFAULT_EDDY_SIZE)]
    eddy_size: f64,
    /// The eddy currents' cross-section.
    #[arg(long, value_enum, default_value = "lamination")]
    geometry: GeometryArg,
    /// Threads the loops are simulated on [default: the machine's cores].
    #[arg(long)]
    threads: Option<usize>,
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
        time_column: optional_column(&cli.time_column),
        frequency_column: optional_column(&cli.frequency_column),
        temperature_column: optional_column(&cli.temperature_column),
        temperature_unit: match cli.temperature_unit {
            UnitArg::Kelvin => ja_fit::data::TemperatureUnit::Kelvin,
            UnitArg::Celsius => ja_fit::data::TemperatureUnit::Celsius,
        },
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
    if cli.drive == DriveArg::Flux
        || !cli.dynamic.is_empty()
        || cli.fit_temperature
        || cli.fit_dynamic_temperature
        || cli.energy_weight != 0.0
    {
        return staged(&cli, &loops, curve);
    }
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
    write_outputs(&cli, &file)?;
    if let Some(png) = &cli.plot {
        report::plot_png(png, &loops, &result, &plot_title(&cli, result.curve))?;
    }
    package(&cli)
}

fn plot_title(cli: &Cli, curve: Curve) -> String {
    let input = cli.input.display().to_string();
    format!(
        "{} ({}): data vs Jiles-Atherton fit",
        cli.input
            .file_name()
            .map_or(input, |n| n.to_string_lossy().into_owned()),
        curve.name()
    )
}

/// The parameter file: where --output (or --fmu) says, else standard output.
fn params_path(cli: &Cli) -> Option<PathBuf> {
    match (&cli.output, &cli.fmu) {
        (Some(p), _) => Some(p.clone()),
        (None, Some(fmu)) => Some(fmu.with_extension("params.json")),
        (None, None) => None,
    }
}

fn write_outputs(cli: &Cli, file: &ja_parameter_file::ParameterFile) -> Result<(), String> {
    let text = file.to_json()?;
    let params_file = params_path(cli);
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
    Ok(())
}

/// Runs the packager after the fit when --fmu asks.
fn package(cli: &Cli) -> Result<(), String> {
    let params_file = params_path(cli);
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

/// The fit with a dynamic field, temperature coefficients or driven by the
/// flux: in stages (docs/ja-fit.md, "Dynamic, temperature and flux-driven fits").
fn staged(cli: &Cli, loops: &[ja_fit::Loop], curve: Curve) -> Result<(), String> {
    use ja_fit::material::Drive;
    use ja_fit::staged::{self, StagedOptions, Term};
    if !(cli.energy_weight.is_finite() && cli.energy_weight >= 0.0) {
        return Err(format!(
            "--energy-weight {}: must be finite and >= 0",
            cli.energy_weight
        ));
    }
    if !(cli.eddy_size.is_finite() && cli.eddy_size > 0.0) {
        return Err(format!(
            "--eddy-size {}: must be finite and > 0 (m)",
            cli.eddy_size
        ));
    }
    let drive = match cli.drive {
        DriveArg::Field => Drive::Field,
        DriveArg::Flux => Drive::Flux,
    };
    let mut opts = StagedOptions::new(drive, curve);
    opts.fixed_ms = cli.fix_ms;
    opts.temperature = cli.fit_temperature || cli.fit_dynamic_temperature;
    opts.dynamic_temperature = cli.fit_dynamic_temperature;
    opts.terms = cli
        .dynamic
        .iter()
        .map(|t| match t {
            TermArg::Eddy => Term::Eddy,
            TermArg::Relaxation => Term::Relaxation,
            TermArg::Excess => Term::Excess,
        })
        .collect();
    opts.energy_weight = cli.energy_weight;
    opts.eddy_size = cli.eddy_size;
    opts.geometry = match cli.geometry {
        GeometryArg::Lamination => ja_physics::dynamic::EddyGeometry::Lamination,
        GeometryArg::Rod => ja_physics::dynamic::EddyGeometry::Rod,
    };
    if let Some(n) = cli.restarts {
        opts.restarts = n.max(1);
    }
    if let Some(n) = cli.threads {
        opts.threads = n.max(1);
    }
    if opts.temperature {
        let temps: Vec<f64> = loops.iter().filter_map(|l| l.temperature).collect();
        if temps.len() < loops.len() {
            return Err(
                "--fit-temperature: every loop needs a temperature (--temperature-column)".into(),
            );
        }
        if temps.iter().all(|&t| t == temps[0]) {
            return Err(format!(
                "--fit-temperature: every loop is at {} K; the coefficients need loops at two temperatures or more",
                temps[0]
            ));
        }
    }
    let t0 = std::time::Instant::now();
    let mut report_stage = |s: &staged::Stage| {
        eprintln!(
            "stage {}: {} parameters, RMS of loop errors {:.3}% ({} simulations, {:.2} s)",
            s.name,
            s.parameters(),
            100.0 * (s.cost / loops.len() as f64).sqrt(),
            s.evaluations,
            s.seconds
        )
    };
    let stages = staged::fit_staged(loops, &opts, &mut report_stage).map_err(|e| e.to_string())?;
    let Some(last) = stages.last() else {
        return Err("the fit has no stage".into());
    };
    let material = last.material()?;
    let predictions = staged::predict_loops(last, loops, drive, opts.threads)?;
    let errors = staged::loop_errors(loops, &predictions, drive);
    for (l, e) in loops.iter().zip(&errors.per_loop) {
        eprintln!(
            "loop {}: {} points, {} {:.3}%",
            l.id,
            l.h.len(),
            errors.name,
            100.0 * e
        );
    }
    let seconds = t0.elapsed().as_secs_f64();
    let evaluations: usize = stages.iter().map(|s| s.evaluations).sum();
    eprintln!(
        "overall {} {:.3}% ({} parameters, {evaluations} simulations, {seconds:.2} s)",
        errors.name,
        100.0 * errors.overall,
        last.parameters()
    );
    let input = cli.input.display().to_string();
    let file = report::staged_file(
        &material,
        drive,
        loops,
        &errors,
        Some(&input),
        evaluations,
        seconds,
        cli.fix_ms.is_some(),
    );
    write_outputs(cli, &file)?;
    if let Some(png) = &cli.plot {
        let fits: Vec<(Vec<f64>, Vec<f64>)> = loops
            .iter()
            .zip(&predictions)
            .map(|(l, p)| match drive {
                Drive::Field => (l.h.clone(), p.clone()),
                Drive::Flux => {
                    let b = l.b();
                    let m = b
                        .iter()
                        .zip(p)
                        .map(|(b, h)| b / ja_physics::MU0 - h)
                        .collect();
                    (p.clone(), m)
                }
            })
            .collect();
        let (model, _) = last.local(None)?;
        report::plot_fits(
            png,
            loops,
            &fits,
            &errors.per_loop,
            errors.name,
            &plot_title(cli, model.curve),
        )?;
    }
    package(cli)
}
