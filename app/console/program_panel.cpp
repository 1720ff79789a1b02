#include "program_panel.hpp"

#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>

#include "archi/motion/plan_check.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/sample.hpp"
#include "move_planner.hpp"
#include "program_view.hpp"
#include "qt_text.hpp"

namespace archi::console {

ProgramPanel::ProgramPanel(const MachineConfig& config, QWidget* parent)
    : QWidget(parent), config_(config), start_(paper_move_start()) {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QHBoxLayout();
  open_ = new QPushButton("Open…");
  title_ = new QLabel("no program loaded");
  title_->setWordWrap(true);
  top->addWidget(open_);
  top->addWidget(title_, 1);
  layout->addLayout(top);
  view_ = new ProgramView();
  layout->addWidget(view_, 1);
  status_ = new QLabel();
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(status_);

  auto* run = new QGridLayout();
  run_start_ = new QPushButton("Start");
  pause_ = new QPushButton("Pause");
  resume_ = new QPushButton("Resume");
  stop_ = new QPushButton("Stop");
  run->addWidget(run_start_, 0, 0);
  run->addWidget(pause_, 0, 1);
  run->addWidget(resume_, 0, 2);
  run->addWidget(stop_, 0, 3);
  run->addWidget(new QLabel("Feed"), 1, 0);
  feed_ = new QSlider(Qt::Horizontal);
  feed_->setRange(0, 100);
  feed_->setValue(100);
  feed_->setPageStep(10);
  run->addWidget(feed_, 1, 1, 1, 2);
  feed_text_ = new QLabel("100 %");
  run->addWidget(feed_text_, 1, 3);
  layout->addLayout(run);

  connect(open_, &QPushButton::clicked, this, [this] {
    const QString file =
        QFileDialog::getOpenFileName(this, "Open a machining program", QString(),
                                     "G-code (*.ngc *.nc *.gcode *.txt);;All files (*)");
    if (!file.isEmpty()) load_file(file);
  });
  connect(run_start_, &QPushButton::clicked, this, &ProgramPanel::startRequested);
  connect(pause_, &QPushButton::clicked, this, &ProgramPanel::pauseRequested);
  connect(resume_, &QPushButton::clicked, this, &ProgramPanel::resumeRequested);
  connect(stop_, &QPushButton::clicked, this, &ProgramPanel::stopRequested);
  connect(feed_, &QSlider::valueChanged, this, [this](int v) {
    feed_text_->setText(QString("%1 %").arg(v));
    emit feedOverrideChanged(v / 100.0);
  });
  update_buttons();
}

bool ProgramPanel::load_file(const QString& path) {
  QFile file(path);
  if (!file.open(QIODevice::ReadOnly | QIODevice::Text)) {
    parsed_.reset();
    view_->set_program_text(QString());
    title_->setText(QFileInfo(path).fileName());
    show_error(ProgramError{0, 0,
                            QString("cannot read %1: %2; check the path and its permissions")
                                .arg(path, file.errorString())
                                .toStdString()});
    return false;
  }
  return load_text(QString::fromUtf8(file.readAll()), QFileInfo(path).fileName());
}

bool ProgramPanel::load_text(const QString& text, const QString& name) {
  parsed_.reset();
  title_->setText(name);
  view_->set_program_text(text);
  const ParsedProgram parsed = parse_program(text.toStdString());
  if (!parsed) {
    show_error(parsed.error());
    emit previewChanged({});
    return false;
  }
  parsed_ = parsed.value();
  return plan_from(start_).has_value();
}

std::optional<std::vector<Segment>> ProgramPanel::plan_from(const Pose& start) {
  if (!parsed_) return std::nullopt;
  start_ = start;
  const PlannedProgram planned = plan_program(*parsed_, start, ProgramPlanning{});
  if (!planned) {
    show_error(planned.error());
    emit previewChanged({});
    return std::nullopt;
  }
  const std::vector<Segment>& segments = planned->segments;
  std::vector<Pose> path;
  for (const Segment& s : segments) {
    const int n = std::clamp(static_cast<int>(s.duration / 0.01), 1, 200);
    for (int i = 0; i <= n; ++i) path.push_back(sample(s, s.duration * i / n).pose);
  }
  emit previewChanged(path);
  const PlanVerdict v = check_plan(config_.machine, config_.control, segments);
  if (!v.ok) {
    const int line = v.segment >= 0 ? segments[static_cast<std::size_t>(v.segment)].source_line : 0;
    show_error(ProgramError{line, 0, v.reason});
    return std::nullopt;
  }
  view_->show_error(0, 0);
  error_.clear();
  show_ok(QString("Ready: %1 segments, %2 s from %3; peak drive speed %4 m/s, force %5 N "
                  "(predicted).")
              .arg(segments.size())
              .arg(planned->duration(), 0, 'f', 2)
              .arg(qt_text(describe_pose(start)))
              .arg(v.peak_drive_speed, 0, 'f', 2)
              .arg(v.peak_drive_force, 0, 'f', 0));
  update_buttons();
  return segments;
}

void ProgramPanel::set_start(const Pose& setpoint) {
  if ((setpoint - start_).cwiseAbs().maxCoeff() < 1e-7) return;
  start_ = setpoint;
  if (parsed_) plan_from(setpoint);
}

void ProgramPanel::set_strategy(Strategy strategy, double preload_N) {
  config_.control.strategy = strategy;
  config_.control.preload = preload_N;
}

void ProgramPanel::show_error(const ProgramError& e) {
  error_ = qt_text(to_string(e));
  view_->show_error(e.line, e.column);
  status_->setText("<b style='color:#b00000'>Error:</b> " + error_.toHtmlEscaped());
  update_buttons();
}

void ProgramPanel::show_ok(const QString& text) { status_->setText(text.toHtmlEscaped()); }

QString ProgramPanel::error_text() const { return error_; }

double ProgramPanel::feed_override() const { return feed_->value() / 100.0; }

void ProgramPanel::show_progress(int line, ProgramState state) {
  view_->show_running_line(state == ProgramState::running || state == ProgramState::paused ? line
                                                                                           : 0);
  if (state != core_state_) {
    core_state_ = state;
    update_buttons();
  }
}

void ProgramPanel::set_commands_enabled(bool on) {
  commands_enabled_ = on;
  update_buttons();
}

void ProgramPanel::update_buttons() {
  const bool running = core_state_ == ProgramState::running;
  const bool paused = core_state_ == ProgramState::paused;
  run_start_->setEnabled(commands_enabled_ && parsed_ && error_.isEmpty() && !running && !paused);
  pause_->setEnabled(commands_enabled_ && running);
  resume_->setEnabled(commands_enabled_ && paused);
  stop_->setEnabled(commands_enabled_ && (running || paused));
  feed_->setEnabled(commands_enabled_);
}

}  // namespace archi::console
