//! What names a cell and how the cells are laid: the vocabulary that the
//! grid and the polygon areas' tessellation share.

use serde::{Deserialize, Serialize};

/// Index of a cell in its grid (row-major, from 0).
pub type CellId = u32;

/// How the hexagonal lattice is laid over the area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    /// The paper's layout: centres inside the rectangle, lattice anchored at `(d/2, r/2)`.
    #[default]
    Paper,
    /// Full coverage: every point of the rectangle is within `r` of a centre.
    Cover,
}

impl Layout {
    /// Every layout, in display order.
    pub const ALL: [Layout; 2] = [Layout::Paper, Layout::Cover];

    /// The layout's name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Paper => "paper",
            Layout::Cover => "cover",
        }
    }
}
