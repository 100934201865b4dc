find_package(CLI11 CONFIG REQUIRED)
find_path(LZF_INCLUDE_DIR lzf.h PATH_SUFFIXES liblzf REQUIRED)
find_library(LZF_LIBRARY lzf REQUIRED)

# Readers for the formats scans come in (PLY, PCD, LAS, XYZ/PTS, OBJ, OFF), the PLY
# writer, and the atomic file writer that every output goes through.
# (scripts/fuzz.sh builds its targets from this list.)
set(PTZ_IO_SOURCES
  io/atomic_file.cpp
  io/attributes.cpp
  io/detect.cpp
  io/las.cpp
  io/parse_util.cpp
  io/pcd.cpp
  io/ply.cpp
  io/ply_writer.cpp
  io/read_file.cpp
  io/read_points.cpp
  io/text_formats.cpp
)
add_library(ptz_io STATIC ${PTZ_IO_SOURCES})
target_include_directories(ptz_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${LZF_INCLUDE_DIR})
target_link_libraries(ptz_io PUBLIC ${LZF_LIBRARY})
target_compile_options(ptz_io PRIVATE ${PTZ_WARNINGS})

# The tool's operator new, which maps large blocks in huge pages (see the file).
# Only the tool and the allocator's own tests link it: the library keeps the
# standard allocator.  The sanitizers' runtimes replace that operator themselves.
if(NOT PTZ_SANITIZE)
  add_library(ptz_huge_pages OBJECT huge_pages.cpp)
  target_compile_options(ptz_huge_pages PRIVATE ${PTZ_WARNINGS})
endif()

add_executable(ptz main.cpp batch.cpp files.cpp memory.cpp cmd_encode.cpp cmd_decode.cpp cmd_info.cpp cmd_bench.cpp)
if(NOT PTZ_SANITIZE)
  target_link_libraries(ptz PRIVATE ptz_huge_pages)
endif()
target_link_libraries(ptz PRIVATE ptz_encode ptz_io)
find_package(Threads REQUIRED)
target_link_libraries(ptz PRIVATE Threads::Threads)
target_link_libraries(ptz PRIVATE CLI11::CLI11)
target_compile_options(ptz PRIVATE ${PTZ_WARNINGS})
set_target_properties(ptz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
