# Two libraries keep the WebAssembly decoder lean: ptz_decode holds only what a
# decoder needs; ptz_encode adds the graph, the tree construction and nanoflann.
set(PTZ_DECODE_SOURCES
  src/byte_io.cpp
  src/checksum.cpp
  src/container.cpp
  src/corrections.cpp
  src/decoder.cpp
  src/occupancy_decoder.cpp
  src/occupancy_levels.cpp
  src/describe.cpp
  src/predictors.cpp
  src/quantize.cpp
  src/range_coder.cpp
  src/symbol_stream.cpp
)
set(PTZ_ENCODE_SOURCES
  src/chunking.cpp
  src/duplicates.cpp
  src/edge_graph.cpp
  src/encode_limits.cpp
  src/encoder.cpp
  src/geometry_choice.cpp
  src/knn.cpp
  src/morton_order.cpp
  src/occupancy_encoder.cpp
  src/rate.cpp
  src/spanning_tree.cpp
  src/stream_writer.cpp
  src/tree_search.cpp
)

# The library's version is the public header's (ptz::kVersionMajor...): the project's
# must say the same.
file(STRINGS include/ptz/ptz.h PTZ_VERSION_LINE REGEX "constexpr int kVersionMajor")
string(REGEX REPLACE ".*kVersionMajor = ([0-9]+), kVersionMinor = ([0-9]+), kVersionPatch = ([0-9]+).*"
       "\\1.\\2.\\3" PTZ_HEADER_VERSION "${PTZ_VERSION_LINE}")
if(NOT PTZ_HEADER_VERSION STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "ptz.h says version ${PTZ_HEADER_VERSION}, CMakeLists.txt ${PROJECT_VERSION}")
endif()

add_library(ptz_decode STATIC ${PTZ_DECODE_SOURCES})
target_include_directories(ptz_decode PUBLIC include PRIVATE src)
target_compile_options(ptz_decode PRIVATE ${PTZ_DETERMINISTIC_FLAGS} ${PTZ_WARNINGS})
if(NOT EMSCRIPTEN)
  # Natively, the chunks of a file may decode on threads (DecodeLimits::threads).
  find_package(Threads REQUIRED)
  target_link_libraries(ptz_decode PUBLIC Threads::Threads)
endif()

if(NOT EMSCRIPTEN)
  find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
  add_library(ptz_encode STATIC ${PTZ_ENCODE_SOURCES})
  target_include_directories(ptz_encode PUBLIC include PRIVATE src ${NANOFLANN_INCLUDE_DIR})
  target_compile_options(ptz_encode PRIVATE ${PTZ_DETERMINISTIC_FLAGS} ${PTZ_WARNINGS})
  target_link_libraries(ptz_encode PUBLIC ptz_decode)
endif()
