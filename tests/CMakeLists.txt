include(Catch)

# The reference data the tests read where it is present (models/, lidar/); the
# environment variable of the same name overrides it when they run.  A test whose
# folder of it is absent is reported as skipped (tests/skip.h), never as passed.
get_filename_component(default_shared_dir "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
set(PTZ_SHARED_DIR "${default_shared_dir}" CACHE PATH "The reference data the tests read (../shared)")
# The exit status of a skipped test, which ctest reports as such.
set(PTZ_SKIP_RETURN_CODE 4)

set(PTZ_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/test_api_limits.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_chunks.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_citizen.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_container.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_corrections.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_edge_graph.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_occupancy.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_io.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_predictors_normals.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_range_coder.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_roundtrip.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_spanning_tree.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_status.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_warmup_streams.cpp
)
set(PTZ_ALLOCATOR_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_huge_pages.cpp)
# The tests that cap the address space (test_api_limits.cpp) cannot run under the
# sanitizers, whose shadow memory takes terabytes; nor is the tool's allocator
# built there, since their runtimes replace operator new themselves.
if(PTZ_SANITIZE)
  list(FILTER PTZ_TEST_SOURCES EXCLUDE REGEX "test_api_limits\\.cpp$")
  set(PTZ_ALLOCATOR_TEST_SOURCES)
endif()
# A ';' in a test's name splits it, in catch_discover_tests, into names that match
# no test and pass as empty runs (a test of test_chunks.cpp went unrun that way).
foreach(src ${PTZ_TEST_SOURCES} ${PTZ_ALLOCATOR_TEST_SOURCES})
  file(STRINGS ${src} bad_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad_names)
    message(FATAL_ERROR "${src}: a test name holds ';', which ctest would split: ${bad_names}")
  endif()
endforeach()

# Catch's runner, whose exit status says when a test was skipped.
add_library(ptz_test_main OBJECT test_main.cpp)
target_link_libraries(ptz_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(ptz_test_main PRIVATE
  PTZ_SHARED_DIR="${PTZ_SHARED_DIR}"
  PTZ_SKIP_RETURN_CODE=${PTZ_SKIP_RETURN_CODE})
target_compile_options(ptz_test_main PRIVATE ${PTZ_WARNINGS})

# ptz_add_tests(TARGET SOURCES...): a Catch2 test executable, each of its test
# cases a ctest test.
function(ptz_add_tests target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE ptz_test_main)
  target_compile_options(${target} PRIVATE ${PTZ_WARNINGS})
  catch_discover_tests(${target} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES SKIP_RETURN_CODE ${PTZ_SKIP_RETURN_CODE})
endfunction()

# The library, the readers and the tool, on the standard allocator as the
# library's users have it.
ptz_add_tests(ptz_tests ${PTZ_TEST_SOURCES})
target_link_libraries(ptz_tests PRIVATE ptz_encode ptz_io)
target_include_directories(ptz_tests PRIVATE ${CMAKE_SOURCE_DIR}/codec/src)
target_compile_definitions(ptz_tests PRIVATE
  PTZ_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PTZ_CLI="$<TARGET_FILE:ptz>"
  PTZ_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions"
  PTZ_WARMUP_STREAMS="${CMAKE_SOURCE_DIR}/wasm/warmup")
add_dependencies(ptz_tests ptz)
if(PTZ_SANITIZE)
  target_compile_definitions(ptz_tests PRIVATE PTZ_SANITIZED=1)  # no address-space caps under them
endif()

# The tool's allocator (native/huge_pages.cpp), in a test executable of its own
# that links it; the tool itself runs on it in test_cli.cpp.
if(PTZ_ALLOCATOR_TEST_SOURCES)
  ptz_add_tests(ptz_allocator_tests ${PTZ_ALLOCATOR_TEST_SOURCES})
  target_link_libraries(ptz_allocator_tests PRIVATE ptz_huge_pages)
endif()
