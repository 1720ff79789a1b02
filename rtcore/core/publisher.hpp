#pragma once
// What the core tells its clients (docs/design.md "Shared-memory protocol"): a telemetry
// sample every tick, the status snapshot every kStatusEvery ticks or at the end of a tick in
// which something it shows changed, and the header's ready flag once the first tick is out.
#include <algorithm>
#include <cstdint>
#include <limits>

#include "archi/protocol/layout.hpp"
#include "tick_timing.hpp"

namespace archi {

inline constexpr int kStatusEvery = 20;  ///< ticks between status snapshots (100 Hz)

class Publisher {
 public:
  explicit Publisher(CoreArea& area) : area_(area) {}

  /// Something the status shows changed: it goes out at the end of this tick. Real-time.
  void status_changed() { status_changed_ = true; }

  /// Tick `sample.tick`'s telemetry: `sample` as given, but for its timing fields, taken from
  /// `timing` and `compute_ns` (clamped to the wire's range) with kOverrun set from `timing`.
  /// Then the status, if due, filled by `fill_status(StatusSnapshot&)`; after tick 0, the
  /// ready flag. Real-time if `fill_status` is.
  template <class FillStatus>
  void publish(const TelemetrySample& sample, const TickTiming& timing, std::int64_t compute_ns,
               FillStatus&& fill_status) {
    sample_ = sample;
    sample_.time_ns = timing.wake_ns;
    sample_.wake_latency_ns = wire_ns(timing.wake_latency_ns);
    sample_.compute_ns = wire_ns(compute_ns);
    sample_.period_ns = wire_ns(timing.period_ns);
    if (timing.overrun)
      sample_.flags |= kOverrun;
    else
      sample_.flags &= ~std::uint32_t{kOverrun};
    area_.telemetry.publish(sample_);
    if (status_changed_ || sample.tick % kStatusEvery == 0) publish_status(fill_status);
    if (sample.tick == 0) area_.header.ready.store(1, std::memory_order_release);
  }

  /// The status now, whatever the cadence: the fields `fill_status(StatusSnapshot&)` writes,
  /// with the protocol version, the core's pid and the telemetry count. Real-time if
  /// `fill_status` is.
  template <class FillStatus>
  void publish_status(FillStatus&& fill_status) {
    fill_status(status_);
    status_.protocol_version = kProtocolVersion;
    status_.core_pid = area_.header.core_pid;
    status_.telemetry_published = area_.telemetry.published();
    area_.status.store(status_);
    status_changed_ = false;
  }

  /// The last telemetry sample published.
  [[nodiscard]] const TelemetrySample& last_sample() const { return sample_; }

 private:
  /// A duration in ns as the wire carries it: 0 to 2³¹ − 1.
  static std::uint32_t wire_ns(std::int64_t ns) {
    return static_cast<std::uint32_t>(
        std::clamp<std::int64_t>(ns, 0, std::numeric_limits<std::int32_t>::max()));
  }

  CoreArea& area_;
  TelemetrySample sample_;
  StatusSnapshot status_;
  bool status_changed_ = false;  ///< tick 0 publishes the status anyway
};

}  // namespace archi
