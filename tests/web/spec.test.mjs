// The clean-room JavaScript decoder (tools/spec-decoder.mjs, written from FORMAT.md
// alone) against the native decoder: grid coordinates bit for bit and in decode order,
// for the demo models (version 1.1), the fuzz seed corpus and the golden files of
// version 1.0, the seeds re-sealed as 1.1, and a freshly encoded multi-chunk file.
// Files edited to break one rule of FORMAT.md section 1 (and re-sealed by
// tools/ptz-seal.mjs, so that only that rule is broken) must be refused by both
// decoders; files edited only where section 1.4 says nothing is checked must decode
// in both to the same points.  Needs models/out (sh models/build.sh) and the native
// CLI build/ptz (or $PTZ).  Run: node --test tests/web/spec.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ROOT, findPoints, hasNative, nativeInfo, nativeRawGrid, ptzBin, ptzFiles } from '../../tools/ptz-node.mjs';
import { PtzError, decode, readHeader } from '../../tools/spec-decoder.mjs';
import { layout, reseal } from '../../tools/ptz-seal.mjs';
import { readChunkTable } from '../../web/PTZLoader.js';

const CORPUS = path.join(ROOT, 'tests', 'fuzz', 'corpus');
const GOLDEN = path.join(ROOT, 'tests', 'data', 'v1.0');
let models, corpus, golden, tmp, chunked;

const read = (f) => new Uint8Array(fs.readFileSync(f));
const ptzIn = (dir) => fs.readdirSync(dir).filter((f) => f.endsWith('.ptz')).sort().map((f) => path.join(dir, f));
const dv = (b) => new DataView(b.buffer, b.byteOffset, b.byteLength);

before(() => {
  models = ptzFiles();   // throws when models/out is empty: never a silent pass
  assert.ok(hasNative(), `native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  corpus = ptzIn(CORPUS);
  assert.ok(corpus.length > 0, 'tests/fuzz/corpus has no .ptz files');
  golden = ptzIn(GOLDEN);
  assert.ok(golden.length > 0, 'tests/data/v1.0 has no .ptz files');
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-spec-'));
  chunked = path.join(tmp, 'wavy-chunked.ptz');
  execFileSync(ptzBin(), ['encode', path.join(ROOT, 'models', 'src', 'synth-wavy-sheet.ply'), '-o', chunked,
    '--chunk-points', '20000', '--geometry', 'tree', '-q'], { stdio: ['ignore', 'pipe', 'pipe'] });
});

after(() => {
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

function assertSameGrid(name, spec, native) {
  assert.equal(spec.length, native.length, `${name}: native ${native.length / 3} points, spec decoder ${spec.length / 3}`);
  const a = Buffer.from(spec.buffer, spec.byteOffset, spec.byteLength);
  const b = Buffer.from(native.buffer, native.byteOffset, native.byteLength);
  if (!a.equals(b)) {
    let i = 0;
    while (spec[i] === native[i]) i++;
    const p = Math.floor(i / 3);
    assert.fail(`${name}: first difference at point ${p}: spec [${spec.subarray(3 * p, 3 * p + 3)}], native [${native.subarray(3 * p, 3 * p + 3)}]`);
  }
}

/** Decodes `file` with the spec decoder and asserts it equals the native raw grid. Returns the header. */
function assertSameAsNative(file) {
  const name = path.relative(ROOT, file);
  const { header, grid } = decode(read(file));
  assert.equal(grid.length, header.points * 3, `${name}: grid length vs header points`);
  assertSameGrid(name, grid, nativeRawGrid(file));
  const info = [nativeInfo(file)].flat()[0];
  assert.equal(header.points, findPoints(info), `${name}: points vs ptz info`);
  assert.equal(header.bits, info.bits, `${name}: bits`);
  assert.equal(header.coder_name, info.coder, `${name}: coder`);
  assert.equal(header.context_set_name, info.contexts, `${name}: context set`);
  assert.equal(header.chunk_count, info.chunks, `${name}: chunk count`);
  assert.equal(header.chunks.reduce((s, c) => s + c.parts, 0), info.parts, `${name}: parts`);
  return header;
}

// ---- edited files: both decoders on bytes that are not a file on disk yet --------------

/** The native decoder on `bytes`: { grid } or { error } (its message). */
function nativeOutcome(bytes) {
  const file = path.join(tmp, 'edited.ptz'), grid = path.join(tmp, 'edited.grid');
  fs.writeFileSync(file, bytes);
  fs.rmSync(grid, { force: true });
  try {
    execFileSync(ptzBin(), ['decode', '-q', '-f', file, '--raw-grid', grid], { stdio: ['ignore', 'pipe', 'pipe'] });
  } catch (e) {
    return { error: String(e.stderr).trim() || `exit status ${e.status}` };
  }
  const buf = fs.readFileSync(grid);
  return { grid: new Uint32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4) };
}

/** The spec decoder's error on `bytes`, or null when it decodes them. */
function specError(bytes) {
  try {
    decode(bytes);
    return null;
  } catch (e) {
    return e;
  }
}

/**
 * Both decoders refuse `bytes`; the spec decoder with a PtzError of `code` whose
 * message matches `pattern` (so that it is refused for the rule under test).
 */
function assertRefused(what, bytes, pattern, code = 'invalid') {
  const e = specError(bytes);
  assert.ok(e instanceof PtzError, `${what}: the spec decoder ${e ? `threw ${e.stack}` : 'accepted it'}`);
  assert.equal(e.code, code, `${what}: ${e.message}`);
  assert.match(e.message, pattern, what);
  const native = nativeOutcome(bytes);
  assert.ok(native.error !== undefined, `${what}: the native decoder accepted it (spec decoder: ${e.message})`);
  return { spec: e.message, native: native.error };
}

/** Both decoders decode `bytes` to the same points, and to `expected` when given. */
function assertAccepted(what, bytes, expected) {
  const e = specError(bytes);
  assert.equal(e, null, `${what}: the spec decoder refused it: ${e?.message}`);
  const { grid } = decode(bytes);
  const native = nativeOutcome(bytes);
  assert.equal(native.error, undefined, `${what}: the native decoder refused it: ${native.error}`);
  assertSameGrid(what, grid, native.grid);
  if (expected) assertSameGrid(`${what} (against the unedited file)`, grid, expected);
}

const FILE_CRC_ONLY = { chunks: false, prefix: false };

/** A copy of `bytes` edited by `fn(bytes, view)`, then re-sealed (`seal`: options of reseal). */
function edited(bytes, fn, seal = {}) {
  const b = bytes.slice();
  fn(b, dv(b));
  return reseal(b, seal);
}

/** `bytes` labelled version 1.`minor`, re-sealed: from 1.0 to 1.1 it gains its checksums. */
const asMinor = (bytes, minor) => edited(bytes, (b) => { b[5] = minor; });

/** One 8-byte attribute descriptor (§1.5). */
function descriptor({ kind, components, bits, coding = 0, parameter = 0, space = 0, reserved = 0 }) {
  const d = new Uint8Array(8);
  d.set([kind, components, bits, coding]);
  dv(d).setUint16(4, parameter, true);
  d.set([space, reserved], 6);
  return d;
}
const COLOUR = { kind: 1, components: 3, bits: 8 };
const INTENSITY = { kind: 2, components: 1, bits: 16 };

/**
 * `src` (attribute_count 0) with an attribute table of `attributes` (§1.5) inserted
 * after the header, each chunk entry widened by its attribute_bytes (§1.2) and each
 * chunk's payload followed by one stream of `streamBytes` zero bytes an attribute.
 * Version 1.1 unless `minor` says otherwise; re-sealed.
 */
function withAttributes(src, attributes, { streamBytes = 5, minor = Math.max(src[5], 1) } = {}) {
  const l = layout(src), n = attributes.length;
  assert.equal(l.attributeCount, 0);
  const pieces = [src.subarray(0, 64), ...attributes.map(descriptor)];
  for (const ch of l.chunks) {
    const entry = new Uint8Array(40 + 4 * n);
    entry.set(src.subarray(ch.at, ch.at + 40));
    for (let k = 0; k < n; k++) dv(entry).setUint32(40 + 4 * k, streamBytes, true);
    pieces.push(entry);
  }
  for (const ch of l.chunks) {
    pieces.push(src.subarray(ch.offset, ch.offset + ch.length));
    for (let k = 0; k < n; k++) pieces.push(new Uint8Array(streamBytes));
  }
  pieces.push(new Uint8Array(4));
  const out = new Uint8Array(pieces.reduce((s, p) => s + p.length, 0));
  pieces.reduce((at, p) => (out.set(p, at), at + p.length), 0);
  out[5] = minor;
  out[18] = n;
  return reseal(out);
}

// ---- files as they are ---------------------------------------------------------------

// The demo models the encoder codes with occupancy chunks (section 6), which the spec
// decoder does not implement yet: it must refuse them as unsupported, and say why.
test('demo models (models/out/*.ptz, version 1.1): spec decoder = native decoder, bit for bit, in order; speed; ' +
  'files with occupancy chunks refused as unsupported until the spec decoder implements section 6', () => {
  let points = 0, ms = 0;
  const refused = [];
  for (const file of models) {
    const bytes = read(file);
    if ([nativeInfo(file)].flat()[0].chunk_coders.includes('occupancy')) {
      const e = specError(bytes);
      assert.ok(e instanceof PtzError, `${path.basename(file)}: the spec decoder ${e ? `threw ${e.stack}` : 'accepted it'}`);
      assert.equal(e.code, 'unsupported', `${path.basename(file)}: ${e.message}`);
      assert.match(e.message, /occupancy chunk/);
      refused.push(path.basename(file));
      continue;
    }
    const t = performance.now();
    const { header } = decode(bytes);
    ms += performance.now() - t;
    points += header.points;
    // Written by this encoder: with prefix_crc and chunk_crc, which the spec decoder checked.
    assert.ok(header.version_minor >= 1, `${path.basename(file)}: version 1.${header.version_minor}`);
    assertSameAsNative(file);
  }
  assert.ok(refused.length < models.length, 'every demo model has occupancy chunks: nothing compared');
  console.log(`# spec decoder: ${models.length - refused.length} demo models, ${points} points, ${(points / (ms / 1000) / 1e6).toFixed(2)} M points/s (first decode each, shells built on first use)`);
  console.log(`# spec decoder: ${refused.length} demo models with occupancy chunks refused as unsupported: ${refused.join(', ')}`);
});

test('fuzz seed corpus (tests/fuzz/corpus/*.ptz): spec decoder = native decoder', () => {
  const seen = { coder: new Set(), context: new Set(), bits: new Set(), minor: new Set() };
  let multiChunk = 0, multiPart = 0, duplicates = 0;
  for (const file of corpus) {
    const h = assertSameAsNative(file);
    seen.coder.add(h.coder_name);
    seen.context.add(h.context_set_name);
    seen.bits.add(h.bits);
    seen.minor.add(h.version_minor);
    if (h.chunk_count > 1) multiChunk++;
    if (h.chunks.some((c) => c.parts > 1)) multiPart++;
    if (h.flags & 1) duplicates++;
  }
  // The corpus must keep covering what the format allows.
  assert.deepEqual([...seen.coder].sort(), ['axial', 'radial']);
  assert.deepEqual([...seen.context].sort(), ['rich', 'simple']);
  assert.ok(seen.bits.has(4) && seen.bits.has(21), `bit depths ${[...seen.bits]}`);
  assert.ok(multiChunk > 0 && multiPart > 0 && duplicates > 0, 'corpus lacks several chunks, parts or duplicates');
  console.log(`# spec decoder: ${corpus.length} corpus files match (versions 1.${[...seen.minor].join(', 1.')}; ${multiChunk} with several chunks, ${multiPart} with several parts, ${duplicates} with duplicates)`);
});

test('golden files of version 1.0 (tests/data/v1.0/*.ptz): spec decoder = native decoder', () => {
  for (const file of golden) {
    const h = assertSameAsNative(file);
    assert.equal(h.version_minor, 0, `${path.relative(ROOT, file)} is a version 1.0 file`);
  }
  assert.ok(golden.some((f) => readHeader(read(f)).chunk_count > 1), 'no golden file of several chunks');
});

test('a file encoded now with --chunk-points 20000 (several chunks) matches', () => {
  const h = assertSameAsNative(chunked);
  assert.ok(h.chunk_count > 1, `expected several chunks, got ${h.chunk_count}`);
});

// A 1.0 file labelled 1.1 with its prefix_crc and chunk_crc written by tools/ptz-seal.mjs
// is a valid 1.1 file of the same points: the native decoder, which checks both CRCs,
// accepting it shows that FORMAT.md's CRC rules read as ptz-seal reads them.
test('every version 1.0 file re-sealed as version 1.1 decodes to the same points in both decoders', () => {
  for (const file of [...corpus, ...golden]) {
    const bytes = read(file);
    if (bytes[5] !== 0) continue;
    assertAccepted(`${path.relative(ROOT, file)} as 1.1`, asMinor(bytes, 1), decode(bytes).grid);
  }
});

// PTZLoader splits a file of several chunks over its workers from the chunk table, which
// it reads itself (readChunkTable): it must read what the clean-room decoder reads.
test('PTZLoader.readChunkTable reads the chunk table as the spec decoder does, and refuses a malformed one', () => {
  const buffer = (u8) => u8.slice().buffer;
  let several = 0;
  for (const file of [...models, ...corpus, ...golden, chunked]) {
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

// ---- section 1.4: what makes a file invalid, and what is not checked ------------------------

test('corrupt input throws: truncations, a flipped byte, bad magic, wrong version (versions 1.0 and 1.1)', () => {
  for (const good of [read(path.join(CORPUS, 'chunks3-radial-b12-ctx0.ptz')), read(chunked)]) {
    assert.doesNotThrow(() => decode(good));
    const cuts = [0, 1, 4, 63, 64, 67, 68, 100, 64 + 40 * 3, good.length >> 1, good.length - 5, good.length - 4, good.length - 1];
    for (const n of cuts) assert.throws(() => decode(good.slice(0, n)), PtzError, `truncated to ${n} bytes`);
    for (const at of [0, 5, 8, 17, 30, 70, 200, good.length - 20, good.length - 2]) {
      const bad = good.slice();
      bad[at] ^= 0x10;
      assert.throws(() => decode(bad), PtzError, `byte ${at} flipped`);
    }
    const extra = new Uint8Array(good.length + 1);
    extra.set(good);
    assert.throws(() => decode(extra), PtzError, 'one byte appended');
  }
  assert.throws(() => decode('not bytes'), PtzError);
});

test('header and chunk-table rules (1.1, 1.2, 1.4) refuse the file in both decoders, in versions 1.0 and 1.1', () => {
  const v10 = read(path.join(CORPUS, 'dups-axial-b12.ptz'));   // one chunk, with duplicates
  for (const good of [v10, asMinor(v10, 1)]) {
    const version = `1.${good[5]}`;
    const set = (fn) => edited(good, (b, v) => fn(v));
    const E = 64;   // the only chunk entry
    const cases = {
      'version 2': [set((v) => v.setUint8(4, 2)), /version 2\./],
      'points + 1': [set((v) => v.setUint32(8, v.getUint32(8, true) + 1, true)), /add up/],
      'bits 3': [set((v) => v.setUint8(16, 3)), /bits = 3/],
      'bits 22': [set((v) => v.setUint8(16, 22)), /bits = 22/],
      'coder 2': [set((v) => v.setUint8(17, 2)), /coder = 2/],
      'attribute_count 9': [set((v) => v.setUint8(18, 9)), /attribute_count = 9/],
      'context set 2': [set((v) => v.setUint8(19, 2)), /context_set = 2/],
      'chunk_count 0': [set((v) => v.setUint32(20, 0, true)), /chunk_count = 0/],
      'chunk_count 2^20 + 1': [set((v) => v.setUint32(20, 2 ** 20 + 1, true)), /chunk_count = 1048577/],
      'chunk_count 2': [set((v) => v.setUint32(20, 2, true)), /./],
      'step 0': [set((v) => v.setFloat64(48, 0, true)), /step = 0/],
      'step -1': [set((v) => v.setFloat64(48, -1, true)), /step = -1/],
      'step infinite': [set((v) => v.setFloat64(48, Infinity, true)), /step = Infinity/],
      'origin NaN': [set((v) => v.setFloat64(24, NaN, true)), /origin/],
      'origin -infinite': [set((v) => v.setFloat64(40, -Infinity, true)), /origin/],
      'duplicates without flag bit 0': [set((v) => v.setUint16(6, 0, true)), /flag bit 0/],
      'chunk points 0': [set((v) => { v.setUint32(E, 0, true); v.setUint32(8, 0, true); }), /points = 0/],
      'chunk unique_points 0': [set((v) => v.setUint32(E + 8, 0, true)), /unique_points = 0/],
      'chunk unique > points': [set((v) => v.setUint32(E + 8, v.getUint32(E, true) + 1, true)), /unique_points \d+ > points/],
      'chunk parts > unique_points': [set((v) => v.setUint32(E + 16, v.getUint32(E + 8, true) + 1, true)), /parts = \d+ > unique_points/],
      'tree_bytes + 1': [set((v) => v.setUint32(E + 24, v.getUint32(E + 24, true) + 1, true)), /past the checksum/],
      'duplicate_bytes - 1': [set((v) => v.setUint32(E + 32, v.getUint32(E + 32, true) - 1, true)), /unaccounted/],
      'huge point count': [set((v) => { v.setUint32(12, 0x100000, true); v.setUint32(E + 4, 0x100000, true); }), /limit|2\^53/],
    };
    for (const [what, [bytes, pattern]] of Object.entries(cases)) assertRefused(`${version}: ${what}`, bytes, pattern);
    // A chunk that the spec decoder cannot read: refused, but as unsupported, not invalid.
    assertRefused(`${version}: parts 0 (an occupancy chunk)`, set((v) => v.setUint32(E + 16, 0, true)), /occupancy/, 'unsupported');
  }
});

test('fields that section 1.4 leaves unchecked decode to the same points in both decoders', () => {
  const v10 = read(path.join(CORPUS, 'dups-axial-b12.ptz'));
  const expected = decode(v10).grid;
  const E = 64;
  const common = {
    'version_minor 7': (b) => { b[5] = 7; },
    'flag bits 1-15': (b, v) => v.setUint16(6, v.getUint16(6, true) | 0xfffe, true),
    'reserved header bytes 60-63': (b, v) => v.setUint32(60, 0xdeadbeef, true),
    'chunk max_L': (b, v) => v.setFloat32(E + 20, 1234.5, true),
    'first byte of the tree stream': (b) => { b[layout(b).tableEnd] = 0xab; },
  };
  const onlyIn10 = {
    'the field 1.1 calls prefix_crc': (b, v) => v.setUint32(56, 0x12345678, true),
    'the field 1.1 calls chunk_crc': (b, v) => v.setUint32(E + 36, 0x12345678, true),
  };
  for (const [what, fn] of Object.entries({ ...common, ...onlyIn10 })) assertAccepted(`1.0: ${what}`, edited(v10, fn), expected);
  const v11 = asMinor(v10, 1);
  for (const [what, fn] of Object.entries(common)) assertAccepted(`1.1: ${what}`, edited(v11, fn), expected);

  // The duplicate stream of a chunk without duplicates is never read: its bytes count
  // towards the sizes (and chunk_crc) only.
  const noDups = read(chunked);
  const { chunks } = layout(noDups);
  const last = chunks.at(-1);
  assert.equal(dv(noDups).getUint32(last.at + 32, true), 0, 'the last chunk has no duplicate stream');
  const widened = new Uint8Array(noDups.length + 3);
  widened.set(noDups.subarray(0, noDups.length - 4));
  widened.set([1, 2, 3], noDups.length - 4);
  dv(widened).setUint32(last.at + 32, 3, true);
  assertAccepted('1.1: a 3-byte duplicate stream in a chunk without duplicates', reseal(widened), decode(noDups).grid);
});

// ---- version 1.1: prefix_crc, chunk_crc, the finite grid, attributes, later minors ----------

test('chunk_crc: a damaged payload that the file CRC alone re-seals is refused in 1.1 (and not in 1.0)', () => {
  const v11 = read(chunked);
  const { chunks } = layout(v11);
  const expected = decode(v11).grid;
  // The first byte of a range-coded stream is ignored by decoding (§1.4, §2): chunk_crc
  // alone catches its damage.
  for (const [c, ch] of [[0, chunks[0]], [chunks.length - 1, chunks.at(-1)]]) {
    const damage = (b) => { b[ch.offset] ^= 0x5a; };
    assertRefused(`1.1: chunk ${c}'s first byte, file CRC re-sealed`, edited(v11, damage, FILE_CRC_ONLY), new RegExp(`chunk ${c}: chunk_crc mismatch`));
    assertAccepted(`1.1: chunk ${c}'s first byte, all CRCs re-sealed`, edited(v11, damage), expected);
  }
  const stream1 = chunks[1].offset + dv(v11).getUint32(chunks[1].at + 24, true) + 7;
  assertRefused('1.1: a byte of chunk 1\'s geometry stream, file CRC re-sealed', edited(v11, (b) => { b[stream1] ^= 1; }, FILE_CRC_ONLY), /chunk 1: chunk_crc/);
  assertRefused('1.1: chunk 2\'s chunk_crc + 1', edited(v11, (b, v) => v.setUint32(chunks[2].at + 36, v.getUint32(chunks[2].at + 36, true) + 1, true), { chunks: false }), /chunk 2: chunk_crc/);

  const v10 = read(path.join(CORPUS, 'chunks3-radial-b12-ctx0.ptz'));
  const l10 = layout(v10);
  assertAccepted('1.0: the first byte of the last chunk, file CRC re-sealed', edited(v10, (b) => { b[l10.chunks.at(-1).offset] ^= 0x5a; }, FILE_CRC_ONLY), decode(v10).grid);
});

test('prefix_crc: a damaged header or table entry that the file CRC alone re-seals is refused in 1.1', () => {
  const v11 = read(chunked);
  const { chunks } = layout(v11);
  const expected = decode(v11).grid;
  // Fields the decoder does not otherwise check, so that prefix_crc alone catches them.
  const unchecked = {
    'flag bit 1': (b) => { b[6] |= 2; },
    'version_minor 2': (b) => { b[5] = 2; },
    'chunk 3 max_L': (b, v) => v.setFloat32(chunks[3].at + 20, 99.5, true),
    'last chunk max_L': (b, v) => v.setFloat32(chunks.at(-1).at + 20, -1, true),
  };
  for (const [what, fn] of Object.entries(unchecked)) {
    assertRefused(`1.1: ${what}, file CRC re-sealed`, edited(v11, fn, FILE_CRC_ONLY), /prefix_crc mismatch/);
    assertAccepted(`1.1: ${what}, all CRCs re-sealed`, edited(v11, fn), expected);
  }
  assertRefused('1.1: prefix_crc + 1', edited(v11, (b, v) => v.setUint32(56, v.getUint32(56, true) + 1, true), FILE_CRC_ONLY), /prefix_crc/);
  // A chunk_crc field is in the table, so prefix_crc covers it too: a chunk_crc that is
  // right for a damaged payload still fails prefix_crc.
  const damage = (b) => { b[chunks[0].offset] ^= 1; };
  assertRefused('1.1: payload and its chunk_crc changed, prefix_crc not', edited(v11, damage, { prefix: false }), /prefix_crc/);
  // Bytes 56-63 (prefix_crc and the reserved bytes) are not covered by prefix_crc.
  assertAccepted('1.1: reserved bytes 60-63, file CRC re-sealed', edited(v11, (b, v) => v.setUint32(60, 1, true), FILE_CRC_ONLY), expected);
});

test('the finite-grid rule (1.1): origin + (2^bits - 1) * step, product first, must be finite', () => {
  const v11 = read(chunked), v10 = read(path.join(CORPUS, 'sheet-radial-b12.ptz'));
  const setStep = (bytes, step, originX) => edited(bytes, (b, v) => {
    v.setFloat64(48, step, true);
    if (originX !== undefined) v.setFloat64(24, originX, true);
  });
  for (const good of [v10, v11]) {
    const version = `1.${good[5]}`, bits = good[16], n = 2 ** bits - 1;
    assert.equal(bits, 12);
    // The largest step whose product (2^bits - 1) * step is finite, and the next double up.
    let inf = Number.MAX_VALUE / n;
    while (Number.isFinite(n * inf)) inf *= 1 + 2 ** -52;
    let fin = inf;
    while (!Number.isFinite(n * fin)) fin *= 1 - 2 ** -53;
    assert.ok(Number.isFinite(n * fin) && !Number.isFinite(n * inf) && inf > fin);
    assertRefused(`${version}: step 1e306`, setStep(good, 1e306), /grid is not finite/);
    assertRefused(`${version}: step ${inf} (product just infinite)`, setStep(good, inf), /grid is not finite/);
    assertRefused(`${version}: step ${fin}, origin x 1e300 (sum infinite)`, setStep(good, fin, 1e300), /grid is not finite/);
    const expected = decode(good).grid;
    assertAccepted(`${version}: step ${fin} (product just finite)`, setStep(good, fin), expected);
    assertAccepted(`${version}: step ${fin}, origin x -1e300`, setStep(good, fin, -1e300), expected);
    // 2^bits * step would overflow here: the rule is about the last grid point, 2^bits - 1.
    let past = Number.MAX_VALUE / (n + 1);
    while (Number.isFinite((n + 1) * past)) past *= 1 + 2 ** -52;
    assertAccepted(`${version}: step ${past} (2^bits x step infinite, (2^bits - 1) x step not)`, setStep(good, past, 0), expected);
  }
});

test('the attribute table (1.5): bad descriptors are invalid, good ones unsupported until section 7 exists', () => {
  const v11 = read(chunked);
  const bad = {
    'kind 0': [{ ...COLOUR, kind: 0 }],
    'kind 3': [{ ...INTENSITY, kind: 3 }],
    'kind 255': [{ ...COLOUR, kind: 255 }],
    'colour with 1 component': [{ ...COLOUR, components: 1 }],
    'colour with 4 components': [{ ...COLOUR, components: 4 }],
    'intensity with 3 components': [{ ...INTENSITY, components: 3 }],
    'bits 0': [{ ...COLOUR, bits: 0 }],
    'bits 17': [{ ...INTENSITY, bits: 17 }],
    'colour space 1': [{ ...COLOUR, space: 1 }],
    'intensity space 1': [{ ...INTENSITY, space: 1 }],
    'two colour attributes': [COLOUR, INTENSITY, COLOUR],
    'a bad second attribute': [COLOUR, { ...INTENSITY, bits: 0 }],
    'eight attributes, the second a repeat': Array(8).fill(INTENSITY),
  };
  for (const [what, attributes] of Object.entries(bad)) assertRefused(`1.1: ${what}`, withAttributes(v11, attributes), /attribute \d/);
  assertRefused('1.1: attribute_count 9', withAttributes(v11, Array(9).fill(COLOUR)), /attribute_count = 9/);

  const good = {
    colour: [COLOUR],
    intensity: [INTENSITY],
    'intensity then colour': [INTENSITY, COLOUR],
    '1-bit and 16-bit values': [{ ...COLOUR, bits: 1 }, { ...INTENSITY, bits: 16 }],
    'any coding, parameter and reserved byte': [{ ...COLOUR, coding: 200, parameter: 65535, reserved: 9 }],
  };
  for (const [what, attributes] of Object.entries(good)) {
    const bytes = withAttributes(v11, attributes);
    const h = readHeader(bytes);   // section 1 holds: the file is refused only for want of section 7
    assert.deepEqual(h.attributes.map((a) => a.kind), attributes.map((a) => a.kind), what);
    assert.ok(h.chunks.every((c) => c.attribute_bytes.length === attributes.length && c.attribute_bytes.every((n) => n === 5)), what);
    assertRefused(`1.1: ${what}`, bytes, /coding \d+ is not one this decoder implements/, 'unsupported');
  }
  // The widened entries are covered by prefix_crc, the attribute streams by chunk_crc.
  const bytes = withAttributes(v11, [COLOUR]);
  const { chunks } = layout(bytes);
  assertRefused('1.1: the attribute table is covered by prefix_crc', edited(bytes, (b) => { b[64 + 2] = 12; }, FILE_CRC_ONLY), /prefix_crc/);
  assertRefused('1.1: an attribute stream is covered by chunk_crc', edited(bytes, (b) => { b[chunks[1].offset + chunks[1].length - 1] = 1; }, FILE_CRC_ONLY), /chunk 1: chunk_crc/);
  // "attribute_count 0..8 (version 1.0: 0)": a file that says it is 1.0 has none.
  assertRefused('1.0: attribute_count 1', withAttributes(read(path.join(CORPUS, 'dups-axial-b12.ptz')), [COLOUR], { minor: 0 }), /./);
});

test('later minor versions (1.2, 1.255) decode: their CRCs are checked, like 1.1\'s', () => {
  for (const file of [chunked, path.join(CORPUS, 'dups-radial-b8.ptz'), path.join(GOLDEN, 'warmup-chunks.ptz')]) {
    const bytes = read(file), name = path.basename(file);
    const expected = decode(bytes).grid;
    for (const minor of [2, 255]) assertAccepted(`${name} as 1.${minor}`, asMinor(bytes, minor), expected);
    const { chunks } = layout(bytes);
    assertRefused(`${name} as 1.2, file CRC alone re-sealed`, edited(bytes, (b) => { b[5] = 2; }, FILE_CRC_ONLY), /prefix_crc/);
    assertRefused(`${name} as 1.2, a payload byte damaged`, edited(asMinor(bytes, 2), (b) => { b[chunks[0].offset] ^= 1; }, FILE_CRC_ONLY), /chunk_crc/);
  }
});

test('hostile payloads (flipped bytes, CRCs re-sealed) throw or decode to in-grid points, never hang', () => {
  let seed = 12345;
  const rand = (n) => { seed = (Math.imul(seed, 1103515245) + 12345) >>> 0; return seed % n; };
  let threw = 0, decoded = 0;
  const files = ['chunks3-radial-b12-ctx0.ptz', 'chunks2-axial-b12-ctx1.ptz', 'dups-radial-b8.ptz', 'sheet-radial-b12.ptz'].map((f) => path.join(CORPUS, f));
  for (const file of [...files, chunked]) {
    const name = path.basename(file);
    const good = read(file);
    const { tableEnd } = layout(good);
    for (let i = 0; i < 50; i++) {
      const at = tableEnd + rand(good.length - 4 - tableEnd);
      const bad = edited(good, (b) => { b[at] ^= 1 + rand(255); });
      try {
        const { header, grid } = decode(bad);
        const max = 2 ** header.bits - 1;
        assert.equal(grid.length, header.points * 3);
        assert.ok(grid.every((q) => q <= max), `${name}: byte ${at}: point outside the grid`);
        decoded++;
      } catch (e) {
        assert.ok(e instanceof PtzError && e.code === 'invalid', `${name}: byte ${at}: unexpected error ${e.stack}`);
        threw++;
      }
    }
  }
  console.log(`# spec decoder: hostile payloads: ${threw} rejected, ${decoded} decoded to valid grids`);
});
