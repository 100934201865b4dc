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

# The warm-up streams (committed in wasm/warmup/ by wasm/warmup-streams.mjs) as C
# arrays in warmup_streams.h, made here so that this build needs emscripten alone.
set(PTZ_WARMUP_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/warmup)
set(PTZ_WARMUP_DIR ${CMAKE_CURRENT_BINARY_DIR}/warmup)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PTZ_WARMUP_SOURCE}/warmup.xyz ${PTZ_WARMUP_SOURCE}/warmup-axial.ptz ${PTZ_WARMUP_SOURCE}/warmup-radial.ptz)
string(REPEAT "0x..," 24 warmup_row)  # 24 bytes a line
file(STRINGS ${PTZ_WARMUP_SOURCE}/warmup.xyz warmup_lines)
list(LENGTH warmup_lines warmup_points)
set(warmup_header "// Made by wasm/CMakeLists.txt from wasm/warmup/: do not edit.\n#pragma once\n#include <cstdint>\n\n")
string(APPEND warmup_header "constexpr uint32_t kWarmupPoints = ${warmup_points};\n")
foreach(coder axial radial)
  file(READ ${PTZ_WARMUP_SOURCE}/warmup-${coder}.ptz hex HEX)
  string(LENGTH "${hex}" digits)
  math(EXPR bytes "${digits} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," array "${hex}")
  string(REGEX REPLACE "(${warmup_row})" "\\1\n  " array "${array}")
  string(SUBSTRING ${coder} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${coder} 1 -1 rest)
  string(APPEND warmup_header "constexpr uint8_t kWarmup${first}${rest}[${bytes}] = {\n  ${array}\n};\n")
endforeach()
file(WRITE ${PTZ_WARMUP_DIR}/warmup_streams.h.new "${warmup_header}")
# A copy only when it changed, so that reconfiguring rebuilds nothing.
configure_file(${PTZ_WARMUP_DIR}/warmup_streams.h.new ${PTZ_WARMUP_DIR}/warmup_streams.h COPYONLY)

add_executable(ptz_wasm bindings.cpp)
target_link_libraries(ptz_wasm PRIVATE ptz_decode)
target_include_directories(ptz_wasm PRIVATE ${PTZ_WARMUP_DIR})
target_compile_options(ptz_wasm PRIVATE ${PTZ_WASM_EXCEPTION_FLAGS} ${PTZ_WARNINGS})
target_link_options(ptz_wasm PRIVATE
  -O3
  --bind
  ${PTZ_WASM_EXCEPTION_FLAGS}
  "SHELL:-s MODULARIZE=1"
  "SHELL:-s EXPORT_NAME=PTZModule"
  "SHELL:-s ALLOW_MEMORY_GROWTH=1"
  # 2 GiB, the most wasm32 memory can grow to with signed pointers in the glue
  # (every browser takes it); bindings.cpp refuses a file that does not fit in what
  # is left.  malloc returns null past it instead of aborting, so that a file too
  # large is an error and the module stays usable.
  "SHELL:-s MAXIMUM_MEMORY=2147483648"
  "SHELL:-s ABORTING_MALLOC=0"
  "SHELL:-s ENVIRONMENT=web,worker,node"
  "SHELL:-s FILESYSTEM=0"
  "SHELL:--post-js ${CMAKE_CURRENT_SOURCE_DIR}/post.js")
set_property(TARGET ptz_wasm APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/post.js)
set_target_properties(ptz_wasm PROPERTIES
  OUTPUT_NAME ptz_decoder
  SUFFIX ".js"
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/wasm)
