#!/usr/bin/env node
// A large scan's decode in the browser: PTZLoader with one worker against a pool that
// takes a run of the file's chunks each (PTZLoader splits a file of several chunks
// over its workers, and joins the parts in order).
//
//   node bench/worker_split.mjs [--points 4000000] [--runs 5] [--workers 2,4] [--md-out FILE]
//
// The scan is bench/large_scan.mjs's synthetic range-image sheet, encoded with the
// default chunking (a chunk per million points).  In headless Chromium (tools/browser.mjs),
// served by tools/serve.mjs, each round decodes it once with every loader, in turn:
//   wall    parseAsync(buffer) -> BufferGeometry, the whole call (copies of the file for
//           the workers, their decodes side by side, the join into one position array);
//   decode  the slowest worker's own decode time (info.decodeMs), and its copy of the
//           positions out of wasm memory (info.copyMs).
// Each loader decodes once, untimed, before the rounds (its workers then have the module
// warm and their memory grown), and the medians of the timed rounds are printed as
// markdown, also written to docs/benchmarks/worker_split-<points>.md (e.g. worker_split-4M.md);
// the JSON goes to test-artifacts/worker_split.json.  Only ratios measured in
// the same run mean anything on a shared machine.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { launch, newPage, settle } from '../tools/browser.mjs';
import { ROOT, hasNative, median, ptzBin } from '../tools/ptz-node.mjs';
import { serve } from '../tools/serve.mjs';
import { formatReport, reportFile, takeMdOut, writeReport } from './report.mjs';

const started = new Date();
const args = process.argv.slice(2);
const mdOut = takeMdOut(args);
let points = 4000000, runs = 5, pools = [2, 4];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--points') points = Number(args[++i]);
  else if (args[i] === '--runs') runs = Number(args[++i]);
  else if (args[i] === '--workers') pools = args[++i].split(',').map(Number);
  else { console.error('usage: node bench/worker_split.mjs [--points N] [--runs N] [--workers 2,4] [--md-out FILE]'); process.exit(2); }
}
if (!(points >= 1 && runs >= 1 && pools.every((n) => Number.isInteger(n) && n >= 1))) {
  console.error('worker_split: --points and --runs must be positive, --workers whole numbers'); process.exit(2);
}
if (!hasNative()) { console.error(`worker_split: native CLI ${ptzBin()} missing`); process.exit(1); }

// The sheet of bench/large_scan.mjs (its writeScan, reused as it is).
const source = fs.readFileSync(path.join(ROOT, 'bench', 'large_scan.mjs'), 'utf8');
const start = source.indexOf('function writeScan');
const writeScan = new Function('fs', `${source.slice(start, source.indexOf('\n}\n', start) + 3)}; return writeScan;`)(fs);

const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-split-'));
const ply = path.join(dir, 'sheet.ply'), file = path.join(dir, 'sheet.ptz');
writeScan(ply, points);
execFileSync(ptzBin(), ['encode', '-q', ply, '-o', file]);
const info = JSON.parse(execFileSync(ptzBin(), ['info', '--json', file], { encoding: 'utf8' }));
const chunks = [info].flat()[0].chunks;
const bytes = fs.readFileSync(file);
fs.rmSync(dir, { recursive: true, force: true });

const server = await serve(ROOT, 0);
const browser = await launch();
let result;
try {
  const page = await newPage(browser);
  await page.goto(`${server.url}web/index.html`);   // any page of ours: it has the import map
  await settle(page);
  result = await page.evaluate(async ({ b64, pools, runs }) => {
    const { PTZLoader } = await import('/web/PTZLoader.js');
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const sizes = [1, ...pools];
    const loaders = sizes.map((n) => new PTZLoader().setDecoderPath('/web/lib/').setWorkerLimit(n));
    const times = sizes.map(() => ({ wall: [], decode: [], copy: [], workers: 0, count: 0 }));
    const once = async (i) => {
      const t0 = performance.now();
      const g = await loaders[i].parseAsync(bytes.slice().buffer);
      const wall = performance.now() - t0;
      return { wall, decode: g.userData.ptz.decodeMs, copy: g.userData.ptz.copyMs, workers: g.userData.ptz.workers || 1,
        count: g.attributes.position.count };
    };
    for (let i = 0; i < sizes.length; i++) await once(i);   // start the workers, warm them up
    for (let r = 0; r < runs; r++)
      for (let i = 0; i < sizes.length; i++) {
        const t = await once(i);
        times[i].wall.push(t.wall); times[i].decode.push(t.decode); times[i].copy.push(t.copy);
        times[i].workers = t.workers; times[i].count = t.count;
      }
    loaders.forEach((l) => l.dispose());
    return { sizes, times };
  }, { b64: bytes.toString('base64'), pools, runs });
} finally {
  await browser.close();
  server.close();
}

const rows = result.sizes.map((limit, i) => {
  const t = result.times[i];
  return { workerLimit: limit, workers: t.workers, points: t.count, wallMs: median(t.wall), decodeMs: median(t.decode),
    copyMs: median(t.copy) };
});
const base = rows[0];
const lines = [
  `${points.toLocaleString('en-US')}-point sheet, ${chunks} chunks, ${bytes.length.toLocaleString('en-US')} bytes; ` +
    `headless Chromium, median of ${runs} rounds.`,
  '',
  '| workers | parseAsync, ms | M points/s | slowest worker: decode, copy out, ms | speed-up (wall) |',
  '|---:|---:|---:|---:|---:|',
];
for (const r of rows)
  lines.push(`| ${r.workers} | ${r.wallMs.toFixed(1)} | ${(r.points / r.wallMs / 1000).toFixed(2)} | ` +
    `${r.decodeMs.toFixed(1)}, ${r.copyMs.toFixed(1)} | ` +
    `${(base.wallMs / r.wallMs).toFixed(2)}x |`);
fs.mkdirSync(path.join(ROOT, 'test-artifacts'), { recursive: true });
fs.writeFileSync(path.join(ROOT, 'test-artifacts', 'worker_split.json'),
  JSON.stringify({ date: new Date().toISOString(), points, chunks, bytes: bytes.length, runs, rows }, null, 2));
const size = points % 1e6 === 0 ? `${points / 1e6}M` : String(points);
const report = formatReport(`A ${size}-point scan decoded by PTZLoader over several workers`, lines.join('\n'), { started });
console.log(report);
writeReport(reportFile(mdOut, `worker_split-${size}`), report);
