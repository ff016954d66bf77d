#include "roadmap/command_line.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace roadmap {

CommandLine::CommandLine(int argc, char** argv, const std::vector<std::string>& flags,
                         const std::vector<std::string>& booleans) {
  auto known = [&](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    bool inline_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    if (known(booleans, name)) {
      if (inline_value) throw std::invalid_argument("--" + name + " takes no value");
      values_[name] = "1";
    } else if (known(flags, name)) {
      if (!inline_value) {
        if (i + 1 >= argc) throw std::invalid_argument("--" + name + " needs a value");
        value = argv[++i];
      }
      values_[name] = value;
    } else {
      throw std::invalid_argument("unknown option --" + name + " (see --help)");
    }
  }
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
    throw std::invalid_argument("--" + name + " must be an integer in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "], got '" + it->second + "'");
  return v;
}

double CommandLine::number(const std::string& name, double fallback, double min, double max) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v) || v < min || v > max)
    throw std::invalid_argument("--" + name + " must be a number in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "], got '" + it->second + "'");
  return v;
}

}  // namespace roadmap
