#include "tests/io_memory/counting_allocator.h"

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace shellsmooth::testing {
namespace {

std::atomic<int64_t> live{0};
std::atomic<int64_t> peak{0};

void* Count(void* p) {
  if (p == nullptr) return nullptr;
  const int64_t now =
      live.fetch_add(static_cast<int64_t>(malloc_usable_size(p)), std::memory_order_relaxed) +
      static_cast<int64_t>(malloc_usable_size(p));
  int64_t seen = peak.load(std::memory_order_relaxed);
  while (now > seen && !peak.compare_exchange_weak(seen, now, std::memory_order_relaxed)) {
  }
  return p;
}

void Uncount(void* p) {
  if (p == nullptr) return;
  live.fetch_sub(static_cast<int64_t>(malloc_usable_size(p)), std::memory_order_relaxed);
  std::free(p);
}

void* Allocate(std::size_t size) {
  void* p = Count(std::malloc(size == 0 ? 1 : size));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void* AllocateAligned(std::size_t size, std::align_val_t alignment) {
  const std::size_t a = static_cast<std::size_t>(alignment);
  void* p = Count(std::aligned_alloc(a, ((size == 0 ? 1 : size) + a - 1) / a * a));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

}  // namespace

int64_t LiveHeapBytes() { return live.load(std::memory_order_relaxed); }

HeapPeak::HeapPeak() : start_(live.load(std::memory_order_relaxed)) {
  peak.store(start_, std::memory_order_relaxed);
}

int64_t HeapPeak::PeakGrowth() const { return peak.load(std::memory_order_relaxed) - start_; }

}  // namespace shellsmooth::testing

using shellsmooth::testing::Allocate;
using shellsmooth::testing::AllocateAligned;
using shellsmooth::testing::Uncount;

void* operator new(std::size_t size) { return Allocate(size); }
void* operator new[](std::size_t size) { return Allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return Allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return Allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) { return AllocateAligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return AllocateAligned(size, a); }
void operator delete(void* p) noexcept { Uncount(p); }
void operator delete[](void* p) noexcept { Uncount(p); }
void operator delete(void* p, std::size_t) noexcept { Uncount(p); }
void operator delete[](void* p, std::size_t) noexcept { Uncount(p); }
void operator delete(void* p, std::align_val_t) noexcept { Uncount(p); }
void operator delete[](void* p, std::align_val_t) noexcept { Uncount(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { Uncount(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { Uncount(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { Uncount(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { Uncount(p); }
