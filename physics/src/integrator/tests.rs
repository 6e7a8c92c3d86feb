use super::dormand_prince::dp_step;
use super::level::meet_level;
use super::step_control::inverse_fifth_root;
use super::*;
use crate::direction::Direction;
use crate::polynomial;
use crate::series;

/// y' = y: closed form e^x.
struct Exp;
impl PathOde for Exp {
    fn rhs(&self, _x: f64, y: f64) -> f64 {
        y
    }
    fn switch(&self, _x: f64, _y: f64) -> f64 {
        1.0
    }
}

/// y' = |x - 1|-kinked slope: y' = 0 for x < 1, y' = 2(x - 1) beyond:
/// switch g = x - 1; closed form y = max(x-1, 0)^2.
struct Kink;
impl PathOde for Kink {
    fn rhs(&self, x: f64, _y: f64) -> f64 {
        2.0 * (x - 1.0).max(0.0)
    }
    fn switch(&self, x: f64, _y: f64) -> f64 {
        x - 1.0
    }
}

fn settings(atol: f64) -> Settings {
    Settings {
        atol,
        step_scale: 1.0,
    }
}

#[test]
fn exponential_to_tolerance_and_dense_output_is_accurate() {
    let mut p = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
    let a = advance(&Exp, &mut p, Target::At(2.0), &settings(1e-12)).unwrap();
    assert!((a.y - 2f64.exp()).abs() < 1e-10, "{}", a.y - 2f64.exp());
    // Dense output of the kept segment.
    let mut seg = p.seg;
    let mut evaluations = 0;
    for i in 0..=10 {
        let x = seg.x0 + (seg.x1 - seg.x0) * i as f64 / 10.0;
        let y = seg.value(&Exp, x, &mut evaluations);
        assert!((y - x.exp()).abs() < 1e-9, "x={x}");
    }
}

#[test]
fn reading_inside_the_kept_step_is_what_advance_returns() {
    type Rhs<'a> = &'a dyn Fn(f64, f64) -> f64;
    let riccati = |_: f64, y: f64| -y * y;
    let exp = |_: f64, y: f64| y;
    let cases: [(Rhs, Direction, f64); 2] = [
        (&riccati, Direction::Up, 1.5),
        (&exp, Direction::Down, -2.0),
    ];
    for (ode, dir, target) in cases {
        struct Of<'a>(Rhs<'a>);
        impl PathOde for Of<'_> {
            fn rhs(&self, x: f64, y: f64) -> f64 {
                (self.0)(x, y)
            }
            fn switch(&self, _x: f64, _y: f64) -> f64 {
                1.0
            }
        }
        let ode = Of(ode);
        let mut p = Path::start(&ode, 0.0, 1.0, dir, 1e-3);
        advance(&ode, &mut p, Target::At(target), &settings(1e-10)).unwrap();
        let (x0, x1) = (p.seg.x0, p.seg.x1);
        assert!(x0 != x1);
        for i in 0..=20 {
            let x = target + (x1 - target) * i as f64 / 20.0;
            let mut moved = p;
            let want = advance(&ode, &mut moved, Target::At(x), &settings(1e-10)).unwrap();
            assert_eq!(want.evaluations, 0);
            assert_eq!(moved, p);
            assert_eq!(p.read_inside(dir, x), Some(want.y), "{x}");
        }
        // Beyond the step, or the other way: not a read.
        assert_eq!(p.read_inside(dir, x1 + dir.sign() * 1e-9), None);
        let back = match dir {
            Direction::Up => Direction::Down,
            Direction::Down => Direction::Up,
        };
        assert_eq!(p.read_inside(back, target), None);
        // A restored step reads as the kept one; without its last
        // coefficient (not yet computed) advance computes it.
        let mid = 0.5 * (x0 + x1);
        let restored = Path::from_memory(&p.memory()).unwrap();
        assert_eq!(restored.read_inside(dir, mid), p.read_inside(dir, mid));
        let mut memory = p.memory();
        memory.interpolant = None;
        let partial = Path::from_memory(&memory).unwrap();
        assert_eq!(partial.read_inside(dir, mid), None);
    }
}

#[test]
fn backwards_path() {
    let p = Path::start(&Exp, 0.0, 1.0, Direction::Down, 1e-3);
    let mut p = p;
    let a = advance(&Exp, &mut p, Target::At(-3.0), &settings(1e-13)).unwrap();
    assert!((a.y - (-3f64).exp()).abs() < 1e-12);
}

#[test]
fn dense_output_has_fourth_order() {
    // Halving one step divides the midpoint error by ~2^5.
    let err = |h: f64| {
        let t = dp_step(&Exp, 0.0, 1.0, 1.0, h, Branch::Own);
        (t.seg.at_theta(0.5, 0.0) - (0.5 * h).exp()).abs()
    };
    let ratio = err(0.2) / err(0.1);
    assert!(ratio > 25.0 && ratio < 40.0, "{ratio}");
}

#[test]
fn inverse_fifth_root_is_accurate_over_the_controllers_range() {
    let mut x = 1e-310;
    while x < 1e300 {
        let got = inverse_fifth_root(x);
        let want = x.powf(-0.2);
        if x >= f64::MIN_POSITIVE {
            assert!((got / want - 1.0).abs() < 1e-11, "{x}: {got} vs {want}");
        } else {
            assert!(got >= 1e60, "{x}: {got}");
        }
        x *= 1.37;
    }
    assert_eq!(inverse_fifth_root(32.0), 0.5);
    // Every exponent: a factor 32 in x is exactly a factor 1/2 (the same
    // mantissa, the next q), from the smallest normal to the largest.
    let mut x = f64::MIN_POSITIVE * 1.3;
    while x * 32.0 < f64::MAX {
        assert_eq!(
            inverse_fifth_root(32.0 * x),
            0.5 * inverse_fifth_root(x),
            "{x:e}"
        );
        x *= 2.0;
    }
    assert_eq!(inverse_fifth_root(0.0), 1e60);
    assert_eq!(inverse_fifth_root(f64::NAN), 1.0);
}

/// y' = -y^2, y(0) = 1: closed form 1/(1 + x) (nonlinear, so the
/// interpolant's error has an antisymmetric part).
struct Riccati;
impl PathOde for Riccati {
    fn rhs(&self, _x: f64, y: f64) -> f64 {
        -y * y
    }
    fn switch(&self, _x: f64, _y: f64) -> f64 {
        1.0
    }
}

#[test]
fn midpoint_correction_reduces_the_interpolants_error() {
    // The quartic's local error off the midpoint falls as h^5; the
    // correction removes the antisymmetric part of it (here 40-70% of
    // the error at theta = 1/4 and 3/4) and changes nothing at the
    // midpoint and the ends.
    for theta in [0.25, 0.75] {
        let errors = |h: f64| {
            let t = dp_step(&Riccati, 0.0, 1.0, -1.0, h, Branch::Own);
            let mut seg = t.seg;
            let mut n = 0;
            let q = seg.correction(&Riccati, &mut n);
            assert_eq!(n, 1);
            assert_eq!(seg.at_theta(0.5, q), seg.at_theta(0.5, 0.0));
            assert_eq!(seg.at_theta(1.0, q), seg.y1());
            let exact = 1.0 / (1.0 + theta * h);
            (
                (seg.at_theta(theta, 0.0) - exact).abs(),
                (seg.at_theta(theta, q) - exact).abs(),
            )
        };
        let (quartic_1, corrected_1) = errors(0.2);
        let (quartic_2, corrected_2) = errors(0.1);
        let ratio = quartic_1 / quartic_2;
        assert!((25.0..45.0).contains(&ratio), "{theta}: {ratio}");
        for (corrected, quartic) in [(corrected_1, quartic_1), (corrected_2, quartic_2)] {
            assert!(
                corrected < 0.75 * quartic,
                "{theta}: {corrected} vs {quartic}"
            );
        }
    }
}

#[test]
fn switch_is_located_not_stepped_across() {
    let p = Path::start(&Kink, 0.0, 0.0, Direction::Up, 0.7);
    let mut p = p;
    let a = advance(&Kink, &mut p, Target::At(3.0), &settings(1e-12)).unwrap();
    assert!((a.y - 4.0).abs() < 1e-11, "{}", a.y - 4.0);
    assert!(p.above);
}

/// [`Kink`] with its linearization, for the exponential scheme, and
/// (`branches`) each side's branch continued past the switch: above,
/// `2(x - 1)` (negative below x = 1); below, 0.
struct LinearizedKink {
    branches: bool,
}
impl LinearizedKink {
    fn above(&self, x: f64, branch: Branch) -> bool {
        match branch {
            Branch::Side(above) if self.branches => above,
            _ => x > 1.0,
        }
    }
}
impl PathOde for LinearizedKink {
    fn rhs(&self, x: f64, y: f64) -> f64 {
        self.rhs_on(x, y, Branch::Own)
    }
    fn rhs_on(&self, x: f64, _y: f64, branch: Branch) -> f64 {
        if self.above(x, branch) {
            2.0 * (x - 1.0)
        } else {
            0.0
        }
    }
    fn switch(&self, x: f64, _y: f64) -> f64 {
        x - 1.0
    }
    fn linearize(&self, x: f64, y: f64, branch: Branch) -> Option<Linearized> {
        Some(Linearized {
            lin: Linear {
                f: self.rhs_on(x, y, branch),
                dy: 0.0,
                dx: if self.above(x, branch) { 2.0 } else { 0.0 },
            },
            switch: self.switch(x, y),
            flagged: false,
        })
    }
}

#[test]
fn a_switch_is_located_on_its_sides_branch() {
    // The first step across x = 1 is rejected by its kink; redone on the
    // branch it started on (smooth across the switch), it locates the
    // switch at once, where without the branches the step shrinks
    // towards it over many trials.
    let mut work = [0; 2];
    for (branches, work) in [false, true].into_iter().zip(&mut work) {
        let ode = LinearizedKink { branches };
        let mut p = Path::start(&ode, 0.0, 0.0, Direction::Up, 0.7);
        let a = advance(&ode, &mut p, Target::At(3.0), &settings(1e-12)).unwrap();
        assert!((a.y - 4.0).abs() < 1e-11, "{branches}: {}", a.y - 4.0);
        assert!(p.above);
        *work = a.evaluations;
    }
    println!("evaluations without the branches, with: {work:?}");
    assert!(work[1] * 2 < work[0], "{work:?}");
}

/// A move to `level` within `limit` ([`advance_to_level`]), whose guess
/// must be the one the path's step gives.
fn to_level<O: PathOde>(ode: &O, p: &mut Path, level: f64, limit: f64, atol: f64) -> Advance {
    let mut guess = None;
    let a = advance_to_level(ode, p, (level, limit, 1e-15), &settings(atol), &mut guess)
        .expect("a move to a level");
    assert_eq!(guess, p.level_guess(), "the guess is the step's");
    a
}

#[test]
fn a_level_is_met_where_the_solution_reaches_it() {
    // y = e^x from (0, 1): y reaches 10 at ln 10, up; 0.5 at ln 0.5, down.
    for (dir, want) in [(Direction::Up, 10.0), (Direction::Down, 0.5)] {
        let mut p = Path::start(&Exp, 0.0, 1.0, dir, 1e-3);
        let a = to_level(&Exp, &mut p, want, 20.0, 1e-12);
        assert!(!a.limited);
        assert_eq!(a.y, want);
        let x = f64::ln(want);
        assert!((a.x - x).abs() < 1e-11, "{dir:?}: {} vs {x}", a.x);
    }
}

#[test]
fn a_level_beyond_the_limit_stops_at_the_limit() {
    for (dir, s) in [(Direction::Up, 1.0), (Direction::Down, -1.0)] {
        let mut p = Path::start(&Exp, 0.0, 1.0, dir, 1e-3);
        let a = to_level(&Exp, &mut p, s * 1e9 + 1.0, 3.0, 1e-12);
        assert!(a.limited);
        assert_eq!(a.x, s * 3.0);
        let y = f64::exp(s * 3.0);
        assert!(
            (a.y - y).abs() < 1e-11 * y.max(1.0),
            "{dir:?}: {} vs {y}",
            a.y
        );
    }
}

#[test]
fn a_level_is_found_to_its_resolution_on_any_series_step() {
    // Series steps of the Ising curve from points anywhere in the loop's
    // range, on their branch and in either direction, some cut by a
    // limit: as for the segments, the field found lies on the step and
    // within the limit, and the series there is within the resolution
    // of the level, or the limit stops the move short of it.
    let model = crate::Model::new(crate::PAPER, crate::Curve::Ising).unwrap();
    let ms = crate::PAPER.ms;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut cases, mut limited_cases) = (0, 0);
    for i in 0..40_000 {
        let dir = if i % 2 == 0 {
            Direction::Up
        } else {
            Direction::Down
        };
        let s = dir.sign();
        let h0 = 6e5 * uniform() - 3e5;
        let m0 = ms * (1.9 * uniform() - 0.95);
        let tol = [1e-6, 1e-8, 1e-10][i % 3];
        // The point's own branch, as the integration takes it.
        let irreversible = s * model.offset(h0, m0) > 0.0;
        let Some(st) = series::field_step(
            &model,
            (h0, m0),
            dir,
            irreversible,
            tol * ms,
            3e5,
            StepStart {
                after_series: true,
                rate: None,
            },
        ) else {
            continue;
        };
        let x1 = h0 + s * st.len;
        let b = polynomial::scaled(&st.y, x1 - h0);
        let seg = Segment::ends_of_series(h0, x1, &b);
        let guess = LevelGuess::of_series(&seg, &b);
        let d = guess.dense(&seg, &b);
        let rise = seg.r[1].abs();
        if rise == 0.0 || rise.is_nan() {
            continue;
        }
        cases += 1;
        let level = seg.r[0] + seg.r[1] * (1e-9 + (1.0 - 1e-9) * uniform());
        let limit = if i % 8 < 4 {
            1e9
        } else {
            s * h0 + st.len * uniform()
        };
        let within = 1e-4 * tol * ms;
        let (x, y, limited) = meet_level(&d, &guess, s, level, limit, within);
        let theta = (x - h0) / (x1 - h0);
        assert!(
            (0.0..=1.0).contains(&theta) && s * x <= limit,
            "case {i}: x = {x}, limit {limit}"
        );
        if limited {
            limited_cases += 1;
            assert_eq!(s * x, limit, "case {i}");
            assert!(s * (y - level) < 0.0, "case {i}: the level is reached");
        } else {
            let miss = (polynomial::eval(&b, theta) - level).abs();
            assert!(
                miss <= within + 1e-14 * rise,
                "case {i}: {miss:e} of {within:e}"
            );
        }
    }
    assert!(
        cases > 10_000 && limited_cases > 1000,
        "{cases} {limited_cases}"
    );
}

#[test]
fn a_level_is_found_to_its_resolution_on_any_step() {
    // Steps of every shape the dense output can take (steep and flat
    // ends, interiors bent to non-monotone), in both directions, some
    // cut by a limit inside: the field found lies on the step and within
    // the limit, and either the quintic there is within the resolution of
    // the level, or the level is not reached by the limit, which is then
    // where the move stops.
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut limited_cases = 0;
    for i in 0..40_000 {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        let rise = 1.0 + 10.0 * uniform();
        let bend = if i % 8 < 2 { 10.0 } else { 1.0 };
        let mut coefficient = || bend * rise * (2.0 * uniform() - 1.0);
        let (r3, r4, r5, q) = (coefficient(), coefficient(), coefficient(), coefficient());
        let r = [5.0 * uniform(), s * rise, r3, r4, r5];
        let seg = Segment {
            x0: 2.0 * s,
            x1: 3.0 * s,
            r,
            f1: 0.0,
            q: Some(q),
            end: None,
        };
        let level = r[0] + s * rise * (1e-9 + (1.0 - 1e-9) * uniform());
        let limit = if i % 4 < 2 { 10.0 } else { 2.0 + uniform() };
        let within = 1e-9 * rise;
        let (x, y, limited) = seg.meet_level(q, &LevelGuess::of(&seg, q), s, level, limit, within);
        let theta = s * x - 2.0;
        assert!(
            (0.0..=1.0).contains(&theta) && s * x <= limit,
            "case {i}: x = {x}, limit {limit}"
        );
        if limited {
            limited_cases += 1;
            assert_eq!(s * x, limit, "case {i}");
            assert_eq!(y, seg.at_theta(theta, q), "case {i}");
            assert!(s * (y - level) < 0.0, "case {i}: the level is reached");
        } else {
            let miss = (seg.at_theta(theta, q) - level).abs();
            assert!(miss <= within + 1e-14 * rise, "case {i}: {miss:e}");
        }
    }
    assert!(limited_cases > 1000, "{limited_cases}");
}

#[test]
fn reading_a_level_inside_the_kept_step_is_what_advance_returns() {
    // Levels sampled finely, each move continuing the kept path, against
    // one move from the start to each (the same steps, so the same bits).
    let levels: Vec<f64> = (1..=200).map(|i| 1.0 + 0.05 * i as f64).collect();
    let mut fine = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
    let mut read = 0;
    for &l in &levels {
        let guess = fine.level_guess().expect("a complete step");
        let got = match fine.read_level_inside(Direction::Up, l, 50.0, 1e-15, &guess) {
            Some(r) => {
                read += 1;
                r
            }
            None => {
                let a = to_level(&Exp, &mut fine, l, 50.0, 1e-10);
                (a.x, a.y, a.limited)
            }
        };
        let mut p = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
        let a = to_level(&Exp, &mut p, l, 50.0, 1e-10);
        assert_eq!(got, (a.x, a.y, a.limited), "level {l}");
        assert!((a.x - l.ln()).abs() < 1e-9, "level {l}: {}", a.x);
    }
    assert!(read > 100, "{read} of {} read inside", levels.len());
}

#[test]
fn non_finite_target_is_refused() {
    let mut p = Path::start(&Exp, 0.0, 1.0, Direction::Up, 1e-3);
    assert!(matches!(
        advance(&Exp, &mut p, Target::At(f64::NAN), &settings(1e-9)),
        Err(PathError::NonFinite(_))
    ));
}
