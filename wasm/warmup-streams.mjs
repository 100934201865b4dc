#!/usr/bin/env node
// The WebAssembly decoder's warm-up streams (bindings.cpp, warmUp()).
//
// A browser compiles WebAssembly lazily with a fast baseline compiler and swaps in
// optimised code only for later calls of a function that has run a while, so the
// first file a page decodes runs much slower than the next (bench/first_decode.mjs).
// The worker therefore decodes a small scan a few times as soon as it starts, while
// the real file downloads.  That scan is made here: a 48 x 48 grid over a gentle wave
// (2,304 points, a regular "range scan"), encoded by the native tool with each coder.
//
// The streams are committed (wasm/warmup/), so that the WebAssembly build needs
// emscripten alone: wasm/CMakeLists.txt turns them into C arrays, and a native test
// (tests/test_warmup_streams.cpp) checks that the encoder still makes them byte for
// byte.  Run this after a change of the format or of the encoder's output:
//
//   node wasm/warmup-streams.mjs PTZ_BINARY     -> wasm/warmup/warmup.xyz, warmup-{axial,radial}.ptz
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const [ptz] = process.argv.slice(2);
if (!ptz) {
  console.error('usage: node wasm/warmup-streams.mjs PTZ_BINARY');
  process.exit(2);
}
const outDir = path.join(path.dirname(fileURLToPath(import.meta.url)), 'warmup');
fs.mkdirSync(outDir, { recursive: true });

const n = 48;
const lines = [];
for (let i = 0; i < n; i++) {
  for (let j = 0; j < n; j++) {
    const x = i / n, y = j / n;
    lines.push(`${x.toFixed(6)} ${y.toFixed(6)} ${(0.05 * Math.sin(6 * x) * Math.cos(5 * y)).toFixed(6)}`);
  }
}
const cloud = path.join(outDir, 'warmup.xyz');
fs.writeFileSync(cloud, lines.join('\n') + '\n');

// The same command as the test's (tests/test_warmup_streams.cpp).
for (const coder of ['axial', 'radial']) {
  const file = path.join(outDir, `warmup-${coder}.ptz`);
  execFileSync(ptz, ['encode', '-q', '-f', '--coder', coder, cloud, '-o', file], { stdio: 'inherit' });
  console.log(`${file}: ${fs.statSync(file).size} bytes`);
}
