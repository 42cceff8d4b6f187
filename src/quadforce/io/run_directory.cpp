#include "quadforce/io/run_directory.hpp"

#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/summary_json.hpp"

namespace quadforce::io {

std::vector<std::string> commit_run(OutputDir& out, const Scenario& s, const RunSummary& r,
                                    double wall_time_s,
                                    const std::optional<OutputFileView>& trajectory,
                                    const std::vector<OutputFileView>& logs,
                                    const std::vector<std::string>& superseded) {
  const std::string summary = summary_json(s, r, wall_time_s).dump(2) + "\n";
  const std::string scenario = scenario_to_yaml(s);
  std::vector<OutputFileView> files;
  if (trajectory) files.push_back(*trajectory);
  files.push_back({kSummaryFile, summary});
  files.push_back({kScenarioFile, scenario});
  files.insert(files.end(), logs.begin(), logs.end());
  out.commit(files, superseded);
  std::vector<std::string> names;
  for (const OutputFileView& f : files) names.push_back(f.name);
  return names;
}

}  // namespace quadforce::io
