#!/usr/bin/env node
// Synthetic "scans" for tests and benchmarks, written as ascii PLY into models/src/.
// Deterministic (a fixed-seed generator), so every run writes the same bytes.
//
//   node models/generate.mjs [OUT_DIR]
//
//   synth-wavy-sheet.ply   range-scanner-like regular grid over a wavy height field (120000 points)
//   synth-sphere-latlong.ply  a sphere sampled on a latitude-longitude grid; the poles repeat
//                             the same point, so the file has exact duplicates (65160 points)
//   synth-two-parts.ply    two small scanned patches ten patch-widths apart: a forest of two trees
//   synth-line.ply         points on a straight line (degenerate: zero extent on two axes)
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const outDir = path.resolve(process.argv[2] || path.join(here, 'src'));

function rng(seed) {               // mulberry32
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function writePly(name, pts, comment) {
  const lines = [
    'ply', 'format ascii 1.0', `comment ${comment}`, `element vertex ${pts.length / 3}`,
    'property double x', 'property double y', 'property double z', 'end_header',
  ];
  for (let i = 0; i < pts.length; i += 3) {
    lines.push(`${+pts[i].toFixed(7)} ${+pts[i + 1].toFixed(7)} ${+pts[i + 2].toFixed(7)}`);
  }
  const file = path.join(outDir, name);
  fs.writeFileSync(file, lines.join('\n') + '\n');
  console.log(`generate: ${file} (${pts.length / 3} points)`);
}

function wavySheet() {
  const r = rng(1), pts = [];
  const nx = 400, ny = 300;
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      const x = (i / (nx - 1)) * 4 - 2, y = (j / (ny - 1)) * 3 - 1.5;
      const z = 0.25 * Math.sin(2.2 * x) * Math.cos(1.7 * y) + 0.1 * Math.sin(5 * x + 3 * y);
      pts.push(x, y, z + (r() - 0.5) * 2e-4);   // scanner noise well below the 12-bit step
    }
  }
  writePly('synth-wavy-sheet.ply', pts, 'ptz synthetic: regular scan grid over a wavy height field, z up');
}

function sphereLatLong() {
  const pts = [];
  const nLat = 181, nLon = 360;              // latitude rows include both poles
  for (let a = 0; a < nLat; a++) {
    const theta = (a / (nLat - 1)) * Math.PI;
    for (let b = 0; b < nLon; b++) {
      const phi = (b / nLon) * 2 * Math.PI;
      const s = Math.sin(theta);
      pts.push(s * Math.cos(phi), Math.cos(theta), s * Math.sin(phi));
    }
  }
  // Rows at the poles (a = 0 and a = nLat - 1) are nLon copies of one point each.
  writePly('synth-sphere-latlong.ply', pts.slice(0, 3 * nLat * nLon), 'ptz synthetic: unit sphere on a 1-degree lat-long grid, y up; poles duplicated');
}

function twoParts() {
  const r = rng(2), pts = [];
  const patch = (cx, cy, cz) => {
    for (let j = 0; j < 120; j++) {
      for (let i = 0; i < 120; i++) {
        const x = i / 119 - 0.5, y = j / 119 - 0.5;
        pts.push(cx + x, cy + y, cz + 0.15 * Math.cos(3 * x) * Math.cos(3 * y) + (r() - 0.5) * 1e-4);
      }
    }
  };
  patch(0, 0, 0);
  patch(10, 2.5, 0.4);
  writePly('synth-two-parts.ply', pts, 'ptz synthetic: two scanned patches 10 units apart (two parts)');
}

function line() {
  const pts = [];
  for (let i = 0; i < 5000; i++) pts.push(i * 0.01, 0, 0);
  writePly('synth-line.ply', pts, 'ptz synthetic: 5000 collinear points');
}

fs.mkdirSync(outDir, { recursive: true });
wavySheet();
sphereLatLong();
twoParts();
line();
