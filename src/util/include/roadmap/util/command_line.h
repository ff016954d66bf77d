// The executables' command lines: a small flag parser (--name value or --name=value,
// --flag for booleans; unknown flags and bad values are UsageError) and runTool, the
// one wrapper of their mains.
#pragma once

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace roadmap {

// A bad command line: the tool prints the message and its usage and exits with status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Runs a tool's main body: its return value is the exit status; a UsageError prints
// "<tool>: <message>" and the usage and gives 2, any other exception "<tool>: <message>" and 1.
int runTool(const char* tool, const char* usage, const std::function<int()>& body);
// The same for a main with its arguments: --help (or -h) prints the usage and gives 0 without running body.
int runTool(const char* tool, const char* usage, int argc, char** argv, const std::function<int()>& body);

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
