//! Saved state as CBOR bytes: what a checkpoint keeps of the engine and each observer.
//! CBOR round-trips f64 values bit for bit (NaN and infinities included), which an exact
//! resume needs. Below the run and the analyses, so both use it.

use serde::{Deserialize, Serialize};

/// Saved state that did not decode: a checkpoint from another version, or damaged.
#[derive(Debug, thiserror::Error)]
#[error("the saved state does not decode: {0}")]
pub struct DecodeError(#[from] ciborium::de::Error<std::io::Error>);

/// CBOR bytes of a value.
pub fn to_bytes<T: Serialize>(v: &T) -> Vec<u8> {
    let mut out = Vec::new();
    ciborium::into_writer(v, &mut out).expect("writing CBOR into memory does not fail");
    out
}

/// A value from CBOR bytes.
pub fn from_bytes<T: for<'de> Deserialize<'de>>(b: &[u8]) -> Result<T, DecodeError> {
    Ok(ciborium::from_reader(b)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_bit_for_bit_and_garbage_is_an_error() {
        let v = vec![0.1_f64, -0.0, f64::NAN, f64::INFINITY, 1e-308];
        let back: Vec<f64> = from_bytes(&to_bytes(&v)).unwrap();
        let bits = |x: &[f64]| x.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&v), bits(&back));
        assert!(from_bytes::<Vec<f64>>(&[0xff, 0x00]).is_err());
    }
}
