//! Raw CDR samples for RustDDS readers and writers: the bytes pass through undecoded.

use ros2_client::dds::rustdds::{bytes::Bytes, no_key, RepresentationIdentifier, Timestamp};

/// One sample as rosbag2 stores it: the 4-byte encapsulation header, then the CDR body.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawCdr {
    /// Header + body.
    pub data: Vec<u8>,
}

/// Why a raw sample could not pass.
#[derive(Debug, thiserror::Error)]
pub enum RawError {
    /// Only little-endian plain CDR can be written (RustDDS writers have one fixed encoding).
    #[error("cannot republish a sample with representation {0:02x} {1:02x}: only CDR_LE")]
    Representation(u8, u8),
    /// Shorter than the encapsulation header.
    #[error("sample of {0} bytes has no encapsulation header")]
    TooShort(usize),
}

/// The adapter for `create_simple_datareader_no_key::<RawCdr, RawAdapter>` and
/// `create_datawriter_no_key::<RawCdr, RawAdapter>`.
pub struct RawAdapter;

/// The decoder of [`RawAdapter`]: copies the body behind a rebuilt header.
#[derive(Clone, Copy, Debug, Default)]
pub struct RawDecoder;

const ENCODINGS: [RepresentationIdentifier; 2] = [
    RepresentationIdentifier::CDR_LE,
    RepresentationIdentifier::CDR_BE,
];

impl no_key::DeserializerAdapter<RawCdr> for RawAdapter {
    type Error = RawError;
    type Decoded = RawCdr;

    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &ENCODINGS
    }

    fn transform_decoded(decoded: RawCdr) -> RawCdr {
        decoded
    }
}

impl no_key::DefaultDecoder<RawCdr> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

impl<'de> no_key::Decode<'de, RawCdr> for RawDecoder {
    type Error = RawError;

    fn decode_bytes(
        self,
        input_bytes: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawCdr, RawError> {
        let mut data = Vec::with_capacity(4 + input_bytes.len());
        data.extend_from_slice(&encoding.to_bytes());
        data.extend_from_slice(&[0, 0]);
        data.extend_from_slice(input_bytes);
        Ok(RawCdr { data })
    }
}

impl no_key::SerializerAdapter<RawCdr> for RawAdapter {
    type Error = RawError;

    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }

    fn to_bytes(value: &RawCdr) -> Result<Bytes, RawError> {
        check_le(&value.data)?;
        Ok(Bytes::copy_from_slice(&value.data[4..]))
    }
}

/// Checks that `data` is header + little-endian plain CDR (what [`RawAdapter`] can write).
pub fn check_le(data: &[u8]) -> Result<(), RawError> {
    if data.len() < 4 {
        return Err(RawError::TooShort(data.len()));
    }
    if data[0] != 0 || data[1] != 1 {
        return Err(RawError::Representation(data[0], data[1]));
    }
    Ok(())
}

/// A DDS timestamp as ns since the epoch (`None` for the invalid timestamp).
pub fn timestamp_ns(t: Timestamp) -> Option<u64> {
    if t == Timestamp::INVALID || t == Timestamp::INFINITE {
        return None;
    }
    let ticks = t.to_ticks();
    let secs = ticks >> 32;
    let frac = ticks & 0xFFFF_FFFF;
    Some(secs * 1_000_000_000 + ((frac * 1_000_000_000) >> 32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use no_key::{Decode, SerializerAdapter};

    #[test]
    fn round_trip_keeps_the_bytes() {
        let body = [1u8, 2, 3, 4, 5];
        let raw = RawDecoder
            .decode_bytes(&body, RepresentationIdentifier::CDR_LE)
            .expect("decode");
        assert_eq!(raw.data, [0, 1, 0, 0, 1, 2, 3, 4, 5]);
        let out = RawAdapter::to_bytes(&raw).expect("encode");
        assert_eq!(&out[..], &body);
        let be = RawDecoder
            .decode_bytes(&body, RepresentationIdentifier::CDR_BE)
            .expect("decode");
        assert_eq!(&be.data[..4], &[0, 0, 0, 0]);
        assert!(RawAdapter::to_bytes(&be).is_err());
        assert!(RawAdapter::to_bytes(&RawCdr { data: vec![0, 1] }).is_err());
    }

    #[test]
    fn timestamps() {
        let t = Timestamp::from_ticks((1_700_000_000u64 << 32) | 0x8000_0000);
        assert_eq!(timestamp_ns(t), Some(1_700_000_000_500_000_000));
        assert_eq!(timestamp_ns(Timestamp::INVALID), None);
    }
}
