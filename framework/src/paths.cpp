#include "mca/paths.h"

#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace mca {

std::string resolve_relative(const std::string& path, const std::string& base_dir) {
  if (path.empty()) return path;
  fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  std::error_code ec;
  fs::path base = base_dir.empty() ? fs::current_path(ec) : fs::path(base_dir);
  if (base.is_relative()) {
    fs::path cwd = fs::current_path(ec);
    if (!ec) base = cwd / base;
  }
  return (base / p).lexically_normal().string();
}

std::string directory_of(const std::string& file) { return fs::path(file).parent_path().string(); }

}  // namespace mca
