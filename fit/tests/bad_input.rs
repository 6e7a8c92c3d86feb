//! Each refusal of bad input, with its message.

use ja_fit::{load_reader, LoadOptions, LoopSplit, Response};

fn opts() -> LoadOptions {
    LoadOptions::default()
}

/// A clean closed loop of `n` samples: `loop,index,H_A_per_m,B_T,M_A_per_m`.
fn csv_loop(n: usize, amp: f64) -> String {
    let mut s = String::from("loop,index,H_A_per_m,B_T,M_A_per_m\n");
    for i in 0..n {
        let t = std::f64::consts::TAU * i as f64 / n as f64;
        let h = amp * t.cos();
        let m = 2e5 * (h / 20.0 + 0.5 * t.sin()).tanh();
        let b = 4e-7 * std::f64::consts::PI * (h + m);
        s += &format!("1,{i},{h},{b},{m}\n");
    }
    s
}

fn refuse(text: &str, o: &LoadOptions) -> String {
    match load_reader(text.as_bytes(), o) {
        Ok(l) => panic!("accepted {} loops", l.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn clean_loop_is_accepted_with_m_and_with_b() {
    let text = csv_loop(100, 50.0);
    let l = load_reader(text.as_bytes(), &opts()).expect("clean data");
    assert_eq!(l.len(), 1);
    assert_eq!(l[0].h.len(), 100);
    let mut o = opts();
    o.response = Response::B("B_T".into());
    let lb = load_reader(text.as_bytes(), &o).expect("clean data");
    for (a, b) in l[0].m.iter().zip(&lb[0].m) {
        assert!((a - b).abs() < 1e-6 * 2e5);
    }
}

#[test]
fn too_few_points() {
    let e = refuse(&csv_loop(10, 50.0), &opts());
    assert!(e.contains("too few points in loop 1: 10"), "{e}");
}

#[test]
fn no_reversal() {
    let mut s = String::from("loop,H_A_per_m,M_A_per_m\n");
    for i in 0..50 {
        s += &format!("1,{},{}\n", i as f64, 1000.0 * i as f64);
    }
    let e = refuse(&s, &opts());
    assert!(e.contains("no reversal in loop 1"), "{e}");
}

#[test]
fn nan_is_refused_with_its_line() {
    let mut lines: Vec<String> = csv_loop(100, 50.0).lines().map(str::to_string).collect();
    lines[6] = "1,5,NaN,0.1,1000".into();
    let e = refuse(&(lines.join("\n") + "\n"), &opts());
    assert!(e.contains("line 7") && e.contains("NaN"), "{e}");
}

#[test]
fn text_in_a_number_column() {
    let mut lines: Vec<String> = csv_loop(100, 50.0).lines().map(str::to_string).collect();
    lines[3] = "1,2,abc,0.1,1000".into();
    let e = refuse(&(lines.join("\n") + "\n"), &opts());
    assert!(
        e.contains("line 4") && e.contains("'abc' is not a number"),
        "{e}"
    );
}

#[test]
fn non_monotone_order_column() {
    let mut lines: Vec<String> = csv_loop(100, 50.0).lines().map(str::to_string).collect();
    lines.swap(20, 21);
    let e = refuse(&(lines.join("\n") + "\n"), &opts());
    assert!(
        e.contains("column 'index' must increase strictly") && e.contains("loop 1"),
        "{e}"
    );
}

#[test]
fn b_far_above_3_tesla() {
    // B given in gauss: 1 T = 1e4 G.
    let text: String = csv_loop(100, 50.0)
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let f: Vec<&str> = l.split(',').collect();
            let b: f64 = f[3].parse().unwrap_or(0.0);
            format!("{},{},{},{},{}\n", f[0], f[1], f[2], b * 1e4, f[4])
        })
        .collect();
    let mut o = opts();
    o.response = Response::B("B_T".into());
    let e = refuse(&text, &o);
    assert!(e.contains("far above 3 T"), "{e}");
}

#[test]
fn h_all_zeros() {
    let text: String = csv_loop(100, 0.0);
    let e = refuse(&text, &opts());
    assert!(e.contains("H column 'H_A_per_m' is zero everywhere"), "{e}");
}

#[test]
fn m_column_that_holds_tesla() {
    let mut o = opts();
    o.response = Response::M("B_T".into());
    let e = refuse(&csv_loop(100, 50.0), &o);
    assert!(e.contains("looks like B in tesla"), "{e}");
}

#[test]
fn m_above_any_saturation() {
    let mut lines: Vec<String> = csv_loop(100, 50.0).lines().map(str::to_string).collect();
    lines[10] = "1,9,10,0.1,5e7".into();
    let e = refuse(&(lines.join("\n") + "\n"), &opts());
    assert!(e.contains("above any saturation magnetization"), "{e}");
}

#[test]
fn missing_column_lists_the_columns() {
    let mut o = opts();
    o.h_column = "H".into();
    let e = refuse(&csv_loop(100, 50.0), &o);
    assert!(
        e.contains("no column 'H'") && e.contains("H_A_per_m"),
        "{e}"
    );
}

#[test]
fn empty_input() {
    let e = refuse("loop,index,H_A_per_m,B_T,M_A_per_m\n", &opts());
    assert!(e.contains("no data rows"), "{e}");
}

#[test]
fn loops_by_sample_order() {
    // Two loops back to back, without a loop column or index.
    let mut s = String::from("H_A_per_m,M_A_per_m\n");
    for amp in [20.0, 50.0] {
        for i in 0..60 {
            let t = std::f64::consts::TAU * i as f64 / 60.0;
            let h: f64 = amp * t.cos();
            s += &format!("{h},{}\n", 2e5 * (h / 20.0 + 0.5 * t.sin()).tanh());
        }
    }
    let mut o = opts();
    o.split = LoopSplit::Order;
    let l = load_reader(s.as_bytes(), &o).expect("two loops");
    assert_eq!(l.len(), 2);
    assert_eq!(l[0].h.len(), 60);
    assert_eq!(l[1].h[0], 50.0);
}
