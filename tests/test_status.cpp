// The public header's contract beside the calls: what a Status carries, how the
// tool turns it into an exit code, and the versions.  (Which call gives which code is tested where
// the call is: test_hostile.cpp, test_roundtrip.cpp, test_chunks.cpp,
// test_api_limits.cpp.)
#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include "../native/commands.h"
#include "container.h"
#include "ptz/ptz.h"
#include "test_util.h"

using ptz::Status;
using ptz::StatusCode;

TEST_CASE("status: an error always has a code other than ok, and a message", "[status]") {
  CHECK(Status::success().ok());
  CHECK(Status::success().code == StatusCode::ok);
  CHECK(Status::success().message.empty());
  const Status odd = Status::error(StatusCode::ok, "");
  CHECK_FALSE(odd.ok());
  CHECK(odd.code == StatusCode::internal);
  CHECK(odd.message == "error");
  const Status corrupt = Status::error(StatusCode::corrupt, "bad bytes");
  CHECK_FALSE(corrupt.ok());
  CHECK(corrupt.message == "bad bytes");
}

TEST_CASE("status: every code has its own name", "[status]") {
  CHECK(std::string(ptz::status_code_name(StatusCode::ok)) == "ok");
  CHECK(std::string(ptz::status_code_name(StatusCode::invalid_argument)) == "invalid_argument");
  CHECK(std::string(ptz::status_code_name(StatusCode::corrupt)) == "corrupt");
  CHECK(std::string(ptz::status_code_name(StatusCode::unsupported)) == "unsupported");
  CHECK(std::string(ptz::status_code_name(StatusCode::limit_exceeded)) == "limit_exceeded");
  CHECK(std::string(ptz::status_code_name(StatusCode::out_of_memory)) == "out_of_memory");
  CHECK(std::string(ptz::status_code_name(StatusCode::internal)) == "internal");
}

// The README's table: every failure of the codec is bad input (2), out of memory
// included, decided by its code rather than by its message.
TEST_CASE("status: the tool's exit code follows from the status code", "[status]") {
  CHECK(ptz::cli::exit_code(Status::success()) == ptz::cli::kOk);
  for (StatusCode c : {StatusCode::invalid_argument, StatusCode::corrupt, StatusCode::unsupported,
                       StatusCode::limit_exceeded, StatusCode::out_of_memory, StatusCode::internal}) {
    INFO(ptz::status_code_name(c));
    CHECK(ptz::cli::exit_code(Status::error(c, "out of memory")) == ptz::cli::kBadInput);
  }
  CHECK(ptz::cli::kBadInput == 2);
}

TEST_CASE("version: the library's text matches its numbers", "[status]") {
  CHECK(std::string(ptz::version()) == std::to_string(ptz::kVersionMajor) + "." + std::to_string(ptz::kVersionMinor) +
                                           "." + std::to_string(ptz::kVersionPatch));
}

TEST_CASE("version: the format version written is FORMAT.md's, and any minor version reads", "[status]") {
  std::ifstream spec(PTZ_TEST_DATA "/../../FORMAT.md");
  std::string title;
  REQUIRE(std::getline(spec, title));
  const std::string expected = "version " + std::to_string(ptz::kFormatMajor) + "." + std::to_string(ptz::kFormatMinor);
  INFO(title);
  CHECK(title.size() >= expected.size());
  CHECK(title.substr(title.size() - expected.size()) == expected);

  std::vector<uint8_t> f = ptz_test::encode_or_fail(ptz_test::wavy_grid(20, 20), ptz::Coder::axial);
  CHECK(f[4] == ptz::kFormatMajor);  // FORMAT.md 1.1: version_major, version_minor
  CHECK(f[5] == ptz::kFormatMinor);
  ptz::Header h;
  REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
  CHECK(h.version == ptz::kFormatMajor);
  // A later minor version only gives meaning to reserved fields and to values this
  // decoder rejects: it reads a file that uses neither.
  f[5] = uint8_t(ptz::kFormatMinor + 1);
  ptz::seal_checksums(f.data(), f.size());
  ptz::Cloud c;
  CHECK(ptz::decode(f.data(), f.size(), c).ok());
}

TEST_CASE("coders: the encoder's choice names a stored coder, or automatic", "[status]") {
  CHECK(std::string(ptz::coder_choice_name(ptz::CoderChoice::automatic)) == "auto");
  CHECK(std::string(ptz::coder_choice_name(ptz::CoderChoice::axial)) == "axial");
  CHECK(std::string(ptz::coder_choice_name(ptz::CoderChoice::radial)) == "radial");
  CHECK(std::string(ptz::coder_name(ptz::Coder::axial)) == "axial");
  CHECK(std::string(ptz::coder_name(ptz::Coder::radial)) == "radial");
  const ptz_test::Points p = ptz_test::wavy_grid(30, 20);
  for (ptz::Coder c : {ptz::Coder::axial, ptz::Coder::radial}) {
    const std::vector<uint8_t> f = ptz_test::encode_or_fail(p, ptz_test::only(c));
    ptz::Header h;
    REQUIRE(ptz::read_header(f.data(), f.size(), h).ok());
    CHECK(h.coder == c);
    CHECK(f[17] == uint8_t(c));  // FORMAT.md 1.1: the coder byte
  }
}
