// A run as an MCAP log (run_mcap.hpp): the trajectory read back and written as Foxglove messages.
#include "quadforce/io/run_mcap.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>

#include "quadforce/io/files.hpp"
#include "quadforce/io/mcap_writer.hpp"
#include "quadforce/io/scenario_yaml.hpp"
#include "quadforce/io/trajectory_columns.hpp"
#include "quadforce/io/trajectory_csv.hpp"
#include "quadforce/io/trajectory_npy.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce::io {

using nlohmann::json;

std::size_t TrajectoryTable::column(std::string_view name) {
  for (std::size_t i = 0; i < kTrajectoryColumnCount; ++i) {
    if (kTrajectoryColumns[i].name == name) return i;
  }
  throw std::invalid_argument(fmt::format("no trajectory column named {}", name));
}

double TrajectoryTable::at(std::size_t row, std::size_t col) const {
  return values[row * kTrajectoryColumnCount + col];
}

TrajectoryTable read_trajectory_npy(const std::string& path) {
  const std::string bytes = read_text_file(path, kMaxTrajectoryFileBytes, "trajectory file");
  const std::size_t header_bytes = trajectory_npy_header(0).size();  // the same for every shape
  const auto fail = [&](const std::string& why) -> FileReadError {
    return FileReadError(fmt::format("{}: {}", path, why));
  };
  if (bytes.size() < header_bytes) {
    throw fail(fmt::format("expected a .npy header of {} bytes, the file has {}", header_bytes,
                           bytes.size()));
  }
  const std::size_t data_bytes = bytes.size() - header_bytes;
  if (data_bytes % TrajectoryNpy::kRowBytes != 0) {
    throw fail(fmt::format("expected whole rows of {} bytes after the header, found {} bytes",
                           TrajectoryNpy::kRowBytes, data_bytes));
  }
  TrajectoryTable t;
  t.rows = data_bytes / TrajectoryNpy::kRowBytes;
  if (std::string_view(bytes).substr(0, header_bytes) != trajectory_npy_header(t.rows)) {
    throw fail(fmt::format("expected the header quadforce writes for {} rows of the {} columns "
                           "of docs/outputs.md ('<f8' each, in order)",
                           t.rows, kTrajectoryColumnCount));
  }
  t.values.resize(t.rows * kTrajectoryColumnCount);
  // Little-endian float64 on disk; this program only builds for little-endian hosts (the
  // writer, trajectory_npy.cpp, stores the doubles' bytes the same way).
  static_assert(std::endian::native == std::endian::little);
  if (data_bytes != 0) std::memcpy(t.values.data(), bytes.data() + header_bytes, data_bytes);
  return t;
}

TrajectoryTable read_trajectory_csv(const std::string& path) {
  const std::string text = read_text_file(path, kMaxTrajectoryFileBytes, "trajectory file");
  std::string_view rest(text);
  std::size_t line_no = 0;
  const auto next_line = [&]() -> std::string_view {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    ++line_no;
    return line;
  };
  if (next_line() != trajectory_csv_header()) {
    throw FileReadError(fmt::format("{}:1: expected the header row {}", path,
                                    trajectory_csv_header()));
  }
  TrajectoryTable t;
  while (!rest.empty()) {
    const std::string_view line = next_line();
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (std::size_t c = 0; c < kTrajectoryColumnCount; ++c) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(p, end, v);
      const bool last = c + 1 == kTrajectoryColumnCount;
      if (ec != std::errc() || (last ? ptr != end : (ptr == end || *ptr != ','))) {
        throw FileReadError(fmt::format("{}:{}: expected {} comma-separated numbers (column {}, "
                                        "{}, is not one)",
                                        path, line_no, kTrajectoryColumnCount, c + 1,
                                        kTrajectoryColumns[c].name));
      }
      t.values.push_back(v);
      p = last ? ptr : ptr + 1;
    }
    ++t.rows;
  }
  return t;
}

namespace {

json time_json(std::uint64_t ns) {
  return {{"sec", ns / 1'000'000'000u}, {"nsec", ns % 1'000'000'000u}};
}
json vec3_json(const Vec3& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json quat_json(const Quat& q) {
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}
json pose_json(const Vec3& p, const Quat& q) {
  return {{"position", vec3_json(p)}, {"orientation", quat_json(q)}};
}
json color_json(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

/// An arrow from `from` along unit `dir` of total length `length_m` (Foxglove's arrow points
/// along +x of its pose).
json arrow_json(const Vec3& from, const Vec3& dir, double length_m, const json& color) {
  const Quat q(Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), dir));
  return {{"pose", pose_json(from, q)},
          {"shaft_length", 0.75 * length_m},
          {"shaft_diameter", 0.02},
          {"head_length", 0.25 * length_m},
          {"head_diameter", 0.05},
          {"color", color}};
}

json entity_json(std::uint64_t ns, std::string_view frame, std::string_view id) {
  return {{"timestamp", time_json(ns)},
          {"frame_id", frame},
          {"id", id},
          {"lifetime", time_json(0)},  // 0: until replaced by the next update of this id
          {"frame_locked", true},
          {"metadata", json::array()},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}

// The schemas, in jsonschema encoding, with Foxglove's names and fields (the parts written here).
constexpr std::string_view kTimeSchema =
    R"j({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0}}})j";
constexpr std::string_view kVec3Schema =
    R"j({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})j";
constexpr std::string_view kQuatSchema =
    R"j({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}})j";

std::string frame_transform_schema() {
  return fmt::format(
      R"j({{"title":"foxglove.FrameTransform","description":"A transform between two frames","type":"object","properties":{{"timestamp":{0},"parent_frame_id":{{"type":"string"}},"child_frame_id":{{"type":"string"}},"translation":{1},"rotation":{2}}}}})j",
      kTimeSchema, kVec3Schema, kQuatSchema);
}

std::string scene_update_schema() {
  const std::string color =
      R"j({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})j";
  const std::string pose = fmt::format(
      R"j({{"type":"object","properties":{{"position":{0},"orientation":{1}}}}})j", kVec3Schema,
      kQuatSchema);
  const std::string arrow = fmt::format(
      R"j({{"type":"object","properties":{{"pose":{0},"shaft_length":{{"type":"number"}},"shaft_diameter":{{"type":"number"}},"head_length":{{"type":"number"}},"head_diameter":{{"type":"number"}},"color":{1}}}}})j",
      pose, color);
  const std::string cube = fmt::format(
      R"j({{"type":"object","properties":{{"pose":{0},"size":{1},"color":{2}}}}})j", pose,
      kVec3Schema, color);
  const std::string cylinder = fmt::format(
      R"j({{"type":"object","properties":{{"pose":{0},"size":{1},"bottom_scale":{{"type":"number"}},"top_scale":{{"type":"number"}},"color":{2}}}}})j",
      pose, kVec3Schema, color);
  const std::string entity = fmt::format(
      R"j({{"type":"object","properties":{{"timestamp":{0},"frame_id":{{"type":"string"}},"id":{{"type":"string"}},"lifetime":{0},"frame_locked":{{"type":"boolean"}},"metadata":{{"type":"array"}},"arrows":{{"type":"array","items":{1}}},"cubes":{{"type":"array","items":{2}}},"spheres":{{"type":"array"}},"cylinders":{{"type":"array","items":{3}}},"lines":{{"type":"array"}},"triangles":{{"type":"array"}},"texts":{{"type":"array"}},"models":{{"type":"array"}}}}}})j",
      kTimeSchema, arrow, cube, cylinder);
  return fmt::format(
      R"j({{"title":"foxglove.SceneUpdate","description":"An update to the entities of a 3D scene","type":"object","properties":{{"deletions":{{"type":"array"}},"entities":{{"type":"array","items":{0}}}}}}})j",
      entity);
}

/// The /signals columns: (message field, trajectory column).
constexpr std::array<std::string_view, 11> kSignalColumns{
    "t", "z", "z_ref", "f_contact", "f_desired", "yaw", "yaw_ref", "F_F", "F_B", "F_R", "F_L"};

std::string signals_schema() {
  std::string props;
  for (std::string_view c : kSignalColumns) {
    if (!props.empty()) props += ',';
    props += fmt::format(R"j("{}":{{"type":"number"}})j", c);
  }
  return fmt::format(
      R"j({{"title":"quadforce.Signals","description":"Scalar signals of a quadforce run (SI units: s, m, N, rad; see docs/outputs.md)","type":"object","properties":{{{}}}}})j",
      props);
}

}  // namespace

RunMcap run_to_mcap(const Scenario& s, const TrajectoryTable& tr, std::string_view library) {
  if (tr.rows == 0) throw std::invalid_argument("the trajectory has no samples");
  const auto col = [](std::string_view n) { return TrajectoryTable::column(n); };
  const std::size_t c_t = col("t"), c_x = col("x"), c_y = col("y"), c_z = col("z");
  const std::size_t c_roll = col("roll"), c_pitch = col("pitch"), c_yaw = col("yaw");
  const std::size_t c_fc = col("f_contact");
  const std::array<std::size_t, 4> c_rotor{col("F_F"), col("F_B"), col("F_R"), col("F_L")};
  std::array<std::size_t, kSignalColumns.size()> c_signal{};
  for (std::size_t i = 0; i < kSignalColumns.size(); ++i) c_signal[i] = col(kSignalColumns[i]);

  McapWriter w("", library);
  const std::uint16_t tf_schema = w.add_schema("foxglove.FrameTransform", "jsonschema",
                                               frame_transform_schema());
  const std::uint16_t scene_schema =
      w.add_schema("foxglove.SceneUpdate", "jsonschema", scene_update_schema());
  const std::uint16_t signals_schema_id =
      w.add_schema("quadforce.Signals", "jsonschema", signals_schema());
  const std::map<std::string, std::string> meta{{"scenario", s.name}};
  const std::uint16_t tf_ch = w.add_channel(tf_schema, "/tf", "json", meta);
  const std::uint16_t vehicle_ch = w.add_channel(scene_schema, "/vehicle", "json", meta);
  const std::uint16_t scene_ch = w.add_channel(scene_schema, "/scene", "json", meta);
  const std::uint16_t signals_ch = w.add_channel(signals_schema_id, "/signals", "json", meta);

  // Rotor positions in the body frame (vehicle.hpp): Front +x, Back -x, Right -y, Left +y.
  const double l = s.plant.vehicle.arm_length_m;
  const std::array<Vec3, 4> rotor_B{Vec3(l, 0, 0), Vec3(-l, 0, 0), Vec3(0, -l, 0),
                                    Vec3(0, l, 0)};
  const SurfaceParams& surface = s.plant.surface;
  const bool has_surface = surface.stiffness_N_per_m > 0.0;
  const Vec3 n_W = surface.normal_W;
  // The surface drawn as a thin cube, 4 m square around the foot of the start position on the
  // plane, 2 cm thick on its solid side (-normal).
  const Vec3 p0(tr.at(0, c_x), tr.at(0, c_y), tr.at(0, c_z));
  const Vec3 foot = p0 - n_W * n_W.dot(p0 - surface.point_W_m);
  constexpr double kSurfaceThickness_m = 0.02;
  const Quat surface_q(Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n_W));
  const Vec3 surface_centre = foot - n_W * (kSurfaceThickness_m / 2);

  RunMcap out;
  double last_scene_t = -1.0;
  double previous_t = -1.0;
  for (std::size_t r = 0; r < tr.rows; ++r) {
    const double t = tr.at(r, c_t);
    if (!(t >= 0.0) || !(t > previous_t)) {
      throw std::invalid_argument(fmt::format(
          "trajectory row {}: expected t >= 0 s and increasing, found {} after {}", r + 1, t,
          previous_t));
    }
    previous_t = t;
    const auto ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
    const Vec3 p_W(tr.at(r, c_x), tr.at(r, c_y), tr.at(r, c_z));
    const Quat q_WB = quaternion_from_euler({tr.at(r, c_roll), tr.at(r, c_pitch), tr.at(r, c_yaw)});

    const json tf{{"timestamp", time_json(ns)},
                  {"parent_frame_id", "world"},
                  {"child_frame_id", "base_link"},
                  {"translation", vec3_json(p_W)},
                  {"rotation", quat_json(q_WB)}};
    w.add_message(tf_ch, ns, tf.dump());
    ++out.tf_messages;

    json signals = json::object();
    for (std::size_t i = 0; i < kSignalColumns.size(); ++i) {
      signals[std::string(kSignalColumns[i])] = tr.at(r, c_signal[i]);
    }
    w.add_message(signals_ch, ns, signals.dump());
    ++out.signal_messages;

    if (last_scene_t >= 0.0 && t - last_scene_t < kSceneInterval_s - 1e-12 && r + 1 != tr.rows) {
      continue;
    }
    last_scene_t = t;

    json vehicle = entity_json(ns, "base_link", "vehicle");
    const json body_color = color_json(0.2, 0.2, 0.25, 1.0);
    vehicle["cubes"].push_back({{"pose", pose_json(Vec3::Zero(), Quat::Identity())},
                                {"size", vec3_json(Vec3(2 * l, 0.02, 0.02))},
                                {"color", body_color}});
    vehicle["cubes"].push_back({{"pose", pose_json(Vec3::Zero(), Quat::Identity())},
                                {"size", vec3_json(Vec3(0.02, 2 * l, 0.02))},
                                {"color", body_color}});
    for (std::size_t i = 0; i < 4; ++i) {
      // Front rotor red, the others grey: the heading is visible.
      const json disc_color = i == 0 ? color_json(0.9, 0.2, 0.2, 0.6) : color_json(0.6, 0.6, 0.6, 0.6);
      vehicle["cylinders"].push_back({{"pose", pose_json(rotor_B[i], Quat::Identity())},
                                      {"size", vec3_json(Vec3(0.8 * l, 0.8 * l, 0.01))},
                                      {"bottom_scale", 1.0},
                                      {"top_scale", 1.0},
                                      {"color", disc_color}});
      const double thrust_N = tr.at(r, c_rotor[i]);
      if (thrust_N > 0.0) {
        vehicle["arrows"].push_back(arrow_json(rotor_B[i], Vec3::UnitZ(),
                                               kThrustArrow_m_per_N * thrust_N,
                                               color_json(0.1, 0.5, 1.0, 1.0)));
      }
    }
    w.add_message(vehicle_ch, ns,
                  json{{"deletions", json::array()}, {"entities", json::array({vehicle})}}.dump());
    ++out.vehicle_messages;

    json entities = json::array();
    if (has_surface) {
      json e = entity_json(ns, "world", "surface");
      e["cubes"].push_back({{"pose", pose_json(surface_centre, surface_q)},
                            {"size", vec3_json(Vec3(4.0, 4.0, kSurfaceThickness_m))},
                            {"color", color_json(0.7, 0.7, 0.6, 0.5)}});
      entities.push_back(e);
    }
    json force = entity_json(ns, "world", "contact_force");
    const double f_N = tr.at(r, c_fc);
    if (f_N > 0.0) {
      // The force on the vehicle, along the surface normal, drawn ending at the tool point.
      const Vec3 tool_W = p_W + rotation_of(q_WB) * s.plant.vehicle.tool_offset_B_m;
      const double length_m = kForceArrow_m_per_N * f_N;
      force["arrows"].push_back(
          arrow_json(tool_W - n_W * length_m, n_W, length_m, color_json(1.0, 0.4, 0.0, 1.0)));
    }
    entities.push_back(force);
    w.add_message(scene_ch, ns, json{{"deletions", json::array()}, {"entities", entities}}.dump());
    ++out.scene_messages;
  }
  out.bytes = w.finish();
  return out;
}

RunMcap run_dir_to_mcap(const std::string& run_dir, std::string_view library) {
  const std::filesystem::path dir(run_dir);
  const Scenario scenario = load_scenario(read_scenario_file((dir / "scenario.yaml").string()));
  const std::filesystem::path npy = dir / "trajectory.npy";
  const std::filesystem::path csv = dir / "trajectory.csv";
  TrajectoryTable tr;
  if (std::filesystem::exists(npy)) {
    tr = read_trajectory_npy(npy.string());
  } else if (std::filesystem::exists(csv)) {
    tr = read_trajectory_csv(csv.string());
  } else {
    throw FileReadError(fmt::format("{}: expected trajectory.npy or trajectory.csv in the run "
                                    "directory (a run with --trajectory none has neither)",
                                    run_dir));
  }
  const std::string what = (std::filesystem::exists(npy) ? npy : csv).string();
  try {
    return run_to_mcap(scenario, tr, library);
  } catch (const std::invalid_argument& e) {
    throw FileReadError(fmt::format("{}: {}", what, e.what()));
  }
}

}  // namespace quadforce::io
