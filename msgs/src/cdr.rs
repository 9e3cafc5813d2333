//! CDR (XCDR1) encoding with the 4-byte encapsulation header, as RustDDS puts it on the wire
//! and rosbag2 stores it in bags: `00 01 00 00` (CDR little-endian, options 0) followed by the
//! body (ROS-NOTES §3). Uses `cdr-encoding`, the codec RustDDS itself uses.

use byteorder::{BigEndian, LittleEndian};
use serde::{de::DeserializeOwned, Serialize};

/// Encapsulation header of a little-endian plain-CDR payload (representation id CDR_LE).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why a CDR payload could not be encoded or decoded.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    /// The payload is shorter than the 4-byte encapsulation header.
    #[error("CDR payload of {0} bytes has no 4-byte encapsulation header")]
    TooShort(usize),
    /// The representation id is not plain CDR (XCDR2 and PL_CDR are not supported).
    #[error("unsupported CDR representation id {0:02x} {1:02x} (expected 00 00 or 00 01)")]
    Representation(u8, u8),
    /// The codec failed (wrong type for the bytes, truncated body, unsupported serde type).
    #[error("CDR codec: {0}")]
    Codec(#[from] cdr_encoding::Error),
}

/// Encodes `value` as header + little-endian CDR body.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = Vec::with_capacity(64);
    encode_into(value, &mut out)?;
    Ok(out)
}

/// Appends header + little-endian CDR body of `value` to `out` (reuses its allocation).
pub fn encode_into<T: Serialize>(value: &T, out: &mut Vec<u8>) -> Result<(), CdrError> {
    out.extend_from_slice(&CDR_LE_HEADER);
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut *out, value)?;
    Ok(())
}

/// Decodes header + CDR body (little- or big-endian, as the header says).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    if bytes.len() < 4 {
        return Err(CdrError::TooShort(bytes.len()));
    }
    let body = &bytes[4..];
    let (value, _) = match (bytes[0], bytes[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<T, LittleEndian>(body)?,
        (0x00, 0x00) => cdr_encoding::from_bytes::<T, BigEndian>(body)?,
        (a, b) => return Err(CdrError::Representation(a, b)),
    };
    Ok(value)
}
