// The WebAssembly decoder in Node: bit-exact against the native decoder, hostile input,
// bounded memory.  Needs web/lib/ptz_decoder.{js,wasm} (sh wasm/build.sh), models/out
// (sh models/build.sh) and the native CLI build/ptz (or $PTZ).
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ROOT, findPoints, hasNative, loadDecoder, nativeInfo, nativeRawGrid, ptzBin, ptzFiles } from '../../tools/ptz-node.mjs';
import { decode as specDecode } from '../../tools/spec-decoder.mjs';

let m, files;

before(async () => {
  files = ptzFiles();   // throws when models/out is empty: never a silent pass
  m = await loadDecoder();
});

const read = (f) => new Uint8Array(fs.readFileSync(f));
const largest = () => files.reduce((a, b) => (fs.statSync(a).size >= fs.statSync(b).size ? a : b));

test('version() and the exported functions', () => {
  assert.match(m.version(), /^\d+\.\d+\.\d+/);
  for (const f of ['decode', 'decodeOrThrow', 'decodeQuantized', 'readHeader', 'release', 'warmUp', 'version', 'heapBytes', 'maxHeapBytes']) {
    assert.equal(typeof m[f], 'function', f);
  }
});

test('warmUp() decodes its built-in scans (12 x 2,304 points, both coders; 0 would mean a failed stream), and decoding is unchanged after it', () => {
  const before = m.decode(read(files[0]));
  assert.equal(before.error, undefined);
  const expected = before.positions.slice();
  m.release();
  assert.equal(m.warmUp(), 12 * 2304);
  assert.equal(m.warmUp(), 12 * 2304);   // it can run again
  const after = m.decode(read(files[0]));
  assert.equal(after.error, undefined);
  assert.deepEqual(after.positions.slice(), expected);
  m.release();
});

test('WASM grid coordinates equal the native decoder bit for bit, in decode order', () => {
  assert.ok(hasNative(), `native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  for (const file of files) {
    const name = path.basename(file);
    const r = m.decodeQuantized(read(file));
    assert.equal(r.error, undefined, `${name}: ${r.error}`);
    const wasm = r.grid.slice();
    m.release();
    const native = nativeRawGrid(file);
    assert.equal(wasm.length, r.count * 3, name);
    assert.equal(native.length, wasm.length, `${name}: native ${native.length / 3} points, wasm ${wasm.length / 3}`);
    const a = Buffer.from(wasm.buffer), b = Buffer.from(native.buffer, native.byteOffset, native.byteLength);
    if (!a.equals(b)) {
      let i = 0;
      while (wasm[i] === native[i]) i++;
      assert.fail(`${name}: first difference at point ${Math.floor(i / 3)} (wasm ${wasm[i]}, native ${native[i]})`);
    }
    assert.equal(r.count, findPoints(nativeInfo(file)), `${name}: point count vs ptz info --json`);
  }
});

test('a file of several chunks (ptz encode --chunk-points) decodes in WASM exactly as natively, whole or a range of chunks at a time', () => {
  assert.ok(hasNative(), `native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-chunks-'));
  try {
    const file = path.join(dir, 'sheet-chunked.ptz');
    execFileSync(ptzBin(), ['encode', '-q', '--chunk-points', '20000', path.join(ROOT, 'models', 'src', 'synth-wavy-sheet.ply'),
      '-o', file]);
    const info = [nativeInfo(file)].flat()[0];   // ptz info --json prints an array of one
    assert.equal(info.chunks, 6, 'a 120,000-point sheet in chunks of at most 20,000');
    const r = m.decodeQuantized(read(file));
    assert.equal(r.error, undefined, r.error);
    const wasm = r.grid.slice();
    m.release();
    const native = nativeRawGrid(file);
    assert.equal(wasm.length, 3 * 120000);
    assert.ok(Buffer.from(wasm.buffer).equals(Buffer.from(native.buffer, native.byteOffset, native.byteLength)));

    // decodeChunks / decodeQuantizedChunks: ranges of a partition, end to end, are the whole file.
    const bytes = read(file);
    const grids = [], floats = [];
    for (const [first, count] of [[0, 1], [1, 3], [4, 2]]) {
      const q = m.decodeQuantizedChunks(bytes, first, count);
      assert.equal(q.error, undefined, q.error);
      assert.equal(q.chunks, 6);
      grids.push(q.grid.slice());
      m.release();
      const f = m.decodeChunks(bytes, first, count);
      assert.equal(f.error, undefined, f.error);
      assert.equal(f.count * 3, grids.at(-1).length);
      floats.push(f.positions.slice());
      m.release();
    }
    const joined = new Uint32Array(grids.reduce((n, g) => n + g.length, 0));
    grids.reduce((at, g) => (joined.set(g, at), at + g.length), 0);
    assert.ok(Buffer.from(joined.buffer).equals(Buffer.from(native.buffer, native.byteOffset, native.byteLength)));
    const whole = m.decode(bytes).positions.slice();
    m.release();
    const joinedFloats = new Float32Array(whole.length);
    floats.reduce((at, f) => (joinedFloats.set(f, at), at + f.length), 0);
    assert.deepEqual(joinedFloats, whole);
    for (const [first, count] of [[0, 0], [6, 1], [5, 2], [-1, 1], [0.5, 1], [0, 1.5], [2 ** 32, 1]]) {
      const r = m.decodeChunks(bytes, first, count);
      assert.equal(typeof r.error, 'string', `chunks ${first} + ${count}`);
      assert.equal(r.code, 'invalid_argument', `chunks ${first} + ${count}`);
      assert.equal(r.positions, undefined);
      m.release();
    }
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

// A dense sheet (where the tree wins) beside a sparse, rough terrain (where the
// occupancy coder does), as XYZ text, so that `--chunk-points` cuts it into chunks of
// both coders.
function mixedCloudXyz() {
  let s = '', seed = 7;
  const rnd = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  for (let i = 0; i < 200; i++) for (let j = 0; j < 200; j++) s += `${i * 0.01} ${j * 0.01} ${0.1 * Math.sin(6 * i * 0.01)}\n`;
  for (let k = 0; k < 20000; k++) {
    const x = 2 * rnd(), y = 2 * rnd();
    s += `${2 + x} ${y} ${0.1 * Math.sin(5 * x) + 0.06 * Math.cos(4 * y) + 0.004 * rnd()}\n`;
  }
  return s;
}

test('occupancy chunks (FORMAT.md section 6) decode in WASM exactly as natively, alone and mixed with tree chunks', () => {
  assert.ok(hasNative(), `native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-occupancy-'));
  try {
    const xyz = path.join(dir, 'mixed.xyz');
    fs.writeFileSync(xyz, mixedCloudXyz());
    const cases = [
      ['sheet, occupancy', path.join(ROOT, 'models', 'src', 'synth-wavy-sheet.ply'), ['--geometry', 'occupancy'], ['occupancy']],
      ['two parts, occupancy, 16 bits', path.join(ROOT, 'models', 'src', 'synth-two-parts.ply'), ['--geometry', 'occupancy', '-b', '16'], ['occupancy']],
      ['mixed, chunked', xyz, ['--chunk-points', '10000'], ['occupancy', 'tree']],
    ];
    for (const [what, src, args, coders] of cases) {
      const file = path.join(dir, 'out.ptz');
      execFileSync(ptzBin(), ['encode', '-q', '-f', src, '-o', file, ...args]);
      const info = [nativeInfo(file)].flat()[0];
      assert.deepEqual([...new Set(info.chunk_coders)].sort(), coders, `${what}: the chunks' coders`);
      const r = m.decodeQuantized(read(file));
      assert.equal(r.error, undefined, `${what}: ${r.error}`);
      const wasm = r.grid.slice();
      m.release();
      const native = nativeRawGrid(file);
      assert.equal(wasm.length, 3 * findPoints(info), `${what}: point count`);
      assert.ok(Buffer.from(wasm.buffer).equals(Buffer.from(native.buffer, native.byteOffset, native.byteLength)),
        `${what}: WASM grid differs from the native one`);
    }
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

test('decode(): float positions relative to the origin, consistent with the grid and the header', () => {
  for (const file of files) {
    const name = path.basename(file);
    const bytes = read(file);
    const q = m.decodeQuantized(bytes);
    const grid = q.grid.slice();
    const r = m.decode(bytes);
    assert.equal(r.error, undefined, `${name}: ${r.error}`);
    const pos = r.positions.slice();
    m.release();
    const h = m.readHeader(bytes);
    assert.equal(h.error, undefined);
    assert.equal(r.count, h.count, name);
    assert.equal(pos.length, r.count * 3);
    assert.ok(pos instanceof Float32Array);
    assert.equal(r.origin.length, 3);
    assert.ok(r.step > 0 && r.bits >= 4 && r.bits <= 21, name);
    assert.ok(r.uniquePoints <= r.count && r.uniquePoints > 0, name);
    assert.equal(r.parts, [nativeInfo(file)].flat()[0].parts, name);  // 0 when every chunk is an occupancy chunk
    assert.equal(r.fileBytes, bytes.length, name);
    const tol = r.step * 1e-3 + 1e-7 * Math.max(...r.bounds.max.map(Math.abs));
    for (let i = 0; i < pos.length; i++) {
      assert.ok(Math.abs(pos[i] - grid[i] * r.step) <= tol, `${name}: position ${i} = ${pos[i]}, grid ${grid[i]} * ${r.step}`);
    }
    for (let k = 0; k < 3; k++) {
      let lo = Infinity, hi = -Infinity;
      for (let i = k; i < grid.length; i += 3) { lo = Math.min(lo, grid[i]); hi = Math.max(hi, grid[i]); }
      assert.equal(r.gridBounds.min[k], lo, `${name}: grid min ${k}`);
      assert.equal(r.gridBounds.max[k], hi, `${name}: grid max ${k}`);
      assert.ok(hi < 2 ** r.bits, `${name}: coordinate beyond ${r.bits} bits`);
      assert.ok(Math.abs(r.bounds.max[k] - hi * r.step) <= tol);
    }
    assert.equal(r.predictors.length, 4);
  }
});

test('truncated, corrupted and foreign bytes give an error message, and the module keeps working', () => {
  const good = read(files[0]);
  const cases = {
    empty: new Uint8Array(0),
    'one byte': good.subarray(0, 1),
    text: new TextEncoder().encode('ply\nformat ascii 1.0\nelement vertex 3\n'),
    zeros: new Uint8Array(4096),
  };
  for (const n of [8, 16, 32, 64, good.length >> 2, good.length >> 1, good.length - 1]) {
    if (n > 0 && n < good.length) cases[`truncated to ${n}`] = good.subarray(0, n);
  }
  for (const at of [0, 4, 8, 12, 20, 40, good.length >> 1, good.length - 4, good.length - 1]) {
    if (at >= good.length) continue;
    const bad = good.slice();
    bad[at] ^= 0x41;
    cases[`byte ${at} flipped`] = bad;
  }
  let x = 12345;
  const noise = new Uint8Array(good.length);
  for (let i = 0; i < noise.length; i++) { x = (x * 1103515245 + 12345) >>> 0; noise[i] = x >>> 24; }
  cases.noise = noise;
  const withHeaderNoise = noise.slice();
  withHeaderNoise.set(good.subarray(0, 64));
  cases['good header, noise body'] = withHeaderNoise;
  const extended = new Uint8Array(good.length + 16);
  extended.set(good);
  cases['16 bytes appended'] = extended;

  const accepted = [];
  for (const [what, bytes] of Object.entries(cases)) {
    for (const fn of ['decode', 'decodeQuantized']) {
      const r = m[fn](bytes);
      m.release();
      if (r.error === undefined) { accepted.push(`${fn}(${what})`); continue; }
      assert.equal(typeof r.error, 'string', `${fn}(${what})`);
      assert.ok(r.error.length > 3, `${fn}(${what}): message "${r.error}"`);
      // ptz::StatusCode's name: bytes that are not a .ptz file, or one of another version.
      assert.ok(['corrupt', 'unsupported'].includes(r.code), `${fn}(${what}): code ${r.code}`);
      assert.equal(r.positions, undefined);
      assert.equal(r.grid, undefined);
    }
    const h = m.readHeader(bytes);
    if (bytes.length < 8) assert.ok(h.error, `readHeader(${what})`);
  }
  // Every one of these must be rejected (the file carries a checksum).
  assert.deepEqual(accepted, []);
  // And the module is still fine afterwards.
  const r = m.decode(good);
  assert.equal(r.error, undefined, r.error);
  m.release();
});

test('the file\'s bytes: any typed array, a DataView or an ArrayBuffer; anything else is an error', () => {
  const good = read(files[0]);
  const expected = m.decodeQuantized(good).grid.slice();
  m.release();
  const copy = good.buffer.slice(good.byteOffset, good.byteOffset + good.byteLength);
  const padded = new Uint8Array(good.length + 8);
  padded.set(good, 8);
  for (const [what, bytes] of Object.entries({
    ArrayBuffer: copy,
    DataView: new DataView(copy),
    'a view at an offset': padded.subarray(8),
  })) {
    const r = m.decodeQuantized(bytes);
    assert.equal(r.error, undefined, `${what}: ${r.error}`);
    assert.deepEqual(r.grid.slice(), expected, what);
    m.release();
  }
  for (const bad of ['a string', 42, null, [1, 2, 3]]) {
    const r = m.decode(bad);
    assert.equal(r.code, 'invalid_argument', String(bad));
  }
});

// The module may grow to maxHeapBytes() (2 GiB), and a file is copied into it once:
// a file of more than 1 GB is taken (and found corrupt here), one larger than the
// memory is refused before it is copied, and after either the module decodes the
// next good file as before.  Before, a 1.05 GB file aborted the module.
test('a file over 1 GB is taken, one over the memory limit refused, and good files decode after both', (t) => {
  const need = 6 * 2 ** 30;   // the 2.2 GB array here, the module grown to 1.1 GB, and headroom
  if (os.freemem() < need) {
    t.skip(`needs ${need / 2 ** 30} GiB of free memory, the machine has ${(os.freemem() / 2 ** 30).toFixed(1)}: the >1 GB WASM input is not checked`);
    return;
  }
  assert.equal(m.maxHeapBytes(), 2 ** 31);
  const good = read(largest());
  const expected = m.decodeQuantized(good).grid.slice();
  m.release();
  const again = () => {
    const r = m.decodeQuantized(good);
    assert.equal(r.error, undefined, r.error);
    assert.deepEqual(r.grid.slice(), expected);
    m.release();
    const f = m.decode(good);
    assert.equal(f.error, undefined, f.error);
    assert.equal(f.count, expected.length / 3);
    m.release();
  };
  const big = new Uint8Array(1.1e9);
  big.set(good.subarray(0, 64));   // a .ptz header, then zeros: read whole, checked, refused
  const taken = m.decode(big);
  assert.equal(taken.code, 'corrupt', taken.error);
  m.release();
  again();
  const huge = new Uint8Array(2.2e9);
  const refused = m.decode(huge);
  assert.equal(refused.code, 'limit_exceeded');
  assert.match(refused.error, /does not fit in the decoder's memory: it may grow to 2048 MiB/);
  again();
});

test('decodeOrThrow(): own positions on success, a JS Error with the codec message on corrupt input', () => {
  const file = largest();
  const bytes = read(file);
  const r = m.decodeOrThrow(bytes);
  assert.equal(r.count, findPoints(nativeInfo(file)));
  assert.equal(r.positions.length, 3 * r.count);
  assert.ok(!(r.positions.buffer instanceof WebAssembly.Memory));
  assert.notEqual(r.positions.buffer, m.HEAPU8.buffer);   // a copy, safe to keep or transfer
  assert.equal(typeof r.bits, 'number');
  assert.equal(r.origin.length, 3);
  assert.ok(r.step > 0);
  const broken = bytes.slice();
  broken[broken.length >> 1] ^= 0x55;
  assert.throws(() => m.decodeOrThrow(broken), (e) => e instanceof Error && /checksum/.test(e.message));
  assert.throws(() => m.decodeOrThrow(bytes.subarray(0, 30)), (e) => e instanceof Error && /ptz: /.test(e.message));
  assert.equal(m.decodeOrThrow(bytes).count, r.count);   // still works afterwards
});

test('200 decodes in a row keep the wasm heap bounded', () => {
  const bytes = read(largest());
  const heap = () => m.HEAP8.buffer.byteLength;
  assert.equal(heap(), m.heapBytes());
  // Warm up: the first decodes may grow the heap once.
  for (let i = 0; i < 3; i++) { m.decode(bytes); m.release(); m.decodeQuantized(bytes); m.release(); }
  const settled = heap();
  let count = 0;
  for (let i = 0; i < 200; i++) {
    const r = i % 2 ? m.decodeQuantized(bytes) : m.decode(bytes);
    assert.equal(r.error, undefined);
    count += r.count;
    if (i % 50 === 49) m.decode(new Uint8Array(100));   // errors in between must not leak either
    m.release();
  }
  assert.ok(count > 0);
  assert.ok(heap() <= settled * 1.25 + (1 << 20), `heap grew from ${settled} to ${heap()} bytes`);
});

test('views alias wasm memory: release() frees them, slice() keeps the data', () => {
  const bytes = read(files[0]);
  const r = m.decode(bytes);
  const copy = r.positions.slice();
  m.release();
  const again = m.decode(bytes);
  assert.deepEqual(again.positions.slice(), copy);   // deterministic
  m.release();
});

// ---- hostile input, WASM against native ---------------------------------------------------
// The committed fuzz seeds (tests/fuzz/corpus: every shape, bit depth, coder, context set and
// chunk count of make_corpus), mutated as the fuzzer's mutator does: a few bytes changed, or
// a header or chunk-table field set to an extreme, and the file re-sealed with a fresh
// CRC-32 so that the mutant gets past the checksum to the container rules and the range
// decoders.  WASM (wasm32: 32-bit size_t) and the native tool must agree on every one: the
// same points in the same order, or the same error message.  So must the clean-room decoder
// written from FORMAT.md (tools/spec-decoder.mjs), which says what makes a file invalid
// (section 1.4): the same points, or an error (its messages are its own).

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let i = 0; i < 256; i++) {
    let c = i;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320 ^ (c >>> 1) : c >>> 1;
    t[i] = c >>> 0;
  }
  return t;
})();
function reseal(bytes) {
  let c = 0xFFFFFFFF;
  for (let i = 0; i < bytes.length - 4; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xFF] ^ (c >>> 8);
  new DataView(bytes.buffer, bytes.byteOffset).setUint32(bytes.length - 4, (c ^ 0xFFFFFFFF) >>> 0, true);
  return bytes;
}

function mutants(seed, bytes, count) {
  let x = seed >>> 0;
  const rnd = (n) => { x = (Math.imul(x, 1103515245) + 12345) >>> 0; return (x >>> 8) % n; };
  const dv = (b) => new DataView(b.buffer, b.byteOffset, b.byteLength);
  const chunks = dv(bytes).getUint32(20, true);
  const payload = 64 + 40 * chunks;
  const extremes = [0, 1, 2, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF];
  const out = [];
  for (let i = 0; i < count; i++) {
    const b = bytes.slice();
    const d = dv(b);
    const kind = rnd(5);
    if (kind <= 1 && b.length - 4 > payload) {            // bytes of the streams
      for (let k = 1 + rnd(3); k > 0; k--) b[payload + rnd(b.length - 4 - payload)] ^= 1 + rnd(255);
    } else if (kind === 2) {                                // a chunk-table field
      const at = 64 + 40 * rnd(chunks) + [0, 8, 16, 24, 28, 32][rnd(6)];
      const v = extremes[rnd(extremes.length)];
      d.setUint32(at, v, true);
    } else if (kind === 3) {                                // a stream boundary moved
      const e = 64 + 40 * rnd(chunks);
      const move = rnd(9) - 4;
      d.setUint32(e + 24, (d.getUint32(e + 24, true) + move) >>> 0, true);
      d.setUint32(e + 28, (d.getUint32(e + 28, true) - move) >>> 0, true);
    } else {                                                // a header field
      const [at, size] = [[8, 4], [12, 4], [16, 1], [17, 1], [19, 1], [20, 4]][rnd(6)];
      if (size === 1) b[at] = rnd(2) ? rnd(256) : b[at] + 1;
      else d.setUint32(at, extremes[rnd(extremes.length)], true);
    }
    out.push(reseal(b));
  }
  return out;
}

function nativeOutcome(file, dir) {
  const grid = path.join(dir, 'grid.bin');
  fs.rmSync(grid, { force: true });
  try {
    execFileSync(ptzBin(), ['decode', '-q', '-f', file, '-o', path.join(dir, 'out.ply'), '--raw-grid', grid],
      { stdio: ['ignore', 'ignore', 'pipe'] });
  } catch (e) {
    return { error: String(e.stderr).trim(), exists: fs.existsSync(grid) };
  }
  const buf = fs.readFileSync(grid);
  return { grid: new Uint32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4) };
}

test('hostile input: re-sealed mutants of the fuzz seeds decode in WASM (and the spec decoder) exactly as natively, or fail alike', () => {
  assert.ok(hasNative(), `native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  const seeds = fs.readdirSync(path.join(ROOT, 'tests', 'fuzz', 'corpus')).filter((f) => f.endsWith('.ptz')).sort();
  assert.ok(seeds.length >= 40, `tests/fuzz/corpus holds ${seeds.length} seeds`);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-mutants-'));
  let decoded = 0, failed = 0;
  try {
    seeds.forEach((name, s) => {
      const bytes = read(path.join(ROOT, 'tests', 'fuzz', 'corpus', name));
      mutants(s + 1, bytes, 6).forEach((b, i) => {
        const what = `${name} mutant ${i}`;
        const file = path.join(dir, 'm.ptz');
        fs.writeFileSync(file, b);
        const native = nativeOutcome(file, dir);
        const r = m.decodeQuantized(b);
        let spec;
        try { spec = specDecode(b).grid; } catch (e) { spec = e; }
        if (native.error !== undefined) assert.ok(spec instanceof Error, `${what}: native failed (${native.error}), the spec decoder did not`);
        else {
          assert.ok(!(spec instanceof Error), `${what}: the spec decoder failed (${spec.message}), native did not`);
          assert.ok(Buffer.from(spec.buffer, spec.byteOffset, spec.byteLength).equals(Buffer.from(native.grid.buffer,
            native.grid.byteOffset, native.grid.byteLength)), `${what}: spec decoder and native points differ`);
        }
        if (native.error !== undefined) {
          failed++;
          assert.notEqual(r.error, undefined, `${what}: native failed (${native.error}), WASM decoded ${r.count} points`);
          // The tool prints "ptz: FILE: message"; the module gives the message.
          assert.equal(native.error.split('\n').find((l) => l.includes('m.ptz: '))?.replace(/^.*?m\.ptz: /, ''), r.error, what);
          assert.equal(native.exists, false, `${what}: native left a grid file behind`);
        } else {
          decoded++;
          assert.equal(r.error, undefined, `${what}: WASM failed (${r.error}), native decoded ${native.grid.length / 3} points`);
          assert.ok(Buffer.from(r.grid.slice().buffer).equals(Buffer.from(native.grid.buffer, native.grid.byteOffset,
            native.grid.byteLength)), `${what}: WASM and native points differ`);
        }
        m.release();
      });
    });
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
  // Both outcomes must be exercised, or the test proves nothing.
  assert.ok(failed > 50 && decoded > 20, `${decoded} mutants decoded, ${failed} failed`);
  console.log(`# ${decoded + failed} mutants: ${decoded} decoded alike, ${failed} failed alike`);
});
