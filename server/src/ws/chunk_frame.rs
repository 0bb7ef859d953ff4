//! The binary frame that carries a block of recorded samples to the page.
//!
//! Layout (all little-endian): bytes 0..4 ASCII `HDC1`; u32 run id; u32 index of the first
//! sample in the run; u32 samples per signal n; u32 number of signals m; then m × n f64,
//! column-major in `Signal::ALL` order (all n samples of signal 0, then of signal 1, …).
//!
//! A frame is at most [`MAX_FRAME_BYTES`]: a solver chunk with more samples than fit is sent
//! as several frames of consecutive samples.

use hddas_core::SignalChunk;

/// Magic bytes that open every chunk frame (version 1 of the layout).
pub const CHUNK_MAGIC: [u8; 4] = *b"HDC1";
/// Bytes before the first f64 sample. Not a multiple of 8: a reader that wants a
/// `Float64Array` view copies the payload out (`buffer.slice(20)`) first.
pub const CHUNK_HEADER_BYTES: usize = 20;

/// Largest chunk frame (bytes, header included): 64 KiB. A quarter second at 20 kHz is
/// 5000 samples × 22 signals × 8 bytes = 880 KB in one frame; at 64 KiB (372 samples of 22
/// signals) one frame fits the websocket library's write buffer (128 KiB) with room, a socket
/// that takes one frame per `--stall-timeout-s` window (10 s) is making progress (6.4 KB/s is
/// the slowest reader served), and a ping or close frame waits behind at most one frame
/// (1 s at 64 KB/s). The 20-byte header costs 0.03 %.
pub const MAX_FRAME_BYTES: usize = 64 * 1024;

/// Samples per signal that one frame of `n_signals` signals carries at most (at least 1).
pub fn frame_samples(n_signals: usize) -> usize {
    ((MAX_FRAME_BYTES - CHUNK_HEADER_BYTES) / (8 * n_signals.max(1))).max(1)
}

/// Encodes one chunk of run `id` as one frame, whatever its size. Sample indices beyond u32
/// cannot occur: the longest run the spec allows (120 s at 20 kHz) has 2.4 million samples.
pub fn encode_chunk(id: u32, chunk: &SignalChunk) -> Vec<u8> {
    encode_part(id, chunk, 0, chunk.len())
}

/// Encodes one chunk of run `id` as frames of at most [`MAX_FRAME_BYTES`] each, in order:
/// consecutive samples, together exactly the chunk's.
pub fn encode_chunk_frames(id: u32, chunk: &SignalChunk) -> impl Iterator<Item = Vec<u8>> + '_ {
    let n = chunk.len();
    let per_frame = frame_samples(chunk.columns.len());
    (0..n.div_ceil(per_frame)).map(move |k| {
        let start = k * per_frame;
        encode_part(id, chunk, start, per_frame.min(n - start))
    })
}

/// Samples `start..start + n` of `chunk` as one frame.
fn encode_part(id: u32, chunk: &SignalChunk, start: usize, n: usize) -> Vec<u8> {
    let n_signals = chunk.columns.len();
    let mut out = Vec::with_capacity(CHUNK_HEADER_BYTES + 8 * n * n_signals);
    out.extend_from_slice(&CHUNK_MAGIC);
    for word in [id, to_u32(chunk.first_sample + start), to_u32(n), to_u32(n_signals)] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    for column in &chunk.columns {
        for v in &column[start..start + n] {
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

    #[test]
    fn a_large_chunk_is_split_into_frames_of_at_most_64_kib_of_consecutive_samples() {
        let (n, m) = (5000, 22);
        let columns: Vec<Vec<f64>> = (0..m).map(|j| (0..n).map(|k| (j * n + k) as f64).collect()).collect();
        let chunk = SignalChunk { first_sample: 10_000, columns };
        let frames: Vec<Vec<u8>> = encode_chunk_frames(3, &chunk).collect();
        assert_eq!(frame_samples(m), 372);
        assert_eq!(frames.len(), n.div_ceil(372));
        let mut next = 10_000;
        for f in &frames {
            assert!(f.len() <= MAX_FRAME_BYTES, "{} bytes", f.len());
            let word = |k: usize| u32::from_le_bytes(f[4 + 4 * k..8 + 4 * k].try_into().unwrap()) as usize;
            let (first, count) = (word(1), word(2));
            assert_eq!((word(0), first, word(3)), (3, next, m));
            assert_eq!(f.len(), CHUNK_HEADER_BYTES + 8 * count * m);
            let value = |j: usize, k: usize| {
                let at = CHUNK_HEADER_BYTES + 8 * (j * count + k);
                f64::from_le_bytes(f[at..at + 8].try_into().unwrap())
            };
            for j in [0, m - 1] {
                assert_eq!(value(j, 0), (j * n + first - 10_000) as f64);
                assert_eq!(value(j, count - 1), (j * n + first - 10_000 + count - 1) as f64);
            }
            next += count;
        }
        assert_eq!(next, 10_000 + n);
        let small = SignalChunk { first_sample: 0, columns: vec![vec![1.0; 250]; m] };
        assert_eq!(encode_chunk_frames(1, &small).collect::<Vec<_>>(), vec![encode_chunk(1, &small)]);
    }
}
