// ptz viewer: fetch or drop a .ptz file, decode it in a worker (PTZLoader), draw round splats.
//
// URL parameters: ?src=URL (default: the demo bunny scan), ?size=F (point size factor,
// 0.25 to 4, the slider's range),
// When the demo models' index (models/out/index.json, written by models/build.sh) can be
// fetched, a picker lists them; picking one loads it and puts it in the URL (?src=).
// ?up=auto|x|y|z (height axis for the colormap and the orbit), ?test (add litPixels to __ptz).
// ?edl=0 turns off the eye-dome lighting (the depth-edge shading of Potree and CloudCompare).
// For tests: window.__ptz holds the state of the last load, document.title is
// 'loading' | 'done' | 'error', window.__ptzLoad(url) loads another file, and
// window.__ptzPixels() draws and returns the canvas's RGBA bytes.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PTZLoader } from './PTZLoader.js';

const DEFAULT_SRC = '../models/out/bunny-scan00.ptz';
const MODEL_INDEX = '../models/out/index.json';
const BACKGROUND = new THREE.Color(0x101418);

const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);
const canvas = $('view');

// Without WebGL (disabled, or no GPU process) the page says so instead of staying blank.
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
} catch (e) {
  showError(`This browser cannot draw WebGL here: ${e && e.message || e}`);  // a hoisted declaration below
  document.title = 'error';
  throw e;
}
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
renderer.setClearColor(BACKGROUND, 1);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
const controls = new OrbitControls(camera, canvas);
controls.addEventListener('change', render);

// One file at a time, but a file of several chunks (over a million points) is
// spread over up to four workers, one per core.  The first starts now, so that it
// has loaded and warmed up the decoder by the time the first file has downloaded.
const loader = new PTZLoader().setWorkerLimit(Math.max(1, Math.min(4, navigator.hardwareConcurrency || 1))).preload();

// Round splats with a world-space diameter, attenuated by perspective, coloured by height.
const material = new THREE.ShaderMaterial({
  uniforms: {
    pointSize: { value: 1 },        // world units
    pixelScale: { value: 1 },       // drawing-buffer pixels per world unit at distance 1
    upAxis: { value: new THREE.Vector3(0, 1, 0) },
    heightRange: { value: new THREE.Vector2(0, 1) },
  },
  vertexShader: /* glsl */ `
    uniform float pointSize;
    uniform float pixelScale;
    uniform vec3 upAxis;
    uniform vec2 heightRange;
    varying vec3 vColor;

    // Turbo colormap, polynomial fit (Mikhailov 2019).
    vec3 turbo(float x) {
      const vec4 kR4 = vec4(0.13572138, 4.61539260, -42.66032258, 132.13108234);
      const vec4 kG4 = vec4(0.09140261, 2.19418839, 4.84296658, -14.18503333);
      const vec4 kB4 = vec4(0.10667330, 12.64194608, -60.58204836, 110.36276771);
      const vec2 kR2 = vec2(-152.94239396, 59.28637943);
      const vec2 kG2 = vec2(4.27729857, 2.82956604);
      const vec2 kB2 = vec2(-89.90310912, 27.34824973);
      x = clamp(x, 0.0, 1.0);
      vec4 v4 = vec4(1.0, x, x * x, x * x * x);
      vec2 v2 = v4.zw * v4.z;
      return vec3(dot(v4, kR4) + dot(v2, kR2), dot(v4, kG4) + dot(v2, kG2), dot(v4, kB4) + dot(v2, kB2));
    }

    void main() {
      vec4 mvPosition = modelViewMatrix * vec4(position, 1.0);
      gl_Position = projectionMatrix * mvPosition;
      gl_PointSize = clamp(pointSize * pixelScale / max(-mvPosition.z, 1e-6), 1.0, 96.0);
      float h = (dot(position, upAxis) - heightRange.x) / max(heightRange.y - heightRange.x, 1e-30);
      vColor = turbo(0.05 + 0.9 * h);
    }`,
  fragmentShader: /* glsl */ `
    varying vec3 vColor;
    void main() {
      vec2 c = gl_PointCoord * 2.0 - 1.0;
      float r2 = dot(c, c);
      if (r2 > 1.0) discard;
      // Shade the splat as a small sphere lit from the upper left.
      vec3 n = vec3(c.x, -c.y, sqrt(1.0 - r2));
      float diffuse = max(dot(n, normalize(vec3(-0.45, 0.55, 0.7))), 0.0);
      gl_FragColor = vec4(vColor * (0.3 + 0.8 * diffuse), 1.0);
    }`,
});

let points = null;
// The cloud on screen goes, and its geometry's GPU buffers with it.
function clearPoints() {
  if (!points) return;
  scene.remove(points);
  points.geometry.dispose();
  points = null;
}
let baseSize = 1;
let generation = 0;
const state = { state: 'idle' };
window.__ptz = state;

// Eye-dome lighting (Boucheny 2009, as Potree and CloudCompare draw scans): the splats
// are drawn into a target with a depth texture, then each pixel is darkened by how
// far it lies behind its neighbours, in log depth (so the shading does not depend on
// the scan's scale or distance).  A point cloud has no normals to light it by; this
// brings out its silhouettes, folds and the steps between parts, at the cost of one
// screen pass.  Background pixels are left as they are.
const edl = {
  enabled: params.get('edl') !== '0',
  target: null,
  scene: new THREE.Scene(),
  camera: new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1),
  material: new THREE.ShaderMaterial({
    uniforms: {
      tColor: { value: null },
      tDepth: { value: null },
      near: { value: 0.1 },
      far: { value: 100 },
      texel: { value: new THREE.Vector2(1, 1) },   // one drawing-buffer pixel in uv
      radius: { value: 1.4 },                       // neighbour distance in pixels (Potree's default)
      strength: { value: 1.0 },
      // The clear colour as the canvas shows it: a target stores it converted to
      // linear, while the splats' colours are written as they are.
      background: { value: new THREE.Vector3(...[16, 8, 0].map((b) => ((BACKGROUND.getHex() >> b) & 255) / 255)) },
    },
    depthTest: false,
    depthWrite: false,
    vertexShader: /* glsl */ `
      varying vec2 vUv;
      void main() { vUv = uv; gl_Position = vec4(position.xy, 0.0, 1.0); }`,
    fragmentShader: /* glsl */ `
      uniform sampler2D tColor;
      uniform sampler2D tDepth;
      uniform float near, far, radius, strength;
      uniform vec2 texel;
      uniform vec3 background;
      varying vec2 vUv;
      // log2 of the view distance; a cleared pixel (depth 1) has none.
      float logDepth(float d) { return log2(near * far / (far - d * (far - near))); }
      void main() {
        vec4 c = texture2D(tColor, vUv);
        float d = texture2D(tDepth, vUv).x;
        if (d >= 1.0) { gl_FragColor = vec4(background, 1.0); return; }
        float here = logDepth(d), sum = 0.0;
        for (int i = 0; i < 8; i++) {
          float a = float(i) * 0.78539816;   // eight neighbours on a circle
          float nd = texture2D(tDepth, vUv + radius * texel * vec2(cos(a), sin(a))).x;
          // A neighbour in the background counts as far behind: no shade from it.
          if (nd < 1.0) sum += max(0.0, here - logDepth(nd));
        }
        gl_FragColor = vec4(c.rgb * exp(-300.0 * strength * sum / 8.0), c.a);
      }`,
  }),
};
edl.scene.add(new THREE.Mesh(new THREE.PlaneGeometry(2, 2), edl.material));

function render() {
  if (!edl.enabled || !edl.target) {
    renderer.setRenderTarget(null);
    renderer.render(scene, camera);
    return;
  }
  renderer.setRenderTarget(edl.target);
  renderer.render(scene, camera);
  renderer.setRenderTarget(null);
  const u = edl.material.uniforms;
  u.near.value = camera.near;
  u.far.value = camera.far;
  renderer.render(edl.scene, edl.camera);
}

// The eye-dome target at the drawing buffer's size (colour as drawn, and the depth).
function resizeEdlTarget() {
  const size = renderer.getDrawingBufferSize(new THREE.Vector2());
  if (edl.target && edl.target.width === size.x && edl.target.height === size.y) return;
  edl.target?.dispose();
  edl.target = new THREE.WebGLRenderTarget(size.x, size.y, {
    minFilter: THREE.NearestFilter, magFilter: THREE.NearestFilter, depthBuffer: true,
    depthTexture: new THREE.DepthTexture(size.x, size.y, THREE.UnsignedIntType),
  });
  const u = edl.material.uniforms;
  u.tColor.value = edl.target.texture;
  u.tDepth.value = edl.target.depthTexture;
  u.texel.value.set(1 / size.x, 1 / size.y);
}

function resize() {
  const w = canvas.clientWidth || window.innerWidth, h = canvas.clientHeight || window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  const fov = THREE.MathUtils.degToRad(camera.fov);
  material.uniforms.pixelScale.value = renderer.getDrawingBufferSize(new THREE.Vector2()).y / (2 * Math.tan(fov / 2));
  resizeEdlTarget();
  render();
}
window.addEventListener('resize', resize);

$('edl').checked = edl.enabled;
$('edl').addEventListener('change', (e) => { edl.enabled = e.target.checked; render(); });

function sizeFactor() {
  return 2 ** Number($('size').value);
}

function applyPointSize() {
  material.uniforms.pointSize.value = baseSize * sizeFactor();
  render();
}
$('size').addEventListener('input', applyPointSize);
if (params.has('size')) $('size').value = String(Math.log2(Math.max(Number(params.get('size')) || 1, 1e-3)));

function chooseUp(box, origin) {
  const mode = $('up').value;
  if (mode !== 'auto') return mode;
  const d = box.getSize(new THREE.Vector3());
  // Georeferenced (UTM, ECEF: large origin) or flat and wide (terrain, a floor): z is up.
  // Otherwise scans are mostly y-up (the Stanford convention).
  const georeferenced = Math.max(...origin.map(Math.abs)) > 1e5;
  return georeferenced || d.z < 0.25 * Math.min(d.x, d.y) ? 'z' : 'y';
}
if (['auto', 'x', 'y', 'z'].includes(params.get('up'))) $('up').value = params.get('up');
$('up').addEventListener('change', () => { if (points) frame(points.geometry); });

function frame(geometry) {
  const box = geometry.boundingBox, sphere = geometry.boundingSphere;
  const up = chooseUp(box, geometry.userData.ptz.origin);
  const upVec = new THREE.Vector3(up === 'x' ? 1 : 0, up === 'y' ? 1 : 0, up === 'z' ? 1 : 0);
  material.uniforms.upAxis.value.copy(upVec);
  material.uniforms.heightRange.value.set(box.min.dot(upVec), box.max.dot(upVec));

  // Splat diameter from the mean spacing of N points on a surface about as large as the box's faces.
  const d = box.getSize(new THREE.Vector3());
  const area = Math.max(d.x * d.y + d.y * d.z + d.z * d.x, 1e-30);
  const n = Math.max(geometry.attributes.position.count, 1);
  // Points on a line (zero area) fall back to their spacing along the diagonal.
  baseSize = 1.3 * Math.max(Math.sqrt(area / n), d.length() / n);
  material.uniforms.pointSize.value = baseSize * sizeFactor();

  const radius = Math.max(sphere.radius, 1e-9);
  const dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov) / 2) * 1.05;
  const front = up === 'z' ? new THREE.Vector3(0, -1, 0) : new THREE.Vector3(0, 0, 1);
  const elevation = up === 'z' ? 0.6 : 0.35;   // look down on terrain a little more
  const dir = front.clone().multiplyScalar(Math.cos(elevation)).addScaledVector(upVec, Math.sin(elevation)).normalize();
  camera.up.copy(upVec);
  camera.near = radius / 100;
  camera.far = dist + radius * 60;   // beyond controls.maxDistance
  camera.position.copy(sphere.center).addScaledVector(dir, dist);
  camera.updateProjectionMatrix();
  controls.target.copy(sphere.center);
  controls.minDistance = radius * 0.01;
  controls.maxDistance = radius * 50;
  controls.update();
  render();
}

// The drawing buffer's RGBA bytes, just drawn (in the same task as render, as the recipe advises).
function readPixels() {
  render();
  const gl = renderer.getContext();
  const px = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
  gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return px;
}
window.__ptzPixels = readPixels;

// Counts pixels that are not background.
function countLitPixels() {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = readPixels();
  const hex = BACKGROUND.getHex();   // sRGB, as stored in the drawing buffer
  const br = hex >> 16, bg = (hex >> 8) & 255, bb = hex & 255;
  let lit = 0;
  for (let i = 0; i < px.length; i += 4) {
    if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bg) + Math.abs(px[i + 2] - bb) > 24) lit++;
  }
  return { litPixels: lit, totalPixels: w * h };
}
window.__ptzLitPixels = countLitPixels;

function fmtBytes(b) {
  return b >= 1 << 20 ? `${(b / (1 << 20)).toFixed(2)} MiB` : b >= 1024 ? `${(b / 1024).toFixed(1)} KiB` : `${b} B`;
}

function showStats(s) {
  $('s-points').textContent = s.points?.toLocaleString('en-US') ?? '–';
  $('s-bytes').textContent = s.bytes !== undefined ? `${fmtBytes(s.bytes)} (${s.bytes.toLocaleString('en-US')} B)` : '–';
  $('s-bpp').textContent = s.bpp !== undefined ? s.bpp.toFixed(2) : '–';
  $('s-bits').textContent = s.bits !== undefined ? `${s.bits} bits, step ${s.step.toPrecision(3)}` : '–';
  $('s-download').textContent = s.downloadMs !== undefined ? `${s.downloadMs.toFixed(1)} ms` : '–';
  $('s-decode').textContent = s.decodeMs === undefined ? '–'
    : `${s.decodeMs.toFixed(1)} ms${s.workers > 1 ? `, ${s.workers} workers side by side` : ''}`;
  $('s-speed').textContent = s.mpps !== undefined ? `${s.mpps.toFixed(1)} M points/s` : '–';
}

function showError(message) {
  const el = $('error');
  el.textContent = message;
  el.classList.toggle('shown', !!message);
  document.body.classList.toggle('has-error', !!message);
}

function setState(next) {
  for (const k of Object.keys(state)) delete state[k];
  Object.assign(state, next);
  document.title = next.state;
}

/** Decodes and shows a file. `source` is a URL string or a File/Blob. Resolves to window.__ptz. */
async function load(source) {
  const gen = ++generation;
  const name = typeof source === 'string' ? source : source.name || 'file';
  setState({ state: 'loading', src: name });
  showPicked(name);
  showError('');
  $('name').textContent = name.split('/').pop();
  try {
    const t0 = performance.now();
    let buffer;
    if (typeof source === 'string') {
      const response = await fetch(source);
      if (!response.ok) throw new Error(`HTTP ${response.status} ${response.statusText} for ${source}`);
      buffer = await response.arrayBuffer();
    } else {
      buffer = await source.arrayBuffer();
    }
    const downloadMs = performance.now() - t0;
    const bytes = buffer.byteLength;

    const t1 = performance.now();
    const geometry = await loader.parseAsync(buffer);
    const totalDecodeMs = performance.now() - t1;
    if (gen !== generation) { geometry.dispose(); return state; }   // a newer load won

    clearPoints();
    points = new THREE.Points(geometry, material);
    scene.add(points);
    frame(geometry);

    const info = geometry.userData.ptz;
    const count = geometry.attributes.position.count;
    const result = {
      state: 'done', src: name, points: count, bytes, bpp: count ? (bytes * 8) / count : 0,
      bits: info.bits, step: info.step, origin: info.origin, parts: info.parts, uniquePoints: info.uniquePoints,
      downloadMs, decodeMs: info.decodeMs, copyMs: info.copyMs, roundTripMs: totalDecodeMs, workers: info.workers,
      mpps: info.decodeMs > 0 ? count / info.decodeMs / 1000 : undefined,
      glRenderer: glRendererName(),
      // Reading the pixels back stalls the GPU: only for tests (?test) or on demand (__ptzLitPixels()).
      ...(params.has('test') ? countLitPixels() : {}),
    };
    showStats(result);
    setState(result);
  } catch (e) {
    if (gen !== generation) return state;
    const message = String(e && e.message || e);
    console.warn('ptz viewer:', message);   // a warning, not an error: bad input is an expected outcome
    // The previous cloud goes: left on screen it would pass for the file that failed.
    if (points) { clearPoints(); render(); }
    showError(message);
    showStats({});
    setState({ state: 'error', src: name, error: message });
  }
  return state;
}
window.__ptzLoad = load;

function glRendererName() {
  const gl = renderer.getContext();
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
}

// File input and drag and drop.
$('file').addEventListener('change', (e) => { if (e.target.files[0]) load(e.target.files[0]); });
window.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); });
window.addEventListener('dragleave', (e) => { if (!e.relatedTarget) document.body.classList.remove('dragging'); });
window.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  const file = e.dataTransfer?.files?.[0];
  if (file) load(file);
});

// The demo models' picker.  Without the index (the viewer served on its own, as an
// embedder might) the picker stays hidden and nothing else changes.
async function listModels() {
  let models;
  try {
    const response = await fetch(MODEL_INDEX);
    if (!response.ok) return;
    ({ models } = await response.json());
  } catch {
    return;
  }
  if (!Array.isArray(models) || models.length === 0) return;
  const select = $('model');
  const other = document.createElement('option');
  other.value = '';
  other.textContent = 'other file';
  select.append(other);
  for (const m of models) {
    const option = document.createElement('option');
    option.value = `../models/out/${m.file}`;
    option.textContent = `${m.name} (${Number(m.points).toLocaleString('en-US')} points)`;
    select.append(option);
  }
  showPicked(state.src);
  document.body.classList.add('has-models');
}
// Shows the loaded file in the picker ('other file' when it is not a demo model).
function showPicked(src) {
  const select = $('model');
  select.value = [...select.options].some((o) => o.value && o.value === src) ? src : '';
}
$('model').addEventListener('change', (e) => {
  const src = e.target.value;
  if (!src) return;
  const url = new URL(location.href);
  url.searchParams.set('src', src);
  history.replaceState(null, '', url);
  load(src);
});

resize();
load(params.get('src') || DEFAULT_SRC);
listModels();
