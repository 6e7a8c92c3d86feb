//! What a commit did that the host should hear of: an excursion of the
//! compensator into saturation began or ended, or the pole rule came into
//! use. A commit reports only which of them happened ([`Notices`]); their
//! texts ([`Notice`]) are made only when there is something to report, so
//! that the common step reports nothing at no cost. The instance logs them.

/// The excursions a committed state is in, each reported once when it
/// begins (and the saturation when it ends).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Excursions {
    /// v sits at the limit.
    pub saturated: bool,
    /// The pole rule is in use.
    pub pole: bool,
}

/// What one commit reports, in order: at most a pole event and a saturation
/// warning or a reachable-again event.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Notices {
    pole_began: bool,
    saturation: Option<SaturationChange>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SaturationChange {
    Began,
    Ended,
}

/// Something a commit did, with what it reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Notice {
    /// u_d became unreachable: v sits at the limit (a warning).
    Saturated {
        time: f64,
        u_d: f64,
        v_max: f64,
        v: f64,
    },
    /// u_d is reachable again after a saturation (an event).
    Reachable { time: f64, u_d: f64 },
    /// The susceptibility reached its pole and the pole rule applies (an event).
    Pole { time: f64 },
}

/// What the notices of a commit report on: the committed time, input and
/// command, and the limit.
pub(super) struct Committed {
    pub time: f64,
    pub u_d: f64,
    pub v_max: f64,
    pub v: f64,
}

impl Notices {
    /// The notices of a commit from a state in the excursions `before` to
    /// one in `after`.
    #[inline(always)]
    pub(super) fn between(before: Excursions, after: Excursions) -> Notices {
        Notices {
            pole_began: after.pole && !before.pole,
            saturation: match (after.saturated, before.saturated) {
                (true, false) => Some(SaturationChange::Began),
                (false, true) => Some(SaturationChange::Ended),
                _ => None,
            },
        }
    }

    /// Nothing to report (the common step).
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        !self.pole_began && self.saturation.is_none()
    }

    /// The notices in order, with what they report.
    pub(super) fn describe(self, at: Committed) -> impl Iterator<Item = Notice> {
        let time = at.time;
        let pole = self.pole_began.then_some(Notice::Pole { time });
        let saturation = self.saturation.map(|change| match change {
            SaturationChange::Began => Notice::Saturated {
                time,
                u_d: at.u_d,
                v_max: at.v_max,
                v: at.v,
            },
            SaturationChange::Ended => Notice::Reachable { time, u_d: at.u_d },
        });
        pole.into_iter().chain(saturation)
    }
}

impl Notice {
    pub fn is_warning(&self) -> bool {
        matches!(self, Notice::Saturated { .. })
    }

    pub fn text(&self) -> String {
        match *self {
            Notice::Saturated { time, u_d, v_max, v } => format!(
                "t = {time}: u_d = {u_d} is not reachable within |v| <= v_max = {v_max}; v saturates at {v}"
            ),
            Notice::Reachable { time, u_d } => format!("t = {time}: u_d = {u_d} is reachable again"),
            Notice::Pole { time } => format!(
                "t = {time}: the susceptibility reached its pole; the pole rule keeps it finite"
            ),
        }
    }
}
