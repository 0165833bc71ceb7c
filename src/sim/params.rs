//! Parameter vectors for a simulation: the compiled model's defaults with some parameters set.
//!
//! A [`ParamSet`] is the one way callers override parameters (the CLI's `--set`, the golf layer's
//! launch conditions and fitted coefficients, optimizers): it takes typed [`ParamId`]s or names,
//! refuses parameters that may not be set, and yields the full vector with every derived
//! parameter recomputed from the values set (a parameter whose default is an expression of
//! others follows them unless it is set itself).

use thiserror::Error;

use crate::reduce::ParamId;

use super::model::CompiledModel;

/// Why a parameter could not be set.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum ParamSetError {
    /// No parameter of that name.
    #[error(
        "model `{model}` has no parameter `{name}`{}",
        if .close.is_empty() { String::new() } else { format!(" (did you mean {}?)", .close.join(", ")) }
    )]
    Unknown {
        /// Model name.
        model: String,
        /// The name asked for.
        name: String,
        /// Parameters whose dotted name ends with it, or that it ends with.
        close: Vec<String>,
    },
    /// The parameter may not be modified (Modelica's `final`; a derived parameter).
    #[error("parameter `{name}` of `{model}` is final and cannot be set")]
    Final {
        /// Model name.
        model: String,
        /// The parameter.
        name: String,
    },
    /// Assignments of one model's parameter set applied to another model.
    #[error("parameters of model `{from}` cannot be applied to model `{model}`")]
    OtherModel {
        /// The model being set.
        model: String,
        /// The model the assignments belong to.
        from: String,
    },
}

/// The parameters of one simulation of a [`CompiledModel`]: its defaults, with the values
/// [`set`](Self::set) so far (the last value set for a parameter wins).
#[derive(Clone, Debug)]
pub struct ParamSet<'m> {
    model: &'m CompiledModel,
    set: Vec<Option<f64>>,
}

impl<'m> ParamSet<'m> {
    /// The defaults of `model`, nothing set.
    pub fn new(model: &'m CompiledModel) -> Self {
        Self {
            model,
            set: vec![None; model.params().len()],
        }
    }

    /// The model the parameters belong to.
    pub fn model(&self) -> &'m CompiledModel {
        self.model
    }

    /// The parameter called `name`, with close names in the error when there is none.
    pub fn id(&self, name: &str) -> Result<ParamId, ParamSetError> {
        let params = self.model.params();
        params.get(name).ok_or_else(|| ParamSetError::Unknown {
            model: self.model.name().to_string(),
            name: name.to_string(),
            close: params
                .names()
                .as_slice()
                .iter()
                .filter(|n| n.ends_with(name) || name.ends_with(n.as_str()))
                .cloned()
                .collect(),
        })
    }

    /// Sets parameter `id` to `value` (SI).
    pub fn set(&mut self, id: ParamId, value: f64) -> Result<&mut Self, ParamSetError> {
        if !self.model.params()[id].settable {
            return Err(ParamSetError::Final {
                model: self.model.name().to_string(),
                name: self.model.params().name(id).to_string(),
            });
        }
        self.set[id.index()] = Some(value);
        Ok(self)
    }

    /// Sets the parameter called `name` to `value` (SI) and returns its id.
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<ParamId, ParamSetError> {
        let id = self.id(name)?;
        self.set(id, value)?;
        Ok(id)
    }

    /// Sets every parameter that `other` sets, to its value there (so `other` wins).
    pub fn apply(&mut self, other: &ParamSet<'_>) -> Result<&mut Self, ParamSetError> {
        // The same model, or a clone of it (same parameter names in the same order).
        let same = std::ptr::eq(self.model, other.model)
            || self.model.params().names().as_slice() == other.model.params().names().as_slice();
        if !same {
            return Err(ParamSetError::OtherModel {
                model: self.model.name().to_string(),
                from: other.model.name().to_string(),
            });
        }
        for (k, v) in other.set.iter().enumerate() {
            if v.is_some() {
                self.set[k] = *v;
            }
        }
        Ok(self)
    }

    /// The value set for `id`, if any (not the default).
    pub fn get(&self, id: ParamId) -> Option<f64> {
        self.set[id.index()]
    }

    /// The full parameter vector, shape `[n_p]` (index with [`ParamId::index`]): the values
    /// set, and the defaults of the others, derived ones recomputed from what was set.
    pub fn values(&self) -> Vec<f64> {
        self.model.programs().parameters(&self.set)
    }
}
