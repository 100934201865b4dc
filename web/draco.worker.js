/* Draco point-cloud decoder worker for the speed comparison (classic worker).
 * Uses the draco3d WebAssembly decoder that three.js ships (examples/jsm/libs/draco/).
 *   {type: 'init', decoderPath}                  folder with draco_wasm_wrapper.js + draco_decoder.wasm
 *   {type: 'bench', id, buffer, runs, warmup} -> {type: 'bench', id, times, count}
 *   {type: 'decode', id, buffer}              -> {type: 'decode', id, positions, decodeMs}
 *   errors                                    -> {type: 'error', id, message}
 * Each timed run does what DRACOLoader's worker does per file: a new Decoder, decode,
 * positions as float32 copied out of wasm memory, everything destroyed.
 */
'use strict';

let decoderPath = null;
let modulePending = null;

function getModule() {
  if (modulePending) return modulePending;
  modulePending = (async () => {
    if (!decoderPath) throw new Error('worker not initialised (no decoder path)');
    const glue = new URL('draco_wasm_wrapper.js', decoderPath).href;
    try {
      importScripts(glue);
    } catch (e) {
      throw new Error(`cannot load the Draco decoder script ${glue}: ${e && e.message || e}`);
    }
    const response = await fetch(new URL('draco_decoder.wasm', decoderPath).href);
    if (!response.ok) throw new Error(`HTTP ${response.status} for draco_decoder.wasm`);
    const wasmBinary = await response.arrayBuffer();
    return new Promise((resolve) => {
      // The module object is promise-like; wrap it so resolve() does not try to adopt it.
      self.DracoDecoderModule({ wasmBinary, onModuleLoaded: (draco) => resolve({ draco }) });
    });
  })();
  modulePending.catch(() => { modulePending = null; });
  return modulePending;
}

function decodeOnce(draco, array) {
  const decoder = new draco.Decoder();
  let pc = null;
  try {
    const type = decoder.GetEncodedGeometryType(array);
    let status;
    if (type === draco.POINT_CLOUD) {
      pc = new draco.PointCloud();
      status = decoder.DecodeArrayToPointCloud(array, array.byteLength, pc);
    } else if (type === draco.TRIANGULAR_MESH) {
      pc = new draco.Mesh();
      status = decoder.DecodeArrayToMesh(array, array.byteLength, pc);
    } else {
      throw new Error('not a Draco file');
    }
    if (!status.ok() || pc.ptr === 0) throw new Error(`Draco decoding failed: ${status.error_msg()}`);
    const id = decoder.GetAttributeId(pc, draco.POSITION);
    if (id === -1) throw new Error('Draco file has no POSITION attribute');
    const attribute = decoder.GetAttribute(pc, id);
    const count = pc.num_points();
    const byteLength = count * 3 * 4;
    const ptr = draco._malloc(byteLength);
    decoder.GetAttributeDataArrayForAllPoints(pc, attribute, draco.DT_FLOAT32, byteLength, ptr);
    const positions = new Float32Array(draco.HEAPF32.buffer, ptr, count * 3).slice();
    draco._free(ptr);
    return positions;
  } finally {
    if (pc) draco.destroy(pc);
    draco.destroy(decoder);
  }
}

self.onmessage = async (event) => {
  const message = event.data || {};
  if (message.type === 'init') { decoderPath = message.decoderPath; return; }
  try {
    const { draco } = await getModule();
    const array = new Int8Array(message.buffer);
    if (message.type === 'decode') {
      const t0 = performance.now();
      const positions = decodeOnce(draco, array);
      self.postMessage({ type: 'decode', id: message.id, positions, decodeMs: performance.now() - t0 }, [positions.buffer]);
    } else if (message.type === 'bench') {
      const warmup = Math.max(0, message.warmup | 0), runs = Math.max(1, message.runs | 0);
      const times = [];
      let count = 0;
      for (let i = 0; i < warmup + runs; i++) {
        const t0 = performance.now();
        count = decodeOnce(draco, array).length / 3;
        if (i >= warmup) times.push(performance.now() - t0);
      }
      self.postMessage({ type: 'bench', id: message.id, times, count });
    } else {
      throw new Error(`unknown message type '${message.type}'`);
    }
  } catch (e) {
    self.postMessage({ type: 'error', id: message.id, message: String(e && e.message || e) });
  }
};
