#pragma once
// [safety] of the machine configuration: what the core may still do when a drive fails.
namespace archi {

/// The degraded stop (docs/design.md "Stops and faults"): with four drives for three degrees of
/// freedom, a fault of one drive while moving or jogging leaves a non-redundant robot that can
/// still bring the nacelle to rest along its path, where its three drives are well conditioned.
struct SafetySettings {
  /// true: one failed drive (amplifier fault, lost encoder) while moving or jogging stops along
  /// the path on the three others where they can (then drives off, fault latched); false: the
  /// drives are cut at once, as for every other drive fault.
  bool degraded_stop = true;
  /// The least |k_f| (the unit null vector's component of the failed drive, model/
  /// three_drive_statics.hpp) at the fault's pose and along the whole stop. 1/|k_f| is the most
  /// the loss multiplies the drive forces and the encoder noise in the pose by: 0.25 allows 4×,
  /// half the 0.5 every drive has wherever θ = 0 (the paper's move crosses k_1 = 0 and k_3 = 0
  /// near θ = 45°, where losing drive 1 or 3 leaves a singular robot).
  double degraded_min_conditioning = 0.25;
};

}  // namespace archi
