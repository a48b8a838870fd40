// The pose bridge's cost and latency: hand messages (864-byte payload, 26 joints) sent over
// loopback at 200 Hz per hand, received by BridgeReceiver (reader thread: parse, sequence window,
// SPSC ring) and popped by a consumer that polls every 0.5 ms, as the VR loop would. Reports the
// latency from send to Pop() and the consumer's cost per Pop; baseline in the same run: the same
// datagrams through a bare UDP socket, received by a thread blocked in recv() (kernel + wake-up,
// no parsing). Also the parser alone (packets/s). Medians over repetitions; docs/BENCHMARKS.md.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "core/time.h"
#include "devices/bridge/bridge_receiver.h"

namespace vrg {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
}

BridgePacket Hand(int side, int64_t t) {
  BridgePacket p;
  p.type = BridgeMessage::kHand;
  p.stream = static_cast<uint16_t>(side + 1);
  p.hand_side = static_cast<HandSide>(side);
  p.sender_time_ns = t;
  p.hand.active = true;
  for (int k = 0; k < kNumHandJoints; ++k) {
    p.hand.joints[k].world_from_joint.translation = {0.01 * k, 0.9, 0.1};
    p.hand.joints[k].position_valid = p.hand.joints[k].orientation_valid = true;
  }
  return p;
}

struct Figures {
  double bridge_p50_us, bridge_p95_us, bare_p50_us, bare_p95_us, pop_ns, parse_per_s;
  int64_t lost;
};

Figures RunOnce(int messages) {
  Figures f{};
  // Bridge path.
  auto receiver = BridgeReceiver::Start({});
  auto sender = BridgeSender::Connect("127.0.0.1", (*receiver)->port());
  std::vector<double> latency, pop_cost;
  std::atomic<bool> done{false};
  std::thread consumer([&] {
    BridgeSample s;
    while (!done.load()) {
      for (;;) {
        const int64_t t0 = MonotonicNowNs();
        const bool got = (*receiver)->Pop(&s);
        const int64_t t1 = MonotonicNowNs();
        if (!got) break;
        pop_cost.push_back(static_cast<double>(t1 - t0));
        latency.push_back((t1 - s.packet.sender_time_ns) * 1e-3);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  for (int i = 0; i < messages; ++i) {
    (void)(*sender)->Send(Hand(i % 2, MonotonicNowNs()));
    std::this_thread::sleep_for(std::chrono::microseconds(2500));  // 2 x 200 Hz
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  done = true;
  consumer.join();
  f.bridge_p50_us = Median(latency);
  f.bridge_p95_us = Percentile(latency, 0.95);
  f.pop_ns = Median(pop_cost);
  f.lost = (*receiver)->stats().lost;

  // Baseline: the same bytes over a bare socket to a thread blocked in recv().
  const int rx = socket(AF_INET, SOCK_DGRAM, 0), tx = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t len = sizeof(a);
  getsockname(rx, reinterpret_cast<sockaddr*>(&a), &len);
  connect(tx, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  std::vector<double> bare;
  std::thread reader([&] {
    std::vector<uint8_t> buf(2048);
    for (int i = 0; i < messages; ++i) {
      if (recv(rx, buf.data(), buf.size(), 0) < 8) break;
      int64_t sent = 0;
      std::memcpy(&sent, buf.data() + 16, 8);  // sender_time_ns
      bare.push_back((MonotonicNowNs() - sent) * 1e-3);
    }
  });
  std::vector<uint8_t> bytes;
  for (int i = 0; i < messages; ++i) {
    bytes.clear();
    EncodeBridgePacket(Hand(i % 2, MonotonicNowNs()), &bytes);
    send(tx, bytes.data(), bytes.size(), 0);
    std::this_thread::sleep_for(std::chrono::microseconds(2500));
  }
  reader.join();
  close(rx);
  close(tx);
  f.bare_p50_us = Median(bare);
  f.bare_p95_us = Percentile(bare, 0.95);

  // The parser alone.
  bytes.clear();
  EncodeBridgePacket(Hand(1, 1), &bytes);
  const int n = 200000;
  const int64_t t0 = MonotonicNowNs();
  int ok = 0;
  for (int i = 0; i < n; ++i) ok += ParseBridgePacket(bytes.data(), bytes.size()).ok();
  f.parse_per_s = ok / ((MonotonicNowNs() - t0) * 1e-9);
  return f;
}

}  // namespace
}  // namespace vrg

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 3;
  const int messages = argc > 2 ? std::atoi(argv[2]) : 2000;
  std::vector<double> b50, b95, r50, r95, pop, parse;
  int64_t lost = 0;
  for (int r = 0; r < reps; ++r) {
    const vrg::Figures f = vrg::RunOnce(messages);
    b50.push_back(f.bare_p50_us);
    b95.push_back(f.bare_p95_us);
    r50.push_back(f.bridge_p50_us);
    r95.push_back(f.bridge_p95_us);
    pop.push_back(f.pop_ns);
    parse.push_back(f.parse_per_s);
    lost += f.lost;
    std::fprintf(stderr, "bridge_bench: repetition %d of %d done\n", r + 1, reps);
  }
  using vrg::Median;
  std::printf(
      "bridge benchmark: %d hand messages (896-byte datagrams) per repetition at 400/s, "
      "%d repetitions, medians\n",
      messages, reps);
  std::printf("  bare UDP to a blocked recv() (baseline): latency p50 %.1f us, p95 %.1f us\n",
              Median(b50), Median(b95));
  std::printf(
      "  bridge to a consumer polling every 0.5 ms: latency p50 %.1f us (%.2fx), p95 "
      "%.1f us; consumer cost per Pop %.0f ns; %lld lost\n",
      Median(r50), Median(r50) / Median(b50), Median(r95), Median(pop),
      static_cast<long long>(lost));
  std::printf("  parser alone: %.2f M hand packets/s\n", Median(parse) * 1e-6);
  return 0;
}
