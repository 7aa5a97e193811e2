// photic sweep scene.json --vary KEY=VALUES ... -o outdir: many frames of one scene, the mesh
// prepared once, with a manifest, a contact sheet, and restarts that redo only what is missing.
// Under mpirun the ranks share the frames: rank 0 hands them out in batches and alone writes
// the manifest and the contact sheet (runRankZero, runOtherRank; MPI itself is in sweep_mpi.cpp).
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "cli/commands.h"
#include "cli/folder_lock.h"
#include "cli/progress_bar.h"
#include "cli/scene_setup.h"
#include "cli/sweep_mpi.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/scene.h"
#include "core/timer.h"
#include "core/version.h"
#include "render/contact_sheet.h"
#include "render/image_output.h"

namespace photic::cli {

namespace {

namespace fs = std::filesystem;
using OrderedJson = nlohmann::ordered_json;

struct SweepArgs : SceneArgs {
  std::string outdir, table, format;
  std::vector<std::string> varies;
  int jobs = 2;  // 2 frames at once: measured faster than 1 on 2 cores (README)
  bool quiet = false, json = false, force = false;
};

// Keys varied together: one --vary (one key), or a --table (its header). rows[r][k] is the
// value text of keys[k] in row r, as --set takes it (JSON, or a bare string).
struct Axis {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> rowSource;  // for messages: "--vary KEY=VALUES" or "table.csv:LINE"
};

// Splits at commas outside brackets and quotes, so a value may be a JSON array: 1,[0,1,0],3.
std::vector<std::string> splitTopLevel(const std::string& text, char sep) {
  std::vector<std::string> parts(1);
  int depth = 0;
  bool quoted = false;
  for (char c : text) {
    if (c == '"') quoted = !quoted;
    if (!quoted && (c == '[' || c == '{')) ++depth;
    if (!quoted && (c == ']' || c == '}')) --depth;
    if (c == sep && depth == 0 && !quoted)
      parts.emplace_back();
    else
      parts.back() += c;
  }
  return parts;
}

bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

// "a:b:step" (inclusive of b within rounding) or "v1,v2,...".
std::vector<std::string> parseValues(const std::string& key, const std::string& text) {
  const std::string where = "--vary " + key + "=" + text;
  std::vector<std::string> range = splitTopLevel(text, ':');
  double lo = 0, hi = 0, step = 0;
  if (range.size() == 3 && parseNumber(range[0], lo) && parseNumber(range[1], hi) && parseNumber(range[2], step)) {
    if (step == 0 || (hi - lo) / step < 0)
      throw InputError(where + ": a range a:b:step needs a step that goes from a towards b");
    // Inclusive end within rounding: 0.3:0.9:0.15 gives 0.9 although 0.3 + 4 * 0.15 > 0.9.
    const double count = std::floor((hi - lo) / step + 1e-9) + 1;
    if (count > 100000) throw InputError(where + ": the range has more than 100000 values");
    std::vector<std::string> values;
    for (int i = 0; i < int(count); ++i) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.12g", lo + i * step);  // 12 digits: 0.3 + 2 * 0.15 prints 0.6
      values.emplace_back(buf);
    }
    return values;
  }
  if (range.size() != 1) throw InputError(where + ": expected a list v1,v2,... or a range a:b:step of numbers");
  std::vector<std::string> values = splitTopLevel(text, ',');
  for (const std::string& v : values)
    if (v.empty()) throw InputError(where + ": empty value in the list");
  return values;
}

Axis varyAxis(const std::string& vary) {
  const size_t eq = vary.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == vary.size())
    throw InputError("--vary " + vary + ": expected KEY=VALUES, e.g. isosurfaces.0.pel.alpha=1,4,8 or camera.azimuth=0:90:30");
  Axis a;
  a.keys = {vary.substr(0, eq)};
  for (std::string& v : parseValues(a.keys[0], vary.substr(eq + 1))) {
    a.rows.push_back({std::move(v)});
    a.rowSource.push_back("--vary " + vary);
  }
  return a;
}

// RFC 4180 CSV: fields in double quotes may hold commas, quotes ("") and line breaks.
std::vector<std::pair<int, std::vector<std::string>>> readCsv(const std::string& path) {
  const std::string text = readFileBytes(path);
  std::vector<std::pair<int, std::vector<std::string>>> rows;
  std::vector<std::string> row(1);
  int line = 1, rowLine = 1;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') row.back() += text[++i];
      else if (c == '"') quoted = false;
      else row.back() += c;
      line += c == '\n';
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      row.emplace_back();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any) rows.emplace_back(rowLine, std::move(row));
      row.assign(1, "");
      any = false;
      rowLine = ++line;
    } else {
      row.back() += c;
      any = true;
    }
  }
  if (quoted) throw InputError(path + ":" + std::to_string(rowLine) + ": unterminated quoted field");
  if (any) rows.emplace_back(rowLine, std::move(row));
  return rows;
}

Axis tableAxis(const std::string& path) {
  auto rows = readCsv(path);
  if (rows.size() < 2) throw InputError(path + ": expected a header of scene keys and at least one row of values");
  Axis a;
  a.keys = rows[0].second;
  for (const std::string& k : a.keys)
    if (k.empty()) throw InputError(path + ":" + std::to_string(rows[0].first) + ": empty key in the header");
  for (size_t r = 1; r < rows.size(); ++r) {
    const std::string where = path + ":" + std::to_string(rows[r].first);
    if (rows[r].second.size() != a.keys.size())
      throw InputError(where + ": expected " + std::to_string(a.keys.size()) + " values (one per key of the header), found " +
                       std::to_string(rows[r].second.size()));
    a.rows.push_back(rows[r].second);
    a.rowSource.push_back(where);
  }
  return a;
}

// One frame of the sweep: the varied keys' values, and the scene they give.
struct Combination {
  std::vector<std::string> values;  // one per key of the sweep, in the order of SweepPlan::keys
  std::vector<std::string> sources;
  SceneDesc scene;
  std::string hash;  // of the scene and the format: a manifest entry with it is this frame
  std::string tableKey;  // frames with the same key share a pre-integration table
};

struct SweepPlan {
  std::vector<std::string> keys;
  std::vector<Combination> frames;
  int columns = 1;  // of the contact sheet
  std::string extension;
};

std::string fnv1a(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

std::string joined(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

// Every frame's scene, parsed before anything renders: a bad key or value stops the sweep here.
SweepPlan planSweep(const SweepArgs& args) {
  std::vector<Axis> axes;
  if (!args.table.empty()) axes.push_back(tableAxis(args.table));
  for (const std::string& v : args.varies) axes.push_back(varyAxis(v));
  if (axes.empty()) throw InputError("nothing to sweep: give --vary KEY=VALUES or --table FILE");
  SweepPlan plan;
  for (const Axis& a : axes)
    for (const std::string& k : a.keys) {
      if (std::find(plan.keys.begin(), plan.keys.end(), k) != plan.keys.end())
        throw InputError("the key " + k + " is varied twice");
      for (const std::string& s : args.sets)
        if (s.compare(0, k.size() + 1, k + "=") == 0) throw InputError("the key " + k + " is both --set and varied");
      plan.keys.push_back(k);
    }
  plan.columns = args.varies.empty() ? std::max(1, int(std::ceil(std::sqrt(double(axes[0].rows.size())))))
                                     : int(axes.back().rows.size());

  std::vector<std::string> baseOverrides = args.overrides();
  const std::string text = readFileBytes(args.scene);
  size_t count = 1;
  for (const Axis& a : axes) count *= a.rows.size();
  if (count > 1000000) throw InputError("the sweep has more than a million frames");
  for (size_t f = 0; f < count; ++f) {
    Combination c;
    std::vector<std::string> overrides = baseOverrides;
    // The first axis varies slowest: frame f's row of axis i is a digit of f in mixed radix.
    size_t rest = f, stride = count;
    for (const Axis& a : axes) {
      stride /= a.rows.size();
      const size_t r = rest / stride;
      rest %= stride;
      for (size_t k = 0; k < a.keys.size(); ++k) {
        c.values.push_back(a.rows[r][k]);
        overrides.push_back(a.keys[k] + "=" + a.rows[r][k]);
      }
      c.sources.push_back(a.rowSource[r]);
    }
    try {
      c.scene = parseSceneText(text, args.scene, overrides);
    } catch (const InputError& e) {
      throw InputError(joined(c.sources, ", ") + ": " + e.what());
    }
    plan.frames.push_back(std::move(c));
  }

  // The mesh is loaded and prepared once per sweep: a sweep over meshes is one sweep per mesh.
  const nlohmann::json mesh0 = nlohmann::json::parse(sceneToJson(plan.frames[0].scene))["mesh"];
  for (const Combination& c : plan.frames)
    if (nlohmann::json::parse(sceneToJson(c.scene))["mesh"] != mesh0)
      throw InputError(joined(c.sources, ", ") + ": changes the mesh (mesh.*), which a sweep loads and prepares "
                       "once; run one sweep per mesh");

  // lowerExtension() of a name gives the format with its dot, in lower case.
  plan.extension = lowerExtension("frame." + (args.format.empty() ? std::string() : args.format));
  if (args.format.empty()) plan.extension = lowerExtension(plan.frames[0].scene.output.file);
  if (plan.extension.empty()) plan.extension = ".png";
  if (plan.extension.size() < 2 || plan.extension.find_first_of("/\\") != std::string::npos)
    throw InputError("--format: expected an image format such as png or exr, found '" + args.format + "'");
  for (Combination& c : plan.frames) {
    c.hash = fnv1a(sceneToJson(c.scene) + plan.extension);
    c.tableKey = tableKey(c.scene);
  }
  return plan;
}

std::string frameName(size_t index, const std::string& extension) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04zu", index);
  return buf + extension;
}

// A value as the manifest stores it: its JSON, or the bare string --set would take.
OrderedJson valueJson(const std::string& text) {
  try {
    return OrderedJson::parse(text);
  } catch (const nlohmann::json::exception&) {
    return text;
  }
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The manifest: what was asked (arguments), and one entry per finished frame, in frame order.
struct Manifest {
  OrderedJson arguments;
  std::vector<std::string> keys;
  size_t frameCount = 0;
  std::vector<OrderedJson> entries;  // index -> entry, null while the frame is not finished

  void write(const std::string& outdir) const {
    OrderedJson j = {{"photic", PHOTIC_VERSION}, {"arguments", arguments}, {"keys", keys},
                     {"frame_count", frameCount}, {"frames", OrderedJson::array()}};
    std::string csv = "index,file";
    for (const std::string& k : keys) csv += "," + csvField(k);
    csv += ",render_seconds,rays,cell_steps,iso_hits,line_pixels\n";
    size_t done = 0;
    for (const OrderedJson& e : entries) {
      if (e.is_null()) continue;
      ++done;
      j["frames"].push_back(e);
      csv += std::to_string(e["index"].get<size_t>()) + "," + csvField(e["file"].get<std::string>());
      for (const std::string& k : keys) {
        const OrderedJson& v = e["values"][k];
        csv += "," + csvField(v.is_string() ? v.get<std::string>() : v.dump());
      }
      for (const char* f : {"render_seconds", "rays", "cell_steps", "iso_hits", "line_pixels"})
        csv += "," + e[f].dump();
      csv += "\n";
    }
    j["complete"] = done == frameCount;
    // The JSON last: a reader that sees it complete finds the CSV complete too.
    writeFileAtomic(outdir + "/manifest.csv", csv);
    writeFileAtomic(outdir + "/manifest.json", j.dump(2) + "\n");
  }
};

OrderedJson argumentsJson(const SweepArgs& args, const SweepPlan& plan) {
  return {{"scene", args.scene}, {"vary", args.varies}, {"table", args.table}, {"set", args.sets},
          {"size", args.size},   {"format", plan.extension.substr(1)}};
}

// Reads an earlier run's manifest in outdir: the entries still valid for this plan are kept
// (same scene and format, image present); different arguments are an error unless --force.
void resumeFrom(const SweepArgs& args, const SweepPlan& plan, Manifest& manifest) {
  const std::string path = args.outdir + "/manifest.json";
  if (!fs::exists(path)) return;
  OrderedJson old;
  try {
    old = OrderedJson::parse(readFileBytes(path));
  } catch (const nlohmann::json::exception& e) {
    if (args.force) return;
    throw InputError(path + ": not a sweep manifest (" + e.what() + "); use --force to start over");
  }
  if (args.force) {
    // Frames of the earlier sweep that this one does not overwrite would be left over.
    if (old.contains("frames") && old["frames"].is_array())
      for (const OrderedJson& e : old["frames"])
        if (e.contains("index") && e["index"].is_number() && e["index"].get<size_t>() >= plan.frames.size() &&
            e.contains("file") && e["file"].is_string())
          fs::remove(args.outdir + "/" + e["file"].get<std::string>());
    return;
  }
  if (!old.contains("arguments") || old["arguments"] != manifest.arguments)
    throw InputError(args.outdir + " holds a sweep with other arguments (" +
                     (old.contains("arguments") ? old["arguments"].dump() : std::string("none")) +
                     "); use another -o or --force to redo it");
  for (const OrderedJson& e : old.value("frames", OrderedJson::array())) {
    const size_t i = e.value("index", plan.frames.size());
    if (i >= plan.frames.size() || e.value("scene_hash", "") != plan.frames[i].hash) continue;
    if (e.value("file", "") != frameName(i, plan.extension) || !fs::exists(args.outdir + "/" + e["file"].get<std::string>()))
      continue;
    manifest.entries[i] = e;
  }
}

// Temporary files of a run that was killed (writeFrame's and AtomicFile's names).
void removeStaleTemporaries(const std::string& outdir) {
  for (const auto& e : fs::directory_iterator(outdir)) {
    const std::string name = e.path().filename().string();
    const bool frameTemp = name.rfind(".frame_", 0) == 0 || name.rfind(".contact_sheet.tmp", 0) == 0;
    const bool manifestTemp = name.rfind("manifest.json.tmp", 0) == 0 || name.rfind("manifest.csv.tmp", 0) == 0;
    if ((frameTemp && name.find(".tmp") != std::string::npos) || manifestTemp) fs::remove(e.path());
  }
}

// Short labels for the contact sheet: the last part of each key, unless two keys share it.
std::vector<std::string> labelNames(const std::vector<std::string>& keys) {
  std::vector<std::string> names;
  for (const std::string& k : keys) names.push_back(k.substr(k.rfind('.') + 1));
  for (size_t i = 0; i < names.size(); ++i)
    if (std::count(names.begin(), names.end(), names[i]) > 1 || names[i].empty()) names[i] = keys[i];
  return names;
}

// What a rank hands back for a batch of frames it rendered.
struct BatchResult {
  std::vector<OrderedJson> entries;  // the frames' manifest entries, in batch order
  uint64_t stepCapRays = 0;
  size_t tables = 0;  // pre-integration tables rebuilt for the batch
};

OrderedJson resultJson(const BatchResult& r) {
  return {{"entries", r.entries}, {"step_cap_rays", r.stepCapRays}, {"tables", r.tables}};
}

BatchResult resultFromJson(const OrderedJson& j) {
  BatchResult r;
  for (const OrderedJson& e : j.at("entries")) r.entries.push_back(e);
  r.stepCapRays = j.at("step_cap_rays").get<uint64_t>();
  r.tables = j.at("tables").get<size_t>();
  return r;
}

// A rank's frames render on a scene it prepares on its first frame (a rank without frames
// loads nothing). follow, if set, is told the tiles done of a frame rendered alone.
BatchResult renderBatch(const SweepArgs& args, const SweepPlan& plan, const std::vector<size_t>& batch,
                        std::unique_ptr<PreparedScene>& prepared,
                        const std::function<void(size_t frame, int done, int tiles)>& follow) {
  BatchResult result;
  if (!prepared) prepared = prepareScene(plan.frames[batch[0]].scene);
  else result.tables += refreshTable(*prepared, plan.frames[batch[0]].scene);
  std::vector<RenderStats> stats(batch.size());
  auto renderOne = [&](size_t b) {
    const Combination& c = plan.frames[batch[b]];
    const std::string path = args.outdir + "/" + frameName(batch[b], plan.extension);
    const Camera camera = sceneCamera(c.scene, prepared->mesh);
    const RenderSettings settings = frameSettings(c.scene, prepared->mesh, path);
    Renderer::Progress progress;
    if (follow && batch.size() == 1) progress = [&](int done, int tiles) { follow(batch[b], done, tiles); };
    Frame frame = prepared->renderer->render(camera, settings, stats[b], progress);
    ImageMetadata meta;
    meta.sceneJson = sceneToJson(c.scene);
    writeFrame(path, frame, meta);
  };
  if (batch.size() == 1)
    renderOne(0);
  else
    tbb::parallel_for(size_t(0), batch.size(), renderOne);
  for (size_t b = 0; b < batch.size(); ++b) {
    const size_t f = batch[b];
    const Combination& c = plan.frames[f];
    OrderedJson values = OrderedJson::object();
    for (size_t k = 0; k < plan.keys.size(); ++k) values[plan.keys[k]] = valueJson(c.values[k]);
    const RenderStats& st = stats[b];
    result.entries.push_back({{"index", f},           {"file", frameName(f, plan.extension)}, {"values", values},
                              {"scene_hash", c.hash}, {"render_seconds", st.seconds},         {"rays", st.rays},
                              {"cell_steps", st.cellSteps}, {"iso_hits", st.isoHits},      {"line_pixels", st.pel.lines}});
    result.stepCapRays += st.stepCapRays;
  }
  return result;
}

// Why a sweep stopped: the exception of rank 0, or the exit code and message of another rank.
struct Failure {
  std::exception_ptr local;
  int code = 0;
  std::string message;
};

int exitCodeOf(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const InputError&) {
    return 2;
  } catch (...) {
    return 1;
  }
}

std::string messageOf(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::bad_alloc&) {
    return "out of memory";
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown error";
  }
}

// Rank 0's view of the frames while they render: it hands out the frames still to render,
// in frame order, in batches of up to --jobs consecutive frames that share a table, and takes
// the finished ones back: it rewrites the manifest after each batch, moves the progress bar
// and prints the --json lines. Under MPI, rank 0's render loop and the thread that serves
// the other ranks share it, hence the lock.
class FrameQueue {
 public:
  FrameQueue(const SweepArgs& args, const SweepPlan& plan, Manifest& manifest, ProgressBar& bar, size_t skipped)
      : args_(args), plan_(plan), manifest_(manifest), bar_(bar), toRender_(double(plan.frames.size() - skipped)) {}

  // The next batch; empty when every frame is handed out or the sweep failed.
  std::vector<size_t> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    const size_t n = plan_.frames.size();
    if (failure_) return {};
    while (next_ < n && !manifest_.entries[next_].is_null()) printJson(next_++, true);
    if (next_ >= n) return {};
    std::vector<size_t> batch{next_};
    for (size_t j = next_ + 1; j < n && int(batch.size()) < args_.jobs && manifest_.entries[j].is_null() &&
                               plan_.frames[j].tableKey == plan_.frames[next_].tableKey;
         ++j)
      batch.push_back(j);
    next_ = batch.back() + 1;
    return batch;
  }

  void finish(const BatchResult& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const OrderedJson& e : r.entries) manifest_.entries.at(e.at("index").get<size_t>()) = e;
    stepCapRays_ += r.stepCapRays;
    tables_ += r.tables;
    rendered_ += r.entries.size();
    manifest_.write(args_.outdir);
    const size_t last = r.entries.back()["index"].get<size_t>();
    bar_.update(double(rendered_) / toRender_, "frame " + std::to_string(last + 1) + "/" + std::to_string(plan_.frames.size()));
    for (const OrderedJson& e : r.entries) printJson(e["index"].get<size_t>(), false);
  }

  // The bar within a frame rendered alone.
  void follow(size_t frame, int done, int tiles) {
    std::lock_guard<std::mutex> lock(mutex_);
    bar_.update((double(rendered_) + double(done) / tiles) / toRender_,
                "frame " + std::to_string(frame + 1) + "/" + std::to_string(plan_.frames.size()));
  }

  // The first failure stops the handing out; later ones are dropped (one line is printed).
  void fail(Failure f) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!failure_) failure_ = std::move(f);
  }

  std::optional<Failure> failure() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }
  size_t rendered() const { return rendered_; }
  size_t tables() const { return tables_; }
  uint64_t stepCapRays() const { return stepCapRays_; }

 private:
  void printJson(size_t i, bool skipped) {
    if (!args_.json) return;
    OrderedJson line = manifest_.entries[i];
    line["skipped"] = skipped;
    bar_.clear();
    std::printf("%s\n", line.dump().c_str());
    std::fflush(stdout);
  }

  const SweepArgs& args_;
  const SweepPlan& plan_;
  Manifest& manifest_;
  ProgressBar& bar_;
  const double toRender_;
  mutable std::mutex mutex_;
  size_t next_ = 0, rendered_ = 0, tables_ = 0;
  uint64_t stepCapRays_ = 0;
  std::optional<Failure> failure_;
};

// Messages between the ranks of a sweep under MPI (JSON text).
enum Tag : int {
  kSetup = 1,    // rank 0 -> others: "0" when the sweep can start, else the exit code to leave with
  kRequest = 2,  // others -> rank 0: the previous batch's results and a request for the next,
                 // or {"error": message, "code": exit code} after which the rank asks no more
  kBatch = 3,    // rank 0 -> others: the frames of the next batch; [] for "no more"
  kFinal = 4,    // rank 0 -> others: the exit code of the sweep, once rank 0 is done
};

OrderedJson errorJson(const MpiWorld& world, const std::exception_ptr& e) {
  return {{"error", "rank " + std::to_string(world.rank()) + " on host " + world.host() + ": " + messageOf(e)},
          {"code", exitCodeOf(e)}};
}

// Rank 0, under MPI: serves the other ranks' requests from the queue until each was told
// "no more" or reported an error. It sleeps between polls, so it costs rank 0's renderer
// almost nothing.
void serveRanks(const MpiWorld& world, FrameQueue& queue) {
  int active = world.size() - 1;
  auto pause = std::chrono::microseconds(20);
  while (active > 0) {
    int from = 0;
    std::string text;
    if (!world.tryReceive(kRequest, from, text)) {
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::microseconds(1000));
      continue;
    }
    pause = std::chrono::microseconds(20);
    const OrderedJson msg = OrderedJson::parse(text);
    if (msg.contains("error")) {
      queue.fail(Failure{nullptr, msg["code"].get<int>(), msg["error"].get<std::string>()});
      --active;
      continue;
    }
    std::vector<size_t> batch;  // none once the sweep failed
    try {
      if (!msg["entries"].empty()) queue.finish(resultFromJson(msg));
      batch = queue.take();
    } catch (...) {
      queue.fail(Failure{std::current_exception(), 0, ""});
    }
    world.send(from, kBatch, OrderedJson(batch).dump());
    if (batch.empty()) --active;
  }
}

// A rank other than 0: renders what rank 0 hands out; returns the sweep's exit code (rank 0
// prints the message).
int runOtherRank(const SweepArgs& args, const MpiWorld& world) {
  // Planned here too (every rank needs the frames' scenes) while rank 0 plans and locks.
  SweepPlan plan;
  std::exception_ptr planError;
  try {
    plan = planSweep(args);
  } catch (...) {
    planError = std::current_exception();
  }
  const int setup = std::stoi(world.receive(0, kSetup));
  if (setup != 0) return setup;  // rank 0 failed, and says why
  if (planError) {
    world.send(0, kRequest, errorJson(world, planError).dump());
  } else {
    std::unique_ptr<tbb::global_control> threads = args.limitThreads();
    std::unique_ptr<PreparedScene> prepared;
    OrderedJson request = resultJson(BatchResult());
    for (;;) {
      world.send(0, kRequest, request.dump());
      const std::vector<size_t> batch = OrderedJson::parse(world.receive(0, kBatch)).get<std::vector<size_t>>();
      if (batch.empty()) break;
      try {
        request = resultJson(renderBatch(args, plan, batch, prepared, nullptr));
      } catch (...) {
        world.send(0, kRequest, errorJson(world, std::current_exception()).dump());
        break;
      }
    }
  }
  return std::stoi(world.receive(0, kFinal));
}

// Rank 0 (the only one without MPI): plans, locks the folder, reads the earlier manifest,
// renders with the others, writes the manifest and the contact sheet, and reports.
void runRankZero(const SweepArgs& args, const MpiWorld& world) {
  Timer total;
  auto tellOthers = [&](int tag, int code) {
    for (int r = 1; r < world.size(); ++r) world.send(r, tag, std::to_string(code));
  };
  SweepPlan plan;
  std::unique_ptr<FolderLock> lock;
  Manifest manifest;
  try {
    plan = planSweep(args);
    std::error_code ec;
    fs::create_directories(args.outdir, ec);
    if (ec || !fs::is_directory(args.outdir))
      throw InputError(args.outdir + ": cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
    // Before anything in the folder is touched: another sweep's temporaries are its own.
    lock = std::make_unique<FolderLock>(args.outdir, world.host());
    removeStaleTemporaries(args.outdir);
    manifest.arguments = argumentsJson(args, plan);
    manifest.keys = plan.keys;
    manifest.frameCount = plan.frames.size();
    manifest.entries.assign(plan.frames.size(), OrderedJson());
    resumeFrom(args, plan, manifest);
  } catch (...) {
    tellOthers(kSetup, exitCodeOf(std::current_exception()));
    throw;
  }
  tellOthers(kSetup, 0);

  const size_t n = plan.frames.size();
  const size_t skipped = size_t(std::count_if(manifest.entries.begin(), manifest.entries.end(),
                                              [](const OrderedJson& e) { return !e.is_null(); }));
  ProgressBar bar("sweep", !args.quiet);
  FrameQueue queue(args, plan, manifest, bar, skipped);
  std::string sheetNote;
  const std::string sheet = args.outdir + "/contact_sheet.png";
  try {
    std::unique_ptr<tbb::global_control> threads = args.limitThreads();
    std::thread server;
    if (world.size() > 1) server = std::thread([&] { serveRanks(world, queue); });
    std::unique_ptr<PreparedScene> prepared;
    std::function<void(size_t, int, int)> follow;
    if (bar.enabled()) follow = [&](size_t frame, int done, int tiles) { queue.follow(frame, done, tiles); };
    for (;;) {
      try {
        const std::vector<size_t> batch = queue.take();
        if (batch.empty()) break;
        queue.finish(renderBatch(args, plan, batch, prepared, follow));
      } catch (...) {
        queue.fail(Failure{std::current_exception(), 0, ""});
      }
    }
    if (server.joinable()) server.join();
    bar.clear();
    if (!queue.failure() && (queue.rendered() > 0 || !fs::exists(sheet))) {
      std::vector<SheetTile> tiles;
      const std::vector<std::string> names = labelNames(plan.keys);
      for (size_t i = 0; i < n; ++i) {
        SheetTile t{args.outdir + "/" + frameName(i, plan.extension), {}};
        for (size_t k = 0; k < names.size(); ++k) t.label.push_back(names[k] + "=" + plan.frames[i].values[k]);
        tiles.push_back(std::move(t));
      }
      sheetNote = writeContactSheet(sheet, tiles, plan.columns);
    }
  } catch (...) {
    queue.fail(Failure{std::current_exception(), 0, ""});
  }
  const std::optional<Failure> failure = queue.failure();
  const int code = !failure ? (queue.stepCapRays() ? 1 : 0) : failure->local ? exitCodeOf(failure->local) : failure->code;
  tellOthers(kFinal, code);
  if (failure) {
    if (failure->local) std::rethrow_exception(failure->local);
    if (failure->code == 2) throw InputError(failure->message);
    throw Error(failure->message);
  }
  if (!sheetNote.empty()) std::fprintf(stderr, "photic: warning: %s: %s\n", sheet.c_str(), sheetNote.c_str());
  if (!args.quiet && !args.json) {
    const std::string ranks = world.size() > 1 ? " on " + std::to_string(world.size()) + " ranks" : "";
    std::printf("swept %zu frames into %s (%zu rendered%s, %zu already done; %zu table rebuilds) in %.2f s\n", n,
                args.outdir.c_str(), queue.rendered(), ranks.c_str(), skipped, queue.tables(), total.seconds());
  }
  if (queue.stepCapRays()) {
    std::fprintf(stderr, "photic: internal error: %llu rays hit the step cap in the sweep (replay a frame with photic render --pixel)\n",
                 (unsigned long long)queue.stepCapRays());
    setExitCode(1);
  }
}

// Every rank returns here; rank 0 throws the sweep's error, the others return its exit code.
int runSweep(const SweepArgs& args) {
  MpiWorld world;
  if (world.rank() != 0) return runOtherRank(args, world);
  runRankZero(args, world);
  return 0;
}

}  // namespace

void addSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Render a scene for many values of some keys, with a manifest and a contact sheet");
  addSceneOptions(cmd, *args, "in every frame");
  cmd->add_option("-o,--output", args->outdir, "Output folder (frames, manifest.json, manifest.csv, contact_sheet.png)")
      ->required();
  cmd->add_option("--vary", args->varies,
                  "KEY=VALUES: a list 1,4,8 or a range 0.3:0.9:0.15; several give their product, the first slowest");
  cmd->add_option("--table", args->table, "CSV of combinations: a header of keys, one row of values per frame");
  cmd->add_option("--format", args->format, "Frame format: png, exr, ... (default: output.file's extension, else png)");
  cmd->add_option("--jobs", args->jobs, "Frames rendered at once, each over all threads (default 2)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success, no progress bar");
  cmd->add_flag("--json", args->json, "Print one JSON line per frame (its manifest entry)");
  cmd->add_flag("--force", args->force, "Redo every frame, even with another sweep's results in the folder");
  cmd->footer("Under mpirun -np N the ranks share the frames; rank 0 writes the manifest and the contact sheet.\n"
              "One sweep at a time per folder (a lock); see the README, \"Sweeps\".");
  cmd->callback([args] {
    // A rank other than 0 leaves quietly with the sweep's exit code: rank 0 says why.
    if (const int code = runSweep(*args)) std::exit(code);
  });
}

}  // namespace photic::cli
