// Shared helpers of the fuzz targets (tests/fuzz/README.md): the input goes to a file in a
// private temporary folder, and anything but the loader's documented error is a finding.
#pragma once
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <typeinfo>

namespace mca::fuzz {

// A private folder for this process, made once (removed at exit).
inline const std::string& work_dir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/mca-fuzz-XXXXXX";
    if (!mkdtemp(tmpl)) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::string d = tmpl;
    static std::string keep = d;
    std::atexit([] { std::string cmd = "rm -rf '" + keep + "'"; (void)!std::system(cmd.c_str()); });
    return d;
  }();
  return dir;
}

// Writes the input to work_dir()/name and returns the path.
inline std::string write_input(const std::string& name, const uint8_t* data, size_t size) {
  std::string path = work_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "cannot write '%s'\n", path.c_str());
    std::abort();
  }
  return path;
}

// Known findings to step over while fuzzing for new ones: MCA_FUZZ_IGNORE holds
// '|'-separated texts; an unexpected exception whose type name or message contains one of
// them is not reported. Unset (the replay tests, default runs): every finding counts.
inline bool ignored(const std::exception* e) {
  const char* env = std::getenv("MCA_FUZZ_IGNORE");
  if (!env || !*env || !e) return false;
  const std::string list = env, type = typeid(*e).name(), what = e->what();
  for (size_t a = 0; a <= list.size();) {
    size_t b = list.find('|', a);
    if (b == std::string::npos) b = list.size();
    const std::string item = list.substr(a, b - a);
    if (!item.empty() && (type.find(item) != std::string::npos || what.find(item) != std::string::npos)) return true;
    a = b + 1;
  }
  return false;
}

// A finding: an exception the loader does not document (unless ignored()).
inline void unexpected(const char* target, const std::exception* e) {
  if (ignored(e)) return;
  std::fprintf(stderr, "\n[%s] FINDING: unexpected exception %s: %s\n", target, e ? typeid(*e).name() : "(not a std::exception)",
               e ? e->what() : "");
  std::abort();
}

[[noreturn]] inline void broken(const char* target, const std::string& what) {
  std::fprintf(stderr, "\n[%s] FINDING: %s\n", target, what.c_str());
  std::abort();
}

}  // namespace mca::fuzz
