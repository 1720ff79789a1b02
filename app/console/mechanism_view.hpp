#pragma once
// The machine as an operator would see it from above: the rails and strokes, the four
// drives, the arms, the nacelle at its live pose, the planned path and target, and the
// region the nacelle's centre may reach at the current angle.
#include <QElapsedTimer>
#include <QImage>
#include <QWidget>
#include <optional>
#include <vector>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "workspace_map.hpp"

namespace archi::console {

class MechanismView : public QWidget {
  Q_OBJECT
 public:
  explicit MechanismView(const Machine& machine, QWidget* parent = nullptr);

  /// The live state: measured pose, encoder positions, desired pose.
  void show_state(const Pose& measured, const DrivePositions& q, const Pose& desired);
  /// Nothing live (no core): the nacelle is drawn greyed at its last pose.
  void show_no_state();
  /// The planned path of the nacelle's centre (poses in m, rad); empty to clear.
  void show_path(std::vector<Pose> path);
  /// The planner's target and whether it is allowed; nothing to clear.
  void show_target(std::optional<Pose> target, bool allowed);

  const WorkspaceMap& workspace() const { return workspace_; }
  QSize sizeHint() const override { return {760, 420}; }
  QSize minimumSizeHint() const override { return {400, 220}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QTransform world_to_widget() const;
  void draw_nacelle(QPainter& p, const QTransform& w, const Pose& x, const QColor& color,
                    bool solid) const;

  /// What does not move (grid, workspace shading, rails, strokes), drawn once into an image:
  /// again when the size changes, or when θ moved and the workspace map was recomputed (at
  /// most a few times a second: θ sweeps fast during a move).
  void refresh_backdrop(const QTransform& w);

  Machine machine_;
  WorkspaceMap workspace_;
  QElapsedTimer workspace_clock_;
  QImage backdrop_;
  Pose measured_;
  Pose desired_;
  DrivePositions q_;
  bool live_ = false;
  std::vector<Pose> path_;
  std::optional<Pose> target_;
  bool target_allowed_ = true;
};

}  // namespace archi::console
