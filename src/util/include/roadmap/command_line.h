// A small command-line flag parser shared by the executables: --name value or
// --name=value, --flag for booleans; unknown flags and bad values are errors.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace roadmap {

class CommandLine {
 public:
  // `flags`: the accepted names (without --); those in `booleans` take no value.
  CommandLine(int argc, char** argv, const std::vector<std::string>& flags, const std::vector<std::string>& booleans);

  // True when --help is among the arguments (checked before parsing, so it always works).
  static bool wantsHelp(int argc, char** argv);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string str(const std::string& name, const std::string& fallback) const;
  long long integer(const std::string& name, long long fallback, long long min, long long max) const;
  double number(const std::string& name, double fallback, double min, double max) const;

 private:
  std::map<std::string, std::string> values_;
};

}  // namespace roadmap
