//! A settled member on disk, bit for bit: what an interrupted SR-MI ensemble resumes from.
//!
//! After impact `j` of an SR-MI chain the crystal is brought back to rest
//! ([`crate::run::settle::resettle`]); that settled state (positions, velocities, time, exact `f64`
//! bits) and its [`SettledReport`] are stored beside member `j`'s summary, so that impact `j + 1`
//! restarts from it instead of replaying impacts `0..=j`. The radii, masses, contacts and walls
//! are not stored: they are rebuilt from the scene and the realization index, which the manifest
//! pins.
//!
//! **Format** (`resettled.state`, little-endian): the magic `GCSTATE1`; the particle count `n`
//! (u64); the time; `n` positions and `n` velocities (x, y), every float as its IEEE-754 bits
//! (u64); the report's length (u64) and the report as JSON in which every float is written as the
//! 16 hex digits of its bits (decimal JSON floats need not read back to the same bits); an
//! FNV-1a 64 checksum of everything before it. [`decode`] refuses a file with another magic, a
//! wrong length or checksum, another particle count, non-finite values or a report of another
//! realization or impact: a damaged file is never taken for a state.
use crate::model::assemble::assemble_with;
use crate::model::realization::realize;
use crate::model::scene::Resolved;
use crate::run::settle::{Member, SettledReport, member_box};
use dem_core::Vec2;
use serde_json::{Number, Value};

/// File name of a stored state, in a member's folder.
pub const FILE: &str = "resettled.state";
const MAGIC: &[u8; 8] = b"GCSTATE1";

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Every float of `v` replaced by the hex string of its bits (integers stay numbers).
fn floats_to_bits(v: Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => {
            Value::String(format!("{:016x}", n.as_f64().expect("f64").to_bits()))
        }
        Value::Array(a) => Value::Array(a.into_iter().map(floats_to_bits).collect()),
        Value::Object(o) => {
            Value::Object(o.into_iter().map(|(k, v)| (k, floats_to_bits(v))).collect())
        }
        v => v,
    }
}

/// The inverse of [`floats_to_bits`].
fn bits_to_floats(v: Value) -> Result<Value, String> {
    Ok(match v {
        Value::String(s) => {
            let bits = u64::from_str_radix(&s, 16).map_err(|_| format!("bad float bits {s:?}"))?;
            Value::Number(
                Number::from_f64(f64::from_bits(bits))
                    .ok_or_else(|| format!("non-finite float bits {s}"))?,
            )
        }
        Value::Array(a) => Value::Array(
            a.into_iter()
                .map(bits_to_floats)
                .collect::<Result<_, _>>()?,
        ),
        Value::Object(o) => Value::Object(
            o.into_iter()
                .map(|(k, v)| Ok((k, bits_to_floats(v)?)))
                .collect::<Result<_, String>>()?,
        ),
        v => v,
    })
}

/// The bytes of `member`'s settled state and report.
pub fn encode(member: &Member) -> Vec<u8> {
    let s = &member.assembled.state;
    let mut b = Vec::with_capacity(8 * (4 + 4 * s.len()) + 1024);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(s.len() as u64).to_le_bytes());
    b.extend_from_slice(&s.time().to_bits().to_le_bytes());
    for p in s.pos().iter().chain(s.vel()) {
        b.extend_from_slice(&p.x.to_bits().to_le_bytes());
        b.extend_from_slice(&p.y.to_bits().to_le_bytes());
    }
    let report = serde_json::to_vec(&floats_to_bits(
        serde_json::to_value(&member.report).expect("serialisable"),
    ))
    .expect("serialisable");
    b.extend_from_slice(&(report.len() as u64).to_le_bytes());
    b.extend_from_slice(&report);
    let sum = fnv1a(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// Reads 8 bytes at `*at`.
fn word(bytes: &[u8], at: &mut usize) -> Result<u64, String> {
    let w = bytes
        .get(*at..*at + 8)
        .ok_or_else(|| "truncated".to_string())?;
    *at += 8;
    Ok(u64::from_le_bytes(w.try_into().expect("8 bytes")))
}

/// The member stored in `bytes`: realization `realization` of `scene`, rebuilt, with the stored
/// positions, velocities and time, and the stored report, which must be that of a settling after
/// `impacts_before` impacts. An error says what is wrong with the file.
pub fn decode(
    bytes: &[u8],
    scene: &Resolved,
    realization: u64,
    impacts_before: usize,
) -> Result<Member, String> {
    if bytes.len() < 16 + 8 || &bytes[..8] != MAGIC {
        return Err("not a settled-state file".into());
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
        return Err("checksum mismatch (damaged file)".into());
    }
    let mut at = 8;
    let n = word(body, &mut at)? as usize;
    let radii = realize(scene, realization).map_err(|e| e.to_string())?;
    let mut assembled = assemble_with(
        &crate::run::settle::elastic(scene),
        &radii,
        Some(member_box(scene)),
    )
    .map_err(|e| e.to_string())?;
    if n != assembled.state.len() {
        return Err(format!(
            "{n} particles, the scene has {}",
            assembled.state.len()
        ));
    }
    let f = |at: &mut usize| -> Result<f64, String> {
        let x = f64::from_bits(word(body, at)?);
        x.is_finite()
            .then_some(x)
            .ok_or_else(|| "non-finite value".to_string())
    };
    let t = f(&mut at)?;
    let mut vecs = Vec::with_capacity(2 * n);
    for _ in 0..2 * n {
        vecs.push(Vec2::new(f(&mut at)?, f(&mut at)?));
    }
    let len = word(body, &mut at)? as usize;
    if body.len() != at + len {
        return Err("wrong length".into());
    }
    let value: Value = serde_json::from_slice(&body[at..]).map_err(|e| format!("report: {e}"))?;
    let report: SettledReport =
        serde_json::from_value(bits_to_floats(value)?).map_err(|e| format!("report: {e}"))?;
    if report.realization != realization || report.impacts_before != impacts_before {
        return Err(format!(
            "the state of realization {} after {} impacts, not of realization {realization} after \
             {impacts_before}",
            report.realization, report.impacts_before
        ));
    }
    {
        let (time, pos, vel, _) = assembled.state.kinematics_mut();
        *time = t;
        pos.copy_from_slice(&vecs[..n]);
        vel.copy_from_slice(&vecs[n..]);
    }
    Ok(Member {
        assembled,
        realization: radii,
        report,
    })
}
