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

let m, files;

before(async () => {
  files = ptzFiles();   // throws when models/out is empty: never a silent pass
  m = await loadDecoder();
});

const read = (f) => new Uint8Array(fs.readFileSync(f));
const largest = () => files.reduce((a, b) => (fs.statSync(a).size >= fs.statSync(b).size ? a : b));

test('version() and the exported functions', () => {
  assert.match(m.version(), /^\d+\.\d+\.\d+/);
  for (const f of ['decode', 'decodeOrThrow', 'decodeQuantized', 'readHeader', 'release', 'warmUp', 'version', 'heapBytes']) {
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

test('a file of several chunks (ptz encode --chunk-points) decodes in WASM exactly as natively', () => {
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
    assert.ok(r.parts >= 1, name);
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
    'text': new TextEncoder().encode('ply\nformat ascii 1.0\nelement vertex 3\n'),
    'zeros': new Uint8Array(4096),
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
