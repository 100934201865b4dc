include(Catch)
set(PTZ_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/test_api_limits.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_chunks.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_corrections.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_edge_graph.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_huge_pages.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_io.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_predictors_normals.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_range_coder.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_roundtrip.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_spanning_tree.cpp
)
# The tool's allocator runs under every test, except with the sanitizers, whose
# runtimes replace operator new themselves; nor can the tests that cap the address
# space (test_api_limits.cpp) run under them, whose shadow memory takes terabytes.
if(PTZ_SANITIZE)
  list(FILTER PTZ_TEST_SOURCES EXCLUDE REGEX "test_(huge_pages|api_limits)\\.cpp$")
else()
  list(APPEND PTZ_TEST_SOURCES ${CMAKE_SOURCE_DIR}/native/huge_pages.cpp)
endif()
# A ';' in a test's name splits it, in catch_discover_tests, into names that match
# no test and pass as empty runs (a test of test_chunks.cpp went unrun that way).
foreach(src ${PTZ_TEST_SOURCES})
  file(STRINGS ${src} bad_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad_names)
    message(FATAL_ERROR "${src}: a test name holds ';', which ctest would split: ${bad_names}")
  endif()
endforeach()
add_executable(ptz_tests ${PTZ_TEST_SOURCES})
target_link_libraries(ptz_tests PRIVATE ptz_encode ptz_io Catch2::Catch2WithMain)
target_include_directories(ptz_tests PRIVATE ${CMAKE_SOURCE_DIR}/codec/src)
target_compile_definitions(ptz_tests PRIVATE
  PTZ_SHARED_MODELS="${CMAKE_SOURCE_DIR}/../shared/models"
  PTZ_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PTZ_CLI="$<TARGET_FILE:ptz>"
  PTZ_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")
target_compile_options(ptz_tests PRIVATE ${PTZ_WARNINGS})
add_dependencies(ptz_tests ptz)
catch_discover_tests(ptz_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
