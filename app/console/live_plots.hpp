#pragma once
// The live plots: drive forces with their limits, tracking errors, internal force. Fed one
// sample per control tick through append(); redrawn at most ~30 times a second over a time
// window of 2–60 s that pages (each frame draws only the new samples). Pause holds the view
// (the history keeps filling, the view ends at the last sample) and allows zooming.
#include <QWidget>
#include <cstdint>
#include <memory>
#include <utility>

#include "sample_ring.hpp"

class QDoubleSpinBox;
class QHBoxLayout;
class QPushButton;
class QTimer;

namespace archi::console {

class StripChart;

class LivePlots : public QWidget {
  Q_OBJECT
 public:
  static constexpr double kMinWindow_s = 2.0;
  static constexpr double kMaxWindow_s = 60.0;

  /// `period_s`: the control period, which sizes the history for a 60 s window.
  LivePlots(double force_limit_N, double period_s, QWidget* parent = nullptr);
  ~LivePlots() override;

  void append(const PlotSample& s);
  /// Every sample given to append() since construction.
  std::uint64_t samples_received() const { return history_.total_appended(); }
  const SampleRing& history() const { return history_; }

  void set_window(double seconds);  ///< clamped to [2, 60] s
  double window() const;
  void set_paused(bool paused);
  bool paused() const { return paused_; }

  /// Decimates and redraws all plots now (the timer calls it when new data came).
  void redraw();
  std::size_t points_drawn() const;  ///< over all plots, by the last redraw
  /// The time span the force plot shows (s), after the last redraw.
  std::pair<double, double> shown_time() const;
  std::uint64_t redraws() const { return redraws_; }
  /// Puts `w` in the row of controls above the plots (after Pause).
  void add_control(QWidget* w);

 protected:
  void showEvent(QShowEvent* event) override;
  void hideEvent(QHideEvent* event) override;

 private:
  void apply_pause(bool paused);
  void redraw_chart(StripChart* chart);

  SampleRing history_;
  std::unique_ptr<SampleRing> held_;  ///< the history as it was when paused
  bool paused_ = false;
  bool dirty_ = false;
  std::uint64_t redraws_ = 0;
  QHBoxLayout* controls_ = nullptr;
  QDoubleSpinBox* window_ = nullptr;
  QPushButton* pause_ = nullptr;
  StripChart* forces_ = nullptr;
  StripChart* errors_ = nullptr;
  StripChart* internal_ = nullptr;
  QTimer* timer_ = nullptr;
};

}  // namespace archi::console
