// Format detection and dispatch: by the first bytes of the file, then by its extension.
#include "mesh/io/mesh_io.h"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace photic {

namespace fs = std::filesystem;

const char* formatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::VtkLegacy:
      return "VTK legacy";
    case MeshFormat::Vtu:
      return "VTK XML unstructured grid";
    case MeshFormat::Gmsh:
      return "Gmsh";
    case MeshFormat::TetGen:
      return "TetGen";
    case MeshFormat::Off:
      return "OFF";
    case MeshFormat::Plot3d:
      return "PLOT3D";
    case MeshFormat::PhoticBinary:
      return "photic binary";
    case MeshFormat::Unknown:
      break;
  }
  return "unknown";
}

namespace {

constexpr const char* kSupported =
    "VTK legacy (.vtk), VTK XML unstructured grid (.vtu), Gmsh (.msh), TetGen (.node/.ele, .pts/.tet), "
    "OFF tets (.off), PLOT3D grid + q file (.bin/.xyz/.x/.g/.p3d), photic binary (.ptm)";

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool startsWithNoCase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

// The first bytes of the file, or "" when it cannot be read (missing, directory...).
std::string readPrefix(const std::string& path, size_t n) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "";
  std::string data(n, '\0');
  data.resize(std::fread(data.data(), 1, n, f));
  std::fclose(f);
  return data;
}

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// The OFF header by content: after blank and '#' lines, an "OFF" keyword or a line of
// exactly two non-negative integers ("nverts ntets").
bool looksLikeOff(std::string_view d) {
  size_t p = 0;
  while (p < d.size()) {
    size_t end = d.find('\n', p);
    bool complete = end != std::string_view::npos;
    std::string_view line = d.substr(p, complete ? end - p : std::string_view::npos);
    p = complete ? end + 1 : d.size();
    size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    std::vector<std::string_view> tokens;
    for (size_t i = 0; i < line.size();) {
      while (i < line.size() && isBlank(line[i])) ++i;
      size_t start = i;
      while (i < line.size() && !isBlank(line[i])) ++i;
      if (i > start) tokens.push_back(line.substr(start, i - start));
    }
    if (tokens.empty()) {
      if (!complete) return false;
      continue;
    }
    // A truncated prefix could cut the line short; a short file ends without newline.
    if (!complete && d.size() >= 4096) return false;
    if (startsWithNoCase(tokens[0], "OFF") && tokens[0].size() == 3) return true;
    if (tokens.size() != 2) return false;
    for (std::string_view t : tokens)
      for (char c : t)
        if (c < '0' || c > '9') return false;
    return true;
  }
  return false;
}

MeshFormat byExtension(const std::string& path) {
  std::string ext = lower(fs::path(path).extension().string());
  if (ext == ".vtk") return MeshFormat::VtkLegacy;
  if (ext == ".vtu") return MeshFormat::Vtu;
  if (ext == ".msh") return MeshFormat::Gmsh;
  if (ext == ".node" || ext == ".ele" || ext == ".pts" || ext == ".tet") return MeshFormat::TetGen;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".bin" || ext == ".xyz" || ext == ".x" || ext == ".g" || ext == ".p3d")
    return MeshFormat::Plot3d;
  if (ext == ".ptm") return MeshFormat::PhoticBinary;
  return MeshFormat::Unknown;
}

// A TetGen stem ("mesh" for mesh.node + mesh.ele, "torso" for torso.pts + torso.tet).
bool isTetGenStem(const std::string& path) {
  std::error_code ec;
  for (const char* ext : {".node", ".ele", ".pts", ".tet"})
    if (fs::is_regular_file(path + ext, ec)) return true;
  return false;
}

// bluntfinxyz.bin -> bluntfinq.bin (the last "xyz" of the file name, keeping its case);
// else grid.x / grid.g -> grid.q. Empty when no rule applies.
std::string guessSolution(const std::string& gridPath) {
  fs::path p(gridPath);
  std::string name = p.filename().string();
  std::string low = lower(name);
  size_t at = low.rfind("xyz");
  if (at != std::string::npos) {
    // (Concatenation, not string::replace: GCC 12 warns falsely about replace, -Wrestrict.)
    name = name.substr(0, at) + (name[at] == 'X' ? "Q" : "q") + name.substr(at + 3);
    return (p.parent_path() / name).string();
  }
  std::string ext = lower(p.extension().string());
  if (ext == ".x" || ext == ".g") return fs::path(p).replace_extension(".q").string();
  return "";
}

}  // namespace

MeshFormat detectFormat(const std::string& path) {
  std::string head = readPrefix(path, 4096);
  std::string_view d = head;
  if (d.substr(0, 3) == "\xEF\xBB\xBF") d.remove_prefix(3);  // UTF-8 byte order mark
  if (d.substr(0, 8) == "PHOTICTM") return MeshFormat::PhoticBinary;
  std::string_view text = d;
  while (!text.empty() && (isBlank(text[0]) || text[0] == '\n')) text.remove_prefix(1);
  if (startsWithNoCase(text, "# vtk DataFile")) return MeshFormat::VtkLegacy;
  if (startsWithNoCase(text, "<?xml") || startsWithNoCase(text, "<VTKFile")) return MeshFormat::Vtu;
  if (text.substr(0, 11) == "$MeshFormat") return MeshFormat::Gmsh;
  MeshFormat ext = byExtension(path);
  // TetGen's .ele ("ntets 4") and a short .node header ("npoints 3") are two integers too.
  if (looksLikeOff(d) && ext != MeshFormat::TetGen) return MeshFormat::Off;
  if (ext != MeshFormat::Unknown) return ext;
  if (head.empty() && !fs::exists(path) && isTetGenStem(path)) return MeshFormat::TetGen;
  return MeshFormat::Unknown;
}

RawMesh readMesh(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError::inFile(path, "is a directory, expected a mesh file");
  bool exists = fs::exists(path, ec);
  if (!exists && !isTetGenStem(path)) throw InputError::inFile(path, "cannot open: no such file");
  if (exists) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw InputError::inFile(path, std::string("cannot open: ") + std::strerror(errno));
    std::fclose(f);
  }
  MeshFormat format = detectFormat(path);
  switch (format) {
    case MeshFormat::VtkLegacy:
      return readVtkLegacy(path);
    case MeshFormat::Vtu:
      return readVtu(path);
    case MeshFormat::Gmsh:
      return readGmsh(path);
    case MeshFormat::TetGen:
      return readTetGen(path);
    case MeshFormat::Off:
      return readOff(path);
    case MeshFormat::Plot3d: {
      std::string solution = options.plot3dSolution;
      if (solution.empty()) {
        solution = guessSolution(path);
        if (solution.empty())
          throw InputError::inFile(path,
                                   "PLOT3D grid without a solution (q) file: cannot guess its name (no "
                                   "'xyz' in the file name); name it with --solution");
        if (!fs::is_regular_file(solution, ec))
          throw InputError::inFile(path,
                                   "PLOT3D grid without its solution (q) file: looked for '" + solution +
                                       "' (the grid name with " +
                                       (lower(path).find("xyz") != std::string::npos ? "'xyz' replaced by 'q'"
                                                                                     : "the extension .q") +
                                       "), which does not exist; name the q file with --solution");
      }
      return readPlot3d(path, solution);
    }
    case MeshFormat::PhoticBinary:
      // An Error, not an InputError: the caller should have routed it (loadMesh does).
      throw Error(path +
                  ": a photic binary mesh (.ptm) holds a validated TetMesh; load it with "
                  "readPhoticBinary (loadMesh does), not readMesh");
    case MeshFormat::Unknown:
      break;
  }
  throw InputError::inFile(path,
                           "unknown mesh format (neither the content nor the extension tells); supported: " +
                               std::string(kSupported));
}

}  // namespace photic
