#include "recorder/live_episode.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/options.h"

namespace vrg {

void BridgePilotState::Push(const BridgeSample& sample) {
  const BridgePacket& p = sample.packet;
  BridgeClockMap& clock = clocks_[p.stream];
  clock.Observe(p.sender_time_ns, sample.host_time_ns);
  pending_.push_back({clock.ToHost(p.sender_time_ns), p});
}

void BridgePilotState::Advance(int64_t as_of_ns) {
  while (pending_head_ < pending_.size() && pending_[pending_head_].stamp_ns <= as_of_ns) {
    const Stamped& s = pending_[pending_head_++];
    Apply(s.packet, s.stamp_ns);
  }
  if (headset_.valid && headset_stream_ >= 0) {
    Rigid3d pose;
    if (PoseAt(static_cast<uint16_t>(headset_stream_), as_of_ns, &pose) != PoseQuery::kUnknown) {
      headset_.world_from_head = pose;
    }
  }
  if (pending_head_ == pending_.size()) {
    pending_.clear();
    pending_head_ = 0;
  } else if (pending_head_ >= 1024) {
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<ptrdiff_t>(pending_head_));
    pending_head_ = 0;
  }
  Expire(as_of_ns);
}

void BridgePilotState::Apply(const BridgePacket& p, int64_t stamp_ns) {
  if (p.type == BridgeMessage::kStreamInfo) {
    roles_[p.stream] = p.info.role;
    names_[p.stream] = p.info.name;
    return;
  }
  if (p.type == BridgeMessage::kPose || p.type == BridgeMessage::kHand ||
      p.type == BridgeMessage::kGlove) {
    NoteData(p.stream, stamp_ns);
  }
  if (p.type == BridgeMessage::kPose) {
    const uint32_t need = kBridgePositionValid | kBridgeOrientationValid;
    if ((p.pose.flags & need) != need) return;
    PoseSample sample;
    sample.time_ns = stamp_ns;
    sample.world_from_device = p.pose.world_from_device;
    sample.velocity_valid = (p.pose.flags & kBridgeVelocityValid) != 0;
    sample.linear_velocity_mps = p.pose.linear_velocity_mps;
    sample.angular_velocity_radps = p.pose.angular_velocity_radps;
    poses_.try_emplace(p.stream, 64, 50'000'000).first->second.Push(sample);
    const auto role = roles_.find(p.stream);
    if (role == roles_.end()) return;
    if (role->second == BridgeRole::kHeadset) {
      headset_.valid = true;
      headset_.world_from_head = p.pose.world_from_device;
      headset_ns_ = stamp_ns;
      headset_stream_ = p.stream;
    } else if (role->second == BridgeRole::kLeftWrist || role->second == BridgeRole::kRightWrist) {
      const int h = role->second == BridgeRole::kLeftWrist ? 0 : 1;
      wrist_[h] = p.pose.world_from_device;
      wrist_ns_[h] = stamp_ns;
      ComposeGloveHand(h, stamp_ns);
    }
    return;
  }
  if (p.type == BridgeMessage::kGlove) {
    const int h = static_cast<int>(p.glove.side);
    glove_[h] = p.glove;
    glove_ns_[h] = stamp_ns;
    ComposeGloveHand(h, stamp_ns);
    return;
  }
  if (p.type != BridgeMessage::kHand) return;
  const int h = static_cast<int>(p.hand_side);
  hands_[h] = p.hand;
  hands_[h].time_ns = stamp_ns;
  hand_ns_[h] = stamp_ns;
  last_data_ns_ = std::max(last_data_ns_, stamp_ns);
}

void BridgePilotState::NoteData(uint16_t stream, int64_t stamp_ns) {
  auto [it, first] = data_ns_.try_emplace(stream, stamp_ns);
  if (first) return;
  if (stamp_ns - it->second > kGapNs) {
    const auto name = names_.find(stream);
    const auto role = roles_.find(stream);
    const std::string device =
        "bridge:" + (name != names_.end() && !name->second.empty() ? name->second
                     : role != roles_.end()                        ? BridgeRoleName(role->second)
                                            : "stream " + std::to_string(stream));
    DeviceNotice n;
    n.lost = false;
    n.device = device;
    n.detail = "no data";
    n.time_ns = stamp_ns;
    n.gap_ns = stamp_ns - it->second;
    gaps_.push_back(n);
  }
  it->second = std::max(it->second, stamp_ns);
}

std::vector<BridgePilotState::PoseStream> BridgePilotState::pose_streams() const {
  std::vector<PoseStream> out;
  for (const auto& [stream, history] : poses_) {
    PoseStream s;
    s.stream = stream;
    if (const auto r = roles_.find(stream); r != roles_.end()) s.role = r->second;
    if (const auto n = names_.find(stream); n != names_.end()) s.name = n->second;
    s.newest_ns = history.newest_ns();
    out.push_back(s);
  }
  return out;
}

PoseQuery BridgePilotState::PoseAt(uint16_t stream, int64_t time_ns,
                                   Rigid3d* world_from_device) const {
  const auto h = poses_.find(stream);
  return h == poses_.end() ? PoseQuery::kUnknown : h->second.Query(time_ns, world_from_device);
}

void BridgePilotState::ComposeGloveHand(int h, int64_t stamp_ns) {
  if (glove_ns_[h] < 0 || wrist_ns_[h] < 0) return;
  if (stamp_ns - glove_ns_[h] > stale_ns_ || stamp_ns - wrist_ns_[h] > stale_ns_) return;
  hands_[h] = HandFromGlove(glove_[h], wrist_[h], glove_ns_[h], glove_skeleton_);
  hand_ns_[h] = std::min(glove_ns_[h], wrist_ns_[h]);  // stale when either is
  last_data_ns_ = std::max(last_data_ns_, stamp_ns);
}

void BridgePilotState::Expire(int64_t as_of_ns) {
  for (int h = 0; h < 2; ++h) {
    if (hand_ns_[h] >= 0 && as_of_ns - hand_ns_[h] > stale_ns_) hands_[h].active = false;
  }
  if (headset_ns_ >= 0 && as_of_ns - headset_ns_ > stale_ns_) headset_.valid = false;
}

StatusOr<std::unique_ptr<BridgeHandSource>> BridgeHandSource::Start(const std::string& address,
                                                                    double stale_s,
                                                                    RawLogWriter* raw_log,
                                                                    double glove_scale) {
  BridgeReceiverOptions o;
  VRG_RETURN_IF_ERROR(ParseUdpAddress(address, &o.host, &o.port));
  o.raw_log = raw_log;
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<BridgeReceiver> receiver, BridgeReceiver::Start(o));
  std::unique_ptr<BridgeHandSource> s(new BridgeHandSource(static_cast<int64_t>(stale_s * 1e9),
                                                           GloveSkeleton().Scaled(glove_scale)));
  s->receiver_ = std::move(receiver);
  s->address_ = "udp://" + o.host + ":" + std::to_string(s->receiver_->port());
  return s;
}

namespace {
nlohmann::json BridgeStatsJson(const BridgeStats& s) {
  return {{"datagrams", s.datagrams},   {"accepted", s.accepted},          {"garbage", s.garbage},
          {"duplicates", s.duplicates}, {"reordered", s.reordered},        {"lost", s.lost},
          {"restarts", s.restarts},     {"ring_overflow", s.ring_overflow}};
}
}  // namespace

nlohmann::json BridgeHandSource::StatsJson() const {
  return {{"bridge", BridgeStatsJson(stats())}};
}

nlohmann::json RawLogHandSource::StatsJson() const {
  return {{"bridge", BridgeStatsJson(stats())}};
}

void BridgeHandSource::Poll(int64_t as_of_ns) {
  BridgeSample sample;
  while (receiver_->Pop(&sample)) pilot_.Push(sample);
  pilot_.Advance(as_of_ns);
}

StatusOr<std::unique_ptr<RawLogHandSource>> RawLogHandSource::Open(const std::string& path,
                                                                   double stale_s) {
  VRG_ASSIGN_OR_RETURN(RawLog log, ReadRawLog(path));
  double glove_scale = 1;
  const nlohmann::json header = nlohmann::json::parse(log.header_json, nullptr, false);
  if (header.is_object() && header.contains("devices") && header["devices"].is_array()) {
    for (const nlohmann::json& d : header["devices"]) {
      if (!d.is_object() || d.value("kind", "") != "bridge" || !d.contains("glove_scale")) continue;
      if (!d["glove_scale"].is_number() || !(d["glove_scale"].get<double>() > 0)) {
        return Status::AtField(StatusCode::kDataLoss, path, "header devices[bridge].glove_scale",
                               "must be a positive number");
      }
      glove_scale = d["glove_scale"].get<double>();
    }
  }
  std::unique_ptr<RawLogHandSource> s(new RawLogHandSource(static_cast<int64_t>(stale_s * 1e9),
                                                           GloveSkeleton().Scaled(glove_scale)));
  s->path_ = path;
  s->truncated_ = log.truncated;
  for (RawRecord& r : log.records) {
    if (r.kind == RawKind::kBridgeDatagram) s->datagrams_.push_back(std::move(r));
  }
  if (s->datagrams_.empty()) {
    return Status::InvalidArgument(path + ": no pose-bridge datagrams to replay" +
                                   (log.truncated.empty() ? "" : " (" + log.truncated + ")"));
  }
  for (size_t i = 1; i < s->datagrams_.size(); ++i) {
    if (s->datagrams_[i].host_ns < s->datagrams_[i - 1].host_ns) {
      return Status::AtField(StatusCode::kDataLoss, path,
                             "record " + std::to_string(i) + " host_monotonic_ns",
                             "goes back in time");
    }
  }
  return s;
}

void RawLogHandSource::Poll(int64_t as_of_ns) {
  if (anchor_ns_ < 0) anchor_ns_ = as_of_ns;
  const int64_t first_ns = datagrams_.front().host_ns;
  log_time_ns_ = first_ns + (as_of_ns - anchor_ns_);
  while (next_ < datagrams_.size() &&
         anchor_ns_ + (datagrams_[next_].host_ns - first_ns) <= as_of_ns) {
    const RawRecord& r = datagrams_[next_++];
    const std::optional<BridgePacket> p =
        filter_.Accept(reinterpret_cast<const uint8_t*>(r.bytes.data()), r.bytes.size());
    if (p) pilot_.Push(BridgeSample{anchor_ns_ + (r.host_ns - first_ns), *p});
  }
  pilot_.Advance(as_of_ns);
}

StatusOr<std::unique_ptr<ViveImuDevice>> ReopenViveHeadset(HidBackend* backend,
                                                           const HidDeviceInfo& imu,
                                                           const ViveImuDeviceOptions& io,
                                                           std::unique_ptr<RawHidLogger>* lightcap,
                                                           uint16_t lightcap_stream) {
  VRG_ASSIGN_OR_RETURN(const std::vector<HidDeviceInfo> now, FindViveImuInterfaces(backend));
  for (const HidDeviceInfo& d : now) {
    if (d.product_id != imu.product_id || d.serial != imu.serial) continue;
    VRG_ASSIGN_OR_RETURN(std::unique_ptr<ViveImuDevice> device,
                         ViveImuDevice::Open(backend, d, io));
    if (lightcap != nullptr && io.raw_log != nullptr && (!*lightcap || (*lightcap)->lost())) {
      StatusOr<std::vector<HidDeviceInfo>> same = backend->Enumerate(d.vendor_id, d.product_id);
      for (const HidDeviceInfo& l : same.ok() ? *same : std::vector<HidDeviceInfo>{}) {
        if (l.interface_number != 1 || l.serial != d.serial) continue;
        lightcap->reset();  // the lost logger's reader has stopped; release its handle first
        StatusOr<std::unique_ptr<RawHidLogger>> logger =
            RawHidLogger::Open(backend, l, io.raw_log, lightcap_stream);
        if (logger.ok()) *lightcap = std::move(*logger);
        break;
      }
    }
    return device;
  }
  return Status::NotFound("not back yet");
}

ImuHeadsetSource::ImuHeadsetSource(std::unique_ptr<HandSource> inner,
                                   std::unique_ptr<ViveImuDevice> imu, uint16_t product_id,
                                   const Vec3d& eye_m, const Vec3d& forward, Reopen reopen,
                                   HotplugMonitor* hotplug, double retry_s)
    : inner_(std::move(inner)),
      imu_(std::move(imu)),
      axes_(ImuAxisSignsFor(product_id, imu_->config())),
      name_("vive:" +
            (imu_->config().serial.empty() ? std::string("unknown") : imu_->config().serial)),
      eye_m_(eye_m),
      forward_(forward),
      reopen_(std::move(reopen)),
      hotplug_(hotplug),
      retry_ns_(static_cast<int64_t>(retry_s * 1e9)) {
  readings_.reserve(4096);
}

ImuHeadsetSource::~ImuHeadsetSource() {
  if (reopen_thread_.joinable()) reopen_thread_.join();
}

std::string ImuHeadsetSource::description() const { return name_ + "+" + inner_->description(); }

void ImuHeadsetSource::StartReopen() {
  if (reopen_thread_.joinable()) reopen_thread_.join();
  reopen_done_.store(false);
  reopen_thread_ = std::thread([this] {
    reopened_ = reopen_();
    reopen_done_.store(true);
  });
}

void ImuHeadsetSource::Poll(int64_t now_ns) {
  inner_->Poll(now_ns);  // the IMU's orientation is always the newest
  hotplug_events_.clear();
  if (hotplug_ != nullptr) hotplug_->Drain(&hotplug_events_);
  if (imu_->lost()) {
    if (!lost_reported_) {
      lost_reported_ = true;
      notices_.push_back({true, name_, imu_->lost_reason(), now_ns});
      next_retry_ns_ = now_ns + retry_ns_;
    }
    // A reopen that finished: swap the device in and start the filter over (a new device clock).
    if (reopen_thread_.joinable() && reopen_done_.load()) {
      reopen_thread_.join();
      if (reopened_.ok() && *reopened_) {
        lost_samples_before_ += imu_->lost_samples();
        overflow_before_ += imu_->ring_overflow();
        imu_ = std::move(*reopened_);
        last_device_ns_ = -1;
        last_overflow_ = 0;
        filter_ = OrientationFilter();
        aligned_ = false;
        lost_reported_ = false;
        ++reconnects_;
        notices_.push_back({false, name_, "", now_ns});
      }
      reopened_ = std::unique_ptr<ViveImuDevice>();
    }
    const bool arrived =
        std::any_of(hotplug_events_.begin(), hotplug_events_.end(),
                    [](const HotplugEvent& e) { return e.arrived && e.vendor_id == 0x28de; });
    if (reopen_ && imu_->lost() && !reopen_thread_.joinable() &&
        (arrived || now_ns >= next_retry_ns_)) {
      next_retry_ns_ = now_ns + retry_ns_;
      StartReopen();
    }
  }
  readings_.clear();
  if (imu_->Poll(&readings_).ok()) {
    const uint64_t overflow = static_cast<uint64_t>(imu_->ring_overflow());
    for (const ViveImuReading& r : readings_) {
      if (last_device_ns_ >= 0 && r.device_ns - last_device_ns_ > kImuGapNs) {
        DeviceNotice n;
        n.lost = false;
        n.device = name_;
        n.detail = overflow > last_overflow_ ? "reports dropped (ring overflow)" : "samples lost";
        n.time_ns = now_ns;
        n.gap_ns = r.device_ns - last_device_ns_;
        notices_.push_back(n);
        ++gaps_;
      }
      last_device_ns_ = std::max(last_device_ns_, r.device_ns);
      const Vec3d& s = axes_.sign;
      filter_.Update(r.device_ns,
                     {r.gyro_radps.x * s.x, r.gyro_radps.y * s.y, r.gyro_radps.z * s.z},
                     {r.accel_mps2.x * s.x, r.accel_mps2.y * s.y, r.accel_mps2.z * s.z});
    }
    samples_ += static_cast<int64_t>(readings_.size());
    last_overflow_ = overflow;
  }
  if (filter_.initialized() && !aligned_) {
    // Turn about +y so that the head's -z, projected on the floor, points along `forward`.
    const Vec3d look = filter_.world_from_imu().Rotate({0, 0, -1});
    const double have = std::atan2(-look.x, -look.z), want = std::atan2(-forward_.x, -forward_.z);
    world_from_filter_ = Quatd::FromAxisAngle({0, 1, 0}, want - have);
    aligned_ = true;
  }
}

HeadsetPose ImuHeadsetSource::headset() const {
  const HeadsetPose from_inner = inner_->headset();
  if (from_inner.valid || !aligned_ || imu_->lost()) return from_inner;
  HeadsetPose h;
  h.valid = true;
  h.world_from_head.rotation = world_from_filter_ * filter_.world_from_imu();
  h.world_from_head.translation = eye_m_;
  return h;
}

nlohmann::json ImuHeadsetSource::StatsJson() const {
  nlohmann::json j = inner_->StatsJson();
  if (j.is_null()) j = nlohmann::json::object();
  j["imu"] = {{"device", name_},
              {"samples", samples_},
              {"lost_samples", lost_samples_before_ + imu_->lost_samples()},
              {"ring_overflow", overflow_before_ + imu_->ring_overflow()},
              {"gaps", gaps_},
              {"reconnects", reconnects_}};
  return j;
}

std::vector<DeviceNotice> ImuHeadsetSource::TakeDeviceNotices() {
  std::vector<DeviceNotice> out = inner_->TakeDeviceNotices();
  out.insert(out.end(), notices_.begin(), notices_.end());
  notices_.clear();
  return out;
}

Status LiveEpisodeOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(wait_for_data_s > 0, "LiveEpisodeOptions.wait_for_data_s", "must be > 0"));
  VRG_RETURN_IF_ERROR(
      CheckOption(quiet_end_s > 0, "LiveEpisodeOptions.quiet_end_s", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOption(max_input_lag_s >= 0 && std::isfinite(max_input_lag_s),
                                  "LiveEpisodeOptions.max_input_lag_s", "must be >= 0"));
  VRG_RETURN_IF_ERROR(gestures.Check());
  return CheckOption(max_seconds > 0, "LiveEpisodeOptions.max_seconds", "must be > 0");
}

StatusOr<EpisodeResult> RunLiveEpisode(const VolunteerOptions& vo, const LiveEpisodeOptions& o,
                                       HandSource* source, Clock* clock,
                                       EpisodeRecorder* recorder) {
  VRG_RETURN_IF_ERROR(vo.Check());
  VRG_RETURN_IF_ERROR(o.Check());
  GarmentAsset garment;
  if (vo.asset) {
    garment = *vo.asset;
  } else {
    VRG_ASSIGN_OR_RETURN(garment, MakeProceduralGarment(vo.garment));
  }
  VRG_ASSIGN_OR_RETURN(const SimModel model, CompileSimModel(std::move(garment), vo.sim));
  Rng rng = VolunteerRng(vo.garment.seed);
  VRG_ASSIGN_OR_RETURN(std::unique_ptr<ClothState> state,
                       ClothState::Create(model, EpisodeStartPlacement(model, vo.task, &rng)));

  // Wait for the pilot's hands: data from within the last quiet_end_s (a stream that is still
  // flowing, e.g. into the next episode of a session), or newer.
  const int64_t quiet_ns = static_cast<int64_t>(o.quiet_end_s * 1e9);
  const int64_t waiting_since = clock->NowNs();
  const int64_t wait_until = waiting_since + static_cast<int64_t>(o.wait_for_data_s * 1e9);
  // A pilot who just signed "save and next" for the previous episode may still hold it: this
  // episode starts once the hands leave that gesture, so it is not saved at once too.
  auto showing_save = [&] {
    const std::array<HandInput, 2>& h = source->hands();
    return CommandForGestures(ClassifyGesture(h[0], o.gestures),
                              ClassifyGesture(h[1], o.gestures)) == SessionCommand::kSaveAndNext;
  };
  for (;;) {
    source->Poll(clock->NowNs());
    if (source->last_data_ns() >= 0 && source->last_data_ns() >= waiting_since - quiet_ns &&
        !showing_save()) {
      break;
    }
    if (clock->NowNs() > wait_until) {
      return Status::IoError(source->description() + ": no hand data (other than the save " +
                             "gesture) within " + FormatNumber(o.wait_for_data_s) + " s");
    }
    clock->SleepUntilNs(clock->NowNs() + 2'000'000);
  }

  const int64_t wall_start_ns = MonotonicNowNs();
  EpisodeResult r;
  r.task = vo.task;
  r.vertices = static_cast<int64_t>(model.rest.size());
  VRG_RETURN_IF_ERROR(recorder->Begin(model, *state));
  recorder->Phase(vo.task == Task::kFlattening ? "drop" : "settle", state->time_ns());
  const double settle_s = vo.task == Task::kFlattening ? 1.5 : 0.3;
  const int64_t settle_substeps = std::llround(settle_s / model.options.substep_s);
  const int64_t max_substeps = std::llround(o.max_seconds / model.options.substep_s);
  const std::array<HandInput, 2> none{};
  auto drain = [&] {
    for (const SimEvent& e : state->events()) r.events.push_back(e);
    state->ClearEvents();
  };
  // Devices lost or back (an unplug mid-episode is an event, not a crash), stamped when the source
  // saw them: the live recorder's times are the same clock's (one lost while waiting for the pilot
  // is stamped before the episode's start).
  const int64_t episode_start_ns = clock->NowNs();
  auto record_notices = [&] {
    for (const DeviceNotice& n : source->TakeDeviceNotices()) {
      if (n.gap_ns > 0) {
        // A gap that began before the episode (a pause between episodes) is not this one's.
        if (n.time_ns - n.gap_ns < episode_start_ns) continue;
        recorder->DeviceGap(n.device, n.gap_ns, n.detail, n.time_ns);
        continue;
      }
      recorder->DeviceEvent(n.lost ? "device_lost" : "device_reconnected", n.device, n.detail,
                            n.time_ns);
    }
  };
  for (int64_t k = 0; k < settle_substeps; ++k) {
    source->Poll(clock->NowNs());  // keep the ring drained; the hands wait for the garment
    record_notices();
    VRG_RETURN_IF_ERROR(recorder->Substep(model, none, state.get()));
    drain();
  }
  r.coverage_start = Coverage(model, state->positions());
  r.key_frame_names.push_back("start");
  r.key_frames.push_back(state->positions());
  recorder->Phase("live", state->time_ns());
  std::string end_reason = "max_seconds";
  const int64_t max_lag_ns = static_cast<int64_t>(o.max_input_lag_s * 1e9);
  int64_t max_lag_ns_seen = 0;
  for (int64_t k = settle_substeps; k < max_substeps; ++k) {
    // The hands as of the clock time this state stands for (behind the clock after a hitch).
    const int64_t now = clock->NowNs();
    const int64_t paced = recorder->PacedClockNs(state->time_ns()).value_or(now);
    max_lag_ns_seen = std::max(max_lag_ns_seen, now - paced);
    const int64_t as_of = std::max(std::min(now, paced), now - max_lag_ns);
    source->Poll(as_of);
    record_notices();  // also what the last Poll saw before the source went quiet
    if (as_of - source->last_data_ns() > quiet_ns) {
      end_reason = "source_quiet";
      break;
    }
    recorder->SetHeadset(source->headset());
    VRG_RETURN_IF_ERROR(recorder->Substep(model, source->hands(), state.get()));
    drain();
    if (std::count(recorder->commands().begin(), recorder->commands().end(),
                   SessionCommand::kSaveAndNext) > 0) {
      end_reason = "gesture";
      break;
    }
  }
  r.sim_s = NsToSeconds(state->time_ns());
  r.max_lag_s = NsToSeconds(max_lag_ns_seen);
  r.key_frame_names.push_back("end (" + end_reason + ")");
  r.key_frames.push_back(state->positions());
  recorder->Phase("done", state->time_ns());
  EpisodeResult result = FinishEpisode(model, *state, wall_start_ns, &r);
  VRG_RETURN_IF_ERROR(recorder->End(model, *state, result));
  return result;
}

}  // namespace vrg
