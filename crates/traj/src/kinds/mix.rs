//! Mixes of motion kinds for training: shares of robot time, written
//! `functional=0.6,sines=0.1,...` on the command line.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::Kind;

/// Tolerance on the sum of the shares.
const SUM_TOLERANCE: f64 = 1e-6;

/// Shares of robot time per kind: each in (0, 1], summing to 1, each kind at most once, in
/// [`Kind::ALL`] order. The default is functional motions only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mix {
    shares: Vec<(Kind, f64)>,
}

impl Default for Mix {
    fn default() -> Self {
        Self {
            shares: vec![(Kind::Functional, 1.0)],
        }
    }
}

/// A mix that cannot be read; each case names the entry at fault.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum MixError {
    #[error("kind mix is empty (expected e.g. functional=0.6,sines=0.4)")]
    Empty,
    #[error("kind mix entry `{entry}` is not KIND=SHARE")]
    Malformed { entry: String },
    #[error(
        "kind mix entry `{entry}`: unknown kind (functional, sines, long, holds, line, slow, fast)"
    )]
    UnknownKind { entry: String },
    #[error("kind mix entry `{entry}`: the share must be a number in (0, 1]")]
    BadShare { entry: String },
    #[error("kind mix entry `{entry}`: that kind is already in the mix")]
    Duplicate { entry: String },
    #[error("kind mix shares sum to {sum}, not 1")]
    Sum { sum: f64 },
}

impl Mix {
    /// The (kind, share) pairs in [`Kind::ALL`] order.
    pub fn shares(&self) -> &[(Kind, f64)] {
        &self.shares
    }

    /// True for functional motions only (the default).
    pub fn is_functional(&self) -> bool {
        matches!(self.shares[..], [(Kind::Functional, _)])
    }
}

impl FromStr for Mix {
    type Err = MixError;

    fn from_str(s: &str) -> Result<Self, MixError> {
        if s.trim().is_empty() {
            return Err(MixError::Empty);
        }
        let mut shares: Vec<(Kind, f64)> = Vec::new();
        for entry in s.split(',') {
            let err = |f: fn(String) -> MixError| f(entry.to_string());
            let (name, share) = entry
                .split_once('=')
                .ok_or_else(|| err(|entry| MixError::Malformed { entry }))?;
            let kind = Kind::from_name(name.trim())
                .ok_or_else(|| err(|entry| MixError::UnknownKind { entry }))?;
            let share: f64 = (share.trim().parse().ok())
                .filter(|w: &f64| *w > 0.0 && *w <= 1.0)
                .ok_or_else(|| err(|entry| MixError::BadShare { entry }))?;
            if shares.iter().any(|(k, _)| *k == kind) {
                return Err(err(|entry| MixError::Duplicate { entry }));
            }
            shares.push((kind, share));
        }
        let sum: f64 = shares.iter().map(|(_, w)| w).sum();
        if (sum - 1.0).abs() > SUM_TOLERANCE {
            return Err(MixError::Sum { sum });
        }
        shares.sort_by_key(|(k, _)| *k);
        Ok(Mix { shares })
    }
}

impl fmt::Display for Mix {
    /// `functional=0.6,sines=0.4`: parses back to the same mix.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (k, w)) in self.shares.iter().enumerate() {
            let sep = if i == 0 { "" } else { "," };
            write!(f, "{sep}{}={w}", k.name())?;
        }
        Ok(())
    }
}
