#pragma once
// The machine as an operator would see it from above: the rails and strokes, the four
// drives, the arms, the nacelle at its live pose, the planned path and target, the region
// the nacelle's centre may reach at the current angle, and the backplot of the loaded
// program (G0 dashed, feeds solid, arcs as arcs, the part already run in green, the line
// picked in the program view in orange). A planned fastest move's path, and a program planned
// at the time-optimal feed, are coloured by what bounds the feed (palette.hpp:
// feed_limit_color), with a legend (the program's with each limit's share of its path). Where
// the path (the program's or the move's) passes within the configuration's margin of a
// workspace limit ([workspace] near_*) it is drawn over a magenta band, with a legend row that
// names the nearest limit and a tooltip over the band that names it there. Wheel
// zooms about the cursor, a drag pans, a double click or the ⌂ button resets; a click on the
// path picks its program line.
#include <QElapsedTimer>
#include <QImage>
#include <QWidget>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "archi/model/machine.hpp"
#include "archi/model/pose.hpp"
#include "archi/trajectory/feed_constraints.hpp"
#include "archi/trajectory/segment.hpp"
#include "feed_limits.hpp"
#include "path_margins.hpp"
#include "program_feed_limits.hpp"
#include "workspace_map.hpp"

class QToolButton;

namespace archi::console {

/// A loaded program as the backplot draws it.
struct Backplot {
  /// Its path in program order: its planned segments, or, for a long program, pieces that
  /// join them (backplot_path.hpp), each with the first line it covers.
  std::vector<Segment> segments;
  std::vector<bool> rapid;   ///< per piece: a G0 (drawn dashed)
  double tolerance_m = 0.0;  ///< how far the pieces may lie from the path (0: the segments)
  /// The plan check refused the program on this line (0: it did not): the line is drawn red
  /// with a cross at `refused_pose`.
  int refused_line = 0;
  Pose refused_pose = Pose::Zero();
  /// At the time-optimal feed: what bounds the feed along the path. The part not yet run is
  /// then coloured by it (G0 still dashed), with the share of each limit in the legend; empty
  /// (the programmed feed): rapid and feed colours. The part run is then grey, not green:
  /// green is the programmed feed's colour.
  ProgramFeedLimits limits;
  /// Where the path passes within the workspace margin (near_stretches of `segments`): the
  /// kMostNearStretches nearest their limit (keep_nearest), and how many more there were.
  std::vector<NearStretch> near;
  std::size_t near_dropped = 0;
};

class MechanismView : public QWidget {
  Q_OBJECT
 public:
  /// `near`: how near a workspace limit the path is marked.
  explicit MechanismView(const Machine& machine, const WorkspaceMargin& near = {},
                         QWidget* parent = nullptr);

  /// The live state: measured pose, encoder positions, desired pose. Repaints only what moved
  /// by half a pixel or more (the readout alone if only its figures changed).
  void show_state(const Pose& measured, const DrivePositions& q, const Pose& desired);
  /// Repaints asked for by show_state: of the whole view, and of the readout alone.
  std::uint64_t state_repaints() const { return state_repaints_; }
  std::uint64_t readout_repaints() const { return readout_repaints_; }
  /// Times the backplot layer was drawn whole (as the program runs, only the part newly run
  /// is drawn over it).
  std::uint64_t backplot_draws() const { return backplot_draws_; }
  /// Nothing live (no core): the nacelle is drawn greyed at its last pose.
  void show_no_state();
  /// The planned path of the nacelle's centre (poses in m, rad); empty to clear. `limits`, one
  /// per pose, says what bounds a fastest move's feed there; empty for a plain (dashed) path.
  void show_path(std::vector<Pose> path, std::vector<FeedLimit> limits = {});
  /// The coloured runs of the path shown (empty for a plain path), in path point indices.
  const std::vector<LimitRun>& path_limit_runs() const { return path_runs_; }
  /// The coloured runs of the program's backplot (empty at the programmed feed), in indices
  /// of its Backplot::limits points; a run changes with the limit and with G0.
  const std::vector<LimitRun>& program_limit_runs() const { return program_runs_; }
  /// The legend's words for them ("bound by the drive force over 40 % of the path, …").
  QString program_limit_text() const { return program_limit_text_; }
  /// Where the program's path and the move's pass within the workspace margin.
  const std::vector<NearStretch>& program_near() const { return plot_.near; }
  const std::vector<NearStretch>& path_near() const { return path_near_; }
  /// The margin legend's words: the nearest limit (and how many stretches are not drawn), or
  /// empty when nothing is near.
  QString near_text() const;
  /// The tooltip at `widget_point`: the limit near there on the path, or the view's help.
  QString tooltip_at(const QPointF& widget_point) const;
  /// The planner's target and whether it is allowed; nothing to clear.
  void show_target(std::optional<Pose> target, bool allowed);

  /// The loaded program's path; an empty Backplot clears it.
  void show_program(Backplot backplot);
  /// From status: the program line running (−1 none) and whether a program runs; the
  /// segments of the lines before it are drawn as run.
  void show_program_progress(int line, bool running);
  /// Highlights the segments of program line `line` (≤ 0: none), or the piece that holds it.
  void highlight_line(int line);
  int highlighted_line() const { return highlighted_line_; }
  /// Segments of the loaded program drawn as already run.
  std::size_t segments_run() const { return done_; }
  std::size_t program_segments() const { return plot_.segments.size(); }
  /// The program line whose path passes nearest `widget_point` (within a few pixels), or 0.
  int line_at(const QPointF& widget_point) const;
  /// Where a world point (m) is drawn, in widget pixels.
  QPointF to_widget(const Eigen::Vector2d& world) const;

  /// Zoom factor (1: the whole machine) and reset of zoom and pan.
  double zoom() const { return zoom_; }
  void reset_view();
  /// Zooms and pans onto the loaded program's path (nothing without one).
  void fit_program();

  const WorkspaceMap& workspace() const { return workspace_; }
  QSize sizeHint() const override { return {760, 420}; }
  QSize minimumSizeHint() const override { return {400, 220}; }

 protected:
  bool event(QEvent* event) override;
  void paintEvent(QPaintEvent*) override;
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 signals:
  /// The operator clicked the path of program line `line`.
  void lineClicked(int line);

 private:
  /// The backplot layer (the program's path), drawn again only when it changes: size, zoom,
  /// pan, program, the part run (at most 4 times a second). Whether it changed.
  bool refresh_backplot(const QTransform& w);
  /// Strokes segments [from, to) of the program, its rapids or its feeds, not yet run or run.
  void stroke_segments(QPainter& p, const QTransform& w, std::size_t from, std::size_t to,
                       bool rapid, bool run, bool by_limit) const;
  void draw_line_path(QPainter& p, const QTransform& w, int line, const QPen& pen) const;
  /// The planned move's path: dashed, or in coloured runs with their legend.
  void draw_planned_path(QPainter& p, const QTransform& w) const;
  /// The program's path coloured by what bounds its feed, and the legend with the shares.
  void draw_program_limits(QPainter& p, const QTransform& w) const;
  /// The stretches within the workspace margin, as a band under the path.
  void draw_near(QPainter& p, const QTransform& w, const std::vector<NearStretch>& near) const;
  /// One legend row at `at` (widget pixels): a title, then a line of colour per entry.
  void draw_limit_legend(QPainter& p, QPointF at, const QString& title,
                         const std::vector<std::pair<QColor, QString>>& entries) const;
  void view_changed();
  /// Where the live state is drawn (widget pixels): what show_state compares.
  std::vector<QPointF> state_drawn_at() const;
  QString readout() const;
  QRect readout_band() const;
  QTransform world_to_widget() const;
  void draw_nacelle(QPainter& p, const QTransform& w, const Pose& x, const QColor& color,
                    bool solid) const;

  /// What does not move (grid, workspace shading, rails, strokes), drawn once into an image:
  /// again when the size changes, or when θ moved and the workspace map was recomputed (at
  /// most a few times a second: θ sweeps fast during a move). Whether it changed.
  bool refresh_backdrop(const QTransform& w);

  Machine machine_;
  WorkspaceMargin near_;
  WorkspaceMap workspace_;
  QElapsedTimer workspace_clock_;
  QImage backdrop_;
  Pose measured_;
  Pose desired_;
  DrivePositions q_;
  bool live_ = false;
  std::vector<QPointF> drawn_at_;  ///< state_drawn_at() when the view was last asked to repaint
  QString drawn_readout_;
  std::uint64_t state_repaints_ = 0, readout_repaints_ = 0;
  std::vector<Pose> path_;
  std::vector<LimitRun> path_runs_;
  std::vector<FeedLimit> path_limits_;
  std::vector<NearStretch> path_near_;
  std::vector<LimitRun> program_runs_;
  std::array<double, kFeedLimits> program_shares_{};
  QString program_limit_text_;
  // The backplot: each segment as a polyline in world coordinates (m), flattened.
  Backplot plot_;
  std::vector<QPointF> points_;
  std::vector<std::size_t> first_point_;  ///< per segment, and one past the end
  std::size_t done_ = 0;                  ///< segments run
  int last_line_ = -1;
  bool was_running_ = false;
  int highlighted_line_ = 0;
  QImage backplot_image_;
  /// The backdrop with the backplot layer over it: each frame copies the part repainted of
  /// one opaque image rather than blend a transparent layer the size of the view.
  QImage composed_;
  bool backplot_dirty_ = true;
  std::size_t backplot_done_ = 0;  ///< done_ when the layer was drawn
  std::uint64_t backplot_draws_ = 0;
  QElapsedTimer backplot_clock_;
  // Zoom and pan: the world point at the centre of the drawing, and the scale over the fit.
  double zoom_ = 1.0;
  Eigen::Vector2d center_;
  bool backdrop_dirty_ = true;
  QPoint press_at_;
  Eigen::Vector2d press_center_;
  bool dragging_ = false;
  bool pressed_ = false;
  QToolButton* reset_ = nullptr;
  QToolButton* fit_ = nullptr;
  std::optional<Pose> target_;
  bool target_allowed_ = true;
};

}  // namespace archi::console
