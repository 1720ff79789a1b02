#include "strategy_panel.hpp"

#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>

namespace archi::console {

QString strategy_title(Strategy s) {
  switch (s) {
    case Strategy::two_arm:
      return "Two-arm like";
    case Strategy::min_euclidean:
      return "Minimum Euclidean norm";
    case Strategy::min_infinity:
      return "Minimum infinity norm";
  }
  return "?";
}

StrategyPanel::StrategyPanel(double force_limit_N, QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* box = new QGroupBox("Force distribution");
  auto* b = new QVBoxLayout(box);
  const char* notes[kStrategies] = {"Sub-robots A and B as two arms; (f1 − f2)·u = P (paper III.1)",
                                    "F_d = J_mᵀ⁺ F_nac, least squares (paper III.2)",
                                    "min over λ of max |F_i|: lowest peak force (paper III.3)"};
  for (int i = 0; i < kStrategies; ++i) {
    buttons_[i] = new QRadioButton(strategy_title(static_cast<Strategy>(i)));
    auto* note = new QLabel(notes[i]);
    note->setWordWrap(true);
    note->setContentsMargins(22, 0, 0, 6);
    note->setStyleSheet("color: #555");
    b->addWidget(buttons_[i]);
    b->addWidget(note);
    if (i == 0) {
      auto* row = new QHBoxLayout();
      row->setContentsMargins(22, 0, 0, 8);
      row->addWidget(new QLabel("Preload P"));
      preload_ = new QDoubleSpinBox();
      preload_->setRange(-force_limit_N, force_limit_N);
      preload_->setDecimals(1);
      preload_->setSingleStep(5.0);
      preload_->setSuffix(" N");
      preload_->setToolTip(
          "P > 0 compresses the nacelle (removes backlash); 0: no internal force along it");
      row->addWidget(preload_);
      row->addStretch(1);
      b->addLayout(row);
    }
  }
  buttons_[static_cast<int>(Strategy::min_infinity)]->setChecked(true);
  layout->addWidget(box);
  apply_ = new QPushButton("Apply");
  apply_->setMinimumHeight(36);
  layout->addWidget(apply_);
  active_ = new QLabel("core: —");
  active_->setWordWrap(true);
  layout->addWidget(active_);
  auto* hint = new QLabel(
      "The core blends from the old distribution to the new one over "
      "strategy_blend_s (50 ms), so the drive forces never step. At rest or jogging the "
      "change is immediate; during a move or a program the core first checks the rest of "
      "the motion under the new strategy and refuses the change, naming the drive and the "
      "force, if that would exceed a drive's limit. Not during a controlled stop.");
  hint->setWordWrap(true);
  hint->setStyleSheet("color: #555");
  layout->addWidget(hint);
  layout->addStretch(1);

  auto update_preload = [this] { preload_->setEnabled(buttons_[0]->isChecked()); };
  connect(buttons_[0], &QRadioButton::toggled, this, update_preload);
  update_preload();
  connect(apply_, &QPushButton::clicked, this,
          [this] { emit applyRequested(chosen(), preload_N()); });
}

Strategy StrategyPanel::chosen() const {
  for (int i = 0; i < kStrategies; ++i)
    if (buttons_[i]->isChecked()) return static_cast<Strategy>(i);
  return Strategy::min_infinity;
}

double StrategyPanel::preload_N() const {
  return chosen() == Strategy::two_arm ? preload_->value() : 0.0;
}

void StrategyPanel::choose(Strategy s, double preload_N) {
  buttons_[static_cast<int>(s)]->setChecked(true);
  preload_->setValue(preload_N);
}

void StrategyPanel::show_active(Strategy s, double preload_N) {
  QString text = "Core uses: <b>" + strategy_title(s) + "</b>";
  if (s == Strategy::two_arm) text += QString(", P = %1 N").arg(preload_N, 0, 'f', 1);
  if (active_->text() != text) active_->setText(text);
}

void StrategyPanel::set_commands_enabled(bool on) { apply_->setEnabled(on); }

}  // namespace archi::console
