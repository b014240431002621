// Resolving names in a part, for libraries that add their own edges (remote subscriptions,
// publications): the same rules and messages as the config loader's.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mca/edge.h"
#include "mca/error.h"
#include "mca/group.h"

namespace mca::detail {

// The module at `path` below `from`; {"self"} is `from` itself, and a missing name throws
// ConfigError at `where` naming the known children; `text` is the path as the user wrote it.
Module& walk(Group& from, const std::vector<std::string>& path, const SourceLocation& where, const std::string& text);

// Element indices of an endpoint's selection in `v` (all when it has none): names, indices,
// ranges "a:b" (b excluded). `vec_name` ("g.m.so") is for messages. Throws ConfigError.
std::vector<uint32_t> select_elements(const DataVector& v, const Endpoint& ep, const std::string& vec_name,
                                      const SourceLocation& where);
// Exactly one element named or indexed by `item`. Throws ConfigError.
uint32_t select_element(const DataVector& v, const std::string& item, const std::string& vec_name,
                        const SourceLocation& where);

}  // namespace mca::detail
