// Appended to the Emscripten glue (--post-js).  The embind functions report failure
// as an {error} object because the decoder is built without C++ exceptions; this
// is the plain JS API on top: a corrupt file throws an Error with the codec's
// message, and the positions come back as a Float32Array of their own (copied out
// of wasm memory once, after which the wasm side is released).
Module['decodeOrThrow'] = function (bytes) {
  var r = Module['decode'](bytes);
  if (r.error !== undefined) {
    Module['release']();
    throw new Error('ptz: ' + r.error);
  }
  r.positions = r.positions.slice();
  Module['release']();
  return r;
};
