cmake_minimum_required(VERSION 3.16)
project(ptz VERSION 1.0.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(PTZ_BUILD_TESTS "Build the Catch2 tests" ON)
option(PTZ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PTZ_WERROR "Treat compiler warnings as errors (CI builds with it)" OFF)

# Every target of the project compiles with these; CI adds -Werror so that a new
# warning fails the build instead of scrolling past.
set(PTZ_WARNINGS -Wall -Wextra -Wshadow)
if(PTZ_WERROR)
  list(APPEND PTZ_WARNINGS -Werror)
endif()

# Encoder and decoder must compute bit-identical predictions on every platform:
# no fused multiply-add contraction and no fast-math, natively and in WebAssembly.
# -fno-math-errno changes no value (sqrt is correctly rounded either way); it only
# says that std::sqrt need not set errno, so GCC emits sqrtsd instead of calling
# libm's sqrt (through the PLT, once or twice a point) from the decoder's walk.
# Files and decoded points are byte-identical with or without it.  WebAssembly's
# f64.sqrt never sets errno anyway.
set(PTZ_DETERMINISTIC_FLAGS -ffp-contract=off -fno-fast-math -fno-math-errno)

if(PTZ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(codec)

if(EMSCRIPTEN)
  # Under Emscripten only the decoder and its JS bindings are built.
  add_subdirectory(wasm)
  return()
endif()

add_subdirectory(native)
if(PTZ_BUILD_TESTS)
  find_package(Catch2 2 QUIET)
  if(Catch2_FOUND)
    enable_testing()
    add_subdirectory(tests)
  else()
    # The tool still builds; scripts/setup.sh installs Debian's catch2 for the tests.
    message(WARNING "Catch2 2.x not found: building without tests (apt-get install catch2)")
  endif()
endif()
