#include <hidapi.h>

#include <cerrno>
#include <cwchar>

#include "devices/hid/hid_backend.h"

namespace vrg {
namespace {

std::string Narrow(const wchar_t* w) {
  std::string s;
  if (!w) return s;
  for (; *w; ++w) s += *w < 128 ? static_cast<char>(*w) : '?';
  return s;
}

class HidapiDevice final : public HidDevice {
 public:
  HidapiDevice(hid_device* d, std::string path) : d_(d), path_(std::move(path)) {}
  ~HidapiDevice() override { hid_close(d_); }
  StatusOr<std::string> Read(int timeout_ms) override {
    unsigned char buf[256];
    const int n = hid_read_timeout(d_, buf, sizeof(buf), timeout_ms);
    if (n < 0) return Status::IoError(path_ + ": read failed: " + Narrow(hid_error(d_)));
    return std::string(reinterpret_cast<char*>(buf), static_cast<size_t>(n));
  }
  StatusOr<std::string> GetFeature(uint8_t id, size_t max_bytes) override {
    std::string buf(max_bytes + 1, '\0');
    buf[0] = static_cast<char>(id);
    const int n =
        hid_get_feature_report(d_, reinterpret_cast<unsigned char*>(buf.data()), buf.size());
    if (n < 0) {
      return Status::IoError(path_ + ": feature report " + std::to_string(id) +
                             " failed: " + Narrow(hid_error(d_)));
    }
    buf.resize(static_cast<size_t>(n));  // hidapi counts the id byte
    return buf;
  }

 private:
  hid_device* d_;
  std::string path_;
};

class HidapiBackend final : public HidBackend {
 public:
  std::string name() const override { return std::string("hidapi ") + hid_version_str(); }
  StatusOr<std::vector<HidDeviceInfo>> Enumerate(uint16_t vid, uint16_t pid) override {
    if (hid_init() != 0) return Status::IoError("hidapi: hid_init failed");
    std::vector<HidDeviceInfo> out;
    hid_device_info* list = hid_enumerate(vid, pid);
    for (hid_device_info* i = list; i; i = i->next) {
      HidDeviceInfo d;
      d.path = i->path ? i->path : "";
      d.vendor_id = i->vendor_id;
      d.product_id = i->product_id;
      d.interface_number = i->interface_number;
      d.serial = Narrow(i->serial_number);
      d.manufacturer = Narrow(i->manufacturer_string);
      d.product = Narrow(i->product_string);
      out.push_back(d);
    }
    hid_free_enumeration(list);
    return out;
  }
  StatusOr<std::unique_ptr<HidDevice>> Open(const std::string& path) override {
    if (hid_init() != 0) return Status::IoError("hidapi: hid_init failed");
    errno = 0;
    hid_device* d = hid_open_path(path.c_str());
    if (!d) {
      std::string why = Narrow(hid_error(nullptr));
      if (errno == EACCES) {
        why += " (permission denied: install the udev rules, scripts/install-udev-rules)";
      }
      return Status::IoError(path + ": cannot open: " + why);
    }
    return std::unique_ptr<HidDevice>(new HidapiDevice(d, path));
  }
};

}  // namespace

std::unique_ptr<HidBackend> MakeHidapiBackend() { return std::make_unique<HidapiBackend>(); }

}  // namespace vrg
