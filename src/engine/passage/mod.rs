//! One passage of the bogie over the rail irregularity, and the wear it leaves (DESIGN.md §3.6).
//!
//! This module owns the passage models and the steady contact state they linearise about:
//! - [`LinearPassage`] (`numerics.passage_model = "linear_frequency"`): the passage linearised
//!   about the steady curving state and solved per wavenumber, in the tradition of the
//!   frequency-domain corrugation models (Hempelmann & Knothe 1996, Wear 191; Grassie 2009).
//!   Both wheels of a wheelset are coupled to their rails (4×4 system in the vertical and
//!   lateral forces at the two contacts): wheelset receptance matrix (FE model or modal list),
//!   each rail on a two-layer support (vertical; lateral with the sleeper on the lateral
//!   ballast; with the `rail_roll` effect the rail also rolls on its pad and the offset,
//!   inclined contact gives each rail a 2×2 {vertical, lateral} receptance, `track::roll`;
//!   with the `flexible_sleepers` effect the sleeper is a beam coupling the two rails,
//!   `track::sleeper`, and the rails get cross receptances at the wheelset's section),
//!   linearised Hertz springs, the saturated creep force at each contact (its
//!   modulation by the normal force excites the wheelset; the lateral contact velocity
//!   modulates the slip), a flange spring where the wheel runs on its gauge face, a non-steady
//!   creep lag, the contact filter and the geometric contact-point shift; wear from Archard's
//!   law written as frictional work. The irregularity acts at the evaluated rail only (the
//!   other rail's roughness is uncorrelated with it). The result is a transfer function
//!   H(k) = wear(k)/irregularity(k) per passage, built once per run (plan once, solve many).
//! - [`TimeDomainPassage`] (`numerics.passage_model = "time_domain"` and
//!   `"time_domain_online"`): the bogie's wheelsets stepped in time over the rail on the
//!   finite-element track, Hertz contact and a saturating creep law online, and the wear from
//!   the non-Hertzian non-steady contact along the rail ([`time_domain`]).
//!
//! Conventions (written once): z up, an irregularity crest is r > 0; the contact compression is
//! r - (z_wheel - z_rail); fields vary as e^{ikx} along the rail (e^{iωt}, ω = kv, at the
//! contact); wear removes material, so z <- z·exp(-n H) after n passages and a band grows iff
//! Re H < 0 (arg H between π/2 and 3π/2; near π the wear sits in the troughs).
//!
//! The steady state ([`SteadyContact`]) comes from [`steady_contacts`]: the curving equilibrium
//! (`bogie::curving`), the kinematic estimate ([`kinematic_steady_contacts`]), or the curving
//! equilibrium with the estimate where it does not converge (recorded in `source`). Friction
//! at a contact: the zone's constant µ, Polach's falling µ(s) (`slip_velocity_friction`), or
//! the friction modifier's rising µ(s) ([`FrictionModifier`]; the curving equilibrium then
//!
//! Files, one concern each: [`state`] and [`steady`] (the operating point: its types, and how it is found), [`friction`] (the friction
//! modifier's µ(s)), [`operating_point`] (the creep and wear laws there and their tangents),
//! [`laws`] (what both passages share), [`track_setup`] (the track they see), [`linear`]
//! and [`time_domain`] (the two passage models).

pub mod friction;
pub mod laws;
pub mod linear;
pub mod operating_point;
pub mod state;
pub mod steady;
pub mod time_domain;
pub mod track_setup;

pub use friction::FrictionModifier;
pub use linear::{
    ChainSwitches, ContactMode, CreepTangents, CreepageChain, LinearPassage, TransferTerms,
};
pub use operating_point::Linearised;
pub use state::{PassageError, SteadyContact, Wheelset};
pub use steady::{
    ZoneFrictionFixedPoint, curving_steady_contacts, kinematic_steady_contacts,
    modifier_zone_fixed_point, solve_curving, steady_contacts, steady_contacts_for,
};
pub use time_domain::{
    CreepLaw, NonHertzian, PassageStats, PassageWear, PostOptions, TimeDomainError,
    TimeDomainPassage,
};
pub use track_setup::{apply_ballast_layer, track_params};
