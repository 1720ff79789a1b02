#pragma once
// The Program tab's compact plot of the feed along the loaded program's path: the feed each
// line programs (F, the rapid speed on G0; grey steps) and the feed planned for the machine
// (blue), mm/min against the path length in mm (feed_along_path.hpp). The gap between them
// is where and how much the machine will run below F. Empty while nothing is checked.
#include <qwt_plot.h>

#include "feed_along_path.hpp"

class QwtPlotCurve;

namespace archi::console {

class ProgramFeedPlot : public QwtPlot {
  Q_OBJECT
 public:
  explicit ProgramFeedPlot(QWidget* parent = nullptr);

  /// Draws `feed` (already reduced for drawing); an empty one clears the plot.
  void show_feed(const FeedAlongPath& feed, bool time_optimal);

  QSize sizeHint() const override { return {400, 170}; }
  QSize minimumSizeHint() const override { return {240, 130}; }

 private:
  QwtPlotCurve* programmed_ = nullptr;
  QwtPlotCurve* planned_ = nullptr;
};

}  // namespace archi::console
