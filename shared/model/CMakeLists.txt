archi_shared_library(model
  SOURCES kinematics.cpp jacobian.cpp three_drive_statics.cpp dynamics.cpp
          compliant_dynamics.cpp workspace.cpp pose_text.cpp
  PUBLIC Eigen3::Eigen)
