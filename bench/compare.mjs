#!/usr/bin/env node
// ptz against Draco, G-PCC (quoted), gzip and brotli at 12 bits per coordinate, for every model
// in ../shared/models, ../shared/lidar and models/src (one input per name, ../shared first, as in
// models/build.sh).  One command; prints markdown tables and writes JSON.
//
//   node bench/compare.mjs [--runs N (5)] [--json-out FILE (test-artifacts/compare.json)] [--only a,b]
//                          [--md-out FILE (docs/benchmarks/compare.md; - for none; none by default with --only)]
//
// Per model (everything runs one process at a time, nothing in parallel):
//   ptz       `build/ptz encode SRC -b 12 --coder axial|radial --geometry tree`, and `--coder auto` (the
//             geometry coder chosen too), under /usr/bin/time -v.
//             N = the "points" it reports (the valid input points: NaN/inf dropped, duplicates
//             kept); every bpp below is 8*bytes/N with this same N.
//   Draco     input = the auto .ptz decoded to PLY and made float32 (tools/ply-float.mjs), i.e.
//             the same quantised points; `draco_encoder -point_cloud -qp 12 -cl 0` (sequential)
//             and `-cl 7` (kd-tree).
//   G-PCC     ../shared/anchors/gpcc.tsv best_bpp, quoted (not run here).
//   paper     ../shared/paper-table.tsv min(axial, radial), quoted; its N can differ (bunny).
//   gzip/brotli  `gzip -9`, `brotli -q 11` of the 12-bit grid coordinates as 3 x uint16 LE per
//             point, from `ptz decode --raw-grid` (so in ptz's decode order).
//   decode    N rounds, ptz and Draco interleaved within each round; figure = median over rounds:
//             ptz native   `ptz decode --runs N` (its in-process median of N decodes, bytes -> grid)
//             ptz 1-run    `ptz decode --runs 1`: one decode in a fresh process, like draco_decoder
//             Draco native the "(T ms to decode)" draco_decoder prints (1 ms resolution)
//             ptz WASM     web/lib/ptz_decoder: decode(bytes) -> float32 positions in wasm memory
//             draco3d WASM npm draco3d: DecodeArrayToPointCloud (float positions in wasm memory)
//             (both WASM after 2 warm-up decodes; no copy out; decoder objects made/freed untimed)
//   encode    speed = N / wall time of the encoder process and peak memory = "Maximum resident set
//             size" (/usr/bin/time -v) / N, for ptz --coder auto and both Draco levels, all three
//             reading the same float32 PLY (so parsing costs are alike).  Includes process start-up.
//             N rounds, the three encoders interleaved within each round; figure = median over rounds.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { ROOT, WASM_BIN, WASM_JS, loadDecoder, median, ptzBin } from '../tools/ptz-node.mjs';
import { formatReport, reportFile, takeMdOut, writeReport } from './report.mjs';

const BITS = 12;
const WARMUP = 2;
const args = process.argv.slice(2);
const mdOut = takeMdOut(args);
let runs = 5, jsonOut = path.join(ROOT, 'test-artifacts', 'compare.json'), only = null;
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  const val = () => (a.includes('=') ? a.slice(a.indexOf('=') + 1) : args[++i]);
  if (a === '--runs' || a.startsWith('--runs=')) runs = Number(val());
  else if (a === '--json-out' || a.startsWith('--json-out=')) jsonOut = path.resolve(val());
  else if (a === '--only' || a.startsWith('--only=')) only = new Set(val().split(','));
  else if (a === '-h' || a === '--help') {
    console.log('usage: node bench/compare.mjs [--runs N (5)] [--json-out FILE (test-artifacts/compare.json)] [--only NAME,NAME] ' +
      '[--md-out FILE (docs/benchmarks/compare.md; - for none)]');
    process.exit(0);
  } else { console.error(`compare: unknown argument ${a}`); process.exit(2); }
}
if (!Number.isInteger(runs) || runs < 1 || runs > 1000) { console.error('compare: --runs must be an integer in 1..1000'); process.exit(2); }

const rel = (p) => path.relative(ROOT, p);
const log = (s) => process.stderr.write(`compare: ${s}\n`);
// The reference data: $PTZ_SHARED_DIR, as for the native tests, else ../shared beside the
// repository (a git worktree elsewhere can point at it).
const SHARED = process.env.PTZ_SHARED_DIR ? path.resolve(process.env.PTZ_SHARED_DIR) : path.resolve(ROOT, '..', 'shared');
const SHARED_SHOWN = path.relative(ROOT, SHARED);
const TIME = '/usr/bin/time';

// ---- preconditions -------------------------------------------------------------------------
const which = (cmd) => spawnSync('sh', ['-c', `command -v ${cmd}`], { encoding: 'utf8' }).stdout.trim();
const missing = [];
if (!fs.existsSync(ptzBin())) missing.push(`${rel(ptzBin())} (cmake -S . -B build && cmake --build build -j2)`);
if (!fs.existsSync(WASM_JS) || !fs.existsSync(WASM_BIN)) missing.push(`${rel(WASM_JS)} / .wasm (sh wasm/build.sh)`);
for (const c of ['draco_encoder', 'draco_decoder', 'gzip', 'brotli']) if (!which(c)) missing.push(c);
if (missing.length) { console.error(`compare: missing ${missing.join(', ')}`); process.exit(1); }
const notes = [];

// Other people rebuild build/ptz while this runs: use a private copy, taken when the file is
// stable, for the whole run.
const SNAP_DIR = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-compare-bin-'));
process.on('exit', () => fs.rmSync(SNAP_DIR, { recursive: true, force: true }));
const PTZ = path.join(SNAP_DIR, 'ptz');
const ptzSource = { path: rel(ptzBin()) };
for (let attempt = 0; ; attempt++) {
  try {
    const before = fs.statSync(ptzBin());
    fs.copyFileSync(ptzBin(), PTZ);
    fs.chmodSync(PTZ, 0o755);
    const ok = spawnSync(PTZ, ['--version']).status === 0;
    const after = fs.statSync(ptzBin());
    if (ok && before.mtimeMs === after.mtimeMs && before.size === after.size && Date.now() - after.mtimeMs > 2000) {
      ptzSource.mtime = new Date(after.mtimeMs).toISOString();
      break;
    }
  } catch { /* being rewritten */ }
  if (attempt >= 60) { console.error(`compare: ${rel(ptzBin())} keeps changing; try again later`); process.exit(1); }
  spawnSync('sleep', ['1']);
}
const haveTime = fs.existsSync(TIME);
if (!haveTime) notes.push(`${TIME} missing (Debian package "time"): peak memory is VmHWM polled from /proc/PID/status every ~1 ms, a lower bound`);
{
  const bin = Date.parse(ptzSource.mtime);
  if (fs.statSync(WASM_BIN).mtimeMs < bin) notes.push(`${rel(WASM_BIN)} is older than ${rel(ptzBin())}`);
}

// ---- inputs --------------------------------------------------------------------------------
const EXT = /\.(ply|pcd|xyz|pts|obj|off|las)$/i;
const inputs = [];
{
  const seen = new Set();
  for (const dir of [path.join(SHARED, 'models'), path.join(SHARED, 'lidar'), path.join(ROOT, 'models', 'src')]) {
    if (!fs.existsSync(dir)) { notes.push(`${dir} missing`); continue; }
    for (const f of fs.readdirSync(dir).sort()) {
      if (!EXT.test(f)) continue;
      const name = f.replace(EXT, '');
      if (seen.has(name)) continue;
      seen.add(name);
      if (only && !only.has(name)) continue;
      inputs.push({ name, src: path.join(dir, f), set: dir.endsWith(path.join('models', 'src')) ? 'demo' : 'shared' });
    }
  }
}
if (!inputs.length) { console.error('compare: no input models (../shared/models, models/src: run "sh models/build.sh")'); process.exit(1); }

function readTsv(file) {
  if (!fs.existsSync(file)) { notes.push(`${file} missing`); return new Map(); }
  const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim() && !l.startsWith('#'));
  const head = lines.shift().split('\t');
  return new Map(lines.map((l) => {
    const c = l.split('\t');
    return [c[0], Object.fromEntries(head.map((h, i) => [h, c[i] === undefined || c[i] === '' ? null : (isNaN(+c[i]) ? c[i] : +c[i])]))];
  }));
}
const paper = readTsv(path.join(SHARED, 'paper-table.tsv'));
const gpcc = readTsv(path.join(SHARED, 'anchors', 'gpcc.tsv'));
// The anchors' names for inputs that the reference data names otherwise.
const ANCHOR_NAMES = { 'autzen-trim': 'autzen' };
// The newer scans' G-PCC figures are the geometry rows of the colour anchors (TMC13, lossless geometry).
{
  const file = path.join(SHARED, 'anchors', 'colour.tsv');
  if (fs.existsSync(file)) {
    const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim() && !l.startsWith('#'));
    const head = lines.shift().split('\t');
    for (const l of lines) {
      const r = Object.fromEntries(head.map((h, i) => [h, l.split('\t')[i]]));
      if (!gpcc.has(r.model) && /G-PCC/.test(r.codec) && r.setting === 'geom') gpcc.set(r.model, { N: +r.N, best_bpp: +r.geometry_bpp });
    }
  }
}

// ---- process helpers -----------------------------------------------------------------------
function run(cmd, argv, { allowFail = false } = {}) {
  const r = spawnSync(cmd, argv, { maxBuffer: 512 << 20 });
  if (r.error) throw r.error;
  if (r.status !== 0 && !allowFail) {
    throw new Error(`${cmd} ${argv.join(' ')} exited ${r.status}: ${r.stderr.toString().trim()}`);
  }
  return { status: r.status, stdout: r.stdout, stderr: r.stderr.toString() };
}

/** Runs a process, measuring wall time (hrtime around it) and peak RSS in bytes. */
async function measured(cmd, argv, tmp) {
  if (haveTime) {
    const tf = path.join(tmp, 'time.txt');
    const t0 = process.hrtime.bigint();
    const r = spawnSync(TIME, ['-v', '-o', tf, cmd, ...argv], { maxBuffer: 512 << 20 });
    const wallS = Number(process.hrtime.bigint() - t0) / 1e9;
    if (r.error) throw r.error;
    if (r.status !== 0) throw new Error(`${cmd} ${argv.join(' ')} exited ${r.status}: ${r.stderr.toString().trim()}`);
    const m = /Maximum resident set size \(kbytes\): (\d+)/.exec(fs.readFileSync(tf, 'utf8'));
    return { stdout: r.stdout.toString(), stderr: r.stderr.toString(), wallS, maxRss: m ? Number(m[1]) * 1024 : null };
  }
  return new Promise((resolve, reject) => {
    const t0 = process.hrtime.bigint();
    const child = spawn(cmd, argv, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '', hwm = 0;
    child.stdout.on('data', (d) => { out += d; });
    child.stderr.on('data', (d) => { err += d; });
    const poll = () => {
      try {
        const m = /VmHWM:\s+(\d+) kB/.exec(fs.readFileSync(`/proc/${child.pid}/status`, 'utf8'));
        if (m) hwm = Math.max(hwm, Number(m[1]) * 1024);
      } catch { /* exited */ }
    };
    const timer = setInterval(poll, 1);
    child.on('error', reject);
    child.on('exit', (code) => {
      const wallS = Number(process.hrtime.bigint() - t0) / 1e9;
      clearInterval(timer);
      if (code !== 0) reject(new Error(`${cmd} ${argv.join(' ')} exited ${code}: ${err.trim()}`));
      else resolve({ stdout: out, stderr: err, wallS, maxRss: hwm || null });
    });
  });
}

// The axial and radial columns are the spanning tree's (--geometry tree); auto chooses the geometry coder too.
function ptzEncode(src, out, coder, tmp) {
  const geometry = coder === 'auto' ? [] : ['--geometry', 'tree'];
  return measured(PTZ, ['encode', src, '-o', out, '-b', String(BITS), '--coder', coder, ...geometry, '-j', '1', '-f', '--json'], tmp)
    .then((r) => {
      const j = JSON.parse(r.stdout)[0];
      if (!j.ok) throw new Error(`ptz encode ${src}: ${j.error}`);
      return { bytes: j.bytes, points: j.points, uniquePoints: j.unique_points, coderUsed: j.coder, warning: j.warning,
        inProcessS: j.seconds, wallS: r.wallS, maxRss: r.maxRss };
    });
}

async function dracoEncode(ply, out, cl, tmp) {
  const r = await measured('draco_encoder', ['-point_cloud', '-i', ply, '-o', out, '-qp', String(BITS), '-cl', String(cl)], tmp);
  const m = /\((\d+) ms to encode\)/.exec(r.stdout + r.stderr);
  return { bytes: fs.statSync(out).size, ownMs: m ? Number(m[1]) : null, wallS: r.wallS, maxRss: r.maxRss };
}

function ptzNativeDecode(file, n, tmpPly) {
  const r = run(PTZ, ['decode', file, '-f', '-o', tmpPly, '--runs', String(n)]);
  const m = /: (\d+) points? in ([\d.]+) ms/.exec(r.stderr);
  if (!m) throw new Error(`ptz decode ${file}: no timing in "${r.stderr.trim()}"`);
  return { points: Number(m[1]), ms: Number(m[2]) };
}

function dracoNativeDecode(file, tmpPly) {
  const r = run('draco_decoder', ['-i', file, '-o', tmpPly]);
  const m = /\((\d+) ms to decode\)/.exec(r.stdout.toString() + r.stderr);
  if (!m) throw new Error(`draco_decoder ${file}: no timing in output`);
  return { ms: Number(m[1]) };
}

// ---- WASM decoders -------------------------------------------------------------------------
// The emscripten glues add process listeners that rethrow (printing the whole minified glue);
// drop them so that errors here read normally.
const LISTENED = ['uncaughtException', 'unhandledRejection'];
const listenersBefore = LISTENED.map((e) => process.listeners(e));
const ptzWasm = await loadDecoder();
const draco = await createRequire(import.meta.url)('draco3d').createDecoderModule({});
LISTENED.forEach((e, i) => { for (const l of process.listeners(e)) if (!listenersBefore[i].includes(l)) process.removeListener(e, l); });

function ptzWasmOnce(bytes) {
  const t0 = performance.now();
  const r = ptzWasm.decode(bytes);
  const ms = performance.now() - t0;
  const count = r.count, error = r.error;
  ptzWasm.release();
  if (error !== undefined) throw new Error(`ptz WASM: ${error}`);
  return { points: count, ms };
}

function dracoWasmOnce(bytes) {
  const decoder = new draco.Decoder();
  const pc = new draco.PointCloud();
  try {
    const t0 = performance.now();
    const status = decoder.DecodeArrayToPointCloud(bytes, bytes.byteLength, pc);
    const ms = performance.now() - t0;
    if (!status.ok()) throw new Error(`draco3d: ${status.error_msg()}`);
    if (decoder.GetAttributeId(pc, draco.POSITION) < 0) throw new Error('draco3d: no POSITION attribute');
    return { points: pc.num_points(), ms };
  } finally {
    draco.destroy(pc);
    draco.destroy(decoder);
  }
}

/** The WASM grid must equal the native one (guards against a stale web/lib build). */
function wasmGridMatches(bytes, grid32) {
  const r = ptzWasm.decodeQuantized(bytes);
  try {
    if (r.error !== undefined || r.grid.length !== grid32.length) return false;
    for (let i = 0; i < grid32.length; i++) if (r.grid[i] !== grid32[i]) return false;
    return true;
  } finally { ptzWasm.release(); }
}

// ---- machine -------------------------------------------------------------------------------
const cpuModel = (/^model name\s*:\s*(.*)$/m.exec(fs.readFileSync('/proc/cpuinfo', 'utf8')) || [])[1] ?? os.cpus()[0]?.model;
const machine = {
  nproc: Number(run('nproc', []).stdout.toString().trim()), arch: run('uname', ['-m']).stdout.toString().trim(), cpuModel,
  node: process.version, ptz: run(PTZ, ['--version']).stdout.toString().trim(), ptzBinary: ptzSource,
};
const started = new Date();
const loadBefore = os.loadavg().map((x) => +x.toFixed(2));

// Baseline RSS of each encoder binary doing nothing (context for the per-point figures).
const baseTmp = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-compare-'));
const baseline = {};
try {
  baseline.ptz = (await measured(PTZ, ['--version'], baseTmp)).maxRss;
  const emptyPly = path.join(baseTmp, 'one.ply');
  fs.writeFileSync(emptyPly, Buffer.concat([Buffer.from('ply\nformat binary_little_endian 1.0\nelement vertex 1\n' +
    'property float x\nproperty float y\nproperty float z\nend_header\n', 'latin1'), Buffer.alloc(12)]));
  baseline.draco = (await measured('draco_encoder', ['-point_cloud', '-i', emptyPly, '-o', path.join(baseTmp, 'one.drc'), '-qp', '12'], baseTmp)).maxRss;
} finally { fs.rmSync(baseTmp, { recursive: true, force: true }); }

// ---- per model -----------------------------------------------------------------------------
const rows = [];
const tStart = Date.now();
for (const { name, src, set } of inputs) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), `ptz-compare-${name}-`));
  const t = (f) => path.join(tmp, f);
  try {
    const row = { name, set, src: path.relative(path.resolve(ROOT, '..'), src) };
    // ptz, three coders, from the original file.
    row.ptz = {};
    for (const coder of ['axial', 'radial', 'auto']) row.ptz[coder] = await ptzEncode(src, t(`${coder}.ptz`), coder, tmp);
    const N = row.ptz.auto.points;
    for (const c of ['axial', 'radial']) if (row.ptz[c].points !== N) throw new Error(`${name}: ${c} encoded ${row.ptz[c].points} points, auto ${N}`);
    row.N = N;
    if (row.ptz.auto.warning) row.warning = row.ptz.auto.warning;
    const info = JSON.parse(run(PTZ, ['info', '--json', t('auto.ptz')]).stdout.toString())[0];
    row.ptz.streams = { coder: info.coder, tree_bpp: info.tree_bpp, geometry_bpp: info.geometry_bpp, duplicate_bpp: info.duplicate_bpp,
      occupancy_bpp: info.occupancy_bpp, unique_points: info.unique_points, parts: info.parts };
    const count = (c) => info.chunk_coders.filter((x) => x === c).length;
    row.ptz.geometry = count('occupancy') === 0 ? 'tree' : count('tree') === 0 ? 'occupancy'
      : `tree ${count('tree')}, occupancy ${count('occupancy')}`;

    // Raw grid -> uint16 -> gzip / brotli; decoded PLY -> float32 PLY for Draco.
    run(PTZ, ['decode', t('auto.ptz'), '--raw-grid', t('grid32.bin'), '-f', '-o', t('dec.ply'), '-q']);
    const g = fs.readFileSync(t('grid32.bin'));
    const grid32 = new Uint32Array(g.buffer, g.byteOffset, g.byteLength / 4);
    if (grid32.length !== 3 * N) throw new Error(`${name}: raw grid has ${grid32.length / 3} points, encode reported ${N}`);
    const grid16 = new Uint16Array(grid32.length);
    for (let i = 0; i < grid32.length; i++) {
      if (grid32[i] > 0xffff) throw new Error(`${name}: grid coordinate ${grid32[i]} does not fit uint16`);
      grid16[i] = grid32[i];
    }
    fs.writeFileSync(t('grid16.bin'), Buffer.from(grid16.buffer));   // little-endian on x86/arm
    row.raw = { bytes: grid16.byteLength };
    row.gzip = { bytes: run('gzip', ['-9', '-c', '-n', t('grid16.bin')]).stdout.length };
    row.brotli = { bytes: run('brotli', ['-q', '11', '-c', t('grid16.bin')]).stdout.length };
    run(process.execPath, [path.join(ROOT, 'tools', 'ply-float.mjs'), t('dec.ply'), t('f32.ply')]);

    // Draco (live) and a ptz encode of the very same float32 PLY, for speed and memory.
    // `runs` rounds, the three encoders in turn in each; the median wall time and peak memory of each.
    const encodes = { seq: [], kd: [], ptz: [] };
    for (let i = 0; i < runs; i++) {
      encodes.seq.push(await dracoEncode(t('f32.ply'), t('seq.drc'), 0, tmp));
      encodes.kd.push(await dracoEncode(t('f32.ply'), t('kd.drc'), 7, tmp));
      encodes.ptz.push(await ptzEncode(t('f32.ply'), t('f32.ptz'), 'auto', tmp));
    }
    const medianRun = (what, rs) => {
      if (rs.some((x) => x.bytes !== rs[0].bytes)) throw new Error(`${name}: ${what} wrote ${rs.map((x) => x.bytes).join(', ')} bytes in its ${rs.length} runs`);
      // Every timing and memory field is the median over the runs (null if a run lacks it).
      const med = (k) => (rs.some((x) => x[k] == null) ? null : median(rs.map((x) => x[k])));
      const out = { ...rs[0], wallS: med('wallS'), maxRss: med('maxRss'), wallRunsS: rs.map((x) => +x.wallS.toFixed(4)) };
      for (const k of ['inProcessS', 'ownMs']) if (k in out) out[k] = med(k);
      return out;
    };
    row.draco = { seq: medianRun('draco_encoder -cl 0', encodes.seq), kd: medianRun('draco_encoder -cl 7', encodes.kd) };
    row.ptzF32 = medianRun('ptz encode', encodes.ptz);
    if (row.ptzF32.points !== N) throw new Error(`${name}: ptz read ${row.ptzF32.points} points from the float32 PLY, ${N} from the source`);

    // Quoted figures.
    const p = paper.get(name);
    if (p) row.paper = { bpp: Math.min(p.axial ?? Infinity, p.radial ?? Infinity), axial: p.axial, radial: p.radial, N: p.points };
    const q = gpcc.get(name) ?? gpcc.get(ANCHOR_NAMES[name]);
    if (q) row.gpcc = { bpp: q.best_bpp, N: q.N, octree_bpp: q.octree_bpp, octree_variant: q.octree_variant,
      predictive_bpp: q.predictive_bpp, predictive_variant: q.predictive_variant };

    // Decode speed, interleaved.
    const ptzBytes = new Uint8Array(fs.readFileSync(t('auto.ptz')));
    const kdBytes = new Int8Array(fs.readFileSync(t('kd.drc'))), seqBytes = new Int8Array(fs.readFileSync(t('seq.drc')));
    row.wasmGridMatchesNative = wasmGridMatches(ptzBytes, grid32);
    const times = { ptzNative: [], ptzNative1: [], dracoKd: [], dracoSeq: [], ptzWasm: [], draco3dKd: [], draco3dSeq: [] };
    for (let i = 0; i < WARMUP; i++) { ptzWasmOnce(ptzBytes); dracoWasmOnce(kdBytes); dracoWasmOnce(seqBytes); }
    for (let i = 0; i < runs; i++) {
      const a = ptzNativeDecode(t('auto.ptz'), runs, t('out.ply'));
      times.ptzNative.push(a.ms);
      times.dracoKd.push(dracoNativeDecode(t('kd.drc'), t('out.ply')).ms);
      times.dracoSeq.push(dracoNativeDecode(t('seq.drc'), t('out.ply')).ms);
      const b = ptzNativeDecode(t('auto.ptz'), 1, t('out.ply'));
      times.ptzNative1.push(b.ms);
      const w = ptzWasmOnce(ptzBytes);
      times.ptzWasm.push(w.ms);
      const dk = dracoWasmOnce(kdBytes), ds = dracoWasmOnce(seqBytes);
      times.draco3dKd.push(dk.ms); times.draco3dSeq.push(ds.ms);
      for (const [what, n] of [['ptz native', a.points], ['ptz native 1-run', b.points], ['ptz WASM', w.points], ['draco3d kd', dk.points], ['draco3d seq', ds.points]]) {
        if (n !== N) throw new Error(`${name}: ${what} decoded ${n} points, expected ${N}`);
      }
    }
    row.decode = {};
    for (const [k, ts] of Object.entries(times)) {
      const ms = median(ts);
      row.decode[k] = { medianMs: +ms.toFixed(4), times: ts.map((x) => +x.toFixed(4)), mpps: ms > 0 ? +(N / ms / 1000).toFixed(4) : null };
    }
    rows.push(row);
    log(`${name}: N ${N}, ptz ${(8 * row.ptz.auto.bytes / N).toFixed(2)} bpp, Draco kd ${(8 * row.draco.kd.bytes / N).toFixed(2)} bpp ` +
      `(${((Date.now() - tStart) / 1000).toFixed(0)} s so far)`);
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}
const loadAfter = os.loadavg().map((x) => +x.toFixed(2));
const seconds = (Date.now() - tStart) / 1000;

// ---- derived figures -----------------------------------------------------------------------
const bpp = (bytes, N) => +(8 * bytes / N).toFixed(3);
const ratio = (a, b) => (a && b ? +(a / b).toFixed(3) : null);
for (const r of rows) {
  r.bpp = {
    ptzAxial: bpp(r.ptz.axial.bytes, r.N), ptzRadial: bpp(r.ptz.radial.bytes, r.N), ptzAuto: bpp(r.ptz.auto.bytes, r.N),
    paper: r.paper?.bpp ?? null, dracoSeq: bpp(r.draco.seq.bytes, r.N), dracoKd: bpp(r.draco.kd.bytes, r.N),
    gpccQuoted: r.gpcc?.bpp ?? null, gzip: bpp(r.gzip.bytes, r.N), brotli: bpp(r.brotli.bytes, r.N),
  };
  const d = r.decode;
  r.decodeRatio = {
    nativeVsDracoKd: ratio(d.ptzNative.mpps, d.dracoKd.mpps), nativeVsDracoSeq: ratio(d.ptzNative.mpps, d.dracoSeq.mpps),
    native1VsDracoKd: ratio(d.ptzNative1.mpps, d.dracoKd.mpps), native1VsDracoSeq: ratio(d.ptzNative1.mpps, d.dracoSeq.mpps),
    wasmVsDracoKd: ratio(d.ptzWasm.mpps, d.draco3dKd.mpps), wasmVsDracoSeq: ratio(d.ptzWasm.mpps, d.draco3dSeq.mpps),
  };
  const enc = (e) => ({ pointsPerS: Math.round(r.N / e.wallS), maxRssBytes: e.maxRss, bytesPerPoint: e.maxRss ? +(e.maxRss / r.N).toFixed(1) : null });
  r.encode = { ptzAuto: enc(r.ptzF32), dracoKd: enc(r.draco.kd), dracoSeq: enc(r.draco.seq), ptzAutoFromSource: enc(r.ptz.auto) };
  const s = r.ptz.streams;
  const streams = { tree: s.tree_bpp, geometry: s.geometry_bpp, occupancy: s.occupancy_bpp, duplicate: s.duplicate_bpp };
  r.ptz.dominantStream = Object.entries(streams).sort((a, b) => b[1] - a[1])[0][0];
  const rivals = [['Draco seq', r.bpp.dracoSeq], ['Draco kd', r.bpp.dracoKd], ['G-PCC (quoted)', r.bpp.gpccQuoted]].filter(([, v]) => v !== null);
  const best = rivals.sort((a, b) => a[1] - b[1])[0];
  r.ptzSmallest = r.bpp.ptzAuto <= best[1];
  r.bestRival = { name: best[0], bpp: best[1], gap: +(r.bpp.ptzAuto - best[1]).toFixed(3) };
}
const totPoints = rows.reduce((s, r) => s + r.N, 0);
const totals = {};
for (const k of Object.keys(rows[0].decode)) {
  const ms = rows.reduce((s, r) => s + r.decode[k].medianMs, 0);
  totals[k] = { medianMs: +ms.toFixed(3), mpps: ms > 0 ? +(totPoints / ms / 1000).toFixed(4) : null };
}
for (const [k, key] of [['ptzAuto', 'ptzF32'], ['dracoKd', 'kd'], ['dracoSeq', 'seq']]) {
  const wall = rows.reduce((s, r) => s + (key === 'ptzF32' ? r.ptzF32 : r.draco[key]).wallS, 0);
  totals[`encode_${k}`] = { wallS: +wall.toFixed(3), pointsPerS: Math.round(totPoints / wall) };
}

// ---- output --------------------------------------------------------------------------------
const f = (x, d = 2) => (x === null || x === undefined || !Number.isFinite(x) ? '–' : x.toFixed(d));
// Speeds whose median timer reading is under 10 ticks (ptz native 0.1 ms, Draco native 1 ms) are marked "~";
// Draco native readings of 0 ms are shown as "> N/1 ms".
const spd = (dec, tick) => {
  if (tick && dec.medianMs === 0) return `>${(dec.N / 1000).toFixed(1)}`;
  return (tick && dec.medianMs < 10 * tick ? '~' : '') + f(dec.mpps);
};
const rate = (x) => (x >= 1e6 ? `${(x / 1e6).toFixed(2)}M` : `${(x / 1e3).toFixed(0)}k`);
const bold = (x, best) => (x !== null && x <= best ? `**${f(x)}**` : f(x));
const mark = (r, q, key) => (q && q.N !== r.N ? `${f(q.bpp)}†` : f(r.bpp[key]));

const T = totals;
const lines = [];
lines.push(`${machine.ptz} (${ptzSource.path} of ${ptzSource.mtime}); ` +
  `load average (1/5/15 min) before ${loadBefore.join(' ')}, after ${loadAfter.join(' ')}; ` +
  `${seconds.toFixed(0)} s.`);
lines.push(`Speed figures are noisy (shared machine, one run of this script): compare only ratios within the run. ` +
  `Decode and encode = median of ${runs} interleaved rounds.`);
lines.push('');
// The one table the README quotes: sizes against every anchor, and speed as ratios to
// Draco measured in this run (> 1: ptz faster).
lines.push(`## Summary (bits per point; speed as ptz / Draco kd in this run, > 1 = ptz faster)`);
lines.push('');
lines.push('| model | points | ptz | geometry coder | paper | Draco | G-PCC | decode native | decode WASM | encode |');
lines.push('|---|---:|---:|---|---:|---:|---:|---:|---:|---:|');
for (const r of rows) {
  const b = r.bpp, draco = Math.min(b.dracoSeq, b.dracoKd), best = Math.min(b.ptzAuto, draco, b.gpccQuoted ?? Infinity);
  const gpccCell = r.gpcc ? (r.gpcc.N !== r.N ? `${f(r.gpcc.bpp)}†` : bold(b.gpccQuoted, best)) : '–';
  lines.push(`| ${r.name}${r.set === 'demo' ? ' (demo)' : ''} | ${r.N} | ${bold(b.ptzAuto, best)} | ${r.ptz.geometry} | ${mark(r, r.paper, 'paper')} | ` +
    `${bold(draco, best)} | ${gpccCell} | ${f(r.decodeRatio.nativeVsDracoKd)} | ${f(r.decodeRatio.wasmVsDracoKd)} | ` +
    `${f(ratio(r.encode.ptzAuto.pointsPerS, r.encode.dracoKd.pointsPerS))} |`);
}
lines.push(`| **all** | ${totPoints} | | | | | | ${f(ratio(T.ptzNative.mpps, T.dracoKd.mpps))} | ${f(ratio(T.ptzWasm.mpps, T.draco3dKd.mpps))} | ` +
  `${f(ratio(T.encode_ptzAuto.pointsPerS, T.encode_dracoKd.pointsPerS))} |`);
lines.push('');
lines.push('ptz = `ptz encode -b 12` (auto coder); geometry coder = the one each chunk kept (the spanning tree, or the ' +
  'occupancy octree of FORMAT.md section 6); paper = min(axial, radial) of its Tables 1-2, quoted; Draco = the smaller of ' +
  '`draco_encoder -qp 12 -cl 0` and `-cl 7` on the same quantised points; G-PCC = TMC13 v23 best, quoted; bold = smallest; ' +
  '† = quoted for another point count. Speeds: decode native = `ptz decode` against `draco_decoder` (kd, -cl 7); decode WASM = ' +
  `ptz's module against draco3d in Node; encode = whole processes, ptz auto against draco_encoder -cl 7; each the median of ${runs} ` +
  'interleaved rounds; all = all points / summed medians. Details in the tables below.');
lines.push('');
lines.push(`## Bits per point (8 x bytes / N, the same N for every column; bold = smallest of ptz auto / Draco / G-PCC)`);
lines.push('');
lines.push('| model | N | ptz tree axial | ptz tree radial | ptz auto | paper best (quoted) | Draco seq -cl 0 | Draco kd -cl 7 | G-PCC best (quoted) | gzip -9 | brotli -q 11 |');
lines.push('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
for (const r of rows) {
  const b = r.bpp, best = Math.min(b.ptzAuto, b.dracoSeq, b.dracoKd, b.gpccQuoted ?? Infinity);
  lines.push(`| ${r.name}${r.set === 'demo' ? ' (demo)' : ''} | ${r.N} | ${f(b.ptzAxial)} | ${f(b.ptzRadial)} | ${bold(b.ptzAuto, best)} | ` +
    `${mark(r, r.paper, 'paper')} | ${bold(b.dracoSeq, best)} | ${bold(b.dracoKd, best)} | ` +
    `${r.gpcc ? (r.gpcc.N !== r.N ? `${f(r.gpcc.bpp)}†` : bold(b.gpccQuoted, best)) : '–'} | ${f(b.gzip)} | ${f(b.brotli)} |`);
}
lines.push('');
lines.push(`Quoted = not run here: paper = min(axial, radial) of ${SHARED_SHOWN}/paper-table.tsv; G-PCC = best_bpp of ` +
  `${SHARED_SHOWN}/anchors/gpcc.tsv (TMC13 v23, lossless geometry; for the models it lacks, the G-PCC geom rows of ` +
  `anchors/colour.tsv). ptz tree axial / radial = the spanning tree with each correction coder (--geometry tree). † = quoted for a different N (so a different point set): ` +
  rows.filter((r) => (r.paper && r.paper.N !== r.N) || (r.gpcc && r.gpcc.N !== r.N))
    .map((r) => `${r.name} here ${r.N}${r.paper && r.paper.N !== r.N ? `, paper ${r.paper.N}` : ''}${r.gpcc && r.gpcc.N !== r.N ? `, G-PCC ${r.gpcc.N}` : ''}`)
    .join('; ') + (rows.some((r) => (r.paper && r.paper.N !== r.N) || (r.gpcc && r.gpcc.N !== r.N)) ? '.' : 'none.'));
lines.push('Draco encodes the points ptz decodes (float32 PLY), so all live coders see the same quantised points; ' +
  'gzip/brotli compress those as 3 x uint16 LE per point in ptz decode order.');
lines.push('');
lines.push(`## Decode speed, M points/s (median of ${runs} rounds; ptz and Draco interleaved in each round)`);
lines.push('');
lines.push('| model | N | ptz native | ptz native 1-run | Draco kd native | Draco seq native | ptz/Draco kd | ptz/Draco seq | ' +
  'ptz WASM | draco3d kd WASM | draco3d seq WASM | ptz/draco3d kd | ptz/draco3d seq |');
lines.push('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
const withN = (r, k) => ({ ...r.decode[k], N: r.N });
for (const r of rows) {
  const q = r.decodeRatio;
  lines.push(`| ${r.name} | ${r.N} | ${spd(withN(r, 'ptzNative'), 0.1)} | ${spd(withN(r, 'ptzNative1'), 0.1)} | ` +
    `${spd(withN(r, 'dracoKd'), 1)} | ${spd(withN(r, 'dracoSeq'), 1)} | ${f(q.nativeVsDracoKd)} | ${f(q.nativeVsDracoSeq)} | ` +
    `${f(r.decode.ptzWasm.mpps)} | ${f(r.decode.draco3dKd.mpps)} | ${f(r.decode.draco3dSeq.mpps)} | ${f(q.wasmVsDracoKd)} | ${f(q.wasmVsDracoSeq)} |`);
}
lines.push(`| **total** | ${totPoints} | ${f(T.ptzNative.mpps)} | ${f(T.ptzNative1.mpps)} | ${f(T.dracoKd.mpps)} | ${f(T.dracoSeq.mpps)} | ` +
  `${f(ratio(T.ptzNative.mpps, T.dracoKd.mpps))} | ${f(ratio(T.ptzNative.mpps, T.dracoSeq.mpps))} | ${f(T.ptzWasm.mpps)} | ` +
  `${f(T.draco3dKd.mpps)} | ${f(T.draco3dSeq.mpps)} | ${f(ratio(T.ptzWasm.mpps, T.draco3dKd.mpps))} | ${f(ratio(T.ptzWasm.mpps, T.draco3dSeq.mpps))} |`);
lines.push('');
lines.push(`ptz native = \`ptz decode --runs ${runs}\` (in-process median; bytes -> grid, no dequantise); ptz native 1-run = ` +
  '`ptz decode --runs 1`, one decode per fresh process like draco_decoder (its own reported time: bytes -> float positions). ' +
  `Fresh-process vs fresh-process, all models: ptz/Draco kd ${f(ratio(T.ptzNative1.mpps, T.dracoKd.mpps))}, ` +
  `ptz/Draco seq ${f(ratio(T.ptzNative1.mpps, T.dracoSeq.mpps))}. ` +
  'WASM (Node): ptz decode() and draco3d DecodeArrayToPointCloud, both to float32 positions in wasm memory, no copy out, ' +
  `after ${WARMUP} warm-ups. Ratios = ptz / Draco (> 1: ptz faster). total = all points / sum of median ms. ` +
  '"~" = median reading under 10 timer ticks (ptz 0.1 ms, Draco 1 ms): coarse; ">x" = Draco printed 0 ms.');
lines.push('');
lines.push(`## Encode speed and peak memory (same float32 PLY input for all three; median of ${runs} interleaved rounds)`);
lines.push('');
lines.push('| model | N | ptz auto pts/s | Draco kd pts/s | Draco seq pts/s | ptz/Draco kd | ptz auto maxRSS B/pt | Draco kd maxRSS B/pt | Draco seq maxRSS B/pt |');
lines.push('|---|---:|---:|---:|---:|---:|---:|---:|---:|');
for (const r of rows) {
  const e = r.encode;
  lines.push(`| ${r.name} | ${r.N} | ${rate(e.ptzAuto.pointsPerS)} | ${rate(e.dracoKd.pointsPerS)} | ${rate(e.dracoSeq.pointsPerS)} | ` +
    `${f(ratio(e.ptzAuto.pointsPerS, e.dracoKd.pointsPerS))} | ${f(e.ptzAuto.bytesPerPoint, 0)} | ${f(e.dracoKd.bytesPerPoint, 0)} | ${f(e.dracoSeq.bytesPerPoint, 0)} |`);
}
lines.push(`| **total** | ${totPoints} | ${rate(T.encode_ptzAuto.pointsPerS)} | ${rate(T.encode_dracoKd.pointsPerS)} | ` +
  `${rate(T.encode_dracoSeq.pointsPerS)} | ${f(ratio(T.encode_ptzAuto.pointsPerS, T.encode_dracoKd.pointsPerS))} | | | |`);
lines.push('');
lines.push('pts/s = N / wall time of the whole encoder process (start-up, PLY parse, encode, write; ptz auto = tries axial and ' +
  `radial, keeps the smaller). maxRSS = "Maximum resident set size" of ${haveTime ? '/usr/bin/time -v' : 'polled VmHWM'} / N, ` +
  `including the process baseline (ptz --version: ${(baseline.ptz / 2 ** 20).toFixed(1)} MiB; draco_encoder on a 1-point PLY: ` +
  `${(baseline.draco / 2 ** 20).toFixed(1)} MiB), which dominates for small N.`);
lines.push('');
lines.push('## Where ptz is not the smallest (ptz auto vs Draco / G-PCC)');
lines.push('');
const losers = rows.filter((r) => !r.ptzSmallest);
if (!losers.length) lines.push('none: ptz auto is the smallest of ptz / Draco / G-PCC on every model.');
for (const r of losers) {
  const s = r.ptz.streams;
  const total = s.tree_bpp + s.geometry_bpp + s.occupancy_bpp + s.duplicate_bpp;
  const share = (v) => `${(100 * v / total).toFixed(0)}%`;
  lines.push(`- ${r.name}: ptz auto ${f(r.bpp.ptzAuto)} vs ${r.bestRival.name} ${f(r.bestRival.bpp)} bpp, gap +${f(r.bestRival.gap)} bpp ` +
    `(+${(100 * r.bestRival.gap / r.bestRival.bpp).toFixed(0)}%); ptz streams (${r.ptz.geometry}, ${s.coder}): tree ${f(s.tree_bpp)}, geometry ${f(s.geometry_bpp)}, occupancy ${f(s.occupancy_bpp)}, ` +
    `duplicate ${f(s.duplicate_bpp)} bpp -> ${r.ptz.dominantStream} dominates (${share(s[`${r.ptz.dominantStream}_bpp`])}); ` +
    `${s.unique_points} unique of ${r.N} points, ${s.parts} tree${s.parts === 1 ? '' : 's'}.`);
}
const generic = rows.filter((r) => Math.min(r.bpp.gzip, r.bpp.brotli) < r.bpp.ptzAuto);
if (generic.length) {
  lines.push('');
  lines.push('Also beaten by a generic compressor of the raw grid: ' +
    generic.map((r) => `${r.name} (${r.bpp.brotli <= r.bpp.gzip ? 'brotli' : 'gzip'} ${f(Math.min(r.bpp.gzip, r.bpp.brotli))} vs ${f(r.bpp.ptzAuto)})`).join(', ') + '.');
}
const warnings = [
  ...notes,
  ...(rows.every((r) => r.wasmGridMatchesNative) ? ['WASM decodeQuantized grid = native raw grid on every model'] : []),
  ...rows.filter((r) => !r.wasmGridMatchesNative).map((r) => `${r.name}: WASM decodeQuantized grid differs from the native raw grid (stale web/lib? sh wasm/build.sh)`),
  ...rows.filter((r) => r.ptzF32.bytes !== r.ptz.auto.bytes).map((r) => `${r.name}: ptz auto of the float32 PLY is ${r.ptzF32.bytes} bytes, of the source ${r.ptz.auto.bytes} (encode-speed input differs slightly)`),
  ...rows.filter((r) => r.warning).map((r) => r.warning.replace(path.resolve(ROOT, '..') + '/', '../')),
];
if (warnings.length) {
  lines.push('');
  lines.push('Notes:');
  for (const w of warnings) lines.push(`- ${w}`);
}
const report = formatReport(`ptz vs Draco / G-PCC / gzip / brotli, ${BITS} bits per coordinate`, lines.join('\n'), { started });
console.log(report);
writeReport(reportFile(mdOut, 'compare', only !== null), report);

const result = {
  generated: started.toISOString(), bits: BITS, runs, warmup: WARMUP, seconds: +seconds.toFixed(1), machine,
  loadAvg: { before: loadBefore, after: loadAfter }, baselineMaxRssBytes: baseline,
  method: {
    N: 'points reported by ptz encode (valid input points; duplicates kept); bpp = 8*bytes/N for every column',
    draco: `draco_encoder -point_cloud -qp ${BITS} -cl 0 (seq) / -cl 7 (kd) of the auto .ptz decoded to float32 PLY`,
    gzip_brotli: 'gzip -9 -n / brotli -q 11 of 3 x uint16 LE per point (ptz decode --raw-grid, decode order)',
    quoted: 'paper = min(axial, radial) of paper-table.tsv; gpcc = best_bpp of anchors/gpcc.tsv',
    decode: `median over ${runs} interleaved rounds; ptzNative = ptz decode --runs ${runs} in-process median, ptzNative1 = --runs 1; ` +
      'dracoKd/Seq = draco_decoder own ms (1 ms resolution); ptzWasm = decode() to float32 (no copy out); ' +
      `draco3d = DecodeArrayToPointCloud only; WASM after ${WARMUP} warm-ups`,
    encode: 'pointsPerS = N / median wall time of the encoder process (runs interleaved rounds) on the same float32 PLY; bytesPerPoint = median maxRSS / N (/usr/bin/time -v)',
  },
  warnings, models: rows, totals,
};
fs.mkdirSync(path.dirname(jsonOut), { recursive: true });
fs.writeFileSync(jsonOut, JSON.stringify(result, null, 2) + '\n');
log(`wrote ${path.relative(process.cwd(), jsonOut) || jsonOut}`);
