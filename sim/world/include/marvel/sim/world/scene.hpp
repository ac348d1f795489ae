// Scene description of the simulated world: rooms, doors, windows, furniture, lights and the
// visits (data sets) with their robot poses; loaded from TOML scene files (docs/scenes.md).
#pragma once

#include <cstdint>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace marvel::sim::world {

/// A point or vector on the floor plane, in feet, in the room frame (x east, y north).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// A point in the room frame, in feet (z up from the floor).
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// Where a value came from: for error messages and diagnostics.
struct SourceRef {
  std::string file;
  int line = 0;
  std::string key;  ///< Dotted key with 0-based array indices, e.g. "room.furniture[3].size".
};

/// Procedural texture of a surface. Every kind yields intensity edges; see docs/scenes.md.
enum class TextureKind : std::uint8_t {
  none,       ///< Flat albedo.
  speckle,    ///< Random blotches of size scale_ft (plaster, carpet, painted metal).
  grain,      ///< Wood grain: bands along the surface, scale_ft apart.
  stripes,    ///< Vertical stripes of period scale_ft (stripes_h: horizontal).
  stripes_h,  ///< Horizontal stripes of period scale_ft.
  text,       ///< Printed text-like marks: lines scale_ft apart of word-like dark runs.
  books,      ///< Book spines on shelves scale_ft apart, with shelf boards and side boards.
  panel,      ///< Drawer fronts scale_ft high with dark gaps and handles (cabinets, desks).
  tiles,      ///< Square tiles of side scale_ft with grout lines (floors, ceilings).
  mullions,   ///< Window bars: a grid of dark bars scale_ft apart on a bright pane.
};

/// How a surface looks. Albedo is a grey level 0..255 (what it would read under unit light).
struct Surface {
  double grey = 128.0;  ///< Base grey level, 0..255.
  TextureKind texture = TextureKind::speckle;
  double scale_ft = 0.25;  ///< Texture scale (> 0), meaning per kind.
  double contrast = 0.15;  ///< Texture contrast, 0..1 (relative albedo modulation).
  /// Lower band: below split_ft the grey is grey2 (baseboards, trousers, kick plates).
  double split_ft = 0.0;
  double grey2 = 60.0;
  bool emissive = false;  ///< Shows its grey regardless of lighting (window glass, lamps).
};

enum class FurnitureKind : std::uint8_t {
  bookcase,
  desk,
  table,
  cabinet,
  whiteboard,
  poster,
  chair,
  crate,
  box,
  pipe,
  pole,
  person,
  bag,
  shadow,
  other,
};

/// How often an object moves between visits (Section 2.3.4: small objects move often, large
/// ones rarely); informational for tests, the plan and the evaluation.
enum class Mobility : std::uint8_t { fixed, large, small, ephemeral };

enum class Shape : std::uint8_t { box, cylinder };

/// A piece of furniture (or any object) as an oriented box or a vertical cylinder.
/// Box: `size_ft` = (width along the front, depth along the facing direction, height); the
/// front face points along `facing_rad` (counter-clockwise from +x). Cylinder: size_ft.x is
/// the diameter (size_ft.y equals it), size_ft.z the height.
struct Furniture {
  std::string id;
  FurnitureKind kind = FurnitureKind::other;
  Mobility mobility = Mobility::large;
  Shape shape = Shape::box;
  Vec2 center_ft;
  double facing_rad = 0.0;
  Vec3 size_ft;
  double elevation_ft = 0.0;  ///< Height of the bottom above the floor.
  Surface surface;            ///< All faces unless overridden.
  Surface front;              ///< The front face (defaults to surface).
  Surface top;                ///< The top face (defaults to surface).
  SourceRef where;
};

/// A door in wall `wall` (the segment from floor vertex `wall` to vertex `wall`+1).
struct Door {
  std::string id;
  int wall = 0;
  double offset_ft = 0.0;  ///< From the wall's first vertex to the near side of the opening.
  double width_ft = 3.0;
  double height_ft = 6.67;
  bool open = false;
  double swing_rad = 1.5708;   ///< Opening angle of the leaf when open (into the room).
  bool hinge_at_start = true;  ///< Hinge on the side nearer the wall's first vertex.
  double frame_width_ft = 0.25;
  std::string leads_to;  ///< Id of the room or corridor beyond (for the world map).
  Surface leaf;
  Surface frame;
  Surface beyond;  ///< What is seen through the open door.
  SourceRef where;
};

/// A window in wall `wall`, from sill_ft to sill_ft + height_ft above the floor.
struct Window {
  std::string id;
  int wall = 0;
  double offset_ft = 0.0;
  double width_ft = 4.0;
  double sill_ft = 3.0;
  double height_ft = 4.0;
  double frame_width_ft = 0.25;
  Surface glass;
  Surface frame;
  SourceRef where;
};

/// The room shell: a simple floor polygon (vertices in order, either orientation) with walls
/// of one height, a flat floor and ceiling.
struct Room {
  std::vector<Vec2> floor_ft;
  double wall_height_ft = 9.0;
  Surface wall;
  Surface floor;
  Surface ceiling;
  double floor_reflectance = 0.0;  ///< 0..1: strength of mirror images in the floor (tiles).
};

enum class LightKind : std::uint8_t { point, area };

/// A light. Illuminance at a surface point is power * cos(incidence) / (d_ft^2 + 1).
/// Area lights are rectangles on the ceiling of size size_ft (x by y), sampled by points, and
/// show as bright panels on the ceiling.
struct Light {
  LightKind kind = LightKind::point;
  Vec3 position_ft;
  Vec2 size_ft;
  double power = 50.0;
};

struct Lighting {
  double ambient = 0.45;  ///< Illuminance on every surface, 0..2.
  std::vector<Light> lights;
};

/// A robot pose in the room frame: the rotation axis (the left camera's focal point) and the
/// heading of the optical axis, counter-clockwise from +x.
struct Pose {
  Vec2 position_ft;
  double heading_rad = 0.0;
};

/// A persistent move of an object, from its visit on.
struct Move {
  std::string id;
  std::optional<Vec2> center_ft;  ///< New centre, or
  std::optional<Vec2> by_ft;      ///< displacement of the centre.
  std::optional<double> facing_rad;
  SourceRef where;
};

/// One visit ("data set"): the robot's pose and what changed since the previous visit.
/// adds/removes/moves persist into later visits; ephemeral objects exist in this visit only.
struct Visit {
  std::string label;
  std::string date;
  Pose pose;
  std::vector<Move> moves;
  std::vector<Furniture> adds;
  std::vector<std::string> removes;
  std::vector<Furniture> ephemeral;
  SourceRef where;
};

struct Scene {
  std::string id;    ///< Short name, e.g. "914".
  std::string name;  ///< Human name, e.g. "Room 914".
  std::string file;  ///< The file it was loaded from (as given).
  Room room;
  std::vector<Door> doors;
  std::vector<Window> windows;
  std::vector<Furniture> furniture;  ///< As at the first visit (before visit 1's changes).
  Lighting lighting;
  std::vector<Visit> visits;
};

/// The world as it is at one visit: everything the renderer needs.
struct SceneState {
  std::string id;
  std::string name;
  int visit = 0;  ///< 1-based visit number, 0 for the base scene (no visit applied).
  Room room;
  std::vector<Door> doors;
  std::vector<Window> windows;
  std::vector<Furniture> furniture;
  Lighting lighting;
  Pose pose;  ///< The visit's true robot pose (the first view's rig pose).
};

enum class SceneErrorKind : std::uint8_t {
  io,              ///< The file cannot be read.
  syntax,          ///< Not valid TOML.
  unknown_key,     ///< A key the format does not have (typo).
  wrong_type,      ///< A value of the wrong TOML type.
  missing_key,     ///< A required key is absent.
  bad_value,       ///< A malformed value (e.g. a length string "17'x").
  out_of_range,    ///< A number outside its documented range.
  outside_room,    ///< An object's footprint leaves the floor polygon.
  bad_reference,   ///< A move/remove names an unknown object, a duplicate id, a bad wall index.
  pose_too_close,  ///< A visit pose is nearer than 2 ft to furniture or outside the room.
};

/// A load error naming where: file, 1-based line (0 if unknown) and the dotted key.
struct SceneError {
  SceneErrorKind kind = SceneErrorKind::syntax;
  std::string file;
  int line = 0;
  std::string key;
  std::string message;
  /// "sim/scenes/room914.toml:42: room.furniture[3].size: out_of_range: height must be > 0".
  [[nodiscard]] std::string describe() const;
};

[[nodiscard]] std::string_view to_string(SceneErrorKind kind) noexcept;

template <class T>
using SceneResult = std::expected<T, SceneError>;

/// Minimum clearance of a visit pose from every furniture footprint (thesis test protocol).
inline constexpr double kMinPoseClearanceFt = 2.0;

/// Loads and validates a scene file (all visits are resolved and their poses checked).
[[nodiscard]] SceneResult<Scene> load_scene(const std::filesystem::path& path);
/// The same from text; `source_name` is used as the file name in errors.
[[nodiscard]] SceneResult<Scene> parse_scene(std::string_view toml_text,
                                             std::string_view source_name);

/// The world at visit `visit` (1-based; 0 = the base furniture with the first visit's pose, or
/// the room centre if there are no visits). Errors: out_of_range for a bad visit number,
/// bad_reference if a change names an unknown object.
[[nodiscard]] SceneResult<SceneState> scene_for_visit(const Scene& scene, int visit);

/// Parses a length: a number of feet, or a string "17'8\"", "17' 8 1/2\"", "44 5/8\"", "3'",
/// "10.5" (feet). Returns nullopt if malformed.
[[nodiscard]] std::optional<double> parse_length_ft(std::string_view text);

/// Footprint helpers (floor plane, feet).
/// Corners of a furniture footprint, counter-clockwise (a cylinder's bounding square).
[[nodiscard]] std::vector<Vec2> footprint(const Furniture& item);
/// Distance from p to the footprint (0 inside).
[[nodiscard]] double distance_to_footprint(const Furniture& item, Vec2 p);
/// Whether p lies inside the polygon (boundary counts as inside within tol_ft).
[[nodiscard]] bool inside_polygon(const std::vector<Vec2>& polygon, Vec2 p, double tol_ft = 0.0);
/// Distance from p to the polygon's boundary.
[[nodiscard]] double distance_to_boundary(const std::vector<Vec2>& polygon, Vec2 p);

}  // namespace marvel::sim::world
