#!/usr/bin/env node
// The two geometry coders on the same models, in one run: each model encoded with
// `--geometry tree` and with `--geometry occupancy` (12 bits), then both files decoded
// natively and in WASM, interleaved, round after round.  Issue 22 asks the occupancy
// decoder to be at least as fast as the tree decoder on the same files.
//
//   node bench/geometry_speed.mjs [--runs N (7)] [--only a,b] [--md-out FILE (docs/benchmarks/geometry_speed.md)]
//
// Inputs: every model in ../shared/models and ../shared/lidar ($PTZ_SHARED_DIR overrides
// ../shared) that `ptz encode` reads.  Per model: bits per point of each file (8 x bytes / N),
// and points per second (N / median time) of
//   native  `ptz decode FILE --runs N`: its in-process median of N decodes (bytes -> grid);
//   WASM    web/lib/ptz_decoder decode(bytes) -> float32 positions (after 2 warm-ups; no copy out);
// with the ratio occupancy / tree (> 1: the occupancy file decodes faster).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { ROOT, WASM_BIN, WASM_JS, loadDecoder, median, ptzBin } from '../tools/ptz-node.mjs';
import { formatReport, reportFile, takeMdOut, writeReport } from './report.mjs';

const BITS = 12, WARMUP = 2;
const args = process.argv.slice(2);
const mdOut = takeMdOut(args);
let runs = 7, only = null;
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  const val = () => (a.includes('=') ? a.slice(a.indexOf('=') + 1) : args[++i]);
  if (a === '--runs' || a.startsWith('--runs=')) runs = Number(val());
  else if (a === '--only' || a.startsWith('--only=')) only = new Set(val().split(','));
  else { console.error(`geometry_speed: unknown argument ${a}`); process.exit(2); }
}
if (!Number.isInteger(runs) || runs < 1 || runs > 1000) { console.error('geometry_speed: --runs must be 1..1000'); process.exit(2); }
for (const f of [ptzBin(), WASM_JS, WASM_BIN]) {
  if (!fs.existsSync(f)) { console.error(`geometry_speed: ${path.relative(ROOT, f)} missing (build it first)`); process.exit(1); }
}
const SHARED = process.env.PTZ_SHARED_DIR ? path.resolve(process.env.PTZ_SHARED_DIR) : path.resolve(ROOT, '..', 'shared');
const EXT = /\.(ply|pcd|xyz|pts|obj|off|las)$/i;
const inputs = [];
for (const dir of ['models', 'lidar'].map((d) => path.join(SHARED, d))) {
  if (!fs.existsSync(dir)) continue;
  for (const f of fs.readdirSync(dir).sort()) {
    const name = f.replace(EXT, '');
    if (EXT.test(f) && (!only || only.has(name))) inputs.push({ name, src: path.join(dir, f) });
  }
}
if (!inputs.length) { console.error(`geometry_speed: no models in ${SHARED}`); process.exit(1); }

const ptz = (argv) => {
  const r = spawnSync(ptzBin(), argv, { encoding: 'utf8', maxBuffer: 64 << 20 });
  if (r.status !== 0) throw new Error(`ptz ${argv.join(' ')}: ${r.stderr.trim()}`);
  return r;
};
const nativeMs = (file, tmp) => {
  const m = /: (\d+) points? in ([\d.]+) ms/.exec(ptz(['decode', file, '-f', '-o', path.join(tmp, 'out.ply'), '--runs', String(runs)]).stderr);
  if (!m) throw new Error(`ptz decode ${file}: no timing`);
  return Number(m[2]);
};
const wasm = await loadDecoder();
const wasmMs = (bytes) => {
  const t0 = performance.now();
  const r = wasm.decode(bytes);
  const ms = performance.now() - t0;
  const error = r.error;
  wasm.release();
  if (error !== undefined) throw new Error(`WASM: ${error}`);
  return ms;
};

const rows = [];
const started = new Date();
for (const { name, src } of inputs) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), `ptz-geometry-${name}-`));
  try {
    const row = { name };
    const files = {};
    for (const g of ['tree', 'occupancy']) {
      files[g] = path.join(tmp, `${g}.ptz`);
      const j = JSON.parse(ptz(['encode', src, '-o', files[g], '-b', String(BITS), '--geometry', g, '-f', '-j', '1', '--json']).stdout)[0];
      row.N = j.points;
      row[g] = { bpp: 8 * j.bytes / j.points, native: [], wasm: [] };
    }
    const auto = JSON.parse(ptz(['encode', src, '-o', path.join(tmp, 'auto.ptz'), '-b', String(BITS), '-f', '-j', '1', '--json']).stdout)[0];
    row.chosen = [...new Set(auto.chunk_coders)].join('+');
    const bytes = Object.fromEntries(Object.entries(files).map(([g, f]) => [g, new Uint8Array(fs.readFileSync(f))]));
    for (const g of ['tree', 'occupancy']) for (let i = 0; i < WARMUP; i++) wasmMs(bytes[g]);
    for (let i = 0; i < runs; i++)
      for (const g of ['tree', 'occupancy']) {
        row[g].native.push(nativeMs(files[g], tmp));
        row[g].wasm.push(wasmMs(bytes[g]));
      }
    for (const g of ['tree', 'occupancy'])
      for (const k of ['native', 'wasm']) row[g][`${k}Mpps`] = row.N / median(row[g][k]) / 1000;
    rows.push(row);
    console.error(`geometry_speed: ${name} done`);
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

const f = (x, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : '–');
const lines = [
  `Decode speed of each model's two files, in M points/s (median of ${runs} interleaved rounds); the ratio is ` +
    'occupancy / tree (> 1: the occupancy file decodes faster). Speed figures are noisy (shared machine): compare ' +
    'only ratios within the run.',
  '',
  '| model | N | chosen | tree bpp | occupancy bpp | native tree | native occupancy | native ratio | WASM tree | WASM occupancy | WASM ratio |',
  '|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|',
];
for (const r of rows) {
  const t = r.tree, o = r.occupancy;
  lines.push(`| ${r.name} | ${r.N} | ${r.chosen} | ${f(t.bpp, 3)} | ${f(o.bpp, 3)} | ${f(t.nativeMpps)} | ${f(o.nativeMpps)} | ` +
    `${f(o.nativeMpps / t.nativeMpps)} | ${f(t.wasmMpps)} | ${f(o.wasmMpps)} | ${f(o.wasmMpps / t.wasmMpps)} |`);
}
lines.push('');
lines.push('chosen = the geometry coder `ptz encode` (auto) kept. native = `ptz decode --runs N` (in-process median, ' +
  'bytes -> grid); WASM = web/lib/ptz_decoder decode(bytes) to float32 positions in Node, after ' +
  `${WARMUP} warm-ups.`);
const report = formatReport(`Geometry coders: tree against occupancy, ${BITS} bits per coordinate`, lines.join('\n'), { started });
console.log(report);
writeReport(reportFile(mdOut, 'geometry_speed', only !== null), report);
