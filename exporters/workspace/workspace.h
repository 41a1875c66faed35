// The shared output layout of every pipeline command
// (docs/workspace_format.md). Commands add to one workspace; a command refuses
// to replace its own earlier outputs unless overwrite is set, and never writes
// into the dataset.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/util/json.h"

namespace dcslam {

class OptionManager;

class Workspace {
 public:
  // Creates the folder (and reports/) if needed.
  Workspace(std::string path, bool overwrite);

  const std::string& path() const { return path_; }
  bool overwrite() const { return overwrite_; }

  std::string DatabasePath() const;
  std::string LocalizationDir() const;  // localization/
  std::string LocalizationTrajectoryPath() const;
  std::string LocalizationModelDir() const;  // localization/sparse/
  std::string FragmentsDir() const;          // fragments/
  std::string FragmentDir(int fragment_id) const;
  std::string UnifiedModelDir() const;  // sparse/0/
  std::string DocumentationTrajectoryPath() const;
  std::string ReportsDir() const;
  std::string ReportPath(const std::string& command) const;

  // Throws dcslam::Error if any of `outputs` (paths relative to the
  // workspace, files or folders) already exists and overwrite is off. Call
  // before doing any work, so a refused run costs nothing.
  void ClaimOutputs(const std::string& command,
                    const std::vector<std::string>& outputs) const;

  // Refuses a workspace inside the dataset (or the dataset itself).
  void CheckOutsideDataset(const std::string& dataset_path) const;

  // reports/<command>.json (with "command" and "options" added) and
  // reports/<command>.ini, the options in `dcslam --project_path` form.
  void WriteReport(const std::string& command, Json report,
                   const OptionManager* options) const;

 private:
  std::string path_;
  bool overwrite_;
};

}  // namespace dcslam
