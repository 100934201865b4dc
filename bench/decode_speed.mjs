#!/usr/bin/env node
// One decode-speed benchmark, native vs WebAssembly in Node vs WebAssembly in a Chromium worker,
// for every models/out/*.ptz.  Each figure is the median of N timed runs after a warm-up, in
// million points per second.
//
//   node bench/decode_speed.mjs [--runs 7] [--warmup 2] [--no-browser] [--md-out FILE (docs/benchmarks/decode_speed.md; - for none)]
//
// What each column times:
//   native   `build/ptz decode --runs 3` (or $PTZ); the median ms it prints on stderr, measured inside
//            the process around ptz::decode() alone (bytes -> grid coordinates; no file I/O): warm.
//   Node     web/lib/ptz_decoder.{js,wasm} in this process: decodeQuantized(bytes) alone, i.e. the
//            same bytes -> grid work as native (plus the embind copy of the input and one bounds
//            pass), no copy out of wasm memory; release() is called outside the timed region.
//            Also recorded (JSON field nodeAsWorker, and the note under the table): decode() +
//            positions.slice() + release(), the exact work the browser worker times.
//   native and Node cold   Each `ptz decode` is a fresh process, so its ms includes one-off
//            set-up done on the first decode (e.g. the radial coder's shell tables) that a
//            long-lived wasm instance pays once.  For a like-for-like check the script also times
//            the first decodeQuantized() in a fresh instance of the same compiled module (JIT code
//            reused, memory and tables new): JSON nodeCold, second table.
//   browser  web/speed.html in headless Chromium (tools/browser.mjs flags), served by tools/serve.mjs
//            on 127.0.0.1:0 with COOP/COEP (5 us worker timer): ptz.worker.js 'bench', i.e.
//            decode() (grid + dequantise to float32) + copy out + release() per run.
// Native and Node runs alternate run by run within each model, so machine load hits both alike;
// the browser pass (one page, one worker, models in the same order) follows.
// Prints markdown tables, also written to docs/benchmarks/decode_speed.md; the same as JSON in
// test-artifacts/decode_speed.json.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { ROOT, WASM_BIN, WASM_JS, hasNative, median, ptzBin, ptzFiles } from '../tools/ptz-node.mjs';
import { formatReport, reportFile, takeMdOut, writeReport } from './report.mjs';

const started = new Date();
const args = process.argv.slice(2);
const mdOut = takeMdOut(args);
let runs = 7, warmup = 2, withBrowser = true;
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--runs') runs = Number(args[++i]);
  else if (a.startsWith('--runs=')) runs = Number(a.slice(7));
  else if (a === '--warmup') warmup = Number(args[++i]);
  else if (a.startsWith('--warmup=')) warmup = Number(a.slice(9));
  else if (a === '--no-browser') withBrowser = false;
  else if (a === '--help' || a === '-h') {
    console.log('usage: node bench/decode_speed.mjs [--runs N (7)] [--warmup N (2)] [--no-browser] [--md-out FILE (docs/benchmarks/decode_speed.md; - for none)]');
    process.exit(0);
  } else { console.error(`decode_speed: unknown argument ${a}`); process.exit(2); }
}
if (!Number.isInteger(runs) || runs < 1) { console.error('decode_speed: --runs must be an integer >= 1'); process.exit(2); }
if (!Number.isInteger(warmup) || warmup < 0) { console.error('decode_speed: --warmup must be an integer >= 0'); process.exit(2); }

const OUT_JSON = path.join(ROOT, 'test-artifacts', 'decode_speed.json');
const rel = (p) => path.relative(ROOT, p);
const log = (s) => process.stderr.write(`decode_speed: ${s}\n`);

// ---- preconditions -------------------------------------------------------------------------
if (!hasNative()) {
  console.error(`decode_speed: native CLI ${ptzBin()} missing: cmake -S . -B build && cmake --build build -j2`);
  process.exit(1);
}
if (!fs.existsSync(WASM_JS) || !fs.existsSync(WASM_BIN)) {
  console.error(`decode_speed: ${rel(WASM_JS)} / .wasm missing: build them with "sh wasm/build.sh"`);
  process.exit(1);
}
const files = ptzFiles();   // throws with a "run sh models/build.sh" message when there are none
const warnings = [];
{
  const bin = fs.statSync(ptzBin()).mtimeMs;
  const stale = (p) => fs.existsSync(p) && fs.statSync(p).mtimeMs < bin;
  if (stale(WASM_BIN)) warnings.push(`${rel(WASM_BIN)} is older than ${rel(ptzBin())}: run "sh wasm/build.sh"`);
  if (files.some(stale)) warnings.push(`models/out/*.ptz are older than ${rel(ptzBin())}: run "sh models/build.sh"`);
  for (const w of warnings) log(`warning: ${w}`);
}

// ---- native + Node, interleaved ------------------------------------------------------------
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-decode-speed-'));
const tmpPly = path.join(tmp, 'out.ply');

/** One `ptz decode` process; returns {points, ms} parsed from its stderr line.  With
 *  inProcess > 1 the process decodes that many times and prints the median, i.e. a warm
 *  decode like the long-lived wasm instance's; with 1 it is a cold first decode. */
function nativeOnce(file, inProcess = 3) {
  const r = spawnSync(ptzBin(), ['decode', file, '-f', '--raw-grid', tmpPly, '--runs', String(inProcess)],
    { encoding: 'utf8', maxBuffer: 1 << 20 });
  if (r.error) throw r.error;
  const m = /: (\d+) points? in ([\d.]+) ms/.exec(r.stderr);
  if (r.status !== 0 || !m) throw new Error(`${rel(ptzBin())} decode ${rel(file)} failed (exit ${r.status}): ${r.stderr.trim()}`);
  return { points: Number(m[1]), ms: Number(m[2]) };
}

// Fresh instances of one compiled module (for nodeCold).  The emscripten glue adds process
// listeners per instance; they are removed again so that old instances can be collected.
const factory = createRequire(import.meta.url)(WASM_JS);
const compiled = await WebAssembly.compile(fs.readFileSync(WASM_BIN));
async function freshInstance() {
  const events = ['uncaughtException', 'unhandledRejection'];
  const before = events.map((e) => process.listeners(e));
  const m = await factory({
    print: () => {}, printErr: () => {},
    instantiateWasm(imports, receive) {
      WebAssembly.instantiate(compiled, imports).then((instance) => receive(instance, compiled));
      return {};
    },
  });
  events.forEach((e, i) => { for (const l of process.listeners(e)) if (!before[i].includes(l)) process.removeListener(e, l); });
  return m;
}

// The long-lived instance for the Node columns; its tier-up also serves the fresh instances.
const ptz = await freshInstance();

/** decodeQuantized alone (same work as native); release() outside the timed region. */
function nodeOnce(bytes) {
  const t0 = performance.now();
  const r = ptz.decodeQuantized(bytes);
  const ms = performance.now() - t0;
  const count = r.count;
  ptz.release();
  if (r.error !== undefined) throw new Error(r.error);
  return { points: count, ms };
}

/** What ptz.worker.js times per run: decode() to floats + copy out + release(). */
function nodeAsWorkerOnce(bytes) {
  const t0 = performance.now();
  const r = ptz.decode(bytes);
  if (r.error !== undefined) { ptz.release(); throw new Error(r.error); }
  r.positions.slice();
  ptz.release();
  return { points: r.count, ms: performance.now() - t0 };
}

/** The first decodeQuantized() in a fresh instance (instantiation not timed). */
async function nodeColdOnce(bytes) {
  const m = await freshInstance();
  const t0 = performance.now();
  const r = m.decodeQuantized(bytes);
  const ms = performance.now() - t0;
  if (r.error !== undefined) throw new Error(r.error);
  return { points: r.count, ms };
}

function summarise(points, times) {
  const ms = median(times);
  return {
    medianMs: +ms.toFixed(4), minMs: +Math.min(...times).toFixed(4),
    mpps: ms > 0 ? +(points / ms / 1000).toFixed(3) : null, times: times.map((t) => +t.toFixed(4)),
  };
}

const loadAvg = { start: os.loadavg().map((x) => +x.toFixed(2)) };
const rows = [];
const t0 = Date.now();
try {
  for (const file of files) {
    const name = path.basename(file, '.ptz');
    const bytes = new Uint8Array(fs.readFileSync(file));
    const times = { native: [], nativeCold: [], node: [], nodeAsWorker: [], nodeCold: [] };
    let points;
    for (let i = 0; i < warmup + runs; i++) {
      const n = nativeOnce(file), nc = nativeOnce(file, 1);
      const w = nodeOnce(bytes), v = nodeAsWorkerOnce(bytes), c = await nodeColdOnce(bytes);
      if (n.points !== w.points || v.points !== w.points || c.points !== w.points) {
        throw new Error(`${name}: native decoded ${n.points} points, WASM ${w.points} / ${v.points} / ${c.points}`);
      }
      points = n.points;
      if (i >= warmup) {
        times.native.push(n.ms); times.nativeCold.push(nc.ms); times.node.push(w.ms); times.nodeAsWorker.push(v.ms); times.nodeCold.push(c.ms);
      }
    }
    const row = {
      name, file: rel(file), bytes: bytes.length, points,
      native: summarise(points, times.native), nativeCold: summarise(points, times.nativeCold),
      node: summarise(points, times.node),
      nodeAsWorker: summarise(points, times.nodeAsWorker), nodeCold: summarise(points, times.nodeCold),
    };
    rows.push(row);
    log(`${name}: ${points} points, native ${row.native.mpps} / Node ${row.node.mpps} M points/s`);
  }
} finally {
  fs.rmSync(tmp, { recursive: true, force: true });
}
loadAvg.afterNative = os.loadavg().map((x) => +x.toFixed(2));
log(`native + Node pass: ${((Date.now() - t0) / 1000).toFixed(1)} s`);

// ---- browser worker ------------------------------------------------------------------------
let browserInfo = null;
if (withBrowser) {
  const { launch, newPage, settle } = await import('../tools/browser.mjs');
  const { serve } = await import('../tools/serve.mjs');
  const t1 = Date.now();
  const server = await serve(ROOT, 0, { coi: true });
  let browser;
  try {
    browser = await launch();
    const page = await newPage(browser);
    const models = rows.map((r) => r.name).join(',');
    const url = `${server.url}web/speed.html?models=${encodeURIComponent(models)}&runs=${runs}&warmup=${warmup}&draco=0`;
    await page.goto(url);
    const title = await settle(page, 600000);
    const speed = await page.evaluate(() => window.__speed);
    if (title !== 'done') throw new Error(`web/speed.html ended with '${title}': ${speed?.error ?? 'no result'}`);
    if (page.problems.length) throw new Error(`web/speed.html: ${page.problems.join('; ')}`);
    const byName = new Map(speed.models.map((m) => [m.name, m]));
    for (const row of rows) {
      const m = byName.get(row.name);
      if (!m?.ptz) throw new Error(`web/speed.html has no result for ${row.name}: ${m?.error ?? 'missing'}`);
      if (m.points !== row.points) throw new Error(`${row.name}: browser decoded ${m.points} points, native ${row.points}`);
      row.browser = summarise(row.points, m.ptz.times);
    }
    browserInfo = {
      chromium: browser.version(), userAgent: speed.userAgent, crossOriginIsolated: speed.crossOriginIsolated,
      hardwareConcurrency: speed.hardwareConcurrency, seconds: +((Date.now() - t1) / 1000).toFixed(1),
    };
    log(`browser pass: ${browserInfo.seconds} s (Chromium ${browserInfo.chromium}, crossOriginIsolated ${speed.crossOriginIsolated})`);
  } finally {
    await browser?.close();
    server.close();
  }
  loadAvg.afterBrowser = os.loadavg().map((x) => +x.toFixed(2));
}

// ---- totals, table, JSON -------------------------------------------------------------------
const ratio = (a, b) => (a && b ? +(a / b).toFixed(3) : null);
for (const r of rows) {
  r.nodeVsNative = ratio(r.node.mpps, r.native.mpps);
  r.browserVsNative = ratio(r.browser?.mpps, r.native.mpps);
  r.nodeColdVsNative = ratio(r.nodeCold.mpps, r.nativeCold.mpps);
}
const allPoints = rows.reduce((s, r) => s + r.points, 0);
const total = (key) => {
  if (!rows.every((r) => r[key])) return null;
  const ms = rows.reduce((s, r) => s + r[key].medianMs, 0);
  return { medianMs: +ms.toFixed(3), mpps: +(allPoints / ms / 1000).toFixed(3) };
};
const totals = { points: allPoints, native: total('native'), nativeCold: total('nativeCold'), node: total('node'), nodeAsWorker: total('nodeAsWorker'), nodeCold: total('nodeCold'), browser: total('browser') };
totals.nodeColdVsNative = ratio(totals.nodeCold?.mpps, totals.nativeCold?.mpps);
totals.nodeVsNative = ratio(totals.node?.mpps, totals.native?.mpps);
totals.browserVsNative = ratio(totals.browser?.mpps, totals.native?.mpps);
totals.browserVsNodeAsWorker = ratio(totals.browser?.mpps, totals.nodeAsWorker?.mpps);

const f = (x, d = 2) => (x === null || x === undefined ? '–' : x.toFixed(d));
const lines = [
  `ptz decode speed, M points/s = points / median ms of ${runs} runs after ${warmup} warm-up ` +
    `(native: ${rel(ptzBin())} decode; Node ${process.version}: WASM decodeQuantized, no copy out; ` +
    `browser: web/speed.html worker${browserInfo ? `, Chromium ${browserInfo.chromium}` : ' (skipped)'}: decode() to float32 + copy out + release)`,
  '',
  '| model | points | native Mpt/s | Node WASM Mpt/s | browser worker Mpt/s | Node/native | browser/native |',
  '|---|---:|---:|---:|---:|---:|---:|',
  ...rows.map((r) => `| ${r.name} | ${r.points} | ${f(r.native.mpps)} | ${f(r.node.mpps)} | ${f(r.browser?.mpps)} | ` +
    `${f(r.nodeVsNative)} | ${f(r.browserVsNative)} |`),
  `| **total** | ${allPoints} | ${f(totals.native?.mpps)} | ${f(totals.node?.mpps)} | ${f(totals.browser?.mpps)} | ` +
    `${f(totals.nodeVsNative)} | ${f(totals.browserVsNative)} |`,
  '',
  `total = all points / sum of the per-model median ms.  Node WASM doing the worker's work (decode() + copy out + ` +
    `release): ${f(totals.nodeAsWorker?.mpps)} M points/s in total` +
    (totals.browserVsNodeAsWorker ? ` (browser/that = ${f(totals.browserVsNodeAsWorker)})` : '') + '.',
  '',
  'First decode in a fresh process / fresh wasm instance (both pay the one-off set-up; same M points/s definition):',
  '',
  '| model | native Mpt/s | Node WASM fresh-instance Mpt/s | fresh/native |',
  '|---|---:|---:|---:|',
  ...rows.map((r) => `| ${r.name} | ${f(r.nativeCold.mpps)} | ${f(r.nodeCold.mpps)} | ${f(r.nodeColdVsNative)} |`),
  `| **total** | ${f(totals.nativeCold?.mpps)} | ${f(totals.nodeCold?.mpps)} | ${f(totals.nodeColdVsNative)} |`,
  '',
  `load average (1/5/15 min): start ${loadAvg.start.join(' ')}, after native+Node ${loadAvg.afterNative.join(' ')}` +
    (loadAvg.afterBrowser ? `, after browser ${loadAvg.afterBrowser.join(' ')}` : '') + `; ${os.cpus().length} CPUs.`,
  ...warnings.map((w) => `WARNING: ${w}`),
];
const report = formatReport('ptz decode speed: native, WASM in Node, WASM in a browser worker', lines.join('\n'), { started });
console.log(report);
writeReport(reportFile(mdOut, 'decode_speed'), report);

const result = {
  generated: new Date().toISOString(), runs, warmup,
  host: { cpus: os.cpus().length, cpuModel: os.cpus()[0]?.model, loadAvg },
  native: { bin: rel(ptzBin()), timed: 'ptz::decode() inside the process (ms printed on stderr, 0.1 ms resolution): native = median of 3 decodes in one process (warm), nativeCold = the first decode of a fresh process' },
  node: { version: process.version, ptzVersion: ptz.version(), timed: 'decodeQuantized(bytes) only, no copy out; nodeAsWorker = decode() + positions.slice() + release(); ' +
    'nodeCold = first decodeQuantized() in a fresh instance of the same compiled module' },
  browser: browserInfo && { ...browserInfo, timed: 'ptz.worker.js bench: decode() + positions.slice() + release() per run' },
  warnings, models: rows, totals, table: lines.slice(2, 5 + rows.length).join('\n'),
};
fs.mkdirSync(path.dirname(OUT_JSON), { recursive: true });
fs.writeFileSync(OUT_JSON, JSON.stringify(result, null, 2) + '\n');
log(`wrote ${rel(OUT_JSON)}`);
