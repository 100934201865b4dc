// The names of the public header's values, for messages and machine-readable
// output, and the version as text.
#include "ptz/ptz.h"

namespace ptz {
namespace {

// "major.minor.patch", written at compile time (no formatting code in the
// WebAssembly module).
struct VersionText {
  char text[24] = {};
};
constexpr VersionText version_text() {
  VersionText v;
  int at = 0;
  for (int part : {kVersionMajor, kVersionMinor, kVersionPatch}) {
    if (at) v.text[at++] = '.';
    char digits[8] = {};
    int n = 0;
    do {
      digits[n++] = char('0' + part % 10);
      part /= 10;
    } while (part);
    while (n) v.text[at++] = digits[--n];
  }
  return v;
}
constexpr VersionText kVersionText = version_text();

}  // namespace

const char* version() { return kVersionText.text; }

const char* status_code_name(StatusCode code) {
  switch (code) {
    case StatusCode::ok: return "ok";
    case StatusCode::invalid_argument: return "invalid_argument";
    case StatusCode::corrupt: return "corrupt";
    case StatusCode::unsupported: return "unsupported";
    case StatusCode::limit_exceeded: return "limit_exceeded";
    case StatusCode::out_of_memory: return "out_of_memory";
    case StatusCode::internal: return "internal";
  }
  return "unknown";
}

const char* coder_name(Coder c) {
  switch (c) {
    case Coder::axial: return "axial";
    case Coder::radial: return "radial";
  }
  return "unknown";
}

const char* coder_choice_name(CoderChoice c) {
  switch (c) {
    case CoderChoice::automatic: return "auto";
    case CoderChoice::axial: return "axial";
    case CoderChoice::radial: return "radial";
  }
  return "unknown";
}

const char* attribute_kind_name(AttributeKind kind) {
  switch (kind) {
    case AttributeKind::colour: return "colour";
    case AttributeKind::intensity: return "intensity";
  }
  return "unknown";
}

int attribute_components(AttributeKind kind) { return kind == AttributeKind::colour ? 3 : 1; }

const char* geometry_coder_name(GeometryCoder c) {
  switch (c) {
    case GeometryCoder::tree: return "tree";
    case GeometryCoder::occupancy: return "occupancy";
  }
  return "unknown";
}

const char* geometry_choice_name(GeometryChoice c) {
  switch (c) {
    case GeometryChoice::automatic: return "auto";
    case GeometryChoice::tree: return "tree";
    case GeometryChoice::occupancy: return "occupancy";
  }
  return "unknown";
}

}  // namespace ptz
