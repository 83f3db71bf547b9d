//! The error type of a calibration: bad campaigns, options or scenarios, too little data, a
//! cancelled run. Outcomes such as UNEXPLAINED are verdicts in the report, not errors.

use super::campaign::CampaignError;

/// Errors of a calibration (outcomes such as UNEXPLAINED are verdicts, not errors).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Campaign(#[from] CampaignError),
    #[error("invalid option `{field}`: {message} (allowed {allowed})")]
    InvalidOption {
        field: String,
        message: String,
        allowed: String,
    },
    #[error("invalid scenario field `{field}`: {message} (allowed {allowed})")]
    Scenario {
        field: String,
        message: String,
        allowed: String,
    },
    #[error("campaign has {observed} observed cells; at least {needed} are needed")]
    TooFewCells { observed: usize, needed: usize },
    #[error("cancelled by the caller")]
    Cancelled,
}
