#pragma once
// The benchmarks' "--flag value" options: one place for taking a flag's value and for the
// error when there is none (each tool words the rest of its usage message itself).
#include <cstdlib>
#include <string>

namespace metachron::bench {

// The argument after the flag argv[i], moving i past it. Without one, `fail` gets
// "<flag> needs a value" and the tool exits with status 2 (if `fail` has not already).
template <class Fail>
std::string flag_value(int argc, char** argv, int& i, Fail&& fail) {
  if (i + 1 >= argc) {
    fail(std::string(argv[i]) + " needs a value");
    std::exit(2);
  }
  return argv[++i];
}

}  // namespace metachron::bench
