//! Logging/tracing setup.
