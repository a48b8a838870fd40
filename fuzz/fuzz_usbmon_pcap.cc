// libFuzzer target: the usbmon pcap importer (devices/hid/usbmon_pcap.h) on bytes in memory.
#include <cstdint>
#include <string>

#include "devices/hid/usbmon_pcap.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)vrg::ParseUsbmonPcap(std::string(reinterpret_cast<const char*>(data), size), "fuzz.pcap");
  return 0;
}
