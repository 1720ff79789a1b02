#pragma once
// One thermometer per drive: |F_i| against the drive force limit, which is the alarm level.
#include <QWidget>
#include <array>

class QLabel;
class QwtThermo;

namespace archi::console {

class ForceGauges : public QWidget {
  Q_OBJECT
 public:
  explicit ForceGauges(double force_limit_N, QWidget* parent = nullptr);
  /// Shows the latest drive forces (N, signed).
  void show_forces(const std::array<double, 4>& force_N);
  double shown(int drive) const;  ///< |F| the gauge shows (N)

 private:
  std::array<QwtThermo*, 4> thermo_{};
  std::array<QLabel*, 4> value_{};
};

}  // namespace archi::console
