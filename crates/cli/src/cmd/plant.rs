//! `--profile` of the commands that run the simulated plant: one argument, one help text and
//! one default for all of them.

use sim::{Profile, SimError};

/// Which simulated plant a command runs on.
#[derive(clap::Args, Debug)]
pub struct PlantArg {
    /// Plant profile: a built-in name (baxter, sawyer) or a profile TOML file (default: baxter).
    #[arg(long = "profile", value_name = "PROFILE")]
    spec: Option<String>,
}

impl PlantArg {
    /// The profile named, or Baxter's when none is.
    pub fn load(&self) -> Result<Profile, SimError> {
        Profile::resolve(self.spec.as_deref().unwrap_or("baxter"))
    }
}
