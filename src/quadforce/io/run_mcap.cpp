// A run as an MCAP log (run_mcap.hpp): the trajectory read back and written as Foxglove messages.
#include "quadforce/io/run_mcap.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

#include "quadforce/io/mcap_writer.hpp"
#include "quadforce/io/run_scene.hpp"
#include "quadforce/model/math.hpp"

namespace quadforce::io {

using nlohmann::json;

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
  tr.check(s);
  // Log times are nanoseconds from the start in a uint64: at most 584 years of run.
  if (const double end_s = tr.at(tr.rows - 1, TrajectoryTable::column("t")); !(end_s < 1.8e10)) {
    throw std::invalid_argument(fmt::format(
        "the run ends at t = {} s, beyond the MCAP log's times (nanoseconds in 64 bits: "
        "1.8e10 s at most)",
        end_s));
  }
  const auto col = [](std::string_view n) { return TrajectoryTable::column(n); };
  const std::size_t c_t = col("t");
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

  const std::array<Vec3, 4> rotor_B = rotor_positions_B_m(s.plant.vehicle);
  const double l = s.plant.vehicle.arm_length_m;
  const std::vector<SceneSurface> surfaces = scene_surfaces(s, tr);

  RunMcap out;
  double last_scene_t = -1.0;
  for (std::size_t r = 0; r < tr.rows; ++r) {
    const double t = tr.at(r, c_t);
    const auto ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
    const auto [p_W, q_WB] = row_pose(tr, r);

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
    const Vec3 tool_W = p_W + rotation_of(q_WB) * s.plant.vehicle.tool_offset_B_m;
    for (const SceneSurface& surface : surfaces) {
      json e = entity_json(ns, "world", surface.name);
      e["cubes"].push_back(
          {{"pose", pose_json(surface.drawing.centre_W_m, surface.drawing.orientation_W)},
           {"size", vec3_json(surface.drawing.size_m)},
           {"color", color_json(0.7, 0.7, 0.6, 0.5)}});
      entities.push_back(e);
      // Each surface's force on the vehicle, friction included, drawn ending where it acts.
      const bool regulated = surface.name == "surface";
      json force = entity_json(ns, "world",
                               regulated ? std::string("contact_force")
                                         : "contact_force_" + surface.name);
      const Vec3 f_W = surface_force_W_N(surface, tr, r);
      if (const double f_N = f_W.norm(); f_N > 0.0) {
        const double length_m = kForceArrow_m_per_N * f_N;
        const Vec3 dir = f_W / f_N;
        const Vec3 at_W = surface.at_tool ? tool_W : p_W;
        force["arrows"].push_back(arrow_json(at_W - dir * length_m, dir, length_m,
                                             regulated ? color_json(1.0, 0.4, 0.0, 1.0)
                                                       : color_json(0.6, 0.3, 0.8, 1.0)));
      }
      entities.push_back(force);
    }
    w.add_message(scene_ch, ns, json{{"deletions", json::array()}, {"entities", entities}}.dump());
    ++out.scene_messages;
  }
  out.bytes = w.finish();
  return out;
}

std::uint64_t mcap_memory_bytes(std::uint64_t samples, double duration_s) {
  const double scenes = std::min(static_cast<double>(samples), duration_s / kSceneInterval_s + 2.0);
  return static_cast<std::uint64_t>(1800.0 * static_cast<double>(samples) + 5700.0 * scenes) +
         (std::uint64_t{1} << 20);
}

RunMcap run_dir_to_mcap(const std::string& run_dir, std::string_view library) {
  const RunFiles run = read_run_dir(run_dir);
  return run_to_mcap(run.scenario, run.trajectory, library);
}

}  // namespace quadforce::io
