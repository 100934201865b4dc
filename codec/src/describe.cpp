// The names of the public header's values, for messages and machine-readable
// output, and the version as text.
#include <string>

#include "ptz/ptz.h"

namespace ptz {

const char* version() {
  static const std::string text =
      std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." + std::to_string(kVersionPatch);
  return text.c_str();
}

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

}  // namespace ptz
