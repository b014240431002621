// The floor of bench_startup: a C++ program that links the standard library and prints a line
// (not named bench_*: tools/run-benchmarks.sh runs those).
#include <iostream>

int main() {
  std::cout << "bare\n";
  return 0;
}
