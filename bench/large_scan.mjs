// Large synthetic scans: encode and decode time and peak memory per point.
//
//   node bench/large_scan.mjs [--sizes 1,4,16] [--keep] [--md-out FILE]      sizes in millions of points
//
// Markdown on stdout, also written to docs/benchmarks/large_scan.md (with other --sizes:
// only with --md-out).
//
// Each scan is a regular range-image-like grid on a curved surface (the kind of
// cloud ptz is built for), written as binary float PLY.  The CLI runs under
// /usr/bin/time -v, whose "Maximum resident set size" gives the peak memory.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { formatReport, reportFile, takeMdOut, writeReport } from './report.mjs';

const started = new Date();
const args = process.argv.slice(2);
const mdOut = takeMdOut(args);
let sizes = [1, 4, 16];
const keep = args.includes('--keep');
const i = args.indexOf('--sizes');
if (i >= 0) sizes = args[i + 1].split(',').map(Number);
const ptz = process.env.PTZ || 'build/ptz';
const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ptz-large-'));

function writeScan(file, n) {
  const side = Math.ceil(Math.sqrt(n));
  const header = `ply\nformat binary_little_endian 1.0\nelement vertex ${n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n`;
  const fd = fs.openSync(file, 'w');
  fs.writeSync(fd, header);
  const rows = 256;
  const buf = new Float32Array(rows * side * 3);
  let written = 0;
  for (let r0 = 0; r0 < side && written < n; r0 += rows) {
    let k = 0;
    for (let r = r0; r < Math.min(r0 + rows, side) && written + k / 3 < n; ++r)
      for (let c = 0; c < side && written + k / 3 < n; ++c) {
        const u = r / side, v = c / side;
        buf[k++] = u; buf[k++] = v; buf[k++] = 0.08 * Math.sin(9 * u) * Math.cos(7 * v) + 0.002 * Math.sin(200 * u * v);
      }
    fs.writeSync(fd, Buffer.from(buf.buffer, 0, k * 4));
    written += k / 3;
  }
  fs.closeSync(fd);
}

function timed(argv) {
  const r = spawnSync('/usr/bin/time', ['-v', ptz, ...argv], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`ptz ${argv.join(' ')} failed:\n${r.stderr}`);
  const rss = Number(/Maximum resident set size \(kbytes\): (\d+)/.exec(r.stderr)[1]) * 1024;
  const [, m, s] = /Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (?:\d+:)?(\d+):([\d.]+)/.exec(r.stderr);
  return { rss, seconds: Number(m) * 60 + Number(s), stderr: r.stderr };
}

const rows = [];
for (const millions of sizes) {
  const n = Math.round(millions * 1e6);
  const ply = path.join(dir, `scan-${millions}M.ply`), out = path.join(dir, `scan-${millions}M.ptz`);
  writeScan(ply, n);
  const enc = timed(['encode', ply, '-o', out, '-f', '-q']);
  const dec = timed(['decode', out, '--raw-grid', path.join(dir, 'grid.bin'), '-f', '-q']);
  const bytes = fs.statSync(out).size;
  rows.push({ points: n, bytes, bpp: (8 * bytes) / n, encodeSeconds: enc.seconds, encodeRssPerPoint: enc.rss / n,
    decodeSeconds: dec.seconds, decodeRssPerPoint: dec.rss / n });
  fs.rmSync(ply); if (!keep) fs.rmSync(out);
  console.error(`measured ${millions}M points`);
}
const base = rows[0];
const nlogn = (n) => n * Math.log2(n);
const lines = [
  'Times are the wall clock of the whole CLI run (read, encode, write), under `/usr/bin/time -v`.',
  '',
  '| points | bits/pt | encode s | encode Mpt/s | time / (N log N) vs first | encode peak B/pt | decode s | decode peak B/pt |',
  '|---:|---:|---:|---:|---:|---:|---:|---:|',
];
for (const r of rows)
  lines.push(`| ${r.points} | ${r.bpp.toFixed(2)} | ${r.encodeSeconds.toFixed(2)} | ${(r.points / r.encodeSeconds / 1e6).toFixed(2)} | ` +
    `${((r.encodeSeconds / nlogn(r.points)) / (base.encodeSeconds / nlogn(base.points))).toFixed(2)} | ` +
    `${r.encodeRssPerPoint.toFixed(0)} | ${r.decodeSeconds.toFixed(2)} | ${r.decodeRssPerPoint.toFixed(0)} |`);
fs.mkdirSync('test-artifacts', { recursive: true });
fs.writeFileSync('test-artifacts/large_scan.json', JSON.stringify(rows, null, 2));
if (!keep) fs.rmSync(dir, { recursive: true, force: true });
const report = formatReport('ptz on large synthetic regular scans', lines.join('\n'), { started });
console.log(report);
writeReport(reportFile(mdOut, 'large_scan', sizes.join(',') !== '1,4,16'), report);
