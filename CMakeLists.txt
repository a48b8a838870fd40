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

# ---- Dependencies (Debian 12 packages, installed by scripts/setup) ----
find_package(PkgConfig REQUIRED)
find_package(Bullet REQUIRED)                    # module mode (CMake's FindBullet), never CONFIG
find_package(embree 3 REQUIRED)                  # target: embree
find_package(OpenEXR 3 REQUIRED CONFIG)          # OpenEXR::OpenEXR
find_package(TinyGLTF REQUIRED CONFIG)           # TinyGLTF::TinyGLTF (prebuilt implementation)
find_package(tinyobjloader REQUIRED CONFIG)      # tinyobjloader::tinyobjloader (float)
find_package(nlohmann_json 3 REQUIRED)           # nlohmann_json::nlohmann_json
find_package(CLI11 2 REQUIRED CONFIG)            # CLI11::CLI11, only in apps/
find_package(CGAL 5 REQUIRED CONFIG)             # CGAL::CGAL, only in sim/garment/pattern_mesher.cc
find_package(Eigen3 3.3 REQUIRED NO_MODULE)      # Eigen3::Eigen, sparse solves (worn shapes)
find_package(PNG REQUIRED)                       # PNG::PNG, only in image/png.cc
find_package(ZLIB REQUIRED)                      # ZLIB::ZLIB, CRC32 of recording records
find_package(TBB REQUIRED CONFIG)                # TBB::tbb, the renderer's tiles
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)  # PkgConfig::BLOSC, zarr chunks
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)      # PkgConfig::STB, textures and labels
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)  # PkgConfig::OSMESA, the GL backend (never with libGL)
find_package(glfw3 3.3 REQUIRED CONFIG)                  # glfw: the viewer's window
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED)                            # OpenGL::GL: the viewer only
# PkgConfig::HIDAPI, only in devices/hid/hid_backend_hidapi.cc; the hidraw backend (one per binary).
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
# PkgConfig::LIBUSB, only in devices/hid/hotplug_libusb.cc: arrival/removal notifications.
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

# Every library: vrg_add_library(name SOURCES ... PUBLIC ... PRIVATE ...), one per folder. A library
# may link only project libraries declared before it, so the order of add_subdirectory() below is
# the module DAG and the build rejects an upward link. Each library's folder and sources are kept
# (VRG_FOLDER_<name>, VRG_SOURCES_<name>) for the include check and the sanitised fuzz builds.
function(vrg_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  get_property(declared GLOBAL PROPERTY VRG_LIBRARIES)
  foreach(dep IN LISTS ARG_PUBLIC ARG_PRIVATE)
    if(dep MATCHES "^vrg_" AND NOT dep IN_LIST declared)
      message(FATAL_ERROR "${name} links ${dep}, which is not below it in the module DAG "
                          "(declared so far: ${declared})")
    endif()
  endforeach()
  add_library(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  list(TRANSFORM ARG_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  set_property(GLOBAL PROPERTY VRG_SOURCES_${name} ${ARG_SOURCES})
  set_property(GLOBAL PROPERTY VRG_FOLDER_${name} ${folder})
  set_property(GLOBAL PROPERTY VRG_DEPS_${name} ${ARG_PUBLIC} ${ARG_PRIVATE})
  set_property(GLOBAL APPEND PROPERTY VRG_LIBRARIES ${name})
endfunction()

# The sources of `libs` and of every project library they link, transitively, in DAG order.
function(vrg_sources_of out)
  set(todo ${ARGN})
  set(seen "")
  while(todo)
    list(POP_FRONT todo lib)
    if(lib IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${lib})
    get_property(deps GLOBAL PROPERTY VRG_DEPS_${lib})
    list(FILTER deps INCLUDE REGEX "^vrg_")
    list(APPEND todo ${deps})
  endwhile()
  set(sources "")
  foreach(lib IN LISTS seen)
    get_property(s GLOBAL PROPERTY VRG_SOURCES_${lib})
    list(APPEND sources ${s})
  endforeach()
  set(${out} ${sources} PARENT_SCOPE)
endfunction()

# build/module_dag.json: each library's folder and the folders it may include from (its own and
# those of every library it links, transitively); tests/check_module_dag.py checks the #includes.
function(vrg_write_module_dag)
  get_property(libs GLOBAL PROPERTY VRG_LIBRARIES)
  set(entries "")
  foreach(lib IN LISTS libs)
    get_property(folder GLOBAL PROPERTY VRG_FOLDER_${lib})
    set(reach ${lib})
    set(todo ${lib})
    while(todo)
      list(POP_FRONT todo l)
      get_property(deps GLOBAL PROPERTY VRG_DEPS_${l})
      list(FILTER deps INCLUDE REGEX "^vrg_")
      foreach(d IN LISTS deps)
        if(NOT d IN_LIST reach)
          list(APPEND reach ${d})
          list(APPEND todo ${d})
        endif()
      endforeach()
    endwhile()
    set(folders "")
    foreach(r IN LISTS reach)
      get_property(f GLOBAL PROPERTY VRG_FOLDER_${r})
      list(APPEND folders "\"${f}\"")
    endforeach()
    list(JOIN folders ", " folders)
    list(APPEND entries "  \"${lib}\": {\"folder\": \"${folder}\", \"may_include\": [${folders}]}")
  endforeach()
  list(JOIN entries ",\n" body)
  file(WRITE ${CMAKE_BINARY_DIR}/module_dag.json "{\n${body}\n}\n")
endfunction()

# ---- Modules, bottom of the DAG first, following the data (docs/ARCHITECTURE.md): core, image
# and zarr under everything; devices; the simulation (model, garment, cloth, episodes); the
# recording; the recorder; render; dataset; validation; then the benchmark drivers and the binary.
add_subdirectory(core)
add_subdirectory(image)
add_subdirectory(zarr)
add_subdirectory(devices)
add_subdirectory(sim)
add_subdirectory(recording)
add_subdirectory(recorder)
add_subdirectory(render)
add_subdirectory(dataset)
add_subdirectory(validation)
add_subdirectory(bench)
add_subdirectory(apps)
vrg_write_module_dag()
if(VRG_BUILD_TESTS)
  add_subdirectory(tests)
endif()
