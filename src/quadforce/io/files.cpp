#include "quadforce/io/files.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace quadforce::io {

namespace fs = std::filesystem;

std::optional<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return text.str();
}

void write_output_files(const std::string& dir,
                        const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<OutputFileView> views;
  views.reserve(files.size());
  for (const auto& [name, content] : files) views.push_back(OutputFileView{name, content});
  write_output_file_views(dir, views);
}

void write_output_file_views(const std::string& dir, const std::vector<OutputFileView>& files,
                             const std::vector<std::string>& stale) {
  std::error_code ec;
  const fs::path target(dir);
  const bool existed = fs::exists(target, ec);
  if (existed && !fs::is_directory(target, ec)) {
    throw OutputError(fmt::format("{}: exists and is not a directory", dir));
  }
  // Everything is written into a staging directory beside the target first.
  const fs::path staging = target.string() + ".partial";
  fs::remove_all(staging, ec);
  if (!fs::create_directories(staging, ec)) {
    throw OutputError(fmt::format("{}: cannot create the output directory: {}", dir,
                                  ec ? ec.message() : std::string("it already exists")));
  }
  const auto fail = [&](const std::string& why) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw OutputError(fmt::format("{}: {}", dir, why));
  };
  for (const auto& [name, content] : files) {
    std::ofstream out(staging / name, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) fail("cannot write " + name);
  }
  if (!existed) {
    // One rename: the directory appears complete or not at all.
    fs::rename(staging, target, ec);
    if (ec) fail("cannot move the output into place: " + ec.message());
    return;
  }
  // Into an existing directory: one rename per file, all within one file system.
  for (const auto& entry : files) {
    fs::rename(staging / entry.name, target / entry.name, ec);
    if (ec) fail("cannot move " + entry.name + " into place: " + ec.message());
  }
  fs::remove(staging, ec);
  for (const std::string& name : stale) {
    fs::remove(target / name, ec);  // false without error if it does not exist
    if (ec) throw OutputError(fmt::format("{}: cannot remove {} of an earlier run: {}", dir, name,
                                          ec.message()));
  }
}

}  // namespace quadforce::io
