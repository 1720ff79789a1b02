// Rigid-body dynamics against an independent reference: the Lagrangian built from the inverse
// model alone (no J_m, no J̇_m), differentiated numerically.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/kinematics.hpp"
#include "random_cases.hpp"

namespace archi {
namespace {

// Drive velocities from the inverse model of docs/model.md differentiated by hand:
// q_i = x_b + σ_i √(L² − y_b²)  ⇒  q̇_i = ẋ_b − σ_i y_b ẏ_b / √(L² − y_b²), with
// B12 = C − d·u, B34 = C + d·u, u = (cos θ, sin θ), so Ḃ = Ċ ∓ d θ̇ (−sin θ, cos θ).
DriveVelocities drive_rates(const Machine& m, const Pose& x, const PoseRate& xd) {
  const double sigma[4] = {-1, 1, -1, 1};
  const ArmJoints b = arm_joints(m.geometry, x);
  const Eigen::Vector2d u_perp(-std::sin(x.z()), std::cos(x.z()));
  DriveVelocities qd;
  for (int i = 0; i < kDrives; ++i) {
    const double side = i < 2 ? -1.0 : 1.0;
    const Eigen::Vector2d& bi = i < 2 ? b.b12 : b.b34;
    const Eigen::Vector2d bd = xd.head<2>() + side * m.geometry.half_width * xd.z() * u_perp;
    const double l = m.geometry.arm_length[i];
    qd(i) = bd.x() - sigma[i] * bi.y() * bd.y() / std::sqrt(l * l - bi.y() * bi.y());
  }
  return qd;
}

// T(x, ẋ) = ½ m_n (ẋ² + ẏ²) + ½ I_n θ̇² + ½ m_d Σ q̇_i².
double kinetic_fd(const Machine& m, const Pose& x, const PoseRate& xd) {
  const Inertia& in = m.inertia;
  return 0.5 * in.nacelle_mass * xd.head<2>().squaredNorm() +
         0.5 * in.nacelle_inertia * xd.z() * xd.z() +
         0.5 * in.drive_mass * drive_rates(m, x, xd).squaredNorm();
}

// ∂T/∂ẋ.
Eigen::Vector3d momentum_fd(const Machine& m, const Pose& x, const PoseRate& xd) {
  const double d = 0.1;  // T is quadratic in ẋ: the central difference is exact
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    const PoseRate e = d * PoseRate::Unit(k);
    p(k) = (kinetic_fd(m, x, xd + e) - kinetic_fd(m, x, xd - e)) / (2.0 * d);
  }
  return p;
}

// Residual of Lagrange's equations d/dt ∂T/∂ẋ − ∂T/∂x − Q for the motion through (x, ẋ)
// with acceleration ẍ, Q the generalised force of the drive forces (minus friction) and
// gravity, through ∂q/∂x of the inverse model.
Eigen::Vector3d lagrange_residual(const Machine& m, const Pose& x, const PoseRate& xd,
                                  const PoseRate& xdd, const DriveForces& forces, double g) {
  const double eps = 2e-6;  // s: the error is O(ε²), ~3e-6 N here
  const Pose xp = x + eps * xd + 0.5 * eps * eps * xdd, xm = x - eps * xd + 0.5 * eps * eps * xdd;
  const Eigen::Vector3d dp_dt =
      (momentum_fd(m, xp, xd + eps * xdd) - momentum_fd(m, xm, xd - eps * xdd)) / (2.0 * eps);
  Eigen::Vector3d dT_dx, q_force;
  const DriveForces net = forces - friction(m.inertia, drive_rates(m, x, xd));
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6;
    const Pose e = h * Pose::Unit(k);
    dT_dx(k) = (kinetic_fd(m, x + e, xd) - kinetic_fd(m, x - e, xd)) / (2.0 * h);
    const DriveVector dq_dx =
        (*inverse_kinematics(m.geometry, x + e) - *inverse_kinematics(m.geometry, x - e)) /
        (2.0 * h);
    q_force(k) = net.dot(dq_dx);
  }
  q_force.y() -= m.inertia.nacelle_mass * g;
  return dp_dt - dT_dx - q_force;
}

TEST(Dynamics, ForwardDynamicsSatisfiesLagrangesEquations) {
  const Machine m;
  test::RandomCases rnd(11, m);
  for (int n = 0; n < 200; ++n) {
    const Pose x = rnd.pose();
    const PoseRate xd = rnd.pose_rate();
    DriveForces f;
    for (int i = 0; i < kDrives; ++i) f(i) = rnd.uniform(-300.0, 300.0);
    const double g = n % 2 ? kStandardGravity : 0.0;
    const auto xdd = forward_dynamics(m, x, xd, f, g);
    ASSERT_TRUE(xdd) << x.transpose();
    const Eigen::Vector3d r = lagrange_residual(m, x, xd, *xdd, f, g);
    // Forces of hundreds of newtons; the differences are good to a few µN.
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 2e-5)
        << "pose " << x.transpose() << " rate " << xd.transpose();
  }
}

TEST(Dynamics, MassMatrixIsTheKineticEnergysHessian) {
  const Machine m;
  test::RandomCases rnd(12, m);
  for (int n = 0; n < 100; ++n) {
    const Pose x = rnd.pose();
    const PoseRate xd = rnd.pose_rate();
    const auto mm = mass_matrix(m, x);
    ASSERT_TRUE(mm);
    EXPECT_LT((*mm - mm->transpose()).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(*mm);
    // Never lighter than the nacelle alone.
    EXPECT_GE(eig.eigenvalues().minCoeff(),
              std::min(m.inertia.nacelle_mass, m.inertia.nacelle_inertia) * (1 - 1e-9));
    EXPECT_NEAR(*kinetic_energy(m, x, xd), kinetic_fd(m, x, xd),
                1e-7 * (1.0 + kinetic_fd(m, x, xd)));
  }
}

TEST(Dynamics, InverseDynamicsUndoesForwardDynamics) {
  const Machine m;
  test::RandomCases rnd(13, m);
  for (int n = 0; n < 100; ++n) {
    const Pose x = rnd.pose();
    const PoseRate xd = rnd.pose_rate();
    DriveForces f;
    for (int i = 0; i < kDrives; ++i) f(i) = rnd.uniform(-300.0, 300.0);
    const auto xdd = forward_dynamics(m, x, xd, f, kStandardGravity);
    const auto w = inverse_dynamics(m, x, xd, *xdd, kStandardGravity);
    const Jacobian jm = *jacobian(m.geometry, x);
    const Wrench applied = jm.transpose() * (f - friction(m.inertia, DriveVelocities(jm * xd)));
    EXPECT_LT((*w - applied).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + applied.norm()));
  }
}

TEST(Dynamics, FrictionOpposesMotionAndIsSmoothAtRest) {
  const Inertia in;
  EXPECT_EQ(friction(in, 0.0), 0.0);
  for (double v : {1e-4, 1e-3, 0.01, 0.5, 2.0}) {
    EXPECT_GT(friction(in, v), 0.0);
    EXPECT_DOUBLE_EQ(friction(in, -v), -friction(in, v));
  }
  // Away from rest: Coulomb plus viscous.
  EXPECT_NEAR(friction(in, 2.0), in.coulomb_friction + 2.0 * in.viscous_friction, 1e-9);
  // At rest: finite slope F_c / v_s + b, so that the rigid model stays integrable.
  const double h = 1e-7;
  EXPECT_NEAR((friction(in, h) - friction(in, -h)) / (2 * h),
              in.coulomb_friction / kFrictionSmoothingSpeed + in.viscous_friction, 1e-3);
}

TEST(Dynamics, NothingWhereAnArmCannotReach) {
  const Machine m;
  const Pose out(1.15, -0.95, 0.0);  // deeper than the 0.88 m arms
  EXPECT_FALSE(mass_matrix(m, out));
  EXPECT_FALSE(inverse_dynamics(m, out, PoseRate::Zero(), PoseRate::Zero()));
  EXPECT_FALSE(forward_dynamics(m, out, PoseRate::Zero(), DriveForces::Zero()));
}

}  // namespace
}  // namespace archi
