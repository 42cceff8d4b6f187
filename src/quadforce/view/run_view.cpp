// A run as an HTML page (run_view.hpp).
#include "quadforce/view/run_view.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include "quadforce/io/run_scene.hpp"
#include "quadforce/view/viewer_bundle.hpp"

namespace quadforce::view {

using nlohmann::json;
using io::TrajectoryTable;

namespace {

/// RFC 4648 base64 of `bytes`, with padding: what the page's atob() reads.
std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  const auto byte = [&](std::size_t k) {
    return unsigned{static_cast<unsigned char>(bytes[k])};
  };
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  if (const std::size_t rest = bytes.size() - i; rest > 0) {
    const unsigned v = (byte(i) << 16) | (rest == 2 ? byte(i + 1) << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// The values as little-endian `Float`s, base64: the page decodes them into a Float64Array or
/// Float32Array.
template <typename Float>
std::string encoded(const std::vector<double>& values) {
  static_assert(std::endian::native == std::endian::little);  // the page reads little-endian
  std::string bytes(values.size() * sizeof(Float), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto v = static_cast<Float>(values[i]);
    std::memcpy(bytes.data() + i * sizeof(Float), &v, sizeof(Float));
  }
  return base64(bytes);
}

json vec3_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

/// The rows the replay shows: the first, then each one at least `period_s` after the previous
/// one kept, and the last.
std::vector<std::size_t> replay_rows(const TrajectoryTable& tr, double period_s) {
  const std::size_t c_t = TrajectoryTable::column("t");
  std::vector<std::size_t> rows{0};
  for (std::size_t r = 1; r < tr.rows; ++r) {
    // 1e-9 s: sample times are multiples of the output period up to rounding.
    if (tr.at(r, c_t) - tr.at(rows.back(), c_t) >= period_s - 1e-9 || r + 1 == tr.rows) {
      rows.push_back(r);
    }
  }
  return rows;
}

/// The rows the plots show: all of them, or every k-th (and the last) beyond kMaxPlotRows.
std::vector<std::size_t> plot_rows(const TrajectoryTable& tr) {
  const std::size_t stride = (tr.rows + kMaxPlotRows - 1) / kMaxPlotRows;
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < tr.rows; r += stride) rows.push_back(r);
  if (rows.back() + 1 != tr.rows) rows.push_back(tr.rows - 1);
  return rows;
}

/// The trajectory's columns `names` at `rows`, as the page's channels, encoded as `Float`.
template <typename Float>
json channels(const TrajectoryTable& tr, const std::vector<std::size_t>& rows,
              std::initializer_list<std::string_view> names) {
  json out = json::object();
  std::vector<double> values(rows.size());
  for (std::string_view name : names) {
    const std::size_t c = TrajectoryTable::column(name);
    for (std::size_t i = 0; i < rows.size(); ++i) values[i] = tr.at(rows[i], c);
    out[std::string(name)] = encoded<Float>(values);
  }
  return out;
}

/// The attitude quaternion q_WB of each of `rows` as channels qx, qy, qz, qw.
void add_quaternions(json& out, const TrajectoryTable& tr, const std::vector<std::size_t>& rows) {
  std::array<std::vector<double>, 4> q;
  for (auto& c : q) c.resize(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Quat q_WB = io::row_pose(tr, rows[i]).q_WB;
    q[0][i] = q_WB.x();
    q[1][i] = q_WB.y();
    q[2][i] = q_WB.z();
    q[3][i] = q_WB.w();
  }
  out["qx"] = encoded<double>(q[0]);
  out["qy"] = encoded<double>(q[1]);
  out["qz"] = encoded<double>(q[2]);
  out["qw"] = encoded<double>(q[3]);
}

/// The force of each of `surfaces` on the vehicle at each of `rows` (N, world frame) as channels
/// fK_x, fK_y, fK_z for surface K.
void add_surface_forces(json& out, const TrajectoryTable& tr, const std::vector<std::size_t>& rows,
                        const std::vector<io::SceneSurface>& surfaces) {
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    std::array<std::vector<double>, 3> f;
    for (auto& c : f) c.resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Vec3 f_W = io::surface_force_W_N(surfaces[k], tr, rows[i]);
      for (int j = 0; j < 3; ++j) f[static_cast<std::size_t>(j)][i] = f_W[j];
    }
    for (std::size_t j = 0; j < 3; ++j) {
      out[fmt::format("f{}_{}", k, "xyz"[j])] = encoded<double>(f[j]);
    }
  }
}

/// `text` for an HTML element's content or an attribute's value.
std::string html_escaped(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// JSON (ASCII) that can sit inside a <script> element: '<', '>' and '&' appear only in strings,
/// where \u escapes mean the same characters.
std::string script_safe_json(const json& value) {
  const std::string text = value.dump(-1, ' ', /*ensure_ascii=*/true);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

RunView run_to_view(const Scenario& s, const TrajectoryTable& tr, const ViewOptions& options,
                    std::string_view generator) {
  tr.check(s);
  if (!(options.replay_rate_hz > 0.0) || !std::isfinite(options.replay_rate_hz)) {
    throw std::invalid_argument(fmt::format(
        "the replay rate must be a positive number of Hz, found {}", options.replay_rate_hz));
  }
  const std::size_t c_t = TrajectoryTable::column("t");
  const double duration_s = tr.at(tr.rows - 1, c_t);
  const std::vector<std::size_t> replay = replay_rows(tr, 1.0 / options.replay_rate_hz);
  const std::vector<std::size_t> plots = plot_rows(tr);

  json vehicle{{"arm_length_m", s.plant.vehicle.arm_length_m},
               {"rotor_positions_B_m", json::array()},
               {"tool_offset_B_m", vec3_json(s.plant.vehicle.tool_offset_B_m)}};
  for (const Vec3& p : io::rotor_positions_B_m(s.plant.vehicle)) {
    vehicle["rotor_positions_B_m"].push_back(vec3_json(p));
  }
  const std::vector<io::SceneSurface> scene = io::scene_surfaces(s, tr);
  json surfaces = json::array();
  for (const io::SceneSurface& surface : scene) {
    const io::SurfaceDrawing& d = surface.drawing;
    const Quat& q = d.orientation_W;
    surfaces.push_back({{"name", surface.name},
                        {"normal_W", vec3_json(surface.params.normal_W)},
                        {"point_W_m", vec3_json(surface.params.point_W_m)},
                        {"stiffness_N_per_m", surface.params.stiffness_N_per_m},
                        {"at_tool", surface.at_tool},
                        {"drawing",
                         {{"centre_W_m", vec3_json(d.centre_W_m)},
                          {"quaternion_W_xyzw", json::array({q.x(), q.y(), q.z(), q.w()})},
                          {"size_m", vec3_json(d.size_m)}}}});
  }
  json replay_channels = channels<double>(
      tr, replay, {"t", "x", "y", "z", "roll", "pitch", "yaw", "z_ref", "f_contact", "f_desired",
                   "F_F", "F_B", "F_R", "F_L"});
  add_quaternions(replay_channels, tr, replay);
  add_surface_forces(replay_channels, tr, replay, scene);

  const json run{
      {"format", "quadforce-view/2"},
      {"generator", generator},
      {"scenario", s.name},
      {"about", fmt::format("{:g} s, {} samples; replay at {:g} Hz", duration_s, tr.rows,
                            options.replay_rate_hz)},
      {"duration_s", duration_s},
      {"vehicle", vehicle},
      {"surfaces", surfaces},
      {"thrust_arrow_m_per_N", io::kThrustArrow_m_per_N},
      {"force_arrow_m_per_N", io::kForceArrow_m_per_N},
      {"replay",
       {{"rows", replay.size()},
        {"rate_hz", options.replay_rate_hz},
        {"encoding", "float64-le-base64"},
        {"channels", replay_channels}}},
      {"plots",
       {{"rows", plots.size()},
        {"encoding", "float32-le-base64"},
        {"channels", channels<float>(tr, plots, {"t", "z", "z_ref", "f_contact", "f_desired"})}}}};

  RunView out;
  out.replay_rows = replay.size();
  out.plot_rows = plots.size();
  out.html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"{}\">\n<title>quadforce view: {}</title>\n"
      "<style>\n{}</style>\n</head>\n<body>\n"
      "<script id=\"quadforce-run\" type=\"application/json\">{}</script>\n"
      "<script>\n{}</script>\n</body>\n</html>\n",
      html_escaped(generator), html_escaped(s.name), viewer_style(), script_safe_json(run),
      viewer_script());
  return out;
}

std::uint64_t view_memory_bytes(std::uint64_t samples, double duration_s,
                                const ViewOptions& options) {
  const double all = static_cast<double>(samples);
  const double plots = std::min(all, static_cast<double>(kMaxPlotRows) + 1.0);
  const double replay = std::min(all, duration_s * options.replay_rate_hz + 2.0);
  return static_cast<std::uint64_t>(330.0 * plots + 2300.0 * replay) + (std::uint64_t{3} << 20);
}

RunView run_dir_to_view(const std::string& run_dir, const ViewOptions& options,
                        std::string_view generator) {
  const io::RunFiles run = io::read_run_dir(run_dir);
  return run_to_view(run.scenario, run.trajectory, options, generator);
}

}  // namespace quadforce::view
