#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/file_io.h"
#include "render/image_output.h"
#include "test_support.h"

extern char** environ;

namespace photic {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// A 12^3 grid with a tangle and lines on it: a frame in a few milliseconds.
const char* kScene = R"({
  "mesh": {"grid": {"points": [12, 12, 12], "fields": ["tangle"]}},
  "transfer_function": {"colormap": "viridis", "opacity": [[-0.6, 0.0], [1.0, 2.0]]},
  "isosurfaces": [{"value": 0.0, "color": [0.9, 0.8, 0.7], "pel": {"enabled": true, "epsilon": 0.005}}],
  "image": {"width": 48, "height": 48}
})";

std::string writeScene(const std::string& dir) { return test::writeTextFile(dir + "/scene.json", kScene); }

Json manifest(const std::string& outdir) { return Json::parse(readFileBytes(outdir + "/manifest.json")); }

// The manifest without the render times, which differ from run to run.
std::string withoutTimes(const std::string& outdir) {
  Json j = manifest(outdir);
  for (Json& f : j["frames"]) f.erase("render_seconds");
  std::string csv, line;
  std::istringstream in(readFileBytes(outdir + "/manifest.csv"));
  size_t column = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (column == 0)
      column = size_t(std::find(cells.begin(), cells.end(), "render_seconds") - cells.begin());
    if (column < cells.size()) cells.erase(cells.begin() + long(column));
    for (const std::string& c : cells) csv += c + ",";
    csv += "\n";
  }
  return j.dump(2) + csv;
}

std::map<std::string, std::string> frameBytes(const std::string& outdir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(outdir))
    if (e.path().filename().string().rfind("frame_", 0) == 0) files[e.path().filename().string()] = readFileBytes(e.path().string());
  return files;
}

// Starts a program (argv[0]) without waiting for it; extraEnv: NAME=VALUE added to the environment.
pid_t spawn(std::vector<std::string> argv, std::vector<std::string> extraEnv = {}) {
  std::vector<char*> cargv, cenv;
  for (std::string& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  for (char** e = environ; *e; ++e) cenv.push_back(*e);
  for (std::string& e : extraEnv) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, cargv[0], nullptr, nullptr, cargv.data(), cenv.data()), 0) << argv[0];
  return pid;
}

int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// Waits until the sweep in outdir has finished some frames but not all (up to 10 s); false
// if it finished first.
bool waitMidway(const std::string& outdir, size_t frames) {
  for (int i = 0; i < 20000; ++i) {
    if (fs::exists(outdir + "/manifest.json")) {
      try {
        const size_t done = manifest(outdir)["frames"].size();
        if (done >= frames) return false;
        if (done >= 1) return true;
      } catch (const std::exception&) {
        ADD_FAILURE() << "a manifest that does not parse";
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return false;
}

// Every file in the folder (names starting with a dot too) and its bytes.
std::map<std::string, std::string> folderBytes(const std::string& outdir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(outdir)) files[e.path().filename().string()] = readFileBytes(e.path().string());
  return files;
}

const std::string kLockFile = ".photic-sweep.lock";

// The 16 frames of the kill and lock tests: long enough (about 1.5 s) to be caught midway.
std::vector<std::string> slowSweep(const std::string& scene, const std::string& out) {
  return {test::photicBinary(), "sweep", scene, "--vary", "isosurfaces.0.pel.alpha=1,2,4,8", "--vary", "camera.azimuth=0:60:20",
          "--size", "96x96", "--threads", "1", "-q", "-o", out};
}

bool anyTemporary(const std::string& outdir) {
  for (const auto& e : fs::directory_iterator(outdir))
    if (e.path().filename().string()[0] == '.') return true;
  return false;
}

const std::string kAlphaBeta = " --vary isosurfaces.0.pel.alpha=1,4 --vary isosurfaces.0.pel.beta=1:3:1";

TEST(SweepCli, CartesianProductManifestAndContactSheet) {
  const std::string dir = test::tempDir("sweep_product"), scene = writeScene(dir), out = dir + "/out";
  auto r = test::runPhotic("sweep " + scene + kAlphaBeta + " -o " + out + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Json m = manifest(out);
  ASSERT_EQ(m["frames"].size(), 6u);
  EXPECT_EQ(m["frame_count"], 6);
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_EQ(m["keys"], Json({"isosurfaces.0.pel.alpha", "isosurfaces.0.pel.beta"}));
  // The first --vary varies slowest.
  const double expected[6][2] = {{1, 1}, {1, 2}, {1, 3}, {4, 1}, {4, 2}, {4, 3}};
  for (size_t i = 0; i < 6; ++i) {
    const Json& f = m["frames"][i];
    EXPECT_EQ(f["index"], i);
    EXPECT_EQ(f["values"]["isosurfaces.0.pel.alpha"].get<double>(), expected[i][0]);
    EXPECT_EQ(f["values"]["isosurfaces.0.pel.beta"].get<double>(), expected[i][1]);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.png", i);
    EXPECT_EQ(f["file"], name);
    EXPECT_TRUE(fs::exists(out + "/" + name));
    EXPECT_EQ(f["rays"], 48 * 48);
    EXPECT_GT(f["cell_steps"].get<int>(), 0);
    EXPECT_GT(f["iso_hits"].get<int>(), 0);
    EXPECT_GT(f["line_pixels"].get<int>(), 0);
    EXPECT_GE(f["render_seconds"].get<double>(), 0.0);
  }
  // One JSON line per frame on stdout, and a CSV with a header and one row per frame.
  std::istringstream lines(r.out);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) EXPECT_EQ(Json::parse(line)["index"], count);
  EXPECT_EQ(count, 6);
  const std::string csv = readFileBytes(out + "/manifest.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "index,file,isosurfaces.0.pel.alpha,isosurfaces.0.pel.beta,render_seconds,rays,cell_steps,iso_hits,line_pixels");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_NE(csv.find("\n4,frame_0004.png,4,2,"), std::string::npos);
  // Contact sheet: columns = the values of the last --vary, two rows.
  ImageData sheet = readImage(out + "/contact_sheet.png");
  EXPECT_EQ(sheet.width % 3, 0);
  EXPECT_GT(sheet.width, 3 * 48);
  EXPECT_GT(sheet.height, 2 * 48);
  EXPECT_FALSE(anyTemporary(out));
}

TEST(SweepCli, RangesListsAndTables) {
  const std::string dir = test::tempDir("sweep_ranges"), scene = writeScene(dir);
  auto values = [&](const std::string& vary) {
    auto r = test::runPhotic("sweep -q " + scene + " --size 8x8 --vary " + vary + " -o " + dir + "/r --force");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::vector<std::string> v;
    const Json m = manifest(dir + "/r");
    for (const Json& f : m["frames"]) v.push_back(f["values"].begin()->dump());
    return v;
  };
  // Inclusive end within rounding (0.3 + 4 * 0.15 is a little above 0.9).
  EXPECT_EQ(values("camera.azimuth=0.3:0.9:0.15"), (std::vector<std::string>{"0.3", "0.45", "0.6", "0.75", "0.9"}));
  EXPECT_EQ(values("camera.azimuth=30:10:-10"), (std::vector<std::string>{"30", "20", "10"}));
  EXPECT_EQ(values("image.background=[0,0,0,1],[1,1,1,1]"), (std::vector<std::string>{"[0,0,0,1]", "[1,1,1,1]"}));
  for (const char* bad : {"camera.azimuth=0:1:-1", "camera.azimuth=0:1:0", "camera.azimuth=1,,2", "camera.azimuth"}) {
    auto r = test::runPhotic("sweep " + scene + " --vary " + bad + " -o " + dir + "/bad");
    EXPECT_EQ(r.exitCode, 2) << bad;
    EXPECT_NE(r.err.find("--vary"), std::string::npos) << r.err;
  }
  // A table of explicit combinations; a row of the wrong length names the file and line.
  test::writeTextFile(dir + "/combos.csv", "isosurfaces.0.pel.alpha,camera.azimuth\n1,10\n4,20\n8,\"30\"\n");
  auto r = test::runPhotic("sweep -q " + scene + " --size 8x8 --table " + dir + "/combos.csv -o " + dir + "/t");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Json m = manifest(dir + "/t");
  ASSERT_EQ(m["frames"].size(), 3u);
  EXPECT_EQ(m["frames"][2]["values"]["isosurfaces.0.pel.alpha"], 8);
  EXPECT_EQ(m["frames"][2]["values"]["camera.azimuth"], 30);
  test::writeTextFile(dir + "/short.csv", "isosurfaces.0.pel.alpha,camera.azimuth\n1,10\n4\n");
  r = test::runPhotic("sweep " + scene + " --table " + dir + "/short.csv -o " + dir + "/t2");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("short.csv:3:"), std::string::npos) << r.err;
}

TEST(SweepCli, BadKeyOrValueOrMeshChangeExits2BeforeAnyFrame) {
  const std::string dir = test::tempDir("sweep_bad"), scene = writeScene(dir);
  const std::pair<const char*, const char*> cases[] = {
      {"--vary isosurfaces.0.pel.alpah=1,4", "did you mean 'alpha'"},
      {"--vary isosurfaces.0.pel.alpha=1,4,x", "expected a number"},
      {"--vary isosurfaces.0.pel.alpha=1,4 --vary camera.fov=30,400", "camera.fov"},
      {"--vary mesh.grid.points=[8,8,8],[12,12,12]", "changes the mesh"},
      {"", "nothing to sweep"}};
  for (const auto& [flags, message] : cases) {
    const std::string out = dir + "/out";
    auto r = test::runPhotic("sweep " + scene + " " + flags + " -o " + out);
    EXPECT_EQ(r.exitCode, 2) << flags;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << flags;  // nothing rendered, nothing created
  }
}

TEST(SweepCli, ResumeSkipsFinishedFramesAndForceRedoes) {
  const std::string dir = test::tempDir("sweep_resume"), scene = writeScene(dir), out = dir + "/out";
  const std::string cmd = "sweep -q " + scene + kAlphaBeta + " -o " + out;
  ASSERT_EQ(test::runPhotic(cmd).exitCode, 0);
  const std::string before = readFileBytes(out + "/manifest.json");
  std::map<std::string, fs::file_time_type> times;
  for (const auto& [name, bytes] : frameBytes(out)) times[name] = fs::last_write_time(out + "/" + name);
  ASSERT_EQ(times.size(), 6u);

  auto r = test::runPhotic("sweep " + scene + kAlphaBeta + " -o " + out + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readFileBytes(out + "/manifest.json"), before);
  for (const auto& [name, t] : times) EXPECT_EQ(fs::last_write_time(out + "/" + name), t) << name;
  EXPECT_NE(r.out.find("\"skipped\":true"), std::string::npos);
  EXPECT_EQ(r.out.find("\"skipped\":false"), std::string::npos);

  // A lost frame is redone, and only it.
  fs::remove(out + "/frame_0002.png");
  ASSERT_EQ(test::runPhotic(cmd).exitCode, 0);
  EXPECT_TRUE(fs::exists(out + "/frame_0002.png"));
  EXPECT_EQ(fs::last_write_time(out + "/frame_0001.png"), times["frame_0001.png"]);

  // Other arguments on the same folder: an error, unless --force.
  r = test::runPhotic("sweep " + scene + " --vary isosurfaces.0.pel.alpha=2 -o " + out);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  const auto bytes = frameBytes(out);
  ASSERT_EQ(test::runPhotic(cmd + " --force --jobs 1").exitCode, 0);
  for (const auto& [name, t] : times) EXPECT_GT(fs::last_write_time(out + "/" + name), t) << name;
  EXPECT_EQ(frameBytes(out), bytes);  // one frame at a time or two at once (the default): the same frames
  r = test::runPhotic("sweep -q " + scene + " --vary isosurfaces.0.pel.alpha=2 -o " + out + " --force");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(frameBytes(out).size(), 1u);  // the earlier sweep's other frames are gone
}

TEST(SweepCli, KilledSweepRestartedEqualsUninterruptedRun) {
  const std::string dir = test::tempDir("sweep_kill"), scene = writeScene(dir);
  const std::string reference = dir + "/reference", killed = dir + "/killed";
  ASSERT_EQ(waitExit(spawn(slowSweep(scene, reference))), 0);

  // Kill it once the manifest lists a frame and before it lists all: in the middle of a frame.
  pid_t pid = spawn(slowSweep(scene, killed));
  const bool midway = waitMidway(killed, 16);
  kill(pid, SIGKILL);
  const int status = waitExit(pid);
  ASSERT_TRUE(midway) << "the sweep finished before it could be killed";
  ASSERT_TRUE(WIFSIGNALED(status));
  const size_t doneWhenKilled = manifest(killed)["frames"].size();
  EXPECT_LT(doneWhenKilled, 16u);
  // The killed sweep's lock file stays behind; the kernel has dropped its flock.
  EXPECT_TRUE(fs::exists(killed + "/" + kLockFile));

  ASSERT_EQ(waitExit(spawn(slowSweep(scene, killed))), 0);
  EXPECT_EQ(withoutTimes(killed), withoutTimes(reference));
  EXPECT_EQ(frameBytes(killed), frameBytes(reference));
  EXPECT_EQ(frameBytes(killed).size(), 16u);
  EXPECT_FALSE(anyTemporary(killed));  // the lock file too is gone
}

TEST(SweepCli, SecondSweepOnABusyFolderIsRefusedAndWritesNothing) {
  const std::string dir = test::tempDir("sweep_lock"), scene = writeScene(dir);
  const std::string reference = dir + "/reference", busy = dir + "/busy";
  ASSERT_EQ(waitExit(spawn(slowSweep(scene, reference))), 0);

  // The first sweep is stopped midway (SIGSTOP) while it holds the folder's lock.
  const pid_t pid = spawn(slowSweep(scene, busy));
  const bool midway = waitMidway(busy, 16);
  kill(pid, SIGSTOP);
  if (midway) {
    const auto before = folderBytes(busy);
    EXPECT_NE(before.at(kLockFile).find("pid " + std::to_string(pid) + " on host "), std::string::npos) << before.at(kLockFile);
    // The same command, and one that would delete and redo frames (--force, other arguments).
    std::string same;
    for (size_t i = 1; i < slowSweep(scene, busy).size(); ++i) same += slowSweep(scene, busy)[i] + " ";
    for (const std::string& flags : {same, "sweep -q " + scene + " --vary isosurfaces.0.pel.alpha=2 --force -o " + busy}) {
      auto r = test::runPhotic(flags);
      EXPECT_EQ(r.exitCode, 2) << flags;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_NE(r.err.find(busy + ": another photic sweep is writing this folder (pid " + std::to_string(pid) + " on host "),
                std::string::npos)
          << r.err;
    }
    EXPECT_EQ(folderBytes(busy), before);  // nothing written, nothing removed
  }
  kill(pid, SIGCONT);
  ASSERT_TRUE(midway) << "the sweep finished before it could be stopped";
  ASSERT_EQ(waitExit(pid), 0);
  EXPECT_EQ(withoutTimes(busy), withoutTimes(reference));
  EXPECT_EQ(frameBytes(busy), frameBytes(reference));
  EXPECT_FALSE(anyTemporary(busy));
}

TEST(SweepCli, FramesEqualRenderOfTheSameParameters) {
  const std::string dir = test::tempDir("sweep_render"), scene = writeScene(dir);
  for (const char* format : {"png", "exr"}) {
    const std::string out = dir + "/" + format;
    auto r = test::runPhotic("sweep -q " + scene + " --vary isosurfaces.0.pel.alpha=1,8 --vary transfer_function.colormap=viridis,magma"
                             " --format " + format + " -o " + out);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // Frame 3 has alpha 8 and a transfer function (magma) that is not the first frame's.
    const std::string single = dir + "/single." + format;
    r = test::runPhotic("render -q " + scene + " --set isosurfaces.0.pel.alpha=8 --set transfer_function.colormap=magma -o " +
                        single);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ImageData a = readImage(out + "/frame_0003." + format), b = readImage(single);
    ASSERT_EQ(a.channels, b.channels);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    // Bit for bit (memcmp: the EXR's line strengths hold NaN where the test did not run).
    EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0) << format;
    EXPECT_EQ(a.sceneJson, b.sceneJson);
  }
}

#ifdef PHOTIC_MPIEXEC
// 2 ranks on this 2-core machine. OpenMPI refuses to run as root (CI containers) without
// these two variables; --oversubscribe lets 2 ranks start where fewer cores are free.
const std::vector<std::string> kMpiEnv = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"};
const std::vector<std::string> kMpiRun = {PHOTIC_MPIEXEC, "--oversubscribe", "-np", "2"};

test::RunResult mpiSweep(const std::string& flags) {
  std::string cmd;
  for (const std::string& s : kMpiEnv) cmd += s + " ";
  for (const std::string& s : kMpiRun) cmd += s + " ";
  return test::runCommand(cmd + test::photicBinary() + " sweep " + flags);
}

size_t linesStartingWith(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  size_t count = 0;
  for (std::string line; std::getline(in, line);) count += line.rfind(prefix, 0) == 0;
  return count;
}

// Three axes, the last one the transfer function: ranks rebuild tables in their own order.
const std::string kThreeAxes = kAlphaBeta + " --vary transfer_function.colormap=viridis,magma";

TEST(SweepMpi, TwoRanksGiveTheSameFramesManifestAndSheetAsOneProcess) {
  const std::string dir = test::tempDir("sweep_mpi"), scene = writeScene(dir);
  const std::string single = dir + "/single", two = dir + "/two";
  ASSERT_EQ(test::runPhotic("sweep -q " + scene + kThreeAxes + " -o " + single).exitCode, 0);
  auto r = mpiSweep(scene + kThreeAxes + " -o " + two + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // One JSON line per frame, from rank 0 alone, in the order the frames finished.
  std::istringstream lines(r.out);
  std::set<size_t> indices;
  for (std::string line; std::getline(lines, line);) {
    const Json j = Json::parse(line);
    EXPECT_FALSE(j["skipped"].get<bool>());
    EXPECT_TRUE(indices.insert(j["index"].get<size_t>()).second) << line;
  }
  EXPECT_EQ(indices.size(), 12u);
  EXPECT_EQ(frameBytes(two).size(), 12u);
  EXPECT_EQ(frameBytes(two), frameBytes(single));
  EXPECT_EQ(readFileBytes(two + "/contact_sheet.png"), readFileBytes(single + "/contact_sheet.png"));
  EXPECT_EQ(withoutTimes(two), withoutTimes(single));
  EXPECT_FALSE(anyTemporary(two));
}

TEST(SweepMpi, KilledRunRestartedUnderMpiEqualsOneProcess) {
  const std::string dir = test::tempDir("sweep_mpi_kill"), scene = writeScene(dir);
  const std::string reference = dir + "/reference", killed = dir + "/killed";
  ASSERT_EQ(waitExit(spawn(slowSweep(scene, reference))), 0);

  std::vector<std::string> argv = kMpiRun;
  for (const std::string& a : slowSweep(scene, killed)) argv.push_back(a);
  const pid_t mpirun = spawn(argv, kMpiEnv);
  const bool midway = waitMidway(killed, 16);
  // As a batch system ends a job: every process of it. The ranks are mpirun's children.
  std::vector<pid_t> ranks;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos) continue;
    std::istringstream fields(stat.substr(paren + 1));
    std::string state;
    pid_t parent = 0;
    if (fields >> state >> parent && parent == mpirun) ranks.push_back(pid_t(std::stol(name)));
  }
  for (pid_t p : ranks) kill(p, SIGKILL);
  kill(mpirun, SIGKILL);
  waitExit(mpirun);
  ASSERT_TRUE(midway) << "the sweep finished before it could be killed";
  EXPECT_EQ(ranks.size(), 2u);
  for (pid_t p : ranks)  // gone, or a zombie that writes nothing
    for (int i = 0; i < 2000 && kill(p, 0) == 0; ++i) {
      std::ifstream in("/proc/" + std::to_string(p) + "/stat");
      std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (stat.find(") Z") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  EXPECT_LT(manifest(killed)["frames"].size(), 16u);

  std::string flags;  // the same sweep, but not -q
  for (size_t i = 2; i < slowSweep(scene, killed).size(); ++i)
    if (slowSweep(scene, killed)[i] != "-q") flags += slowSweep(scene, killed)[i] + " ";
  auto r = mpiSweep(flags);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // One summary line, from rank 0.
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("swept 16 frames into " + killed), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" rendered on 2 ranks, "), std::string::npos) << r.out;
  EXPECT_EQ(withoutTimes(killed), withoutTimes(reference));
  EXPECT_EQ(frameBytes(killed), frameBytes(reference));
  EXPECT_FALSE(anyTemporary(killed));
}

TEST(SweepMpi, AnErrorOnOneRankEndsAllRanksWithOneLine) {
  const std::string dir = test::tempDir("sweep_mpi_error"), scene = writeScene(dir);
  // Bad input: every rank finds it; rank 0 says it, nothing is created.
  auto r = mpiSweep(scene + " --vary isosurfaces.0.pel.alpah=1,4 -o " + dir + "/bad");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(linesStartingWith(r.err, "photic:"), 1u) << r.err;
  EXPECT_NE(r.err.find("did you mean 'alpha'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/bad"));
  // A frame that cannot be written (a folder has its name), on whichever rank renders it.
  const std::string out = dir + "/frame_fails";
  fs::create_directories(out + "/frame_0003.png");
  r = mpiSweep(scene + " --vary isosurfaces.0.pel.alpha=1,2,3,4,5,6 -o " + out);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(linesStartingWith(r.err, "photic:"), 1u) << r.err;
  EXPECT_NE(r.err.find(out + "/frame_0003.png: "), std::string::npos) << r.err;
  EXPECT_FALSE(manifest(out)["complete"].get<bool>());
}
#endif

}  // namespace
}  // namespace photic
