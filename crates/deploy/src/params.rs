//! Named parameter tensors: the framework-free form a model is stored, trained and deployed in.

use crate::arch::Spec;
use crate::error::DeployError;

/// One named tensor, row-major f32.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// dynoNet/PyTorch-style name.
    pub name: String,
    /// Shape.
    pub shape: Vec<usize>,
    /// Values, row-major, `shape.iter().product()` of them.
    pub data: Vec<f32>,
}

/// An ordered set of named tensors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    /// The tensors, in file order.
    pub list: Vec<Param>,
}

fn param_err(name: &str, what: String) -> DeployError {
    DeployError::Param {
        name: name.into(),
        what,
    }
}

impl Params {
    /// The tensor called `name`, of whatever shape.
    pub fn find(&self, name: &str) -> Result<&Param, DeployError> {
        self.list
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| param_err(name, "missing".into()))
    }

    /// The tensor called `name`, checked against `shape`.
    pub fn get(&self, name: &str, shape: &[usize]) -> Result<&Param, DeployError> {
        let p = self.find(name)?;
        if p.shape != shape {
            return Err(param_err(
                name,
                format!("shape {:?}, expected {:?}", p.shape, shape),
            ));
        }
        Ok(p)
    }

    /// Checks, without copying, that these are exactly `specs`: same names and shapes in the
    /// same order, each holding as many values as its shape says, all finite.
    pub fn check(&self, specs: &[Spec]) -> Result<(), DeployError> {
        for s in specs {
            let p = self.get(&s.name, &s.shape)?;
            if p.data.len() != s.shape.iter().product::<usize>() {
                return Err(param_err(&s.name, format!("{} values", p.data.len())));
            }
            if p.data.iter().any(|v| !v.is_finite()) {
                return Err(param_err(&s.name, "non-finite weight".into()));
            }
        }
        if let Some(extra) = self
            .list
            .iter()
            .find(|p| !specs.iter().any(|s| s.name == p.name))
        {
            return Err(param_err(
                &extra.name,
                "not part of this architecture".into(),
            ));
        }
        Ok(())
    }

    /// Moves the tensors named by `specs` out of `self`, in their order, with shapes checked.
    pub fn take(&mut self, specs: &[Spec]) -> Result<Params, DeployError> {
        let mut list = Vec::with_capacity(specs.len());
        for s in specs {
            let i = self
                .list
                .iter()
                .position(|p| p.name == s.name)
                .ok_or_else(|| param_err(&s.name, "missing".into()))?;
            let p = self.list.swap_remove(i);
            if p.shape != s.shape {
                return Err(param_err(
                    &s.name,
                    format!("shape {:?}, expected {:?}", p.shape, s.shape),
                ));
            }
            list.push(p);
        }
        Ok(Params { list })
    }

    /// Moves out the tensors whose names start with `prefix`, with the prefix removed.
    pub fn take_prefixed(&mut self, prefix: &str) -> Params {
        let (inner, rest): (Vec<Param>, Vec<Param>) = std::mem::take(&mut self.list)
            .into_iter()
            .partition(|p| p.name.starts_with(prefix));
        self.list = rest;
        let list = inner
            .into_iter()
            .map(|mut p| {
                p.name.drain(..prefix.len());
                p
            })
            .collect();
        Params { list }
    }

    /// Total number of scalars.
    pub fn count(&self) -> usize {
        self.list.iter().map(|p| p.data.len()).sum()
    }
}
