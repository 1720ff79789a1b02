#pragma once
// The quantities of the planar parallel part, named as in Marquet et al. (DETC 2002).
// Angles are radians everywhere inside the program; degrees only where a person types or
// reads one.
#include <Eigen/Core>

namespace archi {

inline constexpr int kDrives = 4;  // n: linear drives
inline constexpr int kDof = 3;     // m: x, y, θ of the nacelle

/// Nacelle configuration x = [x, y, θ]: position of its centre C (m) and angle (rad).
/// θ is unlimited (full turns are the point of the redundancy), never wrapped.
using Pose = Eigen::Vector3d;
/// ẋ = [ẋ, ẏ, θ̇] (m/s, m/s, rad/s), or ẍ likewise.
using PoseRate = Eigen::Vector3d;
/// F_nac = [Fx, Fy, Mz] acting on the nacelle at C (N, N, N·m).
using Wrench = Eigen::Vector3d;

/// One value per drive, drives 1..4 at indices 0..3.
using DriveVector = Eigen::Matrix<double, kDrives, 1>;
using DrivePositions = DriveVector;   ///< q (m), as the encoders read them
using DriveVelocities = DriveVector;  ///< q̇ (m/s)
using DriveForces = DriveVector;      ///< F_d (N), positive along the base x axis

/// q̇ = J_m ẋ (paper eq. 1).
using Jacobian = Eigen::Matrix<double, kDrives, kDof>;

inline constexpr double kPi = 3.14159265358979323846;
constexpr double degrees(double radians) { return radians * 180.0 / kPi; }
constexpr double radians(double degrees) { return degrees * kPi / 180.0; }

}  // namespace archi
