//! Loading and validating measured loops from CSV.
//!
//! Every refusal is a [`DataError`] whose message says what is wrong, where,
//! and, for the unit mix-ups that can be detected, what was probably meant.

use std::fmt;
use std::path::Path;

/// Vacuum permeability, H/m.
pub const MU0: f64 = 4e-7 * std::f64::consts::PI;

/// Fewest samples a loop may have.
pub const MIN_POINTS: usize = 20;

/// Largest |B| accepted, in tesla, on top of `mu0*max|H|`: no material
/// saturates above ~2.5 T, so more than this is another unit (gauss, mT).
pub const MAX_B_TESLA: f64 = 3.0;

/// Largest |M| accepted, A/m: well above any saturation magnetization
/// (iron-cobalt, the highest, is ~1.95e6 A/m).
pub const MAX_M: f64 = 3.0e6;

/// One measured loop: the field path and the magnetization along it, and
/// when the data give them, the samples' times or the loop's frequency and
/// its temperature.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    /// The value of the loop column, or the 1-based loop number in sample order.
    pub id: String,
    /// Applied field, A/m.
    pub h: Vec<f64>,
    /// Magnetization, A/m.
    pub m: Vec<f64>,
    /// The samples' times, s (increasing).
    pub time: Option<Vec<f64>>,
    /// The loop is one period of a periodic steady state at this frequency,
    /// Hz, its samples equally spaced over the period.
    pub frequency: Option<f64>,
    /// Temperature, K.
    pub temperature: Option<f64>,
}

impl Loop {
    /// A loop of field and magnetization samples, without times or temperature.
    pub fn new(id: impl Into<String>, h: Vec<f64>, m: Vec<f64>) -> Loop {
        Loop {
            id: id.into(),
            h,
            m,
            time: None,
            frequency: None,
            temperature: None,
        }
    }

    /// A loop of field and flux-density (T) samples: `M = B/mu0 - H`.
    pub fn from_flux(id: impl Into<String>, h: Vec<f64>, b: &[f64]) -> Loop {
        let m = h.iter().zip(b).map(|(h, b)| b / MU0 - h).collect();
        Loop::new(id, h, m)
    }

    /// The flux density at the samples, `mu0 (H + M)`, T.
    pub fn b(&self) -> Vec<f64> {
        self.h
            .iter()
            .zip(&self.m)
            .map(|(h, m)| MU0 * (h + m))
            .collect()
    }

    /// The durations of the lines arriving at each sample, s: from the
    /// times (the first sample's 0: nothing arrives there), or for a
    /// periodic loop `1/(n f)` each (the first sample's from the last). `None`
    /// without either.
    pub fn intervals(&self) -> Option<Vec<f64>> {
        if let Some(f) = self.frequency {
            let n = self.h.len();
            return Some(vec![1.0 / (n as f64 * f); n]);
        }
        let t = self.time.as_ref()?;
        Some(
            (0..t.len())
                .map(|i| if i == 0 { 0.0 } else { t[i] - t[i - 1] })
                .collect(),
        )
    }

    /// Largest |M| of the loop: the scale of its normalized errors.
    pub fn m_scale(&self) -> f64 {
        self.m.iter().fold(0.0, |s, v| s.max(v.abs()))
    }
    /// Largest |H| of the loop.
    pub fn h_scale(&self) -> f64 {
        self.h.iter().fold(0.0, |s, v| s.max(v.abs()))
    }
}

/// Which column holds the magnetic response.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Response {
    /// Magnetization M, A/m.
    M(String),
    /// Flux density B, T; converted with `M = B/mu0 - H`.
    B(String),
}

/// How the samples are split into loops.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LoopSplit {
    /// By the values of this column (must exist).
    Column(String),
    /// By the column `loop` when the file has one, else by sample order.
    Auto,
    /// By sample order: a loop runs from one positive tip of H to the next.
    Order,
}

/// The unit of a temperature column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TemperatureUnit {
    Kelvin,
    Celsius,
}

/// An optional column: named, found by a default name, or not read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Optional {
    /// This column, which must exist.
    Named(String),
    /// The default name if the file has it.
    Auto,
    /// Not read.
    Off,
}

/// Default name of the time column (s).
pub const TIME_COLUMN: &str = "time_s";
/// Default name of the frequency column (Hz).
pub const FREQUENCY_COLUMN: &str = "freq_Hz";
/// Default names of the temperature column: in K, in degrees C.
pub const TEMPERATURE_COLUMNS: [(&str, TemperatureUnit); 2] = [
    ("T_K", TemperatureUnit::Kelvin),
    ("temp_C", TemperatureUnit::Celsius),
];

/// What to read from the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadOptions {
    pub h_column: String,
    pub response: Response,
    pub split: LoopSplit,
    /// A column that must strictly increase within each loop (a time or a
    /// sample index). `None`: `time`, `t` or `index`, whichever exists first.
    pub order_column: Option<String>,
    /// The samples' times, s, increasing within each loop (default
    /// [`TIME_COLUMN`]).
    pub time_column: Optional,
    /// Each loop's frequency, Hz: the loop is one period, its samples equally
    /// spaced (default [`FREQUENCY_COLUMN`]); constant within a loop.
    pub frequency_column: Optional,
    /// Each loop's temperature (default: one of [`TEMPERATURE_COLUMNS`]);
    /// constant within a loop. The unit of a named column.
    pub temperature_column: Optional,
    pub temperature_unit: TemperatureUnit,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            h_column: "H_A_per_m".into(),
            response: Response::M("M_A_per_m".into()),
            split: LoopSplit::Auto,
            order_column: None,
            time_column: Optional::Auto,
            frequency_column: Optional::Auto,
            temperature_column: Optional::Auto,
            temperature_unit: TemperatureUnit::Kelvin,
        }
    }
}

/// Why a file or a loop was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum DataError {
    Io(String),
    Csv(String),
    MissingColumn {
        name: String,
        available: Vec<String>,
    },
    NotANumber {
        line: u64,
        column: String,
        text: String,
    },
    NonFinite {
        line: u64,
        column: String,
    },
    Empty,
    NotMonotone {
        column: String,
        loop_id: String,
        line: u64,
    },
    TooFewPoints {
        loop_id: String,
        points: usize,
    },
    NoReversal {
        loop_id: String,
    },
    HAllZero {
        column: String,
    },
    MAllZero {
        column: String,
    },
    BTooLarge {
        column: String,
        max: f64,
    },
    MTooLarge {
        column: String,
        max: f64,
    },
    MLooksLikeTesla {
        column: String,
        max: f64,
    },
    NoLoopInOrder,
    NotConstant {
        column: String,
        loop_id: String,
        line: u64,
    },
    BadValue {
        line: u64,
        column: String,
        value: f64,
        condition: &'static str,
    },
    TimeAndFrequency,
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DataError::Io(e) => write!(f, "cannot read the input: {e}"),
            DataError::Csv(e) => write!(f, "malformed CSV: {e}"),
            DataError::MissingColumn { name, available } => write!(
                f,
                "no column '{name}' in the input; its columns are: {}",
                available.join(", ")
            ),
            DataError::NotANumber { line, column, text } => {
                write!(f, "line {line}, column '{column}': '{text}' is not a number")
            }
            DataError::NonFinite { line, column } => write!(
                f,
                "line {line}, column '{column}': NaN or infinite value; remove or repair the sample"
            ),
            DataError::Empty => write!(f, "the input has no data rows"),
            DataError::NotMonotone {
                column,
                loop_id,
                line,
            } => write!(
                f,
                "column '{column}' must increase strictly within each loop, but does not in loop {loop_id} at line {line}: samples out of order or loops not separated"
            ),
            DataError::TooFewPoints { loop_id, points } => write!(
                f,
                "too few points in loop {loop_id}: {points}, need at least {MIN_POINTS}"
            ),
            DataError::NoReversal { loop_id } => write!(
                f,
                "no reversal in loop {loop_id}: H never changes direction, so there is no hysteresis loop to fit"
            ),
            DataError::HAllZero { column } => write!(
                f,
                "H column '{column}' is zero everywhere: wrong column or unit?"
            ),
            DataError::MAllZero { column } => {
                write!(f, "response column '{column}' is zero everywhere: wrong column?")
            }
            DataError::BTooLarge { column, max } => write!(
                f,
                "B column '{column}' reaches |B| = {max:.4e}, far above {MAX_B_TESLA} T: B must be in tesla (gauss or mT?), or is this column M in A/m (use --m-column)?"
            ),
            DataError::MTooLarge { column, max } => write!(
                f,
                "M column '{column}' reaches |M| = {max:.4e} A/m, above any saturation magnetization ({MAX_M:.1e} A/m): wrong unit?"
            ),
            DataError::MLooksLikeTesla { column, max } => write!(
                f,
                "M column '{column}' never exceeds |M| = {max:.4} A/m while H is in A/m: this looks like B in tesla (use --b-column) or a normalized M"
            ),
            DataError::NoLoopInOrder => write!(
                f,
                "no complete loop found in sample order: H must go from a positive tip through a negative one"
            ),
            DataError::NotConstant { column, loop_id, line } => write!(
                f,
                "column '{column}' changes within loop {loop_id} at line {line}: it must be one value per loop"
            ),
            DataError::BadValue { line, column, value, condition } => write!(
                f,
                "line {line}, column '{column}': {value} must be {condition}"
            ),
            DataError::TimeAndFrequency => write!(
                f,
                "both a time and a frequency column: give one (--time-column or --frequency-column; 'off' for the other)"
            ),
        }
    }
}

impl std::error::Error for DataError {}

/// Reads and validates the loops of a CSV file.
pub fn load_csv(path: &Path, opts: &LoadOptions) -> Result<Vec<Loop>, DataError> {
    let file =
        std::fs::File::open(path).map_err(|e| DataError::Io(format!("{}: {e}", path.display())))?;
    load_reader(file, opts)
}

/// Reads and validates the loops of CSV text from any reader.
pub fn load_reader<R: std::io::Read>(
    reader: R,
    opts: &LoadOptions,
) -> Result<Vec<Loop>, DataError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| DataError::Csv(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let find = |name: &str| headers.iter().position(|h| h == name);
    let require = |name: &str| {
        find(name).ok_or_else(|| DataError::MissingColumn {
            name: name.to_string(),
            available: headers.clone(),
        })
    };
    let h_col = require(&opts.h_column)?;
    let (r_name, is_b) = match &opts.response {
        Response::M(n) => (n.clone(), false),
        Response::B(n) => (n.clone(), true),
    };
    let r_col = require(&r_name)?;
    let loop_col = match &opts.split {
        LoopSplit::Column(n) => Some((n.clone(), require(n)?)),
        LoopSplit::Auto => find("loop").map(|i| ("loop".to_string(), i)),
        LoopSplit::Order => None,
    };
    let order_col = match &opts.order_column {
        Some(n) => Some((n.clone(), require(n)?)),
        None => ["time", "t", "index"]
            .iter()
            .find_map(|n| find(n).map(|i| (n.to_string(), i))),
    };
    let optional = |o: &Optional, default: &str| -> Result<Option<(String, usize)>, DataError> {
        match o {
            Optional::Named(n) => Ok(Some((n.clone(), require(n)?))),
            Optional::Auto => Ok(find(default).map(|i| (default.to_string(), i))),
            Optional::Off => Ok(None),
        }
    };
    let time_col = optional(&opts.time_column, TIME_COLUMN)?;
    let freq_col = optional(&opts.frequency_column, FREQUENCY_COLUMN)?;
    if time_col.is_some() && freq_col.is_some() {
        return Err(DataError::TimeAndFrequency);
    }
    let temp_col = match &opts.temperature_column {
        Optional::Named(n) => Some((n.clone(), require(n)?, opts.temperature_unit)),
        Optional::Auto => TEMPERATURE_COLUMNS
            .iter()
            .find_map(|&(n, u)| find(n).map(|i| (n.to_string(), i, u))),
        Optional::Off => None,
    };

    // Rows: (line, loop key, order value, H, response).
    let mut rows: Vec<(u64, String, Option<f64>, f64, f64)> = Vec::new();
    // Their time, frequency and temperature (K), where read.
    let mut extra: Vec<[Option<f64>; 3]> = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| DataError::Csv(e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let num = |i: usize, name: &str| -> Result<f64, DataError> {
            let text = rec.get(i).unwrap_or("");
            let v: f64 = text.parse().map_err(|_| DataError::NotANumber {
                line,
                column: name.to_string(),
                text: text.to_string(),
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(DataError::NonFinite {
                    line,
                    column: name.to_string(),
                })
            }
        };
        let h = num(h_col, &opts.h_column)?;
        let r = num(r_col, &r_name)?;
        let key = match &loop_col {
            Some((_, i)) => rec.get(*i).unwrap_or("").to_string(),
            None => String::new(),
        };
        let ord = match &order_col {
            Some((n, i)) => Some(num(*i, n)?),
            None => None,
        };
        let time = match &time_col {
            Some((n, i)) => Some(num(*i, n)?),
            None => None,
        };
        let freq = match &freq_col {
            Some((n, i)) => {
                let f = num(*i, n)?;
                if f <= 0.0 {
                    return Err(DataError::BadValue {
                        line,
                        column: n.clone(),
                        value: f,
                        condition: "> 0 (Hz)",
                    });
                }
                Some(f)
            }
            None => None,
        };
        let temp = match &temp_col {
            Some((n, i, unit)) => {
                let v = num(*i, n)?;
                let kelvin = match unit {
                    TemperatureUnit::Kelvin => v,
                    TemperatureUnit::Celsius => v + 273.15,
                };
                if kelvin <= 0.0 {
                    return Err(DataError::BadValue {
                        line,
                        column: n.clone(),
                        value: v,
                        condition: "above absolute zero",
                    });
                }
                Some(kelvin)
            }
            None => None,
        };
        rows.push((line, key, ord, h, r));
        extra.push([time, freq, temp]);
    }
    if rows.is_empty() {
        return Err(DataError::Empty);
    }

    // Unit checks on the whole file.
    let h_max = rows.iter().fold(0.0f64, |s, r| s.max(r.3.abs()));
    let r_max = rows.iter().fold(0.0f64, |s, r| s.max(r.4.abs()));
    if h_max == 0.0 {
        return Err(DataError::HAllZero {
            column: opts.h_column.clone(),
        });
    }
    if r_max == 0.0 {
        return Err(DataError::MAllZero { column: r_name });
    }
    if is_b {
        if r_max > MAX_B_TESLA + MU0 * h_max {
            return Err(DataError::BTooLarge {
                column: r_name,
                max: r_max,
            });
        }
        for r in rows.iter_mut() {
            r.4 = r.4 / MU0 - r.3;
        }
    } else if r_max > MAX_M {
        return Err(DataError::MTooLarge {
            column: r_name,
            max: r_max,
        });
    } else if r_max < MAX_B_TESLA && h_max > 1.0 {
        return Err(DataError::MLooksLikeTesla {
            column: r_name,
            max: r_max,
        });
    }

    // Split into loops: index ranges into `rows`.
    let ranges: Vec<(String, Vec<usize>)> = if loop_col.is_some() {
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            match groups.iter_mut().find(|g| g.0 == r.1) {
                Some(g) => g.1.push(i),
                None => groups.push((r.1.clone(), vec![i])),
            }
        }
        groups
    } else {
        let h: Vec<f64> = rows.iter().map(|r| r.3).collect();
        let cuts = order_split(&h);
        if cuts.is_empty() {
            return Err(DataError::NoLoopInOrder);
        }
        cuts.into_iter()
            .enumerate()
            .map(|(n, (a, b))| ((n + 1).to_string(), (a..b).collect()))
            .collect()
    };

    let mut loops = Vec::with_capacity(ranges.len());
    for (id, idx) in ranges {
        if let Some((name, _)) = &order_col {
            for w in idx.windows(2) {
                let (prev, next) = (&rows[w[0]], &rows[w[1]]);
                if next.2 <= prev.2 {
                    return Err(DataError::NotMonotone {
                        column: name.clone(),
                        loop_id: id,
                        line: next.0,
                    });
                }
            }
        }
        if let Some((name, _)) = &time_col {
            for w in idx.windows(2) {
                if extra[w[1]][0] <= extra[w[0]][0] {
                    return Err(DataError::NotMonotone {
                        column: name.clone(),
                        loop_id: id,
                        line: rows[w[1]].0,
                    });
                }
            }
        }
        // The loop's frequency and temperature: one value.
        let mut per_loop = [None, None];
        for (slot, (k, name)) in [
            (1, freq_col.as_ref().map(|c| c.0.clone())),
            (2, temp_col.as_ref().map(|c| c.0.clone())),
        ]
        .into_iter()
        .enumerate()
        {
            let Some(name) = name else { continue };
            let first = extra[idx[0]][k];
            if let Some(&bad) = idx.iter().find(|&&i| extra[i][k] != first) {
                return Err(DataError::NotConstant {
                    column: name,
                    loop_id: id,
                    line: rows[bad].0,
                });
            }
            per_loop[slot] = first;
        }
        let lp = Loop {
            h: idx.iter().map(|&i| rows[i].3).collect(),
            m: idx.iter().map(|&i| rows[i].4).collect(),
            time: time_col
                .as_ref()
                .map(|_| idx.iter().filter_map(|&i| extra[i][0]).collect()),
            frequency: per_loop[0],
            temperature: per_loop[1],
            id,
        };
        check_loop(&lp)?;
        loops.push(lp);
    }
    Ok(loops)
}

/// Checks one loop on its own: enough points and at least one reversal.
pub fn check_loop(lp: &Loop) -> Result<(), DataError> {
    if lp.h.len() < MIN_POINTS {
        return Err(DataError::TooFewPoints {
            loop_id: lp.id.clone(),
            points: lp.h.len(),
        });
    }
    if reversals(&lp.h) == 0 {
        return Err(DataError::NoReversal {
            loop_id: lp.id.clone(),
        });
    }
    Ok(())
}

/// Number of direction changes of a path, ignoring repeated values and
/// wiggles smaller than 1% of its range.
pub fn reversals(h: &[f64]) -> usize {
    let (lo, hi) = h
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), &v| {
            (l.min(v), u.max(v))
        });
    let eps = 0.01 * (hi - lo);
    if eps.is_nan() || eps <= 0.0 {
        return 0;
    }
    let mut count = 0;
    let mut dir = 0i8;
    let mut ext = h[0];
    for &v in &h[1..] {
        match dir {
            1 if v > ext => ext = v,
            1 if ext - v >= eps => {
                count += 1;
                dir = -1;
                ext = v;
            }
            -1 if v < ext => ext = v,
            -1 if v - ext >= eps => {
                count += 1;
                dir = 1;
                ext = v;
            }
            0 if (v - ext).abs() >= eps => {
                dir = if v > ext { 1 } else { -1 };
                ext = v;
            }
            _ => {}
        }
    }
    count
}

/// Splits a sample sequence into loops, each from one positive tip of H to
/// the sample before the next. A tip is the maximum of a positive excursion
/// (H above +5% of max|H| between crossings of zero); samples before the first
/// tip are dropped, and a last part without a negative excursion too.
fn order_split(h: &[f64]) -> Vec<(usize, usize)> {
    let thr = 0.05 * h.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    // Excursions: maximal runs beyond +-thr, separated by runs of the other sign.
    let mut pos_tips = Vec::new();
    let mut neg_after: Vec<bool> = Vec::new();
    let mut state = 0i8;
    let mut best = 0usize;
    for (i, &v) in h.iter().enumerate() {
        let s = if v > thr {
            1
        } else if v < -thr {
            -1
        } else {
            0
        };
        if s == 0 || s == state {
            if state == 1 && s == 1 && v > h[best] {
                best = i;
            }
            continue;
        }
        if state == 1 {
            pos_tips.push(best);
            neg_after.push(false);
        }
        if s == -1 {
            if let Some(last) = neg_after.last_mut() {
                *last = true;
            }
        }
        state = s;
        best = i;
    }
    if state == 1 {
        pos_tips.push(best);
        neg_after.push(false);
    }
    let mut out = Vec::new();
    for (n, &tip) in pos_tips.iter().enumerate() {
        if !neg_after[n] {
            continue;
        }
        // The last loop runs to the end of the data when nothing but its
        // closing rise follows.
        let end = match pos_tips.get(n + 1) {
            Some(_) if n + 2 == pos_tips.len() && !neg_after[n + 1] => h.len(),
            Some(&next) => next,
            None => h.len(),
        };
        out.push((tip, end));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversal_count() {
        assert_eq!(reversals(&[0.0, 1.0, 2.0, 3.0]), 0);
        assert_eq!(reversals(&[0.0, 1.0, 2.0, 1.0, 0.0]), 1);
        assert_eq!(reversals(&[2.0, 0.0, -2.0, 0.0, 2.0]), 1);
        assert_eq!(reversals(&[2.0, -2.0, 2.0, -2.0]), 2);
    }

    #[test]
    fn split_by_order_finds_each_tip() {
        let mut h = Vec::new();
        for amp in [1.0, 2.0] {
            for i in 0..40 {
                let t = i as f64 / 40.0 * std::f64::consts::TAU;
                h.push(amp * t.cos());
            }
        }
        let cuts = order_split(&h);
        assert_eq!(cuts, vec![(0, 40), (40, 80)]);
    }
}
