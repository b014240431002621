// Internal to the framework library (not installed): the routines that resolve names in a
// part - dotted paths, element selections, parameters - shared by the graph builder, the
// config loader and the runtime commands, so that each rule and each message exists once.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mca/edge.h"
#include "mca/error.h"
#include "mca/group.h"
#include "mca/resolve.h"

namespace mca::detail {

// "a.b.c" -> {"a", "b", "c"}; "" -> {""}. The one dotted-path splitter.
std::vector<std::string> split_path(std::string_view dotted);

// The module at `path` below `from`, or nullptr.
Module* find_path(const Group& from, const std::vector<std::string>& path);
// walk(), select_elements(), select_element(): mca/resolve.h

// Where the config declared `m` (its parent group's record), or an unknown location.
SourceLocation location_of(const Module& m);
// "module 'g.m' (type)" for messages.
std::string describe(const Module& m);
// Calls fn on m and, depth first in declaration order, on everything inside it.
void visit(Module& m, const std::function<void(Module&)>& fn);

// The parameter `name` of `m`, or the "unknown ...; known" message.
Result<ParameterBase*> lookup_parameter(const Module& m, const std::string& name);
// Sets a parameter from text at configuration time - the one routine for config files,
// part-level `params:` and --set - and records `base_dir` (the setting file's directory,
// "" = the current directory) for relative paths in the value. Throws ConfigError at
// `where` with the unknown-name or the parse/bounds message.
void set_parameter_text(Module& m, const std::string& name, const std::string& text, const SourceLocation& where,
                        const std::string& base_dir);

}  // namespace mca::detail
