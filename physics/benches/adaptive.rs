//! The adaptive compensator in co-simulation with an actuator of its own,
//! changing parameters (tests/common/cosim.rs has the wiring: two FMU
//! instances' steps, the actuator's measured M plus Gaussian noise of 0.5 %
//! of Ms fed back one step later), on a 1 Hz demand of 0.85 Ms (triangle
//! and sine) at 1000 steps per period, paper parameters, Ising curve:
//!
//! 1. drift: the actuator's Ms falls 5 % and its a rises 5 % linearly over
//!    60 periods;
//! 2. wrong start: the actuator's Ms +5 %, a -8 %, k +20 % from the start
//!    (estimating Ms and a, the default, and Ms, a and k);
//! 3. no harm: the exact actuator, with noise, over 100 periods;
//! 4. no excitation: u_d held for 100 periods' time in the middle of the
//!    triangle, then the triangle again; and triangles of 1 % and 5 % of Ms;
//! 5. the cost of one communication step of the compensator with and without
//!    adaptation, on the same inputs;
//!
//! and a sensor with a zero error of 1 % of Ms, with the offset estimated
//! and not.
//!
//! Tracking errors are the largest |M - u_d| of each period in % of the
//! amplitude, M the actuator's response to the command for u_d. The goals:
//! (1) <= 0.5 % from the 5th period on; (2) Ms and a within 0.5 % of the
//! actuator's within 10 periods, the tracking error then <= 0.3 %; (3) no
//! worse than without adaptation by more than 0.05 %, the estimates within
//! 0.2 % of nominal; (4) the estimates unchanged while u_d is constant, no
//! jump in v when it resumes. A last table repeats the goals' numbers over
//! five noise seeds.
//!
//! Run: `cargo bench -p ja-physics --bench adaptive`. Prints numbers;
//! asserts nothing. `ADAPTIVE_SEEDS=0` skips the seeds' table.
//!
//! For instruction counts, `ADAPTIVE_ONCE=off|on|none` runs the compensator
//! alone once on the recorded inputs of scenario 3 (100 000 steps) with
//! adaptation off or on (`none`: only records them) and prints nothing:
//!   cargo bench -p ja-physics --bench adaptive --no-run, then
//!   ADAPTIVE_ONCE=on valgrind --tool=callgrind target/release/deps/adaptive-<hash>
//! per step: (count - count of `none`) / 100 000.

#[path = "../tests/common/cosim.rs"]
mod cosim;

use cosim::{errors_per_period, estimate_errors, within_from, Record, Run, Wave};
use ja_physics::adaptive::{AdaptSettings, Adaptive, Estimated, ParameterSet};
use ja_physics::{Curve, Inverse, Model, RawParams, DEFAULT_FIELD_LIMIT, DEFAULT_TOLERANCE, PAPER};
use std::hint::black_box;
use std::time::Instant;

const STEPS: usize = 1000;
const AMPLITUDE: f64 = 0.85 * PAPER.ms;
const NOISE: f64 = 0.005 * PAPER.ms;
/// Where the hold of scenario 4 begins (a quarter of the way up: u_d =
/// 0.5 of the amplitude, rising) and how long it lasts, s.
const HOLD: (f64, f64) = (5.125, 100.0);

fn drift(t: f64) -> RawParams {
    let s = (t / 60.0).min(1.0);
    RawParams {
        ms: PAPER.ms * (1.0 - 0.05 * s),
        a: PAPER.a * (1.0 + 0.05 * s),
        ..PAPER
    }
}

fn wrong_start(_: f64) -> RawParams {
    RawParams {
        ms: PAPER.ms * 1.05,
        a: PAPER.a * 0.92,
        k: PAPER.k * 1.2,
        ..PAPER
    }
}

fn exact(_: f64) -> RawParams {
    PAPER
}

/// The default settings estimating `parameters`, with the changes of
/// `ADAPTIVE_SETTINGS` (`name=value,...`: time_constant, max_step, min_step,
/// resolution, significance, prior, drift_rate; offset=0|1,
/// drift=0|1), by which the
/// defaults were chosen.
fn settings(parameters: &[Estimated]) -> AdaptSettings {
    let mut s = AdaptSettings::new(PAPER.ms);
    s.parameters = ParameterSet::of(parameters);
    let changes = std::env::var("ADAPTIVE_SETTINGS").unwrap_or_default();
    for change in changes.split(',').filter(|c| !c.is_empty()) {
        let (name, value) = change.split_once('=').unwrap_or((change, ""));
        let value: f64 = value
            .parse()
            .unwrap_or_else(|_| panic!("ADAPTIVE_SETTINGS: {change:?} is not name=number"));
        let field = match name {
            "time_constant" => &mut s.time_constant,
            "max_step" => &mut s.max_step,
            "min_step" => &mut s.min_step,
            "resolution" => &mut s.resolution,
            "significance" => &mut s.significance,
            "prior" => &mut s.prior,
            "drift_rate" => &mut s.drift_rate,
            "offset" => {
                s.offset = value != 0.0;
                continue;
            }
            "drift" => {
                s.drift = value != 0.0;
                continue;
            }
            other => panic!("ADAPTIVE_SETTINGS: unknown setting {other:?}"),
        };
        *field = value;
    }
    s.check()
        .unwrap_or_else(|e| panic!("ADAPTIVE_SETTINGS: {e}"));
    s
}

fn run(
    actuator: fn(f64) -> RawParams,
    demand: Box<dyn Fn(f64) -> f64>,
    seconds: usize,
    seed: u64,
    adapt: Option<AdaptSettings>,
) -> Vec<Record> {
    Run {
        curve: Curve::Ising,
        nominal: PAPER,
        actuator: Box::new(actuator),
        demand,
        steps_per_second: STEPS,
        seconds,
        noise: NOISE,
        offset: 0.0,
        seed,
        tolerance: DEFAULT_TOLERANCE,
        adapt,
    }
    .run()
}

fn periodic(wave: Wave) -> Box<dyn Fn(f64) -> f64> {
    Box::new(move |t| AMPLITUDE * wave.at(t))
}

fn held(wave: Wave) -> Box<dyn Fn(f64) -> f64> {
    Box::new(move |t: f64| {
        let (start, span) = HOLD;
        let t = if t < start {
            t
        } else if t < start + span {
            start
        } else {
            t - span
        };
        AMPLITUDE * wave.at(t)
    })
}

fn max_from(errors: &[f64], first: usize) -> f64 {
    errors.iter().skip(first).fold(0.0, |m, &e| m.max(e))
}

fn pct(x: f64) -> String {
    format!("{:.3}", 100.0 * x)
}

/// Numbers of one seed's scenarios, for the table over seeds.
#[derive(Clone, Copy)]
struct Goals {
    drift: f64,
    wrong_within: Option<usize>,
    wrong_after: f64,
    harm: f64,
    harm_estimates: f64,
    hold_moved: f64,
}

fn scenarios(seed: u64, print: bool) -> Vec<(Wave, Goals)> {
    let mut out = Vec::new();
    for wave in [Wave::Triangle, Wave::Sine] {
        let name = wave.name();
        // 1. Drift.
        let off = run(drift, periodic(wave), 60, seed, None);
        let on = run(
            drift,
            periodic(wave),
            60,
            seed,
            Some(settings(&[Estimated::Ms, Estimated::A])),
        );
        let (e_off, e_on) = (
            errors_per_period(&off, STEPS, AMPLITUDE),
            errors_per_period(&on, STEPS, AMPLITUDE),
        );
        if print {
            println!("\n1. drift, {name}: max tracking error per period, % of the amplitude, and the estimates' errors, %");
            println!(
                "{:>6} {:>9} {:>9} {:>8} {:>8}",
                "period", "without", "with", "Ms", "a"
            );
            let est = estimate_errors(&on, STEPS, &[Estimated::Ms, Estimated::A]);
            for i in (0..60).filter(|i| i % 5 == 0 || *i < 5 || *i == 59) {
                println!(
                    "{i:>6} {:>9} {:>9} {:>8} {:>8}",
                    pct(e_off[i]),
                    pct(e_on[i]),
                    pct(est[i][0]),
                    pct(est[i][1])
                );
            }
            println!(
                "from the 5th period on: without {} %, with {} % (goal <= 0.5 %)",
                pct(max_from(&e_off, 5)),
                pct(max_from(&e_on, 5))
            );
        }
        let drift_goal = max_from(&e_on, 5);

        // 2. Wrong start.
        let mut wrong = (None, 0.0);
        for parameters in [
            &[Estimated::Ms, Estimated::A][..],
            &[Estimated::Ms, Estimated::A, Estimated::K][..],
        ] {
            let off = run(wrong_start, periodic(wave), 30, seed, None);
            let on = run(
                wrong_start,
                periodic(wave),
                30,
                seed,
                Some(settings(parameters)),
            );
            let (e_off, e_on) = (
                errors_per_period(&off, STEPS, AMPLITUDE),
                errors_per_period(&on, STEPS, AMPLITUDE),
            );
            let est = estimate_errors(&on, STEPS, parameters);
            let ms_a: Vec<Vec<f64>> = est.iter().map(|e| e[..2].to_vec()).collect();
            let within = within_from(&ms_a, 0.005);
            let after = within.map_or(f64::NAN, |w| max_from(&e_on, w.max(1)));
            let names: Vec<&str> = parameters.iter().map(|p| p.name()).collect();
            if print {
                println!("\n2. wrong start, {name}, estimating {}: tracking error and the estimates' errors per period, %", names.join(", "));
                print!("{:>6} {:>9} {:>9}", "period", "without", "with");
                for n in &names {
                    print!(" {n:>8}");
                }
                println!();
                for i in (0..30).filter(|i| *i < 12 || i % 5 == 4) {
                    print!("{i:>6} {:>9} {:>9}", pct(e_off[i]), pct(e_on[i]));
                    for x in &est[i] {
                        print!(" {:>8}", pct(*x));
                    }
                    println!();
                }
                match within {
                    Some(w) => println!(
                        "Ms and a within 0.5 % from period {w} on (goal: within 10); tracking error from then on {} % (goal <= 0.3 %)",
                        pct(after)
                    ),
                    None => println!("Ms and a not within 0.5 % by the end"),
                }
                let last = on.last().expect("a run");
                println!(
                    "final estimates: Ms {:.5e} (actuator {:.5e}), a {:.5e} ({:.5e}), k {:.5e} ({:.5e})",
                    last.estimates.ms, last.truth.ms, last.estimates.a, last.truth.a, last.estimates.k, last.truth.k
                );
            }
            if parameters.len() == 3 {
                wrong = (within, after);
            }
        }

        // 3. No harm.
        let off = run(exact, periodic(wave), 100, seed, None);
        let on = run(
            exact,
            periodic(wave),
            100,
            seed,
            Some(settings(&[Estimated::Ms, Estimated::A])),
        );
        let (e_off, e_on) = (
            errors_per_period(&off, STEPS, AMPLITUDE),
            errors_per_period(&on, STEPS, AMPLITUDE),
        );
        let worse = e_off
            .iter()
            .zip(&e_on)
            .fold(f64::NEG_INFINITY, |m, (a, b)| m.max(b - a));
        if std::env::var("SC3").is_ok() {
            let worst = e_on
                .iter()
                .enumerate()
                .fold((0, 0.0), |m, (i, &x)| if x > m.1 { (i, x) } else { m });
            println!(
                "SC3 seed {seed} {name}: worst period {} {} %; periods 0..6: {:?}; max from 5: {}",
                worst.0,
                pct(worst.1),
                e_on[..6].iter().map(|x| pct(*x)).collect::<Vec<_>>(),
                pct(max_from(&e_on, 5))
            );
        }
        let est = estimate_errors(&on, STEPS, &[Estimated::Ms, Estimated::A]);
        let est_max = est.iter().flatten().fold(0.0f64, |m, &x| m.max(x));
        if print {
            println!(
                "\n3. no harm, {name}, 100 periods: max tracking error without {} %, with {} %; worst period's excess {} % (goal <= 0.05 %); estimates within {} % of nominal (goal <= 0.2 %)",
                pct(max_from(&e_off, 0)), pct(max_from(&e_on, 0)), pct(worse), pct(est_max)
            );
        }

        // 4. No excitation.
        let mut hold_moved = 0.0;
        if wave == Wave::Triangle {
            let s = settings(&[Estimated::Ms, Estimated::A]);
            let mut track = Vec::new();
            let records = Run {
                curve: Curve::Ising,
                nominal: PAPER,
                actuator: Box::new(|_| RawParams {
                    ms: PAPER.ms * 1.05,
                    a: PAPER.a * 0.92,
                    ..PAPER
                }),
                demand: held(wave),
                steps_per_second: STEPS,
                seconds: 115,
                noise: NOISE,
                offset: 0.0,
                seed,
                tolerance: DEFAULT_TOLERANCE,
                adapt: Some(s),
            }
            .run_with(|_, c| track.push((c.estimates(), c.last_update().map(|u| u.fresh))));
            let first = (HOLD.0 * STEPS as f64).round() as usize;
            let last = first + (HOLD.1 * STEPS as f64).round() as usize;
            // The first step of the hold moves to the held demand; the
            // next pairs the measurement with that move's point (still a
            // new point); from then on nothing is fresh.
            let at = track[first + 1].0;
            hold_moved = track[first + 1..last]
                .iter()
                .map(|(e, _)| (e.ms - at.ms).abs().max((e.a - at.a).abs()))
                .fold(0.0, f64::max);
            let dv = |k: usize| (records[k].v - records[k - 1].v).abs();
            let before = (first - 20..first).map(dv).fold(0.0, f64::max);
            let after = (last..last + 20).map(dv).fold(0.0, f64::max);
            let e = errors_per_period(&records, STEPS, AMPLITUDE);
            if print {
                println!(
                    "\n4. no excitation: u_d held at {:.4e} A/m from t = {} s for {} s (actuator Ms +5 %, a -8 %): the estimates moved by {:e} A/m while it was held (goal 0); v held at {:.6e} A/m; the largest |dv| of a step in the 20 steps before the hold {:.1} A/m, in the 20 after it {:.1} A/m; tracking error in the period after the hold {} %",
                    records[first].u_d, HOLD.0, HOLD.1, hold_moved, records[last - 1].v, before, after,
                    pct(e[(last / STEPS) + 1])
                );
            }
            for tiny in [0.01, 0.05] {
                let mut moved = 0.0f64;
                Run {
                    curve: Curve::Ising,
                    nominal: PAPER,
                    actuator: Box::new(exact),
                    demand: Box::new(move |t| tiny * PAPER.ms * wave.at(t)),
                    steps_per_second: STEPS,
                    seconds: 100,
                    noise: NOISE,
                    offset: 0.0,
                    seed,
                    tolerance: DEFAULT_TOLERANCE,
                    adapt: Some(s),
                }
                .run_with(|_, c| {
                    let e = c.estimates();
                    moved = moved
                        .max((e.ms / PAPER.ms - 1.0).abs())
                        .max((e.a / PAPER.a - 1.0).abs());
                });
                if print {
                    println!("   a triangle of {} % of Ms, exact actuator, 100 periods: estimates within {:e} of nominal", 100.0 * tiny, moved);
                }
            }
        }
        out.push((
            wave,
            Goals {
                drift: drift_goal,
                wrong_within: wrong.0,
                wrong_after: wrong.1,
                harm: worse,
                harm_estimates: est_max,
                hold_moved,
            },
        ));
    }
    out
}

/// Scenario 3's compensator inputs (u_d, M_meas), recorded from an
/// adapting run.
fn recorded_inputs() -> Vec<(f64, f64)> {
    let mut gauss = cosim::Gaussian::new(7);
    let records = run(
        exact,
        periodic(Wave::Triangle),
        100,
        7,
        Some(settings(&[Estimated::Ms, Estimated::A])),
    );
    let mut m_meas = 0.0;
    records
        .iter()
        .map(|r| {
            let input = (r.u_d, m_meas);
            m_meas = r.m + NOISE * gauss.next();
            input
        })
        .collect()
}

fn compensate(inputs: &[(f64, f64)], adapt: bool) -> f64 {
    let model = Model::new(PAPER, Curve::Ising).expect("the paper's parameters");
    let inverse =
        Inverse::new(model, DEFAULT_TOLERANCE, DEFAULT_FIELD_LIMIT).expect("a valid limit");
    let mut c =
        Adaptive::new(inverse, settings(&[Estimated::Ms, Estimated::A])).expect("valid settings");
    c.set_adapt(adapt).expect("the Ising curve");
    let dt = 1.0 / STEPS as f64;
    inputs
        .iter()
        .map(|&(u, m)| c.step(black_box(u), black_box(m), dt).unwrap_or(f64::NAN))
        .sum()
}

fn main() {
    if let Ok(which) = std::env::var("ADAPTIVE_ONCE") {
        let inputs = recorded_inputs();
        match which.as_str() {
            "none" => {}
            "off" => {
                black_box(compensate(&inputs, false));
            }
            "on" => {
                black_box(compensate(&inputs, true));
            }
            other => {
                eprintln!("ADAPTIVE_ONCE={other}: expected off, on or none");
                std::process::exit(2);
            }
        }
        black_box(inputs);
        return;
    }
    println!("co-simulation: 1 Hz, {STEPS} steps per period, u_d of 0.85 Ms, sensor noise 0.5 % of Ms, seed 1, Ising curve, paper parameters; defaults: {:?}", AdaptSettings::new(PAPER.ms));
    let seed1 = scenarios(1, true);

    // A sensor with a zero error: what the offset estimate is for.
    let zero_error = 0.01 * PAPER.ms;
    for offset in [true, false] {
        let mut s = settings(&[Estimated::Ms, Estimated::A]);
        s.offset = offset;
        let records = Run {
            curve: Curve::Ising,
            nominal: PAPER,
            actuator: Box::new(exact),
            demand: periodic(Wave::Triangle),
            steps_per_second: STEPS,
            seconds: 30,
            noise: NOISE,
            offset: zero_error,
            seed: 1,
            tolerance: DEFAULT_TOLERANCE,
            adapt: Some(s),
        }
        .run();
        let e = errors_per_period(&records, STEPS, AMPLITUDE);
        let est = estimate_errors(&records, STEPS, &[Estimated::Ms, Estimated::A]);
        let worst = est.iter().flatten().fold(0.0f64, |m, &x| m.max(x));
        println!(
            "\nsensor zero error of 1 % of Ms, exact actuator, triangle, 30 periods, offset {}: max tracking error {} %, estimates within {} % of nominal",
            if offset { "estimated" } else { "not estimated" },
            pct(max_from(&e, 0)),
            pct(worst)
        );
    }

    // 5. Cost.
    let inputs = recorded_inputs();
    let runs = 7;
    let best = |adapt: bool| {
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                black_box(compensate(&inputs, adapt));
                t.elapsed().as_nanos() as f64 / inputs.len() as f64
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (off, on) = (best(false), best(true));
    println!(
        "\n5. cost of one communication step of the compensator (scenario 3's inputs, {} steps, best of {runs}): adaptation off {off:.0} ns, on {on:.0} ns ({:.1}x)",
        inputs.len(),
        on / off
    );

    let seeds: u64 = std::env::var("ADAPTIVE_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    if seeds == 0 {
        return;
    }
    println!("\nthe goals' numbers over noise seeds 1..={seeds} (%, periods):");
    println!(
        "{:>5} {:>9} {:>8} {:>14} {:>12} {:>10} {:>10} {:>10}",
        "seed", "wave", "1.drift", "2.within from", "2.then err", "3.excess", "3.est", "4.moved"
    );
    for seed in 1..=seeds {
        let goals = if seed == 1 {
            seed1.clone()
        } else {
            scenarios(seed, false)
        };
        for (wave, g) in goals {
            println!(
                "{seed:>5} {:>9} {:>8} {:>14} {:>12} {:>10} {:>10} {:>10}",
                wave.name(),
                pct(g.drift),
                g.wrong_within.map_or("-".to_string(), |w| w.to_string()),
                pct(g.wrong_after),
                pct(g.harm),
                pct(g.harm_estimates),
                if wave == Wave::Triangle {
                    format!("{:e}", g.hold_moved)
                } else {
                    "".into()
                }
            );
        }
    }
}
