// Bounds on the JSON inside recordings (message data, JSON schemas) that the tools and
// replay.Mcap parse: nesting deeper than kMaxJsonDepth is refused before any parser or
// printer sees it (the live server takes from its clients no deeper JSON either), so that no
// recursive printer or destructor meets 100,000 nested brackets.
#pragma once
#include <string_view>

namespace mca {

inline constexpr int kMaxJsonDepth = 32;

// True when `text` nests arrays and objects deeper than `limit` (strings and escapes skipped).
bool json_too_deep(std::string_view text, int limit = kMaxJsonDepth);

}  // namespace mca
