// Lines on stderr that stay whole. A part says things from several threads at once: the main
// thread ("mca: running"), the listener threads of a distributed part's subscriptions
// ("... 1 publisher(s) matched"), capture threads, the live server, the recorder.
// `std::cerr << a << b << std::endl` is one write(2) per piece, so two such lines from two
// threads can cut into each other ("mca: remote: mca: running"), and whoever reads the output
// line by line (a launch supervisor, a test, a log collector) sees neither line. say_line()
// writes the line and its newline with one write(2) (a pipe keeps writes of up to PIPE_BUF =
// 4096 bytes whole; longer lines are written under a process-wide lock, so they are whole
// among say_line()'s own). Not for a real-time path: it blocks on stderr.
#pragma once
#include <string_view>

namespace mca {

// `line` and a newline on stderr, whole (a trailing newline in `line` is not doubled).
void say_line(std::string_view line);

}  // namespace mca
