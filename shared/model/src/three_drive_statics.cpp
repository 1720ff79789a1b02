#include "archi/model/three_drive_statics.hpp"

#include <cmath>

#include <Eigen/LU>

#include "archi/model/jacobian.hpp"

namespace archi {
namespace {

/// Below this |k_f| the three-drive matrix is treated as singular: 1/|k_f| would amplify the
/// forces a billion times.
constexpr double kSingularConditioning = 1e-9;

Eigen::Matrix3d without_row(const Jacobian& jm, int failed) {
  Eigen::Matrix3d j3;
  for (int r = 0, row = 0; r < kDrives; ++r)
    if (r != failed) j3.row(row++) = jm.row(r);
  return j3;
}

}  // namespace

double three_drive_conditioning(const Jacobian& jm, int failed) {
  if (failed < 0 || failed >= kDrives) return 0.0;
  return std::abs(null_vector(jm)(failed));
}

std::optional<DriveForces> three_drive_forces(const Jacobian& jm, int failed, const Wrench& wrench,
                                              const DriveForces& friction) {
  if (!(three_drive_conditioning(jm, failed) >= kSingularConditioning) || !wrench.allFinite() ||
      !friction.allFinite())
    return std::nullopt;
  // The failed carriage gives −friction_f through its arm: the three others make up for it.
  const Wrench rhs = wrench + jm.row(failed).transpose() * friction(failed);
  const Eigen::Vector3d f3 = without_row(jm, failed).transpose().partialPivLu().solve(rhs);
  DriveForces f = DriveForces::Zero();
  for (int r = 0, row = 0; r < kDrives; ++r)
    if (r != failed) f(r) = f3(row++) + friction(r);
  if (!f.allFinite()) return std::nullopt;
  return f;
}

std::optional<PoseRate> three_drive_pose_rate(const Jacobian& jm, int failed,
                                              const DriveVelocities& qd) {
  if (!(three_drive_conditioning(jm, failed) >= kSingularConditioning) || !qd.allFinite())
    return std::nullopt;
  Eigen::Vector3d q3;
  for (int r = 0, row = 0; r < kDrives; ++r)
    if (r != failed) q3(row++) = qd(r);
  return PoseRate(without_row(jm, failed).partialPivLu().solve(q3));
}

}  // namespace archi
