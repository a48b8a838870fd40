// `vrgarment devices pcap`: what a usbmon capture holds, and the Vive IMU streams decoded from it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <tuple>

#include "apps/commands.h"
#include "devices/usbmon_pcap.h"
#include "devices/vive_imu.h"

namespace vrg {
namespace {

int RunPcap(const std::string& file, bool json) {
  StatusOr<UsbCapture> c = ReadUsbmonPcap(file);
  if (!c.ok()) return ReportError(c.status().message());
  // Interrupt-IN completions per (bus, device, endpoint), by report id.
  std::map<std::tuple<int, int, int>, std::map<int, int64_t>> streams;
  for (const UsbPacket& p : c->packets) {
    if (p.event == 'C' && p.transfer == 1 && (p.endpoint & 0x80) && p.status == 0 &&
        !p.data.empty())
      ++streams[{p.bus, p.device, p.endpoint}][static_cast<uint8_t>(p.data[0])];
  }
  nlohmann::json out = {{"file", file},
                        {"link_type", c->link_type},
                        {"packets", c->packets.size()},
                        {"streams", nlohmann::json::array()}};
  for (const auto& [key, ids] : streams) {
    const auto [bus, dev, ep] = key;
    nlohmann::json s = {
        {"bus", bus}, {"device", dev}, {"endpoint", ep}, {"report_ids", nlohmann::json::object()}};
    for (const auto& [id, n] : ids) s["report_ids"][std::to_string(id)] = n;
    if (ids.count(0x20)) {
      ViveImuDecoder dec;
      std::vector<ViveImuSample> samples;
      for (const UsbPacket* p : InterruptIn(*c, bus, dev, ep)) {
        if (static_cast<uint8_t>(p->data[0]) == 0x20 && p->data.size() == kViveImuReportSize)
          (void)dec.Add(p->data, &samples);
      }
      const double seconds =
          samples.size() > 1 ? (samples.back().device_ns - samples.front().device_ns) * 1e-9 : 0;
      s["vive_imu"] = {{"samples", samples.size()},
                       {"lost_samples", dec.lost_samples()},
                       {"duplicate_reports", dec.duplicate_reports()},
                       {"seconds", seconds},
                       {"rate_hz", seconds > 0 ? (samples.size() - 1) / seconds : 0}};
    }
    out["streams"].push_back(s);
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: usbmon link type %u, %zu packets\n", file.c_str(), c->link_type,
              c->packets.size());
  for (const auto& s : out["streams"]) {
    std::printf("  bus %d device %d endpoint 0x%02x:", s["bus"].get<int>(), s["device"].get<int>(),
                s["endpoint"].get<int>());
    for (const auto& [id, n] : s["report_ids"].items())
      std::printf(" report 0x%02x x%lld", std::stoi(id), static_cast<long long>(n.get<int64_t>()));
    std::printf("\n");
    if (s.contains("vive_imu")) {
      const auto& v = s["vive_imu"];
      std::printf("    Vive IMU: %lld samples over %.1f s (%.0f Hz), %lld lost\n",
                  static_cast<long long>(v["samples"].get<int64_t>()), v["seconds"].get<double>(),
                  v["rate_hz"].get<double>(),
                  static_cast<long long>(v["lost_samples"].get<int64_t>()));
    }
  }
  return 0;
}

}  // namespace

void AddDevicesCommands(CLI::App* app, int* exit_code) {
  CLI::App* d =
      app->add_subcommand("devices", "Device input (issue 9): capture import and report decoding");
  d->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* p = d->add_subcommand(
      "pcap",
      "Summarise a Linux usbmon capture (.pcap or .pcap.gz): interrupt-IN streams by report id, "
      "and Vive IMU streams (report 0x20) decoded: samples, rate, losses");
  p->add_option("file", *file, "usbmon capture")->required()->check(CLI::ExistingFile);
  p->add_flag("--json", *json, "Machine-readable output");
  p->callback([file, json, exit_code] { *exit_code = RunPcap(*file, *json); });
}

}  // namespace vrg
