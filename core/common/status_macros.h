// Helpers for absl::Status propagation (Abseil 20220623 has no RETURN_IF_ERROR).
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define SHELLSMOOTH_CONCAT_INNER_(a, b) a##b
#define SHELLSMOOTH_CONCAT_(a, b) SHELLSMOOTH_CONCAT_INNER_(a, b)

// Returns from the enclosing function if `expr` (an absl::Status) is not OK.
#define RETURN_IF_ERROR(expr)                              \
  do {                                                     \
    ::absl::Status shellsmooth_status_ = (expr);           \
    if (!shellsmooth_status_.ok()) return shellsmooth_status_; \
  } while (false)

// `ASSIGN_OR_RETURN(auto x, MakeX());` — assigns the value of an absl::StatusOr or returns
// its error status.
#define ASSIGN_OR_RETURN(lhs, expr) \
  ASSIGN_OR_RETURN_IMPL_(SHELLSMOOTH_CONCAT_(shellsmooth_statusor_, __LINE__), lhs, expr)
#define ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                           \
  if (!tmp.ok()) return std::move(tmp).status(); \
  lhs = std::move(tmp).value()
