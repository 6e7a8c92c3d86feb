//! Which parameters are estimated, and the coordinates the estimator moves
//! them in.

use crate::params::RawParams;

/// The parameters that can be estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Estimated {
    Ms = 0,
    A = 1,
    Alpha = 2,
    K = 3,
    C = 4,
}

/// The number of parameters that can be estimated.
pub const PARAMETER_COUNT: usize = 5;

impl Estimated {
    /// All of them, in the order the estimator's vectors hold them.
    pub const ALL: [Estimated; PARAMETER_COUNT] = [
        Estimated::Ms,
        Estimated::A,
        Estimated::Alpha,
        Estimated::K,
        Estimated::C,
    ];

    /// The parameter's name, as the model's parameters spell it.
    pub fn name(self) -> &'static str {
        match self {
            Estimated::Ms => "Ms",
            Estimated::A => "a",
            Estimated::Alpha => "alpha",
            Estimated::K => "k",
            Estimated::C => "c",
        }
    }

    /// The parameter of that name.
    pub fn from_name(name: &str) -> Option<Estimated> {
        Estimated::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn value_of(self, raw: &RawParams) -> f64 {
        match self {
            Estimated::Ms => raw.ms,
            Estimated::A => raw.a,
            Estimated::Alpha => raw.alpha,
            Estimated::K => raw.k,
            Estimated::C => raw.c,
        }
    }

    pub fn set_in(self, raw: &mut RawParams, value: f64) {
        match self {
            Estimated::Ms => raw.ms = value,
            Estimated::A => raw.a = value,
            Estimated::Alpha => raw.alpha = value,
            Estimated::K => raw.k = value,
            Estimated::C => raw.c = value,
        }
    }

    /// Positive parameters are estimated in their logarithm (relative steps,
    /// and positive whatever the step); alpha (of either sign, or zero) and c
    /// (zero allowed) linearly, relative to a scale of their nominal value.
    fn logarithmic(self) -> bool {
        matches!(self, Estimated::Ms | Estimated::A | Estimated::K)
    }
}

/// A set of estimated parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ParameterSet(u8);

impl ParameterSet {
    /// The default: Ms and a, the two parameters that carry the tracking
    /// error's variance.
    pub const MS_A: ParameterSet = ParameterSet(1 << Estimated::Ms as u8 | 1 << Estimated::A as u8);
    pub const EMPTY: ParameterSet = ParameterSet(0);

    pub fn of(parameters: &[Estimated]) -> ParameterSet {
        ParameterSet(parameters.iter().fold(0, |bits, &p| bits | 1 << p as u8))
    }

    pub fn contains(self, p: Estimated) -> bool {
        self.0 & (1 << p as u8) != 0
    }

    pub fn with(self, p: Estimated) -> ParameterSet {
        ParameterSet(self.0 | 1 << p as u8)
    }

    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The members, in the order of [`Estimated::ALL`].
    pub fn iter(self) -> impl Iterator<Item = Estimated> {
        Estimated::ALL
            .into_iter()
            .filter(move |&p| self.contains(p))
    }

    /// The set as bits (bit `p as u8` for parameter p), for a stored state.
    pub fn bits(self) -> u8 {
        self.0
    }

    /// The set of those bits; `None` for bits that name no parameter.
    pub fn from_bits(bits: u8) -> Option<ParameterSet> {
        (bits >> PARAMETER_COUNT == 0).then_some(ParameterSet(bits))
    }

    /// The names, comma-separated (`"Ms, a"`).
    pub fn names(self) -> String {
        self.iter()
            .map(Estimated::name)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The estimator's coordinate `theta` of each parameter around a nominal
/// parameter set `p0`: `ln(p/p0)` for Ms, a and k, `(p - p0)/scale` for
/// alpha and c,
/// with `scale` the magnitude of the nominal value (a hundredth of the
/// coupling scale `a/Ms` for alpha = 0, 0.01 for c = 0). One unit of theta
/// is thus a relative change of the nominal value for every parameter, and
/// `theta = 0` is the nominal value exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordinates {
    nominal: RawParams,
    scale: [f64; PARAMETER_COUNT],
}

impl Coordinates {
    pub fn new(nominal: RawParams) -> Coordinates {
        let mut scale = [0.0; PARAMETER_COUNT];
        for p in Estimated::ALL {
            let x = p.value_of(&nominal);
            scale[p as usize] = match p {
                _ if p.logarithmic() => 1.0,
                _ if x != 0.0 => x.abs(),
                Estimated::Alpha => 0.01 * nominal.a / nominal.ms,
                _ => 0.01,
            };
        }
        Coordinates { nominal, scale }
    }

    pub fn nominal(&self) -> &RawParams {
        &self.nominal
    }

    /// `theta` of the parameter value `x`.
    pub fn theta(&self, p: Estimated, x: f64) -> f64 {
        if p.logarithmic() {
            (x / p.value_of(&self.nominal)).ln()
        } else {
            (x - p.value_of(&self.nominal)) / self.scale[p as usize]
        }
    }

    /// The parameter value of `theta`.
    pub fn value(&self, p: Estimated, theta: f64) -> f64 {
        if p.logarithmic() {
            p.value_of(&self.nominal) * theta.exp()
        } else {
            p.value_of(&self.nominal) + theta * self.scale[p as usize]
        }
    }

    /// `dp/dtheta` at the parameter value `x`.
    pub fn jacobian(&self, p: Estimated, x: f64) -> f64 {
        if p.logarithmic() {
            x
        } else {
            self.scale[p as usize]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PAPER;

    #[test]
    fn coordinates_round_trip_and_their_jacobian_is_the_difference() {
        let mut raw = PAPER;
        raw.alpha = 0.0;
        for nominal in [PAPER, raw] {
            let coords = Coordinates::new(nominal);
            for p in Estimated::ALL {
                let x = p.value_of(&nominal) * 1.03 + 1e-3;
                let t = coords.theta(p, x);
                assert!((coords.value(p, t) - x).abs() <= 1e-14 * x.abs(), "{p:?}");
                assert_eq!(coords.value(p, 0.0), p.value_of(&nominal), "{p:?}");
                let e = 1e-6;
                let fd = (coords.value(p, t + e) - coords.value(p, t - e)) / (2.0 * e);
                let j = coords.jacobian(p, x);
                assert!((fd - j).abs() <= 1e-8 * j.abs(), "{p:?}: {fd} {j}");
            }
        }
    }

    #[test]
    fn sets_and_names() {
        let set = ParameterSet::MS_A;
        assert_eq!(set.names(), "Ms, a");
        assert_eq!(set.len(), 2);
        assert_eq!(ParameterSet::from_bits(set.bits()), Some(set));
        assert_eq!(ParameterSet::from_bits(1 << 5), None);
        let all = ParameterSet::of(&Estimated::ALL);
        assert_eq!(all.names(), "Ms, a, alpha, k, c");
        for p in Estimated::ALL {
            assert_eq!(Estimated::from_name(p.name()), Some(p));
        }
        assert_eq!(Estimated::from_name("v_max"), None);
    }
}
