//! Byte format of a serialized FMU state: a tag, the model's GUID, the state machine
//! phase, time, continuous state and all variable values, little endian. The model itself
//! is rebuilt from the values on use.

use crate::instance::Snapshot;
use crate::phase::Phase;

const TAG: &[u8; 8] = b"FMUSYNS1";

const PHASES: [Phase; 8] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::StepComplete,
    Phase::Terminated,
    Phase::Error,
    Phase::Fatal,
];

/// Serializes `s` for the model with `guid`.
pub fn to_bytes<M>(s: &Snapshot<M>, guid: &str) -> Vec<u8> {
    let mut b = Vec::with_capacity(64 + 8 * (s.values.len() + s.x.len()));
    b.extend_from_slice(TAG);
    b.extend_from_slice(&(guid.len() as u64).to_le_bytes());
    b.extend_from_slice(guid.as_bytes());
    b.push(PHASES.iter().position(|p| *p == s.phase).unwrap_or(0) as u8);
    b.extend_from_slice(&s.time.to_le_bytes());
    for v in [&s.x, &s.values] {
        b.extend_from_slice(&(v.len() as u64).to_le_bytes());
        for x in v.iter() {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
    b
}

/// Parses bytes written by [`to_bytes`] for the same model (`guid`, `nx` states, `nv`
/// variables).
pub fn from_bytes<M>(bytes: &[u8], guid: &str, nx: usize, nv: usize) -> Result<Snapshot<M>, String> {
    let mut r = Reader(bytes);
    if r.take(8)? != TAG {
        return Err("not a serialized state of an fmusyn FMU".into());
    }
    let n = r.u64()? as usize;
    if r.take(n)? != guid.as_bytes() {
        return Err("serialized state belongs to another model (GUID differs)".into());
    }
    let phase = *PHASES
        .get(r.take(1)?[0] as usize)
        .ok_or("serialized state has an invalid phase")?;
    let time = r.f64()?;
    let x = r.vec(nx)?;
    let values = r.vec(nv)?;
    if !r.0.is_empty() {
        return Err(format!("serialized state has {} trailing bytes", r.0.len()));
    }
    Ok(Snapshot {
        phase,
        time,
        values,
        x,
        model: None,
    })
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err("serialized state is truncated".into());
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }

    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }

    fn vec(&mut self, expected: usize) -> Result<Vec<f64>, String> {
        let n = self.u64()? as usize;
        if n != expected {
            return Err(format!(
                "serialized state has {n} values where {expected} are expected"
            ));
        }
        (0..n).map(|_| self.f64()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_rejections() {
        let s: Snapshot<()> = Snapshot {
            phase: Phase::StepComplete,
            time: 1.25,
            values: vec![1.0, -2.0, 3.5],
            x: vec![0.5],
            model: None,
        };
        let b = to_bytes(&s, "{g}");
        let back: Snapshot<()> = from_bytes(&b, "{g}", 1, 3).unwrap();
        assert_eq!(
            (back.phase, back.time, back.values, back.x),
            (s.phase, s.time, s.values, s.x)
        );
        assert!(
            from_bytes::<()>(&b, "{other}", 1, 3)
                .unwrap_err()
                .contains("GUID")
        );
        assert!(
            from_bytes::<()>(&b[..b.len() - 1], "{g}", 1, 3)
                .unwrap_err()
                .contains("truncated")
        );
        assert!(from_bytes::<()>(&b, "{g}", 2, 3).is_err());
        assert!(from_bytes::<()>(b"garbage!", "{g}", 1, 3).is_err());
    }
}
