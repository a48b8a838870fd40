// The one device interface: where live hands (and the headset) come from. Every driver or source
// (the pose bridge, a replayed raw log, a Vive headset IMU wrapped around another source) is a
// HandSource; devices/open_hand_source.h turns an `--input` string into one.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/hand_pose.h"

namespace vrg {

struct DeviceNotice {
  bool lost = true;     // false: reconnected (or a gap)
  std::string device;   // e.g. "vive:LHR-D8EC5307"
  std::string detail;   // why it was lost; what caused a gap
  int64_t time_ns = 0;  // the source's clock (Poll's time) when it saw the change
  // > 0: not a loss but a gap of this long in the device's data (the recording's device_gap):
  // reports dropped by a full ring, samples the device numbered but never sent, a stalled stream.
  int64_t gap_ns = 0;
};

// Where live hands come from. Poll() is called once per substep on the VR loop and must not block.
class HandSource {
 public:
  virtual ~HandSource() = default;
  // Takes in whatever has arrived and was taken (sender time on the host clock) at or before
  // `as_of_ns` (monotonic): the live loop passes the clock time the simulator's state stands for,
  // so a simulator running behind the clock sees the hands as they were at its own time. Data
  // taken later waits for a later call.
  virtual void Poll(int64_t as_of_ns) = 0;
  // The newest hands (inactive when unknown or stale).
  virtual const std::array<HandInput, 2>& hands() const = 0;
  // Monotonic time of the newest hand data, or -1 before any.
  virtual int64_t last_data_ns() const = 0;
  // E.g. "bridge:udp://127.0.0.1:7788", stored in the header's input.devices.
  virtual std::string description() const = 0;
  // The newest headset pose (invalid when unknown or stale).
  virtual HeadsetPose headset() const { return {}; }
  // Devices that went away or came back, and gaps in their data, since the last call, for the
  // recording's events.
  virtual std::vector<DeviceNotice> TakeDeviceNotices() { return {}; }
  // What the source counted (datagrams, loss, garbage, ring overflow...), for the session log;
  // null when it counts nothing.
  virtual nlohmann::json StatsJson() const { return nullptr; }
};

}  // namespace vrg
