// A counting global allocator for memory tests: the test binary that links
// counting_allocator.cc replaces operator new / delete (every form) with malloc-based versions
// that keep the live heap bytes (malloc_usable_size) and their peak. Memory malloc'ed directly
// (zlib's window, for one) is not counted.
#pragma once

#include <cstdint>

namespace shellsmooth::testing {

// Live bytes allocated through operator new and not yet deleted.
int64_t LiveHeapBytes();

// Peak of LiveHeapBytes() during a scope, relative to its value when the scope began.
class HeapPeak {
 public:
  HeapPeak();
  // Largest growth of the live heap since construction, bytes.
  int64_t PeakGrowth() const;

 private:
  int64_t start_;
};

}  // namespace shellsmooth::testing
