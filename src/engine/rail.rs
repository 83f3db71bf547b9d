//! Which rail of the curve: the one name every engine module shares for a rail.

use serde::{Deserialize, Serialize};

/// Which rail of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rail {
    Low,
    High,
}

impl Rail {
    /// The rail on the other side of the track.
    pub fn other(self) -> Rail {
        match self {
            Rail::Low => Rail::High,
            Rail::High => Rail::Low,
        }
    }
}
