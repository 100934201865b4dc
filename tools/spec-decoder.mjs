// spec-decoder.mjs: a pure JavaScript decoder for .ptz version 1 files (FORMAT.md 1.1).
//
// Written from FORMAT.md alone (no C++ source, header or WASM glue was read), as a
// clean-room check that the specification is complete: tests/web/spec.test.mjs
// compares its output with the native decoder's raw grid bit for bit.  It is a
// reference / fallback decoder: clarity first, speed second.  Section numbers in the
// comments ("§2.2") are those of FORMAT.md.
//
//   import { decode } from './spec-decoder.mjs';
//   const { header, grid } = decode(bytes);   // grid: Uint32Array x,y,z per point, decode order
//
// Every byte is treated as hostile: any rule of the spec that is broken throws a
// PtzError (code 'invalid'); counts are checked against the file size and against
// `maxPoints` before anything is allocated; all loops are bounded by counts from the
// file.  Occupancy chunks (section 6) and attribute streams (section 7) are not
// specified yet, so files that use them are refused with code 'unsupported' (§1.4).

const MAGIC = [0x89, 0x50, 0x54, 0x5a];
const HEADER_BYTES = 64;
const ATTRIBUTE_ENTRY_BYTES = 8;
const CHUNK_ENTRY_BYTES = 40;       // plus 4 x attribute_count (§1.2)
const MAX_ATTRIBUTES = 8;
const MAX_CHUNKS = 2 ** 20;
/** Default cap on decoded points (12 bytes each in the output grid). */
export const DEFAULT_MAX_POINTS = 2 ** 25;
/**
 * A unique vertex costs at least one adaptive `terminal` decision in the tree stream.
 * No model probability exceeds about 65465/65536 (§2.1 rates stop moving the
 * estimate near the ends), so a decision costs at least ~0.0015 bit, i.e. one tree
 * byte carries fewer than ~5,200 vertices.  8,192 per byte (+ slack) is a safe bound
 * that only rejects impossible files; it lets us refuse absurd counts before allocating.
 */
const MAX_VERTICES_PER_TREE_BYTE = 8192;

/** The decoder's only error: `code` is 'invalid' (§1.4 says the file is) or 'unsupported'. */
export class PtzError extends Error {
  constructor(message, code) {
    super(`ptz: ${message}`);
    this.name = 'PtzError';
    this.code = code;
  }
}

function fail(message) {
  throw new PtzError(message, 'invalid');
}

function unsupported(message) {
  throw new PtzError(message, 'unsupported');
}

const hex = (u32) => u32.toString(16).padStart(8, '0');

// ---------------------------------------------------------------------------------
// §1.3 CRC-32 (zlib / PNG)

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

/** CRC-32 of bytes [start, end); `previous` continues the CRC of the bytes before (as zlib's crc32()). */
export function crc32(bytes, start = 0, end = bytes.length, previous = 0) {
  let c = (previous ^ 0xffffffff) >>> 0;
  for (let i = start; i < end; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

// ---------------------------------------------------------------------------------
// §2.1 Bit models, kept in one pool of typed arrays per chunk.

/** SLOW[n]: min(1 + floor(log2(n + 1)), 6) for n < 63, 7 for n = 63. */
const SLOW = (() => {
  const t = new Uint8Array(64);
  for (let n = 0; n < 63; n++) t[n] = Math.min(1 + Math.floor(Math.log2(n + 1)), 6);
  t[63] = 7;
  return t;
})();

class ModelPool {
  constructor() {
    this.size = 0;
  }
  /** Reserves `n` models and returns the index of the first. */
  alloc(n) {
    const first = this.size;
    this.size += n;
    return first;
  }
  /** Called once every model is reserved: all start at (32768, 32768, 0). */
  init() {
    this.fast = new Uint16Array(this.size).fill(32768);
    this.slow = new Uint16Array(this.size).fill(32768);
    this.seen = new Uint8Array(this.size);
  }
}

// UInt model layout (§2.2): 33 `length` models, then 33 x 3 `mantissa` models.
const UINT_MODELS = 33 + 33 * 3;
// Int model: a UInt model plus one sign model.
const INT_MODELS = UINT_MODELS + 1;

// ---------------------------------------------------------------------------------
// §2 Range decoder (LZMA-style, carry-less, normalise before every decision)

class RangeDecoder {
  constructor(bytes, start, length, name, pool) {
    this.bytes = bytes;
    this.pos = start;
    this.end = start + length;
    this.name = name;
    this.pool = pool;
    this.range = 0xffffffff;
    // `code` = the first 5 bytes, big-endian, modulo 2^32: the first (always 0 from
    // the encoder) drops out and is not checked (§1.4, §2).
    if (length < 5) fail(`${name} stream: ${length} bytes, shorter than the 5-byte range coder start`);
    this.pos++;
    let code = 0;
    for (let i = 0; i < 4; i++) code = code * 256 + bytes[this.pos++];
    this.code = code;
  }

  nextByte() {
    // A read past the end marks the stream failed, and a failed stream makes the file
    // invalid: throw at once (the result would be thrown away anyway).
    if (this.pos >= this.end) fail(`${this.name} stream: read past its end (truncated or corrupt)`);
    return this.bytes[this.pos++];
  }

  normalise() {
    while (this.range < 0x1000000) {
      this.range = this.range * 256;                             // < 2^32: exact
      this.code = ((this.code << 8) | this.nextByte()) >>> 0;    // uint32 wrap as in C
    }
  }

  /** One adaptive bit with model index `m` (§2, §2.1). */
  bit(m) {
    this.normalise();
    const pool = this.pool;
    let fast = pool.fast[m], slow = pool.slow[m];
    const seen = pool.seen[m];
    const p0 = (fast + slow) >>> 1;
    const bound = (this.range >>> 16) * p0;                      // < 2^32: exact in a double
    let b;
    if (this.code < bound) {
      b = 0;
      this.range = bound;
    } else {
      b = 1;
      this.code -= bound;
      this.range -= bound;
    }
    const ss = SLOW[seen];
    const fs = ss < 4 ? ss : 4;
    pool.seen[m] = seen < 63 ? seen + 1 : 63;
    if (b) {
      fast -= fast >>> fs;
      slow -= slow >>> ss;
    } else {
      fast += (65536 - fast) >>> fs;
      slow += (65536 - slow) >>> ss;
    }
    pool.fast[m] = fast;
    pool.slow[m] = slow;
    return b;
  }

  /** `n` <= 16 direct bits, most significant first. */
  direct(n) {
    let v = 0;
    for (let i = 0; i < n; i++) {
      this.normalise();
      this.range = this.range >>> 1;
      let b = 0;
      if (this.code >= this.range) {
        this.code -= this.range;
        b = 1;
      }
      v = v * 2 + b;
    }
    return v;
  }

  /** A uniform value in [0, total), total <= 2^16. */
  uniform(total) {
    if (total === 1) return 0;   // §2: nothing is done for a single value
    this.normalise();
    const r = Math.floor(this.range / total);
    const v = Math.floor(this.code / r);
    if (v >= total) fail(`${this.name} stream: uniform value ${v} >= ${total}`);
    this.code -= v * r;
    this.range = r;
    return v;
  }

  /** §2.2 UInt (adaptive Exp-Golomb) with the models starting at `base`. */
  uint(base) {
    let k = 0;                                       // bit length of v
    while (k < 32 && this.bit(base + k)) k++;
    if (k < 2) return k;                             // 0 -> 0, 1 -> 1
    const mant = base + 33 + 3 * k;
    const first = this.bit(mant);
    let v = 2 + first;
    if (k >= 3) v = v * 2 + this.bit(mant + 1 + first);
    let rest = k - 3;
    if (rest > 16) {
      v = v * 2 ** (rest - 16) + this.direct(rest - 16);
      rest = 16;
    }
    if (rest > 0) v = v * 2 ** rest + this.direct(rest);
    return v;                                        // < 2^32, exact
  }

  /** §2.2 Int: UInt of |v|, then the sign if v != 0. */
  int(base) {
    const a = this.uint(base);
    if (a > 0x7fffffff) fail(`${this.name} stream: |Int| = ${a} > 2^31 - 1`);
    if (a === 0) return 0;
    return this.bit(base + UINT_MODELS) ? -a : a;
  }
}

// ---------------------------------------------------------------------------------
// §4.3 Shells: all integer vectors of rounded length r, in lexicographic (x, y, z) order.

const shells = new Map();
const MAX_SHELL_R = 64;

/** 4|c|^2 against (2r -/+ 1)^2: the rounded length r of |c|^2 = n (exact integers). */
function inShell(n, r) {
  const n4 = 4 * n;
  const hi = (2 * r + 1) * (2 * r + 1);
  if (r === 0) return n4 < hi;                        // r = 0: only c = 0
  const lo = (2 * r - 1) * (2 * r - 1);
  return lo <= n4 && n4 < hi;
}

/** Largest integer z >= 0 with z^2 <= v (v >= 0, v < 2^52). */
function isqrt(v) {
  let z = Math.floor(Math.sqrt(v));
  while (z * z > v) z--;
  while ((z + 1) * (z + 1) <= v) z++;
  return z;
}

function shell(r) {
  let s = shells.get(r);
  if (s) return s;
  // Two passes: count, then fill (a typed array; much faster than growing a JS array).
  for (let pass = 0, count = 0; pass < 2; pass++) {
    if (pass === 1) s = new Int32Array(3 * count);
    let o = 0;
    for (let x = -r; x <= r; x++) {
      for (let y = -r; y <= r; y++) {
        // For integers, 4(x^2+y^2+z^2) < (2r+1)^2 <=> z^2 <= r^2 + r - x^2 - y^2, and
        // (2r-1)^2 <= 4(x^2+y^2+z^2) <=> z^2 >= r^2 - r + 1 - x^2 - y^2 (r >= 1): the
        // bounds only skip z certainly outside the shell; inShell() still decides.
        const hi = r * r + r - x * x - y * y;
        if (hi < 0) continue;
        const zmax = isqrt(hi);
        const lo = r * r - r + 1 - x * x - y * y;
        const zmin = r === 0 || lo <= 0 ? 0 : isqrt(lo - 1) + 1;   // smallest z >= 0 with z^2 >= lo
        for (let z = -zmax; z <= zmax; z++) {
          if (z > -zmin && z < zmin) z = zmin;                   // jump over the hole
          if (!inShell(x * x + y * y + z * z, r)) continue;
          if (pass === 0) count++;
          else { s[o++] = x; s[o++] = y; s[o++] = z; }
        }
      }
    }
  }
  shells.set(r, s);
  return s;
}

/** Rounded length check for r > 64 (§4.3): exact, with BigInt (|c_i| < 2^31). */
function roundedLengthIs(cx, cy, cz, r) {
  const n = BigInt(cx) * BigInt(cx) + BigInt(cy) * BigInt(cy) + BigInt(cz) * BigInt(cz);
  const n4 = 4n * n, R = BigInt(r);
  return (2n * R - 1n) ** 2n <= n4 && n4 < (2n * R + 1n) ** 2n;
}

/** §4.1 magnitude class of a non-negative value: bit length capped at 5. */
function magClass(m) {
  return m === 0 ? 0 : m < 2 ? 1 : m < 4 ? 2 : m < 8 ? 3 : m < 16 ? 4 : 5;
}

// ---------------------------------------------------------------------------------
// §1 File layout: header, attribute table, chunk table, chunk payloads, checksum

function readU64(view, off) {
  const lo = view.getUint32(off, true), hi = view.getUint32(off + 4, true);
  if (hi >= 0x200000) fail(`64-bit count at byte ${off} is >= 2^53`);   // a limit of our own (§1.4)
  return hi * 2 ** 32 + lo;
}

const CODER_NAMES = ['axial', 'radial'];
const CONTEXT_NAMES = ['simple', 'rich'];
/** §1.5 the kinds this decoder knows, with their component counts. */
const ATTRIBUTE_KINDS = new Map([[1, { name: 'colour', components: 3 }], [2, { name: 'intensity', components: 1 }]]);

// §1: the attribute table follows the header, and the chunk table follows it, so that
// table_end = 64 + 8 x attribute_count + (40 + 4 x attribute_count) x chunk_count.
function chunkTableStart(attributeCount) {
  return HEADER_BYTES + ATTRIBUTE_ENTRY_BYTES * attributeCount;
}
function chunkEntryBytes(attributeCount) {
  return CHUNK_ENTRY_BYTES + 4 * attributeCount;
}

/** §1.1 the 64-byte header: each field in its range, and a finite grid. */
function readFileHeader(bytes, view, maxPoints) {
  const h = {
    version_major: bytes[4],
    version_minor: bytes[5],            // any minor is read (§1.1, §1.4)
    flags: view.getUint16(6, true),     // bit 0 is checked against the chunks below; bits 1-15 are not (§1.4)
    points: readU64(view, 8),
    bits: bytes[16],
    coder: bytes[17],
    attribute_count: bytes[18],
    context_set: bytes[19],
    chunk_count: view.getUint32(20, true),
    origin: [view.getFloat64(24, true), view.getFloat64(32, true), view.getFloat64(40, true)],
    step: view.getFloat64(48, true),
    prefix_crc: view.getUint32(56, true),   // checked in readHeader; bytes 60-63 are reserved, not checked (§1.4)
  };
  // "0..8 (version 1.0: 0)": a file that says it is 1.0 has no attribute table.
  const maxAttributes = h.version_minor === 0 ? 0 : MAX_ATTRIBUTES;
  if (h.bits < 4 || h.bits > 21) fail(`bits = ${h.bits}, must be 4..21`);
  if (h.coder > 1) fail(`coder = ${h.coder}, must be 0 (axial) or 1 (radial)`);
  if (h.attribute_count > maxAttributes) fail(`attribute_count = ${h.attribute_count}, must be 0..${maxAttributes} in version 1.${h.version_minor}`);
  if (h.context_set > 1) fail(`context_set = ${h.context_set}, must be 0 or 1`);
  if (h.chunk_count < 1 || h.chunk_count > MAX_CHUNKS) fail(`chunk_count = ${h.chunk_count}, must be 1..2^20`);
  if (!h.origin.every(Number.isFinite)) fail('origin is not finite');
  if (!Number.isFinite(h.step) || !(h.step > 0)) fail(`step = ${h.step}, must be finite and > 0`);
  // The finite-grid rule: the far corner origin + (2^bits - 1) * step, product first, in binary64.
  const far = h.origin.map((o) => o + (2 ** h.bits - 1) * h.step);
  if (!far.every(Number.isFinite)) fail(`the grid is not finite: origin + (2^${h.bits} - 1) * ${h.step} overflows`);
  if (h.points > maxPoints) fail(`${h.points} points exceed the limit of ${maxPoints}`);
  h.coder_name = CODER_NAMES[h.coder];
  h.context_set_name = CONTEXT_NAMES[h.context_set];
  return h;
}

/** §1.5 the attribute descriptors, 8 bytes each, right after the header. */
function readAttributeTable(bytes, view, count) {
  const attributes = [];
  const kinds = new Set();
  for (let k = 0; k < count; k++) {
    const e = HEADER_BYTES + ATTRIBUTE_ENTRY_BYTES * k;
    const a = {
      kind: bytes[e],
      components: bytes[e + 1],
      bits: bytes[e + 2],
      coding: bytes[e + 3],                 // section 7 says which codings exist (none yet)
      parameter: view.getUint16(e + 4, true),
      space: bytes[e + 6],                  // byte 7 is reserved, not checked (§1.4)
    };
    const where = `attribute ${k}`;
    const known = ATTRIBUTE_KINDS.get(a.kind);
    if (!known) fail(`${where}: kind ${a.kind} is not one this decoder knows (1 colour, 2 intensity)`);
    if (kinds.has(a.kind)) fail(`${where}: a second ${known.name} attribute (at most one of each kind)`);
    kinds.add(a.kind);
    if (a.components !== known.components) fail(`${where}: ${known.name} with ${a.components} components, must be ${known.components}`);
    if (a.bits < 1 || a.bits > 16) fail(`${where}: bits = ${a.bits}, must be 1..16`);
    if (a.space !== 0) fail(`${where}: space = ${a.space}, must be 0 (${known.name === 'colour' ? 'sRGB' : 'the only one'})`);
    a.kind_name = known.name;
    attributes.push(a);
  }
  return attributes;
}

/**
 * §1.2 the chunk entries, and where each chunk's payload lies: the payloads follow
 * the table in table order and fill the file up to the checksum exactly.
 */
function readChunkTable(bytes, view, h) {
  const n = h.attribute_count;
  const first = chunkTableStart(n), entryBytes = chunkEntryBytes(n);
  const payloadEnd = bytes.length - 4;
  const chunks = [];
  let offset = first + entryBytes * h.chunk_count, sumPoints = 0;
  for (let c = 0; c < h.chunk_count; c++) {
    const e = first + entryBytes * c;
    const ch = {
      points: readU64(view, e),
      unique_points: readU64(view, e + 8),
      parts: view.getUint32(e + 16, true),          // 0: an occupancy chunk (section 6)
      max_L: view.getFloat32(e + 20, true),         // informational, not checked (§1.4)
      stream0_bytes: view.getUint32(e + 24, true),  // tree stream (§3.1)
      stream1_bytes: view.getUint32(e + 28, true),  // geometry stream (§3.2, §4)
      duplicate_bytes: view.getUint32(e + 32, true),
      chunk_crc: view.getUint32(e + 36, true),      // checked in readHeader (version_minor >= 1)
      attribute_bytes: Array.from({ length: n }, (_, k) => view.getUint32(e + 40 + 4 * k, true)),
    };
    const where = `chunk ${c}`;
    if (ch.points < 1) fail(`${where}: points = 0`);
    if (ch.unique_points < 1) fail(`${where}: unique_points = 0`);
    if (ch.unique_points > ch.points) fail(`${where}: unique_points ${ch.unique_points} > points ${ch.points}`);
    if (ch.parts > ch.unique_points) fail(`${where}: parts = ${ch.parts} > unique_points ${ch.unique_points}`);
    // duplicate_bytes is not checked against points = unique_points: that stream is never read (§1.4).
    if (ch.parts > 0 && ch.unique_points > MAX_VERTICES_PER_TREE_BYTE * (ch.stream0_bytes + 8)) {
      fail(`${where}: ${ch.unique_points} unique points cannot fit in a ${ch.stream0_bytes}-byte tree stream`);
    }
    sumPoints += ch.points;
    if (sumPoints > h.points) fail(`chunk points add up to more than the header's ${h.points}`);
    ch.offset = offset;
    ch.payload_bytes = ch.stream0_bytes + ch.stream1_bytes + ch.duplicate_bytes + ch.attribute_bytes.reduce((s, b) => s + b, 0);
    offset += ch.payload_bytes;                     // < 11 x 2^32 a chunk: exact
    if (offset > payloadEnd) fail(`truncated: ${where}'s streams end past the checksum`);
    chunks.push(ch);
  }
  if (sumPoints !== h.points) fail(`chunk points add up to ${sumPoints}, header says ${h.points}`);
  if (offset !== payloadEnd) fail(`${payloadEnd - offset} unaccounted bytes between the chunk payloads and the checksum`);
  // Flag bit 0 must be set when a chunk has duplicates; set without them, it is not checked (§1.4).
  if (chunks.some((ch) => ch.points > ch.unique_points) && !(h.flags & 1)) fail('a chunk has duplicates but flag bit 0 is clear');
  return chunks;
}

/**
 * §1.1 prefix_crc: CRC-32 (§1.3) of bytes [0, 56) then [64, table_end), that is the
 * header without its last 8 bytes, and both tables.
 */
function prefixCrc(bytes, tableEnd) {
  return crc32(bytes, HEADER_BYTES, tableEnd, crc32(bytes, 0, 56));
}

/**
 * Parses and checks all of section 1: header, attribute table, chunk table, sizes
 * and the three kinds of checksum.  Section 1 alone says nothing about the streams
 * (sections 2 to 7); decode() reads them.
 */
export function readHeader(bytes, { maxPoints = DEFAULT_MAX_POINTS } = {}) {
  if (!(bytes instanceof Uint8Array)) fail('decode() takes a Uint8Array');
  const size = bytes.length;
  if (size < HEADER_BYTES + 4) fail(`file too short: ${size} bytes`);
  for (let i = 0; i < 4; i++) if (bytes[i] !== MAGIC[i]) fail('bad magic: not a .ptz file');
  if (bytes[4] !== 1) fail(`unsupported version ${bytes[4]}.${bytes[5]} (this decoder reads 1.x)`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const stored = view.getUint32(size - 4, true), actual = crc32(bytes, 0, size - 4);
  if (stored !== actual) fail(`checksum mismatch: corrupt file (stored ${hex(stored)}, computed ${hex(actual)})`);

  const h = readFileHeader(bytes, view, maxPoints);
  const tableEnd = chunkTableStart(h.attribute_count) + chunkEntryBytes(h.attribute_count) * h.chunk_count;
  if (tableEnd + 4 > size) fail(`truncated: the tables (${tableEnd} bytes) do not fit in ${size} bytes`);
  // In files of version 1.0 the CRC fields are reserved, and not checked (§1.4).
  const checksummed = h.version_minor >= 1;
  if (checksummed) {
    const crc = prefixCrc(bytes, tableEnd);
    if (crc !== h.prefix_crc) fail(`prefix_crc mismatch: corrupt header or tables (stored ${hex(h.prefix_crc)}, computed ${hex(crc)})`);
  }
  h.attributes = readAttributeTable(bytes, view, h.attribute_count);
  h.chunks = readChunkTable(bytes, view, h);
  if (checksummed) {
    h.chunks.forEach((ch, c) => {
      const crc = crc32(bytes, ch.offset, ch.offset + ch.payload_bytes);
      if (crc !== ch.chunk_crc) fail(`chunk ${c}: chunk_crc mismatch: corrupt payload (stored ${hex(ch.chunk_crc)}, computed ${hex(crc)})`);
    });
  }
  return h;
}

/**
 * §1.4 a decoder that does not implement occupancy chunks (section 6) or an
 * attribute's coding (section 7) refuses the file as unsupported.  Both sections
 * are reserved today, so this decoder implements neither.
 */
function refuseUnsupported(h) {
  for (const [k, a] of h.attributes.entries()) {
    unsupported(`attribute ${k} (${a.kind_name}): coding ${a.coding} is not one this decoder implements (FORMAT.md section 7)`);
  }
  const c = h.chunks.findIndex((ch) => ch.parts === 0);
  if (c >= 0) unsupported(`chunk ${c} is an occupancy chunk (parts = 0), which this decoder does not implement (FORMAT.md section 6)`);
}

// ---------------------------------------------------------------------------------
// §3, §4, §5: one chunk

/**
 * Decodes chunk `ch` into `grid` starting at point `outPoint`; returns the number of
 * points written (= ch.points).
 */
function decodeChunk(bytes, header, ch, chunkIndex, grid, outPoint) {
  const where = `chunk ${chunkIndex}`;
  const maxCoord = 2 ** header.bits - 1;
  const rich = header.context_set === 1;
  const radial = header.coder === 1;
  const U = ch.unique_points, P = ch.points;
  const hasDuplicates = P > U;

  // Models (all fresh per chunk, §1.2).
  const pool = new ModelPool();
  const treeModels = pool.alloc(2 * 5 * 4);                  // [own][prev] x (terminal, high, low0, low1)
  const rootDelta = pool.alloc(3 * INT_MODELS);              // one Int per axis
  const axial = pool.alloc(4 * 3 * 6 * INT_MODELS);          // axial[s][k][cls]
  const radialLength = pool.alloc(4 * 6 * UINT_MODELS);      // length[s][cls]
  const radialAxial = pool.alloc(4 * 3 * 6 * INT_MODELS);    // the r > 64 fallback's own axial models
  const dupModels = pool.alloc(3 * UINT_MODELS);             // duplicates[min(prev, 2)]
  pool.init();

  // §1.2 stream 0 is the tree stream, stream 1 the geometry stream, then the duplicates.
  const t0 = ch.offset, g0 = t0 + ch.stream0_bytes, d0 = g0 + ch.stream1_bytes;
  const tree = new RangeDecoder(bytes, t0, ch.stream0_bytes, `${where} tree`, pool);
  const geo = new RangeDecoder(bytes, g0, ch.stream1_bytes, `${where} geometry`, pool);
  const dup = hasDuplicates ? new RangeDecoder(bytes, d0, ch.duplicate_bytes, `${where} duplicate`, pool) : null;

  // Per-vertex state (§3): position, edge d, normal n, magnitude class of its own
  // correction, and whether it was predicted forward.
  const px = new Int32Array(U), py = new Int32Array(U), pz = new Int32Array(U);
  const dx = new Int32Array(U), dy = new Int32Array(U), dz = new Int32Array(U);
  const nx = new Float64Array(U), ny = new Float64Array(U), nz = new Float64Array(U);
  const cls = new Uint8Array(U), fwd = new Uint8Array(U);
  // Children listed but not yet visited: (parent vertex, predictor symbol), a stack.
  const pendParent = new Int32Array(U), pendSym = new Uint8Array(U);
  let pending = 0;
  const listSyms = new Uint8Array(U);        // the current vertex's list

  let decoded = 0;       // unique vertices decoded
  let emitted = 0;       // points emitted, duplicates included
  let prevExtra = 0;

  const checkCoord = (x, y, z) => {
    if (x < 0 || x > maxCoord || y < 0 || y > maxCoord || z < 0 || z > maxCoord) {
      fail(`${where}: grid point (${x}, ${y}, ${z}) outside 0..${maxCoord}`);
    }
  };

  /** Steps 2 and 3 of §3 for vertex `v`, whose position and state are set. */
  const finishVertex = (v) => {
    // 2. extra copies (§5)
    let extra = 0;
    if (dup) {
      extra = dup.uint(dupModels + UINT_MODELS * (prevExtra < 2 ? prevExtra : 2));
      prevExtra = extra;
    }
    if (emitted + 1 + extra > P) fail(`${where}: more than ${P} points emitted`);
    const x = px[v], y = py[v], z = pz[v];
    let o = (outPoint + emitted) * 3;
    for (let i = 0; i <= extra; i++) {
      grid[o++] = x; grid[o++] = y; grid[o++] = z;
    }
    emitted += 1 + extra;
    // 3. the predictor symbols of its children, then T (§3.1)
    const own = fwd[v];
    let prev = 4, count = 0;
    for (;;) {
      const ctx = treeModels + (own * 5 + prev) * 4;
      if (tree.bit(ctx)) break;                            // T
      const high = tree.bit(ctx + 1);
      const sym = high * 2 + tree.bit(ctx + 2 + high);
      if (decoded + pending + count + 1 > U) fail(`${where}: children listed exceed unique_points ${U}`);
      listSyms[count++] = sym;
      prev = sym;
    }
    // Push in reverse so that the first listed child is visited first.
    for (let i = count - 1; i >= 0; i--) {
      pendParent[pending] = v;
      pendSym[pending] = listSyms[i];
      pending++;
    }
  };

  const corr = [0, 0, 0];            // decoded correction, world axes
  const f = [0, 0, 0];               // frame components
  const axisOf = [0, 1, 2], signOf = [1, 1, 1];

  /** §4.1 frame of parent u: axisOf[k], signOf[k] for k = 0, 1, 2. */
  const setFrame = (u) => {
    if (!rich) {
      axisOf[0] = 0; axisOf[1] = 1; axisOf[2] = 2;
      signOf[0] = signOf[1] = signOf[2] = 1;
      return;
    }
    const ax = Math.abs(nx[u]), ay = Math.abs(ny[u]), az = Math.abs(nz[u]);
    const a0 = ax >= ay && ax >= az ? 0 : ay >= az ? 1 : 2;   // largest |n_u|, lowest index on ties
    axisOf[0] = a0;
    signOf[0] = (a0 === 0 ? nx[u] : a0 === 1 ? ny[u] : nz[u]) < 0 ? -1 : 1;
    let k = 1;
    for (let a = 0; a < 3; a++) {
      if (a === a0) continue;
      axisOf[k] = a;
      signOf[k] = (a === 0 ? dx[u] : a === 1 ? dy[u] : dz[u]) < 0 ? -1 : 1;
      k++;
    }
  };

  /** §4.2 three Int values in the frame, with models starting at `models`. */
  const axialFrame = (models, s, parentClass) => {
    let sumAbs = 0;
    for (let k = 0; k < 3; k++) {
      const c = !rich ? 0 : k === 0 ? parentClass : magClass(sumAbs);
      f[k] = geo.int(models + ((s * 3 + k) * 6 + c) * INT_MODELS);
      sumAbs += Math.abs(f[k]);
    }
  };

  /**
   * Decodes the correction of a child of `u` with symbol `s` into corr (world axes).
   * Note (found by testing against the native decoder, see the test file's notes):
   * the radial shell index is of c in world (x, y, z) axes even with the rich context
   * set; only the axial values (the axial coder and the radial r > 64 fallback) are
   * coded in the signed-permutation frame of §4.1.
   */
  const decodeCorrection = (u, s) => {
    const parentClass = cls[u];
    let r = 0;
    if (radial) {
      r = geo.uint(radialLength + (s * 6 + (rich ? parentClass : 0)) * UINT_MODELS);
      if (r <= MAX_SHELL_R) {
        const sh = shell(r);
        const i = geo.uniform(sh.length / 3);
        corr[0] = sh[3 * i]; corr[1] = sh[3 * i + 1]; corr[2] = sh[3 * i + 2];
        return;
      }
    }
    setFrame(u);
    axialFrame(radial ? radialAxial : axial, s, parentClass);
    if (radial) {
      // r > 64: the fallback's c must lie within ±2^23 and have rounded length r (the same in any signed frame)
      if (f.some((x) => Math.abs(x) > 2 ** 23)) fail(`${where}: correction component beyond 2^23`);
      if (!roundedLengthIs(f[0], f[1], f[2], r)) fail(`${where}: correction does not have rounded length ${r}`);
    }
    for (let k = 0; k < 3; k++) corr[axisOf[k]] = signOf[k] * f[k];
  };

  const nv = [0, 0, 0];
  /** §4 propagate(n_u, d_u, d_v) into nv. */
  const propagate = (nux, nuy, nuz, dux, duy, duz, dvx, dvy, dvz) => {
    if (dvx === 0 && dvy === 0 && dvz === 0) {
      nv[0] = nux; nv[1] = nuy; nv[2] = nuz;
      return;
    }
    const dv2 = dvx * dvx + dvy * dvy + dvz * dvz;           // exact integers (< 2^53)
    if (dux !== 0 || duy !== 0 || duz !== 0) {
      const du2 = dux * dux + duy * duy + duz * duz;
      const dot = dux * dvx + duy * dvy + duz * dvz;
      if (dot <= 0 || 4 * dot * dot <= 3 * du2 * dv2) {
        let cx = duy * dvz - duz * dvy;                       // exact integers (< 2^44)
        let cy = duz * dvx - dux * dvz;
        let cz = dux * dvy - duy * dvx;
        if (cx * nux + cy * nuy + cz * nuz < 0) { cx = -cx; cy = -cy; cz = -cz; }
        if (cx !== 0 || cy !== 0 || cz !== 0) {
          const inv = 1 / Math.sqrt(cx * cx + cy * cy + cz * cz);
          nv[0] = cx * inv; nv[1] = cy * inv; nv[2] = cz * inv;
          return;
        }
      }
    }
    const t = (nux * dvx + nuy * dvy + nuz * dvz) / dv2;
    const mx = nux - t * dvx, my = nuy - t * dvy, mz = nuz - t * dvz;
    const mm = mx * mx + my * my + mz * mz;
    if (mm > 1e-24) {
      const inv = 1 / Math.sqrt(mm);
      nv[0] = mx * inv; nv[1] = my * inv; nv[2] = mz * inv;
      return;
    }
    // d_v x (grid axis of d_v's smallest absolute component; x before y before z on ties)
    const ax = Math.abs(dvx), ay = Math.abs(dvy), az = Math.abs(dvz);
    const a = ax <= ay && ax <= az ? 0 : ay <= az ? 1 : 2;
    const ex = a === 0 ? 1 : 0, ey = a === 1 ? 1 : 0, ez = a === 2 ? 1 : 0;
    const qx = dvy * ez - dvz * ey, qy = dvz * ex - dvx * ez, qz = dvx * ey - dvy * ex;
    const inv = 1 / Math.sqrt(qx * qx + qy * qy + qz * qz);
    nv[0] = qx * inv; nv[1] = qy * inv; nv[2] = qz * inv;
  };

  const bits = header.bits;
  const readCoord = () => (bits > 16 ? geo.direct(bits - 16) * 65536 + geo.direct(16) : geo.direct(bits));
  let rx = 0, ry = 0, rz = 0;

  for (let part = 0; part < ch.parts; part++) {
    // §3.2 the root
    if (decoded + pending + 1 > U) fail(`${where}: more than ${U} unique points`);
    if (part === 0) {
      rx = readCoord(); ry = readCoord(); rz = readCoord();
    } else {
      rx += geo.int(rootDelta);
      ry += geo.int(rootDelta + INT_MODELS);
      rz += geo.int(rootDelta + 2 * INT_MODELS);
    }
    checkCoord(rx, ry, rz);
    let v = decoded++;
    px[v] = rx; py[v] = ry; pz[v] = rz;
    dx[v] = dy[v] = dz[v] = 0;
    nx[v] = 0; ny[v] = 0; nz[v] = 1;
    cls[v] = 0; fwd[v] = 0;
    finishVertex(v);

    // The rest of the tree, depth first, pre-order.
    while (pending > 0) {
      pending--;
      const u = pendParent[pending], s = pendSym[pending];
      const dux = dx[u], duy = dy[u], duz = dz[u];
      const nux = nx[u], nuy = ny[u], nuz = nz[u];
      // P(s)
      let qx = 0, qy = 0, qz = 0;
      if (s === 3) {
        qx = dux; qy = duy; qz = duz;
      } else if (s !== 0) {
        const lx = Math.floor((nuy * duz - nuz * duy) + 0.5);
        const ly = Math.floor((nuz * dux - nux * duz) + 0.5);
        const lz = Math.floor((nux * duy - nuy * dux) + 0.5);
        if (s === 1) { qx = lx; qy = ly; qz = lz; } else { qx = -lx; qy = -ly; qz = -lz; }
      }
      decodeCorrection(u, s);
      const cx = corr[0], cy = corr[1], cz = corr[2];
      const x = px[u] + qx + cx, y = py[u] + qy + cy, z = pz[u] + qz + cz;
      checkCoord(x, y, z);
      v = decoded++;
      px[v] = x; py[v] = y; pz[v] = z;
      const dvx = qx + cx, dvy = qy + cy, dvz = qz + cz;
      dx[v] = dvx; dy[v] = dvy; dz[v] = dvz;
      propagate(nux, nuy, nuz, dux, duy, duz, dvx, dvy, dvz);
      nx[v] = nv[0]; ny[v] = nv[1]; nz[v] = nv[2];
      cls[v] = magClass(Math.abs(cx) + Math.abs(cy) + Math.abs(cz));
      fwd[v] = s === 3 ? 1 : 0;
      finishVertex(v);
    }
  }
  if (decoded !== U) fail(`${where}: ${decoded} unique points decoded, chunk entry says ${U}`);
  if (emitted !== P) fail(`${where}: ${emitted} points decoded, chunk entry says ${P}`);
  return emitted;
}

// ---------------------------------------------------------------------------------

/**
 * Decodes a whole .ptz file.  Returns { header, grid }: grid is a Uint32Array of
 * x, y, z grid coordinates per point, in decode order (chunks in table order, each
 * in spanning-forest order, a vertex's copies together).  World position of a point
 * = origin + q * step.  Throws a PtzError for any input that breaks FORMAT.md
 * (code 'invalid'), or that needs sections 6 or 7 (code 'unsupported').
 */
export function decode(bytes, options = {}) {
  const header = readHeader(bytes, options);
  refuseUnsupported(header);
  const grid = new Uint32Array(header.points * 3);
  let out = 0;
  header.chunks.forEach((ch, i) => {
    out += decodeChunk(bytes, header, ch, i, grid, out);
  });
  return { header, grid };
}
