#include "work_offset_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <toml++/toml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace archi {
namespace {

constexpr const char* kFormat = "archi-work-offsets";
constexpr std::int64_t kFormatVersion = 1;
constexpr const char* kAxisKeys[] = {"x_m", "y_m", "theta_rad"};

/// The reason a state file is refused, naming it and what to do.
struct Refused {
  std::string why;
};

/// Moves a refused file aside (so that the next change does not overwrite it) and says what
/// to do.
std::string set_aside(const std::filesystem::path& file) {
  const std::filesystem::path aside = file.string() + ".bad";
  std::error_code ec;
  std::filesystem::rename(file, aside, ec);
  const std::string kept = ec ? "; it could not be moved aside (" + ec.message() +
                                    "): the next offset change replaces it"
                              : "; it is kept as " + aside.string();
  return kept +
         ". The core runs with all work offsets at zero (G54 active): set them again with "
         "archi-ctl offset, or fix the file, put it back and restart the core";
}

Vec3 read_axes(const toml::table& root, const std::string& name, double limit_xy) {
  const toml::table* t = root[name].as_table();
  if (!t) throw Refused{"has no [" + name + "] table"};
  Vec3 v{};
  for (std::size_t k = 0; k < 3; ++k) {
    const toml::node* node = t->get(kAxisKeys[k]);
    const std::optional<double> value = node ? node->value<double>() : std::nullopt;
    if (!node || !node->is_number() || !value || !std::isfinite(*value))
      throw Refused{"[" + name + "] " + kAxisKeys[k] + " is missing or not a number"};
    const double limit = k < 2 ? limit_xy : kWorkOffsetLimit_rad;
    if (std::abs(*value) > limit)
      throw Refused{"[" + name + "] " + kAxisKeys[k] + " is beyond the largest offset accepted"};
    v[k] = *value;
  }
  for (const auto& [key, _] : *t) {
    if (key != kAxisKeys[0] && key != kAxisKeys[1] && key != kAxisKeys[2])
      throw Refused{"[" + name + "] has an unknown key '" + std::string(key.str()) + "'"};
  }
  return v;
}

WorkOffsets parse(const toml::table& root) {
  const std::optional<std::string> format = root["format"].value<std::string>();
  if (format != kFormat)
    throw Refused{"is not an ARCHI work-offset file (no format = \"" + std::string(kFormat) +
                  "\")"};
  if (root["version"].value<std::int64_t>() != kFormatVersion)
    throw Refused{"has a format version other than " + std::to_string(kFormatVersion) +
                  " (written by another release of ARCHI?)"};
  WorkOffsets t;
  const std::optional<std::string> active = root["active"].value<std::string>();
  t.active = 0;
  for (int s = 1; s <= kWorkSystems; ++s)
    if (active == work_system_name(s)) t.active = s;
  if (t.active == 0) throw Refused{"names no active system G54..G59 (active = \"G54\")"};
  for (int s = 1; s <= kWorkSystems; ++s)
    t.system[static_cast<std::size_t>(s - 1)] =
        read_axes(root, work_system_name(s), kWorkOffsetLimit_m);
  t.g92 = read_axes(root, work_system_name(kG92Shift), kWorkOffsetLimit_m);
  for (const auto& [key, _] : root) {
    const std::string k(key.str());
    bool known =
        k == "format" || k == "version" || k == "active" || k == work_system_name(kG92Shift);
    for (int s = 1; s <= kWorkSystems; ++s) known = known || k == work_system_name(s);
    if (!known) throw Refused{"has an unknown key '" + k + "'"};
  }
  return t;
}

std::string text_of(const WorkOffsets& t) {
  std::ostringstream out;
  out << "# ARCHI work offsets: the machine coordinates of each work zero (x, y in m, theta in\n"
         "# rad). Written by archi-rtcore at each change; set them with archi-ctl offset.\n";
  out << "format = \"" << kFormat << "\"\nversion = " << kFormatVersion << "\nactive = \""
      << work_system_name(t.active) << "\"\n";
  auto axes = [&](const std::string& name, const Vec3& v) {
    char line[160];
    out << "\n[" << name << "]\n";
    for (std::size_t k = 0; k < 3; ++k) {
      std::snprintf(line, sizeof line, "%s = %.17g\n", kAxisKeys[k], v[k]);
      out << line;
    }
  };
  for (int s = 1; s <= kWorkSystems; ++s)
    axes(work_system_name(s), t.system[static_cast<std::size_t>(s - 1)]);
  axes(work_system_name(kG92Shift), t.g92);
  return out.str();
}

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what, int error) {
  throw std::runtime_error("cannot write the work offsets to " + file.string() + ": " + what +
                           ": " + std::generic_category().message(error) +
                           " (is the state directory there and writable by the core?)");
}

}  // namespace

WorkOffsetFile read_work_offsets(const std::filesystem::path& file) {
  WorkOffsetFile result;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec) && !ec) return result;
  result.found = true;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) {
    result.problem = "work offsets: " + file.string() + " cannot be read" + set_aside(file);
    return result;
  }
  try {
    result.table = parse(toml::parse(text.str(), file.string()));
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << "work offsets: " << file.string() << " is not valid TOML (line " << e.source().begin.line
        << ": " << e.description() << ")" << set_aside(file);
    result.problem = msg.str();
  } catch (const Refused& r) {
    result.problem = "work offsets: " + file.string() + " " + r.why + set_aside(file);
  }
  if (!result.problem.empty()) result.table = WorkOffsets{};
  return result;
}

void write_work_offsets(const std::filesystem::path& file, const WorkOffsets& table) {
  const std::string text = text_of(table);
  std::error_code made;  // the first change of a core run from a build tree: ~/.local/state/archi
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), made);
  const std::filesystem::path temporary = file.string() + ".new";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(temporary, "open", errno);
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail(temporary, "write", error);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail(temporary, "fsync", error);
  }
  if (::close(fd) != 0) fail(temporary, "close", errno);
  if (::rename(temporary.c_str(), file.c_str()) != 0) fail(file, "rename", errno);
  const std::filesystem::path directory = file.has_parent_path() ? file.parent_path() : ".";
  const int dir = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {  // the rename itself durable; a directory that cannot be opened still has it
    ::fsync(dir);
    ::close(dir);
  }
}

void WorkOffsetStore::save_pending(std::FILE* log, const char* prefix) {
  const std::uint64_t version = latest_.version();
  if (version == saved_version_) return;
  const WorkOffsets table = latest_.load();
  saved_version_ = version;
  try {
    write_work_offsets(file_, table);
  } catch (const std::runtime_error& e) {
    failures_.fetch_add(1, std::memory_order_acq_rel);
    std::fprintf(log, "%sERROR: %s; the offsets in force are not kept across a restart\n", prefix,
                 e.what());
    std::fflush(log);
  }
}

}  // namespace archi
