cmake_minimum_required(VERSION 3.25)
project(vrgarment VERSION 0.1.0 LANGUAGES CXX C)

# C++17, Release by default, warnings on. Third-party headers come in through imported targets and
# are therefore SYSTEM includes, so -Werror-free warnings stay about our own code.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)

option(VRG_BUILD_TESTS "Build the unit and integration tests" ON)
option(VRG_BUILD_BENCHMARKS "Build the benchmarks in bench/" ON)

# ---- Dependencies (Debian 12 packages, see scripts/setup and shared/reference/deps.md) ----
find_package(PkgConfig REQUIRED)
find_package(Bullet REQUIRED)                    # module mode (CMake's FindBullet), never CONFIG
find_package(embree 3 REQUIRED)                  # target: embree
find_package(OpenEXR 3 REQUIRED CONFIG)          # OpenEXR::OpenEXR
find_package(TinyGLTF REQUIRED CONFIG)           # TinyGLTF::TinyGLTF (prebuilt implementation)
find_package(tinyobjloader REQUIRED CONFIG)      # tinyobjloader::tinyobjloader (float)
find_package(nlohmann_json 3 REQUIRED)           # nlohmann_json::nlohmann_json
find_package(CLI11 2 REQUIRED CONFIG)            # CLI11::CLI11, only in apps/
find_package(CGAL 5 REQUIRED CONFIG)             # CGAL::CGAL, only in sim/pattern_mesher.cc
find_package(PNG REQUIRED)                       # PNG::PNG, only in sim/preview.cc
find_package(ZLIB REQUIRED)                      # ZLIB::ZLIB, CRC32 of recording records
find_package(TBB REQUIRED CONFIG)                # TBB::tbb, the renderer's tiles
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)  # PkgConfig::BLOSC, zarr chunks
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)      # PkgConfig::STB, render textures
# PkgConfig::HIDAPI, only in devices/hid_backend_hidapi.cc; the hidraw backend (one per binary).
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
# PkgConfig::LIBUSB, only in devices/hotplug_libusb.cc: arrival/removal notifications.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(Threads REQUIRED)                   # Threads::Threads, the recording writer's I/O thread
if(VRG_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()
if(VRG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)        # benchmark::benchmark
endif()

# Unit tests sit beside their code: vrg_add_test(name SOURCES ... LIBS ...).
function(vrg_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# ---- Modules, bottom of the DAG first: core <- sim <- recording <- recorder, render <- apps ----
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(recording)
add_subdirectory(recorder)
add_subdirectory(render)
add_subdirectory(dataset)
add_subdirectory(validation)
add_subdirectory(devices)
add_subdirectory(apps)
if(VRG_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(VRG_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
