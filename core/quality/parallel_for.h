// Internal helper of core/quality: runs fn(i) for i in [0, n), with oneTBB when the module was
// built with it (SHELLSMOOTH_QUALITY_HAVE_TBB), else in a plain loop. fn must be thread-safe
// for distinct i.
#pragma once

#include <cstdint>

#ifdef SHELLSMOOTH_QUALITY_HAVE_TBB
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

namespace shellsmooth::quality::internal {

template <typename Fn>
void ParallelFor(int64_t n, int64_t grain, const Fn& fn) {
#ifdef SHELLSMOOTH_QUALITY_HAVE_TBB
  if (n > grain) {
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, grain),
                      [&fn](const tbb::blocked_range<int64_t>& range) {
                        for (int64_t i = range.begin(); i != range.end(); ++i) fn(i);
                      });
    return;
  }
#else
  (void)grain;
#endif
  for (int64_t i = 0; i < n; ++i) fn(i);
}

}  // namespace shellsmooth::quality::internal
