// The bound on JSON nesting that mcakit puts on JSON from outside: a live client's requests
// and messages, the message data and schemas inside recordings that the tools and
// replay.Mcap parse. Deeper text is refused before any parser or printer sees it, so that no
// recursive parser, printer or destructor meets 100,000 nested brackets.
#pragma once
#include <string_view>

namespace mca {

inline constexpr int kMaxJsonDepth = 32;

// True when `text` nests arrays and objects deeper than `limit` (strings and escapes skipped).
bool json_too_deep(std::string_view text, int limit = kMaxJsonDepth);

}  // namespace mca
