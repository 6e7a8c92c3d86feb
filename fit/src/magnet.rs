//! The dynamic-loop benchmark of `scripts/magnet.sh` (docs/ja-fit.md, "The
//! MagNet benchmark"): measured one-period B(t), H(t) cycles of power
//! materials in the column layout of the MagNet Challenge data, a train/test
//! split, and the challenge's scores.
//!
//! **Columns** (CSV, optionally gzip-compressed): `material, cycle, index,
//! freq_Hz, temp_C, B_T, H_A_per_m, split`; one row per sample, `index`
//! `0..n` equally spaced over one period, `split` `train` or `test`.
//!
//! **Scores** of a predicted cycle against the measured one, at the samples:
//! * SRE = RMS(H_pred - H_meas) / RMS(H_meas);
//! * energy error = (E(H_pred) - E(H_meas)) / E(H_meas), `E` the area of the
//!   closed sampled loop over the measured B:
//!   `sum 0.5 (H_i + H_(i+1)) (B_(i+1) - B_i)`, indices modulo n.

use crate::data::Loop;
use std::io::Read;
use std::path::Path;

/// 0 degrees Celsius, K.
pub const CELSIUS_ZERO: f64 = 273.15;

/// One measured cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    pub material: String,
    pub id: String,
    /// Hz.
    pub frequency: f64,
    /// K.
    pub temperature: f64,
    /// T, at the samples.
    pub b: Vec<f64>,
    /// A/m, at the samples.
    pub h: Vec<f64>,
    /// In the test split (else train).
    pub test: bool,
}

impl Cycle {
    /// The cycle as a loop of the fitter (`M = B/mu0 - H`), with its
    /// frequency and temperature.
    pub fn to_loop(&self) -> Loop {
        let mut l = Loop::from_flux(self.id.clone(), self.h.clone(), &self.b);
        l.frequency = Some(self.frequency);
        l.temperature = Some(self.temperature);
        l
    }
}

/// The columns the file must have, in any order.
pub const COLUMNS: [&str; 8] = [
    "material",
    "cycle",
    "index",
    "freq_Hz",
    "temp_C",
    "B_T",
    "H_A_per_m",
    "split",
];

/// The first bytes of a gzip stream.
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// Reads a file of cycles: gzip-compressed if it starts as gzip does (a
/// file named `.gz` must), else CSV text.
pub fn read_cycles(path: &Path) -> Result<Vec<Cycle>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let named_gz = path.extension().is_some_and(|x| x == "gz");
    let gzip = bytes.starts_with(&GZIP_MAGIC);
    if named_gz && !gzip {
        return Err(format!(
            "{}: named .gz but not gzip-compressed (it does not start with the gzip magic bytes 1f 8b)",
            path.display()
        ));
    }
    let text = if gzip {
        let mut out = Vec::new();
        flate2::read::GzDecoder::new(bytes.as_slice())
            .read_to_end(&mut out)
            .map_err(|e| format!("{}: not a valid gzip stream: {e}", path.display()))?;
        out
    } else {
        bytes
    };
    parse_cycles(text.as_slice()).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads cycles from CSV text (see the module).
pub fn parse_cycles<R: Read>(reader: R) -> Result<Vec<Cycle>, String> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| format!("malformed CSV: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    if headers.iter().all(|h| h.is_empty()) {
        return Err(format!(
            "the file is empty (no header line; it needs the columns {})",
            COLUMNS.join(", ")
        ));
    }
    let mut col = [0usize; 8];
    for (slot, name) in col.iter_mut().zip(COLUMNS) {
        *slot = headers.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "no column '{name}'; the file has: {}; it needs: {}",
                headers.join(", "),
                COLUMNS.join(", ")
            )
        })?;
    }
    // (material, cycle) -> index in `cycles`, with each sample's index.
    let mut cycles: Vec<Cycle> = Vec::new();
    let mut indices: Vec<Vec<usize>> = Vec::new();
    let mut by_key: std::collections::HashMap<(String, String), usize> =
        std::collections::HashMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| format!("malformed CSV: {e}"))?;
        let line = rec.position().map_or(0, |p| p.line());
        let text = |i: usize| rec.get(col[i]).unwrap_or("");
        let num = |i: usize| -> Result<f64, String> {
            let t = text(i);
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!(
                    "line {line}, column '{}': '{t}' is not a finite number",
                    COLUMNS[i]
                )),
            }
        };
        let index = text(2).parse::<usize>().map_err(|_| {
            format!(
                "line {line}, column 'index': '{}' is not a sample index (0, 1, ...)",
                text(2)
            )
        })?;
        let (f, t_c, b, h) = (num(3)?, num(4)?, num(5)?, num(6)?);
        if f <= 0.0 {
            return Err(format!("line {line}: frequency {f} Hz must be > 0"));
        }
        let test = match text(7) {
            "test" => true,
            "train" => false,
            other => {
                return Err(format!(
                    "line {line}, column 'split': '{other}' is neither 'train' nor 'test'"
                ))
            }
        };
        let key = (text(0).to_string(), text(1).to_string());
        let slot = match by_key.get(&key) {
            Some(&s) => {
                let c = &cycles[s];
                if c.frequency != f || c.temperature != t_c + CELSIUS_ZERO || c.test != test {
                    return Err(format!(
                        "line {line}: cycle {} of {} changes its frequency, temperature or split",
                        key.1, key.0
                    ));
                }
                s
            }
            None => {
                by_key.insert(key.clone(), cycles.len());
                cycles.push(Cycle {
                    material: key.0.clone(),
                    id: key.1.clone(),
                    frequency: f,
                    temperature: t_c + CELSIUS_ZERO,
                    b: Vec::new(),
                    h: Vec::new(),
                    test,
                });
                indices.push(Vec::new());
                cycles.len() - 1
            }
        };
        cycles[slot].b.push(b);
        cycles[slot].h.push(h);
        indices[slot].push(index);
    }
    if cycles.is_empty() {
        return Err("the file has no data rows".into());
    }
    for (c, idx) in cycles.iter_mut().zip(&indices) {
        let mut order: Vec<usize> = (0..idx.len()).collect();
        order.sort_by_key(|&i| idx[i]);
        if order.iter().enumerate().any(|(k, &i)| idx[i] != k) {
            return Err(format!(
                "cycle {} of {}: its indices are not 0..{} each once",
                c.id,
                c.material,
                idx.len()
            ));
        }
        c.b = order.iter().map(|&i| c.b[i]).collect();
        c.h = order.iter().map(|&i| c.h[i]).collect();
        if c.b.len() < 3 {
            return Err(format!(
                "cycle {} of {}: {} samples, need at least 3",
                c.id,
                c.material,
                c.b.len()
            ));
        }
    }
    // Every cycle of a material is sampled alike.
    for c in &cycles {
        let first = cycles
            .iter()
            .find(|d| d.material == c.material)
            .map_or(c.b.len(), |d| d.b.len());
        if c.b.len() != first {
            return Err(format!(
                "cycle {} of {}: {} samples, but the material's first cycle has {first}",
                c.id,
                c.material,
                c.b.len()
            ));
        }
        if loop_energy(&c.b, &c.h) <= 0.0 {
            return Err(format!(
                "cycle {} of {}: its measured loop encloses no positive area (the energy error is relative to it)",
                c.id, c.material
            ));
        }
    }
    Ok(cycles)
}

/// The materials of `cycles` in order of first appearance.
pub fn materials(cycles: &[Cycle]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in cycles {
        if !out.contains(&c.material) {
            out.push(c.material.clone());
        }
    }
    out
}

/// RMS of `pred - meas` over RMS of `meas`.
pub fn sre(pred: &[f64], meas: &[f64]) -> f64 {
    let num: f64 = pred.iter().zip(meas).map(|(p, m)| (p - m) * (p - m)).sum();
    let den: f64 = meas.iter().map(|m| m * m).sum();
    (num / den).sqrt()
}

/// The area of the closed sampled loop of `h` over `b`:
/// `sum 0.5 (h_i + h_(i+1)) (b_(i+1) - b_i)`, indices modulo n.
pub fn loop_energy(b: &[f64], h: &[f64]) -> f64 {
    let n = b.len();
    (0..n)
        .map(|i| {
            let j = (i + 1) % n;
            0.5 * (h[i] + h[j]) * (b[j] - b[i])
        })
        .sum()
}

/// `(E(pred) - E(meas)) / E(meas)` over the measured flux.
pub fn energy_error(pred: &[f64], meas: &[f64], b: &[f64]) -> f64 {
    let e = loop_energy(b, meas);
    (loop_energy(b, pred) - e) / e
}

/// The `q`-quantile of `values` (0 <= q <= 1), linear between the sorted
/// values at the fractional rank `q (n - 1)`.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = rank.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + (rank - lo as f64) * (v[hi] - v[lo])
}

/// The scores of predictions of a set of cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    pub cycles: usize,
    pub mean_sre: f64,
    pub p95_sre: f64,
    pub mean_abs_energy_error: f64,
}

/// Scores `predictions` (H at the samples, one per cycle) of `cycles`.
pub fn score(cycles: &[&Cycle], predictions: &[Vec<f64>]) -> Scores {
    let sres: Vec<f64> = cycles
        .iter()
        .zip(predictions)
        .map(|(c, p)| sre(p, &c.h))
        .collect();
    let energy: f64 = cycles
        .iter()
        .zip(predictions)
        .map(|(c, p)| energy_error(p, &c.h, &c.b).abs())
        .sum();
    let n = sres.len().max(1) as f64;
    Scores {
        cycles: sres.len(),
        mean_sre: sres.iter().sum::<f64>() / n,
        p95_sre: quantile(&sres, 0.95),
        mean_abs_energy_error: energy / n,
    }
}

/// The benchmark's line of a material.
pub fn result_line(material: &str, train: usize, scores: &Scores, parameters: usize) -> String {
    format!(
        "{material}: train {train} cycles, test {} cycles, parameters {parameters}, mean SRE {:.2}%, p95 SRE {:.2}%, mean |energy error| {:.2}%",
        scores.cycles,
        100.0 * scores.mean_sre,
        100.0 * scores.p95_sre,
        100.0 * scores.mean_abs_energy_error
    )
}

/// The scores of `predictions` of `cycles` by group: frequency band, peak
/// flux density band and temperature (groups without cycles left out).
pub fn breakdown(cycles: &[&Cycle], predictions: &[Vec<f64>]) -> Vec<(String, Scores)> {
    type Group = (String, Box<dyn Fn(&Cycle) -> bool>);
    let peak = |c: &Cycle| c.b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut groups: Vec<Group> = Vec::new();
    for (lo, hi) in [(0.0, 100e3), (100e3, 250e3), (250e3, f64::INFINITY)] {
        groups.push((
            format!(
                "f {:.0}-{} kHz",
                lo / 1e3,
                if hi.is_finite() {
                    format!("{:.0}", hi / 1e3)
                } else {
                    "".into()
                }
            ),
            Box::new(move |c: &Cycle| c.frequency >= lo && c.frequency < hi),
        ));
    }
    for (lo, hi) in [(0.0, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, f64::INFINITY)] {
        groups.push((
            format!(
                "Bpk {:.0}-{} mT",
                lo * 1e3,
                if hi.is_finite() {
                    format!("{:.0}", hi * 1e3)
                } else {
                    "".into()
                }
            ),
            Box::new(move |c: &Cycle| (lo..hi).contains(&peak(c))),
        ));
    }
    let mut temperatures: Vec<f64> = cycles.iter().map(|c| c.temperature).collect();
    temperatures.sort_by(f64::total_cmp);
    temperatures.dedup();
    for t in temperatures {
        groups.push((
            format!("T {:.0} C", t - CELSIUS_ZERO),
            Box::new(move |c: &Cycle| c.temperature == t),
        ));
    }
    groups
        .into_iter()
        .filter_map(|(name, pick)| {
            let (cs, ps): (Vec<&Cycle>, Vec<Vec<f64>>) = cycles
                .iter()
                .zip(predictions)
                .filter(|(c, _)| pick(c))
                .map(|(c, p)| (*c, p.clone()))
                .unzip();
            (!cs.is_empty()).then(|| (name, score(&cs, &ps)))
        })
        .collect()
}
