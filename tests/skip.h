// Tests that cannot run here, because the reference data in ../shared is absent or
// the check is one this user cannot make, say why and are reported as skipped,
// never as passed: ctest shows them in its summary (SKIP_RETURN_CODE, set in
// tests/CMakeLists.txt).
#pragma once
#include <string>

namespace ptz_test {

// Records that the running test case is skipped and prints why (a Catch warning).
// A run in which a test was skipped and none failed ends with the status that
// ctest reads as a skip (PTZ_SKIP_RETURN_CODE); ctest runs one test case a process.
void note_skip(const std::string& why);
int skips();  // how many test cases of this run were skipped

// Where the reference data is looked for: $PTZ_SHARED_DIR, else the folder the
// build was configured with (CMake's PTZ_SHARED_DIR, by default ../shared beside
// the repository).
std::string shared_root();

// The folder `sub` ("models", "lidar") of the reference data, or "" when it is absent.
std::string shared_dir(const std::string& sub);

// True, with the running test case noted as skipped, when shared_dir(sub) is absent.
bool skip_without_shared(const std::string& sub);

}  // namespace ptz_test

// Ends the running test case as skipped.
#define PTZ_SKIP(why)         \
  do {                        \
    ptz_test::note_skip(why); \
    return;                   \
  } while (0)

// Skips the running test case when the reference data's folder `sub` is absent.
#define PTZ_SKIP_WITHOUT_SHARED(sub)                \
  do {                                              \
    if (ptz_test::skip_without_shared(sub)) return; \
  } while (0)
