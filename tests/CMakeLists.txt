# Cross-stage tests: the CLI as users run it, and interop checks against independent readers.
add_executable(cli_test cli_test.cc)
target_link_libraries(cli_test PRIVATE vrg_core nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE VRG_BINARY="$<TARGET_FILE:vrgarment>"
                           VRG_CAPTURES="${CMAKE_CURRENT_SOURCE_DIR}/data/usb-captures"
                           VRG_GOLDEN="${CMAKE_CURRENT_SOURCE_DIR}/data/golden")
add_dependencies(cli_test vrgarment)
# The live recordings stream devices in real time: two side by side on the 2-core CI machine made
# each other fall behind the clock (a folded Skirt at coverage 0.87, a headset 7 degrees off its
# replay), so they take turns. Beside any other busy test they fell behind too (2026-12-21: the
# Skirt at 0.86 beside the volunteer tests), so each takes two of ctest's slots: on 2 cores it runs
# alone.
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 TEST_FILTER "-CliTest.LiveRecording*")
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 TEST_FILTER "CliTest.LiveRecording*"
                     PROPERTIES RESOURCE_LOCK live_clock PROCESSORS 2)

# The garment .glb read by an independent reader: Debian's Python (numpy + jsonschema, checking
# schemas/garment.schema.json) and Assimp's importer.
add_test(NAME interop.garment_glb
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_garment_glb.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --schema ${PROJECT_SOURCE_DIR}/schemas/garment.schema.json
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_garment)

# A recording read by an independent reader: plain Python (struct, zlib, numpy) following
# schemas/RECORDING.md, and jsonschema against schemas/recording.schema.json.
add_test(NAME interop.recording
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_recording.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --schema ${PROJECT_SOURCE_DIR}/schemas/recording.schema.json
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_recording)

# The pure-numpy recording reader (python/vrgarment) against `recording dump`, on whole, cut-off
# and damaged files.
add_test(NAME interop.python_reader
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_python_reader.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --python ${PROJECT_SOURCE_DIR}/python
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_python_reader)

# A render store read by Debian's zarr-python, checked with numpy (pixel convention, masks, NOCS).
add_test(NAME interop.render_store
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_render_store.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_render
          --schemas ${PROJECT_SOURCE_DIR}/schemas)

# `render --format files` read by OpenCV, OpenEXR's exrheader and Blender (background mode), every
# pixel against the render store; --print-config loaded back for every preset.
add_test(NAME interop.render_files
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_render_files.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_render_files
          --schemas ${PROJECT_SOURCE_DIR}/schemas)

# glTF in Blender (background mode) and assimp: an exported episode's frames, animation and hands;
# a garment .glb standing up in Blender's z-up world.
add_test(NAME interop.gltf_blender
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_gltf_blender.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --python ${PROJECT_SOURCE_DIR}/python
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_gltf_blender)

# The GLFW viewer under Xvfb: a screenshot through a rig camera equals the OSMesa render of the
# frame; the interactive loop runs; no display gives the DISPLAY error.
add_test(NAME interop.viewer_xvfb
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_viewer.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_viewer)

# A VR-Folding export read by Debian's zarr-python as GarmentTracking's loader would (layout,
# dtypes, attributes, key order, loader constraints, volumes) and the split vs numpy.
add_test(NAME interop.vrfolding_dataset
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/check_vrfolding_dataset.py
          --vrgarment $<TARGET_FILE:vrgarment>
          --work ${CMAKE_CURRENT_BINARY_DIR}/interop_vrfolding)

# The udev rules files, checked textually (bookworm's udev has no `udevadm verify`).
add_test(NAME packaging.udev_rules
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_udev_rules.py ${PROJECT_SOURCE_DIR})

# libFuzzer targets for every parser of untrusted input (fuzz/), built with clang apart from this
# build (-O0 -g0 here: a short run on the seed corpora needs no speed, the build does) and run 5 s
# each, so a crash on the corpus fails the build; `scripts/fuzz 600` is the long run.
add_test(NAME fuzz.parsers COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz 5)
set_tests_properties(fuzz.parsers PROPERTIES
  ENVIRONMENT "VRG_FUZZ_DIR=${CMAKE_BINARY_DIR}/fuzz;VRG_SKIP_SETUP=1;VRG_BUILD_DIR=${CMAKE_BINARY_DIR};VRG_FUZZ_OPT=-O0 -g0"
  TIMEOUT 900 COST 10000)  # the longest test (its clang build): started first

# The repository is self-contained: relative links resolve, nothing points beside the clone.
add_test(NAME structure.docs_links
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${PROJECT_SOURCE_DIR})

# The #includes follow the module DAG that the build states (build/module_dag.json).
add_test(NAME structure.module_dag
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_module_dag.py ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR}/module_dag.json)
