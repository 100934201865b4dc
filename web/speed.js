// Decode-speed page: for each model, fetch once, decode warmup + runs times in a worker,
// report the median.  ptz and (when NAME.drc exists next to NAME.ptz) Draco side by side.
//   ?models=a.ptz,b.ptz   (bare names resolve in ../models/out/; default: ../models/out/index.json)
//   ?runs=7 ?warmup=2 ?draco=0
// Results: <pre id="result"> and window.__speed (JSON); document.title 'done' | 'error'.
const params = new URLSearchParams(location.search);
const RUNS = Math.max(1, Number(params.get('runs')) || 7);
const WARMUP = Math.max(0, params.has('warmup') ? Number(params.get('warmup')) : 2);
const WITH_DRACO = params.get('draco') !== '0';
const MODELS_DIR = new URL('../models/out/', location.href);
const PTZ_DECODER_PATH = new URL('./lib/', import.meta.url).href;
const DRACO_DECODER_PATH = new URL('../node_modules/three/examples/jsm/libs/draco/', import.meta.url).href;

const $ = (id) => document.getElementById(id);
$('runs-desc').textContent = `${WARMUP} warm-up + ${RUNS} timed times`;

/** A worker with request/response by id. */
function rpcWorker(url, decoderPath) {
  const worker = new Worker(url);
  const pending = new Map();
  let nextId = 1;
  worker.onmessage = ({ data }) => {
    const p = pending.get(data.id);
    if (!p) return;
    pending.delete(data.id);
    if (data.type === 'error') p.reject(new Error(data.message));
    else p.resolve(data);
  };
  worker.onerror = (e) => {
    e.preventDefault();
    for (const p of pending.values()) p.reject(new Error(`worker ${url} failed: ${e.message || 'cannot load it'}`));
    pending.clear();
  };
  worker.postMessage({ type: 'init', decoderPath });
  return {
    call(message, transfer = []) {
      const id = nextId++;
      return new Promise((resolve, reject) => {
        pending.set(id, { resolve, reject });
        worker.postMessage({ ...message, id }, transfer);
      });
    },
    terminate: () => worker.terminate(),
  };
}

async function fetchBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`HTTP ${r.status} for ${url}`);
  return r.arrayBuffer();
}

async function exists(url) {
  try { return (await fetch(url, { method: 'HEAD' })).ok; } catch { return false; }
}

async function modelList() {
  if (params.has('models')) {
    return params.get('models').split(',').filter(Boolean).map((m) => {
      const url = new URL(m.includes('/') ? m : m.endsWith('.ptz') ? m : `${m}.ptz`, m.includes('/') ? location.href : MODELS_DIR);
      const name = url.pathname.split('/').pop().replace(/\.ptz$/, '');
      // NAME.drc beside NAME.ptz only: another name has no Draco twin to look for.
      let drcUrl = null;
      if (/\.ptz$/i.test(url.pathname)) {
        const drc = new URL(url.href);
        drc.pathname = drc.pathname.replace(/\.ptz$/i, '.drc');
        drcUrl = drc.href;
      }
      return { name, url: url.href, drcUrl, probeDrc: true };
    });
  }
  const index = await (await fetch(new URL('index.json', MODELS_DIR))).json().catch(() => null);
  if (!index?.models?.length) throw new Error('no model list: models/out/index.json is missing or empty (run sh models/build.sh), or pass ?models=');
  return index.models.map((m) => ({
    name: m.name, url: new URL(m.file, MODELS_DIR).href, indexPoints: m.points,
    drcUrl: m.drc ? new URL(m.drc, MODELS_DIR).href : null,
  }));
}

function median(xs) {
  const s = [...xs].sort((a, b) => a - b), m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

function summary(bytes, count, times) {
  const medianMs = median(times);
  return {
    bytes, points: count, bpp: +(bytes * 8 / count).toFixed(3),
    medianMs: +medianMs.toFixed(3), minMs: +Math.min(...times).toFixed(3),
    mpps: +(count / medianMs / 1000).toFixed(2), times: times.map((t) => +t.toFixed(3)),
  };
}

const fmt = (x, d = 2) => (x === undefined || x === null ? '–' : Number(x).toFixed(d));
function addRow(r) {
  const tr = document.createElement('tr');
  if (r.error) tr.className = 'err';
  const cells = [
    [r.name], [r.points?.toLocaleString('en-US') ?? '–', 'num'],
    [r.ptz?.bytes?.toLocaleString('en-US') ?? (r.error || '–'), 'num sep'], [fmt(r.ptz?.bpp), 'num'],
    [fmt(r.ptz?.medianMs), 'num'], [fmt(r.ptz?.mpps, 1), 'num'],
    // Draco column group
    [r.draco?.bytes?.toLocaleString('en-US') ?? (r.draco?.error ? 'error' : '–'), 'num sep'], [fmt(r.draco?.bpp), 'num'],
    [fmt(r.draco?.medianMs), 'num'], [fmt(r.draco?.mpps, 1), 'num'],
    [r.speedup ? `${fmt(r.speedup, 2)}×` : '–', 'num'],
  ];
  for (const [text, cls] of cells) {
    const td = document.createElement('td');
    td.textContent = text;
    if (cls) td.className = cls;
    if (text === 'error' && r.draco?.error) td.title = r.draco.error;
    tr.appendChild(td);
  }
  $('rows').appendChild(tr);
}

async function main() {
  const result = {
    runs: RUNS, warmup: WARMUP, userAgent: navigator.userAgent, crossOriginIsolated: self.crossOriginIsolated,
    hardwareConcurrency: navigator.hardwareConcurrency, models: [],
  };
  window.__speed = result;
  const ptz = rpcWorker(new URL('./ptz.worker.js', import.meta.url), PTZ_DECODER_PATH);
  const draco = WITH_DRACO ? rpcWorker(new URL('./draco.worker.js', import.meta.url), DRACO_DECODER_PATH) : null;
  let failures = 0;
  try {
    const models = await modelList();
    for (const [i, m] of models.entries()) {
      $('status').textContent = `decoding ${m.name} (${i + 1}/${models.length})…`;
      const row = { name: m.name, file: m.url };
      try {
        const buffer = await fetchBytes(m.url);
        const bytes = buffer.byteLength;
        const r = await ptz.call({ type: 'bench', buffer, runs: RUNS, warmup: WARMUP }, [buffer]);
        row.points = r.count;
        row.ptz = summary(bytes, r.count, r.times);
        if (m.indexPoints !== undefined && m.indexPoints !== r.count) {
          throw new Error(`decoded ${r.count} points, index.json says ${m.indexPoints}`);
        }
      } catch (e) {
        row.error = String(e.message || e);
        failures++;
      }
      // Draco side by side (optional: a missing or failing .drc never fails the page).
      if (draco && m.drcUrl && (!m.probeDrc || await exists(m.drcUrl))) {
        try {
          const buffer = await fetchBytes(m.drcUrl);
          const bytes = buffer.byteLength;
          const r = await draco.call({ type: 'bench', buffer, runs: RUNS, warmup: WARMUP }, [buffer]);
          row.draco = summary(bytes, r.count, r.times);
          if (row.ptz) row.speedup = +(row.draco.medianMs / row.ptz.medianMs).toFixed(3);
        } catch (e) {
          row.draco = { error: String(e.message || e) };
        }
      }
      result.models.push(row);
      addRow(row);
    }
    const total = result.models.filter((r) => r.ptz);
    const points = total.reduce((s, r) => s + r.points, 0), ms = total.reduce((s, r) => s + r.ptz.medianMs, 0);
    result.totalMpps = ms > 0 ? +(points / ms / 1000).toFixed(2) : null;
    $('status').textContent = `${result.models.length} models, ${failures} failed; ptz overall ${fmt(result.totalMpps, 1)} M points/s`;
    if (failures) throw new Error(`${failures} model(s) failed to decode`);
    $('result').textContent = JSON.stringify(result, null, 2);
    document.title = 'done';
  } catch (e) {
    result.error = String(e.message || e);
    $('error').textContent = result.error;
    $('error').classList.add('shown');
    $('result').textContent = JSON.stringify(result, null, 2);
    document.title = 'error';
  } finally {
    ptz.terminate();
    draco?.terminate();
  }
}

main();
