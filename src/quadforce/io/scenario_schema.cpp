#include "quadforce/io/scenario_schema.hpp"

#include "quadforce/kinds/controller_registry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

namespace quadforce::io {

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return fmt::format("a number in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
  }
  if (has_lo) return fmt::format("a number {} {}", lo_open ? ">" : ">=", lo);
  if (has_hi) return fmt::format("a number {} {}", hi_open ? "<" : "<=", hi);
  return "a finite number";
}

std::string Range::interval() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
  }
  if (has_lo) return fmt::format("{} {}", lo_open ? ">" : "≥", lo);
  if (has_hi) return fmt::format("{} {}", hi_open ? "<" : "≤", hi);
  return "any";
}

std::string SchemaField::unit_in(std::string_view unit_of_section) const {
  std::string u = unit;
  if (const auto at = u.find("{}"); at != std::string::npos) u.replace(at, 2, unit_of_section);
  return u;
}

const SchemaField* SchemaTable::find(std::string_view key) const {
  for (const SchemaField& f : fields) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const Range kAny{};
const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};

template <typename Enum>
using NameTable = std::vector<std::pair<const char*, Enum>>;

/// Builds the table of struct S: each entry names the key and how to reach it in an S. The
/// returned field may be refined (.required, .default_from, ...) before the next entry.
template <class S>
class Table {
 public:
  explicit Table(std::string name) { table_.name = std::move(name); }

  /// A number held as a double member.
  template <class Get>
  SchemaField& number(std::string key, Get get, std::string unit, Range range, std::string doc) {
    return number(
        std::move(key), [get](const S& s) { return get(const_cast<S&>(s)); },
        [get](S& s, double x) { get(s) = x; }, std::move(unit), range, std::move(doc));
  }
  /// A number held otherwise (derived from members: get computes it, set writes them).
  template <class Get, class Set>
  SchemaField& number(std::string key, Get get, Set set, std::string unit, Range range,
                      std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kNumber, std::move(unit), std::move(doc));
    f.range = range;
    f.get_number = [get](const void* o) { return get(*static_cast<const S*>(o)); };
    f.set_number = [set](void* o, double x) { set(*static_cast<S*>(o), x); };
    return f;
  }
  template <class Get>
  SchemaField& limit(std::string key, Get get, double none, std::string unit, Range range,
                     std::string doc) {
    SchemaField& f = number(std::move(key), get, std::move(unit), range, std::move(doc));
    f.kind = FieldKind::kLimit;
    f.none = none;
    return f;
  }
  /// A vec3 held as a Vec3 member.
  template <class Get>
  SchemaField& vec3(std::string key, Get get, std::string unit, std::string components,
                    Range range, std::string doc) {
    return vec3(
        std::move(key), [get](const S& s) { return Vec3(get(const_cast<S&>(s))); },
        [get](S& s, const Vec3& v) { get(s) = v; }, std::move(unit), std::move(components),
        range, std::move(doc));
  }
  /// A vec3 held otherwise (three named members).
  template <class Get, class Set>
  SchemaField& vec3(std::string key, Get get, Set set, std::string unit, std::string components,
                    Range range, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kVec3, std::move(unit), std::move(doc));
    f.hint = std::move(components);
    f.range = range;
    f.get_vec3 = [get](const void* o) { return get(*static_cast<const S*>(o)); };
    f.set_vec3 = [set](void* o, const Vec3& v) { set(*static_cast<S*>(o), v); };
    return f;
  }
  template <class Get>
  SchemaField& text(std::string key, Get get, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kText, "", std::move(doc));
    f.text = [get](void* o) -> std::string& { return get(*static_cast<S*>(o)); };
    return f;
  }
  template <class Enum, class Get>
  SchemaField& choice(std::string key, Get get, const NameTable<Enum>& names, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kChoice, "", std::move(doc));
    f.choices = [names] {
      std::vector<std::string> out;
      for (const auto& [name, value] : names) out.emplace_back(name);
      return out;
    };
    f.get_choice = [get, names](const void* o) -> std::string {
      const Enum value = get(*const_cast<S*>(static_cast<const S*>(o)));
      for (const auto& [name, v] : names) {
        if (v == value) return name;
      }
      return "?";
    };
    f.set_choice = [get, names](void* o, std::string_view text) {
      for (const auto& [name, value] : names) {
        if (text == name) {
          get(*static_cast<S*>(o)) = value;
          return true;
        }
      }
      return false;
    };
    return f;
  }
  template <class Get>
  SchemaField& schedule(std::string key, Get get, std::string unit, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kSchedule, std::move(unit), std::move(doc));
    f.schedule = [get](void* o) -> Schedule& { return get(*static_cast<S*>(o)); };
    return f;
  }
  /// A mapping whose keys are those of `table`, acting on get(s) (which may be s itself).
  template <class Get>
  SchemaField& section(std::string key, Get get, const SchemaTable& table, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kSection, "", std::move(doc));
    f.table = &table;
    f.child = [get](void* o) -> void* { return &get(*static_cast<S*>(o)); };
    return f;
  }

  /// A list of at most max_items mappings of `item_table`, held in the vector get(s); items
  /// added by a read start as `prototype`.
  template <class Get, class Item>
  SchemaField& list(std::string key, Get get, const SchemaTable& item_table, std::size_t max_items,
                    Item prototype, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kList, "", std::move(doc));
    f.table = &item_table;
    f.max_items = max_items;
    f.list_size = [get](const void* o) { return get(*const_cast<S*>(static_cast<const S*>(o))).size(); };
    f.list_resize = [get, prototype](void* o, std::size_t n) {
      get(*static_cast<S*>(o)).resize(n, prototype);
    };
    f.list_item = [get](void* o, std::size_t i) -> void* { return &get(*static_cast<S*>(o))[i]; };
    return f;
  }

  /// The parameters of the registered kind that get_kind(s) names, held in get(s).
  template <class Get, class GetKind>
  SchemaField& kind_params(std::string key, Get get, GetKind get_kind, std::string doc) {
    SchemaField& f = add(std::move(key), FieldKind::kKindParams, "", std::move(doc));
    f.kind_params = [get](void* o) -> ControllerParamValues& { return get(*static_cast<S*>(o)); };
    f.kind_of_params = [get_kind](void* o) -> const std::string& {
      return get_kind(*static_cast<S*>(o));
    };
    return f;
  }

  /// The entry added last, to refine it.
  SchemaField& last() { return table_.fields.back(); }

  SchemaTable done() {
    std::vector<std::string> keys;
    for (const SchemaField& f : table_.fields) keys.push_back(f.key);
    std::sort(keys.begin(), keys.end());
    for (const std::string& k : keys) table_.key_list += (table_.key_list.empty() ? "" : ", ") + k;
    return std::move(table_);
  }

 private:
  SchemaField& add(std::string key, FieldKind kind, std::string unit, std::string doc) {
    SchemaField f;
    f.key = std::move(key);
    f.kind = kind;
    f.unit = std::move(unit);
    f.doc = std::move(doc);
    table_.fields.push_back(std::move(f));
    return table_.fields.back();
  }
  SchemaTable table_;
};

const NameTable<DerivativeSource> kDerivativeNames{{"error", DerivativeSource::kError},
                                                   {"measurement", DerivativeSource::kMeasurement}};
const NameTable<bool> kTouchesNames{{"centre", false}, {"tool", true}};
const NameTable<HorizontalMode> kHorizontalNames{{"attitude", HorizontalMode::kAttitude},
                                                 {"position", HorizontalMode::kPosition}};
const NameTable<ContactMoment> kContactMomentNames{{"ignore", ContactMoment::kIgnored},
                                                   {"compensate", ContactMoment::kCompensated}};
const NameTable<ForceControlMode> kModeNames{
    {"none", ForceControlMode::kNone},
    {"force", ForceControlMode::kForce},
    {"force_error", ForceControlMode::kForceError},
    {"impedance_reference", ForceControlMode::kImpedanceReference},
    {"hybrid", ForceControlMode::kHybrid}};
const NameTable<bool> kStiffnessEstimateNames{{"online", true}, {"fixed", false}};
const NameTable<FilterDiscretisation> kDiscretisationNames{
    {"exact_zoh", FilterDiscretisation::kExactZoh},
    {"forward_euler", FilterDiscretisation::kForwardEuler}};
const NameTable<CorrectionSign> kCorrectionSignNames{
    {"raise_on_deficit", CorrectionSign::kRaiseOnDeficit},
    {"literal_epsilon", CorrectionSign::kLiteralEpsilon}};
const NameTable<EngageMode> kEngageNames{{"on_contact", EngageMode::kOnContact},
                                         {"at_time", EngageMode::kAtTime},
                                         {"always", EngageMode::kAlways}};
const NameTable<NormalLaw> kNormalLawNames{{"linear", NormalLaw::kLinear},
                                           {"hunt_crossley", NormalLaw::kHuntCrossley}};
const NameTable<SensorModel> kSensorModelNames{{"ideal", SensorModel::kIdeal},
                                                {"sampled_force", SensorModel::kSampledForce}};

constexpr const char* kMultiple =
    "an integer multiple of physics_dt; at most 10^10 steps ([limits](#limits))";

struct Tables {
  SchemaTable pid, output, rotor, vehicle, friction, surface, environment, controller, filter, engage,
      correction_limits, assumed_ceiling, hybrid, force_control, sensors, references, initial,
      envelope, metrics, root;

  Tables() {
    {
      Table<PidGains> t("PidGains");
      t.number("kp", [](PidGains& g) -> double& { return g.kp; }, "{} per unit error",
               kNonNegative, "Proportional gain.");
      t.number("ki", [](PidGains& g) -> double& { return g.ki; }, "{} per unit error times s",
               kNonNegative, "Integral gain; the integral is a rectangle sum that includes the "
               "current error.");
      t.number("kd", [](PidGains& g) -> double& { return g.kd; }, "{} per unit error rate",
               kNonNegative, "Derivative gain.");
      t.limit("integral_limit", [](PidGains& g) -> double& { return g.integral_limit; }, kInf,
              "{}", kPositive,
              "Anti-windup bound: the integrator is clamped so that |ki ∫e| ≤ limit. No effect "
              "when ki = 0.");
      pid = t.done();
    }
    {
      Table<TimeSettings> t("TimeSettings");
      t.number("dt", [](TimeSettings& s) -> double& { return s.output_dt_s; }, "s", kPositive,
               "Sample period of trajectory.csv; it does not have to be a multiple of "
               "control_dt.")
          .default_from = "control_dt";
      t.last().relation = kMultiple;
      output = t.done();
    }
    {
      Table<RotorParams> t("RotorParams");
      t.limit("thrust_min", [](RotorParams& r) -> double& { return r.thrust_min_N; }, -kInf, "N",
              kAny, "Lower bound on each rotor's thrust; null allows any negative (downward) "
              "thrust.");
      t.limit("thrust_max", [](RotorParams& r) -> double& { return r.thrust_max_N; }, kInf, "N",
              kAny, "Upper bound on each rotor's thrust.")
          .relation = "> thrust_min";
      t.number("time_constant", [](RotorParams& r) -> double& { return r.time_constant_s; }, "s",
               kNonNegative, "First-order lag from commanded to produced thrust, τ dF/dt = F_cmd "
               "− F; 0 = no lag. With lag, the produced thrusts start equal to the first command.")
          .hint = "0 for no lag";
      t.last().relation = "0, or ≥ physics_dt";
      rotor = t.done();
    }
    {
      Table<VehicleParams> t("VehicleParams");
      t.number("mass", [](VehicleParams& v) -> double& { return v.mass_kg; }, "kg",
               Range{0.0, 1000.0, true, true},
               "Mass m; the controller uses the same m in eq. (4). The upper bound catches "
               "values given in grams.")
          .hint = "a heavier value suggests grams";
      t.number("arm_length", [](VehicleParams& v) -> double& { return v.arm_length_m; }, "m",
               Range{0.0, 10.0, true, false},
               "Distance l from the centre of gravity to each rotor, eq. (2).");
      t.vec3("inertia", [](VehicleParams& v) -> Vec3& { return v.inertia_kg_m2; }, "kg m^2",
             "Ixx, Iyy, Izz", kPositive,
             "Principal moments of inertia about body x, y, z.")
          .relation = "each ≤ the sum of the other two";
      t.number("yaw_moment_coefficient",
               [](VehicleParams& v) -> double& { return v.yaw_moment_coefficient_m; }, "m",
               kPositive, "C of eq. (2): the reaction torque about z_B per newton of rotor thrust.")
          .hint = "N m per N";
      t.vec3("tool_offset", [](VehicleParams& v) -> Vec3& { return v.tool_offset_B_m; }, "m",
             "body x, y, z", kAny,
             "Contact (tool) point in the body frame, from the centre of gravity; the surface "
             "acts on this point.");
      t.section("rotor", [](VehicleParams& v) -> RotorParams& { return v.rotor; }, rotor,
                "Rotor thrust limits and lag.");
      vehicle = t.done();
    }
    {
      Table<FrictionParams> t("FrictionParams");
      t.number("static", [](FrictionParams& f) -> double& { return f.mu_static; }, "1",
               kNonNegative,
               "μ_s: the tool sticks while the tangential force asked for is at most μ_s f; "
               "0 turns friction off.");
      t.number("kinetic", [](FrictionParams& f) -> double& { return f.mu_kinetic; }, "1",
               kNonNegative, "μ_k: a sliding tool is held back by μ_k f against its motion.")
          .relation = "≤ static";
      t.number("stiffness", [](FrictionParams& f) -> double& { return f.stiffness_N_per_m; },
               "N/m", kPositive,
               "k_t: the tangential spring to the anchor; a held tool yields F / k_t before it "
               "breaks away.");
      t.number("damping", [](FrictionParams& f) -> double& { return f.damping_N_s_per_m; },
               "N s/m", kNonNegative,
               "c_t: the tangential damper; 200 damps the default k_t critically for 1 kg.");
      friction = t.done();
    }
    {
      // The core holds a point and a unit normal; the file gives the normal and the plane's
      // signed distance from the origin (a scalar, so that sweeps can vary it):
      // point = -distance * normal, distance = -normal . point. Setting the normal keeps the
      // distance; `normal` is read before `distance`.
      Table<SurfaceParams> t("SurfaceParams");
      const auto place = [](SurfaceParams& p, double distance_m, const Vec3& normal_W) {
        p.normal_W = normal_W;
        p.point_W_m = Vec3::Zero() - distance_m * normal_W;  // 0 - x: zeros are +0
      };
      t.vec3(
           "normal", [](const SurfaceParams& p) { return p.normal_W; },
           [place](SurfaceParams& p, const Vec3& n) { place(p, p.distance_m(), n); }, "1",
           "x, y, z in the world frame", kAny,
           "Unit normal of the plane, out of the surface into the free side where the vehicle "
           "flies; the contact force on the vehicle is along it. [0, 0, -1]: a ceiling; "
           "[-1, 0, 0]: a wall ahead along +x.")
          .unit_vector = true;
      t.number(
          "distance", [](const SurfaceParams& p) { return p.distance_m(); },
          [place](SurfaceParams& p, double d) { place(p, d, p.normal_W); }, "m", kAny,
          "Signed distance from the world origin to the plane along −normal: the plane's point "
          "nearest the origin is −distance · normal. For the ceiling, z_e: the height of its "
          "lower surface.");
      t.number("stiffness", [](SurfaceParams& c) -> double& { return c.stiffness_N_per_m; },
               "N/m", kNonNegative,
               "k_e of eq. (11); 0 removes the surface (no contact force at all, damping "
               "included).");
      t.number("damping", [](SurfaceParams& c) -> double& { return c.damping_N_s_per_m; },
               "N s/m", kNonNegative,
               "c_e, on the penetration rate (normal_law linear); the total force is still "
               "clipped at 0.");
      t.choice("normal_law", [](SurfaceParams& c) -> NormalLaw& { return c.normal_law; },
               kNormalLawNames,
               "How the normal force grows with the depth d and its rate ḋ. linear: f = k_e d + "
               "c_e ḋ. hunt_crossley: f = k_e dⁿ (1 + 3/2 α ḋ) (Hunt and Crossley 1975), with "
               "k_e in N/mⁿ; the force starts and ends at zero. Either is clipped at 0.");
      t.number("hunt_crossley_exponent",
               [](SurfaceParams& c) -> double& { return c.hunt_crossley_exponent; }, "1",
               kPositive, "n of normal_law hunt_crossley: 1.5 for Hertz's sphere on a plane.");
      t.number("hunt_crossley_damping",
               [](SurfaceParams& c) -> double& { return c.hunt_crossley_damping_s_per_m; }, "s/m",
               kNonNegative,
               "α of normal_law hunt_crossley; at low impact speeds v the coefficient of "
               "restitution is about 1 − α v.");
      t.number("yaw_friction_coefficient",
               [](SurfaceParams& c) -> double& { return c.yaw_friction_coefficient_m; }, "m",
               kNonNegative,
               "μ: the friction torque about the surface normal (yaw for a ceiling) is "
               "−μ f tanh(ω_n/ω_s), ω_n the angular rate about the normal; 0 turns it off.")
          .hint = "N m of friction torque per N of normal force";
      t.number("yaw_friction_rate_scale",
               [](SurfaceParams& c) -> double& { return c.yaw_friction_rate_scale_rad_s; },
               "rad/s", kPositive,
               "ω_s: the rate about the surface normal (yaw for a ceiling) over which the "
               "friction torque passes smoothly through zero.");
      t.choice("touches", [](SurfaceParams& p) -> bool& { return p.touches_tool; },
               kTouchesNames,
               "Of an item of environment.planes: the point of the vehicle it pushes. centre: the "
               "centre of gravity (a ground under a vehicle without landing gear: no tipping). "
               "tool: the tool point. environment.surface is always touched at the tool (leave "
               "it out there).");
      SchemaField& friction_field = t.section(
          "friction", [](SurfaceParams& p) -> FrictionParams& { return p.friction; }, friction,
          "Coulomb friction at the tool point with stiction (docs/equations.md#friction): a "
          "tangential spring-damper to an anchor on the surface that holds up to μ_s f and "
          "slides at μ_k f. Off by default.");
      friction_field.flow = true;
      surface = t.done();
    }
    {
      Table<PlantModel> t("PlantModel");
      t.section("surface", [](PlantModel& p) -> SurfaceParams& { return p.surface; }, surface,
                "The plane surface the tool can press (the paper's ceiling by default), a "
                "unilateral spring-damper on the tool point. Its normal force is f_e: the force "
                "the controller regulates and the force sensor at the tool reads.");
      SurfaceParams ground;  // a plane's defaults: a ground at z = 0, touched at the centre
      ground.normal_W = Vec3(0.0, 0.0, 1.0);
      ground.point_W_m = Vec3::Zero();
      t.list("planes", [](PlantModel& p) -> std::vector<SurfaceParams>& { return p.planes; },
             surface, kMaxPlanes, ground,
             "Further planes the vehicle can touch (a ground, walls), each with the keys of "
             "environment.surface and, where an item leaves them out, the defaults of a ground: "
             "normal [0, 0, 1], distance 0, touched at the centre of gravity. Their forces act on "
             "the vehicle; the force sensor at the tool does not read them. None by default.");
      environment = t.done();
    }
    {
      Table<Scenario> t("Scenario::controller_kind, FlightControllerGains");
      t.text("kind", [](Scenario& s) -> std::string& { return s.controller_kind; },
             "The controller that flies the run: a kind registered in the controller registry "
             "(kinds/controller_registry.hpp); paper is the paper's controller (eq. 3-13), "
             "built from the keys below and force_control; geometric is the SE(3) tracking "
             "controller (Lee et al. 2010) of references.x, .y, .z and .yaw with force_control "
             "along the surface normal, its gains in controller.params "
             "(docs/controllers.md#geometric-controller-se3). A program that links quadforce "
             "may register more (examples/feedforward_controller).")
          .choices = [] { return controller_registry().kinds(); };
      t.choice("derivative", [](Scenario& s) -> DerivativeSource& {
                 return s.gains.derivative;
               }, kDerivativeNames,
               "Source of ė. error: ė = ẏ_d − ẏ with ẏ_d the backward difference of the "
               "reference (eq. 5-6 as written; a reference step kicks the output for one "
               "period). measurement: ė = −ẏ. ẏ is always the true rate.");
      // m null: the position loop's gains.
      const auto axis = [&](const char* key, PidGains FlightControllerGains::*m, const char* unit,
                            const char* doc) {
        SchemaField& f = t.section(
            key,
            [m](Scenario& s) -> PidGains& {
              return m != nullptr ? s.gains.*m : s.gains.position.gains;
            },
            pid, doc);
        f.flow = true;
        f.section_unit = unit;
      };
      axis("altitude", &FlightControllerGains::altitude, "m/s^2",
           "Altitude PID, eq. (5): u_z (m/s^2) per m of error; eq. (4) turns it into u_T.");
      axis("roll", &FlightControllerGains::roll, "N m", "Roll PID, eq. (6): u_phi (N m) per rad.");
      axis("pitch", &FlightControllerGains::pitch, "N m",
           "Pitch PID, eq. (6): u_theta (N m) per rad.");
      axis("yaw", &FlightControllerGains::yaw, "N m",
           "Yaw PID, eq. (6): u_psi (N m) per rad; the yaw error is wrapped to [−π, π).");
      t.choice("horizontal", [](Scenario& s) -> HorizontalMode& {
                 return s.gains.position.mode;
               }, kHorizontalNames,
               "What roll and pitch track. attitude: references.roll and references.pitch (the "
               "paper's structure). position: the position loop's angles, from the errors of "
               "references.x and references.y (docs/controllers.md#position-loop); "
               "references.roll and .pitch are then refused.");
      axis("position", nullptr, "m/s^2",
           "Position loop (controller.horizontal position): the desired horizontal "
           "acceleration (m/s^2) per m of world x or y error; the derivative acts on the "
           "measured velocity. Defaults: poles at ω_n = 2 rad/s, ζ = 0.7.");
      t.number("max_tilt", [](Scenario& s) -> double& { return s.gains.position.max_tilt_rad; },
               "rad", Range{0.0, kPi / 2.0, true, true},
               "The largest tilt the position loop asks for: |a| ≤ g tan(max_tilt); the "
               "integral stops while it clips (controller.horizontal position).");
      t.choice("contact_moment", [](Scenario& s) -> ContactMoment& {
                 return s.gains.contact_moment;
               }, kContactMomentNames,
               "The torque r_B × F of the pressing force at an offset tool "
               "(docs/controllers.md#contact-moment). ignore: the attitude PIDs meet it "
               "through their error, and friction at the tool carries the rest (the paper). "
               "compensate: the torques gain −(r_B × f R_WBᵀ n) from the measured normal force "
               "f, with vehicle.tool_offset and environment.surface.normal as the controller's "
               "model.");
      t.kind_params(
          "params", [](Scenario& s) -> ControllerParamValues& { return s.controller_params; },
          [](Scenario& s) -> const std::string& { return s.controller_kind; },
          "The parameters of the controller kind named by controller.kind, declared when it "
          "was registered (kinds/controller_registry.hpp; quadforce schema lists each kind's): "
          "each a number in its range. A key of another kind, or of none, is refused. paper "
          "has none.");
      controller = t.done();
    }
    {
      Table<AdmittanceParams> t("AdmittanceParams");
      t.number("a", [](AdmittanceParams& p) -> double& { return p.a; }, "N s^2/m", kPositive,
               "a in Q(s) = 1/(a s² + b s + k); the paper's \"m = 1\".");
      t.number("b", [](AdmittanceParams& p) -> double& { return p.b; }, "N s/m", kNonNegative,
               "b in Q(s).");
      t.number("k", [](AdmittanceParams& p) -> double& { return p.k; }, "N/m", kNonNegative,
               "k in Q(s); with k = 0 the filter contains an integrator.")
          .relation = "> 0 with mode impedance_reference";
      t.choice("discretisation",
               [](AdmittanceParams& p) -> FilterDiscretisation& { return p.discretisation; },
               kDiscretisationNames,
               "exact_zoh: the matrix exponential, exact for a held input and stable at any "
               "period. forward_euler: Φ = I + A T, which diverges for T > 2a/b; for studies of "
               "that reading only.");
      filter = t.done();
    }
    {
      Table<ForceControlParams> t("ForceControlParams (engage)");
      t.choice("mode", [](ForceControlParams& p) -> EngageMode& { return p.engage; },
               kEngageNames,
               "When the filter starts (z_c = 0 and the filter at rest before; it stays "
               "engaged). on_contact: the first control update whose measured force is strictly "
               "above threshold. at_time: the first with t ≥ time. always: from the first.");
      t.number("threshold", [](ForceControlParams& p) -> double& { return p.engage_threshold_N; },
               "N", kNonNegative, "Force threshold for on_contact.");
      t.number("time", [](ForceControlParams& p) -> double& { return p.engage_time_s; }, "s",
               kNonNegative, "Engage time for at_time.");
      engage = t.done();
    }
    {
      Table<ForceControlParams> t("ForceControlParams (correction_limits)");
      t.limit("min", [](ForceControlParams& p) -> double& { return p.correction_min_m; }, -kInf,
              "m", kAny, "Lower clamp on z_c; the filter state itself is not clamped.");
      t.limit("max", [](ForceControlParams& p) -> double& { return p.correction_max_m; }, kInf,
              "m", kAny, "Upper clamp on z_c.")
          .relation = "> min";
      correction_limits = t.done();
    }
    {
      Table<ForceControlParams> t("ForceControlParams (assumed_ceiling)");
      t.number("height",
               [](ForceControlParams& p) -> double& { return p.assumed_ceiling_height_m; }, "m",
               kAny, "ẑ_e: the ceiling height the controller believes in (eq. 8, "
               "impedance_reference; the centre of hybrid's search band).")
          .default_from = "environment.surface.distance";
      t.number("stiffness",
               [](ForceControlParams& p) -> double& { return p.assumed_stiffness_N_per_m; },
               "N/m", kNonNegative,
               "k̂_e in k_eff = k k̂_e/(k + k̂_e) (eq. 8, impedance_reference); hybrid's first "
               "estimate.")
          .default_from = "environment.surface.stiffness";
      t.last().relation = "> 0 with mode impedance_reference";
      assumed_ceiling = t.done();
    }
    {
      Table<HybridForceParams> t("HybridForceParams");
      t.number("search_range", [](HybridForceParams& p) -> double& { return p.search_range_m; },
               "m", kNonNegative,
               "The true ceiling is within ± this of assumed_ceiling.height; the climb is at "
               "contact_speed from the band's lower edge on.");
      t.number("approach_speed",
               [](HybridForceParams& p) -> double& { return p.approach_speed_m_s; }, "m/s",
               kPositive, "Largest climb (and descent) speed of the reference far from the band.");
      t.number("contact_speed", [](HybridForceParams& p) -> double& { return p.contact_speed_m_s; },
               "m/s", kPositive,
               "Largest climb speed of the reference within the band: the impact speed.")
          .relation = "<= approach_speed";
      t.number("braking_distance",
               [](HybridForceParams& p) -> double& { return p.braking_distance_m; }, "m",
               kNonNegative,
               "Below the band, the speed limit falls linearly from approach_speed to "
               "contact_speed over this distance.");
      t.number("force_ramp", [](HybridForceParams& p) -> double& { return p.force_ramp_s; }, "s",
               kNonNegative, "f_r rises linearly from 0 to f_d over this after first contact.");
      t.number("residual_time_constant",
               [](HybridForceParams& p) -> double& { return p.residual_time_constant_s; }, "s",
               kPositive,
               "τ of the residual loop z_c = (f_r − f_e)/(b s), b = τ k_s(k̂).");
      t.number("estimation_window",
               [](HybridForceParams& p) -> double& { return p.estimation_window_s; }, "s",
               kPositive, "Forgetting time of the stiffness estimator.");
      t.number("damping_ratio", [](HybridForceParams& p) -> double& { return p.damping_ratio; },
               "1", kNonNegative,
               "ζ given to the contact mode: total damping 2ζ√(m (k̂ + m k_p)).");
      t.choice("stiffness", [](HybridForceParams& p) -> bool& { return p.estimate_stiffness; },
               kStiffnessEstimateNames,
               "online: k̂ estimated from the measured force and altitude while in contact. "
               "fixed: k̂ = assumed_ceiling.stiffness throughout.");
      hybrid = t.done();
    }
    {
      Table<ForceControlParams> t("ForceControlParams");
      t.choice("mode", [](ForceControlParams& p) -> ForceControlMode& { return p.mode; },
               kModeNames,
               "none: track references.z. force: eq. (7)/(9), z_c = −Q(s) f_e. force_error: eq. "
               "(10)-(13), z_c = Q(s)(f_d − f_e). impedance_reference: eq. (8), track ẑ_e + "
               "f_d/k_eff + z_c once engaged. hybrid: guarded approach, then thrust feed-forward with "
               "an estimated stiffness (docs/controllers.md).");
      t.section("filter", [](ForceControlParams& p) -> AdmittanceParams& { return p.filter; },
                filter, "The admittance filter Q(s).");
      t.choice("correction_sign",
               [](ForceControlParams& p) -> CorrectionSign& { return p.correction_sign; },
               kCorrectionSignNames,
               "Sign of z_c in force_error mode. raise_on_deficit: z_c = Q(s)(f_d − f_e) "
               "(docs/equations.md). literal_epsilon: eq. (12) verbatim, the reference falls "
               "while the force is too small.");
      const auto self = [](ForceControlParams& p) -> ForceControlParams& { return p; };
      t.section("engage", self, engage, "When the filter starts acting.");
      t.section("correction_limits", self, correction_limits, "Bounds on z_c.");
      t.section("assumed_ceiling", self, assumed_ceiling,
                "The environment the controller believes in (eq. 8; hybrid's expected ceiling "
                "and its estimator's prior).");
      t.section("hybrid", [](ForceControlParams& p) -> HybridForceParams& { return p.hybrid; },
                hybrid, "The hybrid mode's approach, ramp, estimator and residual loop "
                "(docs/controllers.md).");
      force_control = t.done();
    }
    {
      Table<References> t("References");
      t.schedule("z", [](References& r) -> Schedule& { return r.z_m; }, "m",
                 "Altitude reference z_d (world z of the centre of gravity).")
          .required = true;
      t.schedule("roll", [](References& r) -> Schedule& { return r.roll_rad; }, "rad",
                 "Roll reference φ_d.");
      t.schedule("pitch", [](References& r) -> Schedule& { return r.pitch_rad; }, "rad",
                 "Pitch reference θ_d.");
      t.schedule("yaw", [](References& r) -> Schedule& { return r.yaw_rad; }, "rad",
                 "Yaw reference ψ_d; it may run past ±π (the yaw error is wrapped).");
      t.schedule("force", [](References& r) -> Schedule& { return r.force_N; }, "N",
                 "Desired contact force f_d, compressive positive.");
      t.schedule("x", [](References& r) -> Schedule& { return r.x_m; }, "m",
                 "World x of the centre of gravity, tracked by the position loop; only with "
                 "controller.horizontal position.");
      t.schedule("y", [](References& r) -> Schedule& { return r.y_m; }, "m",
                 "World y of the centre of gravity, tracked by the position loop; only with "
                 "controller.horizontal position.");
      references = t.done();
    }
    {
      Table<InitialState> t("InitialState");
      t.vec3("position", [](InitialState& i) -> Vec3& { return i.position_W_m; }, "m",
             "world x, y, z", kAny, "Centre-of-gravity position in the world frame.")
          .relation = "norm ≤ envelope.max_distance";
      t.vec3("velocity", [](InitialState& i) -> Vec3& { return i.velocity_W_m_s; }, "m/s",
             "world x, y, z", kAny, "Velocity in the world frame.")
          .relation = "norm ≤ envelope.max_speed";
      t.vec3(
           "attitude",
           [](const InitialState& i) {
             return Vec3(i.attitude.roll_rad, i.attitude.pitch_rad, i.attitude.yaw_rad);
           },
           [](InitialState& i, const Vec3& v) { i.attitude = EulerZYX{v.x(), v.y(), v.z()}; },
           "rad", "roll, pitch, yaw", kAny, "Z-Y-X Euler angles.")
          .relation = "tilt ≤ envelope.max_tilt";
      t.vec3("body_rates", [](InitialState& i) -> Vec3& { return i.body_rates_B_rad_s; },
             "rad/s", "body p, q, r", kAny, "Angular velocity in the body frame.")
          .relation = "norm ≤ envelope.max_body_rate";
      initial = t.done();
    }
    {
      Table<SensorParams> t("SensorParams");
      t.choice("model", [](SensorParams& p) -> SensorModel& { return p.model; },
               kSensorModelNames,
               "What the controllers are given at each control update (sim/sensors.hpp). ideal: "
               "the true state and the true contact force, as the paper assumes. "
               "sampled_force: the state ideal, the contact force and torque sampled every "
               "force_sample_period, held, and delayed by force_delay (0 until the first sample "
               "arrives).");
      t.number("force_sample_period",
               [](SensorParams& p) -> double& { return p.force_sample_period_s; }, "s", kPositive,
               "sampled_force: the period of the force/torque samples.")
          .relation = "a whole multiple of physics_dt";
      t.number("force_delay", [](SensorParams& p) -> double& { return p.force_delay_s; }, "s",
               kNonNegative, "sampled_force: the transport delay from a sample to the controller.")
          .relation = "a whole multiple of physics_dt, at most 62 force_sample_period";
      sensors = t.done();
    }
    {
      Table<Envelope> t("Envelope");
      t.number("max_distance", [](Envelope& e) -> double& { return e.max_distance_m; }, "m",
               kPositive, "Largest |p_W|, the distance of the centre of gravity from the origin.");
      t.number("max_speed", [](Envelope& e) -> double& { return e.max_speed_m_s; }, "m/s",
               kPositive, "Largest |v_W|.");
      t.number("max_body_rate", [](Envelope& e) -> double& { return e.max_body_rate_rad_s; },
               "rad/s", kPositive, "Largest |ω_B|.");
      t.number("max_tilt", [](Envelope& e) -> double& { return e.max_tilt_rad; }, "rad",
               Range{0.0, kPi / 2.0, true, true}, "Largest angle between z_B and z_W.");
      envelope = t.done();
    }
    {
      Table<MetricsParams> t("MetricsParams");
      t.number("force_band", [](MetricsParams& m) -> double& { return m.force_band; }, "1",
               Range{0.0, 1.0, true, false},
               "Half-width of the force band as a fraction of |f_d|: settling means staying "
               "within |f − f_d| ≤ force_band |f_d| to the end; also the band of the unstable "
               "rule.")
          .hint = "0.05 is 5 %";
      t.number("impact_window", [](MetricsParams& m) -> double& { return m.impact_window_s; },
               "s", kPositive,
               "impact_peak_force_N is the largest force within this time after first contact.");
      t.number("final_window", [](MetricsParams& m) -> double& { return m.final_window_s; }, "s",
               kPositive,
               "final_force_N and force_rms_error_N are taken over the last final_window of the "
               "run (the whole run if it is shorter).");
      t.number("oscillation_window",
               [](MetricsParams& m) -> double& { return m.oscillation_window_s; }, "s", kPositive,
               "W of the unstable rule (docs/outputs.md): the last W against the W before it; "
               "not judged when duration < 2 W.");
      t.number("altitude_band", [](MetricsParams& m) -> double& { return m.altitude_band_m; },
               "m", kPositive,
               "An altitude error |z_ref − z| that stays below this never counts as "
               "oscillating.");
      t.number("drift_limit", [](MetricsParams& m) -> double& { return m.drift_limit_m; }, "m",
               kPositive,
               "A run whose tool_lateral_drift_m (the tool's largest displacement along the "
               "surface while in contact) exceeds this has status drifted.");
      t.number("slip_speed", [](MetricsParams& m) -> double& { return m.slip_speed_m_s; },
               "m/s", kPositive,
               "slip_time_s counts the time in contact during which the tool moves along the "
               "surface faster than this.");
      metrics = t.done();
    }
    {
      Table<Scenario> t("Scenario");
      t.text("name", [](Scenario& s) -> std::string& { return s.name; },
             "Scenario name, reported in summary.json; the default output directory is "
             "runs/NAME.")
          .default_note = "the file name without extension";
      t.last().relation = "letters, digits, `.`, `_`, `-`; not `.` or `..`";
      t.text("description", [](Scenario& s) -> std::string& { return s.description; },
             "Free text, shown by quadforce list.");
      t.number("duration", [](Scenario& s) -> double& { return s.time.duration_s; }, "s",
               kPositive, "Simulated time; the run covers t = 0 … duration inclusive.")
          .required = true;
      t.last().relation = kMultiple;
      t.number("physics_dt", [](Scenario& s) -> double& { return s.time.physics_dt_s; }, "s",
               Range{kMinPhysicsDt_s, kMaxPhysicsDt_s, false, false},
               "Step of the RK4 integrator (one physics tick).")
          .required = true;
      t.last().hint = "see the limits in docs/scenario-format.md";
      t.number("control_dt", [](Scenario& s) -> double& { return s.time.control_dt_s; }, "s",
               kPositive,
               "Control period; the rotor command is held between updates, and the PIDs and the "
               "filter are discretised for it.")
          .required = true;
      t.last().relation = kMultiple;
      t.number("gravity", [](Scenario& s) -> double& { return s.plant.gravity_m_s2; }, "m/s^2",
               kNonNegative,
               "Gravitational acceleration along −z_W; the controller's g in eq. (4) is the "
               "same.");
      t.section("output", [](Scenario& s) -> TimeSettings& { return s.time; }, output,
                "What the run writes.");
      t.section("vehicle", [](Scenario& s) -> VehicleParams& { return s.plant.vehicle; },
                vehicle, "The quadrotor.");
      t.section("environment", [](Scenario& s) -> PlantModel& { return s.plant; }, environment,
                "What the vehicle touches.");
      t.section("controller", [](Scenario& s) -> Scenario& { return s; }, controller,
                "The controller: its kind, and the paper's controller's PID gains (defaults: "
                "the paper's Table 2).");
      t.section("force_control",
                [](Scenario& s) -> ForceControlParams& { return s.force_control; },
                force_control, "The force-control outer loop (section 3 of the paper).");
      t.section("sensors", [](Scenario& s) -> SensorParams& { return s.sensors; }, sensors,
                "The sensor stage between the plant and the controller.");
      t.section("references", [](Scenario& s) -> References& { return s.references; },
                references, "Reference schedules, evaluated at each control update.");
      t.section("initial", [](Scenario& s) -> InitialState& { return s.initial; }, initial,
                "The state at t = 0.");
      t.section("envelope", [](Scenario& s) -> Envelope& { return s.envelope; }, envelope,
                "Bounds past which a run is declared diverged and stopped.");
      t.section("metrics", [](Scenario& s) -> MetricsParams& { return s.metrics; }, metrics,
                "How the run's metrics are taken (summary.json, results.csv).");
      root = t.done();
    }
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

// ---------------------------------------------------------------------------------------------
// Printing

std::string num(double x) { return fmt::format("{}", x); }

std::string type_of(const SchemaField& f) {
  switch (f.kind) {
    case FieldKind::kNumber: return "number";
    case FieldKind::kLimit: return "number or null";
    case FieldKind::kVec3: return f.unit_vector ? "unit vector" : "list of 3";
    case FieldKind::kText: return f.choices ? "choice" : "string";
    case FieldKind::kChoice: return "choice";
    case FieldKind::kSchedule: return "schedule";
    case FieldKind::kSection:
    case FieldKind::kKindParams: return "mapping";
    case FieldKind::kList: return "list";
  }
  return "?";
}

/// The default, read from a default-constructed Scenario (`object` is the field's object in it).
std::string default_of(const SchemaField& f, void* object, bool markdown) {
  const auto code = [&](const std::string& s) { return markdown ? "`" + s + "`" : s; };
  if (f.required) return "required";
  if (!f.default_from.empty()) return "= " + code(f.default_from);
  if (!f.default_note.empty()) return f.default_note;
  switch (f.kind) {
    case FieldKind::kNumber: return code(num(f.get_number(object)));
    case FieldKind::kLimit: {
      const double x = f.get_number(object);
      return std::isfinite(x) ? code(num(x)) : code("null") + " (no bound)";
    }
    case FieldKind::kVec3: {
      const Vec3 v = f.get_vec3(object);
      return code(fmt::format("[{}, {}, {}]", num(v.x()), num(v.y()), num(v.z())));
    }
    case FieldKind::kText: return code("\"" + f.text(object) + "\"");
    case FieldKind::kChoice: return code(f.get_choice(object));
    case FieldKind::kSchedule: {
      const Schedule& s = f.schedule(object);
      return s.changes().empty() ? code(num(s.initial_value())) : "a schedule";
    }
    case FieldKind::kSection: return "";
    case FieldKind::kKindParams: return "each parameter's default";
    case FieldKind::kList: return f.list_size(object) == 0 ? "none" : "a list";
  }
  return "";
}

std::string accepted_of(const SchemaField& f, bool markdown) {
  const auto code = [&](const std::string& s) { return markdown ? "`" + s + "`" : s; };
  std::string a;
  switch (f.kind) {
    case FieldKind::kNumber:
    case FieldKind::kLimit: a = f.range.interval(); break;
    case FieldKind::kVec3:
      a = f.range.interval() == "any" ? "any" : "each " + f.range.interval();
      if (f.unit_vector) a += "; norm 1";
      break;
    case FieldKind::kText:
    case FieldKind::kChoice:
      if (f.choices) {
        for (const std::string& c : f.choices()) a += (a.empty() ? "" : ", ") + code(c);
      } else if (f.relation.empty()) {
        a = "any scalar";
      }
      break;
    case FieldKind::kSchedule: a = "any values"; break;
    case FieldKind::kSection: break;
    case FieldKind::kList: a = fmt::format("at most {} items", f.max_items); break;
    case FieldKind::kKindParams: a = "the parameters of the kind " + code("controller.kind") +
                                     " names"; break;
  }
  if (!f.relation.empty()) a += (a.empty() ? "" : "; ") + f.relation;
  return a;
}

std::string unit_shown(const SchemaField& f, const std::string& section_unit) {
  std::string u = f.unit_in(section_unit);
  if (f.kind == FieldKind::kVec3 && !f.hint.empty()) u = f.hint + " in " + u;
  return u.empty() ? "—" : u;
}

std::string escaped(const std::string& s) {  // a Markdown table cell
  std::string out;
  for (const char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

/// Calls row(path, field, object) for every non-section key under `table`, depth first.
template <class Row>
void walk(const SchemaTable& table, void* object, const std::string& prefix,
          const std::string& section_unit, Row& row) {
  for (const SchemaField& f : table.fields) {
    const std::string path = prefix.empty() ? f.key : prefix + "." + f.key;
    if (f.kind == FieldKind::kSection) {
      walk(*f.table, f.child(object), path, f.section_unit, row);
    } else if (f.kind == FieldKind::kList) {
      // The list, then its item's keys with an item's defaults.
      row(path, f, object, section_unit);
      const std::size_t n = f.list_size(object);
      f.list_resize(object, n + 1);
      walk(*f.table, f.list_item(object, n), path + "[i]", f.section_unit, row);
      f.list_resize(object, n);
    } else {
      row(path, f, object, section_unit);
    }
  }
}

Range range_of(const ControllerParam& p) { return Range{p.min, p.max, p.min_open, p.max_open}; }

/// The registered kinds and their parameters, for the printers.
struct KindParams {
  std::string kind;
  std::string description;
  ControllerParamTable params;
};

std::vector<KindParams> registered_kind_params() {
  std::vector<KindParams> out;
  const ControllerRegistry& registry = controller_registry();
  for (const std::string& k : registry.kinds()) {
    out.push_back({k, registry.description(k), registry.params(k)});
  }
  return out;
}

}  // namespace

Range controller_param_range(const ControllerParam& param) { return range_of(param); }

const SchemaTable& scenario_schema() { return tables().root; }

std::optional<std::pair<std::string_view, std::size_t>> indexed_key(std::string_view key) {
  const std::size_t open = key.find('[');
  if (open == std::string_view::npos || open == 0 || key.back() != ']') return std::nullopt;
  const std::string_view digits = key.substr(open + 1, key.size() - open - 2);
  std::size_t i = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), i);
  if (digits.empty() || ec != std::errc{} || end != digits.data() + digits.size()) return std::nullopt;
  return std::pair{key.substr(0, open), i};
}

const SchemaField* find_field(std::string_view path, Scenario& scenario, void** object) {
  const SchemaTable* table = &scenario_schema();
  void* o = &scenario;
  for (;;) {
    const auto dot = path.find('.');
    const std::string_view key = path.substr(0, dot);
    const std::optional<std::pair<std::string_view, std::size_t>> item = indexed_key(key);
    const SchemaField* f = table->find(item ? item->first : key);
    if (f == nullptr) return nullptr;
    if (dot == std::string_view::npos) {
      if (item) return nullptr;  // an item is a mapping, not a key with a value
      *object = o;
      return f;
    }
    if (item) {
      if (f->kind != FieldKind::kList || item->second >= f->list_size(o)) return nullptr;
      o = f->list_item(o, item->second);
    } else {
      if (f->kind != FieldKind::kSection) return nullptr;
      o = f->child(o);
    }
    table = f->table;
    path.remove_prefix(dot + 1);
  }
}

std::string schema_text() {
  Scenario defaults;
  std::string out =
      "Scenario keys (SI units; defaults of an absent key; see docs/scenario-format.md)\n";
  const auto row = [&](const std::string& path, const SchemaField& f, void* o,
                       const std::string& section_unit) {
    out += fmt::format("{}\n  type: {}; unit: {}; default: {}; accepted: {}\n  {}\n", path,
                       type_of(f), unit_shown(f, section_unit), default_of(f, o, false),
                       accepted_of(f, false), f.doc);
    if (f.kind != FieldKind::kKindParams) return;
    // Each kind, and under it the keys it accepts here.
    for (const KindParams& k : registered_kind_params()) {
      out += fmt::format("  kind {}: {}\n", k.kind, k.description);
      if (k.params.empty()) out += "    no parameters\n";
      for (const ControllerParam& p : k.params) {
        out += fmt::format("    {}.{}\n      type: number; unit: {}; default: {}; accepted: {}\n"
                           "      {}\n",
                           path, p.name, p.unit, num(p.default_value), range_of(p).interval(),
                           p.meaning);
      }
    }
  };
  walk(scenario_schema(), &defaults, "", "", row);
  return out;
}

std::vector<std::string> schema_markdown_blocks() {
  std::vector<std::string> names{"top-level"};
  for (const SchemaField& f : scenario_schema().fields) {
    if (f.kind == FieldKind::kSection) names.push_back(f.key);
  }
  return names;
}

std::string schema_markdown_block(const std::string& name) {
  Scenario defaults;
  std::string out = fmt::format("<!-- schema:begin {} -->\n", name);
  out += "| Key | Type | Unit | Default | Accepted | Meaning |\n|---|---|---|---|---|---|\n";
  const auto row = [&](const std::string& path, const SchemaField& f, void* o,
                       const std::string& section_unit) {
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", path, type_of(f),
                       escaped(unit_shown(f, section_unit)), escaped(default_of(f, o, true)),
                       escaped(accepted_of(f, true)), escaped(f.doc));
    if (f.kind != FieldKind::kKindParams) return;
    for (const KindParams& k : registered_kind_params()) {
      for (const ControllerParam& p : k.params) {
        out += fmt::format("| `{}.{}` | number | {} | `{}` | {} | Kind `{}`: {} |\n", path,
                           p.name, escaped(p.unit), num(p.default_value),
                           escaped(range_of(p).interval()), k.kind, escaped(p.meaning));
      }
    }
  };
  const SchemaTable& root = scenario_schema();
  if (name == "top-level") {
    for (const SchemaField& f : root.fields) {
      if (f.kind != FieldKind::kSection) row(f.key, f, &defaults, "");
    }
  } else if (const SchemaField* f = root.find(name); f != nullptr && f->table != nullptr) {
    walk(*f->table, f->child(&defaults), name, f->section_unit, row);
  }
  out += fmt::format("<!-- schema:end {} -->\n", name);
  return out;
}

std::string schema_markdown() {
  std::string out;
  for (const std::string& name : schema_markdown_blocks()) {
    if (!out.empty()) out += '\n';
    out += schema_markdown_block(name);
  }
  return out;
}

}  // namespace quadforce::io
