//! Configuration from flags and CORRUGATION_* environment variables.
