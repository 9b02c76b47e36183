# libFuzzer targets for rotowarp's file readers (issue 8). A project of its own so that the
# main build keeps its compiler and flags:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 && cmake --build build-fuzz -j2
# Needs Debian's clang-14 and libclang-rt-14-dev (the fuzzer and sanitizer runtimes).
cmake_minimum_required(VERSION 3.25)
project(rotowarp_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

get_filename_component(ROTOWARP_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

# Every UBSan report aborts (the default only prints and goes on, which libFuzzer would not
# count); _GLIBCXX_ASSERTIONS adds bounds checks to operator[] on the standard containers.
set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g -O1 -D_GLIBCXX_ASSERTIONS)

# The readers and what they use: no GPU, video or solver code.
add_library(rotowarp_readers STATIC
  ${ROTOWARP_ROOT}/src/drawing/drawing_io.cpp
  ${ROTOWARP_ROOT}/src/image/image_io.cpp
  ${ROTOWARP_ROOT}/src/image/stb_impl.cpp
  ${ROTOWARP_ROOT}/src/image/flo.cpp
  ${ROTOWARP_ROOT}/src/io/atomic_file.cpp
  ${ROTOWARP_ROOT}/src/io/read_file.cpp)
# Two of UBSan's checks are off for stb alone (tests/sanitizer/README.md says why):
# nonnull-attribute (memcpy(NULL, p, 0) on a PNG whose first IDAT chunk is empty, a legal file)
# and shift (its JPEG bit reader shifts by 32 or more once a marker cuts a scan short,
# a corrupt file; the garbage bits it gets are masked before any table is indexed). Both are
# undefined in the letter of C and harmless in effect; every memory access stays under ASan.
set_source_files_properties(${ROTOWARP_ROOT}/src/image/stb_impl.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-sanitize=nonnull-attribute;-fno-sanitize=shift")
target_include_directories(rotowarp_readers PUBLIC ${ROTOWARP_ROOT}/src)
target_include_directories(rotowarp_readers SYSTEM PUBLIC ${STB_INCLUDE_DIR})
target_link_libraries(rotowarp_readers PUBLIC glm::glm nlohmann_json::nlohmann_json)
target_compile_options(rotowarp_readers PUBLIC ${FUZZ_FLAGS})
target_link_options(rotowarp_readers PUBLIC -fsanitize=address,undefined)

foreach(target fuzz_drawing fuzz_motion fuzz_image fuzz_flo)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE rotowarp_readers)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
