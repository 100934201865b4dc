#!/usr/bin/env node
// Writes models/out/index.json: one entry per models/out/*.ptz with its point count,
// size and the matching .drc (Draco) file when there is one.  Point counts come from the
// native `ptz info --json`; without the CLI, from the WASM decoder's header reader.
//   node tools/make-index.mjs
import fs from 'node:fs';
import path from 'node:path';
import { MODELS_OUT, findPoints, hasNative, loadDecoder, nativeInfo, ptzFiles } from './ptz-node.mjs';

const files = ptzFiles();
let wasm = null;
const models = [];
for (const file of files) {
  const name = path.basename(file, '.ptz');
  const bytes = fs.statSync(file).size;
  let points, bits, source = 'native';
  if (hasNative()) {
    const info = nativeInfo(file);
    points = findPoints(info);
    bits = info.bits ?? info[0]?.bits;
  }
  if (points === undefined) {
    wasm ??= await loadDecoder();
    const h = wasm.readHeader(new Uint8Array(fs.readFileSync(file)));
    if (h.error) throw new Error(`${file}: ${h.error}`);
    points = h.count; bits = h.bits; source = 'wasm';
  }
  const entry = { name, file: `${name}.ptz`, points, bytes, bpp: +(bytes * 8 / points).toFixed(3) };
  if (bits !== undefined) entry.bits = bits;
  const drc = path.join(MODELS_OUT, `${name}.drc`);
  if (fs.existsSync(drc)) Object.assign(entry, { drc: `${name}.drc`, drcBytes: fs.statSync(drc).size });
  entry.countFrom = source;
  models.push(entry);
}
const index = { generated: new Date().toISOString(), models };
fs.writeFileSync(path.join(MODELS_OUT, 'index.json'), JSON.stringify(index, null, 2) + '\n');
console.log(`make-index: ${models.length} models -> ${path.join(MODELS_OUT, 'index.json')}`);
for (const m of models) {
  console.log(`  ${m.name.padEnd(24)} ${String(m.points).padStart(8)} points ${String(m.bytes).padStart(9)} B ${m.bpp.toFixed(2).padStart(6)} bpp` +
    (m.drcBytes ? `   draco ${String(m.drcBytes).padStart(9)} B ${(m.drcBytes * 8 / m.points).toFixed(2).padStart(6)} bpp` : ''));
}
