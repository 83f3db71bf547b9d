//! Server configuration: flags and `CORRUGATION_*` environment variables (parsed by clap in
//! `cli/serve.rs`) become one validated [`Config`] at start; nothing reads the environment
//! later. Bearer tokens are configured only as salted SHA-256 hashes ([`TokenHash`]) and are
//! never printed (their `Debug` is redacted).
//!
//! Must not: open sockets or files, or start work.

use std::fmt;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use sha2::{Digest, Sha256};

/// What a token may do. `Submit` implies `Read`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Scope {
    Read,
    Submit,
}

impl Scope {
    pub fn as_str(self) -> &'static str {
        match self {
            Scope::Read => "read",
            Scope::Submit => "submit",
        }
    }
}

/// One accepted bearer token, stored as `sha256(salt || token)`.
///
/// Wire form (in `CORRUGATION_TOKENS`, comma-separated): `SCOPE:SALT:HEX_SHA256`, e.g. made by
/// `printf '%s%s' "$SALT" "$TOKEN" | sha256sum`.
#[derive(Clone, PartialEq, Eq)]
pub struct TokenHash {
    pub scope: Scope,
    salt: String,
    sha256: [u8; 32],
}

impl fmt::Debug for TokenHash {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "TokenHash {{ scope: {:?}, .. }}", self.scope)
    }
}

impl TokenHash {
    /// Hash a secret (tests, tooling). The secret itself is not kept.
    pub fn from_secret(scope: Scope, salt: &str, secret: &str) -> TokenHash {
        TokenHash {
            scope,
            salt: salt.to_owned(),
            sha256: digest(salt, secret),
        }
    }

    /// The `SCOPE:SALT:HEX` wire form.
    pub fn to_spec(&self) -> String {
        format!(
            "{}:{}:{}",
            self.scope.as_str(),
            self.salt,
            hex::encode(self.sha256)
        )
    }

    /// Parse `SCOPE:SALT:HEX_SHA256`.
    pub fn parse(spec: &str) -> Result<TokenHash, ConfigError> {
        let bad = |why: &str| ConfigError::Invalid {
            field: "tokens",
            message: why.to_owned(),
            allowed: "comma-separated SCOPE:SALT:HEX_SHA256 with SCOPE one of: read, submit; \
                      SALT non-empty without ':'; 64 hex digits"
                .into(),
        };
        let mut parts = spec.trim().split(':');
        let (Some(scope), Some(salt), Some(hash), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(bad("a token entry does not have three ':'-separated parts"));
        };
        let scope = match scope {
            "read" => Scope::Read,
            "submit" => Scope::Submit,
            _ => return Err(bad("unknown scope")),
        };
        if salt.is_empty() {
            return Err(bad("empty salt"));
        }
        let bytes = hex::decode(hash).map_err(|_| bad("hash is not hex"))?;
        let sha256: [u8; 32] = bytes.try_into().map_err(|_| bad("hash is not 32 bytes"))?;
        Ok(TokenHash {
            scope,
            salt: salt.to_owned(),
            sha256,
        })
    }

    /// Does `secret` hash to this entry? Constant-time in the digest comparison.
    pub fn matches(&self, secret: &str) -> bool {
        let d = digest(&self.salt, secret);
        d.iter()
            .zip(self.sha256.iter())
            .fold(0u8, |acc, (a, b)| acc | (a ^ b))
            == 0
    }
}

fn digest(salt: &str, secret: &str) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(salt.as_bytes());
    h.update(secret.as_bytes());
    h.finalize().into()
}

/// Parse a comma-separated token list (empty string: no tokens).
pub fn parse_tokens(list: &str) -> Result<Vec<TokenHash>, ConfigError> {
    list.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(TokenHash::parse)
        .collect()
}

/// A configuration value that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("configuration `{field}`: {message} (allowed: {allowed})")]
    Invalid {
        field: &'static str,
        message: String,
        allowed: String,
    },
    #[error(
        "binding to non-loopback address {bind} requires bearer tokens (set CORRUGATION_TOKENS)"
    )]
    AuthRequired { bind: SocketAddr },
}

/// The validated server configuration.
#[derive(Debug, Clone)]
pub struct Config {
    /// Listen address; port 0 picks a free port (tests).
    pub bind: SocketAddr,
    /// SQLite file, created on first start.
    pub database: PathBuf,
    /// Worker threads running engine computations, 1..=64. Default 2 (one per core of a
    /// small VM; each run is single-threaded CPU work).
    pub workers: usize,
    /// Accepted bearer tokens. Empty = no authentication (loopback only).
    pub tokens: Vec<TokenHash>,
    /// Lease length, 1 s ..= 1 h. Default 30 s: an order of magnitude above the heartbeat so
    /// one slow commit does not lose the lease, short enough that a crashed server's runs
    /// resume within half a minute of a restart.
    pub lease: Duration,
    /// Claims per job before it is failed, 1..=100. Default 3.
    pub max_attempts: u32,
    /// Request body limit, 1 KiB ..= 16 MiB. Default 256 KiB (a scenario with a measured
    /// profile of ~10^4 samples fits).
    pub body_limit_bytes: usize,
    /// Server-side cap on planned iterations of one run, 1..=100000. Default 500.
    pub max_iterations: u32,
    /// Time given to running iterations on SIGINT/SIGTERM before the process exits anyway,
    /// 0..=600 s. Default 30 s.
    pub shutdown_grace: Duration,
    /// Pause after each stored iteration (test pacing only; default 0).
    pub debug_iteration_delay: Duration,
    /// Retention by age: finished jobs older than this are deleted, 1 h ..= 100 years.
    /// Default none (kept). Succeeded guidance sweeps and calibrations a sweep uses are kept.
    pub retention_max_age: Option<Duration>,
    /// Retention by size: the oldest finished jobs are deleted while the database's used
    /// size exceeds this, 1 MiB ..= 1 TiB. Default none. Same protection as by age.
    pub retention_max_bytes: Option<u64>,
}

impl Config {
    /// Defaults for a local server on `bind` with database `database`.
    pub fn new(bind: SocketAddr, database: PathBuf) -> Config {
        Config {
            bind,
            database,
            workers: 2,
            tokens: Vec::new(),
            lease: Duration::from_secs(30),
            max_attempts: 3,
            body_limit_bytes: 256 * 1024,
            max_iterations: 500,
            shutdown_grace: Duration::from_secs(30),
            debug_iteration_delay: Duration::ZERO,
            retention_max_age: None,
            retention_max_bytes: None,
        }
    }

    /// Heartbeat period: a third of the lease.
    pub fn heartbeat(&self) -> Duration {
        self.lease / 3
    }

    /// Is authentication enforced?
    pub fn auth_enabled(&self) -> bool {
        !self.tokens.is_empty()
    }

    /// Check every range; refuse a non-loopback bind without tokens.
    pub fn validate(&self) -> Result<(), ConfigError> {
        fn range<T: PartialOrd + fmt::Display>(
            field: &'static str,
            v: T,
            lo: T,
            hi: T,
            unit: &str,
        ) -> Result<(), ConfigError> {
            if v < lo || v > hi {
                return Err(ConfigError::Invalid {
                    field,
                    message: format!("{v}{unit} is out of range"),
                    allowed: format!("{lo}..={hi}{unit}"),
                });
            }
            Ok(())
        }
        range("workers", self.workers, 1, 64, "")?;
        range("lease_secs", self.lease.as_secs_f64(), 1.0, 3600.0, " s")?;
        range("max_attempts", self.max_attempts, 1, 100, "")?;
        range(
            "body_limit_bytes",
            self.body_limit_bytes,
            1024,
            16 << 20,
            "",
        )?;
        range("max_iterations", self.max_iterations, 1, 100_000, "")?;
        range(
            "shutdown_grace_secs",
            self.shutdown_grace.as_secs_f64(),
            0.0,
            600.0,
            " s",
        )?;
        range(
            "debug_iteration_delay_ms",
            self.debug_iteration_delay.as_millis(),
            0,
            60_000,
            "",
        )?;
        if let Some(age) = self.retention_max_age {
            range(
                "retention_days",
                age.as_secs_f64() / 86_400.0,
                1.0 / 24.0,
                36_525.0,
                " d",
            )?;
        }
        if let Some(bytes) = self.retention_max_bytes {
            range("retention_max_mb", bytes >> 20, 1, 1 << 20, " MiB")?;
        }
        if !self.bind.ip().is_loopback() && self.tokens.is_empty() {
            return Err(ConfigError::AuthRequired { bind: self.bind });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn token_hash_round_trips_and_matches_only_its_secret() {
        let t = TokenHash::from_secret(Scope::Submit, "pepper", "s3cret");
        let parsed = TokenHash::parse(&t.to_spec()).unwrap();
        assert_eq!(parsed, t);
        assert!(parsed.matches("s3cret"));
        assert!(!parsed.matches("s3cre"));
        assert!(
            !format!("{t:?}").contains("pepper"),
            "Debug must not leak salt"
        );
        // Known vector: sha256("ab") (salt "a", secret "b").
        let known = TokenHash::parse(
            "read:a:fb8e20fc2e4c3f248c60c39bd652f3c1347298bb977b8b4d5903b85055620603",
        )
        .unwrap();
        assert!(
            known.matches("b"),
            "sha256(salt || secret) must match sha256sum"
        );
        assert!(TokenHash::parse("admin:a:00").is_err());
        assert!(parse_tokens("").unwrap().is_empty());
    }

    #[test]
    fn non_loopback_requires_tokens_and_ranges_are_checked() {
        let mut c = Config::new("0.0.0.0:8080".parse().unwrap(), "x.db".into());
        assert!(matches!(
            c.validate(),
            Err(ConfigError::AuthRequired { .. })
        ));
        c.tokens = vec![TokenHash::from_secret(Scope::Read, "s", "t")];
        assert!(c.validate().is_ok());
        c.workers = 0;
        assert!(
            matches!(
                c.validate(),
                Err(ConfigError::Invalid {
                    field: "workers",
                    ..
                })
            ),
            "workers = 0 refused"
        );
    }
}
