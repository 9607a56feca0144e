// SmoothingServiceImpl::MetricsText: the --metrics-listen page (server/metrics.h, docs/api.md
// "Metrics").
#include <cctype>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/metrics.h"
#include "server/smoothing_service.h"

namespace shellsmooth::server {

std::string SmoothingServiceImpl::MetricsText() const {
  std::string out;
  const std::map<v1::JobState, int> states = jobs_.CountStates();
  std::vector<std::pair<std::string, double>> by_state;
  for (v1::JobState s : {v1::JOB_STATE_QUEUED, v1::JOB_STATE_RUNNING, v1::JOB_STATE_SUCCEEDED,
                         v1::JOB_STATE_FAILED, v1::JOB_STATE_CANCELLED}) {
    std::string name = v1::JobState_Name(s).substr(10);  // after "JOB_STATE_"
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    auto it = states.find(s);
    by_state.push_back({absl::StrCat("state=\"", name, "\""), it == states.end() ? 0 : it->second});
  }
  RenderGauge("shellsmooth_jobs", "Jobs held now (listed jobs and running Smooth calls), by state.",
              "gauge", by_state, &out);
  RenderGauge("shellsmooth_jobs_started_total", "Jobs handed to the workers since start.",
              "counter", {{"", static_cast<double>(jobs_.jobs_started())}}, &out);
  std::vector<std::pair<std::string, double>> used;
  for (MemoryUse use : {MemoryUse::kUpload, MemoryUse::kDecode, MemoryUse::kJob, MemoryUse::kResult,
                        MemoryUse::kCache}) {
    std::string name(MemoryUseName(use));  // "geometry cache" -> "geometry_cache"
    for (char& c : name) c = c == ' ' ? '_' : c;
    used.push_back({absl::StrCat("use=\"", name, "\""), static_cast<double>(budget_.used(use))});
  }
  RenderGauge("shellsmooth_memory_bytes", "Bytes held against the memory budget, by use.", "gauge",
              used, &out);
  RenderGauge("shellsmooth_memory_budget_bytes",
              "The budget (--memory-budget, reservable part) and the caps of results and cache.",
              "gauge",
              {{"limit=\"total\"", static_cast<double>(budget_.limits().total)},
               {"limit=\"results\"", static_cast<double>(budget_.limits().results)},
               {"limit=\"cache\"", static_cast<double>(budget_.limits().cache)}},
              &out);
  const GeometryCacheStats cache = cache_.stats();
  RenderGauge("shellsmooth_geometry_cache_events_total",
              "Geometry cache lookups and changes, by event.", "counter",
              {{"event=\"hit\"", static_cast<double>(cache.hits)},
               {"event=\"miss\"", static_cast<double>(cache.misses)},
               {"event=\"insertion\"", static_cast<double>(cache.insertions)},
               {"event=\"eviction\"", static_cast<double>(cache.evictions)}},
              &out);
  RenderGauge("shellsmooth_geometry_cache_entries", "Prepared geometries in the cache.", "gauge",
              {{"", static_cast<double>(cache.entries)}}, &out);
  RenderGauge("shellsmooth_runner_tasks", "Tasks of the job workers, waiting and running.", "gauge",
              {{"state=\"queued\"", static_cast<double>(runner_.queued())},
               {"state=\"running\"", static_cast<double>(runner_.running())}},
              &out);
  if (options_.state_store != nullptr) {
    RenderGauge("shellsmooth_state_dir_bytes", "Bytes of the job files in the state directory.",
                "gauge", {{"", static_cast<double>(options_.state_store->DiskBytes())}}, &out);
  }
  Metrics().Render(&out);
  return out;
}

}  // namespace shellsmooth::server
