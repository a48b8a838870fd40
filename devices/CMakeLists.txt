# vrg_devices: device input (issue 9): parsers as pure functions over bytes (usbmon pcap, Vive IMU
# and configuration, the pose bridge), the HID layer (hidapi hidraw; a capture-backed fake), the
# Vive IMU driver, the bridge's UDP receiver and sender, and per-device pose histories.
add_library(vrg_devices usbmon_pcap.cc vive_imu.cc vive_config.cc vive_capture.cc vive_device.cc
            orientation_filter.cc raw_log.cc raw_hid_logger.cc hotplug_libusb.cc
            hid_backend_hidapi.cc fake_hid.cc bridge_protocol.cc glove.cc bridge_receiver.cc pose_history.cc)
target_link_libraries(vrg_devices PUBLIC vrg_core Threads::Threads
                      PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json PkgConfig::HIDAPI
                              PkgConfig::LIBUSB)

if(VRG_BUILD_TESTS)
  vrg_add_test(devices_test SOURCES devices_test.cc LIBS vrg_devices)
  vrg_add_test(bridge_test SOURCES bridge_test.cc LIBS vrg_devices ZLIB::ZLIB)
  vrg_add_test(driver_test SOURCES driver_test.cc LIBS vrg_devices)
  target_include_directories(driver_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(driver_test PRIVATE
    VRG_CAPTURES="${PROJECT_SOURCE_DIR}/tests/data/usb-captures")
  target_compile_definitions(devices_test PRIVATE
    VRG_CAPTURES="${PROJECT_SOURCE_DIR}/tests/data/usb-captures")
endif()
