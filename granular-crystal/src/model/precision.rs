//! Precision as a dial: the contact forces in f64 (the default, [`dem_core::ContactList`]) or in
//! f32 in displacement form ([`dem_contacts::DisplacementContacts`]: overlaps from the
//! displacements relative to the positions at the start of the run, which keeps the digits
//! absolute f32 positions lose). Walls and everything else stay f64; so do the state and the
//! integrator, so only the force evaluation changes. `crystal --precision f32`, `[run] precision`
//! in a scene file; the accuracy study charts it as `verlet-f32`.
use crate::model::error::{AppError, AppResult};
use dem_contacts::{DisplacementContacts, Hertz, HertzSphereSphere, TensionCutoff};
use dem_core::{ContactList, ForceModel, ForceTerm, Vec2};

/// The float type of the contact forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// f64 from absolute positions (the reference path).
    #[default]
    F64,
    /// f32 in displacement form.
    F32,
}

impl Precision {
    /// Parses `f64` or `f32`; `field` names the field in the error.
    pub fn parse(field: &str, s: &str) -> AppResult<Self> {
        match s {
            "f64" => Ok(Precision::F64),
            "f32" => Ok(Precision::F32),
            _ => Err(AppError::invalid(field, s, "f64, f32")),
        }
    }

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

/// `model` with its contact lists evaluated at `precision`: unchanged for f64; for f32 every
/// Hertz contact list (the crystal's and the chain's laws) becomes a displacement-form term
/// with reference sites `sites` (the positions at the start of the run). Other terms are kept.
pub fn model_at(precision: Precision, model: &ForceModel, sites: &[Vec2]) -> AppResult<ForceModel> {
    if precision == Precision::F64 {
        return Ok(model.clone());
    }
    let mut out = ForceModel::new();
    for term in model.terms() {
        out.push(f32_term(term.as_ref(), sites)?.unwrap_or_else(|| term.clone()));
    }
    Ok(out)
}

fn f32_term(term: &dyn ForceTerm, sites: &[Vec2]) -> AppResult<Option<Box<dyn ForceTerm>>> {
    let any = term.as_any();
    let boxed = if let Some(l) = any.downcast_ref::<ContactList<TensionCutoff<Hertz>>>() {
        Box::new(DisplacementContacts::new(l, sites).map_err(AppError::Model)?)
            as Box<dyn ForceTerm>
    } else if let Some(l) = any.downcast_ref::<ContactList<TensionCutoff<HertzSphereSphere>>>() {
        Box::new(DisplacementContacts::new(l, sites).map_err(AppError::Model)?)
    } else {
        return Ok(None);
    };
    Ok(Some(boxed))
}
