//! Time to fit the measured loops of `../shared/data`: the largest loop of
//! each file alone, and all loops of each file jointly, for both curves.
//!
//! Run: `cargo bench --bench fit`. Prints seconds and the NRMS reached.

use jiles_atherton::fit::{fit, load_csv, FitOptions, LoadOptions};
use jiles_atherton::physics::Curve;
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    for file in ["mnzn_ferrite.csv", "m130_27s_steel.csv"] {
        let path = dir.join(file);
        let loops = match load_csv(&path, &LoadOptions::default()) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("skipping {}: {e}", path.display());
                continue;
            }
        };
        for curve in [Curve::Ising, Curve::Langevin] {
            let opts = FitOptions::new(curve);
            let Some(last) = loops.last() else { continue };
            for (what, set) in [
                (
                    format!("loop {} alone ({} points)", last.id, last.h.len()),
                    std::slice::from_ref(last),
                ),
                (format!("all {} loops jointly", loops.len()), &loops[..]),
            ] {
                let t = Instant::now();
                match fit(set, &opts, &mut |_| {}) {
                    Ok(r) => println!(
                        "{file} {curve:?} {what}: {:.3} s, {} simulations, NRMS per loop {:?}",
                        t.elapsed().as_secs_f64(),
                        r.evaluations,
                        r.nrms
                            .iter()
                            .map(|e| format!("{:.2}%", 100.0 * e))
                            .collect::<Vec<_>>()
                    ),
                    Err(e) => println!("{file} {curve:?} {what}: failed: {e}"),
                }
            }
        }
    }
}
