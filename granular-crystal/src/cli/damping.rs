//! The damping flags shared by `crystal`, `chain`, `ensemble`, `paper` and `collision`.
use crate::model::damping::{Damping, DampingSpec, PairSpec, from_flags};
use crate::model::error::{AppError, AppResult};
use clap::Args;

/// `--damping`, `--restitution`, `--damping-time`.
#[derive(Debug, Clone, Default, Args)]
pub struct DampingArgs {
    /// Contact damping: none (default: the paper's elastic contacts), tsuji (with
    /// --restitution) or kuwabara-kono (with --damping-time).
    #[arg(long, value_name = "MODEL")]
    pub damping: Option<String>,
    /// Tsuji: the restitution coefficient of a binary collision, in (0, 1].
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub restitution: Option<f64>,
    /// Kuwabara-Kono: the material damping time A, s (restitution falls with impact speed).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub damping_time: Option<f64>,
    /// A Tsuji restitution for some contacts of a crystal scene, repeatable: KIND=E,
    /// MAT_A,MAT_B=E or KIND:MAT_A,MAT_B=E (kinds: sphere-sphere, sphere-cylinder, striker,
    /// wall; E in (0, 1], or none for elastic). Other contacts take --damping's law (default
    /// none). Replaces the scene's `[damping]` table, as the other flags do.
    #[arg(long, value_name = "CONTACTS=E")]
    pub damping_pair: Vec<String>,
}

/// The allowed form of `--damping-pair`, for messages.
const PAIR_FORM: &str = "KIND=E, MAT_A,MAT_B=E or KIND:MAT_A,MAT_B=E (KIND one of sphere-sphere, sphere-cylinder, striker, wall; E a restitution in (0, 1] or none)";

/// One `--damping-pair` value as a table entry (the restitution and kind checked here, the
/// materials against the scene when it is resolved).
pub fn parse_pair(text: &str) -> AppResult<PairSpec> {
    let bad = || AppError::invalid("--damping-pair", text, PAIR_FORM);
    let (contacts, value) = text.rsplit_once('=').ok_or_else(bad)?;
    let (kind, materials) = match contacts.split_once(':') {
        Some((k, m)) => (Some(k), Some(m)),
        None if contacts.contains(',') => (None, Some(contacts)),
        None => (Some(contacts), None),
    };
    let kind = kind
        .map(|k| {
            crate::model::damping::Kind::parse("--damping-pair (kind)", k.trim())
                .map(|_| k.trim().to_string())
        })
        .transpose()?;
    let materials = match materials {
        Some(m) => {
            let names: Vec<String> = m.split(',').map(|x| x.trim().to_string()).collect();
            if names.len() != 2 || names.iter().any(String::is_empty) {
                return Err(bad());
            }
            Some(names)
        }
        None => None,
    };
    let value = value.trim();
    let (model, restitution) = if value == "none" {
        (Some("none".to_string()), None)
    } else {
        let e: f64 = value.parse().map_err(|_| bad())?;
        if !(e > 0.0 && e <= 1.0) {
            return Err(AppError::invalid(
                "--damping-pair (restitution)",
                text,
                "a restitution in (0, 1] (or none) after the '='",
            ));
        }
        (Some("tsuji".to_string()), Some(e))
    };
    Ok(PairSpec {
        materials,
        kind,
        model,
        restitution,
        damping_time_s: None,
    })
}

impl DampingArgs {
    /// The damping, validated with the flags' names: one law for every contact
    /// (`--damping-pair` refused: it needs a crystal scene's contacts, [`DampingArgs::spec`]).
    pub fn resolve(&self) -> AppResult<Option<Damping>> {
        if let Some(p) = self.damping_pair.first() {
            return Err(AppError::invalid(
                "--damping-pair",
                p,
                "not with this subcommand (one law for every contact: --damping; a per-pair table is for crystal scenes, or a scene file's [damping] table)",
            ));
        }
        self.default_law()
    }

    fn default_law(&self) -> AppResult<Option<Damping>> {
        from_flags(self.damping.as_deref(), self.restitution, self.damping_time)
    }

    /// As a scene's `[damping]` (validated first with the flags' names); `None` when no flag
    /// was given, so that the scene stays what it was.
    pub fn spec(&self) -> AppResult<Option<DampingSpec>> {
        self.default_law()?;
        let pair = (self.damping_pair.iter())
            .map(|p| parse_pair(p))
            .collect::<AppResult<Vec<_>>>()?;
        let given = self.damping.is_some()
            || self.restitution.is_some()
            || self.damping_time.is_some()
            || !pair.is_empty();
        Ok(given.then(|| DampingSpec {
            model: self.damping.clone().unwrap_or_else(|| "none".into()),
            restitution: self.restitution,
            damping_time_s: self.damping_time,
            pair,
            flags: true,
        }))
    }
}
