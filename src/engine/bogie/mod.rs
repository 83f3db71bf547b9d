//! Bogie models (issue 3): a rigid frame on two wheelsets through the primary suspension.
//!
//! Owns [`curving`], the quasi-static (steady-state) curving equilibrium;
//! [`consistency`], the joint search of its unverified parameters against the thesis trends;
//! and [`ensemble`], the solve's failure rate over their plausible box. The time-domain
//! dynamics of the passage may add `dynamics` here. Must not do IO or own contact mechanics
//! (that is [`crate::engine::contact`]) or profile geometry ([`crate::engine::geometry`]).

pub mod consistency;
pub mod curving;
pub mod ensemble;

pub use curving::{
    Bogie, CurvingCase, CurvingError, CurvingSolution, FrictionLaw, FrictionZones, solve,
    solve_continued, solve_pseudo_transient, solve_with_fallback, sweep,
};
