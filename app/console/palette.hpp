#pragma once
// The console's colours, one meaning each, the same in every view: sub-robot A (drives 1,
// 2) in blues, sub-robot B (drives 3, 4) in oranges; x, y, θ always the same three.
#include <QColor>

#include "archi/trajectory/feed_constraints.hpp"

namespace archi::console {

inline QColor drive_color(int drive) {
  static const QColor colors[4] = {QColor(31, 119, 180), QColor(106, 61, 154), QColor(230, 120, 20),
                                   QColor(160, 90, 30)};
  return colors[drive & 3];
}
inline QColor sub_robot_color(int sub_robot) {
  return sub_robot == 0 ? drive_color(0) : drive_color(2);
}
inline QColor axis_color(int axis) {
  static const QColor colors[3] = {QColor(31, 119, 180), QColor(44, 160, 44), QColor(214, 39, 40)};
  return colors[axis % 3];
}
inline QColor strategy_color(int strategy) {
  static const QColor colors[3] = {QColor(200, 50, 50), QColor(40, 110, 200), QColor(30, 150, 60)};
  return colors[strategy % 3];
}
inline QColor limit_color() { return QColor(190, 0, 0); }
/// The planned path within a workspace margin (path_margins.hpp): a band under the path.
inline QColor near_limit_color() { return QColor(230, 0, 180); }
/// What bounds a fastest move's feed at a point of its path (mechanism view, Move tab).
inline QColor feed_limit_color(FeedLimit limit) {
  switch (limit) {
    case FeedLimit::drive_force:
      return QColor(235, 90, 20);
    case FeedLimit::drive_speed:
      return QColor(70, 160, 255);  // lighter than drive 1's blue: a path, not an arm
    case FeedLimit::feed_change:
      return QColor(225, 170, 0);
    case FeedLimit::programmed_feed:
      return QColor(20, 130, 55);  // the program's F: the machine could go faster; dark enough
                                   // to read over the workspace's light green
    case FeedLimit::none:
      break;
  }
  return QColor(150, 150, 150);
}

}  // namespace archi::console
