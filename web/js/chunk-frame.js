// @ts-check
// Binary chunk frames of protocol v1 (little-endian):
//   bytes 0..4 "HDC1" · u32 id · u32 first_sample · u32 n_samples · u32 n_signals ·
//   then n_signals × n_samples f64, column-major in the server's signal order.

export const CHUNK_MAGIC = 'HDC1';
export const CHUNK_HEADER_BYTES = 20;

/**
 * @typedef {object} Chunk one decoded frame
 * @property {number} id run id
 * @property {number} firstSample index of the frame's first sample in the run
 * @property {number} nSamples samples per signal in this frame
 * @property {number} nSignals
 * @property {Float64Array[]} columns one per signal, in the server's signal order
 */

/**
 * Decodes one frame. Columns are copied out of the frame into their own Float64Arrays, so a
 * frame whose payload does not start on an 8-byte boundary still decodes.
 * @param {ArrayBuffer} buffer
 * @returns {Chunk}
 */
export function decodeChunkFrame(buffer) {
  if (buffer.byteLength < CHUNK_HEADER_BYTES) {
    throw new Error(`chunk frame too short: ${buffer.byteLength} bytes`);
  }
  const view = new DataView(buffer);
  const magic = String.fromCharCode(view.getUint8(0), view.getUint8(1), view.getUint8(2), view.getUint8(3));
  if (magic !== CHUNK_MAGIC) throw new Error(`chunk frame has magic "${magic}", expected "${CHUNK_MAGIC}"`);
  const id = view.getUint32(4, true);
  const firstSample = view.getUint32(8, true);
  const nSamples = view.getUint32(12, true);
  const nSignals = view.getUint32(16, true);
  const expected = CHUNK_HEADER_BYTES + 8 * nSamples * nSignals;
  if (buffer.byteLength !== expected) {
    throw new Error(`chunk frame has ${buffer.byteLength} bytes, header says ${expected}`);
  }
  /** @type {Float64Array[]} */
  const columns = new Array(nSignals);
  // Little-endian hosts (all current browsers) can view the payload directly when aligned.
  const aligned = CHUNK_HEADER_BYTES % 8 === 0 && littleEndianHost();
  for (let s = 0; s < nSignals; s++) {
    const offset = CHUNK_HEADER_BYTES + 8 * nSamples * s;
    if (aligned) {
      columns[s] = new Float64Array(buffer.slice(offset, offset + 8 * nSamples));
    } else {
      const col = new Float64Array(nSamples);
      for (let k = 0; k < nSamples; k++) col[k] = view.getFloat64(offset + 8 * k, true);
      columns[s] = col;
    }
  }
  return { id, firstSample, nSamples, nSignals, columns };
}

/** @type {boolean | null} */
let hostIsLittle = null;
function littleEndianHost() {
  if (hostIsLittle === null) hostIsLittle = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
  return hostIsLittle;
}
