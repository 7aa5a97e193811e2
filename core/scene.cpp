#include "core/scene.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string_view>
#include <type_traits>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_lines.h"

namespace photic {

namespace {

using Json = nlohmann::json;
// Written scenes keep the order of docs/scene.md.
using OrderedJson = nlohmann::ordered_json;

// "/isosurfaces/0/value" -> "isosurfaces.0.value", the spelling of --set keys.
std::string dotted(const std::string& pointer) {
  std::string out;
  for (const std::string& t : jsonPointerTokens(pointer)) out += (out.empty() ? "" : ".") + t;
  return out.empty() ? "the scene" : out;
}

std::string childPointer(const std::string& pointer, size_t index) {
  return jsonPointerChild(pointer, std::to_string(index));
}

std::string typeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "a number";
    default:
      return "a value";
  }
}

// Shortest forms: a float read from 0.1 shows as 0.1, not 0.10000000149011612.
std::string formatNumber(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string formatNumber(float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string formatNumber(int v) { return std::to_string(v); }

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool isUnder(const std::string& pointer, const std::string& root) {
  return pointer.size() >= root.size() && pointer.compare(0, root.size(), root) == 0 &&
         (pointer.size() == root.size() || pointer[root.size()] == '/');
}

// Where each value of the document came from: a line of the scene file, or an override.
class Origins {
 public:
  Origins(std::string file, const JsonSource& source) : file_(std::move(file)), source_(source) {}

  // Everything under pointer now comes from `--set text`.
  void addOverride(const std::string& pointer, const std::string& text) {
    overrides_.emplace_back(pointer, text);
  }
  bool fromOverride(const std::string& pointer) const { return overrideFor(pointer) != nullptr; }
  uint64_t line(const std::string& pointer) const {
    return fromOverride(pointer) ? 0 : source_.line(pointer);
  }

  [[noreturn]] void fail(const std::string& pointer, const std::string& message) const {
    if (const std::string* text = overrideFor(pointer)) throw InputError("--set " + *text + ": " + message);
    throw InputError::atLine(file_, source_.line(pointer), message);
  }

 private:
  const std::string* overrideFor(const std::string& pointer) const {
    for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it)
      if (isUnder(pointer, it->first)) return &it->second;
    return nullptr;
  }

  std::string file_;
  const JsonSource& source_;
  std::vector<std::pair<std::string, std::string>> overrides_;
};

// ---- Type traits and enum names ----

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsGlmVec : std::false_type {};
template <glm::length_t N, class T, glm::qualifier Q>
struct IsGlmVec<glm::vec<N, T, Q>> : std::true_type {};

template <class E>
struct EnumNames;
template <>
struct EnumNames<Projection> {
  static constexpr std::array<std::pair<Projection, std::string_view>, 2> kValues{
      {{Projection::Perspective, "perspective"}, {Projection::Orthographic, "orthographic"}}};
};
template <>
struct EnumNames<LightKind> {
  static constexpr std::array<std::pair<LightKind, std::string_view>, 3> kValues{
      {{LightKind::Headlight, "headlight"},
       {LightKind::Directional, "directional"},
       {LightKind::Point, "point"}}};
};
template <>
struct EnumNames<Integrator> {
  static constexpr std::array<std::pair<Integrator, std::string_view>, 2> kValues{
      {{Integrator::Table, "table"}, {Integrator::Exact, "exact"}}};
};

template <>
struct EnumNames<PelTest> {
  static constexpr std::array<std::pair<PelTest, std::string_view>, 2> kValues{
      {{PelTest::Scaled, "scaled"}, {PelTest::Paper, "paper"}}};
};
template <>
struct EnumNames<PelSpacing> {
  static constexpr std::array<std::pair<PelSpacing, std::string_view>, 2> kValues{
      {{PelSpacing::Smooth, "smooth"}, {PelSpacing::Tet, "tet"}}};
};
template <>
struct EnumNames<RenderStyle> {
  static constexpr std::array<std::pair<RenderStyle, std::string_view>, 2> kValues{
      {{RenderStyle::Shaded, "shaded"}, {RenderStyle::Lines, "lines"}}};
};

template <class E>
std::vector<std::string> enumNameList() {
  std::vector<std::string> names;
  for (const auto& [value, name] : EnumNames<E>::kValues) names.emplace_back(name);
  return names;
}

template <class E>
std::string enumName(E e) {
  for (const auto& [value, name] : EnumNames<E>::kValues)
    if (value == e) return std::string(name);
  throw Error("scene: enum value without a name");
}

// ---- Checks of values (called with the value's pointer after it is read) ----

struct Range {
  double lo, hi;
  bool loOpen, hiOpen;

  std::string text() const {
    if (std::isinf(hi)) return (loOpen ? "> " : ">= ") + formatNumber(lo);
    return std::string("in ") + (loOpen ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
           (hiOpen ? ")" : "]");
  }

  template <class T>
  void operator()(const Origins& o, const std::string& p, const T& v) const {
    if constexpr (std::is_arithmetic_v<T>) {
      double x = static_cast<double>(v);
      bool ok = (loOpen ? x > lo : x >= lo) && (hiOpen ? x < hi : x <= hi);
      if (!ok) o.fail(p, dotted(p) + " must be " + text() + ", found " + formatNumber(v));
    } else if constexpr (IsOptional<T>::value) {
      if (v) (*this)(o, p, *v);
    } else if constexpr (IsVector<T>::value) {
      for (size_t i = 0; i < v.size(); ++i) (*this)(o, childPointer(p, i), v[i]);
    } else {
      static_assert(IsGlmVec<T>::value);
      for (int i = 0; i < T::length(); ++i) (*this)(o, childPointer(p, size_t(i)), v[i]);
    }
  }
};

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Range atLeast(double lo) { return {lo, kInf, false, false}; }
constexpr Range above(double lo) { return {lo, kInf, true, false}; }
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }
constexpr Range openClosed(double lo, double hi) { return {lo, hi, true, false}; }
constexpr Range kUnit = closed(0, 1);  // colours and opacities

struct NonZero {
  void operator()(const Origins& o, const std::string& p, const glm::dvec3& v) const {
    if (v == glm::dvec3(0.0)) o.fail(p, dotted(p) + " must not be the zero vector");
  }
};

// Control-point values must differ (the transfer function sorts them).
template <class Points, class ValueOf>
void checkDistinctValues(const Origins& o, const std::string& p, const Points& points, ValueOf valueOf) {
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return valueOf(points[a]) < valueOf(points[b]); });
  for (size_t k = 1; k < order.size(); ++k) {
    size_t a = std::min(order[k - 1], order[k]), b = std::max(order[k - 1], order[k]);
    if (valueOf(points[a]) == valueOf(points[b]))
      o.fail(childPointer(p, b), dotted(childPointer(p, b)) + " has the same value (" +
                                     formatNumber(valueOf(points[b])) + ") as " + dotted(childPointer(p, a)) +
                                     "; control point values must differ");
  }
}

struct TfPointsCheck {
  void operator()(const Origins& o, const std::string& p, const std::vector<TfPoint>& points) const {
    for (size_t i = 0; i < points.size(); ++i) {
      std::string pi = childPointer(p, i);
      for (int k = 0; k < 3; ++k) kUnit(o, childPointer(pi, size_t(k + 1)), points[i].color[k]);
      atLeast(0)(o, childPointer(pi, 4), points[i].attenuation);
    }
    checkDistinctValues(o, p, points, [](const TfPoint& q) { return q.value; });
  }
};

struct OpacityPointsCheck {
  void operator()(const Origins& o, const std::string& p, const std::vector<glm::vec2>& points) const {
    for (size_t i = 0; i < points.size(); ++i)
      atLeast(0)(o, childPointer(childPointer(p, i), 1), points[i].y);
    checkDistinctValues(o, p, points, [](const glm::vec2& q) { return q.x; });
  }
};

struct IncreasingRange {
  void operator()(const Origins& o, const std::string& p, const std::optional<glm::vec2>& r) const {
    if (r && !(r->x < r->y))
      o.fail(p, dotted(p) + " must be [lo, hi] with lo < hi, found [" + formatNumber(r->x) + ", " +
                    formatNumber(r->y) + "]");
  }
};

struct ColormapCheck {
  void operator()(const Origins& o, const std::string& p, const std::string& name) const {
    std::vector<std::string> names = colormapNames();
    if (std::find(names.begin(), names.end(), name) != names.end()) return;
    std::string hint = closestMatch(name, names);
    o.fail(p, "unknown colour map '" + name + "' for " + dotted(p) +
                  (hint.empty() ? "; known: " + joinNames(names) : "; did you mean '" + hint + "'?"));
  }
};

struct OneOf {
  std::vector<std::string> names;
  void operator()(const Origins& o, const std::string& p, const std::string& v) const {
    if (std::find(names.begin(), names.end(), v) != names.end()) return;
    std::string hint = closestMatch(v, names);
    o.fail(p, "unknown value '" + v + "' for " + dotted(p) +
                  (hint.empty() ? "; expected one of: " + joinNames(names) : "; did you mean '" + hint + "'?"));
  }
};

// render.packet_width: 0 (the widest the CPU has), 8 or 16 lanes.
struct PacketWidthCheck {
  void operator()(const Origins& o, const std::string& p, int v) const {
    if (v != 0 && v != 8 && v != 16)
      o.fail(p, dotted(p) + " must be 0 (the widest the CPU has), 8 or 16, found " + std::to_string(v));
  }
};

struct NonEmptyList {
  void operator()(const Origins& o, const std::string& p, const std::vector<std::string>& v) const {
    if (v.empty()) o.fail(p, dotted(p) + " must name at least one field");
  }
};

// ---- Reading and writing, driven by the same key lists (fields() below) ----

class ObjectIn;
class ObjectOut;
template <class T>
void readValue(const Origins& o, const Json& j, const std::string& p, T& out);
template <class T>
OrderedJson toJson(const T& v);

template <class Io>
void fields(Io& io, SceneDesc& s);
template <class Io>
void fields(Io& io, MeshDesc& m);
template <class Io>
void fields(Io& io, GridBuildDesc& g);
template <class Io>
void fields(Io& io, TetgenBuildDesc& t);
template <class Io>
void fields(Io& io, ImplicitBuildDesc& d);
template <class Io>
void fields(Io& io, PointsBuildDesc& p);
template <class Io>
void fields(Io& io, TransferFunctionDesc& t);
template <class Io>
void fields(Io& io, IsosurfaceDesc& s);
template <class Io>
void fields(Io& io, PelDesc& p);
template <class Io>
void fields(Io& io, LightDesc& l);
template <class Io>
void fields(Io& io, ShadingDesc& s);
template <class Io>
void fields(Io& io, CameraDesc& c);
template <class Io>
void fields(Io& io, ImageDesc& i);
template <class Io>
void fields(Io& io, RenderDesc& r);
template <class Io>
void fields(Io& io, OutputDesc& out);

// Reads the members of one JSON object; keys not asked for are errors (finish()).
class ObjectIn {
 public:
  static constexpr bool kReading = true;

  ObjectIn(const Origins& o, const Json& j, std::string pointer) : o_(o), j_(j), p_(std::move(pointer)) {
    if (!j_.is_object()) o_.fail(p_, "expected an object for " + dotted(p_) + ", found " + typeName(j_));
  }

  // A missing key keeps the default in out.
  template <class T, class... Checks>
  void field(const char* key, T& out, const Checks&... checks) {
    keys_.emplace_back(key);
    auto it = j_.find(key);
    if (it == j_.end()) return;
    std::string p = jsonPointerChild(p_, key);
    readValue(o_, *it, p, out);
    (checks(o_, p, std::as_const(out)), ...);
  }

  [[noreturn]] void fail(const char* key, const std::string& message) const {
    o_.fail(jsonPointerChild(p_, key), message);
  }

  void finish() const {
    // The first unknown key in the file, with a hint.
    const std::string* unknown = nullptr;
    uint64_t unknownLine = 0;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (std::find(keys_.begin(), keys_.end(), it.key()) != keys_.end()) continue;
      uint64_t line = o_.line(jsonPointerChild(p_, it.key()));
      if (!unknown || line < unknownLine) {
        unknown = &it.key();
        unknownLine = line;
      }
    }
    if (!unknown) return;
    std::string hint = closestMatch(*unknown, keys_);
    o_.fail(jsonPointerChild(p_, *unknown),
            "unknown key '" + *unknown + "' in " + dotted(p_) +
                (hint.empty() ? "; valid keys: " + joinNames(keys_) : "; did you mean '" + hint + "'?"));
  }

 private:
  const Origins& o_;
  const Json& j_;
  std::string p_;
  std::vector<std::string> keys_;
};

class ObjectOut {
 public:
  static constexpr bool kReading = false;

  template <class T, class... Checks>
  void field(const char* key, const T& v, const Checks&...) {
    json[key] = toJson(v);
  }

  OrderedJson json = OrderedJson::object();
};

template <class T>
void readValue(const Origins& o, const Json& j, const std::string& p, T& out) {
  auto wrongType = [&](const std::string& expected) {
    o.fail(p, "expected " + expected + " for " + dotted(p) + ", found " + typeName(j));
  };
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) wrongType("true or false");
    out = j.get<bool>();
  } else if constexpr (std::is_same_v<T, int>) {
    if (!j.is_number()) wrongType("an integer");
    double v = j.get<double>();
    if (j.is_number_float() && v != std::floor(v))
      o.fail(p, "expected an integer for " + dotted(p) + ", found " + formatNumber(v));
    if (v < double(INT_MIN) || v > double(INT_MAX))
      o.fail(p, dotted(p) + " is out of the range of an integer, found " + formatNumber(v));
    out = j.is_number_float() ? static_cast<int>(v) : static_cast<int>(j.get<int64_t>());
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number()) wrongType("a number");
    double v = j.get<double>();
    if (!std::isfinite(v)) o.fail(p, "expected a finite number for " + dotted(p));
    if (std::is_same_v<T, float> && std::abs(v) > double(FLT_MAX))
      o.fail(p, dotted(p) + " is too large for a float, found " + formatNumber(v));
    out = static_cast<T>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) wrongType("a string");
    out = j.get<std::string>();
  } else if constexpr (std::is_enum_v<T>) {
    std::vector<std::string> names = enumNameList<T>();
    if (!j.is_string()) wrongType("a string (one of: " + joinNames(names) + ")");
    const std::string& s = j.get_ref<const std::string&>();
    for (const auto& [value, name] : EnumNames<T>::kValues)
      if (s == name) {
        out = value;
        return;
      }
    std::string hint = closestMatch(s, names);
    o.fail(p,
           "unknown value '" + s + "' for " + dotted(p) +
               (hint.empty() ? "; expected one of: " + joinNames(names) : "; did you mean '" + hint + "'?"));
  } else if constexpr (IsOptional<T>::value) {
    if (j.is_null()) {
      out.reset();
      return;
    }
    typename T::value_type v{};
    readValue(o, j, p, v);
    out = v;
  } else if constexpr (IsVector<T>::value) {
    if (!j.is_array()) wrongType("an array");
    T result;
    for (size_t i = 0; i < j.size(); ++i) {
      typename T::value_type element{};
      readValue(o, j[i], childPointer(p, i), element);
      result.push_back(std::move(element));
    }
    out = std::move(result);
  } else if constexpr (IsGlmVec<T>::value) {
    constexpr size_t n = T::length();
    if (!j.is_array() || j.size() != n)
      o.fail(p, "expected an array of " + std::to_string(n) + " numbers for " + dotted(p) + ", found " +
                    (j.is_array() ? std::to_string(j.size()) + (j.size() == 1 ? " element" : " elements")
                                  : typeName(j)));
    for (size_t i = 0; i < n; ++i) readValue(o, j[i], childPointer(p, i), out[int(i)]);
  } else if constexpr (std::is_same_v<T, TfPoint>) {
    if (!j.is_array() || j.size() != 5)
      o.fail(p, "expected [value, r, g, b, attenuation] for " + dotted(p) + ", found " +
                    (j.is_array() ? std::to_string(j.size()) + " elements" : typeName(j)));
    readValue(o, j[0], childPointer(p, 0), out.value);
    for (int k = 0; k < 3; ++k) readValue(o, j[k + 1], childPointer(p, size_t(k + 1)), out.color[k]);
    readValue(o, j[4], childPointer(p, 4), out.attenuation);
  } else {
    ObjectIn in(o, j, p);
    fields(in, out);
    in.finish();
  }
}

// The shortest decimal that reads back as the same float (0.15f is written 0.15).
OrderedJson floatJson(float f) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0;
  std::from_chars(buf, r.ptr, d);
  if (static_cast<float>(d) != f) d = f;
  return d;
}

template <class T>
OrderedJson toJson(const T& v) {
  if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, int> || std::is_same_v<T, double> ||
                std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<T, float>) {
    return floatJson(v);
  } else if constexpr (std::is_enum_v<T>) {
    return enumName(v);
  } else if constexpr (IsOptional<T>::value) {
    return v ? toJson(*v) : OrderedJson(nullptr);
  } else if constexpr (IsVector<T>::value) {
    OrderedJson a = OrderedJson::array();
    for (const auto& e : v) a.push_back(toJson(e));
    return a;
  } else if constexpr (IsGlmVec<T>::value) {
    OrderedJson a = OrderedJson::array();
    for (int i = 0; i < T::length(); ++i) a.push_back(toJson(v[i]));
    return a;
  } else if constexpr (std::is_same_v<T, TfPoint>) {
    return OrderedJson::array(
        {toJson(v.value), toJson(v.color.r), toJson(v.color.g), toJson(v.color.b), toJson(v.attenuation)});
  } else {
    ObjectOut out;
    fields(out, const_cast<T&>(v));  // the writer only reads v
    return std::move(out.json);
  }
}

// ---- The keys of every section ----
// One io.field line per key, used both to read (with the checks listed) and to write. To
// add a key: add its member to the Desc in core/scene.h, its line here, and its row in
// docs/scene.md (a test checks that every key written is documented).

template <class Io>
void fields(Io& io, SceneDesc& s) {
  io.field("mesh", s.mesh);
  io.field("transfer_function", s.transferFunction);
  io.field("isosurfaces", s.isosurfaces);
  io.field("lights", s.lights);
  io.field("shading", s.shading);
  io.field("camera", s.camera);
  io.field("image", s.image);
  io.field("render", s.render);
  io.field("output", s.output);
}

template <class Io>
void fields(Io& io, MeshDesc& m) {
  io.field("file", m.file);
  io.field("field", m.field);
  io.field("solution", m.solution);
  io.field("grid", m.grid);
  io.field("tetgen", m.tetgen);
  io.field("implicit", m.implicit);
  io.field("points", m.points);
  if constexpr (Io::kReading) {
    const char* builders[] = {"grid", "tetgen", "implicit", "points"};
    bool set[] = {bool(m.grid), bool(m.tetgen), bool(m.implicit), bool(m.points)};
    const char* first = m.file.empty() ? nullptr : "file";
    for (int i = 0; i < 4; ++i) {
      if (!set[i]) continue;
      if (first)
        io.fail(builders[i], std::string("mesh.") + builders[i] + " builds the mesh and cannot be combined with mesh." +
                                 first + "; remove one");
      first = builders[i];
    }
  }
}

// The builders' boxes: hi above lo on every axis.
template <class Io>
void checkBox(Io& io, const std::string& section, const glm::dvec3& lo, const glm::dvec3& hi) {
  if constexpr (Io::kReading) {
    if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
      io.fail("hi", section + ".hi must exceed " + section + ".lo on every axis");
  }
}

template <class Io>
void fields(Io& io, TetgenBuildDesc& t) {
  io.field("surface", t.surface);
  io.field("quality", t.quality, atLeast(0));
  io.field("max_volume", t.maxVolume, atLeast(0));
  io.field("refine_lo", t.refineLo);
  io.field("refine_hi", t.refineHi);
  io.field("refine_center", t.refineCenter);
  io.field("refine_radius", t.refineRadius, atLeast(0));
  io.field("refine_max_volume", t.refineMaxVolume, atLeast(0));
  io.field("fields", t.fields);
  io.field("seed", t.seed);
  if constexpr (Io::kReading) {
    if (t.surface.empty()) io.fail("surface", "mesh.tetgen.surface must name a closed triangle surface (.off, .ply, .stl, .obj)");
    if (t.quality > 0 && t.quality < 1) io.fail("quality", "mesh.tetgen.quality must be 0 (off) or at least 1, found " + std::to_string(t.quality));
    bool box = t.refineLo || t.refineHi, sphere = bool(t.refineCenter);
    if (box && !(t.refineLo && t.refineHi)) io.fail(t.refineLo ? "refine_lo" : "refine_hi", "a refinement box needs both refine_lo and refine_hi");
    if (box && sphere) io.fail("refine_center", "give a refinement box (refine_lo, refine_hi) or a sphere (refine_center, refine_radius), not both");
    if (sphere && t.refineRadius <= 0) io.fail("refine_center", "a refinement sphere needs refine_radius > 0");
    if ((box || sphere) && t.refineMaxVolume <= 0) io.fail("refine_max_volume", "a refinement region needs refine_max_volume > 0");
  }
}

template <class Io>
void fields(Io& io, ImplicitBuildDesc& d) {
  io.field("function", d.function);
  io.field("level", d.level);
  io.field("lo", d.lo);
  io.field("hi", d.hi);
  io.field("facet_angle", d.facetAngle, closed(0, 30));
  io.field("facet_size", d.facetSize, above(0));
  io.field("facet_distance", d.facetDistance, above(0));
  io.field("cell_radius_edge", d.cellRadiusEdge, atLeast(2));
  io.field("cell_size", d.cellSize, above(0));
  io.field("seed", d.seed);
  checkBox(io, "mesh.implicit", d.lo, d.hi);
}

template <class Io>
void fields(Io& io, PointsBuildDesc& p) {
  io.field("file", p.file);
  io.field("property", p.property);
  if constexpr (Io::kReading) {
    if (p.file.empty()) io.fail("file", "mesh.points.file must name the samples (.csv x,y,z,value or .ply)");
  }
}

template <class Io>
void fields(Io& io, GridBuildDesc& g) {
  io.field("points", g.points, closed(2, 2048));
  io.field("lo", g.lo);
  io.field("hi", g.hi);
  io.field("split", g.split, OneOf{{"six", "five"}});
  io.field("fields", g.fields, NonEmptyList{});
  io.field("seed", g.seed);
  checkBox(io, "mesh.grid", g.lo, g.hi);
}

template <class Io>
void fields(Io& io, TransferFunctionDesc& t) {
  io.field("points", t.points, TfPointsCheck{});
  io.field("colormap", t.colormap, ColormapCheck{});
  io.field("range", t.range, IncreasingRange{});
  io.field("opacity", t.opacity, OpacityPointsCheck{});
  io.field("opacity_scale", t.opacityScale, atLeast(0));
  io.field("samples", t.colormapSamples, closed(2, 4096));
}

template <class Io>
void fields(Io& io, IsosurfaceDesc& s) {
  io.field("value", s.value);
  io.field("color", s.color, kUnit);
  io.field("opacity", s.opacity, kUnit);
  io.field("pel", s.pel);
}

template <class Io>
void fields(Io& io, PelDesc& p) {
  io.field("enabled", p.enabled);
  io.field("alpha", p.alpha, above(0));
  io.field("beta", p.beta, above(0));
  io.field("test", p.test);
  io.field("epsilon", p.epsilon, atLeast(0));
  io.field("stencil_filter", p.stencilFilter);
  io.field("spacing", p.spacing);
  io.field("color", p.color, kUnit);
  io.field("opacity", p.opacity, kUnit);
  io.field("lights", p.lights);
}

template <class Io>
void fields(Io& io, LightDesc& l) {
  io.field("type", l.kind);
  io.field("direction", l.direction, NonZero{});
  io.field("position", l.position);
  io.field("color", l.color, kUnit);
  io.field("intensity", l.intensity, atLeast(0));
}

template <class Io>
void fields(Io& io, ShadingDesc& s) {
  io.field("ambient", s.ambient, atLeast(0));
  io.field("diffuse", s.diffuse, atLeast(0));
  io.field("specular", s.specular, atLeast(0));
  io.field("shininess", s.shininess, atLeast(0));
}

template <class Io>
void fields(Io& io, CameraDesc& c) {
  io.field("projection", c.projection);
  io.field("fov", c.fov, open(0, 180));
  io.field("position", c.position);
  io.field("target", c.target);
  io.field("up", c.up, NonZero{});
  io.field("azimuth", c.azimuth);
  io.field("elevation", c.elevation, closed(-90, 90));
  io.field("distance", c.distance, above(0));
  io.field("fit_margin", c.fitMargin, above(0));
  io.field("ortho_height", c.orthoHeight, above(0));
  if constexpr (Io::kReading) {
    if (c.position && c.target && *c.position == *c.target)
      io.fail("position", "camera.position is the same point as camera.target");
    if (c.position && c.distance)
      io.fail(
          "distance",
          "camera.distance places an orbit camera and cannot be combined with camera.position; remove one");
  }
}

template <class Io>
void fields(Io& io, ImageDesc& i) {
  io.field("width", i.width, closed(1, 16384));
  io.field("height", i.height, closed(1, 16384));
  io.field("background", i.background, kUnit);
}

template <class Io>
void fields(Io& io, RenderDesc& r) {
  io.field("integrator", r.integrator);
  io.field("table_size", r.tableSize, closed(16, 4096));
  io.field("early_termination", r.earlyTermination, openClosed(0, 1));
  io.field("volume", r.volume);
  io.field("style", r.style);
  io.field("tile_size", r.tileSize, closed(1, 1024));
  io.field("max_steps", r.maxSteps, closed(1, INT_MAX));
  io.field("skip_empty", r.skipEmpty);
  io.field("skip_margin", r.skipMargin, closed(0, 64));
  io.field("packets", r.packets);
  io.field("packet_width", r.packetWidth, PacketWidthCheck{});
  io.field("coverage_cull", r.coverageCull);
  io.field("raster_entry", r.rasterEntry);
  io.field("raster_reentry", r.rasterReentry);
  io.field("pel_batch", r.pelBatch);
}

template <class Io>
void fields(Io& io, OutputDesc& out) {
  io.field("file", out.file);
}

// ---- Overrides ----

bool parseIndex(const std::string& s, size_t& index) {
  if (s.empty() || s.size() > 9 || (s.size() > 1 && s[0] == '0')) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  index = std::stoul(s);
  return true;
}

Json overrideValue(const std::string& valueText, const std::string& text) {
  try {
    return parseJsonWithLines(valueText, "value").value;
  } catch (const InputError& e) {
    // Text that starts like JSON was meant as JSON: say what is wrong with it.
    size_t first = valueText.find_first_not_of(" \t");
    if (first != std::string::npos &&
        std::string_view("[{\"").find(valueText[first]) != std::string_view::npos)
      throw InputError("--set " + text + ": the value is not valid JSON (" + e.what() + ")");
  }
  if (!isValidUtf8(valueText)) throw InputError("--set " + text + ": the value is not valid UTF-8");
  return valueText;
}

// Applies `key=value` to doc. Missing objects and arrays on the way are created from the
// defaults (so lights.0.intensity=2 edits the default headlight); an index one past the
// end of an array appends an element (an object gets the defaults of its keys).
void applyOverride(Json& doc, const Json& defaults, const std::string& text, Origins& origins) {
  auto bad = [&](const std::string& message) { throw InputError("--set " + text + ": " + message); };
  size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) bad("expected KEY=VALUE, e.g. camera.fov=40");
  const std::string key = text.substr(0, eq);
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const std::string& part : parts)
    if (part.empty()) bad("empty part in the key '" + key + "'");
  Json value = overrideValue(text.substr(eq + 1), text);

  Json* node = &doc;
  const Json* def = &defaults;
  std::string pointer, created;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    size_t nextIndex = 0;
    auto emptyContainer = [&] {
      return !last && parseIndex(parts[i + 1], nextIndex) ? Json::array() : Json::object();
    };
    const Json* childDef = nullptr;
    std::string child;
    if (node->is_object()) {
      child = jsonPointerChild(pointer, part);
      if (def && def->is_object())
        if (auto it = def->find(part); it != def->end()) childDef = &*it;
      if (last) {
        (*node)[part] = value;
      } else if (!node->contains(part)) {
        (*node)[part] = childDef ? *childDef : emptyContainer();
        if (created.empty()) created = child;
      }
      node = &(*node)[part];
    } else if (node->is_array()) {
      size_t index = 0;
      if (!parseIndex(part, index))
        bad(dotted(pointer) + " is an array: expected an element index, found '" + part + "'");
      if (index > node->size())
        bad("index " + part + " is past the end of " + dotted(pointer) + ", which has " +
            std::to_string(node->size()) + (node->size() == 1 ? " element" : " elements") + " (index " +
            std::to_string(node->size()) + " appends one)");
      child = childPointer(pointer, index);
      if (def && def->is_array() && index < def->size()) childDef = &(*def)[index];
      if (index == node->size()) {
        node->push_back(last ? value : emptyContainer());
        if (created.empty()) created = child;
      } else if (last) {
        (*node)[index] = value;
      }
      node = &(*node)[index];
    } else {
      bad(dotted(pointer) + " is " + typeName(*node) + ", which has no member '" + part + "'");
    }
    pointer = child;
    def = childDef;
  }
  origins.addOverride(created.empty() ? pointer : created, text);
}

// Prints arrays of numbers on one line, everything else indented by 2.
void prettyPrint(const OrderedJson& j, int indent, std::string& out) {
  auto scalar = [](const OrderedJson& v) {
    return v.dump(-1, ' ', false, OrderedJson::error_handler_t::replace);
  };
  if (j.is_object() || j.is_array()) {
    if (j.empty()) {
      out += j.is_object() ? "{}" : "[]";
      return;
    }
    bool flat = j.is_array() &&
                std::none_of(j.begin(), j.end(), [](const OrderedJson& e) { return e.is_structured(); });
    if (flat) {
      out += "[";
      for (size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + scalar(j[i]);
      out += "]";
      return;
    }
    out += j.is_object() ? "{\n" : "[\n";
    size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out.append(size_t(indent + 2), ' ');
      if (j.is_object()) out += scalar(OrderedJson(it.key())) + ": ";
      prettyPrint(*it, indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out.append(size_t(indent), ' ');
    out += j.is_object() ? "}" : "]";
  } else {
    out += scalar(j);
  }
}

// Relative paths in the file are relative to its folder; those given by --set, to the
// working directory.
void resolvePath(std::string& path, const std::string& pointer, const std::string& sourceName,
                 const Origins& origins) {
  if (path.empty() || origins.fromOverride(pointer)) return;
  std::filesystem::path p(path);
  if (p.is_absolute()) return;
  std::filesystem::path folder = std::filesystem::path(sourceName).parent_path();
  if (folder.empty()) return;
  path = (folder / p).lexically_normal().string();
}

}  // namespace

SceneDesc parseSceneText(const std::string& text, const std::string& sourceName,
                         const std::vector<std::string>& overrides) {
  const std::string name = sourceName.empty() ? "<scene>" : sourceName;
  JsonSource source = parseJsonWithLines(text, name);
  Origins origins(name, source);
  if (!source.value.is_object())
    origins.fail("", "expected an object { ... } at the top of the scene, found " + typeName(source.value));
  if (!overrides.empty()) {
    const Json defaults = Json::parse(toJson(SceneDesc{}).dump());
    for (const std::string& o : overrides) applyOverride(source.value, defaults, o, origins);
  }
  SceneDesc scene;
  readValue(origins, source.value, "", scene);
  scene.sourceFile = sourceName;
  resolvePath(scene.mesh.file, "/mesh/file", sourceName, origins);
  resolvePath(scene.mesh.solution, "/mesh/solution", sourceName, origins);
  resolvePath(scene.output.file, "/output/file", sourceName, origins);
  if (scene.mesh.tetgen) resolvePath(scene.mesh.tetgen->surface, "/mesh/tetgen/surface", sourceName, origins);
  if (scene.mesh.points) resolvePath(scene.mesh.points->file, "/mesh/points/file", sourceName, origins);
  return scene;
}

SceneDesc parseSceneFile(const std::string& path, const std::vector<std::string>& overrides) {
  return parseSceneText(readFileBytes(path), path, overrides);
}

std::string sceneToJson(const SceneDesc& scene) {
  std::string out;
  prettyPrint(toJson(scene), 0, out);
  return out + "\n";
}

}  // namespace photic

namespace photic {

float PelDesc::epsilonOrDefault() const {
  if (epsilon) return *epsilon;
  return test == PelTest::Paper ? kPelDefaultEpsilonPaper : kPelDefaultEpsilonScaled;
}

}  // namespace photic
