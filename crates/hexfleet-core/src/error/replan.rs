//! Why a re-plan or a flight log cannot be used.

/// A re-plan request or a flight log that cannot be used: each names the
/// value and what would work. The plan it was asked of is left as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplanError {
    /// A moment outside the mission.
    #[error("{at} is outside the mission, which runs from {start} to {end}")]
    TimeOutside {
        /// The moment asked for, `H:MM:SS`.
        at: String,
        /// The first take-off (or the earlier re-plan), `H:MM:SS`.
        start: String,
        /// The last landing, `H:MM:SS`.
        end: String,
    },
    /// A moment that is not a time.
    #[error("{0:?} is not a time: give HH:MM:SS, MM:SS or seconds")]
    BadTime(String),
    /// A UAV id the plan does not have.
    #[error("UAV {uav} does not exist (the plan has UAVs 0 to {last})")]
    NoSuchUav {
        /// The id given.
        uav: usize,
        /// The plan's last UAV.
        last: usize,
    },
    /// A UAV lost before.
    #[error("UAV {uav} is already lost (since {since})")]
    AlreadyLost {
        /// The UAV.
        uav: usize,
        /// When it was lost, `H:MM:SS`.
        since: String,
    },
    /// A UAV said to come back that is not in the air.
    #[error("UAV {uav} is not in the air at {at}: only a UAV in flight can come back early")]
    NotInTheAir {
        /// The UAV.
        uav: usize,
        /// The moment, `H:MM:SS`.
        at: String,
    },
    /// A UAV given twice (lost and back, say).
    #[error("UAV {uav} is named twice (lost, back): give each UAV once")]
    Twice {
        /// The UAV.
        uav: usize,
    },
    /// Every UAV lost with cells left.
    #[error("every UAV is lost: nothing can fly the {open} cells that stay open")]
    EveryUavLost {
        /// The cells not flown.
        open: usize,
    },
    /// A plan flown over an elevation model.
    #[error("re-planning a plan flown over terrain is not supported yet: re-plan it without the elevation model")]
    Terrain,
    /// A log that does not belong to the plan.
    #[error("{source_name}: not a log of this plan: {reason}")]
    OtherPlan {
        /// The log's name.
        source_name: String,
        /// What does not match.
        reason: String,
    },
    /// The plan asked of is not a valid plan.
    #[error("the plan cannot be re-planned: {0}")]
    Plan(String),
    /// Planning the open cells failed.
    #[error(transparent)]
    Planning(#[from] crate::error::PlanError),
    /// A log that cannot be read.
    #[error("{source_name}: {reason}")]
    BadLog {
        /// The log's name.
        source_name: String,
        /// What is wrong, and where.
        reason: String,
    },
}
