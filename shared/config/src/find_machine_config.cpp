#include <algorithm>
#include <cstdlib>
#include <system_error>

#include "archi/config/machine_config.hpp"

namespace archi {

std::optional<std::filesystem::path> find_machine_config(const std::filesystem::path& executable) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Read at start-up only, and nothing in the programs sets the environment.
  if (const char* env = std::getenv("ARCHI_CONFIG"); env && *env)  // NOLINT(concurrency-mt-unsafe)
    return fs::path(env);
  const fs::path exe = fs::weakly_canonical(executable, ec);
  const fs::path build_tree = fs::weakly_canonical(ARCHI_BINARY_DIR, ec);
  const auto [end, unused] =
      std::mismatch(build_tree.begin(), build_tree.end(), exe.begin(), exe.end());
  const bool in_build_tree = end == build_tree.end();
  const fs::path candidates[] = {
      in_build_tree ? fs::path(ARCHI_SOURCE_DIR) / "resources" / "archi.toml" : fs::path(),
      "/etc/archi/archi.toml",
      exe.parent_path().parent_path() / "share" / "archi" / "archi.toml",
  };
  for (const fs::path& c : candidates)
    if (!c.empty() && fs::is_regular_file(c, ec)) return c;
  return std::nullopt;
}

}  // namespace archi
