// The drain on SIGTERM (docs/api.md "Drain") and its time budget. Kubernetes sends SIGTERM after
// the pod's preStop hook and kills the container terminationGracePeriodSeconds after the hook
// started; the server's --grace-period is what running jobs get in between, the margin the
// checkpoint of what is left and the end of open calls. deploy/base uses exactly these values
// (tests/deploy/validate.mjs checks preStop + grace + margin = terminationGracePeriodSeconds).
#pragma once

namespace shellsmooth::server {

inline constexpr double kTerminationGracePeriodSeconds = 600;  // deploy/base
inline constexpr double kPreStopSeconds = 5;                   // deploy/base preStop sleep
inline constexpr double kDrainMarginSeconds = 25;              // checkpoint + closing open calls
// The default --grace-period.
inline constexpr double kDefaultGracePeriodSeconds =
    kTerminationGracePeriodSeconds - kPreStopSeconds - kDrainMarginSeconds;

}  // namespace shellsmooth::server
