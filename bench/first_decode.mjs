#!/usr/bin/env node
// The first decode in a fresh WebAssembly instance, as a page's first file sees it.
//
// V8 (Node, Chromium) first runs WebAssembly through its baseline compiler and swaps
// in optimised code only on a later call of a function that has run a while, so a
// page's first decode is much slower than the steady figures of wasm_speed.mjs.  For
// each model, in fresh Node processes (compiled code is shared between instances of
// one process, so a new instance would not do), interleaved:
//   - ptz cold:       load the module, wait 20 ms (a download), decode once;
//   - ptz warmed up:  load, warmUp() (as the worker does on 'init'), wait 20 ms, decode once;
//   - draco3d cold:   the same as ptz cold, with the npm draco3d decoder and NAME.drc;
//   - ptz steady:     the second decode of the cold process, for reference.
// Each decode includes copying the positions out, as in the viewer's worker.  Medians.
//   node bench/first_decode.mjs [--runs 5] [--md-out FILE] [NAME ...]     (NAME.ptz / NAME.drc in models/out)
// Markdown on stdout, also written to docs/benchmarks/first_decode.md (with NAMEs: only with --md-out).
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import {
  MODELS_OUT, decodeDracoFloats, decodePtzFloats, findPoints, loadDecoder, loadDraco, median, nativeInfo,
} from '../tools/ptz-node.mjs';
import { formatReport, reportFile, takeMdOut, writeReport } from './report.mjs';

async function child(kind, file) {
  const bytes = fs.readFileSync(file);
  const wait = () => new Promise((r) => setTimeout(r, 20));
  const time = (fn) => { const t0 = performance.now(); fn(); return performance.now() - t0; };
  if (kind === 'draco') {
    const draco = await loadDraco();
    await wait();
    return { first: time(() => decodeDracoFloats(draco, new Int8Array(bytes))) };
  }
  const ptz = await loadDecoder();
  const once = () => decodePtzFloats(ptz, new Uint8Array(bytes));
  let warmUpMs = 0;
  if (kind === 'warm') {
    warmUpMs = time(() => { if (ptz.warmUp() === 0) throw new Error('warm-up failed'); });
  }
  await wait();
  const first = time(once);
  return { first, second: time(once), warmUpMs };
}

if (process.argv[2] === '--child') {
  console.log(JSON.stringify(await child(process.argv[3], process.argv[4])));
  process.exit(0);
}

const started = new Date();
const args = process.argv.slice(2);
const mdOut = takeMdOut(args);
let runs = 5;
const names = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--runs') runs = Math.max(1, Number(args[++i]));
  else names.push(args[i]);
}
const partial = names.length > 0;
if (!names.length) names.push('igea', 'bunny', 'kinect-test0', 'room-scan1');
const run = (kind, file) => JSON.parse(execFileSync(process.execPath, [fileURLToPath(import.meta.url), '--child', kind, file]).toString());

const lines = [
  `Fresh Node ${process.version} processes, median of ${runs}, ms per decode (positions copied out).`,
  '',
  '| model | points | ptz cold | ptz after warmUp() | warmUp() itself | draco3d cold | ptz steady | cold / warmed up |',
  '|---|---:|---:|---:|---:|---:|---:|---:|',
];
for (const name of names) {
  const ptzFile = path.join(MODELS_OUT, `${name}.ptz`), dracoFile = path.join(MODELS_OUT, `${name}.drc`);
  if (!fs.existsSync(ptzFile)) { console.error(`first_decode: ${ptzFile} missing (sh models/build.sh)`); process.exit(1); }
  const t = { cold: [], warm: [], warmUp: [], draco: [], steady: [] };
  for (let i = 0; i < runs; i++) {
    const c = run('cold', ptzFile);
    t.cold.push(c.first); t.steady.push(c.second);
    const w = run('warm', ptzFile);
    t.warm.push(w.first); t.warmUp.push(w.warmUpMs);
    if (fs.existsSync(dracoFile)) t.draco.push(run('draco', dracoFile).first);
  }
  const points = findPoints(nativeInfo(ptzFile));
  const f = (a) => (a.length ? median(a).toFixed(1) : '–');
  lines.push(`| ${name} | ${points} | ${f(t.cold)} | ${f(t.warm)} | ${f(t.warmUp)} | ${f(t.draco)} | ${f(t.steady)} | ${(median(t.cold) / median(t.warm)).toFixed(2)} |`);
  process.stderr.write(`first_decode: ${name} done\n`);
}
const report = formatReport('The first decode in a fresh WebAssembly instance', lines.join('\n'), { started });
console.log(report);
writeReport(reportFile(mdOut, 'first_decode', partial), report);
