// COLMAP-style command-line options: "--Section.option value", parsed with
// Boost.ProgramOptions into fields of option structs. "--project_path f.ini"
// reads the same options from an INI file with [Section] headers; the
// command line wins over the file. Write() produces such a file, so each
// command can record the options it used next to its outputs.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace boost {
namespace program_options {
class options_description;
}  // namespace program_options
}  // namespace boost

namespace dcslam {

class OptionManager {
 public:
  // `command` names the command in usage and errors ("dcslam <command>").
  explicit OptionManager(std::string command, std::string description = "");
  ~OptionManager();

  void AddRequiredOption(const std::string& name, std::string* value,
                         const std::string& help = "");
  void AddDefaultOption(const std::string& name, std::string* value,
                        const std::string& help = "");
  void AddDefaultOption(const std::string& name, int* value,
                        const std::string& help = "");
  void AddDefaultOption(const std::string& name, int64_t* value,
                        const std::string& help = "");
  void AddDefaultOption(const std::string& name, double* value,
                        const std::string& help = "");
  void AddDefaultOption(const std::string& name, bool* value,
                        const std::string& help = "");

  // Returns false if --help/-h was given (usage is printed to stdout). Throws
  // dcslam::Error for unknown options, bad values or an unreadable INI file.
  bool Parse(int argc, char** argv);
  // Parse a list of arguments (without the program name), for tests.
  bool Parse(const std::vector<std::string>& args);

  std::string Usage() const;
  // INI text of all current values, grouped by section.
  std::string ToIni() const;
  void WriteIni(const std::string& path) const;

  const std::string& command() const { return command_; }

 private:
  struct Entry {
    std::string name;
    std::function<std::string()> to_string;
  };
  template <typename T>
  void Add(const std::string& name, T* value, bool required,
           const std::string& help);

  std::string command_;
  std::string description_;
  std::string project_path_;
  std::string log_level_ = "info";
  std::unique_ptr<boost::program_options::options_description> desc_;
  std::vector<Entry> entries_;
};

}  // namespace dcslam
