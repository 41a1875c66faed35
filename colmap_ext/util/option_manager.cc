#include "colmap_ext/util/option_manager.h"

#include <algorithm>
#include <boost/program_options.hpp>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace po = boost::program_options;

namespace dcslam {
namespace {

template <typename T>
std::string ValueToString(const T& v) {
  std::ostringstream ss;
  ss << std::setprecision(17) << v;
  return ss.str();
}
template <>
std::string ValueToString(const bool& v) {
  return v ? "1" : "0";
}
// Help and INI files stay readable and exact.
template <>
std::string ValueToString(const double& v) {
  return FormatDouble(v);
}

}  // namespace

OptionManager::OptionManager(std::string command, std::string description)
    : command_(std::move(command)),
      description_(std::move(description)),
      desc_(std::make_unique<po::options_description>()) {
  desc_->add_options()("help,h", "print this help");
  desc_->add_options()("project_path", po::value<std::string>(&project_path_),
                       "INI file with options ([Section] headers)");
  desc_->add_options()(
      "log_level",
      po::value<std::string>(&log_level_)->default_value(log_level_),
      "debug, info, warning or error");
}

OptionManager::~OptionManager() = default;

template <typename T>
void OptionManager::Add(const std::string& name, T* value, bool required,
                        const std::string& help) {
  for (const Entry& e : entries_) {
    DCSLAM_CHECK(e.name != name, "option --" << name << " registered twice");
  }
  po::typed_value<T>* semantic = po::value<T>(value);
  if (required) {
    semantic->required();
  } else {
    semantic->default_value(*value, ValueToString(*value));
  }
  desc_->add_options()(name.c_str(), semantic, help.c_str());
  entries_.push_back({name, [value]() { return ValueToString(*value); }});
}

void OptionManager::AddRequiredOption(const std::string& name,
                                      std::string* value,
                                      const std::string& help) {
  Add(name, value, true, help);
}
void OptionManager::AddDefaultOption(const std::string& name,
                                     std::string* value,
                                     const std::string& help) {
  Add(name, value, false, help);
}
void OptionManager::AddDefaultOption(const std::string& name, int* value,
                                     const std::string& help) {
  Add(name, value, false, help);
}
void OptionManager::AddDefaultOption(const std::string& name, int64_t* value,
                                     const std::string& help) {
  Add(name, value, false, help);
}
void OptionManager::AddDefaultOption(const std::string& name, double* value,
                                     const std::string& help) {
  Add(name, value, false, help);
}
void OptionManager::AddDefaultOption(const std::string& name, bool* value,
                                     const std::string& help) {
  Add(name, value, false, help);
}

bool OptionManager::Parse(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  return Parse(args);
}

bool OptionManager::Parse(const std::vector<std::string>& args) {
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(*desc_).run(), vm);
    if (vm.count("help")) {
      std::cout << Usage();
      return false;
    }
    auto it = vm.find("project_path");
    if (it != vm.end()) {
      const std::string path = it->second.as<std::string>();
      std::ifstream file(path);
      DCSLAM_CHECK(file.is_open(), path << ": cannot open project file");
      try {
        po::store(po::parse_config_file(file, *desc_), vm);
      } catch (const po::error& e) {
        DCSLAM_THROW(path << ": " << e.what());
      }
    }
    po::notify(vm);
  } catch (const po::error& e) {
    DCSLAM_THROW("dcslam " << command_ << ": " << e.what() << " (see dcslam "
                           << command_ << " -h)");
  }
  SetLogLevel(ParseLogLevel(log_level_));
  return true;
}

std::string OptionManager::Usage() const {
  std::ostringstream ss;
  ss << "Usage: dcslam " << command_ << " [--Section.option value]...\n";
  if (!description_.empty()) ss << description_ << "\n";
  ss << "\n" << *desc_;
  return ss.str();
}

std::string OptionManager::ToIni() const {
  // Unsectioned options first, then one [Section] block per section in the
  // order of registration.
  std::ostringstream ss;
  std::vector<std::string> sections;
  std::map<std::string, std::vector<std::string>> lines;
  for (const Entry& e : entries_) {
    const size_t dot = e.name.find('.');
    const std::string section =
        dot == std::string::npos ? "" : e.name.substr(0, dot);
    const std::string key =
        dot == std::string::npos ? e.name : e.name.substr(dot + 1);
    if (!lines.count(section)) sections.push_back(section);
    lines[section].push_back(key + "=" + e.to_string());
  }
  std::stable_partition(sections.begin(), sections.end(),
                        [](const std::string& s) { return s.empty(); });
  for (const std::string& section : sections) {
    if (!section.empty()) ss << "[" << section << "]\n";
    for (const std::string& line : lines[section]) ss << line << "\n";
  }
  return ss.str();
}

void OptionManager::WriteIni(const std::string& path) const {
  WriteFileAtomic(path, ToIni());
}

}  // namespace dcslam
