// The clean-room JavaScript decoder (tools/spec-decoder.mjs, written from FORMAT.md
// alone) against the native decoder: grid coordinates bit for bit and in decode order,
// for the demo models, the fuzz seed corpus and a freshly encoded multi-chunk file;
// corrupt input must throw.  Needs models/out (sh models/build.sh) and the native CLI
// build/ptz (or $PTZ).  Run: node --test tests/web/spec.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ROOT, findPoints, hasNative, nativeInfo, nativeRawGrid, ptzBin, ptzFiles } from '../../tools/ptz-node.mjs';
import { decode, readHeader } from '../../tools/spec-decoder.mjs';
import { reseal } from '../../tools/ptz-seal.mjs';
import { readChunkTable } from '../../web/PTZLoader.js';

const CORPUS = path.join(ROOT, 'tests', 'fuzz', 'corpus');
let models, corpus, tmp, chunked;

const read = (f) => new Uint8Array(fs.readFileSync(f));

before(() => {
  models = ptzFiles();   // throws when models/out is empty: never a silent pass
  assert.ok(hasNative(), `native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  corpus = fs.readdirSync(CORPUS).filter((f) => f.endsWith('.ptz')).sort().map((f) => path.join(CORPUS, f));
  assert.ok(corpus.length > 0, 'tests/fuzz/corpus has no .ptz files');
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-spec-'));
  chunked = path.join(tmp, 'wavy-chunked.ptz');
  execFileSync(ptzBin(), ['encode', path.join(ROOT, 'models', 'src', 'synth-wavy-sheet.ply'), '-o', chunked,
    '--chunk-points', '20000', '-q'], { stdio: ['ignore', 'pipe', 'pipe'] });
});

after(() => {
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

/** Decodes `file` with the spec decoder and asserts it equals the native raw grid. Returns the header. */
function assertSameAsNative(file) {
  const name = path.relative(ROOT, file);
  const { header, grid } = decode(read(file));
  const native = nativeRawGrid(file);
  assert.equal(grid.length, header.points * 3, `${name}: grid length vs header points`);
  assert.equal(grid.length, native.length, `${name}: native ${native.length / 3} points, spec decoder ${grid.length / 3}`);
  const a = Buffer.from(grid.buffer, grid.byteOffset, grid.byteLength);
  const b = Buffer.from(native.buffer, native.byteOffset, native.byteLength);
  if (!a.equals(b)) {
    let i = 0;
    while (grid[i] === native[i]) i++;
    const p = Math.floor(i / 3);
    assert.fail(`${name}: first difference at point ${p}: spec [${grid.subarray(3 * p, 3 * p + 3)}], native [${native.subarray(3 * p, 3 * p + 3)}]`);
  }
  const info = [nativeInfo(file)].flat()[0];
  assert.equal(header.points, findPoints(info), `${name}: points vs ptz info`);
  assert.equal(header.bits, info.bits, `${name}: bits`);
  assert.equal(header.coder_name, info.coder, `${name}: coder`);
  assert.equal(header.context_set_name, info.contexts, `${name}: context set`);
  assert.equal(header.chunk_count, info.chunks, `${name}: chunk count`);
  assert.equal(header.chunks.reduce((s, c) => s + c.parts, 0), info.parts, `${name}: parts`);
  return header;
}

test('demo models (models/out/*.ptz): spec decoder = native decoder, bit for bit, in order; speed', () => {
  let points = 0, ms = 0;
  for (const file of models) {
    const bytes = read(file);
    const t = performance.now();
    const { header } = decode(bytes);
    ms += performance.now() - t;
    points += header.points;
    assertSameAsNative(file);
  }
  console.log(`# spec decoder: ${models.length} demo models, ${points} points, ${(points / (ms / 1000) / 1e6).toFixed(2)} M points/s (first decode each, shells built on first use)`);
});

test('fuzz seed corpus (tests/fuzz/corpus/*.ptz): spec decoder = native decoder', () => {
  const seen = { coder: new Set(), context: new Set(), bits: new Set() };
  let multiChunk = 0, multiPart = 0, duplicates = 0;
  for (const file of corpus) {
    const h = assertSameAsNative(file);
    seen.coder.add(h.coder_name);
    seen.context.add(h.context_set_name);
    seen.bits.add(h.bits);
    if (h.chunk_count > 1) multiChunk++;
    if (h.chunks.some((c) => c.parts > 1)) multiPart++;
    if (h.flags & 1) duplicates++;
  }
  // The corpus must keep covering what the format allows.
  assert.deepEqual([...seen.coder].sort(), ['axial', 'radial']);
  assert.deepEqual([...seen.context].sort(), ['rich', 'simple']);
  assert.ok(seen.bits.has(4) && seen.bits.has(21), `bit depths ${[...seen.bits]}`);
  assert.ok(multiChunk > 0 && multiPart > 0 && duplicates > 0, 'corpus lacks several chunks, parts or duplicates');
  console.log(`# spec decoder: ${corpus.length} corpus files match (${multiChunk} with several chunks, ${multiPart} with several parts, ${duplicates} with duplicates)`);
});

test('a file encoded now with --chunk-points 20000 (several chunks) matches', () => {
  const h = assertSameAsNative(chunked);
  assert.ok(h.chunk_count > 1, `expected several chunks, got ${h.chunk_count}`);
});

// PTZLoader splits a file of several chunks over its workers from the chunk table, which
// it reads itself (readChunkTable): it must read what the clean-room decoder reads.
test('PTZLoader.readChunkTable reads the chunk table as the spec decoder does, and refuses a malformed one', () => {
  const buffer = (u8) => u8.slice().buffer;
  let several = 0;
  for (const file of [...models, ...corpus, chunked]) {
    const bytes = read(file);
    const expected = readHeader(bytes).chunks.map((c) => ({
      points: c.points, uniquePoints: c.unique_points, parts: c.parts,
      treeBytes: c.stream0_bytes, geometryBytes: c.stream1_bytes, duplicateBytes: c.duplicate_bytes,
    }));
    assert.deepEqual(readChunkTable(buffer(bytes)), expected, path.relative(ROOT, file));
    if (expected.length > 1) several++;
  }
  assert.ok(several >= 2, `only ${several} files of several chunks`);

  const good = read(chunked);
  const count = new DataView(good.buffer).getUint32(20, true);
  const edit = (fn) => { const b = good.slice(); fn(new DataView(b.buffer)); return b.buffer; };
  const malformed = {
    'bad magic': edit((v) => v.setUint8(1, 0)),
    'version 2': edit((v) => v.setUint8(4, 2)),
    'chunk_count 0': edit((v) => v.setUint32(20, 0, true)),
    'chunk_count past the end of the file': edit((v) => v.setUint32(20, good.length, true)),
    'chunk_count one more': edit((v) => v.setUint32(20, count + 1, true)),
    'tree_bytes + 1': edit((v) => v.setUint32(64 + 24, v.getUint32(64 + 24, true) + 1, true)),
    'last chunk duplicate_bytes + 1': edit((v) => v.setUint32(64 + 40 * (count - 1) + 32, 1, true)),
    'one byte appended': (() => { const b = new Uint8Array(good.length + 1); b.set(good); return b.buffer; })(),
    'the header only': buffer(good.subarray(0, 64)),
    empty: new ArrayBuffer(0),
  };
  for (const [what, b] of Object.entries(malformed)) assert.equal(readChunkTable(b), null, what);
  // Fields it does not need are not its business: the decoder checks them.
  assert.equal(readChunkTable(edit((v) => v.setUint32(64 + 16, 0, true)))[0].parts, 0, 'parts 0 is read as it stands');
});

test('corrupt input throws: truncations, a flipped byte, bad magic, wrong version', () => {
  const good = read(path.join(CORPUS, 'chunks3-radial-b12-ctx0.ptz'));
  assert.doesNotThrow(() => decode(good));
  const cuts = [0, 1, 4, 63, 64, 100, 64 + 40 * 3, good.length >> 1, good.length - 5, good.length - 4, good.length - 1];
  for (const n of cuts) assert.throws(() => decode(good.slice(0, n)), Error, `truncated to ${n} bytes`);
  for (const at of [0, 5, 8, 17, 30, 70, 200, good.length - 20, good.length - 2]) {
    const bad = good.slice();
    bad[at] ^= 0x10;
    assert.throws(() => decode(bad), Error, `byte ${at} flipped`);
  }
  const extra = new Uint8Array(good.length + 1);
  extra.set(good);
  assert.throws(() => decode(extra), Error, 'one byte appended');
  assert.throws(() => decode('not bytes'), Error);
});

/** Rewrites the checksums (FORMAT.md 1.3) so that corruption gets past them. */
const fixCrc = (bytes) => reseal(bytes);

test('header rule violations throw even with a valid checksum; fields FORMAT.md 1.4 leaves unchecked do not', () => {
  const good = read(path.join(CORPUS, 'dups-axial-b12.ptz'));
  const set = (off, fn) => { const b = good.slice(); fn(new DataView(b.buffer)); return fixCrc(b); };
  const cases = {
    'version 2': set(4, (v) => v.setUint8(4, 2)),
    'points + 1': set(8, (v) => v.setUint32(8, v.getUint32(8, true) + 1, true)),
    'bits 3': set(16, (v) => v.setUint8(16, 3)),
    'bits 22': set(16, (v) => v.setUint8(16, 22)),
    'coder 2': set(17, (v) => v.setUint8(17, 2)),
    'attributes 1': set(18, (v) => v.setUint8(18, 1)),
    'context set 2': set(19, (v) => v.setUint8(19, 2)),
    'chunk_count 0': set(20, (v) => v.setUint32(20, 0, true)),
    'chunk_count 2^20 + 1': set(20, (v) => v.setUint32(20, 2 ** 20 + 1, true)),
    'step 0': set(48, (v) => v.setFloat64(48, 0, true)),
    'origin NaN': set(24, (v) => v.setFloat64(24, NaN, true)),
    'duplicates without flag bit 0': set(6, (v) => v.setUint16(6, 0, true)),
    'chunk unique > points': set(72, (v) => v.setUint32(72, v.getUint32(64, true) + 1, true)),
    'chunk parts 0': set(80, (v) => v.setUint32(80, 0, true)),
    'tree_bytes + 1': set(88, (v) => v.setUint32(88, v.getUint32(88, true) + 1, true)),
    'huge point count': set(8, (v) => { v.setUint32(12, 0x100000, true); v.setUint32(68, 0x100000, true); }),
  };
  for (const [what, bytes] of Object.entries(cases)) assert.throws(() => decode(bytes), Error, what);
  const expected = decode(good).grid;
  const ignored = {
    'version minor 7': set(5, (v) => v.setUint8(5, 7)),
    'flag bit 1': set(6, (v) => v.setUint16(6, v.getUint16(6, true) | 2, true)),
    'reserved header byte': set(60, (v) => v.setUint8(60, 1)),
    'chunk reserved field': set(100, (v) => v.setUint32(100, 1, true)),
    'chunk max_L': set(84, (v) => v.setFloat32(84, 1234.5, true)),
    'first byte of the tree stream': set(64 + 40, (v) => v.setUint8(64 + 40, 0xAB)),
  };
  for (const [what, bytes] of Object.entries(ignored)) assert.deepEqual(decode(bytes).grid, expected, what);
});

test('hostile payloads (flipped bytes, checksum fixed) throw or decode to in-grid points, never hang', () => {
  let seed = 12345;
  const rand = (n) => { seed = (Math.imul(seed, 1103515245) + 12345) >>> 0; return seed % n; };
  let threw = 0, decoded = 0;
  for (const name of ['chunks3-radial-b12-ctx0.ptz', 'chunks2-axial-b12-ctx1.ptz', 'dups-radial-b8.ptz', 'sheet-radial-b12.ptz']) {
    const good = read(path.join(CORPUS, name));
    const tableEnd = 64 + 40 * new DataView(good.buffer).getUint32(20, true);
    for (let i = 0; i < 50; i++) {
      const bad = good.slice();
      const at = tableEnd + rand(good.length - 4 - tableEnd);
      bad[at] ^= 1 + rand(255);
      fixCrc(bad);
      try {
        const { header, grid } = decode(bad);
        const max = 2 ** header.bits - 1;
        assert.equal(grid.length, header.points * 3);
        assert.ok(grid.every((q) => q <= max), `${name}: byte ${at}: point outside the grid`);
        decoded++;
      } catch (e) {
        assert.match(e.message, /^ptz: /, `${name}: byte ${at}: unexpected error ${e.stack}`);
        threw++;
      }
    }
  }
  console.log(`# spec decoder: hostile payloads: ${threw} rejected, ${decoded} decoded to valid grids`);
});
