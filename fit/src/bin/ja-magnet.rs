//! `ja-magnet`: the dynamic-loop benchmark (docs/ja-fit.md, "The MagNet
//! benchmark"). Per material of the files: fits one parameter set on the
//! `train` cycles, predicts each `test` cycle's H from its B alone in
//! periodic steady state, and prints the scores of each stage of the fit
//! and, last, the material's line.

use clap::{Parser, ValueEnum};
use ja_fit::magnet::{self, Cycle};
use ja_fit::material::Drive;
use ja_fit::parametrize::Law;
use ja_fit::staged::{self, Stage, StagedOptions, Term};
use ja_physics::Curve;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum CurveArg {
    Ising,
    Langevin,
    Anisotropic,
    Mixed,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum LawArg {
    /// The FMU's: linear in the parameters.
    Linear,
    /// Linear in ln Ms, ln a, logit of alpha's fraction, ln k, logit c
    /// (for comparison; not what the FMU computes).
    Transformed,
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
enum TermArg {
    Eddy,
    Relaxation,
    Excess,
}

/// Fit one parameter set per material on the train cycles and score the
/// prediction of the test cycles from B alone.
#[derive(Debug, Parser)]
#[command(name = "ja-magnet", version)]
struct Cli {
    /// Files of cycles (CSV, gzip-compressed if named .gz) with the columns
    /// material, cycle, index, freq_Hz, temp_C, B_T, H_A_per_m, split.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Anhysteretic curve.
    #[arg(long, value_enum, default_value = "ising")]
    curve: CurveArg,
    /// The dynamic terms, added in this order.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "eddy,relaxation,excess"
    )]
    terms: Vec<TermArg>,
    /// Fit temperature coefficients of the static parameters.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    temperature: bool,
    /// Fit the temperature coefficients of k_e and k_exc too.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    dynamic_temperature: bool,
    /// The weight of the cycles' energy errors in the objective of a last
    /// stage (0: none; the default is the weight of the measured table of
    /// docs/ja-fit.md).
    #[arg(long, default_value_t = 0.35)]
    energy_weight: f64,
    /// The temperature law.
    #[arg(long, value_enum, default_value = "linear")]
    law: LawArg,
    /// Fit on every n-th train cycle only (1: all).
    #[arg(long, default_value_t = 1)]
    train_every: usize,
    /// Largest number of residual evaluations per stage.
    #[arg(long, default_value_t = 120)]
    max_evaluations: usize,
    /// Starting points of the static stage.
    #[arg(long, default_value_t = 4)]
    restarts: usize,
    /// Threads (default: the machine's cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Only these materials.
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Write each material's parameter file here (MATERIAL.json).
    #[arg(long)]
    parameters: Option<PathBuf>,
    /// Print each stage's objective and coordinates.
    #[arg(long)]
    verbose: bool,
    /// Print the final model's test scores by frequency, peak flux density
    /// and temperature.
    #[arg(long)]
    breakdown: bool,
    /// Also fit the same model (without temperature law) to each of this many
    /// test cycles alone, evenly spread, and score it on that cycle: the
    /// floor of the model's form, with which one parameter set compares.
    #[arg(long, default_value_t = 0)]
    per_cycle: usize,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ja-magnet: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), String> {
    if !(cli.energy_weight.is_finite() && cli.energy_weight >= 0.0) {
        return Err(format!(
            "--energy-weight {}: must be finite and >= 0",
            cli.energy_weight
        ));
    }
    if cli.train_every == 0 {
        return Err("--train-every must be at least 1".into());
    }
    let mut cycles = Vec::new();
    for f in &cli.files {
        cycles.extend(magnet::read_cycles(f)?);
    }
    for material in magnet::materials(&cycles) {
        if cli.only.as_ref().is_some_and(|o| !o.contains(&material)) {
            continue;
        }
        let mine: Vec<&Cycle> = cycles.iter().filter(|c| c.material == material).collect();
        bench_material(&cli, &material, &mine)?;
    }
    Ok(())
}

fn bench_material(cli: &Cli, material: &str, cycles: &[&Cycle]) -> Result<(), String> {
    let train: Vec<&Cycle> = cycles.iter().copied().filter(|c| !c.test).collect();
    let test: Vec<&Cycle> = cycles.iter().copied().filter(|c| c.test).collect();
    if train.is_empty() || test.is_empty() {
        return Err(format!(
            "{material}: {} train and {} test cycles; both are needed",
            train.len(),
            test.len()
        ));
    }
    let fitted: Vec<ja_fit::Loop> = train
        .iter()
        .step_by(cli.train_every)
        .map(|c| c.to_loop())
        .collect();
    let test_loops: Vec<ja_fit::Loop> = test.iter().map(|c| c.to_loop()).collect();
    let curve = match cli.curve {
        CurveArg::Ising => Curve::Ising,
        CurveArg::Langevin => Curve::Langevin,
        CurveArg::Anisotropic => ja_fit::anisotropic_family(false),
        CurveArg::Mixed => ja_fit::anisotropic_family(true),
    };
    let mut opts = StagedOptions::new(Drive::Flux, curve);
    opts.temperature = cli.temperature;
    opts.terms = cli
        .terms
        .iter()
        .map(|t| match t {
            TermArg::Eddy => Term::Eddy,
            TermArg::Relaxation => Term::Relaxation,
            TermArg::Excess => Term::Excess,
        })
        .collect();
    opts.dynamic_temperature = cli.dynamic_temperature;
    opts.energy_weight = cli.energy_weight;
    opts.law = match cli.law {
        LawArg::Linear => Law::Linear,
        LawArg::Transformed => Law::Transformed,
    };
    opts.max_evaluations = cli.max_evaluations;
    opts.restarts = cli.restarts;
    if let Some(n) = cli.threads {
        opts.threads = n.max(1);
    }
    let threads = opts.threads;
    println!(
        "{material}: fitting {} of {} train cycles ({} threads)",
        fitted.len(),
        train.len(),
        threads
    );
    let t0 = Instant::now();
    let mut report = |s: &Stage| {
        let scores = staged::predict_loops(s, &test_loops, Drive::Flux, threads)
            .map(|p| magnet::score(&test, &p));
        match scores {
            Ok(sc) => println!(
                "{material} {:<36} parameters {:>2}: test mean SRE {:.2}%, p95 SRE {:.2}%, mean |energy error| {:.2}%  (stage {:.1} s, {} evaluations, {} Jacobians; {:.1} s so far)",
                s.name,
                s.parameters(),
                100.0 * sc.mean_sre,
                100.0 * sc.p95_sre,
                100.0 * sc.mean_abs_energy_error,
                s.seconds,
                s.evaluations,
                s.jacobians,
                t0.elapsed().as_secs_f64()
            ),
            Err(e) => println!("{material} {}: cannot predict the test cycles: {e}", s.name),
        }
        if cli.verbose {
            let names = s.parametrization.names();
            let values: Vec<String> = names
                .iter()
                .zip(&s.x)
                .map(|(n, v)| format!("{n} {v:.4}"))
                .collect();
            println!("    cost {:.5}; {}", s.cost, values.join(", "));
        }
    };
    let stages = staged::fit_staged(&fitted, &opts, &mut report).map_err(|e| e.to_string())?;
    let fit_seconds = t0.elapsed().as_secs_f64();
    let last = stages.last().ok_or("no stage")?;
    let prediction = staged::predict_loops(last, &test_loops, Drive::Flux, threads)?;
    let scores = magnet::score(&test, &prediction);
    if let Some(dir) = &cli.parameters {
        match last.material() {
            Ok(m) => {
                let file = ja_fit::report::material_file(&m, Drive::Flux);
                let path = dir.join(format!("{material}.json"));
                std::fs::write(&path, file.to_json()? + "\n")
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            Err(e) => eprintln!("{material}: no parameter file: {e}"),
        }
    }
    if cli.breakdown {
        for (group, sc) in magnet::breakdown(&test, &prediction) {
            println!(
                "{material} {group:<16} {:>4} test cycles: mean SRE {:.2}%, p95 SRE {:.2}%, mean |energy error| {:.2}%",
                sc.cycles,
                100.0 * sc.mean_sre,
                100.0 * sc.p95_sre,
                100.0 * sc.mean_abs_energy_error
            );
        }
    }
    if cli.per_cycle > 0 {
        per_cycle_floor(cli, material, &test, &prediction, &opts)?;
    }
    println!("{material}: fit {fit_seconds:.1} s");
    println!(
        "{}",
        magnet::result_line(material, train.len(), &scores, last.parameters())
    );
    Ok(())
}

/// The model fitted to single test cycles (no temperature law, no energy
/// term): its in-sample scores against the one parameter set's on the same
/// cycles.
fn per_cycle_floor(
    cli: &Cli,
    material: &str,
    test: &[&Cycle],
    prediction: &[Vec<f64>],
    opts: &StagedOptions,
) -> Result<(), String> {
    let stride = test.len().div_ceil(cli.per_cycle).max(1);
    let mut one = opts.clone();
    one.temperature = false;
    one.dynamic_temperature = false;
    one.energy_weight = 0.0;
    let t0 = Instant::now();
    let (mut picked, mut alone, mut global) = (Vec::new(), Vec::new(), Vec::new());
    for (c, p) in test.iter().zip(prediction).step_by(stride) {
        let l = c.to_loop();
        let Ok(stages) = staged::fit_staged(std::slice::from_ref(&l), &one, &mut |_| {}) else {
            continue;
        };
        let Some(last) = stages.last() else { continue };
        let Ok(mut own) = staged::predict_loops(last, std::slice::from_ref(&l), Drive::Flux, 1)
        else {
            continue;
        };
        picked.push(*c);
        alone.push(own.remove(0));
        global.push(p.clone());
    }
    let (a, g) = (
        magnet::score(&picked, &alone),
        magnet::score(&picked, &global),
    );
    println!(
        "{material} per-cycle fits of {} test cycles ({:.1} s): each alone mean SRE {:.2}%, p95 {:.2}%, mean |energy error| {:.2}%; one parameter set on the same cycles {:.2}%, {:.2}%, {:.2}%",
        a.cycles,
        t0.elapsed().as_secs_f64(),
        100.0 * a.mean_sre,
        100.0 * a.p95_sre,
        100.0 * a.mean_abs_energy_error,
        100.0 * g.mean_sre,
        100.0 * g.p95_sre,
        100.0 * g.mean_abs_energy_error
    );
    Ok(())
}
