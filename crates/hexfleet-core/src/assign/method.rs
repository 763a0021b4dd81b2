//! The cell assignment methods by name (how they are built:
//! [`Method::assigner_for`]).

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
}
