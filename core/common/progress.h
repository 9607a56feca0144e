// Progress reporting of long-running core calls: one row per stage step, delivered through a
// callback passed per call (never global). The per-iteration rows of a smoothing report are the
// same rows.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace shellsmooth {

struct ProgressEvent {
  std::string stage;  // "init", "global", "local", "done"
  int iteration = 0;
  int active_curves = 0;
  int active_faces = 0;
  int failing = 0;  // local: elements failing the target; global: distortion below threshold
  double max_move_rel = 0.0;     // largest node move / local element size (fraction)
  double min_distortion = 0.0;
  double mean_distortion = 0.0;
  double elapsed_s = 0.0;        // seconds since the call started
  // local with a criteria set (LocalSmoothOptions::criteria): elements failing each criterion,
  // in the set's order (`failing` then counts those failing any), and the mean quality index
  // (core/quality/criteria.h). Empty / 0 otherwise.
  std::vector<int> criteria_failing;
  double quality_index = 0.0;
};

// Called from the calling thread of the core function, between units of work. May be empty.
using ProgressSink = std::function<void(const ProgressEvent&)>;

}  // namespace shellsmooth
