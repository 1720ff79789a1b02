#pragma once
// One thermometer per drive: |F_i| against the drive force limit, which is the alarm level.
// A gauge is repainted only when its pipe would change by a pixel or its figure by a newton:
// at 30 frames a second a force that trembles by a few tenths of a newton costs nothing.
#include <QWidget>
#include <array>
#include <cstdint>

class QLabel;
class QwtThermo;

namespace archi::console {

class ForceGauges : public QWidget {
  Q_OBJECT
 public:
  explicit ForceGauges(double force_limit_N, QWidget* parent = nullptr);
  /// Shows the latest drive forces (N, signed).
  void show_forces(const std::array<double, 4>& force_N);
  double shown(int drive) const;  ///< |F| the gauge shows (N), to the pipe's pixel
  /// Times a gauge's pipe was given a new level (each repaints it), over all four.
  std::uint64_t pipe_changes() const { return pipe_changes_; }

 private:
  std::array<QwtThermo*, 4> thermo_{};
  std::array<QLabel*, 4> value_{};
  std::uint64_t pipe_changes_ = 0;
};

}  // namespace archi::console
