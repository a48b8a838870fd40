# vrg_devices: device input (issue 9). So far: the usbmon pcap importer and the Vive IMU report
# parser/decoder (pure functions over bytes tested against the public captures), the pose bridge
# (wire format, UDP receiver with an SPSC ring, sender) and per-device pose histories.
add_library(vrg_devices usbmon_pcap.cc vive_imu.cc vive_config.cc vive_capture.cc bridge_protocol.cc
            bridge_receiver.cc pose_history.cc)
find_package(Threads REQUIRED)
target_link_libraries(vrg_devices PUBLIC vrg_core Threads::Threads
                      PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json)

if(VRG_BUILD_TESTS)
  vrg_add_test(devices_test SOURCES devices_test.cc LIBS vrg_devices)
  vrg_add_test(bridge_test SOURCES bridge_test.cc LIBS vrg_devices ZLIB::ZLIB)
  target_compile_definitions(devices_test PRIVATE
    VRG_CAPTURES="${PROJECT_SOURCE_DIR}/tests/data/usb-captures")
endif()
