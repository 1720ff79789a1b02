#include "move_planner.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>

#include "archi/model/workspace.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/protocol/command.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"
#include "feed_along_path.hpp"
#include "feed_limits.hpp"
#include "program_feed_limits.hpp"
#include "program_feed_plot.hpp"
#include "qt_text.hpp"

namespace archi::console {
namespace {

QDoubleSpinBox* spin(double lo, double hi, int decimals, double step, const QString& suffix) {
  auto* s = new QDoubleSpinBox();
  s->setRange(lo, hi);
  s->setDecimals(decimals);
  s->setSingleStep(step);
  s->setSuffix(suffix);
  s->setKeyboardTracking(false);  // validate a typed number when it is complete
  s->setMinimumWidth(110);
  return s;
}

constexpr int kPreviewPoints = 120;

}  // namespace

MovePlanner::MovePlanner(const MachineConfig& config, QWidget* parent)
    : QWidget(parent), config_(config) {
  auto* layout = new QVBoxLayout(this);

  auto* target_box = new QGroupBox("Target pose");
  auto* tg = new QGridLayout(target_box);
  x_ = spin(-5000.0, 5000.0, 2, 10.0, " mm");
  y_ = spin(-5000.0, 5000.0, 2, 10.0, " mm");
  theta_ = spin(-36000.0, 36000.0, 2, 5.0, "°");
  tg->addWidget(new QLabel("x"), 0, 0);
  tg->addWidget(x_, 0, 1);
  tg->addWidget(new QLabel("y"), 1, 0);
  tg->addWidget(y_, 1, 1);
  tg->addWidget(new QLabel("θ"), 2, 0);
  tg->addWidget(theta_, 2, 1);
  auto* presets = new QHBoxLayout();
  auto* here = new QPushButton("Current");
  here->setToolTip("Target = where the machine is now");
  auto* paper_start = new QPushButton("Paper start");
  paper_start->setToolTip("x_i = (950 mm, −500 mm, 90°), the start of the paper's move");
  auto* paper_end = new QPushButton("Paper end");
  paper_end->setToolTip("x_f = (1350 mm, −650 mm, 0°), the end of the paper's move");
  presets->addWidget(here);
  presets->addWidget(paper_start);
  presets->addWidget(paper_end);
  tg->addLayout(presets, 3, 0, 1, 2);
  layout->addWidget(target_box);

  auto* timing_box = new QGroupBox("Timing");
  auto* tm = new QGridLayout(timing_box);
  by_duration_ = new QRadioButton("Duration");
  by_speed_ = new QRadioButton("Peak speed");
  fastest_ = new QRadioButton("Fastest (as fast as the drives allow)");
  fastest_->setToolTip(
      "The time-optimal feed along the straight path within the drives' force and speed "
      "limits under the core's strategy: the duration follows from the drives");
  by_duration_->setChecked(true);
  duration_ = spin(0.05, 600.0, 3, 0.1, " s");
  duration_->setValue(kPaperMoveDuration);
  speed_ = spin(1.0, 2500.0, 0, 50.0, " mm/s");
  speed_->setValue(500.0);
  turn_rate_ = spin(1.0, 1440.0, 0, 30.0, " °/s");
  turn_rate_->setValue(360.0);
  profile_ = new QComboBox();
  profile_->addItem("sine/ramp (paper)", static_cast<int>(Profile::sine_ramp));
  profile_->addItem("quintic", static_cast<int>(Profile::quintic));
  tm->addWidget(by_duration_, 0, 0);
  tm->addWidget(duration_, 0, 1);
  tm->addWidget(by_speed_, 1, 0);
  tm->addWidget(speed_, 1, 1);
  tm->addWidget(turn_rate_, 2, 1);
  tm->addWidget(fastest_, 3, 0, 1, 2);
  tm->addWidget(new QLabel("Profile"), 4, 0);
  tm->addWidget(profile_, 4, 1);
  layout->addWidget(timing_box);

  verdict_ = new QLabel();
  verdict_->setWordWrap(true);
  verdict_->setMinimumHeight(64);
  verdict_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  verdict_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(verdict_);
  feed_plot_ = new ProgramFeedPlot();
  feed_plot_->setObjectName("moveFeed");
  feed_plot_->setToolTip(
      "The speed of the nacelle's centre planned along the move's path. For a fastest move the "
      "strip along the bottom says what bounds it there, in the path's colours.");
  layout->addWidget(feed_plot_);
  go_ = new QPushButton("Go");
  go_->setMinimumHeight(40);
  QFont f = go_->font();
  f.setBold(true);
  f.setPointSize(f.pointSize() + 2);
  go_->setFont(f);
  layout->addWidget(go_);
  auto* hint = new QLabel(
      "In the machine view: the dashed line is the planned path of the "
      "centre (a fastest move's is solid, coloured by what bounds its feed), the dashed "
      "nacelle the target (green: allowed, red: refused).");
  hint->setWordWrap(true);
  hint->setStyleSheet("color: #555");
  layout->addWidget(hint);
  layout->addStretch(1);

  set_target(kPaperMoveEnd);
  for (QDoubleSpinBox* s : {x_, y_, theta_, duration_, speed_, turn_rate_})
    connect(s, &QDoubleSpinBox::valueChanged, this, &MovePlanner::revalidate);
  for (QRadioButton* r : {by_duration_, fastest_})
    connect(r, &QRadioButton::toggled, this, &MovePlanner::revalidate);
  connect(profile_, &QComboBox::currentIndexChanged, this, &MovePlanner::revalidate);
  connect(here, &QPushButton::clicked, this, [this] { set_target(start_); });
  connect(paper_start, &QPushButton::clicked, this, [this] { set_target(kPaperMoveStart); });
  connect(paper_end, &QPushButton::clicked, this, [this] { set_target(kPaperMoveEnd); });
  connect(go_, &QPushButton::clicked, this, [this] {
    if (plan_) emit goRequested(*plan_);
  });
  connect(&watcher_, &QFutureWatcher<Checked>::finished, this, &MovePlanner::on_checked);
  revalidate();
}

Pose MovePlanner::target() const {
  return Pose(x_->value() / 1000.0, y_->value() / 1000.0, radians(theta_->value()));
}

bool MovePlanner::Inputs::operator==(const Inputs& o) const {
  return start == o.start && goal == o.goal && duration_s == o.duration_s && profile == o.profile &&
         fastest == o.fastest && strategy == o.strategy && preload_N == o.preload_N;
}

const MovePlanner::Checked* MovePlanner::remembered(const Inputs& inputs) const {
  for (const auto& [known, result] : remembered_)
    if (known == inputs) return &result;
  return nullptr;
}

void MovePlanner::set_start(const Pose& setpoint) {
  if ((setpoint - start_).cwiseAbs().maxCoeff() < 1e-7) return;
  start_ = setpoint;
  revalidate();
}

void MovePlanner::set_strategy(Strategy strategy, double preload_N) {
  if (strategy == config_.control.strategy && preload_N == config_.control.preload) return;
  config_.control.strategy = strategy;
  config_.control.preload = preload_N;
  revalidate();
}

void MovePlanner::set_target(const Pose& t) {
  const QSignalBlocker bx(x_), by(y_), bt(theta_);
  x_->setValue(t.x() * 1000.0);
  y_->setValue(t.y() * 1000.0);
  theta_->setValue(degrees(t.z()));
  revalidate();
}

void MovePlanner::set_duration(double seconds) {
  by_duration_->setChecked(true);
  duration_->setValue(seconds);
  revalidate();
}

void MovePlanner::set_profile(Profile profile) {
  profile_->setCurrentIndex(profile_->findData(static_cast<int>(profile)));
}

void MovePlanner::set_fastest() { fastest_->setChecked(true); }

bool MovePlanner::fastest() const { return fastest_->isChecked(); }

QString MovePlanner::verdict() const { return verdict_->text(); }

void MovePlanner::set_commands_enabled(bool on) {
  commands_enabled_ = on;
  go_->setEnabled(on && plan_.has_value());
}

void MovePlanner::revalidate() {
  plan_.reset();
  ++generation_;
  checking_ = false;
  queued_.reset();
  const bool fastest = fastest_->isChecked();
  duration_->setEnabled(by_duration_->isChecked());
  speed_->setEnabled(by_speed_->isChecked());
  turn_rate_->setEnabled(by_speed_->isChecked());
  profile_->setEnabled(!fastest);  // the fastest feed is its own law
  const Pose goal = target();
  const auto profile = static_cast<Profile>(profile_->currentData().toInt());

  const WorkspaceCheck target_check = check_workspace(config_.machine, goal);
  if (!target_check.ok()) {
    refuse("the target is outside the workspace: " + qt_text(target_check.describe()), {}, goal);
    return;
  }
  Segment segment;
  try {
    segment = line_segment(start_, goal, 1.0, profile);
    double duration = duration_->value();
    if (!by_duration_->isChecked()) {  // by speed, or fastest: zero here is nothing to move
      duration =
          duration_for_speed(segment, speed_->value() / 1000.0, radians(turn_rate_->value()));
      if (duration <= 0.0) {
        verdict_->setText("Already there: nothing to move.");
        go_->setEnabled(false);
        emit previewChanged({}, {}, goal, true);
        emit checked();
        return;
      }
    }
    // The fastest move plans its own feed along this path: its duration here only draws it.
    if (!fastest) segment = line_segment(start_, goal, duration, profile);
  } catch (const PathError& e) {
    refuse(QString::fromStdString(e.what()), {}, goal);
    return;
  }
  std::vector<Pose> path;
  path.reserve(kPreviewPoints + 1);
  for (int i = 0; i <= kPreviewPoints; ++i)
    path.push_back(sample(segment, segment.duration * i / kPreviewPoints).pose);

  Check check{{start_, goal, segment.duration, profile, fastest, config_.control.strategy,
               config_.control.preload},
              generation_,
              segment,
              fastest,
              goal,
              std::move(path)};
  if (const Checked* known = remembered(check.inputs)) {
    show_checked(check, *known);  // checked before: the same verdict, at once
    return;
  }
  // The whole path against workspace, drive speeds and forces: in the background.
  checking_ = true;
  verdict_->setText(fastest ? QString("Planning the fastest motion along the path within the "
                                      "drives' forces and speeds…")
                            : QString("Checking %1 s of motion against the workspace, drive "
                                      "speeds and forces…")
                                  .arg(segment.duration, 0, 'f', 3));
  go_->setEnabled(false);
  emit previewChanged(check.path, {}, goal, false);
  if (watcher_.isRunning()) {
    queued_ = std::move(check);  // started when the running one ends
  } else {
    launch(std::move(check));
  }
}

void MovePlanner::launch(Check check) {
  running_ = std::move(check);
  ++checks_run_;
  watcher_.setFuture(QtConcurrent::run([machine = config_.machine, control = config_.control,
                                        smoothing = config_.path.smoothing_time,
                                        segment = running_.segment, fastest = running_.fastest] {
    Checked c;
    if (!fastest) {
      c.verdict = check_plan(machine, control, segment);
      return c;
    }
    try {
      c.fastest = fastest_motion(machine, control, segment, smoothing);
      c.verdict = c.fastest.verdict;
    } catch (const FeedPlanError& e) {
      c.feed_error = e.what();
    }
    return c;
  }));
}

void MovePlanner::refuse(const QString& why, const std::vector<Pose>& path, const Pose& goal) {
  verdict_->setText("<b style='color:#b00000'>Refused:</b> " + why.toHtmlEscaped());
  feed_plot_->show_feed({}, false);
  go_->setEnabled(false);
  emit previewChanged(path, {}, goal, false);
  emit checked();
}

void MovePlanner::on_checked() {
  const Checked result = watcher_.result();
  const Check done = std::move(running_);
  remembered_.emplace_front(done.inputs, result);
  if (remembered_.size() > kRemembered) remembered_.pop_back();
  if (queued_) {
    launch(std::move(*queued_));
    queued_.reset();
  }
  show_checked(done, result);
}

void MovePlanner::show_checked(const Check& done, const Checked& result) {
  if (done.generation != generation_) return;  // what is typed has changed since
  checking_ = false;
  const PlanVerdict& v = result.verdict;
  const Segment& segment = done.segment;
  if (!result.feed_error.empty()) {
    refuse("no feed can follow this path: " + qt_text(result.feed_error), done.path, done.goal);
    return;
  }
  if (!v.ok) {
    refuse(done.fastest ? "no motion along this path passes the plan check: " + qt_text(v.reason)
                        : qt_text(v.reason),
           done.path, done.goal);
    return;
  }
  if (done.fastest) {
    accept_fastest(done, result.fastest);
    return;
  }
  plan_ = MovePlan{done.goal, segment.duration, segment.profile, {}};
  verdict_->setText(QString("<b style='color:#1e7a32'>OK:</b> %1 s from %2; peak drive speed "
                            "%3 m/s, peak drive force %4 N (predicted)")
                        .arg(segment.duration, 0, 'f', 3)
                        .arg(qt_text(describe_pose(segment.start)).toHtmlEscaped())
                        .arg(v.peak_drive_speed, 0, 'f', 2)
                        .arg(v.peak_drive_force, 0, 'f', 0));
  feed_plot_->show_feed(feed_along_move(std::span(&segment, 1)), false);
  go_->setEnabled(commands_enabled_);
  emit previewChanged(done.path, {}, done.goal, true);
  emit checked();
}

void MovePlanner::accept_fastest(const Check& done, const FastestMotion& motion) {
  if (motion.segments.size() > kProgramCapacity) {
    refuse(QString("the move needs %1 segments of the core's %2: split it into shorter moves")
               .arg(motion.segments.size())
               .arg(kProgramCapacity),
           done.path, done.goal);
    return;
  }
  // The preview at the planner's grid points, so that each carries what bounds it there.
  std::vector<Pose> path;
  path.reserve(motion.plan.points.size());
  for (const FeedSample& p : motion.plan.points) path.push_back(pose_along(done.segment, p.s));
  const std::vector<FeedLimit> limits = point_limits(motion.plan);
  plan_ = MovePlan{done.goal, motion.duration(), Profile::path, motion.segments};
  verdict_->setText(QString("<b style='color:#1e7a32'>OK:</b> %1 s, as fast as the drives "
                            "allow: %2. From %3; peak drive speed %4 m/s, peak drive force "
                            "%5 N of %6 N (predicted)")
                        .arg(motion.duration(), 0, 'f', 3)
                        .arg(describe_limit_shares(limits).toHtmlEscaped())
                        .arg(qt_text(describe_pose(done.segment.start)).toHtmlEscaped())
                        .arg(motion.verdict.peak_drive_speed, 0, 'f', 2)
                        .arg(motion.verdict.peak_drive_force, 0, 'f', 0)
                        .arg(config_.machine.limits.drive_force, 0, 'f', 0));
  const FeedRun run{{done.segment}, motion.plan};
  feed_plot_->show_feed(feed_along_move(motion.segments), true,
                        program_feed_limits(Program{}, std::span(&run, 1)));
  go_->setEnabled(commands_enabled_);
  emit previewChanged(path, limits, done.goal, true);
  emit checked();
}

}  // namespace archi::console
