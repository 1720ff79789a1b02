#include "archi/model/pose_text.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace archi {

Pose parse_pose_text(std::string_view text, std::string_view option) {
  const std::string where = std::string(option) + " '" + std::string(text) + "'";
  const std::string expected = "; write x,y,theta in metres, metres and degrees, e.g. 0.95,-0.5,90";
  double v[3] = {};
  std::size_t count = 0;
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    std::string_view digits = item;  // std::from_chars takes no '+'
    if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
    if (count == 3) throw std::invalid_argument(where + ": more than three numbers" + expected);
    const char* end = digits.data() + digits.size();
    const auto r = std::from_chars(digits.data(), end, v[count]);
    if (digits.empty() || r.ec != std::errc{} || r.ptr != end)
      throw std::invalid_argument(where + ": '" + std::string(item) + "' is not a number" +
                                  expected);
    if (!std::isfinite(v[count]))
      throw std::invalid_argument(where + ": '" + std::string(item) + "' is not finite" + expected);
    ++count;
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (count != 3)
    throw std::invalid_argument(where + ": " + std::to_string(count) + " number" +
                                (count == 1 ? "" : "s") + " instead of three" + expected);
  return Pose(v[0], v[1], radians(v[2]));
}

}  // namespace archi
