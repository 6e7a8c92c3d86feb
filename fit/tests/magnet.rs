//! The MagNet benchmark's code (docs/ja-fit.md, "The MagNet benchmark") on
//! small synthetic files written here: the files' reading, the scores
//! against hand-computed values, bad files, the recovery of known
//! parameters from cycles they generate, and `ja-magnet` end to end.

use flate2::write::GzEncoder;
use flate2::Compression;
use ja_fit::magnet::{self, energy_error, loop_energy, read_cycles, sre, Cycle};
use ja_fit::material::{CurveSpec, Drive, Material};
use ja_fit::predict::Prepared;
use ja_fit::staged::{fit_staged, StagedOptions, Term};
use ja_fit::Loop;
use ja_physics::dynamic::{DynamicParams, EddyGeometry};
use ja_physics::temperature::{TemperatureCoefficients, TemperatureLaw};
use ja_physics::{Curve, RawParams, DEFAULT_TOLERANCE, MU0};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Samples per cycle, as in the MagNet files.
const SAMPLES: usize = 24;

/// A ferrite-like material with a temperature law and every dynamic term.
fn truth() -> Material {
    let (ms, a) = (3.5e5, 20.0);
    Material {
        params: RawParams {
            ms,
            a,
            alpha: 0.8 * a / ms,
            k: 12.0,
            c: 0.3,
        },
        curve: CurveSpec::Ising,
        dynamic: DynamicParams {
            sigma: 100.0,
            d: 1e-3,
            geometry: EddyGeometry::Lamination,
            k_exc: 2e-3,
            epsilon: 3e-5,
            tau: 2e-7,
        },
        law: TemperatureLaw {
            t_ref: 330.65,
            coefficients: TemperatureCoefficients {
                ms: -3e-3,
                k: -4e-3,
                ..TemperatureLaw::NONE.coefficients
            },
        },
    }
}

/// One period of B: a sine or a symmetric triangle of amplitude `peak`.
fn flux(peak: f64, triangle: bool) -> Vec<f64> {
    (0..SAMPLES)
        .map(|i| {
            let x = i as f64 / SAMPLES as f64;
            if triangle {
                // 0 -> peak -> 0 -> -peak -> 0 over the period.
                let u = (x + 0.25).fract();
                peak * (1.0 - 4.0 * (u - 0.5).abs())
            } else {
                peak * (std::f64::consts::TAU * x).sin()
            }
        })
        .collect()
}

/// The material's H for the flux `b` in periodic steady state.
fn response(material: &Material, b: &[f64], frequency: f64, temperature: f64) -> Vec<f64> {
    // The prepared loop takes B from H and M; any H with M = B/mu0 - H.
    let mut lp = Loop::from_flux("synthetic", vec![1.0; b.len()], b);
    lp.frequency = Some(frequency);
    lp.temperature = Some(temperature);
    let prepared = Prepared::new(&lp, Drive::Flux, true).expect("prepared");
    let local = material.at(Some(temperature)).expect("valid material");
    prepared
        .predict(&local, DEFAULT_TOLERANCE)
        .expect("simulates")
}

/// Cycles of `material` at two temperatures, three frequencies, two
/// amplitudes and two waveforms; every fourth is `test`.
fn synthetic_cycles(name: &str, material: &Material) -> Vec<Cycle> {
    let mut out = Vec::new();
    for t_c in [25.0, 90.0] {
        for f in [5e4, 1.5e5, 4e5] {
            for peak in [0.05, 0.15] {
                for triangle in [false, true] {
                    let b = flux(peak, triangle);
                    let t = t_c + magnet::CELSIUS_ZERO;
                    let h = response(material, &b, f, t);
                    out.push(Cycle {
                        material: name.to_string(),
                        id: out.len().to_string(),
                        frequency: f,
                        temperature: t,
                        b,
                        h,
                        test: out.len() % 4 == 3,
                    });
                }
            }
        }
    }
    out
}

/// The CSV text of cycles in the MagNet layout.
fn csv_text(cycles: &[Cycle]) -> String {
    let mut s = String::from("material,cycle,index,freq_Hz,temp_C,B_T,H_A_per_m,split\n");
    for c in cycles {
        for (i, (b, h)) in c.b.iter().zip(&c.h).enumerate() {
            s += &format!(
                "{},{},{i},{:?},{:?},{:?},{:?},{}\n",
                c.material,
                c.id,
                c.frequency,
                c.temperature - magnet::CELSIUS_ZERO,
                b,
                h,
                if c.test { "test" } else { "train" }
            );
        }
    }
    s
}

/// A fresh directory for this test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ja-magnet-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn write_gz(path: &Path, text: &str) {
    let mut e = GzEncoder::new(Vec::new(), Compression::default());
    e.write_all(text.as_bytes()).expect("compresses");
    std::fs::write(path, e.finish().expect("compresses")).expect("writes");
}

#[test]
fn a_written_file_reads_back_cycle_by_cycle() {
    let cycles = synthetic_cycles("X1", &truth());
    let dir = scratch("roundtrip");
    let path = dir.join("x1.csv.gz");
    // Rows shuffled within the file: the reader orders by index.
    let text = csv_text(&cycles);
    let mut lines: Vec<&str> = text.lines().collect();
    lines[1..].reverse();
    write_gz(&path, &(lines.join("\n") + "\n"));
    let read = read_cycles(&path).expect("reads");
    assert_eq!(read.len(), cycles.len());
    let mut read = read;
    read.sort_by_key(|c| c.id.parse::<usize>().unwrap_or(0));
    for (r, c) in read.iter().zip(&cycles) {
        assert_eq!(r.material, "X1");
        assert_eq!(r.id, c.id);
        assert_eq!(r.test, c.test);
        assert_eq!(r.frequency, c.frequency);
        assert!((r.temperature - c.temperature).abs() < 1e-9);
        assert_eq!(r.b, c.b, "cycle {}", c.id);
        assert_eq!(r.h, c.h, "cycle {}", c.id);
    }
    // The same text uncompressed.
    let plain = dir.join("x1.csv");
    std::fs::write(&plain, &text).expect("writes");
    assert_eq!(read_cycles(&plain).expect("reads").len(), cycles.len());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scores_match_hand_computed_values() {
    // A square loop: B 0 -> 1 -> 0 -> -1, H +1 on the rise, -1 on the fall.
    let b = [0.0, 1.0, 0.0, -1.0];
    let h = [1.0, 1.0, -1.0, -1.0];
    // Trapezoids: 0.5(1+1)(1-0) + 0.5(1-1)(0-1) + 0.5(-1-1)(-1-0) + 0.5(-1+1)(0+1) = 1 + 0 + 1 + 0.
    assert_eq!(loop_energy(&b, &h), 2.0);
    // Twice the field: twice the area, energy error +100%.
    let h2: Vec<f64> = h.iter().map(|v| 2.0 * v).collect();
    assert_eq!(energy_error(&h2, &h, &b), 1.0);
    // SRE: RMS of the error [1,1,1,1]*1 over RMS of H (1).
    assert_eq!(sre(&h2, &h), 1.0);
    let off = [1.5, 1.0, -1.0, -1.0];
    // sqrt(0.25/4) / 1.
    assert!((sre(&off, &h) - 0.25).abs() < 1e-15);
    // p95 of 1..=21 at rank 0.95*20 = 19: the 20th value.
    let v: Vec<f64> = (1..=21).map(f64::from).collect();
    assert_eq!(magnet::quantile(&v, 0.95), 20.0);
}

/// The error `read_cycles` gives for a file of this text.
fn error_of(name: &str, text: &str, gzip: bool) -> String {
    let dir = scratch(name);
    let path = dir.join(if gzip { "bad.csv.gz" } else { "bad.csv" });
    if gzip {
        write_gz(&path, text);
    } else {
        std::fs::write(&path, text).expect("writes");
    }
    let e = read_cycles(&path).expect_err("refused");
    std::fs::remove_dir_all(&dir).ok();
    e
}

#[test]
fn bad_files_are_refused_with_what_is_wrong() {
    let good = csv_text(&synthetic_cycles("X1", &truth())[..2]);
    let header_without_split = "material,cycle,index,freq_Hz,temp_C,B_T,H_A_per_m\n";
    let cases: Vec<(&str, String, bool, &str)> = vec![
        (
            "missing",
            header_without_split.to_string() + "X1,0,0,1e5,25,0.1,10\n",
            true,
            "no column 'split'",
        ),
        (
            "nan",
            good.lines()
                .enumerate()
                .map(|(i, l)| {
                    if i == 3 {
                        let mut f: Vec<&str> = l.split(',').collect();
                        f[5] = "NaN";
                        f.join(",")
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n"),
            true,
            "column 'B_T': 'NaN' is not a finite number",
        ),
        (
            "split",
            good.replacen(",train\n", ",validation\n", 1),
            true,
            "'validation' is neither 'train' nor 'test'",
        ),
        ("empty", String::new(), true, "the file is empty"),
        ("empty_plain", String::new(), false, "the file is empty"),
    ];
    for (name, text, gzip, want) in cases {
        let e = error_of(name, &text, gzip);
        assert!(e.contains(want), "{name}: {e}");
    }

    // A cycle with one sample fewer than the material's others.
    let mut lines: Vec<&str> = good.lines().collect();
    lines.pop();
    let e = error_of("count", &(lines.join("\n") + "\n"), true);
    assert!(
        e.contains("23 samples, but the material's first cycle has 24"),
        "{e}"
    );
    // A cycle missing an index in the middle.
    let mut lines: Vec<&str> = good.lines().collect();
    lines.remove(5);
    let e = error_of("gap", &(lines.join("\n") + "\n"), true);
    assert!(e.contains("its indices are not 0..23 each once"), "{e}");

    // Named .gz, not gzip; and a truncated gzip stream.
    let dir = scratch("gzip");
    let path = dir.join("plain.csv.gz");
    std::fs::write(&path, &good).expect("writes");
    let e = read_cycles(&path).expect_err("refused");
    assert!(e.contains("named .gz but not gzip-compressed"), "{e}");
    let mut enc = GzEncoder::new(Vec::new(), Compression::default());
    enc.write_all(good.as_bytes()).expect("compresses");
    let full = enc.finish().expect("compresses");
    std::fs::write(&path, &full[..full.len() / 2]).expect("writes");
    let e = read_cycles(&path).expect_err("refused");
    assert!(e.contains("not a valid gzip stream"), "{e}");
    let e = read_cycles(&dir.join("absent.csv.gz")).expect_err("refused");
    assert!(e.contains("cannot read"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The largest relative difference of the parameters that set the
/// prediction, at both temperatures: Ms, a, alpha, k, c and the dynamic
/// coefficients k_e, k_x, k_2, tau.
fn worst_difference(fitted: &Material, truth: &Material) -> (String, f64) {
    let mut worst = (String::new(), 0.0f64);
    for t in [298.15, 363.15] {
        let (m, l) = fitted.at(Some(t)).expect("valid");
        let (mt, lt) = truth.at(Some(t)).expect("valid");
        let (p, q) = (m.params, mt.params);
        for (name, x, y) in [
            ("Ms", p.ms(), q.ms()),
            ("a", p.a(), q.a()),
            ("alpha", p.alpha(), q.alpha()),
            ("k", p.k(), q.k()),
            ("c", p.c(), q.c()),
            ("k_e", l.eddy(), lt.eddy()),
            ("k_x", l.excess(), lt.excess()),
            ("k_2", l.second(), lt.second()),
            ("tau", l.tau(), lt.tau()),
        ] {
            let d = ((x - y) / y).abs();
            println!(
                "{name} at {t} K: {x:e} vs {y:e} ({:+.3}%)",
                100.0 * (x - y) / y
            );
            if d > worst.1 {
                worst = (format!("{name} at {t} K: {x:e} vs {y:e}"), d);
            }
        }
    }
    worst
}

/// Recovery: the train cycles of a known material are fitted back to its
/// parameters (static, temperature coefficients of Ms and k, and every
/// dynamic term) within 0.01%, and the test cycles are predicted within 0.1%
/// SRE.
#[test]
fn recovers_the_parameters_of_synthetic_cycles() {
    let truth = truth();
    let cycles = synthetic_cycles("X1", &truth);
    let train: Vec<Loop> = cycles
        .iter()
        .filter(|c| !c.test)
        .map(Cycle::to_loop)
        .collect();
    let mut opts = StagedOptions::new(Drive::Flux, Curve::Ising);
    opts.temperature = true;
    opts.terms = vec![Term::Eddy, Term::Relaxation, Term::Excess];
    opts.max_evaluations = 400;
    let stages = fit_staged(&train, &opts, &mut |s| {
        println!(
            "{}: cost {:e}, {} evaluations, {} Jacobians",
            s.name, s.cost, s.evaluations, s.jacobians
        )
    })
    .expect("fits");
    let last = stages.last().expect("a stage");
    let fitted = last.material().expect("linear law");
    let (what, d) = worst_difference(&fitted, &truth);
    println!("worst parameter difference {:.4}%: {what}", 100.0 * d);
    assert!(d < 1e-4, "{:.4}%: {what}", 100.0 * d);
    let test: Vec<&Cycle> = cycles.iter().filter(|c| c.test).collect();
    let loops: Vec<Loop> = test.iter().map(|c| c.to_loop()).collect();
    let predicted = ja_fit::staged::predict_loops(last, &loops, Drive::Flux, 1).expect("predicts");
    let scores = magnet::score(&test, &predicted);
    println!("test scores {scores:?}");
    assert!(scores.mean_sre < 1e-3, "{scores:?}");
    // Each added stage fits the train cycles at least as well as the last.
    for w in stages.windows(2) {
        assert!(
            w[1].cost <= w[0].cost * (1.0 + 1e-9),
            "{} after {}",
            w[1].name,
            w[0].name
        );
    }
}

#[test]
fn ja_magnet_prints_each_stage_and_the_material_line_last() {
    let dir = scratch("cli");
    let path = dir.join("two.csv.gz");
    let mut cycles = synthetic_cycles("X1", &truth());
    // A second material: the same cycles, Ms 10% higher.
    let mut other = truth();
    other.params = RawParams {
        ms: 1.1 * other.params.ms,
        ..other.params
    };
    cycles.extend(synthetic_cycles("X2", &other));
    write_gz(&path, &csv_text(&cycles));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ja-magnet"))
        .arg(&path)
        .args(["--terms", "eddy,excess", "--max-evaluations", "60"])
        .args(["--dynamic-temperature", "false", "--energy-weight", "0"])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for m in ["X1", "X2"] {
        let lines: Vec<&str> = stdout.lines().filter(|l| l.starts_with(m)).collect();
        let stages: Vec<&str> = ["static", "+ temperature", "+ eddy", "+ excess"]
            .into_iter()
            .filter(|s| lines.iter().any(|l| l.starts_with(&format!("{m} {s} "))))
            .collect();
        assert_eq!(stages.len(), 4, "{m}: {stdout}");
        let last = lines.last().expect("lines");
        assert!(
            last.starts_with(&format!(
                "{m}: train 18 cycles, test 6 cycles, parameters 12, mean SRE "
            )) && last.contains("%, p95 SRE ")
                && last.contains("%, mean |energy error| ")
                && last.ends_with('%'),
            "{last}"
        );
    }
    // A bad file: a clear error, no panic.
    let bad = dir.join("bad.csv.gz");
    std::fs::write(&bad, "not gzip").expect("writes");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ja-magnet"))
        .arg(&bad)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("not gzip-compressed"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_synthetic_flux_is_what_it_says() {
    // Independent of the code under test: the waveforms' own values.
    let tri = flux(0.1, true);
    assert!(
        (tri[0]).abs() < 1e-12 && (tri[6] - 0.1).abs() < 1e-12 && (tri[18] + 0.1).abs() < 1e-12
    );
    let sine = flux(0.1, false);
    assert!((sine[6] - 0.1).abs() < 1e-12);
    // M = B/mu0 - H of a loop built from B.
    let lp = Loop::from_flux("x", vec![2.0; 24], &sine);
    assert!((lp.m[6] - (0.1 / MU0 - 2.0)).abs() < 1e-6);
}
