//! What a scenario chooses: the cell assignment method and how hard the
//! tours are optimised. Low in the crate, so that the scenario, the
//! assigners and the tour planner all name them without importing one
//! another (how a method is built: [`crate::assign`]'s `Method::assigner_for`).

use serde::{Deserialize, Serialize};

/// The cell assignment methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's cluster formation (Algorithm 1).
    #[default]
    Cluster,
    /// The paper's coalition formation, a hedonic game (Algorithm 2), read
    /// as only cells still in their singleton coalition playing, ties to
    /// the smallest coalition: the reading nearest to the paper's figures
    /// ([`crate::assign::readings::Reading::COALITION`]).
    Coalition,
    /// Coalition formation with every cell playing in every round (this
    /// project's first reading of Algorithm 2).
    #[serde(rename = "coalition-all")]
    #[cfg_attr(feature = "clap", value(name = "coalition-all"))]
    CoalitionAll,
    /// Beyond the paper: regions balanced on mission time (min-max), with
    /// 2-opt + Or-opt tours.
    Balanced,
}

impl Method {
    /// Every method, in display order.
    pub const ALL: [Method; 4] = [Method::Cluster, Method::Coalition, Method::CoalitionAll, Method::Balanced];

    /// The method's name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Cluster => "cluster",
            Method::Coalition => "coalition",
            Method::CoalitionAll => "coalition-all",
            Method::Balanced => "balanced",
        }
    }

    /// The tour local search this method's plans use with
    /// [`Tours::Paper`]: the paper's methods keep
    /// plain 2-opt, the balanced method adds Or-opt.
    pub fn tour_options(self) -> TourOptions {
        TourOptions { or_opt: self == Method::Balanced, kicks: false }
    }
}

/// Which moves the local search makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TourOptions {
    /// Or-opt segment moves on top of 2-opt.
    pub or_opt: bool,
    /// Iterated local search from the first local optimum: kicks that
    /// exchange two short stretches, each kept only when the tour settles
    /// shorter ([`crate::tour::two_opt::TwoOpt::with_kicks`]).
    pub kicks: bool,
}

/// How hard a plan's tours are optimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Tours {
    /// As the paper (and earlier releases): plain 2-opt for the paper's
    /// methods, 2-opt + Or-opt for the balanced method.
    Paper,
    /// 2-opt + Or-opt, then iterated local search, for every method; tours of
    /// at most 12 points solved exactly.
    #[default]
    Best,
}

impl Tours {
    /// Both settings, in display order.
    pub const ALL: [Tours; 2] = [Tours::Paper, Tours::Best];

    /// The setting's name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Tours::Paper => "paper",
            Tours::Best => "best",
        }
    }

    /// The plan files written before this setting existed: their tours
    /// were made the paper's way.
    pub fn earlier() -> Tours {
        Tours::Paper
    }

    /// The local search for `method`'s tours.
    pub fn options(self, method: Method) -> TourOptions {
        match self {
            Tours::Paper => method.tour_options(),
            Tours::Best => TourOptions { or_opt: true, kicks: true },
        }
    }
}
