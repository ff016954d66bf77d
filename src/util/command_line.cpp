#include "roadmap/util/command_line.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <CLI/CLI.hpp>

namespace roadmap {

int runTool(const char* tool, const char* usage, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n%s", tool, e.what(), usage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  }
}

int runTool(const char* tool, const char* usage, int argc, char** argv, const std::function<int()>& body) {
  if (CommandLine::wantsHelp(argc, argv)) {
    std::fputs(usage, stdout);
    return 0;
  }
  return runTool(tool, usage, body);
}

// CLI11 reads the words (--name value, --name=value, booleans); the typed accessors below
// check the values, so every message names the flag and its range the same way.
CommandLine::CommandLine(int argc, char** argv, const std::vector<std::string>& flags,
                         const std::vector<std::string>& booleans) {
  CLI::App app;
  app.set_help_flag();  // --help is handled before parsing (wantsHelp), with the tool's own usage
  std::map<std::string, std::string> given;
  std::map<std::string, bool> set;
  for (const std::string& name : flags) app.add_option("--" + name, given[name])->expected(1);
  for (const std::string& name : booleans) app.add_flag("--" + name, set[name]);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    throw UsageError(std::string(e.what()) + " (see --help)");
  }
  for (const std::string& name : flags)
    if (app.count("--" + name) > 0) values_[name] = given[name];
  for (const std::string& name : booleans)
    if (set[name]) values_[name] = "1";
}

bool CommandLine::wantsHelp(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") return true;
  return false;
}

std::string CommandLine::str(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

long long CommandLine::integer(const std::string& name, long long fallback, long long min, long long max) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (errno != 0 || end == it->second.c_str() || *end != '\0' || v < min || v > max)
    throw UsageError("--" + name + " must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                     "], got '" + it->second + "'");
  return v;
}

double CommandLine::number(const std::string& name, double fallback, double min, double max) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v) || v < min || v > max)
    throw UsageError("--" + name + " must be a number in [" + std::to_string(min) + ", " + std::to_string(max) +
                     "], got '" + it->second + "'");
  return v;
}

}  // namespace roadmap
