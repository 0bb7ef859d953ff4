//! The binary frame that carries a block of recorded samples to the page.
//!
//! Layout (all little-endian): bytes 0..4 ASCII `HDC1`; u32 run id; u32 index of the first
//! sample in the run; u32 samples per signal n; u32 number of signals m; then m × n f64,
//! column-major in `Signal::ALL` order (all n samples of signal 0, then of signal 1, …).

use hddas_core::SignalChunk;

/// Magic bytes that open every chunk frame (version 1 of the layout).
pub const CHUNK_MAGIC: [u8; 4] = *b"HDC1";
/// Bytes before the first f64 sample. Not a multiple of 8: a reader that wants a
/// `Float64Array` view copies the payload out (`buffer.slice(20)`) first.
pub const CHUNK_HEADER_BYTES: usize = 20;

/// Encodes one chunk of run `id`. Sample indices beyond u32 cannot occur: the longest run
/// the spec allows (120 s at 20 kHz) has 2.4 million samples.
pub fn encode_chunk(id: u32, chunk: &SignalChunk) -> Vec<u8> {
    let n_samples = chunk.len();
    let n_signals = chunk.columns.len();
    let mut out = Vec::with_capacity(CHUNK_HEADER_BYTES + 8 * n_samples * n_signals);
    out.extend_from_slice(&CHUNK_MAGIC);
    for word in [id, to_u32(chunk.first_sample), to_u32(n_samples), to_u32(n_signals)] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    for column in &chunk.columns {
        for v in column {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_header_then_columns() {
        let chunk = SignalChunk { first_sample: 7, columns: vec![vec![1.0, 2.0], vec![-0.5, 3.25]] };
        let bytes = encode_chunk(42, &chunk);
        assert_eq!(bytes.len(), CHUNK_HEADER_BYTES + 4 * 8);
        assert_eq!(&bytes[0..4], b"HDC1");
        let word = |k: usize| u32::from_le_bytes(bytes[4 + 4 * k..8 + 4 * k].try_into().unwrap());
        assert_eq!([word(0), word(1), word(2), word(3)], [42, 7, 2, 2]);
        let value = |k: usize| f64::from_le_bytes(bytes[20 + 8 * k..28 + 8 * k].try_into().unwrap());
        assert_eq!([value(0), value(1), value(2), value(3)], [1.0, 2.0, -0.5, 3.25]);
    }
}
