// Turns an `--input` string into a HandSource: one table of schemes (bridge:, vive+bridge:,
// replay:), each a row with its usage, a check of the rest of the string, and an open function.
// A new source is one file plus one row in open_hand_source.cc.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/vec.h"
#include "devices/hand_source.h"
#include "devices/hid/hid_backend.h"
#include "devices/hid/hotplug.h"
#include "devices/hid/raw_hid_logger.h"
#include "devices/replay/raw_log.h"

namespace vrg {

struct HandSourceOptions {
  // The source: "bridge:udp://HOST:PORT", "vive+bridge:udp://HOST:PORT" or "replay:FILE.vrgraw".
  std::string input;
  // Live sources: every datagram (and HID report) is also logged raw to this file, for replay.
  std::string raw_log_path;
  // The wearer's hand size for data gloves against the default glove skeleton; stored in the raw
  // log, so that a replay composes the gloves the same way. [0.5, 2]
  double glove_scale = 1.0;
  // vive+bridge: serve the HID devices from this usbmon capture instead of hidapi; "" = hidapi.
  std::string hid_capture;
  // A 3-DoF headset's fixed eye (m, world) and the direction its first orientation faces.
  Vec3d eye_m{0, 0, 0};
  Vec3d forward{0, 0, -1};
  Status Check() const;
};

// An opened source and what it needs kept alive, destroyed in the right order (the source first:
// its threads append to the raw log and read the HID devices). Never moved once opened.
struct OpenedHandSource {
  std::unique_ptr<HidBackend> hid;
  std::unique_ptr<HotplugMonitor> hotplug;
  std::unique_ptr<RawLogWriter> raw_log;  // live sources
  std::string raw_log_path;
  std::unique_ptr<RawHidLogger> lightcap;  // the headset's lightcap interface, logged raw
  std::unique_ptr<HandSource> source;
  // What the recording's header calls the input: "bridge", "devices" or "replay".
  std::string kind;
  // true: the source replays a log and is to run on a fake clock (deterministic).
  bool replayed = false;
  // Things the user should know (no hotplug notifications, unknown IMU axes), in order.
  std::vector<std::string> warnings;
  ~OpenedHandSource();
  // Stops every device, then closes the raw log: a write error (disk full) is returned.
  Status Close();
};

// One row of the table.
struct HandSourceScheme {
  const char* scheme;                         // before the first ':'
  const char* usage;                          // e.g. "bridge:udp://HOST:PORT"
  Status (*check)(const std::string& input);  // the whole --input string
  StatusOr<std::unique_ptr<OpenedHandSource>> (*open)(const std::string& rest,
                                                      const HandSourceOptions& options);
};
const std::vector<HandSourceScheme>& HandSourceSchemes();

// Every scheme's usage, "A, B or C".
std::string HandSourceUsage();
// InvalidArgument saying why when `input` matches no row ("unknown pilot") or its rest does not
// parse.
Status CheckHandSourceInput(const std::string& input);
StatusOr<std::unique_ptr<OpenedHandSource>> OpenHandSource(const HandSourceOptions& options);

}  // namespace vrg
