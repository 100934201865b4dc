// Shared helpers for the Node side (tests, bench, models/build.sh): the WASM decoder
// loaded in Node, and the native CLI.  Lives in tools/ because every file in tests/web/
// counts as a test file.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
export const MODELS_OUT = path.join(ROOT, 'models', 'out');
export const WASM_JS = path.join(ROOT, 'web', 'lib', 'ptz_decoder.js');
export const WASM_BIN = path.join(ROOT, 'web', 'lib', 'ptz_decoder.wasm');

/** Instantiates web/lib/ptz_decoder.js in Node (the classic build, via require + wasmBinary). */
export async function loadDecoder({ js = WASM_JS, wasm = WASM_BIN } = {}) {
  if (!fs.existsSync(js) || !fs.existsSync(wasm)) {
    throw new Error(`${path.relative(ROOT, js)} / .wasm missing: build them with "sh wasm/build.sh"`);
  }
  const factory = createRequire(import.meta.url)(js);
  return factory({ wasmBinary: fs.readFileSync(wasm), print: () => {}, printErr: () => {} });
}

/** Path of the native CLI: $PTZ, else build/ptz. */
export function ptzBin() {
  return process.env.PTZ ? path.resolve(process.env.PTZ) : path.join(ROOT, 'build', 'ptz');
}

export function hasNative() {
  try { fs.accessSync(ptzBin(), fs.constants.X_OK); return true; } catch { return false; }
}

function run(args) {
  return execFileSync(ptzBin(), args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 64 << 20 });
}

/** Finds a point count in whatever shape `ptz info --json` prints (object, array, nested). */
export function findPoints(json) {
  if (Array.isArray(json)) return json.length ? findPoints(json[0]) : undefined;
  if (json && typeof json === 'object') {
    for (const key of ['points', 'point_count', 'count']) if (typeof json[key] === 'number') return json[key];
    for (const v of Object.values(json)) {
      const n = v && typeof v === 'object' ? findPoints(v) : undefined;
      if (n !== undefined) return n;
    }
  }
  return undefined;
}

/** `ptz info --json FILE`, parsed. */
export function nativeInfo(file) {
  const text = run(['info', '--json', file]).trim();
  try {
    return JSON.parse(text);
  } catch {
    // One JSON object per line is also fine.
    return JSON.parse(text.split('\n').filter(Boolean)[0]);
  }
}

/** Native decode to the raw grid (uint32 x,y,z little-endian, decode order). Returns a Uint32Array. */
export function nativeRawGrid(file) {
  const tmp = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-grid-')), 'grid.bin');
  try {
    run(['decode', file, '--raw-grid', tmp]);
    const buf = fs.readFileSync(tmp);
    return new Uint32Array(buf.buffer, buf.byteOffset, buf.byteLength / 4);
  } finally {
    fs.rmSync(path.dirname(tmp), { recursive: true, force: true });
  }
}

/** models/out/index.json, checked: throws (never returns empty) when the models were not built. */
export function readIndex() {
  const file = path.join(MODELS_OUT, 'index.json');
  if (!fs.existsSync(file)) throw new Error('models/out/index.json missing: run "sh models/build.sh" first');
  const index = JSON.parse(fs.readFileSync(file, 'utf8'));
  if (!index.models?.length) throw new Error('models/out/index.json lists no models: run "sh models/build.sh"');
  return index;
}

/** Every models/out/*.ptz; throws when there are none. */
export function ptzFiles() {
  const files = fs.existsSync(MODELS_OUT)
    ? fs.readdirSync(MODELS_OUT).filter((f) => f.endsWith('.ptz')).sort().map((f) => path.join(MODELS_OUT, f))
    : [];
  if (!files.length) throw new Error('models/out has no .ptz files: run "sh models/build.sh" first');
  return files;
}

export function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

/** One decode as the viewer's worker does it: decode(), copy the positions out, release(). Returns the count. */
export function decodePtzFloats(ptz, bytes) {
  const r = ptz.decode(bytes);
  if (r.error !== undefined) throw new Error(r.error);
  r.positions.slice();
  ptz.release();
  return r.count;
}

/** The npm draco3d decoder module (throws when draco3d is not installed). */
export async function loadDraco() {
  return createRequire(import.meta.url)('draco3d').createDecoderModule({});
}

/** The same for draco3d: a point cloud to float32 positions, copied out of wasm memory. Returns the count. */
export function decodeDracoFloats(draco, bytes) {
  const decoder = new draco.Decoder();
  const pc = new draco.PointCloud();
  try {
    const status = decoder.DecodeArrayToPointCloud(bytes, bytes.byteLength, pc);
    if (!status.ok()) throw new Error(status.error_msg());
    const attribute = decoder.GetAttribute(pc, decoder.GetAttributeId(pc, draco.POSITION));
    const n = pc.num_points(), byteLength = n * 12;
    const ptr = draco._malloc(byteLength);
    decoder.GetAttributeDataArrayForAllPoints(pc, attribute, draco.DT_FLOAT32, byteLength, ptr);
    new Float32Array(draco.HEAPF32.buffer, ptr, n * 3).slice();
    draco._free(ptr);
    return n;
  } finally {
    draco.destroy(pc);
    draco.destroy(decoder);
  }
}
