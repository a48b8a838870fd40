# vrg_devices: device input: parsers as pure functions over bytes (usbmon pcap, Vive IMU
# and configuration, the pose bridge), the HID layer (hidapi hidraw; a capture-backed fake), the
# Vive IMU driver, the bridge's UDP receiver and sender, and per-device pose histories.
vrg_add_library(vrg_devices
  SOURCES pose_history.cc open_hand_source.cc
          bridge/bridge_listen.cc bridge/bridge_protocol.cc bridge/bridge_receiver.cc
          bridge/bridge_source.cc
          bridge/glove.cc
          hid/fake_hid.cc hid/hid_backend_hidapi.cc hid/hotplug_libusb.cc hid/raw_hid_logger.cc
          hid/usbmon_pcap.cc
          replay/raw_log.cc replay/raw_log_source.cc
          vive/imu_driver_run.cc vive/imu_headset_source.cc vive/orientation_filter.cc vive/vive_capture.cc
          vive/vive_config.cc vive/vive_device.cc vive/vive_imu.cc
  PUBLIC vrg_core Threads::Threads
  PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json PkgConfig::HIDAPI PkgConfig::LIBUSB)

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
