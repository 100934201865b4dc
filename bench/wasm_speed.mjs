#!/usr/bin/env node
// WebAssembly decode speed in Node: median of N runs per models/out/*.ptz (after warm-up),
// next to Draco (npm draco3d) for the NAME.drc files models/build.sh writes.
// Each run = decode + copy of the positions out of wasm memory + release(), as in the worker.
//   node bench/wasm_speed.mjs [--runs 7] [--warmup 2] [--json-only] [FILE.ptz ...]
import fs from 'node:fs';
import path from 'node:path';
import { decodeDracoFloats, decodePtzFloats, loadDecoder, loadDraco, median, ptzFiles } from '../tools/ptz-node.mjs';

const args = process.argv.slice(2);
let runs = 7, warmup = 2, jsonOnly = false;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--runs') runs = Math.max(1, Number(args[++i]));
  else if (args[i] === '--warmup') warmup = Math.max(0, Number(args[++i]));
  else if (args[i] === '--json-only') jsonOnly = true;
  else files.push(path.resolve(args[i]));
}

const ptz = await loadDecoder();
let draco = null;
try {
  draco = await loadDraco();
} catch (e) {
  console.error(`wasm_speed: Draco not available (${e.message}); ptz only`);
}

function time(fn) {
  const times = [];
  let count = 0;
  for (let i = 0; i < warmup + runs; i++) {
    const t0 = performance.now();
    count = fn();
    if (i >= warmup) times.push(performance.now() - t0);
  }
  const ms = median(times);
  return { count, medianMs: +ms.toFixed(3), minMs: +Math.min(...times).toFixed(3), mpps: +(count / ms / 1000).toFixed(2) };
}

const rows = [];
for (const file of files.length ? files : ptzFiles()) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const row = { name: path.basename(file, '.ptz'), bytes: bytes.length, ...time(() => decodePtzFloats(ptz, bytes)) };
  row.points = row.count; delete row.count;
  row.bpp = +(bytes.length * 8 / row.points).toFixed(3);
  const drc = file.replace(/\.ptz$/, '.drc');
  if (draco && fs.existsSync(drc)) {
    const d = new Int8Array(fs.readFileSync(drc));
    const t = time(() => decodeDracoFloats(draco, d));
    row.draco = { bytes: d.length, points: t.count, bpp: +(d.length * 8 / t.count).toFixed(3), medianMs: t.medianMs, mpps: t.mpps };
  }
  rows.push(row);
}

const result = { node: process.version, ptzVersion: ptz.version(), runs, warmup, models: rows };
if (!jsonOnly) {
  const f = (x, d = 2) => (x === undefined ? '–' : x.toFixed(d));
  console.log(`ptz WASM decode in Node ${process.version}, median of ${runs} runs after ${warmup} warm-up\n`);
  console.log('| model | points | ptz bytes | ptz bpp | ptz ms | ptz Mpts/s | draco bytes | draco bpp | draco ms | draco Mpts/s |');
  console.log('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
  for (const r of rows) {
    console.log(`| ${r.name} | ${r.points} | ${r.bytes} | ${f(r.bpp)} | ${f(r.medianMs)} | ${f(r.mpps, 1)} | ` +
      `${r.draco?.bytes ?? '–'} | ${f(r.draco?.bpp)} | ${f(r.draco?.medianMs)} | ${f(r.draco?.mpps, 1)} |`);
  }
  const pts = rows.reduce((s, r) => s + r.points, 0), ms = rows.reduce((s, r) => s + r.medianMs, 0);
  console.log(`\nall models: ${pts} points in ${ms.toFixed(1)} ms = ${(pts / ms / 1000).toFixed(2)} M points/s\n`);
}
console.log(JSON.stringify(result, null, jsonOnly ? 2 : 0));
