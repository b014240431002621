// One rule for relative paths, everywhere in mcakit: a relative path written in a config
// file (an include, a plugin, a module's file parameter) is taken relative to the directory
// of that file; one given on the command line (--set) or in code, relative to the current
// directory. Nothing is resolved against the source tree or the install prefix. A path
// that cannot be opened is reported as the absolute path it was resolved to, so the
// message shows against which directory it was taken.
#pragma once
#include <string>

namespace mca {

// `path` as an absolute, lexically normal path: unchanged when already absolute, else
// joined to `base_dir` (itself made absolute against the current directory; "" = the
// current directory). Never touches the file system beyond reading the current directory.
std::string resolve_relative(const std::string& path, const std::string& base_dir);

// The directory of `file` ("" for a file name without a directory).
std::string directory_of(const std::string& file);

}  // namespace mca
