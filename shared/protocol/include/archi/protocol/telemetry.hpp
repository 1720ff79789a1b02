#pragma once
// Core → console: one sample per control tick, published into a ring the core never waits
// on (layout.hpp). Consecutive `tick` numbers mean no sample was lost.
#include <cstdint>

#include "archi/distribution/force_distribution.hpp"
#include "archi/protocol/core_state.hpp"
#include "archi/protocol/wire.hpp"

namespace archi {

/// Bits of TelemetrySample::flags.
enum TelemetryFlag : std::uint32_t {
  kDrivesEnabled = 1u << 0,     ///< power stage on
  kSaturated = 1u << 1,         ///< drive forces were scaled down to the force limit
  kWrenchInfeasible = 1u << 2,  ///< no strategy could produce the wrench within the limit
  kPoseInvalid = 1u << 3,       ///< the forward model found no pose this tick
  kJogAtBoundary = 1u << 4,     ///< a jog was stopped at the workspace boundary
  kOverrun = 1u << 5,           ///< this tick woke up after its deadline had passed
  kRealtime = 1u << 6,          ///< the loop runs SCHED_FIFO with locked memory
  kClientAttached = 1u << 7,    ///< a client holds the command channel
  kSpindleOn = 1u << 8,         ///< the program's M3 is in force (the output, where wired)
};

struct TelemetrySample {
  std::uint64_t tick = 0;       ///< control tick number since the core started (1 per period)
  std::int64_t time_ns = 0;     ///< CLOCK_MONOTONIC of the tick's wake-up (ns)
  double time = 0.0;            ///< s since the core started
  Vec3 desired{};               ///< x_d: setpoint pose (m, m, rad)
  Vec3 desired_velocity{};      ///< ẋ_d (m/s, m/s, rad/s)
  Vec3 measured{};              ///< x from the forward model (m, m, rad)
  Vec3 measured_velocity{};     ///< ẋ estimate (m/s, m/s, rad/s)
  Vec3 error{};                 ///< tracking error x_d − x (m, m, rad)
  Vec4 drive_position{};        ///< q, encoder positions (m)
  Vec4 drive_force{};           ///< F_d written to the drives (N), within the force limit
  Vec3 wrench{};                ///< F_nac asked of the distribution (N, N, N·m)
  double internal_force = 0.0;  ///< λ, the null-space component of F_d (N)
  double feed = 0.0;            ///< current feed ratio along the trajectory (0 = stopped)
  std::uint32_t flags = 0;      ///< TelemetryFlag bits
  CoreState state = CoreState::disabled;
  FaultCode fault = FaultCode::none;
  std::uint8_t reserved[2] = {};
  Strategy strategy = Strategy::min_infinity;
  std::int32_t program_line = -1;     ///< source line of the running segment, −1 for none
  std::uint32_t wake_latency_ns = 0;  ///< how late the tick woke after its grid instant
  std::uint32_t compute_ns = 0;       ///< time from wake-up to the end of the tick
  std::uint32_t period_ns = 0;        ///< measured time since the previous wake-up
};

}  // namespace archi
