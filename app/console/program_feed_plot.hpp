#pragma once
// The Program tab's compact plot of the feed along the loaded program's path: the feed each
// line programs (F, the rapid speed on G0; grey steps) and the feed planned for the machine
// (blue), mm/min against the path length in mm (feed_along_path.hpp). The gap between them
// is where and how much the machine will run below F. At the time-optimal feed a strip along
// the bottom says why, in the backplot's colours: what bounds the feed over each stretch
// (program_feed_limits.hpp). Empty while nothing is checked.
#include <qwt_plot.h>

#include <vector>

#include "feed_along_path.hpp"
#include "program_feed_limits.hpp"

class QwtPlotCurve;

namespace archi::console {

class ProgramFeedPlot : public QwtPlot {
  Q_OBJECT
 public:
  explicit ProgramFeedPlot(QWidget* parent = nullptr);

  /// Draws `feed` (already reduced for drawing) and, when not empty, the strip of `limits`;
  /// an empty `feed` clears the plot.
  void show_feed(const FeedAlongPath& feed, bool time_optimal,
                 const ProgramFeedLimits& limits = {});

  /// A stretch of the strip: [from_mm, to_mm] of the path bound by `limit`.
  struct LimitStretch {
    double from_mm = 0.0, to_mm = 0.0;
    FeedLimit limit = FeedLimit::none;
  };
  /// The strip as drawn (empty at the programmed feed).
  const std::vector<LimitStretch>& limit_strip() const { return strip_; }

  QSize sizeHint() const override { return {400, 170}; }
  QSize minimumSizeHint() const override { return {240, 130}; }

 private:
  QwtPlotCurve* programmed_ = nullptr;
  QwtPlotCurve* planned_ = nullptr;
  std::vector<LimitStretch> strip_;
};

}  // namespace archi::console
