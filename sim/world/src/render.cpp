// Column-wise stereo renderer: one horizontal 2-D ray per image column against the scene's
// footprints, then per-pixel vertical coverage; sensor blur, gain, noise and 2x2 averaging.
#include "marvel/sim/world/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "marvel/sim/world/random.hpp"
#include "texture.hpp"

namespace marvel::sim::world {
namespace {

constexpr double kMmPerFt = 304.8;
constexpr double kInf = std::numeric_limits<double>::infinity();

enum class PrimType : std::uint8_t { facet, box, cylinder };

/// One renderable primitive. Facets are thin vertical rectangles over segment a-b (two-sided);
/// boxes and cylinders are solids with top and bottom faces.
struct Prim {
  PrimType type = PrimType::facet;
  Vec2 a, b;               // facet end points
  double u0 = 0;           // facet: texture u at a
  double face_w = 1;       // facet: texture face width
  double v0 = 0;           // facet: texture v origin (z of v = 0)
  Vec2 c;                  // box/cylinder centre
  Vec2 n{0, 1}, wx{1, 0};  // box: front normal and width axis (wx = n rotated -90 deg)
  double hw = 0, hd = 0;   // box half width/depth; cylinder: hw = radius
  double z0 = 0, z1 = 0;
  Surface side, front, top;
  std::uint64_t seed = 0;
};

enum Face : std::uint8_t { kFront, kBack, kRight, kLeft, kTop, kBottom, kSide };

struct Hit {
  double r_in = 0, r_out = 0;
  const Prim* prim = nullptr;
  Face face = kSide;
  double u = 0;  // texture u at entry
  Vec2 normal;   // horizontal normal of the entry face (towards the camera)
};

struct LightSample {
  Vec3 p;
  double power = 0;
};

struct World {
  std::vector<Prim> prims;
  std::vector<LightSample> lights;
  std::vector<Light> panels;  // area lights drawn on the ceiling
  double ambient = 0.45;
  double wall_height = 9;
  Surface floor, ceiling;
  double reflectance = 0;
  std::uint64_t floor_seed = 1, ceiling_seed = 2;
};

Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
Vec2 add(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
Vec2 mul(Vec2 a, double s) { return {a.x * s, a.y * s}; }
double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

Prim make_facet(Vec2 a, Vec2 b, double z0, double z1, const Surface& s, double u0, double face_w,
                double v0, std::uint64_t seed) {
  Prim p;
  p.type = PrimType::facet;
  p.a = a;
  p.b = b;
  p.z0 = z0;
  p.z1 = z1;
  p.side = p.front = p.top = s;
  p.u0 = u0;
  p.face_w = face_w;
  p.v0 = v0;
  p.seed = seed;
  return p;
}

Prim make_box(Vec2 c, double facing_rad, double w, double d, double z0, double z1,
              const Surface& side, const Surface& front, const Surface& top, std::uint64_t seed) {
  Prim p;
  p.type = PrimType::box;
  p.c = c;
  p.n = {std::cos(facing_rad), std::sin(facing_rad)};
  p.wx = {p.n.y, -p.n.x};
  p.hw = w / 2;
  p.hd = d / 2;
  p.z0 = z0;
  p.z1 = z1;
  p.side = side;
  p.front = front;
  p.top = top;
  p.seed = seed;
  return p;
}

/// The renderable world of a scene state.
World build_world(const SceneState& state) {
  World w;
  const Room& room = state.room;
  w.wall_height = room.wall_height_ft;
  w.floor = room.floor;
  w.ceiling = room.ceiling;
  w.reflectance = room.floor_reflectance;
  w.ambient = state.lighting.ambient;
  w.floor_seed = hash_string(state.id + "/floor");
  w.ceiling_seed = hash_string(state.id + "/ceiling");
  const double H = room.wall_height_ft;
  const auto& poly = room.floor_ft;
  const std::size_t n = poly.size();
  double area2 = 0;
  for (std::size_t i = 0; i < n; ++i) area2 += cross(poly[i], poly[(i + 1) % n]);
  const double orient = area2 >= 0 ? 1.0 : -1.0;  // +1: counter-clockwise

  for (std::size_t wi = 0; wi < n; ++wi) {
    const Vec2 A = poly[wi], B = poly[(wi + 1) % n];
    const double len = std::hypot(B.x - A.x, B.y - A.y);
    if (len <= 1e-9) continue;
    const Vec2 e = mul(sub(B, A), 1.0 / len);
    const Vec2 inward = mul(Vec2{-e.y, e.x}, orient);
    const std::uint64_t wall_seed = hash_string(state.id + "/wall" + std::to_string(wi));
    auto at = [&](double s) { return add(A, mul(e, s)); };
    struct Opening {
      double s0, s1, z0, z1;
      const Door* door;
      const Window* window;
    };
    std::vector<Opening> openings;
    for (const Door& d : state.doors) {
      if (d.wall == static_cast<int>(wi)) {
        openings.push_back({d.offset_ft, d.offset_ft + d.width_ft, 0.0, d.height_ft, &d, nullptr});
      }
    }
    for (const Window& win : state.windows) {
      if (win.wall == static_cast<int>(wi)) {
        openings.push_back({win.offset_ft, win.offset_ft + win.width_ft, win.sill_ft,
                            win.sill_ft + win.height_ft, nullptr, &win});
      }
    }
    std::sort(openings.begin(), openings.end(),
              [](const Opening& x, const Opening& y) { return x.s0 < y.s0; });
    double s = 0;
    auto wall_piece = [&](double s0, double s1, double z0, double z1) {
      if (s1 - s0 > 1e-6 && z1 - z0 > 1e-6) {
        w.prims.push_back(make_facet(at(s0), at(s1), z0, z1, room.wall, s0, len, 0, wall_seed));
      }
    };
    for (const Opening& o : openings) {
      wall_piece(s, o.s0, 0, H);
      wall_piece(o.s0, o.s1, o.z1, H);
      wall_piece(o.s0, o.s1, 0, o.z0);
      s = std::max(s, o.s1);
      const double fw = o.door ? o.door->frame_width_ft : o.window->frame_width_ft;
      const Surface& frame = o.door ? o.door->frame : o.window->frame;
      const std::uint64_t fseed = hash_string(state.id + "/frame" + std::to_string(o.s0));
      constexpr double kFrameDepth = 0.08;
      const double facing = std::atan2(inward.y, inward.x);
      auto frame_box = [&](double sa, double sb, double za, double zb, double depth) {
        const Vec2 c = add(at((sa + sb) / 2), mul(inward, depth / 2));
        w.prims.push_back(make_box(c, facing, sb - sa, depth, za, zb, frame, frame, frame, fseed));
      };
      if (fw > 0) {
        const double ztop = std::min(H, o.z1 + fw);
        frame_box(std::max(0.0, o.s0 - fw), o.s0, o.window ? o.z0 - fw : 0.0, ztop, kFrameDepth);
        frame_box(o.s1, std::min(len, o.s1 + fw), o.window ? o.z0 - fw : 0.0, ztop, kFrameDepth);
        if (o.z1 < H) frame_box(o.s0, o.s1, o.z1, ztop, kFrameDepth);
        if (o.window) frame_box(o.s0 - fw, o.s1 + fw, o.z0 - fw, o.z0, 0.35);  // sill
      }
      if (o.window) {
        w.prims.push_back(make_facet(at(o.s0), at(o.s1), o.z0, o.z1, o.window->glass, 0,
                                     o.s1 - o.s0, o.z0, fseed + 1));
      } else if (!o.door->open) {
        w.prims.push_back(make_facet(add(at(o.s0), mul(inward, -0.02)),
                                     add(at(o.s1), mul(inward, -0.02)), 0, o.z1, o.door->leaf, 0,
                                     o.s1 - o.s0, 0, fseed + 2));
      } else {
        const Door& d = *o.door;
        // What is beyond: a backdrop 6 ft out, wide enough for oblique views.
        const Vec2 out = mul(inward, -6.0);
        w.prims.push_back(make_facet(add(at(o.s0 - 5), out), add(at(o.s1 + 5), out), 0, H, d.beyond,
                                     0, o.s1 - o.s0 + 10, 0, fseed + 3));
        // The leaf, swung into the room about its hinge.
        const Vec2 hinge = d.hinge_at_start ? at(o.s0) : at(o.s1);
        const Vec2 closed_dir = d.hinge_at_start ? e : mul(e, -1);
        const Vec2 leaf_dir =
            add(mul(closed_dir, std::cos(d.swing_rad)), mul(inward, std::sin(d.swing_rad)));
        const Vec2 leaf_c = add(hinge, mul(leaf_dir, (o.s1 - o.s0) / 2));
        const double leaf_facing = std::atan2(leaf_dir.x, -leaf_dir.y);  // normal of the leaf
        w.prims.push_back(make_box(leaf_c, leaf_facing, o.s1 - o.s0, 0.15, 0, o.z1, d.leaf, d.leaf,
                                   d.leaf, fseed + 4));
      }
    }
    wall_piece(s, len, 0, H);
  }

  for (const Furniture& f : state.furniture) {
    const std::uint64_t seed = hash_string(f.id);
    const double z0 = f.elevation_ft, z1 = f.elevation_ft + f.size_ft.z;
    if (f.shape == Shape::cylinder) {
      Prim p;
      p.type = PrimType::cylinder;
      p.c = f.center_ft;
      p.hw = f.size_ft.x / 2;
      p.z0 = z0;
      p.z1 = z1;
      p.side = f.surface;
      p.front = f.front;
      p.top = f.top;
      p.seed = seed;
      w.prims.push_back(p);
    } else {
      w.prims.push_back(make_box(f.center_ft, f.facing_rad, f.size_ft.x, f.size_ft.y, z0, z1,
                                 f.surface, f.front, f.top, seed));
    }
  }

  for (const Light& l : state.lighting.lights) {
    if (l.kind == LightKind::point) {
      w.lights.push_back({l.position_ft, l.power});
    } else {
      w.panels.push_back(l);
      // Three samples along the panel's longer side.
      const bool along_x = l.size_ft.x >= l.size_ft.y;
      for (int i = 0; i < 3; ++i) {
        const double f = (i - 1) / 3.0;
        w.lights.push_back({{l.position_ft.x + (along_x ? f * l.size_ft.x : 0.0),
                             l.position_ft.y + (along_x ? 0.0 : f * l.size_ft.y), l.position_ft.z},
                            l.power / 3.0});
      }
    }
  }
  return w;
}

/// Intersects the 2-D ray o + r d (|d| = 1) with a primitive; appends the hit if r_in > eps.
void intersect(const Prim& p, Vec2 o, Vec2 d, std::vector<Hit>& hits) {
  constexpr double kEps = 1e-4;
  switch (p.type) {
    case PrimType::facet: {
      const Vec2 ab = sub(p.b, p.a);
      const double den = cross(d, ab);
      if (std::abs(den) < 1e-12) return;
      const Vec2 ao = sub(p.a, o);
      const double r = cross(ao, ab) / den;
      const double s = cross(ao, d) / den;
      if (r <= kEps || s < 0 || s > 1) return;
      Hit h;
      h.r_in = h.r_out = r;
      h.prim = &p;
      h.face = kSide;
      h.u = p.u0 + s * std::hypot(ab.x, ab.y);
      Vec2 nrm{-ab.y, ab.x};
      if (dot(nrm, d) > 0) nrm = mul(nrm, -1);
      h.normal = mul(nrm, 1.0 / std::hypot(nrm.x, nrm.y));
      hits.push_back(h);
      return;
    }
    case PrimType::box: {
      const Vec2 rel = sub(o, p.c);
      const double ox = dot(rel, p.wx), oy = dot(rel, p.n);
      const double dx = dot(d, p.wx), dy = dot(d, p.n);
      double tmin = -kInf, tmax = kInf;
      Face entry = kFront;
      auto slab = [&](double oo, double dd, double half, Face neg, Face pos) {
        if (std::abs(dd) < 1e-12) {
          if (oo < -half || oo > half) tmin = kInf;
          return;
        }
        double t1 = (-half - oo) / dd, t2 = (half - oo) / dd;
        Face f1 = neg;
        if (t1 > t2) {
          std::swap(t1, t2);
          f1 = pos;
        }
        if (t1 > tmin) {
          tmin = t1;
          entry = f1;
        }
        tmax = std::min(tmax, t2);
      };
      slab(ox, dx, p.hw, kLeft, kRight);
      slab(oy, dy, p.hd, kBack, kFront);
      if (!(tmin <= tmax) || tmin <= kEps) return;
      Hit h;
      h.r_in = tmin;
      h.r_out = tmax;
      h.prim = &p;
      h.face = entry;
      const double lx = ox + tmin * dx, ly = oy + tmin * dy;
      switch (entry) {
        case kFront:
          h.u = p.hw - lx;
          h.normal = p.n;
          break;
        case kBack:
          h.u = lx + p.hw;
          h.normal = mul(p.n, -1);
          break;
        case kRight:
          h.u = ly + p.hd;
          h.normal = p.wx;
          break;
        default:
          h.u = p.hd - ly;
          h.normal = mul(p.wx, -1);
          break;
      }
      hits.push_back(h);
      return;
    }
    case PrimType::cylinder: {
      const Vec2 rel = sub(o, p.c);
      const double b = dot(rel, d);
      const double c = dot(rel, rel) - p.hw * p.hw;
      const double disc = b * b - c;
      if (disc < 0) return;
      const double sq = std::sqrt(disc);
      const double t1 = -b - sq, t2 = -b + sq;
      if (t1 <= kEps) return;
      Hit h;
      h.r_in = t1;
      h.r_out = t2;
      h.prim = &p;
      h.face = kSide;
      const Vec2 q = add(rel, mul(d, t1));
      h.u = (std::atan2(q.y, q.x) + std::numbers::pi) * p.hw;
      h.normal = mul(q, 1.0 / p.hw);
      hits.push_back(h);
      return;
    }
  }
}

/// What a pixel ray sees: shaded radiance and the horizontal distance r of the surface.
struct Shade {
  double radiance = 0;
  double r = kInf;
};

struct ColumnRay {
  Vec2 o, d;
  double cz;  // camera height (negative for the floor-mirror ray)
};

double illuminate(const World& w, Vec3 p, Vec3 n) {
  double e = w.ambient;
  for (const LightSample& l : w.lights) {
    const double lx = l.p.x - p.x, ly = l.p.y - p.y, lz = l.p.z - p.z;
    const double d2 = lx * lx + ly * ly + lz * lz;
    const double cosine = (n.x * lx + n.y * ly + n.z * lz) / std::sqrt(d2 + 1e-12);
    if (cosine > 0) e += l.power * cosine / (d2 + 1.0);
  }
  return e;
}

double surface_radiance(const World& w, const Surface& s, double u, double v, double fw, double fh,
                        std::uint64_t seed, Vec3 p, Vec3 n) {
  const double albedo = detail::texture_albedo(s, u, v, fw, fh, seed);
  if (s.emissive) return albedo;
  return albedo * illuminate(w, p, n);
}

Shade trace(const World& w, const std::vector<Hit>& hits, const ColumnRay& ray, double t,
            bool reflections) {
  const double H = w.wall_height;
  double r_lim = kInf;
  if (t < 0)
    r_lim = -ray.cz / t;
  else if (t > 0)
    r_lim = (H - ray.cz) / t;
  for (const Hit& h : hits) {
    if (h.r_in > r_lim) break;
    const Prim& p = *h.prim;
    const double z_in = ray.cz + h.r_in * t;
    auto at = [&](double r) {
      return Vec3{ray.o.x + r * ray.d.x, ray.o.y + r * ray.d.y, ray.cz + r * t};
    };
    if (z_in >= p.z0 && z_in <= p.z1) {
      const Vec3 pt = at(h.r_in);
      const Vec3 nrm{h.normal.x, h.normal.y, 0};
      double fw = p.face_w, v = z_in - p.z0, fh = p.z1 - p.z0;
      const Surface* s = &p.side;
      if (p.type == PrimType::facet) {
        v = z_in - p.v0;
        fh = p.z1 - p.v0;
      } else if (p.type == PrimType::box) {
        fw = (h.face == kFront || h.face == kBack) ? 2 * p.hw : 2 * p.hd;
        if (h.face == kFront) s = &p.front;
      } else {
        fw = 2 * std::numbers::pi * p.hw;
      }
      return {surface_radiance(w, *s, h.u, v, fw, fh, p.seed, pt, nrm), h.r_in};
    }
    if (p.type == PrimType::facet) continue;
    double r_cap = kInf;
    double z_cap = 0, nz = 0;
    if (z_in > p.z1 && t < 0) {
      r_cap = (p.z1 - ray.cz) / t;
      z_cap = p.z1;
      nz = 1;
    } else if (z_in < p.z0 && t > 0) {
      r_cap = (p.z0 - ray.cz) / t;
      z_cap = p.z0;
      nz = -1;
    }
    if (r_cap <= h.r_out) {
      const Vec3 pt{ray.o.x + r_cap * ray.d.x, ray.o.y + r_cap * ray.d.y, z_cap};
      const Vec2 rel{pt.x - p.c.x, pt.y - p.c.y};
      double u = 0, v = 0, fw = 1, fh = 1;
      if (p.type == PrimType::box) {
        u = dot(rel, p.wx) + p.hw;
        v = dot(rel, p.n) + p.hd;
        fw = 2 * p.hw;
        fh = 2 * p.hd;
      } else {
        u = rel.x + p.hw;
        v = rel.y + p.hw;
        fw = fh = 2 * p.hw;
      }
      return {surface_radiance(w, p.top, u, v, fw, fh, p.seed + 99, pt, {0, 0, nz}), r_cap};
    }
  }
  if (!std::isfinite(r_lim)) return {0.0, kInf};
  const Vec3 pt{ray.o.x + r_lim * ray.d.x, ray.o.y + r_lim * ray.d.y, t < 0 ? 0.0 : H};
  if (t > 0) {
    for (const Light& l : w.panels) {
      if (std::abs(pt.x - l.position_ft.x) < l.size_ft.x / 2 &&
          std::abs(pt.y - l.position_ft.y) < l.size_ft.y / 2) {
        const bool rib = std::abs(pt.y - l.position_ft.y) < 0.04;
        return {rib ? 150.0 : 250.0, r_lim};
      }
    }
    return {surface_radiance(w, w.ceiling, pt.x, pt.y, 1e3, 1e3, w.ceiling_seed, pt, {0, 0, -1}),
            r_lim};
  }
  double rad = surface_radiance(w, w.floor, pt.x, pt.y, 1e3, 1e3, w.floor_seed, pt, {0, 0, 1});
  if (reflections && w.reflectance > 0) {
    const ColumnRay mirror{ray.o, ray.d, -ray.cz};
    const Shade m = trace(w, hits, mirror, -t, false);
    if (std::isfinite(m.r)) rad = (1.0 - w.reflectance) * rad + w.reflectance * m.radiance;
  }
  return {rad, r_lim};
}

struct Camera {
  Vec2 position;
  Vec2 forward, right;
  double height_ft = 0;
  double focal_mm = 0;
  double pixel_w_mm = 0, pixel_h_mm = 0;  // sensor pixel
  double cx = 0, cy = 0;                  // sensor-pixel image centre
};

/// Renders one camera at sensor resolution: radiance and (optionally) the y depth in ft.
void render_camera(const World& w, const Camera& cam, int width, int height, bool reflections,
                   std::vector<float>& radiance, std::vector<float>* depth_ft) {
  radiance.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0f);
  if (depth_ft) depth_ft->assign(radiance.size(), 0.0f);
  std::vector<Hit> hits;
  hits.reserve(w.prims.size());
  for (int i = 0; i < width; ++i) {
    const double x_mm = (i - cam.cx) * cam.pixel_w_mm;
    const double norm = std::hypot(x_mm, cam.focal_mm);
    const double k = 1.0 / norm;
    const Vec2 d = add(mul(cam.forward, cam.focal_mm * k), mul(cam.right, x_mm * k));
    hits.clear();
    for (const Prim& p : w.prims) intersect(p, cam.position, d, hits);
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.r_in < b.r_in; });
    const ColumnRay ray{cam.position, d, cam.height_ft};
    const double axial = cam.focal_mm * k;  // y depth per unit of horizontal distance
    for (int j = 0; j < height; ++j) {
      const double t = -(j - cam.cy) * cam.pixel_h_mm * k;
      const Shade s = trace(w, hits, ray, t, reflections);
      const std::size_t idx = static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
                              static_cast<std::size_t>(i);
      radiance[idx] = static_cast<float>(s.radiance);
      if (depth_ft) depth_ft->at(idx) = static_cast<float>(s.r * axial);
    }
  }
}

/// Separable Gaussian blur in place (clamped borders).
void blur(std::vector<float>& img, int width, int height, double sigma) {
  if (sigma <= 0) return;
  const int radius = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    const double v = std::exp(-0.5 * i * i / (sigma * sigma));
    kernel[static_cast<std::size_t>(i + radius)] = static_cast<float>(v);
    sum += v;
  }
  for (auto& v : kernel) v = static_cast<float>(v / sum);
  std::vector<float> tmp(img.size());
  auto idx = [width](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(x);
  };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      float acc = 0;
      for (int i = -radius; i <= radius; ++i) {
        const int xx = std::clamp(x + i, 0, width - 1);
        acc += kernel[static_cast<std::size_t>(i + radius)] * img[idx(xx, y)];
      }
      tmp[idx(x, y)] = acc;
    }
  }
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      float acc = 0;
      for (int i = -radius; i <= radius; ++i) {
        const int yy = std::clamp(y + i, 0, height - 1);
        acc += kernel[static_cast<std::size_t>(i + radius)] * tmp[idx(x, yy)];
      }
      img[idx(x, y)] = acc;
    }
  }
}

/// Gain, sensor noise, s x s averaging and quantisation to 8 bits.
imageio::Image<std::uint8_t> sensor_out(const std::vector<float>& rad, int fw, int s, int pw,
                                        int ph, double gain, double noise, Rng& rng) {
  imageio::Image<std::uint8_t> out(pw, ph);
  const double inv = 1.0 / (s * s);
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      double acc = 0;
      for (int dy = 0; dy < s; ++dy) {
        for (int dx = 0; dx < s; ++dx) {
          const std::size_t i =
              static_cast<std::size_t>(y * s + dy) * static_cast<std::size_t>(fw) +
              static_cast<std::size_t>(x * s + dx);
          double v = gain * rad[i];
          if (noise > 0) v += noise * rng.normal();
          acc += v;
        }
      }
      const double v = std::round(acc * inv);
      out(x, y) = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
    }
  }
  return out;
}

std::optional<RenderError> check(const core::StereoRig& rig, const RenderOptions& o) {
  if (rig.image.width <= 0 || rig.image.height <= 0 || rig.pixel_width_mm <= 0 ||
      rig.pixel_height_mm <= 0 || rig.focal_length_mm <= 0 || rig.baseline_mm <= 0 ||
      rig.camera_height_mm <= 0) {
    return RenderError{RenderErrorKind::invalid_rig,
                       "rig sizes, pixel sizes, focal length, baseline and height must be > 0"};
  }
  if (o.oversample < 1 || o.oversample > 8 || o.blur_sigma_px < 0 || o.noise_sigma < 0 ||
      o.left_gain < 0 || o.right_gain < 0 || o.exposure <= 0) {
    return RenderError{RenderErrorKind::invalid_options,
                       "oversample must be 1..8; sigmas and gains >= 0; exposure > 0"};
  }
  return std::nullopt;
}

}  // namespace

core::StereoRig thesis_rig() {
  core::StereoRig rig;
  rig.image = {288, 227};
  rig.pixel_width_mm = 0.0276;
  rig.pixel_height_mm = 0.0268;
  rig.focal_length_mm = 8.5;
  rig.baseline_mm = 4.0 * 25.4;
  rig.camera_height_mm = 44.625 * 25.4;
  rig.left_centre = {(317.33 - 0.5) / 2, (226.00 - 0.5) / 2};
  rig.right_centre = {(306.33 - 0.5) / 2, (223.67 - 0.5) / 2};
  return rig;
}

core::StereoRig vga_rig() {
  core::StereoRig rig;
  rig.image = {640, 480};
  rig.pixel_width_mm = 0.0124;
  rig.pixel_height_mm = 0.0124;
  rig.focal_length_mm = 8.5;
  rig.baseline_mm = 4.0 * 25.4;
  rig.camera_height_mm = 44.625 * 25.4;
  rig.left_centre = {319.5, 239.5};
  rig.right_centre = {319.5, 239.5};
  return rig;
}

RenderResult<RenderedView> render_view(const SceneState& state, const core::StereoRig& rig,
                                       const RenderOptions& options, const Pose& view,
                                       std::uint64_t seed) {
  if (auto e = check(rig, options)) return std::unexpected(*e);
  if (state.room.floor_ft.size() < 3) {
    return std::unexpected(RenderError{RenderErrorKind::empty_scene, "no floor polygon"});
  }
  const World world = build_world(state);
  const int s = options.oversample;
  const int pw = rig.image.width, ph = rig.image.height;
  const int fw = pw * s, fh = ph * s;
  const Vec2 forward{std::cos(view.heading_rad), std::sin(view.heading_rad)};
  const Vec2 right{forward.y, -forward.x};
  auto sensor = [s](double c) { return (c + 0.5) * s - 0.5; };

  Camera left;
  left.position = view.position_ft;
  left.forward = forward;
  left.right = right;
  left.height_ft = rig.camera_height_mm / kMmPerFt;
  left.focal_mm = rig.focal_length_mm;
  left.pixel_w_mm = rig.pixel_width_mm / s;
  left.pixel_h_mm = rig.pixel_height_mm / s;
  left.cx = sensor(rig.left_centre.x_px);
  left.cy = sensor(rig.left_centre.y_px);
  Camera rcam = left;
  rcam.position = add(view.position_ft, mul(right, rig.baseline_mm / kMmPerFt));
  rcam.cx = sensor(rig.right_centre.x_px);
  rcam.cy = sensor(rig.right_centre.y_px + options.right_vertical_offset_px);

  std::vector<float> rad_l, rad_r, depth, depth_r;
  render_camera(world, left, fw, fh, options.floor_reflections, rad_l, &depth);
  render_camera(world, rcam, fw, fh, options.floor_reflections, rad_r, &depth_r);
  blur(rad_l, fw, fh, options.blur_sigma_px);
  blur(rad_r, fw, fh, options.blur_sigma_px);

  RenderedView out;
  out.pose = view;
  Rng rng_l(mix_seed(seed, 1)), rng_r(mix_seed(seed, 2));
  out.left = sensor_out(rad_l, fw, s, pw, ph, options.left_gain * options.exposure,
                        options.noise_sigma, rng_l);
  out.right = sensor_out(rad_r, fw, s, pw, ph, options.right_gain * options.exposure,
                         options.noise_sigma, rng_r);

  out.disparity_px = imageio::Image<float>(pw, ph);
  out.depth_mm = imageio::Image<float>(pw, ph);
  out.mixed = imageio::Image<std::uint8_t>(pw, ph);
  out.occluded = imageio::Image<std::uint8_t>(pw, ph);
  const double fb_w = rig.focal_length_mm * rig.baseline_mm / rig.pixel_width_mm;
  // Block means of the sensor-pixel disparities (and their spread) of one camera.
  auto reduce = [&](const std::vector<float>& d_ft, imageio::Image<float>& disp_out,
                    imageio::Image<std::uint8_t>* spread_out) {
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) {
        double acc = 0, lo = kInf, hi = -kInf;
        for (int dy = 0; dy < s; ++dy) {
          for (int dx = 0; dx < s; ++dx) {
            const double d_mm =
                d_ft[static_cast<std::size_t>(y * s + dy) * static_cast<std::size_t>(fw) +
                     static_cast<std::size_t>(x * s + dx)] *
                kMmPerFt;
            const double disp = d_mm > 0 && std::isfinite(d_mm) ? fb_w / d_mm : 0.0;
            acc += disp;
            lo = std::min(lo, disp);
            hi = std::max(hi, disp);
          }
        }
        disp_out(x, y) = static_cast<float>(acc / (s * s));
        if (spread_out) (*spread_out)(x, y) = hi - lo > 0.25 ? 255 : 0;
      }
    }
  };
  reduce(depth, out.disparity_px, &out.mixed);
  imageio::Image<float> disp_r(pw, ph);
  reduce(depth_r, disp_r, nullptr);
  const double dcx = rig.right_centre.x_px - rig.left_centre.x_px;
  const double dcy =
      rig.right_centre.y_px + options.right_vertical_offset_px - rig.left_centre.y_px;
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const double disp = out.disparity_px(x, y);
      out.depth_mm(x, y) = static_cast<float>(disp > 0 ? fb_w / disp : 0.0);
      // Visible in the right image if the surface seen there at the match is the same one.
      const auto xr = static_cast<int>(std::lround(x - disp + dcx));
      const auto yr = static_cast<int>(std::lround(y + dcy));
      const bool inside = xr >= 0 && xr < pw && yr >= 0 && yr < ph;
      out.occluded(x, y) = !inside || std::abs(disp_r(xr, yr) - disp) > 0.5 ? 255 : 0;
    }
  }
  return out;
}

RenderResult<std::vector<RenderedView>> render_visit(const SceneState& state,
                                                     const core::StereoRig& rig,
                                                     const RenderOptions& options,
                                                     const AcquisitionPlan& plan,
                                                     std::uint64_t seed) {
  std::vector<RenderedView> views;
  for (std::size_t k = 0; k < plan.views.size(); ++k) {
    auto v = render_view(state, rig, options, view_pose(state.pose, plan.views[k]),
                         mix_seed(seed, 100 + k));
    if (!v) return std::unexpected(v.error());
    views.push_back(std::move(*v));
  }
  return views;
}

}  // namespace marvel::sim::world
