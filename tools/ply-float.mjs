#!/usr/bin/env node
// Rewrites a vertex-only binary little-endian PLY (as `ptz decode -o` writes it) with
// float32 x,y,z, which is what draco_encoder reads.  Double coordinates (georeferenced
// scans) are shifted by their bounding-box minimum first, like the .ptz viewer's
// origin-relative positions, so float32 keeps their precision.
//   node tools/ply-float.mjs IN.ply OUT.ply
import fs from 'node:fs';

const [input, output] = process.argv.slice(2);
if (!input || !output) { console.error('usage: node tools/ply-float.mjs IN.ply OUT.ply'); process.exit(1); }
const buf = fs.readFileSync(input);
const end = buf.indexOf('end_header\n');
if (end < 0) throw new Error(`${input}: no PLY header`);
const header = buf.subarray(0, end).toString('latin1').split('\n');
if (!header.includes('format binary_little_endian 1.0')) throw new Error(`${input}: not binary little-endian PLY`);
const count = Number(header.find((l) => l.startsWith('element vertex ')).split(' ')[2]);
const props = header.filter((l) => l.startsWith('property '));
const types = props.map((l) => l.split(' ')[1]);
const names = props.map((l) => l.split(' ')[2]);
if (names.join() !== 'x,y,z' || !types.every((t) => t === types[0])) throw new Error(`${input}: expected only x,y,z of one type`);
const double = types[0] === 'double' || types[0] === 'float64';
const body = buf.subarray(end + 'end_header\n'.length);
const src = double ? new Float64Array(body.buffer.slice(body.byteOffset, body.byteOffset + count * 24))
  : new Float32Array(body.buffer.slice(body.byteOffset, body.byteOffset + count * 12));
const lo = [Infinity, Infinity, Infinity];
if (double) for (let i = 0; i < src.length; i++) lo[i % 3] = Math.min(lo[i % 3], src[i]);
const out = new Float32Array(count * 3);
for (let i = 0; i < out.length; i++) out[i] = double ? src[i] - lo[i % 3] : src[i];
const head = ['ply', 'format binary_little_endian 1.0', 'comment float32 copy written by ptz tools/ply-float.mjs',
  ...(double ? [`comment shifted by ${lo.join(' ')}`] : []),
  `element vertex ${count}`, 'property float x', 'property float y', 'property float z', 'end_header', ''].join('\n');
fs.writeFileSync(output, Buffer.concat([Buffer.from(head, 'latin1'), Buffer.from(out.buffer)]));
