// spec-decoder.mjs: a pure JavaScript decoder for .ptz version 1 files.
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
// Every byte is treated as hostile: any rule of the spec that is broken throws an
// Error; counts are checked against the file size and against `maxPoints` before
// anything is allocated; all loops are bounded by counts from the file.

const MAGIC = [0x89, 0x50, 0x54, 0x5a];
const HEADER_BYTES = 64;
const CHUNK_ENTRY_BYTES = 40;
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

function fail(message) {
  throw new Error(`ptz: ${message}`);
}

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

export function crc32(bytes, start = 0, end = bytes.length) {
  let c = 0xffffffff;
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
// §1 File header and chunk table

function readU64(view, off) {
  const lo = view.getUint32(off, true), hi = view.getUint32(off + 4, true);
  if (hi >= 0x200000) fail(`64-bit count at byte ${off} is >= 2^53`);
  return hi * 2 ** 32 + lo;
}

const CODER_NAMES = ['axial', 'radial'];
const CONTEXT_NAMES = ['simple', 'rich'];

/** Parses and checks the header, chunk table, sizes and checksum. */
export function readHeader(bytes, { maxPoints = DEFAULT_MAX_POINTS } = {}) {
  if (!(bytes instanceof Uint8Array)) fail('decode() takes a Uint8Array');
  const size = bytes.length;
  if (size < HEADER_BYTES + CHUNK_ENTRY_BYTES + 4) fail(`file too short: ${size} bytes`);
  for (let i = 0; i < 4; i++) if (bytes[i] !== MAGIC[i]) fail('bad magic: not a .ptz file');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);

  const versionMajor = bytes[4], versionMinor = bytes[5];
  if (versionMajor !== 1) fail(`unsupported version ${versionMajor}.${versionMinor} (this decoder reads 1.x)`);
  const stored = view.getUint32(size - 4, true);
  const actual = crc32(bytes, 0, size - 4);
  if (stored !== actual) fail(`checksum mismatch: corrupt file (stored ${stored.toString(16)}, computed ${actual.toString(16)})`);

  const flags = view.getUint16(6, true);   // bits 1-15 are not checked (§1.4)
  const points = readU64(view, 8);
  const bits = bytes[16], coder = bytes[17], attributeCount = bytes[18], contextSet = bytes[19];
  const chunkCount = view.getUint32(20, true);
  if (bits < 4 || bits > 21) fail(`bits = ${bits}, must be 4..21`);
  if (coder > 1) fail(`coder = ${coder}, must be 0 (axial) or 1 (radial)`);
  if (attributeCount !== 0) fail(`attribute_count = ${attributeCount}, must be 0 in version 1`);
  if (contextSet > 1) fail(`context_set = ${contextSet}, must be 0 or 1`);
  if (chunkCount < 1 || chunkCount > MAX_CHUNKS) fail(`chunk_count = ${chunkCount}, must be 1..2^20`);
  const origin = [view.getFloat64(24, true), view.getFloat64(32, true), view.getFloat64(40, true)];
  const step = view.getFloat64(48, true);
  if (!origin.every(Number.isFinite)) fail('origin is not finite');
  if (!Number.isFinite(step) || !(step > 0)) fail(`step = ${step}, must be finite and > 0`);
  if (points > maxPoints) fail(`${points} points exceed the limit of ${maxPoints}`);

  const tableEnd = HEADER_BYTES + CHUNK_ENTRY_BYTES * chunkCount;
  if (tableEnd + 4 > size) fail(`truncated: ${chunkCount} chunk entries do not fit in ${size} bytes`);
  const chunks = [];
  let offset = tableEnd, sumPoints = 0, anyDuplicates = false;
  for (let c = 0; c < chunkCount; c++) {
    const e = HEADER_BYTES + CHUNK_ENTRY_BYTES * c;
    const ch = {
      points: readU64(view, e),
      unique_points: readU64(view, e + 8),
      parts: view.getUint32(e + 16, true),
      max_L: view.getFloat32(e + 20, true),
      tree_bytes: view.getUint32(e + 24, true),
      geometry_bytes: view.getUint32(e + 28, true),
      duplicate_bytes: view.getUint32(e + 32, true),
    };
    const where = `chunk ${c}`;
    if (ch.points < 1) fail(`${where}: points = 0`);
    if (ch.unique_points > ch.points) fail(`${where}: unique_points ${ch.unique_points} > points ${ch.points}`);
    if (ch.parts < 1 || ch.parts > ch.unique_points) fail(`${where}: parts = ${ch.parts}, must be 1..unique_points (${ch.unique_points})`);
    const hasDuplicates = ch.points > ch.unique_points;
    anyDuplicates ||= hasDuplicates;
    if (ch.unique_points > MAX_VERTICES_PER_TREE_BYTE * (ch.tree_bytes + 8)) {
      fail(`${where}: ${ch.unique_points} unique points cannot fit in a ${ch.tree_bytes}-byte tree stream`);
    }
    sumPoints += ch.points;
    if (sumPoints > points) fail(`chunk points add up to more than the header's ${points}`);
    ch.offset = offset;
    offset += ch.tree_bytes + ch.geometry_bytes + ch.duplicate_bytes;  // each < 2^32: exact
    if (offset > size - 4) fail(`truncated: ${where}'s streams end past the checksum`);
    chunks.push(ch);
  }
  if (sumPoints !== points) fail(`chunk points add up to ${sumPoints}, header says ${points}`);
  if (offset !== size - 4) fail(`${size - 4 - offset} unaccounted bytes between the chunk payloads and the checksum`);
  // Flag bit 0 must be set when a chunk has duplicates; set without them, it is not checked (§1.4).
  if (anyDuplicates && !(flags & 1)) fail('a chunk has duplicates but flag bit 0 is clear');

  return {
    version_major: versionMajor,
    version_minor: versionMinor,
    flags,
    points,
    bits,
    coder,
    coder_name: CODER_NAMES[coder],
    attribute_count: attributeCount,
    context_set: contextSet,
    context_set_name: CONTEXT_NAMES[contextSet],
    chunk_count: chunkCount,
    origin,
    step,
    chunks,
  };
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

  const t0 = ch.offset, g0 = t0 + ch.tree_bytes, d0 = g0 + ch.geometry_bytes;
  const tree = new RangeDecoder(bytes, t0, ch.tree_bytes, `${where} tree`, pool);
  const geo = new RangeDecoder(bytes, g0, ch.geometry_bytes, `${where} geometry`, pool);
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
 * = origin + q * step.  Throws an Error for any input that breaks FORMAT.md.
 */
export function decode(bytes, options = {}) {
  const header = readHeader(bytes, options);
  const grid = new Uint32Array(header.points * 3);
  let out = 0;
  header.chunks.forEach((ch, i) => {
    out += decodeChunk(bytes, header, ch, i, grid, out);
  });
  return { header, grid };
}
