# The WebAssembly decoder: bindings.cpp + ptz_decode -> ptz_decoder.js + ptz_decoder.wasm.
# Configured by the top-level CMakeLists under emcmake (see wasm/build.sh).
# One classic (non-ES-module) build serves the browser worker (importScripts) and
# Node (require), as in ../shared/web-recipe.md section 3.
# Emscripten builds without exception catching, so a throw could only abort.  Linking
# with -fno-exceptions requires every object compiled with it, the decoder library too.
option(PTZ_WASM_NO_EXCEPTIONS "Compile the decoder with -fno-exceptions for WebAssembly" ON)
if(PTZ_WASM_NO_EXCEPTIONS)
  target_compile_options(ptz_decode PRIVATE -fno-exceptions)
  set(PTZ_WASM_EXCEPTION_FLAGS -fno-exceptions)
endif()

# warmup_streams.h is written by wasm/warmup-streams.mjs, which wasm/build.sh runs first.
set(PTZ_WARMUP_DIR ${CMAKE_BINARY_DIR}/warmup)
if(NOT EXISTS ${PTZ_WARMUP_DIR}/warmup_streams.h)
  message(FATAL_ERROR "${PTZ_WARMUP_DIR}/warmup_streams.h is missing: build with sh wasm/build.sh")
endif()

add_executable(ptz_wasm bindings.cpp)
target_link_libraries(ptz_wasm PRIVATE ptz_decode)
target_include_directories(ptz_wasm PRIVATE ${PTZ_WARMUP_DIR})
target_compile_options(ptz_wasm PRIVATE ${PTZ_WASM_EXCEPTION_FLAGS} ${PTZ_WARNINGS})
target_compile_definitions(ptz_wasm PRIVATE PTZ_WASM_VERSION="${PROJECT_VERSION}")
target_link_options(ptz_wasm PRIVATE
  -O3
  --bind
  ${PTZ_WASM_EXCEPTION_FLAGS}
  "SHELL:-s MODULARIZE=1"
  "SHELL:-s EXPORT_NAME=PTZModule"
  "SHELL:-s ALLOW_MEMORY_GROWTH=1"
  "SHELL:-s ENVIRONMENT=web,worker,node"
  "SHELL:-s FILESYSTEM=0"
  "SHELL:--post-js ${CMAKE_CURRENT_SOURCE_DIR}/post.js")
set_property(TARGET ptz_wasm APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/post.js)
set_target_properties(ptz_wasm PROPERTIES
  OUTPUT_NAME ptz_decoder
  SUFFIX ".js"
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/wasm)
