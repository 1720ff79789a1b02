#pragma once
// The Strategy tab: which force distribution the core uses (paper III), with the preload of
// the two-arm strategy. Applying it is one command; the core blends from the old strategy to
// the new one, so the drive forces never step.
#include <QWidget>

#include "archi/distribution/force_distribution.hpp"

class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QRadioButton;

namespace archi::console {

class StrategyPanel : public QWidget {
  Q_OBJECT
 public:
  explicit StrategyPanel(double force_limit_N, QWidget* parent = nullptr);

  Strategy chosen() const;
  double preload_N() const;
  void choose(Strategy s, double preload_N);
  /// What the core reports it uses.
  void show_active(Strategy s, double preload_N);
  void set_commands_enabled(bool on);
  QPushButton* apply_button() const { return apply_; }

 signals:
  void applyRequested(archi::Strategy strategy, double preload_N);

 private:
  QRadioButton* buttons_[kStrategies] = {};
  QDoubleSpinBox* preload_ = nullptr;
  QLabel* active_ = nullptr;
  QPushButton* apply_ = nullptr;
};

/// "Two-arm like", "Minimum Euclidean norm", "Minimum infinity norm".
QString strategy_title(Strategy s);

}  // namespace archi::console
