#pragma once
// SceneDesc: a scene as plain data, parsed from JSON with every key checked (unknown keys
// are an InputError naming file:line with a "did you mean" hint) and overridable with
// dotted keys (`--set camera.fov=40`). Defaults are those of docs/scene.md. Positions are
// in the data's own coordinates; the renderer maps them into the unit cube.
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/transfer_function.h"

namespace photic {

// A regular grid split into tets, with analytic fields (mesh/build/analytic_fields.h),
// built when the scene is loaded instead of reading a file.
struct GridBuildDesc {
  glm::ivec3 points{48, 48, 48};  // vertices per axis
  glm::dvec3 lo{-1.0}, hi{1.0};   // the box
  std::string split = "six";      // "six" (the paper's torus case) or "five" (alternating parity)
  std::vector<std::string> fields{"torus"};
  int seed = 1;  // for "gaussians"
};

// TetGen's tet mesh of a closed triangle surface (mesh/build/tetgen_builder.h), with the
// signed distance to the surface and/or analytic fields at its vertices.
struct TetgenBuildDesc {
  std::string surface;      // .off, .ply, .stl or .obj; relative to the scene file's folder
  double quality = 1.5;     // TetGen -q: circumradius / shortest edge bound; 0 = no quality refinement
  double maxVolume = 0;     // TetGen -a: largest tet volume (data units^3); 0 = no bound
  // Optional region of finer cells: a box (refine_lo, refine_hi) or a sphere (refine_center,
  // refine_radius), where no tet's volume exceeds refineMaxVolume.
  std::optional<glm::dvec3> refineLo, refineHi, refineCenter;
  double refineRadius = 0;
  double refineMaxVolume = 0;
  std::vector<std::string> fields{"signed_distance"};  // "signed_distance" and/or analytic field names
  int seed = 1;                                        // for "gaussians"
};

// CGAL Mesh_3's tet mesh of {p in [lo, hi] : f(p) < level} for an analytic f
// (mesh/build/cgal_implicit.h); the vertex field is f itself.
struct ImplicitBuildDesc {
  std::string function = "torus";
  double level = 0;
  glm::dvec3 lo{-1.0}, hi{1.0};
  double facetAngle = 25, facetSize = 0.05, facetDistance = 0.004;
  double cellRadiusEdge = 3, cellSize = 0.08;
  int seed = 1;  // CGAL's random generator (and "gaussians")
};

// CGAL's Delaunay tets of scattered samples (mesh/build/cgal_points.h, mesh/io/point_samples.h).
struct PointsBuildDesc {
  std::string file;      // .csv (x,y,z,value) or .ply; relative to the scene file's folder
  std::string property;  // PLY: the scalar property ("" = the first besides x, y, z)
};

struct MeshDesc {
  std::string file;      // path, relative paths resolved against the scene file's folder
  std::string field;     // "" = first field
  std::string solution;  // PLOT3D q file ("" = automatic pairing)
  // At most one of file and the builders below: build the mesh instead of reading a file.
  std::optional<GridBuildDesc> grid;
  std::optional<TetgenBuildDesc> tetgen;
  std::optional<ImplicitBuildDesc> implicit;
  std::optional<PointsBuildDesc> points;
};

struct TransferFunctionDesc {
  // Either explicit control points or a colour map over a range with opacity points.
  std::vector<TfPoint> points;           // explicit "points": [[value, r, g, b, attenuation], ...]
  std::string colormap = "viridis";      // used when points is empty
  std::optional<glm::vec2> range;        // colour map range; default: the field's range
  std::vector<glm::vec2> opacity;        // [[value, attenuation], ...]; default: a ramp 0 -> opacityScale
  float opacityScale = 4.0f;             // attenuation of the default ramp's top, per unit-cube length
  int colormapSamples = 16;
};

// Which test decides a photic extremum line (docs/pel.md): the paper's v1 - max(v0, v2) > epsilon,
// or the same strength times (d_ref / d_p)^2, d_p the pixel size, which does not change with
// the image size.
enum class PelTest { Scaled, Paper };
// The radius r in delta = alpha r: the insphere radius of the tet containing the point (the
// paper), or its smooth blend over the vertices' mean insphere radii (the default).
enum class PelSpacing { Smooth, Tet };

// Photic extremum lines on one isosurface (docs/pel.md).
struct PelDesc {
  bool enabled = false;
  float alpha = 4.0f;  // central-difference spacing delta = alpha * insphere radius
  float beta = 3.0f;   // maximum-check spacing gamma = beta * pixel size at the hit
  PelTest test = PelTest::Scaled;
  std::optional<float> epsilon;  // default: kPelDefaultEpsilonScaled or kPelDefaultEpsilonPaper
  bool stencilFilter = true;     // drop maxima finer than the derivative stencil (docs/pel.md)
  PelSpacing spacing = PelSpacing::Smooth;
  glm::vec3 color{0.0f};
  float opacity = 1.0f;
  std::vector<glm::dvec3> lights;  // auxiliary point lights (data coords), united with the eye light
  float epsilonOrDefault() const;
};
constexpr float kPelDefaultEpsilonPaper = 0.65f;  // the paper's value for its torso
constexpr float kPelDefaultEpsilonScaled = 0.05f;  // calibrated on the torso and a bumpy sphere (docs/pel.md)

struct IsosurfaceDesc {
  float value = 0.0f;
  glm::vec3 color{0.9f, 0.9f, 0.9f};
  float opacity = 1.0f;
  PelDesc pel;
};

// "shaded": volume, shaded isosurfaces and lines; "lines": the lines only, in their colour
// on the background, hidden lines removed by their isosurfaces (the paper's Fig. 4, right).
enum class RenderStyle { Shaded, Lines };

enum class LightKind { Headlight, Directional, Point };

struct LightDesc {
  LightKind kind = LightKind::Headlight;
  glm::dvec3 direction{0.0, 0.0, -1.0};  // directional: the direction the light travels (data coords)
  glm::dvec3 position{0.0};              // point light (data coords)
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
};

struct ShadingDesc {
  float ambient = 0.15f, diffuse = 0.75f, specular = 0.25f, shininess = 40.0f;
};

struct CameraDesc {
  Projection projection = Projection::Perspective;
  double fov = 30.0;  // degrees, vertical
  // Either an explicit look-at (position set) or an orbit around target.
  std::optional<glm::dvec3> position;
  std::optional<glm::dvec3> target;  // default: the centre of the data's bounds
  glm::dvec3 up{0.0, 0.0, 1.0};
  double azimuth = 30.0, elevation = 25.0;  // degrees, orbit around target (z up)
  std::optional<double> distance;           // orbit distance (data units); default: fit the bounds
  double fitMargin = 1.05;                  // fit: the bounding sphere fills the view, times this margin
  std::optional<double> orthoHeight;        // orthographic view height (data units); default: fit
};

struct ImageDesc {
  int width = 512, height = 512;
  glm::vec4 background{1.0f, 1.0f, 1.0f, 1.0f};
};

struct RenderDesc {
  Integrator integrator = Integrator::Table;
  int tableSize = PreIntegrator::kBuiltPsiSize;  // the size whose table the build embeds
  float earlyTermination = 0.99f;
  bool volume = true;  // direct volume rendering on/off (isosurfaces only when off)
  RenderStyle style = RenderStyle::Shaded;
  int tileSize = 8;  // 8x8: 2-3 % faster frames than 16x16 (docs/performance.md item 36)
  int maxSteps = 1 << 20;  // per ray: a bug becomes a diagnostic, not a hang
  bool skipEmpty = true;   // jump over tets that add nothing (Renderer: empty-space skipping)
  int skipMargin = 0;      // layers of those tets next to the others walked anyway
  bool packets = true;     // the walk several rays at a time in vector lanes (render/packet_walk.inc)
  int packetWidth = 0;     // its lanes: 0 the widest the CPU has (16 with AVX-512, 8 with AVX2), 8, 16
  bool coverageCull = true;  // rays that cannot enter skip Embree's query (EntryScene::Coverage)
  bool rasterEntry = true;   // with the cull: first entries by a raster of the entry faces, not Embree
  bool rasterReentry = true; // with the raster: re-entries by its later faces per pixel, not Embree
  bool pelBatch = true;      // the packet walk's line tests on opaque surfaces at its tile's end, in vector lanes
};

struct OutputDesc {
  std::string file;  // "" = given on the command line
};

struct SceneDesc {
  std::string sourceFile;  // the scene file, "" when built from flags
  MeshDesc mesh;
  TransferFunctionDesc transferFunction;
  std::vector<IsosurfaceDesc> isosurfaces;
  std::vector<LightDesc> lights{LightDesc{}};
  ShadingDesc shading;
  CameraDesc camera;
  ImageDesc image;
  RenderDesc render;
  OutputDesc output;
};

// Parses a scene file, then applies the overrides in order. Each override is
// `key=value` with a dotted key as in the file (camera.fov=40, isosurfaces.0.value=0.3,
// image.background=[0,0,0,1]); value is JSON, or else taken as a bare string. Overrides
// apply to the JSON document before it is checked, so they obey the same rules.
// InputError "file:line: ..." on syntax errors, unknown keys (with a "did you mean" hint),
// values of the wrong type or out of range; "--set KEY: ..." for a bad override.
SceneDesc parseSceneFile(const std::string& path, const std::vector<std::string>& overrides = {});
SceneDesc parseSceneText(const std::string& text, const std::string& sourceName,
                         const std::vector<std::string>& overrides = {});
// The scene as JSON (for image metadata and manifests); parsing it back gives the same scene.
std::string sceneToJson(const SceneDesc& scene);

}  // namespace photic
