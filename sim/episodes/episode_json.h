// JSON forms of the scripted volunteer's episode metrics, of scenario results and of simulator
// events, shared by `vrgarment simulate --json`, the recording footer and the session log.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "sim/cloth/scenarios.h"
#include "sim/episodes/volunteer.h"

namespace vrg {

// [{"time_s", "type": "grasp"|"release", "hand", "vertex", "nodes"}, ...]
nlohmann::json SimEventsJson(const std::vector<SimEvent>& events);
nlohmann::json SimEventJson(const SimEvent& event);

// Coverage, improvement, alignment, per-fold results, sanity; no events, no key frames.
nlohmann::json EpisodeMetricsJson(const EpisodeResult& result);

// A run of one episode (`vrgarment simulate --task`): the metrics, with the category, seed,
// events, wall time and substep timing.
nlohmann::json EpisodeRunJson(const VolunteerOptions& options, const EpisodeResult& result);

// A scenario's options and result: what ran, the cloth statistics, events, warnings and timing.
nlohmann::json ScenarioResultJson(const ScenarioOptions& options, const ScenarioResult& result);

}  // namespace vrg
