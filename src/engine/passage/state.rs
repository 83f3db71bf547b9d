//! The steady contact state of one wheel on one rail, the wheelset it belongs to, and why a
//! passage could not be built: the types every passage file shares.

use serde::Serialize;

use crate::engine::rail::Rail;

/// Which wheelset of the bogie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Wheelset {
    Leading,
    Trailing,
}

/// Why a passage could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PassageError {
    #[error("contact: {0}")]
    Contact(String),
    #[error("track: {0}")]
    Track(String),
    #[error("effects.{first} and effects.{second} cannot both be on: {why}")]
    ConflictingEffects {
        first: &'static str,
        second: &'static str,
        why: &'static str,
    },
    #[error("steady contact of the {wheelset:?} wheelset on the {rail:?} rail is invalid: {what}")]
    Steady {
        wheelset: Wheelset,
        rail: Rail,
        what: String,
    },
}

/// The steady contact state of one wheel on one rail (the operating point of the linearised
/// passage).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyContact {
    pub wheelset: Wheelset,
    pub rail: Rail,
    pub normal_force_n: f64,
    pub friction: f64,
    /// Longitudinal creepage ξ and lateral creepage η (rigid slip / rolling speed).
    pub creepage_longitudinal: f64,
    pub creepage_lateral: f64,
    /// Angle of attack of the wheelset [rad].
    pub angle_of_attack_rad: f64,
    /// Hertz semi-axes [m] (a along the rail) and approach [m].
    pub a_m: f64,
    pub b_m: f64,
    pub approach_m: f64,
    /// Creep force magnitude / (µ N).
    pub traction_ratio: f64,
    pub full_sliding: bool,
    /// The `friction_modifier` effect treats this contact (low rail, high-rail crown; not
    /// the lubricated gauge face): its friction is the modifier's µ(s), `friction` is µ at
    /// the steady sliding velocity.
    pub friction_modified: bool,
    /// Flange contact on this rail (two-point contact, lateral constraint).
    pub flange_contact: bool,
    /// Rail profile coordinate t of the contact [m] (from the head centre line, + toward the
    /// field side): the curving solver's contact position; 0 from the kinematic estimate,
    /// which has no contact geometry. Read by the `rail_roll` effect (offset vertical load).
    pub rail_contact_offset_m: f64,
    /// Wear depth of one passage of this wheel [m] (uniform part).
    pub wear_depth_per_passage_m: f64,
    /// Where the operating point came from: `curving_solver`, `kinematic_estimate`, or
    /// `kinematic_estimate (curving solver: <error with residual>)` when
    /// `numerics.steady_state = "curving_solver_or_estimate"` fell back (reported, not silent).
    pub source: String,
}
