cmake_minimum_required(VERSION 3.25)
project(rotowarp LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ROTOWARP_TESTS "Build the test suite" ON)
option(ROTOWARP_OPENCV "Use OpenCV in the benchmark (cv::remap baseline)" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer over everything built here (the test suite as
# CI runs it, tools/run_tests.sh). Every UBSan report aborts, so that a test fails on it.
option(ROTOWARP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT ROTOWARP_SANITIZE)
  set(CMAKE_BUILD_TYPE Release)
endif()
if(ROTOWARP_SANITIZE)
  # Without a build type: -O1 (what AddressSanitizer suggests for usable speed) with line tables
  # for the reports, and assertions on.
  if(NOT CMAKE_BUILD_TYPE)
    add_compile_options(-O1 -g1)
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Two UBSan checks are off for stb alone, as in tests/fuzz (tests/sanitizer/README.md).
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/image/stb_impl.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-sanitize=nonnull-attribute;-fno-sanitize=shift")
endif()

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Video decoding (src/video); Debian ships FFmpeg with pkg-config files, not CMake configs.
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
# The frame records of resumable renders (src/animate/frame_record.cpp) hash with XXH3.
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# The composite grid's direct solve (src/solve/plate_composite.cpp): CHOLMOD's supernodal
# Cholesky, through Eigen's CholmodSupport; Debian ships SuiteSparse without CMake or pkg-config files.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

include(tools/cmake/shaders.cmake)

# Every .comp in shaders/ becomes a generated header <stem>.spv.h in the build tree.
file(GLOB SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
rotowarp_compile_shaders(rotowarp_shaders ${SHADER_SOURCES})

file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER CORE_SOURCES EXCLUDE REGEX "/src/app/")

add_library(rotowarp_core STATIC ${CORE_SOURCES})
add_dependencies(rotowarp_core rotowarp_shaders)
target_include_directories(rotowarp_core PUBLIC
  ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/shaders/include ${CMAKE_BINARY_DIR}/shaders)
target_include_directories(rotowarp_core SYSTEM PUBLIC ${STB_INCLUDE_DIR})
target_link_libraries(rotowarp_core PUBLIC
  Vulkan::Vulkan glm::glm nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads)
# Private: no public header exposes FFmpeg (video/frame_source.h is a pimpl).
target_link_libraries(rotowarp_core PRIVATE PkgConfig::FFMPEG PkgConfig::XXHASH ${CHOLMOD_LIBRARY})
target_include_directories(rotowarp_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_compile_options(rotowarp_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/*.cpp)
add_executable(rotowarp ${APP_SOURCES})
# Every command's file includes CLI11 (app/commands.h), a header-only library, and compiles the
# same CLI11 functions again. The executable's sources are built as two unity batches (one a core)
# over a precompiled CLI11: under the sanitizers the target took 35 s wall instead of 2 min 46 s
# (a file at a time, with the precompiled header: 14-28 s each, and 9-11 s for the files that do
# not use CLI11 at all, for loading it). Their functions at namespace scope have distinct names.
target_precompile_headers(rotowarp PRIVATE <CLI/CLI.hpp>)
set_target_properties(rotowarp PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
target_link_libraries(rotowarp PRIVATE rotowarp_core CLI11::CLI11)
# The benchmarks' default inputs.
target_compile_definitions(rotowarp PRIVATE ROTOWARP_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
target_compile_options(rotowarp PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

# The preview window (src/app/preview): its own front end, so that the library and its tests
# never link GLFW or ImGui. Debian's libimgui-dev holds the GLFW and Vulkan backends.
option(ROTOWARP_PREVIEW "Build rotowarp preview (GLFW, Dear ImGui)" ON)
if(ROTOWARP_PREVIEW)
  pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  file(GLOB PREVIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/preview/*.cpp)
  target_sources(rotowarp PRIVATE ${PREVIEW_SOURCES})
  target_compile_definitions(rotowarp PRIVATE ROTOWARP_HAVE_PREVIEW=1)
  target_include_directories(rotowarp SYSTEM PRIVATE /usr/include/imgui/backends)
  target_link_libraries(rotowarp PRIVATE PkgConfig::IMGUI PkgConfig::GLFW)
  # The X11 request length the preview holds every library to (src/app/preview/x11_request_length.cpp):
  # exported, so that the libraries' calls come to it before libxcb.
  target_link_options(rotowarp PRIVATE "LINKER:--export-dynamic-symbol=xcb_get_maximum_request_length")
endif()

if(ROTOWARP_OPENCV)
  find_package(OpenCV QUIET COMPONENTS core imgproc)
  if(OpenCV_FOUND)
    target_compile_definitions(rotowarp PRIVATE ROTOWARP_HAVE_OPENCV=1)
    target_include_directories(rotowarp SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(rotowarp PRIVATE ${OpenCV_LIBS})
  endif()
endif()

# tools/landmarks: dlib's 68 face landmarks per frame, the tracking tests' outside truth, run once
# and committed (tests/data). Not part of rotowarp; off by default, so that neither a build nor
# CI needs dlib: -DROTOWARP_LANDMARKS=ON with Debian's libdlib-dev and libdlib-data.
option(ROTOWARP_LANDMARKS "Build tools/landmarks (needs dlib)" OFF)
if(ROTOWARP_LANDMARKS)
  find_package(dlib REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio imgcodecs)
  add_executable(rotowarp_landmarks tools/landmarks/landmarks.cpp)
  target_include_directories(rotowarp_landmarks SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(rotowarp_landmarks PRIVATE dlib::dlib ${OpenCV_LIBS})
endif()

if(ROTOWARP_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(rotowarp_tests ${TEST_SOURCES})
  # Catch's header parsed once (about 3 CPU-s a test file under the sanitizers). Not for its
  # runner, which includes it under CATCH_CONFIG_RUNNER.
  target_precompile_headers(rotowarp_tests PRIVATE <catch2/catch.hpp>)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  # FFmpeg directly too: the video tests encode their input clips with it. OpenCV is the outside
  # truth some tests compare with (cv::matchTemplate); required here so that they never skip.
  find_package(OpenCV REQUIRED COMPONENTS core imgproc video)
  target_include_directories(rotowarp_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(rotowarp_tests PRIVATE rotowarp_core Catch2::Catch2 PkgConfig::FFMPEG ${OpenCV_LIBS})
  target_compile_definitions(rotowarp_tests PRIVATE
    ROTOWARP_ASSETS="${CMAKE_SOURCE_DIR}/assets"
    ROTOWARP_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    # Real footage for the tracking tests: Debian's opencv-doc (tools/install_deps.sh).
    ROTOWARP_OPENCV_DATA="/usr/share/doc/opencv-doc/examples/data"
    ROTOWARP_BINARY="$<TARGET_FILE:rotowarp>")
  add_dependencies(rotowarp_tests rotowarp)
  # Kernels that only tests run (tests/shaders), as headers beside the project's own.
  file(GLOB TEST_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/shaders/*.comp)
  rotowarp_compile_shaders(rotowarp_test_shaders ${TEST_SHADER_SOURCES})
  add_dependencies(rotowarp_tests rotowarp_test_shaders)
  if(ROTOWARP_SANITIZE)
    # Catch's runner, the biggest file of the build (57 CPU-s at -O1 under the sanitizers),
    # at -O0: it is not the project's code.
    set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/main.cpp PROPERTIES COMPILE_OPTIONS -O0)
    # The sanitizers' settings, built in (a list in ENVIRONMENT does not survive
    # catch_discover_tests, and the CLI tests' commands need them too).
    target_sources(rotowarp PRIVATE ${CMAKE_SOURCE_DIR}/tests/sanitizer/defaults.cpp)
    target_sources(rotowarp_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/sanitizer/defaults.cpp)
  endif()
  catch_discover_tests(rotowarp_tests
    PROPERTIES ENVIRONMENT "ROTOWARP_VALIDATION=1")
endif()
