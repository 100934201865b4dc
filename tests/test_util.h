// Shared helpers of the codec tests: synthetic clouds and the exact round-trip check.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "ptz/ptz.h"

namespace ptz_test {

using Points = std::vector<double>;

inline Points plane_grid(int nx, int ny, double spacing = 1.0) {
  Points p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) p.insert(p.end(), {i * spacing, j * spacing, 0.0});
  return p;
}

// A regular (u, v) grid on a curved sheet, as a range scanner sees a surface.
inline Points wavy_grid(int nx, int ny) {
  Points p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      double u = i * 0.01, v = j * 0.01;
      p.insert(p.end(), {u, v, 0.1 * std::sin(6 * u) * std::cos(4 * v)});
    }
  return p;
}

inline Points sphere_latlong(int rings, int segments) {
  Points p;
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      double t = M_PI * i / rings, f = 2 * M_PI * j / segments;
      p.insert(p.end(), {std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t)});
    }
  return p;
}

inline Points random_sphere(int n, unsigned seed = 5) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Points p;
  for (int i = 0; i < n; ++i) {
    double x = g(rng), y = g(rng), z = g(rng), l = std::sqrt(x * x + y * y + z * z);
    p.insert(p.end(), {x / l, y / l, z / l});
  }
  return p;
}

inline Points random_noise(int n, unsigned seed = 6) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Points p;
  for (int i = 0; i < 3 * n; ++i) p.push_back(u(rng));
  return p;
}

// A depth camera's frame: the rays through a w x h pixel grid meet a sloping floor
// and a box standing on it, and each depth is rounded to a whole disparity step, so
// the points lie on layers that grow apart with the square of the depth (a Kinect's
// frame is like this).
inline Points depth_image(int w, int h) {
  Points p;
  for (int i = 0; i < w; ++i)
    for (int j = 0; j < h; ++j) {
      const double x = (i - w / 2.0) / w, y = (j - h / 2.0) / w;  // the ray (x, y, 1)
      const bool box = std::fabs(x + 0.1) < 0.15 && y > -0.05 && y < 0.2;
      const double depth = box ? 1.6 + 0.5 * x : 2.0 + 3.0 * y;
      const double z = 600.0 / std::round(600.0 / depth);  // disparity 600 / depth, rounded
      p.insert(p.end(), {x * z, y * z, z});
    }
  return p;
}

inline Points translated(Points p, double dx) {
  for (size_t i = 0; i < p.size(); i += 3) p[i] += dx;
  return p;
}

inline Points concat(Points a, const Points& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The input quantised on the decoded file's grid, as a sorted multiset.
inline std::vector<std::array<uint32_t, 3>> expected_grid(const Points& p, const ptz::Header& h) {
  std::vector<std::array<uint32_t, 3>> v;
  const double maxq = double((1u << h.bits) - 1);
  for (size_t i = 0; i < p.size(); i += 3) {
    std::array<uint32_t, 3> q;
    for (int a = 0; a < 3; ++a) {
      double t = std::floor((p[i + a] - h.origin[a]) / h.step + 0.5);
      q[a] = uint32_t(std::min(std::max(t, 0.0), maxq));
    }
    v.push_back(q);
  }
  std::sort(v.begin(), v.end());
  return v;
}

inline std::vector<std::array<uint32_t, 3>> decoded_grid(const ptz::Cloud& c) {
  std::vector<std::array<uint32_t, 3>> v;
  for (size_t i = 0; i < c.q.size(); i += 3) v.push_back({c.q[i], c.q[i + 1], c.q[i + 2]});
  std::sort(v.begin(), v.end());
  return v;
}

// The choice that writes coder `c` only.
inline ptz::CoderChoice only(ptz::Coder c) {
  return c == ptz::Coder::axial ? ptz::CoderChoice::axial : ptz::CoderChoice::radial;
}

// The spanning tree's file of `p` (or, with another `geometry`, that coder's).
inline std::vector<uint8_t> encode_or_fail(const Points& p, ptz::CoderChoice coder, int bits = 12,
                                           ptz::EncodeStats* stats = nullptr,
                                           ptz::GeometryChoice geometry = ptz::GeometryChoice::tree) {
  ptz::EncodeOptions o;
  o.coder = coder;
  o.bits = bits;
  o.geometry = geometry;
  std::vector<uint8_t> out;
  ptz::Status s = ptz::encode(p.data(), p.size() / 3, o, out, stats);
  if (!s.ok()) throw std::runtime_error("encode failed: " + s.message);
  return out;
}
inline std::vector<uint8_t> encode_or_fail(const Points& p, ptz::Coder coder, int bits = 12,
                                           ptz::EncodeStats* stats = nullptr) {
  return encode_or_fail(p, only(coder), bits, stats);
}

}  // namespace ptz_test
